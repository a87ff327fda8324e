//! The model's two curves: the raised cosine every crest and valley is shaped by
//! (docs/model.md §4), and the smoothstep ramp that fades things in and out.

/// f(a, b, c) = (a/2)·cos(π·min(b, c)/b) + a/2: `a` at c = 0, falling to 0 at c = b (docs/model.md
/// §4).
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
/// plain multiplies and adds it gives the same bits on every platform (docs/model.md §7). The
/// Taylor series of cos θ to θ¹² on [0, π/2] is within 7e-9 of it, below f32's rounding.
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

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    #[test]
    fn the_cosine_of_a_square_is_the_scalar_cosine() {
        for k in 0..4000 {
            let x = Vec4::new(0.0, 0.25, 0.5, 0.75) + Vec4::splat(k as f32 * 6.25e-5);
            let lanes = half_cos_squared_of_square_lanes(x * x).to_array();
            for (l, x) in x.to_array().into_iter().enumerate() {
                let exact = libm::cos(std::f64::consts::FRAC_PI_2 * x as f64).powi(2);
                assert!((lanes[l] as f64 - exact).abs() < 3e-7, "at {x}");
                assert!((lanes[l] - half_cos_squared(x)).abs() < 3e-7, "at {x}");
            }
        }
    }
}
