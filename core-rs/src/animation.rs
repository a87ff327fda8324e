//! The per-frame pipeline, in seven steps: peaks, the free-edge rule, the power diagram, the
//! field (the profile), smoothing in time, positions (deformability and the body), normals.

use crate::body::{self, Body};
use crate::cost::{self, CapeSize, SceneCost};
use crate::crest_edit::CrestEdits;
use crate::deformability;
use crate::emitter::{self, LivePeak, Stream};
use crate::fill::{self, Swing, SwingFrame};
use crate::free_edge::FreeEdge;
use crate::geometry::Rect;
use crate::keys::{Keys, SceneField, Side};
use crate::motion::{self, AvatarSkeleton, Motion, Rig};
use crate::params::{Params, ParamsError, ProfileKind, MAX_PEAKS};
use crate::power_diagram::PowerDiagram;
use crate::profile::{Profile, Ridge, ValleyMark};
use crate::skeleton::Skin;
use crate::template::{accumulate_face_normals, FreeEdges, TemplateError};
use crate::temporal::TemporalFilter;
use crate::{Peak, Template};
use glam::{Vec3, Vec3A};
use std::fmt;
use std::sync::Arc;

/// Why an animation could not be made.
#[derive(Clone, Debug, PartialEq)]
pub enum AnimationError {
    /// The parameters were rejected.
    Params(ParamsError),
}

impl fmt::Display for AnimationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AnimationError::Params(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for AnimationError {}

impl From<ParamsError> for AnimationError {
    fn from(e: ParamsError) -> Self {
        AnimationError::Params(e)
    }
}

/// A cape animation: a template, parameters, and the state of the current frame.
///
/// Frame 0 is `prerollFrames` frames into the wind, so the cloth is already in motion. Any frame
/// can be computed directly ([`Animation::seek`]); once running, [`Animation::step`] does not
/// allocate.
///
/// With smoothing in time (`timeSmoothing` > 0) the field of frame t is the bell-shaped average
/// of the raw fields of frames t − 3r to t + 3r (the `temporal` module): a step computes one new
/// raw frame, 3r frames ahead, and a seek computes all 6r + 1 of them (with the smooth profile,
/// only at its sampling grid's nodes: the vertices read the frame shown). The peaks, cells and
/// valleys read here are always those of the frame shown.
#[derive(Clone)]
pub struct Animation {
    template: Template,
    params: Params,
    body: Body,
    geodesic: Vec<f32>,
    rest_clearance: Vec<f32>,
    /// The fill's swing of this template (from its pins), and its table for the frame shown.
    swing: Swing,
    swing_frame: SwingFrame,
    /// Per vertex, the body's distance from its swung place as last measured, and the fill angle
    /// it was measured at (−∞: not yet), so that a frame queries the body only for the vertices
    /// that may reach it (see [`SwungPlaces`]).
    swing_clearance: Vec<(f32, f32)>,
    deformability: Vec<f32>,
    free_edge: FreeEdge,
    /// The keyframe tracks, and each emitter's stream in time.
    keys: Keys,
    streams: Vec<Stream>,
    /// The crest edits.
    edits: CrestEdits,
    /// The rig the cape rides when its character moves (the mannequin's on the mannequin), and
    /// the clip the scene plays on it (docs/model.md §21).
    rig: Option<Arc<Rig>>,
    motion: Option<Motion>,
    /// An imported avatar's skeleton, clips and fitted body, which the rig is made from on that
    /// avatar's body ([`Animation::set_avatar_skeleton`]).
    avatar_skeleton: Option<Arc<AvatarSkeleton>>,
    profile: Profile,
    frame: u32,
    /// The peaks, partition and valleys of the raw frames from the one shown to the newest:
    /// frame f in slot f mod (3r + 1).
    frames: Vec<FrameState>,
    /// Smoothing in time, of the values the profile samples a raw frame into (the smooth
    /// profile's grid nodes, which the field is linear in and which are far fewer than the
    /// mesh's vertices; the paper profile's vertices).
    filter: TemporalFilter,
    /// The profile's values smoothed in time, for the frame shown.
    smoothed: Vec<f32>,
    field: Vec<f32>,
    offsets: Vec<f32>,
    positions: Vec<f32>,
    /// While a clip plays, each vertex's place before skinning, X + n·k·m (swung by the fill):
    /// what an export skinned to the rig moves by its skin (empty while the character stands).
    unposed: Vec<f32>,
    normals: Vec<f32>,
    normal_acc: Vec<Vec3A>,
    /// Per weld, the sum of its vertices' fields (the seam blend's scratch).
    weld_sum: Vec<f32>,
    /// Per seam site, its weld's mean field minus its own.
    site_delta: Vec<f32>,
    /// A seek in slices under way ([`Animation::begin_seek`]).
    slices: Option<SeekSlices>,
}

/// The raw frames a seek in slices has left to compute, and the frame it goes to.
#[derive(Clone, Copy, Debug)]
struct SeekSlices {
    to: u32,
    next: i64,
    last: i64,
}

/// One raw frame's peaks, partition and valleys.
#[derive(Clone, Debug, Default)]
struct FrameState {
    live: Vec<LivePeak>,
    peaks: Vec<Peak>,
    powers: Vec<f32>,
    life: Vec<f32>,
    ridges: Vec<Ridge>,
    diagram: PowerDiagram,
    valleys: Vec<ValleyMark>,
}

impl FrameState {
    fn with_capacity(peaks: usize) -> FrameState {
        FrameState {
            live: Vec::with_capacity(peaks),
            peaks: Vec::with_capacity(peaks),
            powers: Vec::with_capacity(peaks),
            life: Vec::with_capacity(peaks),
            ridges: Vec::with_capacity(peaks),
            diagram: PowerDiagram::new(),
            valleys: Vec::with_capacity(4 * peaks),
        }
    }
}

/// Validates `params` for a cape of `cape`'s size whose pattern's bounding box is `bounds`:
/// every field, that the emitters keep no more than [`MAX_PEAKS`] peaks alive on it, and that a
/// seek and a step stay within the cost budget ([`crate::cost`]), naming the field to change
/// when they do not.
pub fn check_params(params: &Params, bounds: Rect, cape: CapeSize) -> Result<(), ParamsError> {
    params.validate()?;
    let estimate = emitter::peak_budget(params, &bounds);
    if estimate > MAX_PEAKS {
        return Err(ParamsError::TooManyPeaks { estimate });
    }
    let cost = SceneCost::of(params, bounds, cape);
    if !cost.within_budget() {
        let relief = cost::relief(params, bounds, cape);
        return Err(ParamsError::TooCostly {
            field: relief.field,
            advice: relief.advice,
            seek: cost.seek,
            step: cost.step,
        });
    }
    Ok(())
}

impl fmt::Debug for Animation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Animation")
            .field("vertices", &self.template.vertex_count())
            .field("frame", &self.frame)
            .field("peaks", &self.peaks().len())
            .field("params", &self.params)
            .finish()
    }
}

impl Animation {
    /// An animation of `template` under `params`, at frame 0, kept out of the mannequin when the
    /// template hangs on it ([`Template::hangs_on_avatar`]) and free otherwise.
    pub fn new(template: Template, params: Params) -> Result<Animation, AnimationError> {
        let body = if template.hangs_on_avatar() {
            Body::Mannequin
        } else {
            Body::None
        };
        Self::with_body(template, body, params)
    }

    /// An animation of `template` under `params`, kept out of `body`, at frame 0.
    pub fn with_body(
        template: Template,
        body: Body,
        params: Params,
    ) -> Result<Animation, AnimationError> {
        Self::with_skeleton(template, body, None, params)
    }

    /// An animation of `template` under `params`, kept out of `body`, riding `skeleton` (an
    /// imported avatar's, whose body `body` is) when given, at frame 0.
    pub fn with_skeleton(
        template: Template,
        body: Body,
        skeleton: Option<Arc<AvatarSkeleton>>,
        params: Params,
    ) -> Result<Animation, AnimationError> {
        Self::check(&template, &params)?;
        let rig = rig_for(&template, &body, skeleton.as_deref());
        let motion = Self::check_motion(rig.as_ref(), &params)?;
        let n = template.vertex_count();
        let geodesic = Self::geodesic(&template);
        let swing = Swing::new(template.positions(), template.normals(), &geodesic);
        let rest_clearance = rest_clearance(&body, template.positions());
        let profile = Profile::new(&params, template.uvs(), template.bounds());
        let mut animation = Animation {
            deformability: Vec::new(),
            free_edge: FreeEdge::none(),
            keys: Keys::default(),
            streams: Vec::new(),
            edits: CrestEdits::default(),
            rig,
            motion,
            avatar_skeleton: skeleton,
            geodesic,
            rest_clearance,
            swing,
            swing_frame: SwingFrame::default(),
            swing_clearance: vec![UNMEASURED; n],
            profile,
            frame: 0,
            frames: Vec::new(),
            filter: TemporalFilter::default(),
            smoothed: Vec::new(),
            slices: None,
            field: vec![0.0; n],
            offsets: vec![0.0; n],
            positions: vec![0.0; 3 * n],
            unposed: Vec::new(),
            normals: vec![0.0; 3 * n],
            normal_acc: vec![Vec3A::ZERO; n],
            weld_sum: vec![0.0; template.welds().weld_share.len()],
            site_delta: vec![0.0; template.welds().sites.len()],
            template,
            params,
            body,
        };
        animation.derive();
        animation.seek(0);
        Ok(animation)
    }

    fn geodesic(template: &Template) -> Vec<f32> {
        deformability::geodesic_distance(
            template.positions(),
            template.indices(),
            template.pinned(),
            &template.welds().representative,
        )
    }

    /// Paints pins and response (one per vertex; `None` goes back to the template's own pins, or
    /// to a response of 1) and re-evaluates the current frame. The geodesic distance is
    /// recomputed only when the pins changed, and the free-edge rule only when a boundary
    /// segment's freedom did, so painting response alone, or pins inside the cloth, is cheap. Welded
    /// vertices take their representative's values. On error nothing changes.
    pub fn set_paint(
        &mut self,
        pins: Option<&[bool]>,
        response: Option<&[f32]>,
    ) -> Result<(), TemplateError> {
        let free_before = self.template.free_edges().free;
        if self.template.paint(pins, response)? {
            self.geodesic = Self::geodesic(&self.template);
            let t = &self.template;
            self.swing = Swing::new(t.positions(), t.normals(), &self.geodesic);
            self.swing_clearance.fill(UNMEASURED);
            // The cape's skin carries the pinned band as one piece.
            if self.rig.is_some() {
                self.rig = rig_for(&self.template, &self.body, self.avatar_skeleton.as_deref());
                self.motion = Self::check_motion(self.rig.as_ref(), &self.params)
                    .ok()
                    .flatten();
            }
        }
        // The free-edge rule depends on the pins only where both ends of a boundary segment are
        // pinned: pins painted inside the cloth leave it (and its costly grid) alone.
        if self.template.free_edges().free != free_before {
            self.derive();
        } else {
            self.derive_deformability();
        }
        self.seek(self.frame);
        Ok(())
    }

    /// The clip `params` names on `rig` (none when they name none), or the error that names the
    /// field `clip`.
    fn check_motion(
        rig: Option<&Arc<Rig>>,
        params: &Params,
    ) -> Result<Option<Motion>, ParamsError> {
        match rig {
            Some(rig) => Motion::new(rig, params),
            None if params.clip.is_empty() => Ok(None),
            None => Err(ParamsError::Invalid {
                field: "clip".into(),
                reason: format!(
                    "no clip named \"{}\": this avatar has no skeleton to play it on",
                    params.clip
                ),
            }),
        }
    }

    fn check(template: &Template, params: &Params) -> Result<(), ParamsError> {
        check_params(
            params,
            template.bounds(),
            CapeSize::Fixed(template.vertex_count()),
        )
    }

    /// Per-template state that depends on the parameters.
    fn derive(&mut self) {
        self.derive_deformability();
        let FreeEdges { loops, free } = self.template.free_edges();
        self.free_edge = FreeEdge::new(
            &loops,
            &free,
            self.template.bounds(),
            self.params.free_edge_distance,
            self.params.free_edge_strength,
        );
        self.derive_wind();
    }

    /// k_v · response_v from the geodesic distance, the pins and the painted response.
    fn derive_deformability(&mut self) {
        self.deformability = deformability::deformability(
            &self.geodesic,
            self.template.pinned(),
            self.template.response(),
            self.params.pin_radius,
        );
    }

    /// Per-emitter state that depends on the parameters (cheap: no per-vertex work).
    fn derive_wind(&mut self) {
        self.keys = Keys::new(&self.params);
        self.edits = CrestEdits::new(&self.params);
        let bounds = self.template.bounds();
        let mut before = std::mem::take(&mut self.streams).into_iter();
        let wind = self.motion.as_ref().map(|m| m.wind());
        self.streams = (0..self.params.emitters.len())
            .map(|i| Stream::new(&self.params, &self.keys, i, &bounds, before.next(), wind))
            .collect();
        self.profile
            .update(&self.params, self.template.uvs(), self.template.bounds());
        let radius = cost::smoothing_radius(&self.params);
        let values = self.profile.value_count();
        if radius != self.filter.radius()
            || values != self.filter.value_count()
            || self.frames.is_empty()
        {
            self.filter = TemporalFilter::new(radius, values);
            self.smoothed.clear();
            self.smoothed.resize(values, 0.0);
            let slots = self.filter.lag() + 1;
            // Room for the peaks the emitters can keep alive (slots grow if later ones need more).
            let budget = emitter::peak_budget(&self.params, &self.template.bounds());
            self.frames.truncate(slots);
            self.frames
                .resize_with(slots, || FrameState::with_capacity(budget.min(MAX_PEAKS)));
        }
    }

    /// Changes the parameters and re-evaluates the current frame number under them. On error
    /// nothing changes.
    pub fn set_params(&mut self, params: Params) -> Result<(), AnimationError> {
        self.begin_set_params(params)?;
        while !self.continue_seek(usize::MAX) {}
        Ok(())
    }

    /// Keeps the cape out of `body` from now on, and re-evaluates the current frame.
    ///
    /// The rig follows the body: the mannequin's on the mannequin, none on another body until
    /// its skeleton is given ([`Animation::set_avatar_skeleton`]); a clip the scene names that
    /// the new rig lacks is dropped (the character stands).
    pub fn set_body(&mut self, body: Body) {
        self.rest_clearance = rest_clearance(&body, self.template.positions());
        self.body = body;
        self.avatar_skeleton = None;
        self.swing_clearance.fill(UNMEASURED);
        self.rerig();
    }

    /// Rides `skeleton` (an imported avatar's, whose mesh the body is), or no skeleton: the cape
    /// is bound to it (or keeps the skin given with it), and the scene's clip plays on it, or is
    /// dropped when it has no clip of that name. On the mannequin the mannequin's rig stays.
    pub fn set_avatar_skeleton(&mut self, skeleton: Option<Arc<AvatarSkeleton>>) {
        self.avatar_skeleton = skeleton;
        self.rerig();
    }

    /// The rig for the body and the template, and the clip on it; re-evaluates the frame.
    fn rerig(&mut self) {
        self.rig = rig_for(&self.template, &self.body, self.avatar_skeleton.as_deref());
        let had = self.motion.is_some();
        self.motion = Self::check_motion(self.rig.as_ref(), &self.params)
            .ok()
            .flatten();
        if self.motion.is_none() && !self.params.clip.is_empty() {
            self.params.clip.clear();
        }
        if had || self.motion.is_some() {
            self.derive_wind();
            return self.seek(self.frame);
        }
        self.finish();
    }

    /// Advances one frame and evaluates it. On the last frame (2³² − 1) it stays there:
    /// frame numbers never wrap.
    pub fn step(&mut self) {
        // A seek in slices left unfinished leaves the smoothing's sums partial: seek instead.
        if self.slices.is_some() {
            return self.seek(self.frame.saturating_add(1));
        }
        if self.frame == u32::MAX {
            return self.seek(u32::MAX);
        }
        self.frame += 1;
        if self.filter.radius() == 0 {
            self.raw_frame(self.frame as i64);
            self.profile.read(None, &mut self.field);
        } else {
            // 5. Smoothing in time: the raw frame 3r ahead completes the average of the frame
            // shown.
            self.raw_frame(self.frame as i64 + self.filter.lag() as i64);
            self.filter.push(self.profile.values(), &mut self.smoothed);
            self.profile.read(Some(&self.smoothed), &mut self.field);
        }
        self.finish();
    }

    /// Goes to `frame` and evaluates it.
    pub fn seek(&mut self, frame: u32) {
        self.begin_seek(frame);
        while !self.continue_seek(usize::MAX) {}
    }

    /// Starts a seek to `frame` that [`Animation::continue_seek`] computes in slices, so a caller
    /// can do other things between them (the app's core worker sees newer requests) and drop a
    /// seek no longer wanted. Returns how many raw frames it computes (6r + 1; 1 without smoothing
    /// in time). Until it is finished the frame shown stays the previous one; its peaks, cells and
    /// valleys may already be overwritten, and a step seeks instead.
    pub fn begin_seek(&mut self, frame: u32) -> usize {
        // 5. Smoothing in time: the average of the raw frames from 3r before to 3r after.
        let lag = self.filter.lag() as i64;
        if self.filter.radius() > 0 {
            self.filter.reset();
        }
        self.slices = Some(SeekSlices {
            to: frame,
            next: frame as i64 - lag,
            last: frame as i64 + lag,
        });
        2 * lag as usize + 1
    }

    /// Computes up to `raw_frames` more raw frames of the seek under way (at least one); true when
    /// the seek is done and its frame evaluated (also when none is under way). The result is the
    /// same bits as [`Animation::seek`]'s however it is sliced.
    pub fn continue_seek(&mut self, raw_frames: usize) -> bool {
        let Some(SeekSlices { to, mut next, last }) = self.slices else {
            return true;
        };
        // usize::MAX (one whole seek) does not fit an i64 on 64-bit targets: saturate.
        let slice = i64::try_from(raw_frames.max(1)).unwrap_or(i64::MAX);
        let stop = next.saturating_add(slice - 1).min(last);
        let smoothing = self.filter.radius() > 0;
        while next <= stop {
            self.raw_frame(next);
            if smoothing {
                self.filter.push(self.profile.values(), &mut self.smoothed);
            }
            next += 1;
        }
        if next <= last {
            self.slices = Some(SeekSlices { to, next, last });
            return false;
        }
        self.slices = None;
        self.frame = to;
        if smoothing {
            self.profile.read(Some(&self.smoothed), &mut self.field);
        } else {
            self.profile.read(None, &mut self.field);
        }
        self.finish();
        true
    }

    /// Checks and applies new parameters like [`Animation::set_params`], but leaves the current
    /// frame to re-evaluate to a seek in slices it begins ([`Animation::begin_seek`]); returns
    /// its raw frames. On error nothing changes.
    pub fn begin_set_params(&mut self, params: Params) -> Result<usize, AnimationError> {
        Self::check(&self.template, &params)?;
        let motion = Self::check_motion(self.rig.as_ref(), &params)?;
        self.motion = motion;
        let rederive = params.pin_radius != self.params.pin_radius
            || params.free_edge_distance != self.params.free_edge_distance
            || params.free_edge_strength != self.params.free_edge_strength;
        self.params = params;
        if rederive {
            self.derive();
        } else {
            self.derive_wind();
        }
        Ok(self.begin_seek(self.frame))
    }

    /// Steps 1–4 for raw frame `frame`: its peaks, the free-edge rule, its power diagram and its
    /// field, sampled into the profile's values (and its valleys kept for drawing).
    fn raw_frame(&mut self, frame: i64) {
        let bounds = self.template.bounds();
        let slot = frame.rem_euclid(self.frames.len() as i64) as usize;
        let state = &mut self.frames[slot];

        // 1. Peaks.
        emitter::peaks_at(
            &self.params,
            &self.keys,
            &self.edits,
            &self.streams,
            &bounds,
            frame,
            &mut state.live,
        );

        // 2. The free-edge rule, and each peak's power in the diagram.
        state.peaks.clear();
        state.powers.clear();
        state.life.clear();
        state.ridges.clear();
        for p in &state.live {
            let peak = self.free_edge.adjust_peak(Peak {
                pos: p.pos,
                height: p.height,
                weight: p.weight,
            });
            let emitter = &self.params.emitters[p.emitter as usize];
            state.powers.push(self.profile.power(p, &peak, p.spacing));
            state.peaks.push(peak);
            state.life.push(p.life);
            // The paper profile draws the paper's round crests.
            let ratio = match self.params.profile {
                ProfileKind::Smooth => emitter.ridge,
                ProfileKind::Paper => 1.0,
            };
            state.ridges.push(Ridge::new(p.direction, ratio));
        }

        // 3. The power diagram.
        state
            .diagram
            .build_with_powers(&state.peaks, &state.powers, bounds);

        // 4. The field, as the values the profile smooths in time.
        let (diagram, life, ridges) = (&state.diagram, &state.life, &state.ridges);
        self.profile
            .sample(diagram, self.template.uvs(), life, ridges, &self.free_edge);
        self.profile.valleys(diagram, &mut state.valleys);
    }

    /// Steps 6 and 7: turns the current field into offsets, positions and normals.
    fn finish(&mut self) {
        self.blend_seams();
        // 6. Positions: swung by the fill, along the (swung) template normal by k_v · m_v, pushed
        // out of the body. The body is matched once, outside the loop over the vertices.
        let t = emitter::wind_clock(&self.params, self.frame as i64);
        let fill = self.keys.scene_value(
            SceneField::Fill,
            self.keys.timeline_frame(t as f64, Side::At),
            Side::At,
            self.params.fill,
        );
        // The character's pose at the frame's clip time, and the lift its motion adds.
        let fill = match &mut self.motion {
            Some(m) => {
                m.set_time(
                    motion::clip_time(&self.params, self.frame as i64),
                    self.params.motion_response,
                );
                (fill + m.lift()).min(1.0)
            }
            None => fill,
        };
        let theta = fill::fill_angle(fill, self.mean_gust());
        let swinging = theta > 0.0 && self.swing.is_active();
        if swinging {
            self.swing.frame(theta, &mut self.swing_frame);
        }
        let swung = swinging.then(|| SwungPlaces {
            swing: &self.swing,
            frame: &self.swing_frame,
            measured: &mut self.swing_clearance,
            theta,
        });
        let place = Placement {
            rest: self.template.positions(),
            normals: self.template.normals(),
            pinned: self.template.pinned(),
            deformability: &self.deformability,
            field: &self.field,
            rest_clearance: &self.rest_clearance,
        };
        let offsets = &mut self.offsets;
        if let Some(motion) = &mut self.motion {
            let collide = self.params.collision && !self.body.is_none();
            self.unposed.resize(self.positions.len(), 0.0);
            let (unposed, _) = self.unposed.as_chunks_mut::<3>();
            let (positions, _) = self.positions.as_chunks_mut::<3>();
            place.run_posed(offsets, positions, unposed, swung, motion, collide);
            self.recompute_normals();
            return;
        }
        let (positions, _) = self.positions.as_chunks_mut::<3>();
        match (&self.body, self.params.collision) {
            (Body::Mannequin, true) => place.run(
                offsets,
                positions,
                swung,
                body::may_touch,
                body::push_out,
                body::body_distance,
            ),
            (Body::Mesh(mesh), true) => place.run(
                offsets,
                positions,
                swung,
                |rest, offset| mesh.may_touch(rest, offset),
                |p| mesh.push_out(p),
                |p| mesh.distance(p),
            ),
            _ => place.run(
                offsets,
                positions,
                swung,
                |_, _| false,
                |p| p,
                |_| f32::INFINITY,
            ),
        }
        // 7. Normals.
        self.recompute_normals();
    }

    /// The emitters' mean gust g(t) at the frame shown (what modulates the fill).
    fn mean_gust(&self) -> f32 {
        if self.streams.is_empty() {
            return 0.0;
        }
        let t = emitter::wind_clock(&self.params, self.frame as i64);
        self.streams
            .iter()
            .map(|s| s.gust(&self.keys, t))
            .sum::<f32>()
            / self.streams.len() as f32
    }

    /// Welds (docs/model.md §15.2): the two sides of a UV seam lie apart in material space, so
    /// their fields differ. Near a seam each vertex takes, eased out over `SEAM_BLEND`, the
    /// difference between its weld's mean field and its nearest site's own, so the field meets
    /// the mean at the seam from both sides without a step; then every vertex of a weld reads
    /// its representative's field, so co-located vertices get the same offset and stay
    /// co-located to the bit (their rest positions, normals and deformability are equal
    /// already). The default cape has no welds.
    fn blend_seams(&mut self) {
        let welds = self.template.welds();
        if welds.members.is_empty() {
            return;
        }
        let (sum, delta) = (&mut self.weld_sum, &mut self.site_delta);
        sum.iter_mut().for_each(|s| *s = 0.0);
        for (&v, &w) in welds.sites.iter().zip(&welds.site_weld) {
            sum[w as usize] += self.field[v as usize];
        }
        for ((d, &v), &w) in delta.iter_mut().zip(&welds.sites).zip(&welds.site_weld) {
            *d = sum[w as usize] * welds.weld_share[w as usize] - self.field[v as usize];
        }
        for b in &welds.blend {
            self.field[b.vertex as usize] += b.weight * delta[b.site as usize];
        }
        for &m in &welds.members {
            self.field[m as usize] = self.field[welds.representative[m as usize] as usize];
        }
    }

    fn recompute_normals(&mut self) {
        let acc = &mut self.normal_acc;
        acc.iter_mut().for_each(|n| *n = Vec3A::ZERO);
        let (pos, _) = self.positions.as_chunks::<3>();
        accumulate_face_normals(|v| Vec3A::from(pos[v]), self.template.indices(), acc);
        // Welds: a seam's vertices sum their triangles into the representative, which hands the
        // sum back, so the normals across a seam are equal and shade as one surface.
        let welds = self.template.welds();
        for &m in &welds.members {
            let r = welds.representative[m as usize] as usize;
            let n = acc[m as usize];
            acc[r] += n;
        }
        for &m in &welds.members {
            acc[m as usize] = acc[welds.representative[m as usize] as usize];
        }
        let (out, _) = self.normals.as_chunks_mut::<3>();
        for ((o, n), rest) in out.iter_mut().zip(acc.iter()).zip(self.template.normals()) {
            *o = Vec3::from(*n).try_normalize().unwrap_or(*rest).to_array();
        }
    }

    /// The peaks, partition and valleys of the frame shown.
    fn shown(&self) -> &FrameState {
        &self.frames[self.frame as usize % self.frames.len()]
    }

    /// The template.
    pub fn template(&self) -> &Template {
        &self.template
    }
    /// The body the cape is kept out of.
    pub fn body(&self) -> &Body {
        &self.body
    }
    /// The rig the cape rides when its character moves (the mannequin's on the mannequin).
    pub fn rig(&self) -> Option<&Rig> {
        self.rig.as_deref()
    }
    /// The clip playing, with the pose and posed body of the frame shown; `None` when the
    /// character stands.
    pub fn motion(&self) -> Option<&Motion> {
        self.motion.as_ref()
    }
    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }
    /// The current frame number.
    pub fn frame(&self) -> u32 {
        self.frame
    }
    /// Deformed positions of the current frame, xyz per vertex.
    pub fn positions(&self) -> &[f32] {
        &self.positions
    }
    /// While a clip plays, each vertex's place before skinning (xyz per vertex): the rest position
    /// swung by the fill and moved along its normal by the offset, so that
    /// [`Animation::positions`] is the rig's skin applied to it (less the push-out from the
    /// posed body). Empty while the character stands.
    pub fn unposed_positions(&self) -> &[f32] {
        if self.motion.is_some() {
            &self.unposed
        } else {
            &[]
        }
    }
    /// Unit normals of the deformed mesh, xyz per vertex.
    pub fn normals(&self) -> &[f32] {
        &self.normals
    }
    /// Signed offsets k_v · m_v along the template normals (metres).
    pub fn offsets(&self) -> &[f32] {
        &self.offsets
    }
    /// The field m_v before deformability (metres), smoothed in time when that is on.
    pub fn field(&self) -> &[f32] {
        &self.field
    }
    /// Deformability k_v per vertex.
    pub fn deformability(&self) -> &[f32] {
        &self.deformability
    }
    /// The current frame's peaks as the profile sees them (after the free-edge rule).
    pub fn peaks(&self) -> &[Peak] {
        &self.shown().peaks
    }
    /// Each current peak's life, 0 at birth and death, 1 in between.
    pub fn life(&self) -> &[f32] {
        &self.shown().life
    }
    /// The current frame's peaks as simulated (before the free-edge rule), with their emitters.
    pub fn live_peaks(&self) -> &[LivePeak] {
        &self.shown().live
    }
    /// The crest edits (by index) whose peak is not alive at the edited frame under the current
    /// parameters (a change of spacing, speed or seed can take it away): they edit nothing.
    pub fn missing_crest_edits(&self) -> Vec<usize> {
        let bounds = self.template.bounds();
        let mut peaks = Vec::new();
        (0..self.edits.edits().len())
            .filter(|&i| {
                let frame = self.edits.edits()[i].frame as i64;
                emitter::peaks_at(
                    &self.params,
                    &self.keys,
                    &CrestEdits::default(),
                    &self.streams,
                    &bounds,
                    frame,
                    &mut peaks,
                );
                self.edits.missing(i, &peaks)
            })
            .collect()
    }
    /// How each current peak's crest stretches across the wind (ratio 1 where it is round).
    pub fn ridges(&self) -> &[Ridge] {
        &self.shown().ridges
    }
    /// The current frame's power diagram: cells and neighbours.
    pub fn diagram(&self) -> &PowerDiagram {
        &self.shown().diagram
    }
    /// The current frame's valleys as the profile makes them (for drawing).
    pub fn valleys(&self) -> &[ValleyMark] {
        &self.shown().valleys
    }
    /// The box radius r of the smoothing in time (0 when off): frame t averages frames t − 3r to
    /// t + 3r.
    pub fn smoothing_radius(&self) -> usize {
        self.filter.radius()
    }

    /// FNV-1a (64-bit) of the positions of frames 0 to `frames` − 1, as little-endian f32 bits;
    /// the current frame is restored afterwards. Equal hashes mean bit-identical animations.
    pub fn frame_hash(&mut self, frames: u32) -> u64 {
        let keep = self.frame;
        let mut hash = 0xcbf2_9ce4_8422_2325u64;
        self.seek(0);
        for f in 0..frames {
            if f > 0 {
                self.step();
            }
            for x in &self.positions {
                for byte in x.to_bits().to_le_bytes() {
                    hash ^= byte as u64;
                    hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
                }
            }
        }
        self.seek(keep);
        hash
    }
}

/// The rig `template` rides on `body`: the mannequin's on the mannequin, `skeleton`'s (an
/// imported avatar's) on its mesh, none otherwise or when the cape cannot be skinned.
fn rig_for(
    template: &Template,
    body: &Body,
    skeleton: Option<&AvatarSkeleton>,
) -> Option<Arc<Rig>> {
    let rig = match (body, skeleton) {
        (Body::Mannequin, _) => Rig::mannequin(template.positions(), template.pinned()),
        (Body::Mesh(_), Some(skeleton)) => Rig::on_avatar(
            skeleton,
            template.positions(),
            template.indices(),
            template.pinned(),
            &template.weld_representatives(),
            None,
        ),
        _ => return None,
    };
    rig.ok().map(Arc::new)
}

/// How near the posed body a skinned vertex must come for the push-out to be asked: the
/// push-out's reach on the smooth union, which lies up to a quarter of its blend radius inside
/// the capsules' plain union (the distance measured here), and a margin.
const POSED_REACH: f32 = body::CLEARANCE + body::EASE + 0.25 * body::BLEND + 1e-4;

/// Each rest position's distance from `body` (what [`Body::may_touch`] starts from).
fn rest_clearance(body: &Body, rest: &[Vec3]) -> Vec<f32> {
    match body {
        Body::None => vec![f32::INFINITY; rest.len()],
        Body::Mesh(mesh) => mesh.distances(rest.iter().copied()),
        Body::Mannequin => rest.iter().map(|&p| body.distance(p)).collect(),
    }
}

/// A vertex whose distance from the body is not measured yet: a bound that always asks.
const UNMEASURED: (f32, f32) = (f32::NEG_INFINITY, 0.0);

/// What step 6 reads per vertex.
struct Placement<'a> {
    rest: &'a [Vec3],
    normals: &'a [Vec3],
    pinned: &'a [bool],
    deformability: &'a [f32],
    field: &'a [f32],
    rest_clearance: &'a [f32],
}

/// One frame's swing (docs/model.md §17), with each vertex's last measure of the body's distance
/// from its swung place. A vertex's place moves by at most [`Swing::sensitivity`] per radian of
/// fill angle and the body's distance is 1-Lipschitz, so the last measure less that much times how
/// far the angle has turned since bounds the distance now; only a vertex whose bound says it may
/// reach the body is measured again, and pushed out if it does. Measuring only decides which
/// vertices query the body (a query leaves a vertex clear of it where it is), so no frame depends
/// on when a vertex was last measured.
struct SwungPlaces<'a> {
    swing: &'a Swing,
    frame: &'a SwingFrame,
    measured: &'a mut [(f32, f32)],
    theta: f32,
}

impl Placement<'_> {
    /// The posed cape (docs/model.md §21.2): Y_v = skin_v(X_v + n_v · k_v·m_v) (X_v and n_v swung
    /// by the fill when `swung`), which is skin_v(X_v) + k_v·m_v · B_v n_v with B_v the blend's
    /// linear part (the posed normal three.js skins, unnormalised), then, when `collide`, the
    /// push-out from the posed body for the vertices that come within [`POSED_REACH`] of it.
    fn run_posed(
        &self,
        offsets: &mut [f32],
        positions: &mut [[f32; 3]],
        unposed: &mut [[f32; 3]],
        swung: Option<SwungPlaces>,
        motion: &mut Motion,
        collide: bool,
    ) {
        let skin: &Skin = motion.rig().skin();
        let skinning = motion.pose().skinning();
        for v in 0..self.rest.len() {
            let offset = self.deformability[v] * self.field[v];
            let (x, n) = match &swung {
                Some(s) => s.swing.place(s.frame, v, self.rest[v], self.normals[v]),
                None => (self.rest[v], self.normals[v]),
            };
            let placed = x + n * offset;
            unposed[v] = placed.to_array();
            offsets[v] = offset;
            positions[v] = skin.point(skinning, v, placed).to_array();
        }
        if collide {
            // The margin: the blend's width, and 5 cm for how far a push-out may move a vertex.
            motion.push_out(positions, self.pinned, POSED_REACH, body::BLEND + 0.05);
        }
    }

    /// Y_v = X_v + n_v · k_v·m_v (X_v and n_v swung by the fill when `swung`), then `push_out`
    /// for the vertices that `may_touch` the body (of signed distance `distance`).
    #[inline(always)]
    fn run(
        &self,
        offsets: &mut [f32],
        positions: &mut [[f32; 3]],
        swung: Option<SwungPlaces>,
        may_touch: impl Fn(f32, f32) -> bool,
        push_out: impl Fn(Vec3) -> Vec3,
        distance: impl Fn(Vec3) -> f32,
    ) {
        let Some(s) = swung else {
            for v in 0..self.rest.len() {
                let offset = self.deformability[v] * self.field[v];
                let mut y = self.rest[v] + self.normals[v] * offset;
                if may_touch(self.rest_clearance[v], offset) {
                    y = push_out(y);
                }
                offsets[v] = offset;
                positions[v] = y.to_array();
            }
            return;
        };
        for v in 0..self.rest.len() {
            let offset = self.deformability[v] * self.field[v];
            let (x, n) = s.swing.place(s.frame, v, self.rest[v], self.normals[v]);
            let (measured, at) = s.measured[v];
            let mut clearance = measured - (s.theta - at).abs() * s.swing.sensitivity(v);
            if may_touch(clearance, offset) {
                clearance = distance(x);
                s.measured[v] = (clearance, s.theta);
            }
            let mut y = x + n * offset;
            if may_touch(clearance, offset) {
                y = push_out(y);
            }
            offsets[v] = offset;
            positions[v] = y.to_array();
        }
    }
}
