//! A uniform grid of bins over the pattern's box that lists, per bin, the power-diagram cells
//! whose bounding boxes reach it: a vertex then compares power distances with those few peaks
//! only, so the cost per vertex does not grow with the number of peaks.

use crate::geometry::Rect;
use glam::Vec2;
use std::ops::RangeInclusive;

/// Bins per side of the grid.
const SIDE: usize = 48;

/// A uniform grid over a rectangle whose bins list the items whose boxes reach them. Filling it
/// is a counting sort that does not allocate once grown; items are listed ascending.
#[derive(Clone, Debug)]
pub(crate) struct Bins {
    bounds: Rect,
    side: usize,
    inv_bin: Vec2,
    start: Vec<u32>,
    items: Vec<u32>,
    fill: Vec<u32>,
}

/// A bin's column and row.
#[derive(Clone, Copy, Debug)]
struct BinAt {
    x: usize,
    y: usize,
}

/// The bins a box reaches: its columns and its rows.
#[derive(Clone, Debug)]
struct BinRange {
    xs: RangeInclusive<usize>,
    ys: RangeInclusive<usize>,
}

impl Bins {
    /// An empty grid of 48 × 48 bins over `bounds`.
    pub fn new(bounds: Rect) -> Self {
        let side = SIDE;
        let size = (bounds.max - bounds.min).max(Vec2::splat(1e-6));
        Bins {
            bounds,
            side,
            inv_bin: Vec2::splat(side as f32) / size,
            start: vec![0; side * side + 1],
            items: Vec::new(),
            fill: vec![0; side * side],
        }
    }

    /// The rectangle the grid covers.
    pub fn bounds(&self) -> Rect {
        self.bounds
    }

    fn bin_at(&self, p: Vec2) -> BinAt {
        let q = ((p - self.bounds.min) * self.inv_bin)
            .clamp(Vec2::ZERO, Vec2::splat(self.side as f32 - 1.0));
        BinAt {
            x: q.x as usize,
            y: q.y as usize,
        }
    }

    /// The bin holding `p` (points outside go to the nearest bin).
    pub fn bin_of(&self, p: Vec2) -> usize {
        let at = self.bin_at(p);
        at.y * self.side + at.x
    }

    fn range(&self, lo: Vec2, hi: Vec2) -> Option<BinRange> {
        // Slack so that rounding in an item's box never loses a point on its boundary.
        let slack = Vec2::splat(1e-4 * (self.bounds.max - self.bounds.min).length());
        let (lo, hi) = (lo - slack, hi + slack);
        if hi.x < self.bounds.min.x
            || hi.y < self.bounds.min.y
            || lo.x > self.bounds.max.x
            || lo.y > self.bounds.max.y
        {
            return None;
        }
        let (first, last) = (self.bin_at(lo), self.bin_at(hi));
        Some(BinRange {
            xs: first.x..=last.x,
            ys: first.y..=last.y,
        })
    }

    /// Lists items 0..count in the bins their boxes `(min, max)` reach.
    pub fn fill(&mut self, count: usize, bbox: impl Fn(usize) -> Option<(Vec2, Vec2)>) {
        self.fill.iter_mut().for_each(|c| *c = 0);
        for k in 0..count {
            if let Some(r) = bbox(k).and_then(|(lo, hi)| self.range(lo, hi)) {
                for by in r.ys {
                    for bx in r.xs.clone() {
                        self.fill[by * self.side + bx] += 1;
                    }
                }
            }
        }
        let mut total = 0u32;
        let bins = self.side * self.side;
        for b in 0..bins {
            self.start[b] = total;
            total += self.fill[b];
            self.fill[b] = self.start[b];
        }
        self.start[bins] = total;
        self.items.resize(total as usize, 0);
        for k in 0..count {
            if let Some(r) = bbox(k).and_then(|(lo, hi)| self.range(lo, hi)) {
                for by in r.ys {
                    for bx in r.xs.clone() {
                        let slot = &mut self.fill[by * self.side + bx];
                        self.items[*slot as usize] = k as u32;
                        *slot += 1;
                    }
                }
            }
        }
    }

    /// The items listed in bin `bin`, ascending.
    pub fn items(&self, bin: usize) -> &[u32] {
        &self.items[self.start[bin] as usize..self.start[bin + 1] as usize]
    }
}
