//! Property tests (proptest, fixed seed via the default config's deterministic runner).

#![allow(clippy::field_reassign_with_default)]

mod common;

use billow_core::internals::QUANTUM;
use billow_core::Rect;
use billow_core::{
    paper_displacement, Animation, EmitterParams, Params, Peak, PowerDiagram, Template,
};
use glam::Vec2;
use proptest::prelude::*;
use std::sync::OnceLock;

fn template() -> &'static Template {
    static T: OnceLock<Template> = OnceLock::new();
    T.get_or_init(|| Template::default_cape(1500))
}

fn emitter() -> impl Strategy<Value = EmitterParams> {
    (
        (-0.2f32..1.5, -0.2f32..1.4),
        (-1.0f32..1.0, -1.0f32..1.0).prop_filter("non-zero", |(x, y)| x * x + y * y > 0.01),
        0.0f32..0.03,
        0.08f32..0.6,
        (-0.08f32..0.08, 0.0f32..0.08),
        (0.0f32..0.4, 0.0f32..0.3),
        0.0f32..0.1,
    )
        .prop_map(
            |(o, d, speed, spacing, (h0, dh), (w0, dw), jitter)| EmitterParams {
                origin: [o.0, o.1],
                direction: [d.0, d.1],
                speed,
                spacing,
                height: [h0, h0 + dh],
                weight: [w0, w0 + dw],
                jitter,
            },
        )
}

fn params() -> impl Strategy<Value = Params> {
    (
        prop::collection::vec(emitter(), 1..4),
        any::<u32>(),
        0.0f32..0.6,
        0.0f32..0.3,
        0.0f32..1.5,
        0u32..200,
        0.0f32..0.25,
    )
        .prop_map(|(emitters, seed, pin, fd, fs, pre, smoothing)| Params {
            seed,
            emitters,
            pin_radius: pin,
            free_edge_distance: fd,
            free_edge_strength: fs,
            preroll_frames: pre,
            time_smoothing: smoothing,
            ..Params::default()
        })
}

proptest! {
    // A fixed seed: the same cases on every run (a failure is a named regression, not a fluke).
    #![proptest_config(ProptestConfig {
        cases: 48,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x00B1_110F),
        ..ProptestConfig::default()
    })]

    /// Offsets are finite, bounded by the largest height times the free-edge gain (1 + S)² (plus
    /// the half quantum smoothing in time may round by), and pinned vertices stay exactly at rest.
    #[test]
    fn frames_are_finite_bounded_and_pinned(params in params()) {
        let t = template();
        let hmax = params.emitters.iter().map(|e| e.height[0].abs().max(e.height[1].abs())).fold(0.0, f32::max);
        let gain = (1.0 + params.free_edge_strength).powi(2);
        let Ok(mut a) = Animation::new(t.clone(), params) else { return Ok(()) };
        for _ in 0..30 {
            a.step();
            for (v, &o) in a.offsets().iter().enumerate() {
                prop_assert!(o.is_finite());
                prop_assert!(o.abs() <= hmax * gain * (1.0 + 1e-5) + QUANTUM as f32, "offset {} above {}", o, hmax * gain);
                if t.pinned()[v] {
                    let rest = t.positions()[v].to_array();
                    prop_assert_eq!(&a.positions()[3 * v..3 * v + 3], &rest[..]);
                }
            }
            prop_assert!(a.normals().iter().all(|x| x.is_finite()));
        }
    }

    /// The paper profile meets itself across every shared cell edge (docs/model.md §4): just inside
    /// each of the two cells, away from the corners, the offsets agree to the profile's slope times
    /// the gap. This holds where both peaks lie inside their own cells (here: 1 cm inside); a peak
    /// that its heavier neighbour pushed out of its cell has its fan behind it, and one on its
    /// cell's edge has rays that graze it, and the formula of docs/model.md §4 then jumps there.
    #[test]
    fn paper_profile_is_continuous_across_cell_edges(seed in any::<u64>(), count in 2usize..30) {
        let mut rng = common::TestRng(seed | 1);
        let peaks: Vec<Peak> = common::random_peaks(&mut rng, count);
        let bounds = Rect { min: Vec2::ZERO, max: Vec2::new(1.3, 1.1) };
        let mut d = PowerDiagram::new();
        d.build(&peaks, bounds);
        let mut checked = 0;
        let depth = |i: usize| {
            peaks.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, pj)| {
                let a = pj.pos - peaks[i].pos;
                (a.length_squared() - pj.weight * pj.weight + peaks[i].weight * peaks[i].weight) / (2.0 * a.length())
            }).fold(f32::INFINITY, f32::min)
        };
        let inside: Vec<bool> = (0..peaks.len()).map(|i| depth(i) > 0.01).collect();
        d.edges_in_bounds(|a, b| {
            let e = b - a;
            if e.length() < 0.02 {
                return;
            }
            let mid = a + e * 0.5;
            let owners = |q: Vec2| {
                let mut o: Vec<usize> = (0..peaks.len()).collect();
                o.sort_by(|&x, &y| billow_core::internals::power(&peaks[x], q).total_cmp(&billow_core::internals::power(&peaks[y], q)));
                (o[0], o[1])
            };
            let (i, j) = owners(mid);
            if !inside[i] || !inside[j] {
                return;
            }
            let n = e.perp().normalize() * 2e-5;
            for t in [0.3f32, 0.5, 0.7] {
                let p = a + e * t;
                let (m0, m1) = (paper_displacement(&peaks, p - n), paper_displacement(&peaks, p + n));
                // Slope of a raised cosine is at most π·h/(2·width); 4e-5 m apart, ≤ 1e-4 here.
                assert!((m0 - m1).abs() < 1e-3, "jump {} across the edge at {p}", m0 - m1);
                checked += 1;
            }
        });
        let _ = checked;
    }
}
