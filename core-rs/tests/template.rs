//! The default cape and `Template::from_mesh`.

#![allow(clippy::field_reassign_with_default)]

use billow_core::body::body_distance;
use billow_core::{Template, TemplateError};
use glam::Vec3;

#[test]
fn default_cape_has_the_documented_shape() {
    let t = Template::default_cape(4000);
    let n = t.vertex_count() as f32;
    assert!(
        (n - 4000.0).abs() < 0.1 * 4000.0,
        "{n} vertices for a target of 4000"
    );
    let b = t.bounds();
    assert!((b.max.x - b.min.x - 1.3).abs() < 1e-3, "hem width");
    assert!((b.max.y - b.min.y - 1.1).abs() < 1e-3, "length");
    // Neckline: the pinned vertices span about 0.45 m.
    let pinned: Vec<_> = t
        .uvs()
        .iter()
        .zip(t.pinned())
        .filter(|(_, &p)| p)
        .map(|(u, _)| u.x)
        .collect();
    let span = pinned.iter().cloned().fold(f32::MIN, f32::max)
        - pinned.iter().cloned().fold(f32::MAX, f32::min);
    assert!((span - 0.45).abs() < 1e-3, "neckline {span}");
    assert_eq!(t.boundary_loops().len(), 1);
}

#[test]
fn triangles_are_well_shaped() {
    let t = Template::default_cape(3000);
    let uv = t.uvs();
    let mut worst = 180.0f32;
    for tri in t.indices().chunks_exact(3) {
        let p = [
            uv[tri[0] as usize],
            uv[tri[1] as usize],
            uv[tri[2] as usize],
        ];
        for k in 0..3 {
            let (a, b) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
            worst = worst.min(a.angle_to(b).abs().to_degrees());
        }
        // Counter-clockwise in the pattern.
        assert!((p[1] - p[0]).perp_dot(p[2] - p[0]) > 0.0);
    }
    // Refinement asks for 25°; the outline's corners may keep a smaller angle.
    assert!(worst > 15.0, "smallest angle {worst}°");
}

#[test]
fn cape_hangs_behind_the_body_with_normals_outward() {
    let t = Template::default_cape(3000);
    let mut min_clearance = f32::MAX;
    for (p, n) in t.positions().iter().zip(t.normals()) {
        min_clearance = min_clearance.min(body_distance(*p));
        // Outward: away from the body's vertical axis, i.e. towards −z mostly.
        let radial = Vec3::new(p.x, 0.0, p.z).normalize();
        assert!(n.dot(radial) > 0.0, "normal {n} at {p} points at the body");
    }
    assert!(
        min_clearance > 0.01,
        "the cape comes within {min_clearance} m of the body"
    );
    let top = t.positions().iter().map(|p| p.y).fold(f32::MIN, f32::max);
    assert!((1.4..1.5).contains(&top), "neckline at {top} m");
}

type Mesh = (Vec<f32>, Vec<f32>, Vec<f32>, Vec<u32>, Vec<bool>);

fn quad() -> Mesh {
    let positions = vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0];
    let normals = [0.0, 0.0, 1.0].repeat(4);
    let uvs = vec![0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
    (
        positions,
        normals,
        uvs,
        vec![0, 1, 2, 0, 2, 3],
        vec![false, false, true, true],
    )
}

#[test]
fn from_mesh_derives_the_boundary() {
    let (p, n, u, i, pin) = quad();
    let t = Template::from_mesh(&p, &n, &u, &i, &pin).unwrap();
    assert_eq!(t.boundary_loops(), &[vec![0, 1, 2, 3]]);
    let free = t.free_edges().free;
    assert_eq!(
        free[0],
        vec![true, true, false, true],
        "the edge between the pinned vertices is not free"
    );
}

#[test]
fn from_mesh_rejects_bad_meshes() {
    let (p, n, u, i, pin) = quad();
    let err = |r: Result<Template, TemplateError>| r.unwrap_err();
    assert!(matches!(
        err(Template::from_mesh(&p[..11], &n, &u, &i, &pin)),
        TemplateError::LengthMismatch {
            what: "positions",
            ..
        }
    ));
    assert!(matches!(
        err(Template::from_mesh(&p, &n[..9], &u, &i, &pin)),
        TemplateError::LengthMismatch {
            what: "normals",
            ..
        }
    ));
    assert!(matches!(
        err(Template::from_mesh(&p, &n, &u, &[0, 1, 7], &pin)),
        TemplateError::IndexOutOfRange { index: 7, .. }
    ));
    assert!(matches!(
        err(Template::from_mesh(&p, &n, &u, &[], &pin)),
        TemplateError::NoTriangles
    ));
    assert!(matches!(
        err(Template::from_mesh(&p, &n, &u, &[0, 1, 1], &pin)),
        TemplateError::DegenerateTriangle { .. }
    ));
    assert!(matches!(
        err(Template::from_mesh(&p, &n, &u, &[0, 1, 2, 0, 1, 2], &pin)),
        TemplateError::NonManifoldEdge { .. }
    ));
    let mut bad = p.clone();
    bad[4] = f32::NAN;
    assert!(matches!(
        err(Template::from_mesh(&bad, &n, &u, &i, &pin)),
        TemplateError::NotFinite {
            what: "positions",
            vertex: 1
        }
    ));
    let zero = vec![0.0; 12];
    assert!(matches!(
        err(Template::from_mesh(&p, &zero, &u, &i, &pin)),
        TemplateError::ZeroNormal { vertex: 0 }
    ));
    // And each message names what is wrong.
    let msg = err(Template::from_mesh(&p, &n, &u, &[0, 1, 7], &pin)).to_string();
    assert!(msg.contains("vertex 7"), "{msg}");
}

#[test]
fn any_mesh_animates() {
    let (p, n, u, i, pin) = quad();
    let t = Template::from_mesh(&p, &n, &u, &i, &pin).unwrap();
    let mut params = billow_core::Params::default();
    params.emitters[0].origin = [0.5, 1.1];
    let mut a = billow_core::Animation::new(t, params).unwrap();
    a.step();
    assert!(a.positions().iter().all(|x| x.is_finite()));
}
