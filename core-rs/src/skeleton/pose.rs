//! A skeleton's pose at one time: local transforms, global matrices, skinning matrices.

use super::{Clip, Skeleton, Trs};
use glam::{DMat4, Mat4};

/// Every joint's local transform, global matrix G_j = G_parent · L_j (a root's is its local)
/// and skinning matrix S_j = G_j · IBM_j, rounded to f32 as three.js's bone matrices are.
///
/// Built once per skeleton ([`Pose::rest`]); [`Pose::set`] refills it for a time without
/// allocating, so a player keeps one.
#[derive(Clone, Debug)]
pub struct Pose {
    locals: Vec<Trs>,
    globals: Vec<DMat4>,
    skinning: Vec<Mat4>,
}

impl Pose {
    /// The skeleton at rest.
    pub fn rest(skeleton: &Skeleton) -> Pose {
        let n = skeleton.joint_count();
        let mut pose = Pose {
            locals: skeleton.rest().to_vec(),
            globals: vec![DMat4::IDENTITY; n],
            skinning: vec![Mat4::IDENTITY; n],
        };
        pose.compose(skeleton);
        pose
    }

    /// The pose of `clip` at `time` (seconds; see [`Clip::clip_time`] for looping).
    pub fn at(skeleton: &Skeleton, clip: &Clip, time: f64) -> Pose {
        let mut pose = Pose::rest(skeleton);
        pose.set(skeleton, clip, time);
        pose
    }

    /// Refills the pose with `clip` at `time`: a pure function of the time (no state carries
    /// from one call to the next), so a seek is exact. A clip of another skeleton animates the
    /// joints both have. Allocates nothing.
    pub fn set(&mut self, skeleton: &Skeleton, clip: &Clip, time: f64) {
        self.fit(skeleton);
        clip.sample(skeleton, time, &mut self.locals);
        self.compose(skeleton);
    }

    /// Refills the pose with the skeleton's rest transforms. Allocates nothing.
    pub fn set_rest(&mut self, skeleton: &Skeleton) {
        self.fit(skeleton);
        self.locals.copy_from_slice(skeleton.rest());
        self.compose(skeleton);
    }

    /// Every joint's local transform.
    pub fn locals(&self) -> &[Trs] {
        &self.locals
    }

    /// Every joint's global matrix (in the avatar's mesh space).
    pub fn globals(&self) -> &[DMat4] {
        &self.globals
    }

    /// Every joint's skinning matrix, G_j · IBM_j, in f32.
    pub fn skinning(&self) -> &[Mat4] {
        &self.skinning
    }

    /// Resizes the buffers to `skeleton`'s joints (only when a pose meets another skeleton).
    fn fit(&mut self, skeleton: &Skeleton) {
        let n = skeleton.joint_count();
        if self.locals.len() != n {
            self.locals.resize(n, Trs::IDENTITY);
            self.globals.resize(n, DMat4::IDENTITY);
            self.skinning.resize(n, Mat4::IDENTITY);
        }
    }

    /// Globals from locals, parents first; then the skinning matrices.
    fn compose(&mut self, skeleton: &Skeleton) {
        for &j in skeleton.order() {
            let j = j as usize;
            let local = self.locals[j].matrix();
            self.globals[j] = match skeleton.parent(j) {
                Some(p) => self.globals[p] * local,
                None => local,
            };
        }
        for ((s, g), ibm) in self
            .skinning
            .iter_mut()
            .zip(&self.globals)
            .zip(skeleton.inverse_binds())
        {
            *s = (*g * *ibm).as_mat4();
        }
    }
}
