//! Importing a user's cape of about 100k vertices (`Template::import`: checks, welds, scale,
//! islands and their overlaps, normals, pins, the seam blend), and a frame on it beside a frame
//! of the default cape at about the same vertex count, under the same 64-peak bench scene. The
//! imported cape is a grid in two UV islands sewn by a seam, so its frames pay for the welds.
//!
//! Criterion times the import and each frame; then the two frames are timed in alternating
//! pairs (as `peak_ratio` does), so that the machine's drift does not enter their ratio, whose
//! target is 1.2 (docs/model.md §15).
//!
//! `cargo bench -p billow-core --bench import`; `BENCHMARKS.md` records the figures.

// The shared bench scenes; this bench uses one of them.
#[allow(dead_code)]
mod common;

use billow_core::template::NoAvatar;
use billow_core::{Animation, CapeMesh, CapeSettings, Template};
use common::paired::{paired, quantile, sorted};
use common::scene;
use criterion::{BenchmarkId, Criterion};
use glam::Vec3;
use std::hint::black_box;
use std::time::Duration;

/// Where pattern point (u, v) hangs (as the default cape: behind the wearer, u towards −x).
fn drape(u: f32, v: f32) -> Vec3 {
    let x = 0.65 - u;
    Vec3::new(x, 0.4 + v, -0.2 + 0.3 * x * x - 0.05 * (1.1 - v))
}

/// Flat arrays of a `cols` × `rows` grid over the default cape's 1.3 m × 1.1 m box, cut at its
/// middle column into two UV islands (the right one 0.2 m along): positions, uvs, indices.
fn seamed_grid(cols: usize, rows: usize) -> (Vec<f32>, Vec<f32>, Vec<u32>) {
    let (mut positions, mut uvs, mut indices) = (Vec::new(), Vec::new(), Vec::new());
    for (c0, c1, shift) in [(0, cols / 2, 0.0), (cols / 2, cols, 0.2)] {
        let base = (positions.len() / 3) as u32;
        let across = c1 - c0 + 1;
        for j in 0..=rows {
            for i in c0..=c1 {
                let (u, v) = (1.3 * i as f32 / cols as f32, 1.1 * j as f32 / rows as f32);
                positions.extend(drape(u, v).to_array());
                uvs.extend([u + shift, v]);
            }
        }
        let id = |i: usize, j: usize| base + (j * across + i - c0) as u32;
        for j in 0..rows {
            for i in c0..c1 {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                indices.extend([a, b, c, a, c, d]);
            }
        }
    }
    (positions, uvs, indices)
}

/// Paired rounds of the two frames.
const ROUNDS: usize = 30;

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` runs a smoke test.
    let quick = !std::env::args().any(|a| a == "--bench");
    let (positions, uvs, indices) = seamed_grid(344, 290);
    let mesh = CapeMesh {
        positions: &positions,
        normals: None,
        uvs: &uvs,
        indices: &indices,
    };
    let import = || Template::import(&mesh, &CapeSettings::default(), &NoAvatar).unwrap();
    let imported = import().template;
    let default = Template::default_cape(imported.vertex_count());
    let (ni, nd) = (imported.vertex_count(), default.vertex_count());
    let mut on_import = Animation::new(imported, scene(64)).unwrap();
    let mut on_default = Animation::new(default, scene(64)).unwrap();

    if !quick {
        let mut c = Criterion::default()
            .sample_size(10)
            .measurement_time(Duration::from_secs(8))
            .configure_from_args();
        let mut group = c.benchmark_group("import");
        group.bench_function(BenchmarkId::new("import", format!("{ni}v")), |b| {
            b.iter(|| black_box(import()))
        });
        group.bench_function(BenchmarkId::new("frame/imported", format!("{ni}v")), |b| {
            b.iter(|| on_import.step())
        });
        group.bench_function(BenchmarkId::new("frame/default", format!("{nd}v")), |b| {
            b.iter(|| on_default.step())
        });
        group.finish();
        c.final_summary();
    }

    let rounds = if quick { 2 } else { ROUNDS };
    let pairs = paired(&mut on_import, &mut on_default, 2, rounds);
    let ti = sorted(pairs.iter().map(|r| r.0));
    let td = sorted(pairs.iter().map(|r| r.1));
    let ratios = sorted(pairs.iter().map(|r| r.0 / r.1));
    println!(
        "imported ({ni} vertices) / default ({nd} vertices), 64 peaks, {rounds} paired rounds: \
         imported {:.3} ms, default {:.3} ms, ratio median {:.3} (p10 {:.3}, p90 {:.3})",
        quantile(&ti, 0.5),
        quantile(&td, 0.5),
        quantile(&ratios, 0.5),
        quantile(&ratios, 0.1),
        quantile(&ratios, 0.9),
    );
}
