//! The per-frame field: m(p_v) at every template vertex, fast (SPEC §4).
//!
//! Agrees with the brute-force oracle [`crate::paper_displacement`] on every vertex (tested): it
//! makes the same floating-point decisions, only over fewer candidates.
//!
//! - **Cell lookup.** A uniform grid of bins over the pattern's box lists, per bin, the cells
//!   whose bounding boxes reach it; a vertex compares power distances with those few peaks only,
//!   so the cost per vertex does not grow with the number of peaks.
//! - **Fan lookup.** The ray from the peak leaves its cell through an edge, so only the cell's
//!   neighbours can be the exit. Where that is not guaranteed (a peak outside its own cell, or a
//!   ray that reaches the diagram's wide clip box first) the vertex falls back to all peaks.

use crate::power_diagram::{PowerDiagram, Rect};
use crate::profile::{self, Valley};
use crate::{Peak, ProfileKind};
use glam::Vec2;

/// Bins per side of the lookup grid.
const GRID: usize = 48;

/// Evaluates the field over a fixed set of material-space points (the template's vertices).
#[derive(Clone, Debug)]
pub struct Evaluator {
    bounds: Rect,
    inv_bin: Vec2,
    vertex_bin: Vec<u32>,
    bin_start: Vec<u32>,
    bin_cells: Vec<u32>,
    bin_fill: Vec<u32>,
}

impl Evaluator {
    /// An evaluator for the points `uvs`, which lie in `bounds`.
    pub fn new(uvs: &[Vec2], bounds: Rect) -> Self {
        let size = (bounds.max - bounds.min).max(Vec2::splat(1e-6));
        let inv_bin = Vec2::splat(GRID as f32) / size;
        let mut e = Evaluator {
            bounds,
            inv_bin,
            vertex_bin: Vec::with_capacity(uvs.len()),
            bin_start: vec![0; GRID * GRID + 1],
            bin_cells: Vec::new(),
            bin_fill: vec![0; GRID * GRID],
        };
        for &p in uvs {
            let (bx, by) = e.bin_of(p);
            e.vertex_bin.push((by * GRID + bx) as u32);
        }
        e
    }

    fn bin_of(&self, p: Vec2) -> (usize, usize) {
        let q = ((p - self.bounds.min) * self.inv_bin)
            .clamp(Vec2::ZERO, Vec2::splat(GRID as f32 - 1.0));
        (q.x as usize, q.y as usize)
    }

    /// The bins a cell may reach: its bounding box within the pattern's, grown a little so that
    /// rounding in the clipped polygon never loses a vertex on its boundary.
    fn bin_range(&self, poly: &[glam::DVec2]) -> Option<(usize, usize, usize, usize)> {
        if poly.is_empty() {
            return None;
        }
        let (mut lo, mut hi) = (poly[0], poly[0]);
        for &q in poly {
            lo = lo.min(q);
            hi = hi.max(q);
        }
        // Far outside the pattern f32 has no room; the pattern's box is what matters here.
        let reach = self.bounds.grown(1.0);
        let (mut lo, mut hi) = (
            lo.clamp(reach.min.as_dvec2(), reach.max.as_dvec2())
                .as_vec2(),
            hi.clamp(reach.min.as_dvec2(), reach.max.as_dvec2())
                .as_vec2(),
        );
        let slack = 1e-4 * (self.bounds.max - self.bounds.min).length();
        lo -= Vec2::splat(slack);
        hi += Vec2::splat(slack);
        if hi.x < self.bounds.min.x
            || hi.y < self.bounds.min.y
            || lo.x > self.bounds.max.x
            || lo.y > self.bounds.max.y
        {
            return None;
        }
        let (x0, y0) = self.bin_of(lo);
        let (x1, y1) = self.bin_of(hi);
        Some((x0, y0, x1, y1))
    }

    /// Fills the bins from this frame's diagram (a counting sort; no allocation once grown).
    fn locate(&mut self, diagram: &PowerDiagram) {
        self.bin_fill.iter_mut().for_each(|c| *c = 0);
        for i in 0..diagram.cell_count() {
            if let Some((x0, y0, x1, y1)) = self.bin_range(diagram.cell(i)) {
                for by in y0..=y1 {
                    for bx in x0..=x1 {
                        self.bin_fill[by * GRID + bx] += 1;
                    }
                }
            }
        }
        let mut total = 0u32;
        for b in 0..GRID * GRID {
            self.bin_start[b] = total;
            total += self.bin_fill[b];
            self.bin_fill[b] = self.bin_start[b];
        }
        self.bin_start[GRID * GRID] = total;
        self.bin_cells.resize(total as usize, 0);
        // Cells are visited in ascending order, so every bin lists them ascending: ties between
        // equal power distances go to the lower index, as in the oracle.
        for i in 0..diagram.cell_count() {
            if let Some((x0, y0, x1, y1)) = self.bin_range(diagram.cell(i)) {
                for by in y0..=y1 {
                    for bx in x0..=x1 {
                        let slot = &mut self.bin_fill[by * GRID + bx];
                        self.bin_cells[*slot as usize] = i as u32;
                        *slot += 1;
                    }
                }
            }
        }
    }

    /// Writes m(p_v) for every point into `out`.
    ///
    /// `valley_gain` must be the function the diagram's valleys were built with.
    pub fn evaluate(
        &mut self,
        diagram: &PowerDiagram,
        uvs: &[Vec2],
        profile_kind: ProfileKind,
        valley_gain: &impl Fn(Vec2) -> f32,
        out: &mut [f32],
    ) {
        self.locate(diagram);
        let peaks = diagram.peaks();
        let clip_box = diagram.clip_box();
        for (v, (&p, m)) in uvs.iter().zip(out.iter_mut()).enumerate() {
            let bin = self.vertex_bin[v] as usize;
            let candidates =
                &self.bin_cells[self.bin_start[bin] as usize..self.bin_start[bin + 1] as usize];
            let mut owner = u32::MAX;
            let mut best = f32::INFINITY;
            for &i in candidates {
                let pw = profile::power(&peaks[i as usize], p);
                if owner == u32::MAX || pw < best {
                    best = pw;
                    owner = i;
                }
            }
            *m = if owner == u32::MAX {
                0.0
            } else {
                match profile_kind {
                    ProfileKind::Paper => {
                        paper_at(diagram, peaks, owner as usize, p, clip_box, valley_gain)
                    }
                }
            };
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

/// The fan search over every peak, as in the oracle.
fn paper_brute_force(peaks: &[Peak], i: usize, d: Vec2, valley_gain: &impl Fn(Vec2) -> f32) -> f32 {
    let pi = &peaks[i];
    let mut exit: Option<(usize, f32)> = None;
    for (j, pj) in peaks.iter().enumerate() {
        if j == i || !pj.is_finite() {
            continue;
        }
        if let Some(tau) = profile::exit_tau(pi, pj, d) {
            if exit.is_none_or(|(_, t)| tau < t) {
                exit = Some((j, tau));
            }
        }
    }
    match exit {
        Some((j, _)) => {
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
