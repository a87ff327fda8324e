//! Crest edits (docs/model.md §19): the edited peak is where and as high as the edit puts it at
//! the edited frame, untouched outside the blend, smooth across it, kept through changes that
//! leave its peak alive and reported where none is, and checked by name.

mod common;

use billow_core::crest_edit::CrestEdit;
use billow_core::{Animation, CapeSize, LivePeak, Params, SceneCost, Template};

/// The default scene's peak nearest the middle of the pattern at `frame`.
fn middle_peak(params: &Params, frame: u32) -> LivePeak {
    let mut a = Animation::new(Template::default_cape(2000), params.clone()).unwrap();
    a.seek(frame);
    let middle = glam::Vec2::new(0.65, 0.55);
    *a.live_peaks()
        .iter()
        .min_by(|p, q| p.pos.distance(middle).total_cmp(&q.pos.distance(middle)))
        .unwrap()
}

fn edit_of(peak: &LivePeak, frame: u32, blend: u32) -> CrestEdit {
    CrestEdit {
        emitter: peak.emitter as u32,
        peak: peak.key,
        frame,
        blend,
        offset: [0.06, 0.03],
        height: 0.04,
        weight: 0.05,
    }
}

fn with_edits(params: &Params, edits: Vec<CrestEdit>) -> Params {
    Params {
        crest_edits: edits,
        ..params.clone()
    }
}

/// The live peak of `emitter` with key `key` at `frame`.
fn peak_at(a: &mut Animation, frame: u32, emitter: u16, key: i64) -> Option<LivePeak> {
    a.seek(frame);
    a.live_peaks()
        .iter()
        .find(|p| p.emitter == emitter && p.key == key)
        .copied()
}

#[test]
fn the_edited_peak_is_where_and_as_high_as_the_edit_puts_it_at_the_edited_frame() {
    let params = Params::default();
    let peak = middle_peak(&params, 120);
    let edit = edit_of(&peak, 120, 15);
    let mut a = Animation::new(
        Template::default_cape(2000),
        with_edits(&params, vec![edit.clone()]),
    )
    .unwrap();
    let edited = peak_at(&mut a, 120, peak.emitter, peak.key).unwrap();
    let moved = edited.pos - peak.pos;
    assert!(
        (moved - glam::Vec2::from(edit.offset)).abs().max_element() < 1e-6,
        "{moved}"
    );
    assert!((edited.height - peak.height - edit.height * peak.life).abs() < 1e-6);
    assert!((edited.weight - peak.weight - edit.weight).abs() < 1e-6);
    // Its neighbours are left alone.
    for p in a.live_peaks() {
        if p.key != peak.key || p.emitter != peak.emitter {
            let mut plain = Animation::new(Template::default_cape(2000), params.clone()).unwrap();
            let before = peak_at(&mut plain, 120, p.emitter, p.key).unwrap();
            assert_eq!(*p, before);
        }
    }
    // Halfway through the blend, part of the way (a smoothstep: a half at the middle).
    let half = peak_at(&mut a, 120 - 15 / 2, peak.emitter, peak.key).unwrap();
    let mut plain = Animation::new(Template::default_cape(2000), params).unwrap();
    let unedited = peak_at(&mut plain, 120 - 15 / 2, peak.emitter, peak.key).unwrap();
    let part = (half.pos - unedited.pos).x / edit.offset[0];
    assert!(part > 0.3 && part < 0.7, "{part}");
}

#[test]
fn outside_its_blend_an_edit_changes_nothing() {
    let params = Params::default();
    let peak = middle_peak(&params, 150);
    let edited = with_edits(&params, vec![edit_of(&peak, 150, 20)]);
    let template = Template::default_cape(2000);
    let mut a = Animation::new(template.clone(), edited).unwrap();
    let mut b = Animation::new(template.clone(), params.clone()).unwrap();
    // The peaks of every frame outside the blend are untouched; the positions too, once
    // smoothing in time no longer reaches into it.
    let cape = CapeSize::Fixed(template.vertex_count());
    let reach = 3 * SceneCost::of(&params, template.bounds(), cape).radius as u32;
    for frame in (100..=200).chain([0, 400]) {
        a.seek(frame);
        b.seek(frame);
        let inside = frame > 130 && frame < 170;
        if !inside {
            assert_eq!(a.live_peaks(), b.live_peaks(), "frame {frame}");
        }
        if frame + reach <= 130 || frame >= 170 + reach {
            assert_eq!(a.positions(), b.positions(), "frame {frame}");
        } else if frame == 150 {
            assert_ne!(a.positions(), b.positions());
        }
    }
}

#[test]
fn the_pop_measure_holds_across_a_blend() {
    let params = Params::default();
    let peak = middle_peak(&params, 100);
    let edited = with_edits(&params, vec![edit_of(&peak, 100, 30)]);
    let target = 1.5 * common::travel_ratio(&params);
    let pop = common::pop(&edited, 2500, 200);
    println!(
        "pop ratio across a crest edit: {:.3} (target ≤ {target:.3})",
        pop.ratio
    );
    assert!(pop.ratio <= target, "{} at frame {}", pop.ratio, pop.frame);
}

#[test]
fn an_edit_survives_changes_that_leave_its_peak_alive_and_is_reported_where_none_is() {
    let params = Params::default();
    let peak = middle_peak(&params, 120);
    let edit = edit_of(&peak, 120, 15);
    let template = Template::default_cape(2000);
    let mut a = Animation::new(template, with_edits(&params, vec![edit.clone()])).unwrap();
    assert!(a.missing_crest_edits().is_empty());
    // Unrelated changes: the peak is still there, and still edited.
    let mut changed = with_edits(&params, vec![edit.clone()]);
    changed.pin_radius = 0.2;
    changed.fill = 0.5;
    changed.emitters[1 - peak.emitter as usize].height = [0.01, 0.02];
    a.set_params(changed.clone()).unwrap();
    assert!(a.missing_crest_edits().is_empty());
    let mut plain = Animation::new(
        Template::default_cape(2000),
        with_edits(&changed, Vec::new()),
    )
    .unwrap();
    let unedited = peak_at(&mut plain, 120, peak.emitter, peak.key).unwrap();
    let edited = peak_at(&mut a, 120, peak.emitter, peak.key).unwrap();
    assert!((edited.pos - unedited.pos - glam::Vec2::from(edit.offset)).length() < 1e-6);
    // A spacing so wide its stream has sent far fewer peaks by then: the peak is gone.
    let mut gone = changed;
    gone.emitters[peak.emitter as usize].spacing = 2.0;
    a.set_params(gone).unwrap();
    assert_eq!(a.missing_crest_edits(), vec![0]);
}

#[test]
fn a_loop_with_an_edit_across_its_seam_closes_bit_for_bit() {
    let params = Params {
        loop_frames: 240,
        ..Params::default()
    };
    let peak = middle_peak(&params, 5);
    let edited = with_edits(&params, vec![edit_of(&peak, 5, 30)]);
    let mut a = Animation::new(Template::default_cape(2000), edited).unwrap();
    let first = a.positions().to_vec();
    a.seek(240);
    assert_eq!(a.positions(), &first[..]);
    // The blend reaches back over the seam: frame 230 is 15 frames before the edit.
    let mut plain = Animation::new(Template::default_cape(2000), params).unwrap();
    a.seek(230);
    plain.seek(230);
    assert_ne!(a.live_peaks(), plain.live_peaks());
}

#[test]
fn each_rule_of_a_crest_edit_names_the_field_that_breaks_it() {
    let good = CrestEdit {
        emitter: 0,
        peak: 3,
        frame: 10,
        blend: 5,
        offset: [0.0, 0.0],
        height: 0.0,
        weight: 0.0,
    };
    let cases: Vec<(CrestEdit, &str, &str)> = vec![
        (
            CrestEdit {
                emitter: 2,
                ..good.clone()
            },
            "crestEdits[0].emitter",
            "names no emitter",
        ),
        (
            CrestEdit {
                blend: 0,
                ..good.clone()
            },
            "crestEdits[0].blend",
            "between 1",
        ),
        (
            CrestEdit {
                frame: 30000,
                ..good.clone()
            },
            "crestEdits[0].frame",
            "past",
        ),
        (
            CrestEdit {
                offset: [3.0, 0.0],
                ..good.clone()
            },
            "crestEdits[0].offset[0]",
            "outside",
        ),
        (
            CrestEdit {
                height: f32::NAN,
                ..good.clone()
            },
            "crestEdits[0].height",
            "finite",
        ),
        (
            CrestEdit {
                weight: -4.0,
                ..good.clone()
            },
            "crestEdits[0].weight",
            "outside",
        ),
    ];
    for (edit, field, words) in cases {
        let params = Params {
            crest_edits: vec![edit],
            ..Params::default()
        };
        let e = params.validate().unwrap_err();
        assert_eq!(e.field(), Some(field), "{e}");
        assert!(e.to_string().starts_with(&format!("{field}: ")), "{e}");
        assert!(e.to_string().contains(words), "{e} (expected {words:?})");
    }
    let twice = Params {
        crest_edits: vec![good.clone(), good.clone()],
        ..Params::default()
    };
    let e = twice.validate().unwrap_err();
    assert_eq!(e.field(), Some("crestEdits[1].frame"), "{e}");
    let json = r#"{"crestEdits":[{"emitter":0,"peak":1.5,"frame":1,"blend":2,"offset":[0,0],"height":0,"weight":0}]}"#;
    let e = Params::from_json(json).unwrap_err();
    assert_eq!(e.field(), Some("crestEdits[0].peak"), "{e}");
    // Without edits the JSON has no field for them.
    assert!(!Params::default().to_json().contains("crestEdits"));
}
