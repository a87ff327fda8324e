//! Shared helpers for the integration tests.
#![allow(dead_code)]
#![allow(clippy::field_reassign_with_default)]

pub mod avatar;

use billow_core::{Animation, EmitterParams, Params, Peak, Template};
use glam::Vec2;

/// A small, fixed-seed generator for test data (xorshift64*), independent of the core's.
pub struct TestRng(pub u64);

impl TestRng {
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// Random peaks in [0, 1.3] × [0, 1.1].
pub fn random_peaks(rng: &mut TestRng, count: usize) -> Vec<Peak> {
    (0..count)
        .map(|_| Peak {
            pos: Vec2::new(rng.range(-0.1, 1.4) as f32, rng.range(-0.1, 1.2) as f32),
            height: rng.range(0.02, 0.07) as f32,
            weight: rng.range(0.05, 0.35) as f32,
        })
        .collect()
}

/// An emitter in the middle of the pattern, blowing sideways across the default streams.
pub fn inner_emitter() -> EmitterParams {
    EmitterParams {
        origin: [0.65, 0.55],
        direction: [1.0, -0.3],
        speed: 0.005,
        spacing: 0.25,
        height: [0.03, 0.05],
        weight: [0.15, 0.3],
        jitter: 0.02,
        ridge: 1.0,
    }
}

/// The default scene with [`inner_emitter`] added.
pub fn scene_with_inner_emitter() -> Params {
    let mut p = Params::default();
    p.emitters.push(inner_emitter());
    p
}

/// A dense scene: many small crests.
pub fn dense_scene() -> Params {
    let emitters = (0..6)
        .map(|k| EmitterParams {
            origin: [0.1 + 0.22 * k as f32, 1.15],
            direction: [0.2 * (k as f32 - 2.5), -1.0],
            speed: 0.007,
            spacing: 0.12,
            height: [0.02, 0.05],
            weight: [0.05, 0.2],
            jitter: 0.03,
            ridge: 1.0,
        })
        .collect();
    Params {
        emitters,
        ..Params::default()
    }
}

/// The pop measure over frames 0 to `frames` − 1 of `params` on the default cape of about
/// `vertices` vertices.
pub struct Pop {
    /// max |Δ(t+1) − 2Δ(t) + Δ(t−1)| / max |Δ(t+1) − Δ(t)| over every vertex's offset Δ.
    pub ratio: f32,
    /// The largest |Δ| (what smoothing costs the crests).
    pub largest: f32,
    /// The vertex and frame of the largest second difference.
    pub vertex: usize,
    pub frame: u32,
}

pub fn pop(params: &Params, vertices: usize, frames: u32) -> Pop {
    let mut a = Animation::new(Template::default_cape(vertices), params.clone()).unwrap();
    let mut prev2 = a.offsets().to_vec();
    a.step();
    let mut prev = a.offsets().to_vec();
    let (mut first, mut second, mut largest) = (0.0f32, 0.0f32, 0.0f32);
    let (mut vertex, mut frame) = (0, 0);
    for f in 2..frames {
        a.step();
        let cur = a.offsets();
        for v in 0..cur.len() {
            first = first.max((cur[v] - prev[v]).abs());
            let s = (cur[v] - 2.0 * prev[v] + prev2[v]).abs();
            if s > second {
                (second, vertex, frame) = (s, v, f);
            }
            largest = largest.max(cur[v].abs());
        }
        std::mem::swap(&mut prev2, &mut prev);
        prev.copy_from_slice(cur);
    }
    Pop {
        ratio: second / first,
        largest,
        vertex,
        frame,
    }
}

/// 2π·speed/spacing of the fastest emitter: the pop ratio of a travelling sinusoid.
pub fn travel_ratio(params: &Params) -> f32 {
    params
        .emitters
        .iter()
        .map(|e| std::f32::consts::TAU * e.speed / e.spacing)
        .fold(0.0, f32::max)
}

/// Each mesh edge (a < b, once per triangle side) with 1 / its length in material space.
pub fn edges_with_inverse_length(t: &Template) -> Vec<(usize, usize, f32)> {
    let mut edges = Vec::new();
    for tri in t.indices().chunks_exact(3) {
        for k in 0..3 {
            let (a, b) = (tri[k] as usize, tri[(k + 1) % 3] as usize);
            if a < b {
                edges.push((a, b, 1.0 / t.uvs()[a].distance(t.uvs()[b])));
            }
        }
    }
    edges
}

/// Largest |Δ_a − Δ_b| / |p_a − p_b| over the mesh edges and `frames` frames.
pub fn seam_slope(params: &Params, vertices: usize, frames: u32) -> f32 {
    let t = Template::default_cape(vertices);
    let edges = edges_with_inverse_length(&t);
    let mut a = Animation::new(t, params.clone()).unwrap();
    let mut worst = 0.0f32;
    for _ in 0..frames {
        let o = a.offsets();
        for &(i, j, inv) in &edges {
            worst = worst.max((o[i] - o[j]).abs() * inv);
        }
        a.step();
    }
    worst
}
