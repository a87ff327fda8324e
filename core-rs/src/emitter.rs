//! Emitters and the streams of peaks they send across the cloth (docs/model.md §2).
//!
//! Our reading of docs/model.md §2. An emitter spawns a peak whenever its most recent one has
//! travelled the spacing th from the origin; we take that moment exactly rather than rounding it up
//! to the next frame, so consecutive peaks are exactly th apart. The stream is then a function of
//! time that needs no history: peak k of an emitter has travelled u_k(t) = S(t) − k·th, where S(t)
//! is the distance the wind has carried the stream by time t (σ·t, or its integral under gusts),
//! and it is alive while 0 ≤ u_k ≤ L_k, L_k being the travel after which it has left the pattern's
//! box by more than its weight (by its weight and a spacing with the smooth profile). Peak k's
//! random draws come from a generator keyed by (seed, emitter, k), so any frame can be computed
//! directly, seeking is exact, and a loop of T frames repeats to the bit (frame T is frame 0
//! because everything is a function of t mod T).
//!
//! Each peak's draws, in this order from SplitMix64 seeded by [`peak_seed`]: sideways jitter,
//! height, weight, wander angle, flutter phase; each uniform.

use crate::curves::smoothstep;
use crate::geometry::Rect;
use crate::params::{EmitterParams, Params, ProfileKind};
use crate::rng::SplitMix64;
use glam::Vec2;

/// A peak as the simulation makes it: a [`crate::Peak`] plus where it came from and its life.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LivePeak {
    /// Position in material space.
    pub pos: Vec2,
    /// Height now (its drawn height times its life and flutter).
    pub height: f32,
    /// Weight now (its drawn weight times its flutter).
    pub weight: f32,
    /// Index of the emitter that spawned it.
    pub emitter: u16,
    /// How far through its life the peak is: 0 at birth and death, 1 in between (grow-in and
    /// decay ramps; 1 throughout when both are off).
    pub life: f32,
    /// Distance travelled since birth (metres).
    pub travel: f32,
    /// The unit direction it travels in (its emitter's, turned by its wander).
    pub direction: Vec2,
}

/// The seed of peak k of emitter `emitter` (a loop reuses the draws of k mod K).
pub fn peak_seed(seed: u32, emitter: usize, k: i64) -> u64 {
    let mut mixer = SplitMix64::new(((seed as u64) << 32) ^ ((emitter as u64) << 56) ^ 0x5851_F42D);
    let base = mixer.next_u64();
    base ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// The gusts of one emitter: three sinusoids of seeded phase around the gust period, weights
/// 0.6, 0.3 and 0.1 of the strength, at 1, 1.73 and 2.41 times the base frequency (integer
/// multiples of 1/T in a loop, so that gusts repeat with it).
#[derive(Clone, Debug, PartialEq)]
pub struct Gusts {
    terms: [(f32, f32, f32); 3], // (amplitude, angular frequency per frame, phase)
}

impl Gusts {
    /// Gusts of `params` for emitter `index`.
    pub fn new(params: &Params, index: usize) -> Gusts {
        let mut rng = SplitMix64::for_stream(params.seed, 0x4000 + index as u32);
        let base = 1.0 / params.gust_period.max(1.0);
        let mut terms = [(0.0, 0.0, 0.0); 3];
        for (m, (weight, ratio)) in [(0.6f32, 1.0f32), (0.3, 1.73), (0.1, 2.41)]
            .into_iter()
            .enumerate()
        {
            let mut f = base * ratio;
            if params.loop_frames > 0 {
                let t = params.loop_frames as f32;
                f = (f * t).round().max(1.0) / t;
            }
            let phase = rng.range(0.0, core::f32::consts::TAU);
            terms[m] = (
                weight * params.gust_strength,
                core::f32::consts::TAU * f,
                phase,
            );
        }
        Gusts { terms }
    }

    /// g(t), the gust at time t: the wind's speed is 1 + g(t) times the emitter's (|g| is at most
    /// the gust strength).
    pub fn gust(&self, t: f32) -> f32 {
        let mut g = 0.0;
        for &(a, w, phase) in &self.terms {
            if a != 0.0 && w > 0.0 {
                g += a * libm::sinf(w * t + phase);
            }
        }
        g
    }

    /// ∫₀ᵗ (1 + g(τ)) dτ: time as the stream feels it. With no gusts, t.
    pub fn wind_time(&self, t: f32) -> f32 {
        let mut s = t;
        for &(a, w, phase) in &self.terms {
            if a != 0.0 && w > 0.0 {
                s += a * (libm::cosf(phase) - libm::cosf(w * t + phase)) / w;
            }
        }
        s
    }
}

/// Where a ray from `o` along `d` has left the box grown by `margin`, if it ever meets it.
fn exit_distance(o: Vec2, d: Vec2, bounds: &Rect, margin: f32) -> Option<f32> {
    let b = bounds.grown(margin);
    let (mut t0, mut t1) = (0.0f32, f32::INFINITY);
    for axis in 0..2 {
        let (o, d, lo, hi) = (o[axis], d[axis], b.min[axis], b.max[axis]);
        if d == 0.0 {
            if o < lo || o > hi {
                return None;
            }
        } else {
            let (a, c) = ((lo - o) / d, (hi - o) / d);
            t0 = t0.max(a.min(c));
            t1 = t1.min(a.max(c));
        }
    }
    (t0 <= t1).then_some(t1)
}

/// The effective speed of an emitter: its own, or in a loop the nearest that fits a whole number
/// of spacings into the loop.
pub fn effective_speed(e: &EmitterParams, loop_frames: u32) -> f32 {
    if loop_frames == 0 || e.speed <= 0.0 {
        return e.speed;
    }
    let t = loop_frames as f32;
    let waves = (e.speed * t / e.spacing).round().max(1.0);
    waves * e.spacing / t
}

/// The wind's time at frame `frame`: frames since the pre-roll began, modulo the loop when there is
/// one (so frame T is frame 0).
pub fn wind_clock(params: &Params, frame: i64) -> f32 {
    let mut time = frame + params.preroll_frames as i64;
    if params.loop_frames > 0 {
        time = time.rem_euclid(params.loop_frames as i64);
    }
    time as f32
}

/// Writes the peaks alive at frame `frame` into `out`, ordered by emitter, oldest first. Frames
/// before 0 (which smoothing in time reads) go on back into the pre-roll and beyond.
pub fn peaks_at(
    params: &Params,
    gusts: &[Gusts],
    bounds: &Rect,
    frame: i64,
    out: &mut Vec<LivePeak>,
) {
    out.clear();
    let time = wind_clock(params, frame);
    for (index, e) in params.emitters.iter().enumerate() {
        let speed = effective_speed(e, params.loop_frames);
        if speed <= 0.0 {
            // A still wind: one peak at the origin, for ever.
            push_peak(params, e, index, 0, 0.0, 1.0, bounds, out);
            continue;
        }
        let travelled = speed * gusts[index].wind_time(time);
        let reach = max_travel(e, bounds);
        let first = ((travelled - reach) / e.spacing).ceil() as i64;
        let last = (travelled / e.spacing).floor() as i64;
        for k in first..=last {
            let u = travelled - k as f32 * e.spacing;
            if u >= 0.0 {
                push_peak(params, e, index, k, u, speed, bounds, out);
            }
        }
    }
}

/// An upper bound of how far any peak of `e` travels before it is removed.
fn max_travel(e: &EmitterParams, bounds: &Rect) -> f32 {
    let half_diagonal = 0.5 * (bounds.max - bounds.min).length();
    let centre = 0.5 * (bounds.min + bounds.max);
    (Vec2::from(e.origin) - centre).length()
        + half_diagonal
        + e.weight[1]
        + e.spacing
        + e.jitter
        + 0.01
}

#[allow(clippy::too_many_arguments)]
fn push_peak(
    params: &Params,
    e: &EmitterParams,
    index: usize,
    k: i64,
    u: f32,
    speed: f32,
    bounds: &Rect,
    out: &mut Vec<LivePeak>,
) {
    let key = if params.loop_frames > 0 && speed > 0.0 {
        let waves = (speed * params.loop_frames as f32 / e.spacing)
            .round()
            .max(1.0) as i64;
        k.rem_euclid(waves)
    } else {
        k
    };
    let mut rng = SplitMix64::new(peak_seed(params.seed, index, key));
    let side = rng.range(-e.jitter, e.jitter);
    let height = rng.range(e.height[0], e.height[1]);
    let weight = rng.range(e.weight[0], e.weight[1]);
    let wander = rng.range(-1.0, 1.0) * params.wander.to_radians();
    let phase = rng.range(0.0, core::f32::consts::TAU);
    let base = e.unit_direction();
    let d = Vec2::from_angle(wander).rotate(base);
    let origin = Vec2::from(e.origin) + base.perp() * side;
    // The paper removes a peak once it has left the box by more than its weight. The smooth
    // profile keeps it a spacing longer, so that its valley with the peak behind it has left the
    // cloth too before it fades.
    let margin = match params.profile {
        ProfileKind::Paper => weight,
        ProfileKind::Smooth => weight + e.spacing,
    };
    let Some(exit) = exit_distance(origin, d, bounds, margin) else {
        return;
    };
    if speed > 0.0 && u > exit {
        return;
    }
    let frames = |n: f32| n * speed.max(1e-9);
    let grow = if params.grow_in > 0.0 {
        smoothstep(u / frames(params.grow_in))
    } else {
        1.0
    };
    let decay = if params.decay > 0.0 && speed > 0.0 {
        smoothstep((exit - u) / frames(params.decay))
    } else {
        1.0
    };
    let life = grow * decay;
    let flutter_phase = core::f32::consts::TAU * u / frames(params.flutter_period.max(1.0)) + phase;
    let flutter = params.flutter * libm::sinf(flutter_phase);
    out.push(LivePeak {
        pos: origin + d * u,
        height: height * life * (1.0 + flutter),
        weight: weight * (1.0 + 0.5 * params.flutter * libm::sinf(flutter_phase + 1.9)),
        emitter: index as u16,
        life,
        travel: u,
        direction: d,
    });
}

/// An upper estimate of how many peaks the emitters keep alive at once on a pattern with this box
/// (saturating: a box too large for the count gives `usize::MAX`, which every cap refuses).
pub fn peak_budget(emitters: &[EmitterParams], bounds: &Rect) -> usize {
    emitters
        .iter()
        .map(|e| {
            if e.speed <= 0.0 {
                1
            } else {
                // `as` saturates (and takes NaN to 0, which a finite box never gives).
                ((max_travel(e, bounds) / e.spacing).ceil() as usize).saturating_add(2)
            }
        })
        .fold(0, usize::saturating_add)
}
