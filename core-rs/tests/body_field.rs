//! The avatar's body as a signed distance field (docs/model.md §10), against brute force on test
//! avatars built here from the mannequin's capsules: a closed multi-part one (every capsule a
//! closed mesh, overlapping its neighbours) and an open one (no head or hands, holes at the neck
//! and the wrists).

mod common;

use billow_core::body::{body_distance, BodyError, CapeFit, MeshBody, CLEARANCE, EASE};
use billow_core::presets::presets;
use billow_core::{Animation, Body, Params, Template};
use common::avatar::{brute_distance, brute_winding, closed_mannequin, open_mannequin, AvatarMesh};
use common::TestRng;
use glam::Vec3;
use std::sync::{Arc, OnceLock};

/// Test avatars of about 5k triangles: 16 vertices around each capsule, 4 latitudes per half.
const AROUND: usize = 16;
const RINGS: usize = 4;

fn closed() -> &'static (AvatarMesh, Arc<MeshBody>) {
    static CLOSED: OnceLock<(AvatarMesh, Arc<MeshBody>)> = OnceLock::new();
    CLOSED.get_or_init(|| {
        let mesh = closed_mannequin(AROUND, RINGS);
        let body = MeshBody::new(&mesh.positions, &mesh.indices).unwrap();
        (mesh, Arc::new(body))
    })
}

fn open() -> &'static (AvatarMesh, Arc<MeshBody>) {
    static OPEN: OnceLock<(AvatarMesh, Arc<MeshBody>)> = OnceLock::new();
    OPEN.get_or_init(|| {
        let mesh = open_mannequin(AROUND, RINGS);
        let body = MeshBody::new(&mesh.positions, &mesh.indices).unwrap();
        (mesh, Arc::new(body))
    })
}

/// Points spread over the avatar's box and 5 cm around it (uniformly), and as many within 3 cm
/// of its surface (on the capsules, jittered), where the push-out works.
fn sample_points(body: &MeshBody, count: usize, seed: u64) -> Vec<Vec3> {
    let mut rng = TestRng(seed);
    let (lo, hi) = body.bounds();
    let (lo, hi) = (lo - Vec3::splat(0.05), hi + Vec3::splat(0.05));
    let mut points = Vec::with_capacity(count);
    while points.len() < count {
        let p = Vec3::new(
            rng.range(lo.x as f64, hi.x as f64) as f32,
            rng.range(lo.y as f64, hi.y as f64) as f32,
            rng.range(lo.z as f64, hi.z as f64) as f32,
        );
        if points.len() % 2 == 0 || body_distance(p).abs() < 0.03 {
            points.push(p);
        }
    }
    points
}

/// Compares the field's side and distance with brute force at `count` points; returns the
/// largest distance error within the band and how many points were compared.
fn compare(mesh: &AvatarMesh, body: &MeshBody, count: usize, seed: u64) -> (f64, usize) {
    let mut worst = 0.0f64;
    let mut compared = 0;
    for p in sample_points(body, count, seed) {
        let w = brute_winding(mesh, p);
        let unsigned = brute_distance(mesh, p);
        let inside = w.abs() >= 0.5;
        let truth = if inside { -unsigned } else { unsigned };
        let field = body.distance(p) as f64;
        // Near a hole the winding number passes ½ smoothly; the sides there are a matter of
        // rounding, not of the field.
        let clear = (w.abs() - 0.5).abs() > 0.15;
        // Within SIDE_MARGIN of the surface the interpolated distance may cross zero a little
        // early or late (the error below).
        if clear && unsigned > SIDE_MARGIN {
            assert_eq!(
                field < 0.0,
                inside,
                "{p}: winding {w:.3}, distance {truth:.4}, field {field:.4}"
            );
            compared += 1;
        }
        if unsigned < (body.band() - body.cell_size()) as f64 {
            worst = worst.max((field - truth).abs());
        }
    }
    (worst, compared)
}

/// The field's distance error bound within the band (metres): half a cell, the most trilinear
/// interpolation can be off between two nodes whose distances are exact, where the surface turns
/// within a cell (the creases where the capsules meet, the poles of the coarse capsule meshes).
const DISTANCE_ERROR: f64 = 0.005;
/// Points at least this far from the surface (the distance error bound) get the right side.
const SIDE_MARGIN: f64 = DISTANCE_ERROR;

#[test]
fn the_closed_multi_part_avatar_inside_and_distance_match_brute_force() {
    let (mesh, body) = closed();
    let (worst, compared) = compare(mesh, body, 800, 7);
    println!("closed: {compared} sides compared, worst distance error {worst:.5} m");
    // Most of the 800 points (three quarters) are farther than the margin from the surface.
    assert!(compared > 600, "{compared}");
    assert!(worst <= DISTANCE_ERROR, "{worst}");
}

#[test]
fn the_open_avatar_inside_and_distance_match_brute_force() {
    let (mesh, body) = open();
    let (worst, compared) = compare(mesh, body, 800, 11);
    println!("open: {compared} sides compared, worst distance error {worst:.5} m");
    // As for the closed avatar: three quarters of the points.
    assert!(compared > 600, "{compared}");
    assert!(worst <= DISTANCE_ERROR, "{worst}");
    // Inside the open avatar lies within 2 cm of the capsules it was built from (the cape test
    // below relies on it): the holes' inside does not reach out of them.
    for p in sample_points(body, 400, 13) {
        if body_distance(p) >= 0.02 {
            assert!(brute_winding(mesh, p).abs() < 0.5, "{p}");
        }
    }
}

#[test]
fn the_push_out_has_no_crease() {
    let (_, body) = closed();
    // Lines into the body near the shoulders, the upper back and the neck, from 3 cm outside to
    // 1 cm inside, sampled every half millimetre.
    let step = 0.0005f32;
    let lines = [
        (Vec3::new(0.0, 1.46, -0.2), Vec3::Z),
        (Vec3::new(0.12, 1.5, -0.04), Vec3::new(-0.3, -1.0, 0.1)),
        (Vec3::new(-0.05, 1.3, -0.2), Vec3::new(0.2, 0.1, 1.0)),
        (Vec3::new(0.2, 1.42, -0.1), Vec3::new(-0.4, -0.5, 1.0)),
        (Vec3::new(0.0, 1.5, -0.15), Vec3::new(0.0, 0.0, 1.0)),
    ];
    let mut worst_mesh = 0.0f32;
    let mut worst_mannequin = 0.0f32;
    for (start, dir) in lines {
        let dir = dir.normalize();
        // Start 3 cm outside the surface along the line.
        let mut s = 0.0f32;
        while body.distance(start + dir * s) > 0.03 {
            s += step;
        }
        let crease = |push: &dyn Fn(Vec3) -> Vec3| {
            let q: Vec<Vec3> = (0..80)
                .map(|k| push(start + dir * (s + k as f32 * step)))
                .collect();
            let slopes: Vec<Vec3> = q.windows(2).map(|w| (w[1] - w[0]) / step).collect();
            slopes
                .windows(2)
                .map(|w| (w[1] - w[0]).length())
                .fold(0.0f32, f32::max)
        };
        let c = crease(&|p| body.push_out(p));
        println!(
            "line from {start} along {dir}: {c}, field at the end {}",
            body.distance(start + dir * (s + 79.0 * step))
        );
        worst_mesh = worst_mesh.max(c);
        worst_mannequin = worst_mannequin.max(crease(&billow_core::body::push_out));
    }
    println!(
        "largest slope change per half millimetre: mesh {worst_mesh}, mannequin {worst_mannequin}"
    );
    // A clamp to the clearance would change the slope by about 1 in one step (from following
    // the line to standing still along the normal); the ease alone changes it by
    // step / (2·EASE) ≈ 0.02 per step; the grid's cell faces add small kinks on top.
    let ease = step / (2.0 * EASE);
    assert!(worst_mesh < 5.0 * ease, "{worst_mesh}");
}

/// Counts the cape's vertex-frames inside the avatar by brute-force winding number, over 300
/// frames of every preset, on the vertices `candidate` does not rule out.
fn inside_over_every_preset(
    mesh: &AvatarMesh,
    body: &Arc<MeshBody>,
    fit: &CapeFit,
    candidate: impl Fn(Vec3) -> bool,
) {
    inside_over_every_preset_with(mesh, body, fit, candidate, |p| p)
}

/// [`inside_over_every_preset`], each preset's parameters changed by `adjust`.
fn inside_over_every_preset_with(
    mesh: &AvatarMesh,
    body: &Arc<MeshBody>,
    fit: &CapeFit,
    candidate: impl Fn(Vec3) -> bool,
    adjust: impl Fn(Params) -> Params,
) {
    // A coarse cape (400 vertices) keeps the frames quick in a debug build; the body sees the
    // same drape.
    let template = Template::default_cape(400).fitted(fit);
    for (name, params) in presets() {
        let mut a =
            Animation::with_body(template.clone(), Body::Mesh(body.clone()), adjust(params))
                .unwrap();
        let (mut inside, mut checked, mut closest) = (0, 0, f32::MAX);
        for _ in 0..300 {
            for p in a.positions().chunks_exact(3) {
                let p = Vec3::from_slice(p);
                // The field's own reading (no nearest query): the same as `distance` within
                // the band, where the closest vertex lies, and at least the band beyond it.
                closest = closest.min(body.distance_and_gradient(p).0);
                if candidate(p) {
                    checked += 1;
                    if brute_winding(mesh, p).abs() >= 0.5 {
                        inside += 1;
                    }
                }
            }
            a.step();
        }
        println!(
            "{name:>14}: {inside} vertex-frames inside, {checked} checked by brute force, closest {closest:.4} m by the field"
        );
        assert_eq!(inside, 0, "{name}");
        // The push-out keeps the field's distance at the clearance, less the field's error.
        assert!(
            closest > CLEARANCE - DISTANCE_ERROR as f32,
            "{name}: {closest}"
        );
    }
}

#[test]
fn no_cape_vertex_inside_the_closed_avatar_on_any_frame_of_any_preset() {
    let (mesh, body) = closed();
    // The capsule meshes lie inside their capsules, so only a point inside a capsule can be
    // inside the avatar.
    inside_over_every_preset(mesh, body, &body.shoulder_fit(), |p| body_distance(p) < 0.0);
}

#[test]
fn no_cape_vertex_inside_the_closed_avatar_at_the_fullest_fill() {
    // Swung away from the body by the fill (docs/model.md §17), with the strongest gusts: the
    // vertices near the avatar are measured against its field as the swing turns.
    let (mesh, body) = closed();
    let fullest = |p: Params| Params {
        fill: 1.0,
        gust_strength: 0.9,
        ..p
    };
    inside_over_every_preset_with(
        mesh,
        body,
        &body.shoulder_fit(),
        |p| body_distance(p) < 0.0,
        fullest,
    );
}

#[test]
fn no_cape_vertex_inside_the_open_avatar_on_any_frame_of_any_preset() {
    let (mesh, body) = open();
    // Headless, the open avatar is not a person's height, so the cape hangs where it does on
    // the mannequin. Its inside lies within 2 cm of the capsules (tested above).
    inside_over_every_preset(mesh, body, &CapeFit::IDENTITY, |p| body_distance(p) < 0.02);
}

#[test]
fn the_default_cape_fits_the_mannequin_as_it_is_and_follows_a_moved_avatar() {
    let (mesh, body) = closed();
    let fit = body.shoulder_fit();
    println!("{fit:?}");
    // The mannequin's meshed capsules are the mannequin to within the slices' spacing (4 mm)
    // and the polygons' inset (2 mm at 16 vertices around).
    assert!((fit.scale - 1.0).abs() < 0.005, "{fit:?}");
    assert!(fit.translation.length() < 0.005, "{fit:?}");
    // A taller avatar elsewhere: the cape grows with it and moves with it.
    let (scale, shift) = (1.15f32, Vec3::new(0.2, 0.05, -0.3));
    let moved = mesh.transformed(scale, shift);
    let moved = MeshBody::new(&moved.positions, &moved.indices).unwrap();
    let moved_fit = moved.shoulder_fit();
    println!("{moved_fit:?}");
    assert!((moved_fit.scale - scale * fit.scale).abs() < 0.005);
    // The same point of the cape lands on the same point of the moved avatar.
    let neck = Vec3::new(0.0, 1.46, -0.1);
    let expected = fit.apply(neck) * scale + shift;
    assert!(
        moved_fit.apply(neck).distance(expected) < 0.006,
        "{} vs {expected}",
        moved_fit.apply(neck)
    );
}

#[test]
fn the_mannequin_body_gives_what_animation_new_gives() {
    let template = Template::default_cape(800);
    let params = presets()[0].1.clone();
    let mut a = Animation::new(template.clone(), params.clone()).unwrap();
    let mut free = Animation::with_body(template.clone(), Body::None, params.clone()).unwrap();
    let mut b = Animation::with_body(template, Body::None, params).unwrap();
    b.set_body(Body::Mannequin);
    let mut pushed_frames = 0;
    for _ in 0..300 {
        assert!(a.positions() == b.positions(), "frame {}", a.frame());
        pushed_frames += (a.positions() != free.positions()) as u32;
        a.step();
        b.step();
        free.step();
    }
    // The default wind lays the cape on the shoulders now and then.
    assert!(pushed_frames > 0);
}

#[test]
fn bad_avatars_are_rejected_with_their_reason() {
    let tetra = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let faces = [0u32, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
    let message = |positions: &[f32], indices: &[u32]| {
        MeshBody::new(positions, indices).unwrap_err().to_string()
    };
    assert!(MeshBody::new(&tetra, &faces).is_ok());
    let mut nan = tetra;
    nan[7] = f32::NAN;
    assert_eq!(
        MeshBody::new(&nan, &faces).unwrap_err(),
        BodyError::NotFinite { vertex: 2 }
    );
    assert_eq!(
        message(&nan, &faces),
        "avatar vertex 2: a coordinate is NaN or infinite"
    );
    let mut inf = tetra;
    inf[0] = f32::INFINITY;
    assert_eq!(
        message(&inf, &faces),
        "avatar vertex 0: a coordinate is NaN or infinite"
    );
    assert_eq!(
        message(&tetra, &[0, 1, 4]),
        "avatar triangle 0: index 4 names no vertex"
    );
    assert_eq!(message(&tetra, &[]), "avatar: no triangles with an area");
    assert_eq!(
        message(&tetra, &[0, 1, 1]),
        "avatar: no triangles with an area"
    );
    assert_eq!(
        message(&tetra[..11], &faces),
        "avatar positions: length 11 is not a multiple of 3"
    );
    assert_eq!(
        message(&tetra, &faces[..4]),
        "avatar indices: length 4 is not a multiple of 3"
    );
    let too_many = vec![0u32; 3 * (billow_core::body::MAX_TRIANGLES + 1)];
    assert_eq!(
        message(&tetra, &too_many),
        "avatar: 2000001 triangles, more than the 2000000 allowed"
    );
    // The tetrahedron's base alone lies in the plane z = 0.
    assert_eq!(
        message(&tetra, &[0, 2, 1]),
        "avatar: flat, zero extent along z (a body must enclose a volume)"
    );
}

/// A cape-like sheet of points 2 mm apart behind the avatar, from 2 cm to about 20 cm from its
/// back, so that many lie beyond the band in the same few centimetres (where
/// `MeshBody::distances` searches them in clusters).
fn sheet_behind(body: &MeshBody) -> Vec<Vec3> {
    let (lo, hi) = body.bounds();
    let middle = 0.5 * (lo + hi);
    let mut points = Vec::new();
    for j in 0..120 {
        for i in 0..150 {
            points.push(Vec3::new(
                middle.x - 0.15 + 0.002 * i as f32,
                middle.y + 0.1 - 0.002 * j as f32,
                lo.z - 0.02 - 0.0015 * j as f32 - 0.0002 * i as f32,
            ));
        }
    }
    points
}

#[test]
fn many_distances_at_once_are_each_point_s_own_to_the_bit() {
    for (mesh, body) in [closed(), open()] {
        let points = sheet_behind(body);
        let batch = body.distances(points.iter().copied());
        let band = body.band();
        let beyond = batch.iter().filter(|d| d.abs() >= band).count();
        // Most of the sheet (its 2 cm nearest the back aside) lies beyond the band.
        assert!(beyond > points.len() / 2, "{beyond} of {}", points.len());
        for (&p, &d) in points.iter().zip(&batch) {
            assert_eq!(d.to_bits(), body.distance(p).to_bits(), "{p}");
        }
        // Beyond the band the distance is the closest triangle's, exactly: against brute force
        // in f64 on every 37th point, within f32's rounding of a distance under 0.5 m.
        for (&p, &d) in points.iter().zip(&batch).step_by(37) {
            if d.abs() >= band {
                let truth = brute_distance(mesh, p);
                assert!(
                    (d.abs() as f64 - truth).abs() < 1e-6,
                    "{p}: {d} against {truth}"
                );
            }
        }
        // A shorter search: the same values below its limit, ±the limit beyond.
        let limit = 0.06;
        let within = body.distances_within(points.iter().copied(), limit);
        for ((&p, &d), &w) in points.iter().zip(&batch).zip(&within) {
            let expected = if d.abs() < limit {
                d
            } else {
                limit.copysign(d)
            };
            assert_eq!(w.to_bits(), expected.to_bits(), "{p}");
        }
    }
}
