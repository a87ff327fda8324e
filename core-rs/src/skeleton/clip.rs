//! Animation clips: glTF 2.0's channels and samplers (its Appendix C), evaluated as three.js's
//! interpolants do (docs/model.md §20).

use super::{Skeleton, SkeletonError, Trs, UNIT_TOLERANCE};
use glam::{DQuat, DVec4};

/// The most channels a clip may have: one per joint and property.
pub const MAX_CHANNELS: usize = 3 * super::MAX_JOINTS;
/// The most keys a clip may have over all its channels (16 MiB of CUBICSPLINE rotations).
pub const MAX_KEYS: usize = 1 << 20;

/// Which property of a joint a channel animates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Path {
    /// The translation, 3 values per key.
    Translation,
    /// The rotation, a unit quaternion xyzw per key.
    Rotation,
    /// The scale, 3 values per key.
    Scale,
}

impl Path {
    /// Values per key (per element of a CUBICSPLINE key).
    pub fn components(self) -> usize {
        match self {
            Path::Rotation => 4,
            Path::Translation | Path::Scale => 3,
        }
    }
}

/// How a channel's value runs between two keys (glTF's sampler interpolation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// Straight lines; rotations by spherical interpolation along the shorter arc.
    Linear,
    /// Each key's value holds until the next key.
    Step,
    /// Cubic Hermite splines: each key stores an in-tangent, a value and an out-tangent.
    CubicSpline,
}

/// One channel as the app reads it from a glTF animation: the joint it animates (an index into
/// the skeleton's joints), which property, and its sampler's arrays.
#[derive(Clone, Copy, Debug)]
pub struct ChannelInput<'a> {
    /// The joint.
    pub joint: usize,
    /// Its property.
    pub path: Path,
    /// How values run between keys.
    pub interpolation: Interpolation,
    /// Key times in seconds: finite, ≥ 0, strictly increasing.
    pub times: &'a [f32],
    /// [`Path::components`] values per key, end to end; for CUBICSPLINE three times as many
    /// (in-tangent, value, out-tangent per key).
    pub values: &'a [f32],
}

/// A checked channel.
#[derive(Clone, Debug)]
struct Channel {
    joint: u16,
    path: Path,
    interpolation: Interpolation,
    times: Vec<f32>,
    values: Vec<f32>,
}

/// An animation clip: channels over joints of one skeleton.
#[derive(Clone, Debug)]
pub struct Clip {
    channels: Vec<Channel>,
    duration: f64,
    looping: bool,
}

impl Clip {
    /// Checks the channels against `skeleton` and builds the clip. A clip with no channels is
    /// the rest pose, of duration 0. A looping clip reads its time modulo its duration
    /// ([`Clip::clip_time`]).
    pub fn new(
        skeleton: &Skeleton,
        channels: &[ChannelInput],
        looping: bool,
    ) -> Result<Clip, SkeletonError> {
        if channels.len() > MAX_CHANNELS {
            return Err(SkeletonError::TooManyChannels {
                count: channels.len(),
            });
        }
        let keys = channels
            .iter()
            .fold(0usize, |n, c| n.saturating_add(c.times.len()));
        if keys > MAX_KEYS {
            return Err(SkeletonError::TooManyKeys { count: keys });
        }
        let mut checked = Vec::with_capacity(channels.len());
        let mut duration = 0.0f64;
        for (i, c) in channels.iter().enumerate() {
            if c.joint >= skeleton.joint_count() {
                return Err(SkeletonError::ChannelJointOutOfRange {
                    channel: i,
                    joint: c.joint,
                });
            }
            if let Some(first) = channels[..i]
                .iter()
                .position(|o| o.joint == c.joint && o.path == c.path)
            {
                return Err(SkeletonError::DuplicateChannel { channel: i, first });
            }
            let n = c.times.len();
            let cubic = c.interpolation == Interpolation::CubicSpline;
            if n == 0 || (cubic && n < 2) {
                return Err(SkeletonError::TooFewKeys {
                    channel: i,
                    keys: n,
                });
            }
            let per_key = c.path.components() * if cubic { 3 } else { 1 };
            if c.values.len() != n * per_key {
                return Err(SkeletonError::LengthMismatch {
                    what: "channel values",
                    len: c.values.len(),
                    expected: n * per_key,
                });
            }
            for (key, &t) in c.times.iter().enumerate() {
                if !t.is_finite() || t < 0.0 {
                    return Err(SkeletonError::BadTime { channel: i, key });
                }
                if key > 0 && t <= c.times[key - 1] {
                    return Err(SkeletonError::TimesNotIncreasing { channel: i, key });
                }
            }
            for (key, v) in c.values.chunks_exact(per_key).enumerate() {
                if v.iter().any(|x| !x.is_finite()) {
                    return Err(SkeletonError::ValueNotFinite { channel: i, key });
                }
                if c.path == Path::Rotation {
                    let q = if cubic { &v[4..8] } else { v };
                    let length = quat(q).length();
                    if (length - 1.0).abs() > UNIT_TOLERANCE {
                        return Err(SkeletonError::KeyNotUnit { channel: i, key });
                    }
                }
            }
            duration = duration.max(c.times[n - 1] as f64);
            checked.push(Channel {
                joint: c.joint as u16,
                path: c.path,
                interpolation: c.interpolation,
                times: c.times.to_vec(),
                values: c.values.to_vec(),
            });
        }
        Ok(Clip {
            channels: checked,
            duration,
            looping,
        })
    }

    /// The last key's time over all channels (seconds).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Whether the clip loops.
    pub fn looping(&self) -> bool {
        self.looping
    }

    /// The time within the clip that `time` reads: `time` itself for a clip that does not loop
    /// (sampling clamps it to the keys), else `time` modulo the duration, in [0, duration).
    ///
    /// The remainder is exact (IEEE fmod), so for a looping clip:
    /// - a time k · duration (k a whole number, the product exact) reads 0, bit for bit;
    /// - t + duration reads the same as t whenever t + duration is exact in f64, which holds
    ///   whenever t and the duration are f32 values (as glTF's key times are) with t = 0 or
    ///   t ≥ duration · 2⁻²⁸; then the pose at t + duration equals the pose at t bit for bit.
    ///
    /// A NaN reads as 0.
    pub fn clip_time(&self, time: f64) -> f64 {
        if time.is_nan() {
            0.0
        } else if self.looping && self.duration > 0.0 {
            let r = time % self.duration;
            if r < 0.0 {
                // A negative time's remainder, moved into [0, duration); a sum that rounds up to
                // the duration itself reads as the loop's start.
                let r = r + self.duration;
                if r < self.duration {
                    r
                } else {
                    0.0
                }
            } else {
                r
            }
        } else {
            time
        }
    }

    /// Every joint's local transform at `time` (seconds, read through [`Clip::clip_time`]) into
    /// `locals`: the skeleton's rest transform where no channel animates a property. Before a
    /// channel's first key it holds the first key's value, after the last the last's (glTF's
    /// clamping). At a key's time the value is the key's, exactly.
    ///
    /// `locals` should have one entry per joint of the clip's skeleton; a shorter slice gets
    /// the joints it has room for. Allocates nothing.
    pub fn sample(&self, skeleton: &Skeleton, time: f64, locals: &mut [Trs]) {
        let n = locals.len().min(skeleton.joint_count());
        locals[..n].copy_from_slice(&skeleton.rest()[..n]);
        let t = self.clip_time(time);
        for c in &self.channels {
            let Some(local) = locals.get_mut(c.joint as usize) else {
                continue;
            };
            let v = c.sample(t);
            match c.path {
                Path::Translation => local.translation = v.truncate(),
                Path::Scale => local.scale = v.truncate(),
                Path::Rotation => local.rotation = DQuat::from_vec4(v),
            }
        }
    }
}

impl Channel {
    /// The value at clip time `t` (components beyond the path's are 0).
    fn sample(&self, t: f64) -> DVec4 {
        let cubic = self.interpolation == Interpolation::CubicSpline;
        let size = self.path.components();
        let stride = if cubic { 3 * size } else { size };
        // Key k's value (the middle element of a CUBICSPLINE key).
        let value = |k: usize| {
            let at = k * stride + if cubic { size } else { 0 };
            read(&self.values[at..at + size])
        };
        let n = self.times.len();
        // Keys at or before t; a NaN time is before every key.
        let after = self.times.partition_point(|&k| (k as f64) <= t);
        if after == 0 {
            return value(0);
        }
        if after == n {
            return value(n - 1);
        }
        let k = after - 1;
        let (t0, t1) = (self.times[k] as f64, self.times[k + 1] as f64);
        if t == t0 || self.interpolation == Interpolation::Step {
            return value(k);
        }
        let u = (t - t0) / (t1 - t0);
        match (self.interpolation, self.path) {
            (Interpolation::Linear, Path::Rotation) => slerp(value(k), value(k + 1), u),
            // three.js's LinearInterpolant: v0 · (1 − u) + v1 · u.
            (Interpolation::Linear, _) => value(k) * (1.0 - u) + value(k + 1) * u,
            (_, path) => {
                // glTF Appendix C's Hermite spline, in three.js's order of terms.
                let td = t1 - t0;
                let element = |k: usize, e: usize| {
                    let at = k * stride + e * size;
                    read(&self.values[at..at + size])
                };
                let (uu, uuu) = (u * u, u * u * u);
                let s2 = -2.0 * uuu + 3.0 * uu;
                let s3 = uuu - uu;
                let s0 = 1.0 - s2;
                let s1 = s3 - uu + u;
                let p0 = element(k, 1);
                let m0 = element(k, 2) * td;
                let p1 = element(k + 1, 1);
                let m1 = element(k + 1, 0) * td;
                let v = p0 * s0 + m0 * s1 + p1 * s2 + m1 * s3;
                if path == Path::Rotation {
                    v.normalize_or(p0)
                } else {
                    v
                }
            }
        }
    }
}

/// Three or four f32 values as a vector (a missing w is 0).
fn read(v: &[f32]) -> DVec4 {
    let w = v.get(3).copied().unwrap_or(0.0);
    DVec4::new(v[0] as f64, v[1] as f64, v[2] as f64, w as f64)
}

/// Four f32 values as a quaternion xyzw.
fn quat(v: &[f32]) -> DQuat {
    DQuat::from_vec4(read(v))
}

/// Spherical interpolation from `a` to `b` by `u` along the shorter arc, as three.js's
/// `Quaternion.slerpFlat`: `b` negated when the dot product is negative; below an angle where
/// sin θ loses precision (cos θ ≥ 0.9995) a normalised lerp.
pub(crate) fn slerp(a: DVec4, b: DVec4, u: f64) -> DVec4 {
    if a == b {
        return a;
    }
    let mut b = b;
    let mut dot = a.dot(b);
    if dot < 0.0 {
        b = -b;
        dot = -dot;
    }
    let s = 1.0 - u;
    if dot < 0.9995 {
        let theta = dot.acos();
        let sin = theta.sin();
        a * ((s * theta).sin() / sin) + b * ((u * theta).sin() / sin)
    } else {
        let v = a * s + b * u;
        v * (1.0 / v.length())
    }
}
