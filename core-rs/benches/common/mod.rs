//! The bench scenes, shared by `benches/frame.rs` and `examples/frame_loop.rs` (which includes
//! this file by path), so that a profile of the example is a profile of the benchmark.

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
