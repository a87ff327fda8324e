//! The wasm-bindgen layer over billow-core: one handle that owns the template and the animation.
//!
//! Per frame JavaScript calls `step`/`seek`, then reads positions, normals and offsets through
//! `Float32Array` views over this module's memory at the pointers given here, made right after
//! the call (memory growth detaches older views). `RigHandle` (rig.rs) poses an avatar's skeleton
//! from its clips and skins its vertices. Every error is a JavaScript `Error` whose
//! `message` is for people and whose `field` property (a parameter path, `"frame"`, or null) is
//! for code. See `API.md` beside this crate.

#![forbid(unsafe_code)]

use billow_core::animation::check_params;
use billow_core::body::{AvatarFit, FitSource, Joint};
use billow_core::crest_edit;
use billow_core::keys::{self, KEYABLE_FIELDS, MAX_KEYS, MAX_KEY_FRAME};
use billow_core::motion::AvatarSkeleton;
use billow_core::params::MAX_EMITTERS;
use billow_core::template::pattern;
use billow_core::{
    body, presets, Animation, AnimationError, Body, CapeMesh, CapeSettings, CapeSize, MeshBody,
    Params, ParamsError, Template, TemplateError, FIELD_CHOICES, FIELD_LIMITS,
};
use glam::Vec3;
use js_sys::{Object, Reflect};
use std::sync::Arc;
use wasm_bindgen::prelude::*;

mod rig;
pub use rig::RigHandle;

/// One cape animation: template, parameters and per-frame buffers.
#[wasm_bindgen]
pub struct BillowHandle {
    animation: Animation,
    /// True while the cape is the user's (`setCape`): `resolution` then leaves the mesh alone.
    imported: bool,
    /// The imported avatar and where the default cape goes on it, when there is one (else the
    /// mannequin).
    avatar: Option<(Arc<MeshBody>, AvatarFit)>,
    /// Whether the default cape is fitted to the avatar's shoulders.
    fitted: bool,
    /// The imported avatar's rig, when it has one (`setAvatarSkeleton`): the cape rides it and
    /// plays its clips.
    skeleton: Option<Arc<AvatarSkeleton>>,
}

/// Sets `field` and `message` on a new object (an `Error`, or a plain object).
fn describe(target: &Object, field: Option<&str>, message: &str) {
    let field = field.map_or(JsValue::NULL, JsValue::from_str);
    // Setting a property of a new, extensible object cannot fail.
    let _ = Reflect::set(target, &"field".into(), &field);
    let _ = Reflect::set(target, &"message".into(), &message.into());
}

/// The JavaScript `Error` the binding throws: `message` for people, `field` for code.
fn core_error(field: Option<&str>, message: &str) -> JsValue {
    let error = js_sys::Error::new(message);
    describe(&error, field, message);
    error.into()
}

fn params_error(e: &ParamsError) -> JsValue {
    core_error(e.field(), &e.to_string())
}

fn animation_error(e: &AnimationError) -> JsValue {
    match e {
        AnimationError::Params(e) => params_error(e),
    }
}

fn template_error(e: &TemplateError) -> JsValue {
    core_error(Some(e.field()), &e.to_string())
}

/// Painted pins from JavaScript: empty for the default pins, else one byte per vertex (non-zero
/// pins it).
fn pins_arg(pins: &[u8]) -> Option<Vec<bool>> {
    (!pins.is_empty()).then(|| pins.iter().map(|&p| p != 0).collect())
}

fn parse(json: &str) -> Result<Params, JsValue> {
    Params::from_json(json).map_err(|e| params_error(&e))
}

/// `params` checked for the default cape at their `resolution`, before that mesh is built, so
/// that the cost budget can name `resolution` when it is what to lower.
fn check_default_cape(params: &Params) -> Result<(), JsValue> {
    check_params(params, pattern::bounds(), CapeSize::Default).map_err(|e| params_error(&e))
}

#[wasm_bindgen]
impl BillowHandle {
    /// A handle on the default cape for these parameters (JSON).
    #[wasm_bindgen(constructor)]
    pub fn new(params_json: &str) -> Result<BillowHandle, JsValue> {
        let params = parse(params_json)?;
        // The budget first: a default cape too costly to animate is not built at all.
        check_default_cape(&params)?;
        let template = Template::default_cape(params.resolution as usize);
        let animation = Animation::new(template, params).map_err(|e| animation_error(&e))?;
        Ok(BillowHandle {
            animation,
            imported: false,
            avatar: None,
            fitted: false,
            skeleton: None,
        })
    }

    /// Replaces the cape by the user's (flat arrays; `normals` empty to compute them, `uvScale`
    /// NaN for the median edge ratio, `pins` empty for the default pins, `response` empty for 1
    /// everywhere) and returns the import report as JSON. The parameters and the frame number
    /// are kept. On error (field `cape` or `paint`) the previous cape stays.
    #[wasm_bindgen(js_name = setCape)]
    #[allow(clippy::too_many_arguments)]
    pub fn set_cape(
        &mut self,
        positions: &[f32],
        normals: &[f32],
        uvs: &[f32],
        indices: &[u32],
        uv_scale: f32,
        pins: &[u8],
        response: &[f32],
    ) -> Result<String, JsValue> {
        let mesh = CapeMesh {
            positions,
            normals: (!normals.is_empty()).then_some(normals),
            uvs,
            indices,
        };
        let settings = CapeSettings {
            uv_scale: (!uv_scale.is_nan()).then_some(uv_scale),
            pins: pins_arg(pins),
            response: (!response.is_empty()).then(|| response.to_vec()),
        };
        // A cape of the user's own is pinned to and kept out of their avatar; it was not made
        // for the mannequin, so without an avatar it takes the top band's pins and no body.
        let body = match &self.avatar {
            Some((avatar, _)) => Body::Mesh(avatar.clone()),
            None => Body::None,
        };
        let imported = Template::import(&mesh, &settings, &body).map_err(|e| template_error(&e))?;
        let frame = self.animation.frame();
        let mut animation = self
            .animate(imported.template, body, self.animation.params().clone())
            .map_err(|e| {
                core_error(
                    Some("cape"),
                    &format!("the current wind does not fit this cape's pattern: {e}"),
                )
            })?;
        animation.seek(frame);
        self.animation = animation;
        self.imported = true;
        Ok(imported.report.to_json())
    }

    /// Goes back to Billow's default cape at the current `resolution`, keeping the parameters
    /// and the frame number. On error the previous cape stays.
    #[wasm_bindgen(js_name = useDefaultCape)]
    pub fn use_default_cape(&mut self) -> Result<(), JsValue> {
        let params = self.animation.params().clone();
        check_default_cape(&params)?;
        let frame = self.animation.frame();
        let template = self.default_cape(params.resolution);
        let body = match &self.avatar {
            Some((avatar, _)) => Body::Mesh(avatar.clone()),
            None => Body::Mannequin,
        };
        let mut animation = self
            .animate(template, body, params)
            .map_err(|e| animation_error(&e))?;
        animation.seek(frame);
        self.animation = animation;
        self.imported = false;
        Ok(())
    }

    /// Paints pins (one byte per vertex, non-zero pins; empty for the cape's default pins) and
    /// response (0–1 per vertex; empty for 1 everywhere), and re-evaluates the frame. Throws
    /// (field `paint`) on a wrong length or a response outside 0–1; the previous paint stays.
    #[wasm_bindgen(js_name = setPaint)]
    pub fn set_paint(&mut self, pins: &[u8], response: &[f32]) -> Result<(), JsValue> {
        let pins = pins_arg(pins);
        let response = (!response.is_empty()).then_some(response);
        self.animation
            .set_paint(pins.as_deref(), response)
            .map_err(|e| template_error(&e))
    }

    /// The pins per vertex (1 pinned, 0 free; copy).
    pub fn pinned(&self) -> Vec<u8> {
        self.animation
            .template()
            .pinned()
            .iter()
            .map(|&p| p as u8)
            .collect()
    }

    /// The response per vertex (0–1; copy).
    pub fn response(&self) -> Vec<f32> {
        self.animation.template().response().to_vec()
    }

    /// Per vertex, the representative of its weld: the lowest index at exactly its rest position
    /// (itself when none shares it; copy).
    pub fn welds(&self) -> Vec<u32> {
        self.animation.template().weld_representatives()
    }

    /// The default cape at `resolution`, fitted to the avatar when it is.
    fn default_cape(&self, resolution: u32) -> Template {
        let template = Template::default_cape(resolution as usize);
        match (&self.avatar, self.fitted) {
            (Some((_, fit)), true) => template.fitted(&fit.fit),
            _ => template,
        }
    }

    /// Applies new parameters; on error the previous state stays. A new `resolution` rebuilds the
    /// default cape's mesh (an imported cape keeps its own). The frame number is kept.
    #[wasm_bindgen(js_name = setParams)]
    pub fn set_params(&mut self, params_json: &str) -> Result<(), JsValue> {
        let params = parse(params_json)?;
        if params.resolution != self.animation.params().resolution && !self.imported {
            check_default_cape(&params)?;
            let frame = self.animation.frame();
            let template = self.default_cape(params.resolution);
            let body = self.animation.body().clone();
            let mut animation = self
                .animate(template, body, params)
                .map_err(|e| animation_error(&e))?;
            animation.seek(frame);
            self.animation = animation;
            Ok(())
        } else {
            self.animation
                .set_params(params)
                .map_err(|e| animation_error(&e))
        }
    }

    /// Like `setParams`, but the current frame is re-evaluated by a seek in slices it begins
    /// (`seekContinue`); returns that seek's raw frames, or 0 when it is done already (a new
    /// `resolution` rebuilds the default cape in this call). On error the previous state stays.
    #[wasm_bindgen(js_name = setParamsBegin)]
    pub fn set_params_begin(&mut self, params_json: &str) -> Result<u32, JsValue> {
        let params = parse(params_json)?;
        if params.resolution != self.animation.params().resolution && !self.imported {
            self.set_params(params_json)?;
            return Ok(0);
        }
        let raw = self
            .animation
            .begin_set_params(params)
            .map_err(|e| animation_error(&e))?;
        Ok(raw as u32)
    }

    /// Begins a seek to a frame that `seekContinue` computes in slices; returns its raw frames
    /// (6r + 1 with smoothing in time, else 1). The frame shown stays until it is done.
    #[wasm_bindgen(js_name = seekBegin)]
    pub fn seek_begin(&mut self, frame: f64) -> Result<u32, JsValue> {
        let frame = frame_number("seekBegin", frame)?;
        Ok(self.animation.begin_seek(frame) as u32)
    }

    /// Computes up to `rawFrames` (at least 1) more raw frames of the seek under way; true when
    /// it is done and its frame evaluated (the same bits as `seek`, however it is sliced).
    #[wasm_bindgen(js_name = seekContinue)]
    pub fn seek_continue(&mut self, raw_frames: u32) -> bool {
        self.animation.continue_seek(raw_frames as usize)
    }

    /// The current parameters as JSON.
    #[wasm_bindgen(js_name = paramsJson)]
    pub fn params_json(&self) -> String {
        self.animation.params().to_json()
    }

    /// Advances one frame.
    pub fn step(&mut self) {
        self.animation.step();
    }

    /// Goes to a frame (a whole number from 0 to 2³² − 1).
    pub fn seek(&mut self, frame: f64) -> Result<(), JsValue> {
        self.animation.seek(frame_number("seek", frame)?);
        Ok(())
    }

    /// The current frame number.
    pub fn frame(&self) -> u32 {
        self.animation.frame()
    }

    /// Number of vertices.
    #[wasm_bindgen(js_name = vertexCount)]
    pub fn vertex_count(&self) -> u32 {
        self.animation.template().vertex_count() as u32
    }

    /// Number of triangles.
    #[wasm_bindgen(js_name = triangleCount)]
    pub fn triangle_count(&self) -> u32 {
        self.animation.template().triangle_count() as u32
    }

    /// Byte offset of the deformed positions (3 f32 per vertex) in the module's memory.
    #[wasm_bindgen(js_name = positionsPtr)]
    pub fn positions_ptr(&self) -> usize {
        self.animation.positions().as_ptr() as usize
    }

    /// Byte offset of the deformed normals (3 f32 per vertex).
    #[wasm_bindgen(js_name = normalsPtr)]
    pub fn normals_ptr(&self) -> usize {
        self.animation.normals().as_ptr() as usize
    }

    /// Byte offset of the offsets along the template normals (1 f32 per vertex).
    #[wasm_bindgen(js_name = offsetsPtr)]
    pub fn offsets_ptr(&self) -> usize {
        self.animation.offsets().as_ptr() as usize
    }

    /// Rest positions (copy).
    #[wasm_bindgen(js_name = restPositions)]
    pub fn rest_positions(&self) -> Vec<f32> {
        self.animation
            .template()
            .positions()
            .iter()
            .flat_map(|p| p.to_array())
            .collect()
    }

    /// Rest normals (copy).
    #[wasm_bindgen(js_name = restNormals)]
    pub fn rest_normals(&self) -> Vec<f32> {
        self.animation
            .template()
            .normals()
            .iter()
            .flat_map(|p| p.to_array())
            .collect()
    }

    /// Material coordinates in metres (copy).
    pub fn uvs(&self) -> Vec<f32> {
        self.animation
            .template()
            .uvs()
            .iter()
            .flat_map(|p| p.to_array())
            .collect()
    }

    /// Triangle indices (copy).
    pub fn indices(&self) -> Vec<u32> {
        self.animation.template().indices().to_vec()
    }

    /// Deformability per vertex (copy).
    pub fn deformability(&self) -> Vec<f32> {
        self.animation.deformability().to_vec()
    }

    /// Boundary loops: `[loopCount, n0, u, v, …, n1, u, v, …]`.
    pub fn boundary(&self) -> Vec<f32> {
        let t = self.animation.template();
        let mut out = vec![t.boundary_loops().len() as f32];
        for lp in t.boundary_loops() {
            out.push(lp.len() as f32);
            for &v in lp {
                out.extend(t.uvs()[v as usize].to_array());
            }
        }
        out
    }

    /// `[minU, minV, maxU, maxV]`.
    #[wasm_bindgen(js_name = patternBounds)]
    pub fn pattern_bounds(&self) -> Vec<f32> {
        let b = self.animation.template().bounds();
        vec![b.min.x, b.min.y, b.max.x, b.max.y]
    }

    /// The current peaks after the free-edge rule, stride 7: u, v, height, weight, emitter, and
    /// the crest's ridge as a vector (ru, rv): across the peak's travel, as long as its emitter's
    /// `ridge` ratio (1 for a round crest, and with the paper profile), so the crest reaches
    /// weight · |r| along it.
    pub fn peaks(&self) -> Vec<f32> {
        let a = &self.animation;
        a.peaks()
            .iter()
            .zip(a.live_peaks())
            .zip(a.ridges())
            .flat_map(|((p, live), r)| {
                let ridge = r.across * r.ratio;
                [
                    p.pos.x,
                    p.pos.y,
                    p.height,
                    p.weight,
                    live.emitter as f32,
                    ridge.x,
                    ridge.y,
                ]
            })
            .collect()
    }

    /// Each current peak's key in its stream, in the order of `peaks()` (what a crest edit names
    /// it by; f64, exact far beyond any frame's keys), and its life (0 to 1: what a height edit is
    /// scaled by), stride 2.
    #[wasm_bindgen(js_name = peakKeys)]
    pub fn peak_keys(&self) -> Vec<f64> {
        self.animation
            .live_peaks()
            .iter()
            .flat_map(|p| [p.key as f64, p.life as f64])
            .collect()
    }

    /// The crest edits (by index into `crestEdits`) whose peak is not alive at the edited frame
    /// under the current parameters: they edit nothing.
    #[wasm_bindgen(js_name = missingCrestEdits)]
    pub fn missing_crest_edits(&self) -> Vec<u32> {
        self.animation
            .missing_crest_edits()
            .into_iter()
            .map(|i| i as u32)
            .collect()
    }

    /// Power-diagram edges inside the pattern's box, stride 4: u0, v0, u1, v1.
    #[wasm_bindgen(js_name = cellEdges)]
    pub fn cell_edges(&self) -> Vec<f32> {
        let mut out = Vec::new();
        self.animation
            .diagram()
            .edges_in_bounds(|a, b| out.extend([a.x, a.y, b.x, b.y]));
        out
    }

    /// Valleys of the current profile, stride 4: u, v, height, weight.
    pub fn valleys(&self) -> Vec<f32> {
        self.animation
            .valleys()
            .iter()
            .flat_map(|v| [v.pos.x, v.pos.y, v.height, v.weight])
            .collect()
    }

    /// 16 hex digits: FNV-1a 64 of the positions of frames 0..frames; the current frame stays.
    #[wasm_bindgen(js_name = frameHash)]
    pub fn frame_hash(&mut self, frames: f64) -> Result<String, JsValue> {
        let frames = frame_number("frameHash", frames)?;
        Ok(format!("{:016x}", self.animation.frame_hash(frames)))
    }

    /// Keeps the cape out of this avatar (xyz positions in metres, y up, facing +z; triangles)
    /// instead of the mannequin: its signed distance field is built here, once. `jointNames` and
    /// `jointPositions` (xyz per joint, bind pose, the mesh's space; both absent or empty for an
    /// avatar without a skeleton) are its skeleton, from which the default cape is fitted where
    /// the humanoid joints are plausible. Returns JSON: `{"triangles", "bounds": {"min": [x, y,
    /// z], "max": [...]}, "cellSize", "fit": {"from": "skeleton" | "mesh", "scale", "translation":
    /// [x, y, z], "reason"?, "bones"?}}`. The cape stays as it is (see `avatarFitDefaultCape`). On
    /// error (field `avatar`) the previous body stays.
    #[wasm_bindgen(js_name = setAvatar)]
    pub fn set_avatar(
        &mut self,
        positions: &[f32],
        indices: &[u32],
        joint_names: Option<Vec<String>>,
        joint_positions: Option<Vec<f32>>,
    ) -> Result<String, JsValue> {
        let joints = joints_arg(
            joint_names.unwrap_or_default(),
            &joint_positions.unwrap_or_default(),
        )?;
        let avatar = MeshBody::new(positions, indices)
            .map_err(|e| core_error(Some("avatar"), &e.to_string()))?;
        let fit = avatar.fit(&joints);
        let avatar = Arc::new(avatar);
        let info = avatar_json(&avatar, &fit);
        self.animation.set_body(Body::Mesh(avatar.clone()));
        self.avatar = Some((avatar, fit));
        self.fitted = false;
        self.skeleton = None;
        Ok(info)
    }

    /// The avatar's rig (`rig`, read from the same file; its skin is the avatar mesh's, whose
    /// rest `positions` and triangle `indices` `setAvatar` was given): the cape is bound to the
    /// avatar's skinned surface and rides its skeleton, the body's capsules are fitted to the
    /// mesh per joint, and the rig's clips can be played (`clips`, `params.clip`). Returns the
    /// clips as `clips` does. Throws (field `avatar`) when there is no avatar or the rig does
    /// not fit its mesh; the previous state then stays.
    #[wasm_bindgen(js_name = setAvatarSkeleton)]
    pub fn set_avatar_skeleton(
        &mut self,
        rig: &rig::RigHandle,
        positions: &[f32],
        indices: &[u32],
    ) -> Result<String, JsValue> {
        if self.avatar.is_none() {
            return Err(core_error(
                Some("avatar"),
                "avatar: none set, so there is no body for its rig",
            ));
        }
        let skeleton = Arc::new(rig.avatar_skeleton(positions, indices)?);
        let params = self.animation.params().clone();
        self.animation.set_avatar_skeleton(Some(skeleton.clone()));
        if self.animation.rig().is_none() {
            // Back to the rig (and the clip) there was.
            self.animation.set_avatar_skeleton(self.skeleton.clone());
            let _ = self.animation.set_params(params);
            return Err(core_error(
                Some("avatar"),
                "avatar: the cape could not be bound to its rig",
            ));
        }
        self.skeleton = Some(skeleton);
        Ok(self.clips())
    }

    /// Back to the mannequin: the avatar is dropped, and a default cape fitted to it goes back
    /// to the mannequin's shoulders (an imported cape, made for no mannequin, is then kept out of
    /// no body). The frame number is kept.
    #[wasm_bindgen(js_name = clearAvatar)]
    pub fn clear_avatar(&mut self) -> Result<(), JsValue> {
        let refit = self.fitted;
        self.avatar = None;
        self.fitted = false;
        self.skeleton = None;
        if refit {
            let frame = self.animation.frame();
            let params = self.animation.params().clone();
            let template = self.default_cape(params.resolution);
            let mut animation = self
                .animate(template, Body::Mannequin, params)
                .map_err(|e| animation_error(&e))?;
            animation.seek(frame);
            self.animation = animation;
        } else if self.imported {
            self.animation.set_body(Body::None);
        } else {
            self.animation.set_body(Body::Mannequin);
        }
        Ok(())
    }

    /// The default cape at the current resolution, fitted to the avatar's shoulders (the fit
    /// `setAvatar` reports: from its skeleton, or its mesh's shape), replacing the current cape.
    /// The frame number is kept. Throws (field `avatar`) when there is no avatar.
    #[wasm_bindgen(js_name = avatarFitDefaultCape)]
    pub fn avatar_fit_default_cape(&mut self) -> Result<(), JsValue> {
        let Some((avatar, fit)) = self.avatar.clone() else {
            return Err(core_error(
                Some("avatar"),
                "avatar: none set, so there are no shoulders to fit the cape to",
            ));
        };
        let frame = self.animation.frame();
        let params = self.animation.params().clone();
        check_default_cape(&params)?;
        let template = Template::default_cape(params.resolution as usize).fitted(&fit.fit);
        let mut animation = self
            .animate(template, Body::Mesh(avatar), params)
            .map_err(|e| animation_error(&e))?;
        animation.seek(frame);
        self.animation = animation;
        self.fitted = true;
        self.imported = false;
        Ok(())
    }

    /// The body proxy standing, stride 7: ax, ay, az, bx, by, bz, radius: the rig's capsules at
    /// rest (an imported avatar's, fitted to its mesh, while its rig is set), else the
    /// mannequin's. `posedCapsules` moves these, in this order.
    #[wasm_bindgen(js_name = bodyCapsules)]
    pub fn body_capsules(&self) -> Vec<f32> {
        match self.animation.rig() {
            Some(rig) => capsules_array(rig.capsules()),
            None => capsules_array(body::BODY),
        }
    }

    /// The body proxy posed for the frame shown while a clip plays (stride 7, as
    /// `bodyCapsules`, the same capsules in the same order); empty while the character stands.
    #[wasm_bindgen(js_name = posedCapsules)]
    pub fn posed_capsules(&self) -> Vec<f32> {
        self.animation
            .motion()
            .map_or_else(Vec::new, |m| capsules_array(m.posed_capsules()))
    }

    /// The rig the cape rides (what an export skinned to it needs), JSON, or `null` when the body
    /// has no skeleton: `{"joints": [{"name", "parent" (-1 for a root), "translation": [x, y, z],
    /// "rotation": [x, y, z, w], "scale": [x, y, z]}], "inverseBinds": [16 per joint, column-major],
    /// "capsuleJoints": [the joint of each capsule of bodyCapsules()]}`.
    #[wasm_bindgen(js_name = rigJson)]
    pub fn rig_json(&self) -> String {
        let Some(rig) = self.animation.rig() else {
            return "null".into();
        };
        let skeleton = rig.skeleton();
        let joints: Vec<serde_json::Value> = (0..skeleton.joint_count())
            .map(|j| {
                let rest = skeleton.rest()[j];
                serde_json::json!({
                    "name": skeleton.name(j),
                    "parent": skeleton.parent(j).map_or(-1, |p| p as i64),
                    "translation": rest.translation.to_array(),
                    "rotation": rest.rotation.to_array(),
                    "scale": rest.scale.to_array(),
                })
            })
            .collect();
        let inverse_binds: Vec<f64> = skeleton
            .inverse_binds()
            .iter()
            .flat_map(|m| m.to_cols_array())
            .collect();
        serde_json::json!({
            "joints": joints,
            "inverseBinds": inverse_binds,
            "capsuleJoints": rig.capsule_joints(),
        })
        .to_string()
    }

    /// The cape's skin on the rig: four joint indices a vertex (empty without a rig).
    #[wasm_bindgen(js_name = capeSkinJoints)]
    pub fn cape_skin_joints(&self) -> Vec<u16> {
        self.animation.rig().map_or_else(Vec::new, |r| {
            r.skin().joints().iter().flatten().copied().collect()
        })
    }

    /// The cape's skin on the rig: four weights a vertex, summing to 1 (empty without a rig).
    #[wasm_bindgen(js_name = capeSkinWeights)]
    pub fn cape_skin_weights(&self) -> Vec<f32> {
        self.animation.rig().map_or_else(Vec::new, |r| {
            r.skin().weights().iter().flatten().copied().collect()
        })
    }

    /// While a clip plays, every joint's local transform at the frame shown, 10 a joint:
    /// translation xyz, rotation xyzw, scale xyz (empty while the character stands).
    #[wasm_bindgen(js_name = jointLocals)]
    pub fn joint_locals(&self) -> Vec<f64> {
        self.animation.motion().map_or_else(Vec::new, |m| {
            m.pose()
                .locals()
                .iter()
                .flat_map(|l| {
                    let (t, r, s) = (l.translation, l.rotation, l.scale);
                    [t.x, t.y, t.z, r.x, r.y, r.z, r.w, s.x, s.y, s.z]
                })
                .collect()
        })
    }

    /// While a clip plays, each vertex's place before skinning (xyz per vertex, a copy): the
    /// positions are the cape's skin applied to it, less the push-out from the posed body. Empty
    /// while the character stands.
    #[wasm_bindgen(js_name = unposedPositions)]
    pub fn unposed_positions(&self) -> Vec<f32> {
        self.animation.unposed_positions().to_vec()
    }

    /// The clips the character can play (what `clip` may name), JSON: `[{"name", "duration"
    /// (seconds), "looping"}]`; empty when the body has no skeleton (an avatar's mesh, or none).
    pub fn clips(&self) -> String {
        let clips: Vec<serde_json::Value> = self
            .animation
            .rig()
            .map(|rig| rig.clips())
            .unwrap_or_default()
            .iter()
            .map(|c| {
                serde_json::json!({
                    "name": c.name,
                    "duration": c.clip.duration(),
                    "looping": c.clip.looping(),
                })
            })
            .collect();
        serde_json::Value::Array(clips).to_string()
    }
}

impl BillowHandle {
    /// An animation of `template` on `body` under `params`, riding the avatar's rig on its mesh:
    /// a clip the new body's rig lacks is dropped (the character stands), as a new body drops it.
    fn animate(
        &self,
        template: Template,
        body: Body,
        mut params: Params,
    ) -> Result<Animation, billow_core::AnimationError> {
        let skeleton = match body {
            Body::Mesh(_) => self.skeleton.clone(),
            _ => None,
        };
        let known = match (&body, &skeleton) {
            (Body::Mannequin, _) => billow_core::motion::check_mannequin_clip(&params).is_ok(),
            (Body::Mesh(_), Some(s)) => s.clips().iter().any(|c| c.name == params.clip),
            _ => false,
        };
        if !known {
            params.clip.clear();
        }
        Animation::with_skeleton(template, body, skeleton, params)
    }
}

/// Capsules as a flat array, stride 7: ax, ay, az, bx, by, bz, radius.
fn capsules_array(capsules: &[body::Capsule]) -> Vec<f32> {
    capsules
        .iter()
        .flat_map(|c| [c.a.x, c.a.y, c.a.z, c.b.x, c.b.y, c.b.z, c.radius])
        .collect()
}

/// A skeleton from JavaScript: one name per three coordinates, every coordinate finite.
fn joints_arg(names: Vec<String>, positions: &[f32]) -> Result<Vec<Joint>, JsValue> {
    if positions.len() != 3 * names.len() {
        return Err(core_error(
            Some("avatar"),
            &format!(
                "avatar: {} joint names but {} joint coordinates (3 per joint)",
                names.len(),
                positions.len()
            ),
        ));
    }
    let (points, _) = positions.as_chunks::<3>();
    names
        .into_iter()
        .zip(points)
        .map(|(name, &p)| {
            if p.iter().all(|c| c.is_finite()) {
                Ok(Joint {
                    name,
                    position: Vec3::from_array(p),
                })
            } else {
                Err(core_error(
                    Some("avatar"),
                    &format!("avatar: the joint {name} has a NaN or infinite coordinate"),
                ))
            }
        })
        .collect()
}

/// What `setAvatar` reports about an avatar (no timings: the same avatar gives the same text).
fn avatar_json(avatar: &MeshBody, fit: &AvatarFit) -> String {
    let (min, max) = avatar.bounds();
    let mut fit_json = serde_json::json!({
        "from": match fit.from {
            FitSource::Skeleton => "skeleton",
            FitSource::Mesh => "mesh",
        },
        "scale": fit.fit.scale,
        "translation": fit.fit.translation.to_array(),
    });
    if let Some(problem) = &fit.problem {
        fit_json["reason"] = problem.to_string().into();
    }
    if let Some(bones) = &fit.bones {
        fit_json["bones"] = serde_json::json!({
            "neck": bones.neck,
            "shoulders": bones.shoulders,
            "shoulderPoints": bones.shoulder_points.map(|p| p.to_array()),
            "movedBack": bones.moved_back,
        });
    }
    serde_json::json!({
        "triangles": avatar.triangle_count(),
        "bounds": { "min": min.to_array(), "max": max.to_array() },
        "cellSize": avatar.cell_size(),
        "fit": fit_json,
    })
    .to_string()
}

/// A frame number from JavaScript: a whole, non-negative number that fits 32 bits (wasm-bindgen
/// would wrap −1 to 4294967295 silently).
fn frame_number(what: &str, value: f64) -> Result<u32, JsValue> {
    if value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value <= u32::MAX as f64 {
        Ok(value as u32)
    } else {
        Err(core_error(
            Some("frame"),
            &format!("{what}: {value} is not a frame number (a whole number from 0)"),
        ))
    }
}

/// The default parameters as JSON.
#[wasm_bindgen(js_name = defaultParamsJson)]
pub fn default_params_json() -> String {
    Params::default().to_json()
}

/// The named presets: `[{"name": "...", "params": {...}}, ...]`.
#[wasm_bindgen(js_name = presetsJson)]
pub fn presets_json() -> String {
    let list: Vec<serde_json::Value> = presets::presets()
        .into_iter()
        .map(|(name, params)| {
            serde_json::json!({ "name": name, "params": serde_json::from_str::<serde_json::Value>(&params.to_json()).expect("params serialise") })
        })
        .collect();
    serde_json::Value::Array(list).to_string()
}

/// How a user interface shows the parameters, and what they accept:
/// `{"fields": {path: FieldLimit}, "choices": {path: FieldChoice}, "maxEmitters": 8, "keyable":
/// [path], "maxKeys", "maxKeyFrame", "crestEdits": {"maxEdits", "maxBlend", "maxOffset",
/// "maxHeight", "maxWeight"}}`.
#[wasm_bindgen(js_name = paramLimitsJson)]
pub fn param_limits_json() -> String {
    let fields: serde_json::Map<String, serde_json::Value> = FIELD_LIMITS
        .iter()
        .map(|l| (l.path.to_string(), serde_json::json!(l)))
        .collect();
    let choices: serde_json::Map<String, serde_json::Value> = FIELD_CHOICES
        .iter()
        .map(|c| (c.path.to_string(), serde_json::json!(c)))
        .collect();
    serde_json::json!({
        "fields": fields,
        "choices": choices,
        "maxEmitters": MAX_EMITTERS,
        "keyable": KEYABLE_FIELDS,
        "maxKeys": MAX_KEYS,
        "maxKeyFrame": MAX_KEY_FRAME,
        "crestEdits": {
            "maxEdits": crest_edit::MAX_CREST_EDITS,
            "maxBlend": crest_edit::MAX_BLEND,
            "maxOffset": crest_edit::MAX_OFFSET,
            "maxHeight": crest_edit::MAX_HEIGHT_CHANGE,
            "maxWeight": crest_edit::MAX_WEIGHT_CHANGE,
        },
    })
    .to_string()
}

/// The parameters (JSON, valid) as they stand at timeline frame `frame`: each keyed field at its
/// curve's value there, the tracks kept. What the panel shows at a frame.
#[wasm_bindgen(js_name = paramsAtFrame)]
pub fn params_at_frame(params_json: &str, frame: f64) -> Result<String, JsValue> {
    Ok(keys::params_at(&parse(params_json)?, frame as f32).to_json())
}

/// Where each emitter's keyed origin and direction go over frames `first` to `last`, every `step`
/// frames (at most 2,000 samples): per sample, per emitter, the origin's u, v and the unit
/// direction's x, y (stride 4 × the emitter count). What the pattern editor draws as a trail.
#[wasm_bindgen(js_name = emitterPaths)]
pub fn emitter_paths(
    params_json: &str,
    first: f64,
    last: f64,
    step: f64,
) -> Result<Vec<f32>, JsValue> {
    let params = parse(params_json)?;
    let step = if step.is_finite() && step > 0.0 {
        step
    } else {
        1.0
    };
    let (first, last) = (first.max(0.0), last.min(keys::MAX_KEY_FRAME as f64));
    let samples = if last >= first {
        ((last - first) / step) as usize + 1
    } else {
        0
    };
    let mut out = Vec::with_capacity(4 * params.emitters.len() * samples.min(2000));
    for i in 0..samples.min(2000) {
        let at = keys::params_at(&params, (first + i as f64 * step) as f32);
        for e in &at.emitters {
            let d = e.unit_direction();
            out.extend_from_slice(&[e.origin[0], e.origin[1], d.x, d.y]);
        }
    }
    Ok(out)
}

/// `undefined` when these parameters (JSON) are valid on the default cape (every field, and the
/// peak and cost budgets), else `{ field, message }` as the errors carry them.
#[wasm_bindgen(js_name = validateParams)]
pub fn validate_params(json: &str) -> JsValue {
    match Params::from_json(json).and_then(|p| {
        check_params(&p, pattern::bounds(), CapeSize::Default)?;
        billow_core::motion::check_mannequin_clip(&p)
    }) {
        Ok(()) => JsValue::UNDEFINED,
        Err(e) => {
            let problem = Object::new();
            describe(&problem, e.field(), &e.to_string());
            problem.into()
        }
    }
}

/// Panics, which traps the module (wasm32 has no unwinding): the app's test builds reach it only
/// through their test hook, to check that a trapped core is replaced and never called again. It
/// takes and returns nothing, so no input from a page or a link can reach it.
#[wasm_bindgen(js_name = trapForTests)]
pub fn trap_for_tests() {
    panic!("trapForTests: the test build asked the core to trap");
}
