//! The avatar's body field: building it for a ~50k-triangle avatar (the mannequin's capsules as
//! closed, overlapping meshes of 48 vertices around), and one frame of the default cape at 100k
//! vertices kept out of it, beside the same frame on the mannequin's capsules.
//!
//! `cargo bench -p billow-core --bench body`; `BENCHMARKS.md` records the table.

#[path = "../tests/common/avatar.rs"]
mod avatar;

use billow_core::{Animation, Body, MeshBody, Params, Template};
use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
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
    let mut mannequin = Animation::new(template.clone(), Params::default()).unwrap();
    let fitted = template.fitted(&field.shoulder_fit());
    let mut on_mesh =
        Animation::with_body(fitted, Body::Mesh(field.clone()), Params::default()).unwrap();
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
