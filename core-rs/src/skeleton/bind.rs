//! Automatic binding: skin weights for a cape that has none, from the avatar's skinned surface
//! (docs/model.md §20: the binding rule).
//!
//! 1. **Transfer.** A cape vertex within the reach D of the avatar's surface takes the weights
//!    at its closest point there: the closest triangle's three vertices' weights, interpolated
//!    with the point's barycentric coordinates.
//! 2. **The band.** All pinned vertices take one blend: the mean of their transferred weights
//!    (each taken from the closest point however far it is), its top four renormalised. The
//!    band is where the cape is held; with one blend matrix it moves as one piece with the neck
//!    and shoulders instead of stretching and shearing between them (the wind model's pins stay
//!    where the template put them, relative to each other).
//! 3. **Inpainting.** Most of a cape hangs away from the body, where the nearest surface is
//!    the wrong bone (a thigh for the hem). Vertices farther than D are not matched: in order
//!    of their geodesic distance from the matched and pinned vertices (Dijkstra over the cape's
//!    edges), each takes the mean of its already-assigned neighbours' weights, inversely
//!    weighted by edge length. A piece of cape with no matched or pinned vertex at all takes
//!    the closest-point weights however far they are.
//! 4. **Smoothing.** A few Jacobi passes W ← ½ W + ½ mean(neighbours' W) over every vertex but
//!    the pinned ones, keeping each vertex's top [`ROW`] joints; then each vertex keeps its
//!    top four, renormalised to sum 1.
//!
//! Vertices of one weld (a UV seam's copies) are one vertex of the graph and get the same
//! weights, so a seam never opens when skinned.

use super::{SkeletonError, Skin, INFLUENCES};
use crate::body::Bvh;
use crate::deformability::{geodesic_distance, Adjacency};
use glam::Vec3;

/// The default reach D (metres): a cape vertex closer than this to the avatar's surface takes
/// the weights there. A cape worn over clothes lies within a few centimetres of the body where
/// it rests on it; the parts that hang free are farther.
pub const DEFAULT_REACH: f32 = 0.05;
/// The default number of smoothing passes.
pub const DEFAULT_SMOOTHING: usize = 4;
/// The most smoothing passes.
const MAX_SMOOTHING: usize = 1000;
/// Joints kept per vertex while weights are transferred and diffused (four at the end).
pub(crate) const ROW: usize = 8;

/// How [`bind`] binds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BindSettings {
    /// The reach D (metres, finite, ≥ 0): cape vertices farther than this from the avatar are
    /// inpainted from their neighbours rather than matched to the nearest surface.
    pub reach: f32,
    /// Smoothing passes over the cape's graph (at most 1000).
    pub smoothing: usize,
}

impl Default for BindSettings {
    fn default() -> BindSettings {
        BindSettings {
            reach: DEFAULT_REACH,
            smoothing: DEFAULT_SMOOTHING,
        }
    }
}

/// The cape as the binding reads it, in the avatar's bind space (the space its rest positions
/// and inverse bind matrices share).
#[derive(Clone, Copy, Debug)]
pub struct CapeGraph<'a> {
    /// Rest positions.
    pub positions: &'a [Vec3],
    /// Triangles, three indices each.
    pub indices: &'a [u32],
    /// Which vertices are pinned (empty: none).
    pub pinned: &'a [bool],
    /// Each vertex's weld representative (empty: no welds), as
    /// [`Template::weld_representatives`](crate::Template::weld_representatives).
    pub welds: &'a [u32],
}

/// The avatar's skinned surface: xyz rest positions, triangles, and its skin.
#[derive(Clone, Copy, Debug)]
pub struct Avatar<'a> {
    /// Rest (bind pose) positions, xyz per vertex.
    pub positions: &'a [f32],
    /// Triangles, three indices each.
    pub indices: &'a [u32],
    /// The skin: one entry per avatar vertex.
    pub skin: &'a Skin,
}

/// A vertex's weights while binding: up to [`ROW`] joints, unused slots of weight 0.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Row {
    joints: [u16; ROW],
    weights: [f32; ROW],
}

impl Row {
    const EMPTY: Row = Row {
        joints: [0; ROW],
        weights: [0.0; ROW],
    };

    fn is_empty(&self) -> bool {
        self.weights.iter().all(|&w| w == 0.0)
    }

    /// Adds its pairs, scaled by `scale`, to an accumulator.
    fn add_to(&self, acc: &mut Vec<(u16, f64)>, scale: f64) {
        for (&j, &w) in self.joints.iter().zip(&self.weights) {
            if w > 0.0 {
                acc.push((j, w as f64 * scale));
            }
        }
    }

    /// The accumulated pairs summed per joint, the `keep` heaviest (ties: the lower joint),
    /// renormalised to sum 1; empty if nothing has weight. Empties `acc`.
    fn collect(acc: &mut Vec<(u16, f64)>, keep: usize) -> Row {
        acc.sort_unstable_by_key(|&(j, _)| j);
        let mut merged = 0;
        for i in 0..acc.len() {
            if merged > 0 && acc[merged - 1].0 == acc[i].0 {
                acc[merged - 1].1 += acc[i].1;
            } else {
                acc[merged] = acc[i];
                merged += 1;
            }
        }
        acc.truncate(merged);
        acc.sort_unstable_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        acc.truncate(keep.min(ROW));
        acc.retain(|&(_, w)| w > 0.0);
        let sum: f64 = acc.iter().map(|&(_, w)| w).sum();
        let mut row = Row::EMPTY;
        if sum > 0.0 && sum.is_finite() {
            for (k, &(j, w)) in acc.iter().enumerate() {
                row.joints[k] = j;
                row.weights[k] = (w / sum) as f32;
            }
        }
        acc.clear();
        row
    }
}

/// Skin weights for `cape` from `avatar`'s skin, by the rule in this module's documentation:
/// one entry per cape vertex, at most four joints each, summing to 1.
///
/// The closest points come from a bounding volume hierarchy of the avatar's triangles (the one
/// the avatar's body field uses), each query starting from the previous vertex's triangle.
pub fn bind(
    cape: &CapeGraph,
    avatar: &Avatar,
    settings: &BindSettings,
) -> Result<Skin, SkeletonError> {
    let n = check(cape, avatar, settings)?;
    let (points, _) = avatar.positions.as_chunks::<3>();
    let mut tris = Vec::new();
    let mut corners = Vec::new();
    for t in avatar.indices.as_chunks::<3>().0 {
        let tri = t.map(|i| Vec3::from_array(points[i as usize]));
        if (tri[1] - tri[0]).cross(tri[2] - tri[0]).length_squared() > 0.0 {
            tris.push(tri);
            corners.push(*t);
        }
    }
    if tris.is_empty() {
        return Err(SkeletonError::NoTriangles);
    }
    let bvh = Bvh::new(tris.clone());
    let rep = |v: usize| {
        if cape.welds.is_empty() {
            v
        } else {
            cape.welds[v] as usize
        }
    };
    let mut pinned = vec![false; n];
    for (v, &p) in cape.pinned.iter().enumerate() {
        pinned[rep(v)] |= p;
    }
    let reps: Vec<usize> = (0..n).filter(|&v| rep(v) == v).collect();
    let mut acc: Vec<(u16, f64)> = Vec::new();
    let mut guess = 0;
    // The weights at the closest point of the avatar to vertex v closer than √limit2.
    let mut transfer = |v: usize, limit2: f32, acc: &mut Vec<(u16, f64)>| -> Option<Row> {
        let p = cape.positions[v];
        let (_, c, t) = bvh.nearest(p, limit2, guess)?;
        guess = t;
        let source = bvh.source(t);
        let bary = barycentric(c, &tris[source]);
        for (corner, b) in corners[source].iter().zip(bary) {
            let a = *corner as usize;
            let (joints, weights) = (avatar.skin.joints()[a], avatar.skin.weights()[a]);
            for k in 0..INFLUENCES {
                if weights[k] > 0.0 && b > 0.0 {
                    acc.push((joints[k], weights[k] as f64 * b));
                }
            }
        }
        Some(Row::collect(acc, ROW))
    };

    // 1. Transfer within reach; the pinned from however far.
    let mut rows = vec![Row::EMPTY; n];
    let mut fixed = vec![false; n];
    let reach2 = settings.reach * settings.reach;
    for &v in &reps {
        let limit2 = if pinned[v] { f32::INFINITY } else { reach2 };
        if let Some(row) = transfer(v, limit2, &mut acc) {
            rows[v] = row;
            fixed[v] = !row.is_empty();
        }
    }
    // 2. The band: one blend for every pinned vertex.
    let band: Vec<usize> = reps.iter().copied().filter(|&v| pinned[v]).collect();
    if !band.is_empty() {
        for &v in &band {
            rows[v].add_to(&mut acc, 1.0);
        }
        let blend = Row::collect(&mut acc, INFLUENCES);
        for &v in &band {
            rows[v] = blend;
            fixed[v] = !blend.is_empty();
        }
    }
    // 3. Inpainting, nearest the matched first.
    let adjacency = Adjacency::new(n, |edge| {
        for tri in cape.indices.chunks_exact(3) {
            for k in 0..3 {
                let (a, b) = (rep(tri[k] as usize), rep(tri[(k + 1) % 3] as usize));
                if a != b {
                    let length = cape.positions[a].distance(cape.positions[b]);
                    edge(a as u32, b as u32, length);
                }
            }
        }
    });
    let distance = geodesic_distance(cape.positions, cape.indices, &fixed, cape.welds);
    let mut order: Vec<usize> = reps
        .iter()
        .copied()
        .filter(|&v| !fixed[v] && distance[v].is_finite())
        .collect();
    order.sort_by(|&a, &b| distance[a].total_cmp(&distance[b]).then(a.cmp(&b)));
    let mut assigned = fixed.clone();
    for &v in &order {
        for &(u, length) in adjacency.of(v as u32) {
            if assigned[u as usize] {
                rows[u as usize].add_to(&mut acc, 1.0 / length.max(1e-6) as f64);
            }
        }
        rows[v] = Row::collect(&mut acc, ROW);
        assigned[v] = !rows[v].is_empty();
    }
    // What nothing reached (a piece with no matched vertex, or a vertex whose only neighbours
    // lie at its own distance) takes the closest point's weights, however far.
    for &v in &reps {
        if rows[v].is_empty() {
            rows[v] = transfer(v, f32::INFINITY, &mut acc).unwrap_or(Row::EMPTY);
        }
    }
    // 4. Smoothing, the band held.
    let mut next = rows.clone();
    for _ in 0..settings.smoothing {
        for &v in &reps {
            if pinned[v] {
                continue;
            }
            let neighbours = adjacency.of(v as u32);
            if neighbours.is_empty() {
                continue;
            }
            rows[v].add_to(&mut acc, 0.5);
            let share = 0.5 / neighbours.len() as f64;
            for &(u, _) in neighbours {
                rows[u as usize].add_to(&mut acc, share);
            }
            next[v] = Row::collect(&mut acc, ROW);
        }
        std::mem::swap(&mut rows, &mut next);
    }
    let mut skin = Skin::with_capacity(n);
    for v in 0..n {
        rows[rep(v)].add_to(&mut acc, 1.0);
        let row = Row::collect(&mut acc, INFLUENCES);
        let joints = std::array::from_fn(|k| row.joints[k]);
        let weights = std::array::from_fn(|k| row.weights[k]);
        skin.push(joints, weights);
    }
    Ok(skin)
}

/// The barycentric coordinates of `p` (a point of the triangle) in `t`, each ≥ 0, summing to 1.
fn barycentric(p: Vec3, t: &[Vec3; 3]) -> [f64; 3] {
    let [a, b, c] = t.map(|v| v.as_dvec3());
    let p = p.as_dvec3();
    let (v0, v1, v2) = (b - a, c - a, p - a);
    let (d00, d01, d11) = (v0.dot(v0), v0.dot(v1), v1.dot(v1));
    let (d20, d21) = (v2.dot(v0), v2.dot(v1));
    let denom = d00 * d11 - d01 * d01;
    if denom.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return [1.0, 0.0, 0.0];
    }
    let v = ((d11 * d20 - d01 * d21) / denom).max(0.0);
    let w = ((d00 * d21 - d01 * d20) / denom).max(0.0);
    let u = (1.0 - v - w).max(0.0);
    let sum = u + v + w;
    [u / sum, v / sum, w / sum]
}

/// Checks the cape, the avatar and the settings; returns the cape's vertex count.
fn check(
    cape: &CapeGraph,
    avatar: &Avatar,
    settings: &BindSettings,
) -> Result<usize, SkeletonError> {
    if !(settings.reach.is_finite() && settings.reach >= 0.0) {
        return Err(SkeletonError::BadSetting { what: "reach" });
    }
    if settings.smoothing > MAX_SMOOTHING {
        return Err(SkeletonError::BadSetting { what: "smoothing" });
    }
    let n = cape.positions.len();
    if n > super::MAX_VERTICES {
        return Err(SkeletonError::TooManyVertices { count: n });
    }
    if let Some(vertex) = cape.positions.iter().position(|p| !p.is_finite()) {
        return Err(SkeletonError::VertexNotFinite {
            mesh: "cape",
            vertex,
        });
    }
    for (what, len) in [
        ("cape pinned", cape.pinned.len()),
        ("cape welds", cape.welds.len()),
    ] {
        if len != 0 && len != n {
            return Err(SkeletonError::LengthMismatch {
                what,
                len,
                expected: n,
            });
        }
    }
    // A weld's representative is a vertex that represents itself, so one lookup finds it.
    if let Some(vertex) = cape
        .welds
        .iter()
        .position(|&r| cape.welds.get(r as usize) != Some(&r))
    {
        return Err(SkeletonError::BadWeld { vertex });
    }
    check_triangles("cape", cape.indices, n)?;
    let positions = avatar.positions;
    if !positions.len().is_multiple_of(3) {
        return Err(SkeletonError::LengthMismatch {
            what: "avatar positions",
            len: positions.len(),
            expected: positions.len().next_multiple_of(3),
        });
    }
    if let Some(i) = positions.iter().position(|x| !x.is_finite()) {
        return Err(SkeletonError::VertexNotFinite {
            mesh: "avatar",
            vertex: i / 3,
        });
    }
    let vertices = positions.len() / 3;
    if avatar.skin.vertex_count() != vertices {
        return Err(SkeletonError::LengthMismatch {
            what: "avatar skin",
            len: avatar.skin.vertex_count(),
            expected: vertices,
        });
    }
    if avatar.indices.len() / 3 > crate::body::MAX_TRIANGLES {
        return Err(SkeletonError::TooManyTriangles {
            count: avatar.indices.len() / 3,
        });
    }
    check_triangles("avatar", avatar.indices, vertices)?;
    Ok(n)
}

/// Three indices per triangle, each naming one of `vertices`.
fn check_triangles(
    mesh: &'static str,
    indices: &[u32],
    vertices: usize,
) -> Result<(), SkeletonError> {
    if !indices.len().is_multiple_of(3) {
        return Err(SkeletonError::LengthMismatch {
            what: if mesh == "cape" {
                "cape indices"
            } else {
                "avatar indices"
            },
            len: indices.len(),
            expected: indices.len().next_multiple_of(3),
        });
    }
    if let Some(k) = indices.iter().position(|&i| i as usize >= vertices) {
        return Err(SkeletonError::IndexOutOfRange {
            mesh,
            triangle: k / 3,
            index: indices[k],
        });
    }
    Ok(())
}
