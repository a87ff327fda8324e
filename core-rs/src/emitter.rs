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

use crate::crest_edit::CrestEdits;
use crate::curves::smoothstep;
use crate::geometry::Rect;
use crate::keys::{Cursor, EmitterField, Keys, SceneField, Side, Track};
use crate::motion::MotionWind;
use crate::params::{EmitterParams, Params, ProfileKind};
use crate::rng::SplitMix64;
use glam::Vec2;
use std::sync::Arc;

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
    /// Its stream's spacing at its birth.
    pub spacing: f32,
    /// Its key in its stream: the index its random draws come from (k, or in a loop k modulo the
    /// peaks a loop sends), what names it in a crest edit.
    pub key: i64,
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
        Gusts::with_strength(params, index, params.gust_strength)
    }

    /// Gusts of `params` for emitter `index`, at strength `strength` in place of theirs.
    pub fn with_strength(params: &Params, index: usize, strength: f32) -> Gusts {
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
            terms[m] = (weight * strength, core::f32::consts::TAU * f, phase);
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

/// One emitter's stream in time: its gusts, and where keys shape it, its timing.
#[derive(Clone, Debug, PartialEq)]
pub struct Stream {
    gusts: Gusts,
    timing: Option<Timing>,
    /// The character's apparent wind, when a clip plays (docs/model.md §21): extra travel E(w)
    /// along the stream, added to what its speed and gusts make it travel.
    motion: Option<Arc<MotionWind>>,
}

impl Stream {
    /// The stream of emitter `index` of validated `params` (with their `keys`), on a pattern with
    /// this box. `before` is the stream this one replaces, if any: its timing table is kept when
    /// nothing it was built from has changed (a table spans up to 20,001 frames; most edits do not
    /// touch it).
    pub fn new(
        params: &Params,
        keys: &Keys,
        index: usize,
        bounds: &Rect,
        before: Option<Stream>,
        motion: Option<&Arc<MotionWind>>,
    ) -> Stream {
        let timing = keys.stream_span(index).map(|span| {
            let source = TimingSource::of(params, keys, index, bounds, motion);
            match before.and_then(|s| s.timing) {
                Some(timing) if timing.source == source => timing,
                _ => Timing::new(params, keys, index, span, source),
            }
        });
        Stream {
            gusts: Gusts::new(params, index),
            timing,
            motion: motion.cloned(),
        }
    }

    /// How far an unkeyed stream of emitter `e` has travelled at wind time `w`, and the speed
    /// that turns its peaks' ramps into distance: its speed times the gusts' wind time, plus the
    /// motion's travel since the clock's start. In a loop the speed is the nearest that, with the
    /// motion's travel over the loop, fits a whole number of spacings into it (as
    /// [`effective_speed`] does without motion).
    fn steady_travel(&self, params: &Params, e: &EmitterParams, w: i64) -> (f32, f32) {
        let Some(motion) = &self.motion else {
            let speed = effective_speed(e, params.loop_frames);
            return (speed, speed * self.gusts.wind_time(w as f32));
        };
        let extra = motion.travel(w) - motion.travel(0);
        let mut speed = e.speed as f64;
        if params.loop_frames > 0 && e.speed > 0.0 {
            let (t, spacing) = (params.loop_frames as f64, e.spacing as f64);
            let carried = motion.loop_travel();
            let waves = ((speed * t + carried) / spacing)
                .round()
                .max((carried / spacing).ceil())
                .max(1.0);
            speed = (waves * spacing - carried) / t;
        }
        let travelled = speed * self.gusts.wind_time(w as f32) as f64 + extra;
        ((speed + motion.mean_rate()) as f32, travelled as f32)
    }

    /// g(w), the gust at the wind's time `w` (with a keyed gust strength, at its value then).
    pub fn gust(&self, keys: &Keys, w: f32) -> f32 {
        match (&self.timing, keys.scene_track(SceneField::GustStrength)) {
            (Some(timing), Some(_)) => timing.gust_strength(keys, w as f64) * timing.unit.gust(w),
            _ => self.gusts.gust(w),
        }
    }
}

/// The timing of a stream that keys shape (docs/model.md §18.2): the distance S(w) the stream has
/// travelled and its phase Φ(w) (how many peaks it has sent), both integrals over the wind's
/// time w of the keyed speed, spacing and gust strength, tabulated at whole frames over the keys'
/// span. Peak k is born when Φ = k and has travelled S(w) − S(born) since.
///
/// Outside the span every keyed field holds, and both follow in closed form: before it,
/// S = v·W(w) (W the gusts' wind time, as without keys) and Φ = S/th; after it, on from the
/// span's end. In a loop the table spans the loop, and its speeds are scaled so that a whole
/// number of peaks fits it (as a loop's speeds are without keys).
#[derive(Clone, Debug, PartialEq)]
struct Timing {
    /// What it was built from.
    source: TimingSource,
    /// The gusts at strength 1 (scaled by the keyed strength inside the span).
    unit: Gusts,
    /// Wind time of the table's first node.
    first: i64,
    /// S and Φ at the table's nodes (whole frames from `first`).
    travel: Vec<f64>,
    phase: Vec<f64>,
    /// The speed, spacing and gusts before the span and after it (without a loop).
    before: Steady,
    /// The motion's extra travel, when a clip plays (S holds it, inside the table and out).
    motion: Option<Arc<MotionWind>>,
    after: Steady,
    /// A loop's length and the peaks it sends (0 without a loop).
    loop_frames: i64,
    waves: i64,
    /// The loop's factor on the keyed speeds (1 without a loop).
    scale: f64,
    /// How far any of its peaks travels before it is removed.
    reach: f64,
}

/// Everything a stream's [`Timing`] depends on: its emitter, the tracks that shape it, and the
/// fields of the scene its gusts, clock and reach read.
#[derive(Clone, Debug, PartialEq)]
struct TimingSource {
    emitter: EmitterParams,
    tracks: Vec<Track>,
    seed: u32,
    gust_strength: f32,
    gust_period: f32,
    loop_frames: u32,
    preroll_frames: u32,
    bounds: Rect,
    motion: Option<Arc<MotionWind>>,
}

impl TimingSource {
    fn of(
        params: &Params,
        keys: &Keys,
        index: usize,
        bounds: &Rect,
        motion: Option<&Arc<MotionWind>>,
    ) -> TimingSource {
        TimingSource {
            emitter: params.emitters[index].clone(),
            tracks: keys.stream_tracks(index).cloned().collect(),
            seed: params.seed,
            gust_strength: params.gust_strength,
            gust_period: params.gust_period,
            loop_frames: params.loop_frames,
            preroll_frames: params.preroll_frames,
            bounds: *bounds,
            motion: motion.cloned(),
        }
    }
}

/// Where a stream's keys hold: its speed, spacing and gusts.
#[derive(Clone, Debug, PartialEq)]
struct Steady {
    speed: f64,
    spacing: f64,
    gusts: Gusts,
}

/// A peak's birth: how far the stream had travelled, and the wind's time.
struct Birth {
    travel: f64,
    time: f64,
}

impl Timing {
    fn new(
        params: &Params,
        keys: &Keys,
        index: usize,
        (a, b): (u32, u32),
        source: TimingSource,
    ) -> Timing {
        let e = &params.emitters[index];
        let unit = Gusts::with_strength(params, index, 1.0);
        // A field's value at the wind's time w: its keyed curve's (read by a cursor, as the
        // table's nodes come in order), or its own.
        fn read(cursor: &mut Option<Cursor>, own: f32, keys: &Keys, w: f64, side: Side) -> f32 {
            match cursor {
                Some(c) => c.value_at(keys.timeline_frame(w, side), side),
                None => own,
            }
        }
        let mut speed = keys
            .emitter_track(index, EmitterField::Speed)
            .map(Cursor::new);
        let mut spacing = keys
            .emitter_track(index, EmitterField::Spacing)
            .map(Cursor::new);
        let mut strength = keys.scene_track(SceneField::GustStrength).map(Cursor::new);
        let mut at = |w: f64, side: Side| {
            (
                read(&mut speed, e.speed, keys, w, side) as f64,
                read(&mut spacing, e.spacing, keys, w, side) as f64,
                read(&mut strength, params.gust_strength, keys, w, side),
            )
        };
        let mut steady = |w: f64, side: Side| {
            let (speed, spacing, strength) = at(w, side);
            Steady {
                speed,
                spacing,
                gusts: Gusts::with_strength(params, index, strength),
            }
        };
        let preroll = params.preroll_frames as i64;
        let loop_frames = params.loop_frames as i64;
        let (first, last) = if loop_frames > 0 {
            (0, loop_frames)
        } else {
            (a as i64 + preroll, b as i64 + preroll)
        };
        let before = steady(first as f64, Side::Before);
        let after = steady(last as f64, Side::At);
        // d/dw of S and of Φ (of the speed and gusts), and the peaks per unit of travel.
        let mut rates = |w: f64, side: Side| {
            let (speed, spacing, strength) = at(w, side);
            let ds = speed * (1.0 + strength as f64 * unit.gust(w as f32) as f64);
            (ds, ds / spacing, 1.0 / spacing)
        };
        let (mut s, mut phi) = if loop_frames > 0 {
            (0.0, 0.0)
        } else {
            let s = before.speed * before.gusts.wind_time(first as f32) as f64
                + source.motion.as_ref().map_or(0.0, |m| m.travel(first));
            (s, s / before.spacing)
        };
        let nodes = (last - first + 1) as usize;
        let (mut travel, mut phase) = (Vec::with_capacity(nodes), Vec::with_capacity(nodes));
        travel.push(s);
        phase.push(phi);
        // The timeline frames where a timing track has a key: there alone the rates differ
        // either side of a node.
        let mut key_frames: Vec<u32> = [
            keys.emitter_track(index, EmitterField::Speed),
            keys.emitter_track(index, EmitterField::Spacing),
            keys.scene_track(SceneField::GustStrength),
        ]
        .into_iter()
        .flatten()
        .flat_map(|t| t.keys.iter().map(|k| k.frame))
        .collect();
        key_frames.sort_unstable();
        let is_key = |w: f64| {
            let f = keys.timeline_frame(w, Side::At);
            key_frames.binary_search(&(f as u32)).is_ok() || (f == 0.0 && loop_frames > 0)
        };
        let mut l = rates(first as f64, Side::At);
        for w in first..last {
            // Simpson's rule over the frame, its end read from before it (a constant key's jump
            // lands on the node, not inside the frame).
            let end = w as f64 + 1.0;
            let (m, r) = (rates(w as f64 + 0.5, Side::At), rates(end, Side::Before));
            s += (l.0 + 4.0 * m.0 + r.0) / 6.0;
            phi += (l.1 + 4.0 * m.1 + r.1) / 6.0;
            // The motion's travel over the frame, exactly, its peaks at the mid-frame spacing.
            if let Some(motion) = &source.motion {
                let carried = motion.travel(w + 1) - motion.travel(w);
                s += carried;
                phi += carried * m.2;
            }
            travel.push(s);
            phase.push(phi);
            // Off a key the next frame starts where this one ended.
            l = if is_key(end) { rates(end, Side::At) } else { r };
        }
        let (mut waves, mut scale) = (0, 1.0);
        if loop_frames > 0 {
            let sent = phase[nodes - 1];
            waves = sent.round().max(1.0) as i64;
            // A stream that hardly moves over the loop stays where it is.
            if sent > 1e-6 {
                scale = waves as f64 / sent;
            }
            travel.iter_mut().for_each(|x| *x *= scale);
            phase.iter_mut().for_each(|x| *x *= scale);
            phase[nodes - 1] = waves as f64;
            if travel[nodes - 1] <= 0.0 {
                travel[nodes - 1] = before.spacing;
            }
        }
        let reach = stream_reach(params, keys, index, &source.bounds) as f64;
        Timing {
            motion: source.motion.clone(),
            source,
            unit,
            first,
            travel,
            phase,
            before,
            after,
            loop_frames,
            waves,
            scale,
            reach,
        }
    }

    fn gust_strength(&self, keys: &Keys, w: f64) -> f32 {
        let f = keys.timeline_frame(w, Side::At);
        keys.scene_value(SceneField::GustStrength, f, Side::At, 0.0)
    }

    fn last(&self) -> usize {
        self.travel.len() - 1
    }

    /// S(w) at a whole frame of the wind's time.
    fn travel_at(&self, w: i64) -> f64 {
        if self.loop_frames > 0 {
            let q = w.div_euclid(self.loop_frames);
            return self.travel[w.rem_euclid(self.loop_frames) as usize]
                + q as f64 * self.travel[self.last()];
        }
        let i = w - self.first;
        let carried = |w: i64| self.motion.as_ref().map_or(0.0, |m| m.travel(w));
        if i < 0 {
            let b = &self.before;
            b.speed * b.gusts.wind_time(w as f32) as f64 + carried(w)
        } else if i as usize > self.last() {
            let a = &self.after;
            let end = self.first + self.last() as i64;
            self.travel[self.last()]
                + a.speed * (a.gusts.wind_time(w as f32) - a.gusts.wind_time(end as f32)) as f64
                + carried(w)
                - carried(end)
        } else {
            self.travel[i as usize]
        }
    }

    /// Φ where the stream has travelled `s`.
    fn phase_at_travel(&self, s: f64) -> f64 {
        if self.loop_frames > 0 {
            let period = self.travel[self.last()];
            let q = (s / period).floor();
            let (i, t) = locate(&self.travel, s - q * period);
            return q * self.waves as f64 + lerp(self.phase[i], self.phase[i + 1], t);
        }
        let (s0, sn) = (self.travel[0], self.travel[self.last()]);
        if s <= s0 {
            self.phase[0] + (s - s0) / self.before.spacing
        } else if s >= sn {
            self.phase[self.last()] + (s - sn) / self.after.spacing
        } else {
            let (i, t) = locate(&self.travel, s);
            lerp(self.phase[i], self.phase[i + 1], t)
        }
    }

    /// When peak k was born (Φ = k), and how far the stream had travelled then. Outside the
    /// table the time is its nearer end, where the keys hold their values.
    fn birth(&self, k: i64) -> Birth {
        let phi = k as f64;
        if self.loop_frames > 0 {
            let q = k.div_euclid(self.waves);
            let (i, t) = locate(&self.phase, k.rem_euclid(self.waves) as f64);
            return Birth {
                travel: lerp(self.travel[i], self.travel[i + 1], t)
                    + q as f64 * self.travel[self.last()],
                time: (i as f64 + t) + (q * self.loop_frames) as f64,
            };
        }
        let (p0, pn) = (self.phase[0], self.phase[self.last()]);
        let end = (self.first + self.last() as i64) as f64;
        if phi <= p0 {
            Birth {
                travel: self.travel[0] + (phi - p0) * self.before.spacing,
                time: self.first as f64 - 1.0,
            }
        } else if phi >= pn {
            Birth {
                travel: self.travel[self.last()] + (phi - pn) * self.after.spacing,
                time: end + 1.0,
            }
        } else {
            let (i, t) = locate(&self.phase, phi);
            Birth {
                travel: lerp(self.travel[i], self.travel[i + 1], t),
                time: self.first as f64 + i as f64 + t,
            }
        }
    }
}

/// The node interval of ascending `nodes` holding `x`, and where in it: (i, t) with x at
/// nodes[i] + t·(nodes[i + 1] − nodes[i]), t in [0, 1] (0 where the interval is flat). A table of
/// one node gives (0, 0) read as a flat interval of itself.
fn locate(nodes: &[f64], x: f64) -> (usize, f64) {
    if nodes.len() < 2 {
        return (0, 0.0);
    }
    let i = nodes.partition_point(|&n| n <= x).clamp(1, nodes.len() - 1) - 1;
    let width = nodes[i + 1] - nodes[i];
    let t = if width > 0.0 {
        ((x - nodes[i]) / width).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (i, t)
}

fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + t * (b - a)
}

/// What a peak was given at birth, and how far it has travelled.
struct Draw {
    /// The key of its random draws.
    key: i64,
    /// Distance travelled since birth.
    travel: f32,
    /// Its stream's speed at birth (what turns the ramps' frames into distance).
    speed: f32,
    /// The wander at birth (degrees).
    wander: f32,
}

/// Writes the peaks alive at frame `frame` into `out`, ordered by emitter, oldest first. Frames
/// before 0 (which smoothing in time reads) go on back into the pre-roll and beyond.
pub fn peaks_at(
    params: &Params,
    keys: &Keys,
    edits: &CrestEdits,
    streams: &[Stream],
    bounds: &Rect,
    frame: i64,
    out: &mut Vec<LivePeak>,
) {
    out.clear();
    let time = wind_clock(params, frame);
    let shown = keys.timeline_frame(time as f64, Side::At);
    let flutter = keys.scene_value(SceneField::Flutter, shown, Side::At, params.flutter);
    for (index, e) in params.emitters.iter().enumerate() {
        if e.speed <= 0.0 && keys.emitter_track(index, EmitterField::Speed).is_none() {
            // A still wind: one peak at the origin, for ever (its fields as keyed at the frame).
            let still = Draw {
                key: 0,
                travel: 0.0,
                speed: e.speed,
                wander: keys.scene_value(SceneField::Wander, shown, Side::At, params.wander),
            };
            let fields = fields_at(keys, index, e, shown, 1.0);
            push_peak(params, &fields, index, still, flutter, bounds, out);
            continue;
        }
        if let Some(timing) = &streams[index].timing {
            keyed_peaks(params, keys, timing, index, bounds, time, flutter, out);
            continue;
        }
        let (speed, travelled) = streams[index].steady_travel(params, e, time as i64);
        let waves = loop_waves(params, e, travelled_per_loop(params, &streams[index], e));
        let draw = |k: i64, u: f32| Draw {
            key: if waves > 0 { k.rem_euclid(waves) } else { k },
            travel: u,
            speed,
            wander: params.wander,
        };
        let reach = max_travel(e, bounds);
        let first = ((travelled - reach) / e.spacing).ceil() as i64;
        let last = (travelled / e.spacing).floor() as i64;
        for k in first..=last {
            let u = travelled - k as f32 * e.spacing;
            if u >= 0.0 {
                push_peak(params, e, index, draw(k, u), flutter, bounds, out);
            }
        }
    }
    edits.apply(shown, out);
}

/// How far an unkeyed stream travels over one loop: its effective speed over the loop, with the
/// motion's travel (0 without a loop).
fn travelled_per_loop(params: &Params, stream: &Stream, e: &EmitterParams) -> f32 {
    if params.loop_frames == 0 || e.speed <= 0.0 {
        return 0.0;
    }
    let t = params.loop_frames as f32;
    match &stream.motion {
        None => effective_speed(e, params.loop_frames) * t,
        Some(motion) => {
            let (speed, _) = stream.steady_travel(params, e, 0);
            ((speed as f64 - motion.mean_rate()) * t as f64 + motion.loop_travel()) as f32
        }
    }
}

/// How many peaks a loop's stream sends per loop, from how far it travels over one (0: no loop,
/// or a still wind).
fn loop_waves(params: &Params, e: &EmitterParams, per_loop: f32) -> i64 {
    if params.loop_frames > 0 && per_loop > 0.0 {
        (per_loop / e.spacing).round().max(1.0) as i64
    } else {
        0
    }
}

/// The peaks of a stream that keys shape: each takes its emitter's fields (and the wander) as
/// they were at its birth.
#[allow(clippy::too_many_arguments)]
fn keyed_peaks(
    params: &Params,
    keys: &Keys,
    timing: &Timing,
    index: usize,
    bounds: &Rect,
    time: f32,
    flutter: f32,
    out: &mut Vec<LivePeak>,
) {
    let e = &params.emitters[index];
    let now = timing.travel_at(time as i64);
    let first = timing.phase_at_travel(now - timing.reach).ceil() as i64;
    let last = timing.phase_at_travel(now).floor() as i64;
    for k in first..=last {
        let birth = timing.birth(k);
        let travel = now - birth.travel;
        if travel < 0.0 {
            continue;
        }
        let f = keys.timeline_frame(birth.time, Side::At);
        let born = fields_at(keys, index, e, f, timing.scale as f32);
        let draw = Draw {
            key: if timing.waves > 0 {
                k.rem_euclid(timing.waves)
            } else {
                k
            },
            travel: travel as f32,
            speed: born.speed,
            wander: keys.scene_value(SceneField::Wander, f, Side::At, params.wander),
        };
        push_peak(params, &born, index, draw, flutter, bounds, out);
    }
}

/// Emitter `index`'s fields as its keys give them at timeline frame `frame` (its own where not
/// keyed), its speed times `scale` (a loop's factor).
fn fields_at(
    keys: &Keys,
    index: usize,
    e: &EmitterParams,
    frame: f32,
    scale: f32,
) -> EmitterParams {
    if keys.is_empty() {
        return e.clone();
    }
    let at = |field, own| keys.emitter_value(index, field, frame, Side::At, own);
    EmitterParams {
        origin: at(EmitterField::Origin, e.origin),
        direction: at(EmitterField::Direction, e.direction),
        speed: at(EmitterField::Speed, [e.speed, 0.0])[0] * scale,
        spacing: at(EmitterField::Spacing, [e.spacing, 0.0])[0],
        height: at(EmitterField::Height, e.height),
        weight: at(EmitterField::Weight, e.weight),
        ..e.clone()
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

/// [`max_travel`] over every value keys give emitter `index`'s origin, weight and spacing.
fn stream_reach(params: &Params, keys: &Keys, index: usize, bounds: &Rect) -> f32 {
    let e = &params.emitters[index];
    let origins = keys.emitter_extremes(index, EmitterField::Origin, e.origin);
    let weight = keys
        .emitter_extremes(index, EmitterField::Weight, e.weight)
        .map(|w| w[1])
        .fold(f32::MIN, f32::max);
    let spacing = keys
        .emitter_extremes(index, EmitterField::Spacing, [e.spacing, 0.0])
        .map(|s| s[0])
        .fold(f32::MIN, f32::max);
    origins
        .map(|origin| {
            let widest = EmitterParams {
                origin,
                weight: [weight, weight],
                spacing,
                ..e.clone()
            };
            max_travel(&widest, bounds)
        })
        .fold(0.0, f32::max)
}

fn push_peak(
    params: &Params,
    e: &EmitterParams,
    index: usize,
    draw: Draw,
    flutter_amount: f32,
    bounds: &Rect,
    out: &mut Vec<LivePeak>,
) {
    let (u, speed) = (draw.travel, draw.speed);
    let mut rng = SplitMix64::new(peak_seed(params.seed, index, draw.key));
    let side = rng.range(-e.jitter, e.jitter);
    let height = rng.range(e.height[0], e.height[1]);
    let weight = rng.range(e.weight[0], e.weight[1]);
    let wander = rng.range(-1.0, 1.0) * draw.wander.to_radians();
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
    let flutter = flutter_amount * libm::sinf(flutter_phase);
    out.push(LivePeak {
        pos: origin + d * u,
        height: height * life * (1.0 + flutter),
        weight: weight * (1.0 + 0.5 * flutter_amount * libm::sinf(flutter_phase + 1.9)),
        emitter: index as u16,
        life,
        travel: u,
        direction: d,
        spacing: e.spacing,
        key: draw.key,
    });
}

/// An upper estimate of how many peaks the emitters keep alive at once on a pattern with this box
/// (saturating: a box too large for the count gives `usize::MAX`, which every cap refuses), over
/// every value their keys give them.
pub fn peak_budget(params: &Params, bounds: &Rect) -> usize {
    let keys = Keys::new(params);
    params
        .emitters
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let still = e.speed <= 0.0 && keys.emitter_track(i, EmitterField::Speed).is_none();
            if still {
                1
            } else {
                let spacing = keys
                    .emitter_extremes(i, EmitterField::Spacing, [e.spacing, 0.0])
                    .map(|s| s[0])
                    .fold(f32::MAX, f32::min);
                // `as` saturates (and takes NaN to 0, which a finite box never gives).
                ((stream_reach(params, &keys, i, bounds) / spacing).ceil() as usize)
                    .saturating_add(2)
            }
        })
        .fold(0, usize::saturating_add)
}
