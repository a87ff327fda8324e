//! Skin weights and linear blend skinning (docs/model.md §20).

use super::{Pose, Skeleton, SkeletonError};
use glam::{Vec3, Vec4};

/// Influences per vertex: glTF's JOINTS_0 / WEIGHTS_0, the only set three.js skins with.
pub const INFLUENCES: usize = 4;
/// The most vertices a skin may have.
pub const MAX_VERTICES: usize = 1 << 22;

/// Up to [`INFLUENCES`] (joint, weight) pairs per vertex, the weights summing to 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Skin {
    joints: Vec<[u16; INFLUENCES]>,
    weights: Vec<[f32; INFLUENCES]>,
    /// The highest joint named, + 1: the joints a pose must have.
    needs: usize,
}

impl Skin {
    /// Checks the arrays (4 joints and 4 weights per vertex, as JOINTS_0 and WEIGHTS_0) and
    /// builds the skin. Each vertex's weights are divided by their sum, as three.js's
    /// `normalizeSkinWeights` does on loading; but where three.js would carry a vertex whose
    /// weights sum to 0 with joint 0, this refuses it ([`SkeletonError::ZeroWeights`]): such a
    /// vertex is a broken export. A joint index with weight 0 is not read (glTF only says such
    /// slots SHOULD be 0) and is stored as 0.
    pub fn new(
        skeleton: &Skeleton,
        joints: &[u32],
        weights: &[f32],
    ) -> Result<Skin, SkeletonError> {
        if !joints.len().is_multiple_of(INFLUENCES) {
            return Err(SkeletonError::LengthMismatch {
                what: "skin joints",
                len: joints.len(),
                expected: joints.len().next_multiple_of(INFLUENCES),
            });
        }
        let n = joints.len() / INFLUENCES;
        if n > MAX_VERTICES {
            return Err(SkeletonError::TooManyVertices { count: n });
        }
        if weights.len() != joints.len() {
            return Err(SkeletonError::LengthMismatch {
                what: "skin weights",
                len: weights.len(),
                expected: joints.len(),
            });
        }
        let count = skeleton.joint_count();
        let mut skin = Skin {
            joints: Vec::with_capacity(n),
            weights: Vec::with_capacity(n),
            needs: 0,
        };
        for (vertex, (j, w)) in joints
            .chunks_exact(INFLUENCES)
            .zip(weights.chunks_exact(INFLUENCES))
            .enumerate()
        {
            if w.iter().any(|w| !w.is_finite() || *w < 0.0) {
                return Err(SkeletonError::BadWeight { vertex });
            }
            let mut row = [0u16; INFLUENCES];
            for k in 0..INFLUENCES {
                if w[k] > 0.0 {
                    if j[k] as usize >= count {
                        return Err(SkeletonError::SkinJointOutOfRange {
                            vertex,
                            joint: j[k],
                        });
                    }
                    row[k] = j[k] as u16;
                }
            }
            let sum: f64 = w.iter().map(|&w| w as f64).sum();
            if sum == 0.0 {
                return Err(SkeletonError::ZeroWeights { vertex });
            }
            let scale = 1.0 / sum;
            skin.push(row, std::array::from_fn(|k| (w[k] as f64 * scale) as f32));
        }
        Ok(skin)
    }

    /// Appends a vertex whose joints are in range and weights sum to 1.
    pub(crate) fn push(&mut self, joints: [u16; INFLUENCES], weights: [f32; INFLUENCES]) {
        for (&j, &w) in joints.iter().zip(&weights) {
            if w > 0.0 {
                self.needs = self.needs.max(j as usize + 1);
            }
        }
        self.joints.push(joints);
        self.weights.push(weights);
    }

    /// An empty skin, room for `n` vertices.
    pub(crate) fn with_capacity(n: usize) -> Skin {
        Skin {
            joints: Vec::with_capacity(n),
            weights: Vec::with_capacity(n),
            needs: 0,
        }
    }

    /// How many vertices.
    pub fn vertex_count(&self) -> usize {
        self.joints.len()
    }

    /// Each vertex's four joints (0 where the weight is 0).
    pub fn joints(&self) -> &[[u16; INFLUENCES]] {
        &self.joints
    }

    /// Each vertex's four weights, summing to 1.
    pub fn weights(&self) -> &[[f32; INFLUENCES]] {
        &self.weights
    }

    /// Vertex `v`'s blend M = Σᵢ wᵢ · Sᵢ applied to the point `p` (what [`Skin::deform`] does to
    /// its rest position), with `skinning` a pose's skinning matrices. A joint past their end
    /// counts as zero. Allocates nothing.
    #[inline(always)]
    pub fn point(&self, skinning: &[glam::Mat4], v: usize, p: Vec3) -> Vec3 {
        let (j, w) = (self.joints[v], self.weights[v]);
        let zero = glam::Mat4::ZERO;
        let m = |k: usize| skinning.get(j[k] as usize).unwrap_or(&zero);
        let mut out = Vec4::ZERO;
        for (k, &weight) in w.iter().enumerate() {
            if weight != 0.0 {
                out += *m(k) * p.extend(1.0) * weight;
            }
        }
        out.truncate()
    }

    /// Linear blend skinning of rest positions and normals (xyz per vertex) by `pose` into
    /// `out_positions` and `out_normals`, which the caller owns; allocates nothing.
    ///
    /// Each vertex's blend is M = Σᵢ wᵢ · Sᵢ over its influences (Sᵢ the pose's skinning
    /// matrices), its position M · X and its normal normalize(M₃ · n), with M₃ the blend's 3×3
    /// part, not its inverse transpose. That is three.js's rule (its `skinnormal_vertex`), and
    /// what three.js shows is what an export must match: under non-uniform scale the two
    /// differ, and the model's offset k · m · n rides the normal three.js computes. A normal
    /// the blend collapses to zero (a joint scaled to 0) keeps its rest direction.
    ///
    /// Pass empty `normals` and `out_normals` to skin positions alone.
    pub fn deform(
        &self,
        pose: &Pose,
        positions: &[f32],
        normals: &[f32],
        out_positions: &mut [f32],
        out_normals: &mut [f32],
    ) -> Result<(), SkeletonError> {
        let n = self.vertex_count();
        let mats = pose.skinning();
        if mats.len() < self.needs {
            return Err(SkeletonError::PoseTooSmall {
                needs: self.needs,
                has: mats.len(),
            });
        }
        let with_normals = !(normals.is_empty() && out_normals.is_empty());
        let lengths = [
            ("positions", positions.len(), true),
            ("out positions", out_positions.len(), true),
            ("normals", normals.len(), with_normals),
            ("out normals", out_normals.len(), with_normals),
        ];
        for (what, len, needed) in lengths {
            if needed && len != 3 * n {
                return Err(SkeletonError::LengthMismatch {
                    what,
                    len,
                    expected: 3 * n,
                });
            }
        }
        let (rest, _) = positions.as_chunks::<3>();
        let (out, _) = out_positions.as_chunks_mut::<3>();
        let (rest_n, _) = normals.as_chunks::<3>();
        let (out_n, _) = out_normals.as_chunks_mut::<3>();
        // A joint of weight 0 is stored as 0 and `needs` ≥ 1 whenever a weight is non-zero, but
        // a skin of no vertices needs no matrix: index through `get` so nothing can panic.
        let zero = glam::Mat4::ZERO;
        for v in 0..n {
            let (j, w) = (self.joints[v], self.weights[v]);
            let m = |k: usize| mats.get(j[k] as usize).unwrap_or(&zero);
            let (m0, m1, m2, m3) = (m(0), m(1), m(2), m(3));
            let blend = |c: fn(&glam::Mat4) -> Vec4| {
                c(m0) * w[0] + c(m1) * w[1] + c(m2) * w[2] + c(m3) * w[3]
            };
            let x = blend(|m| m.x_axis);
            let y = blend(|m| m.y_axis);
            let z = blend(|m| m.z_axis);
            let t = blend(|m| m.w_axis);
            let p = rest[v];
            out[v] = (x * p[0] + y * p[1] + z * p[2] + t).truncate().to_array();
            if with_normals {
                let r = rest_n[v];
                let skinned = (x * r[0] + y * r[1] + z * r[2]).truncate();
                out_n[v] = skinned
                    .try_normalize()
                    .unwrap_or(Vec3::from_array(r))
                    .to_array();
            }
        }
        Ok(())
    }
}
