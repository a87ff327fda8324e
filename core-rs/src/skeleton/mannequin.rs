//! The mannequin's rig: a [`Skeleton`] whose joints lie where the capsules of
//! [`BODY`](crate::body::BODY) meet, each capsule bound rigidly to one joint, a built-in walk
//! [`Clip`], and a [`Skin`] for the default cape (docs/model.md §14, §20).
//!
//! With it the default scene has a moving character without an import: pose the skeleton with
//! [`Pose::set`], move the capsules with [`pose_body`] (the cape is kept out of the posed body by
//! the same [`push_out_of_capsules`](crate::body::push_out_of_capsules) the standing mannequin
//! uses), and skin the cape with [`cape_skin`].
//!
//! Frame: metres, y up, the mannequin facing +z; left and right are its own (its left is +x),
//! as in glTF and VRM. Joint names are VRM's humanoid bone names, which the avatar fit
//! recognises (docs/model.md §16).

use super::{
    ChannelInput, Clip, Interpolation, Path, Pose, Skeleton, SkeletonError, SkeletonInput, Skin,
    INFLUENCES, MAX_VERTICES,
};
use crate::body::{Capsule, BODY};
use glam::{DQuat, DVec3, DVec4, Vec3};
use std::f64::consts::TAU;

/// The hips, the root.
pub const HIPS: usize = 0;
/// The spine, carrying the waist.
pub const SPINE: usize = 1;
/// The chest, carrying the chest and the shoulders' capsules.
pub const CHEST: usize = 2;
/// The neck.
pub const NECK: usize = 3;
/// The head.
pub const HEAD: usize = 4;
/// The left clavicle (no capsule of its own: it carries the arm).
pub const LEFT_SHOULDER: usize = 5;
/// The left upper arm.
pub const LEFT_UPPER_ARM: usize = 6;
/// The left forearm.
pub const LEFT_LOWER_ARM: usize = 7;
/// The left hand.
pub const LEFT_HAND: usize = 8;
/// The right clavicle.
pub const RIGHT_SHOULDER: usize = 9;
/// The right upper arm.
pub const RIGHT_UPPER_ARM: usize = 10;
/// The right forearm.
pub const RIGHT_LOWER_ARM: usize = 11;
/// The right hand.
pub const RIGHT_HAND: usize = 12;
/// The left thigh.
pub const LEFT_UPPER_LEG: usize = 13;
/// The left shin.
pub const LEFT_LOWER_LEG: usize = 14;
/// The left foot.
pub const LEFT_FOOT: usize = 15;
/// The right thigh.
pub const RIGHT_UPPER_LEG: usize = 16;
/// The right shin.
pub const RIGHT_LOWER_LEG: usize = 17;
/// The right foot.
pub const RIGHT_FOOT: usize = 18;
/// How many joints the mannequin's skeleton has.
pub const JOINT_COUNT: usize = 19;

/// The joints of the arms and legs: a cape bound to the mannequin never follows these.
pub const LIMBS: [usize; 14] = [
    LEFT_SHOULDER,
    LEFT_UPPER_ARM,
    LEFT_LOWER_ARM,
    LEFT_HAND,
    RIGHT_SHOULDER,
    RIGHT_UPPER_ARM,
    RIGHT_LOWER_ARM,
    RIGHT_HAND,
    LEFT_UPPER_LEG,
    LEFT_LOWER_LEG,
    LEFT_FOOT,
    RIGHT_UPPER_LEG,
    RIGHT_LOWER_LEG,
    RIGHT_FOOT,
];

/// Each joint's name, parent and position at rest (in the mannequin's space). A joint lies where
/// its capsule's axis meets its parent's: at the upper end of the bone's capsule, or midway
/// across the small gap the capsules leave at a knee, an elbow and a wrist. The hips lie at the
/// hips capsule's centre, the clavicles on the shoulders' axis beside the neck.
const JOINTS: [(&str, Option<usize>, [f32; 3]); JOINT_COUNT] = [
    ("hips", None, [0.0, 0.93, 0.0]),
    ("spine", Some(HIPS), [0.0, 1.02, 0.0]),
    ("chest", Some(SPINE), [0.0, 1.2, 0.0]),
    ("neck", Some(CHEST), [0.0, 1.44, 0.0]),
    ("head", Some(NECK), [0.0, 1.54, 0.0]),
    ("leftShoulder", Some(CHEST), [0.06, 1.39, -0.005]),
    ("leftUpperArm", Some(LEFT_SHOULDER), [0.225, 1.37, 0.0]),
    ("leftLowerArm", Some(LEFT_UPPER_ARM), [0.26, 1.09, 0.0]),
    ("leftHand", Some(LEFT_LOWER_ARM), [0.2825, 0.81, 0.045]),
    ("rightShoulder", Some(CHEST), [-0.06, 1.39, -0.005]),
    ("rightUpperArm", Some(RIGHT_SHOULDER), [-0.225, 1.37, 0.0]),
    ("rightLowerArm", Some(RIGHT_UPPER_ARM), [-0.26, 1.09, 0.0]),
    ("rightHand", Some(RIGHT_LOWER_ARM), [-0.2825, 0.81, 0.045]),
    ("leftUpperLeg", Some(HIPS), [0.095, 0.88, 0.0]),
    ("leftLowerLeg", Some(LEFT_UPPER_LEG), [0.1, 0.49, 0.01]),
    ("leftFoot", Some(LEFT_LOWER_LEG), [0.1, 0.09, -0.01]),
    ("rightUpperLeg", Some(HIPS), [-0.095, 0.88, 0.0]),
    ("rightLowerLeg", Some(RIGHT_UPPER_LEG), [-0.1, 0.49, 0.01]),
    ("rightFoot", Some(RIGHT_LOWER_LEG), [-0.1, 0.09, -0.01]),
];

/// The joint each capsule of [`BODY`] is bound to, in `BODY`'s order: the bone it lies along;
/// the shoulders' and the chest's capsules on the chest, the waist on the spine.
pub const CAPSULE_JOINTS: [usize; 18] = [
    HEAD,
    NECK,
    CHEST, // shoulders
    CHEST,
    SPINE, // waist
    HIPS,
    RIGHT_UPPER_LEG,
    LEFT_UPPER_LEG,
    RIGHT_LOWER_LEG,
    LEFT_LOWER_LEG,
    RIGHT_FOOT,
    LEFT_FOOT,
    RIGHT_UPPER_ARM,
    LEFT_UPPER_ARM,
    RIGHT_LOWER_ARM,
    LEFT_LOWER_ARM,
    RIGHT_HAND,
    LEFT_HAND,
];

/// The mannequin's skeleton: hips (the root) → spine → chest → neck → head; chest → shoulder →
/// upper arm → lower arm → hand on each side; hips → upper leg → lower leg → foot on each side.
/// Rest rotations are the identity and the inverse bind matrices the inverse rest globals, so the
/// rest pose's skinning matrices are the identity (within f32 rounding) and the posed body at
/// rest is [`BODY`].
pub fn skeleton() -> Skeleton {
    let names: Vec<String> = JOINTS.iter().map(|j| j.0.to_string()).collect();
    let parents: Vec<i32> = JOINTS
        .iter()
        .map(|j| j.1.map_or(-1, |p| p as i32))
        .collect();
    let translations: Vec<f32> = JOINTS
        .iter()
        .flat_map(|&(_, parent, at)| {
            let base = parent.map_or([0.0; 3], |p| JOINTS[p].2);
            [at[0] - base[0], at[1] - base[1], at[2] - base[2]]
        })
        .collect();
    let rotations: Vec<f32> = (0..JOINT_COUNT)
        .flat_map(|_| [0.0, 0.0, 0.0, 1.0])
        .collect();
    let scales = vec![1.0f32; 3 * JOINT_COUNT];
    let mut input = SkeletonInput {
        names: &names,
        parents: &parents,
        translations: &translations,
        rotations: &rotations,
        scales: &scales,
        inverse_binds: &[],
    };
    let unbound = Skeleton::new(&input).expect("the mannequin's joints form a skeleton");
    let inverse_binds: Vec<f32> = Pose::rest(&unbound)
        .globals()
        .iter()
        .flat_map(|g| g.inverse().to_cols_array().map(|x| x as f32))
        .collect();
    input.inverse_binds = &inverse_binds;
    Skeleton::new(&input).expect("the mannequin's inverse bind matrices are affine")
}

/// Writes [`BODY`]'s capsules at `pose` (a pose of [`skeleton`]) into `out`: each capsule's ends
/// moved by its joint's skinning matrix ([`CAPSULE_JOINTS`]), its radius kept. A rigid motion
/// for the clips here, which neither scale nor shear. Allocates nothing.
///
/// `out` must have one capsule per capsule of [`BODY`].
pub fn pose_body(pose: &Pose, out: &mut [Capsule]) -> Result<(), SkeletonError> {
    if out.len() != BODY.len() {
        return Err(SkeletonError::LengthMismatch {
            what: "posed capsules",
            len: out.len(),
            expected: BODY.len(),
        });
    }
    let skinning = pose.skinning();
    if skinning.len() < JOINT_COUNT {
        return Err(SkeletonError::PoseTooSmall {
            needs: JOINT_COUNT,
            has: skinning.len(),
        });
    }
    for ((posed, rest), &joint) in out.iter_mut().zip(BODY).zip(&CAPSULE_JOINTS) {
        let m = skinning[joint];
        *posed = Capsule {
            a: m.transform_point3(rest.a),
            b: m.transform_point3(rest.b),
            radius: rest.radius,
        };
    }
    Ok(())
}

/// A clip the mannequin comes with.
#[derive(Clone, Debug)]
pub struct BuiltInClip {
    /// The clip's name, as a user picks it.
    pub name: &'static str,
    /// The clip, over [`skeleton`]'s joints; it loops.
    pub clip: Clip,
    /// The velocity the movement stands for (metres per second, in the mannequin's space): the
    /// clip plays in place, and a character playing it travels at this velocity (the motion's
    /// apparent wind comes from it).
    pub travel: Vec3,
}

/// The name of the built-in walk.
pub const WALK: &str = "Walk";
/// The names of the mannequin's built-in clips, in [`clips`]'s order.
pub const CLIP_NAMES: [&str; 1] = [WALK];
/// The walk's duration: one cycle, a step of each leg (seconds).
pub const WALK_CYCLE: f32 = 1.0;
/// The walk's travel velocity: 1.3 m/s forward (+z). With thighs swinging ±25° from hip joints
/// 0.79 m above the ankles, a step is about 2 · 0.79 m · sin 25° ≈ 0.67 m, two steps a cycle:
/// about 1.3 m a second.
pub const WALK_TRAVEL: Vec3 = Vec3::new(0.0, 0.0, 1.3);

/// Keys per walk cycle (CUBICSPLINE, every 1/8 s, plus the last, equal to the first).
const WALK_KEYS: usize = 8;
/// The joints the walk turns (the hips are also moved).
const WALK_TURNS: [usize; 13] = [
    HIPS,
    CHEST,
    NECK,
    LEFT_UPPER_LEG,
    LEFT_LOWER_LEG,
    LEFT_FOOT,
    RIGHT_UPPER_LEG,
    RIGHT_LOWER_LEG,
    RIGHT_FOOT,
    LEFT_UPPER_ARM,
    LEFT_LOWER_ARM,
    RIGHT_UPPER_ARM,
    RIGHT_LOWER_ARM,
];

/// The mannequin's built-in clips, over [`skeleton`]'s joints: the walk ([`walk`]).
pub fn clips() -> Vec<BuiltInClip> {
    vec![BuiltInClip {
        name: WALK,
        clip: walk(),
        travel: WALK_TRAVEL,
    }]
}

/// The built-in walk: a [`WALK_CYCLE`]-second loop in place (root motion is [`WALK_TRAVEL`]),
/// the left foot forward at 0 and the right at half the cycle. With φ = 2π t / cycle:
///
/// - hips: bob −2 cm · cos 2φ (lowest when both feet are down), sway 1.2 cm · sin φ towards the
///   standing leg, yaw −5° · cos φ (the forward leg's side forward), roll 3° · sin φ (the swinging
///   leg's side drops);
/// - upper legs: ∓25° · cos φ about x (left forward at 0); lower legs bend 5° + 50° · ((1 ∓ sin
///   φ)/2)², most in mid-swing; feet −½ (upper + lower leg), near level;
/// - upper arms: ±18° · cos φ about x, opposite to the legs; lower arms bent 15° ± 10° · cos φ,
///   more when the arm is forward;
/// - chest: yaw 9° · cos φ and roll −3° · sin φ against the hips (the shoulders turn against the
///   pelvis); neck yaw −4° · cos φ, so the head looks ahead.
///
/// Rotations and the hips' translation are CUBICSPLINE keys every 1/8 s with the motion's
/// derivatives as tangents; the last key (at the cycle's end) is the first one's copy, so the
/// clip loops exactly (docs/model.md §20).
pub fn walk() -> Clip {
    let skeleton = skeleton();
    let times: Vec<f32> = (0..=WALK_KEYS)
        .map(|k| WALK_CYCLE * k as f32 / WALK_KEYS as f32)
        .collect();
    let hips_rest = skeleton.rest()[HIPS].translation;
    let translation = cubic_keys(Path::Translation, |t| {
        (hips_rest + walk_translation(t)).extend(0.0)
    });
    let rotations: Vec<Vec<f32>> = WALK_TURNS
        .iter()
        .map(|&j| cubic_keys(Path::Rotation, |t| DVec4::from(walk_rotation(j, t))))
        .collect();
    let mut channels = vec![ChannelInput {
        joint: HIPS,
        path: Path::Translation,
        interpolation: Interpolation::CubicSpline,
        times: &times,
        values: &translation,
    }];
    for (&joint, values) in WALK_TURNS.iter().zip(&rotations) {
        channels.push(ChannelInput {
            joint,
            path: Path::Rotation,
            interpolation: Interpolation::CubicSpline,
            times: &times,
            values,
        });
    }
    Clip::new(&skeleton, &channels, true).expect("the walk's keys are a clip of the mannequin")
}

/// CUBICSPLINE keys (in-tangent, value, out-tangent; `path`'s components each) of the motion `f`
/// of the cycle's phase t ∈ [0, 1): values at every 1/[`WALK_KEYS`], tangents its derivative per
/// second by central differences, and a last key copying the first.
fn cubic_keys(path: Path, f: impl Fn(f64) -> DVec4) -> Vec<f32> {
    let size = path.components();
    // Central differences of smooth periodic motions: the error is O(h²), far below f32's.
    let h = 1e-4;
    let mut out = Vec::with_capacity((WALK_KEYS + 1) * 3 * size);
    for k in 0..=WALK_KEYS {
        let t = (k % WALK_KEYS) as f64 / WALK_KEYS as f64;
        let value = f(t);
        let tangent = (f(t + h) - f(t - h)) / (2.0 * h) / WALK_CYCLE as f64;
        for v in [tangent, value, tangent] {
            out.extend(v.to_array()[..size].iter().map(|&x| x as f32));
        }
    }
    out
}

/// The hips' offset from rest at phase t of the walk (metres): the bob and the sway.
fn walk_translation(t: f64) -> DVec3 {
    let phi = TAU * t;
    DVec3::new(0.012 * phi.sin(), -0.02 * (2.0 * phi).cos(), 0.0)
}

/// Joint `joint`'s local rotation at phase t of the walk (see [`walk`]); identity for joints the
/// walk does not turn.
fn walk_rotation(joint: usize, t: f64) -> DQuat {
    let phi = TAU * t;
    let (s, c) = phi.sin_cos();
    let deg = |a: f64| a.to_radians();
    let pitch = |a: f64| DQuat::from_rotation_x(deg(a));
    let yaw_roll =
        |yaw: f64, roll: f64| DQuat::from_rotation_y(deg(yaw)) * DQuat::from_rotation_z(deg(roll));
    // Each leg's swing (negative about x is forward) and knee bend (positive is back), the right
    // leg half a cycle behind the left.
    let thigh = |side: f64| -25.0 * side * c;
    let shin = |side: f64| {
        let swing = (1.0 - side * s) / 2.0;
        5.0 + 50.0 * swing * swing
    };
    match joint {
        HIPS => yaw_roll(-5.0 * c, 3.0 * s),
        CHEST => yaw_roll(9.0 * c, -3.0 * s),
        NECK => yaw_roll(-4.0 * c, 0.0),
        LEFT_UPPER_LEG => pitch(thigh(1.0)),
        RIGHT_UPPER_LEG => pitch(thigh(-1.0)),
        LEFT_LOWER_LEG => pitch(shin(1.0)),
        RIGHT_LOWER_LEG => pitch(shin(-1.0)),
        LEFT_FOOT => pitch(-0.5 * (thigh(1.0) + shin(1.0))),
        RIGHT_FOOT => pitch(-0.5 * (thigh(-1.0) + shin(-1.0))),
        LEFT_UPPER_ARM => pitch(18.0 * c),
        RIGHT_UPPER_ARM => pitch(-18.0 * c),
        LEFT_LOWER_ARM => pitch(-15.0 + 10.0 * c),
        RIGHT_LOWER_ARM => pitch(-15.0 - 10.0 * c),
        _ => DQuat::IDENTITY,
    }
}

/// Heights (metres, at rest) at which the default cape rides wholly on one torso joint: the
/// chest from the shoulder blades up, the spine at the small of the back, the hips from the
/// seat down. Between two, the weight passes from one to the other by a smoothstep of height.
const CAPE_LEVELS: [(usize, f32); 3] = [(HIPS, 0.70), (SPINE, 1.00), (CHEST, 1.30)];

/// A skin of the default cape (rest positions and pinned flags, as
/// [`Template::default_cape`](crate::Template::default_cape) gives them) on [`skeleton`].
///
/// The rule: every pinned vertex on the chest alone, so the band that hangs from the shoulders
/// moves as one piece with them (§5's pins keep their shape); every other vertex by its height
/// on the torso's joints only ([`CAPE_LEVELS`]): the chest above 1.30 m, the spine at 1.00 m,
/// the hips below 0.70 m, a smoothstep between (C¹ in height, at most 1.5 / 0.3 m = 5 of weight
/// a metre). Never an arm or a leg ([`LIMBS`]): a cape hangs behind the legs but must not swing
/// with them; the wind, the walk's apparent wind and the body's push-out move its hem. Unlike
/// [`bind`](super::bind), which transfers weights from an avatar's skinned surface, this needs
/// no avatar mesh: the mannequin's torso is a chain whose heights are known.
pub fn cape_skin(positions: &[Vec3], pinned: &[bool]) -> Result<Skin, SkeletonError> {
    let n = positions.len();
    if n > MAX_VERTICES {
        return Err(SkeletonError::TooManyVertices { count: n });
    }
    if pinned.len() != n {
        return Err(SkeletonError::LengthMismatch {
            what: "pinned flags",
            len: pinned.len(),
            expected: n,
        });
    }
    let mut skin = Skin::with_capacity(n);
    for (vertex, (p, &pin)) in positions.iter().zip(pinned).enumerate() {
        if !p.is_finite() {
            return Err(SkeletonError::VertexNotFinite {
                mesh: "cape",
                vertex,
            });
        }
        let mut joints = [0u16; INFLUENCES];
        let mut weights = [0.0f32; INFLUENCES];
        let (lower, upper, u) = if pin {
            (CHEST, CHEST, 0.0)
        } else {
            torso_blend(p.y)
        };
        let s = u * u * (3.0 - 2.0 * u);
        // A joint of weight 0 is stored as 0 (as Skin::new stores it).
        if s < 1.0 {
            joints[0] = lower as u16;
            weights[0] = 1.0 - s;
        }
        if s > 0.0 {
            joints[1] = upper as u16;
            weights[1] = s;
        }
        skin.push(joints, weights);
    }
    Ok(skin)
}

/// The two torso joints a vertex at height `y` lies between and how far it is from the lower to
/// the upper, in [0, 1) (beyond the lowest and highest [`CAPE_LEVELS`], that level's joint
/// twice and 0).
fn torso_blend(y: f32) -> (usize, usize, f32) {
    let (lowest, highest) = (CAPE_LEVELS[0], CAPE_LEVELS[CAPE_LEVELS.len() - 1]);
    if y <= lowest.1 {
        return (lowest.0, lowest.0, 0.0);
    }
    for pair in CAPE_LEVELS.windows(2) {
        let ((lower, y0), (upper, y1)) = (pair[0], pair[1]);
        if y < y1 {
            return (lower, upper, (y - y0) / (y1 - y0));
        }
    }
    (highest.0, highest.0, 0.0)
}
