//! The default cape fitted from an avatar's skeleton (docs/model.md §16): on the mannequin's
//! meshed capsules with joints named as the common rigs name them, where the bones are and
//! where they are not plausible.

mod common;

use billow_core::body::{FitSource, Joint, MeshBody, SkeletonProblem, CLEARANCE};
use billow_core::Template;
use common::avatar::{brute_winding, closed_mannequin, AvatarMesh};
use glam::Vec3;
use std::sync::{Arc, OnceLock};

fn closed() -> &'static (AvatarMesh, Arc<MeshBody>) {
    static CLOSED: OnceLock<(AvatarMesh, Arc<MeshBody>)> = OnceLock::new();
    CLOSED.get_or_init(|| {
        // Coarser than tests/body_field.rs's (12 around, 3 rings): the fit reads distances to a
        // few centimetres, not the field's error.
        let mesh = closed_mannequin(12, 3);
        let body = MeshBody::new(&mesh.positions, &mesh.indices).unwrap();
        (mesh, Arc::new(body))
    })
}

fn joint(name: &str, p: [f32; 3]) -> Joint {
    Joint {
        name: name.into(),
        position: Vec3::from_array(p),
    }
}

/// A Mixamo skeleton on the mannequin: its joints where its capsules put them (the neck at the
/// bottom of the neck's axis, the upper arms where the arms' capsules start), with the arm's
/// further joints and a head that the fit must pass over. The avatar's left is +x.
fn mixamo(neck: [f32; 3], left: [f32; 3], right: [f32; 3]) -> Vec<Joint> {
    vec![
        joint("mixamorig:Hips", [0.0, 0.93, 0.0]),
        joint("mixamorig:Spine", [0.0, 1.05, 0.0]),
        joint("mixamorig:Spine2", [0.0, 1.27, 0.0]),
        joint("mixamorig:Neck", neck),
        joint("mixamorig:Head", [0.0, 1.6, 0.01]),
        joint("mixamorig:LeftShoulder", [0.05, 1.4, 0.0]),
        joint("mixamorig:LeftArm", left),
        joint("mixamorig:LeftForeArm", [0.26, 1.09, 0.0]),
        joint("mixamorig:RightShoulder", [-0.05, 1.4, 0.0]),
        joint("mixamorig:RightArm", right),
        joint("mixamorig:RightForeArm", [-0.26, 1.09, 0.0]),
    ]
}

const NECK: [f32; 3] = [0.0, 1.44, 0.0];
const LEFT: [f32; 3] = [0.225, 1.37, 0.0];
const RIGHT: [f32; 3] = [-0.225, 1.37, 0.0];

/// How many of the fitted default cape's vertices (at `resolution`) are inside the avatar by
/// brute-force winding number, checked where the field does not rule them out.
fn cape_vertices_inside(
    mesh: &AvatarMesh,
    body: &MeshBody,
    fit: &billow_core::CapeFit,
    resolution: usize,
) -> (usize, f32) {
    let template = Template::default_cape(resolution).fitted(fit);
    let mut inside = 0;
    let mut closest = f32::INFINITY;
    for &p in template.positions() {
        let d = body.distance(p);
        closest = closest.min(d);
        // The field's distance is within 5 mm of the truth (tests/body_field.rs).
        if d < 0.005 && brute_winding(mesh, p).abs() >= 0.5 {
            inside += 1;
        }
    }
    (inside, closest)
}

#[test]
fn the_mannequins_own_joints_fit_the_cape_as_it_hangs_on_the_mannequin() {
    let (mesh, body) = closed();
    let fit = body.fit(&mixamo(NECK, LEFT, RIGHT));
    println!("{fit:?}");
    assert_eq!(
        fit.from,
        FitSource::Skeleton,
        "{:?}",
        fit.problem.map(|p| p.to_string())
    );
    let bones = fit.bones.as_ref().unwrap();
    assert_eq!(bones.neck, "mixamorig:Neck");
    assert_eq!(
        bones.shoulders,
        ["mixamorig:LeftArm".to_string(), "mixamorig:RightArm".into()]
    );
    // The joints are the mannequin's, so the scale is 1 and the cape does not move in x or y
    // (f32 rounding of 0.45 / 0.45 and of 1.37 − 1.37).
    assert!((fit.fit.scale - 1.0).abs() < 1e-6, "{:?}", fit.fit);
    assert!(fit.fit.translation.x.abs() < 1e-6 && fit.fit.translation.y.abs() < 1e-6);
    // In depth it is moved back at most to the clearance from the mannequin's meshed capsules,
    // whose facets lie up to 1.4 cm inside the capsules (12 around: r·(1 − cos 15°) on the
    // 11.5 cm chest, with 3 rings a little more on the shoulders' ends).
    assert!(
        fit.fit.translation.z <= 0.0 && fit.fit.translation.z > -0.02,
        "{:?}",
        fit.fit
    );
    let (inside, closest) = cape_vertices_inside(mesh, body, &fit.fit, 6000);
    assert_eq!(inside, 0);
    println!("closest vertex at rest: {closest} m");
}

#[test]
fn bones_not_where_the_mesh_puts_the_shoulders_place_the_cape_by_the_bones() {
    let (mesh, body) = closed();
    // Narrower and lower shoulders than the mesh's: the arms start 19 cm out, 4 cm lower, the
    // neck 2 cm lower. Every joint is still inside the mannequin's capsules.
    let (left, right) = ([0.19, 1.33, 0.0], [-0.19, 1.33, 0.0]);
    let fit = body.fit(&mixamo([0.0, 1.42, 0.0], left, right));
    assert_eq!(
        fit.from,
        FitSource::Skeleton,
        "{:?}",
        fit.problem.map(|p| p.to_string())
    );
    let mesh_fit = body.shoulder_fit();
    let scale = 0.38 / 0.45;
    assert!((fit.fit.scale - scale).abs() < 1e-5, "{:?}", fit.fit);
    // The mannequin's upper-arm joints land on the bones in x and y (f32 rounding), and not
    // where the mesh's fit puts them (its scale is 1 to within 5 mm in 1.73 m).
    for (mannequin, bone) in [LEFT, RIGHT].into_iter().zip([left, right]) {
        let at = fit.fit.apply(Vec3::from_array(mannequin));
        let bone = Vec3::from_array(bone);
        assert!(
            (at.x - bone.x).abs() < 1e-5 && (at.y - bone.y).abs() < 1e-5,
            "{at} vs {bone}"
        );
        let guessed = mesh_fit.apply(Vec3::from_array(mannequin));
        assert!((guessed.x - bone.x).abs() > 0.03, "{guessed} vs {bone}");
    }
    // Smaller and lower, the cape starts inside the chest: it is moved back until every vertex
    // is outside, at every resolution (the check's 4000 vertices stand for all of them).
    let bones = fit.bones.as_ref().unwrap();
    println!("{fit:?}");
    assert!(bones.moved_back > 0.0);
    for resolution in [400, 1500, 6000, 20_000] {
        let (inside, closest) = cape_vertices_inside(mesh, body, &fit.fit, resolution);
        assert_eq!(inside, 0, "{resolution}");
        // The check keeps its vertices at the clearance; others lie between them, within the
        // field's 5 mm error and the 1.7 cm spacing's sag.
        assert!(closest > CLEARANCE - 0.005, "{resolution}: {closest}");
    }
}

#[test]
fn a_scaled_and_moved_avatar_and_skeleton_fit_the_cape_scaled_and_moved() {
    let (mesh, _) = closed();
    let (scale, shift) = (1.2f32, Vec3::new(0.3, 0.1, -0.2));
    let moved = mesh.transformed(scale, shift);
    let body = MeshBody::new(&moved.positions, &moved.indices).unwrap();
    let at = |p: [f32; 3]| (Vec3::from_array(p) * scale + shift).to_array();
    // Unreal's names this time, with the twist joints that lie along the arm.
    let joints = vec![
        joint("spine_03", at([0.0, 1.27, 0.0])),
        joint("neck_01", at(NECK)),
        joint("clavicle_l", at([0.03, 1.42, 0.0])),
        joint("upperarm_l", at(LEFT)),
        joint("upperarm_twist_01_l", at([0.24, 1.25, 0.0])),
        joint("clavicle_r", at([-0.03, 1.42, 0.0])),
        joint("upperarm_r", at(RIGHT)),
        joint("upperarm_twist_01_r", at([-0.24, 1.25, 0.0])),
    ];
    let fit = body.fit(&joints);
    assert_eq!(
        fit.from,
        FitSource::Skeleton,
        "{:?}",
        fit.problem.map(|p| p.to_string())
    );
    assert!((fit.fit.scale - scale).abs() < 1e-5, "{:?}", fit.fit);
    let mannequin = closed().1.fit(&mixamo(NECK, LEFT, RIGHT)).fit;
    // The same point of the cape lands on the same point of the moved avatar; the move back is
    // measured on each mesh's own facets, to within a few millimetres.
    let neck = Vec3::new(0.0, 1.46, -0.1);
    let expected = mannequin.apply(neck) * scale + shift;
    assert!(
        fit.fit.apply(neck).distance(expected) < 0.005,
        "{} vs {expected}",
        fit.fit.apply(neck)
    );
}

#[test]
fn without_a_neck_joint_the_top_of_the_spine_stands_in() {
    let (_, body) = closed();
    let joints = vec![
        joint("Hips", [0.0, 0.93, 0.0]),
        joint("Spine", [0.0, 1.05, 0.0]),
        joint("Chest", [0.0, 1.2, 0.0]),
        joint("UpperChest", [0.0, 1.3, 0.0]),
        joint("LeftUpperArm", LEFT),
        joint("RightUpperArm", RIGHT),
    ];
    let fit = body.fit(&joints);
    assert_eq!(
        fit.from,
        FitSource::Skeleton,
        "{:?}",
        fit.problem.map(|p| p.to_string())
    );
    assert_eq!(fit.bones.unwrap().neck, "UpperChest");
}

/// What a case's problem must match.
type Expected = fn(&SkeletonProblem) -> bool;

#[test]
fn implausible_skeletons_fall_back_to_the_mesh_with_the_reason() {
    let (_, body) = closed();
    let mesh_fit = body.shoulder_fit();
    let centimetres = |p: [f32; 3]| p.map(|c| 100.0 * c);
    let cases: Vec<(&str, Vec<Joint>, Expected)> = vec![
        ("no joints", vec![], |p| *p == SkeletonProblem::NoJoints),
        (
            "no neck or spine",
            vec![
                joint("LeftArm", LEFT),
                joint("RightArm", RIGHT),
                joint("Head", [0.0, 1.6, 0.0]),
            ],
            |p| matches!(p, SkeletonProblem::NoNeck { joints: 3 }),
        ),
        (
            "no right arm",
            mixamo(NECK, LEFT, RIGHT)
                .into_iter()
                .filter(|j| !j.name.contains("Right"))
                .collect(),
            |p| matches!(p, SkeletonProblem::NoShoulder { side: "right", .. }),
        ),
        (
            "mirrored",
            mixamo(NECK, RIGHT, LEFT),
            |p| matches!(p, SkeletonProblem::NotBesideNeck { name } if name == "mixamorig:LeftArm"),
        ),
        (
            "one shoulder 15 cm up",
            mixamo(NECK, [0.225, 1.52, 0.0], RIGHT),
            |p| matches!(p, SkeletonProblem::NotLevel { .. }),
        ),
        (
            "the neck joint in the head",
            mixamo([0.0, 1.8, 0.0], LEFT, RIGHT),
            |p| matches!(p, SkeletonProblem::NeckAway { .. }),
        ),
        (
            "a skeleton in centimetres",
            mixamo(centimetres(NECK), centimetres(LEFT), centimetres(RIGHT)),
            |p| matches!(p, SkeletonProblem::OutsideBody { name, .. } if name == "mixamorig:Neck"),
        ),
        (
            "the arms starting in the chest",
            mixamo(NECK, [0.06, 1.37, 0.0], [-0.06, 1.37, 0.0]),
            |p| matches!(p, SkeletonProblem::WidthOffMesh { .. }),
        ),
    ];
    for (what, joints, expected) in cases {
        let fit = body.fit(&joints);
        let problem = fit.problem.clone().expect(what);
        println!("{what}: {problem}");
        assert_eq!(fit.from, FitSource::Mesh, "{what}");
        assert!(expected(&problem), "{what}: {problem:?}");
        assert_eq!(fit.fit, mesh_fit, "{what}");
        assert_eq!(fit.bones, None, "{what}");
    }
}
