//! Emitters and the streams of peaks they send across the cloth (SPEC §2).

use crate::params::{EmitterParams, MAX_PEAKS};
use crate::power_diagram::Rect;
use crate::rng::SplitMix64;
use glam::Vec2;

/// A peak as the simulation keeps it: a [`crate::Peak`] plus where it came from and its age.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LivePeak {
    /// Position in material space.
    pub pos: Vec2,
    /// Height drawn at birth.
    pub height: f32,
    /// Weight drawn at birth.
    pub weight: f32,
    /// Index of the emitter that spawned it.
    pub emitter: u16,
    /// Frames since birth.
    pub age: u32,
}

/// The running state of one emitter.
#[derive(Clone, Debug)]
pub struct EmitterState {
    rng: SplitMix64,
    /// Where the most recent peak is now, if it has spawned one.
    last: Option<Vec2>,
}

impl EmitterState {
    /// Emitter `index` of a scene with `seed`: each has its own stream of draws.
    pub fn new(seed: u32, index: usize) -> Self {
        Self {
            rng: SplitMix64::for_stream(seed, index as u32),
            last: None,
        }
    }
}

/// One frame of the streams (SPEC §2): every peak moves by σ·d of its emitter; an emitter whose
/// most recent peak is farther than th from its origin (or that has none) spawns a peak at the
/// origin, shifted sideways by up to the jitter, with height and weight drawn uniformly from its
/// ranges (draws in this order: jitter, height, weight); peaks that have left the pattern's box by
/// more than their weight, and are moving away from it, are removed.
///
/// Removal waits for a peak to move away so that an emitter placed outside the box, pointing in,
/// keeps its peaks until they arrive.
pub fn advance(
    emitters: &[EmitterParams],
    states: &mut [EmitterState],
    peaks: &mut Vec<LivePeak>,
    bounds: &Rect,
) {
    for peak in peaks.iter_mut() {
        let e = &emitters[peak.emitter as usize];
        peak.pos += e.unit_direction() * e.step;
        peak.age += 1;
    }
    peaks.retain(|peak| {
        let e = &emitters[peak.emitter as usize];
        let nearest = peak.pos.clamp(bounds.min, bounds.max);
        let outside = (peak.pos - nearest).length() > peak.weight;
        let moving_away = (peak.pos - nearest).dot(e.unit_direction()) >= 0.0;
        !(outside && moving_away)
    });
    for (index, (e, state)) in emitters.iter().zip(states.iter_mut()).enumerate() {
        let d = e.unit_direction();
        if let Some(last) = state.last.as_mut() {
            *last += d * e.step;
        }
        let origin = Vec2::from(e.origin);
        let due = state
            .last
            .is_none_or(|last| (last - origin).length() > e.spacing);
        if due && peaks.len() < MAX_PEAKS {
            let side = state.rng.range(-e.jitter, e.jitter);
            let height = state.rng.range(e.height[0], e.height[1]);
            let weight = state.rng.range(e.weight[0], e.weight[1]);
            let pos = origin + d.perp() * side;
            state.last = Some(pos);
            peaks.push(LivePeak {
                pos,
                height,
                weight,
                emitter: index as u16,
                age: 0,
            });
        }
    }
}

/// An upper estimate of how many peaks the emitters keep alive at once on a pattern with this box.
pub fn peak_budget(emitters: &[EmitterParams], bounds: &Rect) -> usize {
    let half_diagonal = 0.5 * (bounds.max - bounds.min).length();
    let centre = 0.5 * (bounds.min + bounds.max);
    emitters
        .iter()
        .map(|e| {
            // A peak lives at most from its origin to beyond the far side of the box.
            let reach =
                (Vec2::from(e.origin) - centre).length() + half_diagonal + e.weight[1] + e.spacing;
            let gap = e.spacing.max(e.step);
            if e.step <= 0.0 {
                1
            } else {
                (reach / gap).ceil() as usize + 1
            }
        })
        .sum()
}
