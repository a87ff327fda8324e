//! The smooth profile's field model: crests with their gauges and visibilities, valleys
//! (dips) with their presences, the covers both are made of, and how each adds itself to the
//! sampling grid's nodes (see the smooth profile's doc for the formulas).

use super::grid::{Grid, LANES};
use crate::curves::{half_cos_squared_of_square_lanes, smoothstep};
use crate::free_edge::FreeEdge;
use crate::power_diagram::{valley_with_powers, PowerDiagram};
use crate::profile::{Ridge, ValleyMark};
use glam::{Vec2, Vec4};

/// Crest disk radius, in weights.
const DISK: f32 = 1.25;
/// Bisectors farther than this many disk radii from the peak are left out of its gauge; they fade
/// out from one disk radius on (beyond the disk the crest is cut by the disk anyway).
const GAUGE_REACH: f32 = 1.5;

#[derive(Clone, Copy, Debug, Default)]
struct Crest {
    pos: Vec2,
    height: f32,
    /// 1/w².
    inv_weight2: f32,
    inv_disk2: f32,
    /// κ_i · life_i.
    presence: f32,
    shape: Stretch,
}

/// How a crest or a dip stretches along `across` (docs/model.md §9.8): distances along it count
/// 1/ratio as much, so the disk of radius r becomes an ellipse reaching ratio · r along it.
#[derive(Clone, Copy, Debug)]
struct Stretch {
    across: Vec2,
    /// ratio, at least 1.
    ratio: f32,
    /// 1 − 1/ratio²: the squared distance is |d|² − squeeze · (d · across)².
    squeeze: f32,
}

impl Default for Stretch {
    fn default() -> Self {
        Stretch::ROUND
    }
}

impl Stretch {
    const ROUND: Stretch = Stretch {
        across: Vec2::ZERO,
        ratio: 1.0,
        squeeze: 0.0,
    };

    fn new(across: Vec2, ratio: f32) -> Stretch {
        if ratio > 1.0 && across != Vec2::ZERO {
            Stretch {
                across,
                ratio,
                squeeze: 1.0 - 1.0 / (ratio * ratio),
            }
        } else {
            Stretch::ROUND
        }
    }

    /// A crest's: across its peak's travel, by its emitter's ratio.
    fn of_crest(ridge: Ridge) -> Stretch {
        Stretch::new(ridge.across, ridge.ratio)
    }

    /// A valley's between peaks at `a` and `b` of ridges `ra` and `rb`: along the valley (across
    /// the line between the peaks), by the peaks' mean ratio as far as that line runs along
    /// their wind: a valley between two crests of a stream becomes a trough across the wind,
    /// one between crests side by side stays round (stretched, it would run along the wind and
    /// cut their ridges).
    fn of_valley(a: Vec2, ra: Ridge, b: Vec2, rb: Ridge) -> Stretch {
        let ratio = 0.5 * (ra.ratio + rb.ratio);
        if ratio <= 1.0 {
            return Stretch::ROUND;
        }
        let line = (b - a).normalize_or_zero();
        let across = (ra.across + rb.across).normalize_or_zero();
        if line == Vec2::ZERO || across == Vec2::ZERO {
            return Stretch::ROUND;
        }
        let along_wind = (1.0 - line.dot(across).powi(2)).max(0.0);
        Stretch::new(line.perp(), 1.0 + (ratio - 1.0) * along_wind)
    }

    /// The stretched squared distance of the points (dx, dy) from the centre.
    #[inline]
    fn distance2_lanes(&self, dx: Vec4, dy: f32) -> Vec4 {
        let d2 = dx * dx + Vec4::splat(dy * dy);
        if self.squeeze == 0.0 {
            return d2;
        }
        let t = dx * self.across.x + Vec4::splat(dy * self.across.y);
        (d2 - self.squeeze * t * t).max(Vec4::ZERO)
    }
}

#[derive(Clone, Copy, Debug, Default)]
struct Dip {
    pos: Vec2,
    /// Depth at full presence.
    height: f32,
    weight: f32,
    /// 1/w².
    inv_weight2: f32,
    /// How present the valley is, in [0, 1]: its weight in the field's average.
    fade: f32,
    shape: Stretch,
}

/// One frame's crests and dips, kept between frames so that a frame does not allocate.
#[derive(Clone, Debug, Default)]
pub(super) struct Field {
    crests: Vec<Crest>,
    /// Crest i's gauge vectors, in the order the peak grid visits their peaks (bins in a fixed
    /// order, so it is the peaks' only), are gauge[gauge_start[i]..][..].
    gauge: Vec<Vec2>,
    gauge_start: Vec<u32>,
    dips: Vec<Dip>,
    /// Valley pairs (i < j, sorted, unique) as [`pair`] keys, with scratch for the bridging ones
    /// and the merge.
    pairs: [Vec<u64>; 3],
}

/// A valley pair (i, j) as one sortable key: ordered as the pairs are, compared at once.
fn pair(i: u32, j: u32) -> u64 {
    (i as u64) << 32 | j as u64
}

/// How much a cover leaves of what it covers: smoothstep of the power-distance lead (in units
/// of its fade) by which a peak of life `life` stays out of it. A newborn covers nothing yet, so
/// that a birth takes nothing away at once; at full life this is exactly the smoothstep.
#[inline]
fn cover(lead: f32, life: f32) -> f32 {
    let s = smoothstep(lead);
    s + (1.0 - life) * (1.0 - s)
}

/// A smooth (C¹) max(1, s): s/N(s) ≤ 1, and N = 1 while s ≤ 3/4.
fn soft_max_one(s: f32) -> f32 {
    const K: f32 = 0.25;
    if s <= 1.0 - K {
        1.0
    } else if s >= 1.0 + K {
        s
    } else {
        let u = s - 1.0 + K;
        1.0 + u * u / (4.0 * K)
    }
}

impl Field {
    /// Makes a frame's crests and dips from its diagram and samples them at `grid`'s nodes;
    /// `life[i]` is peak i's life in [0, 1].
    pub fn sample(
        &mut self,
        diagram: &PowerDiagram,
        life: &[f32],
        ridges: &[Ridge],
        free_edge: &FreeEdge,
        grid: &mut Grid,
    ) {
        self.prepare_crests(diagram, life, ridges, grid);
        self.collect_pairs(diagram, life);
        self.prepare_dips(diagram, life, ridges, grid, free_edge);
        grid.sample(|grid, values, sums| self.add_to(grid, values, sums));
    }

    /// Each crest's gauge and presence (see the smooth profile's doc).
    fn prepare_crests(
        &mut self,
        diagram: &PowerDiagram,
        life: &[f32],
        ridges: &[Ridge],
        grid: &Grid,
    ) {
        let peaks = diagram.peaks();
        let powers = diagram.powers();
        let peak_grid = diagram.peak_grid();
        let max_power = diagram.max_power();
        let n = peaks.len();
        self.crests.clear();
        self.gauge_start.clear();
        self.gauge.clear();
        for i in 0..n {
            self.gauge_start.push(self.gauge.len() as u32);
            let pi = peaks[i];
            let shape = Stretch::of_crest(ridges[i]);
            let disk = DISK * pi.weight;
            // How far the disk reaches (along its stretch): bisectors count out to there.
            let extent = disk * shape.ratio;
            let mut visibility = 1.0f32;
            // A crest whose disk holds no node a vertex reads changes nothing: no gauge.
            let reads = grid.reaches_read_nodes(pi.pos, extent);
            if pi.is_finite() && pi.weight > 0.0 && reads {
                let fade_scale = 0.5 * pi.weight * pi.weight;
                // Farther peaks neither enter the gauge (their bisector lies beyond its reach)
                // nor the visibility (their lead is past its fade).
                let reach = GAUGE_REACH * extent;
                let spare = (max_power - powers[i]).max(0.0);
                let radius =
                    (reach + (reach * reach + spare).sqrt()).max((fade_scale + spare).sqrt());
                let gauge = &mut self.gauge;
                peak_grid.within(pi.pos, radius, |j| {
                    let pj = peaks[j];
                    if j == i {
                        return;
                    }
                    let a = pj.pos - pi.pos;
                    let l2 = a.length_squared();
                    // The power-distance lead by which the peak stays out of j's cell.
                    let lead = l2 - powers[j] + powers[i];
                    // Past its fade (a cover of exactly 1) and its bisector beyond the gauge's
                    // reach (with a margin over rounding): nothing to do.
                    if lead >= fade_scale && lead * lead >= 4.0 * l2 * reach * reach * (1.0 + 1e-5)
                    {
                        return;
                    }
                    let len = l2.sqrt();
                    visibility *= cover(lead / fade_scale, life[j]);
                    if len == 0.0 {
                        return;
                    }
                    let delta = lead / (2.0 * len);
                    if delta > 0.0 && delta < reach && life[j] > 0.0 {
                        // Bisectors fade out of the gauge between one and GAUGE_REACH disk radii,
                        // so one leaving its reach changes nothing.
                        let fade = 1.0 - smoothstep((delta / extent - 1.0) / (GAUGE_REACH - 1.0));
                        // A bisector that reaches the peak itself fades out of the gauge first
                        // (as the peak's visibility does), so that it never cuts the crest to
                        // nothing and then lets go: a growing neighbour may sweep over a peak.
                        let close = smoothstep(lead / fade_scale);
                        gauge.push(a * (life[j] * fade * close / (len * delta)));
                    }
                });
            }
            if !(pi.weight > 0.0 && pi.is_finite() && reads) {
                visibility = 0.0;
            }
            self.crests.push(Crest {
                pos: pi.pos,
                height: pi.height,
                inv_weight2: if pi.weight > 0.0 {
                    1.0 / (pi.weight * pi.weight)
                } else {
                    0.0
                },
                inv_disk2: if disk > 0.0 { 1.0 / (disk * disk) } else { 0.0 },
                presence: visibility * life[i],
                shape,
            });
        }
        self.gauge_start.push(self.gauge.len() as u32);
    }

    /// The valley pairs: neighbouring cells, and the neighbours of a cell that is still growing
    /// in (or receding), which keep their valley until it has grown: a birth then takes nothing
    /// away at once, wherever it happens.
    fn collect_pairs(&mut self, diagram: &PowerDiagram, life: &[f32]) {
        let n = diagram.peaks().len();
        // Neighbours come ascending, so their pairs are sorted already; the bridging pairs are
        // sorted apart and merged in.
        let [pairs, bridges, merged] = &mut self.pairs;
        pairs.clear();
        bridges.clear();
        for (i, &life_i) in life.iter().enumerate().take(n) {
            let nb = diagram.neighbours(i);
            for &j in nb {
                if j as usize > i {
                    pairs.push(pair(i as u32, j));
                }
            }
            if life_i < 1.0 {
                for (a, &j) in nb.iter().enumerate() {
                    for &k in &nb[a + 1..] {
                        bridges.push(pair(j.min(k), j.max(k)));
                    }
                }
            }
        }
        if !bridges.is_empty() {
            bridges.sort_unstable();
            merged.clear();
            let (mut a, mut b) = (0, 0);
            while a < pairs.len() || b < bridges.len() {
                let next = if b == bridges.len() || (a < pairs.len() && pairs[a] <= bridges[b]) {
                    a += 1;
                    pairs[a - 1]
                } else {
                    b += 1;
                    bridges[b - 1]
                };
                if merged.last() != Some(&next) {
                    merged.push(next);
                }
            }
            std::mem::swap(pairs, merged);
        }
    }

    /// The valleys' dips, each with its presence: its peaks' lives times the covers of every
    /// other peak (see the smooth profile's doc).
    fn prepare_dips(
        &mut self,
        diagram: &PowerDiagram,
        life: &[f32],
        ridges: &[Ridge],
        grid: &Grid,
        free_edge: &FreeEdge,
    ) {
        let peaks = diagram.peaks();
        let powers = diagram.powers();
        let peak_grid = diagram.peak_grid();
        let max_power = diagram.max_power();
        let node_area = grid.node_area();
        let pairs = &self.pairs[0];
        self.dips.clear();
        for &key in pairs.iter() {
            let (i, j) = ((key >> 32) as usize, key as u32 as usize);
            let v = valley_with_powers(&peaks[i], powers[i], &peaks[j], powers[j]);
            // The weight before the free-edge rule: the covers' scale.
            let raw_weight = v.weight;
            // How clearly the valley lies on the boundary of cells i and j only: the covers of
            // every third peak (see the smooth profile's doc). It falls to 0 continuously as
            // another cell closes in, whatever the topology does.
            let own = (v.pos - peaks[i].pos).length_squared() - powers[i];
            let scale = raw_weight * raw_weight;
            if scale.is_nan() || scale <= 0.0 || !v.pos.is_finite() {
                continue;
            }
            // Farther peaks have a lead past the fade.
            let radius = (own + scale + max_power).max(0.0).sqrt();
            let mut fade = life[i] * life[j];
            let v = free_edge.adjust_valley(v);
            let weight = v.weight;
            let shape = Stretch::of_valley(peaks[i].pos, ridges[i], peaks[j].pos, ridges[j]);
            let extent = weight * shape.ratio;
            // A dip that reaches no grid node changes nothing (the nodes lie within three
            // spacings of the pattern's box), nor one that reaches none a vertex reads.
            if fade == 0.0
                || node_area.distance(v.pos) >= extent
                || !grid.reaches_read_nodes(v.pos, extent)
            {
                continue;
            }
            peak_grid.within(v.pos, radius, |k| {
                // Once covered, nothing brings it back; a margin past the fade covers nothing
                // (a cover of exactly 1).
                if k != i && k != j && fade > 0.0 {
                    let margin = (v.pos - peaks[k].pos).length_squared() - powers[k] - own;
                    if margin < scale {
                        fade *= cover(margin / scale, life[k]);
                    }
                }
            });
            if weight > 0.0 && fade > 0.0 {
                self.dips.push(Dip {
                    pos: v.pos,
                    height: v.height,
                    weight,
                    inv_weight2: 1.0 / (weight * weight),
                    fade,
                    shape,
                });
            }
        }
    }

    /// Samples the field on the grid (with a node of margin for the bicubic stencil). Each valley
    /// and each crest adds itself to the nodes within its reach, LANES nodes of a row at a time,
    /// in index order (so a node sums them in the same order whatever the layout); V first, since
    /// the crests pull away from it.
    fn add_to(&self, grid: &Grid, values: &mut Vec<f32>, [sum, pull]: [&mut [f32]; 2]) {
        // V: Σ h_b φ_b / N(Σ φ_b); a fading valley weighs less in the average, so it enters and
        // leaves smoothly.
        self.add_dips(grid, [&mut *sum, &mut *pull]);
        values.clear();
        values.extend(sum.iter().zip(pull.iter()).map(|(&sum, &weighted)| {
            if sum == 0.0 {
                0.0
            } else {
                weighted / soft_max_one(sum)
            }
        }));

        // The crests: m = V + Σ a_i (C_i − V) / N(Σ a_i).
        sum.iter_mut().for_each(|s| *s = 0.0);
        pull.iter_mut().for_each(|s| *s = 0.0);
        self.add_crests(grid, values, [&mut *sum, &mut *pull]);
        for (v, (&total, &pull)) in values.iter_mut().zip(sum.iter().zip(pull.iter())) {
            if total != 0.0 {
                *v += pull / soft_max_one(total);
            }
        }
    }

    /// Adds each dip's φ_b and h_b φ_b to the nodes within its radius.
    fn add_dips(&self, grid: &Grid, [sum, pull]: [&mut [f32]; 2]) {
        for d in &self.dips {
            let w2 = Vec4::splat(d.weight * d.weight);
            let extent = d.weight * d.shape.ratio;
            grid.add_disk(d.pos, extent, [&mut *sum, &mut *pull], |xs, y, _| {
                let r2 = d.shape.distance2_lanes(xs - d.pos.x, y - d.pos.y);
                let phi = d.fade * half_cos_squared_of_square_lanes(r2 * d.inv_weight2);
                let phi = Vec4::select(r2.cmplt(w2), phi, Vec4::ZERO);
                (phi, d.height * phi)
            });
        }
    }

    /// Adds each crest's a_i and a_i (C_i − V) to the nodes within its disk (V: the valley
    /// field's `values`).
    fn add_crests(&self, grid: &Grid, values: &[f32], [sum, pull]: [&mut [f32]; 2]) {
        for (i, c) in self.crests.iter().enumerate() {
            if c.presence == 0.0 || c.inv_disk2 == 0.0 {
                continue;
            }
            let radius = c.inv_disk2.sqrt().recip() * c.shape.ratio;
            grid.add_disk(c.pos, radius, [&mut *sum, &mut *pull], |xs, y, k| {
                let (a, crest) = self.crest_lanes(i, xs, y);
                let counts = a.cmpgt(Vec4::ZERO);
                let v = Vec4::from_slice(&values[k..k + LANES]);
                (
                    Vec4::select(counts, a, Vec4::ZERO),
                    Vec4::select(counts, a * (crest - v), Vec4::ZERO),
                )
            });
        }
    }

    /// The valleys of this frame, as the editor draws them.
    pub fn valleys(&self) -> impl Iterator<Item = ValleyMark> + '_ {
        self.dips.iter().map(|d| ValleyMark {
            pos: d.pos,
            height: d.height * d.fade,
            weight: d.weight,
        })
    }

    /// a_i(p) and C_i(p) for crest i at LANES points of a row (xs, y) (a_i = 0 outside its
    /// reach). Each lane computes what one point alone would, in the same order.
    #[inline]
    fn crest_lanes(&self, i: usize, xs: Vec4, y: f32) -> (Vec4, Vec4) {
        let c = &self.crests[i];
        let (dx, dy) = (xs - c.pos.x, y - c.pos.y);
        let d2 = c.shape.distance2_lanes(dx, dy);
        let disk = d2 * c.inv_disk2;
        let mut live = disk.cmplt(Vec4::ONE);
        if !live.any() {
            return (Vec4::ZERO, Vec4::ZERO);
        }
        let disk2 = disk * disk;
        let mut acc = disk2 * disk2; // (|d| / disk)^8
        let dy = Vec4::splat(dy);
        for g in &self.gauge[self.gauge_start[i] as usize..self.gauge_start[i + 1] as usize] {
            // Only the bisectors a point lies towards count. The sum only grows: a point past 1
            // is out of the crest's reach for good.
            let x = g.x * dx + g.y * dy;
            let x = Vec4::select(x.cmpgt(Vec4::ZERO), x, Vec4::ZERO);
            let x2 = x * x;
            let x4 = x2 * x2;
            acc += x4 * x4;
            live &= acc.cmplt(Vec4::ONE);
            if !live.any() {
                return (Vec4::ZERO, Vec4::ZERO);
            }
        }

        // The gauge is an 8-norm: larger keeps closer to the cell's polygon, smaller rounds its
        // corners more; 8 is two square roots to the ρ² the cosine takes.
        let rho2 = acc.sqrt().sqrt();
        let r2 = d2 * c.inv_weight2;
        let crest = Vec4::select(
            r2.cmplt(Vec4::ONE),
            c.height * half_cos_squared_of_square_lanes(r2),
            Vec4::ZERO,
        );
        let a = c.presence * half_cos_squared_of_square_lanes(rho2);
        (
            Vec4::select(live, a, Vec4::ZERO),
            Vec4::select(live, crest, Vec4::ZERO),
        )
    }
}
