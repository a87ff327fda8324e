//! Fill (docs/model.md §17): the wind swings the cape's free part away from the body, from zero at
//! the pins; the cape never enters the body, seams and pops stay as they are, seeking and loops
//! stay exact. The measures are those of tests/metrics.rs, taken on the positions (the fill moves
//! the cape, not its offsets along the normals).

#![allow(clippy::field_reassign_with_default)]

mod common;

use billow_core::body::body_distance;
use billow_core::presets::presets;
use billow_core::{Animation, Params, Template};
use glam::Vec3;

fn filled(params: &Params, fill: f32) -> Params {
    Params {
        fill,
        ..params.clone()
    }
}

fn points(a: &Animation) -> Vec<Vec3> {
    a.positions()
        .chunks_exact(3)
        .map(Vec3::from_slice)
        .collect()
}

#[test]
fn fill_swings_the_hem_away_from_the_body_and_leaves_the_pins() {
    let t = Template::default_cape(3000);
    let pinned: Vec<usize> = (0..t.vertex_count()).filter(|&v| t.pinned()[v]).collect();
    let lowest = t
        .positions()
        .iter()
        .map(|p| p.y)
        .fold(f32::INFINITY, f32::min);
    let hem: Vec<usize> = (0..t.vertex_count())
        .filter(|&v| t.positions()[v].y < lowest + 0.05)
        .collect();
    let steady = Params {
        gust_strength: 0.0,
        ..Params::default()
    };
    let mean_clearance = |fill: f32| {
        let a = Animation::new(t.clone(), filled(&steady, fill)).unwrap();
        let p = points(&a);
        for &v in &pinned {
            assert_eq!(
                p[v],
                t.positions()[v],
                "fill {fill}: pinned vertex {v} moved"
            );
        }
        hem.iter().map(|&v| body_distance(p[v])).sum::<f32>() / hem.len() as f32
    };
    let (hanging, half, full) = (
        mean_clearance(0.0),
        mean_clearance(0.5),
        mean_clearance(1.0),
    );
    println!(
        "hem's mean distance from the body: fill 0 {hanging:.3} m, 0.5 {half:.3} m, 1 {full:.3} m"
    );
    assert!(
        half > hanging + 0.05,
        "fill 0.5: {half} m against {hanging} m"
    );
    assert!(full > half + 0.05, "fill 1: {full} m against {half} m");
}

#[test]
fn no_vertex_inside_the_body_at_the_fullest_fill_on_any_preset() {
    for (name, params) in presets() {
        let params = Params {
            fill: 1.0,
            gust_strength: 0.9,
            ..params
        };
        let mut a = Animation::new(Template::default_cape(3000), params).unwrap();
        let (mut inside, mut closest) = (0, f32::MAX);
        for _ in 0..600 {
            for p in points(&a) {
                let d = body_distance(p);
                closest = closest.min(d);
                inside += (d < 0.0) as usize;
            }
            a.step();
        }
        println!(
            "fill 1, gusts 0.9, {name:>14}: {inside} vertex-frames inside, closest {closest:.4} m"
        );
        assert_eq!(inside, 0, "{name}");
    }
}

/// The largest |ΔY_a − ΔY_b| / |p_a − p_b| over the mesh edges and 240 frames, ΔY the move from rest.
fn position_seam_slope(params: &Params, vertices: usize) -> f32 {
    let t = Template::default_cape(vertices);
    let edges = common::edges_with_inverse_length(&t);
    let rest = t.positions().to_vec();
    let mut a = Animation::new(t, params.clone()).unwrap();
    let mut worst = 0.0f32;
    for _ in 0..240 {
        let p = points(&a);
        for &(i, j, inv) in &edges {
            let step = (p[i] - rest[i]) - (p[j] - rest[j]);
            worst = worst.max(step.length() * inv);
        }
        a.step();
    }
    worst
}

/// max |Y(t+1) − 2Y(t) + Y(t−1)| / max |Y(t+1) − Y(t)| over every vertex and 600 frames.
fn position_pop(params: &Params) -> f32 {
    let mut a = Animation::new(Template::default_cape(2500), params.clone()).unwrap();
    let mut prev2 = points(&a);
    a.step();
    let mut prev = points(&a);
    let (mut first, mut second) = (0.0f32, 0.0f32);
    for _ in 2..600 {
        a.step();
        let cur = points(&a);
        for v in 0..cur.len() {
            first = first.max((cur[v] - prev[v]).length());
            second = second.max((cur[v] - 2.0 * prev[v] + prev2[v]).length());
        }
        prev2 = std::mem::replace(&mut prev, cur);
    }
    second / first
}

#[test]
fn the_fullest_fill_keeps_the_seam_and_pop_measures() {
    // The strongest gusts: the wind runs up to 1.9 times its speed, so a travelling sinusoid's
    // ratio is 1.9 times the steady one's.
    let gusty = Params {
        gust_strength: 0.9,
        ..Params::default()
    };
    let target = 1.5 * 1.9 * common::travel_ratio(&gusty);
    let measure = |fill: f32| {
        let params = filled(&gusty, fill);
        let seams = position_seam_slope(&params, 10000) / position_seam_slope(&params, 2500);
        let pop = position_pop(&params);
        println!("fill {fill}, gusts 0.9: seam ratio {seams:.3}, pop ratio {pop:.3} (target ≤ {target:.3})");
        (seams, pop)
    };
    let (hanging, full) = (measure(0.0), measure(1.0));
    assert!(full.0 <= 1.2, "fill 1: seam ratio {}", full.0);
    assert!(
        full.1 <= target,
        "fill 1: pop ratio {}, target {target}",
        full.1
    );
    // The swing itself adds no pop: it follows the gusts, slower than the waves.
    assert!(
        full.1 <= 1.1 * hanging.1,
        "fill 1: pop ratio {}, hanging {}",
        full.1,
        hanging.1
    );
}

#[test]
fn a_filled_cape_seeks_exactly_and_loops() {
    let params = Params {
        fill: 0.8,
        loop_frames: 150,
        ..Params::default()
    };
    let mut a = Animation::new(Template::default_cape(1500), params.clone()).unwrap();
    let start = a.positions().to_vec();
    for _ in 0..37 {
        a.step();
    }
    let stepped = a.positions().to_vec();
    a.seek(0);
    a.seek(37);
    assert_eq!(
        a.positions(),
        &stepped[..],
        "seeking to 37 differs from stepping there"
    );
    // A fresh animation measures the body from the swung places at frame 37's angle, the stepped
    // one last measured at an earlier angle: the same frame either way.
    let mut fresh = Animation::new(Template::default_cape(1500), params).unwrap();
    fresh.seek(37);
    assert_eq!(
        fresh.positions(),
        &stepped[..],
        "a fresh seek to 37 differs"
    );
    a.seek(150);
    assert_eq!(a.positions(), &start[..], "frame T differs from frame 0");
}
