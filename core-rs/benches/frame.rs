//! One frame of the cape at 10k and 100k vertices with about 16, 64 and 256 peaks (the default,
//! smooth profile with smoothing in time; without it at 16 and 256; the paper profile at 64;
//! crests ridged at ratio 4 at 64; the cape swung by fill 1 at 64),
//! beside the floor: a per-vertex sine displacement of
//! the same vertices (the cheapest procedural wave), alone and with the same normal
//! recomputation a frame does.
//!
//! `cargo bench -p billow-core --bench frame`; `BENCHMARKS.md` records the table.

use billow_core::template::vertex_normals;
mod common;

use billow_core::{Animation, Params, ProfileKind, Template};
use common::{keyed, scene, unsmoothed};
use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use glam::Vec3;

/// The floor: Y = X + n · a·sin(k·p − ωt) per vertex.
fn sine_floor(rest: &[Vec3], normals: &[Vec3], uvs: &[glam::Vec2], t: f32, out: &mut [f32]) {
    for v in 0..rest.len() {
        let phase = 20.0 * uvs[v].y - 0.3 * t;
        let y = rest[v] + normals[v] * (0.04 * libm::sinf(phase));
        out[3 * v..3 * v + 3].copy_from_slice(&y.to_array());
    }
}

fn frame(c: &mut Criterion) {
    let mut group = c.benchmark_group("frame");
    group.sample_size(30);
    for &vertices in &[10_000usize, 100_000] {
        let template = Template::default_cape(vertices);
        let n = template.vertex_count();
        // One step of a bench scene, named by its kind and live peak count.
        let mut bench_step = |kind: &str, peaks: usize, params: Params| {
            let mut animation = Animation::new(template.clone(), params).unwrap();
            animation.step();
            let live = animation.peaks().len();
            group.bench_function(
                BenchmarkId::new(format!("{kind}/{n}v"), format!("{peaks}p({live})")),
                |b| b.iter(|| animation.step()),
            );
        };
        for &peaks in &[16usize, 64, 256] {
            bench_step("billow", peaks, scene(peaks));
        }
        // The same frames without smoothing in time: the profile's own cost.
        for &peaks in &[16usize, 256] {
            bench_step("unsmoothed", peaks, unsmoothed(peaks));
        }
        // Ridged crests at the widest ratio: each crest's and trough's ellipse covers up to four
        // times the nodes of its disk.
        let mut ridged = scene(64);
        ridged.emitters.iter_mut().for_each(|e| e.ridge = 4.0);
        bench_step("ridged", 64, ridged);
        // The cape swung by the fullest fill: a table per frame, and per vertex its place and
        // turned normal.
        bench_step(
            "filled",
            64,
            Params {
                fill: 1.0,
                ..scene(64)
            },
        );
        // Every field of the streams keyed over 2,000 frames: a table lookup per peak for its
        // birth, its fields read at it.
        bench_step("keyed", 64, keyed(64, 2000));
        // What keys add to a change of parameters (which re-evaluates the frame shown), over the
        // longest span keys may take, 20,000 frames: a change that keeps the streams' tables,
        // and one that rebuilds them all (the gust strength's keys alternate).
        if vertices == 10_000 {
            let long = keyed(64, 20_000);
            let mut gustier = long.clone();
            let gusts = gustier
                .tracks
                .iter_mut()
                .find(|t| t.field == "gustStrength");
            gusts.unwrap().keys[0].value[0] += 0.1;
            for (name, changes) in [
                ("plain", vec![scene(64)]),
                ("keyed-20000f-kept", vec![long.clone()]),
                ("keyed-20000f-rebuilt", vec![long, gustier]),
            ] {
                let mut animation = Animation::new(template.clone(), changes[0].clone()).unwrap();
                let mut next = changes.iter().cycle();
                group.bench_function(BenchmarkId::new(format!("set-params/{n}v"), name), |b| {
                    b.iter(|| animation.set_params(next.next().unwrap().clone()).unwrap())
                });
            }
        }
        let mut paper = Animation::new(
            template.clone(),
            Params {
                profile: ProfileKind::Paper,
                ..scene(64)
            },
        )
        .unwrap();
        group.bench_function(BenchmarkId::new(format!("paper/{n}v"), "64p"), |b| {
            b.iter(|| paper.step())
        });
        let mut out = vec![0.0; 3 * n];
        let mut t = 0.0;
        let (rest, normals, uvs) = (template.positions(), template.normals(), template.uvs());
        group.bench_function(BenchmarkId::new(format!("sine-floor/{n}v"), ""), |b| {
            b.iter(|| {
                t += 1.0;
                sine_floor(rest, normals, uvs, t, &mut out);
                black_box(&out);
            })
        });
        // The floor with the same normal recomputation a frame does (it allocates its result).
        group.bench_function(
            BenchmarkId::new(format!("sine-floor+normals/{n}v"), ""),
            |b| {
                b.iter(|| {
                    t += 1.0;
                    sine_floor(rest, normals, uvs, t, &mut out);
                    let (points, _) = out.as_chunks::<3>();
                    let moved: Vec<Vec3> = points.iter().map(|p| Vec3::from(*p)).collect();
                    black_box(vertex_normals(&moved, template.indices()));
                })
            },
        );
    }
    group.finish();
}

criterion_group!(benches, frame);
criterion_main!(benches);
