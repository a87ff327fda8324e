//! The paper's profile (docs/model.md §4, with its errata reading): in each cell, fans from the
//! peak towards each neighbour, falling from the peak's height to the valley's.
//!
//! The pieces ([`paper_fan`], [`paper_free_fan`], [`exit_neighbour`]) are shared by the brute-force
//! oracle [`paper_displacement`] and the per-frame [`PaperProfile`], so that both make the same
//! floating-point decisions; the profile agrees with the oracle on every vertex (tested), only over
//! fewer candidates:
//!
//! - **Cell lookup.** A grid of bins lists the cells near each vertex, so that finding the owner
//!   costs the same whatever the number of peaks.
//! - **Fan search.** The ray from the peak leaves its cell through an edge, so only the cell's
//!   neighbours can be the exit. Where that is not guaranteed (a peak outside its own cell, or a
//!   ray that reaches the diagram's wide clip box first) the vertex falls back to all peaks.

mod bins;

use super::ValleyMark;
use crate::curves::raised_cosine;
use crate::free_edge::FreeEdge;
use crate::geometry::Rect;
use crate::power_diagram::{
    power, valley_between, valley_with_powers, Bisector, PowerDiagram, Valley,
};
use crate::Peak;
use bins::Bins;
use glam::Vec2;

/// The paper profile's per-frame state over a fixed set of points (the template's vertices).
#[derive(Clone, Debug)]
pub(crate) struct PaperProfile {
    bins: Bins,
    vertex_bin: Vec<u32>,
    /// Per neighbour of each cell (as [`PowerDiagram::nb_range`] lays them out), the valley
    /// between them after the free-edge rule, and their bisector.
    valleys: Vec<Valley>,
    bisectors: Vec<Bisector>,
    /// The raw frame's field at each point.
    field: Vec<f32>,
}

impl PaperProfile {
    /// The profile for the points `uvs`, which lie in `bounds`.
    pub fn new(uvs: &[Vec2], bounds: Rect) -> Self {
        let bins = Bins::new(bounds);
        let vertex_bin = uvs.iter().map(|&p| bins.bin_of(p) as u32).collect();
        PaperProfile {
            bins,
            vertex_bin,
            valleys: Vec::new(),
            bisectors: Vec::new(),
            field: vec![0.0; uvs.len()],
        }
    }

    /// The field m(p_v) at every point of the frame whose partition is `diagram`.
    pub fn sample(&mut self, diagram: &PowerDiagram, uvs: &[Vec2], free_edge: &FreeEdge) {
        self.build_neighbour_valleys(diagram, free_edge);
        let bounds = self.bins.bounds();
        self.bins.fill(diagram.cell_count(), |i| {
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
        let fans = Fans {
            diagram,
            valleys: &self.valleys,
            bisectors: &self.bisectors,
            free_edge,
        };
        for (v, (&p, m)) in uvs.iter().zip(self.field.iter_mut()).enumerate() {
            let bin = self.vertex_bin[v] as usize;
            let mut owner = u32::MAX;
            let mut best = f32::INFINITY;
            for &i in self.bins.items(bin) {
                let pw = (p - peaks[i as usize].pos).length_squared() - powers[i as usize];
                if owner == u32::MAX || pw < best {
                    best = pw;
                    owner = i;
                }
            }
            *m = if owner == u32::MAX {
                0.0
            } else {
                fans.value_at(owner as usize, p)
            };
        }
    }

    /// Each neighbour's valley (after the free-edge rule) and bisector.
    fn build_neighbour_valleys(&mut self, diagram: &PowerDiagram, free_edge: &FreeEdge) {
        let (peaks, powers) = (diagram.peaks(), diagram.powers());
        self.valleys.clear();
        self.bisectors.clear();
        for i in 0..diagram.cell_count() {
            let (pi, wi2) = (&peaks[i], powers[i]);
            for &j in diagram.neighbours(i) {
                let (pj, wj2) = (&peaks[j as usize], powers[j as usize]);
                let valley = valley_with_powers(pi, wi2, pj, wj2);
                self.valleys.push(free_edge.adjust_valley(valley));
                self.bisectors
                    .push(Bisector::between(pi.pos, wi2, pj.pos, wj2));
            }
        }
    }

    /// The field of the last sampled frame, per point.
    pub fn values(&self) -> &[f32] {
        &self.field
    }

    /// Each valley of the last sampled frame once: for every pair of neighbours i < j, the
    /// valley seen from i.
    pub fn valleys(&self, diagram: &PowerDiagram, out: &mut Vec<ValleyMark>) {
        out.clear();
        for i in 0..diagram.cell_count() {
            let valleys = &self.valleys[diagram.nb_range(i)];
            for (&j, v) in diagram.neighbours(i).iter().zip(valleys) {
                if j as usize > i {
                    out.push(ValleyMark {
                        pos: v.pos,
                        height: v.height,
                        weight: v.weight,
                    });
                }
            }
        }
    }
}

/// What the fan search reads of one frame.
struct Fans<'a> {
    diagram: &'a PowerDiagram,
    valleys: &'a [Valley],
    bisectors: &'a [Bisector],
    free_edge: &'a FreeEdge,
}

impl Fans<'_> {
    /// The paper profile at `p`, which lies in cell `i`.
    fn value_at(&self, i: usize, p: Vec2) -> f32 {
        let diagram = self.diagram;
        let peaks = diagram.peaks();
        let pi = &peaks[i];
        let d = p - pi.pos;
        if d == Vec2::ZERO {
            return pi.height;
        }
        if diagram.peak_inside_own_cell(i) {
            let range = diagram.nb_range(i);
            let mut exit: Option<(usize, f32)> = None;
            for (slot, bisector) in self.bisectors[range.clone()].iter().enumerate() {
                if let Some(tau) = bisector.exit_tau(d) {
                    if exit.is_none_or(|(_, t)| tau < t) {
                        exit = Some((slot, tau));
                    }
                }
            }
            let trusted = match exit {
                Some((_, tau)) => {
                    !diagram.has_box_edge(i) || tau < diagram.clip_box().ray_exit(pi.pos, d)
                }
                None => false,
            };
            if let (true, Some((slot, _))) = (trusted, exit) {
                let j = diagram.neighbours(i)[slot] as usize;
                let valley = &self.valleys[range][slot];
                return paper_fan(pi, peaks[j].pos, valley, d);
            }
        }
        // The fan search over every peak, as in the oracle, with the free-edge rule's valley.
        match exit_neighbour(peaks, i, d) {
            Some(j) => {
                let valley = self.free_edge.adjust_valley(valley_between(pi, &peaks[j]));
                paper_fan(pi, peaks[j].pos, &valley, d)
            }
            None => paper_free_fan(pi, d),
        }
    }
}

/// The paper profile m(p) by its definition (docs/model.md §3–§4), by brute force over all
/// peaks: the oracle the per-frame profile is tested against.
///
/// No pinning, no free-edge rule, and the unclipped plane. Peaks with a non-finite field are
/// ignored; with no peaks the offset is 0. Ties go to the peak listed first.
///
/// ```
/// use billow_core::{paper_displacement, Peak};
/// use glam::Vec2;
///
/// let peaks = [
///     Peak { pos: Vec2::new(0.0, 0.0), height: 0.05, weight: 0.3 },
///     Peak { pos: Vec2::new(0.4, 0.0), height: 0.03, weight: 0.3 },
/// ];
/// // The peak's height at the peak; the valley's, −(h_i + h_j)/2, at the valley.
/// assert_eq!(paper_displacement(&peaks, Vec2::new(0.0, 0.0)), 0.05);
/// assert!((paper_displacement(&peaks, Vec2::new(0.2, 0.0)) + 0.04).abs() < 1e-6);
/// ```
pub fn paper_displacement(peaks: &[Peak], p: Vec2) -> f32 {
    let mut owner: Option<usize> = None;
    let mut best = f32::INFINITY;
    for (i, peak) in peaks.iter().enumerate() {
        if !peak.is_finite() {
            continue;
        }
        let pw = power(peak, p);
        if owner.is_none() || pw < best {
            best = pw;
            owner = Some(i);
        }
    }
    let Some(i) = owner else { return 0.0 };
    let pi = &peaks[i];
    let d = p - pi.pos;
    if d == Vec2::ZERO {
        return pi.height;
    }
    match exit_neighbour(peaks, i, d) {
        Some(j) => {
            let valley = valley_between(pi, &peaks[j]);
            paper_fan(pi, peaks[j].pos, &valley, d)
        }
        None => paper_free_fan(pi, d),
    }
}

/// The peak across the edge through which the ray from peak i along `d` leaves its cell (the
/// smallest τ_j of docs/model.md §4 over every other finite peak; ties go to the one listed first),
/// or None for a free fan.
fn exit_neighbour(peaks: &[Peak], i: usize, d: Vec2) -> Option<usize> {
    let pi = &peaks[i];
    let mut exit: Option<(usize, f32)> = None;
    for (j, pj) in peaks.iter().enumerate() {
        if j == i || !pj.is_finite() {
            continue;
        }
        if let Some(tau) = Bisector::of(pi, pj).exit_tau(d) {
            if exit.is_none_or(|(_, t)| tau < t) {
                exit = Some((j, tau));
            }
        }
    }
    exit.map(|(j, _)| j)
}

/// The paper profile in the fan of cell i whose edge faces peak j (docs/model.md §4, errata
/// reading): m = u_b + f(u_t − u_b, D, x).
#[inline]
fn paper_fan(pi: &Peak, pj_pos: Vec2, valley: &Valley, d: Vec2) -> f32 {
    let a = pj_pos - pi.pos;
    let len = a.length();
    let axis = a / len;
    // l: distance from the axis; x: distance along it. x = axis·d equals docs/model.md's
    // sqrt(|p − s_i|² − l²) in a fan (where the ray heads towards j, so axis·d > 0).
    let l = axis.perp_dot(d).abs();
    let x = axis.dot(d).max(0.0);
    let reach = valley.t.abs() * len;
    let u_t = raised_cosine(pi.height, pi.weight, l);
    let u_b = raised_cosine(valley.height, valley.weight, l);
    u_b + raised_cosine(u_t - u_b, reach, x)
}

/// The paper profile where the ray from the peak meets no neighbour (a "free fan", docs/model.md
/// §4).
///
/// Our rule: the peak's own crest, falling radially over its weight, m = f(h_i, w_i, |p − s_i|). It
/// is what a bounded fan gives along a direction perpendicular to its axis (x = 0, l = |d|), the
/// direction in which free fans border bounded ones in a strip of collinear peaks.
#[inline]
fn paper_free_fan(pi: &Peak, d: Vec2) -> f32 {
    raised_cosine(pi.height, pi.weight, d.length())
}
