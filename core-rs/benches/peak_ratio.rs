//! What going from 16 to 256 peaks costs a frame at 100k vertices, measured in pairs: each round
//! times a batch of frames of both scenes back to back (in alternating order), so that the
//! machine's drift between two separate measurements (criterion's, a minute apart) does not enter
//! the ratio. Prints, per profile, the median frame times and the median, 10th and 90th
//! percentile of the rounds' ratios.
//!
//! `cargo bench -p billow-core --bench peak_ratio` (`npm run bench` runs it after the frame
//! bench); `BENCHMARKS.md` records the table.

mod common;

use billow_core::{Animation, Params, Template};
use common::{scene, unsmoothed};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Rounds per profile, and frames of each scene per round (untimed, then timed).
const ROUNDS: usize = 40;
const WARM: usize = 5;
const BATCH: usize = 20;

/// A bench scene's parameters for a number of peaks.
type Scene = fn(usize) -> Params;

/// The time of `BATCH` steps, after `WARM` untimed ones: the first frames after the other
/// scene ran pay for its having taken the caches (a few milliseconds here), which a running
/// animation does not.
fn batch(animation: &mut Animation) -> Duration {
    for _ in 0..WARM {
        animation.step();
    }
    let start = Instant::now();
    for _ in 0..BATCH {
        animation.step();
        black_box(animation.positions());
    }
    start.elapsed()
}

/// The q-quantile of sorted values (nearest rank).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` runs two rounds, as a smoke test.
    let quick = !std::env::args().any(|a| a == "--bench");
    let rounds = if quick { 2 } else { ROUNDS };
    let template = Template::default_cape(100_000);
    println!(
        "16 -> 256 peaks at {} vertices, {rounds} rounds of {WARM} untimed and {BATCH} timed frames \
         of each scene",
        template.vertex_count()
    );
    println!("profile                          16p ms   256p ms   ratio: median   p10    p90");
    let profiles: [(&str, Scene); 2] = [
        ("smooth (default)", scene),
        ("smooth, no smoothing in time", unsmoothed),
    ];
    for (name, params) in profiles {
        let mut few = Animation::new(template.clone(), params(16)).unwrap();
        let mut many = Animation::new(template.clone(), params(256)).unwrap();
        for _ in 0..4 {
            batch(&mut few);
            batch(&mut many);
        }
        let (mut ratios, mut t16, mut t256) = (vec![], vec![], vec![]);
        for round in 0..rounds {
            let (a, b) = if round % 2 == 0 {
                let a = batch(&mut few);
                (a, batch(&mut many))
            } else {
                let b = batch(&mut many);
                (batch(&mut few), b)
            };
            let per_frame = |d: Duration| d.as_secs_f64() * 1e3 / BATCH as f64;
            t16.push(per_frame(a));
            t256.push(per_frame(b));
            ratios.push(b.as_secs_f64() / a.as_secs_f64());
        }
        for v in [&mut ratios, &mut t16, &mut t256] {
            v.sort_by(f64::total_cmp);
        }
        println!(
            "{name:<32} {:>6.3}   {:>7.3}          {:>5.3}  {:>5.3}  {:>5.3}",
            quantile(&t16, 0.5),
            quantile(&t256, 0.5),
            quantile(&ratios, 0.5),
            quantile(&ratios, 0.1),
            quantile(&ratios, 0.9),
        );
    }
}
