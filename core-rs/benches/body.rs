//! The avatar's body field: building it for a ~50k-triangle avatar (the mannequin's capsules as
//! closed, overlapping meshes of 48 vertices around), and one frame of the default cape at 100k
//! vertices kept out of it, beside the same frame on the mannequin's capsules (under the "Slow
//! billow" preset, whose waves lay the cape on the shoulders and back, so vertices are pushed),
//! and that cape's rest distances from the avatar (what `Animation::with_body` starts from).
//!
//! `cargo bench -p billow-core --bench body`; `BENCHMARKS.md` records the table.

#[path = "../tests/common/avatar.rs"]
mod avatar;

use billow_core::presets::presets;
use billow_core::{Animation, Body, MeshBody, Template};
use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use glam::Vec3;
use std::sync::Arc;

fn body(c: &mut Criterion) {
    let mesh = avatar::closed_mannequin(48, 14);
    let triangles = mesh.triangle_count();
    let mut group = c.benchmark_group("body");
    group.sample_size(10);
    group.bench_function(BenchmarkId::new("build", format!("{triangles}t")), |b| {
        b.iter(|| MeshBody::new(black_box(&mesh.positions), black_box(&mesh.indices)).unwrap())
    });
    let field = Arc::new(MeshBody::new(&mesh.positions, &mesh.indices).unwrap());
    let template = Template::default_cape(100_000);
    let n = template.vertex_count();
    let params = presets()
        .into_iter()
        .find(|(name, _)| *name == "Slow billow")
        .expect("the preset")
        .1;
    let mut mannequin = Animation::new(template.clone(), params.clone()).unwrap();
    let fitted = template.fitted(&field.shoulder_fit());
    // The rest distances that decide which vertices read the field per frame, of the fitted
    // cape and of the same cape hung 10 cm farther back: those beyond the band are nearest
    // queries, searched in clusters.
    let rest = fitted.positions().to_vec();
    let back: Vec<Vec3> = rest.iter().map(|&p| p - 0.1 * Vec3::Z).collect();
    for (name, points) in [
        ("rest distances/fitted", &rest),
        ("rest distances/10cm back", &back),
    ] {
        group.bench_function(BenchmarkId::new(name, format!("{n}v")), |b| {
            b.iter(|| field.distances(black_box(points).iter().copied()))
        });
    }
    let mut on_mesh = Animation::with_body(fitted, Body::Mesh(field.clone()), params).unwrap();
    group.sample_size(30);
    group.bench_function(BenchmarkId::new("frame/mannequin", format!("{n}v")), |b| {
        b.iter(|| mannequin.step())
    });
    group.bench_function(BenchmarkId::new("frame/mesh", format!("{n}v")), |b| {
        b.iter(|| on_mesh.step())
    });
    group.finish();
}

criterion_group!(benches, body);
criterion_main!(benches);
