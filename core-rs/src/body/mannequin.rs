//! The mannequin: capsules in metres, y up, the avatar facing +z (the cape hangs behind it,
//! towards −z). The web app builds its mannequin from the same capsules, so what is drawn is what
//! the cape is kept out of.

use super::eased_push_out;
use glam::Vec3;

/// A capsule: the points within `radius` of the segment from `a` to `b` (a sphere when a = b).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capsule {
    /// One end of the axis.
    pub a: Vec3,
    /// The other end.
    pub b: Vec3,
    /// Radius.
    pub radius: f32,
}

impl Capsule {
    /// Signed distance from `p` to the capsule's surface (negative inside).
    pub fn distance(&self, p: Vec3) -> f32 {
        self.distance_and_gradient(p).0
    }

    /// Whether `p` is closer than `reach` to the capsule's surface (its signed distance below
    /// `reach`), without a square root.
    #[inline]
    pub fn within(&self, p: Vec3, reach: f32) -> bool {
        let ab = self.b - self.a;
        let length = ab.length_squared();
        let t = if length > 0.0 {
            ((p - self.a).dot(ab) / length).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let r = self.radius + reach;
        r > 0.0 && (p - (self.a + ab * t)).length_squared() < r * r
    }

    /// The signed distance and its gradient: the unit vector from the axis's closest point to
    /// `p` (zero on the axis itself, where the distance has none).
    pub fn distance_and_gradient(&self, p: Vec3) -> (f32, Vec3) {
        let ab = self.b - self.a;
        let t = if ab.length_squared() > 0.0 {
            ((p - self.a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let r = p - (self.a + ab * t);
        let len = r.length();
        let gradient = if len > 0.0 { r / len } else { Vec3::ZERO };
        (len - self.radius, gradient)
    }
}

const fn cap(a: [f32; 3], b: [f32; 3], radius: f32) -> Capsule {
    Capsule {
        a: Vec3::from_array(a),
        b: Vec3::from_array(b),
        radius,
    }
}

/// A standing mannequin about 1.75 m tall. Left and right are the avatar's own (glTF's and
/// VRM's convention: facing +z, its left is +x).
pub const BODY: &[Capsule] = &[
    cap([0.0, 1.625, 0.01], [0.0, 1.625, 0.01], 0.105), // head
    cap([0.0, 1.44, 0.0], [0.0, 1.54, 0.0], 0.055),     // neck
    cap([-0.17, 1.39, -0.005], [0.17, 1.39, -0.005], 0.07), // shoulders
    cap([-0.085, 1.27, 0.0], [0.085, 1.27, 0.0], 0.115), // chest
    cap([0.0, 1.02, 0.0], [0.0, 1.2, 0.0], 0.12),       // waist
    cap([-0.075, 0.93, 0.0], [0.075, 0.93, 0.0], 0.115), // hips
    cap([-0.095, 0.88, 0.0], [-0.1, 0.5, 0.01], 0.075), // right thigh
    cap([0.095, 0.88, 0.0], [0.1, 0.5, 0.01], 0.075),   // left thigh
    cap([-0.1, 0.48, 0.01], [-0.1, 0.09, -0.01], 0.055), // right shin
    cap([0.1, 0.48, 0.01], [0.1, 0.09, -0.01], 0.055),  // left shin
    cap([-0.1, 0.045, -0.03], [-0.1, 0.045, 0.12], 0.045), // right foot
    cap([0.1, 0.045, -0.03], [0.1, 0.045, 0.12], 0.045), // left foot
    cap([-0.225, 1.37, 0.0], [-0.26, 1.1, 0.0], 0.05),  // right upper arm
    cap([0.225, 1.37, 0.0], [0.26, 1.1, 0.0], 0.05),    // left upper arm
    cap([-0.26, 1.08, 0.0], [-0.28, 0.83, 0.04], 0.042), // right forearm
    cap([0.26, 1.08, 0.0], [0.28, 0.83, 0.04], 0.042),  // left forearm
    cap([-0.285, 0.79, 0.05], [-0.29, 0.72, 0.06], 0.045), // right hand
    cap([0.285, 0.79, 0.05], [0.29, 0.72, 0.06], 0.045), // left hand
];

/// Signed distance from `p` to the body (negative inside): [`capsules_distance`] over [`BODY`].
pub fn body_distance(p: Vec3) -> f32 {
    capsules_distance(BODY, p)
}

/// Signed distance from `p` to the union of `capsules` (negative inside; infinite for none):
/// the distance of the standing mannequin ([`BODY`]) and of a posed one alike.
pub fn capsules_distance(capsules: &[Capsule], p: Vec3) -> f32 {
    capsules
        .iter()
        .map(|c| c.distance(p))
        .fold(f32::INFINITY, f32::min)
}

/// The radius of the smooth union of the capsules (metres).
pub const BLEND: f32 = 0.03;

/// Signed distance to the smooth union of the capsules (a polynomial smooth minimum): never
/// above [`body_distance`], so keeping this positive keeps every point outside every capsule.
pub fn smooth_body_distance(p: Vec3) -> f32 {
    smooth_capsules_distance_and_gradient(BODY, p).0
}

/// [`smooth_body_distance`] and its gradient: [`smooth_capsules_distance_and_gradient`] over
/// [`BODY`].
pub fn smooth_body_distance_and_gradient(p: Vec3) -> (f32, Vec3) {
    smooth_capsules_distance_and_gradient(BODY, p)
}

/// Signed distance to the smooth union of `capsules` and its gradient, in one pass over them
/// (docs/model.md §14). Each smooth minimum min(d, e) − h²·BLEND/4, h = max(BLEND − |d − e|,
/// 0)/BLEND, has the gradient (1 − h/2)∇(the smaller) + (h/2)∇(the larger): the gradients blend
/// as the distances do. No capsules: an infinite distance and a zero gradient.
pub fn smooth_capsules_distance_and_gradient(capsules: &[Capsule], p: Vec3) -> (f32, Vec3) {
    let mut d = f32::INFINITY;
    let mut gradient = Vec3::ZERO;
    for c in capsules {
        let (e, ge) = c.distance_and_gradient(p);
        if d == f32::INFINITY {
            (d, gradient) = (e, ge);
        } else {
            let h = (BLEND - (d - e).abs()).max(0.0) / BLEND;
            let (near, far) = if e < d {
                (ge, gradient)
            } else {
                (gradient, ge)
            };
            gradient = near * (1.0 - 0.5 * h) + far * (0.5 * h);
            d = d.min(e) - h * h * BLEND * 0.25;
        }
    }
    (d, gradient)
}

/// Moves `p` out along the body's distance gradient so that its distance becomes the eased
/// distance: a smooth push-out, not a clamp. Points far from the body are returned unchanged.
/// [`push_out_of_capsules`] over [`BODY`].
pub fn push_out(p: Vec3) -> Vec3 {
    push_out_of_capsules(BODY, p)
}

/// Moves `p` out of the smooth union of `capsules` to the eased distance (docs/model.md §14):
/// the push-out of the standing mannequin and of a posed one alike.
pub fn push_out_of_capsules(capsules: &[Capsule], p: Vec3) -> Vec3 {
    eased_push_out(p, |q| smooth_capsules_distance_and_gradient(capsules, q))
}

#[cfg(test)]
mod tests {
    use super::super::{eased_distance, CLEARANCE, EASE};
    use super::*;

    /// Points in a box around the torso and the shoulders, from a fixed lattice.
    fn points_near_the_body() -> impl Iterator<Item = Vec3> {
        (0..9).flat_map(|i| {
            (0..9).flat_map(move |j| {
                (0..9).map(move |k| {
                    Vec3::new(
                        -0.35 + 0.7 * i as f32 / 8.0,
                        0.85 + 0.75 * j as f32 / 8.0,
                        -0.25 + 0.4 * k as f32 / 8.0,
                    )
                })
            })
        })
    }

    #[test]
    fn the_gradient_is_the_derivative_of_the_distance() {
        let h = 1e-3;
        let mut checked = 0;
        for p in points_near_the_body() {
            let (d, g) = smooth_body_distance_and_gradient(p);
            assert_eq!(d, smooth_body_distance(p));
            let fd = Vec3::new(
                smooth_body_distance(p + Vec3::X * h) - smooth_body_distance(p - Vec3::X * h),
                smooth_body_distance(p + Vec3::Y * h) - smooth_body_distance(p - Vec3::Y * h),
                smooth_body_distance(p + Vec3::Z * h) - smooth_body_distance(p - Vec3::Z * h),
            ) / (2.0 * h);
            // Central differences are exact to O(h²/κ) where the distance is smooth; a lattice
            // point next to a kink of a capsule's distance (its axis) may differ.
            if (g - fd).length() > 1e-2 {
                assert!(
                    BODY.iter().any(|c| c.distance(p) + c.radius < 2.0 * h),
                    "{p}: gradient {g}, central difference {fd}"
                );
            } else {
                checked += 1;
            }
            // The blended gradient is a convex combination of unit vectors.
            assert!(g.length() <= 1.0 + 1e-5);
        }
        assert!(checked > 700, "{checked}");
    }

    #[test]
    fn push_out_moves_shallow_points_outside_and_leaves_far_ones_alone() {
        for p in points_near_the_body() {
            let d = smooth_body_distance(p);
            let q = push_out(p);
            if d >= CLEARANCE + EASE {
                assert_eq!(q, p);
            } else if d > -0.01 {
                // A point in the ease or up to a centimetre inside (a cloth vertex comes no
                // deeper in a frame) ends outside the body, and no farther out than its eased
                // distance (within what two Newton iterations leave on the curved proxy). Deeper
                // points are not promised anything: the smooth union's gradient may lead astray.
                let after = smooth_body_distance(q);
                assert!(after > 0.0 && after > d, "{p}: {d} -> {after}");
                assert!(after <= eased_distance(d) + 1e-3, "{p}: {d} -> {after}");
            }
        }
    }
}
