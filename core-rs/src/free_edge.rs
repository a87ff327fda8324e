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

/// Where the loops cross the horizontal line at `y`: the x of each crossing, sorted. A point
/// (x, y) is inside (even-odd over all loops) when an odd number of them lie to its right; the
/// crossings are those, and computed as, a crossing test of each point against every segment
/// would find, so the answer is the same, at one pass over the segments per grid row.
fn crossings(loops: &[Vec<Vec2>], y: f32, out: &mut Vec<f32>) {
    out.clear();
    for lp in loops {
        let n = lp.len();
        for k in 0..n {
            let (a, b) = (lp[k], lp[(k + 1) % n]);
            if (a.y > y) != (b.y > y) {
                out.push(a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x));
            }
        }
    }
    out.sort_unstable_by(f32::total_cmp);
}

/// Whether x lies inside, given the sorted crossings of its row.
fn inside(crossings: &[f32], x: f32) -> bool {
    let right = crossings.len() - crossings.partition_point(|&c| c <= x);
    right % 2 == 1
}

/// The free segments, listed by the cells of a coarse grid their bounding boxes touch, so the
/// search for a node's nearest free edge visits the segments near it, ring by ring, instead of
/// every segment of the boundary (an imported cape's boundary has thousands).
struct SegmentBins {
    /// Each free segment's ends, in the loops' order.
    segments: Vec<(Vec2, Vec2)>,
    origin: Vec2,
    cell: Vec2,
    cols: usize,
    rows: usize,
    /// Cell c's segments are `items[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    items: Vec<u32>,
}

impl SegmentBins {
    fn new(loops: &[Vec<Vec2>], free: &[Vec<bool>], area: Rect) -> SegmentBins {
        let mut segments = Vec::new();
        for (lp, fr) in loops.iter().zip(free) {
            let n = lp.len();
            for k in 0..n {
                if fr[k] {
                    segments.push((lp[k], lp[(k + 1) % n]));
                }
            }
        }
        let side = ((segments.len() as f32).sqrt().ceil() as usize).clamp(1, 64);
        let (cols, rows) = (side, side);
        let cell = (area.max - area.min) / Vec2::new(cols as f32, rows as f32);
        let cell_of = |p: Vec2| {
            let q = ((p - area.min) / cell).floor();
            (
                (q.x.max(0.0) as usize).min(cols - 1),
                (q.y.max(0.0) as usize).min(rows - 1),
            )
        };
        let span = |&(a, b): &(Vec2, Vec2)| (cell_of(a.min(b)), cell_of(a.max(b)));
        let mut count = vec![0u32; cols * rows + 1];
        for s in &segments {
            let ((x0, y0), (x1, y1)) = span(s);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    count[y * cols + x + 1] += 1;
                }
            }
        }
        for c in 1..count.len() {
            count[c] += count[c - 1];
        }
        let start = count.clone();
        let mut items = vec![0u32; *count.last().expect("one cell at least") as usize];
        for (i, s) in segments.iter().enumerate() {
            let ((x0, y0), (x1, y1)) = span(s);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let c = y * cols + x;
                    items[count[c] as usize] = i as u32;
                    count[c] += 1;
                }
            }
        }
        SegmentBins {
            segments,
            origin: area.min,
            cell,
            cols,
            rows,
            start,
            items,
        }
    }

    /// The free edge nearest p: its distance, nearest point and direction (b − a); among equally
    /// near ones, the first in the loops' order, as a scan of every segment would pick.
    /// `seen` has a slot per segment; `stamp` must differ from every earlier call's.
    fn nearest(&self, p: Vec2, seen: &mut [u32], stamp: u32) -> (f32, Vec2, Vec2) {
        let (mut dist, mut q, mut e, mut first) = (f32::INFINITY, Vec2::ZERO, Vec2::ZERO, u32::MAX);
        if self.segments.is_empty() {
            return (dist, q, e);
        }
        let c = ((p - self.origin) / self.cell).floor();
        let cx = (c.x.max(0.0) as usize).min(self.cols - 1) as i64;
        let cy = (c.y.max(0.0) as usize).min(self.rows - 1) as i64;
        let step = self.cell.min_element();
        let rings = self.cols.max(self.rows) as i64;
        for r in 0..=rings {
            // Every cell of ring r lies at least r − 1 cells away from p's cell's edge. Equal
            // distances are still visited, so the tie goes as a full scan's would.
            // (Less a thousandth of a cell: a node on the area's far edge may round past it.)
            if r >= 1 && ((r - 1) as f32 - 1e-3) * step > dist {
                break;
            }
            for y in (cy - r).max(0)..=(cy + r).min(self.rows as i64 - 1) {
                let edge_row = y == cy - r || y == cy + r;
                let mut x = (cx - r).max(0);
                while x <= (cx + r).min(self.cols as i64 - 1) {
                    let cell = y as usize * self.cols + x as usize;
                    let items =
                        &self.items[self.start[cell] as usize..self.start[cell + 1] as usize];
                    for &i in items {
                        if seen[i as usize] == stamp {
                            continue;
                        }
                        seen[i as usize] = stamp;
                        let (a, b) = self.segments[i as usize];
                        let edge = b - a;
                        let t =
                            ((p - a).dot(edge) / edge.length_squared().max(1e-20)).clamp(0.0, 1.0);
                        let near = a + edge * t;
                        let d = (p - near).length();
                        if d < dist || (d == dist && i < first) {
                            (dist, q, e, first) = (d, near, edge, i);
                        }
                    }
                    // Inside the ring only its first and last columns belong to it.
                    x = if edge_row || x == cx + r {
                        x + 1
                    } else {
                        cx + r
                    };
                }
            }
        }
        (dist, q, e)
    }
}

/// At every node of the grid over `area`: the distance to the nearest free edge and the direction
/// towards the outside (from p to the nearest point inside the pattern, away from it outside).
fn nearest_free_edges(
    loops: &[Vec<Vec2>],
    free: &[Vec<bool>],
    area: Rect,
    spacing: Vec2,
) -> (Vec<f32>, Vec<Vec2>) {
    let mut delta = Vec::with_capacity(GRID * GRID);
    let mut outward = Vec::with_capacity(GRID * GRID);
    let bins = SegmentBins::new(loops, free, area);
    let mut seen = vec![0u32; bins.segments.len()];
    let mut row = Vec::new();
    for gy in 0..GRID {
        crossings(loops, area.min.y + spacing.y * gy as f32, &mut row);
        for gx in 0..GRID {
            let p = area.min + spacing * Vec2::new(gx as f32, gy as f32);
            let (dist, q, e) = bins.nearest(p, &mut seen, (gy * GRID + gx) as u32 + 1);
            let dir = if dist > 1e-6 {
                if inside(&row, p.x) {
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
    (delta, outward)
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
        let active = distance > 0.0 && strength > 0.0;
        let (delta, mut outward) = if active {
            nearest_free_edges(loops, free, area, spacing)
        } else {
            (
                vec![f32::INFINITY; GRID * GRID],
                vec![Vec2::ZERO; GRID * GRID],
            )
        };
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
        // A node with no free edge at all is infinitely far from one; ∞ − ∞ would make that NaN
        // (and the peak near it NaN), so between such nodes the distance stays infinite.
        let lerp = |a: f32, b: f32, t: f32| {
            if a.is_finite() && b.is_finite() {
                a + (b - a) * t
            } else if t <= 0.0 {
                a
            } else if t >= 1.0 {
                b
            } else {
                a.max(b)
            }
        };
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The grids as a scan of every segment computes them (the rule's definition, unindexed).
    fn scanned(loops: &[Vec<Vec2>], free: &[Vec<bool>], area: Rect) -> Vec<(f32, Vec2, bool)> {
        let spacing = (area.max - area.min) / (GRID - 1) as f32;
        let mut out = Vec::new();
        for gy in 0..GRID {
            for gx in 0..GRID {
                let p = area.min + spacing * Vec2::new(gx as f32, gy as f32);
                let (mut dist, mut q) = (f32::INFINITY, Vec2::ZERO);
                for (lp, fr) in loops.iter().zip(free) {
                    for k in 0..lp.len() {
                        if !fr[k] {
                            continue;
                        }
                        let (a, b) = (lp[k], lp[(k + 1) % lp.len()]);
                        let edge = b - a;
                        let t =
                            ((p - a).dot(edge) / edge.length_squared().max(1e-20)).clamp(0.0, 1.0);
                        let near = a + edge * t;
                        let d = (p - near).length();
                        if d < dist {
                            (dist, q) = (d, near);
                        }
                    }
                }
                let mut odd = false;
                for lp in loops {
                    for k in 0..lp.len() {
                        let (a, b) = (lp[k], lp[(k + 1) % lp.len()]);
                        if (a.y > p.y) != (b.y > p.y)
                            && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x)
                        {
                            odd = !odd;
                        }
                    }
                }
                out.push((dist, q, odd));
            }
        }
        out
    }

    #[test]
    fn the_binned_search_finds_what_a_scan_of_every_segment_finds() {
        // A wavy outer loop of 400 segments with a hole, some segments pinned: many near-ties.
        let outer: Vec<Vec2> = (0..400)
            .map(|k| {
                let a = k as f32 / 400.0 * std::f32::consts::TAU;
                let r = 0.5 + 0.08 * (7.0 * a).sin();
                Vec2::new(0.6 + r * a.cos(), 0.55 + r * a.sin())
            })
            .collect();
        let hole: Vec<Vec2> = (0..24)
            .rev()
            .map(|k| {
                let a = k as f32 / 24.0 * std::f32::consts::TAU;
                Vec2::new(0.6 + 0.1 * a.cos(), 0.5 + 0.1 * a.sin())
            })
            .collect();
        let free = vec![
            (0..400).map(|k| !(100..160).contains(&k)).collect(),
            vec![true; 24],
        ];
        let loops = vec![outer, hole];
        let bounds = Rect {
            min: Vec2::new(0.0, 0.0),
            max: Vec2::new(1.2, 1.1),
        };
        let distance = 0.15;
        let area = bounds.grown(distance * 2.0 + 0.05);
        let spacing = (area.max - area.min) / (GRID - 1) as f32;
        let (delta, outward) = nearest_free_edges(&loops, &free, area, spacing);
        let mut nodes_inside = 0;
        for (i, (dist, q, inside)) in scanned(&loops, &free, area).into_iter().enumerate() {
            // The same nearest distance and point, so the same direction, to the bit.
            let p = area.min + spacing * Vec2::new((i % GRID) as f32, (i / GRID) as f32);
            assert_eq!(delta[i].to_bits(), dist.to_bits(), "node {i}");
            if dist > 1e-6 {
                let expected = if inside {
                    (q - p) / dist
                } else {
                    (p - q) / dist
                };
                assert_eq!(outward[i], expected, "node {i}");
            }
            nodes_inside += inside as usize;
        }
        // The pattern covers a good part of the grid: the inside test was exercised both ways.
        assert!(
            nodes_inside > 2000 && nodes_inside < GRID * GRID - 2000,
            "{nodes_inside}"
        );
    }
}
