//! Degenerate configurations of docs/model.md §3 give finite output and a valid partition.

mod common;

use billow_core::Rect;
use billow_core::{paper_displacement, Peak, PowerDiagram};
use glam::Vec2;

fn bounds() -> Rect {
    Rect {
        min: Vec2::ZERO,
        max: Vec2::new(1.3, 1.1),
    }
}

fn peak(x: f32, y: f32, h: f32, w: f32) -> Peak {
    Peak {
        pos: Vec2::new(x, y),
        height: h,
        weight: w,
    }
}

fn check(name: &str, peaks: &[Peak]) {
    let mut d = PowerDiagram::new();
    d.build(peaks, bounds());
    d.sanity_check().unwrap_or_else(|e| panic!("{name}: {e}"));
    let hmax = peaks.iter().map(|p| p.height.abs()).fold(0.0, f32::max);
    for gy in 0..=40 {
        for gx in 0..=40 {
            let p = Vec2::new(1.3 * gx as f32 / 40.0, 1.1 * gy as f32 / 40.0);
            let m = paper_displacement(peaks, p);
            assert!(m.is_finite(), "{name}: offset {m} at {p}");
            assert!(
                m.abs() <= hmax * (1.0 + 1e-5),
                "{name}: |{m}| above the largest height {hmax}"
            );
        }
    }
}

#[test]
fn coincident_peaks() {
    check(
        "coincident equal",
        &[peak(0.5, 0.5, 0.05, 0.2), peak(0.5, 0.5, 0.03, 0.2)],
    );
    check(
        "coincident heavier second",
        &[
            peak(0.5, 0.5, 0.05, 0.1),
            peak(0.5, 0.5, 0.03, 0.3),
            peak(0.9, 0.2, 0.04, 0.2),
        ],
    );
}

#[test]
fn collinear_peaks_make_strips() {
    let peaks: Vec<Peak> = (0..6)
        .map(|k| peak(0.65, 0.1 + 0.2 * k as f32, 0.05, 0.2))
        .collect();
    check("collinear", &peaks);
    let mut d = PowerDiagram::new();
    d.build(&peaks, bounds());
    // Strips: inner cells have exactly the two stream neighbours.
    for i in 1..5 {
        assert_eq!(d.neighbours(i), &[i as u32 - 1, i as u32 + 1]);
    }
}

#[test]
fn hidden_peak_and_peak_outside_its_cell() {
    // The light peak between two heavy ones has an empty cell.
    let peaks = [
        peak(0.3, 0.5, 0.05, 0.5),
        peak(0.5, 0.5, 0.05, 0.0),
        peak(0.7, 0.5, 0.05, 0.5),
    ];
    check("hidden", &peaks);
    let mut d = PowerDiagram::new();
    d.build(&peaks, bounds());
    assert!(d.cell(1).is_empty(), "the light peak should be hidden");
    // A heavy peak next to a light one: the light one's cell lies beyond it.
    let peaks = [peak(0.4, 0.5, 0.05, 0.6), peak(0.6, 0.5, 0.05, 0.1)];
    check("outside own cell", &peaks);
    let mut d = PowerDiagram::new();
    d.build(&peaks, bounds());
    assert!(!d.peak_inside_own_cell(1));
}

#[test]
fn zero_weights() {
    check(
        "all zero",
        &[
            peak(0.3, 0.3, 0.05, 0.0),
            peak(0.9, 0.8, -0.04, 0.0),
            peak(0.6, 0.5, 0.02, 0.0),
        ],
    );
    check(
        "one zero",
        &[peak(0.3, 0.3, 0.05, 0.3), peak(0.5, 0.35, 0.04, 0.0)],
    );
}

#[test]
fn huge_and_tiny_values() {
    check(
        "tiny",
        &[
            peak(0.5, 0.5, 1e-30, 1e-30),
            peak(0.5 + 1e-6, 0.5, 1e-30, 1e-20),
        ],
    );
    check(
        "huge weights",
        &[peak(0.2, 0.2, 0.05, 1e6), peak(1.0, 0.9, 0.05, 1e6 + 1.0)],
    );
    check(
        "far away",
        &[peak(1e6, -1e6, 0.05, 0.3), peak(0.5, 0.5, 0.05, 0.3)],
    );
    check(
        "huge height",
        &[peak(0.5, 0.5, 1e20, 0.3), peak(0.9, 0.5, -1e20, 0.3)],
    );
}

#[test]
fn non_finite_peaks_are_ignored() {
    let peaks = [
        peak(f32::NAN, 0.5, 0.05, 0.3),
        peak(0.5, 0.5, 0.05, f32::INFINITY),
        peak(0.6, 0.4, 0.03, 0.2),
    ];
    let m = paper_displacement(&peaks, Vec2::new(0.6, 0.4));
    assert_eq!(m, 0.03);
    let mut d = PowerDiagram::new();
    d.build(&peaks, bounds());
    d.sanity_check().unwrap();
}

#[test]
fn random_configurations_keep_the_invariants() {
    let mut rng = common::TestRng(42);
    let mut d = PowerDiagram::new();
    for count in 1..80 {
        let peaks = common::random_peaks(&mut rng, count);
        d.build(&peaks, bounds());
        d.sanity_check()
            .unwrap_or_else(|e| panic!("{count} peaks: {e}"));
    }
}
