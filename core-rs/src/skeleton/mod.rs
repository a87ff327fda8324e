//! An avatar's skeleton, its animation clips and the skin that carries a mesh with it
//! (docs/model.md §20), as glTF 2.0 defines them and three.js plays them.
//!
//! - [`Skeleton`]: joints with a parent, a rest transform ([`Trs`]) and an inverse bind matrix.
//! - [`Clip`]: channels that animate one joint's translation, rotation or scale over time, with
//!   glTF's LINEAR, STEP and CUBICSPLINE interpolation; [`Clip::sample`] is a pure function of
//!   the clip time, so a seek is exact and a looped clip loops exactly.
//! - [`Pose`]: every joint's local transform at a time, its global matrix (parent × local) and
//!   its skinning matrix (global × inverse bind).
//! - [`Skin`]: up to four (joint, weight) pairs per vertex and linear blend skinning of positions
//!   and normals into caller-owned buffers ([`Skin::deform`]).
//! - [`bind`]: weights for a cape that has none, transferred from the avatar's skin.
//! - [`mannequin`]: the mannequin's own rig: its skeleton, its capsules bound to the joints, the
//!   built-in walk and the default cape's skin.
//!
//! Joint transforms are composed in f64 (three.js composes them in JavaScript's doubles) and the
//! skinning matrices rounded to f32, as three.js uploads them; the vertices are skinned in f32.

mod bind;
mod clip;
pub mod mannequin;
mod pose;
mod skin;

pub use bind::{bind, Avatar, BindSettings, CapeGraph, DEFAULT_REACH, DEFAULT_SMOOTHING};
pub use clip::{ChannelInput, Clip, Interpolation, Path, MAX_CHANNELS, MAX_KEYS};
pub use pose::Pose;
pub use skin::{Skin, INFLUENCES, MAX_VERTICES};

use glam::{DMat4, DQuat, DVec3, DVec4};
use std::fmt;

/// The most joints a skeleton may have (three.js's bone texture holds any number; glTF's
/// JOINTS_0 as unsigned bytes indexes 256).
pub const MAX_JOINTS: usize = 256;
/// How far a rotation's length may be from 1 and still count as a unit quaternion (glTF asks
/// for unit quaternions; exporters write them in f32, a few ulps off).
pub const UNIT_TOLERANCE: f64 = 1e-3;
/// How far an inverse bind matrix's 4th row may be from [0, 0, 0, 1] (f32 rounding of an
/// exporter's product; glTF requires the row exactly).
pub const AFFINE_TOLERANCE: f64 = 1e-5;

/// Why arrays cannot be a skeleton, a clip, a skin or a binding: each names what is wrong and
/// where.
#[derive(Clone, Debug, PartialEq)]
pub enum SkeletonError {
    /// A skeleton with no joints.
    NoJoints,
    /// More than [`MAX_JOINTS`] joints.
    TooManyJoints {
        /// How many were given.
        count: usize,
    },
    /// An array's length does not fit the count it belongs to.
    LengthMismatch {
        /// Which array.
        what: &'static str,
        /// Its length.
        len: usize,
        /// The length it must have.
        expected: usize,
    },
    /// A joint's parent is neither −1 (a root) nor a joint.
    ParentOutOfRange {
        /// The joint.
        joint: usize,
        /// Its name ("" when unnamed).
        name: String,
        /// The parent it names.
        parent: i64,
    },
    /// A joint is its own ancestor.
    Cycle {
        /// The lowest-numbered joint on the cycle.
        joint: usize,
        /// Its name.
        name: String,
    },
    /// A joint's rest transform has a NaN or an infinity.
    JointNotFinite {
        /// The joint.
        joint: usize,
        /// Its name.
        name: String,
        /// "translation", "rotation" or "scale".
        what: &'static str,
    },
    /// A joint's rest rotation is not a unit quaternion (within [`UNIT_TOLERANCE`]).
    RotationNotUnit {
        /// The joint.
        joint: usize,
        /// Its name.
        name: String,
        /// Its length.
        length: f64,
    },
    /// An inverse bind matrix has a NaN or an infinity.
    InverseBindNotFinite {
        /// The joint whose matrix it is.
        joint: usize,
    },
    /// An inverse bind matrix's 4th row is not [0, 0, 0, 1].
    InverseBindNotAffine {
        /// The joint whose matrix it is.
        joint: usize,
    },
    /// More than [`MAX_CHANNELS`] channels.
    TooManyChannels {
        /// How many were given.
        count: usize,
    },
    /// More than [`MAX_KEYS`] keys over all of a clip's channels.
    TooManyKeys {
        /// How many were given.
        count: usize,
    },
    /// A channel targets a joint the skeleton does not have.
    ChannelJointOutOfRange {
        /// The channel.
        channel: usize,
        /// The joint it names.
        joint: usize,
    },
    /// Two channels animate the same property of one joint (glTF allows one).
    DuplicateChannel {
        /// The later channel.
        channel: usize,
        /// The earlier one.
        first: usize,
    },
    /// A channel has no keys, or a CUBICSPLINE channel fewer than two.
    TooFewKeys {
        /// The channel.
        channel: usize,
        /// How many keys it has.
        keys: usize,
    },
    /// A key's time is NaN, infinite or negative.
    BadTime {
        /// The channel.
        channel: usize,
        /// The key.
        key: usize,
    },
    /// A key's time is not after the one before it.
    TimesNotIncreasing {
        /// The channel.
        channel: usize,
        /// The key that is not after its predecessor.
        key: usize,
    },
    /// A channel's values hold a NaN or an infinity.
    ValueNotFinite {
        /// The channel.
        channel: usize,
        /// The key.
        key: usize,
    },
    /// A rotation key is not a unit quaternion (within [`UNIT_TOLERANCE`]; CUBICSPLINE
    /// tangents are not rotations and are not checked).
    KeyNotUnit {
        /// The channel.
        channel: usize,
        /// The key.
        key: usize,
    },
    /// More than [`MAX_VERTICES`] vertices.
    TooManyVertices {
        /// How many were given.
        count: usize,
    },
    /// A vertex's influence names a joint the skeleton does not have (with a weight above 0).
    SkinJointOutOfRange {
        /// The vertex.
        vertex: usize,
        /// The joint it names.
        joint: u32,
    },
    /// A vertex's weight is NaN, infinite or negative.
    BadWeight {
        /// The vertex.
        vertex: usize,
    },
    /// A vertex's weights sum to 0: nothing carries it.
    ZeroWeights {
        /// The vertex.
        vertex: usize,
    },
    /// A skin meets a pose of a skeleton with fewer joints than it names.
    PoseTooSmall {
        /// The joints the skin names (its highest index + 1).
        needs: usize,
        /// The joints the pose has.
        has: usize,
    },
    /// A mesh's coordinate is NaN or infinite.
    VertexNotFinite {
        /// "cape" or "avatar".
        mesh: &'static str,
        /// The vertex.
        vertex: usize,
    },
    /// A triangle names a vertex that does not exist.
    IndexOutOfRange {
        /// "cape" or "avatar".
        mesh: &'static str,
        /// The triangle.
        triangle: usize,
        /// The index it names.
        index: u32,
    },
    /// A cape vertex's weld representative is not a vertex that represents itself.
    BadWeld {
        /// The vertex.
        vertex: usize,
    },
    /// More than [`MAX_TRIANGLES`](crate::body::MAX_TRIANGLES) avatar triangles.
    TooManyTriangles {
        /// How many were given.
        count: usize,
    },
    /// The avatar has no triangle with an area to bind to.
    NoTriangles,
    /// A binding setting is out of range.
    BadSetting {
        /// Which setting.
        what: &'static str,
    },
}

/// " (\"name\")" after a joint's number, or nothing when it is unnamed.
struct Named<'a>(&'a str);

impl fmt::Display for Named<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            Ok(())
        } else {
            write!(f, " ({:?})", self.0)
        }
    }
}

impl fmt::Display for SkeletonError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use SkeletonError as E;
        match self {
            E::NoJoints => write!(f, "skeleton: no joints"),
            E::TooManyJoints { count } => write!(
                f,
                "skeleton: {count} joints, more than the {MAX_JOINTS} allowed"
            ),
            E::LengthMismatch {
                what,
                len,
                expected,
            } => write!(f, "{what}: length {len}, expected {expected}"),
            E::ParentOutOfRange {
                joint,
                name,
                parent,
            } => write!(
                f,
                "joint {joint}{}: its parent {parent} is not a joint (−1 for a root)",
                Named(name)
            ),
            E::Cycle { joint, name } => write!(
                f,
                "joint {joint}{}: it is its own ancestor (the parents form a cycle)",
                Named(name)
            ),
            E::JointNotFinite { joint, name, what } => write!(
                f,
                "joint {joint}{}: its rest {what} is NaN or infinite",
                Named(name)
            ),
            E::RotationNotUnit {
                joint,
                name,
                length,
            } => write!(
                f,
                "joint {joint}{}: its rest rotation has length {length}, not a unit quaternion",
                Named(name)
            ),
            E::InverseBindNotFinite { joint } => {
                write!(f, "inverse bind matrix {joint} is NaN or infinite")
            }
            E::InverseBindNotAffine { joint } => write!(
                f,
                "inverse bind matrix {joint} is not affine (its 4th row is not [0, 0, 0, 1])"
            ),
            E::TooManyChannels { count } => write!(
                f,
                "clip: {count} channels, more than the {MAX_CHANNELS} allowed"
            ),
            E::TooManyKeys { count } => {
                write!(f, "clip: {count} keys, more than the {MAX_KEYS} allowed")
            }
            E::ChannelJointOutOfRange { channel, joint } => {
                write!(f, "channel {channel}: joint {joint} is not in the skeleton")
            }
            E::DuplicateChannel { channel, first } => write!(
                f,
                "channel {channel}: animates the same joint and property as channel {first}"
            ),
            E::TooFewKeys { channel, keys } => write!(
                f,
                "channel {channel}: {keys} keys (at least 1; CUBICSPLINE at least 2)"
            ),
            E::BadTime { channel, key } => write!(
                f,
                "channel {channel}: key {key}'s time is NaN, infinite or negative"
            ),
            E::TimesNotIncreasing { channel, key } => write!(
                f,
                "channel {channel}: key {key}'s time is not after key {}'s",
                key - 1
            ),
            E::ValueNotFinite { channel, key } => {
                write!(f, "channel {channel}: key {key}'s value is NaN or infinite")
            }
            E::KeyNotUnit { channel, key } => write!(
                f,
                "channel {channel}: key {key}'s rotation is not a unit quaternion"
            ),
            E::TooManyVertices { count } => write!(
                f,
                "skin: {count} vertices, more than the {MAX_VERTICES} allowed"
            ),
            E::SkinJointOutOfRange { vertex, joint } => write!(
                f,
                "skin vertex {vertex}: joint {joint} is not in the skeleton"
            ),
            E::BadWeight { vertex } => write!(
                f,
                "skin vertex {vertex}: a weight is NaN, infinite or negative"
            ),
            E::ZeroWeights { vertex } => write!(
                f,
                "skin vertex {vertex}: its weights sum to 0, no joint carries it"
            ),
            E::PoseTooSmall { needs, has } => write!(
                f,
                "skin: names {needs} joints, the pose has {has} (a pose of another skeleton)"
            ),
            E::VertexNotFinite { mesh, vertex } => {
                write!(f, "{mesh} vertex {vertex}: a coordinate is NaN or infinite")
            }
            E::IndexOutOfRange {
                mesh,
                triangle,
                index,
            } => write!(
                f,
                "{mesh} triangle {triangle}: index {index} names no vertex"
            ),
            E::BadWeld { vertex } => write!(
                f,
                "cape vertex {vertex}: its weld representative is not a vertex representing itself"
            ),
            E::TooManyTriangles { count } => write!(
                f,
                "avatar: {count} triangles, more than the {} allowed",
                crate::body::MAX_TRIANGLES
            ),
            E::NoTriangles => write!(f, "avatar: no triangles with an area to bind to"),
            E::BadSetting { what } => write!(f, "binding: {what} is out of range"),
        }
    }
}

impl std::error::Error for SkeletonError {}

/// A transform as translation, rotation and scale: the matrix T · R · S (glTF's node TRS).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trs {
    /// Translation (metres).
    pub translation: DVec3,
    /// Rotation, a unit quaternion.
    pub rotation: DQuat,
    /// Scale along the joint's own axes.
    pub scale: DVec3,
}

impl Trs {
    /// The identity transform.
    pub const IDENTITY: Trs = Trs {
        translation: DVec3::ZERO,
        rotation: DQuat::IDENTITY,
        scale: DVec3::ONE,
    };

    /// The matrix T · R · S.
    pub fn matrix(&self) -> DMat4 {
        DMat4::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }
}

/// A skeleton's arrays as the app reads them from a glTF skin: one entry per joint, in the skin's
/// joint order (the order JOINTS_0 indexes).
#[derive(Clone, Copy, Debug, Default)]
pub struct SkeletonInput<'a> {
    /// Each joint's name, or empty for none (names are only for messages and lookups).
    pub names: &'a [String],
    /// Each joint's parent joint, −1 for a root. Parents may come after their children.
    pub parents: &'a [i32],
    /// Rest translations, xyz per joint.
    pub translations: &'a [f32],
    /// Rest rotations, xyzw per joint (unit quaternions).
    pub rotations: &'a [f32],
    /// Rest scales, xyz per joint.
    pub scales: &'a [f32],
    /// Inverse bind matrices, 16 per joint in glTF's column-major order; empty for identities.
    pub inverse_binds: &'a [f32],
}

/// An avatar's joints: each with a parent, a rest transform, an inverse bind matrix and a name.
#[derive(Clone, Debug)]
pub struct Skeleton {
    names: Vec<String>,
    parents: Vec<Option<u16>>,
    rest: Vec<Trs>,
    inverse_binds: Vec<DMat4>,
    /// Every joint once, each after its parent: the order globals are composed in.
    order: Vec<u16>,
}

impl Skeleton {
    /// Checks the arrays and builds the skeleton. Joints keep their indices (channels and skins
    /// name them so); when a parent comes after a child, the composition order is worked out
    /// here rather than refused. A rest rotation within [`UNIT_TOLERANCE`] of unit length is
    /// kept as given (three.js does not normalise it either).
    ///
    /// ```
    /// use billow_core::skeleton::{Skeleton, SkeletonInput};
    ///
    /// let names = ["hips".to_string(), "spine".to_string()];
    /// let skeleton = Skeleton::new(&SkeletonInput {
    ///     names: &names,
    ///     parents: &[-1, 0],
    ///     translations: &[0.0, 1.0, 0.0, 0.0, 0.1, 0.0],
    ///     rotations: &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
    ///     scales: &[1.0; 6],
    ///     inverse_binds: &[],
    /// })
    /// .unwrap();
    /// assert_eq!(skeleton.joint_count(), 2);
    /// assert_eq!(skeleton.find("spine"), Some(1));
    /// ```
    pub fn new(input: &SkeletonInput) -> Result<Skeleton, SkeletonError> {
        let n = input.parents.len();
        if n == 0 {
            return Err(SkeletonError::NoJoints);
        }
        if n > MAX_JOINTS {
            return Err(SkeletonError::TooManyJoints { count: n });
        }
        let lengths = [
            ("names", input.names.len(), n, true),
            ("translations", input.translations.len(), 3 * n, false),
            ("rotations", input.rotations.len(), 4 * n, false),
            ("scales", input.scales.len(), 3 * n, false),
            ("inverse binds", input.inverse_binds.len(), 16 * n, true),
        ];
        for (what, len, expected, may_be_empty) in lengths {
            if len != expected && !(may_be_empty && len == 0) {
                return Err(SkeletonError::LengthMismatch {
                    what,
                    len,
                    expected,
                });
            }
        }
        let name = |j: usize| input.names.get(j).cloned().unwrap_or_default();
        let mut parents = Vec::with_capacity(n);
        for (joint, &parent) in input.parents.iter().enumerate() {
            parents.push(match parent {
                -1 => None,
                p if p >= 0 && (p as usize) < n => Some(p as u16),
                p => {
                    return Err(SkeletonError::ParentOutOfRange {
                        joint,
                        name: name(joint),
                        parent: p as i64,
                    })
                }
            });
        }
        let mut rest = Vec::with_capacity(n);
        for joint in 0..n {
            let t = &input.translations[3 * joint..3 * joint + 3];
            let r = &input.rotations[4 * joint..4 * joint + 4];
            let s = &input.scales[3 * joint..3 * joint + 3];
            for (what, values) in [("translation", t), ("rotation", r), ("scale", s)] {
                if values.iter().any(|x| !x.is_finite()) {
                    return Err(SkeletonError::JointNotFinite {
                        joint,
                        name: name(joint),
                        what,
                    });
                }
            }
            let rotation = DQuat::from_xyzw(r[0] as f64, r[1] as f64, r[2] as f64, r[3] as f64);
            let length = rotation.length();
            if (length - 1.0).abs() > UNIT_TOLERANCE {
                return Err(SkeletonError::RotationNotUnit {
                    joint,
                    name: name(joint),
                    length,
                });
            }
            rest.push(Trs {
                translation: DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64),
                rotation,
                scale: DVec3::new(s[0] as f64, s[1] as f64, s[2] as f64),
            });
        }
        let mut inverse_binds = vec![DMat4::IDENTITY; n];
        for (joint, m) in input.inverse_binds.chunks_exact(16).enumerate() {
            if m.iter().any(|x| !x.is_finite()) {
                return Err(SkeletonError::InverseBindNotFinite { joint });
            }
            let row = [m[3], m[7], m[11], m[15] - 1.0];
            if row.iter().any(|x| (*x as f64).abs() > AFFINE_TOLERANCE) {
                return Err(SkeletonError::InverseBindNotAffine { joint });
            }
            let column = |c: usize| {
                DVec4::new(
                    m[4 * c] as f64,
                    m[4 * c + 1] as f64,
                    m[4 * c + 2] as f64,
                    0.0,
                )
            };
            let mut w = column(3);
            w.w = 1.0;
            inverse_binds[joint] = DMat4::from_cols(column(0), column(1), column(2), w);
        }
        let order = composition_order(&parents).map_err(|joint| SkeletonError::Cycle {
            joint,
            name: name(joint),
        })?;
        Ok(Skeleton {
            names: (0..n).map(name).collect(),
            parents,
            rest,
            inverse_binds,
            order,
        })
    }

    /// How many joints.
    pub fn joint_count(&self) -> usize {
        self.parents.len()
    }

    /// Joint `j`'s name ("" when unnamed or out of range).
    pub fn name(&self, j: usize) -> &str {
        self.names.get(j).map_or("", String::as_str)
    }

    /// The first joint with this name.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Joint `j`'s parent (None for a root or out of range).
    pub fn parent(&self, j: usize) -> Option<usize> {
        self.parents.get(j).copied().flatten().map(usize::from)
    }

    /// Every joint's rest local transform.
    pub fn rest(&self) -> &[Trs] {
        &self.rest
    }

    /// Every joint's inverse bind matrix (identity where none was given).
    pub fn inverse_binds(&self) -> &[DMat4] {
        &self.inverse_binds
    }

    /// Every joint once, each after its parent.
    pub(crate) fn order(&self) -> &[u16] {
        &self.order
    }
}

/// Every joint once, each after its parent (roots in index order, then breadth first), or the
/// lowest-numbered joint on a cycle.
fn composition_order(parents: &[Option<u16>]) -> Result<Vec<u16>, usize> {
    let n = parents.len();
    let mut children: Vec<Vec<u16>> = vec![Vec::new(); n];
    for (j, p) in parents.iter().enumerate() {
        if let Some(p) = p {
            children[*p as usize].push(j as u16);
        }
    }
    let mut order: Vec<u16> = (0..n)
        .filter(|&j| parents[j].is_none())
        .map(|j| j as u16)
        .collect();
    let mut next = 0;
    while next < order.len() {
        let j = order[next] as usize;
        order.extend_from_slice(&children[j]);
        next += 1;
    }
    if order.len() < n {
        let mut placed = vec![false; n];
        for &j in &order {
            placed[j as usize] = true;
        }
        // A joint not reached from a root has a cycle above it; the lowest-numbered joint
        // on that cycle is the one whose ancestors come back to it.
        let on_cycle = (0..n).filter(|&j| !placed[j]).find(|&j| {
            let mut a = parents[j];
            for _ in 0..n {
                match a {
                    Some(p) if p as usize == j => return true,
                    Some(p) => a = parents[p as usize],
                    None => return false,
                }
            }
            false
        });
        return Err(on_cycle.unwrap_or(0));
    }
    Ok(order)
}
