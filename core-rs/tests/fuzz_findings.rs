//! What the fuzz targets (core-rs/fuzz) found, each as the smallest input that showed it.

use billow_core::template::{pattern, NoAvatar, OverlapHandling, MAX_PATTERN_SIZE};
use billow_core::{
    check_params, Animation, CapeMesh, CapeSettings, CapeSize, EmitterParams, Params, ParamsError,
    Rect, Template, TemplateError,
};
use glam::Vec2;

/// `step` on the last frame number overflowed the frame counter (a panic with overflow checks,
/// a jump back to frame 0 without them); it now stays on the last frame.
#[test]
fn a_step_on_the_last_frame_stays_there() {
    let mut animation = Animation::new(Template::default_cape(100), Params::default()).unwrap();
    animation.seek(u32::MAX);
    let last = animation.positions().to_vec();
    animation.step();
    assert_eq!(animation.frame(), u32::MAX);
    assert_eq!(animation.positions(), &last[..]);
}

/// A pattern box too large for the peak estimate's integer overflowed it (a panic with overflow
/// checks; without them the count wrapped to a small number and the scene was accepted, to
/// spawn peaks without end).
#[test]
fn a_huge_pattern_is_refused_for_its_peaks_not_wrapped() {
    let bounds = Rect {
        min: Vec2::splat(-3.0e38),
        max: Vec2::splat(3.0e38),
    };
    let error = check_params(&Params::default(), bounds, CapeSize::Fixed(3)).unwrap_err();
    assert!(
        matches!(error, ParamsError::TooManyPeaks { estimate } if estimate == usize::MAX),
        "{error:?}"
    );
}

const POSITIONS: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
const NORMALS: [f32; 9] = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0];
const TRIANGLE: [u32; 3] = [0, 1, 2];

/// `Template::from_mesh` took UVs spread across most of f32's range; the pattern's box then
/// overflowed every estimate over it. A pattern wider than MAX_PATTERN_SIZE is refused.
#[test]
fn from_mesh_refuses_a_pattern_wider_than_its_cap() {
    let uvs = [-3.0e38, 0.0, 3.0e38, 0.0, 0.0, 1.0];
    let error =
        Template::from_mesh(&POSITIONS, &NORMALS, &uvs, &TRIANGLE, &[false; 3]).unwrap_err();
    assert!(
        matches!(error, TemplateError::PatternTooLarge { .. }),
        "{error:?}"
    );
    assert_eq!(error.field(), "cape");
    // Just inside the cap is a template like any other.
    let side = MAX_PATTERN_SIZE;
    let uvs = [0.0, 0.0, side, 0.0, 0.0, side];
    assert!(Template::from_mesh(&POSITIONS, &NORMALS, &uvs, &TRIANGLE, &[false; 3]).is_ok());
}

/// `Template::import` checked the file's UVs and the UV scale each for finiteness, but not their
/// product: UVs of 10³⁰ at a UV scale of 10¹⁰ became infinite material coordinates.
#[test]
fn import_refuses_uvs_the_scale_takes_past_f32() {
    let uvs = [0.0, 0.0, 1.0e30, 0.0, 0.0, 1.0e30];
    let mesh = CapeMesh {
        positions: &POSITIONS,
        normals: None,
        uvs: &uvs,
        indices: &TRIANGLE,
    };
    let settings = CapeSettings {
        uv_scale: Some(1.0e10),
        ..CapeSettings::default()
    };
    let error = Template::import(&mesh, &settings, &NoAvatar).unwrap_err();
    assert_eq!(
        error,
        TemplateError::PatternTooLarge {
            size: f32::INFINITY
        }
    );
    assert!(error.to_string().contains("check the UV scale"), "{error}");
}

/// The default cape's pattern is far inside the cap (the cap refuses nothing a garment has).
#[test]
fn the_default_pattern_is_far_inside_the_cap() {
    let b = pattern::bounds();
    assert!((b.max - b.min).max_element() < MAX_PATTERN_SIZE / 100.0);
}

/// A pattern with no free edge at all (here every vertex pinned) gave the free-edge rule an
/// infinite distance at every node of its grid, and interpolating ∞ − ∞ made every peak NaN
/// (found by `template_mesh` and `cape_import`). Beyond every free edge a peak is now left alone.
#[test]
fn a_pattern_without_free_edges_keeps_its_peaks_finite() {
    let positions = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0];
    let normals = [0.0, 0.0, 1.0].repeat(4);
    let uvs = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0];
    let template =
        Template::from_mesh(&positions, &normals, &uvs, &[0, 1, 2, 1, 3, 2], &[true; 4]).unwrap();
    let mut animation = Animation::new(template, Params::default()).unwrap();
    for _ in 0..3 {
        animation.step();
        assert!(!animation.peaks().is_empty());
        assert!(
            animation.peaks().iter().all(|p| p.is_finite()),
            "{:?}",
            animation.peaks()
        );
    }
}

/// The smooth profile reads its grid's nodes through Catmull-Rom bicubics, which overshoot: one
/// emitter of heights −0.5 on every peak gave a vertex +0.5005 (found by `animation_ops`, whose
/// bound had been the heights themselves). The overshoot stays within 1.25² of the nodes' range.
#[test]
fn the_smooth_profile_overshoots_by_its_reading_only() {
    let params = Params {
        seed: 0,
        emitters: vec![EmitterParams {
            origin: [-100.0, -100.0],
            direction: [1.0e6, 1.0e6],
            speed: 0.2,
            spacing: 1.1847739,
            height: [-0.5, -0.5],
            weight: [0.0, 3.0],
            jitter: 0.0,
            ridge: 1.0,
        }],
        pin_radius: 0.0,
        free_edge_distance: 0.0,
        free_edge_strength: 0.0,
        frame_rate: 1.0,
        preroll_frames: 0,
        resolution: 100,
        gust_strength: 0.0,
        gust_period: 10.0,
        wander: 0.0,
        grow_in: 0.0,
        decay: 0.0,
        flutter: 0.0,
        flutter_period: 4.0,
        collision: false,
        time_smoothing: 0.0,
        ..Params::default()
    };
    let animation = Animation::new(Template::default_cape(900), params).unwrap();
    let largest = animation
        .offsets()
        .iter()
        .fold(0.0f32, |m, o| m.max(o.abs()));
    // Above the heights' 0.5 m (this is the overshoot), within 1.25² of it.
    assert!(largest > 0.5 && largest <= 0.5 * 1.25 * 1.25, "{largest}");
}

/// The search for a lining (an island lying on another in 3D) hashed positions into cells of the
/// layer distance and stepped to the neighbouring cells by adding ±1 to the cell's index; a cape
/// with one island near the origin and another ten billion reaches away saturated the index at
/// `i32::MAX` and the step overflowed (found by `cape_import`). The neighbours' indices now
/// saturate too, and such an island is simply not a lining.
#[test]
fn a_far_island_is_no_lining_and_no_overflow() {
    let positions = [
        0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, // an island at the origin
        1.0e10, 0.0, 0.0, 1.0e10, 1.0, 0.0, 1.0e10, 0.0, 1.0, // the same UVs, 10¹⁰ m away
    ];
    let uvs = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0];
    let mesh = CapeMesh {
        positions: &positions,
        normals: None,
        uvs: &uvs,
        indices: &[0, 1, 2, 3, 4, 5],
    };
    let cape = Template::import(&mesh, &CapeSettings::default(), &NoAvatar).unwrap();
    assert_eq!(cape.template.vertex_count(), 6);
    let handled: Vec<_> = cape.report.overlaps.iter().map(|o| o.handling).collect();
    assert_eq!(handled, [OverlapHandling::MovedBeside]);
}
