//! `RigHandle`: an avatar's skeleton, its named clips and optionally its skin, from plain arrays
//! read out of a glTF file (docs/model.md §20), posed and skinned by the core.
//!
//! Every check is the core's ([`Skeleton::new`], [`Clip::new`], [`Skin::new`]); what is added
//! here are the limits on what a file can make the core hold at once ([`MAX_CLIPS`],
//! [`MAX_RIG_KEYS`]), and the splitting of flat channel arrays by their counts, checked before
//! any slice is taken so that a hostile count is an error, not a panic.

use crate::core_error;
use billow_core::motion::{AvatarSkeleton, RigClip};
use billow_core::skeleton::{
    ChannelInput, Clip, Interpolation, Path, Pose, Skeleton, SkeletonError, SkeletonInput, Skin,
    MAX_CHANNELS,
};
use wasm_bindgen::prelude::*;

/// The most clips one rig may hold.
pub const MAX_CLIPS: usize = 256;

/// The most keys one rig may hold over all its clips: a clip's own limit
/// ([`billow_core::skeleton::MAX_KEYS`]) four times over, so that 256 clips cannot make the
/// core copy gigabytes (at most 52 bytes a key: a time and a CUBICSPLINE rotation's 12 values).
pub const MAX_RIG_KEYS: usize = 4 * billow_core::skeleton::MAX_KEYS;

/// One named clip.
struct NamedClip {
    name: String,
    clip: Clip,
}

/// An avatar's skeleton, its clips and its skin, with one pose kept for sampling.
#[wasm_bindgen]
pub struct RigHandle {
    skeleton: Skeleton,
    clips: Vec<NamedClip>,
    skin: Option<Skin>,
    pose: Pose,
    /// Keys over all clips so far (against [`MAX_RIG_KEYS`]).
    keys: usize,
}

fn skeleton_error(e: &SkeletonError) -> JsValue {
    core_error(Some("skeleton"), &e.to_string())
}

#[wasm_bindgen]
impl RigHandle {
    /// A rig from a skeleton's arrays, one entry per joint in the skin's joint order: names
    /// (or empty), parents (−1 for a root), rest translations (xyz), rotations (xyzw, unit),
    /// scales (xyz), inverse bind matrices (16 column-major per joint, or empty for
    /// identities); and a skin: JOINTS_0 and WEIGHTS_0, four per vertex, both empty for none.
    /// Throws (field `skeleton` or `skin`) naming what is wrong.
    #[wasm_bindgen(constructor)]
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        names: Vec<String>,
        parents: &[i32],
        translations: &[f32],
        rotations: &[f32],
        scales: &[f32],
        inverse_binds: &[f32],
        skin_joints: &[u32],
        skin_weights: &[f32],
    ) -> Result<RigHandle, JsValue> {
        let skeleton = Skeleton::new(&SkeletonInput {
            names: &names,
            parents,
            translations,
            rotations,
            scales,
            inverse_binds,
        })
        .map_err(|e| skeleton_error(&e))?;
        let skin = if skin_joints.is_empty() && skin_weights.is_empty() {
            None
        } else {
            Some(
                Skin::new(&skeleton, skin_joints, skin_weights)
                    .map_err(|e| core_error(Some("skin"), &e.to_string()))?,
            )
        };
        let pose = Pose::rest(&skeleton);
        Ok(RigHandle {
            skeleton,
            clips: Vec::new(),
            skin,
            pose,
            keys: 0,
        })
    }

    /// Adds a clip and returns its index. Its channels are given side by side: per channel the
    /// joint, the path (0 translation, 1 rotation, 2 scale), the interpolation (0 LINEAR,
    /// 1 STEP, 2 CUBICSPLINE), how many keys (times) and how many values it has; `times` and
    /// `values` hold every channel's, end to end in channel order. A looping clip reads its
    /// time modulo its duration. Throws (field `clips[i]`, i the index it would have had)
    /// naming the channel; the rig is then unchanged.
    #[wasm_bindgen(js_name = addClip)]
    #[allow(clippy::too_many_arguments)]
    pub fn add_clip(
        &mut self,
        name: String,
        looping: bool,
        joints: &[u32],
        paths: &[u8],
        interpolations: &[u8],
        key_counts: &[u32],
        value_counts: &[u32],
        times: &[f32],
        values: &[f32],
    ) -> Result<u32, JsValue> {
        let index = self.clips.len();
        let field = format!("clips[{index}]");
        let fail =
            |message: String| core_error(Some(&field), &format!("{field} ({name:?}): {message}"));
        if index >= MAX_CLIPS {
            return Err(fail(format!(
                "more than the {MAX_CLIPS} clips a rig may hold"
            )));
        }
        let n = joints.len();
        if n > MAX_CHANNELS {
            return Err(fail(
                SkeletonError::TooManyChannels { count: n }.to_string(),
            ));
        }
        for (what, len) in [
            ("paths", paths.len()),
            ("interpolations", interpolations.len()),
            ("key counts", key_counts.len()),
            ("value counts", value_counts.len()),
        ] {
            if len != n {
                return Err(fail(format!("{n} channels but {len} {what}")));
            }
        }
        // In u64: on wasm32 a usize sum of hostile u32 counts could overflow.
        let total_keys: u64 = key_counts.iter().map(|&k| k as u64).sum();
        let total_values: u64 = value_counts.iter().map(|&k| k as u64).sum();
        if total_keys != times.len() as u64 {
            return Err(fail(format!(
                "the channels' key counts add up to {total_keys}, but {} times are given",
                times.len()
            )));
        }
        if total_values != values.len() as u64 {
            return Err(fail(format!(
                "the channels' value counts add up to {total_values}, but {} values are given",
                values.len()
            )));
        }
        // Now at most times.len(), which fits a usize.
        let total_keys = times.len();
        if self.keys + total_keys > MAX_RIG_KEYS {
            return Err(fail(format!(
                "{total_keys} keys, more than the {} left of the {MAX_RIG_KEYS} a rig may hold",
                MAX_RIG_KEYS - self.keys
            )));
        }
        let mut channels = Vec::with_capacity(n);
        let (mut at_time, mut at_value) = (0, 0);
        for c in 0..n {
            let path = match paths[c] {
                0 => Path::Translation,
                1 => Path::Rotation,
                2 => Path::Scale,
                p => return Err(fail(format!("channel {c}: path {p} is not 0, 1 or 2"))),
            };
            let interpolation = match interpolations[c] {
                0 => Interpolation::Linear,
                1 => Interpolation::Step,
                2 => Interpolation::CubicSpline,
                i => {
                    return Err(fail(format!(
                        "channel {c}: interpolation {i} is not 0, 1 or 2"
                    )))
                }
            };
            let (k, v) = (key_counts[c] as usize, value_counts[c] as usize);
            channels.push(ChannelInput {
                joint: joints[c] as usize,
                path,
                interpolation,
                times: &times[at_time..at_time + k],
                values: &values[at_value..at_value + v],
            });
            at_time += k;
            at_value += v;
        }
        let clip =
            Clip::new(&self.skeleton, &channels, looping).map_err(|e| fail(e.to_string()))?;
        self.keys += total_keys;
        self.clips.push(NamedClip { name, clip });
        Ok(index as u32)
    }

    /// How many joints.
    #[wasm_bindgen(js_name = jointCount)]
    pub fn joint_count(&self) -> u32 {
        self.skeleton.joint_count() as u32
    }

    /// Joint `j`'s name ("" when unnamed or out of range).
    #[wasm_bindgen(js_name = jointName)]
    pub fn joint_name(&self, j: u32) -> String {
        self.skeleton.name(j as usize).to_string()
    }

    /// Joint `j`'s parent, −1 for a root (or out of range).
    #[wasm_bindgen(js_name = jointParent)]
    pub fn joint_parent(&self, j: u32) -> i32 {
        self.skeleton.parent(j as usize).map_or(-1, |p| p as i32)
    }

    /// How many clips.
    #[wasm_bindgen(js_name = clipCount)]
    pub fn clip_count(&self) -> u32 {
        self.clips.len() as u32
    }

    /// Clip `i`'s name; throws (field `clip`) when there is no clip `i`.
    #[wasm_bindgen(js_name = clipName)]
    pub fn clip_name(&self, i: u32) -> Result<String, JsValue> {
        Ok(self.named(i)?.name.clone())
    }

    /// Clip `i`'s duration in seconds: its last key's time over all channels. Throws (field
    /// `clip`) when there is no clip `i`.
    #[wasm_bindgen(js_name = clipDuration)]
    pub fn clip_duration(&self, i: u32) -> Result<f64, JsValue> {
        Ok(self.named(i)?.clip.duration())
    }

    /// Whether clip `i` loops. Throws (field `clip`) when there is no clip `i`.
    #[wasm_bindgen(js_name = clipLooping)]
    pub fn clip_looping(&self, i: u32) -> Result<bool, JsValue> {
        Ok(self.named(i)?.clip.looping())
    }

    /// The skin's vertex count (0 without a skin).
    #[wasm_bindgen(js_name = skinVertexCount)]
    pub fn skin_vertex_count(&self) -> u32 {
        self.skin.as_ref().map_or(0, |s| s.vertex_count() as u32)
    }

    /// Every joint's skinning matrix G_j · IBM_j (16 column-major f32 per joint, rounded as
    /// three.js uploads its bone matrices) for clip `clip` at `time` seconds (−1: the rest
    /// pose). Throws (field `clip`) when there is no such clip.
    #[wasm_bindgen(js_name = skinningMatrices)]
    pub fn skinning_matrices(&mut self, clip: i32, time: f64) -> Result<Vec<f32>, JsValue> {
        self.pose_at(clip, time)?;
        Ok(self
            .pose
            .skinning()
            .iter()
            .flat_map(|m| m.to_cols_array())
            .collect())
    }

    /// Every joint's global matrix G_j (16 column-major f64 per joint, the core's f64 pose) for
    /// clip `clip` at `time` seconds (−1: the rest pose). Throws (field `clip`).
    pub fn globals(&mut self, clip: i32, time: f64) -> Result<Vec<f64>, JsValue> {
        self.pose_at(clip, time)?;
        Ok(self
            .pose
            .globals()
            .iter()
            .flat_map(|m| m.to_cols_array())
            .collect())
    }

    /// The skin's vertices posed by clip `clip` at `time` (−1: the rest pose): `positions`
    /// (xyz per skin vertex, the mesh's bind coordinates) and `normals` (the same, or empty)
    /// skinned by linear blend skinning (docs/model.md §20). Returns the positions followed by
    /// the normals (3n + 3n values; 3n without normals). Throws (field `skin` without a skin
    /// or for arrays of the wrong length, `clip` for no such clip).
    pub fn skin(
        &mut self,
        clip: i32,
        time: f64,
        positions: &[f32],
        normals: &[f32],
    ) -> Result<Vec<f32>, JsValue> {
        self.pose_at(clip, time)?;
        let Some(skin) = &self.skin else {
            return Err(core_error(Some("skin"), "skin: this rig has none"));
        };
        let n = 3 * skin.vertex_count();
        let mut out = vec![0.0; if normals.is_empty() { n } else { 2 * n }];
        // A length the skin refuses is caught before `out` is split, so the split is in range.
        if positions.len() != n || !(normals.is_empty() || normals.len() == n) {
            let (what, len) = if positions.len() != n {
                ("positions", positions.len())
            } else {
                ("normals", normals.len())
            };
            return Err(core_error(
                Some("skin"),
                &SkeletonError::LengthMismatch {
                    what,
                    len,
                    expected: n,
                }
                .to_string(),
            ));
        }
        let (out_positions, out_normals) = out.split_at_mut(n);
        skin.deform(&self.pose, positions, normals, out_positions, out_normals)
            .map_err(|e| core_error(Some("skin"), &e.to_string()))?;
        Ok(out)
    }
}

impl RigHandle {
    /// The rig as an avatar's the cape can ride: its skeleton, its clips (with no travel of
    /// their own: a file's clip carries its root motion) and the avatar mesh it skins, at rest
    /// `positions` (xyz, the skin's vertices) with triangles `indices`. Throws (field `avatar`)
    /// when the rig has no skin or the mesh does not fit it.
    pub(crate) fn avatar_skeleton(
        &self,
        positions: &[f32],
        indices: &[u32],
    ) -> Result<AvatarSkeleton, JsValue> {
        let Some(skin) = &self.skin else {
            return Err(core_error(
                Some("avatar"),
                "avatar: its rig has no skin, so the cape has no body to ride",
            ));
        };
        let clips = self
            .clips
            .iter()
            .map(|c| RigClip {
                name: c.name.clone(),
                clip: c.clip.clone(),
                travel: glam::Vec3::ZERO,
            })
            .collect();
        AvatarSkeleton::new(
            self.skeleton.clone(),
            clips,
            positions,
            indices,
            skin.clone(),
        )
        .map_err(|e| {
            core_error(
                Some("avatar"),
                &format!("avatar: its rig does not fit its mesh ({e})"),
            )
        })
    }

    /// Clip `i`, or an error (field `clip`) naming how many there are.
    fn named(&self, i: u32) -> Result<&NamedClip, JsValue> {
        self.clips
            .get(i as usize)
            .ok_or_else(|| no_clip(i as i64, self.clips.len()))
    }

    /// Refills the kept pose with clip `clip` at `time` (the rest pose for −1).
    fn pose_at(&mut self, clip: i32, time: f64) -> Result<(), JsValue> {
        if clip == -1 {
            self.pose.set_rest(&self.skeleton);
            return Ok(());
        }
        let named = usize::try_from(clip)
            .ok()
            .and_then(|i| self.clips.get(i))
            .ok_or_else(|| no_clip(clip as i64, self.clips.len()))?;
        self.pose.set(&self.skeleton, &named.clip, time);
        Ok(())
    }
}

/// The error for a clip index the rig does not have.
fn no_clip(i: i64, count: usize) -> JsValue {
    core_error(
        Some("clip"),
        &format!("clip {i}: the rig has {count} clips (−1 for the rest pose)"),
    )
}
