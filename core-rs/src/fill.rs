//! Fill (docs/model.md §17, beyond the paper): the wind filling the cape swings its free part away
//! from the body, smoothly from the pins.
//!
//! Our rule. The cape is bent like a strip hanging from its pins: let s be a vertex's geodesic
//! distance from the pins (the one pinning uses, §5), d the direction the cape hangs in (from the
//! pins' centroid towards the rest of the cloth), o its outward side (the mean of the rest normals,
//! made perpendicular to d) and a = d × o the hinge's axis. At distance σ the cloth is turned by
//!
//! θ(σ) = θ_f · smoothstep(σ / L),  L = half the largest s,
//!
//! so a vertex at s moves by Δ(s) = ∫₀ˢ ((cos θ(σ) − 1)·d + sin θ(σ)·o) dσ: the cloth above it,
//! bent, carries it. Along d the strip keeps its length, and every row of equal s moves as one, so
//! the swing stretches nothing on a cape that hangs straight; since θ < 90° the path still runs
//! along d, so it never folds back through itself. The vertex's normal turns by θ(s) about a, and
//! the wind's offset k·m is taken along the turned normal.
//!
//! The fill angle θ_f = 80° · tanh(x · atanh(3/4)), x = fill · (1 + ḡ(t)) with ḡ the emitters'
//! mean gust (`Gusts::gust`): 60° at fill 1 in a steady wind, closer to 80° in a gust, never past
//! it. Everything is a function of the frame's wind time, so seeking is exact and loops repeat.
//!
//! A vertex the pins do not reach (an island without a pin) keeps its place: nothing holds it to
//! the swinging cloth.

use crate::curves::smoothstep;
use glam::Vec3;

/// Table nodes along s, from 0 to the largest s.
const NODES: usize = 257;
/// θ_f at fill 1 without gusts (degrees).
const FULL_DEGREES: f32 = 60.0;
/// The angle θ_f approaches and never reaches (degrees).
const LIMIT_DEGREES: f32 = 80.0;

/// A template's swing: its frame and where each vertex reads the per-frame table.
#[derive(Clone, Debug, Default)]
pub struct Swing {
    /// d, o and a (see the module's documentation); zero when the template cannot swing.
    down: Vec3,
    outward: Vec3,
    axis: Vec3,
    /// Per vertex, its s in table steps.
    at: Vec<f32>,
    /// s per table step.
    step: f32,
    /// L, where θ reaches θ_f.
    ramp: f32,
}

/// One frame's swing: per table node, Δ along d and along o, cos θ and sin θ.
#[derive(Clone, Debug, Default)]
pub struct SwingFrame {
    nodes: Vec<[f32; 4]>,
}

impl Swing {
    /// The swing of a template of rest `positions` and `normals`, whose vertices lie at geodesic
    /// distance `geodesic` from its pins (0 on a pin, infinite where no pin reaches). A template
    /// without pins, or whose pins are all it has, does not swing.
    pub fn new(positions: &[Vec3], normals: &[Vec3], geodesic: &[f32]) -> Swing {
        let (mut pins, mut count, mut longest) = (Vec3::ZERO, 0usize, 0.0f32);
        for (&p, &s) in positions.iter().zip(geodesic) {
            if s == 0.0 {
                pins += p;
                count += 1;
            } else if s.is_finite() {
                longest = longest.max(s);
            }
        }
        if count == 0 || !(longest > 0.0 && longest.is_finite()) {
            return Swing::default();
        }
        let pins = pins / count as f32;
        let (mut hang, mut side) = (Vec3::ZERO, Vec3::ZERO);
        for ((&p, &n), &s) in positions.iter().zip(normals).zip(geodesic) {
            if s.is_finite() {
                side += n;
                if s > 0.0 {
                    hang += p - pins;
                }
            }
        }
        let down = hang.normalize_or_zero();
        let outward = (side - down * side.dot(down)).normalize_or_zero();
        if down == Vec3::ZERO || outward == Vec3::ZERO || !(down.is_finite() && outward.is_finite())
        {
            return Swing::default();
        }
        let step = longest / (NODES - 1) as f32;
        let at = geodesic
            .iter()
            .map(|&s| if s.is_finite() { s / step } else { 0.0 })
            .collect();
        Swing {
            down,
            outward,
            axis: down.cross(outward),
            at,
            step,
            ramp: 0.5 * longest,
        }
    }

    /// Whether this template swings at all.
    pub fn is_active(&self) -> bool {
        self.step > 0.0
    }

    /// Fills `frame`'s table for the fill angle `theta` (radians).
    pub fn frame(&self, theta: f32, frame: &mut SwingFrame) {
        frame.nodes.clear();
        // (sin θ, cos θ) at σ.
        let turn = |sigma: f32| libm::sincosf(theta * smoothstep(sigma / self.ramp));
        let (mut along, mut out) = (0.0f32, 0.0f32);
        let mut last = turn(0.0);
        frame.nodes.push([along, out, last.1, last.0]);
        for k in 1..NODES {
            let sigma = k as f32 * self.step;
            let (mid, node) = (turn(sigma - 0.5 * self.step), turn(sigma));
            // Simpson's rule over the step just passed, of (cos θ − 1, sin θ).
            along += self.step / 6.0 * ((last.1 - 1.0) + 4.0 * (mid.1 - 1.0) + (node.1 - 1.0));
            out += self.step / 6.0 * (last.0 + 4.0 * mid.0 + node.0);
            frame.nodes.push([along, out, node.1, node.0]);
            last = node;
        }
    }

    /// How far vertex v's place may move when θ_f changes by 1 radian: its distance from the pins
    /// (the integrand's derivative in θ_f has length at most 1), with a margin over the table's
    /// rounding.
    pub fn sensitivity(&self, v: usize) -> f32 {
        self.at[v] * self.step * (1.0 + 1e-3) + 1e-5
    }

    /// Vertex v's place and normal under `frame`, from its rest position and normal.
    #[inline(always)]
    pub fn place(&self, frame: &SwingFrame, v: usize, rest: Vec3, normal: Vec3) -> (Vec3, Vec3) {
        let x = self.at[v].clamp(0.0, (NODES - 1) as f32);
        let i = (x as usize).min(NODES - 2);
        let t = x - i as f32;
        let (p, q) = (frame.nodes[i], frame.nodes[i + 1]);
        let lerp = |k: usize| p[k] + (q[k] - p[k]) * t;
        let moved = self.down * lerp(0) + self.outward * lerp(1);
        let (cos, sin) = (lerp(2), lerp(3));
        // Rodrigues: the normal turned by θ about the hinge's axis.
        let a = self.axis;
        let turned = normal * cos + a.cross(normal) * sin + a * (a.dot(normal) * (1.0 - cos));
        (rest + moved, turned)
    }
}

/// θ_f, the fill angle (radians), for `fill` and the emitters' mean gust `gust` at the frame.
pub fn fill_angle(fill: f32, gust: f32) -> f32 {
    if fill <= 0.0 {
        return 0.0;
    }
    let limit = LIMIT_DEGREES.to_radians();
    let gain = libm::atanhf(FULL_DEGREES / LIMIT_DEGREES);
    limit * libm::tanhf(fill * (1.0 + gust).max(0.0) * gain)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fill_angle_is_sixty_degrees_at_fill_one_and_stays_below_eighty() {
        assert!((fill_angle(1.0, 0.0).to_degrees() - 60.0).abs() < 1e-3);
        assert_eq!(fill_angle(0.0, 0.5), 0.0);
        let strongest = fill_angle(1.0, 0.9).to_degrees();
        assert!(strongest > 70.0 && strongest < 80.0, "{strongest}");
    }

    #[test]
    fn a_straight_strip_keeps_its_length_as_it_swings() {
        // A strip hanging 1 m down from a pin at the origin, facing +z.
        let n = 101;
        let positions: Vec<Vec3> = (0..n)
            .map(|k| Vec3::new(0.0, -(k as f32) / 100.0, 0.0))
            .collect();
        let normals = vec![Vec3::Z; n];
        let geodesic: Vec<f32> = (0..n).map(|k| k as f32 / 100.0).collect();
        let swing = Swing::new(&positions, &normals, &geodesic);
        let mut frame = SwingFrame::default();
        swing.frame(fill_angle(1.0, 0.0), &mut frame);
        let placed: Vec<(Vec3, Vec3)> = (0..n)
            .map(|v| swing.place(&frame, v, positions[v], normals[v]))
            .collect();
        let length: f32 = placed.windows(2).map(|w| w[0].0.distance(w[1].0)).sum();
        assert!((length - 1.0).abs() < 1e-3, "length {length}");
        // The pin stays; the free end swings out along the normal and up, by 60° at its end.
        assert_eq!(placed[0].0, Vec3::ZERO);
        let end = placed[n - 1];
        assert!(end.0.z > 0.3 && end.0.y > -0.95, "{:?}", end.0);
        let tangent = (placed[n - 1].0 - placed[n - 2].0).normalize();
        let angle = tangent.angle_between(Vec3::NEG_Y).to_degrees();
        assert!((angle - 60.0).abs() < 0.5, "{angle}");
        // Its normal turned with it: still perpendicular to the strip.
        assert!(end.1.dot(tangent).abs() < 0.01);
    }
}
