//! Where the default cape goes on an avatar: its size and its anchor on the shoulders, measured
//! from horizontal slices of the mesh (docs/model.md §16).

use glam::Vec3;

/// The default cape's placement on an avatar: rest positions X become `scale · X + translation`
/// ([`crate::Template::fitted`]). The identity on the mannequin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CapeFit {
    /// Uniform scale: the avatar's height over the mannequin's.
    pub scale: f32,
    /// Translation after the scale (metres).
    pub translation: Vec3,
}

impl CapeFit {
    /// The mannequin's placement: no change.
    pub const IDENTITY: CapeFit = CapeFit {
        scale: 1.0,
        translation: Vec3::ZERO,
    };

    /// Where rest position `p` goes.
    pub fn apply(&self, p: Vec3) -> Vec3 {
        p * self.scale + self.translation
    }
}

/// The mannequin's height, from the soles of its feet (y = 0) to the top of its head.
pub(crate) const MANNEQUIN_HEIGHT: f32 = 1.73;
/// The mannequin's anchor: the middle of its shoulder line (the top of its shoulders capsule,
/// 1.39 + 0.07 m) at the height of the neckline, at the rearmost point of its upper back (its
/// chest capsule 15 cm below the shoulder line: −√(0.115² − 0.04²) m).
pub(crate) const MANNEQUIN_ANCHOR: Vec3 = Vec3::new(0.0, 1.46, -0.107_83);

/// Slices between 70 % and 95 % of the height.
const SLICES: usize = 101;
const SLICE_LOW: f32 = 0.70;
const SLICE_HIGH: f32 = 0.95;
/// The neck is the narrowest slice between 78 % and 92 % of the height.
const NECK_LOW: f32 = 0.78;
const NECK_HIGH: f32 = 0.92;
/// The shoulder line is where, below the neck, the slice first grows to this many neck widths.
const SHOULDER_WIDTHS: f32 = 2.5;
/// The back is read this far below the shoulder line (metres on the mannequin, scaled).
const BACK_DEPTH: f32 = 0.15;

/// The avatar's [`CapeFit`] from its triangles and bounding box.
///
/// - *scale*: the avatar's height (its box in y) over the mannequin's 1.73 m;
/// - each slice y = const between 70 % and 95 % of the height is cut with every triangle, and
///   its width is taken over the cut's points within 20 % of the height of the box's middle x
///   (so hands held out do not count);
/// - the *neck* is the narrowest slice between 78 % and 92 % of the height, the *centre x* the
///   middle of that slice;
/// - the *shoulder line* is where, going down from the neck, the width first reaches 2.5 neck
///   widths (interpolated between slices), and the cape's neckline is put there;
/// - the *back* is the rearmost z (least z: the avatar faces +z) of the cuts within one neck
///   width of the centre x, from the shoulder line to 15 cm (scaled) below it.
///
/// The mannequin's anchor (the same measures taken on its capsules) goes to the avatar's
/// (centre x, shoulder line, back). Where a measure finds nothing (no slice is narrower at the
/// neck, or the width never reaches the shoulders'), the mannequin's proportions of the box are
/// used instead.
pub(crate) fn shoulder_fit(tris: &[[Vec3; 3]], min: Vec3, max: Vec3) -> CapeFit {
    let height = max.y - min.y;
    let scale = height / MANNEQUIN_HEIGHT;
    let y_at = |k: usize| {
        min.y + height * (SLICE_LOW + (SLICE_HIGH - SLICE_LOW) * k as f32 / (SLICES - 1) as f32)
    };
    let step = height * (SLICE_HIGH - SLICE_LOW) / (SLICES - 1) as f32;
    let middle_x = 0.5 * (min.x + max.x);
    let reach = 0.2 * height;
    // The cut's points (x, z) per slice.
    let mut cuts: Vec<Vec<(f32, f32)>> = vec![Vec::new(); SLICES];
    for t in tris {
        let lo = t[0].y.min(t[1].y).min(t[2].y);
        let hi = t[0].y.max(t[1].y).max(t[2].y);
        let first = ((lo - y_at(0)) / step).ceil().max(0.0) as usize;
        let last = ((hi - y_at(0)) / step).floor();
        if last < 0.0 {
            continue;
        }
        let last = (last as usize).min(SLICES - 1);
        for (k, cut) in cuts.iter_mut().enumerate().take(last + 1).skip(first) {
            let y = y_at(k);
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                if (a.y - y) * (b.y - y) <= 0.0 && a.y != b.y {
                    let p = a + (b - a) * ((y - a.y) / (b.y - a.y));
                    if (p.x - middle_x).abs() <= reach {
                        cut.push((p.x, p.z));
                    }
                }
            }
        }
    }
    let extent = |k: usize| {
        cuts[k]
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &(x, _)| {
                (lo.min(x), hi.max(x))
            })
    };
    let width = |k: usize| {
        let (lo, hi) = extent(k);
        if hi >= lo {
            hi - lo
        } else {
            0.0
        }
    };
    let fraction = |k: usize| (y_at(k) - min.y) / height;
    let neck = (0..SLICES)
        .filter(|&k| (NECK_LOW..=NECK_HIGH).contains(&fraction(k)) && width(k) > 0.0)
        .min_by(|&a, &b| width(a).total_cmp(&width(b)));
    let proportional = Vec3::new(
        middle_x,
        min.y + height * MANNEQUIN_ANCHOR.y / MANNEQUIN_HEIGHT,
        min.z,
    );
    let Some(neck) = neck else {
        return anchored(scale, proportional);
    };
    let neck_width = width(neck);
    let (lo, hi) = extent(neck);
    let centre_x = 0.5 * (lo + hi);
    let wide = SHOULDER_WIDTHS * neck_width;
    let shoulder_y = (0..neck).rev().find(|&k| width(k) >= wide).map(|k| {
        // Between slice k (wide enough) and k + 1 (not yet), where the width crosses `wide`.
        let (w0, w1) = (width(k), width(k + 1));
        y_at(k) + step * ((w0 - wide) / (w0 - w1)).clamp(0.0, 1.0)
    });
    let Some(shoulder_y) = shoulder_y else {
        return anchored(scale, Vec3::new(centre_x, proportional.y, min.z));
    };
    let back = (0..SLICES)
        .filter(|&k| (shoulder_y - BACK_DEPTH * scale..=shoulder_y).contains(&y_at(k)))
        .flat_map(|k| cuts[k].iter())
        .filter(|&&(x, _)| (x - centre_x).abs() <= neck_width)
        .map(|&(_, z)| z)
        .fold(f32::INFINITY, f32::min);
    let back = if back.is_finite() { back } else { min.z };
    anchored(scale, Vec3::new(centre_x, shoulder_y, back))
}

/// The fit that scales the cape by `scale` and takes the mannequin's anchor to `anchor`.
fn anchored(scale: f32, anchor: Vec3) -> CapeFit {
    CapeFit {
        scale,
        translation: anchor - MANNEQUIN_ANCHOR * scale,
    }
}
