//! The per-frame field: m(p_v) at every template vertex, fast (SPEC §4).
//!
//! For the paper profile it agrees with the brute-force oracle [`crate::paper_displacement`] on
//! every vertex (tested): it makes the same floating-point decisions, only over fewer candidates.
//!
//! - **Cell lookup.** A uniform grid of bins over the pattern's box lists, per bin, the cells
//!   whose bounding boxes reach it; a vertex compares power distances with those few peaks only,
//!   so the cost per vertex does not grow with the number of peaks.
//! - **Fan lookup** (paper profile). The ray from the peak leaves its cell through an edge, so
//!   only the cell's neighbours can be the exit. Where that is not guaranteed (a peak outside its
//!   own cell, or a ray that reaches the diagram's wide clip box first) the vertex falls back to
//!   all peaks.

use crate::power_diagram::{PowerDiagram, Rect};
use crate::profile::{self, Valley};
use crate::smooth::SmoothField;
use crate::{Peak, ProfileKind};
use glam::Vec2;

/// Bins per side of the cell lookup grid.
const GRID: usize = 48;

/// A uniform grid over a rectangle whose bins list the items whose boxes reach them. Filling it
/// is a counting sort that does not allocate once grown; items are listed ascending.
#[derive(Clone, Debug)]
pub struct Bins {
    bounds: Rect,
    side: usize,
    inv_bin: Vec2,
    start: Vec<u32>,
    items: Vec<u32>,
    fill: Vec<u32>,
}

impl Bins {
    /// An empty grid of 48 × 48 bins over `bounds`.
    pub fn new(bounds: Rect) -> Self {
        let side = GRID;
        let size = (bounds.max - bounds.min).max(Vec2::splat(1e-6));
        Bins {
            bounds,
            side,
            inv_bin: Vec2::splat(side as f32) / size,
            start: vec![0; side * side + 1],
            items: Vec::new(),
            fill: vec![0; side * side],
        }
    }

    /// The rectangle the grid covers.
    pub fn bounds(&self) -> Rect {
        self.bounds
    }

    fn cell_of(&self, p: Vec2) -> (usize, usize) {
        let q = ((p - self.bounds.min) * self.inv_bin)
            .clamp(Vec2::ZERO, Vec2::splat(self.side as f32 - 1.0));
        (q.x as usize, q.y as usize)
    }

    /// The bin holding `p` (points outside go to the nearest bin).
    pub fn bin_of(&self, p: Vec2) -> usize {
        let (x, y) = self.cell_of(p);
        y * self.side + x
    }

    fn range(&self, lo: Vec2, hi: Vec2) -> Option<(usize, usize, usize, usize)> {
        // Slack so that rounding in an item's box never loses a point on its boundary.
        let slack = Vec2::splat(1e-4 * (self.bounds.max - self.bounds.min).length());
        let (lo, hi) = (lo - slack, hi + slack);
        if hi.x < self.bounds.min.x
            || hi.y < self.bounds.min.y
            || lo.x > self.bounds.max.x
            || lo.y > self.bounds.max.y
        {
            return None;
        }
        let (x0, y0) = self.cell_of(lo);
        let (x1, y1) = self.cell_of(hi);
        Some((x0, y0, x1, y1))
    }

    /// Lists items 0..count in the bins their boxes `(min, max)` reach.
    pub fn fill(&mut self, count: usize, bbox: impl Fn(usize) -> Option<(Vec2, Vec2)>) {
        self.fill.iter_mut().for_each(|c| *c = 0);
        for k in 0..count {
            if let Some((x0, y0, x1, y1)) = bbox(k).and_then(|(lo, hi)| self.range(lo, hi)) {
                for by in y0..=y1 {
                    for bx in x0..=x1 {
                        self.fill[by * self.side + bx] += 1;
                    }
                }
            }
        }
        let mut total = 0u32;
        let bins = self.side * self.side;
        for b in 0..bins {
            self.start[b] = total;
            total += self.fill[b];
            self.fill[b] = self.start[b];
        }
        self.start[bins] = total;
        self.items.resize(total as usize, 0);
        for k in 0..count {
            if let Some((x0, y0, x1, y1)) = bbox(k).and_then(|(lo, hi)| self.range(lo, hi)) {
                for by in y0..=y1 {
                    for bx in x0..=x1 {
                        let slot = &mut self.fill[by * self.side + bx];
                        self.items[*slot as usize] = k as u32;
                        *slot += 1;
                    }
                }
            }
        }
    }

    /// The items listed in bin `bin`, ascending.
    pub fn items(&self, bin: usize) -> &[u32] {
        &self.items[self.start[bin] as usize..self.start[bin + 1] as usize]
    }
}

/// Evaluates the field over a fixed set of material-space points (the template's vertices).
#[derive(Clone, Debug)]
pub struct Evaluator {
    cells: Bins,
    vertex_bin: Vec<u32>,
    stencils: Vec<crate::smooth::Stencil>,
    stencil_spacing: f32,
    /// The smooth profile's per-frame state.
    pub smooth: SmoothField,
}

impl Evaluator {
    /// An evaluator for the points `uvs`, which lie in `bounds`.
    pub fn new(uvs: &[Vec2], bounds: Rect) -> Self {
        let cells = Bins::new(bounds);
        let vertex_bin = uvs.iter().map(|&p| cells.bin_of(p) as u32).collect();
        Evaluator {
            cells,
            vertex_bin,
            stencils: Vec::new(),
            stencil_spacing: 0.0,
            smooth: SmoothField::default(),
        }
    }

    /// Writes m(p_v) for every point into `out`.
    ///
    /// `valley_gain` must be the function the diagram's valleys were built with; `life` holds each
    /// peak's life and `grid_spacing` the sampling grid's spacing (both for the smooth profile,
    /// see [`crate::smooth::grid_spacing`]).
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate(
        &mut self,
        diagram: &PowerDiagram,
        uvs: &[Vec2],
        profile_kind: ProfileKind,
        life: &[f32],
        grid_spacing: f32,
        valley_gain: &impl Fn(Vec2) -> f32,
        out: &mut [f32],
    ) {
        let bounds = self.cells.bounds();
        if profile_kind == ProfileKind::Smooth {
            self.sample_smooth(diagram, uvs, life, grid_spacing, valley_gain);
            self.read_smooth(out);
            return;
        }
        self.cells.fill(diagram.cell_count(), |i| {
            let poly = diagram.cell(i);
            let first = poly.first()?;
            let (mut lo, mut hi) = (*first, *first);
            for &q in poly {
                lo = lo.min(q);
                hi = hi.max(q);
            }
            // Far outside the pattern f32 has no room; the pattern's box is what matters here.
            let reach = bounds.grown(1.0);
            let clamp = |v: glam::DVec2| {
                v.clamp(reach.min.as_dvec2(), reach.max.as_dvec2())
                    .as_vec2()
            };
            Some((clamp(lo), clamp(hi)))
        });
        let peaks = diagram.peaks();
        let powers = diagram.powers();
        let clip_box = diagram.clip_box();
        for (v, (&p, m)) in uvs.iter().zip(out.iter_mut()).enumerate() {
            let bin = self.vertex_bin[v] as usize;
            let mut owner = u32::MAX;
            let mut best = f32::INFINITY;
            for &i in self.cells.items(bin) {
                let pw = (p - peaks[i as usize].pos).length_squared() - powers[i as usize];
                if owner == u32::MAX || pw < best {
                    best = pw;
                    owner = i;
                }
            }
            *m = if owner == u32::MAX {
                0.0
            } else {
                paper_at(diagram, peaks, owner as usize, p, clip_box, valley_gain)
            };
        }
    }

    /// The smooth profile's first half: samples the frame at the grid's nodes
    /// (`self.smooth.node_values()`), making the points' stencils first if the grid spacing
    /// changed. The smooth profile needs no owner cell: points read the grid.
    pub fn sample_smooth(
        &mut self,
        diagram: &PowerDiagram,
        uvs: &[Vec2],
        life: &[f32],
        grid_spacing: f32,
        valley_gain: &impl Fn(Vec2) -> f32,
    ) {
        let bounds = self.cells.bounds();
        if self.stencil_spacing != grid_spacing || self.stencils.len() != uvs.len() {
            self.smooth.set_spacing(grid_spacing);
            self.stencils = self.smooth.stencils(uvs, bounds);
            self.stencil_spacing = grid_spacing;
        }
        self.smooth.prepare(diagram, life, bounds, valley_gain);
    }

    /// The smooth profile's second half: the field at every point from the node values as they
    /// are now (sampled, or replaced by values smoothed in time).
    pub fn read_smooth(&mut self, out: &mut [f32]) {
        self.smooth.fit();
        for (s, m) in self.stencils.iter().zip(out.iter_mut()) {
            *m = self.smooth.value_by(s);
        }
    }
}

/// The paper profile at `p`, which lies in cell `i`.
fn paper_at(
    diagram: &PowerDiagram,
    peaks: &[Peak],
    i: usize,
    p: Vec2,
    clip_box: Rect,
    valley_gain: &impl Fn(Vec2) -> f32,
) -> f32 {
    let pi = &peaks[i];
    let d = p - pi.pos;
    if d == Vec2::ZERO {
        return pi.height;
    }
    if diagram.peak_inside_own_cell(i) {
        let mut exit: Option<(usize, f32)> = None;
        for (slot, bisector) in diagram.bisectors_of(i).iter().enumerate() {
            if let Some(tau) = bisector.exit_tau(d) {
                if exit.is_none_or(|(_, t)| tau < t) {
                    exit = Some((slot, tau));
                }
            }
        }
        let trusted = match exit {
            Some((_, tau)) => !diagram.has_box_edge(i) || tau < box_exit_tau(pi.pos, d, &clip_box),
            None => false,
        };
        if let (true, Some((slot, _))) = (trusted, exit) {
            let j = diagram.neighbours(i)[slot] as usize;
            let valley = &diagram.valleys_of(i)[slot];
            return profile::paper_fan(pi, peaks[j].pos, valley, d);
        }
    }
    paper_brute_force(peaks, i, d, valley_gain)
}

/// The fan search over every peak, as in the oracle, with the free-edge gain on the valley.
fn paper_brute_force(peaks: &[Peak], i: usize, d: Vec2, valley_gain: &impl Fn(Vec2) -> f32) -> f32 {
    let pi = &peaks[i];
    match profile::exit_neighbour(peaks, i, d) {
        Some(j) => {
            let mut valley: Valley = profile::valley_between(pi, &peaks[j]);
            let gain = valley_gain(valley.pos);
            valley.height *= gain;
            valley.weight *= gain;
            profile::paper_fan(pi, peaks[j].pos, &valley, d)
        }
        None => profile::paper_free_fan(pi, d),
    }
}

/// Where the ray s + τ·d leaves the rectangle (s inside it).
fn box_exit_tau(s: Vec2, d: Vec2, r: &Rect) -> f32 {
    let mut tau = f32::INFINITY;
    if d.x > 0.0 {
        tau = tau.min((r.max.x - s.x) / d.x);
    } else if d.x < 0.0 {
        tau = tau.min((r.min.x - s.x) / d.x);
    }
    if d.y > 0.0 {
        tau = tau.min((r.max.y - s.y) / d.y);
    } else if d.y < 0.0 {
        tau = tau.min((r.min.y - s.y) / d.y);
    }
    tau
}
