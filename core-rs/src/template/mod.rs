//! The template: the cape mesh at rest, with its pattern (material space), boundary and pins
//! (docs/model.md §1). A template is Billow's default cape, any valid mesh ([`Template::from_mesh`]),
//! or a user's cape imported with its UVs, welds and islands ([`Template::import`], `import.rs`;
//! docs/model.md §15), whose pins and response can be painted (`pins.rs`).

mod import;
mod pins;

pub use import::{
    CapeMesh, CapeSettings, ImportReport, ImportedCape, IslandOverlap, NormalsSource,
    OverlapHandling, PinSource, LAYER_DISTANCE, MAX_VERTICES,
};
pub use pins::{AvatarDistance, NoAvatar, PIN_DISTANCE, TOP_BAND, UPPER_PART};

use crate::geometry::Rect;
use glam::{Vec2, Vec3, Vec3A};
use spade::{
    AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation,
};
use std::collections::HashMap;
use std::fmt;

/// A cape mesh at rest.
#[derive(Clone, Debug)]
pub struct Template {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    indices: Vec<u32>,
    pinned: Vec<bool>,
    loops: Vec<Vec<u32>>,
    bounds: Rect,
    on_avatar: bool,
    welds: Welds,
    /// Painted response per vertex (0–1), scaling the deformability.
    response: Vec<f32>,
    /// The pins the template came with (what a paint with no pins goes back to).
    default_pinned: Vec<bool>,
    /// Per boundary loop, per segment: true where the segment is a UV seam (welded to another
    /// boundary segment), which is not where the cloth ends. Empty: no seams.
    seams: Vec<Vec<bool>>,
    /// Per boundary loop: false for the loops of a layer (a lining sharing another island's
    /// material space), whose edges the free-edge rule takes from the layer it lies on. Empty:
    /// every loop counts.
    free_loops: Vec<bool>,
}

/// Co-located vertices (bit-identical rest positions): each vertex's representative, the lowest
/// index of its group, and the vertices that are not their own representative.
#[derive(Clone, Debug, Default)]
pub(crate) struct Welds {
    /// Per vertex, its representative; empty when no two vertices share a position.
    pub(crate) representative: Vec<u32>,
    /// Every vertex whose representative is another vertex, in increasing order.
    pub(crate) members: Vec<u32>,
    /// Every vertex of a weld (representatives and members), in increasing order: the seams'
    /// sites.
    pub(crate) sites: Vec<u32>,
    /// Per site, its weld's index among the welds.
    pub(crate) site_weld: Vec<u32>,
    /// Per weld, 1 / its number of vertices.
    pub(crate) weld_share: Vec<f32>,
    /// The seam blend (docs/model.md §15.2): vertices within [`SEAM_BLEND`] of a seam in
    /// material space, each with its nearest site and the weight 1 − smoothstep(d / SEAM_BLEND)
    /// with which it takes the difference between the weld's mean field and that site's own.
    pub(crate) blend: Vec<SeamBlend>,
}

/// How far from a seam, in material space, the field blends across it (metres): about half the
/// default wave spacing, so the seam's correction turns no faster than the waves do.
pub const SEAM_BLEND: f32 = 0.15;

/// One vertex of the seam blend.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SeamBlend {
    pub(crate) vertex: u32,
    pub(crate) site: u32,
    pub(crate) weight: f32,
}

/// Why a mesh cannot be a template.
#[derive(Clone, Debug, PartialEq)]
pub enum TemplateError {
    /// An array's length does not fit the others (e.g. normals not 3 per vertex).
    LengthMismatch {
        /// Which array.
        what: &'static str,
        /// Its length.
        len: usize,
        /// The length it must have.
        expected: usize,
    },
    /// A coordinate is NaN or infinite.
    NotFinite {
        /// Which array.
        what: &'static str,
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
    /// No triangles at all.
    NoTriangles,
    /// A triangle with zero area in material space, or a repeated vertex.
    DegenerateTriangle {
        /// The triangle.
        triangle: usize,
    },
    /// An edge shared by more than two triangles, or twice in the same direction.
    NonManifoldEdge {
        /// One end.
        a: u32,
        /// The other.
        b: u32,
    },
    /// A normal of length zero.
    ZeroNormal {
        /// The vertex.
        vertex: usize,
    },
    /// An imported cape without UVs.
    NoUvs,
    /// Every UV triangle of an imported cape has zero area.
    ZeroAreaUvs,
    /// More vertices than an imported cape may have.
    TooManyVertices {
        /// How many the mesh has.
        count: usize,
        /// The cap ([`MAX_VERTICES`]).
        cap: usize,
    },
    /// A pattern (material space: the UVs, times the UV scale on import) wider or taller than
    /// [`MAX_PATTERN_SIZE`] metres, or beyond what an f32 holds.
    PatternTooLarge {
        /// Its larger side, metres (infinite when the scaled UVs overflow).
        size: f32,
    },
    /// A UV scale that is not a positive finite number.
    BadUvScale {
        /// The value given.
        value: f32,
    },
    /// Painted pins or response whose length is not one per vertex.
    PaintLength {
        /// "pins" or "response".
        what: &'static str,
        /// Its length.
        len: usize,
        /// The number of vertices.
        expected: usize,
    },
    /// A response outside [0, 1] or not a number.
    BadResponse {
        /// The vertex.
        vertex: usize,
        /// Its value.
        value: f32,
    },
}

impl TemplateError {
    /// What the error is about, for a user interface: `"paint"` for painted pins and response,
    /// `"cape"` for everything else.
    pub fn field(&self) -> &'static str {
        match self {
            TemplateError::PaintLength { .. } | TemplateError::BadResponse { .. } => "paint",
            _ => "cape",
        }
    }
}

impl fmt::Display for TemplateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TemplateError::LengthMismatch {
                what,
                len,
                expected,
            } => {
                write!(f, "{what}: length {len}, expected {expected}")
            }
            TemplateError::NotFinite { what, vertex } => {
                write!(f, "{what}: vertex {vertex} is not a finite number")
            }
            TemplateError::IndexOutOfRange { triangle, index } => {
                write!(
                    f,
                    "indices: triangle {triangle} names vertex {index}, which does not exist"
                )
            }
            TemplateError::NoTriangles => write!(f, "indices: the mesh has no triangles"),
            TemplateError::DegenerateTriangle { triangle } => write!(
                f,
                "triangle {triangle} has no area in material space (uvs) or repeats a vertex"
            ),
            TemplateError::NonManifoldEdge { a, b } => {
                write!(
                    f,
                    "edge {a}–{b} is shared by more than two triangles or folds over"
                )
            }
            TemplateError::ZeroNormal { vertex } => {
                write!(f, "normals: vertex {vertex} has length 0")
            }
            TemplateError::NoUvs => write!(
                f,
                "the cape has no UVs (texture coordinates): unwrap it first, they are its pattern"
            ),
            TemplateError::ZeroAreaUvs => {
                write!(f, "the cape's UVs all have zero area: unwrap it first")
            }
            TemplateError::TooManyVertices { count, cap } => write!(
                f,
                "the cape has {count} vertices, more than the {cap} Billow animates: decimate it"
            ),
            TemplateError::PatternTooLarge { size } => write!(
                f,
                "the pattern is {size} m across (its UVs in metres), more than the \
                 {MAX_PATTERN_SIZE} m Billow animates: check the UV scale"
            ),
            TemplateError::BadUvScale { value } => write!(
                f,
                "the UV scale {value} is not a positive number of metres per UV unit"
            ),
            TemplateError::PaintLength {
                what,
                len,
                expected,
            } => write!(
                f,
                "painted {what}: {len} values for a cape of {expected} vertices (one per vertex)"
            ),
            TemplateError::BadResponse { vertex, value } => write!(
                f,
                "painted response: vertex {vertex} has {value}, outside 0 to 1"
            ),
        }
    }
}

impl std::error::Error for TemplateError {}

/// The default cape's pattern, in metres: a flared panel, narrow at the neckline and wide at a
/// rounded hem.
pub mod pattern {
    /// Pattern width at the hem.
    pub const HEM: f32 = 1.3;
    /// Pattern width at the neckline.
    pub const NECKLINE: f32 = 0.45;
    /// Pattern length from the neckline's corners to the hem's corners' height... the bounding box
    /// height.
    pub const LENGTH: f32 = 1.1;
    /// How far the neckline curves down at its middle.
    pub const NECK_DIP: f32 = 0.05;
    /// How far the hem curves down at its middle, below its corners.
    pub const HEM_DIP: f32 = 0.08;
    /// Horizontal centre of the pattern.
    pub const CENTRE: f32 = 0.5 * HEM;

    /// The pattern's bounding box (what [`super::Template::default_cape`]'s `bounds()` gives).
    pub fn bounds() -> crate::geometry::Rect {
        crate::geometry::Rect {
            min: glam::Vec2::ZERO,
            max: glam::Vec2::new(HEM, LENGTH),
        }
    }

    /// The neckline's v at u (between its corners).
    pub fn neckline(u: f32) -> f32 {
        let s = (u - CENTRE) / (0.5 * NECKLINE);
        LENGTH - NECK_DIP * (1.0 - s * s)
    }

    /// The hem's v at u.
    pub fn hem(u: f32) -> f32 {
        let s = (u - CENTRE) / (0.5 * HEM);
        HEM_DIP * s * s
    }
}

/// Where a pattern point hangs in 3D behind the avatar (y up, avatar facing +z).
///
/// The pattern is seen from behind: u grows to the viewer's right, which is −x. The cloth falls
/// from the shoulders, flaring out over the back, and curves forward at the sides.
fn drape(p: Vec2) -> Vec3 {
    let s = pattern::LENGTH - p.y; // down from the top of the pattern
    let x = pattern::CENTRE - p.x;
    let fall = s / pattern::LENGTH;
    let y = 1.465 - 0.985 * s;
    let z = -0.085 - 0.12 * (1.0 - libm::expf(-s / 0.15)) - 0.07 * s + (0.55 - 0.25 * fall) * x * x;
    Vec3::new(x, y, z)
}

fn resample(points: &[Vec2], closed: bool, h: f32, out: &mut Vec<Vec2>) {
    let n = points.len();
    let segs = if closed { n } else { n - 1 };
    for k in 0..segs {
        let (a, b) = (points[k], points[(k + 1) % n]);
        let pieces = ((b - a).length() / h).ceil().max(1.0) as usize;
        for s in 0..pieces {
            out.push(a.lerp(b, s as f32 / pieces as f32));
        }
    }
}

/// The outline, counter-clockwise: hem (left to right), right side, neckline (right to left),
/// left side. Returns the polygon and how many of its first points... the neckline's index range.
fn outline(h: f32) -> (Vec<Vec2>, std::ops::Range<usize>) {
    use pattern::*;
    let curve = |f: &dyn Fn(f32) -> f32, u0: f32, u1: f32| -> Vec<Vec2> {
        (0..=64)
            .map(|k| {
                let u = u0 + (u1 - u0) * k as f32 / 64.0;
                Vec2::new(u, f(u))
            })
            .collect()
    };
    let neck_l = CENTRE - 0.5 * NECKLINE;
    let neck_r = CENTRE + 0.5 * NECKLINE;
    let mut out = Vec::new();
    resample(&curve(&hem, 0.0, HEM), false, h, &mut out);
    resample(
        &[Vec2::new(HEM, hem(HEM)), Vec2::new(neck_r, LENGTH)],
        false,
        h,
        &mut out,
    );
    let neck_start = out.len();
    resample(&curve(&neckline, neck_r, neck_l), false, h, &mut out);
    out.push(Vec2::new(neck_l, LENGTH));
    let neck_end = out.len();
    resample(
        &[Vec2::new(neck_l, LENGTH), Vec2::new(0.0, hem(0.0))],
        false,
        h,
        &mut out,
    );
    out.remove(neck_end); // the left side starts at the neckline's last point
    (out, neck_start..neck_end)
}

/// The largest pattern, in metres along either side, a template may have: far beyond any garment,
/// and small enough that distances across it, and the emitters' paths over it, stay well within
/// f32 (and the peak estimates within their integers).
pub const MAX_PATTERN_SIZE: f32 = 1000.0;

/// Refuses material-space coordinates spread wider than [`MAX_PATTERN_SIZE`] (NaN is refused
/// where each vertex is checked).
pub(crate) fn check_pattern_size(uvs: &[Vec2]) -> Result<(), TemplateError> {
    let finite = uvs.iter().filter(|p| p.is_finite());
    let (lo, hi) = finite.fold((Vec2::INFINITY, Vec2::NEG_INFINITY), |(lo, hi), &p| {
        (lo.min(p), hi.max(p))
    });
    let overflowed = uvs.iter().any(|p| p.x.is_infinite() || p.y.is_infinite());
    let size = if overflowed {
        f32::INFINITY
    } else {
        (hi - lo).max_element()
    };
    // The box of finite corners can itself overflow (−3e38 to 3e38): that is too large too.
    if size > MAX_PATTERN_SIZE {
        return Err(TemplateError::PatternTooLarge { size });
    }
    Ok(())
}

fn on_segment(p: Vec2, a: Vec2, b: Vec2, tol: f32) -> bool {
    let e = b - a;
    let t = ((p - a).dot(e) / e.length_squared().max(1e-20)).clamp(0.0, 1.0);
    (a + e * t).distance(p) <= tol
}

impl Template {
    /// Billow's default cape with about `target_vertices` vertices (at least a few hundred):
    /// neckline 0.45 m, hem 1.3 m, length 1.1 m, meshed by spade's constrained Delaunay
    /// refinement (angles of at least 25°), hanging behind a 1.75 m avatar, pinned along the
    /// neckline, normals pointing away from the body.
    pub fn default_cape(target_vertices: usize) -> Template {
        let target = target_vertices.clamp(100, 400_000) as f32;
        let area = 1.0f32; // about the pattern's area in m²
        let mut h = (2.0 * area / (3f32.sqrt() * target)).sqrt();
        let mut best: Option<Template> = None;
        // Refinement lands near, not on, a vertex count: correct the edge length twice.
        for _ in 0..3 {
            let t = Self::mesh_pattern(h);
            let count = t.vertex_count() as f32;
            let better = best
                .as_ref()
                .is_none_or(|b| (count - target).abs() < (b.vertex_count() as f32 - target).abs());
            h *= (count / target).sqrt();
            if better {
                best = Some(t);
            }
            if (count - target).abs() < 0.05 * target {
                break;
            }
        }
        best.expect("at least one mesh")
    }

    fn mesh_pattern(h: f32) -> Template {
        let (outline, neck) = outline(h);
        let mut cdt: ConstrainedDelaunayTriangulation<Point2<f64>> =
            ConstrainedDelaunayTriangulation::new();
        let pts: Vec<Point2<f64>> = outline
            .iter()
            .map(|p| Point2::new(p.x as f64, p.y as f64))
            .collect();
        cdt.add_constraint_edges(pts, true)
            .expect("the outline's points are finite");
        let max_area = 1.6 * (3f64.sqrt() / 4.0) * (h as f64) * (h as f64);
        let result = cdt.refine(
            RefinementParameters::<f64>::new()
                .with_angle_limit(AngleLimit::from_deg(25.0))
                .with_max_allowed_area(max_area)
                .with_max_additional_vertices(2_000_000)
                .exclude_outer_faces(true),
        );
        let excluded: std::collections::HashSet<_> = result.excluded_faces.into_iter().collect();
        let mut uvs: Vec<Vec2> = cdt
            .vertices()
            .map(|v| {
                let p = v.position();
                Vec2::new(p.x as f32, p.y as f32)
            })
            .collect();
        let mut indices = Vec::new();
        for face in cdt.inner_faces() {
            if excluded.contains(&face.fix()) {
                continue;
            }
            for v in face.vertices() {
                indices.push(v.fix().index() as u32);
            }
        }
        // Renumber: drop unused vertices and order the rest in rows across the pattern, so that
        // vertices near each other in the cloth are near each other in memory.
        let mut used = vec![false; uvs.len()];
        for &i in &indices {
            used[i as usize] = true;
        }
        let row = |p: Vec2| (p.y / (4.0 * h)).floor() as i64;
        let mut order: Vec<u32> = (0..uvs.len() as u32)
            .filter(|&i| used[i as usize])
            .collect();
        order.sort_by(|&a, &b| {
            let (pa, pb) = (uvs[a as usize], uvs[b as usize]);
            row(pa)
                .cmp(&row(pb))
                .then(pa.x.total_cmp(&pb.x))
                .then(pa.y.total_cmp(&pb.y))
        });
        let mut remap = vec![u32::MAX; uvs.len()];
        for (new, &old) in order.iter().enumerate() {
            remap[old as usize] = new as u32;
        }
        uvs = order.iter().map(|&i| uvs[i as usize]).collect();
        for i in indices.iter_mut() {
            *i = remap[*i as usize];
        }
        // Triangles in the vertices' order too, so that a frame's normal pass walks memory
        // forwards instead of jumping across it.
        let (tris, _) = indices.as_chunks::<3>();
        let mut tris = tris.to_vec();
        tris.sort_by_key(|t| *t.iter().min().expect("three"));
        let indices: Vec<u32> = tris.into_iter().flatten().collect();
        let neck_pts: Vec<Vec2> = outline[neck.clone()].to_vec();
        let pinned: Vec<bool> = uvs
            .iter()
            .map(|&p| neck_pts.windows(2).any(|w| on_segment(p, w[0], w[1], 1e-5)))
            .collect();
        let positions: Vec<Vec3> = uvs.iter().map(|&p| drape(p)).collect();
        let normals = vertex_normals(&positions, &indices);
        let mut template = Template::assemble(positions, normals, uvs, indices, pinned);
        template.on_avatar = true;
        template
    }

    /// A template from any triangle mesh: flat arrays of xyz positions, xyz normals (pointing away
    /// from the wearer), uv material coordinates in metres, triangle indices and a pinned flag per
    /// vertex. The boundary loops are derived from the triangles.
    pub fn from_mesh(
        positions: &[f32],
        normals: &[f32],
        uvs: &[f32],
        indices: &[u32],
        pinned: &[bool],
    ) -> Result<Template, TemplateError> {
        let n = check_mesh_arrays(
            positions,
            |_| Ok(()),
            &[
                ("normals", normals.len(), 3),
                ("uvs", uvs.len(), 2),
                ("pinned", pinned.len(), 1),
            ],
            indices,
        )?;
        let pos: Vec<Vec3> = positions.chunks_exact(3).map(Vec3::from_slice).collect();
        let nor: Vec<Vec3> = normals.chunks_exact(3).map(Vec3::from_slice).collect();
        let uv: Vec<Vec2> = uvs.chunks_exact(2).map(Vec2::from_slice).collect();
        for v in 0..n {
            for (what, ok) in [
                ("positions", pos[v].is_finite()),
                ("normals", nor[v].is_finite()),
                ("uvs", uv[v].is_finite()),
            ] {
                if !ok {
                    return Err(TemplateError::NotFinite { what, vertex: v });
                }
            }
            if nor[v].length_squared() == 0.0 {
                return Err(TemplateError::ZeroNormal { vertex: v });
            }
        }
        check_pattern_size(&uv)?;
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for (t, tri) in indices.chunks_exact(3).enumerate() {
            for &i in tri {
                if i as usize >= n {
                    return Err(TemplateError::IndexOutOfRange {
                        triangle: t,
                        index: i,
                    });
                }
            }
            let (a, b, c) = (
                uv[tri[0] as usize],
                uv[tri[1] as usize],
                uv[tri[2] as usize],
            );
            if tri[0] == tri[1]
                || tri[1] == tri[2]
                || tri[0] == tri[2]
                || (b - a).perp_dot(c - a) == 0.0
            {
                return Err(TemplateError::DegenerateTriangle { triangle: t });
            }
            for k in 0..3 {
                let e = (tri[k], tri[(k + 1) % 3]);
                if directed.insert(e, t).is_some() {
                    return Err(TemplateError::NonManifoldEdge { a: e.0, b: e.1 });
                }
            }
        }
        let normals = nor.iter().map(|v| v.normalize()).collect();
        Ok(Template::assemble(
            pos,
            normals,
            uv,
            indices.to_vec(),
            pinned.to_vec(),
        ))
    }

    fn assemble(
        positions: Vec<Vec3>,
        normals: Vec<Vec3>,
        uvs: Vec<Vec2>,
        indices: Vec<u32>,
        pinned: Vec<bool>,
    ) -> Template {
        let loops = boundary_loops(&indices, &uvs);
        Self::assemble_with_loops(positions, normals, uvs, indices, pinned, loops)
    }

    fn assemble_with_loops(
        positions: Vec<Vec3>,
        normals: Vec<Vec3>,
        uvs: Vec<Vec2>,
        indices: Vec<u32>,
        pinned: Vec<bool>,
        loops: Vec<Vec<u32>>,
    ) -> Template {
        let mut bounds = Rect {
            min: Vec2::splat(f32::INFINITY),
            max: Vec2::splat(f32::NEG_INFINITY),
        };
        for &p in &uvs {
            bounds.min = bounds.min.min(p);
            bounds.max = bounds.max.max(p);
        }
        let n = positions.len();
        Template {
            positions,
            normals,
            uvs,
            indices,
            default_pinned: pinned.clone(),
            pinned,
            loops,
            bounds,
            on_avatar: false,
            welds: Welds::default(),
            response: vec![1.0; n],
            seams: Vec::new(),
            free_loops: Vec::new(),
        }
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
    /// Rest positions X_v (metres).
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }
    /// Unit normals n_v, pointing away from the wearer.
    pub fn normals(&self) -> &[Vec3] {
        &self.normals
    }
    /// Material coordinates p_v (metres).
    pub fn uvs(&self) -> &[Vec2] {
        &self.uvs
    }
    /// Triangles, three indices each, counter-clockwise seen from the normals' side.
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }
    /// Which vertices are pinned.
    pub fn pinned(&self) -> &[bool] {
        &self.pinned
    }
    /// The pattern's boundary loops as vertex indices; the outer loop runs counter-clockwise in
    /// material space when the triangles do.
    pub fn boundary_loops(&self) -> &[Vec<u32>] {
        &self.loops
    }
    /// Painted response per vertex, 0–1 (1 unless painted): it scales the deformability.
    pub fn response(&self) -> &[f32] {
        &self.response
    }
    /// Per vertex, the representative of its weld (the lowest index among the vertices at
    /// exactly its rest position; itself when it shares its position with none).
    pub fn weld_representatives(&self) -> Vec<u32> {
        if self.welds.representative.is_empty() {
            (0..self.vertex_count() as u32).collect()
        } else {
            self.welds.representative.clone()
        }
    }
    pub(crate) fn welds(&self) -> &Welds {
        &self.welds
    }
    /// True for the default cape, which hangs on Billow's avatar (see [`crate::body`]).
    pub fn hangs_on_avatar(&self) -> bool {
        self.on_avatar
    }
    /// The pattern's bounding box in material space.
    pub fn bounds(&self) -> Rect {
        self.bounds
    }

    /// The boundary loops as material-space points, with which of their segments are free: not
    /// both ends pinned, and not a UV seam (a seam is sewn to another boundary segment, so the
    /// cloth does not end there). A layer's loops are left out: the layer it lies on has the
    /// same edges.
    pub fn free_edges(&self) -> FreeEdges {
        let counts = |l: usize| self.free_loops.get(l).copied().unwrap_or(true);
        let loops = (0..self.loops.len())
            .filter(|&l| counts(l))
            .map(|l| {
                self.loops[l]
                    .iter()
                    .map(|&v| self.uvs[v as usize])
                    .collect()
            })
            .collect();
        let free = (0..self.loops.len())
            .filter(|&l| counts(l))
            .map(|l| {
                let lp = &self.loops[l];
                (0..lp.len())
                    .map(|k| {
                        let (a, b) = (lp[k] as usize, lp[(k + 1) % lp.len()] as usize);
                        let seam = self.seams.get(l).is_some_and(|s| s[k]);
                        !(seam || self.pinned[a] && self.pinned[b])
                    })
                    .collect()
            })
            .collect();
        FreeEdges { loops, free }
    }

    /// Per boundary loop, per segment, whether it is a UV seam: its two ends' representatives
    /// are the ends of another boundary segment too.
    fn find_seams(&self) -> Vec<Vec<bool>> {
        let rep = |v: u32| self.welds.representative[v as usize];
        let key = |a: u32, b: u32| {
            let (a, b) = (rep(a), rep(b));
            (a.min(b), a.max(b))
        };
        let mut count: HashMap<(u32, u32), u32> = HashMap::new();
        for lp in &self.loops {
            for k in 0..lp.len() {
                *count.entry(key(lp[k], lp[(k + 1) % lp.len()])).or_default() += 1;
            }
        }
        self.loops
            .iter()
            .map(|lp| {
                (0..lp.len())
                    .map(|k| count[&key(lp[k], lp[(k + 1) % lp.len()])] >= 2)
                    .collect()
            })
            .collect()
    }
}

/// A pattern's boundary loops and which of their segments are free edges (see
/// [`Template::free_edges`]).
#[derive(Clone, Debug, PartialEq)]
pub struct FreeEdges {
    /// Each boundary loop, as material-space points.
    pub loops: Vec<Vec<Vec2>>,
    /// Per loop, a flag per segment (from point k to k + 1): true for a free edge, false where
    /// both ends are pinned.
    pub free: Vec<Vec<bool>>,
}

/// Area-weighted vertex normals of a triangle mesh (unit length; the fallback `+z` never occurs on
/// a valid mesh).
pub fn vertex_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut acc = vec![Vec3A::ZERO; positions.len()];
    accumulate_face_normals(|v| positions[v].into(), indices, &mut acc);
    acc.into_iter()
        .map(|n| Vec3::from(n).normalize_or(Vec3::Z))
        .collect()
}

/// Adds each triangle's area-weighted normal to its three vertices' entries in `acc` (which the
/// caller zeroes); `position(v)` gives vertex v. Shared by the template and every frame.
#[inline]
pub(crate) fn accumulate_face_normals(
    position: impl Fn(usize) -> Vec3A,
    indices: &[u32],
    acc: &mut [Vec3A],
) {
    let (tris, _) = indices.as_chunks::<3>();
    for &[a, b, c] in tris {
        let (a, b, c) = (a as usize, b as usize, c as usize);
        let (pa, pb, pc) = (position(a), position(b), position(c));
        let n = (pb - pa).cross(pc - pa);
        acc[a] += n;
        acc[b] += n;
        acc[c] += n;
    }
}

/// Every triangle's directed edges, sorted and without repeats.
pub(crate) fn directed_edges(indices: &[u32]) -> Vec<(u32, u32)> {
    let mut directed: Vec<(u32, u32)> = indices
        .chunks_exact(3)
        .flat_map(|tri| (0..3).map(move |k| (tri[k], tri[(k + 1) % 3])))
        .collect();
    directed.sort_unstable();
    directed.dedup();
    directed
}

/// Chains the edges that belong to one triangle only into loops, longest first. (Sorted edge
/// lists rather than hash sets: a 100k-vertex import spends most of its time here otherwise.)
fn boundary_loops(indices: &[u32], uvs: &[Vec2]) -> Vec<Vec<u32>> {
    loops_from_edges(&directed_edges(indices), uvs)
}

/// [`boundary_loops`] from the triangles' sorted directed edges.
fn loops_from_edges(directed: &[(u32, u32)], uvs: &[Vec2]) -> Vec<Vec<u32>> {
    // The boundary edges, in increasing order: their reverse belongs to no triangle.
    let next: Vec<(u32, u32)> = directed
        .iter()
        .filter(|&&(a, b)| directed.binary_search(&(b, a)).is_err())
        .copied()
        .collect();
    // Each boundary vertex's successor: the first boundary edge leaving it.
    let mut succ = vec![u32::MAX; uvs.len()];
    for &(a, b) in next.iter().rev() {
        succ[a as usize] = b;
    }
    let mut loops = Vec::new();
    let mut seen = vec![false; uvs.len()];
    for &(start, _) in &next {
        if seen[start as usize] {
            continue;
        }
        let mut lp = vec![start];
        seen[start as usize] = true;
        let mut v = start;
        while succ[v as usize] != u32::MAX {
            let w = succ[v as usize];
            if w == start || seen[w as usize] {
                break;
            }
            seen[w as usize] = true;
            lp.push(w);
            v = w;
        }
        if lp.len() >= 3 {
            loops.push(lp);
        }
    }
    let area = |lp: &Vec<u32>| -> f32 {
        (0..lp.len())
            .map(|k| uvs[lp[k] as usize].perp_dot(uvs[lp[(k + 1) % lp.len()] as usize]))
            .sum::<f32>()
            .abs()
    };
    loops.sort_by(|a, b| area(b).total_cmp(&area(a)));
    loops
}

impl Template {
    /// This template placed on an avatar by `fit` (see [`crate::body::MeshBody::shoulder_fit`]):
    /// rest positions scaled and moved; normals (unchanged by a uniform scale), the pattern and
    /// the pins kept, so the waves keep their material-space sizes.
    pub fn fitted(&self, fit: &crate::body::CapeFit) -> Template {
        Template {
            positions: self.positions.iter().map(|&p| fit.apply(p)).collect(),
            ..self.clone()
        }
    }
}
/// The checks of a mesh's flat arrays that [`Template::import`] and [`Template::from_mesh`]
/// share, in this order: the positions whole xyz triples; `before`, the caller's own checks on
/// the vertex count; each of `per_vertex` (its name, its length, its numbers per vertex) as long
/// as the vertices need; the indices whole triangles, at least one. Returns the vertex count.
pub(crate) fn check_mesh_arrays(
    positions: &[f32],
    before: impl FnOnce(usize) -> Result<(), TemplateError>,
    per_vertex: &[(&'static str, usize, usize)],
    indices: &[u32],
) -> Result<usize, TemplateError> {
    if !positions.len().is_multiple_of(3) {
        return Err(TemplateError::LengthMismatch {
            what: "positions",
            len: positions.len(),
            expected: positions.len() / 3 * 3,
        });
    }
    let n = positions.len() / 3;
    before(n)?;
    for &(what, len, per) in per_vertex {
        if len != per * n {
            return Err(TemplateError::LengthMismatch {
                what,
                len,
                expected: per * n,
            });
        }
    }
    if !indices.len().is_multiple_of(3) {
        return Err(TemplateError::LengthMismatch {
            what: "indices",
            len: indices.len(),
            expected: indices.len() / 3 * 3,
        });
    }
    if indices.is_empty() {
        return Err(TemplateError::NoTriangles);
    }
    Ok(n)
}
