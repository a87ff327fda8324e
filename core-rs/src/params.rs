//! Every control a user has over the animation (docs/model.md §2, §5, §6), with its limits.
//!
//! `Params` is plain data that (de)serialises with serde in camelCase, the form links and the web
//! app use. Nothing here trusts its input: [`Params::validate`] names the first bad field.

use crate::crest_edit::CrestEdit;
use crate::keys::Track;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The most emitters a scene may have.
pub const MAX_EMITTERS: usize = 8;
/// The most peaks alive at once, over all emitters; [`crate::Animation::new`] rejects a scene whose
/// emitters would exceed it on its template.
pub const MAX_PEAKS: usize = 1024;

/// The longest clip name a scene may give (characters).
pub const MAX_CLIP_NAME: usize = 256;

/// Which displacement profile turns peaks and valleys into offsets (docs/model.md §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub enum ProfileKind {
    /// Billow's seam-free profile (the default): continuous with continuous slope everywhere and
    /// in time; see the `profile::smooth` module.
    #[default]
    Smooth,
    /// The paper's profile with the errata reading of docs/model.md §4; it has seams across fan
    /// rays.
    Paper,
}

/// One emitter: the arrow that spawns a stream of peaks (docs/model.md §2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct EmitterParams {
    /// Where peaks are born, in material space (metres).
    pub origin: [f32; 2],
    /// Which way the peaks travel; any non-zero vector; only its direction counts.
    pub direction: [f32; 2],
    /// Metres the peaks travel per frame (σ). Read from `step` too, the name older links and
    /// recipes use.
    #[serde(alias = "step")]
    pub speed: f32,
    /// Distance between consecutive peaks (th, the wavelength).
    pub spacing: f32,
    /// Range the peaks' heights are drawn from, `[min, max]` in metres (R_h).
    pub height: [f32; 2],
    /// Range the peaks' weights (crest radius) are drawn from, `[min, max]` in metres (R_w).
    pub weight: [f32; 2],
    /// Peaks are born up to this far to either side of the origin, across the direction (metres).
    /// It keeps one emitter's stream from being exactly collinear.
    #[serde(default)]
    pub jitter: f32,
    /// How far the crests stretch across the direction, as the ratio of their extent across to
    /// their extent along it: 1 draws round crests (the paper's), up to 4 folds running across
    /// the cloth (docs/model.md §9.8; the smooth profile only).
    #[serde(default = "round_crests")]
    pub ridge: f32,
}

fn round_crests() -> f32 {
    1.0
}

/// All parameters of an animation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct Params {
    /// Seed of every random draw; the same seed gives the same frames, bit for bit.
    pub seed: u32,
    /// The emitters, 1 to [`MAX_EMITTERS`].
    pub emitters: Vec<EmitterParams>,
    /// Geodesic distance from the pinned vertices over which deformability rises from 0 to 1
    /// (docs/model.md §5).
    pub pin_radius: f32,
    /// How near the free edges a peak or valley must be for the free-edge rule to act
    /// (docs/model.md §6).
    pub free_edge_distance: f32,
    /// How much the free-edge rule raises height and weight at the edge: 0 turns it off
    /// (docs/model.md §6).
    pub free_edge_strength: f32,
    /// Frames per second of playback and export.
    pub frame_rate: f32,
    /// Frames simulated before frame 0, so that frame 0 is already in motion.
    pub preroll_frames: u32,
    /// The displacement profile.
    #[serde(default)]
    pub profile: ProfileKind,
    /// Target vertex count of the default cape mesh.
    pub resolution: u32,
    /// Gusts: how much the wind's speed varies, as a fraction of each emitter's speed (0 = steady).
    pub gust_strength: f32,
    /// Gusts: the typical time between gusts, in frames.
    pub gust_period: f32,
    /// Each peak travels in its emitter's direction turned by up to this many degrees either way.
    pub wander: f32,
    /// Living peaks: frames over which a newborn peak grows from nothing (0 = born full).
    pub grow_in: f32,
    /// Living peaks: frames over which a peak fades before it leaves (0 = leaves full).
    pub decay: f32,
    /// Living peaks: how much heights (and half as much weights) flutter over a peak's life.
    pub flutter: f32,
    /// Living peaks: frames of one flutter cycle (at the emitter's speed).
    pub flutter_period: f32,
    /// A seamless loop of this many frames (frame T is frame 0, bit for bit); 0 for none. Speeds
    /// are adjusted so that a whole number of spacings fits the loop.
    pub loop_frames: u32,
    /// Keep the cloth outside the avatar's body proxy (default cape only).
    pub collision: bool,
    /// Smoothing in time, as a fraction of the fastest emitter's wave period (spacing / speed
    /// frames): each vertex's field is averaged over the frames around it with a bell-shaped
    /// kernel about this wide (σ), see the `temporal` module. 0 turns it off (the profile as is).
    pub time_smoothing: f32,
    /// Fill: how far the wind swings the cape's free part away from the body, smoothly from the
    /// pins (docs/model.md §17): 0 hangs it as it is, 1 swings its lower half out by 60°, gusts
    /// swing it further and back, never past 80°.
    pub fill: f32,
    /// The avatar's clip the character plays (docs/model.md §21): the cape rides its skeleton and
    /// the movement adds apparent wind. Empty (the default): the character
    /// stands still. The mannequin's clips are built in (`Walk`); an avatar's are its file's.
    pub clip: String,
    /// Motion response: how much of the character's speed (the chest's, with the clip's travel)
    /// becomes extra speed along every emitter, and how much it lifts the cape's free part away
    /// from the body against the motion (docs/model.md §21). 0 rides the skeleton without wind.
    pub motion_response: f32,
    /// Keyframes: the fields that change over the shot, a track each (docs/model.md §18). A keyed
    /// field's own value above is what it shows where no key reaches.
    pub tracks: Vec<Track>,
    /// Crest edits: peaks moved, raised or widened at a frame (docs/model.md §19). Left out of
    /// the JSON when there are none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    #[cfg_attr(feature = "ts", ts(optional = nullable))]
    pub crest_edits: Vec<CrestEdit>,
}

/// The inclusive range a numeric field accepts, with how a user interface shows it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct FieldLimit {
    /// The field's path, e.g. `"pinRadius"` or `"emitters[].spacing"` (`[]`: any emitter; a pair
    /// such as `"emitters[].height"` is limited at both ends).
    pub path: &'static str,
    /// Smallest accepted value.
    pub min: f64,
    /// Largest accepted value.
    pub max: f64,
    /// A sensible slider increment.
    pub increment: f64,
    /// The field holds whole numbers only.
    pub integer: bool,
    /// What a user interface calls it.
    pub label: &'static str,
    /// Unit, `""` for none.
    pub unit: &'static str,
    /// The group a user interface shows it in, e.g. `"Cape"`.
    pub group: &'static str,
}

/// A field that takes one of a few values rather than a number.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct FieldChoice {
    /// The field's path, e.g. `"profile"`.
    pub path: &'static str,
    /// Every value the field accepts, the default first.
    pub options: &'static [ChoiceValue],
    /// What a user interface calls it.
    pub label: &'static str,
    /// The group a user interface shows it in.
    pub group: &'static str,
}

/// One value a [`FieldChoice`] accepts, as it reads in JSON.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(untagged)]
pub enum ChoiceValue {
    /// A displacement profile.
    Profile(ProfileKind),
    /// A switch.
    Flag(bool),
}

/// A real-valued field.
const fn real(
    path: &'static str,
    (min, max, increment): (f64, f64, f64),
    label: &'static str,
    unit: &'static str,
    group: &'static str,
) -> FieldLimit {
    FieldLimit {
        path,
        min,
        max,
        increment,
        integer: false,
        label,
        unit,
        group,
    }
}

/// A whole-number field (a u32): its increment is 1 or a multiple of it.
const fn whole(
    path: &'static str,
    (min, max, increment): (f64, f64, f64),
    label: &'static str,
    unit: &'static str,
    group: &'static str,
) -> FieldLimit {
    FieldLimit {
        integer: true,
        ..real(path, (min, max, increment), label, unit, group)
    }
}

const ANIMATION: &str = "Animation";
const CAPE: &str = "Cape";
const MOTION: &str = "Motion";
const WIND: &str = "Wind";

/// The accepted range of every numeric field. User interfaces draw their sliders from this table
/// and validation checks against it, so the two can never disagree.
pub const FIELD_LIMITS: &[FieldLimit] = &[
    whole("seed", (0.0, 4294967295.0, 1.0), "Seed", "", ANIMATION),
    real("pinRadius", (0.0, 2.0, 0.005), "Pin radius", "m", CAPE),
    real(
        "freeEdgeDistance",
        (0.0, 1.0, 0.005),
        "Free-edge distance",
        "m",
        CAPE,
    ),
    real(
        "freeEdgeStrength",
        (0.0, 2.0, 0.01),
        "Free-edge strength",
        "",
        CAPE,
    ),
    real(
        "frameRate",
        (1.0, 240.0, 1.0),
        "Frame rate",
        "fps",
        ANIMATION,
    ),
    whole(
        "prerollFrames",
        (0.0, 5000.0, 1.0),
        "Pre-roll",
        "frames",
        ANIMATION,
    ),
    whole(
        "resolution",
        (100.0, 200000.0, 100.0),
        "Mesh resolution",
        "vertices",
        CAPE,
    ),
    real(
        "emitters[].origin",
        (-100.0, 100.0, 0.005),
        "Origin",
        "m",
        WIND,
    ),
    real(
        "emitters[].direction",
        (-1.0e6, 1.0e6, 0.01),
        "Direction",
        "",
        WIND,
    ),
    real(
        "emitters[].speed",
        (0.0, 0.2, 0.0005),
        "Speed",
        "m/frame",
        WIND,
    ),
    real(
        "emitters[].spacing",
        (0.02, 5.0, 0.005),
        "Spacing",
        "m",
        WIND,
    ),
    real("emitters[].height", (-0.5, 0.5, 0.001), "Height", "m", WIND),
    real("emitters[].weight", (0.0, 3.0, 0.005), "Weight", "m", WIND),
    real("emitters[].jitter", (0.0, 1.0, 0.001), "Jitter", "m", WIND),
    real("emitters[].ridge", (1.0, 4.0, 0.05), "Ridge", "", WIND),
    real(
        "gustStrength",
        (0.0, 0.9, 0.01),
        "Gust strength",
        "",
        MOTION,
    ),
    real(
        "gustPeriod",
        (10.0, 3000.0, 1.0),
        "Gust period",
        "frames",
        MOTION,
    ),
    real("wander", (0.0, 60.0, 0.5), "Wander", "°", MOTION),
    real("growIn", (0.0, 600.0, 1.0), "Grow in", "frames", MOTION),
    real("decay", (0.0, 600.0, 1.0), "Decay", "frames", MOTION),
    real("flutter", (0.0, 0.5, 0.01), "Flutter", "", MOTION),
    real(
        "flutterPeriod",
        (4.0, 1000.0, 1.0),
        "Flutter period",
        "frames",
        MOTION,
    ),
    real("fill", (0.0, 1.0, 0.01), "Fill", "", MOTION),
    real(
        "motionResponse",
        (0.0, 2.0, 0.01),
        "Motion response",
        "",
        MOTION,
    ),
    whole(
        "loopFrames",
        (0.0, 20000.0, 1.0),
        "Loop length",
        "frames",
        ANIMATION,
    ),
    real(
        "timeSmoothing",
        (0.0, 0.25, 0.01),
        "Smoothing in time",
        "periods",
        MOTION,
    ),
];

/// Every field that is a choice rather than a number.
pub const FIELD_CHOICES: &[FieldChoice] = &[
    FieldChoice {
        path: "profile",
        options: &[
            ChoiceValue::Profile(ProfileKind::Smooth),
            ChoiceValue::Profile(ProfileKind::Paper),
        ],
        label: "Profile",
        group: CAPE,
    },
    FieldChoice {
        path: "collision",
        options: &[ChoiceValue::Flag(true), ChoiceValue::Flag(false)],
        label: "Body collision",
        group: CAPE,
    },
];

/// Looks a field's limits up by path.
pub fn field_limit(path: &str) -> &'static FieldLimit {
    FIELD_LIMITS
        .iter()
        .find(|l| l.path == path)
        .expect("every validated field has a row in FIELD_LIMITS")
}

/// Why parameters were rejected. The `field` is the path a user sees, e.g. `emitters[1].height`.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamsError {
    /// A number is NaN or infinite.
    NotFinite {
        /// The field's path.
        field: String,
    },
    /// A number is outside its accepted range.
    OutOfRange {
        /// The field's path.
        field: String,
        /// The value given.
        value: f64,
        /// Smallest accepted value.
        min: f64,
        /// Largest accepted value.
        max: f64,
    },
    /// A `[min, max]` pair has min > max.
    MinAboveMax {
        /// The field's path.
        field: String,
    },
    /// A direction of length zero.
    ZeroDirection {
        /// The field's path.
        field: String,
    },
    /// No emitters, or more than [`MAX_EMITTERS`].
    EmitterCount {
        /// How many were given.
        count: usize,
    },
    /// The emitters would keep more than [`MAX_PEAKS`] peaks alive on this template.
    TooManyPeaks {
        /// The estimate.
        estimate: usize,
    },
    /// The scene would cost more to compute than [`crate::cost::SEEK_BUDGET`] per seek or
    /// [`crate::cost::STEP_BUDGET`] per step; `field` is the one to change (its default makes the
    /// scene cheaper, see [`crate::cost::relief`]).
    TooCostly {
        /// The field to change, e.g. `resolution`, `timeSmoothing`, `emitters[2].spacing`.
        field: String,
        /// What to do with it, e.g. "lower the mesh resolution".
        advice: String,
        /// The estimated operations per seek.
        seek: u64,
        /// The estimated operations per step.
        step: u64,
    },
    /// A value that breaks a rule of its own (a keyframe track's), said in words.
    Invalid {
        /// The field's path, e.g. `tracks[0].keys[2].frame`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The JSON could not be read as parameters.
    Json {
        /// The path of the value that could not be read, e.g. `emitters[0].height`; `None` when
        /// the text is not a parameters object at all.
        field: Option<String>,
        /// What was wrong, naming the field (or `parameters`) first.
        message: String,
    },
}

impl ParamsError {
    /// The path of the field to blame, as [`FIELD_LIMITS`] spells it but with indices:
    /// `seed`, `emitters[1].spacing`, `emitters[0].height[1]` (one end of a pair), `emitters`
    /// for the emitter count and the peak budget; the field to change for the cost budget. `None` only for JSON that is not a parameters
    /// object. The [`Display`](fmt::Display) text starts with this path and `": "`.
    pub fn field(&self) -> Option<&str> {
        match self {
            ParamsError::NotFinite { field }
            | ParamsError::OutOfRange { field, .. }
            | ParamsError::MinAboveMax { field }
            | ParamsError::ZeroDirection { field }
            | ParamsError::TooCostly { field, .. }
            | ParamsError::Invalid { field, .. } => Some(field),
            ParamsError::EmitterCount { .. } | ParamsError::TooManyPeaks { .. } => Some("emitters"),
            ParamsError::Json { field, .. } => field.as_deref(),
        }
    }
}

impl fmt::Display for ParamsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamsError::NotFinite { field } => write!(f, "{field}: must be a finite number"),
            ParamsError::OutOfRange {
                field,
                value,
                min,
                max,
            } => write!(f, "{field}: {value} is outside [{min}, {max}]"),
            ParamsError::MinAboveMax { field } => {
                write!(f, "{field}: the minimum is larger than the maximum")
            }
            ParamsError::ZeroDirection { field } => {
                write!(f, "{field}: the direction must not be zero")
            }
            ParamsError::EmitterCount { count } => write!(
                f,
                "emitters: {count} given, between 1 and {MAX_EMITTERS} are allowed"
            ),
            ParamsError::TooManyPeaks { estimate } => write!(
                f,
                "emitters: about {estimate} peaks would be alive at once (at most {MAX_PEAKS}); \
                 raise the spacing or remove an emitter"
            ),
            ParamsError::TooCostly {
                field,
                advice,
                seek,
                step,
            } => {
                use crate::cost::{SEEK_BUDGET, STEP_BUDGET};
                let over = if *seek as f64 / SEEK_BUDGET as f64 >= *step as f64 / STEP_BUDGET as f64
                {
                    format!("a seek would take about {seek} operations (at most {SEEK_BUDGET})")
                } else {
                    format!("a frame would take about {step} operations (at most {STEP_BUDGET})")
                };
                write!(
                    f,
                    "{field}: this scene is too costly to compute: {over}; {advice}"
                )
            }
            ParamsError::Invalid { field, reason } => write!(f, "{field}: {reason}"),
            ParamsError::Json { message, .. } => write!(f, "{message}"),
        }
    }
}

impl std::error::Error for ParamsError {}

pub(crate) fn check(field: impl Fn() -> String, path: &str, value: f64) -> Result<(), ParamsError> {
    if !value.is_finite() {
        return Err(ParamsError::NotFinite { field: field() });
    }
    let l = field_limit(path);
    // Compare at the fields' own precision, so that typing the limit itself is accepted.
    let (min, max) = (l.min as f32 as f64, l.max as f32 as f64);
    if value < min || value > max {
        return Err(ParamsError::OutOfRange {
            field: field(),
            value,
            min: l.min,
            max: l.max,
        });
    }
    Ok(())
}

fn check_pair(field: impl Fn() -> String, path: &str, pair: [f32; 2]) -> Result<(), ParamsError> {
    check(|| format!("{}[0]", field()), path, pair[0] as f64)?;
    check(|| format!("{}[1]", field()), path, pair[1] as f64)?;
    if pair[0] > pair[1] {
        return Err(ParamsError::MinAboveMax { field: field() });
    }
    Ok(())
}

impl EmitterParams {
    /// The unit direction (validated parameters never have a zero direction).
    pub fn unit_direction(&self) -> glam::Vec2 {
        glam::Vec2::from(self.direction).normalize_or(glam::Vec2::NEG_Y)
    }

    pub(crate) fn validate(&self, i: usize) -> Result<(), ParamsError> {
        let name = |f: &str| format!("emitters[{i}].{f}");
        check_pair(|| name("origin"), "emitters[].origin", self.origin).or_else(|e| match e {
            // origin is a point, not a range: min > max means nothing there.
            ParamsError::MinAboveMax { .. } => Ok(()),
            e => Err(e),
        })?;
        check(
            || name("direction[0]"),
            "emitters[].direction",
            self.direction[0] as f64,
        )?;
        check(
            || name("direction[1]"),
            "emitters[].direction",
            self.direction[1] as f64,
        )?;
        let d = glam::Vec2::from(self.direction);
        if d.length_squared() < 1e-12 || !d.length_squared().is_finite() {
            return Err(ParamsError::ZeroDirection {
                field: name("direction"),
            });
        }
        check(|| name("speed"), "emitters[].speed", self.speed as f64)?;
        check(
            || name("spacing"),
            "emitters[].spacing",
            self.spacing as f64,
        )?;
        check_pair(|| name("height"), "emitters[].height", self.height)?;
        check_pair(|| name("weight"), "emitters[].weight", self.weight)?;
        check(|| name("jitter"), "emitters[].jitter", self.jitter as f64)?;
        check(|| name("ridge"), "emitters[].ridge", self.ridge as f64)?;
        Ok(())
    }
}

impl Default for Params {
    /// The default scene: two streams of crests falling from above the shoulders to the hem,
    /// tuned on the default cape (a 1.3 m × 1.1 m pattern).
    fn default() -> Self {
        let emitter = |u: f32| EmitterParams {
            origin: [u, 1.2],
            direction: [0.0, -1.0],
            speed: 0.006,
            spacing: 0.32,
            height: [0.035, 0.06],
            weight: [0.2, 0.3],
            jitter: 0.04,
            ridge: 1.0,
        };
        Params {
            seed: 1,
            emitters: vec![emitter(0.38), emitter(0.92)],
            pin_radius: 0.3,
            free_edge_distance: 0.15,
            free_edge_strength: 0.6,
            frame_rate: 30.0,
            preroll_frames: 240,
            profile: ProfileKind::Smooth,
            resolution: 6000,
            gust_strength: 0.3,
            gust_period: 150.0,
            wander: 6.0,
            grow_in: 40.0,
            decay: 30.0,
            flutter: 0.1,
            flutter_period: 45.0,
            loop_frames: 0,
            collision: true,
            time_smoothing: 0.1,
            fill: 0.0,
            clip: String::new(),
            motion_response: 0.25,
            tracks: Vec::new(),
            crest_edits: Vec::new(),
        }
    }
}

impl Params {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamsError> {
        check(|| "seed".into(), "seed", self.seed as f64)?;
        if self.emitters.is_empty() || self.emitters.len() > MAX_EMITTERS {
            return Err(ParamsError::EmitterCount {
                count: self.emitters.len(),
            });
        }
        for (i, e) in self.emitters.iter().enumerate() {
            e.validate(i)?;
        }
        for (name, value) in [
            ("pinRadius", self.pin_radius as f64),
            ("freeEdgeDistance", self.free_edge_distance as f64),
            ("freeEdgeStrength", self.free_edge_strength as f64),
            ("frameRate", self.frame_rate as f64),
            ("prerollFrames", self.preroll_frames as f64),
            ("resolution", self.resolution as f64),
            ("gustStrength", self.gust_strength as f64),
            ("gustPeriod", self.gust_period as f64),
            ("wander", self.wander as f64),
            ("growIn", self.grow_in as f64),
            ("decay", self.decay as f64),
            ("flutter", self.flutter as f64),
            ("flutterPeriod", self.flutter_period as f64),
            ("loopFrames", self.loop_frames as f64),
            ("timeSmoothing", self.time_smoothing as f64),
            ("fill", self.fill as f64),
            ("motionResponse", self.motion_response as f64),
        ] {
            check(|| name.into(), name, value)?;
        }
        if self.clip.chars().count() > MAX_CLIP_NAME {
            return Err(ParamsError::Invalid {
                field: "clip".into(),
                reason: format!("a clip's name is at most {MAX_CLIP_NAME} characters"),
            });
        }
        if self.loop_frames > 0 && self.loop_frames < 2 {
            return Err(ParamsError::OutOfRange {
                field: "loopFrames".into(),
                value: self.loop_frames as f64,
                min: 2.0,
                max: 20000.0,
            });
        }
        crate::keys::validate(self)?;
        crate::crest_edit::validate(self)
    }

    /// Reads parameters from JSON and validates them.
    pub fn from_json(json: &str) -> Result<Params, ParamsError> {
        let de = &mut serde_json::Deserializer::from_str(json);
        let params: Params = serde_path_to_error::deserialize(de).map_err(|e| {
            // A field's path starts with its name; anything else (no path, `?` for text that
            // ended early, `[1]` for a list) is not a parameters object.
            let path = match e.path().iter().next() {
                Some(serde_path_to_error::Segment::Map { .. }) => Some(e.path().to_string()),
                _ => None,
            };
            // serde_json's position ("at line 1 column 19") means nothing to someone editing a
            // field: keep the path and the reason only.
            let inner = e.into_inner().to_string();
            let reason = match inner.rfind(" at line ") {
                Some(cut) => &inner[..cut],
                None => &inner,
            };
            // serde names the Rust type; say what that means for the value.
            let reason = match reason.strip_suffix(", expected u32") {
                Some(value) => format!("{value} (must be a whole number ≥ 0)"),
                None => reason.to_string(),
            };
            ParamsError::Json {
                message: format!("{}: {reason}", path.as_deref().unwrap_or("parameters")),
                field: path,
            }
        })?;
        params.validate()?;
        Ok(params)
    }

    /// The parameters as JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("Params always serialises")
    }
}
