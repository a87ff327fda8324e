//! The oracle `paper_displacement` against a second, independent evaluation of docs/model.md's
//! formulas, written here in f64 with its own forms (absolute τ, x by the square root).

mod common;

use billow_core::{paper_displacement, Peak};
use common::{random_peaks, TestRng};
use glam::Vec2;

fn f(a: f64, b: f64, c: f64) -> f64 {
    if c <= 0.0 {
        return a;
    }
    if c >= b {
        return 0.0;
    }
    a / 2.0 * (std::f64::consts::PI * c.min(b) / b).cos() + a / 2.0
}

struct Decision {
    value: f64,
    /// Relative gap between the best and second-best choice, of cell and of fan: where it is
    /// tiny, f32 and f64 may choose differently and the comparison is meaningless.
    cell_gap: f64,
    fan_gap: f64,
}

fn independent(peaks: &[Peak], p: [f64; 2]) -> Decision {
    let s: Vec<[f64; 2]> = peaks
        .iter()
        .map(|q| [q.pos.x as f64, q.pos.y as f64])
        .collect();
    let w: Vec<f64> = peaks.iter().map(|q| q.weight as f64).collect();
    let h: Vec<f64> = peaks.iter().map(|q| q.height as f64).collect();
    let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
    let sub = |a: [f64; 2], b: [f64; 2]| [a[0] - b[0], a[1] - b[1]];
    let pw: Vec<f64> = (0..s.len())
        .map(|k| dot(sub(p, s[k]), sub(p, s[k])) - w[k] * w[k])
        .collect();
    let mut order: Vec<usize> = (0..s.len()).collect();
    order.sort_by(|&a, &b| pw[a].partial_cmp(&pw[b]).unwrap());
    let i = order[0];
    let cell_gap = if s.len() > 1 {
        pw[order[1]] - pw[i]
    } else {
        f64::INFINITY
    };
    let d = sub(p, s[i]);
    let mut taus: Vec<(f64, usize)> = Vec::new();
    for j in 0..s.len() {
        if j == i {
            continue;
        }
        let a = sub(s[j], s[i]);
        if dot(a, d) > 0.0 {
            // docs/model.md's absolute form.
            let c = dot(s[j], s[j]) - dot(s[i], s[i]) - w[j] * w[j] + w[i] * w[i];
            taus.push(((c - 2.0 * dot(a, s[i])) / (2.0 * dot(a, d)), j));
        }
    }
    taus.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    let fan_gap = if taus.len() > 1 {
        (taus[1].0 - taus[0].0) / taus[0].0.abs().max(1e-9)
    } else {
        f64::INFINITY
    };
    let value = match taus.first() {
        None => f(h[i], w[i], dot(d, d).sqrt()),
        Some(&(_, j)) => {
            let a = sub(s[j], s[i]);
            let len = dot(a, a).sqrt();
            let cvec = [-a[1] / len, a[0] / len];
            let l = dot(cvec, d).abs();
            let x = (dot(d, d) - l * l).max(0.0).sqrt();
            let t = 0.5 + (w[i] * w[i] - w[j] * w[j]) / (2.0 * len * len);
            let b = [s[i][0] + t * a[0], s[i][1] + t * a[1]];
            let big_d = dot(sub(b, s[i]), sub(b, s[i])).sqrt();
            let hb = -(h[i] + h[j]) / 2.0;
            let wb = (w[i] + w[j]) / 2.0;
            let ut = f(h[i], w[i], l);
            let ub = f(hb, wb, l);
            ub + f(ut - ub, big_d, x)
        }
    };
    Decision {
        value,
        cell_gap,
        fan_gap,
    }
}

#[test]
fn oracle_matches_an_independent_f64_evaluation() {
    let mut rng = TestRng(0x5eed_0001);
    let mut compared = 0;
    for config in 0..200 {
        let peaks = random_peaks(&mut rng, 1 + config % 40);
        for _ in 0..200 {
            let p = [rng.range(0.0, 1.3), rng.range(0.0, 1.1)];
            let want = independent(&peaks, p);
            if want.cell_gap < 1e-4 || want.fan_gap < 1e-3 {
                continue;
            }
            let got = paper_displacement(&peaks, Vec2::new(p[0] as f32, p[1] as f32)) as f64;
            // 2e-6 m: f32 rounding of coordinates around 1 m, times the profile's slope.
            assert!(
                (got - want.value).abs() < 2e-6,
                "config {config} at {p:?}: oracle {got}, independent {}",
                want.value
            );
            compared += 1;
        }
    }
    // The gaps exclude only points within rounding of a boundary or a seam.
    assert!(compared > 35_000, "only {compared} points compared");
}

#[test]
fn peak_height_at_the_peak_and_valley_height_at_the_valley() {
    let peaks = [
        Peak {
            pos: Vec2::new(0.3, 0.5),
            height: 0.06,
            weight: 0.3,
        },
        Peak {
            pos: Vec2::new(0.8, 0.5),
            height: 0.04,
            weight: 0.2,
        },
    ];
    assert_eq!(paper_displacement(&peaks, peaks[0].pos), 0.06);
    assert_eq!(paper_displacement(&peaks, peaks[1].pos), 0.04);
    // Valley: t = 1/2 + (0.09 − 0.04)/(2·0.25) = 0.6, so at u = 0.6, height −0.05.
    let v = paper_displacement(&peaks, Vec2::new(0.6, 0.5));
    assert!((v + 0.05).abs() < 1e-6, "valley offset {v}");
}

#[test]
fn no_peaks_no_offset() {
    assert_eq!(paper_displacement(&[], Vec2::new(0.5, 0.5)), 0.0);
}
