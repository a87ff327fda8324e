//! The body the cape is kept out of: none, Billow's mannequin (capsules), or an avatar's own
//! triangles as a signed distance field.
//!
//! Frame: metres, y up, the avatar facing +z (glTF's convention), so the cape hangs behind it,
//! towards −z. Distances are signed: negative inside the body.
//!
//! Every body pushes the cloth out the same way: a vertex closer than [`CLEARANCE`] + [`EASE`]
//! is moved along the distance's gradient until its distance is the eased distance, a C¹
//! max(d, CLEARANCE), so the push-out has no crease (docs/model.md §14, §16).

mod fit;
mod mannequin;
mod mesh;
pub(crate) use mesh::Bvh;

pub use fit::{chest_joint, AvatarFit, CapeFit, FitBones, FitSource, Joint, SkeletonProblem};
pub use mannequin::{
    body_distance, capsules_distance, push_out, push_out_of_capsules, smooth_body_distance,
    smooth_body_distance_and_gradient, smooth_capsules_distance_and_gradient, Capsule, BLEND, BODY,
};
pub use mesh::{BodyError, MeshBody, MAX_TRIANGLES};

use glam::Vec3;
use std::sync::Arc;

/// How close the cloth may come to the body proxy (metres).
pub const CLEARANCE: f32 = 0.006;
/// Over how much distance above the clearance the push-out eases in (metres).
pub const EASE: f32 = 0.012;

/// A C¹ max(d, CLEARANCE) that eases in over [`EASE`]: it leaves every distance above
/// CLEARANCE + EASE alone and lifts everything below to at least CLEARANCE without a crease.
pub(crate) fn eased_distance(d: f32) -> f32 {
    let lo = CLEARANCE - EASE;
    let hi = CLEARANCE + EASE;
    if d >= hi {
        d
    } else if d <= lo {
        CLEARANCE
    } else {
        let u = d - lo;
        CLEARANCE + u * u / (4.0 * EASE)
    }
}

/// Moves `p` out along a body's distance gradient until its distance is the eased distance: a
/// smooth push-out, not a clamp; points at least CLEARANCE + EASE away are returned unchanged.
/// `sample` gives the body's signed distance and gradient at a point (the mannequin's smooth
/// capsule union, or an avatar's field).
#[inline]
pub(crate) fn eased_push_out(p: Vec3, sample: impl Fn(Vec3) -> (f32, Vec3)) -> Vec3 {
    let (mut d, mut gradient) = sample(p);
    let target = eased_distance(d);
    let mut q = p;
    // Two Newton iterations towards the target distance: the surface is curved, one can fall
    // short.
    for iteration in 0..2 {
        if d >= target {
            break;
        }
        let Some(n) = gradient.try_normalize() else {
            break;
        };
        q += n * (target - d);
        if iteration == 0 {
            (d, gradient) = sample(q);
        }
    }
    q
}

/// Whether a vertex at rest distance `rest` that moved by `offset` may need pushing: the distance
/// is 1-Lipschitz, so one whose rest distance minus its offset stays above the ease is safe.
pub fn may_touch(rest: f32, offset: f32) -> bool {
    rest - offset.abs() < CLEARANCE + EASE + 1e-4
}

/// What the cape is kept out of.
#[derive(Clone, Debug, Default)]
pub enum Body {
    /// Nothing: the cape moves freely.
    #[default]
    None,
    /// Billow's mannequin, the smooth union of the capsules in [`BODY`].
    Mannequin,
    /// An avatar's own surface (see [`MeshBody`]).
    Mesh(Arc<MeshBody>),
}

impl Body {
    /// Signed distance from `p` to the body in metres (negative inside; `f32::INFINITY` for
    /// [`Body::None`]). For the mannequin, the union of its capsules; for a mesh, its field (exact
    /// to the field's documented error within its band, a lower bound beyond it).
    pub fn distance(&self, p: Vec3) -> f32 {
        match self {
            Body::None => f32::INFINITY,
            Body::Mannequin => body_distance(p),
            Body::Mesh(mesh) => mesh.distance(p),
        }
    }

    /// Whether a vertex whose rest position is at [`Body::distance`] `rest` from the body and
    /// that moved by `offset` may come closer than the ease, so that [`Body::push_out`] may move
    /// it. Only those vertices query the body in a frame.
    pub fn may_touch(&self, rest: f32, offset: f32) -> bool {
        match self {
            Body::None => false,
            Body::Mannequin => may_touch(rest, offset),
            Body::Mesh(mesh) => mesh.may_touch(rest, offset),
        }
    }

    /// `p` pushed out of the body to the eased clearance (unchanged when far from it).
    pub fn push_out(&self, p: Vec3) -> Vec3 {
        match self {
            Body::None => p,
            Body::Mannequin => push_out(p),
            Body::Mesh(mesh) => mesh.push_out(p),
        }
    }

    /// True for [`Body::None`].
    pub fn is_none(&self) -> bool {
        matches!(self, Body::None)
    }
}

/// The body as the template's pins see it: where the cape lies on the avatar.
impl crate::template::AvatarDistance for Body {
    fn distance(&self, p: Vec3) -> f32 {
        Body::distance(self, p)
    }

    fn distances(&self, points: &[Vec3]) -> Vec<f32> {
        match self {
            Body::Mesh(mesh) => mesh.distances(points.iter().copied()),
            _ => points.iter().map(|&p| Body::distance(self, p)).collect(),
        }
    }

    fn distances_within(&self, points: &[Vec3], limit: f32) -> Vec<f32> {
        match self {
            Body::Mesh(mesh) => mesh.distances_within(points.iter().copied(), limit),
            _ => self.distances(points),
        }
    }
}
