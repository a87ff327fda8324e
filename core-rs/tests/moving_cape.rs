//! The cape on a moving character (docs/model.md §21): the default cape on the mannequin playing
//! its built-in walk. The cape rides the skeleton (its pinned band with the chest), stays outside
//! the posed body on every frame, its motion's wind speeds every stream up and lifts the cape,
//! the pop and seam measures hold as on the standing cape, and a loop of the clip closes bit for
//! bit. These print their figures (BENCHMARKS.md §5 records them).

mod common;

use billow_core::body::{capsules_distance, BODY};
use billow_core::presets::presets;
use billow_core::skeleton::mannequin::{CHEST, WALK, WALK_CYCLE};
use billow_core::{Animation, Params, Template};
use glam::Vec3;

fn walking(params: &Params) -> Params {
    Params {
        clip: WALK.into(),
        ..params.clone()
    }
}

/// Frames of one walk cycle at the scene's frame rate.
fn cycle_frames(params: &Params) -> u32 {
    (WALK_CYCLE * params.frame_rate).round() as u32
}

#[test]
fn no_cape_vertex_is_inside_the_posed_body_over_the_clip() {
    for (name, params) in presets() {
        let params = walking(&params);
        let mut a = Animation::new(Template::default_cape(3000), params.clone()).unwrap();
        let (mut inside, mut closest) = (0, f32::MAX);
        // Four cycles, with the lift and the wind's speed-up at their strongest on some frame.
        for _ in 0..4 * cycle_frames(&params) {
            let body = a
                .motion()
                .expect("the walk plays")
                .posed_capsules()
                .to_vec();
            for p in a.positions().chunks_exact(3) {
                let d = capsules_distance(&body, Vec3::from_slice(p));
                closest = closest.min(d);
                inside += (d < 0.0) as usize;
            }
            a.step();
        }
        println!("walking, inside the posed body {name:>14}: {inside} vertex-frames, closest {closest:.4} m");
        assert_eq!(inside, 0, "{name}");
        assert!(closest > 0.0, "{name}: {closest}");
    }
}

#[test]
fn the_pinned_band_follows_the_chest_within_a_millimetre() {
    let params = walking(&Params::default());
    let template = Template::default_cape(3000);
    let rest = template.positions().to_vec();
    let pinned = template.pinned().to_vec();
    assert!(pinned.iter().any(|&p| p));
    let mut a = Animation::new(template, params.clone()).unwrap();
    let mut worst = 0.0f32;
    let mut moved = 0.0f32;
    for _ in 0..cycle_frames(&params) {
        let chest = a.motion().unwrap().pose().skinning()[CHEST];
        for (v, _) in pinned.iter().enumerate().filter(|(_, &p)| p) {
            let y = Vec3::from_slice(&a.positions()[3 * v..3 * v + 3]);
            worst = worst.max(y.distance(chest.transform_point3(rest[v])));
            moved = moved.max(y.distance(rest[v]));
        }
        a.step();
    }
    println!("pinned band: within {worst:.2e} m of the chest, moved up to {moved:.3} m");
    assert!(worst <= 1e-3, "{worst}");
    // The chest turns and bobs: the band does move.
    assert!(moved > 0.01, "{moved}");
}

#[test]
fn a_loop_of_the_clip_closes_bit_for_bit_and_a_seek_equals_stepping() {
    for (name, params) in presets() {
        let frames = 2 * cycle_frames(&params);
        let params = Params {
            loop_frames: frames,
            ..walking(&params)
        };
        let mut a = Animation::new(Template::default_cape(1500), params).unwrap();
        let start = a.positions().to_vec();
        let mut stepped = a.clone();
        a.seek(frames);
        assert_eq!(
            a.positions(),
            &start[..],
            "{name}: frame T differs from frame 0"
        );
        for _ in 0..frames + 7 {
            stepped.step();
        }
        a.seek(frames + 7);
        assert_eq!(
            a.positions(),
            stepped.positions(),
            "{name}: stepped vs seek"
        );
        a.seek(7);
        assert_eq!(
            a.positions(),
            stepped.positions(),
            "{name}: frame T + 7 vs 7"
        );
    }
}

#[test]
fn links_reproduce_the_moving_cape_bit_for_bit() {
    let params = walking(&Params::default());
    let hash = |p: &Params| {
        Animation::new(Template::default_cape(1500), p.clone())
            .unwrap()
            .frame_hash(40)
    };
    let read = Params::from_json(&params.to_json()).unwrap();
    assert_eq!(read, params);
    assert_eq!(hash(&read), hash(&params));
    // The clip is in the JSON; the standing scene's is empty.
    assert!(params.to_json().contains("\"clip\":\"Walk\""));
    assert!(Params::default().to_json().contains("\"clip\":\"\""));
}

#[test]
fn standing_still_is_the_scene_without_a_clip_to_the_bit() {
    // A clip of no motion response rides the skeleton; no clip at all is the standing scene,
    // whose figures the other tests fix. Both must differ, and the standing one stays as it was.
    let standing = Params::default();
    let mut a = Animation::new(Template::default_cape(1500), standing.clone()).unwrap();
    let mut b = Animation::new(Template::default_cape(1500), walking(&standing)).unwrap();
    assert!(a.motion().is_none() && b.motion().is_some());
    a.seek(17);
    b.seek(17);
    assert_ne!(a.positions(), b.positions());
}

#[test]
fn the_motion_speeds_every_stream_up_and_lifts_the_cape() {
    let base = Params {
        gust_strength: 0.0,
        wander: 0.0,
        ..walking(&Params::default())
    };
    let still = Params {
        motion_response: 0.0,
        ..base.clone()
    };
    let at = |p: &Params, frame: u32| {
        let mut a = Animation::new(Template::default_cape(1500), p.clone()).unwrap();
        a.seek(frame);
        a
    };
    // With no response the peaks are the standing scene's: the motion adds no wind.
    let standing = at(
        &Params {
            clip: String::new(),
            ..still.clone()
        },
        90,
    );
    let calm = at(&still, 90);
    assert_eq!(standing.live_peaks(), calm.live_peaks());
    assert_eq!(calm.motion().unwrap().lift(), 0.0);
    // With it, every stream is carried E(w) further: over the second from frame 60 to 90 (wind
    // time is the frame plus the 240-frame pre-roll).
    let moving = at(&base, 90);
    let wind = moving.motion().unwrap().wind();
    let (e60, e90) = (wind.travel(60 + 240), wind.travel(90 + 240));
    let per_second = e90 - e60;
    // The walk travels 1.3 m/s (and the chest sways about that): at the default response the
    // streams are carried about a quarter of that further a second.
    println!(
        "walk: the motion carries every stream {per_second:.3} m a second; lift {:.3}",
        moving.motion().unwrap().lift()
    );
    assert!((per_second - 0.25 * 1.3).abs() < 0.05, "{per_second}");
    let first = |x: &Animation| {
        x.live_peaks()
            .iter()
            .filter(|q| q.emitter == 0)
            .map(|q| q.pos)
            .collect::<Vec<_>>()
    };
    assert_ne!(first(&moving), first(&calm));
    // The lift: the fill the walk adds, and the hem swung further from the body than without.
    let lift = moving.motion().unwrap().lift();
    assert!((lift - 0.6 * 0.25 * 1.3).abs() < 0.05, "{lift}");
}

#[test]
fn an_unknown_clip_names_the_field_and_leaves_the_scene_as_it_was() {
    let mut a = Animation::new(Template::default_cape(1500), walking(&Params::default())).unwrap();
    a.seek(12);
    let before = a.positions().to_vec();
    let error = a
        .set_params(Params {
            clip: "Run".into(),
            ..a.params().clone()
        })
        .unwrap_err();
    let text = error.to_string();
    assert!(text.starts_with("clip: no clip named \"Run\""), "{text}");
    assert!(text.contains("Walk"), "{text}");
    assert_eq!(a.positions(), &before[..]);
    assert_eq!(a.params().clip, WALK);
    // A cape on no body has no skeleton to play a clip on.
    let t = Template::default_cape(1500);
    let free = Animation::with_body(t, billow_core::Body::None, walking(&Params::default()));
    assert!(free.unwrap_err().to_string().starts_with("clip: "));
    // The mannequin's standing body is still what BODY says.
    assert_eq!(a.rig().unwrap().capsules(), BODY);
}

#[test]
fn pop_and_seam_measures_hold_on_the_moving_cape() {
    for (name, params) in presets() {
        let params = walking(&params);
        // The streams run faster while the character walks: the target is the standing one's
        // rule (1.5 × 2π speed / spacing) at the fastest speed the motion gives a stream.
        let a = Animation::new(Template::default_cape(1500), params.clone()).unwrap();
        let wind = a.motion().unwrap().wind().clone();
        let fastest = (0..600)
            .map(|w| wind.travel(w + 1) - wind.travel(w))
            .fold(0.0f64, f64::max) as f32;
        let target = params
            .emitters
            .iter()
            .map(|e| 1.5 * std::f32::consts::TAU * (e.speed + fastest) / e.spacing)
            .fold(0.0, f32::max);
        let pop = common::pop(&params, 2500, 600);
        let coarse = common::seam_slope(&params, 2500, 120);
        let fine = common::seam_slope(&params, 10000, 120);
        println!(
            "walking {name:>14}: pop ratio {:.3} (target ≤ {target:.3}), seam ratio {:.3} \
             ({coarse:.3} → {fine:.3})",
            pop.ratio,
            fine / coarse
        );
        assert!(pop.ratio <= target, "{name}: pop {} > {target}", pop.ratio);
        assert!(fine / coarse <= 1.2, "{name}: seam ratio {}", fine / coarse);
    }
}

#[test]
fn the_mannequin_clip_check_knows_the_built_in_clips() {
    use billow_core::motion::check_mannequin_clip;
    use billow_core::skeleton::mannequin::{clips, CLIP_NAMES};
    let names: Vec<&str> = clips().iter().map(|c| c.name).collect();
    assert_eq!(names, CLIP_NAMES);
    assert!(check_mannequin_clip(&Params::default()).is_ok());
    assert!(check_mannequin_clip(&walking(&Params::default())).is_ok());
    let run = Params {
        clip: "Run".into(),
        ..Params::default()
    };
    let e = check_mannequin_clip(&run).unwrap_err();
    assert_eq!(e.field(), Some("clip"));
    assert!(e.to_string().contains("(it has: Walk)"), "{e}");
}
