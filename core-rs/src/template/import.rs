//! Importing a user's cape (docs/model.md §15): its UVs scaled to metres become the material
//! space, co-located vertices are welded, overlapping UV islands are made layers or moved
//! apart, normals are taken from the file or computed and turned away from the wearer, and the
//! pins come from the avatar, the top band or the user's paint.

use super::pins::{self, check_paint, take_representatives, AvatarDistance};
use super::{
    check_mesh_arrays, vertex_normals, SeamBlend, Template, TemplateError, Welds, SEAM_BLEND,
};
use crate::curves::smoothstep;
use crate::deformability;
use glam::{Vec2, Vec3};
use serde::Serialize;
use std::collections::{HashMap, HashSet};

/// The most vertices an imported cape may have.
pub const MAX_VERTICES: usize = 1_000_000;
/// How far (metres, beyond one edge length) an overlapping island may lie from the island it
/// overlaps and still be a layer of it: a lining sits a few millimetres behind its cloth.
pub const LAYER_DISTANCE: f32 = 0.02;
/// The share of an overlapping island's vertices that must lie on the other island for it to be a
/// layer (a few may stray at a hem or a fold).
const LAYER_SHARE: f32 = 0.9;

/// A user's cape mesh, as flat arrays (the file's vertex order and count are kept).
#[derive(Clone, Copy, Debug)]
pub struct CapeMesh<'a> {
    /// xyz per vertex, metres, y up.
    pub positions: &'a [f32],
    /// xyz per vertex from the file, or `None` (or empty) to compute them.
    pub normals: Option<&'a [f32]>,
    /// uv per vertex, in the file's units.
    pub uvs: &'a [f32],
    /// Triangles, three indices each.
    pub indices: &'a [u32],
}

/// How to import a cape.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CapeSettings {
    /// Metres per UV unit; `None` for the median ratio of 3D to UV edge lengths.
    pub uv_scale: Option<f32>,
    /// Painted pins, one per vertex; `None` for the default pins.
    pub pins: Option<Vec<bool>>,
    /// Painted response (0–1), one per vertex; `None` for 1 everywhere.
    pub response: Option<Vec<f32>>,
}

/// An imported cape: its template and what the import did.
#[derive(Clone, Debug)]
pub struct ImportedCape {
    /// The template, ready for [`crate::Animation::new`].
    pub template: Template,
    /// What the import found and did.
    pub report: ImportReport,
}

/// Where the pins came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum PinSource {
    /// The user's paint.
    Painted,
    /// The vertices lying on the avatar's shoulders and neck.
    Avatar,
    /// The top band of the cape by height.
    TopBand,
}

/// Where the rest normals came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum NormalsSource {
    /// The file, normalised.
    File,
    /// The file, with its zero or non-finite normals recomputed.
    Repaired,
    /// Computed from the triangles (area-weighted).
    Computed,
}

/// What was done with an island that overlaps another in UV space.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum OverlapHandling {
    /// It lies on the other island in 3D (a lining): it shares its material space, so the two
    /// layers move together.
    Layer,
    /// It lies elsewhere (a mirrored half): it was moved in material space beside the pattern,
    /// so it has its own waves.
    MovedBeside,
}

/// One overlap between UV islands.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct IslandOverlap {
    /// The island that was handled (islands are numbered by their lowest vertex).
    pub island: usize,
    /// The island it overlaps, which stays where it is.
    pub overlaps: usize,
    /// What was done.
    pub handling: OverlapHandling,
    /// For a layer: whether its normals were turned to match the island it lies on.
    pub normals_flipped: bool,
    /// For a moved island: how far it moved along u (metres).
    pub moved_by: f32,
}

/// What an import found and did (JSON with camelCase names over the wasm boundary).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ImportReport {
    /// Vertices, as in the file.
    pub vertices: usize,
    /// Triangles, as in the file.
    pub triangles: usize,
    /// The UV scale used (metres per UV unit).
    pub uv_scale: f32,
    /// The median ratio of 3D to UV edge lengths (the default scale).
    pub median_uv_scale: f32,
    /// Vertices that share their exact position with another (UV seams).
    pub welded_vertices: usize,
    /// Groups of co-located vertices.
    pub weld_groups: usize,
    /// Boundary segments sewn to another at a UV seam (not free edges).
    pub seam_segments: usize,
    /// Connected pieces of the UV layout.
    pub islands: usize,
    /// Each overlap between islands and how it was handled.
    pub overlaps: Vec<IslandOverlap>,
    /// Where the pins came from.
    pub pin_source: PinSource,
    /// How many vertices are pinned.
    pub pinned_vertices: usize,
    /// Where the normals came from.
    pub normals: NormalsSource,
    /// Whether the normals were turned around to point away from the avatar.
    pub normals_flipped: bool,
    /// Islands whose triangles were reversed to wind counter-clockwise seen from the normals.
    pub reversed_islands: usize,
    /// UV triangles with zero area (tolerated).
    pub zero_area_uv_triangles: usize,
    /// Sentences for the user about what was repaired or assumed.
    pub notices: Vec<String>,
}

impl ImportReport {
    /// The report as JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("the report serialises")
    }
}

/// The mesh's arrays checked and read into vectors.
struct Checked {
    positions: Vec<Vec3>,
    uvs: Vec<Vec2>,
    normals: Option<Vec<Vec3>>,
}

fn check_mesh(mesh: &CapeMesh) -> Result<Checked, TemplateError> {
    let CapeMesh {
        positions,
        normals,
        uvs,
        indices,
    } = *mesh;
    let normals = normals.filter(|x| !x.is_empty());
    let n = check_mesh_arrays(
        positions,
        |n| {
            if n > MAX_VERTICES {
                return Err(TemplateError::TooManyVertices {
                    count: n,
                    cap: MAX_VERTICES,
                });
            }
            if uvs.is_empty() && n > 0 {
                return Err(TemplateError::NoUvs);
            }
            Ok(())
        },
        &[
            ("uvs", uvs.len(), 2),
            // Normals are optional: absent, they pass.
            ("normals", normals.map_or(positions.len(), <[f32]>::len), 3),
        ],
        indices,
    )?;
    let pos: Vec<Vec3> = positions.chunks_exact(3).map(Vec3::from_slice).collect();
    let uv: Vec<Vec2> = uvs.chunks_exact(2).map(Vec2::from_slice).collect();
    for v in 0..n {
        for (what, ok) in [
            ("positions", pos[v].is_finite()),
            ("uvs", uv[v].is_finite()),
        ] {
            if !ok {
                return Err(TemplateError::NotFinite { what, vertex: v });
            }
        }
    }
    for (t, tri) in indices.chunks_exact(3).enumerate() {
        if let Some(&index) = tri.iter().find(|&&i| i as usize >= n) {
            return Err(TemplateError::IndexOutOfRange { triangle: t, index });
        }
        if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
            return Err(TemplateError::DegenerateTriangle { triangle: t });
        }
    }
    Ok(Checked {
        positions: pos,
        uvs: uv,
        normals: normals.map(|x| x.chunks_exact(3).map(Vec3::from_slice).collect()),
    })
}

/// Co-located vertices: bit-identical positions, the lowest index representing each group.
/// (Sorting by the positions' bits finds them; a hash map of 100k keys costs several times more.)
fn find_welds(positions: &[Vec3]) -> Welds {
    let key = |v: u32| positions[v as usize].to_array().map(f32::to_bits);
    let mut order: Vec<u32> = (0..positions.len() as u32).collect();
    order.sort_unstable_by_key(|&v| (key(v), v));
    let mut representative: Vec<u32> = (0..positions.len() as u32).collect();
    let mut any = false;
    for run in order.chunk_by(|&a, &b| key(a) == key(b)) {
        for &v in &run[1..] {
            representative[v as usize] = run[0];
            any = true;
        }
    }
    if !any {
        return Welds::default();
    }
    let members = (0..positions.len() as u32)
        .filter(|&v| representative[v as usize] != v)
        .collect();
    Welds {
        representative,
        members,
        ..Welds::default()
    }
}

/// The seam blend of `welds` (docs/model.md §15.2): the welds' sites and shares, and the vertices
/// within [`SEAM_BLEND`] of a site along the mesh's edges in material space (the graph not sewn,
/// so each vertex finds a site on its own side of the seam).
fn seam_blend(welds: &mut Welds, uvs: &[Vec2], edges: &[(u32, u32)]) {
    if welds.members.is_empty() {
        return;
    }
    let rep = &welds.representative;
    let mut weld_index = vec![u32::MAX; uvs.len()];
    let mut sizes: Vec<u32> = Vec::new();
    for &m in &welds.members {
        let r = rep[m as usize] as usize;
        if weld_index[r] == u32::MAX {
            weld_index[r] = sizes.len() as u32;
            sizes.push(1);
        }
        sizes[weld_index[r] as usize] += 1;
    }
    welds.sites = (0..uvs.len() as u32)
        .filter(|&v| weld_index[rep[v as usize] as usize] != u32::MAX)
        .collect();
    welds.site_weld = welds
        .sites
        .iter()
        .map(|&v| weld_index[rep[v as usize] as usize])
        .collect();
    welds.weld_share = sizes.iter().map(|&k| 1.0 / k as f32).collect();
    let edges: Vec<(u32, u32, f32)> = edges
        .iter()
        .map(|&(a, b)| (a, b, uvs[a as usize].distance(uvs[b as usize])))
        .collect();
    let nearest = deformability::nearest_source(uvs.len(), &edges, &welds.sites, SEAM_BLEND);
    welds.blend = nearest
        .iter()
        .enumerate()
        .filter(|(_, &(d, _))| d < SEAM_BLEND)
        .map(|(v, &(d, site))| SeamBlend {
            vertex: v as u32,
            site,
            weight: 1.0 - smoothstep(d / SEAM_BLEND),
        })
        .collect();
}

/// No edge of the UV mesh may run twice in the same direction (a fold, a flipped neighbour, or a
/// third triangle on an edge), and no edge of the welded mesh (sewn at its seams) may be shared by
/// more than two triangles. `directed` is every directed edge, sorted, repeats kept.
fn check_manifold(directed: &[(u32, u32)], welds: &Welds) -> Result<(), TemplateError> {
    if let Some(w) = directed.windows(2).find(|w| w[0] == w[1]) {
        let (a, b) = w[0];
        return Err(TemplateError::NonManifoldEdge { a, b });
    }
    if welds.members.is_empty() {
        return Ok(());
    }
    // Only an edge with a welded end can share its welded ends with another edge: an edge
    // between two unwelded vertices is its own, and three triangles on it repeat a direction.
    let rep = &welds.representative;
    let mut welded_vertex = vec![false; rep.len()];
    for &m in &welds.members {
        welded_vertex[m as usize] = true;
        welded_vertex[rep[m as usize] as usize] = true;
    }
    let mut welded: Vec<(u32, u32)> = directed
        .iter()
        .filter(|&&(a, b)| welded_vertex[a as usize] || welded_vertex[b as usize])
        .map(|&(a, b)| {
            let (ra, rb) = (rep[a as usize], rep[b as usize]);
            (ra.min(rb), ra.max(rb))
        })
        .collect();
    welded.sort_unstable();
    if let Some(w) = welded.windows(3).find(|w| w[0] == w[2]) {
        let (a, b) = w[0];
        return Err(TemplateError::NonManifoldEdge { a, b });
    }
    Ok(())
}

/// The median of `values` (the lower middle for an even count); `None` when empty.
fn median(mut values: Vec<f32>) -> Option<f32> {
    if values.is_empty() {
        return None;
    }
    let mid = (values.len() - 1) / 2;
    let (_, m, _) = values.select_nth_unstable_by(mid, f32::total_cmp);
    Some(*m)
}

/// The unique undirected edges, from the sorted directed ones (without repeats): each edge once,
/// lower end first.
fn undirected_edges(directed: &[(u32, u32)]) -> Vec<(u32, u32)> {
    directed
        .iter()
        .filter(|&&(a, b)| a < b || directed.binary_search(&(b, a)).is_err())
        .map(|&(a, b)| (a.min(b), a.max(b)))
        .collect()
}

/// Union-find over vertices joined by triangles (not by welds): the UV islands. Returns each
/// vertex's island (`u32::MAX` for a vertex no triangle uses) and the number of islands, which
/// are numbered in the order of their lowest vertex.
fn find_islands(n: usize, indices: &[u32]) -> (Vec<u32>, usize) {
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn root(parent: &mut [u32], mut v: u32) -> u32 {
        while parent[v as usize] != v {
            let up = parent[parent[v as usize] as usize];
            parent[v as usize] = up;
            v = up;
        }
        v
    }
    let mut used = vec![false; n];
    for tri in indices.chunks_exact(3) {
        for &v in tri {
            used[v as usize] = true;
        }
        for &v in &tri[1..] {
            let (a, b) = (root(&mut parent, tri[0]), root(&mut parent, v));
            if a != b {
                parent[a.max(b) as usize] = a.min(b);
            }
        }
    }
    let mut number = vec![u32::MAX; n];
    let mut island = vec![u32::MAX; n];
    let mut count = 0u32;
    for v in 0..n {
        if !used[v] {
            continue;
        }
        let r = root(&mut parent, v as u32) as usize;
        if number[r] == u32::MAX {
            number[r] = count;
            count += 1;
        }
        island[v] = number[r];
    }
    (island, count as usize)
}

/// Whether two triangles overlap with positive area: no edge normal of either separates them by
/// more than `tolerance` (so triangles that only touch along an edge do not overlap).
fn triangles_overlap(a: &[Vec2; 3], b: &[Vec2; 3], tolerance: f32) -> bool {
    for tri in [a, b] {
        for k in 0..3 {
            let Some(axis) = (tri[(k + 1) % 3] - tri[k]).perp().try_normalize() else {
                continue;
            };
            let span = |t: &[Vec2; 3]| {
                let d = t.map(|p| p.dot(axis));
                (d[0].min(d[1]).min(d[2]), d[0].max(d[1]).max(d[2]))
            };
            let ((a0, a1), (b0, b1)) = (span(a), span(b));
            if a1 <= b0 + tolerance || b1 <= a0 + tolerance {
                return false;
            }
        }
    }
    true
}

/// Pairs of islands (lower first) some of whose UV triangles overlap with positive area, sorted.
/// Triangles are binned on a grid over the layout, and each pair of islands is tested only until
/// one overlap is found.
fn overlapping_islands(uvs: &[Vec2], indices: &[u32], island: &[u32]) -> Vec<(u32, u32)> {
    let tris: Vec<[Vec2; 3]> = indices
        .chunks_exact(3)
        .map(|t| [uvs[t[0] as usize], uvs[t[1] as usize], uvs[t[2] as usize]])
        .collect();
    let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
    for t in &tris {
        for &p in t {
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    let extent = (hi - lo).max_element().max(f32::MIN_POSITIVE);
    // Overlaps thinner than this (in UV units) are rounding at a shared edge, not cloth.
    let tolerance = 1e-5 * extent;
    let side = ((tris.len() as f32).sqrt().ceil() as usize).clamp(1, 1024);
    let cell = (hi - lo).max(Vec2::splat(f32::MIN_POSITIVE)) / side as f32;
    let cell_of = |p: Vec2| {
        let q = ((p - lo) / cell).floor();
        (
            (q.x.max(0.0) as usize).min(side - 1),
            (q.y.max(0.0) as usize).min(side - 1),
        )
    };
    // The cells each triangle's box covers (none for a triangle of no area, which overlaps
    // nothing with positive area), binned in compressed rows.
    let cover = |tri: &[Vec2; 3]| {
        if (tri[1] - tri[0]).perp_dot(tri[2] - tri[0]) == 0.0 {
            return ((1, 1), (0, 0));
        }
        let (bmin, bmax) = (
            tri[0].min(tri[1]).min(tri[2]),
            tri[0].max(tri[1]).max(tri[2]),
        );
        (cell_of(bmin), cell_of(bmax))
    };
    let mut start = vec![0u32; side * side + 1];
    for tri in &tris {
        let ((x0, y0), (x1, y1)) = cover(tri);
        for y in y0..=y1 {
            for x in x0..=x1 {
                start[y * side + x + 1] += 1;
            }
        }
    }
    for c in 0..side * side {
        start[c + 1] += start[c];
    }
    let mut cursor = start.clone();
    let mut binned = vec![0u32; start[side * side] as usize];
    for (t, tri) in tris.iter().enumerate() {
        let ((x0, y0), (x1, y1)) = cover(tri);
        for y in y0..=y1 {
            for x in x0..=x1 {
                binned[cursor[y * side + x] as usize] = t as u32;
                cursor[y * side + x] += 1;
            }
        }
    }
    let bins = (0..side * side).map(|c| &binned[start[c] as usize..start[c + 1] as usize]);
    let island_of = |t: u32| island[indices[3 * t as usize] as usize];
    let mut found: HashSet<(u32, u32)> = HashSet::new();
    for bin in bins {
        for (i, &s) in bin.iter().enumerate() {
            for &t in &bin[i + 1..] {
                let (a, b) = (island_of(s), island_of(t));
                if a == b {
                    continue;
                }
                let pair = (a.min(b), a.max(b));
                if found.contains(&pair) {
                    continue;
                }
                if triangles_overlap(&tris[s as usize], &tris[t as usize], tolerance) {
                    found.insert(pair);
                }
            }
        }
    }
    let mut pairs: Vec<(u32, u32)> = found.into_iter().collect();
    pairs.sort_unstable();
    pairs
}

/// Whether most of island `b`'s vertices lie within `reach` of a vertex of island `a` in 3D.
fn lies_on(positions: &[Vec3], island: &[u32], a: u32, b: u32, reach: f32) -> bool {
    // Far from the origin the cast saturates, and so do the neighbours' indices below: cells
    // there merge, which the exact distance test still sorts out.
    let key = |p: Vec3| (p / reach).floor().to_array().map(|x| x as i32);
    let mut grid: HashMap<[i32; 3], Vec<u32>> = HashMap::new();
    for (v, &i) in island.iter().enumerate() {
        if i == a {
            grid.entry(key(positions[v])).or_default().push(v as u32);
        }
    }
    let (mut on, mut total) = (0usize, 0usize);
    for (v, &i) in island.iter().enumerate() {
        if i != b {
            continue;
        }
        total += 1;
        let p = positions[v];
        let c = key(p);
        let near = (-1..=1).any(|dx| {
            (-1..=1).any(|dy| {
                (-1..=1).any(|dz| {
                    grid.get(&[
                        c[0].saturating_add(dx),
                        c[1].saturating_add(dy),
                        c[2].saturating_add(dz),
                    ])
                    .is_some_and(|list| {
                        list.iter()
                            .any(|&w| positions[w as usize].distance(p) <= reach)
                    })
                })
            })
        });
        on += near as usize;
    }
    on as f32 >= LAYER_SHARE * total as f32
}

/// How far a moved island is set apart from the pattern: a tenth of the pattern's width, at
/// least 5 cm, so the free-edge rule sees its edges apart from the pattern's.
fn gap(width: f32) -> f32 {
    (0.1 * width).max(0.05)
}

impl Template {
    /// Imports a user's cape (docs/model.md §15). `avatar` is the distance to the avatar's
    /// surface (pass [`NoAvatar`](super::pins::NoAvatar) for none); it turns the normals away
    /// from the wearer and places the default pins on the shoulders and neck.
    ///
    /// The template keeps the file's vertex order and count and its triangles (a triangle's
    /// winding is reversed only where an island winds against its normals, reported). Errors
    /// name the problem in a user's words.
    pub fn import(
        mesh: &CapeMesh,
        settings: &CapeSettings,
        avatar: &dyn AvatarDistance,
    ) -> Result<ImportedCape, TemplateError> {
        let Checked {
            positions,
            uvs: file_uvs,
            normals: file_normals,
        } = check_mesh(mesh)?;
        let n = positions.len();
        check_paint(n, settings.pins.as_deref(), settings.response.as_deref())?;
        let welds = find_welds(&positions);
        let mut indices = mesh.indices.to_vec();
        let mut directed: Vec<(u32, u32)> = indices
            .chunks_exact(3)
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
            .collect();
        directed.sort_unstable();
        check_manifold(&directed, &welds)?;
        let mut notices = Vec::new();

        // Scale: metres per UV unit.
        let edges = undirected_edges(&directed);
        let ratios: Vec<f32> = edges
            .iter()
            .filter_map(|&(a, b)| {
                let (a, b) = (a as usize, b as usize);
                let uv = file_uvs[a].distance(file_uvs[b]);
                let xyz = positions[a].distance(positions[b]);
                (uv > 0.0 && xyz > 0.0).then(|| xyz / uv)
            })
            .filter(|r| r.is_finite())
            .collect();
        let zero_area = indices
            .chunks_exact(3)
            .filter(|t| {
                let (a, b, c) = (
                    file_uvs[t[0] as usize],
                    file_uvs[t[1] as usize],
                    file_uvs[t[2] as usize],
                );
                (b - a).perp_dot(c - a) == 0.0
            })
            .count();
        let triangles = indices.len() / 3;
        let median_scale = match median(ratios) {
            Some(m) if zero_area < triangles => m,
            _ => return Err(TemplateError::ZeroAreaUvs),
        };
        if zero_area > 0 {
            notices.push(format!(
                "{zero_area} of the cape's {triangles} UV triangles have zero area: they are \
                 kept, and their vertices take the field at their UVs like any other"
            ));
        }
        let scale = match settings.uv_scale {
            Some(s) if s.is_finite() && s > 0.0 => s,
            Some(s) => return Err(TemplateError::BadUvScale { value: s }),
            None => median_scale,
        };
        let mut uvs: Vec<Vec2> = file_uvs.iter().map(|&p| p * scale).collect();
        super::check_pattern_size(&uvs)?;
        let edge_length = median(
            edges
                .iter()
                .map(|&(a, b)| positions[a as usize].distance(positions[b as usize]))
                .collect(),
        )
        .unwrap_or(0.0);

        // Normals: the file's (normalised, bad ones recomputed) or computed.
        let computed = vertex_normals(&positions, &indices);
        let (mut normals, normals_source) = match file_normals {
            None => (computed, NormalsSource::Computed),
            Some(file) => {
                let mut repaired = 0;
                let normals: Vec<Vec3> = file
                    .iter()
                    .zip(&computed)
                    .map(|(f, &c)| {
                        f.try_normalize().unwrap_or_else(|| {
                            repaired += 1;
                            c
                        })
                    })
                    .collect();
                if repaired > 0 {
                    notices.push(format!(
                        "{repaired} of the file's normals were zero or not numbers: those were \
                         computed from the triangles"
                    ));
                    (normals, NormalsSource::Repaired)
                } else {
                    (normals, NormalsSource::File)
                }
            }
        };
        let mut used = vec![false; n];
        for &v in &indices {
            used[v as usize] = true;
        }
        let normals_flipped = points_into(&positions, &normals, &used, avatar);
        if normals_flipped {
            normals.iter_mut().for_each(|x| *x = -*x);
            notices.push(
                "most normals pointed into the avatar: they were turned around to point away \
                 from the wearer"
                    .into(),
            );
        }

        // Islands and their overlaps.
        let (island, islands) = find_islands(n, &indices);
        let mut overlaps = Vec::new();
        let mut layer = vec![false; islands];
        let mut handled = vec![false; islands];
        let reach = LAYER_DISTANCE + edge_length;
        let pairs = if islands > 1 {
            overlapping_islands(&uvs, &indices, &island)
        } else {
            Vec::new()
        };
        for (a, b) in pairs {
            let (ai, bi) = (a as usize, b as usize);
            if handled[ai] && !layer[ai] {
                continue; // `a` was moved away, so `b` no longer overlaps it
            }
            if handled[bi] {
                continue; // already a layer of, or moved away from, an earlier island
            }
            handled[bi] = true;
            if lies_on(&positions, &island, a, b, reach) {
                layer[bi] = true;
                let mean = |i: u32| {
                    island
                        .iter()
                        .zip(&normals)
                        .filter(|(&k, _)| k == i)
                        .fold(Vec3::ZERO, |s, (_, &x)| s + x)
                };
                let flip = mean(a).dot(mean(b)) < 0.0;
                if flip {
                    for (k, x) in island.iter().zip(normals.iter_mut()) {
                        if *k == b {
                            *x = -*x;
                        }
                    }
                }
                overlaps.push(IslandOverlap {
                    island: bi,
                    overlaps: ai,
                    handling: OverlapHandling::Layer,
                    normals_flipped: flip,
                    moved_by: 0.0,
                });
            } else {
                let bounds = |keep: &dyn Fn(u32) -> bool| {
                    island
                        .iter()
                        .zip(&uvs)
                        .filter(|(&k, _)| keep(k))
                        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), (_, p)| {
                            (lo.min(p.x), hi.max(p.x))
                        })
                };
                let (lo, hi) = bounds(&|k| k != u32::MAX);
                let (b_lo, _) = bounds(&|k| k == b);
                let shift = hi + gap(hi - lo) - b_lo;
                for (k, p) in island.iter().zip(uvs.iter_mut()) {
                    if *k == b {
                        p.x += shift;
                    }
                }
                overlaps.push(IslandOverlap {
                    island: bi,
                    overlaps: ai,
                    handling: OverlapHandling::MovedBeside,
                    normals_flipped: false,
                    moved_by: shift,
                });
            }
        }

        // Windings: counter-clockwise seen from the normals, island by island.
        let mut agreement = vec![0.0f64; islands];
        for t in indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|v| v as usize);
            let face = (positions[b] - positions[a]).cross(positions[c] - positions[a]);
            agreement[island[a] as usize] += face.dot(normals[a] + normals[b] + normals[c]) as f64;
        }
        let reversed: Vec<bool> = agreement.iter().map(|&s| s < 0.0).collect();
        let reversed_islands = reversed.iter().filter(|&&r| r).count();
        for t in indices.chunks_exact_mut(3) {
            if reversed[island[t[0] as usize] as usize] {
                t.swap(1, 2);
            }
        }
        if reversed_islands > 0 {
            directed = super::directed_edges(&indices);
        }

        // Welds: one normal per group (the sum of its members', normalised).
        if !welds.members.is_empty() {
            let rep = &welds.representative;
            let mut sum = normals.clone();
            for &m in &welds.members {
                let r = rep[m as usize] as usize;
                sum[r] += normals[m as usize];
            }
            for v in 0..n {
                let r = rep[v] as usize;
                normals[v] = sum[r].try_normalize().unwrap_or(normals[r]);
            }
        }

        // Pins and response.
        let default = pins::default_pins(&positions, &used, avatar);
        let pin_source = if settings.pins.is_some() {
            PinSource::Painted
        } else {
            notices.extend(default.notice);
            default.source
        };
        let mut default_pinned = default.pinned;
        let mut pinned = settings.pins.clone().unwrap_or(default_pinned.clone());
        let mut response = settings.response.clone().unwrap_or(vec![1.0; n]);
        take_representatives(&mut default_pinned, &welds.representative);
        take_representatives(&mut pinned, &welds.representative);
        take_representatives(&mut response, &welds.representative);

        let welded_vertices = {
            let mut in_group = vec![false; n];
            for &m in &welds.members {
                in_group[m as usize] = true;
                in_group[welds.representative[m as usize] as usize] = true;
            }
            in_group.iter().filter(|&&x| x).count()
        };
        let weld_groups = welded_vertices - welds.members.len();
        let mut welds = welds;
        seam_blend(&mut welds, &uvs, &edges);
        let loops = super::loops_from_edges(&directed, &uvs);
        let mut template =
            Template::assemble_with_loops(positions, normals, uvs, indices, pinned, loops);
        template.default_pinned = default_pinned;
        template.response = response;
        template.welds = welds;
        template.free_loops = template
            .loops
            .iter()
            .map(|lp| !layer[island[lp[0] as usize] as usize])
            .collect();
        let mut seam_segments = 0;
        if !template.welds.members.is_empty() {
            template.seams = template.find_seams();
            seam_segments = template.seams.iter().flatten().filter(|&&s| s).count();
        }
        let report = ImportReport {
            vertices: n,
            triangles,
            uv_scale: scale,
            median_uv_scale: median_scale,
            welded_vertices,
            weld_groups,
            seam_segments,
            islands,
            overlaps,
            pin_source,
            pinned_vertices: template.pinned.iter().filter(|&&p| p).count(),
            normals: normals_source,
            normals_flipped,
            reversed_islands,
            zero_area_uv_triangles: zero_area,
            notices,
        };
        Ok(ImportedCape { template, report })
    }
}

/// Whether most normals point into the avatar: a step of a centimetre along the normal brings a
/// vertex closer to it. Only vertices within half a metre of the avatar are asked (farther ones
/// say little about which side faces the wearer), at most about 2,000 of them evenly spread.
fn points_into(
    positions: &[Vec3],
    normals: &[Vec3],
    used: &[bool],
    avatar: &dyn AvatarDistance,
) -> bool {
    const STEP: f32 = 0.01;
    const NEAR: f32 = 0.5;
    let stride = (positions.len() / 2000).max(1);
    let (mut inward, mut outward) = (0usize, 0usize);
    for v in (0..positions.len()).step_by(stride) {
        if !used[v] {
            continue;
        }
        let d = avatar.distance(positions[v]);
        if !(d.is_finite() && d.abs() < NEAR) {
            continue;
        }
        if avatar.distance(positions[v] + normals[v] * STEP) < d {
            inward += 1;
        } else {
            outward += 1;
        }
    }
    inward > outward
}
