//! An avatar's triangles as a signed distance field, built once per avatar (docs/model.md §15).
//!
//! Inside is where the generalised winding number w(p) = Σ Ω_t(p) / 4π (Ω_t the signed solid
//! angle of triangle t seen from p) has |w| ≥ ½. On a closed mesh w is 1 inside and 0 outside;
//! where closed parts overlap it is 2 (still inside); across a hole it falls smoothly from 1 to
//! 0, so an open mesh (no cap at the neck or wrists) still has an inside; and a mesh wound the
//! other way round (w = −1 inside) reads the same. It is summed over a bounding volume hierarchy
//! of the triangles: a cluster seen from farther than [`BETA`] times its radius counts as its
//! dipole (the area-weighted normal at the area-weighted centre), nearer ones triangle by
//! triangle with the exact solid angle.
//!
//! The unsigned distance is the distance to the closest point of any triangle (a nearest query
//! in the same hierarchy). Both are sampled once on a grid over the avatar's box, with the signed
//! distance's gradient at each node; a query interpolates both trilinearly, so the distance and
//! the direction the cloth is pushed in are continuous everywhere (no creases from cell to cell).
//! Nodes farther than the band from every triangle keep ±band and no gradient: the push-out only
//! ever needs the field within [`CLEARANCE`] + [`EASE`] of the surface.

use super::fit::{self, CapeFit};
use super::{eased_distance, CLEARANCE, EASE};
use glam::Vec3;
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
/// Triangles per leaf of the hierarchy.
const LEAF: usize = 4;
/// Nodes per side of the blocks the grid is first culled in.
const BLOCK: usize = 4;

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

    /// Signed distance from `p` (metres, negative inside): the field, clamped to ± the band
    /// where no triangle is within the band, and a lower bound (at least the band) outside the
    /// grid.
    pub fn distance(&self, p: Vec3) -> f32 {
        self.grid.sample(p).0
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
        let (mut d, mut gradient) = self.grid.sample(p);
        let target = eased_distance(d);
        let mut q = p;
        // Two Newton iterations towards the target distance: the surface is curved, one can
        // fall short.
        for iteration in 0..2 {
            if d >= target {
                break;
            }
            let Some(n) = gradient.try_normalize() else {
                break;
            };
            q += n * (target - d);
            if iteration == 0 {
                (d, gradient) = self.grid.sample(q);
            }
        }
        q
    }

    /// Where the default cape goes on this avatar, from the mesh's shape (see [`CapeFit`]).
    pub fn shoulder_fit(&self) -> CapeFit {
        self.fit
    }
}

/// Validates the arrays; returns the number of triangles.
fn check(positions: &[f32], indices: &[u32]) -> Result<usize, BodyError> {
    if positions.len() % 3 != 0 {
        return Err(BodyError::LengthMismatch {
            what: "positions",
            len: positions.len(),
        });
    }
    if indices.len() % 3 != 0 {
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

/// A bounding volume hierarchy of triangles, for nearest-point queries and the winding number.
struct Bvh {
    tris: Vec<[Vec3; 3]>,
    nodes: Vec<Node>,
    /// Every edge has a twin running the other way (positions compared exactly): the winding
    /// number is then a whole number off the surface.
    closed: bool,
}

impl Bvh {
    fn new(mut tris: Vec<[Vec3; 3]>) -> Bvh {
        let closed = is_closed(&tris);
        let mut nodes = Vec::with_capacity(2 * tris.len() / LEAF + 1);
        let n = tris.len();
        build(&mut tris, 0, n, &mut nodes);
        Bvh {
            tris,
            nodes,
            closed,
        }
    }

    /// The closest point of any triangle to `p` closer than √`limit2` (distance squared, point,
    /// triangle), starting from a guess of the nearest triangle.
    fn nearest(&self, p: Vec3, limit2: f32, guess: usize) -> Option<(f32, Vec3, usize)> {
        let mut best = None;
        let mut best2 = limit2;
        let c = closest_point(p, &self.tris[guess]);
        if c.distance_squared(p) < best2 {
            best2 = c.distance_squared(p);
            best = Some((best2, c, guess));
        }
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            if box_distance2(p, node.min, node.max) >= best2 {
                continue;
            }
            if node.count > 0 {
                let first = node.first as usize;
                for t in first..first + node.count as usize {
                    let c = closest_point(p, &self.tris[t]);
                    let d2 = c.distance_squared(p);
                    if d2 < best2 {
                        best2 = d2;
                        best = Some((d2, c, t));
                    }
                }
            } else {
                let left = stack[top] + 1;
                let right = node.first;
                let (l, r) = (&self.nodes[left as usize], &self.nodes[right as usize]);
                let (dl, dr) = (
                    box_distance2(p, l.min, l.max),
                    box_distance2(p, r.min, r.max),
                );
                // The nearer child is searched first (pushed last).
                let (near, far) = if dl <= dr {
                    (left, right)
                } else {
                    (right, left)
                };
                stack[top] = far;
                stack[top + 1] = near;
                top += 2;
            }
        }
        best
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

/// Builds the subtree of `tris[start..end]` (reordering them) and returns its node's index.
fn build(tris: &mut [[Vec3; 3]], start: usize, end: usize, nodes: &mut Vec<Node>) -> u32 {
    let index = nodes.len() as u32;
    let part = &tris[start..end];
    let (mut min, mut max) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    let (mut cmin, mut cmax) = (min, max);
    let (mut area, mut weighted, mut normal) = (0.0f32, Vec3::ZERO, Vec3::ZERO);
    for t in part {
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
    let radius = part
        .iter()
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
        let key = |t: &[Vec3; 3]| t[0][axis] + t[1][axis] + t[2][axis];
        tris[start..end].select_nth_unstable_by(mid, |a, b| key(a).total_cmp(&key(b)));
        build(tris, start, start + mid, nodes);
        let right = build(tris, start + mid, end, nodes);
        let node = &mut nodes[index as usize];
        node.first = right;
        node.count = 0;
    }
    index
}

/// Whether every directed edge (a, b) of the triangles is matched by one (b, a), vertices
/// compared by their exact coordinates (so copies of a vertex along a seam count as one).
fn is_closed(tris: &[[Vec3; 3]]) -> bool {
    let key = |p: Vec3| p.to_array().map(f32::to_bits);
    let mut balance: std::collections::HashMap<([u32; 3], [u32; 3]), i32> =
        std::collections::HashMap::with_capacity(3 * tris.len());
    for t in tris {
        for k in 0..3 {
            let (a, b) = (key(t[k]), key(t[(k + 1) % 3]));
            // +1 for a → b, −1 for b → a, on the edge's key with its ends in order.
            let (edge, step) = if a < b { ((a, b), 1) } else { ((b, a), -1) };
            *balance.entry(edge).or_insert(0) += step;
        }
    }
    balance.values().all(|&b| b == 0)
}

/// Squared distance from `p` to the box (0 inside).
fn box_distance2(p: Vec3, min: Vec3, max: Vec3) -> f32 {
    let d = (min - p).max(p - max).max(Vec3::ZERO);
    d.length_squared()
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
        let mut near_block = vec![false; blocks.iter().product()];
        for bz in 0..blocks[2] {
            for by in 0..blocks[1] {
                for bx in 0..blocks[0] {
                    let lo = node(bx * BLOCK, by * BLOCK, bz * BLOCK);
                    let hi = node(
                        (bx * BLOCK + BLOCK - 1).min(dims[0] - 1),
                        (by * BLOCK + BLOCK - 1).min(dims[1] - 1),
                        (bz * BLOCK + BLOCK - 1).min(dims[2] - 1),
                    );
                    let reach = band + 0.5 * (hi - lo).length();
                    near_block[bx + blocks[0] * (by + blocks[1] * bz)] =
                        bvh.nearest(0.5 * (lo + hi), reach * reach, 0).is_some();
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
        // Inside or out. On a closed mesh the winding number is a whole number that changes by
        // one at each crossing of the surface, so counting crossings along each row of nodes from
        // the grid's border (outside: 0) gives it exactly. On an open mesh it is summed at every
        // node within the band; farther nodes, in blocks far from every triangle, take the side
        // the block's corners agree on (the winding number varies slowly there) when they agree
        // clearly, and are summed otherwise.
        let inside = if bvh.closed {
            rows_inside(&bvh.tris, dims, origin, cell)
        } else {
            let mut inside = vec![false; total];
            let mut corners = CornerWindings::new(bvh, dims, node);
            for z in 0..dims[2] {
                for y in 0..dims[1] {
                    for x in 0..dims[0] {
                        let i = index(x, y, z);
                        let block = x / BLOCK + blocks[0] * (y / BLOCK + blocks[1] * (z / BLOCK));
                        if closest[i].is_none() && !near_block[block] {
                            if let Some(side) = corners.side(x, y, z) {
                                inside[i] = side;
                                continue;
                            }
                        }
                        inside[i] = bvh.winding(node(x, y, z)).abs() >= 0.5;
                    }
                }
            }
            inside
        };

        let nodes = (0..total)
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

/// Inside (|w| ≥ ½) per node of a closed mesh, from the surface's crossings along each row of
/// nodes in x: each triangle adds ∓1 (by the sign of its normal's x) to the winding number of
/// every node beyond the point where the row's line meets it.
///
/// A line through a shared edge or vertex must meet exactly one of the triangles there, or two
/// that cancel: the test is on the triangles' projections onto (y, z), turned counter-clockwise,
/// with exact orientation signs (f32 differences and their products are exact in f64) and, for
/// points on an edge, a fixed infinitesimal shift of the row (a top-left rule).
fn rows_inside(tris: &[[Vec3; 3]], dims: [usize; 3], origin: Vec3, cell: f32) -> Vec<bool> {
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
    let mut inside = vec![false; dims.iter().product()];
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
            inside[x + dims[0] * row] = winding != 0;
        }
    }
    inside
}

/// Winding numbers at the corners of the blocks (every BLOCK-th node), computed when first
/// asked for.
struct CornerWindings<'a, F: Fn(usize, usize, usize) -> Vec3> {
    bvh: &'a Bvh,
    dims: [usize; 3],
    node: F,
    lattice: [usize; 3],
    values: Vec<Option<f32>>,
}

impl<'a, F: Fn(usize, usize, usize) -> Vec3> CornerWindings<'a, F> {
    fn new(bvh: &'a Bvh, dims: [usize; 3], node: F) -> Self {
        // Corners up to the block past the last node (clamped to the grid).
        let lattice = dims.map(|n| (n - 1) / BLOCK + 2);
        CornerWindings {
            bvh,
            dims,
            node,
            lattice,
            values: vec![None; lattice.iter().product()],
        }
    }

    /// The side the corners of the block holding node (x, y, z) agree on, when every |w| is at
    /// least 0.2 from ½ on the same side.
    fn side(&mut self, x: usize, y: usize, z: usize) -> Option<bool> {
        let (bx, by, bz) = (x / BLOCK, y / BLOCK, z / BLOCK);
        let mut sides = [false; 8];
        for (k, side) in sides.iter_mut().enumerate() {
            let (cx, cy, cz) = (bx + (k & 1), by + ((k >> 1) & 1), bz + (k >> 2));
            let w = self.corner(cx, cy, cz).abs();
            if (w - 0.5).abs() < 0.2 {
                return None;
            }
            *side = w > 0.5;
        }
        sides.iter().all(|&s| s == sides[0]).then_some(sides[0])
    }

    fn corner(&mut self, cx: usize, cy: usize, cz: usize) -> f32 {
        let k = cx + self.lattice[0] * (cy + self.lattice[1] * cz);
        if let Some(w) = self.values[k] {
            return w;
        }
        let at = |c: usize, n: usize| (c * BLOCK).min(n - 1);
        let p = (self.node)(
            at(cx, self.dims[0]),
            at(cy, self.dims[1]),
            at(cz, self.dims[2]),
        );
        let w = self.bvh.winding(p);
        self.values[k] = Some(w);
        w
    }
}
