//! The cost budget: the scenes too costly to compute are refused with the field to change, and
//! changing that field as the link reader does (back to its default) always makes them cheaper.

use billow_core::cost::{self, SEEK_BUDGET, STEP_BUDGET};
use billow_core::params::{EmitterParams, ProfileKind};
use billow_core::presets::presets;
use billow_core::template::pattern;
use billow_core::{
    check_params, Animation, AnimationError, CapeSize, Params, ParamsError, SceneCost, Template,
};

/// The costliest scene the field limits allow, short of the peak cap: the largest mesh, the
/// paper profile, the widest smoothing in time, eight emitters of small spacing and slow steps.
fn hostile_scene() -> Params {
    Params {
        resolution: 200_000,
        profile: ProfileKind::Paper,
        time_smoothing: 0.25,
        emitters: (0..8)
            .map(|i| EmitterParams {
                origin: [0.1 + 0.15 * i as f32, 1.2],
                direction: [0.0, -1.0],
                speed: 0.0005,
                spacing: 0.02,
                height: [0.035, 0.06],
                weight: [0.2, 0.3],
                jitter: 0.04,
                ridge: 1.0,
            })
            .collect(),
        ..Params::default()
    }
}

fn costly_error(params: &Params, cape: CapeSize) -> (String, String) {
    match check_params(params, pattern::bounds(), cape) {
        Err(ParamsError::TooCostly { field, advice, .. }) => (field, advice),
        other => panic!("expected the cost budget to refuse, got {other:?}"),
    }
}

/// The link reader's repair of one field: back to the default scene's value (an emitter past the
/// default list takes the default's last emitter).
fn reset_to_default(params: &mut Params, field: &str) {
    let defaults = Params::default();
    let default_emitter = |i: usize| defaults.emitters[i.min(defaults.emitters.len() - 1)].clone();
    match field {
        "resolution" => params.resolution = defaults.resolution,
        "profile" => params.profile = defaults.profile,
        "timeSmoothing" => params.time_smoothing = defaults.time_smoothing,
        "emitters" => params.emitters = defaults.emitters.clone(),
        path => {
            let (index, name) = path
                .strip_prefix("emitters[")
                .and_then(|rest| rest.split_once("]."))
                .unwrap_or_else(|| panic!("unexpected field {path:?}"));
            let i: usize = index.parse().unwrap();
            match name {
                "spacing" => params.emitters[i].spacing = default_emitter(i).spacing,
                "speed" => params.emitters[i].speed = default_emitter(i).speed,
                other => panic!("unexpected emitter field {other:?}"),
            }
        }
    }
}

#[test]
fn the_default_and_every_preset_are_far_within_budget() {
    for (name, params) in presets() {
        let c = SceneCost::of(&params, pattern::bounds(), CapeSize::Default);
        // A sixteenth of the budget: room for the panel's edits around any preset (a finer mesh,
        // wider smoothing) before anything is refused.
        assert!(c.load() < 1.0 / 16.0, "{name}: {c:?}, load {}", c.load());
        let template = Template::default_cape(params.resolution as usize);
        assert!(Animation::new(template, params).is_ok(), "{name}");
    }
}

#[test]
fn the_hostile_scene_is_refused_naming_the_resolution() {
    let params = hostile_scene();
    // Each of its fields is within its limits: only the cost refuses it.
    params.validate().unwrap();
    let c = SceneCost::of(&params, pattern::bounds(), CapeSize::Default);
    assert!(c.seek > SEEK_BUDGET && c.step > STEP_BUDGET, "{c:?}");
    let error = check_params(&params, pattern::bounds(), CapeSize::Default).unwrap_err();
    assert_eq!(error.field(), Some("resolution"));
    let text = error.to_string();
    assert!(
        text.starts_with("resolution: ") && text.ends_with("lower the mesh resolution"),
        "{text}"
    );
}

#[test]
fn repairing_the_named_field_lowers_the_cost_until_accepted() {
    let mut params = hostile_scene();
    let bounds = pattern::bounds();
    let mut load = SceneCost::of(&params, bounds, CapeSize::Default).load();
    let mut named = Vec::new();
    // The link reader gives up after one round per field; the hostile scene has 8 emitters × 2
    // cost fields + 3 scene fields, and must be repaired well before that.
    for _ in 0..19 {
        match check_params(&params, bounds, CapeSize::Default) {
            Ok(()) => break,
            Err(ParamsError::TooCostly { field, .. }) => {
                reset_to_default(&mut params, &field);
                let next = SceneCost::of(&params, bounds, CapeSize::Default).load();
                assert!(
                    next < load,
                    "resetting {field} must lower the load ({load} → {next})"
                );
                load = next;
                named.push(field);
            }
            Err(other) => panic!("only the cost budget refuses it: {other}"),
        }
    }
    assert!(
        check_params(&params, bounds, CapeSize::Default).is_ok(),
        "{named:?}"
    );
    // The resolution goes first (the paper profile's cost is per vertex), then what the
    // smoothing window and the peaks make of the rest.
    assert_eq!(named[0], "resolution", "{named:?}");
}

#[test]
fn an_imported_cape_is_never_told_to_lower_the_resolution() {
    // The resolution builds only the default cape; an imported cape of 200k vertices has its
    // own, so the budget names what else to change.
    let params = hostile_scene();
    let (field, advice) = costly_error(&params, CapeSize::Fixed(200_000));
    assert_eq!(field, "profile");
    assert_eq!(advice, "use the smooth profile");
}

#[test]
fn slow_wide_smoothing_names_a_speed_to_raise() {
    // The smooth profile at the largest mesh: its raw frames cost nothing per vertex, so it is
    // the 6r + 1 raw frames of the slowest waves that are too many.
    let params = Params {
        profile: ProfileKind::Smooth,
        ..hostile_scene()
    };
    let c = SceneCost::of(&params, pattern::bounds(), CapeSize::Default);
    assert!(c.seek > SEEK_BUDGET && c.step <= STEP_BUDGET, "{c:?}");
    let (field, advice) = costly_error(&params, CapeSize::Default);
    assert_eq!(field, "emitters[0].speed");
    assert_eq!(advice, "raise the speed of emitters[0]");
}

#[test]
fn a_costly_edit_leaves_the_animation_as_it_was() {
    let template = Template::default_cape(2000);
    let mut animation = Animation::new(template, Params::default()).unwrap();
    animation.seek(40);
    let before = (animation.positions().to_vec(), animation.params().clone());
    let costly = Params {
        profile: ProfileKind::Smooth,
        ..hostile_scene()
    };
    let error = animation.set_params(costly).unwrap_err();
    let AnimationError::Params(ParamsError::TooCostly { field, .. }) = &error else {
        panic!("expected the cost budget, got {error:?}");
    };
    // The template is fixed (2000-ish vertices, whatever the resolution says): it is the slow
    // waves' smoothing window over some 800 peaks that is too wide.
    assert_eq!(field, "emitters[0].speed");
    assert_eq!(animation.positions(), &before.0[..]);
    assert_eq!(animation.params(), &before.1);
    assert_eq!(animation.frame(), 40);
}

#[test]
fn the_estimate_counts_the_smoothing_window_and_the_profile() {
    let bounds = pattern::bounds();
    let base = Params::default();
    let c = SceneCost::of(&base, bounds, CapeSize::Default);
    // r = round(0.1 × 0.32 / 0.006) = 5 frames: a seek is 31 raw frames and the frame shown.
    assert_eq!(c.radius, 5);
    assert_eq!(c.seek, 31 * c.raw_frame + (c.step - c.raw_frame));
    let unsmoothed = SceneCost::of(
        &Params {
            time_smoothing: 0.0,
            ..base.clone()
        },
        bounds,
        CapeSize::Default,
    );
    assert_eq!(unsmoothed.seek, unsmoothed.step);
    let paper = SceneCost::of(
        &Params {
            profile: ProfileKind::Paper,
            ..base.clone()
        },
        bounds,
        CapeSize::Default,
    );
    // The paper profile works per vertex and fan peak on every raw frame.
    assert_eq!(
        paper.raw_frame - c.raw_frame,
        6000 * (c.peaks + cost::PAPER_PER_VERTEX) - c.peaks * cost::SMOOTH_PER_PEAK
    );
}
