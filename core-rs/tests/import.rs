//! Importing a user's cape (`Template::import`): UV scale, welds at UV seams (no crack, to the
//! bit), islands and their overlaps (a lining, mirrored halves), a mesh with a vertex per face,
//! normals, the default pins, painted pins and response, the seam and pop measures, and every bad
//! mesh with its message. The meshes are built here.

mod common;

use billow_core::template::{
    AvatarDistance, NoAvatar, NormalsSource, OverlapHandling, PIN_DISTANCE, TOP_BAND, UPPER_PART,
};
use billow_core::{
    Animation, CapeMesh, CapeSettings, ImportedCape, Params, PinSource, Template, TemplateError,
};
use glam::{Vec2, Vec3};

/// The pattern the test capes are cut from: the default cape's box, in metres.
const WIDTH: f32 = 1.3;
const HEIGHT: f32 = 1.1;

/// Where pattern point (u, v) hangs: behind the wearer (−z), curving forward at the sides, u
/// growing towards −x as the default cape's does (seen from behind).
fn drape(u: f32, v: f32) -> Vec3 {
    let x = 0.5 * WIDTH - u;
    Vec3::new(x, 0.4 + v, -0.2 + 0.3 * x * x - 0.05 * (HEIGHT - v))
}

fn flat(u: f32, v: f32) -> Vec3 {
    Vec3::new(0.5 * WIDTH - u, 0.4 + v, -0.2)
}

#[derive(Default, Clone)]
struct Mesh {
    positions: Vec<f32>,
    normals: Option<Vec<f32>>,
    uvs: Vec<f32>,
    indices: Vec<u32>,
}

impl Mesh {
    fn cape(&self) -> CapeMesh<'_> {
        CapeMesh {
            positions: &self.positions,
            normals: self.normals.as_deref(),
            uvs: &self.uvs,
            indices: &self.indices,
        }
    }
    fn vertex_count(&self) -> usize {
        self.positions.len() / 3
    }
    fn import(&self) -> ImportedCape {
        Template::import(&self.cape(), &CapeSettings::default(), &NoAvatar).unwrap()
    }
}

/// One piece of a grid of `cols` × `rows` quads over the pattern: columns `c0..=c1`, each vertex
/// at `at(u, v)` in 3D and `uv(u, v)` in the file's UVs, every quad two triangles
/// (counter-clockwise in (u, v) unless `reversed`). A piece has its own vertices, so two pieces
/// that share a column are sewn by a UV seam: bit-identical positions, different UVs.
struct Piece<'a> {
    c0: usize,
    c1: usize,
    at: &'a dyn Fn(f32, f32) -> Vec3,
    uv: &'a dyn Fn(f32, f32) -> Vec2,
    reversed: bool,
}

fn grid(cols: usize, rows: usize, pieces: &[Piece]) -> Mesh {
    let mut mesh = Mesh::default();
    for piece in pieces {
        let base = mesh.vertex_count() as u32;
        let across = piece.c1 - piece.c0 + 1;
        for j in 0..=rows {
            for i in piece.c0..=piece.c1 {
                let (u, v) = (
                    WIDTH * i as f32 / cols as f32,
                    HEIGHT * j as f32 / rows as f32,
                );
                mesh.positions.extend((piece.at)(u, v).to_array());
                mesh.uvs.extend((piece.uv)(u, v).to_array());
            }
        }
        let id = |i: usize, j: usize| base + (j * across + i - piece.c0) as u32;
        for j in 0..rows {
            for i in piece.c0..piece.c1 {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                if piece.reversed {
                    mesh.indices.extend([a, c, b, a, d, c]);
                } else {
                    mesh.indices.extend([a, b, c, a, c, d]);
                }
            }
        }
    }
    mesh
}

/// File UVs at half the pattern's metres (so the median scale is 2 on a flat cape).
fn half(u: f32, v: f32) -> Vec2 {
    Vec2::new(u, v) * 0.5
}

/// A cape cut in two at column `cols / 2`: two UV islands side by side (the right one 0.2 m
/// along), sewn by a UV seam.
fn seamed(cols: usize, rows: usize, at: &dyn Fn(f32, f32) -> Vec3) -> Mesh {
    let right = |u: f32, v: f32| half(u + 0.2, v);
    grid(
        cols,
        rows,
        &[
            Piece {
                c0: 0,
                c1: cols / 2,
                at,
                uv: &half,
                reversed: false,
            },
            Piece {
                c0: cols / 2,
                c1: cols,
                at,
                uv: &right,
                reversed: false,
            },
        ],
    )
}

/// Welded pairs: every vertex with the representative it shares its position with.
fn welded_pairs(t: &Template) -> Vec<(usize, usize)> {
    t.weld_representatives()
        .iter()
        .enumerate()
        .filter(|&(v, &r)| v != r as usize)
        .map(|(v, &r)| (v, r as usize))
        .collect()
}

/// Animates `frames` frames and asserts on each that every welded vertex has its
/// representative's position and normal, bit for bit; returns the largest |offset| seen.
fn assert_no_crack(template: Template, frames: u32) -> f32 {
    assert_no_crack_under(template, Params::default(), frames)
}

/// [`assert_no_crack`] under `params`.
fn assert_no_crack_under(template: Template, params: Params, frames: u32) -> f32 {
    let pairs = welded_pairs(&template);
    assert!(!pairs.is_empty(), "the cape has welds to test");
    let mut a = Animation::new(template, params).unwrap();
    let mut largest = 0.0f32;
    for f in 0..frames {
        let (p, n) = (a.positions(), a.normals());
        for &(v, r) in &pairs {
            for k in 0..3 {
                assert_eq!(
                    p[3 * v + k].to_bits(),
                    p[3 * r + k].to_bits(),
                    "frame {f}: vertex {v} left its weld {r}"
                );
                assert_eq!(
                    n[3 * v + k].to_bits(),
                    n[3 * r + k].to_bits(),
                    "frame {f}: vertex {v}'s normal differs from its weld {r}'s"
                );
            }
        }
        largest = a.offsets().iter().fold(largest, |m, o| m.max(o.abs()));
        a.step();
    }
    largest
}

#[test]
fn the_uv_scale_is_the_median_edge_ratio_unless_set() {
    let mesh = seamed(20, 16, &flat);
    let imported = mesh.import();
    // The flat cape's 3D edges are exactly twice its UV edges (`half`), up to rounding.
    assert!(
        (imported.report.median_uv_scale - 2.0).abs() < 1e-4,
        "{}",
        imported.report.median_uv_scale
    );
    assert_eq!(imported.report.uv_scale, imported.report.median_uv_scale);
    let s = imported.report.uv_scale;
    for (v, uv) in imported.template.uvs().iter().enumerate() {
        assert_eq!(*uv, Vec2::from_slice(&mesh.uvs[2 * v..]) * s);
    }
    let set = Template::import(
        &mesh.cape(),
        &CapeSettings {
            uv_scale: Some(1.5),
            ..CapeSettings::default()
        },
        &NoAvatar,
    )
    .unwrap();
    assert_eq!(set.report.uv_scale, 1.5);
    assert_eq!(set.report.median_uv_scale, imported.report.median_uv_scale);
    assert_eq!(
        set.template.uvs()[7],
        Vec2::from_slice(&mesh.uvs[14..]) * 1.5
    );
}

#[test]
fn a_uv_seam_never_cracks() {
    let (cols, rows) = (40, 34);
    let imported = seamed(cols, rows, &drape).import();
    let r = &imported.report;
    assert_eq!(r.islands, 2);
    assert!(r.overlaps.is_empty(), "{:?}", r.overlaps);
    // The seam column's rows + 1 vertices are duplicated: a pair each.
    assert_eq!(r.welded_vertices, 2 * (rows + 1));
    assert_eq!(r.weld_groups, rows + 1);
    let t = &imported.template;
    // The two sides of the seam lie apart in material space, so the field alone would differ.
    for (v, rep) in welded_pairs(t) {
        assert!(t.uvs()[v].distance(t.uvs()[rep]) > 0.1);
        assert_eq!(t.normals()[v], t.normals()[rep]);
        assert_eq!(t.pinned()[v], t.pinned()[rep]);
    }
    let largest = assert_no_crack(imported.template.clone(), 300);
    // The default wind raises crests of a few centimetres: the cape really moved.
    assert!(largest > 0.01, "largest offset {largest}");
    // Swung by the fill, the seam's two sides still move as one.
    let filled = Params {
        fill: 1.0,
        ..Params::default()
    };
    assert_no_crack_under(imported.template, filled, 60);
}

#[test]
fn seam_segments_are_not_free_edges() {
    let (cols, rows) = (20, 16);
    let imported = seamed(cols, rows, &drape).import();
    // Each island has `rows` segments along the seam.
    assert_eq!(imported.report.seam_segments, 2 * rows);
    let t = &imported.template;
    let edges = t.free_edges();
    // The seam's two sides, where its welded vertices lie in material space.
    let (v, rep) = welded_pairs(t)[0];
    let seam_u = [t.uvs()[v].x, t.uvs()[rep].x];
    let mut seam_seen = 0;
    for (lp, free) in edges.loops.iter().zip(&edges.free) {
        for k in 0..lp.len() {
            let (a, b) = (lp[k], lp[(k + 1) % lp.len()]);
            let on_seam = seam_u
                .iter()
                .any(|&u| (a.x - u).abs() < 1e-4 && (b.x - u).abs() < 1e-4);
            if on_seam {
                seam_seen += 1;
                assert!(!free[k], "seam segment {a} → {b} is free");
            } else if a.y < 0.5 && b.y < 0.5 {
                assert!(free[k], "hem segment {a} → {b} is not free");
            }
        }
    }
    assert_eq!(seam_seen, 2 * rows);
}

#[test]
fn a_lining_is_a_layer_that_moves_with_its_cloth() {
    let (cols, rows) = (24, 20);
    // The lining: the same UVs, 5 mm closer to the wearer, modelled facing it (reversed).
    let inside = |u: f32, v: f32| drape(u, v) + Vec3::Z * 0.005;
    let mesh = grid(
        cols,
        rows,
        &[
            Piece {
                c0: 0,
                c1: cols,
                at: &drape,
                uv: &half,
                reversed: false,
            },
            Piece {
                c0: 0,
                c1: cols,
                at: &inside,
                uv: &half,
                reversed: true,
            },
        ],
    );
    let imported = mesh.import();
    let r = &imported.report;
    assert_eq!(r.islands, 2);
    assert_eq!(r.overlaps.len(), 1, "{:?}", r.overlaps);
    let overlap = r.overlaps[0];
    assert_eq!(
        (overlap.island, overlap.overlaps, overlap.handling),
        (1, 0, OverlapHandling::Layer)
    );
    assert!(overlap.normals_flipped, "the lining faced the wearer");
    // Its triangles were turned to wind with its new normals.
    assert_eq!(r.reversed_islands, 1);
    let t = imported.template.clone();
    let half_n = t.vertex_count() / 2;
    for v in 0..half_n {
        assert_eq!(
            t.uvs()[v],
            t.uvs()[v + half_n],
            "a layer shares material space"
        );
        assert!(t.normals()[v].dot(t.normals()[v + half_n]) > 0.99);
    }
    // The lining's loop is left to the cloth's: one loop for the free-edge rule.
    assert_eq!(t.boundary_loops().len(), 2);
    assert_eq!(t.free_edges().loops.len(), 1);
    let mut a = Animation::new(t, Params::default()).unwrap();
    let mut largest = 0.0f32;
    for _ in 0..200 {
        a.step();
        let p = a.positions();
        for v in 0..half_n {
            let gap =
                Vec3::from_slice(&p[3 * v..]).distance(Vec3::from_slice(&p[3 * (v + half_n)..]));
            largest = largest.max((gap - 0.005).abs());
        }
    }
    // Both layers read the same field along the same normal; only their deformability (their
    // geodesic distances to pins 5 mm apart) and rest normals differ a little. Crests are
    // centimetres high, so a millimetre means they move together.
    assert!(largest < 1e-3, "the layers drift {largest} m apart");
}

#[test]
fn mirrored_halves_are_moved_beside_the_pattern() {
    let (cols, rows) = (24, 20);
    let centre = WIDTH * 0.5;
    // The right half's UVs are the left half's mirrored: the two islands cover one region.
    let mirrored = |u: f32, v: f32| half(2.0 * centre - u, v);
    let mesh = grid(
        cols,
        rows,
        &[
            Piece {
                c0: 0,
                c1: cols / 2,
                at: &drape,
                uv: &half,
                reversed: false,
            },
            Piece {
                c0: cols / 2,
                c1: cols,
                at: &drape,
                uv: &mirrored,
                reversed: false,
            },
        ],
    );
    let imported = mesh.import();
    let r = &imported.report;
    assert_eq!(r.overlaps.len(), 1, "{:?}", r.overlaps);
    assert_eq!(r.overlaps[0].handling, OverlapHandling::MovedBeside);
    assert!(r.overlaps[0].moved_by > 0.0);
    let t = &imported.template;
    let left = (cols / 2 + 1) * (rows + 1);
    let left_max = t.uvs()[..left].iter().map(|p| p.x).fold(f32::MIN, f32::max);
    let right_min = t.uvs()[left..].iter().map(|p| p.x).fold(f32::MAX, f32::min);
    assert!(
        right_min > left_max,
        "{right_min} ≤ {left_max}: still overlapping"
    );
    // The halves stay sewn at the centre line.
    assert_no_crack(imported.template, 120);
}

#[test]
fn a_mesh_with_a_vertex_per_face_stays_whole() {
    // Every quad its own UV island with its own four vertices (an unwrap per face), two
    // triangles each: every inner edge is a seam.
    let (cols, rows) = (12, 10);
    let pieces: Vec<(usize, usize)> = (0..rows)
        .flat_map(|j| (0..cols).map(move |i| (i, j)))
        .collect();
    let mut mesh = Mesh::default();
    for &(i, j) in &pieces {
        let base = mesh.vertex_count() as u32;
        for (di, dj) in [(0, 0), (1, 0), (1, 1), (0, 1)] {
            let (u, v) = (
                WIDTH * (i + di) as f32 / cols as f32,
                HEIGHT * (j + dj) as f32 / rows as f32,
            );
            mesh.positions.extend(drape(u, v).to_array());
            // Each face's UVs spread apart by 10% so that the islands do not touch.
            mesh.uvs
                .extend((half(u, v) * 1.1 + Vec2::new(i as f32, j as f32) * 0.01).to_array());
        }
        mesh.indices
            .extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    let imported = mesh.import();
    assert_eq!(imported.report.islands, cols * rows);
    // Every grid point but the four corners belongs to two faces or more.
    assert_eq!(imported.report.weld_groups, (cols + 1) * (rows + 1) - 4);
    let edges = imported.template.free_edges();
    let free = edges.free.iter().flatten().filter(|&&f| f).count();
    // Only the outline is free: the hem and the sides (the top row is pinned, so not free).
    assert_eq!(free, cols + 2 * rows);
    assert_no_crack(imported.template, 60);
}

#[test]
fn default_pins_are_the_top_band_without_an_avatar() {
    let imported = seamed(20, 16, &drape).import();
    let r = &imported.report;
    assert_eq!(r.pin_source, PinSource::TopBand);
    assert!(r.notices.is_empty(), "{:?}", r.notices);
    let t = &imported.template;
    let top = t.positions().iter().map(|p| p.y).fold(f32::MIN, f32::max);
    for (p, &pinned) in t.positions().iter().zip(t.pinned()) {
        assert_eq!(pinned, p.y >= top - TOP_BAND * HEIGHT, "{p}");
    }
    // The top row of both pieces (21 vertices and the seam's duplicate): the drape's top is flat.
    assert_eq!(r.pinned_vertices, 22);
}

/// A sphere standing for the wearer's shoulders: signed distance from its surface.
struct Shoulders {
    centre: Vec3,
    radius: f32,
}

impl AvatarDistance for Shoulders {
    fn distance(&self, p: Vec3) -> f32 {
        p.distance(self.centre) - self.radius
    }
}

#[test]
fn default_pins_lie_on_the_avatar_near_the_top() {
    let mesh = seamed(40, 34, &drape);
    // Touching the cape's top middle (drape(0.65, 1.1) = (0, 1.5, -0.2)) from the front.
    let body = Shoulders {
        centre: Vec3::new(0.0, 1.5, 0.0),
        radius: 0.2,
    };
    let imported = Template::import(&mesh.cape(), &CapeSettings::default(), &body).unwrap();
    assert_eq!(imported.report.pin_source, PinSource::Avatar);
    let t = &imported.template;
    let (top, bottom) = (1.5, 0.4);
    let mut pinned = 0;
    for (p, &pin) in t.positions().iter().zip(t.pinned()) {
        let expected =
            body.distance(*p) <= PIN_DISTANCE && p.y >= top - UPPER_PART * (top - bottom);
        assert_eq!(pin, expected, "{p}");
        pinned += pin as usize;
    }
    // A patch around the top middle, not the whole top row (41 + 1 vertices).
    assert!(pinned > 3 && pinned < 42, "{pinned} pinned");
    // A closure is an avatar too.
    let by_closure = Template::import(&mesh.cape(), &CapeSettings::default(), &|p: Vec3| {
        body.distance(p)
    })
    .unwrap();
    assert_eq!(by_closure.template.pinned(), t.pinned());
}

#[test]
fn an_avatar_out_of_reach_falls_back_to_the_top_band_with_a_notice() {
    let mesh = seamed(20, 16, &drape);
    let far = Shoulders {
        centre: Vec3::new(0.0, 1.5, 3.0),
        radius: 0.2,
    };
    let imported = Template::import(&mesh.cape(), &CapeSettings::default(), &far).unwrap();
    assert_eq!(imported.report.pin_source, PinSource::TopBand);
    assert_eq!(imported.report.notices.len(), 1);
    assert!(imported.report.notices[0].contains("top band"));
    assert_eq!(imported.report.pinned_vertices, 22);
}

#[test]
fn normals_are_turned_away_from_the_avatar() {
    let (cols, rows) = (16, 12);
    // Triangles wound towards the wearer: the computed normals point at the body.
    let mesh = grid(
        cols,
        rows,
        &[Piece {
            c0: 0,
            c1: cols,
            at: &drape,
            uv: &half,
            reversed: true,
        }],
    );
    // The body: everything in front of z = -0.1 (the cape hangs behind, at z ≤ -0.2).
    let body = |p: Vec3| -0.1 - p.z;
    let imported = Template::import(&mesh.cape(), &CapeSettings::default(), &body).unwrap();
    let r = &imported.report;
    assert!(r.normals_flipped);
    assert_eq!(r.normals, NormalsSource::Computed);
    // Turned normals, so the triangles were turned to wind counter-clockwise seen from them.
    assert_eq!(r.reversed_islands, 1);
    let t = &imported.template;
    for n in t.normals() {
        assert!(n.z < 0.0, "{n} points at the body");
    }
    for tri in t.indices().chunks_exact(3) {
        let p = [0, 1, 2].map(|k| t.positions()[tri[k] as usize]);
        let face = (p[1] - p[0]).cross(p[2] - p[0]);
        assert!(face.dot(t.normals()[tri[0] as usize]) > 0.0);
    }
    // Without the avatar the import has no way to tell, and keeps the winding's normals.
    assert!(!mesh.import().report.normals_flipped);
}

#[test]
fn file_normals_are_normalised_and_bad_ones_recomputed() {
    let mut mesh = seamed(8, 6, &flat);
    let n = mesh.vertex_count();
    let mut normals = [0.0, 0.0, -3.0].repeat(n);
    normals[3..6].copy_from_slice(&[0.0, 0.0, 0.0]);
    normals[6] = f32::NAN;
    mesh.normals = Some(normals);
    let imported = mesh.import();
    assert_eq!(imported.report.normals, NormalsSource::Repaired);
    assert!(imported.report.notices[0].starts_with("2 of the file's normals"));
    for n in imported.template.normals() {
        assert!((*n - Vec3::NEG_Z).length() < 1e-6, "{n}");
    }
}

#[test]
fn painted_pins_replace_the_default_and_welds_follow_their_representative() {
    let mesh = seamed(20, 16, &drape);
    let n = mesh.vertex_count();
    let t0 = mesh.import().template;
    let pairs = welded_pairs(&t0);
    // Paint the member of the first weld pinned and its representative not: the weld follows
    // the representative.
    let mut pins = vec![false; n];
    pins[pairs[0].0] = true;
    pins[5] = true;
    let imported = Template::import(
        &mesh.cape(),
        &CapeSettings {
            pins: Some(pins),
            ..CapeSettings::default()
        },
        &NoAvatar,
    )
    .unwrap();
    assert_eq!(imported.report.pin_source, PinSource::Painted);
    assert_eq!(imported.report.pinned_vertices, 1);
    assert!(imported.template.pinned()[5]);
    assert!(!imported.template.pinned()[pairs[0].0]);
}

#[test]
fn response_scales_the_deformability() {
    let mesh = seamed(20, 16, &drape);
    let n = mesh.vertex_count();
    let plain = Animation::new(mesh.import().template, Params::default()).unwrap();
    let halved = Template::import(
        &mesh.cape(),
        &CapeSettings {
            response: Some(vec![0.5; n]),
            ..CapeSettings::default()
        },
        &NoAvatar,
    )
    .unwrap();
    let halved = Animation::new(halved.template, Params::default()).unwrap();
    assert!(plain.deformability().iter().any(|&k| k > 0.5));
    for (k, h) in plain.deformability().iter().zip(halved.deformability()) {
        // Halving is exact in binary.
        assert_eq!(*h, k * 0.5);
    }

    // Painting afterwards: the response alone, then the pins.
    let mut a = plain.clone();
    a.set_paint(None, Some(&vec![0.5; n])).unwrap();
    assert_eq!(a.deformability(), halved.deformability());
    assert_eq!(
        a.positions(),
        halved.positions(),
        "the frame is re-evaluated"
    );
    let mut pins = vec![false; n];
    pins[0] = true;
    a.set_paint(Some(&pins), None).unwrap();
    assert_eq!(a.template().pinned(), &pins[..]);
    assert_eq!(a.deformability()[0], 0.0);
    // The geodesic was recomputed from the one pin: the top row's far end now moves.
    let far_top = (0..n)
        .max_by(|&x, &y| {
            let (p, q) = (a.template().positions()[x], a.template().positions()[y]);
            (p.y - p.x).total_cmp(&(q.y - q.x))
        })
        .unwrap();
    assert!(plain.deformability()[far_top] == 0.0 && a.deformability()[far_top] > 0.0);
    // Painted afterwards or at import, the same pins give the same frames, whether they change
    // which boundary segments are free (this one unpins the top) or not (the default pins and
    // one inside the cloth, which leaves the free-edge rule as it was).
    let painted_at_import = |pins: &[bool]| {
        let t = Template::import(
            &mesh.cape(),
            &CapeSettings {
                pins: Some(pins.to_vec()),
                ..CapeSettings::default()
            },
            &NoAvatar,
        )
        .unwrap()
        .template;
        Animation::new(t, Params::default()).unwrap()
    };
    assert!(a.positions() == painted_at_import(&pins).positions());
    let mut inside = plain.template().pinned().to_vec();
    // Column 5, row 8 of the left piece (11 vertices a row): in the middle of the cloth.
    let middle = 8 * 11 + 5;
    inside[middle] = true;
    a.set_paint(Some(&inside), None).unwrap();
    assert!(a.positions() == painted_at_import(&inside).positions());
    assert_eq!(a.deformability()[middle], 0.0);
    assert!(
        a.positions() != plain.positions(),
        "the pin inside holds the cloth"
    );
    // No paint goes back to the defaults.
    a.set_paint(None, None).unwrap();
    assert_eq!(a.deformability(), plain.deformability());
    // Bad paint changes nothing.
    let before = a.positions().to_vec();
    let err = a.set_paint(None, Some(&vec![1.5; n])).unwrap_err();
    assert_eq!(err.field(), "paint");
    assert_eq!(
        err.to_string(),
        "painted response: vertex 0 has 1.5, outside 0 to 1"
    );
    let err = a.set_paint(Some(&[true]), None).unwrap_err();
    assert_eq!(
        err.to_string(),
        format!("painted pins: 1 values for a cape of {n} vertices (one per vertex)")
    );
    assert_eq!(a.positions(), &before[..]);
}

/// Largest |Δ_a − Δ_b| / |p_a − p_b| over the cape's edges (material space) and `frames`
/// frames, and the pop ratio: max |Δ(t+1) − 2Δ(t) + Δ(t−1)| / max |Δ(t+1) − Δ(t)|.
fn seam_and_pop(template: Template, frames: u32) -> (f32, f32) {
    let edges = common::edges_with_inverse_length(&template);
    let mut a = Animation::new(template, Params::default()).unwrap();
    let (mut slope, mut first, mut second) = (0.0f32, 0.0f32, 0.0f32);
    let mut prev2 = a.offsets().to_vec();
    a.step();
    let mut prev = a.offsets().to_vec();
    for _ in 2..frames {
        a.step();
        let o = a.offsets();
        for &(i, j, inv) in &edges {
            slope = slope.max((o[i] - o[j]).abs() * inv);
        }
        for v in 0..o.len() {
            first = first.max((o[v] - prev[v]).abs());
            second = second.max((o[v] - 2.0 * prev[v] + prev2[v]).abs());
        }
        std::mem::swap(&mut prev2, &mut prev);
        prev.copy_from_slice(o);
    }
    (slope, second / first)
}

#[test]
fn the_seam_and_pop_measures_hold_on_an_imported_cape() {
    // About 2,500 and 10,000 vertices: the edges halve.
    let (coarse, pop) = seam_and_pop(seamed(52, 44, &drape).import().template, 240);
    let (fine, _) = seam_and_pop(seamed(104, 88, &drape).import().template, 240);
    println!(
        "imported cape: seam ratio {:.3}, pop ratio {pop:.3}",
        fine / coarse
    );
    // As on the default cape (tests/metrics.rs): a continuous field keeps its slope as the edges
    // halve (≤ 1.2; a jump would double it, as copying the representative's field across the
    // seam without the seam blend does: about 1.97) …
    assert!(fine / coarse <= 1.2, "seam ratio {}", fine / coarse);
    // … and nothing pops: within 1.5× the pop ratio of a travelling sinusoid, 2π·speed/spacing.
    let e = &Params::default().emitters;
    let travel = e
        .iter()
        .map(|e| std::f32::consts::TAU * e.speed / e.spacing)
        .fold(0.0, f32::max);
    assert!(
        pop <= 1.5 * travel,
        "pop ratio {pop}, target {}",
        1.5 * travel
    );
}

fn import_error(mesh: &Mesh) -> TemplateError {
    Template::import(&mesh.cape(), &CapeSettings::default(), &NoAvatar).unwrap_err()
}

#[test]
fn bad_meshes_are_rejected_with_a_message_that_names_the_problem() {
    let good = seamed(8, 6, &drape);
    let n = good.vertex_count();
    let check = |mesh: &Mesh, expected: TemplateError, message: &str| {
        let e = import_error(mesh);
        assert_eq!(e, expected);
        assert_eq!(e.to_string(), message);
        assert_eq!(e.field(), "cape");
    };

    let mut m = good.clone();
    m.positions[4] = f32::NAN;
    check(
        &m,
        TemplateError::NotFinite {
            what: "positions",
            vertex: 1,
        },
        "positions: vertex 1 is not a finite number",
    );
    let mut m = good.clone();
    m.uvs[0] = f32::INFINITY;
    check(
        &m,
        TemplateError::NotFinite {
            what: "uvs",
            vertex: 0,
        },
        "uvs: vertex 0 is not a finite number",
    );
    let mut m = good.clone();
    m.indices[5] = n as u32;
    check(
        &m,
        TemplateError::IndexOutOfRange {
            triangle: 1,
            index: n as u32,
        },
        &format!("indices: triangle 1 names vertex {n}, which does not exist"),
    );
    let mut m = good.clone();
    m.uvs.clear();
    check(
        &m,
        TemplateError::NoUvs,
        "the cape has no UVs (texture coordinates): unwrap it first, they are its pattern",
    );
    let mut m = good.clone();
    m.uvs.iter_mut().for_each(|x| *x = 0.25);
    check(
        &m,
        TemplateError::ZeroAreaUvs,
        "the cape's UVs all have zero area: unwrap it first",
    );
    let m = Mesh {
        positions: vec![0.0; 3 * 1_000_001],
        uvs: vec![0.0; 2 * 1_000_001],
        indices: vec![0, 1, 2],
        normals: None,
    };
    check(
        &m,
        TemplateError::TooManyVertices {
            count: 1_000_001,
            cap: 1_000_000,
        },
        "the cape has 1000001 vertices, more than the 1000000 Billow animates: decimate it",
    );
    // A second triangle on the hem edge from vertex 0 to 1, running the same way as the first
    // (a fin, or a neighbour folded over).
    let mut m = good.clone();
    m.positions.extend([0.0, 0.0, 1.0]);
    m.uvs.extend([0.0, -0.1]);
    m.indices.extend([0, 1, n as u32]);
    let e = import_error(&m);
    assert!(matches!(e, TemplateError::NonManifoldEdge { .. }), "{e:?}");
    assert!(e
        .to_string()
        .contains("is shared by more than two triangles"));
    let mut m = good.clone();
    m.indices[1] = m.indices[0];
    check(
        &m,
        TemplateError::DegenerateTriangle { triangle: 0 },
        "triangle 0 has no area in material space (uvs) or repeats a vertex",
    );
    let mut m = good.clone();
    m.indices.clear();
    check(
        &m,
        TemplateError::NoTriangles,
        "indices: the mesh has no triangles",
    );
    let e = Template::import(
        &good.cape(),
        &CapeSettings {
            uv_scale: Some(-1.0),
            ..CapeSettings::default()
        },
        &NoAvatar,
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "the UV scale -1 is not a positive number of metres per UV unit"
    );
    let e = Template::import(
        &good.cape(),
        &CapeSettings {
            response: Some(vec![f32::NAN; n]),
            ..CapeSettings::default()
        },
        &NoAvatar,
    )
    .unwrap_err();
    assert_eq!(e.field(), "paint");
    assert!(e
        .to_string()
        .starts_with("painted response: vertex 0 has NaN"));
}

#[test]
fn a_few_zero_area_uv_triangles_are_tolerated_with_a_notice() {
    let mut m = seamed(8, 6, &drape);
    // Collapse triangle 0's third corner onto its first in UV.
    let (a, c) = (m.indices[0] as usize, m.indices[2] as usize);
    let corner = [m.uvs[2 * a], m.uvs[2 * a + 1]];
    m.uvs[2 * c..2 * c + 2].copy_from_slice(&corner);
    let imported = m.import();
    // Moving that corner flattens the triangles around it: the one collapsed and the other half
    // of its quad.
    assert!(imported.report.zero_area_uv_triangles >= 1);
    assert!(
        imported.report.notices[0].contains("UV triangles have zero area"),
        "{:?}",
        imported.report.notices
    );
    Animation::new(imported.template, Params::default()).unwrap();
}
