//! The displacement profile: how a frame's peaks and valleys, partitioned by their power
//! diagram, become the signed field m at every vertex (docs/model.md §4).
//!
//! [`Profile`] is the one interface the per-frame pipeline sees. Each profile says what power a
//! peak gets in the diagram, samples a raw frame into the values it smooths in time (the paper
//! profile: one per vertex; the smooth profile: one per node of its sampling grid, which the
//! field is linear in), reads values smoothed in time back into the per-vertex field, and lists
//! its valleys for the editor to draw.

mod paper;
mod smooth;

pub use paper::paper_displacement;

use crate::emitter::LivePeak;
use crate::free_edge::FreeEdge;
use crate::geometry::Rect;
use crate::params::{Params, ProfileKind};
use crate::power_diagram::PowerDiagram;
use crate::Peak;
use glam::Vec2;
use paper::PaperProfile;
use smooth::SmoothProfile;

/// A valley as the editor draws it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ValleyMark {
    /// Position in material space.
    pub pos: Vec2,
    /// Depth (negative for a trough), after the free-edge rule (and, for the smooth profile, its
    /// presence).
    pub height: f32,
    /// Radius.
    pub weight: f32,
}

/// How a peak's crest stretches across the wind (docs/model.md §9.8): a crest (and the valleys
/// in line with its stream) reaches `ratio` times farther along `across` than along the peak's
/// direction of travel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ridge {
    /// The unit vector across the peak's direction of travel.
    pub across: Vec2,
    /// Extent across over extent along, at least 1 (1: a round crest).
    pub ratio: f32,
}

impl Ridge {
    /// The ridge of a peak travelling along the unit vector `direction`, of its emitter's
    /// `ridge` ratio.
    pub fn new(direction: Vec2, ratio: f32) -> Ridge {
        Ridge {
            across: direction.perp(),
            ratio,
        }
    }
}

/// One of the profiles, with its per-frame state over the template's vertices.
#[derive(Clone, Debug)]
pub(crate) enum Profile {
    /// The paper's profile.
    Paper(PaperProfile),
    /// Billow's seam-free profile.
    Smooth(SmoothProfile),
}

impl Profile {
    /// The profile `params` choose, for the points `uvs` of a pattern whose bounding box is
    /// `bounds`.
    pub fn new(params: &Params, uvs: &[Vec2], bounds: Rect) -> Profile {
        match params.profile {
            ProfileKind::Paper => Profile::Paper(PaperProfile::new(uvs, bounds)),
            ProfileKind::Smooth => {
                let h = smooth::grid_spacing(&params.emitters, bounds, uvs.len());
                Profile::Smooth(SmoothProfile::new(uvs, bounds, h))
            }
        }
    }

    /// Makes the profile the one `params` choose again, if it is not already (another kind, or
    /// a sampling grid of another spacing).
    pub fn update(&mut self, params: &Params, uvs: &[Vec2], bounds: Rect) {
        let current = match (&*self, params.profile) {
            (Profile::Paper(_), ProfileKind::Paper) => true,
            (Profile::Smooth(s), ProfileKind::Smooth) => {
                s.spacing() == smooth::grid_spacing(&params.emitters, bounds, uvs.len())
            }
            _ => false,
        };
        if !current {
            *self = Profile::new(params, uvs, bounds);
        }
    }

    /// The power weight ω a peak gets in the power diagram: w² of the peak after the free-edge
    /// rule (`peak`) for the paper profile; for the smooth profile less than w² (before the
    /// rule) while the peak grows in or recedes, so that its cell does too. `stream_spacing` is
    /// the spacing th of the peak's emitter.
    pub fn power(&self, live: &LivePeak, peak: &Peak, stream_spacing: f32) -> f32 {
        match self {
            Profile::Paper(_) => peak.weight * peak.weight,
            Profile::Smooth(s) => s.power(live.weight, live.life, stream_spacing),
        }
    }

    /// How many values a raw frame is sampled into, which smoothing in time averages.
    pub fn value_count(&self) -> usize {
        self.values().len()
    }

    /// Samples the raw frame whose partition is `diagram` (`life[i]` is peak i's life, `ridges[i]`
    /// its crest's stretch, which the paper profile, drawing the paper's round crests, leaves
    /// aside) into [`Profile::values`].
    pub fn sample(
        &mut self,
        diagram: &PowerDiagram,
        uvs: &[Vec2],
        life: &[f32],
        ridges: &[Ridge],
        free_edge: &FreeEdge,
    ) {
        match self {
            Profile::Paper(p) => p.sample(diagram, uvs, free_edge),
            Profile::Smooth(s) => s.sample(diagram, life, ridges, free_edge),
        }
    }

    /// The values the last [`Profile::sample`] made.
    pub fn values(&self) -> &[f32] {
        match self {
            Profile::Paper(p) => p.values(),
            Profile::Smooth(s) => s.values(),
        }
    }

    /// Writes the per-vertex field into `field`: from `smoothed` (values smoothed in time, as
    /// many as [`Profile::value_count`]), or from the raw frame just sampled when None.
    pub fn read(&mut self, smoothed: Option<&[f32]>, field: &mut [f32]) {
        match self {
            Profile::Paper(p) => field.copy_from_slice(smoothed.unwrap_or(p.values())),
            Profile::Smooth(s) => s.read(smoothed, field),
        }
    }

    /// The last sampled frame's valleys, as the editor draws them, into `out`.
    pub fn valleys(&self, diagram: &PowerDiagram, out: &mut Vec<ValleyMark>) {
        match self {
            Profile::Paper(p) => p.valleys(diagram, out),
            Profile::Smooth(s) => s.valleys(out),
        }
    }
}
