//! Where the default cape goes on an avatar: its size and its anchor on the shoulders, from a
//! humanoid skeleton's neck and upper-arm joints where the avatar has one, else measured from
//! horizontal slices of the mesh (docs/model.md §16).

mod joints;

pub use joints::Joint;

use super::mesh::FAR;
use super::CLEARANCE;
use crate::Template;
use glam::Vec3;
use joints::Humanoid;
use std::fmt;
use std::sync::OnceLock;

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

/// The mannequin's upper-arm joints (where its upper arms' capsules start), its left (+x: the
/// avatar faces +z, so its own left is +x, as in glTF) first.
pub(crate) const MANNEQUIN_UPPER_ARMS: [Vec3; 2] =
    [Vec3::new(0.225, 1.37, 0.0), Vec3::new(-0.225, 1.37, 0.0)];
/// The mannequin's neck joint: the bottom of its neck capsule's axis.
pub(crate) const MANNEQUIN_NECK: Vec3 = Vec3::new(0.0, 1.44, 0.0);

/// Vertices of the default cape whose distances to the body the skeleton's fit checks: about
/// 1.7 cm apart, so a cape of any resolution (the same surface, more finely meshed) lies within
/// a centimetre of them.
const CHECK_VERTICES: usize = 4000;
/// A joint farther outside the mesh than this is no joint of this mesh (metres).
const JOINT_OUTSIDE: f32 = 0.02;
/// The shoulders' heights may differ by at most this many shoulder widths.
const LEVEL: f32 = 0.25;
/// The neck joint lies between this many shoulder widths below and above the shoulders' line
/// (the mannequin's: 0.16 above; rigs put it from level with the upper arms to a third of the
/// width above).
const NECK_BELOW: f32 = 0.25;
const NECK_ABOVE: f32 = 0.8;
/// When the top of the spine stands in for a missing neck joint, it lies up to a width below
/// the shoulders' line and at most a quarter of it above.
const CHEST_BELOW: f32 = 1.0;
const CHEST_ABOVE: f32 = 0.25;
/// The upper-arm joints' distance apart over the mesh's width at their height: inside the body
/// it is at most 1; arms held out (a T-pose) still give a half; a third or less is no pair of
/// shoulders.
const WIDTH_RATIO: std::ops::RangeInclusive<f32> = 0.35..=1.0;
/// How many times the cape is moved back before the fit gives up on the skeleton.
const MOVES_BACK: usize = 16;

/// Where an avatar's [`CapeFit`] came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FitSource {
    /// The skeleton's neck and upper-arm joints.
    Skeleton,
    /// Horizontal slices of the mesh ([`MeshBody::shoulder_fit`](crate::body::MeshBody::shoulder_fit)).
    Mesh,
}

/// Why a skeleton's joints were not used for the fit (the mesh's shape was used instead).
#[derive(Clone, Debug, PartialEq)]
pub enum SkeletonProblem {
    /// The avatar has no joints (it is not skinned).
    NoJoints,
    /// Neither a neck joint nor the top of a spine among the joints.
    NoNeck {
        /// How many joints there are.
        joints: usize,
    },
    /// No upper-arm (nor clavicle) joint on one side.
    NoShoulder {
        /// `"left"` or `"right"`.
        side: &'static str,
        /// How many joints there are.
        joints: usize,
    },
    /// The left shoulder is not on the avatar's left of the neck (+x), or the right not on its
    /// right: a mirrored skeleton, or one facing away.
    NotBesideNeck {
        /// The shoulder joint's name.
        name: String,
    },
    /// One shoulder is much higher than the other.
    NotLevel {
        /// Their difference in height (metres).
        difference: f32,
        /// Their distance apart (metres).
        width: f32,
    },
    /// The neck joint is far above or below the shoulders' line.
    NeckAway {
        /// The neck joint's (or the top of the spine's) name.
        name: String,
        /// Its height above the shoulders' line (metres; negative below).
        above: f32,
        /// The shoulders' distance apart (metres).
        width: f32,
    },
    /// A joint lies outside the mesh: a skeleton of another size or place.
    OutsideBody {
        /// The joint's name.
        name: String,
        /// Its distance outside the mesh (metres).
        distance: f32,
    },
    /// The shoulders' distance apart is far from the mesh's width at their height.
    WidthOffMesh {
        /// The upper-arm joints' distance apart (metres).
        bones: f32,
        /// The mesh's width at their height (metres).
        mesh: f32,
    },
    /// Moved back from the neck, the cape still had a vertex inside the body.
    CapeInside {
        /// How far inside its deepest vertex still was (metres).
        depth: f32,
    },
}

impl fmt::Display for SkeletonProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let cm = |m: f32| m * 100.0;
        match self {
            SkeletonProblem::NoJoints => write!(f, "the avatar has no skeleton"),
            SkeletonProblem::NoNeck { joints } => {
                write!(
                    f,
                    "none of the skeleton's {joints} joints is a neck or a spine"
                )
            }
            SkeletonProblem::NoShoulder { side, joints } => write!(
                f,
                "none of the skeleton's {joints} joints is a {side} upper arm or shoulder"
            ),
            SkeletonProblem::NotBesideNeck { name } => write!(
                f,
                "the joint {name} is on the wrong side of the neck (a mirrored skeleton, or an \
                 avatar not facing +z)"
            ),
            SkeletonProblem::NotLevel { difference, width } => write!(
                f,
                "the shoulders differ in height by {:.1} cm over {:.1} cm apart",
                cm(*difference),
                cm(*width)
            ),
            SkeletonProblem::NeckAway { name, above, width } => write!(
                f,
                "the joint {name} is {:.1} cm {} the shoulders, which are {:.1} cm apart",
                cm(above.abs()),
                if *above < 0.0 { "below" } else { "above" },
                cm(*width)
            ),
            // Distances are read up to FAR: beyond, a joint is just far away.
            SkeletonProblem::OutsideBody { name, distance } if *distance >= FAR => write!(
                f,
                "the joint {name} is more than {:.0} cm outside the mesh",
                cm(FAR)
            ),
            SkeletonProblem::OutsideBody { name, distance } => write!(
                f,
                "the joint {name} is {:.1} cm outside the mesh",
                cm(*distance)
            ),
            SkeletonProblem::WidthOffMesh { bones, mesh } => write!(
                f,
                "the shoulder joints are {:.1} cm apart but the mesh is {:.1} cm wide there",
                cm(*bones),
                cm(*mesh)
            ),
            SkeletonProblem::CapeInside { depth } => write!(
                f,
                "placed from the bones, the cape stays {:.1} cm inside the body",
                cm(*depth)
            ),
        }
    }
}

impl std::error::Error for SkeletonProblem {}

/// The joints a skeleton's fit was made from.
#[derive(Clone, Debug, PartialEq)]
pub struct FitBones {
    /// The neck joint's name (or the top of the spine's, standing in).
    pub neck: String,
    /// The left and right shoulder joints' names (upper arms, or clavicles standing in).
    pub shoulders: [String; 2],
    /// Where the shoulder joints are.
    pub shoulder_points: [Vec3; 2],
    /// How far the cape was moved back from the neck to be outside the body (metres).
    pub moved_back: f32,
}

/// An avatar's fit and where it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct AvatarFit {
    /// Where the default cape goes.
    pub fit: CapeFit,
    /// The skeleton, or the mesh's shape.
    pub from: FitSource,
    /// From the skeleton: the joints used.
    pub bones: Option<FitBones>,
    /// From the mesh: why the skeleton was not used.
    pub problem: Option<SkeletonProblem>,
}

/// The default cape's vertices the skeleton's fit keeps outside the body.
fn check_vertices() -> &'static [Vec3] {
    static VERTICES: OnceLock<Vec<Vec3>> = OnceLock::new();
    VERTICES.get_or_init(|| Template::default_cape(CHECK_VERTICES).positions().to_vec())
}

/// The mesh's extent in x at height `y` within `reach` of `centre_x` (the cut's points of every
/// triangle), if the plane meets it there.
fn slice_extent(tris: &[[Vec3; 3]], y: f32, centre_x: f32, reach: f32) -> Option<(f32, f32)> {
    let mut extent: Option<(f32, f32)> = None;
    for t in tris {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            if (a.y - y) * (b.y - y) <= 0.0 && a.y != b.y {
                let x = a.x + (b.x - a.x) * ((y - a.y) / (b.y - a.y));
                if (x - centre_x).abs() <= reach {
                    extent = Some(extent.map_or((x, x), |(lo, hi)| (lo.min(x), hi.max(x))));
                }
            }
        }
    }
    extent
}

/// The avatar's fit from its skeleton's joints where they make a plausible pair of shoulders and
/// a neck, else `mesh_fit` with the reason. `distance` is the body's signed distance.
///
/// - the *shoulder points* are the left and right upper-arm joints (a clavicle's joint, near the
///   neck, stands in only where a side has no upper arm); the *neck point* is the neck joint
///   (the top of the spine standing in where there is none);
/// - *scale*: the shoulder points' distance apart over the mannequin's (0.45 m);
/// - the mannequin's upper-arm joints go to the shoulder points in height and the neck to the
///   neck point in x: the cape's neckline lies the mannequin's 9 cm (scaled) above the
///   shoulders' line, centred on the neck;
/// - in depth the mannequin's neck-to-back 10.8 cm (scaled) is put behind the neck point, then
///   the cape is moved back (−z) until every vertex of a 4000-vertex default cape is at least
///   the clearance outside the body.
///
/// Refused (the mesh's fit used): a shoulder not on its side of the neck (left is +x), the
/// shoulders not level (within a quarter of their width), the neck far from their height, a joint
/// more than 2 cm outside the mesh, the shoulders' distance apart outside 0.35–1 times the mesh's
/// width at their height, or a cape still inside the body after 16 moves back.
pub(crate) fn skeleton_fit(
    joints: &[Joint],
    tris: &[[Vec3; 3]],
    min: Vec3,
    max: Vec3,
    distance: impl Fn(Vec3) -> f32,
    mesh_fit: CapeFit,
) -> AvatarFit {
    match bones_fit(joints, tris, min, max, distance) {
        Ok((fit, bones)) => AvatarFit {
            fit,
            from: FitSource::Skeleton,
            bones: Some(bones),
            problem: None,
        },
        Err(problem) => AvatarFit {
            fit: mesh_fit,
            from: FitSource::Mesh,
            bones: None,
            problem: Some(problem),
        },
    }
}

fn bones_fit(
    joints: &[Joint],
    tris: &[[Vec3; 3]],
    min: Vec3,
    max: Vec3,
    distance: impl Fn(Vec3) -> f32,
) -> Result<(CapeFit, FitBones), SkeletonProblem> {
    if joints.is_empty() {
        return Err(SkeletonProblem::NoJoints);
    }
    let humanoid = Humanoid::find(joints);
    let count = joints.len();
    let (neck, neck_range) = match (humanoid.neck, humanoid.chest) {
        (Some(neck), _) => (neck, -NECK_BELOW..=NECK_ABOVE),
        (None, Some(chest)) => (chest, -CHEST_BELOW..=CHEST_ABOVE),
        (None, None) => return Err(SkeletonProblem::NoNeck { joints: count }),
    };
    let mut shoulders = [neck; 2];
    for (k, side) in ["left", "right"].into_iter().enumerate() {
        shoulders[k] = humanoid.upper_arms[k].or(humanoid.shoulders[k]).ok_or(
            SkeletonProblem::NoShoulder {
                side,
                joints: count,
            },
        )?;
    }
    let [left, right] = shoulders.map(|j| j.position);
    for (j, beside) in [
        (shoulders[0], left.x > neck.position.x),
        (shoulders[1], right.x < neck.position.x),
    ] {
        if !beside {
            return Err(SkeletonProblem::NotBesideNeck {
                name: j.name.clone(),
            });
        }
    }
    let width = left.x - right.x;
    let difference = (left.y - right.y).abs();
    if difference > LEVEL * width {
        return Err(SkeletonProblem::NotLevel { difference, width });
    }
    let line = 0.5 * (left.y + right.y);
    let above = neck.position.y - line;
    if !neck_range.contains(&(above / width)) {
        return Err(SkeletonProblem::NeckAway {
            name: neck.name.clone(),
            above,
            width,
        });
    }
    for j in [neck, shoulders[0], shoulders[1]] {
        let d = distance(j.position);
        if d > JOINT_OUTSIDE {
            return Err(SkeletonProblem::OutsideBody {
                name: j.name.clone(),
                distance: d,
            });
        }
    }
    let reach = 0.2 * (max.y - min.y);
    let mesh_width =
        slice_extent(tris, line, neck.position.x, reach).map_or(0.0, |(lo, hi)| hi - lo);
    if !WIDTH_RATIO.contains(&(width / mesh_width)) {
        return Err(SkeletonProblem::WidthOffMesh {
            bones: width,
            mesh: mesh_width,
        });
    }
    let mannequin_width = MANNEQUIN_UPPER_ARMS[0].x - MANNEQUIN_UPPER_ARMS[1].x;
    let scale = width / mannequin_width;
    let start = Vec3::new(
        neck.position.x - scale * MANNEQUIN_NECK.x,
        line - scale * MANNEQUIN_UPPER_ARMS[0].y,
        neck.position.z - scale * MANNEQUIN_NECK.z,
    );
    let mut fit = CapeFit {
        scale,
        translation: start,
    };
    let vertices = check_vertices();
    let mut moves = 0;
    loop {
        let closest = vertices
            .iter()
            .map(|&p| distance(fit.apply(p)))
            .fold(f32::INFINITY, f32::min);
        if closest >= CLEARANCE {
            break;
        }
        if moves == MOVES_BACK {
            return Err(SkeletonProblem::CapeInside { depth: -closest });
        }
        // The distance is 1-Lipschitz: a move by the shortfall (and a millimetre) is the least
        // that can clear the deepest vertex, and moving back from the back clears it at about
        // that rate.
        fit.translation.z -= CLEARANCE - closest + 0.001;
        moves += 1;
    }
    Ok((
        fit,
        FitBones {
            neck: neck.name.clone(),
            shoulders: shoulders.map(|j| j.name.clone()),
            shoulder_points: [left, right],
            moved_back: start.z - fit.translation.z,
        },
    ))
}

/// The index of the joint among `joints` that a humanoid rig names its chest (an upper chest
/// before a chest before a spine joint, docs/model.md §16), if any.
pub fn chest_joint(joints: &[Joint]) -> Option<usize> {
    let chest = joints::Humanoid::find(joints).chest?;
    joints.iter().position(|j| std::ptr::eq(j, chest))
}
