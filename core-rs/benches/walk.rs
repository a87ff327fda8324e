//! A frame of the cape on a moving character beside a frame of the same cape standing: the
//! default cape at about 100k vertices on the mannequin under the 64-peak bench scene, once
//! standing and once playing the built-in walk (the pose, skinning every vertex, the posed
//! body's push-out, the motion's wind and lift, normals). Criterion times each; then the two are
//! timed in alternating pairs (as `peak_ratio` does), so that the machine's drift does not enter
//! their ratio, whose target is 1.5 (docs/model.md §21).
//!
//! `cargo bench -p billow-core --bench walk` (`-- --paired-only`: the pairs alone, as `npm run
//! bench` runs it); `BENCHMARKS.md` records the figures.

// The shared bench scenes; this bench uses one of them.
#[allow(dead_code)]
mod common;

use billow_core::skeleton::mannequin::WALK;
use billow_core::{Animation, Params, Template};
use common::paired::{paired, quantile, sorted};
use common::scene;
use criterion::{BenchmarkId, Criterion};
use std::time::Duration;

/// Paired rounds of the two frames.
const ROUNDS: usize = 30;

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` runs a smoke test.
    let quick = !std::env::args().any(|a| a == "--bench");
    let paired_only = std::env::args().any(|a| a == "--paired-only");
    let template = Template::default_cape(100_000);
    let n = template.vertex_count();
    let standing = scene(64);
    let walking = Params {
        clip: WALK.into(),
        ..standing.clone()
    };
    let mut still = Animation::new(template.clone(), standing).unwrap();
    let mut moving = Animation::new(template, walking).unwrap();

    if !quick && !paired_only {
        let mut c = Criterion::default()
            .sample_size(20)
            .measurement_time(Duration::from_secs(8))
            .configure_from_args();
        let mut group = c.benchmark_group("walk");
        group.bench_function(BenchmarkId::new("frame/standing", format!("{n}v")), |b| {
            b.iter(|| still.step())
        });
        group.bench_function(BenchmarkId::new("frame/walking", format!("{n}v")), |b| {
            b.iter(|| moving.step())
        });
        group.finish();
        c.final_summary();
    }

    let rounds = if quick { 2 } else { ROUNDS };
    let pairs = paired(&mut moving, &mut still, 2, rounds);
    let tw = sorted(pairs.iter().map(|r| r.0));
    let ts = sorted(pairs.iter().map(|r| r.1));
    let ratios = sorted(pairs.iter().map(|r| r.0 / r.1));
    println!(
        "walking / standing ({n} vertices), 64 peaks, {rounds} paired rounds: walking {:.3} ms, \
         standing {:.3} ms, ratio median {:.3} (p10 {:.3}, p90 {:.3})",
        quantile(&tw, 0.5),
        quantile(&ts, 0.5),
        quantile(&ratios, 0.5),
        quantile(&ratios, 0.1),
        quantile(&ratios, 0.9),
    );
}
