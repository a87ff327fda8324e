//! Keyframes (docs/model.md §18): a keyed speed measured from the cape's positions, seeking equal
//! to stepping, loops, a key that changes nothing, crests that never teleport, and the rules a
//! track is checked against.

mod common;

use billow_core::keys::{Ease, Key, Track};
use billow_core::{Animation, EmitterParams, Params, Template};

fn key(frame: u32, value: &[f32], ease: Ease) -> Key {
    Key {
        frame,
        value: value.to_vec(),
        ease,
    }
}

fn track(field: &str, keys: Vec<Key>) -> Track {
    Track {
        field: field.into(),
        keys,
    }
}

/// One straight stream down the middle of the default cape, a crest at a time, nothing random
/// about it, kept off the body.
fn lone_stream() -> Params {
    Params {
        emitters: vec![EmitterParams {
            origin: [0.65, 1.25],
            direction: [0.0, -1.0],
            speed: 0.004,
            spacing: 0.6,
            height: [0.05, 0.05],
            weight: [0.25, 0.25],
            jitter: 0.0,
            ridge: 1.0,
        }],
        gust_strength: 0.0,
        wander: 0.0,
        flutter: 0.0,
        collision: false,
        ..Params::default()
    }
}

/// Each vertex's displacement along its rest normal, from the positions.
fn displacements(a: &Animation) -> Vec<f32> {
    let t = a.template();
    let (rest, normals, now) = (t.positions(), t.normals(), a.positions());
    (0..t.vertex_count())
        .map(|v| {
            (0..3)
                .map(|c| (now[3 * v + c] - rest[v][c]) * normals[v][c])
                .sum()
        })
        .collect()
}

/// The material-space height (v) of the highest crest on the column u = 0.65, when it lies between
/// v = 0.3 and 0.65 (off the pins and the hem): the centroid of the column's displacement above
/// half the crest's, within 12 cm of its highest sample.
fn crest_on_column(a: &Animation) -> Option<f32> {
    let d = displacements(a);
    let uvs = a.template().uvs();
    let column: Vec<(f32, f32)> = (0..uvs.len())
        .filter(|&v| (uvs[v].x - 0.65).abs() < 0.015 && (0.15..0.8).contains(&uvs[v].y))
        .map(|v| (uvs[v].y, d[v]))
        .collect();
    let &(top, high) = column.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
    if !(0.3..0.65).contains(&top) || high < 0.01 {
        return None;
    }
    let (mut sum, mut weight) = (0.0, 0.0);
    for &(y, h) in &column {
        let w = (h - 0.5 * high).max(0.0);
        if (y - top).abs() < 0.12 {
            sum += w * y;
            weight += w;
        }
    }
    Some(sum / weight)
}

/// The mean speed of the crest on the column over frames `from` to `to`, followed from frame to
/// frame (it moves down by far less than the spacing).
fn crest_speed(params: &Params, from: u32, to: u32) -> f32 {
    let mut a = Animation::new(Template::default_cape(12000), params.clone()).unwrap();
    a.seek(from);
    let (mut moved, mut frames) = (0.0, 0);
    let mut before = crest_on_column(&a);
    for _ in from..to {
        a.step();
        let now = crest_on_column(&a);
        if let (Some(b), Some(n)) = (before, now) {
            if (b - n).abs() < 0.05 {
                moved += b - n;
                frames += 1;
            }
        }
        before = now;
    }
    assert!(frames > 20, "too few frames followed a crest ({frames})");
    moved / frames as f32
}

#[test]
fn a_keyed_speed_change_is_the_crests_travel_per_frame_before_and_after_the_key() {
    let mut params = lone_stream();
    params.time_smoothing = 0.0;
    params.tracks = vec![track(
        "emitters[0].speed",
        vec![
            key(0, &[0.004], Ease::Constant),
            key(150, &[0.012], Ease::Constant),
        ],
    )];
    let slow = crest_speed(&params, 20, 145);
    let fast = crest_speed(&params, 152, 240);
    eprintln!("crest speed: {slow} m/frame before the key, {fast} after");
    // The crest's centroid reads its speed a little low (its shape is not quite symmetric), the
    // same either side: the ratio is the sharper check.
    assert!(
        (slow / 0.004 - 1.0).abs() < 0.04,
        "before the key: {slow} m/frame"
    );
    assert!(
        (fast / 0.012 - 1.0).abs() < 0.04,
        "after the key: {fast} m/frame"
    );
    assert!((fast / slow / 3.0 - 1.0).abs() < 0.015, "{fast} / {slow}");
}

/// A scene with every keyable field keyed, in every ease, on two emitters, with gusts.
fn keyed_scene(loop_frames: u32) -> Params {
    let mut params = common::scene_with_inner_emitter();
    params.loop_frames = loop_frames;
    let end = if loop_frames > 0 { loop_frames } else { 200 };
    params.tracks = vec![
        track(
            "emitters[0].speed",
            vec![
                key(0, &[0.006], Ease::Smooth),
                key(60, &[0.012], Ease::Linear),
                key(end, &[0.006], Ease::Smooth),
            ],
        ),
        track(
            "emitters[1].spacing",
            vec![
                key(10, &[0.3], Ease::Linear),
                key(120, &[0.2], Ease::Constant),
            ],
        ),
        track(
            "emitters[0].direction",
            vec![
                key(0, &[0.0, -1.0], Ease::Smooth),
                key(90, &[0.5, -1.0], Ease::Constant),
                key(end, &[0.0, -1.0], Ease::Smooth),
            ],
        ),
        track(
            "emitters[1].origin",
            vec![
                key(30, &[0.5, 1.2], Ease::Linear),
                key(150, &[0.7, 1.2], Ease::Smooth),
            ],
        ),
        track(
            "emitters[0].height",
            vec![
                key(0, &[0.02, 0.03], Ease::Smooth),
                key(100, &[0.05, 0.07], Ease::Smooth),
            ],
        ),
        track(
            "emitters[1].weight",
            vec![
                key(0, &[0.1, 0.2], Ease::Linear),
                key(80, &[0.2, 0.3], Ease::Linear),
            ],
        ),
        track(
            "gustStrength",
            vec![key(0, &[0.1], Ease::Smooth), key(70, &[0.6], Ease::Smooth)],
        ),
        track(
            "wander",
            vec![key(0, &[0.0], Ease::Linear), key(50, &[20.0], Ease::Linear)],
        ),
        track(
            "flutter",
            vec![
                key(20, &[0.0], Ease::Smooth),
                key(110, &[0.3], Ease::Smooth),
            ],
        ),
        track(
            "fill",
            vec![key(0, &[0.0], Ease::Smooth), key(100, &[0.8], Ease::Smooth)],
        ),
    ];
    params
}

#[test]
fn seeking_to_any_frame_equals_stepping_to_it_bit_for_bit() {
    for loop_frames in [0, 160] {
        let params = keyed_scene(loop_frames);
        let template = Template::default_cape(2000);
        let mut stepped = Animation::new(template.clone(), params.clone()).unwrap();
        for frame in 1..=230u32 {
            stepped.step();
            if frame % 23 == 0 || frame == 60 || frame == 120 || frame == 160 {
                let mut sought = Animation::new(template.clone(), params.clone()).unwrap();
                sought.seek(frame);
                assert_eq!(
                    sought.positions(),
                    stepped.positions(),
                    "frame {frame}, loop {loop_frames}"
                );
            }
        }
    }
}

#[test]
fn a_loop_with_keys_closes_bit_for_bit() {
    let params = keyed_scene(160);
    let mut a = Animation::new(Template::default_cape(2000), params).unwrap();
    let first = a.positions().to_vec();
    let peaks = a.live_peaks().to_vec();
    a.seek(160);
    assert_eq!(a.positions(), &first[..]);
    assert_eq!(a.live_peaks(), &peaks[..]);
    a.seek(37);
    let inside = a.positions().to_vec();
    a.seek(160 + 37);
    assert_eq!(a.positions(), &inside[..]);
}

#[test]
fn keying_a_field_at_its_own_value_leaves_the_shot_as_it_was() {
    for loop_frames in [0, 240] {
        let plain = Params {
            loop_frames,
            ..Params::default()
        };
        let mut keyed = plain.clone();
        keyed.tracks = vec![
            track("emitters[0].speed", vec![key(40, &[0.006], Ease::Smooth)]),
            track(
                "emitters[1].origin",
                vec![key(0, &[0.92, 1.2], Ease::Linear)],
            ),
            track("gustStrength", vec![key(10, &[0.3], Ease::Smooth)]),
            track("fill", vec![key(0, &[0.0], Ease::Smooth)]),
        ];
        let template = Template::default_cape(2000);
        let mut a = Animation::new(template.clone(), plain).unwrap();
        let mut b = Animation::new(template, keyed).unwrap();
        for frame in [0u32, 30, 41, 100, 239] {
            a.seek(frame);
            b.seek(frame);
            let worst = a
                .positions()
                .iter()
                .zip(b.positions())
                .map(|(x, y)| (x - y).abs())
                .fold(0.0f32, f32::max);
            assert!(
                worst < 2e-5,
                "frame {frame}, loop {loop_frames}: {worst} m apart"
            );
        }
    }
}

/// The largest distance a peak moves between consecutive frames, over frames 1 to `frames`,
/// each peak matched to the nearest of its stream's a frame earlier.
fn largest_peak_jump(params: &Params, frames: u32) -> f32 {
    let mut a = Animation::new(Template::default_cape(2000), params.clone()).unwrap();
    let mut before = a.live_peaks().to_vec();
    let mut worst = 0.0f32;
    for _ in 0..frames {
        a.step();
        for p in a.live_peaks() {
            // A peak born this frame has no past.
            if p.travel < 0.05 {
                continue;
            }
            let nearest = before
                .iter()
                .filter(|q| q.emitter == p.emitter)
                .map(|q| q.pos.distance(p.pos))
                .fold(f32::INFINITY, f32::min);
            worst = worst.max(nearest);
        }
        before = a.live_peaks().to_vec();
    }
    worst
}

#[test]
fn a_jump_of_direction_origin_or_speed_never_moves_a_crest_already_born() {
    let mut params = lone_stream();
    params.emitters[0].spacing = 0.3;
    params.tracks = vec![
        track(
            "emitters[0].direction",
            vec![
                key(0, &[0.0, -1.0], Ease::Constant),
                key(60, &[1.0, -1.0], Ease::Constant),
            ],
        ),
        track(
            "emitters[0].origin",
            vec![
                key(0, &[0.65, 1.25], Ease::Constant),
                key(90, &[0.3, 1.25], Ease::Constant),
            ],
        ),
        track(
            "emitters[0].speed",
            vec![
                key(0, &[0.004], Ease::Constant),
                key(120, &[0.01], Ease::Constant),
            ],
        ),
    ];
    let jump = largest_peak_jump(&params, 200);
    // At most a frame's travel at the faster speed.
    assert!(jump <= 0.0101, "a crest moved {jump} m in a frame");
}

#[test]
fn a_stream_keyed_to_a_stop_stands_still_and_starts_again() {
    let mut params = lone_stream();
    params.tracks = vec![track(
        "emitters[0].speed",
        vec![
            key(0, &[0.005], Ease::Smooth),
            key(40, &[0.0], Ease::Constant),
            key(80, &[0.0], Ease::Smooth),
            key(120, &[0.005], Ease::Smooth),
        ],
    )];
    let mut a = Animation::new(Template::default_cape(2000), params).unwrap();
    a.seek(45);
    let still = a.live_peaks().to_vec();
    a.seek(75);
    assert_eq!(a.live_peaks(), &still[..], "the stopped stream moved");
    a.seek(130);
    let moving = a.live_peaks().to_vec();
    a.step();
    let travelled = a.live_peaks()[0].travel - moving[0].travel;
    assert!(
        (travelled - 0.005).abs() < 1e-4,
        "{travelled} m in a frame at 0.005"
    );
}

#[test]
fn a_keyed_spacing_sets_how_far_apart_the_peaks_are_born() {
    let mut params = lone_stream();
    params.emitters[0].speed = 0.01;
    params.tracks = vec![track(
        "emitters[0].spacing",
        vec![
            key(0, &[0.2], Ease::Constant),
            key(100, &[0.4], Ease::Constant),
        ],
    )];
    let gaps = |frame: u32| {
        let mut a = Animation::new(Template::default_cape(2000), params.clone()).unwrap();
        a.seek(frame);
        let p = a.live_peaks();
        // Consecutive peaks, oldest first: the gap between their travels.
        p.windows(2)
            .map(|w| w[0].travel - w[1].travel)
            .collect::<Vec<_>>()
    };
    for gap in gaps(90) {
        assert!((gap - 0.2).abs() < 1e-3, "{gap} before the key");
    }
    let after = gaps(260);
    assert!(after.len() >= 2);
    for gap in &after[after.len() - 2..] {
        assert!((gap - 0.4).abs() < 1e-3, "{gap} after the key");
    }
}

#[test]
fn each_rule_of_a_track_names_the_field_that_breaks_it() {
    let cases: Vec<(Vec<Track>, u32, &str, &str)> = vec![
        (
            vec![track("ridge", vec![key(0, &[1.0], Ease::Linear)])],
            0,
            "tracks[0].field",
            "not a field that can be keyed",
        ),
        (
            vec![track(
                "emitters[2].speed",
                vec![key(0, &[0.01], Ease::Linear)],
            )],
            0,
            "tracks[0].field",
            "emitter 2",
        ),
        (
            vec![track(
                "emitters[01].speed",
                vec![key(0, &[0.01], Ease::Linear)],
            )],
            0,
            "tracks[0].field",
            "not a field",
        ),
        (
            vec![
                track("fill", vec![key(0, &[0.1], Ease::Linear)]),
                track("fill", vec![key(5, &[0.2], Ease::Linear)]),
            ],
            0,
            "tracks[1].field",
            "two tracks",
        ),
        (vec![track("fill", vec![])], 0, "tracks[0].keys", "0 keys"),
        (
            vec![track(
                "fill",
                vec![key(5, &[0.1], Ease::Linear), key(5, &[0.2], Ease::Linear)],
            )],
            0,
            "tracks[0].keys[1].frame",
            "increasing",
        ),
        (
            vec![track("fill", vec![key(20001, &[0.1], Ease::Linear)])],
            0,
            "tracks[0].keys[0].frame",
            "past",
        ),
        (
            vec![track("fill", vec![key(300, &[0.1], Ease::Linear)])],
            240,
            "tracks[0].keys[0].frame",
            "loop",
        ),
        (
            vec![track("fill", vec![key(0, &[0.1, 0.2], Ease::Linear)])],
            0,
            "tracks[0].keys[0].value",
            "takes 1",
        ),
        (
            vec![track("fill", vec![key(0, &[1.5], Ease::Linear)])],
            0,
            "tracks[0].keys[0].value",
            "outside",
        ),
        (
            vec![track("fill", vec![key(0, &[f32::NAN], Ease::Linear)])],
            0,
            "tracks[0].keys[0].value",
            "finite",
        ),
        (
            vec![track(
                "emitters[0].height",
                vec![key(0, &[0.05, 0.01], Ease::Linear)],
            )],
            0,
            "tracks[0].keys[0].value",
            "minimum is larger",
        ),
        (
            vec![track(
                "emitters[0].direction",
                vec![key(0, &[0.0, 0.0], Ease::Linear)],
            )],
            0,
            "tracks[0].keys[0].value",
            "must not be zero",
        ),
        (
            vec![track(
                "emitters[1].spacing",
                vec![key(0, &[0.001], Ease::Linear)],
            )],
            0,
            "tracks[0].keys[0].value",
            "emitters[1].spacing",
        ),
    ];
    for (tracks, loop_frames, field, words) in cases {
        let params = Params {
            tracks,
            loop_frames,
            ..Params::default()
        };
        let e = params.validate().unwrap_err();
        assert_eq!(e.field(), Some(field), "{e}");
        let text = e.to_string();
        assert!(text.starts_with(&format!("{field}: ")), "{text}");
        assert!(text.contains(words), "{text} (expected {words:?})");
    }
}

#[test]
fn tracks_read_from_json_and_a_bad_one_is_refused_by_name() {
    let json = r#"{"tracks":[{"field":"fill","keys":[{"frame":0,"value":[0.2]},{"frame":50,"value":[0.9],"ease":"constant"}]}]}"#;
    let params = Params::from_json(json).unwrap();
    assert_eq!(
        params.tracks[0].keys[0].ease,
        Ease::Smooth,
        "the default ease"
    );
    assert_eq!(Params::from_json(&params.to_json()).unwrap(), params);
    let bad = r#"{"tracks":[{"field":"fill","keys":[{"frame":-1,"value":[0.2]}]}]}"#;
    let e = Params::from_json(bad).unwrap_err();
    assert_eq!(e.field(), Some("tracks[0].keys[0].frame"), "{e}");
    let bad = r#"{"tracks":[{"field":"fill","keys":[{"frame":1,"value":[0.2],"ease":"bouncy"}]}]}"#;
    let e = Params::from_json(bad).unwrap_err();
    assert_eq!(e.field(), Some("tracks[0].keys[0].ease"), "{e}");
}

#[test]
fn the_peak_budget_counts_the_keys_that_crowd_a_stream() {
    // A spacing keyed down to its minimum on eight emitters keeps far more peaks alive than the
    // cap allows: refused up front, not a slow frame.
    let mut params = Params::default();
    let wide = EmitterParams {
        weight: [1.5, 1.5],
        ..params.emitters[0].clone()
    };
    params.emitters = vec![wide; 8];
    let template = Template::default_cape(2000);
    assert!(Animation::new(template.clone(), params.clone()).is_ok());
    params.tracks = (0..8)
        .map(|i| {
            track(
                &format!("emitters[{i}].spacing"),
                vec![
                    key(0, &[0.32], Ease::Linear),
                    key(100, &[0.02], Ease::Linear),
                ],
            )
        })
        .collect();
    assert!(params.validate().is_ok());
    let e = Animation::new(template, params).err().unwrap();
    assert!(e.to_string().contains("peaks would be alive"), "{e}");
}

#[test]
fn smooth_keys_keep_the_pop_measure_of_the_fastest_wind_they_reach() {
    let params = Params {
        tracks: vec![
            track(
                "emitters[0].speed",
                vec![
                    key(100, &[0.006], Ease::Smooth),
                    key(250, &[0.012], Ease::Smooth),
                    key(400, &[0.006], Ease::Smooth),
                ],
            ),
            track(
                "emitters[1].direction",
                vec![
                    key(150, &[0.0, -1.0], Ease::Smooth),
                    key(350, &[0.6, -1.0], Ease::Smooth),
                ],
            ),
            track(
                "gustStrength",
                vec![
                    key(100, &[0.3], Ease::Smooth),
                    key(300, &[0.7], Ease::Smooth),
                ],
            ),
            track(
                "fill",
                vec![
                    key(100, &[0.0], Ease::Smooth),
                    key(300, &[0.7], Ease::Smooth),
                ],
            ),
        ],
        ..Params::default()
    };
    let target = 1.5 * std::f32::consts::TAU * 0.012 / 0.32;
    let pop = common::pop(&params, 2500, 600);
    println!(
        "pop ratio with smooth keys: {:.3} (target ≤ {target:.3})",
        pop.ratio
    );
    assert!(pop.ratio <= target, "{} at frame {}", pop.ratio, pop.frame);
}

#[test]
fn a_change_of_parameters_gives_the_frames_of_a_fresh_animation_with_them() {
    let template = Template::default_cape(2000);
    let mut a = Animation::new(template.clone(), keyed_scene(0)).unwrap();
    a.seek(75);
    // One change that leaves the streams' tables as they were, one that rebuilds one of them.
    let mut unrelated = keyed_scene(0);
    unrelated.pin_radius = 0.25;
    unrelated.emitters[1].ridge = 2.0;
    let mut retimed = unrelated.clone();
    retimed.tracks[0].keys[1].value = vec![0.02];
    for params in [unrelated, retimed] {
        a.set_params(params.clone()).unwrap();
        let mut fresh = Animation::new(template.clone(), params).unwrap();
        fresh.seek(75);
        assert_eq!(a.positions(), fresh.positions());
        a.step();
        fresh.step();
        assert_eq!(a.positions(), fresh.positions());
        a.seek(75);
    }
}

#[test]
fn a_still_wind_keeps_its_one_peak_at_its_keyed_origin() {
    let mut params = lone_stream();
    params.emitters[0].speed = 0.0;
    let still = |params: &Params, frame: u32| {
        let mut a = Animation::new(Template::default_cape(2000), params.clone()).unwrap();
        a.seek(frame);
        a.live_peaks().to_vec()
    };
    let unkeyed = still(&params, 50);
    assert_eq!(unkeyed.len(), 1);
    params.tracks = vec![track(
        "emitters[0].origin",
        vec![
            key(0, &[0.65, 0.6], Ease::Linear),
            key(100, &[0.3, 0.6], Ease::Linear),
        ],
    )];
    let keyed = still(&params, 50);
    assert_eq!(
        keyed.len(),
        1,
        "a still wind keeps one peak when its origin is keyed"
    );
    assert!(
        (keyed[0].pos - glam::Vec2::new(0.475, 0.6)).length() < 1e-5,
        "{}",
        keyed[0].pos
    );
}
