//! A moving character under the cape (docs/model.md §21): the [`Rig`] the cape rides (a skeleton,
//! its clips, the cape's skin and the body's capsules bound to joints), the clip a scene plays
//! ([`Motion`]), and the apparent wind the character's movement makes ([`MotionWind`]).
//!
//! Everything here is a function of the clip's time, which is a function of the frame: the
//! frame's wind time (frames since the pre-roll began, modulo the loop) less the pre-roll, over
//! the frame rate ([`clip_time`]). So a seek is exact, and a loop whose length is a whole number
//! of the clip's cycles closes bit for bit.

use crate::body::{capsules_distance, push_out_of_capsules, Capsule, BODY};
use crate::params::{Params, ParamsError};
use crate::skeleton::{mannequin, Clip, Pose, Skeleton, SkeletonError, Skin};
use glam::{DVec3, Vec3};
use std::sync::Arc;

/// A clip a rig can play.
#[derive(Clone, Debug)]
pub struct RigClip {
    /// Its name, as a user picks it (and as `Params::clip` names it).
    pub name: String,
    /// The clip, over the rig's skeleton.
    pub clip: Clip,
    /// The velocity the clip stands for beyond its own root motion (metres per second, in the
    /// avatar's space): the mannequin's walk plays in place and travels at this velocity; a clip
    /// with root motion of its own has none.
    pub travel: Vec3,
}

/// What a cape rides: a skeleton, the clips it plays, the cape's skin on it, the body's capsules
/// each bound rigidly to a joint (what the cape is kept out of while the character moves), and
/// the joints whose motion makes the apparent wind (the chest) and says where the character
/// faces (the root).
#[derive(Clone, Debug)]
pub struct Rig {
    skeleton: Skeleton,
    clips: Vec<RigClip>,
    skin: Skin,
    patches: Patches,
    capsules: Vec<Capsule>,
    capsule_joints: Vec<usize>,
    chest: usize,
    root: usize,
}

impl Rig {
    /// The mannequin's rig with a cape of these rest positions and pins: its skeleton, its
    /// built-in clips, the cape skinned to its torso ([`mannequin::cape_skin`]) and [`BODY`]'s
    /// capsules on their joints.
    pub fn mannequin(positions: &[Vec3], pinned: &[bool]) -> Result<Rig, SkeletonError> {
        let clips = mannequin::clips()
            .into_iter()
            .map(|c| RigClip {
                name: c.name.to_string(),
                clip: c.clip,
                travel: c.travel,
            })
            .collect();
        Ok(Rig {
            skeleton: mannequin::skeleton(),
            clips,
            skin: mannequin::cape_skin(positions, pinned)?,
            patches: Patches::new(positions),
            capsules: BODY.to_vec(),
            capsule_joints: mannequin::CAPSULE_JOINTS.to_vec(),
            chest: mannequin::CHEST,
            root: mannequin::HIPS,
        })
    }

    /// The skeleton.
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }
    /// The clips it plays.
    pub fn clips(&self) -> &[RigClip] {
        &self.clips
    }
    /// The cape's skin.
    pub fn skin(&self) -> &Skin {
        &self.skin
    }
    /// The body's capsules at rest.
    pub fn capsules(&self) -> &[Capsule] {
        &self.capsules
    }
    /// The joint each capsule of [`Rig::capsules`] is bound to.
    pub fn capsule_joints(&self) -> &[usize] {
        &self.capsule_joints
    }
    /// The clip named `name`.
    pub fn find_clip(&self, name: &str) -> Option<usize> {
        self.clips.iter().position(|c| c.name == name)
    }
}

/// The cape's vertices grouped by where they lie at rest, in cubes of [`PATCH`] metres: a
/// skinned cape moves nearly rigidly over so small a piece, so one box bounds a patch's posed
/// vertices and the body's capsules far from that box are not asked about any of them.
#[derive(Clone, Debug, Default)]
pub(crate) struct Patches {
    /// Per vertex, its patch.
    pub of: Vec<u32>,
    /// The vertices of patch p: `members[start[p]..start[p + 1]]`, ascending.
    pub start: Vec<u32>,
    pub members: Vec<u32>,
}

/// A patch's side at rest (metres).
const PATCH: f32 = 0.08;

impl Patches {
    fn new(positions: &[Vec3]) -> Patches {
        let cell = |p: Vec3| {
            let c = (p / PATCH).floor();
            (c.x as i64, c.y as i64, c.z as i64)
        };
        let mut cells: Vec<(i64, i64, i64)> = positions.iter().map(|&p| cell(p)).collect();
        let mut keys = cells.clone();
        keys.sort_unstable();
        keys.dedup();
        let of: Vec<u32> = cells
            .drain(..)
            .map(|c| keys.binary_search(&c).unwrap_or(0) as u32)
            .collect();
        let mut start = vec![0u32; keys.len() + 1];
        for &p in &of {
            start[p as usize + 1] += 1;
        }
        for p in 0..keys.len() {
            start[p + 1] += start[p];
        }
        let mut fill = start.clone();
        let mut members = vec![0u32; of.len()];
        for (v, &p) in of.iter().enumerate() {
            members[fill[p as usize] as usize] = v as u32;
            fill[p as usize] += 1;
        }
        Patches { of, start, members }
    }

    /// How many patches.
    pub fn count(&self) -> usize {
        self.start.len().saturating_sub(1)
    }
}

/// An imported avatar's rig, before a cape rides it: its skeleton, its clips, its skinned mesh
/// (rest positions in the skeleton's bind space, triangles, its skin) and the body's capsules
/// fitted to that mesh, one per joint ([`fit_capsules`]). A cape is bound to it by
/// [`Rig::on_avatar`].
#[derive(Clone, Debug)]
pub struct AvatarSkeleton {
    skeleton: Skeleton,
    clips: Vec<RigClip>,
    positions: Vec<f32>,
    indices: Vec<u32>,
    skin: Skin,
    capsules: Vec<Capsule>,
    capsule_joints: Vec<usize>,
    chest: usize,
    root: usize,
}

impl AvatarSkeleton {
    /// The rig of an avatar whose mesh (`positions`, xyz in the skeleton's bind space, and
    /// triangle `indices`) is skinned by `skin`. The chest (whose motion makes the apparent
    /// wind) is the joint a humanoid name makes the chest (docs/model.md §16), else the joint
    /// with the most skin weight; the root (where the character faces) is its topmost ancestor
    /// that skins anything.
    pub fn new(
        skeleton: Skeleton,
        clips: Vec<RigClip>,
        positions: &[f32],
        indices: &[u32],
        skin: Skin,
    ) -> Result<AvatarSkeleton, SkeletonError> {
        let n = positions.len() / 3;
        if positions.len() != 3 * skin.vertex_count() {
            return Err(SkeletonError::LengthMismatch {
                what: "avatar positions",
                len: positions.len(),
                expected: 3 * skin.vertex_count(),
            });
        }
        if let Some(vertex) = positions.iter().position(|x| !x.is_finite()) {
            return Err(SkeletonError::VertexNotFinite {
                mesh: "avatar",
                vertex: vertex / 3,
            });
        }
        if indices.iter().any(|&i| i as usize >= n) || !indices.len().is_multiple_of(3) {
            return Err(SkeletonError::NoTriangles);
        }
        let (points, _) = positions.as_chunks::<3>();
        let points: Vec<Vec3> = points.iter().map(|p| Vec3::from_array(*p)).collect();
        let (capsules, capsule_joints) = fit_capsules(&points, &skin, skeleton.joint_count());
        let mut weight = vec![0.0f64; skeleton.joint_count()];
        for (joints, weights) in skin.joints().iter().zip(skin.weights()) {
            for (&j, &w) in joints.iter().zip(weights) {
                if let Some(total) = weight.get_mut(j as usize) {
                    *total += w as f64;
                }
            }
        }
        let heaviest = (0..weight.len())
            .max_by(|&a, &b| weight[a].total_cmp(&weight[b]).then(b.cmp(&a)))
            .unwrap_or(0);
        let named: Vec<crate::body::Joint> = (0..skeleton.joint_count())
            .map(|j| crate::body::Joint {
                name: skeleton.name(j).to_string(),
                position: Vec3::ZERO,
            })
            .collect();
        let chest = crate::body::chest_joint(&named).unwrap_or(heaviest);
        let mut root = chest;
        let mut at = chest;
        while let Some(parent) = skeleton.parent(at) {
            if weight[parent] > 0.0 {
                root = parent;
            }
            at = parent;
        }
        Ok(AvatarSkeleton {
            skeleton,
            clips,
            positions: positions.to_vec(),
            indices: indices.to_vec(),
            skin,
            capsules,
            capsule_joints,
            chest,
            root,
        })
    }

    /// The clips.
    pub fn clips(&self) -> &[RigClip] {
        &self.clips
    }
    /// The body's capsules fitted to the mesh, at rest, and the joint each rides.
    pub fn capsules(&self) -> (&[Capsule], &[usize]) {
        (&self.capsules, &self.capsule_joints)
    }
    /// The chest and the root joints (see [`AvatarSkeleton::new`]).
    pub fn chest_and_root(&self) -> (usize, usize) {
        (self.chest, self.root)
    }
}

impl Rig {
    /// A cape of rest `positions`, triangles `indices`, pins `pinned` and welds `welds` (a
    /// template's) riding `avatar`: the cape's own skin on the avatar's skeleton when it has one
    /// (`skin`, a cape skinned to the same skeleton in the file), else bound to the avatar's
    /// skinned surface ([`bind`](crate::skeleton::bind)).
    pub fn on_avatar(
        avatar: &AvatarSkeleton,
        positions: &[Vec3],
        indices: &[u32],
        pinned: &[bool],
        welds: &[u32],
        skin: Option<Skin>,
    ) -> Result<Rig, SkeletonError> {
        let skin = match skin {
            Some(skin) if skin.vertex_count() == positions.len() => skin,
            Some(skin) => {
                return Err(SkeletonError::LengthMismatch {
                    what: "cape skin",
                    len: skin.vertex_count(),
                    expected: positions.len(),
                })
            }
            None => crate::skeleton::bind(
                &crate::skeleton::CapeGraph {
                    positions,
                    indices,
                    pinned,
                    welds,
                },
                &crate::skeleton::Avatar {
                    positions: &avatar.positions,
                    indices: &avatar.indices,
                    skin: &avatar.skin,
                },
                &crate::skeleton::BindSettings::default(),
            )?,
        };
        Ok(Rig {
            skeleton: avatar.skeleton.clone(),
            clips: avatar.clips.clone(),
            skin,
            patches: Patches::new(positions),
            capsules: avatar.capsules.clone(),
            capsule_joints: avatar.capsule_joints.clone(),
            chest: avatar.chest,
            root: avatar.root,
        })
    }
}

/// The body's capsules fitted to a skinned mesh (docs/model.md §21.4): per joint, the vertices
/// it skins most (at least [`FIT_VERTICES`] of them), their principal axis through their
/// centroid, the capsule along it whose radius is the 90th percentile of their distances from the
/// axis (a limb's mesh is a tube, whose vertices lie at about its radius; the rest are the ends'
/// and the joints' creases, nearer the axis) and whose ends reach their extreme projections less
/// that radius. Returns the capsules and
/// the joint each rides rigidly, in joint order.
pub fn fit_capsules(points: &[Vec3], skin: &Skin, joints: usize) -> (Vec<Capsule>, Vec<usize>) {
    let mut of_joint: Vec<Vec<Vec3>> = vec![Vec::new(); joints];
    for (p, (js, ws)) in points.iter().zip(skin.joints().iter().zip(skin.weights())) {
        let mut best = 0;
        for k in 1..js.len() {
            if ws[k] > ws[best] {
                best = k;
            }
        }
        if let Some(list) = of_joint.get_mut(js[best] as usize) {
            list.push(*p);
        }
    }
    let (mut capsules, mut riders) = (Vec::new(), Vec::new());
    for (j, list) in of_joint.iter().enumerate() {
        if list.len() < FIT_VERTICES {
            continue;
        }
        let centre = list.iter().map(|p| p.as_dvec3()).sum::<DVec3>() / list.len() as f64;
        let axis = principal_axis(list, centre);
        let mut along: Vec<f64> = Vec::with_capacity(list.len());
        let mut across: Vec<f64> = Vec::with_capacity(list.len());
        for p in list {
            let d = p.as_dvec3() - centre;
            let t = d.dot(axis);
            along.push(t);
            across.push((d - axis * t).length());
        }
        across.sort_by(f64::total_cmp);
        let radius = across[(across.len() * 9) / 10];
        let lo = along.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = along.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (a, b) = if hi - lo > 2.0 * radius {
            (lo + radius, hi - radius)
        } else {
            let mid = 0.5 * (lo + hi);
            (mid, mid)
        };
        if !(radius > 0.0 && radius.is_finite()) {
            continue;
        }
        capsules.push(Capsule {
            a: (centre + axis * a).as_vec3(),
            b: (centre + axis * b).as_vec3(),
            radius: radius as f32,
        });
        riders.push(j);
    }
    (capsules, riders)
}

/// The fewest vertices a joint must skin most for a capsule to be fitted to them.
pub const FIT_VERTICES: usize = 8;

/// The unit direction along which `points` spread most about `centre` (power iteration on their
/// covariance; +y for points that do not spread).
fn principal_axis(points: &[Vec3], centre: DVec3) -> DVec3 {
    let mut c = glam::DMat3::ZERO;
    for p in points {
        let d = p.as_dvec3() - centre;
        c += glam::DMat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    let mut v = DVec3::new(0.3, 1.0, 0.2).normalize();
    for _ in 0..64 {
        let next = c * v;
        match next.try_normalize() {
            Some(n) => v = n,
            None => return DVec3::Y,
        }
    }
    v
}

/// How long after a change of speed the apparent wind has fully followed it (seconds): the lift
/// reads the speed averaged over this window, so a cape settles over it when its character stops
/// rather than in one frame.
pub const SETTLE: f64 = 0.5;
/// The fill a speed of 1 m/s adds at a motion response of 1 (docs/model.md §21.3).
pub const LIFT_PER_SPEED: f32 = 0.6;
/// Samples per second of the apparent wind's table.
const RATE: f64 = 240.0;
/// At most this many samples in the table (a clip longer than about 4.5 minutes is sampled more
/// coarsely).
const MAX_SAMPLES: usize = 1 << 16;

/// The apparent wind of a clip: P(t), the distance (metres) the air has streamed back past the
/// chest by clip time t, as an integral of s(τ) = max(0, (v_chest(τ) + travel) · forward(τ)) with
/// forward(τ) the character's facing (+z turned as the root has turned from its rest, made
/// level). Tabulated over one cycle
/// of the clip and read by linear interpolation; beyond the cycle a looping clip repeats it (P
/// gains P(D) a cycle), a clip that does not loop goes on at its end's speed.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionWind {
    /// P at τᵢ = i · step, i = 0…n (P(0) = 0).
    table: Vec<f64>,
    step: f64,
    duration: f64,
    looping: bool,
    /// s at the clip's start and end (what P goes on at outside a clip that does not loop).
    start_speed: f64,
    end_speed: f64,
    /// The scene's motion response, frame rate and pre-roll.
    response: f64,
    fps: f64,
    preroll: i64,
    loop_frames: i64,
}

impl MotionWind {
    /// The apparent wind of clip `clip` of `rig` under `params` (its response, frame rate,
    /// pre-roll and loop).
    pub fn new(rig: &Rig, clip: usize, params: &Params) -> MotionWind {
        let c = &rig.clips[clip];
        let duration = c.clip.duration();
        let n = if duration > 0.0 {
            ((duration * RATE).ceil() as usize).clamp(1, MAX_SAMPLES)
        } else {
            1
        };
        let step = if duration > 0.0 {
            duration / n as f64
        } else {
            1.0 / RATE
        };
        let mut pose = Pose::rest(&rig.skeleton);
        // The avatar faces +z at rest (glTF's convention): its facing at t is +z turned as the
        // root has turned from its rest (a root's own rest rotation, an Armature's z-up turn,
        // is not a turn of the character).
        let unturn = pose.globals()[rig.root].inverse();
        let travel = c.travel.as_dvec3();
        let mut speed = |t: f64| {
            // The chest's velocity by a central difference over a quarter of a sample (through
            // the clip's time, so a looping clip wraps), the root's facing at t.
            let h = step / 4.0;
            let mut chest = |t: f64| {
                pose.set(&rig.skeleton, &c.clip, t);
                pose.globals()[rig.chest].w_axis.truncate()
            };
            let v = (chest(t + h) - chest(t - h)) / (2.0 * h) + travel;
            pose.set(&rig.skeleton, &c.clip, t);
            let facing = (pose.globals()[rig.root] * unturn).transform_vector3(DVec3::Z);
            let forward = DVec3::new(facing.x, 0.0, facing.z)
                .try_normalize()
                .unwrap_or(DVec3::Z);
            v.dot(forward).max(0.0)
        };
        let mut table = Vec::with_capacity(n + 1);
        table.push(0.0);
        let mut last = speed(0.0);
        let start_speed = last;
        for i in 1..=n {
            let s = speed(i as f64 * step);
            let p = table[i - 1] + 0.5 * (last + s) * step;
            table.push(p);
            last = s;
        }
        MotionWind {
            table,
            step,
            duration,
            looping: c.clip.looping(),
            start_speed,
            end_speed: last,
            response: params.motion_response as f64,
            fps: params.frame_rate as f64,
            preroll: params.preroll_frames as i64,
            loop_frames: params.loop_frames as i64,
        }
    }

    /// P(t) in metres (see [`MotionWind`]).
    pub fn distance(&self, t: f64) -> f64 {
        let span = self.duration;
        let last = self.table[self.table.len() - 1];
        if span <= 0.0 {
            return self.start_speed * t;
        }
        let (cycles, t) = if self.looping {
            let q = (t / span).floor();
            (q, (t - q * span).clamp(0.0, span))
        } else if t < 0.0 {
            return self.start_speed * t;
        } else if t > span {
            return last + self.end_speed * (t - span);
        } else {
            (0.0, t)
        };
        let x = t / self.step;
        let i = (x.floor() as usize).min(self.table.len() - 2);
        let f = (x - i as f64).clamp(0.0, 1.0);
        cycles * last + self.table[i] + f * (self.table[i + 1] - self.table[i])
    }

    /// The apparent wind's speed averaged over the [`SETTLE`] seconds up to clip time t (m/s).
    pub fn settled_speed(&self, t: f64) -> f64 {
        (self.distance(t) - self.distance(t - SETTLE)) / SETTLE
    }

    /// The clip's time at wind time `w` (whole frames since the pre-roll began, modulo the loop).
    pub fn clip_time_at_wind(&self, w: i64) -> f64 {
        (w - self.preroll) as f64 / self.fps
    }

    /// E(w): the extra distance (material units, metres) the motion has carried every emitter's
    /// stream by wind time `w`, the response times P at the clip's time then.
    pub fn travel(&self, w: i64) -> f64 {
        self.response * self.distance(self.clip_time_at_wind(w))
    }

    /// E over one loop of the scene, E(L) − E(0) (0 without a loop): what a looping stream's
    /// speed leaves room for, so that the loop still sends a whole number of peaks.
    pub fn loop_travel(&self) -> f64 {
        if self.loop_frames > 0 {
            self.travel(self.loop_frames) - self.travel(0)
        } else {
            0.0
        }
    }

    /// E's mean rate (material units a frame): over the loop in a loop, else over the clip's
    /// cycle (its speed where the clip has no length). What turns a peak's ramps in frames into
    /// distance beside its stream's own speed.
    pub fn mean_rate(&self) -> f64 {
        let per_second = if self.loop_frames > 0 {
            return self.loop_travel() / self.loop_frames as f64;
        } else if self.duration > 0.0 {
            self.table[self.table.len() - 1] / self.duration
        } else {
            self.start_speed
        };
        self.response * per_second / self.fps
    }
}

/// The clip's time (seconds) at frame `frame` of a scene: its wind time less the pre-roll, over
/// the frame rate. Without a loop that is frame / fps; in a loop it repeats with the loop, so
/// frame T is frame 0.
pub fn clip_time(params: &Params, frame: i64) -> f64 {
    let mut w = frame + params.preroll_frames as i64;
    if params.loop_frames > 0 {
        w = w.rem_euclid(params.loop_frames as i64);
    }
    (w - params.preroll_frames as i64) as f64 / params.frame_rate as f64
}

/// The clip a scene plays on its rig, and the state of its frame shown: the pose, the posed
/// capsules, and the capsules near enough the cape to touch it.
#[derive(Clone, Debug)]
pub struct Motion {
    rig: Arc<Rig>,
    clip: usize,
    wind: Arc<MotionWind>,
    pose: Pose,
    posed: Vec<Capsule>,
    /// Scratch of the posed push-out: each patch's posed box, the capsules within reach of it
    /// (what its vertices are asked about) and those near enough to shape its push-out.
    boxes: Vec<(Vec3, Vec3)>,
    touch: Vec<Capsule>,
    near: Vec<Capsule>,
    lift: f32,
}

impl Motion {
    /// Clip `params.clip` of `rig`; `None` when the scene names no clip. An unknown name is an
    /// error naming the field `clip` and the clips the rig has.
    pub fn new(rig: &Arc<Rig>, params: &Params) -> Result<Option<Motion>, ParamsError> {
        if params.clip.is_empty() {
            return Ok(None);
        }
        let clip = find(rig, &params.clip)?;
        Ok(Some(Motion {
            wind: Arc::new(MotionWind::new(rig, clip, params)),
            pose: Pose::rest(&rig.skeleton),
            posed: rig.capsules.clone(),
            boxes: vec![(Vec3::INFINITY, Vec3::NEG_INFINITY); rig.patches.count()],
            touch: Vec::with_capacity(rig.capsules.len()),
            near: Vec::with_capacity(rig.capsules.len()),
            rig: rig.clone(),
            clip,
            lift: 0.0,
        }))
    }

    /// The rig.
    pub fn rig(&self) -> &Rig {
        &self.rig
    }
    /// The apparent wind.
    pub fn wind(&self) -> &Arc<MotionWind> {
        &self.wind
    }
    /// The pose of the frame shown.
    pub fn pose(&self) -> &Pose {
        &self.pose
    }
    /// The body's capsules posed for the frame shown.
    pub fn posed_capsules(&self) -> &[Capsule] {
        &self.posed
    }
    /// The fill the motion adds at the frame shown ([`LIFT_PER_SPEED`] × response × the
    /// settled speed).
    pub fn lift(&self) -> f32 {
        self.lift
    }

    /// Poses the rig for clip time `t`: the skeleton, its capsules and the lift. Allocates
    /// nothing.
    pub(crate) fn set_time(&mut self, t: f64, response: f32) {
        let rig = &self.rig;
        self.pose.set(&rig.skeleton, &rig.clips[self.clip].clip, t);
        let skinning = self.pose.skinning();
        for ((posed, rest), &j) in self
            .posed
            .iter_mut()
            .zip(&rig.capsules)
            .zip(&rig.capsule_joints)
        {
            let m = skinning[j];
            *posed = Capsule {
                a: m.transform_point3(rest.a),
                b: m.transform_point3(rest.b),
                radius: rest.radius,
            };
        }
        self.lift = (LIFT_PER_SPEED as f64 * response as f64 * self.wind.settled_speed(t)) as f32;
    }

    /// Keeps the cape out of the posed body (docs/model.md §21.2): every vertex of `positions`
    /// (skinned) whose plain distance from a posed capsule is below `reach` is pushed out of the
    /// capsules' smooth union. A patch's vertices are asked only about the capsules within
    /// `reach` of the patch's posed box, and pushed out of those within `reach + margin` of it: a
    /// capsule farther than that from every point the push-out visits adds nothing to the smooth
    /// union there (its blend is narrower than the margin), so the result is the push-out from the
    /// whole body. Allocates nothing.
    ///
    /// Pinned vertices (`pinned[v]`) are left where their skin puts them: they are held to their
    /// bones, as the band rides the shoulders.
    pub(crate) fn push_out(
        &mut self,
        positions: &mut [[f32; 3]],
        pinned: &[bool],
        reach: f32,
        margin: f32,
    ) {
        let patches = &self.rig.patches;
        self.boxes.fill((Vec3::INFINITY, Vec3::NEG_INFINITY));
        for (p, &patch) in positions.iter().zip(&patches.of) {
            let b = &mut self.boxes[patch as usize];
            let y = Vec3::from_array(*p);
            *b = (b.0.min(y), b.1.max(y));
        }
        for (patch, &(lo, hi)) in self.boxes.iter().enumerate() {
            self.touch.clear();
            self.near.clear();
            for c in &self.posed {
                let (cl, ch) = (c.a.min(c.b) - c.radius, c.a.max(c.b) + c.radius);
                let gap = (lo - ch).max(cl - hi).max(Vec3::ZERO).length_squared();
                if gap <= (reach + margin) * (reach + margin) {
                    self.near.push(*c);
                    if gap <= reach * reach {
                        self.touch.push(*c);
                    }
                }
            }
            if self.touch.is_empty() {
                continue;
            }
            let (from, to) = (
                patches.start[patch] as usize,
                patches.start[patch + 1] as usize,
            );
            for &v in &patches.members[from..to] {
                if pinned.get(v as usize) == Some(&true) {
                    continue;
                }
                let y = Vec3::from_array(positions[v as usize]);
                if self.touch.iter().any(|c| c.within(y, reach)) {
                    positions[v as usize] = push_out_of_capsules(&self.near, y).to_array();
                }
            }
        }
    }

    /// Signed distance from `p` to the posed body (the union of its capsules).
    pub fn distance(&self, p: Vec3) -> f32 {
        capsules_distance(&self.posed, p)
    }
}

/// Checks that `params` name no clip, or one of the mannequin's built-in clips
/// ([`mannequin::CLIP_NAMES`]): what a scene opened on the mannequin can play. The error names
/// the field `clip` and the clips there are.
pub fn check_mannequin_clip(params: &Params) -> Result<(), ParamsError> {
    if params.clip.is_empty() || mannequin::CLIP_NAMES.contains(&params.clip.as_str()) {
        return Ok(());
    }
    Err(ParamsError::Invalid {
        field: "clip".into(),
        reason: format!(
            "no clip named \"{}\" on the mannequin (it has: {})",
            params.clip,
            mannequin::CLIP_NAMES.join(", ")
        ),
    })
}

/// The index of clip `name` in `rig`, or the error that names the clips it has.
fn find(rig: &Rig, name: &str) -> Result<usize, ParamsError> {
    rig.find_clip(name).ok_or_else(|| {
        let names: Vec<&str> = rig.clips.iter().map(|c| c.name.as_str()).collect();
        ParamsError::Invalid {
            field: "clip".into(),
            reason: if names.is_empty() {
                format!("no clip named \"{name}\": this avatar has no clips")
            } else {
                format!(
                    "no clip named \"{name}\" on this avatar (it has: {})",
                    names.join(", ")
                )
            },
        }
    })
}
