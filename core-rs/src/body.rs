//! The avatar's body proxy: capsules in metres, y up, the avatar facing +z (the cape hangs behind
//! it, towards −z). The web app builds its mannequin from the same capsules, so what is drawn is
//! what the cape is kept out of.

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
        let ab = self.b - self.a;
        let t = if ab.length_squared() > 0.0 {
            ((p - self.a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (p - (self.a + ab * t)).length() - self.radius
    }
}

const fn cap(a: [f32; 3], b: [f32; 3], radius: f32) -> Capsule {
    Capsule {
        a: Vec3::from_array(a),
        b: Vec3::from_array(b),
        radius,
    }
}

/// A standing mannequin about 1.75 m tall.
pub const BODY: &[Capsule] = &[
    cap([0.0, 1.625, 0.01], [0.0, 1.625, 0.01], 0.105), // head
    cap([0.0, 1.44, 0.0], [0.0, 1.54, 0.0], 0.055),     // neck
    cap([-0.17, 1.39, -0.005], [0.17, 1.39, -0.005], 0.07), // shoulders
    cap([-0.085, 1.27, 0.0], [0.085, 1.27, 0.0], 0.115), // chest
    cap([0.0, 1.02, 0.0], [0.0, 1.2, 0.0], 0.12),       // waist
    cap([-0.075, 0.93, 0.0], [0.075, 0.93, 0.0], 0.115), // hips
    cap([-0.095, 0.88, 0.0], [-0.1, 0.5, 0.01], 0.075), // left thigh
    cap([0.095, 0.88, 0.0], [0.1, 0.5, 0.01], 0.075),   // right thigh
    cap([-0.1, 0.48, 0.01], [-0.1, 0.09, -0.01], 0.055), // left shin
    cap([0.1, 0.48, 0.01], [0.1, 0.09, -0.01], 0.055),  // right shin
    cap([-0.1, 0.045, -0.03], [-0.1, 0.045, 0.12], 0.045), // left foot
    cap([0.1, 0.045, -0.03], [0.1, 0.045, 0.12], 0.045), // right foot
    cap([-0.225, 1.37, 0.0], [-0.26, 1.1, 0.0], 0.05),  // left upper arm
    cap([0.225, 1.37, 0.0], [0.26, 1.1, 0.0], 0.05),    // right upper arm
    cap([-0.26, 1.08, 0.0], [-0.28, 0.83, 0.04], 0.042), // left forearm
    cap([0.26, 1.08, 0.0], [0.28, 0.83, 0.04], 0.042),  // right forearm
    cap([-0.285, 0.79, 0.05], [-0.29, 0.72, 0.06], 0.045), // left hand
    cap([0.285, 0.79, 0.05], [0.29, 0.72, 0.06], 0.045), // right hand
];

/// Signed distance from `p` to the body (negative inside).
pub fn body_distance(p: Vec3) -> f32 {
    BODY.iter()
        .map(|c| c.distance(p))
        .fold(f32::INFINITY, f32::min)
}

/// How close the cloth may come to the body proxy (metres).
pub const CLEARANCE: f32 = 0.006;
/// Over how much distance above the clearance the push-out eases in (metres).
pub const EASE: f32 = 0.012;
/// The radius of the smooth union of the capsules (metres).
const BLEND: f32 = 0.03;

/// Signed distance to the smooth union of the capsules (a polynomial smooth minimum): never
/// above [`body_distance`], so keeping this positive keeps every point outside every capsule.
pub fn smooth_body_distance(p: Vec3) -> f32 {
    let mut d = f32::INFINITY;
    for c in BODY {
        let e = c.distance(p);
        if d == f32::INFINITY {
            d = e;
        } else {
            let h = (BLEND - (d - e).abs()).max(0.0) / BLEND;
            d = d.min(e) - h * h * BLEND * 0.25;
        }
    }
    d
}

/// A C¹ max(d, CLEARANCE) that eases in over [`EASE`]: it leaves every distance above
/// CLEARANCE + EASE alone and lifts everything below to at least CLEARANCE without a crease.
fn eased_distance(d: f32) -> f32 {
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

/// Moves `p` out along the body's distance gradient so that its distance becomes the eased
/// distance: a smooth push-out, not a clamp. Points far from the body are returned unchanged.
pub fn push_out(p: Vec3) -> Vec3 {
    let target = eased_distance(smooth_body_distance(p));
    let mut q = p;
    // Two Newton steps towards the target distance: the proxy is curved, one can fall short.
    for _ in 0..2 {
        let d = smooth_body_distance(q);
        if d >= target {
            break;
        }
        let h = 1e-4;
        let grad = Vec3::new(
            smooth_body_distance(q + Vec3::X * h) - smooth_body_distance(q - Vec3::X * h),
            smooth_body_distance(q + Vec3::Y * h) - smooth_body_distance(q - Vec3::Y * h),
            smooth_body_distance(q + Vec3::Z * h) - smooth_body_distance(q - Vec3::Z * h),
        );
        let Some(n) = grad.try_normalize() else { break };
        q += n * (target - d);
    }
    q
}

/// Whether a vertex at rest distance `rest` that moved by `offset` may need pushing: the distance
/// is 1-Lipschitz, so one whose rest distance minus its offset stays above the ease is safe.
pub fn may_touch(rest: f32, offset: f32) -> bool {
    rest - offset.abs() < CLEARANCE + EASE + 1e-4
}
