//! Where the pop ratio comes from: the measure of `tests/metrics.rs` on a scene, with the
//! vertex and frame of the largest second difference, and the same scene with one feature off at
//! a time, and with every feature off (gusts, wander, flutter, free edge, collision) and births
//! upwind of the cloth. `cargo run --release -p billow-core --example pop_probe [preset name]
//! [--inner] [--raw] [--trace]`; `--inner` adds the metrics' emitter in the middle of the pattern
//! (`tests/common`, included by path), `--raw` turns smoothing in time off in every variant (the
//! profile alone), `--trace` prints the worst vertex's offsets and nearby peaks around the worst
//! frame.

#[path = "../tests/common/mod.rs"]
mod common;

use billow_core::presets::presets;
use billow_core::{Animation, Params, Template};

const VERTICES: usize = 2500;
const FRAMES: u32 = 600;

/// (ratio, worst vertex, worst frame), the measure of `tests/metrics.rs`.
fn pop(params: &Params) -> (f32, usize, u32) {
    let p = common::pop(params, VERTICES, FRAMES);
    (p.ratio, p.vertex, p.frame)
}

fn trace(params: &Params, vertex: usize, center: u32) {
    let t = Template::default_cape(VERTICES);
    let uv = t.uvs()[vertex];
    println!("vertex {vertex} at {uv:?}");
    let mut a = Animation::new(t, params.clone()).unwrap();
    a.seek(center.saturating_sub(6));
    let mut last: Vec<f32> = Vec::new();
    for _ in 0..13 {
        let o = a.offsets()[vertex];
        last.push(o);
        let n = last.len();
        let d1 = if n > 1 {
            last[n - 1] - last[n - 2]
        } else {
            0.0
        };
        let d2 = if n > 2 {
            last[n - 1] - 2.0 * last[n - 2] + last[n - 3]
        } else {
            0.0
        };
        print!(
            "frame {:4} offset {o:+.5} Δ {d1:+.5} Δ² {d2:+.5} |",
            a.frame()
        );
        for (p, life) in a.peaks().iter().zip(a.life()) {
            if p.pos.distance(uv) < 0.4 {
                print!(
                    " ({:.3}, {:.3}) h {:.3} w {:.3} life {life:.2};",
                    p.pos.x, p.pos.y, p.height, p.weight
                );
            }
        }
        println!();
        a.step();
    }
}

/// The same scene with every peak drawn at its emitter's largest height and weight, unjittered.
fn equal_peaks(params: &Params) -> Params {
    let mut equal = params.clone();
    for e in &mut equal.emitters {
        e.height = [e.height[1]; 2];
        e.weight = [e.weight[1]; 2];
        e.jitter = 0.0;
    }
    equal
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args
        .iter()
        .find(|a| !a.starts_with("--"))
        .cloned()
        .unwrap_or("Default".into());
    let Some((_, mut base)) = presets().into_iter().find(|(n, _)| *n == name) else {
        eprintln!("no preset named {name:?}");
        std::process::exit(2);
    };
    if args.iter().any(|a| a == "--inner") {
        base.emitters.push(common::inner_emitter());
    }
    if args.iter().any(|a| a == "--raw") {
        base.time_smoothing = 0.0;
    }
    let ideal = common::travel_ratio(&base);
    let uniform = equal_peaks(&base);
    let mut upwind = base.clone();
    for e in &mut upwind.emitters {
        // Born far enough upwind that the grow-in ends before the cloth.
        let d = glam::Vec2::from(e.direction).normalize_or_zero();
        let back = (base.grow_in * e.speed + e.spacing).max(0.0);
        e.origin = (glam::Vec2::from(e.origin) - d * back).to_array();
    }
    let calm = |p: &Params| Params {
        gust_strength: 0.0,
        wander: 0.0,
        flutter: 0.0,
        free_edge_strength: 0.0,
        collision: false,
        ..p.clone()
    };
    let calm_upwind = calm(&upwind);
    let calm_equal = equal_peaks(&calm_upwind);
    let mut calm_one = calm_equal.clone();
    calm_one.emitters.truncate(1);
    let variants = [
        ("as is", base.clone()),
        (
            "no gusts",
            Params {
                gust_strength: 0.0,
                ..base.clone()
            },
        ),
        (
            "no wander",
            Params {
                wander: 0.0,
                ..base.clone()
            },
        ),
        (
            "no flutter",
            Params {
                flutter: 0.0,
                ..base.clone()
            },
        ),
        (
            "no free edge",
            Params {
                free_edge_strength: 0.0,
                ..base.clone()
            },
        ),
        (
            "no collision",
            Params {
                collision: false,
                ..base.clone()
            },
        ),
        (
            "no smoothing",
            Params {
                time_smoothing: 0.0,
                ..base.clone()
            },
        ),
        ("equal peaks", uniform),
        ("born upwind", upwind),
        ("all off, upwind", calm_upwind),
        ("… equal peaks", calm_equal),
        ("… one stream", calm_one),
    ];
    println!(
        "{name}: ideal travelling wave 2π·speed/spacing = {ideal:.3}, target {:.3}",
        1.5 * ideal
    );
    let mut worst = None;
    for (label, params) in variants {
        let (r, v, f) = pop(&params);
        println!(
            "{label:>14}: {r:.3} ({:.2}× the ideal), worst vertex {v} at frame {f}",
            r / ideal
        );
        worst.get_or_insert((params, v, f));
    }
    if args.iter().any(|a| a == "--trace") {
        let (params, v, f) = worst.expect("the first variant");
        trace(&params, v, f);
    }
}
