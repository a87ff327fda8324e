//! Billow's seam-free profile, the default (beyond the paper: no seams, no popping).
//!
//! The paper's look, kept: the peak's height at the peak, the valley's at the valley, the weight
//! as the crest's radius, the power diagram as the partition. With d_i = p − s_i,
//!
//! m(p) = V(p) + Σ_i a_i(p) (C_i(p) − V(p)) / N(Σ_i a_i(p)),  a_i = κ_i · life_i · S(ρ_i(p))
//!
//! - **Covers.** A peak k *covers* a point (a valley, another peak) by how far inside its cell
//!   the point lies: the cover leaves smoothstep(lead / scale) of it, where lead is the
//!   power-distance margin π_k − π_own by which the point stays out of k's cell — and a peak
//!   covers only as much as it has lived, so a newborn takes nothing away at once:
//!   cover = s + (1 − life_k)(1 − s). Covers multiply (a smooth min), so nothing kinks when two
//!   covering peaks take turns.
//! - **V**, the valley field: each valley b between neighbouring cells (and, while a cell grows
//!   in or recedes, between its neighbours, whose valley it has not yet taken over) is a
//!   raised-cosine dip of radius w_b, V = Σ h_b φ_b / N(Σ φ_b), φ_b = λ_b cos²(π|p − b| / 2w_b).
//!   Its presence λ_b is its peaks' lives times the covers of every other peak (scale w_b²), so
//!   nothing appears or vanishes when the diagram's topology changes.
//! - **C_i**, the crest: h_i cos²(π|d_i| / 2w_i) within the weight.
//! - **ρ_i**, how far towards the cell's edge p is: the 8-norm of the edge gauges
//!   life_j c_j (n_j·d_i)/δ_j (1 on the bisector with peak j, at distance δ_j) and of
//!   |d_i|/(1.25 w_i). It is at least 1 across every bisector of a living neighbour and beyond
//!   the crest's disk, and smooth elsewhere; a newborn's bisector enters it with the newborn's
//!   life, a bisector that closes in on the peak itself fades out (c_j, the cover's smoothstep),
//!   so crests are never cut to nothing and let go, and the disk makes crests indifferent to
//!   faraway edges.
//! - **S(ρ)** = cos²(πρ/2), 1 at the peak falling to 0 with zero slope at ρ = 1: the paper's
//!   raised cosine from the peak's height to the valley's.
//! - **κ_i**, the crest's visibility: the covers of every other peak over the peak itself (scale
//!   w_i²/2). A peak that a heavier neighbour overtakes fades instead of jumping; the lead
//!   changes slowly even when two peaks pass close, where the distance to their bisector would
//!   run off.
//! - **N**, a C¹ max(1, ·): where crests or dips overlap they average instead of adding, so
//!   |m| never exceeds the largest height.
//!
//! Every piece is C¹ in space, and each depends continuously on the peaks, so the field is C¹
//! and moves smoothly in time. The partition uses power weights ω = w² − th²·(1 − life)² (with
//! the weight before the free-edge rule): a newborn's cell starts upwind of it and grows in, and
//! a dying peak's recedes.

use crate::power_diagram::{PowerDiagram, Rect};
use crate::profile::{half_cos_squared_of_square_lanes, smoothstep, valley_with_powers};
use glam::{Mat4, Vec2, Vec4};
use std::ops::Range;

/// Crest disk radius, in weights.
const DISK: f32 = 1.25;
/// Bisectors farther than this many disk radii from the peak are left out of its gauge; they fade
/// out from one disk radius on (beyond the disk the crest is cut by the disk anyway).
const GAUGE_REACH: f32 = 1.5;

/// The power weight of a peak in the smooth profile's partition: w² at full life, below it at
/// birth and death, so that cells grow in and recede: ω = w² − th²·(1 − life)². At life 0 the
/// bisector with the previous peak of the stream lies at the newborn.
pub fn birth_power(weight: f32, life: f32, spacing: f32) -> f32 {
    let fade = 1.0 - life;
    weight * weight - spacing * spacing * fade * fade
}

#[derive(Clone, Copy, Debug, Default)]
struct Crest {
    pos: Vec2,
    height: f32,
    /// 1/w².
    inv_weight2: f32,
    inv_disk2: f32,
    /// κ_i · life_i.
    presence: f32,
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
}

/// A valley of the smooth profile, for drawing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothValley {
    /// Position.
    pub pos: Vec2,
    /// Depth (negative for a trough), after fades and the free-edge gain.
    pub height: f32,
    /// Radius.
    pub weight: f32,
}

/// The smooth profile's per-frame state.
#[derive(Clone, Debug, Default)]
pub struct SmoothField {
    crests: Vec<Crest>,
    /// Crest i's gauge vectors, in the order the peak grid visits their peaks (bins in a fixed
    /// order, so it is the peaks' only), are gauge[gauge_start[i]..][..].
    gauge: Vec<Vec2>,
    gauge_start: Vec<u32>,
    dips: Vec<Dip>,
    /// Valley pairs (i < j, sorted, unique) as [`pair`] keys, with scratch for the bridging ones
    /// and the merge.
    pairs: [Vec<u64>; 3],
    grid: Grid,
    spacing: f32,
}

/// The field sampled on a regular material-space grid, read back with Catmull-Rom bicubic
/// interpolation (C¹, exact at the nodes). The spacing is fixed by the parameters (see
/// [`grid_spacing`]), never by a frame, so that the grid does not shift under a moving field;
/// the cost of a frame then grows with the pattern's detail, not with the mesh's vertex count.
#[derive(Clone, Debug, Default)]
struct Grid {
    nx: usize,
    values: Vec<f32>,
    /// The cells some stencil reads, by their first node.
    cells: Vec<u32>,
    /// Per row of nodes, the columns some stencil reads (from the first to the last): nodes
    /// outside them are not sampled (the pattern is not its bounding box). Empty before any
    /// stencil was made: then every node is.
    read_rows: Vec<(u32, u32)>,
    /// Per cell (indexed by its first node), the bicubic's coefficients: c[4k + m] of ty^k tx^m.
    coeffs: Vec<[f32; 16]>,
    /// Per node (and LANES − 1 after the last, so that LANES nodes can be taken from any node
    /// on), the two sums a sampling pass adds up (kept so that a frame does not allocate).
    sums: [Vec<f32>; 2],
}

/// Nodes a valley or a crest adds itself to at a time: glam's Vec4.
const LANES: usize = 4;

/// How far (in spacings) past a disk a node may lie and still be visited: far more than rounding
/// moves one.
const SLACK: f32 = 1e-3;

/// Calls `f(y, gy, columns)` for the rows of the grid of `nx` × `ny` nodes from `origin` at
/// spacing h that may hold nodes closer than `radius` to `c`: the row's height, its index, and
/// the columns within the disk's chord, or outside by less than a thousandth of a
/// spacing (far more than rounding moves a node); rows whose own distance is already past the
/// radius hold none.
fn disk_rows(
    (origin, nx, ny): Layout,
    h: f32,
    c: Vec2,
    radius: f32,
    mut f: impl FnMut(f32, usize, Range<usize>),
) {
    // With a margin over rounding: the span only has to hold every node of the disk (the
    // callers weigh each node by its own distance).
    let (q, r) = in_spacings(origin, h, c, radius);
    let r2 = r * r * (1.0 + 1e-5);
    for gy in node_span(q.y - r, q.y + r, ny) {
        let dy = gy as u32 as f32 - q.y;
        let dy2 = dy * dy;
        if dy2 >= r2 {
            continue;
        }
        let half = (r2 - dy2).sqrt();
        f(
            origin.y + gy as f32 * h,
            gy,
            node_span(q.x - half, q.x + half, nx),
        );
    }
}

/// A disk's centre and radius in spacings from the grid's first node.
#[inline]
fn in_spacings(origin: Vec2, h: f32, c: Vec2, radius: f32) -> (Vec2, f32) {
    let inv_h = 1.0 / h;
    ((c - origin) * inv_h, radius * inv_h)
}

/// The node indices in 0..n from lo to hi (in spacings), each end widened by [`SLACK`]. Saturating
/// casts: a span beyond the grid on either side is empty, NaN clamps to 0.
#[inline]
fn node_span(lo: f32, hi: f32, n: usize) -> Range<usize> {
    let lo = ceil(lo - SLACK).max(0);
    let hi = floor(hi + SLACK).min(n as i32 - 1);
    lo as usize..(hi + 1).max(lo) as usize
}

/// ⌊x⌋ as an i32, saturating (NaN → 0): the grid's row spans take two per row, and without
/// SSE4.1 `f32::floor` is a library call.
#[inline]
fn floor(x: f32) -> i32 {
    let t = x as i32;
    if t as f32 > x {
        t.saturating_sub(1)
    } else {
        t
    }
}

/// ⌈x⌉ as an i32, as [`floor`].
#[inline]
fn ceil(x: f32) -> i32 {
    let t = x as i32;
    if (t as f32) < x {
        t.saturating_add(1)
    } else {
        t
    }
}

/// The coefficients of four Catmull-Rom cubics (one per lane) through p (t = 0 at p[1], 1 at
/// p[2]) in powers of t: the same polynomials as the Catmull-Rom weights of the four nodes.
#[inline]
fn catmull_rom_lanes(p: [Vec4; 4]) -> [Vec4; 4] {
    [
        p[1],
        0.5 * (p[2] - p[0]),
        p[0] - 2.5 * p[1] + 2.0 * p[2] - 0.5 * p[3],
        0.5 * (3.0 * (p[1] - p[2]) + p[3] - p[0]),
    ]
}

/// Where a grid's nodes lie: its first node, and how many nodes it has along x and along y.
type Layout = (Vec2, usize, usize);

/// The grid over `bounds` at spacing h: its first node and its size, with margin nodes.
fn grid_layout(bounds: Rect, h: f32) -> Layout {
    let size = bounds.max - bounds.min;
    let nx = (size.x / h).ceil() as usize + 4;
    let ny = (size.y / h).ceil() as usize + 4;
    (bounds.min - Vec2::splat(1.5 * h), nx, ny)
}

/// How many node values a field sampled over `bounds` at spacing h holds (see
/// [`SmoothField::node_values`]).
pub fn node_count(bounds: Rect, h: f32) -> usize {
    padded_len(grid_layout(bounds, h))
}

/// The nodes of a layout and LANES − 1 after the last, so that LANES nodes can be taken from any
/// node on.
fn padded_len((_, nx, ny): Layout) -> usize {
    nx * ny + LANES - 1
}

/// Nodes per side at most (the finest spacing is the pattern's longer side / this).
const GRID_MAX: f32 = 64.0;

/// The sampling grid's spacing for these emitters on a pattern with this bounding box and
/// vertex count: a third of the smallest crest radius the emitters draw (a raised cosine is then
/// reproduced to about 10⁻³ of its height), but no finer than long side/64 nor than the mesh
/// itself (half as many nodes as vertices), and no coarser than long side/8.
pub fn grid_spacing(emitters: &[crate::EmitterParams], bounds: Rect, vertices: usize) -> f32 {
    let size = bounds.max - bounds.min;
    let long = size.max_element().max(1e-6);
    let smallest = emitters
        .iter()
        .map(|e| e.weight[0].max(0.25 * e.weight[1]))
        .fold(f32::INFINITY, f32::min);
    let mesh = (2.0 * size.x * size.y / vertices.max(1) as f32).sqrt();
    (smallest / 3.0)
        .max(long / GRID_MAX)
        .max(mesh)
        .min(long / 8.0)
}

/// Where a point reads the grid: its cell (by the first of the cell's 4×4 nodes, which also
/// indexes the cell's bicubic) and where it lies in the cell (12 bytes, so that a frame streams
/// little memory).
#[derive(Clone, Copy, Debug, Default)]
pub struct Stencil {
    base: u32,
    tx: f32,
    ty: f32,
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

impl SmoothField {
    /// Prepares a frame from its diagram and samples it at the grid's nodes
    /// ([`SmoothField::node_values`]; [`SmoothField::fit`] then makes it readable); `life[i]` is
    /// peak i's life in [0, 1] and `valley_gain` the free-edge rule's factor.
    pub fn prepare(
        &mut self,
        diagram: &PowerDiagram,
        life: &[f32],
        bounds: Rect,
        valley_gain: &impl Fn(Vec2) -> f32,
    ) {
        let h = self.step(bounds);
        let layout = grid_layout(bounds, h);
        self.prepare_crests(diagram, life, layout, h);
        self.collect_pairs(diagram, life);
        self.prepare_dips(diagram, life, bounds, layout, h, valley_gain);
        self.sample(layout, h);
    }

    /// Each crest's gauge and presence (see the module's doc).
    fn prepare_crests(&mut self, diagram: &PowerDiagram, life: &[f32], layout: Layout, h: f32) {
        let peaks = diagram.peaks();
        let powers = diagram.powers();
        let grid = diagram.peak_grid();
        let max_power = diagram.max_power();
        let n = peaks.len();
        self.crests.clear();
        self.gauge_start.clear();
        self.gauge.clear();
        for i in 0..n {
            self.gauge_start.push(self.gauge.len() as u32);
            let pi = peaks[i];
            let disk = DISK * pi.weight;
            let mut visibility = 1.0f32;
            // A crest whose disk holds no node a vertex reads changes nothing: no gauge.
            let reads = self.reaches_read_nodes(layout, h, pi.pos, disk);
            if pi.is_finite() && pi.weight > 0.0 && reads {
                let fade_scale = 0.5 * pi.weight * pi.weight;
                // Farther peaks neither enter the gauge (their bisector lies beyond its reach)
                // nor the visibility (their lead is past its fade).
                let reach = GAUGE_REACH * disk;
                let spare = (max_power - powers[i]).max(0.0);
                let radius =
                    (reach + (reach * reach + spare).sqrt()).max((fade_scale + spare).sqrt());
                let gauge = &mut self.gauge;
                grid.within(pi.pos, radius, |j| {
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
                        let fade = 1.0 - smoothstep((delta / disk - 1.0) / (GAUGE_REACH - 1.0));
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
    /// other peak (see the module's doc).
    fn prepare_dips(
        &mut self,
        diagram: &PowerDiagram,
        life: &[f32],
        bounds: Rect,
        layout: Layout,
        h: f32,
        valley_gain: &impl Fn(Vec2) -> f32,
    ) {
        let peaks = diagram.peaks();
        let powers = diagram.powers();
        let grid = diagram.peak_grid();
        let max_power = diagram.max_power();
        let grid_area = bounds.grown(3.0 * h);
        let pairs = &self.pairs[0];
        self.dips.clear();
        for &key in pairs.iter() {
            let (i, j) = ((key >> 32) as usize, key as u32 as usize);
            let v = valley_with_powers(&peaks[i], powers[i], &peaks[j], powers[j]);
            let raw_weight = 0.5 * (peaks[i].weight + peaks[j].weight);
            // How clearly the valley lies on the boundary of cells i and j only: the covers of
            // every third peak (see the module's doc). It falls to 0 continuously as another
            // cell closes in, whatever the topology does.
            let own = (v.pos - peaks[i].pos).length_squared() - powers[i];
            let scale = raw_weight * raw_weight;
            if scale.is_nan() || scale <= 0.0 || !v.pos.is_finite() {
                continue;
            }
            // Farther peaks have a lead past the fade.
            let radius = (own + scale + max_power).max(0.0).sqrt();
            let mut fade = life[i] * life[j];
            let gain = valley_gain(v.pos);
            let weight = raw_weight * gain;
            // A dip that reaches no grid node changes nothing (the nodes lie within three
            // spacings of the pattern's box), nor one that reaches none a vertex reads.
            if fade == 0.0
                || grid_area.distance(v.pos) >= weight
                || !self.reaches_read_nodes(layout, h, v.pos, weight)
            {
                continue;
            }
            grid.within(v.pos, radius, |k| {
                // Once covered, nothing brings it back; a margin past the fade covers nothing
                // (a cover of exactly 1).
                if k != i && k != j && fade > 0.0 {
                    let margin = (v.pos - peaks[k].pos).length_squared() - powers[k] - own;
                    if margin < scale {
                        fade *= cover(margin / scale, life[k]);
                    }
                }
            });
            let height = -0.5 * (peaks[i].height + peaks[j].height) * gain;
            if weight > 0.0 && fade > 0.0 {
                self.dips.push(Dip {
                    pos: v.pos,
                    height,
                    weight,
                    inv_weight2: 1.0 / (weight * weight),
                    fade,
                });
            }
        }
    }

    /// Samples the field on the grid (with a node of margin for the bicubic stencil). Each valley
    /// and each crest adds itself to the nodes within its reach, LANES nodes of a row at a time,
    /// in index order (so a node sums them in the same order whatever the layout); V first, since
    /// the crests pull away from it.
    fn sample(&mut self, layout: Layout, h: f32) {
        let padded = padded_len(layout);
        let mut values = std::mem::take(&mut self.grid.values);
        let [mut sum, mut pull] = std::mem::take(&mut self.grid.sums);
        for s in [&mut sum, &mut pull] {
            s.clear();
            s.resize(padded, 0.0);
        }

        // V: Σ h_b φ_b / N(Σ φ_b); a fading valley weighs less in the average, so it enters and
        // leaves smoothly.
        self.add_dips(layout, h, &mut sum, &mut pull);
        values.clear();
        values.extend(sum.iter().zip(&pull).map(|(&sum, &weighted)| {
            if sum == 0.0 {
                0.0
            } else {
                weighted / soft_max_one(sum)
            }
        }));

        // The crests: m = V + Σ a_i (C_i − V) / N(Σ a_i).
        sum.iter_mut().for_each(|s| *s = 0.0);
        pull.iter_mut().for_each(|s| *s = 0.0);
        self.add_crests(layout, h, &values, &mut sum, &mut pull);
        for (v, (&total, &pull)) in values.iter_mut().zip(sum.iter().zip(&pull)) {
            if total != 0.0 {
                *v += pull / soft_max_one(total);
            }
        }
        self.grid.sums = [sum, pull];
        self.grid.nx = layout.1;
        self.grid.values = values;
    }

    /// The columns of row `gy` (of `ny`) that sampling visits: `columns` within the row's read
    /// columns, or all of them before any stencil was made for this layout.
    fn read_columns(&self, ny: usize, gy: usize, columns: Range<usize>) -> Range<usize> {
        let rows = &self.grid.read_rows;
        if rows.len() != ny {
            return columns;
        }
        let (first, end) = rows[gy];
        columns.start.max(first as usize)..columns.end.min(end as usize)
    }

    /// Adds to `sum` and `pull`, at the nodes sampling visits within the disk of `radius` around
    /// `c`, what `lanes(xs, y, k)` gives for the LANES nodes of a row from node k at (xs, y) (+0
    /// for a node outside the disk); lanes past the row's span add +0 (a node no stencil reads
    /// inside a row's read columns is summed too: it costs nothing more).
    #[allow(clippy::too_many_arguments)]
    fn add_disk(
        &self,
        layout: Layout,
        h: f32,
        c: Vec2,
        radius: f32,
        sum: &mut [f32],
        pull: &mut [f32],
        mut lanes: impl FnMut(Vec4, f32, usize) -> (Vec4, Vec4),
    ) {
        let (origin, nx) = (layout.0, layout.1);
        let lane = Vec4::new(0.0, 1.0, 2.0, 3.0);
        disk_rows(layout, h, c, radius, |y, gy, columns| {
            let (row, columns) = (gy * nx, self.read_columns(layout.2, gy, columns));
            let end = Vec4::splat(columns.end as u32 as f32);
            let mut column = Vec4::splat(columns.start as u32 as f32) + lane;
            for gx in columns.step_by(LANES) {
                let k = row + gx;
                let (a, pulled) = lanes(column * h + origin.x, y, k);
                let in_row = column.cmplt(end);
                let (a, pulled) = (
                    Vec4::select(in_row, a, Vec4::ZERO),
                    Vec4::select(in_row, pulled, Vec4::ZERO),
                );
                (Vec4::from_slice(&sum[k..k + LANES]) + a).write_to_slice(&mut sum[k..k + LANES]);
                (Vec4::from_slice(&pull[k..k + LANES]) + pulled)
                    .write_to_slice(&mut pull[k..k + LANES]);
                column += Vec4::splat(LANES as f32);
            }
        });
    }

    /// Adds each dip's φ_b and h_b φ_b to the nodes within its radius.
    fn add_dips(&self, layout: Layout, h: f32, sum: &mut [f32], pull: &mut [f32]) {
        for d in &self.dips {
            let w2 = Vec4::splat(d.weight * d.weight);
            self.add_disk(layout, h, d.pos, d.weight, sum, pull, |xs, y, _| {
                let (dx, dy) = (xs - d.pos.x, y - d.pos.y);
                let r2 = dx * dx + Vec4::splat(dy * dy);
                let phi = d.fade * half_cos_squared_of_square_lanes(r2 * d.inv_weight2);
                let phi = Vec4::select(r2.cmplt(w2), phi, Vec4::ZERO);
                (phi, d.height * phi)
            });
        }
    }

    /// Adds each crest's a_i and a_i (C_i − V) to the nodes within its disk (V: the valley
    /// field's `values`).
    fn add_crests(
        &self,
        layout: Layout,
        h: f32,
        values: &[f32],
        sum: &mut [f32],
        pull: &mut [f32],
    ) {
        for (i, c) in self.crests.iter().enumerate() {
            if c.presence == 0.0 || c.inv_disk2 == 0.0 {
                continue;
            }
            let radius = c.inv_disk2.sqrt().recip();
            self.add_disk(layout, h, c.pos, radius, sum, pull, |xs, y, k| {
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

    /// Whether the disk of `radius` around `c` may hold a node that sampling visits (one in a
    /// row's read columns, see [`disk_rows`]): its bounding square against each row's. A crest
    /// or valley whose disk holds none adds nothing to any node a vertex reads.
    fn reaches_read_nodes(&self, (origin, nx, ny): Layout, h: f32, c: Vec2, radius: f32) -> bool {
        let rows = &self.grid.read_rows;
        if rows.len() != ny {
            return true;
        }
        let (q, r) = in_spacings(origin, h, c, radius);
        let columns = node_span(q.x - r, q.x + r, nx);
        node_span(q.y - r, q.y + r, ny).any(|gy| {
            let (first, end) = rows[gy];
            columns.start.max(first as usize) < columns.end.min(end as usize)
        })
    }

    /// The field's values at the grid's nodes (and LANES − 1 zeros after the last), as the last
    /// [`SmoothField::prepare`] sampled them: the field is linear in them, so smoothing them in
    /// time smooths every point that reads the grid.
    pub fn node_values(&self) -> &[f32] {
        &self.grid.values
    }

    /// The node values, to replace (by values smoothed in time) before [`SmoothField::fit`].
    pub fn node_values_mut(&mut self) -> &mut [f32] {
        &mut self.grid.values
    }

    /// Turns the node values into each read cell's bicubic in powers of (tx, ty), which
    /// [`SmoothField::value_by`] reads: a vertex then evaluates two Horner schemes instead of
    /// weighting sixteen nodes.
    pub fn fit(&mut self) {
        let grid = &mut self.grid;
        let (nx, values) = (grid.nx, &grid.values);
        if grid.coeffs.len() + LANES - 1 != values.len() {
            return;
        }
        for &base in &grid.cells {
            let base = base as usize;
            // Lanes over the cell's rows, then (transposed) over its columns.
            let row = |j: usize| Vec4::from_slice(&values[base + j * nx..base + j * nx + 4]);
            let columns = |m: Mat4| [m.x_axis, m.y_axis, m.z_axis, m.w_axis];
            let nodes = Mat4::from_cols(row(0), row(1), row(2), row(3)).transpose();
            let [a, b, c, d] = catmull_rom_lanes(columns(nodes));
            let c = catmull_rom_lanes(columns(Mat4::from_cols(a, b, c, d).transpose()));
            let out = &mut grid.coeffs[base];
            for (k, ck) in c.iter().enumerate() {
                ck.write_to_slice(&mut out[4 * k..4 * k + 4]);
            }
        }
    }

    /// The grid's spacing: the one set, or a 32nd of the pattern's longer side before any was.
    fn step(&self, bounds: Rect) -> f32 {
        if self.spacing > 0.0 {
            self.spacing
        } else {
            (bounds.max - bounds.min).max_element() / 32.0
        }
    }

    /// Sets the grid's spacing (see [`grid_spacing`]).
    pub fn set_spacing(&mut self, h: f32) {
        self.spacing = h;
    }

    /// The stencils of `points` on the grid this field samples over `bounds`; from then on only
    /// the cells they read get their bicubic.
    pub fn stencils(&mut self, points: &[Vec2], bounds: Rect) -> Vec<Stencil> {
        let h = self.step(bounds);
        let (origin, nx, ny) = grid_layout(bounds, h);
        let stencils: Vec<Stencil> = points
            .iter()
            .map(|&p| {
                let q = (p - origin) / h;
                let x = (q.x.floor() as isize).clamp(1, nx as isize - 3) as usize;
                let y = (q.y.floor() as isize).clamp(1, ny as isize - 3) as usize;
                Stencil {
                    base: ((y - 1) * nx + x - 1) as u32,
                    tx: (q.x - x as f32).clamp(0.0, 1.0),
                    ty: (q.y - y as f32).clamp(0.0, 1.0),
                }
            })
            .collect();
        let mut cells: Vec<u32> = stencils.iter().map(|s| s.base).collect();
        cells.sort_unstable();
        cells.dedup();
        let mut rows = vec![(u32::MAX, 0u32); ny];
        for &base in &cells {
            let (y, x) = (base as usize / nx, base % nx as u32);
            for row in &mut rows[y..y + 4] {
                *row = (row.0.min(x), row.1.max(x + 4));
            }
        }
        for row in &mut rows {
            if row.0 > row.1 {
                *row = (0, 0);
            }
        }
        self.grid.read_rows = rows;
        self.grid.cells = cells;
        self.grid.coeffs = vec![[0.0; 16]; nx * ny];
        stencils
    }

    /// m at a point through its stencil (made by [`SmoothField::stencils`] for this spacing).
    #[inline]
    pub fn value_by(&self, s: &Stencil) -> f32 {
        let c = &self.grid.coeffs[s.base as usize];
        let (x, y) = (s.tx, s.ty);
        let row = |k: usize| ((c[4 * k + 3] * x + c[4 * k + 2]) * x + c[4 * k + 1]) * x + c[4 * k];
        ((row(3) * y + row(2)) * y + row(1)) * y + row(0)
    }

    /// The valleys of this frame.
    pub fn valleys(&self) -> impl Iterator<Item = SmoothValley> + '_ {
        self.dips.iter().map(|d| SmoothValley {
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
        let d2 = dx * dx + Vec4::splat(dy * dy);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::half_cos_squared;

    /// One cubic's coefficients (lane 0 of [`catmull_rom_lanes`]).
    fn catmull_rom_coefficients(p: [f32; 4]) -> [f32; 4] {
        catmull_rom_lanes(p.map(Vec4::splat)).map(|c| c.x)
    }

    /// Catmull-Rom weights for the four nodes around a point at fraction t of its cell.
    #[inline]
    fn catmull_rom(t: f32) -> [f32; 4] {
        let t2 = t * t;
        let t3 = t2 * t;
        [
            0.5 * (-t3 + 2.0 * t2 - t),
            0.5 * (3.0 * t3 - 5.0 * t2 + 2.0),
            0.5 * (-3.0 * t3 + 4.0 * t2 + t),
            0.5 * (t3 - t2),
        ]
    }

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

    #[test]
    fn cell_coefficients_are_the_catmull_rom_weights() {
        let mut seed = 7u32;
        let mut next = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1u32 << 24) as f32
        };
        for _ in 0..1000 {
            let p = [next() - 0.5, next() - 0.5, next() - 0.5, next() - 0.5];
            let t = next();
            let w = catmull_rom(t);
            let by_weights: f32 = (0..4).map(|k| w[k] * p[k]).sum();
            let c = catmull_rom_coefficients(p);
            let by_powers = ((c[3] * t + c[2]) * t + c[1]) * t + c[0];
            assert!((by_weights - by_powers).abs() < 1e-6, "{p:?} at {t}");
        }
        // Exact at the nodes.
        let p = [0.3, -0.7, 0.2, 0.9];
        let c = catmull_rom_coefficients(p);
        assert_eq!(c[0], p[1]);
        assert!((c.iter().sum::<f32>() - p[2]).abs() < 1e-6);
    }
}
