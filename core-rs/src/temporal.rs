//! Smoothing in time: the field is averaged over the frames around each one, so crests that
//! change cells, peaks that are born or grow, and gusts never turn a corner faster than the wave
//! itself does (the field's coherence in time).
//!
//! What is averaged is a list of values the field is linear in: for the smooth profile its
//! sampling grid's nodes (a few thousand, however fine the mesh: the vertices then read the
//! averaged grid, and a seek that needs 6r + 1 raw frames computes no vertex for them), for the
//! paper profile each vertex's field.
//!
//! The filter is three box filters of 2r + 1 frames in a row, which makes a bell-shaped kernel
//! over 6r + 1 frames (a piecewise quadratic close to a Gaussian of σ ≈ √(r(r + 1)) frames),
//! centred on the frame shown: frame t's field is Σ K(j)·raw(t + j) for |j| ≤ 3r, with K ≥ 0
//! summing to 1, so the result stays within the raw field's range (no overshoot). Each box keeps
//! a running sum, so a step costs a few integer additions per value whatever r is.
//!
//! The sums are exact: raw values are rounded to [`QUANTUM`] (2⁻¹⁹ m, about 2 µm) and added as
//! integers. So the state after [`TemporalFilter::reset`] and 6r + 1 pushes is the same, bit for
//! bit, whatever came before it: seeking to a frame and stepping to it agree, and a loop's
//! frame T is its frame 0.

/// Raw values are rounded to multiples of this (metres): 2⁻¹⁹ m.
pub const QUANTUM: f64 = 1.0 / (1u32 << 19) as f64;
/// The largest box radius r: the filter spans at most 6·16 + 1 = 97 frames.
pub const MAX_RADIUS: usize = 16;
/// Raw values are clamped to ±this many quanta (±2 m) so that no sum can overflow: with
/// boxes of at most 33 frames the second box's sum stays below 33² · 2²⁰ < 2³¹.
const LIMIT: i32 = 1 << 20;

/// Three running box sums per value over the last 2r + 1, then 2r + 1 first sums, then 2r + 1
/// second sums of the raw values.
#[derive(Clone, Debug, Default)]
pub struct TemporalFilter {
    radius: usize,
    /// Next slot of the rings (the oldest entry).
    head: usize,
    /// The last 2r + 1 inputs of the three boxes, `[slot][vertex]`: raw values in quanta, the
    /// first box's sums and the second's, as they were when that slot was pushed.
    raw: Vec<i32>,
    first: Vec<i32>,
    second: Vec<i32>,
    /// The running sums per value. The third can pass 2³¹; it is an f64 holding an integer
    /// below 2⁵³, which f64 adds exactly (and, unlike i64, converts to a float in SIMD lanes).
    sum1: Vec<i32>,
    sum2: Vec<i32>,
    sum3: Vec<f64>,
}

impl TemporalFilter {
    /// A filter of box radius `radius` (clamped to [`MAX_RADIUS`]) for lists of `values` values,
    /// reset.
    pub fn new(radius: usize, values: usize) -> TemporalFilter {
        let radius = radius.min(MAX_RADIUS);
        let ring = (2 * radius + 1) * values;
        TemporalFilter {
            radius,
            head: 0,
            raw: vec![0; ring],
            first: vec![0; ring],
            second: vec![0; ring],
            sum1: vec![0; values],
            sum2: vec![0; values],
            sum3: vec![0.0; values],
        }
    }

    /// How many values a push takes (vertices, or grid nodes).
    pub fn value_count(&self) -> usize {
        self.sum1.len()
    }

    /// The box radius r.
    pub fn radius(&self) -> usize {
        self.radius
    }

    /// How many frames the output lags the newest pushed one: 3r.
    pub fn lag(&self) -> usize {
        3 * self.radius
    }

    /// How many pushes after [`TemporalFilter::reset`] make the output exact: 6r + 1.
    #[cfg(test)]
    pub fn warm_up(&self) -> usize {
        6 * self.radius + 1
    }

    /// Forgets every pushed frame.
    pub fn reset(&mut self) {
        self.head = 0;
        for v in [
            &mut self.raw,
            &mut self.first,
            &mut self.second,
            &mut self.sum1,
            &mut self.sum2,
        ] {
            v.fill(0);
        }
        self.sum3.fill(0.0);
    }

    /// Adds the raw values of the next frame and writes into `out` the smoothed values of the
    /// frame [`TemporalFilter::lag`] pushes ago.
    pub fn push(&mut self, field: &[f32], out: &mut [f32]) {
        let n = self.sum1.len();
        assert!(field.len() == n && out.len() == n);
        let width = 2 * self.radius + 1;
        let scale = QUANTUM / (width * width * width) as f64;
        let slot = self.head * n..(self.head + 1) * n;
        let (raw, first, second) = (
            &mut self.raw[slot.clone()],
            &mut self.first[slot.clone()],
            &mut self.second[slot],
        );
        let (sum1, sum2, sum3) = (
            &mut self.sum1[..n],
            &mut self.sum2[..n],
            &mut self.sum3[..n],
        );
        for v in 0..n {
            let q = quantize(field[v]);
            let s1 = sum1[v] + q - raw[v];
            let s2 = sum2[v] + s1 - first[v];
            let s3 = sum3[v] + (s2 - second[v]) as f64;
            (raw[v], first[v], second[v]) = (q, s1, s2);
            (sum1[v], sum2[v], sum3[v]) = (s1, s2, s3);
            out[v] = (s3 * scale) as f32;
        }
        self.head = (self.head + 1) % width;
    }
}

/// `x` in quanta, rounded half away from zero and clamped to ±[`LIMIT`]; NaN counts as 0. In f32
/// and a truncating cast, which every target does alike (and which vectorises).
fn quantize(x: f32) -> i32 {
    let limit = LIMIT as f32;
    let y = (x * (1.0 / QUANTUM) as f32).clamp(-limit, limit);
    // NaN stays NaN through the clamp and casts to 0.
    (y + 0.5f32.copysign(y)) as i32
}

/// The box radius for smoothing `fraction` of a wave period of `period` frames, at most
/// [`MAX_RADIUS`]; 0 (no smoothing) for no fraction or no travel.
pub fn radius_for(fraction: f32, period: f32) -> usize {
    let r = (fraction * period).round();
    if r.is_finite() && r > 0.0 {
        (r as usize).min(MAX_RADIUS)
    } else {
        0
    }
}

/// The weights the filter of box radius `radius` gives frames t − 3r … t + 3r, by direct
/// convolution of three boxes (for reference: the filter itself never forms them).
pub fn kernel(radius: usize) -> Vec<f64> {
    let width = 2 * radius + 1;
    let mut k = vec![1.0];
    for _ in 0..3 {
        let mut next = vec![0.0; k.len() + width - 1];
        for (i, &x) in k.iter().enumerate() {
            for j in 0..width {
                next[i + j] += x / width as f64;
            }
        }
        k = next;
    }
    k
}

#[cfg(test)]
mod tests {
    use super::*;

    fn signal(t: usize, v: usize) -> f32 {
        0.05 * ((t as f32) * 0.13 + v as f32).sin() + if t % 17 == 3 { 0.02 } else { 0.0 }
    }

    #[test]
    fn output_is_the_three_box_kernel_applied_to_the_last_frames() {
        for radius in [0usize, 1, 2, 5] {
            let n = 3;
            let mut f = TemporalFilter::new(radius, n);
            let frames = 40;
            let mut out = vec![0.0; n];
            for t in 0..frames {
                let raw: Vec<f32> = (0..n).map(|v| signal(t, v)).collect();
                f.push(&raw, &mut out);
                if t + 1 < f.warm_up() {
                    continue;
                }
                let k = kernel(radius);
                for (v, &got) in out.iter().enumerate() {
                    let want: f64 = k
                        .iter()
                        .enumerate()
                        .map(|(j, &w)| w * signal(t + 1 - k.len() + j, v) as f64)
                        .sum();
                    assert!(
                        (got as f64 - want).abs() < 4e-6,
                        "r {radius} t {t} v {v}: {got} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn state_after_a_warm_up_does_not_depend_on_what_came_before() {
        let n = 4;
        let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
        let mut stepped = TemporalFilter::new(3, n);
        for t in 0..100 {
            stepped.push(&(0..n).map(|v| signal(t, v)).collect::<Vec<_>>(), &mut a);
        }
        let mut sought = TemporalFilter::new(3, n);
        sought.push(&[9.0, -9.0, f32::NAN, 1.0], &mut b);
        sought.reset();
        for t in 100 - sought.warm_up()..100 {
            sought.push(&(0..n).map(|v| signal(t, v)).collect::<Vec<_>>(), &mut b);
        }
        assert_eq!(a, b);
        // And they stay equal as both go on.
        for t in 100..150 {
            let raw: Vec<f32> = (0..n).map(|v| signal(t, v)).collect();
            stepped.push(&raw, &mut a);
            sought.push(&raw, &mut b);
            assert_eq!(a, b);
        }
    }

    #[test]
    fn extreme_values_are_clamped_and_never_overflow() {
        let mut f = TemporalFilter::new(MAX_RADIUS, 2);
        let mut out = [0.0f32; 2];
        for _ in 0..f.warm_up() + 5 {
            f.push(&[f32::MAX, f32::NEG_INFINITY], &mut out);
        }
        assert_eq!(out, [2.0, -2.0]);
        f.push(&[f32::NAN, 0.5], &mut out);
        assert!(out.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn a_constant_field_comes_out_unchanged_and_radius_follows_the_period() {
        let mut f = TemporalFilter::new(4, 1);
        let mut out = [0.0f32];
        for _ in 0..f.warm_up() {
            f.push(&[0.0375], &mut out);
        }
        assert!((out[0] - 0.0375).abs() < 1e-6);
        assert_eq!(radius_for(0.1, 53.3), 5);
        assert_eq!(radius_for(0.0, 53.3), 0);
        assert_eq!(radius_for(0.1, f32::INFINITY), 0);
        assert_eq!(radius_for(0.25, 1000.0), MAX_RADIUS);
    }
}
