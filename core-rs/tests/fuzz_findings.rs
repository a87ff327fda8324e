//! What the fuzz targets (core-rs/fuzz) found, each as the smallest input that showed it.

use billow_core::template::{pattern, NoAvatar, MAX_PATTERN_SIZE};
use billow_core::{
    check_params, Animation, CapeMesh, CapeSettings, CapeSize, Params, ParamsError, Rect, Template,
    TemplateError,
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
