//! Pins and response (docs/model.md §15.5): where an imported cape is pinned when nothing is
//! painted, and painting pins and response onto any template.

use super::{PinSource, Template, TemplateError};
use glam::Vec3;

/// How close to the avatar's surface a vertex must lie to be pinned by default (metres): a cape
/// modelled on its character rests on the shoulders within a few millimetres to a centimetre or
/// two of the skin.
pub const PIN_DISTANCE: f32 = 0.03;
/// The part of the cape's height, from its top, where the avatar pins it: the shoulders and the
/// neck are in the top third of a cape; lower down it may touch the back without hanging there.
pub const UPPER_PART: f32 = 1.0 / 3.0;
/// The top band pinned when the avatar pins nothing, as a part of the cape's height from its top.
pub const TOP_BAND: f32 = 0.05;

/// The distance from a point to the avatar's surface (metres, negative inside,
/// `f32::INFINITY` everywhere when there is no avatar). Any `Fn(Vec3) -> f32` is one; so is the
/// avatar's body.
pub trait AvatarDistance {
    /// Signed distance from `p` to the avatar's surface.
    fn distance(&self, p: Vec3) -> f32;

    /// The distances of many points, in order (an avatar may answer nearby points faster
    /// together).
    fn distances(&self, points: &[Vec3]) -> Vec<f32> {
        points.iter().map(|&p| self.distance(p)).collect()
    }

    /// [`AvatarDistance::distances`] where only those within `limit` matter: each is the
    /// distance where it is at most `limit`, and more than `limit` where the distance is (an
    /// avatar may then stop looking farther).
    fn distances_within(&self, points: &[Vec3], limit: f32) -> Vec<f32> {
        let _ = limit;
        self.distances(points)
    }
}

impl<F: Fn(Vec3) -> f32> AvatarDistance for F {
    fn distance(&self, p: Vec3) -> f32 {
        self(p)
    }
}

/// No avatar: infinitely far from everything.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoAvatar;

impl AvatarDistance for NoAvatar {
    fn distance(&self, _p: Vec3) -> f32 {
        f32::INFINITY
    }
}

/// The default pins and where they came from, with a notice when the avatar pinned nothing.
pub(crate) struct DefaultPins {
    pub(crate) pinned: Vec<bool>,
    pub(crate) source: PinSource,
    pub(crate) notice: Option<String>,
}

/// The default pins of a cape at rest: the vertices of its upper part within [`PIN_DISTANCE`] of
/// the avatar's surface; with no avatar, or none that near, the top band by height (y up).
/// `used` marks the vertices some triangle uses (the others neither pin nor set the height).
pub(crate) fn default_pins(
    positions: &[Vec3],
    used: &[bool],
    avatar: &dyn AvatarDistance,
) -> DefaultPins {
    let heights = || {
        positions
            .iter()
            .zip(used)
            .filter(|(_, &u)| u)
            .map(|(p, _)| p.y)
    };
    let top = heights().fold(f32::NEG_INFINITY, f32::max);
    let bottom = heights().fold(f32::INFINITY, f32::min);
    let height = top - bottom;
    let upper = top - UPPER_PART * height;
    let candidates: Vec<usize> = (0..positions.len())
        .filter(|&v| used[v] && positions[v].y >= upper)
        .collect();
    let points: Vec<Vec3> = candidates.iter().map(|&v| positions[v]).collect();
    // Only whether a distance is within PIN_DISTANCE matters here; twice that leaves the
    // comparison below clear of the search's cut-off.
    let distances = avatar.distances_within(&points, 2.0 * PIN_DISTANCE);
    let any_finite = distances.iter().any(|d| d.is_finite());
    let mut near = vec![false; positions.len()];
    for (&v, &d) in candidates.iter().zip(&distances) {
        near[v] = d <= PIN_DISTANCE;
    }
    if near.iter().any(|&p| p) {
        return DefaultPins {
            pinned: near,
            source: PinSource::Avatar,
            notice: None,
        };
    }
    let band = top - TOP_BAND * height;
    let pinned = positions
        .iter()
        .zip(used)
        .map(|(p, &u)| u && p.y >= band)
        .collect();
    let notice = any_finite.then(|| {
        format!(
            "no vertex of the cape's upper part lies within {} cm of the avatar: the top band \
             (the top {}% of its height) is pinned instead",
            PIN_DISTANCE * 100.0,
            TOP_BAND * 100.0
        )
    });
    DefaultPins {
        pinned,
        source: PinSource::TopBand,
        notice,
    }
}

/// Checks painted pins and response against a template of `n` vertices.
pub(crate) fn check_paint(
    n: usize,
    pins: Option<&[bool]>,
    response: Option<&[f32]>,
) -> Result<(), TemplateError> {
    if let Some(p) = pins {
        if p.len() != n {
            return Err(TemplateError::PaintLength {
                what: "pins",
                len: p.len(),
                expected: n,
            });
        }
    }
    if let Some(r) = response {
        if r.len() != n {
            return Err(TemplateError::PaintLength {
                what: "response",
                len: r.len(),
                expected: n,
            });
        }
        if let Some((vertex, &value)) = r
            .iter()
            .enumerate()
            .find(|(_, &x)| !(0.0..=1.0).contains(&x))
        {
            return Err(TemplateError::BadResponse { vertex, value });
        }
    }
    Ok(())
}

/// Every vertex takes its representative's value (the representative is the lowest index of its
/// weld, so it is read before any member overwrites anything).
pub(crate) fn take_representatives<T: Copy>(values: &mut [T], representative: &[u32]) {
    for (v, &r) in representative.iter().enumerate() {
        values[v] = values[r as usize];
    }
}

impl Template {
    /// Replaces the pins (`None`: the template's own) and the response (`None`: 1 everywhere);
    /// welded vertices take their representative's values. Returns whether the pins changed.
    /// On error nothing changes.
    pub(crate) fn paint(
        &mut self,
        pins: Option<&[bool]>,
        response: Option<&[f32]>,
    ) -> Result<bool, TemplateError> {
        let n = self.vertex_count();
        check_paint(n, pins, response)?;
        let mut pinned = pins.map_or_else(|| self.default_pinned.clone(), <[bool]>::to_vec);
        let mut response = response.map_or_else(|| vec![1.0; n], <[f32]>::to_vec);
        take_representatives(&mut pinned, &self.welds.representative);
        take_representatives(&mut response, &self.welds.representative);
        let changed = pinned != self.pinned;
        self.pinned = pinned;
        self.response = response;
        Ok(changed)
    }
}
