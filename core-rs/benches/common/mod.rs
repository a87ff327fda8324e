//! The bench scenes, shared by `benches/frame.rs` and `examples/frame_loop.rs` (which includes
//! this file by path), so that a profile of the example is a profile of the benchmark.

use billow_core::keys::{Ease, Key, Track};
use billow_core::{EmitterParams, Params};

// Not every bench (nor the example) times pairs.
#[allow(dead_code)]
pub mod paired;

/// A scene whose emitters keep about `peaks` peaks on the default cape: streams falling from
/// above the neckline, evenly spread across the pattern.
pub fn scene(peaks: usize) -> Params {
    let count = match peaks {
        0..=24 => 2,
        25..=96 => 4,
        _ => 8,
    };
    let per_stream = peaks as f32 / count as f32;
    // A stream crosses about 1.3 m of pattern and margin while it lives.
    let spacing = 1.3 / per_stream;
    let emitters = (0..count)
        .map(|k| EmitterParams {
            origin: [(k as f32 + 0.5) * 1.3 / count as f32, 1.15],
            direction: [0.0, -1.0],
            speed: 0.006,
            spacing,
            height: [0.03, 0.06],
            weight: [0.8 * spacing, 1.2 * spacing],
            jitter: 0.3 * spacing,
            ridge: 1.0,
        })
        .collect();
    Params {
        emitters,
        ..Params::default()
    }
}

/// The same scene with smoothing in time off: the profile's own cost (the benches' "unsmoothed"
/// rows).
pub fn unsmoothed(peaks: usize) -> Params {
    Params {
        time_smoothing: 0.0,
        ..scene(peaks)
    }
}

/// The same scene with every field of its streams keyed (speed, spacing, direction, origin,
/// height and weight of each emitter; the gust strength, wander and flutter) over `span` frames,
/// smoothly, each a key every 100 frames that swings its field either side of the scene's value.
#[allow(dead_code)]
pub fn keyed(peaks: usize, span: u32) -> Params {
    let mut params = scene(peaks);
    let swing = |frame: u32| {
        if (frame / 100).is_multiple_of(2) {
            1.0
        } else {
            -1.0
        }
    };
    let track = |field: String, value: &dyn Fn(f32) -> Vec<f32>| Track {
        field,
        keys: (0..=span / 100)
            .map(|k| Key {
                frame: k * 100,
                value: value(swing(k * 100)),
                ease: Ease::Smooth,
            })
            .collect(),
    };
    let mut tracks = Vec::new();
    for (i, e) in params.emitters.iter().enumerate() {
        let e = e.clone();
        let name = |f: &str| format!("emitters[{i}].{f}");
        tracks.push(track(name("speed"), &|s| vec![e.speed * (1.0 + 0.3 * s)]));
        tracks.push(track(name("spacing"), &|s| {
            vec![e.spacing * (1.0 + 0.1 * s)]
        }));
        tracks.push(track(name("direction"), &|s| vec![0.3 * s, -1.0]));
        tracks.push(track(name("origin"), &|s| {
            vec![e.origin[0] + 0.05 * s, e.origin[1]]
        }));
        tracks.push(track(name("height"), &|s| {
            e.height.iter().map(|h| h * (1.0 + 0.2 * s)).collect()
        }));
        tracks.push(track(name("weight"), &|s| {
            e.weight.iter().map(|w| w * (1.0 - 0.1 * s)).collect()
        }));
    }
    tracks.push(track("gustStrength".into(), &|s| vec![0.3 + 0.2 * s]));
    tracks.push(track("wander".into(), &|s| vec![6.0 + 4.0 * s]));
    tracks.push(track("flutter".into(), &|s| vec![0.1 + 0.05 * s]));
    params.tracks = tracks;
    params
}
