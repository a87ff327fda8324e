//! Keyframes: parameters that change over the shot (docs/model.md §18).
//!
//! A [`Track`] keys one field: a list of [`Key`]s at timeline frames, each with the value the
//! field takes there and the [`Ease`] of the curve from it to the next key. Before the first key
//! the field holds the first key's value, after the last the last's. In a loop of T frames the
//! keys lie in [0, T] and the curve is read at the frame modulo T.
//!
//! What a keyed value drives depends on the field (docs/model.md §18):
//! - an emitter's speed and spacing, and the gust strength, drive the stream's timing: the
//!   distance a stream has travelled is the integral of its keyed speed (the `emitter` module
//!   tabulates it), so a change of speed never moves a crest already born;
//! - an emitter's origin, direction, height and weight ranges, and the wander, are read at each
//!   peak's birth and kept for its life, so a change never teleports a crest either;
//! - the flutter and the fill are read at the frame shown.

use crate::curves::smoothstep;
use crate::params::{EmitterParams, Params, ParamsError};
use serde::{Deserialize, Serialize};

/// The fields that can be keyed, as [`crate::FIELD_LIMITS`] spells their paths.
pub const KEYABLE_FIELDS: &[&str] = &[
    "emitters[].origin",
    "emitters[].direction",
    "emitters[].speed",
    "emitters[].spacing",
    "emitters[].height",
    "emitters[].weight",
    "gustStrength",
    "wander",
    "flutter",
    "fill",
];

/// The most keys a track may hold.
pub const MAX_KEYS: usize = 256;

/// The last frame a key may sit at (the longest loop's end).
pub const MAX_KEY_FRAME: u32 = 20000;

/// How the curve runs from a key to the next.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub enum Ease {
    /// Holds the key's value until the next key, then jumps.
    Constant,
    /// A straight line to the next key's value.
    Linear,
    /// Eases out of the key and into the next (a smoothstep: flat at both keys).
    #[default]
    Smooth,
}

/// One key: the value a field takes at a frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Key {
    /// The timeline frame (0 is the first frame shown).
    pub frame: u32,
    /// The value: one number, or two for a pair or a point (`[min, max]`, `[x, y]`).
    pub value: Vec<f32>,
    /// How the curve runs from this key to the next.
    #[serde(default)]
    pub ease: Ease,
}

impl Key {
    /// Its value as a pair (the second number 0 for a single one).
    fn pair(&self) -> [f32; 2] {
        [self.value[0], *self.value.get(1).unwrap_or(&0.0)]
    }

    /// True when the key lies before `frame` as read from `side` (at the frame itself: from
    /// [`Side::At`]).
    fn comes_before(&self, frame: f32, side: Side) -> bool {
        match side {
            Side::Before => (self.frame as f32) < frame,
            Side::At => (self.frame as f32) <= frame,
        }
    }
}

/// A track read at frames that mostly increase (a table's nodes): it remembers its segment, so
/// each read moves on by a key or two instead of searching.
pub struct Cursor<'a> {
    track: &'a Track,
    after: usize,
}

impl<'a> Cursor<'a> {
    /// A cursor at the start of `track`.
    pub fn new(track: &'a Track) -> Cursor<'a> {
        Cursor { track, after: 0 }
    }

    /// [`Track::value_at`]'s first number.
    pub fn value_at(&mut self, frame: f32, side: Side) -> f32 {
        let keys = &self.track.keys;
        if self.after > 0 && !keys[self.after - 1].comes_before(frame, side) {
            // Back in time (a loop's wrap): search again.
            self.after = keys.partition_point(|k| k.comes_before(frame, side));
        }
        while self.after < keys.len() && keys[self.after].comes_before(frame, side) {
            self.after += 1;
        }
        self.track.value_in(self.after, frame, false)[0]
    }
}

/// The keys of one field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct Track {
    /// The keyed field with its emitter's index, e.g. `"fill"` or `"emitters[1].speed"`.
    pub field: String,
    /// The keys, in increasing frame order, at least one.
    pub keys: Vec<Key>,
}

/// A keyable field of one emitter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EmitterField {
    /// Where its peaks are born.
    Origin,
    /// Which way they go.
    Direction,
    /// How fast.
    Speed,
    /// How far apart.
    Spacing,
    /// The range of their heights.
    Height,
    /// The range of their weights.
    Weight,
}

const EMITTER_FIELDS: [(&str, EmitterField); 6] = [
    ("origin", EmitterField::Origin),
    ("direction", EmitterField::Direction),
    ("speed", EmitterField::Speed),
    ("spacing", EmitterField::Spacing),
    ("height", EmitterField::Height),
    ("weight", EmitterField::Weight),
];

/// A keyable field of the whole scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneField {
    /// `gustStrength`.
    GustStrength,
    /// `wander`.
    Wander,
    /// `flutter`.
    Flutter,
    /// `fill`.
    Fill,
}

const SCENE_FIELDS: [(&str, SceneField); 4] = [
    ("gustStrength", SceneField::GustStrength),
    ("wander", SceneField::Wander),
    ("flutter", SceneField::Flutter),
    ("fill", SceneField::Fill),
];

/// What a track's `field` names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Keyed {
    /// A field of the scene.
    Scene(SceneField),
    /// A field of emitter `.0`.
    Emitter(usize, EmitterField),
}

impl Keyed {
    /// Reads a track's field, e.g. `"emitters[1].speed"`; `None` when it names nothing keyable.
    pub fn parse(field: &str) -> Option<Keyed> {
        if let Some(&(_, f)) = SCENE_FIELDS.iter().find(|(name, _)| *name == field) {
            return Some(Keyed::Scene(f));
        }
        let rest = field.strip_prefix("emitters[")?;
        let (index, name) = rest.split_once("].")?;
        // Digits only, without a sign or leading zeros: one spelling per field.
        if index.is_empty()
            || !index.bytes().all(|b| b.is_ascii_digit())
            || (index.len() > 1 && index.starts_with('0'))
            || index.len() > 2
        {
            return None;
        }
        let &(_, f) = EMITTER_FIELDS.iter().find(|(n, _)| *n == name)?;
        Some(Keyed::Emitter(index.parse().ok()?, f))
    }

    /// A scene field's path, as [`crate::FIELD_LIMITS`] spells it; an emitter field's name.
    fn limit_path(self) -> &'static str {
        match self {
            Keyed::Scene(f) => SCENE_FIELDS.iter().find(|(_, g)| *g == f).unwrap().0,
            Keyed::Emitter(_, f) => EMITTER_FIELDS.iter().find(|(_, g)| *g == f).unwrap().0,
        }
    }

    /// How many numbers a value holds.
    fn arity(self) -> usize {
        match self {
            Keyed::Emitter(
                _,
                EmitterField::Origin
                | EmitterField::Direction
                | EmitterField::Height
                | EmitterField::Weight,
            ) => 2,
            _ => 1,
        }
    }
}

/// Which side of a key frame a curve is read from: they differ only where a constant key jumps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The value just before the frame.
    Before,
    /// The value at and after it.
    At,
}

impl Track {
    /// The curve at timeline frame `frame` (any real), read from `side`. `direction` interpolates
    /// the angle of the keyed vectors (the shorter way round) and gives unit vectors.
    pub fn value_at(&self, frame: f32, side: Side, direction: bool) -> [f32; 2] {
        let after = self.keys.partition_point(|k| k.comes_before(frame, side));
        self.value_in(after, frame, direction)
    }

    /// The curve at `frame` in the segment that ends at key `after` (0: before the first key;
    /// the key count: after the last).
    fn value_in(&self, after: usize, frame: f32, direction: bool) -> [f32; 2] {
        let keys = &self.keys;
        if after == 0 {
            return keys[0].pair();
        }
        if after == keys.len() {
            return keys[keys.len() - 1].pair();
        }
        let (a, b) = (&keys[after - 1], &keys[after]);
        let t = (frame - a.frame as f32) / (b.frame - a.frame) as f32;
        let s = match a.ease {
            Ease::Constant => 0.0,
            Ease::Linear => t,
            Ease::Smooth => smoothstep(t),
        };
        let (va, vb) = (a.pair(), b.pair());
        if direction {
            let from = libm::atan2f(va[1], va[0]);
            let mut turn = libm::atan2f(vb[1], vb[0]) - from;
            if turn > core::f32::consts::PI {
                turn -= core::f32::consts::TAU;
            } else if turn < -core::f32::consts::PI {
                turn += core::f32::consts::TAU;
            }
            let angle = from + s * turn;
            return [libm::cosf(angle), libm::sinf(angle)];
        }
        [va[0] + s * (vb[0] - va[0]), va[1] + s * (vb[1] - va[1])]
    }

    /// The first and last key frames.
    pub fn span(&self) -> (u32, u32) {
        (self.keys[0].frame, self.keys[self.keys.len() - 1].frame)
    }
}

/// The tracks of a scene, read: which track keys each field.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Keys {
    tracks: Vec<Track>,
    /// Per emitter, per [`EmitterField`] (in `EMITTER_FIELDS` order), the index of its track.
    emitter: Vec<[Option<usize>; 6]>,
    /// Per [`SceneField`] (in `SCENE_FIELDS` order), the index of its track.
    scene: [Option<usize>; 4],
    /// A loop's length (0: none): the curves are read at the frame modulo it.
    loop_frames: u32,
    /// The pre-roll: the wind's clock runs this far ahead of the timeline.
    preroll: u32,
}

fn emitter_slot(f: EmitterField) -> usize {
    EMITTER_FIELDS.iter().position(|(_, g)| *g == f).unwrap()
}

fn scene_slot(f: SceneField) -> usize {
    SCENE_FIELDS.iter().position(|(_, g)| *g == f).unwrap()
}

impl Keys {
    /// The tracks of validated `params`.
    pub fn new(params: &Params) -> Keys {
        let mut keys = Keys {
            tracks: params.tracks.clone(),
            emitter: vec![[None; 6]; params.emitters.len()],
            scene: [None; 4],
            loop_frames: params.loop_frames,
            preroll: params.preroll_frames,
        };
        // Parameters that have not been validated (a cost estimate's) may name fields that do not
        // exist or tracks without keys: those key nothing.
        for (i, track) in params.tracks.iter().enumerate() {
            if track.keys.is_empty() {
                continue;
            }
            match Keyed::parse(&track.field) {
                Some(Keyed::Scene(f)) => keys.scene[scene_slot(f)] = Some(i),
                Some(Keyed::Emitter(e, f)) if e < params.emitters.len() => {
                    keys.emitter[e][emitter_slot(f)] = Some(i)
                }
                _ => {}
            }
        }
        keys
    }

    /// True when no field is keyed.
    pub fn is_empty(&self) -> bool {
        self.tracks.is_empty()
    }

    /// The timeline frame the wind's time `w` (frames since the pre-roll began, as the `emitter`
    /// module counts them) falls on, modulo a loop. Read from [`Side::Before`], a loop's frame 0
    /// is its frame T: the curve's end, where the loop closes.
    pub fn timeline_frame(&self, w: f64, side: Side) -> f32 {
        let frame = w - self.preroll as f64;
        if self.loop_frames > 0 {
            let t = self.loop_frames as f64;
            let f = frame.rem_euclid(t);
            if f == 0.0 && side == Side::Before {
                t as f32
            } else {
                f as f32
            }
        } else {
            frame as f32
        }
    }

    /// Emitter `e`'s track of `field`, if keyed.
    pub fn emitter_track(&self, e: usize, field: EmitterField) -> Option<&Track> {
        self.emitter[e][emitter_slot(field)].map(|i| &self.tracks[i])
    }

    /// The scene's track of `field`, if keyed.
    pub fn scene_track(&self, field: SceneField) -> Option<&Track> {
        self.scene[scene_slot(field)].map(|i| &self.tracks[i])
    }

    /// Emitter `e`'s `field` at timeline frame `frame`, or `value` (its own) when not keyed.
    pub fn emitter_value(
        &self,
        e: usize,
        field: EmitterField,
        frame: f32,
        side: Side,
        value: [f32; 2],
    ) -> [f32; 2] {
        match self.emitter_track(e, field) {
            Some(track) => track.value_at(frame, side, field == EmitterField::Direction),
            None => value,
        }
    }

    /// The scene's `field` at timeline frame `frame`, or `value` when not keyed.
    pub fn scene_value(&self, field: SceneField, frame: f32, side: Side, value: f32) -> f32 {
        match self.scene_track(field) {
            Some(track) => track.value_at(frame, side, false)[0],
            None => value,
        }
    }

    /// The tracks that shape emitter `e`'s stream: its own, the gust strength's and the
    /// wander's.
    pub fn stream_tracks(&self, e: usize) -> impl Iterator<Item = &Track> + '_ {
        let scene = [
            self.scene[scene_slot(SceneField::GustStrength)],
            self.scene[scene_slot(SceneField::Wander)],
        ];
        self.emitter[e]
            .iter()
            .copied()
            .chain(scene)
            .flatten()
            .map(|i| &self.tracks[i])
    }

    /// The first and last key frames of the tracks that shape emitter `e`'s stream, if any.
    pub fn stream_span(&self, e: usize) -> Option<(u32, u32)> {
        self.stream_tracks(e)
            .map(Track::span)
            .reduce(|(a, b), (c, d)| (a.min(c), b.max(d)))
    }

    /// Every value emitter `e`'s `field` takes at a key, and its own.
    pub fn emitter_extremes(
        &self,
        e: usize,
        field: EmitterField,
        own: [f32; 2],
    ) -> impl Iterator<Item = [f32; 2]> + '_ {
        let keyed = self
            .emitter_track(e, field)
            .into_iter()
            .flat_map(|t| t.keys.iter().map(Key::pair));
        std::iter::once(own).chain(keyed)
    }
}

/// `params` as they stand at timeline frame `frame`: every keyed field takes its curve's value
/// there (the tracks are kept). What a panel shows at a frame.
pub fn params_at(params: &Params, frame: f32) -> Params {
    let keys = Keys::new(params);
    let frame = if params.loop_frames > 0 {
        frame.rem_euclid(params.loop_frames as f32)
    } else {
        frame
    };
    let mut out = params.clone();
    for (i, e) in out.emitters.iter_mut().enumerate() {
        let at = |f, own| keys.emitter_value(i, f, frame, Side::At, own);
        e.origin = at(EmitterField::Origin, e.origin);
        e.direction = at(EmitterField::Direction, e.direction);
        e.speed = at(EmitterField::Speed, [e.speed, 0.0])[0];
        e.spacing = at(EmitterField::Spacing, [e.spacing, 0.0])[0];
        e.height = at(EmitterField::Height, e.height);
        e.weight = at(EmitterField::Weight, e.weight);
    }
    let at = |f, own| keys.scene_value(f, frame, Side::At, own);
    out.gust_strength = at(SceneField::GustStrength, params.gust_strength);
    out.wander = at(SceneField::Wander, params.wander);
    out.flutter = at(SceneField::Flutter, params.flutter);
    out.fill = at(SceneField::Fill, params.fill);
    out
}

/// Checks the tracks of `params` (whose other fields are valid): each names a keyable field of an
/// emitter that exists, at most once; its keys are 1 to [`MAX_KEYS`], at increasing frames up to
/// [`MAX_KEY_FRAME`] (and the loop's end in a loop), and each value is one the field accepts.
pub fn validate(params: &Params) -> Result<(), ParamsError> {
    let mut seen: Vec<Keyed> = Vec::new();
    for (t, track) in params.tracks.iter().enumerate() {
        let at = |what: &str| format!("tracks[{t}]{what}");
        let keyed = match Keyed::parse(&track.field) {
            Some(Keyed::Emitter(e, _)) if e >= params.emitters.len() => {
                return Err(ParamsError::Invalid {
                    field: at(".field"),
                    reason: format!(
                        "{:?} keys emitter {e}, but the scene has {}",
                        track.field,
                        params.emitters.len()
                    ),
                })
            }
            Some(keyed) => keyed,
            None => {
                return Err(ParamsError::Invalid {
                    field: at(".field"),
                    reason: format!(
                        "{:?} is not a field that can be keyed (those are {})",
                        track.field,
                        KEYABLE_FIELDS.join(", ")
                    ),
                })
            }
        };
        if seen.contains(&keyed) {
            return Err(ParamsError::Invalid {
                field: at(".field"),
                reason: format!("{:?} is keyed by two tracks", track.field),
            });
        }
        seen.push(keyed);
        if track.keys.is_empty() || track.keys.len() > MAX_KEYS {
            return Err(ParamsError::Invalid {
                field: at(".keys"),
                reason: format!(
                    "{} keys given, between 1 and {MAX_KEYS} are allowed",
                    track.keys.len()
                ),
            });
        }
        for (k, key) in track.keys.iter().enumerate() {
            let here = |what: &str| at(&format!(".keys[{k}]{what}"));
            if let Some(why) = past_the_end(params, key.frame, "a key") {
                return Err(ParamsError::Invalid {
                    field: here(".frame"),
                    reason: why,
                });
            }
            if k > 0 && key.frame <= track.keys[k - 1].frame {
                return Err(ParamsError::Invalid {
                    field: here(".frame"),
                    reason: format!(
                        "{} does not come after the key before it (frame {}); keys go in \
                         increasing frame order, one per frame",
                        key.frame,
                        track.keys[k - 1].frame
                    ),
                });
            }
            if key.value.len() != keyed.arity() {
                return Err(ParamsError::Invalid {
                    field: here(".value"),
                    reason: format!(
                        "{} numbers given, {:?} takes {}",
                        key.value.len(),
                        track.field,
                        keyed.arity()
                    ),
                });
            }
            check_value(params, keyed, &key.value).map_err(|e| ParamsError::Invalid {
                field: here(".value"),
                reason: e.to_string(),
            })?;
        }
    }
    Ok(())
}

/// Why `frame` is past the last frame `what` (a key, an edit) may sit at: a loop's end, or
/// [`MAX_KEY_FRAME`]; `None` when it is not.
pub(crate) fn past_the_end(params: &Params, frame: u32, what: &str) -> Option<String> {
    if params.loop_frames > 0 {
        (frame > params.loop_frames)
            .then(|| format!("{frame} is past the loop's end ({})", params.loop_frames))
    } else {
        (frame > MAX_KEY_FRAME)
            .then(|| format!("{frame} is past the last frame {what} may take ({MAX_KEY_FRAME})"))
    }
}

/// Checks a key's value by putting it in its field and validating the emitter or the scene.
fn check_value(params: &Params, keyed: Keyed, value: &[f32]) -> Result<(), ParamsError> {
    match keyed {
        Keyed::Emitter(e, field) => {
            let mut emitter: EmitterParams = params.emitters[e].clone();
            let pair = [value[0], *value.get(1).unwrap_or(&0.0)];
            match field {
                EmitterField::Origin => emitter.origin = pair,
                EmitterField::Direction => emitter.direction = pair,
                EmitterField::Speed => emitter.speed = pair[0],
                EmitterField::Spacing => emitter.spacing = pair[0],
                EmitterField::Height => emitter.height = pair,
                EmitterField::Weight => emitter.weight = pair,
            }
            emitter.validate(e)
        }
        Keyed::Scene(_) => {
            let path = keyed.limit_path();
            crate::params::check(|| path.into(), path, value[0] as f64)
        }
    }
}
