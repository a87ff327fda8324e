//! Steps a bench-like scene in a loop, for profilers: `frame_loop VERTICES PEAKS FRAMES`.
use billow_core::{Animation, EmitterParams, Params, Template};
use std::time::Instant;

fn scene(peaks: usize) -> Params {
    let count = match peaks {
        0..=24 => 2,
        25..=96 => 4,
        _ => 8,
    };
    let per_stream = peaks as f32 / count as f32;
    let spacing = 1.3 / per_stream;
    let emitters = (0..count)
        .map(|k| EmitterParams {
            origin: [(k as f32 + 0.5) * 1.3 / count as f32, 1.15],
            direction: [0.0, -1.0],
            step: 0.006,
            spacing,
            height: [0.03, 0.06],
            weight: [0.8 * spacing, 1.2 * spacing],
            jitter: 0.3 * spacing,
        })
        .collect();
    Params {
        emitters,
        ..Params::default()
    }
}

fn main() {
    let a: Vec<usize> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (v, p, f) = (a[0], a[1], a[2]);
    let mut anim = Animation::new(Template::default_cape(v), scene(p)).unwrap();
    anim.step();
    let t = Instant::now();
    for _ in 0..f {
        anim.step();
    }
    println!(
        "{} vertices {} peaks: {:.3} ms/frame",
        anim.template().vertex_count(),
        anim.peaks().len(),
        t.elapsed().as_secs_f64() * 1e3 / f as f64
    );
}
