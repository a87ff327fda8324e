//! Parameters: JSON round trip and every validation error, each naming its field.

#![allow(clippy::field_reassign_with_default)]

use billow_core::{Animation, Params, ParamsError, Template};

#[test]
fn json_round_trip() {
    let p = Params::default();
    let json = p.to_json();
    assert_eq!(Params::from_json(&json).unwrap(), p);
    assert!(
        json.contains("\"pinRadius\""),
        "camelCase on the wire: {json}"
    );
}

#[test]
fn an_emitter_speed_written_as_step_still_reads() {
    // Older links and recipes name the emitter's speed `step`.
    let mut v: serde_json::Value = serde_json::from_str(&Params::default().to_json()).unwrap();
    let emitter = v["emitters"][0].as_object_mut().unwrap();
    emitter.remove("speed").unwrap();
    emitter.insert("step".into(), 0.011.into());
    let p = Params::from_json(&v.to_string()).unwrap();
    assert_eq!(p.emitters[0].speed, 0.011);
    assert!(
        p.to_json().contains("\"speed\":0.011"),
        "written back as speed"
    );
}

fn rejects(json_edit: impl Fn(&mut serde_json::Value), field: &str) {
    let mut v: serde_json::Value = serde_json::from_str(&Params::default().to_json()).unwrap();
    json_edit(&mut v);
    let err = Params::from_json(&v.to_string()).unwrap_err();
    assert!(
        err.to_string().contains(field),
        "error {err:?} should name {field}"
    );
}

#[test]
fn every_field_is_checked() {
    rejects(|v| v["pinRadius"] = (-1.0).into(), "pinRadius");
    rejects(|v| v["freeEdgeDistance"] = 5.0.into(), "freeEdgeDistance");
    rejects(
        |v| v["freeEdgeStrength"] = (-0.1).into(),
        "freeEdgeStrength",
    );
    rejects(|v| v["frameRate"] = 0.0.into(), "frameRate");
    rejects(|v| v["prerollFrames"] = 100000.into(), "prerollFrames");
    rejects(|v| v["resolution"] = 10.into(), "resolution");
    rejects(
        |v| v["emitters"][1]["speed"] = 1.0.into(),
        "emitters[1].speed",
    );
    rejects(
        |v| v["emitters"][0]["spacing"] = 0.0.into(),
        "emitters[0].spacing",
    );
    rejects(
        |v| v["emitters"][0]["height"] = serde_json::json!([0.05, 0.01]),
        "emitters[0].height",
    );
    rejects(
        |v| v["emitters"][0]["weight"] = serde_json::json!([-0.1, 0.2]),
        "emitters[0].weight[0]",
    );
    rejects(
        |v| v["emitters"][0]["direction"] = serde_json::json!([0.0, 0.0]),
        "emitters[0].direction",
    );
    rejects(
        |v| v["emitters"][0]["origin"] = serde_json::json!([1000.0, 0.0]),
        "emitters[0].origin[0]",
    );
    rejects(
        |v| v["emitters"][0]["jitter"] = 2.0.into(),
        "emitters[0].jitter",
    );
    rejects(|v| v["emitters"] = serde_json::json!([]), "emitters");
    rejects(|v| v["profile"] = "wavy".into(), "profile");
    rejects(|v| v["bogus"] = 1.into(), "bogus");
    rejects(|v| v["seed"] = (-1).into(), "seed");
    rejects(|v| v["timeSmoothing"] = 0.3.into(), "timeSmoothing");
    rejects(|v| v["timeSmoothing"] = (-0.01).into(), "timeSmoothing");
}

#[test]
fn non_finite_and_typed_errors() {
    let mut p = Params::default();
    p.pin_radius = f32::NAN;
    assert_eq!(
        p.validate(),
        Err(ParamsError::NotFinite {
            field: "pinRadius".into()
        })
    );
    let mut p = Params::default();
    p.time_smoothing = f32::INFINITY;
    assert_eq!(
        p.validate(),
        Err(ParamsError::NotFinite {
            field: "timeSmoothing".into()
        })
    );
    let mut p = Params::default();
    p.emitters[0].height = [0.1, 0.0];
    assert_eq!(
        p.validate(),
        Err(ParamsError::MinAboveMax {
            field: "emitters[0].height".into()
        })
    );
    let mut p = Params::default();
    p.emitters = vec![p.emitters[0].clone(); 9];
    assert_eq!(p.validate(), Err(ParamsError::EmitterCount { count: 9 }));
    assert!(matches!(
        Params::from_json("{"),
        Err(ParamsError::Json { .. })
    ));
}

#[test]
fn too_many_peaks_is_an_error_not_a_slow_frame() {
    // An emitter 50 m away aimed at the cape keeps a long stream in flight.
    let mut p = Params::default();
    p.emitters[0].origin = [50.0, 50.0];
    p.emitters[0].direction = [-1.0, -1.0];
    p.emitters[0].spacing = 0.05;
    let err = Animation::new(Template::default_cape(500), p).expect_err("rejected");
    assert!(err.to_string().contains("peaks"), "{err}");
}

#[test]
fn a_rejected_change_keeps_the_animation() {
    let mut a = Animation::new(Template::default_cape(500), Params::default()).unwrap();
    a.seek(10);
    let before = a.positions().to_vec();
    let mut bad = Params::default();
    bad.frame_rate = -3.0;
    assert!(a.set_params(bad).is_err());
    assert_eq!(a.positions(), &before[..]);
    assert_eq!(a.params(), &Params::default());
    assert_eq!(a.frame(), 10);
}

/// The error for `json_edit` applied to the default parameters' JSON.
fn error_of(json_edit: impl Fn(&mut serde_json::Value)) -> ParamsError {
    let mut v: serde_json::Value = serde_json::from_str(&Params::default().to_json()).unwrap();
    json_edit(&mut v);
    Params::from_json(&v.to_string()).unwrap_err()
}

#[test]
fn every_error_names_its_field_as_data_and_first_in_its_text() {
    let cases: [(ParamsError, Option<&str>); 11] = [
        (error_of(|v| v["seed"] = (-1).into()), Some("seed")),
        (
            error_of(|v| v["emitters"][1]["spacing"] = 0.0.into()),
            Some("emitters[1].spacing"),
        ),
        (
            error_of(|v| v["emitters"][0]["weight"] = serde_json::json!([-0.1, 0.2])),
            Some("emitters[0].weight[0]"),
        ),
        (
            error_of(|v| v["emitters"][0]["height"] = serde_json::json!([0.05, 0.01])),
            Some("emitters[0].height"),
        ),
        (
            error_of(|v| v["emitters"][0]["direction"] = serde_json::json!([0.0, 0.0])),
            Some("emitters[0].direction"),
        ),
        (
            error_of(|v| v["emitters"] = serde_json::json!([])),
            Some("emitters"),
        ),
        // JSON that is read but is not the right kind of value: serde's path.
        (
            error_of(|v| v["emitters"][1]["height"] = "high".into()),
            Some("emitters[1].height"),
        ),
        (error_of(|v| v["profile"] = "wavy".into()), Some("profile")),
        (error_of(|v| v["bogus"] = 1.into()), Some("bogus")),
        // Text that is no parameters object at all blames no field.
        (Params::from_json("{").unwrap_err(), None),
        (Params::from_json("3").unwrap_err(), None),
    ];
    for (error, field) in cases {
        assert_eq!(error.field(), field, "{error:?}");
        let text = error.to_string();
        let head = format!("{}: ", field.unwrap_or("parameters"));
        assert!(
            text.starts_with(&head),
            "{text:?} should start with {head:?}"
        );
    }
    let budget = ParamsError::TooManyPeaks { estimate: 4000 };
    assert_eq!(budget.field(), Some("emitters"));
    assert!(budget.to_string().starts_with("emitters: "));
}

#[test]
fn a_fraction_for_a_whole_number_says_so() {
    let error = error_of(|v| v["seed"] = 0.5.into());
    assert_eq!(error.field(), Some("seed"));
    assert!(
        error.to_string().ends_with("(must be a whole number ≥ 0)"),
        "{error}"
    );
}
