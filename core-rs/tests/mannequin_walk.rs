//! The mannequin's rig (docs/model.md §14, §20), measured from outside: its skeleton at rest, the
//! capsules riding their joints through the built-in walk, the walk's loop and motion, the
//! default cape's skin, and the standing mannequin's distance and push-out unchanged.

use billow_core::body::{
    body_distance, capsules_distance, push_out, push_out_of_capsules, smooth_body_distance,
    smooth_body_distance_and_gradient, Capsule, BODY, CLEARANCE, EASE,
};
use billow_core::skeleton::mannequin::{self, CAPSULE_JOINTS, HIPS, JOINT_COUNT, LIMBS};
use billow_core::skeleton::{Clip, Pose, Skeleton, SkeletonError};
use billow_core::{Params, Template};
use glam::{Mat4, Vec3};

fn rig() -> (Skeleton, Clip) {
    (mannequin::skeleton(), mannequin::walk())
}

/// The capsules at `time` of the walk.
fn posed_at(skeleton: &Skeleton, clip: &Clip, time: f64) -> (Pose, Vec<Capsule>) {
    let pose = Pose::at(skeleton, clip, time);
    let mut capsules = BODY.to_vec();
    mannequin::pose_body(&pose, &mut capsules).unwrap();
    (pose, capsules)
}

/// Times spread over two cycles, f32 values (as a player's clock gives them).
fn times() -> impl Iterator<Item = f64> {
    (0..96).map(|k| (k as f32 * (2.0 / 96.0) + 0.003) as f64)
}

#[test]
fn the_joints_have_the_humanoid_names_common_rigs_use() {
    let skeleton = mannequin::skeleton();
    assert_eq!(skeleton.joint_count(), JOINT_COUNT);
    let names = [
        "hips",
        "spine",
        "chest",
        "neck",
        "head",
        "leftShoulder",
        "leftUpperArm",
        "leftLowerArm",
        "leftHand",
        "rightShoulder",
        "rightUpperArm",
        "rightLowerArm",
        "rightHand",
        "leftUpperLeg",
        "leftLowerLeg",
        "leftFoot",
        "rightUpperLeg",
        "rightLowerLeg",
        "rightFoot",
    ];
    for name in names {
        assert!(skeleton.find(name).is_some(), "{name}");
    }
    assert_eq!(skeleton.parent(HIPS), None);
    // The avatar's own left is +x (glTF, VRM): the left arm joint lies there.
    let rest = Pose::rest(&skeleton);
    let left = skeleton.find("leftUpperArm").unwrap();
    assert!(rest.globals()[left].w_axis.x > 0.2);
}

#[test]
fn at_rest_the_skinning_is_the_identity_and_the_posed_body_is_the_standing_one() {
    let skeleton = mannequin::skeleton();
    let pose = Pose::rest(&skeleton);
    for (j, s) in pose.skinning().iter().enumerate() {
        // f32 rounding of G · G⁻¹ at heights below 2 m: a few ulps.
        assert!(s.abs_diff_eq(Mat4::IDENTITY, 1e-6), "joint {j}: {s}");
    }
    let mut capsules = vec![
        Capsule {
            a: Vec3::ZERO,
            b: Vec3::ZERO,
            radius: 0.0
        };
        BODY.len()
    ];
    mannequin::pose_body(&pose, &mut capsules).unwrap();
    for (i, (posed, rest)) in capsules.iter().zip(BODY).enumerate() {
        assert!(posed.a.abs_diff_eq(rest.a, 1e-6), "capsule {i}");
        assert!(posed.b.abs_diff_eq(rest.b, 1e-6), "capsule {i}");
        assert_eq!(posed.radius, rest.radius);
    }
}

#[test]
fn each_capsule_lies_at_its_joint_and_moves_rigidly_with_it() {
    let (skeleton, clip) = rig();
    let rest = Pose::rest(&skeleton);
    let origin = |pose: &Pose, j: usize| pose.globals()[j].w_axis.truncate().as_vec3();
    for (i, &j) in CAPSULE_JOINTS.iter().enumerate() {
        // Each limb's capsule (BODY from 6 on) has its axis within 5 cm of its joint (at its
        // upper end; the foot's runs 4.5 cm under the ankle): it is bound to the bone it lies
        // along. The torso's lie on their joint's bone, within 20 cm of the joint (the
        // shoulders' axis is 19 cm above the chest joint).
        let o = origin(&rest, j);
        let axis = Capsule {
            radius: 0.0,
            ..BODY[i]
        };
        let (near, limit) = if i >= 6 {
            (axis.distance(o), 0.05)
        } else {
            (axis.distance(o), 0.2)
        };
        assert!(near < limit, "capsule {i}: {near} m from joint {j}");
    }
    let mut checked = 0;
    for t in times() {
        let (pose, capsules) = posed_at(&skeleton, &clip, t);
        for (i, (posed, &j)) in capsules.iter().zip(&CAPSULE_JOINTS).enumerate() {
            let (o0, o) = (origin(&rest, j), origin(&pose, j));
            for (p0, p) in [(BODY[i].a, posed.a), (BODY[i].b, posed.b)] {
                let drift = (p.distance(o) - p0.distance(o0)).abs();
                assert!(drift < 1e-5, "t {t}, capsule {i}: {drift}");
                checked += 1;
            }
            let length = (posed.a.distance(posed.b) - BODY[i].a.distance(BODY[i].b)).abs();
            assert!(length < 1e-5, "t {t}, capsule {i}: length off by {length}");
        }
    }
    assert_eq!(checked, 96 * 2 * BODY.len());
}

#[test]
fn the_walk_loops_exactly() {
    let (skeleton, clip) = rig();
    assert!(clip.looping());
    assert_eq!(clip.duration(), 1.0);
    let (p0, c0) = posed_at(&skeleton, &clip, 0.0);
    let (p1, c1) = posed_at(&skeleton, &clip, 1.0);
    assert_eq!(p0.skinning(), p1.skinning());
    assert_eq!(c0, c1);
    // And at f32 times t and t + 1 s (exact sums: see Clip::clip_time).
    for k in 0..40 {
        let t = (k as f32 * 0.0247f32) as f64;
        let (a, ca) = posed_at(&skeleton, &clip, t);
        let (b, cb) = posed_at(&skeleton, &clip, t + 1.0);
        assert_eq!(a.skinning(), b.skinning(), "t {t}");
        assert_eq!(ca, cb, "t {t}");
    }
    // The keys meet smoothly at the loop's seam: the pose just before 1 s is near the pose at 0
    // (a foot moves at most ~3 m/s in a walk: 1 ms moves it under 5 mm).
    let (_, before) = posed_at(&skeleton, &clip, 0.999);
    for (i, (a, b)) in before.iter().zip(&c0).enumerate() {
        assert!(
            a.a.distance(b.a) < 5e-3 && a.b.distance(b.b) < 5e-3,
            "capsule {i}"
        );
    }
}

#[test]
fn the_legs_swing_the_arms_swing_opposite_and_the_hips_bob_in_place() {
    let (skeleton, clip) = rig();
    let rest = Pose::rest(&skeleton);
    let foot = |c: &[Capsule], i: usize| (c[i].a + c[i].b) * 0.5;
    // BODY's order: 10 right foot, 11 left foot, 12 right upper arm's shoulder end, 16/17 hands.
    let (mut foot_min, mut foot_max) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    let (mut hips_low, mut hips_high) = (f64::MAX, f64::MIN);
    let mut opposite = 0;
    let samples = 64;
    for k in 0..samples {
        let t = k as f64 / samples as f64;
        let (pose, c) = posed_at(&skeleton, &clip, t);
        let f = foot(&c, 11);
        foot_min = foot_min.min(f);
        foot_max = foot_max.max(f);
        let hips = pose.globals()[HIPS].w_axis;
        hips_low = hips_low.min(hips.y);
        hips_high = hips_high.max(hips.y);
        // In place: the root never travels forward (root motion is the clip's travel).
        assert_eq!(hips.z, rest.globals()[HIPS].w_axis.z, "t {t}");
        // The left hand and the left foot move opposite ways along z, relative to rest.
        let hand = foot(&c, 17).z - foot(BODY, 17).z;
        let leg = f.z - foot(BODY, 11).z;
        if hand * leg < 0.0 {
            opposite += 1;
        }
    }
    let swing = foot_max.z - foot_min.z;
    assert!(swing > 0.15, "the left foot swings {swing} m along z");
    // The bob is ±2 cm: 4 cm from lowest to highest, within the keys' spline error.
    let bob = hips_high - hips_low;
    assert!((0.035..0.045).contains(&bob), "the hips bob {bob} m");
    // The arm swings against the leg except near the turning points.
    assert!(opposite > samples * 3 / 4, "{opposite} of {samples}");
}

/// The distance between segments ab and cd, by 400 samples of ab against cd exactly (an
/// overestimate by at most ab's length / 800).
fn segment_distance(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> f32 {
    let cd = Capsule {
        a: c,
        b: d,
        radius: 0.0,
    };
    (0..=400)
        .map(|k| cd.distance(a.lerp(b, k as f32 / 400.0)))
        .fold(f32::INFINITY, f32::min)
}

#[test]
fn the_thighs_never_pass_through_each_other() {
    let (skeleton, clip) = rig();
    // BODY's order: 6 right thigh, 7 left thigh.
    let sum = BODY[6].radius + BODY[7].radius;
    let mut closest = f32::INFINITY;
    for t in times() {
        let (_, c) = posed_at(&skeleton, &clip, t);
        closest = closest.min(segment_distance(c[6].a, c[6].b, c[7].a, c[7].b));
    }
    // A centimetre of overlap would be the thighs' skins touching, not passing through.
    assert!(
        closest > sum - 0.01,
        "thigh axes {closest} m apart, radii {sum}"
    );
}

#[test]
fn the_built_in_clips_list_the_walk_and_its_travel() {
    let clips = mannequin::clips();
    assert_eq!(clips.len(), 1);
    let walk = &clips[0];
    assert_eq!(walk.name, "Walk");
    assert_eq!(walk.travel, Vec3::new(0.0, 0.0, 1.3));
    assert!(walk.clip.looping());
    assert_eq!(walk.clip.duration(), 1.0);
}

#[test]
fn the_default_cape_rides_the_torso_never_a_limb() {
    // The default scene's cape (Params::default().resolution vertices).
    let template = Template::default_cape(Params::default().resolution as usize);
    let skin = mannequin::cape_skin(template.positions(), template.pinned()).unwrap();
    assert_eq!(skin.vertex_count(), template.vertex_count());
    let chest = mannequin::skeleton().find("chest").unwrap() as u16;
    for (v, (j, w)) in skin.joints().iter().zip(skin.weights()).enumerate() {
        let sum: f32 = w.iter().sum();
        assert!((sum - 1.0).abs() < 1e-6, "vertex {v}: {sum}");
        for k in 0..4 {
            if w[k] > 0.0 {
                assert!(
                    !LIMBS.contains(&(j[k] as usize)),
                    "vertex {v} on joint {}",
                    j[k]
                );
            }
        }
        if template.pinned()[v] {
            assert_eq!((j[0], w[0]), (chest, 1.0), "pinned vertex {v}");
        }
    }
    // Smooth over the cape: across any edge of the default cape at most a third of the weight
    // changes hands, and no faster than the rule's steepest smoothstep, two joints trading
    // 1.5 / 0.3 m each: 10 a metre.
    let index = template.indices();
    let (mut worst, mut steepest) = (0.0f32, 0.0f32);
    for tri in index.chunks_exact(3) {
        for e in 0..3 {
            let (u, v) = (tri[e] as usize, tri[(e + 1) % 3] as usize);
            let mut dense = [[0.0f32; JOINT_COUNT]; 2];
            for (d, x) in dense.iter_mut().zip([u, v]) {
                for k in 0..4 {
                    d[skin.joints()[x][k] as usize] += skin.weights()[x][k];
                }
            }
            let l1: f32 = (0..JOINT_COUNT)
                .map(|j| (dense[0][j] - dense[1][j]).abs())
                .sum();
            worst = worst.max(l1);
            let length = template.positions()[u].distance(template.positions()[v]);
            steepest = steepest.max(l1 / length);
        }
    }
    assert!(worst < 1.0 / 3.0, "neighbours' weights differ by {worst}");
    assert!(
        steepest < 10.0 + 1e-3,
        "weights change by {steepest} a metre"
    );
    // At rest the skin changes nothing; in the walk the pinned band moves as the chest does.
    let (skeleton, clip) = rig();
    let rest: Vec<f32> = template
        .positions()
        .iter()
        .flat_map(|p| p.to_array())
        .collect();
    let mut out = vec![0.0f32; rest.len()];
    skin.deform(&Pose::rest(&skeleton), &rest, &[], &mut out, &mut [])
        .unwrap();
    let moved = rest
        .iter()
        .zip(&out)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f32::max);
    assert!(moved < 1e-5, "{moved}");
    let pose = Pose::at(&skeleton, &clip, 0.25);
    skin.deform(&pose, &rest, &[], &mut out, &mut []).unwrap();
    let m = pose.skinning()[chest as usize];
    for (v, p) in template.positions().iter().enumerate() {
        if template.pinned()[v] {
            let expected = m.transform_point3(*p);
            let got = Vec3::from_slice(&out[3 * v..3 * v + 3]);
            assert!(got.abs_diff_eq(expected, 1e-5), "pinned vertex {v}");
        }
    }
}

#[test]
fn wrong_inputs_are_refused_by_name() {
    let skeleton = mannequin::skeleton();
    let pose = Pose::rest(&skeleton);
    let mut short = BODY[..3].to_vec();
    assert_eq!(
        mannequin::pose_body(&pose, &mut short),
        Err(SkeletonError::LengthMismatch {
            what: "posed capsules",
            len: 3,
            expected: BODY.len()
        })
    );
    let positions = [Vec3::new(0.0, 1.0, -0.2), Vec3::new(0.0, f32::NAN, -0.2)];
    assert_eq!(
        mannequin::cape_skin(&positions, &[true]),
        Err(SkeletonError::LengthMismatch {
            what: "pinned flags",
            len: 1,
            expected: 2
        })
    );
    assert_eq!(
        mannequin::cape_skin(&positions, &[true, false]),
        Err(SkeletonError::VertexNotFinite {
            mesh: "cape",
            vertex: 1
        })
    );
}

/// The standing mannequin's distance, smooth distance and push-out as they were written before
/// they took the capsules as a slice (docs/model.md §14).
mod before {
    use super::*;

    pub fn body_distance(p: Vec3) -> f32 {
        BODY.iter()
            .map(|c| c.distance(p))
            .fold(f32::INFINITY, f32::min)
    }

    const BLEND: f32 = 0.03;

    pub fn smooth_body_distance_and_gradient(p: Vec3) -> (f32, Vec3) {
        let mut d = f32::INFINITY;
        let mut gradient = Vec3::ZERO;
        for c in BODY {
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

    pub fn push_out(p: Vec3) -> Vec3 {
        let (mut d, mut gradient) = smooth_body_distance_and_gradient(p);
        let target = eased_distance(d);
        let mut q = p;
        for iteration in 0..2 {
            if d >= target {
                break;
            }
            let Some(n) = gradient.try_normalize() else {
                break;
            };
            q += n * (target - d);
            if iteration == 0 {
                (d, gradient) = smooth_body_distance_and_gradient(q);
            }
        }
        q
    }
}

#[test]
fn the_standing_mannequin_is_unchanged_bit_for_bit() {
    // A fixed-seed linear congruential generator: points in a box around the body, most within
    // reach of the push-out.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    let mut pushed = 0;
    for _ in 0..20_000 {
        let p = Vec3::new(-0.45 + 0.9 * next(), 1.8 * next(), -0.3 + 0.5 * next());
        let d = before::body_distance(p);
        assert_eq!(body_distance(p).to_bits(), d.to_bits(), "{p}");
        assert_eq!(capsules_distance(BODY, p).to_bits(), d.to_bits(), "{p}");
        let (sd, sg) = before::smooth_body_distance_and_gradient(p);
        let (nd, ng) = smooth_body_distance_and_gradient(p);
        assert_eq!(
            (nd.to_bits(), ng.to_array()),
            (sd.to_bits(), sg.to_array()),
            "{p}"
        );
        assert_eq!(smooth_body_distance(p).to_bits(), sd.to_bits(), "{p}");
        let q = before::push_out(p);
        assert_eq!(push_out(p).to_array(), q.to_array(), "{p}");
        assert_eq!(
            push_out_of_capsules(BODY, p).to_array(),
            q.to_array(),
            "{p}"
        );
        if q != p {
            pushed += 1;
        }
    }
    // The comparison covers the push-out's moving branch, not only far points.
    assert!(pushed > 2_000, "{pushed}");
}

#[test]
fn the_posed_body_pushes_the_cloth_out_of_where_the_limbs_are() {
    let (skeleton, clip) = rig();
    let (_, c) = posed_at(&skeleton, &clip, 0.0);
    // At 0 the left foot is forward: a point on its posed axis is deep in the posed body, and
    // the same point is outside the standing one.
    let p = (c[11].a + c[11].b) * 0.5;
    assert!(body_distance(p) > 0.0, "{p} {}", body_distance(p));
    assert!(capsules_distance(&c, p) < -0.04);
    // 5 mm inside the posed foot (radius 4.5 cm), off its axis: pushed out of the posed body.
    let off_axis = (c[11].b - c[11].a).cross(Vec3::X).normalize();
    let q = push_out_of_capsules(&c, p + off_axis * 0.04);
    assert!(capsules_distance(&c, q) > 0.0, "{q}");
}
