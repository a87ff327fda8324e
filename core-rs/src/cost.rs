//! What a scene costs to compute, estimated from its parameters and the cape's size alone, and
//! the budget [`crate::check_params`] holds every scene to.
//!
//! The estimate counts *operations*, in the unit of one vertex-peak step of the paper profile's
//! fan search (a few nanoseconds natively), with the other parts of a frame weighed against it
//! from measurements (RELIABILITY.md, "Core cost budget"):
//!
//! - a raw frame (steps 1–4 of the pipeline) costs [`PER_PEAK`] per peak (its stream, the
//!   free-edge rule, its cell of the power diagram), plus, for the paper profile, V × (P +
//!   [`PAPER_PER_VERTEX`]) (every vertex finds its cell and searches its fan), or, for the smooth
//!   profile, [`SMOOTH_PER_PEAK`] per peak (its crest and valleys added to the grid's nodes);
//! - the frame shown (reading the field, positions, the body, normals) costs
//!   [`SHOWN_PER_VERTEX`] per vertex;
//! - a step computes one raw frame and the frame shown; a seek computes the 6r + 1 raw frames
//!   that smoothing in time averages (r the filter's box radius), then the frame shown.
//!
//! P is the same estimate of the peaks alive at once that the peak cap uses (an upper bound:
//! every stream's peaks over its longest path across the pattern).

use crate::emitter;
use crate::geometry::Rect;
use crate::keys::{EmitterField, Keys};
use crate::params::{EmitterParams, Params, ProfileKind};
use crate::temporal;

/// Operations per peak and raw frame, for either profile: its stream, the free-edge rule, its
/// power-diagram cell.
pub const PER_PEAK: u64 = 1024;
/// The paper profile's per-vertex operations per raw frame besides its fan's peaks (the owner
/// lookup, the fan formula).
pub const PAPER_PER_VERTEX: u64 = 16;
/// The smooth profile's operations per peak and raw frame (its crest's and valleys' disks over
/// the sampling grid's nodes; the grid has at most 64 nodes a side, so this does not grow with
/// the mesh).
pub const SMOOTH_PER_PEAK: u64 = 8192;
/// Operations per vertex of the frame shown: the field read back, positions, the body, normals.
pub const SHOWN_PER_VERTEX: u64 = 16;

/// The most operations a seek may cost: about two seconds natively, a few in WebAssembly.
pub const SEEK_BUDGET: u64 = 400_000_000;
/// The most operations a step (one frame of playback) may cost: a few frames per second at worst.
pub const STEP_BUDGET: u64 = 40_000_000;

/// How many vertices the cape the parameters animate has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CapeSize {
    /// Billow's default cape, built at the parameters' `resolution` (about that many vertices).
    Default,
    /// A cape of this many vertices that `resolution` does not change (an imported cape, or a
    /// template an [`crate::Animation`] already holds).
    Fixed(usize),
}

impl CapeSize {
    fn vertices(self, params: &Params) -> u64 {
        match self {
            CapeSize::Default => params.resolution as u64,
            CapeSize::Fixed(n) => n as u64,
        }
    }
}

/// A scene's estimated cost, in operations (see the module's documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SceneCost {
    /// Vertices of the cape.
    pub vertices: u64,
    /// Peaks alive at once, at most (the peak cap's estimate).
    pub peaks: u64,
    /// The smoothing filter's box radius r in frames (0: no smoothing in time).
    pub radius: u64,
    /// One raw frame (steps 1–4).
    pub raw_frame: u64,
    /// One step: a raw frame and the frame shown.
    pub step: u64,
    /// One seek: 6r + 1 raw frames and the frame shown.
    pub seek: u64,
}

impl SceneCost {
    /// The cost of animating a cape of `cape`'s size, with a pattern of bounding box `bounds`,
    /// under `params` (which need not be valid: every product saturates).
    pub fn of(params: &Params, bounds: Rect, cape: CapeSize) -> SceneCost {
        let vertices = cape.vertices(params);
        let peaks = emitter::peak_budget(params, &bounds) as u64;
        let radius = smoothing_radius(params) as u64;
        let profile = match params.profile {
            ProfileKind::Paper => vertices.saturating_mul(peaks.saturating_add(PAPER_PER_VERTEX)),
            ProfileKind::Smooth => peaks.saturating_mul(SMOOTH_PER_PEAK),
        };
        let raw_frame = peaks.saturating_mul(PER_PEAK).saturating_add(profile);
        let shown = vertices.saturating_mul(SHOWN_PER_VERTEX);
        let window = 6 * radius + 1;
        SceneCost {
            vertices,
            peaks,
            radius,
            raw_frame,
            step: raw_frame.saturating_add(shown),
            seek: raw_frame.saturating_mul(window).saturating_add(shown),
        }
    }

    /// True when both the seek and the step are within their budgets.
    pub fn within_budget(&self) -> bool {
        self.seek <= SEEK_BUDGET && self.step <= STEP_BUDGET
    }

    /// How far over its budget the scene is: the larger of seek / [`SEEK_BUDGET`] and
    /// step / [`STEP_BUDGET`] (at most 1 within budget).
    pub fn load(&self) -> f64 {
        (self.seek as f64 / SEEK_BUDGET as f64).max(self.step as f64 / STEP_BUDGET as f64)
    }
}

/// The smoothing filter's box radius for these parameters: `timeSmoothing` times the fastest
/// emitter's wave period (spacing / speed frames, with a loop's adjusted speeds).
pub(crate) fn smoothing_radius(params: &Params) -> usize {
    temporal::radius_for(params.time_smoothing, wave_period(params))
}

/// Frames one wave of the fastest emitter takes to pass (at the fastest speed and smallest
/// spacing its keys give it); infinite when no wind blows.
pub(crate) fn wave_period(params: &Params) -> f32 {
    let keys = Keys::new(params);
    let fastest = params
        .emitters
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let extreme = |field, pick: fn(f32, f32) -> f32, own: f32| {
                keys.emitter_extremes(i, field, [own, 0.0])
                    .map(|v| v[0])
                    .fold(own, pick)
            };
            let quickest = EmitterParams {
                speed: extreme(EmitterField::Speed, f32::max, e.speed),
                spacing: extreme(EmitterField::Spacing, f32::min, e.spacing),
                ..e.clone()
            };
            emitter::effective_speed(&quickest, params.loop_frames) / quickest.spacing
        })
        .fold(0.0f32, f32::max);
    1.0 / fastest
}

/// One field a user can change to make a scene cheaper, with what that change is in words.
#[derive(Clone, Debug, PartialEq)]
pub struct CostRelief {
    /// The field's path, e.g. `resolution` or `emitters[2].spacing`.
    pub field: String,
    /// What to do, e.g. "lower the mesh resolution".
    pub advice: String,
}

/// Of the fields that drive the cost and differ from the default scene's, the one whose reset to
/// its default lowers the cost the most: resetting it (as the link reader repairs a rejected
/// field) always makes the scene cheaper. `emitters` (fewer emitters) when no single field helps.
pub fn relief(params: &Params, bounds: Rect, cape: CapeSize) -> CostRelief {
    let defaults = Params::default();
    let now = SceneCost::of(params, bounds, cape).load();
    let mut best: Option<(f64, CostRelief)> = None;
    let mut consider = |changed: Params, field: String, advice: String| {
        let load = SceneCost::of(&changed, bounds, cape).load();
        if load < now && best.as_ref().is_none_or(|(b, _)| load < *b) {
            best = Some((load, CostRelief { field, advice }));
        }
    };
    if cape == CapeSize::Default && params.resolution != defaults.resolution {
        let advice = direction(params.resolution as f32, defaults.resolution as f32);
        consider(
            Params {
                resolution: defaults.resolution,
                ..params.clone()
            },
            "resolution".into(),
            format!("{advice} the mesh resolution"),
        );
    }
    if params.profile != defaults.profile {
        consider(
            Params {
                profile: defaults.profile,
                ..params.clone()
            },
            "profile".into(),
            "use the smooth profile".into(),
        );
    }
    if params.time_smoothing != defaults.time_smoothing {
        let advice = direction(params.time_smoothing, defaults.time_smoothing);
        consider(
            Params {
                time_smoothing: defaults.time_smoothing,
                ..params.clone()
            },
            "timeSmoothing".into(),
            format!("{advice} the smoothing in time"),
        );
    }
    for i in 0..params.emitters.len() {
        let default = default_emitter(&defaults, i);
        let e = &params.emitters[i];
        for (name, value, default_value) in [
            ("spacing", e.spacing, default.spacing),
            ("speed", e.speed, default.speed),
        ] {
            if value == default_value {
                continue;
            }
            let mut changed = params.clone();
            let target = &mut changed.emitters[i];
            match name {
                "spacing" => target.spacing = default_value,
                _ => target.speed = default_value,
            }
            let advice = direction(value, default_value);
            consider(
                changed,
                format!("emitters[{i}].{name}"),
                format!("{advice} the {name} of emitters[{i}]"),
            );
        }
    }
    best.map(|(_, r)| r).unwrap_or_else(|| CostRelief {
        field: "emitters".into(),
        advice: "remove an emitter".into(),
    })
}

/// The default scene's emitter at `index`, as the link reader picks it: its own, or its last
/// for an index past its list.
fn default_emitter(defaults: &Params, index: usize) -> &EmitterParams {
    &defaults.emitters[index.min(defaults.emitters.len() - 1)]
}

fn direction(from: f32, to: f32) -> &'static str {
    if to < from {
        "lower"
    } else {
        "raise"
    }
}
