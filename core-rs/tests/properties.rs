//! Property tests (proptest, fixed seed via the default config's deterministic runner).

#![allow(clippy::field_reassign_with_default)]

mod common;

use billow_core::internals::QUANTUM;
use billow_core::params::{ProfileKind, MAX_EMITTERS};
use billow_core::Rect;
use billow_core::{
    check_params, paper_displacement, Animation, CapeSize, EmitterParams, Params, Peak,
    PowerDiagram, Template, FIELD_LIMITS,
};
use glam::Vec2;
use proptest::prelude::*;
use std::sync::OnceLock;

fn template() -> &'static Template {
    static T: OnceLock<Template> = OnceLock::new();
    T.get_or_init(|| Template::default_cape(400))
}

/// A field's whole accepted range, from the core's own table.
fn range(path: &str) -> std::ops::RangeInclusive<f32> {
    let l = FIELD_LIMITS.iter().find(|l| l.path == path).unwrap();
    l.min as f32..=l.max as f32
}

fn whole(path: &str) -> std::ops::RangeInclusive<u32> {
    let l = FIELD_LIMITS.iter().find(|l| l.path == path).unwrap();
    l.min as u32..=l.max as u32
}

fn sorted((a, b): (f32, f32)) -> [f32; 2] {
    [a.min(b), a.max(b)]
}

/// An emitter with every field anywhere in its FIELD_LIMITS range (a direction not too near
/// zero: a zero direction is refused by validation, which tests/params.rs covers).
fn emitter() -> impl Strategy<Value = EmitterParams> {
    let origin = range("emitters[].origin");
    let direction = range("emitters[].direction");
    let height = range("emitters[].height");
    let weight = range("emitters[].weight");
    (
        (origin.clone(), origin),
        (direction.clone(), direction).prop_filter("non-zero", |(x, y)| x * x + y * y > 1e-6),
        range("emitters[].speed"),
        range("emitters[].spacing"),
        (height.clone(), height),
        (weight.clone(), weight),
        (range("emitters[].jitter"), range("emitters[].ridge")),
    )
        .prop_map(
            |(o, d, speed, spacing, h, w, (jitter, ridge))| EmitterParams {
                origin: [o.0, o.1],
                direction: [d.0, d.1],
                speed,
                spacing,
                height: sorted(h),
                weight: sorted(w),
                jitter,
                ridge,
            },
        )
}

/// Parameters with every field anywhere in its FIELD_LIMITS range, 1 to MAX_EMITTERS emitters,
/// either profile (a loop of 0 or at least 2 frames: validation refuses 1).
fn any_params() -> impl Strategy<Value = Params> {
    (
        (
            prop::collection::vec(emitter(), 1..=MAX_EMITTERS),
            any::<u32>(),
            range("pinRadius"),
            range("freeEdgeDistance"),
            range("freeEdgeStrength"),
            range("frameRate"),
            whole("prerollFrames"),
            any::<bool>(),
        ),
        (
            range("gustStrength"),
            range("gustPeriod"),
            range("wander"),
            range("growIn"),
            range("decay"),
            range("flutter"),
            range("flutterPeriod"),
            whole("loopFrames").prop_filter("not one frame", |&n| n != 1),
            any::<bool>(),
            (range("timeSmoothing"), range("fill")),
        ),
    )
        .prop_map(
            |(
                (emitters, seed, pin, fd, fs, fps, pre, paper),
                (gs, gp, wander, grow, decay, flutter, fp, looped, collision, (smoothing, fill)),
            )| Params {
                seed,
                emitters,
                pin_radius: pin,
                free_edge_distance: fd,
                free_edge_strength: fs,
                frame_rate: fps,
                preroll_frames: pre,
                profile: if paper {
                    ProfileKind::Paper
                } else {
                    ProfileKind::Smooth
                },
                gust_strength: gs,
                gust_period: gp,
                wander,
                grow_in: grow,
                decay,
                flutter,
                flutter_period: fp,
                loop_frames: looped,
                collision,
                time_smoothing: smoothing,
                fill,
                ..Params::default()
            },
        )
}

fn checked(params: &Params) -> Result<(), billow_core::ParamsError> {
    let t = template();
    check_params(params, t.bounds(), CapeSize::Fixed(t.vertex_count()))
}

proptest! {
    // A fixed seed: the same cases on every run (a failure is a named regression, not a fluke).
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x00B1_110F),
        ..ProptestConfig::default()
    })]

    /// Anywhere in FIELD_LIMITS, every field passes validation, and `Animation::new` refuses
    /// exactly what `check_params` refuses (the peak cap, the cost budget), with the same error.
    #[test]
    fn the_limits_are_all_the_checks_ask(params in any_params()) {
        prop_assert_eq!(params.validate(), Ok(()));
        let expected = checked(&params);
        let made = Animation::new(template().clone(), params).map(|_| ());
        prop_assert_eq!(made.map_err(|e| e.to_string()), expected.map_err(|e| e.to_string()));
    }

    /// Offsets are finite, bounded by the largest height times the flutter (1 + flutter), the
    /// free-edge gain (1 + S)² and, for the smooth profile, its reading's overshoot (plus the
    /// half quantum smoothing in time may round by), and pinned
    /// vertices stay exactly at rest, for every accepted scene anywhere in FIELD_LIMITS, over
    /// steps and a seek to the last frame number.
    #[test]
    fn frames_are_finite_bounded_and_pinned(
        params in any_params().prop_filter("accepted", |p| checked(p).is_ok()),
        seek in any::<u32>(),
    ) {
        let t = template();
        let hmax = params.emitters.iter().map(|e| e.height[0].abs().max(e.height[1].abs())).fold(0.0, f32::max);
        // The smooth profile reads its grid by Catmull-Rom bicubics, which may overshoot the
        // nodes by up to 1.25² (core-rs/tests/fuzz_findings.rs).
        let reading = if params.profile == ProfileKind::Smooth { 1.25f32 * 1.25 } else { 1.0 };
        let bound = hmax * (1.0 + params.flutter) * (1.0 + params.free_edge_strength).powi(2) * reading;
        let mut a = Animation::new(t.clone(), params).unwrap();
        for frame in 0..8 {
            match frame {
                4 => a.seek(seek),
                _ => a.step(),
            }
            for (v, &o) in a.offsets().iter().enumerate() {
                prop_assert!(o.is_finite());
                prop_assert!(o.abs() <= bound * (1.0 + 1e-5) + QUANTUM as f32, "offset {} above {}", o, bound);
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
