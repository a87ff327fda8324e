//! A cape on an imported avatar's rig (docs/model.md §21.4): a skinned avatar built by the test
//! from the mannequin's capsules (each capsule's mesh on its joint), its skeleton and walk, the
//! body's capsules fitted to the mesh, the default cape bound to its surface. The fitted body
//! matches the capsules the mesh was made of, the cape plays the walk outside the posed body, its
//! band follows the chest rigidly, the loop closes bit for bit, and a clip the rig lacks is
//! refused or dropped.

mod common;

use billow_core::body::{capsules_distance, BODY};
use billow_core::motion::{fit_capsules, AvatarSkeleton, RigClip};
use billow_core::skeleton::mannequin::{self, CAPSULE_JOINTS, CHEST, HIPS, LIMBS, WALK};
use billow_core::skeleton::Skin;
use billow_core::{Animation, Body, MeshBody, Params, Template};
use common::avatar::{add_capsule, AvatarMesh, OpenEnds};
use glam::Vec3;
use std::sync::Arc;

/// The mannequin's capsules as one closed mesh, each capsule's vertices skinned wholly to its
/// joint, with the mannequin's skeleton and clips.
fn skinned_mannequin() -> (AvatarMesh, Skin, AvatarSkeleton) {
    let mut mesh = AvatarMesh::default();
    let mut joints = Vec::new();
    for (c, &j) in BODY.iter().zip(&CAPSULE_JOINTS) {
        let before = mesh.positions.len() / 3;
        add_capsule(&mut mesh, c, 32, 8, OpenEnds { a: false, b: false });
        let added = mesh.positions.len() / 3 - before;
        joints.extend(std::iter::repeat_n([j as u32, 0, 0, 0], added));
    }
    let n = joints.len();
    let joints: Vec<u32> = joints.into_iter().flatten().collect();
    let weights: Vec<f32> = (0..n).flat_map(|_| [1.0, 0.0, 0.0, 0.0]).collect();
    let skeleton = mannequin::skeleton();
    let skin = Skin::new(&skeleton, &joints, &weights).unwrap();
    let clips = mannequin::clips()
        .into_iter()
        .map(|c| RigClip {
            name: c.name.into(),
            clip: c.clip,
            travel: c.travel,
        })
        .collect();
    let rig = AvatarSkeleton::new(
        skeleton,
        clips,
        &mesh.positions,
        &mesh.indices,
        skin.clone(),
    )
    .unwrap();
    (mesh, skin, rig)
}

fn on_the_avatar(params: Params) -> (Animation, Arc<AvatarSkeleton>) {
    let (mesh, _, rig) = skinned_mannequin();
    let body = Arc::new(MeshBody::new(&mesh.positions, &mesh.indices).unwrap());
    let rig = Arc::new(rig);
    let template = Template::default_cape(3000);
    let a =
        Animation::with_skeleton(template, Body::Mesh(body), Some(rig.clone()), params).unwrap();
    (a, rig)
}

fn walking() -> Params {
    Params {
        clip: WALK.into(),
        ..Params::default()
    }
}

#[test]
fn the_fitted_body_is_the_capsules_the_mesh_was_made_of() {
    let (mesh, skin, rig) = skinned_mannequin();
    let points: Vec<Vec3> = mesh
        .positions
        .chunks_exact(3)
        .map(Vec3::from_slice)
        .collect();
    let (capsules, riders) = fit_capsules(&points, &skin, mannequin::JOINT_COUNT);
    assert_eq!(rig.capsules().0, &capsules[..]);
    // One capsule per joint that skins a capsule's mesh alone: the chest skins two (its own and
    // the shoulders'), so its fit is a compromise; every other is the capsule it was made of.
    let mut matched = 0;
    for (c, &j) in capsules.iter().zip(&riders) {
        let made: Vec<_> = BODY
            .iter()
            .zip(&CAPSULE_JOINTS)
            .filter(|(_, &k)| k == j)
            .collect();
        assert!(!made.is_empty(), "joint {j} skins no capsule");
        if made.len() > 1 {
            continue;
        }
        let original = made[0].0;
        let ends = (c.a.distance(original.a) + c.b.distance(original.b))
            .min(c.a.distance(original.b) + c.b.distance(original.a));
        assert!(ends < 0.02, "joint {j}: ends {ends} m from the capsule's");
        assert!(
            (c.radius - original.radius).abs() < 0.003,
            "joint {j}: radius {} vs {}",
            c.radius,
            original.radius
        );
        matched += 1;
    }
    assert!(matched >= 15, "{matched}");
    assert_eq!(rig.chest_and_root(), (CHEST, HIPS));
}

#[test]
fn the_cape_plays_the_walk_outside_the_posed_body_with_its_band_on_the_chest() {
    let (mut a, _) = on_the_avatar(walking());
    let rest = a.template().positions().to_vec();
    let pinned = a.template().pinned().to_vec();
    let skin = a.rig().expect("the avatar's rig").skin().clone();
    // The bound cape never rides a limb, and its band rides one blend.
    for w in skin.joints().iter().zip(skin.weights()) {
        for (&j, &x) in w.0.iter().zip(w.1) {
            assert!(
                x == 0.0 || !LIMBS.contains(&(j as usize)),
                "a cape vertex on limb joint {j}"
            );
        }
    }
    let (mut inside, mut closest, mut band) = (0, f32::MAX, 0.0f32);
    for _ in 0..60 {
        let motion = a.motion().expect("the walk plays on the avatar's rig");
        let body = motion.posed_capsules().to_vec();
        let mats = motion.pose().skinning().to_vec();
        for (v, p) in a.positions().chunks_exact(3).enumerate() {
            let y = Vec3::from_slice(p);
            let d = capsules_distance(&body, y);
            closest = closest.min(d);
            inside += (d < 0.0) as usize;
            if pinned[v] {
                band = band.max(y.distance(skin.point(&mats, v, rest[v])));
            }
        }
        a.step();
    }
    println!("on the imported rig: {inside} vertex-frames inside the posed body, closest {closest:.4} m, band within {band:.2e} m of its bones");
    assert_eq!(inside, 0);
    assert!(band <= 1e-3, "{band}");
}

#[test]
fn a_loop_of_the_walk_closes_bit_for_bit_on_the_avatar() {
    let (mut a, _) = on_the_avatar(Params {
        loop_frames: 30,
        ..walking()
    });
    let start = a.positions().to_vec();
    a.seek(30);
    assert_eq!(a.positions(), &start[..]);
}

#[test]
fn a_clip_the_rig_lacks_is_refused_and_a_new_body_drops_the_clip() {
    let (mut a, rig) = on_the_avatar(walking());
    let error = a
        .set_params(Params {
            clip: "Run".into(),
            ..walking()
        })
        .unwrap_err();
    assert!(
        error.to_string().starts_with("clip: no clip named \"Run\""),
        "{error}"
    );
    assert_eq!(a.params().clip, WALK);
    // The avatar's skeleton taken away: the character stands, the cape rides nothing.
    a.set_avatar_skeleton(None);
    assert!(a.motion().is_none() && a.rig().is_none());
    assert_eq!(a.params().clip, "");
    // Given back, the clip can be played again.
    a.set_avatar_skeleton(Some(rig));
    a.set_params(walking()).unwrap();
    assert!(a.motion().is_some());
}
