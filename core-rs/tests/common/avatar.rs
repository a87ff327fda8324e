//! Test avatars built from the mannequin's capsules, and brute-force measures on any mesh.
//! Shared by tests/body_field.rs and benches/body.rs.
#![allow(dead_code)]

use billow_core::body::{Capsule, BODY};
use glam::{DVec3, Vec3};

/// A triangle mesh as flat arrays (what `MeshBody::new` takes).
#[derive(Clone, Debug, Default)]
pub struct AvatarMesh {
    pub positions: Vec<f32>,
    pub indices: Vec<u32>,
}

impl AvatarMesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
    pub fn vertex(&self, i: u32) -> DVec3 {
        let i = 3 * i as usize;
        DVec3::new(
            self.positions[i] as f64,
            self.positions[i + 1] as f64,
            self.positions[i + 2] as f64,
        )
    }
    pub fn triangles(&self) -> impl Iterator<Item = [DVec3; 3]> + '_ {
        self.indices
            .chunks_exact(3)
            .map(|t| [self.vertex(t[0]), self.vertex(t[1]), self.vertex(t[2])])
    }
    /// Every position scaled by `scale`, then moved by `shift`.
    pub fn transformed(&self, scale: f32, shift: Vec3) -> AvatarMesh {
        let positions = self
            .positions
            .chunks_exact(3)
            .flat_map(|p| (Vec3::from_slice(p) * scale + shift).to_array())
            .collect();
        AvatarMesh {
            positions,
            indices: self.indices.clone(),
        }
    }
}

/// Which ends of a capsule are left open (no hemisphere: a hole the size of the capsule).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpenEnds {
    pub a: bool,
    pub b: bool,
}

const CLOSED: OpenEnds = OpenEnds { a: false, b: false };

/// Adds the capsule as rings of `around` vertices: `rings` latitudes per hemisphere, poles,
/// triangles counter-clockwise seen from outside. Its vertices lie on the capsule, so the mesh
/// (a convex polyhedron) lies inside it.
pub fn add_capsule(
    mesh: &mut AvatarMesh,
    c: &Capsule,
    around: usize,
    rings: usize,
    open: OpenEnds,
) {
    let axis = c.b - c.a;
    let d = axis.try_normalize().unwrap_or(Vec3::Y);
    let u = d.any_orthonormal_vector();
    let v = d.cross(u);
    let base = (mesh.positions.len() / 3) as u32;
    let mut push = |p: Vec3| {
        mesh.positions.extend(p.to_array());
    };
    let quarter = std::f32::consts::FRAC_PI_2;
    // Latitudes from the a end's pole to the b end's, with the centre each belongs to.
    let mut lats: Vec<(f32, Vec3)> = Vec::new();
    if !open.a {
        for j in 1..rings {
            lats.push((-quarter + quarter * j as f32 / rings as f32, c.a));
        }
    }
    lats.push((0.0, c.a));
    if axis.length_squared() > 0.0 {
        lats.push((0.0, c.b));
    }
    if !open.b {
        for j in 1..rings {
            lats.push((quarter * j as f32 / rings as f32, c.b));
        }
    }
    for &(phi, centre) in &lats {
        for i in 0..around {
            let theta = std::f32::consts::TAU * i as f32 / around as f32;
            let dir = (u * theta.cos() + v * theta.sin()) * phi.cos() + d * phi.sin();
            push(centre + dir * c.radius);
        }
    }
    let ring = |j: usize, i: usize| base + (j * around + i % around) as u32;
    let mut tris: Vec<[u32; 3]> = Vec::new();
    for j in 0..lats.len() - 1 {
        for i in 0..around {
            tris.push([ring(j, i), ring(j, i + 1), ring(j + 1, i + 1)]);
            tris.push([ring(j, i), ring(j + 1, i + 1), ring(j + 1, i)]);
        }
    }
    let mut next = base + (lats.len() * around) as u32;
    if !open.a {
        push(c.a - d * c.radius);
        for i in 0..around {
            tris.push([next, ring(0, i + 1), ring(0, i)]);
        }
        next += 1;
    }
    if !open.b {
        push(c.b + d * c.radius);
        let top = lats.len() - 1;
        for i in 0..around {
            tris.push([next, ring(top, i), ring(top, i + 1)]);
        }
    }
    mesh.indices.extend(tris.into_iter().flatten());
}

/// The mannequin as overlapping closed parts, one per capsule (a multi-part mesh).
pub fn closed_mannequin(around: usize, rings: usize) -> AvatarMesh {
    let mut mesh = AvatarMesh::default();
    for c in BODY {
        add_capsule(&mut mesh, c, around, rings, CLOSED);
    }
    mesh
}

/// Indices of the mannequin's capsules (see `BODY`).
pub const HEAD: usize = 0;
pub const NECK: usize = 1;
pub const FOREARMS: [usize; 2] = [14, 15];
pub const HANDS: [usize; 2] = [16, 17];

/// The mannequin without head and hands, its neck and forearms left open at their ends: an
/// open mesh with holes at the neck and the wrists, as a garment-less body scan often is.
pub fn open_mannequin(around: usize, rings: usize) -> AvatarMesh {
    let mut mesh = AvatarMesh::default();
    for (k, c) in BODY.iter().enumerate() {
        if k == HEAD || HANDS.contains(&k) {
            continue;
        }
        let open_b = k == NECK || FOREARMS.contains(&k);
        add_capsule(
            &mut mesh,
            c,
            around,
            rings,
            OpenEnds {
                a: false,
                b: open_b,
            },
        );
    }
    mesh
}

/// The exact generalised winding number at `p`: the sum of every triangle's signed solid angle
/// over 4π (f64).
pub fn brute_winding(mesh: &AvatarMesh, p: Vec3) -> f64 {
    let p = p.as_dvec3();
    let mut sum = 0.0;
    for [a, b, c] in mesh.triangles() {
        let (a, b, c) = (a - p, b - p, c - p);
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        let det = a.dot(b.cross(c));
        let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
        sum += 2.0 * det.atan2(den);
    }
    sum / (4.0 * std::f64::consts::PI)
}

/// The exact distance from `p` to the closest point of any triangle (f64).
pub fn brute_distance(mesh: &AvatarMesh, p: Vec3) -> f64 {
    let p = p.as_dvec3();
    mesh.triangles()
        .map(|t| closest_on_triangle(p, t).distance(p))
        .fold(f64::INFINITY, f64::min)
}

/// The signed distance as the field defines it: negative where |winding| ≥ ½.
pub fn brute_signed_distance(mesh: &AvatarMesh, p: Vec3) -> f64 {
    let d = brute_distance(mesh, p);
    if brute_winding(mesh, p).abs() >= 0.5 {
        -d
    } else {
        d
    }
}

/// The closest point of a triangle by projection and clamping to its edges (independent of the
/// core's region tests).
fn closest_on_triangle(p: DVec3, [a, b, c]: [DVec3; 3]) -> DVec3 {
    let n = (b - a).cross(c - a);
    let area2 = n.length_squared();
    if area2 > 0.0 {
        let q = p - n * ((p - a).dot(n) / area2);
        let inside = [(a, b), (b, c), (c, a)]
            .iter()
            .all(|&(u, v)| (v - u).cross(q - u).dot(n) >= 0.0);
        if inside {
            return q;
        }
    }
    [(a, b), (b, c), (c, a)]
        .iter()
        .map(|&(u, v)| {
            let e = v - u;
            let t = if e.length_squared() > 0.0 {
                ((p - u).dot(e) / e.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            u + e * t
        })
        .min_by(|x, y| x.distance(p).total_cmp(&y.distance(p)))
        .expect("three edges")
}
