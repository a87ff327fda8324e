//! An avatar's triangles as a signed distance field, built once per avatar (docs/model.md §16).
//!
//! Inside is where the generalised winding number w(p) = Σ Ω_t(p) / 4π (Ω_t the signed solid
//! angle of triangle t seen from p) has |w| ≥ ½. On a closed mesh w is 1 inside and 0 outside;
//! where closed parts overlap it is 2 (still inside); across a hole it falls smoothly from 1 to
//! 0, so an open mesh (no cap at the neck or wrists) still has an inside; and a mesh wound the
//! other way round (w = −1 inside) reads the same. The grid gets it exactly: each hole is closed
//! by a cap, the closed mesh's winding number (a whole number) is counted along rows of nodes,
//! and the caps' own solid angles are taken off near them.
//!
//! The unsigned distance is the distance to the closest point of any triangle (a nearest query
//! in a bounding volume hierarchy). It is sampled once on a grid over the avatar's box, signed,
//! with its gradient at each node (smoothed over a few cells, so the push-out turns smoothly at
//! creases); a query interpolates both trilinearly, so the distance and the direction the cloth is
//! pushed in are continuous everywhere. Nodes farther than the band from every triangle keep
//! ±band and no gradient: the push-out only ever needs the field within [`CLEARANCE`] + [`EASE`]
//! of the surface.

use super::fit::{self, AvatarFit, CapeFit, Joint};
use super::{eased_push_out, CLEARANCE, EASE};
use glam::{Vec3, Vec3A};
use std::fmt;

/// The most triangles an avatar may have.
pub const MAX_TRIANGLES: usize = 2_000_000;
/// The grid's cell size when the avatar's box allows it (metres): see [`MeshBody::cell_size`].
const CELL: f32 = 0.01;
/// How far from the surface the grid holds exact distances (metres; at least 2.5 cells).
const BAND: f32 = 0.025;
/// The most grid nodes: 16 bytes each (distance and gradient), so at most 64 MiB.
const MAX_NODES: usize = 4 << 20;
/// A cluster seen from farther than BETA times its radius counts as its dipole.
const BETA: f32 = 2.0;
/// How far [`MeshBody::distance`] looks beyond the band (metres): farther points read FAR.
pub const FAR: f32 = 0.5;
/// Passes of the [1, 2, 1]/4 filter along each axis over the sampled gradient (a Gaussian of
/// σ = √(passes/2) cells): where two surfaces meet at a concave crease the closest point jumps
/// from one to the other, and the distance's gradient with it; smoothed, the direction of the
/// push-out turns over a few centimetres there, as on the mannequin's smooth union.
const SMOOTHING: usize = 4;
/// Triangles per leaf of the hierarchy.
const LEAF: usize = 4;
/// Nodes per side of the blocks the grid is first culled in.
const BLOCK: usize = 4;
/// Side of the cubes that [`MeshBody::distances_within`] groups its points in (metres): large
/// enough to hold about a hundred of a dense cape's vertices, which share one search, small
/// enough that the triangles that may be nearest to any of them are a few hundred.
const CLUSTER: f32 = 0.02;
/// Clusters of fewer points are searched point by point: the shared search (a nearest query
/// from the centre and a wider gathering one) pays off only over several points.
const MIN_CLUSTER: usize = 4;

/// Why triangles cannot be an avatar's body.
#[derive(Clone, Debug, PartialEq)]
pub enum BodyError {
    /// The positions are not 3 per vertex, or the indices not 3 per triangle.
    LengthMismatch {
        /// Which array.
        what: &'static str,
        /// Its length.
        len: usize,
    },
    /// A coordinate is NaN or infinite.
    NotFinite {
        /// The vertex.
        vertex: usize,
    },
    /// A triangle names a vertex that does not exist.
    IndexOutOfRange {
        /// The triangle.
        triangle: usize,
        /// The index it names.
        index: u32,
    },
    /// No triangles, or none with an area.
    NoTriangles,
    /// More than [`MAX_TRIANGLES`].
    TooManyTriangles {
        /// How many there are.
        triangles: usize,
    },
    /// The triangles lie in a plane (or a point): they enclose nothing.
    ZeroExtent {
        /// The axis along which the avatar has no size.
        axis: char,
    },
}

impl fmt::Display for BodyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BodyError::LengthMismatch { what, len } => {
                write!(f, "avatar {what}: length {len} is not a multiple of 3")
            }
            BodyError::NotFinite { vertex } => {
                write!(f, "avatar vertex {vertex}: a coordinate is NaN or infinite")
            }
            BodyError::IndexOutOfRange { triangle, index } => write!(
                f,
                "avatar triangle {triangle}: index {index} names no vertex"
            ),
            BodyError::NoTriangles => write!(f, "avatar: no triangles with an area"),
            BodyError::TooManyTriangles { triangles } => write!(
                f,
                "avatar: {triangles} triangles, more than the {MAX_TRIANGLES} allowed"
            ),
            BodyError::ZeroExtent { axis } => write!(
                f,
                "avatar: flat, zero extent along {axis} (a body must enclose a volume)"
            ),
        }
    }
}

impl std::error::Error for BodyError {}

/// An avatar's surface as a signed distance field (see the module's documentation): built once
/// by [`MeshBody::new`], then read per vertex by the push-out.
#[derive(Clone)]
pub struct MeshBody {
    triangles: usize,
    min: Vec3,
    max: Vec3,
    bvh: Bvh,
    grid: Grid,
    fit: CapeFit,
}

impl fmt::Debug for MeshBody {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("MeshBody")
            .field("triangles", &self.triangles)
            .field("min", &self.min)
            .field("max", &self.max)
            .field("cell", &self.grid.cell)
            .field("nodes", &self.grid.dims)
            .finish()
    }
}

impl MeshBody {
    /// The body of an avatar given as xyz positions (metres, y up, facing +z) and triangles.
    /// Triangles with no area are ignored; vertices no triangle uses are checked but not used.
    ///
    /// ```
    /// use billow_core::body::MeshBody;
    /// use glam::Vec3;
    ///
    /// // A tetrahedron.
    /// let positions = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    /// let indices = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
    /// let body = MeshBody::new(&positions, &indices).unwrap();
    /// assert!(body.distance(Vec3::splat(0.1)) < 0.0);
    /// assert!(body.distance(Vec3::splat(-0.1)) > 0.0);
    /// ```
    pub fn new(positions: &[f32], indices: &[u32]) -> Result<MeshBody, BodyError> {
        let triangles = check(positions, indices)?;
        let (points, _) = positions.as_chunks::<3>();
        let tris: Vec<[Vec3; 3]> = indices
            .as_chunks::<3>()
            .0
            .iter()
            .map(|t| t.map(|i| Vec3::from_array(points[i as usize])))
            .filter(|t| (t[1] - t[0]).cross(t[2] - t[0]).length_squared() > 0.0)
            .collect();
        if tris.is_empty() {
            return Err(BodyError::NoTriangles);
        }
        let (min, max) = tris.iter().flatten().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        for (axis, extent) in ['x', 'y', 'z'].into_iter().zip((max - min).to_array()) {
            if extent.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return Err(BodyError::ZeroExtent { axis });
            }
        }
        let fit = fit::shoulder_fit(&tris, min, max);
        let bvh = Bvh::new(tris);
        let grid = Grid::new(&bvh, min, max);
        Ok(MeshBody {
            triangles,
            min,
            max,
            bvh,
            grid,
            fit,
        })
    }

    /// Number of triangles given (with those of no area).
    pub fn triangle_count(&self) -> usize {
        self.triangles
    }

    /// The avatar's bounding box: (min, max) corners.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        (self.min, self.max)
    }

    /// The grid's cell size (metres): 1 cm, or more when a 1 cm grid over the avatar's box would
    /// hold more than 4 Mi nodes (64 MiB), i.e. a box much larger than a person.
    ///
    /// Error: at a node the distance is exact (f32). Between nodes the trilinear interpolation
    /// of a distance to a surface of curvature radius R is off by at most about h²/(8R) (0.25 mm
    /// for h = 1 cm on a 5 cm neck), and is exact near flat parts; where two surfaces meet at
    /// a concave crease (an armpit, where overlapping parts meet) it reads closer than the truth,
    /// which is the safe side. Parts thinner than two cells (fingers) are not resolved, and the
    /// cape never comes there.
    pub fn cell_size(&self) -> f32 {
        self.grid.cell
    }

    /// How far from the surface the grid holds exact distances (metres): 2.5 cm, or 2.5 cells.
    pub fn band(&self) -> f32 {
        self.grid.band
    }

    /// Signed distance from `p` (metres, negative inside): the field within the band; beyond
    /// it, the distance to the closest point of any triangle (a nearest query, so slower), up
    /// to [`FAR`]: the rest distances that decide which vertices query the field per frame are
    /// read here, and a far vertex must not be taken for one at the band.
    pub fn distance(&self, p: Vec3) -> f32 {
        self.distance_near(p, &mut 0, FAR)
    }

    /// [`MeshBody::distance`] of many points (the same values). Each nearest query starts from
    /// the triangle the previous point's found: a mesh's neighbouring vertices lie near each other
    /// in memory and in space, so the search starts tightly bounded.
    pub fn distances(&self, points: impl IntoIterator<Item = Vec3>) -> Vec<f32> {
        self.distances_within(points, FAR)
    }

    /// [`MeshBody::distances`] looking no farther than `limit` (metres, at most [`FAR`]): each
    /// distance whose size is below `limit` is the same value, the others read ±`limit`. A
    /// short search is much quicker far from the surface, where a nearest query must otherwise
    /// weigh the many triangles at about the same distance.
    ///
    /// The points beyond the band are searched in clusters (those in one cube of [`CLUSTER`]
    /// metres): one search gathers the triangles that can be nearest to any point of a cluster,
    /// then each point weighs only those, nearest first ([`Bvh::nearest_cluster`]).
    pub fn distances_within(&self, points: impl IntoIterator<Item = Vec3>, limit: f32) -> Vec<f32> {
        let limit = limit.min(FAR);
        let points: Vec<Vec3> = points.into_iter().collect();
        let mut out = vec![0.0; points.len()];
        // Beyond the band: (cube, point), the value so far the distance's sign.
        let mut beyond: Vec<([i32; 3], u32)> = Vec::new();
        for (i, &p) in points.iter().enumerate() {
            let d = self.grid.sample(p).0;
            if d.abs() < self.grid.band - self.grid.cell {
                out[i] = d;
            } else {
                out[i] = if d < 0.0 { -1.0 } else { 1.0 };
                // Saturating casts: any cube key is correct, a good one only quicker.
                let cube = (p / CLUSTER).floor().to_array().map(|x| x as i32);
                beyond.push((cube, i as u32));
            }
        }
        beyond.sort_unstable();
        let mut search = ClusterSearch::default();
        let mut guess = 0;
        for cluster in beyond.chunk_by(|a, b| a.0 == b.0) {
            search.points.clear();
            search
                .points
                .extend(cluster.iter().map(|&(_, i)| points[i as usize]));
            self.bvh
                .nearest_cluster(&mut search, limit * limit, &mut guess);
            for (&(_, i), found) in cluster.iter().zip(&search.found) {
                let i = i as usize;
                out[i] *= found.map_or(limit, f32::sqrt);
            }
        }
        out
    }

    /// [`MeshBody::distance`] up to `far`, the nearest query starting from triangle `guess`,
    /// which becomes the one found.
    fn distance_near(&self, p: Vec3, guess: &mut usize, far: f32) -> f32 {
        let d = self.grid.sample(p).0;
        if d.abs() < self.grid.band - self.grid.cell {
            return d;
        }
        let sign = if d < 0.0 { -1.0 } else { 1.0 };
        match self.bvh.nearest(p, far * far, *guess) {
            Some((d2, _, t)) => {
                *guess = t;
                sign * d2.sqrt()
            }
            None => sign * far,
        }
    }

    /// The field's distance and its (interpolated, not normalised) gradient at `p`.
    pub fn distance_and_gradient(&self, p: Vec3) -> (f32, Vec3) {
        self.grid.sample(p)
    }

    /// Whether a vertex at field distance `rest` that moved by `offset` may need pushing. The
    /// field's interpolant is 1-Lipschitz up to its interpolation error, which half a cell more
    /// margin than the mannequin's covers.
    pub fn may_touch(&self, rest: f32, offset: f32) -> bool {
        rest - offset.abs() < CLEARANCE + EASE + 1e-4 + 0.5 * self.grid.cell
    }

    /// `p` moved along the field's gradient until its distance is the eased distance (the
    /// mannequin's push-out, on this field): points at least CLEARANCE + EASE away are returned
    /// unchanged.
    pub fn push_out(&self, p: Vec3) -> Vec3 {
        eased_push_out(p, |q| self.grid.sample(q))
    }

    /// Where the default cape goes on this avatar, from the mesh's shape (see [`CapeFit`]).
    pub fn shoulder_fit(&self) -> CapeFit {
        self.fit
    }

    /// Where the default cape goes on this avatar given its skeleton's joints (bind pose, in
    /// the mesh's space): from the neck and upper-arm joints where they are plausible, else from
    /// the mesh's shape ([`MeshBody::shoulder_fit`]) with the reason (docs/model.md §16).
    ///
    /// ```
    /// use billow_core::body::{FitSource, Joint, MeshBody, SkeletonProblem};
    ///
    /// let positions = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    /// let indices = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
    /// let body = MeshBody::new(&positions, &indices).unwrap();
    /// let fit = body.fit(&[]);
    /// assert_eq!(fit.from, FitSource::Mesh);
    /// assert_eq!(fit.problem, Some(SkeletonProblem::NoJoints));
    /// assert_eq!(fit.fit, body.shoulder_fit());
    /// ```
    pub fn fit(&self, joints: &[Joint]) -> AvatarFit {
        fit::skeleton_fit(
            joints,
            &self.bvh.tris,
            self.min,
            self.max,
            |p| self.distance(p),
            self.fit,
        )
    }
}

/// Validates the arrays; returns the number of triangles.
fn check(positions: &[f32], indices: &[u32]) -> Result<usize, BodyError> {
    if !positions.len().is_multiple_of(3) {
        return Err(BodyError::LengthMismatch {
            what: "positions",
            len: positions.len(),
        });
    }
    if !indices.len().is_multiple_of(3) {
        return Err(BodyError::LengthMismatch {
            what: "indices",
            len: indices.len(),
        });
    }
    if let Some(i) = positions.iter().position(|x| !x.is_finite()) {
        return Err(BodyError::NotFinite { vertex: i / 3 });
    }
    let triangles = indices.len() / 3;
    if triangles == 0 {
        return Err(BodyError::NoTriangles);
    }
    if triangles > MAX_TRIANGLES {
        return Err(BodyError::TooManyTriangles { triangles });
    }
    let vertices = positions.len() / 3;
    if let Some(k) = indices.iter().position(|&i| i as usize >= vertices) {
        return Err(BodyError::IndexOutOfRange {
            triangle: k / 3,
            index: indices[k],
        });
    }
    Ok(triangles)
}

/// The closest point of triangle `t` to `p` (Ericson, Real-Time Collision Detection, 5.1.5).
/// Triangles here have an area, so the final division is by a positive number.
pub(crate) fn closest_point(p: Vec3, t: &[Vec3; 3]) -> Vec3 {
    let [a, b, c] = *t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// The signed solid angle of triangle `t` seen from `p` (Van Oosterom and Strackee): positive
/// from the side its counter-clockwise normal points away from.
pub(crate) fn solid_angle(p: Vec3, t: &[Vec3; 3]) -> f32 {
    let (a, b, c) = (t[0] - p, t[1] - p, t[2] - p);
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let det = a.dot(b.cross(c));
    let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    2.0 * libm::atan2f(det, den)
}

/// One node of the hierarchy: its box, its dipole, and either two children or a run of leaves.
#[derive(Clone, Copy, Debug)]
struct Node {
    min: Vec3,
    max: Vec3,
    /// The area-weighted centre of its triangles.
    centre: Vec3,
    /// Σ area · unit normal of its triangles.
    normal: Vec3,
    /// The largest distance from `centre` to a vertex of its triangles.
    radius: f32,
    /// Leaf: the first triangle; inner: the right child (the left is the next node).
    first: u32,
    /// Leaf: how many triangles; inner: 0.
    count: u32,
}

/// A node's box and children alone, what a nearest query reads (48 bytes against a [`Node`]'s
/// 60), its corners in four lanes for the box test.
#[derive(Clone, Copy, Debug)]
struct BoxNode {
    min: Vec3A,
    max: Vec3A,
    /// As [`Node::first`].
    first: u32,
    /// As [`Node::count`].
    count: u32,
}

/// A bounding volume hierarchy of triangles, for nearest-point queries and the winding number.
/// The skin binding (`skeleton::bind`) reads it too, through [`Bvh::nearest`] and
/// [`Bvh::source`].
#[derive(Clone)]
pub(crate) struct Bvh {
    tris: Vec<[Vec3; 3]>,
    /// Each triangle's index in the list it was built from (the build reorders them).
    source: Vec<u32>,
    nodes: Vec<Node>,
    /// `nodes`' boxes and children, in the same order.
    boxes: Vec<BoxNode>,
    /// Each triangle's box (min, max).
    tri_boxes: Vec<(Vec3A, Vec3A)>,
}

impl Bvh {
    /// The hierarchy of `tris` (each with an area).
    pub(crate) fn new(tris: Vec<[Vec3; 3]>) -> Bvh {
        let mut nodes = Vec::with_capacity(2 * tris.len() / LEAF + 1);
        let n = tris.len();
        let mut source: Vec<u32> = (0..n as u32).collect();
        build(&tris, &mut source, 0, n, &mut nodes);
        let tris: Vec<[Vec3; 3]> = source.iter().map(|&t| tris[t as usize]).collect();
        let boxes = nodes
            .iter()
            .map(|n| BoxNode {
                min: n.min.into(),
                max: n.max.into(),
                first: n.first,
                count: n.count,
            })
            .collect();
        let tri_boxes = tris
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(Vec3A::from);
                (a.min(b).min(c), a.max(b).max(c))
            })
            .collect();
        Bvh {
            tris,
            source,
            nodes,
            boxes,
            tri_boxes,
        }
    }

    /// The index, in the list [`Bvh::new`] was given, of triangle `t` of the hierarchy (as
    /// [`Bvh::nearest`] names it).
    pub(crate) fn source(&self, t: usize) -> usize {
        self.source[t] as usize
    }

    /// The closest point of any triangle to `p` closer than √`limit2` (distance squared, point,
    /// triangle), starting from a guess of the nearest triangle.
    ///
    /// Each box's distance is computed once, when its parent is opened, and kept on the stack
    /// beside it: a box popped after a nearer triangle was found is skipped without touching
    /// its node.
    pub(crate) fn nearest(&self, p: Vec3, limit2: f32, guess: usize) -> Option<(f32, Vec3, usize)> {
        let mut best = None;
        let mut best2 = limit2;
        let c = closest_point(p, &self.tris[guess]);
        if c.distance_squared(p) < best2 {
            best2 = c.distance_squared(p);
            best = Some((best2, c, guess));
        }
        let q = Vec3A::from(p);
        let root = &self.boxes[0];
        let mut stack = [(0u32, 0.0f32); 64];
        stack[0] = (0, box_distance2a(q, root.min, root.max));
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (i, d2) = stack[top];
            if d2 >= best2 {
                continue;
            }
            let node = &self.boxes[i as usize];
            if node.count > 0 {
                let first = node.first as usize;
                for t in first..first + node.count as usize {
                    // A triangle's own box is a cheap first test: most of a leaf's triangles
                    // lie farther than the best so far.
                    let (lo, hi) = self.tri_boxes[t];
                    if box_distance2a(q, lo, hi) >= best2 {
                        continue;
                    }
                    let c = closest_point(p, &self.tris[t]);
                    let d2 = c.distance_squared(p);
                    if d2 < best2 {
                        best2 = d2;
                        best = Some((d2, c, t));
                    }
                }
            } else {
                let (left, right) = (i + 1, node.first);
                let (l, r) = (&self.boxes[left as usize], &self.boxes[right as usize]);
                let (dl, dr) = (
                    box_distance2a(q, l.min, l.max),
                    box_distance2a(q, r.min, r.max),
                );
                // The nearer child is searched first (pushed last); a child no nearer than the
                // best so far is not pushed at all.
                let (near, far) = if dl <= dr {
                    ((left, dl), (right, dr))
                } else {
                    ((right, dr), (left, dl))
                };
                if far.1 < best2 {
                    stack[top] = far;
                    top += 1;
                }
                if near.1 < best2 {
                    stack[top] = near;
                    top += 1;
                }
            }
        }
        best
    }

    /// The squared distance to the closest point of any triangle, per point of
    /// `search.points`, where it is below `limit2` (else `None`), into `search.found`: the same
    /// values as [`Bvh::nearest`], found together for points lying near each other.
    ///
    /// The points lie within r of their centre c. The distance is 1-Lipschitz, so a point's
    /// nearest triangle is within d(p) ≤ min(d(c) + r, limit) of it, hence within that + r of
    /// c: one search from c gathers those triangles with their distances from c. A triangle
    /// at distance b from c is at least b − |p − c| from p, so each point weighs them in order
    /// of b and stops at the first farther than its best so far plus |p − c|. A triangle lies
    /// behind the plane through its closest point q to c normal to n = (c − q)/b (q is the
    /// closest point of a convex set), so it is at least b + (p − c)·n from p: most are ruled
    /// out by that without their closest point to p. Every bound is widened by a relative 1e-4
    /// and 1 µm, far more than the rounding of the few operations that make it, so no triangle
    /// that could be nearest is left out, and the nearest's own value is the one kept.
    fn nearest_cluster(&self, search: &mut ClusterSearch, limit2: f32, guess: &mut usize) {
        let ClusterSearch {
            points,
            found,
            near,
            found_near,
            keys,
            candidates,
            stack,
        } = search;
        found.clear();
        let widen = |x: f32| x * (1.0 + 1e-4) + 1e-6;
        let centre = points.iter().sum::<Vec3>() / points.len() as f32;
        let radius = widen(
            points
                .iter()
                .map(|p| p.distance(centre))
                .fold(0.0f32, f32::max),
        );
        // A cluster wider than its cube holds coordinates too large for the cube's key.
        if points.len() < MIN_CLUSTER || radius > 2.0 * CLUSTER {
            for &p in points.iter() {
                let hit = self.nearest(p, limit2, *guess);
                if let Some((_, _, t)) = hit {
                    *guess = t;
                }
                found.push(hit.map(|(d2, _, _)| d2));
            }
            return;
        }
        let limit = limit2.sqrt();
        let reach = widen(limit) + radius;
        let Some((d2, _, t)) = self.nearest(centre, reach * reach, *guess) else {
            // Every point is at least d(c) − r ≥ the limit away.
            found.resize(points.len(), None);
            return;
        };
        *guess = t;
        let reach = widen(widen(d2.sqrt() + radius).min(widen(limit)) + radius);
        let reach2 = reach * reach;

        // The triangles within `reach` of the centre, with their distances from it.
        near.clear();
        let q = Vec3A::from(centre);
        stack.clear();
        stack.push(0u32);
        while let Some(i) = stack.pop() {
            let node = &self.boxes[i as usize];
            if box_distance2a(q, node.min, node.max) >= reach2 {
                continue;
            }
            if node.count > 0 {
                let first = node.first;
                near.extend((first..first + node.count).filter(|&t| {
                    let (lo, hi) = self.tri_boxes[t as usize];
                    box_distance2a(q, lo, hi) < reach2
                }));
            } else {
                stack.push(node.first);
                stack.push(i + 1);
            }
        }
        // Each with its distance b from the centre and the unit normal n of the plane through
        // its closest point q that it lies behind (q is the closest point of a convex set):
        // from p it is at least b + (p − c)·n away. Sorted by b: a distance's bits order as
        // the distance does, so one integer key holds it and the candidate.
        found_near.clear();
        keys.clear();
        for &t in near.iter() {
            let q = closest_point(centre, &self.tris[t as usize]);
            let b2 = q.distance_squared(centre);
            if b2 < reach2 {
                let b = b2.sqrt();
                // Close to the centre the plane's normal is uncertain: no plane bound (a NaN
                // never rules a triangle out).
                let n = if b > 0.01 {
                    (centre - q) / b
                } else {
                    Vec3::NAN
                };
                keys.push(((b.to_bits() as u64) << 32) | found_near.len() as u64);
                found_near.push(Candidate { n, b, t });
            }
        }
        keys.sort_unstable();
        candidates.clear();
        candidates.extend(keys.iter().map(|&key| found_near[key as u32 as usize]));

        for &p in points.iter() {
            let g = p - centre;
            let off = widen(g.length());
            let slack = 1e-4 * off;
            let mut best2 = limit2;
            let mut best = None;
            let mut reach = widen(limit);
            for candidate in candidates.iter() {
                if candidate.b > reach + off {
                    break;
                }
                if candidate.b + g.dot(candidate.n) > reach + slack {
                    continue;
                }
                let d2 = closest_point(p, &self.tris[candidate.t as usize]).distance_squared(p);
                if d2 < best2 {
                    best2 = d2;
                    best = Some(d2);
                    reach = widen(d2.sqrt());
                }
            }
            found.push(best);
        }
    }

    /// The generalised winding number at `p`.
    fn winding(&self, p: Vec3) -> f32 {
        let mut sum = 0.0f32;
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let i = stack[top];
            let node = &self.nodes[i as usize];
            let r = node.centre - p;
            let d2 = r.length_squared();
            if d2 > BETA * BETA * node.radius * node.radius {
                sum += node.normal.dot(r) / (d2 * d2.sqrt());
            } else if node.count > 0 {
                let first = node.first as usize;
                for t in &self.tris[first..first + node.count as usize] {
                    sum += solid_angle(p, t);
                }
            } else {
                stack[top] = node.first;
                stack[top + 1] = i + 1;
                top += 2;
            }
        }
        sum / (4.0 * std::f32::consts::PI)
    }
}

/// What [`Bvh::nearest_cluster`] reads and writes, kept across clusters so that its buffers
/// are allocated once per batch.
#[derive(Default)]
struct ClusterSearch {
    /// The cluster's points.
    points: Vec<Vec3>,
    /// Per point, the squared distance found (`None`: at least the limit).
    found: Vec<Option<f32>>,
    /// The triangles whose boxes are within reach of the cluster's centre.
    near: Vec<u32>,
    /// The triangles within reach, as found.
    found_near: Vec<Candidate>,
    /// Their sort keys: distance from the centre (bits) above the index in `found_near`.
    keys: Vec<u64>,
    /// The triangles that may be nearest to a point of the cluster, nearest the centre first.
    candidates: Vec<Candidate>,
    /// The gathering search's nodes still to open.
    stack: Vec<u32>,
}

/// A triangle that may be nearest to a point of a cluster, seen from the cluster's centre.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    /// The unit normal of the plane through its closest point that it lies behind (NaN: none).
    n: Vec3,
    /// Its distance from the centre.
    b: f32,
    /// The triangle.
    t: u32,
}

/// Builds the subtree of the triangles `order[start..end]` names (reordering those indices) and
/// returns its node's index.
fn build(
    tris: &[[Vec3; 3]],
    order: &mut [u32],
    start: usize,
    end: usize,
    nodes: &mut Vec<Node>,
) -> u32 {
    let index = nodes.len() as u32;
    let part = || order[start..end].iter().map(|&t| &tris[t as usize]);
    let (mut min, mut max) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    let (mut cmin, mut cmax) = (min, max);
    let (mut area, mut weighted, mut normal) = (0.0f32, Vec3::ZERO, Vec3::ZERO);
    for t in part() {
        for &p in t {
            min = min.min(p);
            max = max.max(p);
        }
        let centroid = (t[0] + t[1] + t[2]) / 3.0;
        cmin = cmin.min(centroid);
        cmax = cmax.max(centroid);
        let n = 0.5 * (t[1] - t[0]).cross(t[2] - t[0]);
        let a = n.length();
        area += a;
        weighted += centroid * a;
        normal += n;
    }
    let centre = weighted / area;
    let radius = part()
        .flatten()
        .map(|p| p.distance(centre))
        .fold(0.0f32, f32::max);
    nodes.push(Node {
        min,
        max,
        centre,
        normal,
        radius,
        first: start as u32,
        count: (end - start) as u32,
    });
    if end - start > LEAF {
        // Split at the median centroid along the centroids' longest axis.
        let axis = (cmax - cmin).max_position();
        let mid = (end - start) / 2;
        let key = |t: u32| {
            let t = &tris[t as usize];
            t[0][axis] + t[1][axis] + t[2][axis]
        };
        order[start..end].select_nth_unstable_by(mid, |&a, &b| key(a).total_cmp(&key(b)));
        build(tris, order, start, start + mid, nodes);
        let right = build(tris, order, start + mid, end, nodes);
        let node = &mut nodes[index as usize];
        node.first = right;
        node.count = 0;
    }
    index
}

/// The holes of a mesh and the caps that close them: the edges not matched by one running the
/// other way (vertices compared by their exact coordinates, so copies of a vertex along a seam
/// count as one), grouped by the vertices they share, each group closed by a fan of triangles
/// from its centroid. The mesh with its caps has every edge matched.
fn holes(tris: &[[Vec3; 3]]) -> Vec<Hole> {
    use std::collections::HashMap;
    let key = |p: Vec3| p.to_array().map(f32::to_bits);
    let mut balance: HashMap<([u32; 3], [u32; 3]), i32> = HashMap::with_capacity(3 * tris.len());
    let mut position: HashMap<[u32; 3], Vec3> = HashMap::new();
    for t in tris {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let (ka, kb) = (key(a), key(b));
            // +1 for a → b, −1 for b → a, on the edge's key with its ends in order.
            let (edge, step) = if ka < kb {
                ((ka, kb), 1)
            } else {
                ((kb, ka), -1)
            };
            *balance.entry(edge).or_insert(0) += step;
            position.entry(ka).or_insert(a);
        }
    }
    // Each unmatched edge, as often as it is unmatched, running the way the mesh has it.
    let mut open: Vec<Edge> = Vec::new();
    let mut edges: Vec<_> = balance.into_iter().filter(|&(_, b)| b != 0).collect();
    edges.sort_unstable();
    for ((lo, hi), b) in edges {
        for _ in 0..b.unsigned_abs() {
            open.push(if b > 0 { (lo, hi) } else { (hi, lo) });
        }
    }
    if open.is_empty() {
        return Vec::new();
    }
    // Groups: vertices joined by unmatched edges (union-find).
    let mut ids: HashMap<[u32; 3], usize> = HashMap::new();
    for &(a, b) in &open {
        for k in [a, b] {
            let n = ids.len();
            ids.entry(k).or_insert(n);
        }
    }
    let mut parent: Vec<usize> = (0..ids.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for &(a, b) in &open {
        let (ra, rb) = (root(&mut parent, ids[&a]), root(&mut parent, ids[&b]));
        parent[ra] = rb;
    }
    let mut groups: HashMap<usize, Vec<Edge>> = HashMap::new();
    for &(a, b) in &open {
        let r = root(&mut parent, ids[&a]);
        groups.entry(r).or_default().push((a, b));
    }
    let mut groups: Vec<_> = groups.into_values().collect();
    groups.sort_unstable();
    groups
        .into_iter()
        .map(|edges| {
            let centre = edges.iter().map(|(a, _)| position[a]).sum::<Vec3>() / edges.len() as f32;
            let cap: Vec<[Vec3; 3]> = edges
                .iter()
                .map(|(a, b)| [centre, position[b], position[a]])
                .collect();
            let radius = cap
                .iter()
                .map(|t| t[1].distance(centre))
                .fold(0.0f32, f32::max);
            Hole {
                centre,
                radius,
                cap,
            }
        })
        .collect()
}

/// An edge between two vertices named by their coordinates' bits.
type Edge = ([u32; 3], [u32; 3]);

/// A hole of a mesh: its cap (a fan of triangles closing it) and the ball around its centroid
/// that holds the cap.
struct Hole {
    centre: Vec3,
    radius: f32,
    cap: Vec<[Vec3; 3]>,
}

/// `passes` passes of the [1, 2, 1]/4 filter along x, y and z over the gradient (the distances
/// stay exact; the border nodes, all far from the surface, keep their values).
fn smooth(nodes: &mut [[f32; 4]], dims: [usize; 3], passes: usize) {
    let strides = [1, dims[0], dims[0] * dims[1]];
    let mut copy = nodes.to_vec();
    for _ in 0..passes {
        for axis in 0..3 {
            copy.copy_from_slice(nodes);
            let s = strides[axis];
            for z in 0..dims[2] {
                for y in 0..dims[1] {
                    for x in 0..dims[0] {
                        let at = [x, y, z][axis];
                        if at == 0 || at + 1 == dims[axis] {
                            continue;
                        }
                        let i = x + dims[0] * (y + dims[1] * z);
                        let (a, b, c) = (copy[i - s], copy[i], copy[i + s]);
                        for k in 1..4 {
                            nodes[i][k] = 0.25 * a[k] + 0.5 * b[k] + 0.25 * c[k];
                        }
                    }
                }
            }
        }
    }
}

/// Squared distance from `p` to the box (0 inside). The per-axis gaps are taken in four lanes;
/// their squares are summed in a fixed order, so the value has the same bits on every target.
#[inline]
fn box_distance2a(p: Vec3A, min: Vec3A, max: Vec3A) -> f32 {
    let d = (min - p).max(p - max).max(Vec3A::ZERO);
    d.x * d.x + d.y * d.y + d.z * d.z
}

/// The sampled field: per node the signed distance and its gradient, x fastest.
#[derive(Clone)]
struct Grid {
    origin: Vec3,
    cell: f32,
    band: f32,
    dims: [usize; 3],
    nodes: Vec<[f32; 4]>,
}

impl Grid {
    fn new(bvh: &Bvh, min: Vec3, max: Vec3) -> Grid {
        let extent = max - min;
        let mut cell = CELL;
        let count = |cell: f32, band: f32| {
            let pad = band + cell;
            ((extent + Vec3::splat(2.0 * pad)) / cell)
                .ceil()
                .to_array()
                .map(|n| n as usize + 1)
        };
        let band_for = |cell: f32| BAND.max(2.5 * cell);
        while count(cell, band_for(cell)).iter().product::<usize>() > MAX_NODES {
            cell *= 1.125;
        }
        let band = band_for(cell);
        let dims = count(cell, band);
        // Centred on the avatar's box, so the margins on both sides are equal.
        let span = Vec3::new(
            (dims[0] - 1) as f32,
            (dims[1] - 1) as f32,
            (dims[2] - 1) as f32,
        ) * cell;
        let origin = 0.5 * (min + max) - 0.5 * span;
        let node =
            |x: usize, y: usize, z: usize| origin + Vec3::new(x as f32, y as f32, z as f32) * cell;
        let index = |x: usize, y: usize, z: usize| x + dims[0] * (y + dims[1] * z);
        let total = dims.iter().product();

        // Blocks of BLOCK³ nodes none of which is within the band of a triangle: one query at
        // the block's centre rules out them all.
        let blocks = dims.map(|n| n.div_ceil(BLOCK));
        let block_centre = |bx: usize, by: usize, bz: usize| {
            let lo = node(bx * BLOCK, by * BLOCK, bz * BLOCK);
            let hi = node(
                (bx * BLOCK + BLOCK - 1).min(dims[0] - 1),
                (by * BLOCK + BLOCK - 1).min(dims[1] - 1),
                (bz * BLOCK + BLOCK - 1).min(dims[2] - 1),
            );
            (0.5 * (lo + hi), 0.5 * (hi - lo).length())
        };
        let mut near_block = vec![false; blocks.iter().product()];
        let mut guess = 0;
        for bz in 0..blocks[2] {
            for by in 0..blocks[1] {
                for bx in 0..blocks[0] {
                    let (centre, half_diagonal) = block_centre(bx, by, bz);
                    let reach = band + half_diagonal;
                    let Some((d2, _, t)) = bvh.nearest(centre, reach * reach, guess) else {
                        continue;
                    };
                    guess = t;
                    near_block[bx + blocks[0] * (by + blocks[1] * bz)] =
                        d2.sqrt() < band + half_diagonal;
                }
            }
        }

        // Unsigned distances (the band where no triangle is nearer: a lower bound there) and
        // the closest points.
        let mut distance = vec![band; total];
        let mut closest: Vec<Option<(Vec3, u32)>> = vec![None; total];
        let mut guess = 0;
        for z in 0..dims[2] {
            for y in 0..dims[1] {
                for x in 0..dims[0] {
                    let block = x / BLOCK + blocks[0] * (y / BLOCK + blocks[1] * (z / BLOCK));
                    if !near_block[block] {
                        continue;
                    }
                    let i = index(x, y, z);
                    // The neighbour's nearest triangle is a close first guess.
                    let previous = [
                        (x > 0).then(|| i - 1),
                        (y > 0).then(|| i - dims[0]),
                        (z > 0).then(|| i - dims[0] * dims[1]),
                    ];
                    if let Some((_, t)) = previous.into_iter().flatten().find_map(|j| closest[j]) {
                        guess = t as usize;
                    }
                    if let Some((d2, c, t)) = bvh.nearest(node(x, y, z), band * band, guess) {
                        guess = t;
                        distance[i] = d2.sqrt();
                        closest[i] = Some((c, t as u32));
                    }
                }
            }
        }
        // Inside or out. Closed by caps over its holes, the mesh's winding number is a whole
        // number off the surface that changes by one at each crossing, so counting crossings
        // along each row of nodes from the grid's border (outside: 0) gives it exactly. The
        // mesh's own is that less the caps': summed exactly near each cap, and less than 0.06
        // farther than twice the cap's radius from its centre (a disk of radius R seen from 2R
        // subtends at most 2π(1 − 2/√5)), which cannot move a whole number across ½.
        let holes = holes(&bvh.tris);
        let mut closed = bvh.tris.clone();
        closed.extend(holes.iter().flat_map(|h| h.cap.iter().copied()));
        let whole = rows_winding(&closed, dims, origin, cell);
        let mut winding: Vec<f32> = whole.iter().map(|&w| w as f32).collect();
        for hole in &holes {
            let reach = 2.0 * hole.radius + cell;
            let lo = ((hole.centre - Vec3::splat(reach) - origin) / cell)
                .floor()
                .max(Vec3::ZERO);
            let hi = ((hole.centre + Vec3::splat(reach) - origin) / cell).ceil();
            for z in lo.z as usize..=(hi.z as usize).min(dims[2] - 1) {
                for y in lo.y as usize..=(hi.y as usize).min(dims[1] - 1) {
                    for x in lo.x as usize..=(hi.x as usize).min(dims[0] - 1) {
                        let p = node(x, y, z);
                        if p.distance(hole.centre) <= reach {
                            let cap: f32 = hole.cap.iter().map(|t| solid_angle(p, t)).sum();
                            winding[index(x, y, z)] -= cap / (4.0 * std::f32::consts::PI);
                        }
                    }
                }
            }
        }
        let inside: Vec<bool> = winding.iter().map(|w| w.abs() >= 0.5).collect();

        let mut nodes: Vec<[f32; 4]> = (0..total)
            .map(|i| {
                let sign = if inside[i] { -1.0 } else { 1.0 };
                let Some((c, t)) = closest[i] else {
                    return [sign * band, 0.0, 0.0, 0.0];
                };
                let x = i % dims[0];
                let y = (i / dims[0]) % dims[1];
                let z = i / (dims[0] * dims[1]);
                let p = node(x, y, z);
                let d = distance[i];
                let gradient = if d > 1e-6 * cell {
                    (p - c) * (sign / d)
                } else {
                    // On the surface: the triangle's normal, turned outwards.
                    let tri = &bvh.tris[t as usize];
                    let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize();
                    if bvh.winding(p + n * (0.01 * cell)).abs() < 0.5 {
                        n
                    } else {
                        -n
                    }
                };
                [sign * d, gradient.x, gradient.y, gradient.z]
            })
            .collect();

        smooth(&mut nodes, dims, SMOOTHING);
        Grid {
            origin,
            cell,
            band,
            dims,
            nodes,
        }
    }

    /// The trilinear distance and gradient at `p`; outside the grid, a lower bound of the
    /// distance (no triangle is within the band of the grid's border) and no gradient.
    #[inline]
    fn sample(&self, p: Vec3) -> (f32, Vec3) {
        let g = (p - self.origin) / self.cell;
        let [nx, ny, nz] = self.dims;
        let top = Vec3::new((nx - 1) as f32, (ny - 1) as f32, (nz - 1) as f32);
        if !(g.cmpge(Vec3::ZERO).all() && g.cmple(top).all()) {
            let outside = (-g).max(g - top).max(Vec3::ZERO).length() * self.cell;
            return (self.band.max(outside), Vec3::ZERO);
        }
        let base = g.floor().min(top - Vec3::ONE);
        let t = g - base;
        let (x, y, z) = (base.x as usize, base.y as usize, base.z as usize);
        let i = x + nx * (y + ny * z);
        let (sy, sz) = (nx, nx * ny);
        let n = &self.nodes;
        let lerp = |a: &[f32; 4], b: &[f32; 4], s: f32| -> [f32; 4] {
            [
                a[0] + (b[0] - a[0]) * s,
                a[1] + (b[1] - a[1]) * s,
                a[2] + (b[2] - a[2]) * s,
                a[3] + (b[3] - a[3]) * s,
            ]
        };
        let x00 = lerp(&n[i], &n[i + 1], t.x);
        let x10 = lerp(&n[i + sy], &n[i + sy + 1], t.x);
        let x01 = lerp(&n[i + sz], &n[i + sz + 1], t.x);
        let x11 = lerp(&n[i + sy + sz], &n[i + sy + sz + 1], t.x);
        let y0 = lerp(&x00, &x10, t.y);
        let y1 = lerp(&x01, &x11, t.y);
        let v = lerp(&y0, &y1, t.z);
        (v[0], Vec3::new(v[1], v[2], v[3]))
    }
}

/// The winding number per node of a closed mesh (every edge matched), from the surface's
/// crossings along each row of nodes in x: each triangle adds ∓1 (by the sign of its normal's x)
/// to the winding number of every node beyond the point where the row's line meets it.
///
/// A line through a shared edge or vertex must meet exactly one of the triangles there, or two
/// that cancel: the test is on the triangles' projections onto (y, z), turned counter-clockwise,
/// with exact orientation signs (f32 differences and their products are exact in f64) and, for
/// points on an edge, a fixed infinitesimal shift of the row (a top-left rule).
fn rows_winding(tris: &[[Vec3; 3]], dims: [usize; 3], origin: Vec3, cell: f32) -> Vec<i32> {
    let (ny, nz) = (dims[1], dims[2]);
    let row_y = |j: usize| origin.y + j as f32 * cell;
    let row_z = |k: usize| origin.z + k as f32 * cell;
    let mut crossings: Vec<Vec<(f64, i32)>> = vec![Vec::new(); ny * nz];
    for t in tris {
        let p = t.map(|v| [v.y as f64, v.z as f64]);
        let orient = |a: [f64; 2], b: [f64; 2], q: [f64; 2]| {
            (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0])
        };
        let area = orient(p[0], p[1], p[2]);
        if area == 0.0 {
            continue; // parallel to the rows: no line crosses it
        }
        // Counter-clockwise in (y, z); the crossing's step is −1 where the normal's x is
        // positive (leaving the inside going +x).
        let (order, step) = if area > 0.0 {
            ([0, 1, 2], -1)
        } else {
            ([0, 2, 1], 1)
        };
        let q = order.map(|k| p[k]);
        let xs = order.map(|k| t[k].x as f64);
        let lo = |c: usize| q.iter().map(|v| v[c]).fold(f64::INFINITY, f64::min);
        let hi = |c: usize| q.iter().map(|v| v[c]).fold(f64::NEG_INFINITY, f64::max);
        // The rows the triangle's box may touch, one more on each side: the rows' own
        // coordinates are rounded in f32, the exact test below decides.
        let first_row =
            |min: f64, o: f32| ((min - o as f64) / cell as f64).floor().max(1.0) as usize - 1;
        let last_row = |max: f64, o: f32, n: usize| {
            let r = ((max - o as f64) / cell as f64).ceil() + 1.0;
            if r < 0.0 {
                None
            } else {
                Some((r as usize).min(n - 1))
            }
        };
        let (Some(j1), Some(k1)) = (last_row(hi(0), origin.y, ny), last_row(hi(1), origin.z, nz))
        else {
            continue;
        };
        for k in first_row(lo(1), origin.z)..=k1 {
            for j in first_row(lo(0), origin.y)..=j1 {
                let r = [row_y(j) as f64, row_z(k) as f64];
                let mut weights = [0.0f64; 3];
                let mut hit = true;
                for e in 0..3 {
                    let (a, b) = (q[e], q[(e + 1) % 3]);
                    let w = orient(a, b, r);
                    // On an edge: as if the row were moved by (ε, ε²) in (y, z), ε → 0, where
                    // the orientation is −dz·ε + dy·ε² (consistent for every edge and vertex).
                    let (dy, dz) = (b[0] - a[0], b[1] - a[1]);
                    let top_left = dz < 0.0 || (dz == 0.0 && dy > 0.0);
                    if w < 0.0 || (w == 0.0 && !top_left) {
                        hit = false;
                        break;
                    }
                    // The weight of the vertex opposite this edge.
                    weights[(e + 2) % 3] = w;
                }
                if hit {
                    let sum: f64 = weights.iter().sum();
                    let x = (0..3).map(|v| weights[v] * xs[v]).sum::<f64>() / sum;
                    crossings[j + ny * k].push((x, step));
                }
            }
        }
    }
    let mut windings = vec![0; dims.iter().product()];
    for (row, list) in crossings.iter_mut().enumerate() {
        list.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut winding = 0i32;
        let mut next = 0;
        for x in 0..dims[0] {
            let at = (origin.x + x as f32 * cell) as f64;
            while next < list.len() && list[next].0 < at {
                winding += list[next].1;
                next += 1;
            }
            windings[x + dims[0] * row] = winding;
        }
    }
    windings
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube's 12 triangles, counter-clockwise seen from outside, from `lo` with side `s`.
    fn cube(lo: Vec3, s: f32) -> Vec<[Vec3; 3]> {
        let v =
            |i: usize| lo + s * Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, (i >> 2) as f32);
        let quads = [
            [0, 2, 3, 1], // z = 0, normal −z
            [4, 5, 7, 6], // z = 1
            [0, 1, 5, 4], // y = 0
            [2, 6, 7, 3], // y = 1
            [0, 4, 6, 2], // x = 0
            [1, 3, 7, 5], // x = 1
        ];
        quads
            .iter()
            .flat_map(|q| [[v(q[0]), v(q[1]), v(q[2])], [v(q[0]), v(q[2]), v(q[3])]])
            .collect()
    }

    #[test]
    fn the_closest_point_is_no_farther_than_any_point_of_the_triangle() {
        let t = [
            Vec3::ZERO,
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.2, 0.8, 0.1),
        ];
        for k in 0..500 {
            let f = k as f32;
            let p = Vec3::new(
                (f * 0.37).sin() * 2.0,
                (f * 0.61).cos() * 2.0,
                (f * 0.13).sin(),
            );
            let c = closest_point(p, &t);
            let best = (0..=40)
                .flat_map(|i| (0..=40 - i).map(move |j| (i as f32 / 40.0, j as f32 / 40.0)))
                .map(|(a, b)| t[0] + (t[1] - t[0]) * a + (t[2] - t[0]) * b)
                .map(|q| q.distance(p))
                .fold(f32::INFINITY, f32::min);
            // The 40-step lattice of the triangle is within 0.02 of every point of it.
            assert!(c.distance(p) <= best + 1e-5, "{p}");
            assert!(c.distance(p) >= best - 0.03, "{p}");
        }
    }

    #[test]
    fn a_closed_cube_winds_once_inside_and_its_rows_agree() {
        let tris = cube(Vec3::splat(-0.1), 0.2);
        assert!(holes(&tris).is_empty());
        let bvh = Bvh::new(tris.clone());
        assert!((bvh.winding(Vec3::ZERO) - 1.0).abs() < 1e-4);
        assert!(bvh.winding(Vec3::splat(0.3)).abs() < 1e-3);
        // Rows through the cube's corners and edges exactly (cell 0.05 from −0.2 hits ±0.1).
        let (dims, origin, cell) = ([9, 9, 9], Vec3::splat(-0.2), 0.05);
        let inside: Vec<bool> = rows_winding(&tris, dims, origin, cell)
            .iter()
            .map(|&w| w != 0)
            .collect();
        let mut count = 0;
        for z in 0..9 {
            for y in 0..9 {
                for x in 0..9 {
                    let p = origin + Vec3::new(x as f32, y as f32, z as f32) * cell;
                    let strictly = p.abs().max_element() < 0.1 - 1e-6;
                    let outside = p.abs().max_element() > 0.1 + 1e-6;
                    let i = x + 9 * (y + 9 * z);
                    if strictly || outside {
                        assert_eq!(inside[i], strictly, "{p}");
                        count += strictly as usize;
                    }
                }
            }
        }
        // The 3³ nodes strictly inside.
        assert_eq!(count, 27);
    }

    #[test]
    fn a_cube_without_its_lid_is_open_and_still_has_an_inside() {
        let mut tris = cube(Vec3::splat(-0.1), 0.2);
        tris.remove(3);
        tris.remove(2); // the lid z = 1
        let holes = holes(&tris);
        assert_eq!(holes.len(), 1);
        // The lid's four edges, closed by a fan from its centre.
        assert_eq!(holes[0].cap.len(), 4);
        assert!(holes[0].centre.distance(Vec3::new(0.0, 0.0, 0.1)) < 1e-6);
        let bvh = Bvh::new(tris);
        // Deep inside, the open lid's solid angle is a fifth or so of the sphere.
        let w = bvh.winding(Vec3::new(0.0, 0.0, -0.05));
        assert!(w > 0.5 && w < 1.0, "{w}");
        assert!(bvh.winding(Vec3::new(0.0, 0.0, 0.3)).abs() < 0.5);
    }
}
