//! Plane geometry the model's modules share: the material-space [`Rect`] (a pattern's bounding
//! box, a grid's extent) and small polygon and segment helpers.

use glam::{DVec2, Vec2};

/// An axis-aligned rectangle in material space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    /// Lower-left corner.
    pub min: Vec2,
    /// Upper-right corner.
    pub max: Vec2,
}

impl Rect {
    /// The rectangle grown by `margin` on every side.
    pub fn grown(&self, margin: f32) -> Rect {
        Rect {
            min: self.min - Vec2::splat(margin),
            max: self.max + Vec2::splat(margin),
        }
    }

    /// Width times height.
    pub fn area(&self) -> f32 {
        let s = self.max - self.min;
        s.x * s.y
    }

    /// Distance from `p` to the rectangle (0 inside).
    pub fn distance(&self, p: Vec2) -> f32 {
        (p - p.clamp(self.min, self.max)).length()
    }

    /// Corners counter-clockwise from the lower left.
    pub fn corners(&self) -> [Vec2; 4] {
        [
            self.min,
            Vec2::new(self.max.x, self.min.y),
            self.max,
            Vec2::new(self.min.x, self.max.y),
        ]
    }

    /// Where the ray s + τ·d leaves the rectangle (s inside it).
    pub(crate) fn ray_exit(&self, s: Vec2, d: Vec2) -> f32 {
        let mut tau = f32::INFINITY;
        if d.x > 0.0 {
            tau = tau.min((self.max.x - s.x) / d.x);
        } else if d.x < 0.0 {
            tau = tau.min((self.min.x - s.x) / d.x);
        }
        if d.y > 0.0 {
            tau = tau.min((self.max.y - s.y) / d.y);
        } else if d.y < 0.0 {
            tau = tau.min((self.min.y - s.y) / d.y);
        }
        tau
    }

    /// The part of segment ab inside the rectangle (Liang-Barsky).
    pub(crate) fn clip_segment(&self, a: Vec2, b: Vec2) -> Option<(Vec2, Vec2)> {
        let d = b - a;
        let (mut t0, mut t1) = (0.0f32, 1.0f32);
        for (p, q) in [
            (-d.x, a.x - self.min.x),
            (d.x, self.max.x - a.x),
            (-d.y, a.y - self.min.y),
            (d.y, self.max.y - a.y),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let t = q / p;
                if p < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
            }
        }
        (t0 < t1).then(|| (a + d * t0, a + d * t1))
    }
}

/// The corners of a polygon's bounding box (an empty box, min above max, for no vertex).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BoundingBox {
    /// The least x and y.
    pub lo: DVec2,
    /// The greatest x and y.
    pub hi: DVec2,
}

impl BoundingBox {
    /// The box of no point: min above max.
    pub const EMPTY: BoundingBox = BoundingBox {
        lo: DVec2::INFINITY,
        hi: DVec2::NEG_INFINITY,
    };

    /// The bounding box of `poly`.
    pub fn of(poly: &[DVec2]) -> BoundingBox {
        poly.iter().fold(BoundingBox::EMPTY, |b, &q| b.with(q))
    }

    /// The box grown to hold `q`.
    #[inline]
    pub fn with(self, q: DVec2) -> BoundingBox {
        BoundingBox {
            lo: self.lo.min(q),
            hi: self.hi.max(q),
        }
    }
}

/// Twice the signed area of a polygon.
pub(crate) fn twice_area(poly: &[DVec2]) -> f64 {
    let n = poly.len();
    (0..n).map(|k| poly[k].perp_dot(poly[(k + 1) % n])).sum()
}

/// True when the convex counter-clockwise polygon holds `p`, within `tol`.
pub(crate) fn polygon_holds(poly: &[DVec2], p: DVec2, tol: f64) -> bool {
    let n = poly.len();
    if n < 3 {
        return false;
    }
    (0..n).all(|k| {
        let a = poly[k];
        let b = poly[(k + 1) % n];
        let e = b - a;
        let len = e.length();
        len == 0.0 || e.perp_dot(p - a) / len >= -tol
    })
}
