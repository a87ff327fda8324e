//! The peaks binned by position, so that per-peak work (the power diagram's cells, the smooth
//! profile's gauges and fades) visits the peaks near a point instead of all of them: building a
//! frame then grows with the number of peaks, not with its square.
//!
//! Filling is a counting sort into buffers kept between frames (no allocation once grown). Peaks
//! are listed ascending in each bin, and queries visit bins in a fixed order, so results do not
//! depend on anything but the peaks.

use crate::Peak;
use glam::Vec2;

/// Most bins per side.
const MAX_SIDE: usize = 64;

/// A uniform grid of square bins over the finite peaks' bounding box, about one peak per bin.
#[derive(Clone, Debug, Default)]
pub struct PeakGrid {
    origin: Vec2,
    bin: f32,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
    fill: Vec<u32>,
}

impl PeakGrid {
    /// An empty grid; call [`PeakGrid::build`].
    #[cfg(test)]
    pub fn new() -> Self {
        Self::default()
    }

    /// Bins `peaks` (those with a non-finite field are left out).
    pub fn build(&mut self, peaks: &[Peak]) {
        let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
        let mut count = 0usize;
        for p in peaks.iter().filter(|p| p.is_finite()) {
            lo = lo.min(p.pos);
            hi = hi.max(p.pos);
            count += 1;
        }
        if count == 0 {
            lo = Vec2::ZERO;
            hi = Vec2::ZERO;
        }
        let size = (hi - lo).max(Vec2::splat(1e-6));
        // About one peak per bin, no more than MAX_SIDE bins along the longer side.
        let bin = (size.x * size.y / count.max(1) as f32)
            .sqrt()
            .max(size.max_element() / MAX_SIDE as f32)
            .max(1e-6);
        self.origin = lo;
        self.bin = bin;
        self.nx = ((size.x / bin) as usize + 1).min(MAX_SIDE + 1);
        self.ny = ((size.y / bin) as usize + 1).min(MAX_SIDE + 1);
        let bins = self.nx * self.ny;
        self.fill.clear();
        self.fill.resize(bins, 0);
        for p in peaks.iter().filter(|p| p.is_finite()) {
            let b = self.bin_of(p.pos);
            self.fill[b] += 1;
        }
        self.start.clear();
        let mut total = 0u32;
        for f in self.fill.iter_mut() {
            self.start.push(total);
            total += *f;
            *f = total - *f;
        }
        self.start.push(total);
        self.items.clear();
        self.items.resize(total as usize, 0);
        for (k, p) in peaks.iter().enumerate().filter(|(_, p)| p.is_finite()) {
            let b = self.bin_of(p.pos);
            self.items[self.fill[b] as usize] = k as u32;
            self.fill[b] += 1;
        }
    }

    fn coords(&self, p: Vec2) -> (usize, usize) {
        let q = ((p - self.origin) / self.bin).max(Vec2::ZERO);
        (
            (q.x as usize).min(self.nx - 1),
            (q.y as usize).min(self.ny - 1),
        )
    }

    fn bin_of(&self, p: Vec2) -> usize {
        let (x, y) = self.coords(p);
        y * self.nx + x
    }

    /// Calls `f` for the peaks in bins x0..=x1 of row y, which are consecutive in the lists.
    fn visit_span(&self, y: usize, x0: usize, x1: usize, f: &mut impl FnMut(usize)) {
        let (first, last) = (y * self.nx + x0, y * self.nx + x1);
        for &k in &self.items[self.start[first] as usize..self.start[last + 1] as usize] {
            f(k as usize);
        }
    }

    /// Calls `f` for every peak within `radius` of `p` (and some a little farther), bins in a
    /// fixed order.
    pub fn within(&self, p: Vec2, radius: f32, mut f: impl FnMut(usize)) {
        if self.start.is_empty() || !p.is_finite() {
            return;
        }
        let r = Vec2::splat(radius.max(0.0) * (1.0 + 1e-4) + 1e-6 * self.bin);
        let (lo, hi) = (p - r, p + r);
        let far = self.origin + Vec2::new(self.nx as f32, self.ny as f32) * self.bin;
        if hi.x < self.origin.x || hi.y < self.origin.y || lo.x > far.x || lo.y > far.y {
            return;
        }
        let (x0, y0) = self.coords(lo);
        let (x1, y1) = self.coords(hi);
        for y in y0..=y1 {
            self.visit_span(y, x0, x1, &mut f);
        }
    }

    /// How many rings of bins [`PeakGrid::ring`] has around any point: ring k is the bins at
    /// k bins' distance (Chebyshev) from the one holding the point.
    pub fn rings(&self) -> usize {
        if self.start.is_empty() {
            0
        } else {
            self.nx.max(self.ny)
        }
    }

    /// Where `p` sits for the ring queries: its bin, and how far inside the bin it lies. Made
    /// once per point, it is what [`PeakGrid::ring`] and the like take.
    pub fn centre(&self, p: Vec2) -> RingCentre {
        if self.start.is_empty() {
            return RingCentre::default();
        }
        let (cx, cy) = self.coords(p);
        // Where p sits in its bin, so that the bound holds for points outside the grid too.
        let lo = self.origin + Vec2::new(cx as f32, cy as f32) * self.bin;
        let inner = (p - lo)
            .min(lo + Vec2::splat(self.bin) - p)
            .min_element()
            .max(0.0);
        RingCentre {
            x: cx as isize,
            y: cy as isize,
            inner,
        }
    }

    /// A lower bound on the distance from the centre's point to every peak in rings k and
    /// beyond.
    pub fn ring_distance(&self, c: RingCentre, k: usize) -> f32 {
        if k == 0 || self.start.is_empty() {
            return 0.0;
        }
        c.inner + (k - 1) as f32 * self.bin
    }

    /// Calls `f` for every peak in ring k around the centre (see [`PeakGrid::rings`]), in a
    /// fixed order.
    #[cfg(test)]
    pub fn ring(&self, c: RingCentre, k: usize, f: impl FnMut(usize)) {
        self.ring_sides(c, k, [true; 4], f);
    }

    /// The rectangles (min, max) that the four sides of ring k around the centre cover, in the
    /// order [`PeakGrid::ring_sides`] takes them: the row below (k ≥ 1), the row above, the
    /// column on the left between them, the one on the right. A side off the grid is an empty
    /// rectangle (min > max); each is grown a little so that a peak binned by rounding lies
    /// inside.
    pub fn ring_side_boxes(&self, c: RingCentre, k: usize) -> [(Vec2, Vec2); 4] {
        let empty = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
        if self.start.is_empty() {
            return [empty; 4];
        }
        let (x0, x1) = (c.x - k as isize, c.x + k as isize);
        let (y0, y1) = (c.y - k as isize, c.y + k as isize);
        let (nx, ny) = (self.nx as isize, self.ny as isize);
        let slack = Vec2::splat(1e-3 * self.bin);
        // Bins [bx0, bx1] × [by0, by1], clamped to the grid.
        let bins = |bx0: isize, bx1: isize, by0: isize, by1: isize| {
            let (bx0, bx1) = (bx0.max(0), bx1.min(nx - 1));
            let (by0, by1) = (by0.max(0), by1.min(ny - 1));
            if bx0 > bx1 || by0 > by1 {
                return empty;
            }
            let lo = self.origin + Vec2::new(bx0 as f32, by0 as f32) * self.bin;
            let hi = self.origin + Vec2::new((bx1 + 1) as f32, (by1 + 1) as f32) * self.bin;
            (lo - slack, hi + slack)
        };
        let column = |x: isize| {
            if k == 0 || x < 0 || x >= nx {
                empty
            } else {
                bins(x, x, y0 + 1, y1 - 1)
            }
        };
        let row = |y: isize| {
            if y < 0 || y >= ny {
                empty
            } else {
                bins(x0, x1, y, y)
            }
        };
        [
            row(y0),
            if k == 0 { empty } else { row(y1) },
            column(x0),
            if k == 0 { empty } else { column(x1) },
        ]
    }

    /// As [`PeakGrid::ring`], leaving out the sides whose flag in `sides` is false (in the order
    /// of [`PeakGrid::ring_side_boxes`]); the peaks visited come in the same order.
    pub fn ring_sides(&self, c: RingCentre, k: usize, sides: [bool; 4], mut f: impl FnMut(usize)) {
        if self.start.is_empty() {
            return;
        }
        let (x0, x1) = (c.x - k as isize, c.x + k as isize);
        let (y0, y1) = (c.y - k as isize, c.y + k as isize);
        let (nx, ny) = (self.nx as isize, self.ny as isize);
        let (lo, hi) = (x0.max(0) as usize, x1.min(nx - 1) as usize);
        // Rows ascending: the row below, the inside rows' two ends, the row above.
        if sides[0] && y0 >= 0 {
            self.visit_span(y0 as usize, lo, hi, &mut f);
        }
        let (left, right) = (sides[2] && x0 >= 0, sides[3] && x1 < nx && x1 != x0);
        if left || right {
            for y in (y0 + 1).max(0)..y1.min(ny) {
                if left {
                    self.visit_span(y as usize, x0 as usize, x0 as usize, &mut f);
                }
                if right {
                    self.visit_span(y as usize, x1 as usize, x1 as usize, &mut f);
                }
            }
        }
        if sides[1] && y1 != y0 && y1 < ny {
            self.visit_span(y1 as usize, lo, hi, &mut f);
        }
    }
}

/// A point's place for the ring queries of one [`PeakGrid`] (see [`PeakGrid::centre`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct RingCentre {
    x: isize,
    y: isize,
    /// The point's distance to its bin's nearest side (0 outside the grid).
    inner: f32,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn peaks(n: usize) -> Vec<Peak> {
        let mut s = 12345u64;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let x = (s >> 40) as f32 / (1u64 << 24) as f32;
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let y = (s >> 40) as f32 / (1u64 << 24) as f32;
                Peak {
                    pos: Vec2::new(1.5 * x - 0.1, 1.2 * y - 0.1),
                    height: 0.05,
                    weight: 0.2,
                }
            })
            .collect()
    }

    #[test]
    fn within_finds_every_peak_in_the_disk() {
        let ps = peaks(300);
        let mut grid = PeakGrid::new();
        grid.build(&ps);
        for (q, r) in [
            (Vec2::new(0.5, 0.5), 0.1),
            (Vec2::new(-0.3, 0.2), 0.25),
            (Vec2::new(1.0, 2.0), 1.0),
            (Vec2::new(0.7, 0.4), 0.0),
        ] {
            let mut found = vec![];
            grid.within(q, r, |k| found.push(k));
            for (k, p) in ps.iter().enumerate() {
                if p.pos.distance(q) <= r {
                    assert!(found.contains(&k), "peak {k} missing at {q:?} r {r}");
                }
            }
        }
    }

    #[test]
    fn rings_visit_every_peak_once_nearest_first() {
        let ps = peaks(200);
        let mut grid = PeakGrid::new();
        grid.build(&ps);
        for q in [
            Vec2::new(0.3, 0.9),
            Vec2::new(-2.0, 0.5),
            Vec2::new(5.0, 5.0),
        ] {
            let mut seen = vec![0; ps.len()];
            let mut bound = 0.0f32;
            let c = grid.centre(q);
            for k in 0..grid.rings() {
                let d = grid.ring_distance(c, k);
                assert!(d >= bound);
                bound = d;
                grid.ring(c, k, |j| {
                    assert!(ps[j].pos.distance(q) >= bound - 1e-5);
                    seen[j] += 1;
                });
            }
            assert!(seen.iter().all(|&c| c == 1));
        }
    }

    #[test]
    fn ring_sides_lie_in_their_boxes_and_keep_the_order() {
        let ps = peaks(200);
        let mut grid = PeakGrid::new();
        grid.build(&ps);
        for q in [
            Vec2::new(0.3, 0.9),
            Vec2::new(1.2, -0.05),
            Vec2::new(-2.0, 0.5),
        ] {
            let c = grid.centre(q);
            for k in 0..grid.rings() {
                let mut all = vec![];
                grid.ring(c, k, |j| all.push(j));
                let boxes = grid.ring_side_boxes(c, k);
                let mut by_sides = vec![];
                for side in 0..4 {
                    let mut only = [false; 4];
                    only[side] = true;
                    let (lo, hi) = boxes[side];
                    grid.ring_sides(c, k, only, |j| {
                        let p = ps[j].pos;
                        assert!(
                            p.cmpge(lo).all() && p.cmple(hi).all(),
                            "{p:?} off side {side}"
                        );
                        by_sides.push(j);
                    });
                }
                // Every peak of the ring on exactly one side; a mask keeps the ring's order.
                let (mut a, mut b) = (all.clone(), by_sides);
                a.sort_unstable();
                b.sort_unstable();
                assert_eq!(a, b);
                let mut masked = vec![];
                grid.ring_sides(c, k, [true, false, true, false], |j| masked.push(j));
                let kept: Vec<usize> = all.iter().copied().filter(|j| masked.contains(j)).collect();
                assert_eq!(kept, masked);
            }
        }
    }

    #[test]
    fn non_finite_peaks_are_left_out() {
        let mut ps = peaks(10);
        ps[3].pos = Vec2::new(f32::NAN, 0.0);
        let mut grid = PeakGrid::new();
        grid.build(&ps);
        let mut found = vec![];
        for k in 0..grid.rings() {
            grid.ring(grid.centre(Vec2::ZERO), k, |j| found.push(j));
        }
        assert_eq!(found.len(), 9);
        assert!(!found.contains(&3));
    }
}
