//! Ridge-shaped crests (docs/model.md §9.8): an emitter's `ridge` stretches its crests across the
//! wind by that ratio, the paper profile keeps its round crests, and the seam and pop measures
//! hold at the widest ridge (tests/metrics.rs has the targets; these repeat them there).

mod common;

use billow_core::{Animation, EmitterParams, Params, ProfileKind, Template};

/// One still peak in the middle of the default cape's pattern, travelling along +u, with
/// nothing else shaping the field: no free-edge rule, smoothing, gusts, flutter, wander or
/// grow-in (a still peak never grows past its birth).
fn lone_crest(ridge: f32) -> Params {
    Params {
        emitters: vec![EmitterParams {
            origin: [0.65, 0.5],
            direction: [1.0, 0.0],
            speed: 0.0,
            spacing: 0.3,
            height: [0.05, 0.05],
            weight: [0.12, 0.12],
            jitter: 0.0,
            ridge,
        }],
        free_edge_strength: 0.0,
        time_smoothing: 0.0,
        gust_strength: 0.0,
        flutter: 0.0,
        wander: 0.0,
        grow_in: 0.0,
        decay: 0.0,
        ..Params::default()
    }
}

/// The width along u and along v of the vertices whose field is at least half the largest.
fn half_height_widths(params: Params) -> (f32, f32) {
    let a = Animation::new(Template::default_cape(20000), params).unwrap();
    let field = a.field();
    let top = field.iter().copied().fold(0.0f32, f32::max);
    assert!(top > 0.04, "the crest's top {top}");
    let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
    for (uv, &m) in a.template().uvs().iter().zip(field) {
        if m >= 0.5 * top {
            for k in 0..2 {
                lo[k] = lo[k].min(uv[k]);
                hi[k] = hi[k].max(uv[k]);
            }
        }
    }
    (hi[0] - lo[0], hi[1] - lo[1])
}

#[test]
fn a_ridge_stretches_a_lone_crest_across_the_wind_by_its_ratio() {
    for ridge in [1.0, 2.0, 3.5] {
        let (along, across) = half_height_widths(lone_crest(ridge));
        let ratio = across / along;
        println!("ridge {ridge}: half-height widths {along:.3} m along, {across:.3} m across");
        // The vertices lie about 1 cm apart: the widths are within a vertex of the contour's.
        assert!(
            (ratio / ridge - 1.0).abs() < 0.1,
            "ridge {ridge}: widths {along} along, {across} across"
        );
    }
}

#[test]
fn the_paper_profile_keeps_round_crests() {
    let paper = |ridge| {
        let mut p = common::dense_scene();
        p.profile = ProfileKind::Paper;
        p.emitters.iter_mut().for_each(|e| e.ridge = ridge);
        let mut a = Animation::new(Template::default_cape(1500), p).unwrap();
        a.seek(90);
        a.offsets().to_vec()
    };
    assert_eq!(paper(1.0), paper(4.0));
}

#[test]
fn ridges_stretch_the_streams_of_the_default_scene() {
    let offsets = |ridge| {
        let mut p = Params::default();
        p.emitters.iter_mut().for_each(|e| e.ridge = ridge);
        let mut a = Animation::new(Template::default_cape(1500), p).unwrap();
        a.seek(90);
        a.offsets().to_vec()
    };
    let (round, ridged) = (offsets(1.0), offsets(4.0));
    let change = round
        .iter()
        .zip(&ridged)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    assert!(
        change > 0.01,
        "a ridge of 4 moved no vertex by 1 cm: {change}"
    );
}

#[test]
fn the_widest_ridges_keep_the_seam_and_pop_measures() {
    let mut params = Params::default();
    params.emitters.iter_mut().for_each(|e| e.ridge = 4.0);
    for (name, params) in [
        ("default", params.clone()),
        (
            "without smoothing in time",
            Params {
                time_smoothing: 0.0,
                ..params.clone()
            },
        ),
    ] {
        let seams =
            common::seam_slope(&params, 10000, 240) / common::seam_slope(&params, 2500, 240);
        let pop = common::pop(&params, 2500, 600).ratio;
        let target = 1.5 * common::travel_ratio(&params);
        println!("ridge 4, {name}: seam ratio {seams:.3}, pop ratio {pop:.3}");
        assert!(seams <= 1.2, "{name}: seam ratio {seams}");
        if params.time_smoothing > 0.0 {
            assert!(pop <= target, "{name}: pop ratio {pop}, target {target}");
        } else {
            assert!(pop <= 0.8, "{name}: pop ratio {pop}");
        }
    }
}
