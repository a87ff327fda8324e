//! The skeleton, clips and skinning (docs/model.md, "The skeleton"), measured from outside: a
//! small humanoid with a walk-like clip, built here.

use billow_core::skeleton::{
    ChannelInput, Clip, Interpolation, Path, Pose, Skeleton, SkeletonError, SkeletonInput, Skin,
    Trs,
};
use glam::{DMat4, DQuat, DVec3, DVec4, Vec3};

/// Joints of the test humanoid: (name, parent, rest translation).
const JOINTS: [(&str, i32, [f32; 3]); 13] = [
    ("hips", -1, [0.0, 1.0, 0.0]),
    ("spine", 0, [0.0, 0.1, 0.0]),
    ("chest", 1, [0.0, 0.15, 0.0]),
    ("neck", 2, [0.0, 0.22, 0.0]),
    ("head", 3, [0.0, 0.1, 0.0]),
    ("leftShoulder", 2, [0.05, 0.18, 0.0]),
    ("leftArm", 5, [0.12, 0.0, 0.0]),
    ("rightShoulder", 2, [-0.05, 0.18, 0.0]),
    ("rightArm", 7, [-0.12, 0.0, 0.0]),
    ("leftThigh", 0, [0.09, -0.05, 0.0]),
    ("leftShin", 9, [0.0, -0.42, 0.0]),
    ("rightThigh", 0, [-0.09, -0.05, 0.0]),
    ("rightShin", 11, [0.0, -0.42, 0.0]),
];
const HIPS: usize = 0;
const CHEST: usize = 2;
const HEAD: usize = 4;
const LEFT_ARM: usize = 6;
const LEFT_THIGH: usize = 9;
const RIGHT_THIGH: usize = 11;
const LEGS: [usize; 4] = [9, 10, 11, 12];

fn names() -> Vec<String> {
    JOINTS.iter().map(|j| j.0.to_string()).collect()
}

/// The humanoid with its rest rotations (a small twist on the chest and arm so the chain's
/// product is not trivial) and, when `bind` is true, inverse bind matrices = inverse(global
/// rest), as an exporter writes them.
fn humanoid(bind: bool) -> Skeleton {
    let names = names();
    let parents: Vec<i32> = JOINTS.iter().map(|j| j.1).collect();
    let translations: Vec<f32> = JOINTS.iter().flat_map(|j| j.2).collect();
    let mut rotations = Vec::new();
    for j in 0..JOINTS.len() {
        let q = match j {
            CHEST => DQuat::from_rotation_y(0.2),
            LEFT_ARM => DQuat::from_rotation_z(-0.3),
            _ => DQuat::IDENTITY,
        };
        rotations.extend(q.to_array().map(|x| x as f32));
    }
    let scales = vec![1.0f32; 3 * JOINTS.len()];
    let mut input = SkeletonInput {
        names: &names,
        parents: &parents,
        translations: &translations,
        rotations: &rotations,
        scales: &scales,
        inverse_binds: &[],
    };
    let plain = Skeleton::new(&input).unwrap();
    if !bind {
        return plain;
    }
    let ibms: Vec<f32> = Pose::rest(&plain)
        .globals()
        .iter()
        .flat_map(|g| g.inverse().to_cols_array().map(|x| x as f32))
        .collect();
    input.inverse_binds = &ibms;
    Skeleton::new(&input).unwrap()
}

fn quat_f32(q: DQuat) -> [f32; 4] {
    q.to_array().map(|x| x as f32)
}

/// Keys of the walk (seconds): its duration is an f32 that is not a round number.
const T: [f32; 3] = [0.0, 0.6, 1.2];

/// A walk-like clip's arrays: the hips move forward and bob (LINEAR), turn about y and back
/// (LINEAR), the left thigh swings (LINEAR), the right thigh steps (STEP), the left arm swings
/// on a spline (CUBICSPLINE).
struct Walk {
    hips_t: Vec<f32>,
    hips_r: Vec<f32>,
    left_thigh: Vec<f32>,
    right_thigh: Vec<f32>,
    left_arm: Vec<f32>,
}

fn walk_arrays() -> Walk {
    let swing = |a: f64| quat_f32(DQuat::from_rotation_x(a));
    let zero = [0.0f32; 4];
    Walk {
        hips_t: vec![0.0, 1.0, 0.0, 0.0, 1.03, 0.45, 0.0, 1.0, 0.9],
        hips_r: [0.0, 0.25, 0.0]
            .iter()
            .flat_map(|&a| quat_f32(DQuat::from_rotation_y(a)))
            .collect(),
        left_thigh: [0.5, -0.5, 0.5].iter().flat_map(|&a| swing(a)).collect(),
        right_thigh: [-0.5, 0.5, -0.5].iter().flat_map(|&a| swing(a)).collect(),
        left_arm: [-0.4, 0.4, -0.4]
            .iter()
            .flat_map(|&a| [zero, swing(a), zero].concat())
            .collect(),
    }
}

fn walk_channels(w: &Walk) -> Vec<ChannelInput<'_>> {
    fn c(
        joint: usize,
        path: Path,
        interpolation: Interpolation,
        values: &[f32],
    ) -> ChannelInput<'_> {
        ChannelInput {
            joint,
            path,
            interpolation,
            times: &T,
            values,
        }
    }
    vec![
        c(HIPS, Path::Translation, Interpolation::Linear, &w.hips_t),
        c(HIPS, Path::Rotation, Interpolation::Linear, &w.hips_r),
        c(
            LEFT_THIGH,
            Path::Rotation,
            Interpolation::Linear,
            &w.left_thigh,
        ),
        c(
            RIGHT_THIGH,
            Path::Rotation,
            Interpolation::Step,
            &w.right_thigh,
        ),
        c(
            LEFT_ARM,
            Path::Rotation,
            Interpolation::CubicSpline,
            &w.left_arm,
        ),
    ]
}

/// How far apart two unit quaternions are as rotations: q and −q are the same rotation. (The
/// angle between them, through an acos near 1, would magnify f32's rounding of the keys.)
fn rotation_gap(a: DQuat, b: DQuat) -> f64 {
    let (a, b) = (DVec4::from(a), DVec4::from(b));
    a.distance(b).min(a.distance(-b))
}

fn v3(v: &[f32]) -> DVec3 {
    DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)
}

fn q4(v: &[f32]) -> DQuat {
    DQuat::from_xyzw(v[0] as f64, v[1] as f64, v[2] as f64, v[3] as f64)
}

#[test]
fn at_a_key_s_time_the_value_is_the_key_exactly() {
    let s = humanoid(true);
    let w = walk_arrays();
    let clip = Clip::new(&s, &walk_channels(&w), false).unwrap();
    for (k, &t) in T.iter().enumerate() {
        let pose = Pose::at(&s, &clip, t as f64);
        let l = pose.locals();
        assert_eq!(l[HIPS].translation, v3(&w.hips_t[3 * k..]), "key {k}");
        assert_eq!(l[HIPS].rotation, q4(&w.hips_r[4 * k..]), "key {k}");
        assert_eq!(l[LEFT_THIGH].rotation, q4(&w.left_thigh[4 * k..]));
        assert_eq!(l[RIGHT_THIGH].rotation, q4(&w.right_thigh[4 * k..]));
        assert_eq!(l[LEFT_ARM].rotation, q4(&w.left_arm[12 * k + 4..]));
        // Joints no channel animates keep their rest transform.
        assert_eq!(l[HEAD], s.rest()[HEAD]);
    }
}

#[test]
fn linear_between_keys_is_the_closed_form_and_step_holds() {
    let s = humanoid(true);
    let w = walk_arrays();
    let clip = Clip::new(&s, &walk_channels(&w), false).unwrap();
    for t in [0.1f64, 0.3, 0.59, 0.75, 1.1] {
        let k = if t < 0.6 { 0 } else { 1 };
        let u = (t - T[k] as f64) / (T[k + 1] - T[k]) as f64;
        let l = Pose::at(&s, &clip, t).locals().to_vec();
        let expected = v3(&w.hips_t[3 * k..]) * (1.0 - u) + v3(&w.hips_t[3 * k + 3..]) * u;
        assert!(l[HIPS].translation.distance(expected) < 1e-12, "t = {t}");
        // The turn about y: slerp between angles a0 and a1 is the rotation by the lerp of the
        // angles.
        let (a0, a1) = ([0.0, 0.25, 0.0][k], [0.0, 0.25, 0.0][k + 1]);
        let turn = DQuat::from_rotation_y(a0 + (a1 - a0) * u);
        assert!(rotation_gap(l[HIPS].rotation, turn) < 1e-6, "t = {t}");
        // STEP: the key before t holds.
        assert_eq!(l[RIGHT_THIGH].rotation, q4(&w.right_thigh[4 * k..]));
    }
}

#[test]
fn cubic_spline_matches_a_hand_computed_hermite_value() {
    let s = humanoid(true);
    // Keys at 0 and 2 s: value 0 with out-tangent 1, then value 1 with in-tangent 0. At t = 1
    // (u = ½, interval 2): (2u³−3u²+1)·0 + 2·(u³−2u²+u)·1 + (−2u³+3u²)·1 + 2·(u³−u²)·0
    // = 2·0.125 + 0.5 = 0.75.
    let values = [
        0.0, 0.0, 0.0, /* value */ 0.0, 0.0, 0.0, /* out */ 1.0, 0.0, 0.0, //
        0.0, 0.0, 0.0, /* value */ 1.0, 0.0, 0.0, /* out */ 0.0, 0.0, 0.0,
    ];
    let clip = Clip::new(
        &s,
        &[ChannelInput {
            joint: CHEST,
            path: Path::Translation,
            interpolation: Interpolation::CubicSpline,
            times: &[0.0, 2.0],
            values: &values,
        }],
        false,
    )
    .unwrap();
    let x = Pose::at(&s, &clip, 1.0).locals()[CHEST].translation.x;
    assert_eq!(x, 0.75);
    // Before the first key and after the last, the values (not the tangents) hold.
    assert_eq!(Pose::at(&s, &clip, 5.0).locals()[CHEST].translation.x, 1.0);
    // A spline rotation comes out unit.
    let w = walk_arrays();
    let walk = Clip::new(&s, &walk_channels(&w), false).unwrap();
    for t in [0.1, 0.3, 0.7, 1.0] {
        let q = Pose::at(&s, &walk, t).locals()[LEFT_ARM].rotation;
        assert!((q.length() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn slerp_takes_the_short_arc_when_the_keys_have_a_negative_dot() {
    let s = humanoid(true);
    // The second key is the 90° turn's quaternion negated: the same rotation, dot −0.71 with
    // the first. The short arc's midpoint turns 45°; the long arc's would turn 135°.
    let q1 = -DQuat::from_rotation_y(std::f64::consts::FRAC_PI_2);
    let values = [quat_f32(DQuat::IDENTITY), quat_f32(q1)].concat();
    let clip = Clip::new(
        &s,
        &[ChannelInput {
            joint: HIPS,
            path: Path::Rotation,
            interpolation: Interpolation::Linear,
            times: &[0.0, 1.0],
            values: &values,
        }],
        false,
    )
    .unwrap();
    let q = Pose::at(&s, &clip, 0.5).locals()[HIPS].rotation;
    let gap = rotation_gap(q, DQuat::from_rotation_y(std::f64::consts::FRAC_PI_4));
    // The keys are f32: a few of its ulps.
    assert!(gap < 1e-6, "{gap}");
}

#[test]
fn values_are_clamped_outside_the_keys() {
    let s = humanoid(true);
    let values = [0.0, 1.0, 0.0, 0.0, 1.0, 0.5];
    let clip = Clip::new(
        &s,
        &[ChannelInput {
            joint: HIPS,
            path: Path::Translation,
            interpolation: Interpolation::Linear,
            times: &[0.25, 0.75],
            values: &values,
        }],
        false,
    )
    .unwrap();
    assert_eq!(clip.duration(), 0.75);
    for (t, z) in [
        (0.0, 0.0),
        (-3.0, 0.0),
        (f64::NAN, 0.0),
        (0.75, 0.5),
        (9.0, 0.5),
    ] {
        assert_eq!(
            Pose::at(&s, &clip, t).locals()[HIPS].translation.z,
            z,
            "t = {t}"
        );
    }
}

/// Every local and global of two poses, bit for bit.
fn same_bits(a: &Pose, b: &Pose) -> bool {
    a.locals() == b.locals() && a.globals() == b.globals() && a.skinning() == b.skinning()
}

#[test]
fn a_looping_clip_repeats_bit_for_bit() {
    let s = humanoid(true);
    let w = walk_arrays();
    let clip = Clip::new(&s, &walk_channels(&w), true).unwrap();
    let d = clip.duration();
    assert_eq!(d, 1.2f32 as f64);
    // Times the app may ask for, as f32 values: t + duration is exact in f64 (the guarantee
    // of Clip::clip_time), so the pose repeats to the bit.
    for t in [0.0f32, 1e-3, 0.1, 0.37, 0.6, 0.9999, 1.19] {
        let t = t as f64;
        let a = Pose::at(&s, &clip, t);
        assert!(same_bits(&a, &Pose::at(&s, &clip, t + d)), "t = {t}");
        assert!(same_bits(&a, &Pose::at(&s, &clip, t + 3.0 * d)), "t = {t}");
    }
    // The loop's end is its start.
    assert!(same_bits(
        &Pose::at(&s, &clip, d),
        &Pose::at(&s, &clip, 0.0)
    ));
    // Without the forward travel every channel's first and last keys agree, so even the
    // clip played once shows the same pose at its end as at its start: no jump at the seam.
    let channels = &walk_channels(&w)[1..];
    let once = Clip::new(&s, channels, false).unwrap();
    assert!(same_bits(
        &Pose::at(&s, &once, d),
        &Pose::at(&s, &once, 0.0)
    ));
    // And a clip that does not loop holds its last pose.
    let held = Clip::new(&s, &walk_channels(&w), false).unwrap();
    assert!(!same_bits(
        &Pose::at(&s, &held, 0.3 + d),
        &Pose::at(&s, &held, 0.3)
    ));
}

#[test]
fn a_chain_s_global_is_the_product_of_its_locals() {
    let s = humanoid(true);
    let w = walk_arrays();
    let clip = Clip::new(&s, &walk_channels(&w), false).unwrap();
    let pose = Pose::at(&s, &clip, 0.45);
    let l = |j: usize| pose.locals()[j].matrix();
    let head = l(0) * l(1) * l(2) * l(3) * l(4);
    assert!(pose.globals()[HEAD].abs_diff_eq(head, 1e-12));
    let arm = l(0) * l(1) * l(2) * l(5) * l(6);
    assert!(pose.globals()[LEFT_ARM].abs_diff_eq(arm, 1e-12));
    assert_eq!(s.parent(LEFT_ARM), Some(5));
}

#[test]
fn parents_after_their_children_compose_the_same_globals() {
    // The humanoid with its joints listed in reverse: every parent after its children.
    let n = JOINTS.len();
    let rev = |j: usize| n - 1 - j;
    let names: Vec<String> = (0..n).map(|j| JOINTS[rev(j)].0.to_string()).collect();
    let parents: Vec<i32> = (0..n)
        .map(|j| match JOINTS[rev(j)].1 {
            -1 => -1,
            p => rev(p as usize) as i32,
        })
        .collect();
    let translations: Vec<f32> = (0..n).flat_map(|j| JOINTS[rev(j)].2).collect();
    let rotations: Vec<f32> = (0..n).flat_map(|_| [0.0, 0.0, 0.0, 1.0]).collect();
    let reversed = Skeleton::new(&SkeletonInput {
        names: &names,
        parents: &parents,
        translations: &translations,
        rotations: &rotations,
        scales: &[1.0; 39],
        inverse_binds: &[],
    })
    .unwrap();
    let ordered = Skeleton::new(&SkeletonInput {
        names: &self::names(),
        parents: &JOINTS.map(|j| j.1),
        translations: &translations
            .chunks(3)
            .rev()
            .flatten()
            .copied()
            .collect::<Vec<_>>(),
        rotations: &rotations,
        scales: &[1.0; 39],
        inverse_binds: &[],
    })
    .unwrap();
    let (a, b) = (Pose::rest(&reversed), Pose::rest(&ordered));
    for j in 0..n {
        assert_eq!(a.globals()[rev(j)], b.globals()[j], "joint {j}");
    }
    assert_eq!(reversed.find("head"), Some(rev(HEAD)));
}

/// A seeded generator for the tests' vertices (SplitMix64).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` vertices around the body with unit normals, each on up to four random joints.
fn random_skin(s: &Skeleton, n: usize, seed: u64) -> (Vec<f32>, Vec<f32>, Skin) {
    let mut rng = Rng(seed);
    let (mut positions, mut normals, mut joints, mut weights) = (vec![], vec![], vec![], vec![]);
    for _ in 0..n {
        positions
            .extend([rng.next() - 0.5, 0.3 + 1.4 * rng.next(), rng.next() - 0.5].map(|x| x as f32));
        let nrm = DVec3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5)
            .try_normalize()
            .unwrap_or(DVec3::Y);
        normals.extend(nrm.to_array().map(|x| x as f32));
        for _ in 0..4 {
            joints.push((rng.next() * s.joint_count() as f64) as u32);
            weights.push(rng.next() as f32 + 0.01);
        }
    }
    let skin = Skin::new(s, &joints, &weights).unwrap();
    (positions, normals, skin)
}

#[test]
fn at_rest_with_inverse_bind_matrices_of_the_rest_pose_skinning_is_the_identity() {
    let s = humanoid(true);
    let (positions, normals, skin) = random_skin(&s, 500, 1);
    let (mut p, mut n) = (vec![0.0; positions.len()], vec![0.0; normals.len()]);
    skin.deform(&Pose::rest(&s), &positions, &normals, &mut p, &mut n)
        .unwrap();
    for (a, b) in p.iter().zip(&positions).chain(n.iter().zip(&normals)) {
        // f32 matrices of size ~1 m: a few ulps of 1.
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    }
    // Weights are normalised on input, as three.js's normalizeSkinWeights.
    for w in skin.weights() {
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-6);
    }
}

/// Where skinning by joint blends (joint, weight) takes `x`, in f64 from the pose's globals.
fn expected(s: &Skeleton, pose: &Pose, blend: &[(usize, f64)], x: DVec3) -> DVec3 {
    blend
        .iter()
        .map(|&(j, w)| (pose.globals()[j] * s.inverse_binds()[j]).transform_point3(x) * w)
        .sum()
}

#[test]
fn a_vertex_bound_to_one_joint_moves_rigidly_with_it_and_two_halves_average() {
    let s = humanoid(true);
    let w = walk_arrays();
    let clip = Clip::new(&s, &walk_channels(&w), false).unwrap();
    let pose = Pose::at(&s, &clip, 0.8);
    // Three points on the left arm, on the arm alone; a fourth half arm, half chest.
    let xs = [
        [0.3f32, 1.4, 0.0],
        [0.35, 1.42, 0.05],
        [0.3, 1.35, -0.04],
        [0.2, 1.4, 0.0],
    ];
    let joints = [6, 0, 0, 0, 6, 0, 0, 0, 6, 0, 0, 0, 6, 2, 0, 0];
    let weights = [
        1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.0, 0.0,
    ];
    let skin = Skin::new(&s, &joints, &weights).unwrap();
    let positions = xs.concat();
    let mut out = vec![0.0; 12];
    skin.deform(&pose, &positions, &[], &mut out, &mut [])
        .unwrap();
    let at = |v: usize| v3(&out[3 * v..]);
    for (v, x) in xs.iter().enumerate().take(3) {
        let e = expected(&s, &pose, &[(LEFT_ARM, 1.0)], v3(x));
        assert!(at(v).distance(e) < 1e-5, "vertex {v}");
    }
    // Rigid: distances between the arm's points kept (to f32's rounding of metres).
    for (a, b) in [(0, 1), (1, 2), (0, 2)] {
        let rest = v3(&xs[a]).distance(v3(&xs[b]));
        assert!((at(a).distance(at(b)) - rest).abs() < 1e-5);
    }
    let half = expected(&s, &pose, &[(LEFT_ARM, 0.5), (CHEST, 0.5)], v3(&xs[3]));
    assert!(at(3).distance(half) < 1e-5);
    // The arm moved (the test is not at rest).
    assert!(at(0).distance(v3(&xs[0])) > 0.05);
}

#[test]
fn skinned_normals_stay_unit_and_follow_the_blend_s_linear_part() {
    let s = humanoid(true);
    let w = walk_arrays();
    let clip = Clip::new(&s, &walk_channels(&w), true).unwrap();
    let (positions, normals, skin) = random_skin(&s, 400, 2);
    let (mut p, mut n) = (vec![0.0; positions.len()], vec![0.0; normals.len()]);
    let mut pose = Pose::rest(&s);
    for t in [0.2, 0.7, 1.1] {
        pose.set(&s, &clip, t);
        skin.deform(&pose, &positions, &normals, &mut p, &mut n)
            .unwrap();
        for v in 0..skin.vertex_count() {
            let nv = v3(&n[3 * v..]);
            assert!((nv.length() - 1.0).abs() < 1e-6);
            let blend: DMat4 = (0..4)
                .map(|k| {
                    let j = skin.joints()[v][k] as usize;
                    pose.globals()[j] * s.inverse_binds()[j] * skin.weights()[v][k] as f64
                })
                .fold(DMat4::ZERO, |a, b| a + b);
            let e = blend.transform_vector3(v3(&normals[3 * v..])).normalize();
            assert!(nv.distance(e) < 1e-5, "vertex {v}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Binding.

/// A box's 8 corners and 12 outward triangles, appended; each corner skinned by `joint(p)`.
fn add_box(
    mesh: &mut (Vec<f32>, Vec<u32>, Vec<u32>, Vec<f32>),
    lo: [f32; 3],
    hi: [f32; 3],
    joint: impl Fn([f32; 3]) -> usize,
) {
    let base = (mesh.0.len() / 3) as u32;
    for k in 0..8 {
        let p = [
            if k & 1 == 0 { lo[0] } else { hi[0] },
            if k & 2 == 0 { lo[1] } else { hi[1] },
            if k & 4 == 0 { lo[2] } else { hi[2] },
        ];
        mesh.0.extend(p);
        mesh.2.extend([joint(p) as u32, 0, 0, 0]);
        mesh.3.extend([1.0, 0.0, 0.0, 0.0]);
    }
    let faces = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    for f in faces {
        mesh.1
            .extend([f[0], f[1], f[2], f[0], f[2], f[3]].map(|i| base + i));
    }
}

/// The test body, boxes skinned rigidly by part: positions, indices, joints, weights.
fn body() -> (Vec<f32>, Vec<u32>, Vec<u32>, Vec<f32>) {
    let mut m = (vec![], vec![], vec![], vec![]);
    // Torso: spine below 1.25 m, chest above.
    add_box(&mut m, [-0.17, 1.0, -0.1], [0.17, 1.5, 0.1], |p| {
        if p[1] < 1.25 {
            1
        } else {
            2
        }
    });
    add_box(&mut m, [-0.05, 1.5, -0.05], [0.05, 1.6, 0.05], |_| 3);
    add_box(&mut m, [-0.09, 1.6, -0.1], [0.09, 1.8, 0.1], |_| 4);
    add_box(&mut m, [0.17, 1.3, -0.06], [0.55, 1.45, 0.06], |p| {
        if p[0] < 0.25 {
            5
        } else {
            6
        }
    });
    add_box(&mut m, [-0.55, 1.3, -0.06], [-0.17, 1.45, 0.06], |p| {
        if p[0] > -0.25 {
            7
        } else {
            8
        }
    });
    add_box(&mut m, [-0.17, 0.9, -0.1], [0.17, 1.0, 0.1], |_| 0);
    add_box(&mut m, [0.02, 0.05, -0.07], [0.16, 0.9, 0.07], |p| {
        if p[1] > 0.5 {
            9
        } else {
            10
        }
    });
    add_box(&mut m, [-0.16, 0.05, -0.07], [-0.02, 0.9, 0.07], |p| {
        if p[1] > 0.5 {
            11
        } else {
            12
        }
    });
    m
}

const COLS: usize = 21;
const ROWS: usize = 31;

/// A cape-like sheet behind the body: its top row (pinned) 2 cm behind the shoulders' back at
/// 1.5 m; flat 2 cm off the back down to the chest's middle (1.3 m), then flaring back 0.4 m per
/// metre, so the hem (0.3 m) hangs 0.5 m behind the back and no cape vertex below the hips
/// (1.0 m) is closer than 0.14 m to the body, 0.21 m to the legs: beyond the 5 cm reach.
fn cape() -> (Vec<Vec3>, Vec<u32>, Vec<bool>) {
    let mut positions = vec![];
    for r in 0..ROWS {
        let y = 1.5 - 1.2 * r as f32 / (ROWS - 1) as f32;
        let z = -0.12 - 0.4 * (1.3 - y).max(0.0);
        for c in 0..COLS {
            positions.push(Vec3::new(-0.2 + 0.4 * c as f32 / (COLS - 1) as f32, y, z));
        }
    }
    let id = |c: usize, r: usize| (r * COLS + c) as u32;
    let mut indices = vec![];
    for r in 0..ROWS - 1 {
        for c in 0..COLS - 1 {
            let (a, b, cc, d) = (id(c, r), id(c + 1, r), id(c + 1, r + 1), id(c, r + 1));
            indices.extend([a, b, cc, a, cc, d]);
        }
    }
    let pinned = (0..ROWS * COLS).map(|v| v < COLS).collect();
    (positions, indices, pinned)
}

/// A vertex's weights as (joint, weight) with weight > 0.
fn influences(skin: &Skin, v: usize) -> Vec<(usize, f32)> {
    (0..4)
        .filter(|&k| skin.weights()[v][k] > 0.0)
        .map(|k| (skin.joints()[v][k] as usize, skin.weights()[v][k]))
        .collect()
}

/// The largest L1 difference of two neighbours' weights over the cape's edges.
fn largest_jump(skin: &Skin, indices: &[u32]) -> f32 {
    let dense = |v: usize| {
        let mut d = [0.0f32; 13];
        for (j, w) in influences(skin, v) {
            d[j] += w;
        }
        d
    };
    let mut worst = 0.0f32;
    for t in indices.chunks(3) {
        for k in 0..3 {
            let (a, b) = (dense(t[k] as usize), dense(t[(k + 1) % 3] as usize));
            worst = worst.max(a.iter().zip(&b).map(|(x, y)| (x - y).abs()).sum());
        }
    }
    worst
}

fn bind_cape(reach: f32) -> (Skin, Vec<Vec3>, Vec<u32>) {
    use billow_core::skeleton::{bind, Avatar, BindSettings, CapeGraph};
    let s = humanoid(true);
    let (ap, ai, aj, aw) = body();
    let avatar_skin = Skin::new(&s, &aj, &aw).unwrap();
    let (positions, indices, pinned) = cape();
    let skin = bind(
        &CapeGraph {
            positions: &positions,
            indices: &indices,
            pinned: &pinned,
            welds: &[],
        },
        &Avatar {
            positions: &ap,
            indices: &ai,
            skin: &avatar_skin,
        },
        &BindSettings {
            reach,
            ..BindSettings::default()
        },
    )
    .unwrap();
    (skin, positions, indices)
}

#[test]
fn a_bound_cape_s_band_is_one_blend_and_every_vertex_sums_to_one() {
    let (skin, positions, _) = bind_cape(billow_core::skeleton::DEFAULT_REACH);
    assert_eq!(skin.vertex_count(), positions.len());
    for v in 1..COLS {
        assert_eq!(
            influences(&skin, v),
            influences(&skin, 0),
            "pinned vertex {v}"
        );
    }
    // The band sits on the chest's back (the closest surface to the top row).
    assert!(influences(&skin, 0).iter().any(|&(j, _)| j == CHEST));
    for v in 0..positions.len() {
        let inf = influences(&skin, v);
        assert!(!inf.is_empty() && inf.len() <= 4);
        let sum: f32 = inf.iter().map(|w| w.1).sum();
        assert!((sum - 1.0).abs() < 1e-5, "vertex {v}: {sum}");
        let mut joints: Vec<usize> = inf.iter().map(|w| w.0).collect();
        joints.dedup();
        assert_eq!(joints.len(), inf.len(), "vertex {v}: a joint twice");
    }
}

#[test]
fn a_hem_hanging_far_behind_the_legs_is_not_bound_to_them() {
    let (skin, positions, indices) = bind_cape(billow_core::skeleton::DEFAULT_REACH);
    // No vertex, hem included, carries any weight of a thigh or shin: every vertex within the
    // reach lies against the torso, and the rest is inpainted from those.
    for (v, p) in positions.iter().enumerate() {
        let legs: f32 = influences(&skin, v)
            .iter()
            .filter(|w| LEGS.contains(&w.0))
            .map(|w| w.1)
            .sum();
        assert_eq!(legs, 0.0, "vertex {v} at {p}");
    }
    // Smooth: across one edge (2 to 4 cm) the weights move by at most a third of their total
    // (an L1 distance of 2 is a vertex switching bones outright).
    let jump = largest_jump(&skin, &indices);
    assert!(jump < 1.0 / 3.0, "{jump}");
    // The same sheet bound to the nearest surface everywhere (an unbounded reach) puts the hem
    // on the legs: the rule is what keeps it off.
    let (naive, _, _) = bind_cape(10.0);
    let hem = (ROWS - 1) * COLS..ROWS * COLS;
    assert!(hem
        .clone()
        .any(|v| influences(&naive, v).iter().any(|w| LEGS.contains(&w.0))));
}

// ---------------------------------------------------------------------------------------------
// Hostile input.

fn skeleton_error(edit: impl FnOnce(&mut Arrays)) -> SkeletonError {
    let mut a = Arrays::humanoid();
    edit(&mut a);
    Skeleton::new(&a.input()).unwrap_err()
}

struct Arrays {
    names: Vec<String>,
    parents: Vec<i32>,
    translations: Vec<f32>,
    rotations: Vec<f32>,
    scales: Vec<f32>,
    inverse_binds: Vec<f32>,
}

impl Arrays {
    fn humanoid() -> Arrays {
        let n = JOINTS.len();
        Arrays {
            names: names(),
            parents: JOINTS.iter().map(|j| j.1).collect(),
            translations: JOINTS.iter().flat_map(|j| j.2).collect(),
            rotations: (0..n).flat_map(|_| [0.0, 0.0, 0.0, 1.0]).collect(),
            scales: vec![1.0; 3 * n],
            inverse_binds: (0..n).flat_map(|_| Mat4Id::COLS).collect(),
        }
    }
    fn input(&self) -> SkeletonInput<'_> {
        SkeletonInput {
            names: &self.names,
            parents: &self.parents,
            translations: &self.translations,
            rotations: &self.rotations,
            scales: &self.scales,
            inverse_binds: &self.inverse_binds,
        }
    }
}

struct Mat4Id;
impl Mat4Id {
    const COLS: [f32; 16] = [
        1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ];
}

#[test]
fn every_skeleton_error_is_reached_and_named() {
    use SkeletonError as E;
    let e = skeleton_error(|a| a.parents.clear());
    assert_eq!(e, E::NoJoints);
    let e = skeleton_error(|a| a.parents = vec![-1; 257]);
    assert_eq!(e, E::TooManyJoints { count: 257 });
    let e = skeleton_error(|a| a.scales.pop().map(drop).unwrap_or(()));
    assert!(matches!(e, E::LengthMismatch { what: "scales", .. }), "{e}");
    let e = skeleton_error(|a| a.parents[7] = 13);
    assert_eq!(
        e.to_string(),
        "joint 7 (\"rightShoulder\"): its parent 13 is not a joint (−1 for a root)"
    );
    let e = skeleton_error(|a| a.parents[3] = -2);
    assert!(matches!(
        e,
        E::ParentOutOfRange {
            joint: 3,
            parent: -2,
            ..
        }
    ));
    // hips → spine → chest → hips.
    let e = skeleton_error(|a| a.parents[0] = 2);
    assert!(matches!(e, E::Cycle { joint: 0, .. }), "{e}");
    let e = skeleton_error(|a| a.parents[6] = 6);
    assert!(matches!(e, E::Cycle { joint: 6, .. }), "{e}");
    let e = skeleton_error(|a| a.translations[7] = f32::NAN);
    assert!(matches!(
        e,
        E::JointNotFinite {
            joint: 2,
            what: "translation",
            ..
        }
    ));
    let e = skeleton_error(|a| a.scales[0] = f32::INFINITY);
    assert!(matches!(
        e,
        E::JointNotFinite {
            joint: 0,
            what: "scale",
            ..
        }
    ));
    let e = skeleton_error(|a| a.rotations[4 * 5] = 0.5);
    assert!(matches!(e, E::RotationNotUnit { joint: 5, .. }), "{e}");
    let e = skeleton_error(|a| a.inverse_binds[16 * 4 + 12] = f32::NAN);
    assert_eq!(e, E::InverseBindNotFinite { joint: 4 });
    let e = skeleton_error(|a| a.inverse_binds[16 * 3 + 3] = 0.5);
    assert_eq!(
        e.to_string(),
        "inverse bind matrix 3 is not affine (its 4th row is not [0, 0, 0, 1])"
    );
    // Names are optional, and so are inverse bind matrices.
    let mut a = Arrays::humanoid();
    a.names.clear();
    a.inverse_binds.clear();
    let s = Skeleton::new(&a.input()).unwrap();
    assert_eq!(s.inverse_binds()[3], DMat4::IDENTITY);
    assert_eq!(s.name(3), "");
}

fn channel(
    joint: usize,
    path: Path,
    interpolation: Interpolation,
    times: &[f32],
    values: &[f32],
) -> Result<Clip, SkeletonError> {
    Clip::new(
        &humanoid(false),
        &[ChannelInput {
            joint,
            path,
            interpolation,
            times,
            values,
        }],
        false,
    )
}

#[test]
fn every_clip_error_is_reached() {
    use Interpolation::*;
    use Path::*;
    use SkeletonError as E;
    let s = humanoid(false);
    let id = [0.0, 0.0, 0.0, 1.0];
    let c = |joint| ChannelInput {
        joint,
        path: Scale,
        interpolation: Linear,
        times: &[0.0],
        values: &[1.0, 1.0, 1.0],
    };
    let many: Vec<_> = (0..769).map(|i| c(i % 13)).collect();
    assert_eq!(
        Clip::new(&s, &many, false).unwrap_err(),
        E::TooManyChannels { count: 769 }
    );
    let times = vec![0.0f32; billow_core::skeleton::MAX_KEYS + 1];
    let e = channel(0, Scale, Linear, &times, &[]).unwrap_err();
    assert!(matches!(e, E::TooManyKeys { .. }));
    let e = channel(13, Scale, Linear, &[0.0], &[1.0; 3]).unwrap_err();
    assert_eq!(e.to_string(), "channel 0: joint 13 is not in the skeleton");
    let e = Clip::new(&s, &[c(4), c(2), c(4)], false).unwrap_err();
    assert_eq!(
        e,
        E::DuplicateChannel {
            channel: 2,
            first: 0
        }
    );
    assert!(Clip::new(
        &s,
        &[
            c(4),
            ChannelInput {
                path: Translation,
                ..c(4)
            }
        ],
        false
    )
    .is_ok());
    assert_eq!(
        channel(0, Scale, Linear, &[], &[]).unwrap_err(),
        E::TooFewKeys {
            channel: 0,
            keys: 0
        }
    );
    let e = channel(0, Scale, CubicSpline, &[0.0], &[1.0; 9]).unwrap_err();
    assert_eq!(
        e,
        E::TooFewKeys {
            channel: 0,
            keys: 1
        }
    );
    let e = channel(0, Rotation, Linear, &[0.0, 1.0], &id).unwrap_err();
    assert_eq!(
        e,
        E::LengthMismatch {
            what: "channel values",
            len: 4,
            expected: 8
        }
    );
    let e = channel(0, Rotation, CubicSpline, &[0.0, 1.0], &[id, id].concat()).unwrap_err();
    assert!(matches!(e, E::LengthMismatch { expected: 24, .. }));
    for bad in [f32::NAN, f32::INFINITY, -0.5] {
        let e = channel(0, Scale, Step, &[0.0, bad], &[1.0; 6]).unwrap_err();
        assert_eq!(e, E::BadTime { channel: 0, key: 1 });
    }
    let e = channel(0, Scale, Step, &[0.0, 1.0, 1.0], &[1.0; 9]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "channel 0: key 2's time is not after key 1's"
    );
    let e = channel(
        0,
        Scale,
        Step,
        &[0.0, 1.0],
        &[1.0, 1.0, 1.0, 1.0, f32::NAN, 1.0],
    )
    .unwrap_err();
    assert_eq!(e, E::ValueNotFinite { channel: 0, key: 1 });
    let e = channel(0, Rotation, Linear, &[0.0, 1.0], &[id, [0.0; 4]].concat()).unwrap_err();
    assert_eq!(e, E::KeyNotUnit { channel: 0, key: 1 });
    // CUBICSPLINE tangents are not rotations: zero tangents pass.
    let cubic = [[0.0; 4], id, [0.0; 4], [0.0; 4], id, [0.0; 4]].concat();
    assert!(channel(0, Rotation, CubicSpline, &[0.0, 1.0], &cubic).is_ok());
    // No channels: the rest pose, duration 0, looping or not.
    let rest = Clip::new(&s, &[], true).unwrap();
    assert_eq!(rest.duration(), 0.0);
    assert_eq!(Pose::at(&s, &rest, 3.0).locals(), s.rest());
}

#[test]
fn every_skin_error_is_reached() {
    use SkeletonError as E;
    let s = humanoid(true);
    let e = Skin::new(&s, &[0, 0, 0], &[1.0, 0.0, 0.0]).unwrap_err();
    assert!(matches!(
        e,
        E::LengthMismatch {
            what: "skin joints",
            ..
        }
    ));
    let e = Skin::new(&s, &[0; 4], &[1.0]).unwrap_err();
    assert!(matches!(
        e,
        E::LengthMismatch {
            what: "skin weights",
            ..
        }
    ));
    let big = vec![0u32; 4 * (billow_core::skeleton::MAX_VERTICES + 1)];
    assert!(matches!(
        Skin::new(&s, &big, &[]).unwrap_err(),
        E::TooManyVertices { .. }
    ));
    drop(big);
    let e = Skin::new(
        &s,
        &[0, 0, 0, 0, 1, 13, 0, 0],
        &[1.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.0, 0.0],
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "skin vertex 1: joint 13 is not in the skeleton"
    );
    // An out-of-range joint with weight 0 is not read.
    assert!(Skin::new(&s, &[1, 99, 0, 0], &[1.0, 0.0, 0.0, 0.0]).is_ok());
    for bad in [f32::NAN, -0.1, f32::INFINITY] {
        let e = Skin::new(&s, &[0, 1, 0, 0], &[1.0, bad, 0.0, 0.0]).unwrap_err();
        assert_eq!(e, E::BadWeight { vertex: 0 });
    }
    let e = Skin::new(&s, &[0; 8], &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "skin vertex 1: its weights sum to 0, no joint carries it"
    );
    // Skinning checks the pose and the buffers.
    let skin = Skin::new(&s, &[12, 0, 0, 0], &[1.0, 0.0, 0.0, 0.0]).unwrap();
    let small = Skeleton::new(&SkeletonInput {
        parents: &[-1],
        translations: &[0.0; 3],
        rotations: &[0.0, 0.0, 0.0, 1.0],
        scales: &[1.0; 3],
        ..SkeletonInput::default()
    })
    .unwrap();
    let mut out = [0.0; 3];
    let e = skin
        .deform(&Pose::rest(&small), &[0.0; 3], &[], &mut out, &mut [])
        .unwrap_err();
    assert_eq!(e, E::PoseTooSmall { needs: 13, has: 1 });
    let e = skin
        .deform(&Pose::rest(&s), &[0.0; 3], &[0.0; 3], &mut out, &mut [])
        .unwrap_err();
    assert!(matches!(
        e,
        E::LengthMismatch {
            what: "out normals",
            ..
        }
    ));
    let e = skin
        .deform(&Pose::rest(&s), &[0.0; 6], &[], &mut out, &mut [])
        .unwrap_err();
    assert!(matches!(
        e,
        E::LengthMismatch {
            what: "positions",
            ..
        }
    ));
}

#[test]
fn every_binding_error_is_reached() {
    use billow_core::skeleton::{bind, Avatar, BindSettings, CapeGraph};
    use SkeletonError as E;
    let s = humanoid(true);
    let (ap, ai, aj, aw) = body();
    let skin = Skin::new(&s, &aj, &aw).unwrap();
    let (cp, ci, pinned) = cape();
    let cape = CapeGraph {
        positions: &cp,
        indices: &ci,
        pinned: &pinned,
        welds: &[],
    };
    let avatar = Avatar {
        positions: &ap,
        indices: &ai,
        skin: &skin,
    };
    let ok = BindSettings::default();
    let run = |c: &CapeGraph, a: &Avatar, b: &BindSettings| bind(c, a, b).unwrap_err();
    for reach in [f32::NAN, -1.0, f32::INFINITY] {
        let e = run(&cape, &avatar, &BindSettings { reach, ..ok });
        assert_eq!(e, E::BadSetting { what: "reach" });
    }
    let e = run(
        &cape,
        &avatar,
        &BindSettings {
            smoothing: 1001,
            ..ok
        },
    );
    assert_eq!(e, E::BadSetting { what: "smoothing" });
    let mut bad = cp.clone();
    bad[5].y = f32::NAN;
    let e = run(
        &CapeGraph {
            positions: &bad,
            ..cape
        },
        &avatar,
        &ok,
    );
    assert_eq!(
        e,
        E::VertexNotFinite {
            mesh: "cape",
            vertex: 5
        }
    );
    let e = run(
        &CapeGraph {
            pinned: &[true],
            ..cape
        },
        &avatar,
        &ok,
    );
    assert!(matches!(
        e,
        E::LengthMismatch {
            what: "cape pinned",
            ..
        }
    ));
    let e = run(
        &CapeGraph {
            welds: &[0, 1],
            ..cape
        },
        &avatar,
        &ok,
    );
    assert!(matches!(
        e,
        E::LengthMismatch {
            what: "cape welds",
            ..
        }
    ));
    let mut welds: Vec<u32> = (0..cp.len() as u32).collect();
    welds[9] = 100_000;
    assert_eq!(
        run(
            &CapeGraph {
                welds: &welds,
                ..cape
            },
            &avatar,
            &ok
        ),
        E::BadWeld { vertex: 9 }
    );
    welds[9] = 8;
    welds[8] = 7;
    assert_eq!(
        run(
            &CapeGraph {
                welds: &welds,
                ..cape
            },
            &avatar,
            &ok
        ),
        E::BadWeld { vertex: 9 }
    );
    let e = run(
        &CapeGraph {
            indices: &ci[..4],
            ..cape
        },
        &avatar,
        &ok,
    );
    assert!(matches!(
        e,
        E::LengthMismatch {
            what: "cape indices",
            ..
        }
    ));
    let e = run(
        &CapeGraph {
            indices: &[0, 1, 9999],
            ..cape
        },
        &avatar,
        &ok,
    );
    assert_eq!(
        e,
        E::IndexOutOfRange {
            mesh: "cape",
            triangle: 0,
            index: 9999
        }
    );
    let e = run(
        &cape,
        &Avatar {
            positions: &ap[..4],
            ..avatar
        },
        &ok,
    );
    assert!(matches!(
        e,
        E::LengthMismatch {
            what: "avatar positions",
            ..
        }
    ));
    let mut bad = ap.clone();
    bad[30] = f32::INFINITY;
    let e = run(
        &cape,
        &Avatar {
            positions: &bad,
            ..avatar
        },
        &ok,
    );
    assert_eq!(
        e,
        E::VertexNotFinite {
            mesh: "avatar",
            vertex: 10
        }
    );
    let e = run(
        &cape,
        &Avatar {
            positions: &ap[..30],
            ..avatar
        },
        &ok,
    );
    assert!(matches!(
        e,
        E::LengthMismatch {
            what: "avatar skin",
            ..
        }
    ));
    let e = run(
        &cape,
        &Avatar {
            indices: &ai[..5],
            ..avatar
        },
        &ok,
    );
    assert!(matches!(
        e,
        E::LengthMismatch {
            what: "avatar indices",
            ..
        }
    ));
    let e = run(
        &cape,
        &Avatar {
            indices: &[0, 1, 64],
            ..avatar
        },
        &ok,
    );
    assert_eq!(
        e,
        E::IndexOutOfRange {
            mesh: "avatar",
            triangle: 0,
            index: 64
        }
    );
    let huge = vec![0u32; 3 * (billow_core::body::MAX_TRIANGLES + 1)];
    let e = run(
        &cape,
        &Avatar {
            indices: &huge,
            ..avatar
        },
        &ok,
    );
    assert!(matches!(e, E::TooManyTriangles { .. }));
    drop(huge);
    // Triangles with no area: nothing to bind to (an empty index list likewise).
    let e = run(
        &cape,
        &Avatar {
            indices: &[0, 0, 1, 2, 2, 2],
            ..avatar
        },
        &ok,
    );
    assert_eq!(e, E::NoTriangles);
    assert_eq!(
        run(
            &cape,
            &Avatar {
                indices: &[],
                ..avatar
            },
            &ok
        ),
        E::NoTriangles
    );
    // An empty cape binds to an empty skin.
    let empty = CapeGraph {
        positions: &[],
        indices: &[],
        pinned: &[],
        welds: &[],
    };
    assert_eq!(bind(&empty, &avatar, &ok).unwrap().vertex_count(), 0);
}

mod never_panics {
    use super::*;
    use proptest::prelude::*;

    fn float() -> impl Strategy<Value = f32> {
        prop_oneof![
            -2.0f32..2.0,
            Just(0.0),
            Just(1.0),
            Just(f32::NAN),
            Just(f32::INFINITY),
            Just(-f32::INFINITY),
            Just(f32::MAX),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

        /// Random arrays, of random lengths: construction returns a skeleton, a clip, a skin
        /// or an error, never a panic; whatever is built samples and skins.
        #[test]
        fn construction_never_panics(
            parents in prop::collection::vec(-3i32..8, 0..8),
            floats in prop::collection::vec(float(), 0..160),
            times in prop::collection::vec(float(), 0..6),
            joints in prop::collection::vec(0u32..10, 0..12),
            cut in 0usize..4,
            time in float(),
        ) {
            let n = parents.len();
            let take = |from: usize, len: usize| -> Vec<f32> {
                (0..len).map(|i| floats.get(from + i).copied().unwrap_or(1.0)).collect()
            };
            let translations = take(0, 3 * n);
            let mut rotations = take(30, 4 * n);
            // Half the time, unit rotations, so that the later stages are reached.
            if cut % 2 == 0 {
                rotations = (0..n).flat_map(|_| [0.0, 0.0, 0.0, 1.0]).collect();
            }
            let scales = take(70, 3 * n - cut.min(3 * n));
            let ibms = if cut == 1 { take(0, 16 * n) } else { vec![] };
            let skeleton = Skeleton::new(&SkeletonInput {
                names: &[],
                parents: &parents,
                translations: &translations,
                rotations: &rotations,
                scales: if cut == 3 { &translations } else { &scales },
                inverse_binds: &ibms,
            });
            let Ok(skeleton) = skeleton else { return Ok(()); };
            let values = take(100, 3 * times.len());
            for interpolation in [Interpolation::Linear, Interpolation::Step, Interpolation::CubicSpline] {
                for path in [Path::Translation, Path::Scale, Path::Rotation] {
                    let k = if interpolation == Interpolation::CubicSpline { 3 } else { 1 };
                    let values = take(100, k * path.components() * times.len());
                    let clip = Clip::new(&skeleton, &[ChannelInput {
                        joint: cut,
                        path,
                        interpolation,
                        times: &times,
                        values: &values,
                    }], cut == 2);
                    if let Ok(clip) = clip {
                        let _ = Pose::at(&skeleton, &clip, time as f64);
                    }
                }
            }
            let _ = values;
            let weights = take(120, joints.len());
            if let Ok(skin) = Skin::new(&skeleton, &joints, &weights) {
                let m = skin.vertex_count();
                let (mut p, mut q) = (vec![0.0; 3 * m], vec![0.0; 3 * m]);
                let rest = take(0, 3 * m);
                let _ = skin.deform(&Pose::rest(&skeleton), &rest, &rest, &mut p, &mut q);
            }
        }
    }
}

#[test]
fn trs_is_translation_rotation_scale() {
    let trs = Trs {
        translation: DVec3::new(1.0, 2.0, 3.0),
        rotation: DQuat::from_rotation_z(std::f64::consts::FRAC_PI_2),
        scale: DVec3::new(2.0, 1.0, 1.0),
    };
    // x scaled by 2, turned onto y, moved.
    let p = trs.matrix() * DVec4::new(1.0, 0.0, 0.0, 1.0);
    assert!(p.truncate().distance(DVec3::new(1.0, 4.0, 3.0)) < 1e-12);
}
