//! The displacement profile: from peaks and valleys to a signed offset m(p) (SPEC §4).
//!
//! These functions are shared by the brute-force oracle ([`crate::paper_displacement`]) and the
//! per-frame evaluator, so that both make the same floating-point decisions.

use crate::Peak;
use glam::Vec2;

/// f(a, b, c) = (a/2)·cos(π·min(b, c)/b) + a/2: `a` at c = 0, falling to 0 at c = b (SPEC §4).
///
/// Defined for b ≤ 0 too (a zero weight or a valley on its peak): `a` at c ≤ 0, else 0, which is
/// the limit of the formula as b → 0.
#[inline]
pub fn raised_cosine(a: f32, b: f32, c: f32) -> f32 {
    if c <= 0.0 {
        a
    } else if c >= b {
        0.0
    } else {
        a * half_cos_squared(c / b)
    }
}

/// (1 + cos πx)/2 = cos²(πx/2) for x in [0, 1].
///
/// A fixed polynomial rather than a library cosine: it is the hot path of every frame, and being
/// plain multiplies and adds it gives the same bits on every platform (SPEC §7). The Taylor series
/// of cos θ to θ¹² on [0, π/2] is within 7e-9 of it, below f32's rounding.
#[inline]
pub fn half_cos_squared(x: f32) -> f32 {
    let t = x * core::f32::consts::FRAC_PI_2;
    cos_squared_of_z(t * t)
}

/// cos²(πx/2) of four values at once, from x² (the series is in powers of x², so a caller
/// holding a squared distance needs no square root): [`half_cos_squared`] up to the rounding of
/// where the square is taken.
#[inline]
pub fn half_cos_squared_of_square_lanes(x2: glam::Vec4) -> glam::Vec4 {
    cos_squared_of_z(x2 * (core::f32::consts::FRAC_PI_2 * core::f32::consts::FRAC_PI_2))
}

/// The Taylor series of cos θ to θ¹², in powers of θ².
const COS_SERIES: [f32; 7] = [
    1.0,
    -1.0 / 2.0,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40320.0,
    -1.0 / 3628800.0,
    1.0 / 479001600.0,
];

/// cos²θ from z = θ², [`COS_SERIES`] in Horner form: the same operations in the same order for
/// an f32 and for each lane of a Vec4.
#[inline]
fn cos_squared_of_z<T>(z: T) -> T
where
    T: Copy
        + core::ops::Mul<Output = T>
        + core::ops::Mul<f32, Output = T>
        + core::ops::Add<f32, Output = T>,
{
    let mut c = z * COS_SERIES[6] + COS_SERIES[5];
    for &k in COS_SERIES[..5].iter().rev() {
        c = z * c + k;
    }
    c * c
}

/// 3x² − 2x³ on [0, 1], 0 below and 1 above: a C¹ ramp.
#[inline]
pub fn smoothstep(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// A valley between two neighbouring cells (SPEC §3).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Valley {
    /// Position in material space: where the cells' boundary crosses the line through the peaks.
    pub pos: Vec2,
    /// Height, −(h_i + h_j)/2 times the free-edge gain.
    pub height: f32,
    /// Weight, (w_i + w_j)/2 times the free-edge gain.
    pub weight: f32,
    /// Where the valley lies on the segment from peak i (t = 0) to peak j (t = 1).
    pub t: f32,
}

/// The valley between peaks i and j, before any free-edge gain (SPEC §3).
/// Coincident peaks have no line through them; their valley is put on peak i.
#[inline]
pub fn valley_between(pi: &Peak, pj: &Peak) -> Valley {
    valley_with_powers(pi, pi.weight * pi.weight, pj, pj.weight * pj.weight)
}

/// The valley between peaks i and j whose power weights are ω_i, ω_j rather than w².
#[inline]
pub fn valley_with_powers(pi: &Peak, wi2: f32, pj: &Peak, wj2: f32) -> Valley {
    let a = pj.pos - pi.pos;
    let len2 = a.length_squared();
    let t = if len2 > 0.0 {
        0.5 + (wi2 - wj2) / (2.0 * len2)
    } else {
        0.0
    };
    Valley {
        pos: pi.pos + a * t,
        height: -0.5 * (pi.height + pj.height),
        weight: 0.5 * (pi.weight + pj.weight),
        t,
    }
}

/// Power distance π_i(p) = |p − s_i|² − w_i² (SPEC §3).
#[inline]
pub fn power(peak: &Peak, p: Vec2) -> f32 {
    (p - peak.pos).length_squared() - peak.weight * peak.weight
}

/// Where the ray s_i + τ·d crosses the power bisector of i and j, if the ray heads towards j.
///
/// This is the SPEC's τ_j = (c_ij − 2(s_j − s_i)·s_i) / (2(s_j − s_i)·d) with the numerator
/// rewritten relative to s_i, |s_j − s_i|² − w_j² + w_i², which is the same number without the
/// cancellation of the absolute form.
#[inline]
pub fn exit_tau(pi: &Peak, pj: &Peak, d: Vec2) -> Option<f32> {
    crate::power_diagram::Bisector::of(pi, pj).exit_tau(d)
}

/// The peak across the edge through which the ray from peak i along `d` leaves its cell (the
/// smallest τ_j of SPEC §4 over every other finite peak; ties go to the one listed first), or
/// None for a free fan.
pub fn exit_neighbour(peaks: &[Peak], i: usize, d: Vec2) -> Option<usize> {
    let pi = &peaks[i];
    let mut exit: Option<(usize, f32)> = None;
    for (j, pj) in peaks.iter().enumerate() {
        if j == i || !pj.is_finite() {
            continue;
        }
        if let Some(tau) = exit_tau(pi, pj, d) {
            if exit.is_none_or(|(_, t)| tau < t) {
                exit = Some((j, tau));
            }
        }
    }
    exit.map(|(j, _)| j)
}

/// The paper profile in the fan of cell i whose edge faces peak j (SPEC §4, errata reading):
/// m = u_b + f(u_t − u_b, D, x).
#[inline]
pub fn paper_fan(pi: &Peak, pj_pos: Vec2, valley: &Valley, d: Vec2) -> f32 {
    let a = pj_pos - pi.pos;
    let len = a.length();
    let axis = a / len;
    // l: distance from the axis; x: distance along it. x = axis·d equals the SPEC's
    // sqrt(|p − s_i|² − l²) in a fan (where the ray heads towards j, so axis·d > 0).
    let l = axis.perp_dot(d).abs();
    let x = axis.dot(d).max(0.0);
    let reach = valley.t.abs() * len;
    let u_t = raised_cosine(pi.height, pi.weight, l);
    let u_b = raised_cosine(valley.height, valley.weight, l);
    u_b + raised_cosine(u_t - u_b, reach, x)
}

/// The paper profile where the ray from the peak meets no neighbour (a "free fan", SPEC §4).
///
/// Our rule: the peak's own crest, falling radially over its weight, m = f(h_i, w_i, |p − s_i|).
/// It is what a bounded fan gives along a direction perpendicular to its axis (x = 0, l = |d|), the
/// direction in which free fans border bounded ones in a strip of collinear peaks.
#[inline]
pub fn paper_free_fan(pi: &Peak, d: Vec2) -> f32 {
    raised_cosine(pi.height, pi.weight, d.length())
}
