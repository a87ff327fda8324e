//! The free-edge rule (docs/model.md §6): near the hem and the sides, cloth is restrained less, so
//! crests and troughs there are pushed outward and made larger.
//!
//! Our rule. Let δ(p) be the distance from p to the nearest free edge (a boundary edge that is not
//! pinned), D the rule's distance and S its strength, and
//!
//! g(p) = smoothstep(1 − δ(p)/D) (1 at the edge, 0 from D on).
//!
//! A peak at s moves outward by S·g·D/4 (along the direction from the inside to the nearest free
//! edge) and its height and weight are multiplied by 1 + S·g. A valley keeps its position (the
//! partition puts it) and its height and weight are multiplied by 1 + S·g at the valley. Both δ and
//! the outward direction are sampled once per template on a grid and interpolated bilinearly, so
//! everything is continuous in the peak's position and nothing jumps when a peak crosses the
//! distance D. The direction field is blurred a little so that it turns smoothly around corners.
//! Offsets are bounded by the largest height times (1 + S)².

use crate::curves::smoothstep;
use crate::geometry::Rect;
use crate::power_diagram::Valley;
use crate::Peak;
use glam::Vec2;

const GRID: usize = 96;
/// How far a peak at the edge moves outward, in units of strength × distance.
const SHIFT: f32 = 0.25;

/// The free-edge rule of one template and one (distance, strength).
#[derive(Clone, Debug)]
pub struct FreeEdge {
    origin: Vec2,
    /// The grids' spacing along x and y.
    spacing: Vec2,
    distance: f32,
    strength: f32,
    delta: Vec<f32>,
    outward: Vec<Vec2>,
}

/// Point-in-polygon by crossings (even-odd over all loops).
fn inside(loops: &[Vec<Vec2>], p: Vec2) -> bool {
    let mut odd = false;
    for lp in loops {
        let n = lp.len();
        for k in 0..n {
            let (a, b) = (lp[k], lp[(k + 1) % n]);
            if (a.y > p.y) != (b.y > p.y) {
                let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
                if p.x < x {
                    odd = !odd;
                }
            }
        }
    }
    odd
}

impl FreeEdge {
    /// The rule for a pattern whose boundary loops are `loops` (material space) of which the
    /// segments `free[loop][k]` (from point k to k + 1) are free edges.
    pub fn new(
        loops: &[Vec<Vec2>],
        free: &[Vec<bool>],
        bounds: Rect,
        distance: f32,
        strength: f32,
    ) -> Self {
        let area = bounds.grown(distance.max(1e-3) * 2.0 + 0.05);
        let spacing = (area.max - area.min) / (GRID - 1) as f32;
        let mut delta = Vec::with_capacity(GRID * GRID);
        let mut outward = Vec::with_capacity(GRID * GRID);
        let active = distance > 0.0 && strength > 0.0;
        for gy in 0..GRID {
            for gx in 0..GRID {
                let p = area.min + spacing * Vec2::new(gx as f32, gy as f32);
                if !active {
                    delta.push(f32::INFINITY);
                    outward.push(Vec2::ZERO);
                    continue;
                }
                // The nearest free edge so far: its distance, nearest point and direction.
                let (mut dist, mut q, mut e) = (f32::INFINITY, Vec2::ZERO, Vec2::ZERO);
                for (lp, fr) in loops.iter().zip(free) {
                    let n = lp.len();
                    for k in 0..n {
                        if !fr[k] {
                            continue;
                        }
                        let (a, b) = (lp[k], lp[(k + 1) % n]);
                        let edge = b - a;
                        let t =
                            ((p - a).dot(edge) / edge.length_squared().max(1e-20)).clamp(0.0, 1.0);
                        let near = a + edge * t;
                        let d = (p - near).length();
                        if d < dist {
                            (dist, q, e) = (d, near, edge);
                        }
                    }
                }
                let dir = if dist > 1e-6 {
                    if inside(loops, p) {
                        (q - p) / dist
                    } else {
                        (p - q) / dist
                    }
                } else {
                    // On the edge: its outward normal (loops run counter-clockwise).
                    Vec2::new(e.y, -e.x).normalize_or_zero()
                };
                delta.push(dist);
                outward.push(dir);
            }
        }
        // Blur the directions: near a corner the nearest edge turns abruptly, and a peak pushed
        // along a turning direction would sweep across the cloth.
        if active {
            let mut next = outward.clone();
            for _ in 0..4 {
                for gy in 0..GRID {
                    for gx in 0..GRID {
                        let mut sum = Vec2::ZERO;
                        for (dx, dy) in [(0i32, 0i32), (1, 0), (-1, 0), (0, 1), (0, -1)] {
                            let (x, y) = (gx as i32 + dx, gy as i32 + dy);
                            if (0..GRID as i32).contains(&x) && (0..GRID as i32).contains(&y) {
                                sum += outward[y as usize * GRID + x as usize];
                            }
                        }
                        next[gy * GRID + gx] = sum.normalize_or_zero();
                    }
                }
                std::mem::swap(&mut outward, &mut next);
            }
        }
        FreeEdge {
            origin: area.min,
            spacing,
            distance,
            strength,
            delta,
            outward,
        }
    }

    /// A rule that changes nothing.
    pub fn none() -> Self {
        FreeEdge {
            origin: Vec2::ZERO,
            spacing: Vec2::ONE,
            distance: 0.0,
            strength: 0.0,
            delta: vec![f32::INFINITY; 4],
            outward: vec![Vec2::ZERO; 4],
        }
    }

    /// The grid square holding p: its first node's column and row, and where p lies in it.
    fn locate(&self, p: Vec2) -> (usize, usize, f32, f32) {
        let n = self.side();
        let q = ((p - self.origin) / self.spacing).clamp(Vec2::ZERO, Vec2::splat((n - 1) as f32));
        let x0 = (q.x as usize).min(n - 2);
        let y0 = (q.y as usize).min(n - 2);
        (x0, y0, q.x - x0 as f32, q.y - y0 as f32)
    }

    /// Nodes per side of the grids (2 for the rule that changes nothing).
    fn side(&self) -> usize {
        if self.delta.len() == 4 {
            2
        } else {
            GRID
        }
    }

    /// The distance to the nearest free edge at p, interpolated.
    fn distance_at(&self, p: Vec2) -> f32 {
        let (x0, y0, fx, fy) = self.locate(p);
        let n = self.side();
        let at = |x: usize, y: usize| self.delta[y * n + x];
        let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
        lerp(
            lerp(at(x0, y0), at(x0 + 1, y0), fx),
            lerp(at(x0, y0 + 1), at(x0 + 1, y0 + 1), fx),
            fy,
        )
    }

    /// The outward direction at p, interpolated (not normalised).
    fn outward_at(&self, p: Vec2) -> Vec2 {
        let (x0, y0, fx, fy) = self.locate(p);
        let n = self.side();
        let at = |x: usize, y: usize| self.outward[y * n + x];
        at(x0, y0)
            .lerp(at(x0 + 1, y0), fx)
            .lerp(at(x0, y0 + 1).lerp(at(x0 + 1, y0 + 1), fx), fy)
    }

    /// g(p): 1 on a free edge, falling smoothly to 0 at the rule's distance.
    pub fn reach(&self, p: Vec2) -> f32 {
        if self.strength <= 0.0 || self.distance <= 0.0 {
            return 0.0;
        }
        smoothstep(1.0 - self.distance_at(p) / self.distance)
    }

    /// The valley as the profile sees it: near a free edge its height and weight are multiplied
    /// by 1 + S·g at the valley (every profile's valleys go through here).
    pub fn adjust_valley(&self, valley: Valley) -> Valley {
        let gain = 1.0 + self.strength * self.reach(valley.pos);
        Valley {
            height: valley.height * gain,
            weight: valley.weight * gain,
            ..valley
        }
    }

    /// The peak as the profile sees it: moved outward and raised near a free edge.
    pub fn adjust_peak(&self, peak: Peak) -> Peak {
        let g = self.reach(peak.pos);
        if g == 0.0 {
            return peak;
        }
        let out = self.outward_at(peak.pos);
        let gain = 1.0 + self.strength * g;
        Peak {
            pos: peak.pos + out.normalize_or_zero() * (SHIFT * self.strength * g * self.distance),
            height: peak.height * gain,
            weight: peak.weight * gain,
        }
    }
}
