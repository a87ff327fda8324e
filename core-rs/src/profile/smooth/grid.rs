//! The smooth profile's sampling grid: the field sampled on a regular material-space grid, read
//! back with Catmull-Rom bicubic interpolation (C¹, exact at the nodes).
//!
//! The spacing is fixed by the parameters (see [`grid_spacing`]), never by a frame, so that the
//! grid does not shift under a moving field; the cost of a frame then grows with the pattern's
//! detail, not with the mesh's vertex count. Each vertex reads one *patch* (the square between
//! four nodes, whose bicubic the 4 × 4 nodes around it define) at a precomputed place in it.

use crate::geometry::Rect;
use crate::params::EmitterParams;
use glam::{Mat4, Vec2, Vec4};
use std::ops::Range;

/// Nodes a valley or a crest adds itself to at a time: glam's Vec4.
pub(super) const LANES: usize = 4;

/// How far (in spacings) past a disk a node may lie and still be visited: far more than rounding
/// moves one.
const SLACK: f32 = 1e-3;

/// Nodes per side at most (the finest spacing is the pattern's longer side / this).
const GRID_MAX: f32 = 64.0;

/// The sampling grid's spacing for these emitters on a pattern with this bounding box and
/// vertex count: a third of the smallest crest radius the emitters draw (a raised cosine is then
/// reproduced to about 10⁻³ of its height), but no finer than long side/64 nor than the mesh
/// itself (half as many nodes as vertices), and no coarser than long side/8.
pub(crate) fn grid_spacing(emitters: &[EmitterParams], bounds: Rect, vertices: usize) -> f32 {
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

/// Where a grid's nodes lie.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Layout {
    /// The first node.
    origin: Vec2,
    /// Nodes along x.
    nx: usize,
    /// Nodes along y.
    ny: usize,
}

impl Layout {
    /// The grid over `bounds` at spacing h, with margin nodes.
    fn over(bounds: Rect, h: f32) -> Layout {
        let size = bounds.max - bounds.min;
        let nx = (size.x / h).ceil() as usize + 4;
        let ny = (size.y / h).ceil() as usize + 4;
        Layout {
            origin: bounds.min - Vec2::splat(1.5 * h),
            nx,
            ny,
        }
    }

    /// The nodes and LANES − 1 after the last, so that LANES nodes can be taken from any node
    /// on.
    fn padded_len(&self) -> usize {
        self.nx * self.ny + LANES - 1
    }
}

/// The columns of one row of nodes that some stencil reads, from the first to one past the
/// last.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ReadColumns {
    first: u32,
    end: u32,
}

/// Where a point reads the grid: its patch (by the first of the 4 × 4 nodes around it, which
/// also indexes the patch's bicubic) and where it lies in the patch (12 bytes, so that a frame
/// streams little memory).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Stencil {
    base: u32,
    tx: f32,
    ty: f32,
}

/// The sampling grid: its nodes' values, and the bicubics the points read.
#[derive(Clone, Debug)]
pub(super) struct Grid {
    layout: Layout,
    spacing: f32,
    bounds: Rect,
    /// Per node (and LANES − 1 zeros after the last), the field's value.
    values: Vec<f32>,
    /// The patches some stencil reads, by their first node.
    patches: Vec<u32>,
    /// Per row of nodes, the columns some stencil reads: nodes outside them are not sampled
    /// (the pattern is not its bounding box). Empty before any stencil was made: then every
    /// node is.
    read_rows: Vec<ReadColumns>,
    /// Per patch (indexed by its first node), the bicubic's coefficients: c[4k + m] of ty^k tx^m.
    coeffs: Vec<[f32; 16]>,
    /// Per node (and LANES − 1 after the last, so that LANES nodes can be taken from any node
    /// on), the two sums a sampling pass adds up (kept so that a frame does not allocate).
    sums: [Vec<f32>; 2],
}

impl Grid {
    /// The grid over `bounds` at spacing `h` (see [`grid_spacing`]), before any stencil.
    pub fn new(bounds: Rect, h: f32) -> Grid {
        let layout = Layout::over(bounds, h);
        Grid {
            layout,
            spacing: h,
            bounds,
            values: vec![0.0; layout.padded_len()],
            patches: Vec::new(),
            read_rows: Vec::new(),
            coeffs: Vec::new(),
            sums: [Vec::new(), Vec::new()],
        }
    }

    /// The spacing of the nodes.
    pub fn spacing(&self) -> f32 {
        self.spacing
    }

    /// A rectangle holding every node: the pattern's box grown by three spacings.
    pub fn node_area(&self) -> Rect {
        self.bounds.grown(3.0 * self.spacing)
    }

    /// The field's values at the nodes (and LANES − 1 zeros after the last): the field is linear
    /// in them, so smoothing them in time smooths every point that reads the grid.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The node values, to replace (by values smoothed in time) before [`Grid::fit`].
    pub fn values_mut(&mut self) -> &mut [f32] {
        &mut self.values
    }

    /// Runs one sampling pass: `pass(grid, values, sums)` with the node values and the two sums,
    /// the sums zeroed, each as long as the padded nodes.
    pub fn sample(&mut self, pass: impl FnOnce(&Grid, &mut Vec<f32>, [&mut [f32]; 2])) {
        let padded = self.layout.padded_len();
        let mut values = std::mem::take(&mut self.values);
        let [mut sum, mut pull] = std::mem::take(&mut self.sums);
        for s in [&mut sum, &mut pull] {
            s.clear();
            s.resize(padded, 0.0);
        }
        pass(self, &mut values, [&mut sum, &mut pull]);
        self.sums = [sum, pull];
        self.values = values;
    }

    /// The stencils of `points`; from then on only the patches they read get their bicubic.
    pub fn stencils(&mut self, points: &[Vec2]) -> Vec<Stencil> {
        let h = self.spacing;
        let Layout { origin, nx, ny } = self.layout;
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
        let mut patches: Vec<u32> = stencils.iter().map(|s| s.base).collect();
        patches.sort_unstable();
        patches.dedup();
        let mut rows = vec![
            ReadColumns {
                first: u32::MAX,
                end: 0
            };
            ny
        ];
        for &base in &patches {
            let (y, x) = (base as usize / nx, base % nx as u32);
            for row in &mut rows[y..y + 4] {
                row.first = row.first.min(x);
                row.end = row.end.max(x + 4);
            }
        }
        for row in &mut rows {
            if row.first > row.end {
                *row = ReadColumns { first: 0, end: 0 };
            }
        }
        self.read_rows = rows;
        self.patches = patches;
        self.coeffs = vec![[0.0; 16]; nx * ny];
        stencils
    }

    /// The columns of row `gy` that sampling visits: `columns` within the row's read columns,
    /// or all of them before any stencil was made.
    fn read_columns(&self, gy: usize, columns: Range<usize>) -> Range<usize> {
        let rows = &self.read_rows;
        if rows.len() != self.layout.ny {
            return columns;
        }
        let ReadColumns { first, end } = rows[gy];
        columns.start.max(first as usize)..columns.end.min(end as usize)
    }

    /// Whether the disk of `radius` around `c` may hold a node that sampling visits (one in a
    /// row's read columns, see [`disk_rows`]): its bounding square against each row's. A crest
    /// or valley whose disk holds none adds nothing to any node a vertex reads.
    pub fn reaches_read_nodes(&self, c: Vec2, radius: f32) -> bool {
        let Layout { origin, nx, ny } = self.layout;
        let rows = &self.read_rows;
        if rows.len() != ny {
            return true;
        }
        let (q, r) = in_spacings(origin, self.spacing, c, radius);
        let columns = node_span(q.x - r, q.x + r, nx);
        node_span(q.y - r, q.y + r, ny).any(|gy| {
            let ReadColumns { first, end } = rows[gy];
            columns.start.max(first as usize) < columns.end.min(end as usize)
        })
    }

    /// Adds to `sum` and `pull`, at the nodes sampling visits within the disk of `radius` around
    /// `c`, what `lanes(xs, y, k)` gives for the LANES nodes of a row from node k at (xs, y) (+0
    /// for a node outside the disk); lanes past the row's span add +0 (a node no stencil reads
    /// inside a row's read columns is summed too: it costs nothing more).
    pub fn add_disk(
        &self,
        c: Vec2,
        radius: f32,
        [sum, pull]: [&mut [f32]; 2],
        mut lanes: impl FnMut(Vec4, f32, usize) -> (Vec4, Vec4),
    ) {
        let (h, origin, nx) = (self.spacing, self.layout.origin, self.layout.nx);
        let lane = Vec4::new(0.0, 1.0, 2.0, 3.0);
        disk_rows(self.layout, h, c, radius, |y, gy, columns| {
            let (row, columns) = (gy * nx, self.read_columns(gy, columns));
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

    /// Turns the node values into each read patch's bicubic in powers of (tx, ty), which
    /// [`Grid::value_by`] reads: a vertex then evaluates two Horner schemes instead of weighting
    /// sixteen nodes.
    pub fn fit(&mut self) {
        let (nx, values) = (self.layout.nx, &self.values);
        if self.coeffs.len() + LANES - 1 != values.len() {
            return;
        }
        for &base in &self.patches {
            let base = base as usize;
            // Lanes over the patch's rows, then (transposed) over its columns.
            let row = |j: usize| Vec4::from_slice(&values[base + j * nx..base + j * nx + 4]);
            let columns = |m: Mat4| [m.x_axis, m.y_axis, m.z_axis, m.w_axis];
            let nodes = Mat4::from_cols(row(0), row(1), row(2), row(3)).transpose();
            let [a, b, c, d] = catmull_rom_lanes(columns(nodes));
            let c = catmull_rom_lanes(columns(Mat4::from_cols(a, b, c, d).transpose()));
            let out = &mut self.coeffs[base];
            for (k, ck) in c.iter().enumerate() {
                ck.write_to_slice(&mut out[4 * k..4 * k + 4]);
            }
        }
    }

    /// m at a point through its stencil (made by [`Grid::stencils`]).
    #[inline]
    pub fn value_by(&self, s: &Stencil) -> f32 {
        let c = &self.coeffs[s.base as usize];
        let (x, y) = (s.tx, s.ty);
        let row = |k: usize| ((c[4 * k + 3] * x + c[4 * k + 2]) * x + c[4 * k + 1]) * x + c[4 * k];
        ((row(3) * y + row(2)) * y + row(1)) * y + row(0)
    }
}

/// Calls `f(y, gy, columns)` for the rows of the grid laid out as `layout` at spacing h that may
/// hold nodes closer than `radius` to `c`: the row's height, its index, and the columns within
/// the disk's chord, or outside by less than a thousandth of a spacing (far more than rounding
/// moves a node); rows whose own distance is already past the radius hold none.
fn disk_rows(
    Layout { origin, nx, ny }: Layout,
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

#[cfg(test)]
mod tests {
    use super::*;

    /// One cubic's coefficients (lane 0 of [`catmull_rom_lanes`]).
    fn catmull_rom_coefficients(p: [f32; 4]) -> [f32; 4] {
        catmull_rom_lanes(p.map(Vec4::splat)).map(|c| c.x)
    }

    /// Catmull-Rom weights for the four nodes around a point at fraction t of its patch.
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
    fn patch_coefficients_are_the_catmull_rom_weights() {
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
