//! Skinning and binding at a dense cape's size: linear blend skinning of 100k vertices'
//! positions and normals (four influences each, over a 13-joint skeleton posed by a clip), the
//! pose itself, and the automatic binding of the default cape at 100k vertices to a ~50k-triangle
//! avatar (the mannequin's capsules as closed meshes, skinned by height).
//!
//! `cargo bench -p billow-core --bench skin`; `BENCHMARKS.md` records the table.

#[path = "../tests/common/avatar.rs"]
mod avatar;

use billow_core::skeleton::{
    bind, Avatar, BindSettings, CapeGraph, ChannelInput, Clip, Interpolation, Path, Pose, Skeleton,
    SkeletonInput, Skin,
};
use billow_core::{MeshBody, Template};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

/// A chain of 13 joints 0.12 m apart up from 0.3 m, each bending a little about x and z.
fn skeleton() -> Skeleton {
    let n = 13;
    let parents: Vec<i32> = (0..n).map(|j| j - 1).collect();
    let translations: Vec<f32> = (0..n)
        .flat_map(|j| [0.0, if j == 0 { 0.3 } else { 0.12 }, 0.0])
        .collect();
    let rotations: Vec<f32> = (0..n).flat_map(|_| [0.0, 0.0, 0.0, 1.0]).collect();
    Skeleton::new(&SkeletonInput {
        names: &[],
        parents: &parents,
        translations: &translations,
        rotations: &rotations,
        scales: &vec![1.0; 3 * n as usize],
        inverse_binds: &[],
    })
    .unwrap()
}

/// Every joint swinging about x, then about z, over a second.
fn clip(skeleton: &Skeleton, values: &[Vec<f32>]) -> Clip {
    let channels: Vec<ChannelInput> = values
        .iter()
        .enumerate()
        .map(|(j, v)| ChannelInput {
            joint: j,
            path: Path::Rotation,
            interpolation: Interpolation::Linear,
            times: &[0.0, 0.5, 1.0],
            values: v,
        })
        .collect();
    Clip::new(skeleton, &channels, true).unwrap()
}

fn skin(c: &mut Criterion) {
    let s = skeleton();
    let (a, b) = (0.1f32, 0.05f32);
    let values: Vec<Vec<f32>> = (0..13)
        .map(|_| {
            vec![
                0.0,
                0.0,
                0.0,
                1.0,
                a.sin(),
                0.0,
                0.0,
                a.cos(),
                0.0,
                0.0,
                b.sin(),
                b.cos(),
            ]
        })
        .collect();
    let clip = clip(&s, &values);
    let n = 100_000u32;
    let joints: Vec<u32> = (0..n)
        .flat_map(|v| [v % 13, (v / 13) % 13, (v / 169) % 13, (v / 7) % 13])
        .collect();
    let weights: Vec<f32> = (0..n).flat_map(|_| [0.4, 0.3, 0.2, 0.1]).collect();
    let skin = Skin::new(&s, &joints, &weights).unwrap();
    let rest: Vec<f32> = (0..3 * n).map(|i| (i as f32 * 0.37).sin()).collect();
    let normals: Vec<f32> = (0..n).flat_map(|_| [0.0, 0.0, 1.0]).collect();
    let (mut p, mut q) = (vec![0.0; rest.len()], vec![0.0; rest.len()]);
    let mut pose = Pose::rest(&s);
    pose.set(&s, &clip, 0.3);
    let mut group = c.benchmark_group("skin");
    group.bench_function("positions+normals/100k", |bench| {
        bench.iter(|| {
            skin.deform(&pose, &rest, &normals, &mut p, &mut q).unwrap();
            black_box(&p);
        })
    });
    group.bench_function("positions/100k", |bench| {
        bench.iter(|| {
            skin.deform(&pose, &rest, &[], &mut p, &mut []).unwrap();
            black_box(&p);
        })
    });
    let mut time = 0.0;
    group.bench_function("pose/13 joints", |bench| {
        bench.iter(|| {
            time += 0.013;
            pose.set(&s, &clip, black_box(time));
        })
    });
    group.finish();

    // The binding: the default cape fitted to the avatar, its top band pinned.
    let mesh = avatar::closed_mannequin(48, 14);
    let field = MeshBody::new(&mesh.positions, &mesh.indices).unwrap();
    let cape = Template::default_cape(100_000).fitted(&field.shoulder_fit());
    let vertices = mesh.positions.len() / 3;
    let (avatar_joints, avatar_weights): (Vec<u32>, Vec<f32>) = (0..vertices)
        .flat_map(|v| {
            // Joint by height, blended with the one above over each 12 cm.
            let h = ((mesh.positions[3 * v + 1] - 0.3) / 0.12).clamp(0.0, 11.999);
            let j = h as u32;
            let f = h - j as f32;
            [(j, 1.0 - f), (j + 1, f), (0, 0.0), (0, 0.0)]
        })
        .unzip();
    let avatar_skin = Skin::new(&s, &avatar_joints, &avatar_weights).unwrap();
    let welds = cape.weld_representatives();
    let graph = CapeGraph {
        positions: cape.positions(),
        indices: cape.indices(),
        pinned: cape.pinned(),
        welds: &welds,
    };
    let avatar = Avatar {
        positions: &mesh.positions,
        indices: &mesh.indices,
        skin: &avatar_skin,
    };
    let mut group = c.benchmark_group("bind");
    group.sample_size(10);
    let name = format!("{}v to {}t", cape.vertex_count(), mesh.triangle_count());
    group.bench_function(name, |bench| {
        bench.iter(|| bind(&graph, &avatar, &BindSettings::default()).unwrap())
    });
    group.finish();
}

criterion_group!(benches, skin);
criterion_main!(benches);
