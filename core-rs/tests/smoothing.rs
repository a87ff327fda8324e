//! Smoothing in time through `Animation`: the field shown is the three-box average of the raw
//! fields around the frame, and what the editor draws is the frame shown, not the raw frame
//! computed ahead.

use billow_core::internals::kernel;
use billow_core::{Animation, EmitterParams, Params, ProfileKind, Template};

fn unsmoothed(params: &Params) -> Params {
    Params {
        time_smoothing: 0.0,
        ..params.clone()
    }
}

#[test]
fn the_field_is_the_kernel_average_of_the_raw_frames_around_it() {
    let template = Template::default_cape(1500);
    let params = Params::default();
    let mut smoothed = Animation::new(template.clone(), params.clone()).unwrap();
    let r = smoothed.smoothing_radius();
    assert_eq!(
        r, 5,
        "the default scene's radius (0.1 of a 53-frame period)"
    );
    let k = kernel(r);
    for frame in [0u32, 7, 40] {
        smoothed.seek(frame);
        let mut want = vec![0.0f64; smoothed.field().len()];
        for (j, &w) in k.iter().enumerate() {
            // Frames before 0 go on back into the pre-roll.
            let f = frame as i64 + j as i64 - 3 * r as i64;
            // (An animation whose pre-roll is |f| frames shorter shows raw frame f at its 0.)
            let mut back = Animation::new(
                template.clone(),
                Params {
                    preroll_frames: (params.preroll_frames as i64 + f.min(0)) as u32,
                    ..unsmoothed(&params)
                },
            )
            .unwrap();
            back.seek(f.max(0) as u32);
            for (s, &x) in want.iter_mut().zip(back.field()) {
                *s += w * x as f64;
            }
        }
        for (v, (&got, &want)) in smoothed.field().iter().zip(&want).enumerate() {
            // Each raw value is rounded to 2^-19 m before the sums.
            assert!(
                (got as f64 - want).abs() < 2e-6,
                "frame {frame}, vertex {v}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn peaks_cells_and_valleys_are_those_of_the_frame_shown() {
    let template = Template::default_cape(1500);
    let params = Params::default();
    let mut smoothed = Animation::new(template.clone(), params.clone()).unwrap();
    let mut raw = Animation::new(template, unsmoothed(&params)).unwrap();
    let check = |a: &Animation, b: &Animation| {
        assert_eq!(a.frame(), b.frame());
        assert_eq!(a.peaks(), b.peaks(), "frame {}", a.frame());
        assert_eq!(a.life(), b.life());
        assert_eq!(a.live_peaks(), b.live_peaks());
        assert_eq!(a.valleys(), b.valleys());
        assert_eq!(a.diagram().cell_count(), b.diagram().cell_count());
        for i in 0..a.diagram().cell_count() {
            assert_eq!(a.diagram().cell(i), b.diagram().cell(i));
            assert_eq!(a.diagram().neighbours(i), b.diagram().neighbours(i));
        }
    };
    check(&smoothed, &raw);
    for _ in 0..40 {
        smoothed.step();
        raw.step();
        check(&smoothed, &raw);
    }
    smoothed.seek(123);
    raw.seek(123);
    check(&smoothed, &raw);
}

#[test]
fn changing_the_smoothing_keeps_the_frame_and_zero_turns_it_off() {
    let template = Template::default_cape(1500);
    let mut a = Animation::new(template.clone(), Params::default()).unwrap();
    a.seek(30);
    let smoothed = a.offsets().to_vec();
    a.set_params(unsmoothed(&Params::default())).unwrap();
    assert_eq!(a.frame(), 30);
    assert_eq!(a.smoothing_radius(), 0);
    let mut raw = Animation::new(template, unsmoothed(&Params::default())).unwrap();
    raw.seek(30);
    assert_eq!(a.offsets(), raw.offsets());
    assert_ne!(a.offsets(), &smoothed[..]);
    // The widest setting is capped (16 frames a box: 97 frames in all).
    a.set_params(Params {
        time_smoothing: 0.25,
        ..Params::default()
    })
    .unwrap();
    assert_eq!(a.smoothing_radius(), 13);
    let slow = Params {
        time_smoothing: 0.25,
        emitters: Params::default()
            .emitters
            .into_iter()
            .map(|e| billow_core::EmitterParams { speed: 0.001, ..e })
            .collect(),
        ..Params::default()
    };
    a.set_params(slow).unwrap();
    assert_eq!(a.smoothing_radius(), 16);
    assert!(a.offsets().iter().all(|x| x.is_finite()));
}

#[test]
fn what_is_smoothed_follows_the_profile_and_the_grid() {
    // The smooth profile smooths its grid's nodes, the paper's each vertex: a change of profile,
    // or of the weights that set the grid's spacing, must leave the same frame as a fresh start.
    let template = Template::default_cape(1500);
    let paper = Params {
        profile: ProfileKind::Paper,
        ..Params::default()
    };
    let finer = Params {
        emitters: Params::default()
            .emitters
            .into_iter()
            .map(|e| EmitterParams {
                weight: [0.5 * e.weight[0], 0.5 * e.weight[1]],
                ..e
            })
            .collect(),
        ..Params::default()
    };
    let mut a = Animation::new(template.clone(), Params::default()).unwrap();
    a.seek(25);
    for params in [paper, finer, Params::default()] {
        a.set_params(params.clone()).unwrap();
        a.step();
        let mut fresh = Animation::new(template.clone(), params).unwrap();
        fresh.seek(26);
        assert_eq!(a.field(), fresh.field());
        assert_eq!(a.positions(), fresh.positions());
        a.seek(25);
    }
}
