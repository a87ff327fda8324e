//! The Laguerre-Voronoi (power) diagram of the peaks, and where the valleys between neighbours lie
//! (docs/model.md §3).
//!
//! Each cell is the intersection of half-planes {p : π_i(p) ≤ π_j(p)}, found by clipping a box
//! polygon. The box is the pattern's bounding box grown by a wide margin, so that the cells'
//! neighbour lists are those of the unclipped plane everywhere near the cloth; edges the box itself
//! contributes are marked, and the paper profile falls back to brute force for rays that leave a
//! cell through them. All buffers are kept between frames: building a diagram does not allocate
//! once the buffers have grown to the scene's size.
//!
//! Polygons are computed in f64, relative to their peak, so that a peak far from the cloth does not
//! blur the topology near it. The numbers the profiles use ([`Bisector`], [`Valley`]) are f32, made
//! by the same expressions as the oracle's.

use crate::geometry::{polygon_holds, twice_area, BoundingBox, Rect};
use crate::peak_grid::PeakGrid;
use crate::Peak;
use glam::{DVec2, Vec2};

/// From this ring on, the sides of a ring that no peak there could cut are left out (nearer,
/// testing them costs more than visiting their few peaks).
const RING_SIDES_FROM: usize = 2;

/// Tag of a cell edge that lies on the clip box rather than between two cells.
pub const BOX_EDGE: u32 = u32::MAX;

/// A valley between two neighbouring cells (docs/model.md §3).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Valley {
    /// Position in material space: where the cells' boundary crosses the line through the peaks.
    pub pos: Vec2,
    /// Height, −(h_i + h_j)/2 times the free-edge gain.
    pub height: f32,
    /// Weight, (w_i + w_j)/2 times the free-edge gain.
    pub weight: f32,
    /// Where the valley lies on the segment from peak i (t = 0) to peak j (t = 1).
    pub t: f32,
}

/// The valley between peaks i and j, before any free-edge gain (docs/model.md §3).
/// Coincident peaks have no line through them; their valley is put on peak i.
#[inline]
pub fn valley_between(pi: &Peak, pj: &Peak) -> Valley {
    valley_with_powers(pi, pi.weight * pi.weight, pj, pj.weight * pj.weight)
}

/// The valley between peaks i and j whose power weights are ω_i, ω_j rather than w².
#[inline]
pub fn valley_with_powers(pi: &Peak, wi2: f32, pj: &Peak, wj2: f32) -> Valley {
    let a = pj.pos - pi.pos;
    let len2 = a.length_squared();
    let t = if len2 > 0.0 {
        0.5 + (wi2 - wj2) / (2.0 * len2)
    } else {
        0.0
    };
    Valley {
        pos: pi.pos + a * t,
        height: -0.5 * (pi.height + pj.height),
        weight: 0.5 * (pi.weight + pj.weight),
        t,
    }
}

/// Power distance π_i(p) = |p − s_i|² − w_i² (docs/model.md §3).
#[inline]
pub fn power(peak: &Peak, p: Vec2) -> f32 {
    (p - peak.pos).length_squared() - peak.weight * peak.weight
}

/// The power bisector of a cell and one neighbour, relative to the cell's peak: the points
/// s_i + q with 2·a·q = c, where a = s_j − s_i and c = |a|² − w_j² + w_i².
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Bisector {
    /// s_j − s_i.
    pub a: Vec2,
    /// |a|² − w_j² + w_i².
    pub c: f32,
}

impl Bisector {
    /// The bisector of peaks i and j, with power weights w² (docs/model.md §3).
    #[inline]
    pub fn of(pi: &Peak, pj: &Peak) -> Bisector {
        Bisector::between(pi.pos, pi.weight * pi.weight, pj.pos, pj.weight * pj.weight)
    }

    /// The bisector of sites at `si`, `sj` with power weights ω_i, ω_j (π = |p − s|² − ω).
    #[inline]
    pub fn between(si: Vec2, wi2: f32, sj: Vec2, wj2: f32) -> Bisector {
        let a = sj - si;
        Bisector {
            a,
            c: a.length_squared() - wj2 + wi2,
        }
    }

    /// Where the ray s_i + τ·d crosses it, if the ray heads towards j.
    ///
    /// This is docs/model.md §4's τ_j = (c_ij − 2(s_j − s_i)·s_i) / (2(s_j − s_i)·d) with the
    /// numerator rewritten relative to s_i, |s_j − s_i|² − w_j² + w_i², which is the same number
    /// without the cancellation of the absolute form.
    #[inline]
    pub fn exit_tau(&self, d: Vec2) -> Option<f32> {
        let ad = self.a.dot(d);
        (ad > 0.0).then(|| self.c / (2.0 * ad))
    }
}

/// The power diagram of one frame's peaks.
#[derive(Clone, Debug, Default)]
pub struct PowerDiagram {
    peaks: Vec<Peak>,
    bounds: Option<Rect>,
    clip_box: Option<Rect>,
    // Cell i's polygon is verts[cell_start[i]..cell_start[i + 1]], counter-clockwise; edge k runs
    // from vertex k to vertex k + 1 and tags[k] names the peak across it.
    cell_start: Vec<u32>,
    verts: Vec<DVec2>,
    tags: Vec<u32>,
    peak_inside_own_cell: Vec<bool>,
    has_box_edge: Vec<bool>,
    // Neighbours of cell i, ascending, are nb[nb_start[i]..nb_start[i + 1]].
    nb_start: Vec<u32>,
    nb: Vec<u32>,
    powers: Vec<f32>,
    scratch: Cell,
    grid: PeakGrid,
    /// Each peak's position and power weight in f64, converted once a frame.
    at: Vec<(DVec2, f64)>,
    max_power: f32,
}

/// Whether a peak in the rectangle [lo, hi] could cut the cell `poly` (relative to its peak at
/// `s`, whose power weight falls `spare` short of the largest): a peak at a, with
/// c = |a|² − ω_j + ω_i, cuts vertex q when 2a·q > c, that is when |a − q|² < |q|² + ω_j − ω_i.
/// No vertex within √(|q|² + spare) of the rectangle, no cut (with a margin for rounding).
fn may_cut(poly: &[DVec2], s: DVec2, spare: f64, lo: DVec2, hi: DVec2) -> bool {
    if lo.x > hi.x || lo.y > hi.y {
        return false;
    }
    poly.iter().any(|&q| {
        let at = q + s;
        let d = (lo - at).max(at - hi).max(DVec2::ZERO);
        d.length_squared() < (q.length_squared() + spare) * (1.0 + 1e-6) + 1e-12
    })
}

/// What the candidate tests read of a cell being clipped (relative to its peak).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Extent {
    /// The polygon's largest |q|².
    r2: f64,
    /// The polygon's bounding box.
    bbox: BoundingBox,
}

impl Extent {
    /// The extent of a polygon (0 and an empty box when it has no vertex).
    fn of(poly: &[DVec2]) -> Extent {
        let r2 = poly.iter().map(|q| q.length_squared()).fold(0.0, f64::max);
        Extent {
            r2,
            bbox: BoundingBox::of(poly),
        }
    }
}

impl Default for Extent {
    fn default() -> Extent {
        Extent {
            r2: 0.0,
            bbox: BoundingBox::EMPTY,
        }
    }
}

/// Clips a convex polygon (relative to the cell's peak) by 2a·q ≤ c into `out_*`, the new edge
/// tagged `tag`. None, with `out_*` untouched, when no vertex lies outside (nothing to cut);
/// else the clipped polygon's extent, found on the way.
fn clip_half_plane(
    verts: &[DVec2],
    tags: &[u32],
    a: DVec2,
    c: f64,
    tag: u32,
    out_verts: &mut Vec<DVec2>,
    out_tags: &mut Vec<u32>,
) -> Option<Extent> {
    let side = |q: DVec2| 2.0 * a.dot(q) - c;
    if verts.iter().all(|&q| side(q) <= 0.0) {
        return None;
    }
    let n = verts.len();
    out_verts.clear();
    out_tags.clear();
    // Each vertex gives at most two (one more in all for a convex polygon, but rounding may bend
    // one).
    out_verts.reserve(2 * n);
    out_tags.reserve(2 * n);
    let mut found = Extent::default();
    let mut put = |q: DVec2, t: u32| {
        out_verts.push(q);
        out_tags.push(t);
        found.r2 = found.r2.max(q.length_squared());
        found.bbox = found.bbox.with(q);
    };
    // Each vertex's side once, carried to the next edge.
    let mut gc = side(verts[0]);
    for k in 0..n {
        let cur = verts[k];
        let nxt = if k + 1 < n { verts[k + 1] } else { verts[0] };
        let gn = side(nxt);
        let crossing = || cur + (nxt - cur) * (gc / (gc - gn));
        match (gc <= 0.0, gn <= 0.0) {
            (true, true) => put(cur, tags[k]),
            (true, false) => {
                put(cur, tags[k]);
                put(crossing(), tag);
            }
            (false, true) => put(crossing(), tags[k]),
            (false, false) => {}
        }
        gc = gn;
    }
    if out_verts.len() < 3 {
        out_verts.clear();
        out_tags.clear();
        return Some(Extent::of(out_verts));
    }
    Some(found)
}

/// Clips a convex polygon to a rectangle (absolute coordinates).
fn clip_to_rect(poly: &[DVec2], rect: &Rect, out: &mut Vec<DVec2>) {
    let mut cur = poly.to_vec();
    let mut tags = Vec::new();
    let mut out_tags = Vec::new();
    // Each side of the rectangle as 2a·p ≤ c.
    let sides = [
        (DVec2::new(-0.5, 0.0), -rect.min.x as f64),
        (DVec2::new(0.5, 0.0), rect.max.x as f64),
        (DVec2::new(0.0, -0.5), -rect.min.y as f64),
        (DVec2::new(0.0, 0.5), rect.max.y as f64),
    ];
    for (a, c) in sides {
        if cur.is_empty() {
            break;
        }
        tags.clear();
        tags.resize(cur.len(), 0);
        if clip_half_plane(&cur, &tags, a, c, 0, out, &mut out_tags).is_some() {
            std::mem::swap(&mut cur, out);
        }
    }
    *out = cur;
}

/// A cell being clipped, relative to its peak: its polygon (counter-clockwise, edge k from
/// vertex k to k + 1 facing the peak `tags[k]`), what the candidate tests read of it, and scratch
/// for the next clip.
#[derive(Clone, Debug, Default)]
struct Cell {
    peak: usize,
    at: DVec2,
    power: f64,
    poly: Vec<DVec2>,
    tags: Vec<u32>,
    /// The polygon's largest |q|² and its bounding box.
    extent: Extent,
    /// Whether no other peak's power bisector has put the peak itself outside the cell.
    inside: bool,
    next: Vec<DVec2>,
    next_tags: Vec<u32>,
}

impl Cell {
    /// Starts peak i's cell (at `at`, power weight `power`) as the clip box, or empty when the
    /// peak has no box (a non-finite field).
    fn start(&mut self, i: usize, at: DVec2, power: f64, clip_box: Option<Rect>) {
        (self.peak, self.at, self.power, self.inside) = (i, at, power, true);
        self.poly.clear();
        self.tags.clear();
        if let Some(b) = clip_box {
            for corner in b.corners() {
                self.poly.push(corner.as_dvec2() - at);
                self.tags.push(BOX_EDGE);
            }
        }
        self.extent = Extent::of(&self.poly);
    }

    /// Clips the cell by its power bisector with peak j (at `sj`, power weight `wj`).
    fn cut_by(&mut self, j: usize, (sj, wj): (DVec2, f64)) {
        if j == self.peak || self.poly.is_empty() {
            return;
        }
        let a = sj - self.at;
        let c = a.length_squared() - wj + self.power;
        if c < 0.0 {
            self.inside = false;
        }
        if a == DVec2::ZERO {
            // Coincident peaks: the heavier takes the whole cell; a tie goes to the one listed
            // first, as in the brute-force argmin.
            if c < 0.0 || (c == 0.0 && j < self.peak) {
                self.poly.clear();
            }
            return;
        }
        // The half-plane holds the disk |q| ≤ R around the peak, or at least every corner of
        // the cell: nothing to cut.
        if c >= 0.0 && 4.0 * a.length_squared() * self.extent.r2 <= c * c {
            return;
        }
        let BoundingBox { lo, hi } = self.extent.bbox;
        let corner = (a.x * lo.x).max(a.x * hi.x) + (a.y * lo.y).max(a.y * hi.y);
        if 2.0 * corner - c < -1e-9 * (1.0 + c.abs()) {
            return;
        }
        let (next, next_tags) = (&mut self.next, &mut self.next_tags);
        if let Some(e) = clip_half_plane(&self.poly, &self.tags, a, c, j as u32, next, next_tags) {
            std::mem::swap(&mut self.poly, &mut self.next);
            std::mem::swap(&mut self.tags, &mut self.next_tags);
            self.extent = e;
        }
    }
}

impl PowerDiagram {
    /// An empty diagram; call [`PowerDiagram::build`].
    pub fn new() -> Self {
        Self::default()
    }

    /// Builds the diagram of `peaks` (power weights w²) for a pattern whose bounding box is
    /// `bounds`. Peaks with a non-finite field get an empty cell.
    pub fn build(&mut self, peaks: &[Peak], bounds: Rect) {
        let mut powers = std::mem::take(&mut self.powers);
        powers.clear();
        powers.extend(peaks.iter().map(|p| p.weight * p.weight));
        self.build_with_powers(peaks, &powers, bounds);
        self.powers = powers;
    }

    /// As [`PowerDiagram::build`], with the power weight ω_i of each peak given (π_i(p) =
    /// |p − s_i|² − ω_i; ω may be negative, which shrinks a cell towards nothing).
    pub fn build_with_powers(&mut self, peaks: &[Peak], powers: &[f32], bounds: Rect) {
        let n = peaks.len();
        self.peaks.clear();
        self.peaks.extend_from_slice(peaks);
        if powers.as_ptr() != self.powers.as_ptr() {
            self.powers.clear();
            self.powers.extend_from_slice(powers);
        }
        self.bounds = Some(bounds);
        // Wide enough that cells near the cloth have the neighbours of the unclipped plane, and
        // holding every peak, so that rays start inside it.
        let size = bounds.max - bounds.min;
        let mut clip_box = bounds.grown(2.0 * size.x.max(size.y).max(1.0));
        for p in peaks.iter().filter(|p| p.is_finite()) {
            clip_box.min = clip_box.min.min(p.pos - Vec2::ONE);
            clip_box.max = clip_box.max.max(p.pos + Vec2::ONE);
        }
        self.clip_box = Some(clip_box);
        self.cell_start.clear();
        self.verts.clear();
        self.tags.clear();
        self.peak_inside_own_cell.clear();
        self.has_box_edge.clear();
        self.nb_start.clear();
        self.nb.clear();

        let grid = &mut self.grid;
        grid.build(peaks);
        self.max_power = peaks
            .iter()
            .zip(powers)
            .filter(|(p, _)| p.is_finite())
            .map(|(_, &w)| w)
            .fold(f32::NEG_INFINITY, f32::max);
        let max_power = self.max_power as f64;
        let mut cell = std::mem::take(&mut self.scratch);
        let mut at = std::mem::take(&mut self.at);
        at.clear();
        at.extend(
            peaks
                .iter()
                .zip(powers)
                .map(|(p, &w)| (p.pos.as_dvec2(), w as f64)),
        );
        for i in 0..n {
            self.cell_start.push(self.verts.len() as u32);
            let pi = peaks[i];
            let (si, wi) = at[i];
            cell.start(i, si, wi, pi.is_finite().then_some(clip_box));
            // Nearest peaks first, so that the cell shrinks early; a peak at distance d cannot cut
            // the disk |q| ≤ R that holds the cell once d² − 2dR ≥ ω_max − ω_i, so the search stops
            // at d = R + √(R² + ω_max − ω_i).
            let spare = max_power - wi;
            let centre = grid.centre(pi.pos);
            for ring in 0..grid.rings() {
                let (r2, r) = (cell.extent.r2, cell.extent.r2.sqrt());
                if cell.poly.is_empty()
                    || (grid.ring_distance(centre, ring) as f64) >= r + (r2 + spare).max(0.0).sqrt()
                {
                    break;
                }
                // Sides of the ring that no peak there could cut are left out: a wide cell's
                // disk bound lets most peaks through.
                let sides = if ring >= RING_SIDES_FROM {
                    grid.ring_side_boxes(centre, ring).map(|(lo, hi)| {
                        may_cut(&cell.poly, si, spare, lo.as_dvec2(), hi.as_dvec2())
                    })
                } else {
                    [true; 4]
                };
                if sides == [false; 4] {
                    continue;
                }
                grid.ring_sides(centre, ring, sides, |j| cell.cut_by(j, at[j]));
            }
            self.peak_inside_own_cell
                .push(cell.inside && !cell.poly.is_empty());
            self.has_box_edge.push(cell.tags.contains(&BOX_EDGE));
            self.verts.extend(cell.poly.iter().map(|q| *q + si));
            self.tags.extend_from_slice(&cell.tags);
        }
        self.cell_start.push(self.verts.len() as u32);

        // Neighbours, ascending and unique.
        let cell_nb = &mut cell.next_tags;
        for i in 0..n {
            self.nb_start.push(self.nb.len() as u32);
            cell_nb.clear();
            cell_nb.extend(self.cell_tags(i).iter().copied().filter(|&t| t != BOX_EDGE));
            cell_nb.sort_unstable();
            cell_nb.dedup();
            self.nb.extend_from_slice(cell_nb);
        }
        self.nb_start.push(self.nb.len() as u32);

        self.at = at;
        self.scratch = cell;
    }

    /// The peaks binned by position (built with the diagram), for neighbourhood queries.
    pub(crate) fn peak_grid(&self) -> &PeakGrid {
        &self.grid
    }

    /// The largest power weight ω of a finite peak (−∞ with none).
    pub(crate) fn max_power(&self) -> f32 {
        self.max_power
    }

    /// The peaks the diagram was built from.
    pub fn peaks(&self) -> &[Peak] {
        &self.peaks
    }

    /// The number of cells (one per peak, possibly empty).
    pub fn cell_count(&self) -> usize {
        self.peaks.len()
    }

    /// Cell i's polygon, counter-clockwise, clipped to the wide box (empty for a hidden peak).
    pub fn cell(&self, i: usize) -> &[DVec2] {
        &self.verts[self.cell_start[i] as usize..self.cell_start[i + 1] as usize]
    }

    fn cell_tags(&self, i: usize) -> &[u32] {
        &self.tags[self.cell_start[i] as usize..self.cell_start[i + 1] as usize]
    }

    /// Cell i's polygon clipped to the pattern's bounding box.
    pub fn cell_in_bounds(&self, i: usize) -> Vec<DVec2> {
        let mut out = Vec::new();
        if let Some(bounds) = self.bounds {
            clip_to_rect(self.cell(i), &bounds, &mut out);
        }
        out
    }

    /// The peaks whose cells share an edge with cell i, ascending.
    pub fn neighbours(&self, i: usize) -> &[u32] {
        &self.nb[self.nb_range(i)]
    }

    /// Where cell i's neighbours lie in the per-neighbour lists, which the paper profile's
    /// valleys and bisectors share.
    pub(crate) fn nb_range(&self, i: usize) -> std::ops::Range<usize> {
        self.nb_start[i] as usize..self.nb_start[i + 1] as usize
    }

    /// The power weight ω_i of each peak.
    pub fn powers(&self) -> &[f32] {
        &self.powers
    }

    /// True when peak i lies inside its own cell and every ray from it leaves the cell through a
    /// neighbour's edge or the wide box; then the fan search over neighbours is exact.
    pub fn peak_inside_own_cell(&self, i: usize) -> bool {
        self.peak_inside_own_cell[i]
    }

    /// True when some edge of cell i lies on the wide box.
    pub fn has_box_edge(&self, i: usize) -> bool {
        self.has_box_edge[i]
    }

    /// The wide box the cells are clipped to.
    pub fn clip_box(&self) -> Rect {
        self.clip_box.expect("built")
    }

    /// Each edge between two cells once, clipped to the pattern's bounding box, as segments.
    pub fn edges_in_bounds(&self, mut emit: impl FnMut(Vec2, Vec2)) {
        let Some(bounds) = self.bounds else { return };
        for i in 0..self.cell_count() {
            let poly = self.cell(i);
            let tags = self.cell_tags(i);
            for k in 0..poly.len() {
                if tags[k] == BOX_EDGE || (tags[k] as usize) < i {
                    continue;
                }
                let (a, b) = (poly[k].as_vec2(), poly[(k + 1) % poly.len()].as_vec2());
                if let Some((a, b)) = bounds.clip_segment(a, b) {
                    emit(a, b);
                }
            }
        }
    }

    /// Checks the diagram's invariants; used by tests.
    ///
    /// Cell areas inside the pattern's box sum to the box's area, and on a grid of sample points
    /// the peak of least power distance owns a cell that holds the point.
    pub fn sanity_check(&self) -> Result<(), String> {
        let Some(bounds) = self.bounds else {
            return Ok(());
        };
        let live = self.peaks.iter().any(|p| p.is_finite());
        if !live {
            return Ok(());
        }
        let total: f64 = (0..self.cell_count())
            .map(|i| 0.5 * twice_area(&self.cell_in_bounds(i)))
            .sum();
        let box_area = bounds.area() as f64;
        if (total - box_area).abs() > 1e-3 * box_area {
            return Err(format!("cell areas sum to {total}, the box has {box_area}"));
        }
        for i in 0..self.cell_count() {
            if twice_area(self.cell(i)) < -1e-9 {
                return Err(format!("cell {i} is not counter-clockwise"));
            }
        }
        let size = bounds.max - bounds.min;
        let tol = 1e-4 * size.length() as f64;
        for gy in 0..=24 {
            for gx in 0..=24 {
                let p = bounds.min + size * Vec2::new(gx as f32 / 24.0, gy as f32 / 24.0);
                let pw = |i: usize| (p - self.peaks[i].pos).length_squared() - self.powers[i];
                let owner = (0..self.peaks.len())
                    .filter(|&i| self.peaks[i].is_finite())
                    .min_by(|&a, &b| {
                        pw(a)
                            .partial_cmp(&pw(b))
                            .unwrap_or(std::cmp::Ordering::Equal)
                    })
                    .expect("a live peak");
                if !polygon_holds(self.cell(owner), p.as_dvec2(), tol) {
                    return Err(format!(
                        "sample {p} has least power distance to peak {owner}, whose cell does not hold it"
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn may_cut_never_refuses_a_rectangle_holding_a_cutting_peak() {
        let mut seed = 99u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut refused, mut cut) = (0, 0);
        for _ in 0..2000 {
            let s = DVec2::new(next(), next());
            let poly: Vec<DVec2> = (0..5)
                .map(|_| DVec2::new(next() - 0.5, next() - 0.5) * 0.4)
                .collect();
            let (wi, w_max) = (0.01 * next(), 0.02);
            let spare = w_max - wi;
            let lo = DVec2::new(next(), next()) * 1.5 - 0.25;
            let hi = lo + DVec2::new(next(), next()) * 0.3;
            let may = may_cut(&poly, s, spare, lo, hi);
            refused += usize::from(!may);
            for _ in 0..20 {
                let at = lo + (hi - lo) * DVec2::new(next(), next());
                let wj = w_max * next();
                let a = at - s;
                let c = a.length_squared() - wj + wi;
                if poly.iter().any(|q| 2.0 * a.dot(*q) - c > 0.0) {
                    cut += 1;
                    assert!(
                        may,
                        "a peak at {at:?} cuts the cell but its rectangle was refused"
                    );
                }
            }
        }
        // Both outcomes happen, so the test tests something.
        assert!(refused > 100 && cut > 100, "{refused} refused, {cut} cuts");
    }
}
