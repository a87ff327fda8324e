//! Billow's seam-free profile, the default (beyond the paper: no seams, no popping).
//!
//! The paper's look, kept: the peak's height at the peak, the valley's at the valley, the weight
//! as the crest's radius, the power diagram as the partition. With d_i = p − s_i,
//!
//! m(p) = V(p) + Σ_i a_i(p) (C_i(p) − V(p)) / N(Σ_i a_i(p)),  a_i = κ_i · life_i · S(ρ_i(p))
//!
//! - **Covers.** A peak k *covers* a point (a valley, another peak) by how far inside its cell
//!   the point lies: the cover leaves smoothstep(lead / scale) of it, where lead is the
//!   power-distance margin π_k − π_own by which the point stays out of k's cell — and a peak
//!   covers only as much as it has lived, so a newborn takes nothing away at once:
//!   cover = s + (1 − life_k)(1 − s). Covers multiply (a smooth min), so nothing kinks when two
//!   covering peaks take turns.
//! - **V**, the valley field: each valley b between neighbouring cells (and, while a cell grows
//!   in or recedes, between its neighbours, whose valley it has not yet taken over) is a
//!   raised-cosine dip of radius w_b, V = Σ h_b φ_b / N(Σ φ_b), φ_b = λ_b cos²(π|p − b| / 2w_b).
//!   Its presence λ_b is its peaks' lives times the covers of every other peak (scale w_b²), so
//!   nothing appears or vanishes when the diagram's topology changes.
//! - **C_i**, the crest: h_i cos²(π|d_i| / 2w_i) within the weight.
//! - **ρ_i**, how far towards the cell's edge p is: the 8-norm of the edge gauges
//!   life_j c_j (n_j·d_i)/δ_j (1 on the bisector with peak j, at distance δ_j) and of
//!   |d_i|/(1.25 w_i). It is at least 1 across every bisector of a living neighbour and beyond
//!   the crest's disk, and smooth elsewhere; a newborn's bisector enters it with the newborn's
//!   life, a bisector that closes in on the peak itself fades out (c_j, the cover's smoothstep),
//!   so crests are never cut to nothing and let go, and the disk makes crests indifferent to
//!   faraway edges.
//! - **S(ρ)** = cos²(πρ/2), 1 at the peak falling to 0 with zero slope at ρ = 1: the paper's
//!   raised cosine from the peak's height to the valley's.
//! - **κ_i**, the crest's visibility: the covers of every other peak over the peak itself (scale
//!   w_i²/2). A peak that a heavier neighbour overtakes fades instead of jumping; the lead
//!   changes slowly even when two peaks pass close, where the distance to their bisector would
//!   run off.
//! - **N**, a C¹ max(1, ·): where crests or dips overlap they average instead of adding, so
//!   |m| never exceeds the largest height.
//!
//! Every piece is C¹ in space, and each depends continuously on the peaks, so the field is C¹
//! and moves smoothly in time. The partition uses power weights ω = w² − th²·(1 − life)² (with
//! the weight before the free-edge rule): a newborn's cell starts upwind of it and grows in, and
//! a dying peak's recedes.
//!
//! The field is sampled on a fixed grid ([`grid`]) and read back per vertex; the model's pieces
//! live in [`field`].

mod field;
mod grid;

pub(crate) use grid::grid_spacing;

use super::{Ridge, ValleyMark};
use crate::free_edge::FreeEdge;
use crate::geometry::Rect;
use crate::power_diagram::PowerDiagram;
use field::Field;
use glam::Vec2;
use grid::{Grid, Stencil};

/// The power weight of a peak in the smooth profile's partition: w² at full life, below it at
/// birth and death, so that cells grow in and recede: ω = w² − th²·(1 − life)². At life 0 the
/// bisector with the previous peak of the stream lies at the newborn.
fn birth_power(weight: f32, life: f32, spacing: f32) -> f32 {
    let fade = 1.0 - life;
    weight * weight - spacing * spacing * fade * fade
}

/// The smooth profile's per-frame state over a fixed set of points (the template's vertices):
/// the field's crests and dips, the grid it is sampled on, and where each point reads the grid.
#[derive(Clone, Debug)]
pub(crate) struct SmoothProfile {
    field: Field,
    grid: Grid,
    stencils: Vec<Stencil>,
}

impl SmoothProfile {
    /// The profile for the points `uvs`, which lie in `bounds`, sampled at grid spacing `h`.
    pub fn new(uvs: &[Vec2], bounds: Rect, h: f32) -> Self {
        let mut grid = Grid::new(bounds, h);
        let stencils = grid.stencils(uvs);
        SmoothProfile {
            field: Field::default(),
            grid,
            stencils,
        }
    }

    /// The grid's spacing.
    pub fn spacing(&self) -> f32 {
        self.grid.spacing()
    }

    /// The power weight of a peak whose weight before the free-edge rule is `weight` (the rule
    /// widens crests near the edges but should not hand them their neighbours' territory).
    pub fn power(&self, weight: f32, life: f32, stream_spacing: f32) -> f32 {
        birth_power(weight, life, stream_spacing)
    }

    /// Samples the frame whose partition is `diagram` at the grid's nodes; `life[i]` is peak
    /// i's life and `ridges[i]` its crest's stretch. The smooth profile needs no owner cell:
    /// points read the grid.
    pub fn sample(
        &mut self,
        diagram: &PowerDiagram,
        life: &[f32],
        ridges: &[Ridge],
        free_edge: &FreeEdge,
    ) {
        self.field
            .sample(diagram, life, ridges, free_edge, &mut self.grid);
    }

    /// The grid's node values, as the last frame sampled them.
    pub fn values(&self) -> &[f32] {
        self.grid.values()
    }

    /// The field at every point from the node values `smoothed` (smoothed in time), or from the
    /// values just sampled.
    pub fn read(&mut self, smoothed: Option<&[f32]>, out: &mut [f32]) {
        if let Some(values) = smoothed {
            self.grid.values_mut().copy_from_slice(values);
        }
        self.grid.fit();
        for (s, m) in self.stencils.iter().zip(out.iter_mut()) {
            *m = self.grid.value_by(s);
        }
    }

    /// The valleys of the last sampled frame.
    pub fn valleys(&self, out: &mut Vec<ValleyMark>) {
        out.clear();
        out.extend(self.field.valleys());
    }
}
