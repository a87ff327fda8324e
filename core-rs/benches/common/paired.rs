//! Two animations timed in alternating pairs: each round times a batch of frames of both back to
//! back, in alternating order, so that the machine's drift between two separate measurements
//! does not enter their ratio (`peak_ratio` and `import`).

use billow_core::Animation;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Frames of each animation per batch: untimed, then timed.
pub const WARM: usize = 5;
pub const BATCH: usize = 20;

/// The time of `BATCH` steps, after `WARM` untimed ones: the first frames after the other
/// animation ran pay for its having taken the caches, which a running animation does not.
pub fn batch(animation: &mut Animation) -> Duration {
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

/// `warm` untimed batches of each, then `rounds` paired ones (`first` first in even rounds):
/// per round, the frame times of `first` and `second` (milliseconds).
pub fn paired(
    first: &mut Animation,
    second: &mut Animation,
    warm: usize,
    rounds: usize,
) -> Vec<(f64, f64)> {
    for _ in 0..warm {
        batch(first);
        batch(second);
    }
    let per_frame = |d: Duration| d.as_secs_f64() * 1e3 / BATCH as f64;
    (0..rounds)
        .map(|round| {
            let (a, b) = if round % 2 == 0 {
                let a = batch(first);
                (a, batch(second))
            } else {
                let b = batch(second);
                (batch(first), b)
            };
            (per_frame(a), per_frame(b))
        })
        .collect()
}

/// The values sorted (for [`quantile`]).
pub fn sorted(values: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.into_iter().collect();
    v.sort_by(f64::total_cmp);
    v
}

/// The q-quantile of sorted values (nearest rank).
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}
