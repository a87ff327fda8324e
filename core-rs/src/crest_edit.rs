//! Crest edits: one peak moved, raised or widened at a frame (docs/model.md §19).
//!
//! An edit belongs to a peak, named by its emitter and its key in the stream (the index its
//! random draws come from, [`crate::LivePeak::key`]), so it follows that peak through any change
//! of parameters that leaves the peak alive at the edited frame. At the edited frame it moves the
//! peak by `offset`, adds `height` to its height (scaled by its life, so that a peak fading in or
//! out fades with its edit) and `weight` to its weight; over `blend` frames either side it eases
//! in and out by a smoothstep, so the peak's path bends instead of jumping. In a loop the edit
//! repeats with it, and its distance in frames is taken round the loop.

use crate::curves::smoothstep;
use crate::emitter::LivePeak;
use crate::keys::past_the_end;
use crate::params::{Params, ParamsError};
use serde::{Deserialize, Serialize};

/// The most crest edits a scene may hold.
pub const MAX_CREST_EDITS: usize = 256;
/// The most frames an edit may ease in and out over.
pub const MAX_BLEND: u32 = 1000;
/// The largest move of a peak, in metres either way.
pub const MAX_OFFSET: f32 = 2.0;
/// The largest change of a peak's height, in metres either way.
pub const MAX_HEIGHT_CHANGE: f32 = 0.5;
/// The largest change of a peak's weight, in metres either way.
pub const MAX_WEIGHT_CHANGE: f32 = 3.0;

/// One peak edited at a frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct CrestEdit {
    /// The emitter whose peak it is.
    pub emitter: u32,
    /// The peak's key in its stream ([`crate::LivePeak::key`]). A number in JSON and TypeScript:
    /// keys stay far below 2⁵³.
    #[cfg_attr(feature = "ts", ts(type = "number"))]
    pub peak: i64,
    /// The timeline frame at which the edit holds in full.
    pub frame: u32,
    /// Frames over which it eases in before `frame` and out after it, 1 to [`MAX_BLEND`].
    pub blend: u32,
    /// How far it moves the peak in material space (metres).
    pub offset: [f32; 2],
    /// What it adds to the peak's height (metres; times the peak's life).
    pub height: f32,
    /// What it adds to the peak's weight (metres; the weight stays at least 0).
    pub weight: f32,
}

/// The crest edits of a scene, ready to apply to a frame's peaks.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CrestEdits {
    edits: Vec<CrestEdit>,
    loop_frames: u32,
}

impl CrestEdits {
    /// The edits of validated `params`.
    pub fn new(params: &Params) -> CrestEdits {
        CrestEdits {
            edits: params.crest_edits.clone(),
            loop_frames: params.loop_frames,
        }
    }

    /// How much edit `e` holds at timeline frame `frame`: 1 at its frame, easing to 0 `blend`
    /// frames either side.
    fn presence(&self, e: &CrestEdit, frame: f32) -> f32 {
        let mut distance = (frame - e.frame as f32).abs();
        if self.loop_frames > 0 {
            distance = distance.min(self.loop_frames as f32 - distance);
        }
        smoothstep(1.0 - distance / e.blend as f32)
    }

    /// Applies the edits that hold at timeline frame `frame` to the peaks of that frame.
    pub fn apply(&self, frame: f32, peaks: &mut [LivePeak]) {
        for e in &self.edits {
            let b = self.presence(e, frame);
            if b <= 0.0 {
                continue;
            }
            let edited = peaks
                .iter_mut()
                .find(|p| p.emitter as u32 == e.emitter && p.key == e.peak);
            if let Some(p) = edited {
                p.pos += b * glam::Vec2::from(e.offset);
                p.height += b * e.height * p.life;
                p.weight = (p.weight + b * e.weight).max(0.0);
            }
        }
    }

    /// True when edit `index`'s peak is not among `peaks`, the peaks of its frame: it then edits
    /// nothing.
    pub fn missing(&self, index: usize, peaks: &[LivePeak]) -> bool {
        let e = &self.edits[index];
        !peaks
            .iter()
            .any(|p| p.emitter as u32 == e.emitter && p.key == e.peak)
    }

    /// The edits.
    pub fn edits(&self) -> &[CrestEdit] {
        &self.edits
    }
}

/// Checks the crest edits of `params` (whose other fields are valid).
pub fn validate(params: &Params) -> Result<(), ParamsError> {
    if params.crest_edits.len() > MAX_CREST_EDITS {
        return Err(ParamsError::Invalid {
            field: "crestEdits".into(),
            reason: format!(
                "{} edits given, at most {MAX_CREST_EDITS} are allowed",
                params.crest_edits.len()
            ),
        });
    }
    for (i, e) in params.crest_edits.iter().enumerate() {
        let invalid = |what: &str, reason: String| ParamsError::Invalid {
            field: format!("crestEdits[{i}].{what}"),
            reason,
        };
        if e.emitter as usize >= params.emitters.len() {
            return Err(invalid(
                "emitter",
                format!(
                    "{} names no emitter (the scene has {})",
                    e.emitter,
                    params.emitters.len()
                ),
            ));
        }
        if let Some(why) = past_the_end(params, e.frame, "an edit") {
            return Err(invalid("frame", why));
        }
        if e.blend == 0 || e.blend > MAX_BLEND {
            return Err(invalid(
                "blend",
                format!("{} frames; between 1 and {MAX_BLEND} are allowed", e.blend),
            ));
        }
        for (what, value, limit) in [
            ("offset[0]", e.offset[0], MAX_OFFSET),
            ("offset[1]", e.offset[1], MAX_OFFSET),
            ("height", e.height, MAX_HEIGHT_CHANGE),
            ("weight", e.weight, MAX_WEIGHT_CHANGE),
        ] {
            if !value.is_finite() {
                return Err(invalid(what, "must be a finite number".into()));
            }
            if value.abs() > limit {
                return Err(invalid(
                    what,
                    format!("{value} is outside [-{limit}, {limit}]"),
                ));
            }
        }
        let same = params.crest_edits[..i]
            .iter()
            .any(|o| o.emitter == e.emitter && o.peak == e.peak && o.frame == e.frame);
        if same {
            return Err(invalid(
                "frame",
                format!(
                    "peak {} of emitter {} is already edited at frame {}",
                    e.peak, e.emitter, e.frame
                ),
            ));
        }
    }
    Ok(())
}
