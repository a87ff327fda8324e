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
use common::paired::{paired, quantile, sorted, BATCH, WARM};
use common::{scene, unsmoothed};

/// Rounds per profile.
const ROUNDS: usize = 40;

/// A bench scene's parameters for a number of peaks.
type Scene = fn(usize) -> Params;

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
        let pairs = paired(&mut few, &mut many, 4, rounds);
        let t16 = sorted(pairs.iter().map(|r| r.0));
        let t256 = sorted(pairs.iter().map(|r| r.1));
        let ratios = sorted(pairs.iter().map(|r| r.1 / r.0));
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
