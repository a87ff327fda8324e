//! Humanoid joints recognised by name across the common rigs (docs/model.md §16): Mixamo
//! (`mixamorig:LeftArm`), Blender's Rigify and metarig (`upper_arm.L`, `DEF-shoulder.L`), Unreal's
//! mannequin (`upperarm_l`, `clavicle_l`, `neck_01`, `spine_03`), VRM and Unity humanoids
//! (`LeftUpperArm`, `J_Bip_L_Shoulder`, `J_Bip_C_Neck`, `UpperChest`) and 3ds Max's Biped
//! (`Bip01 L Clavicle`).
//!
//! A name is cut into lower-case words (at a namespace's `:` or `|`, at anything not a letter or
//! digit, between a lower-case and an upper-case letter, and between letters and digits); the
//! rig's prefixes, a side word and chain numbers are set aside, and what is left must be exactly
//! one role's words. So `mixamorig:LeftForeArm` (words `fore arm`) is no upper arm, and Rigify's
//! `upper_arm_ik.L` or Unreal's `upperarm_twist_01_l` (an extra word) are no joints of the
//! fit: they are helpers that need not lie where the arm starts.

use glam::Vec3;

/// What a joint is to the fit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Role {
    /// The neck's base (the lowest neck joint).
    Neck,
    /// A clavicle: from near the neck out to the upper arm.
    Shoulder,
    /// Where the arm starts: the shoulder's ball joint.
    UpperArm,
    /// The spine's upper end: an upper chest, a chest, or the highest spine joint.
    Chest,
}

/// Which side a joint is on (the avatar's own left and right).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Side {
    Left,
    Right,
    Middle,
}

/// Words of rig prefixes and markers that say nothing of the role: Mixamo's namespace when
/// written without a colon, Rigify's deform and original bones, VRM's `J_Bip_` and its centre `C`,
/// Character Creator's `CC_Base_`, Biped's `Bip`, and generic ones.
const PREFIX_WORDS: &[&str] = &[
    "mixamorig",
    "def",
    "org",
    "j",
    "bip",
    "c",
    "cc",
    "base",
    "jnt",
    "joint",
    "bone",
];

/// One recognised joint: its role, side and chain number (0 when the name has none).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Recognised {
    pub role: Role,
    pub side: Side,
    pub number: u32,
    /// Chest only: 2 for an upper chest, 1 for a chest, 0 for a spine joint.
    pub chest_rank: u8,
}

/// The lower-case words of a joint's name (see the module's documentation).
pub(crate) fn words(name: &str) -> Vec<String> {
    let name = name.rsplit([':', '|']).next().unwrap_or(name);
    let mut out = Vec::new();
    let mut word = String::new();
    let mut previous: Option<char> = None;
    for c in name.chars() {
        if !c.is_alphanumeric() {
            if !word.is_empty() {
                out.push(std::mem::take(&mut word));
            }
            previous = None;
            continue;
        }
        if let Some(p) = previous {
            let case_turn = p.is_lowercase() && c.is_uppercase();
            let digit_turn = p.is_ascii_digit() != c.is_ascii_digit();
            if (case_turn || digit_turn) && !word.is_empty() {
                out.push(std::mem::take(&mut word));
            }
        }
        word.extend(c.to_lowercase());
        previous = Some(c);
    }
    if !word.is_empty() {
        out.push(word);
    }
    out
}

/// The role a joint's name gives it, if any.
pub(crate) fn recognise(name: &str) -> Option<Recognised> {
    let mut side = Side::Middle;
    let mut number = 0;
    let mut rest: Vec<String> = Vec::new();
    for w in words(name) {
        match w.as_str() {
            "l" | "left" if side == Side::Middle => side = Side::Left,
            "r" | "right" if side == Side::Middle => side = Side::Right,
            _ if w.chars().all(|c| c.is_ascii_digit()) => {
                // Biped's `Bip01` numbers the character, not the chain: only the first number
                // after a role word counts.
                if !rest.is_empty() && number == 0 {
                    number = w.parse().unwrap_or(u32::MAX);
                }
            }
            _ if rest.is_empty() && PREFIX_WORDS.contains(&w.as_str()) => {}
            _ => rest.push(w),
        }
    }
    let rest: Vec<&str> = rest.iter().map(String::as_str).collect();
    let (role, chest_rank) = match rest.as_slice() {
        ["neck"] => (Role::Neck, 0),
        ["shoulder"] | ["clavicle"] | ["collar"] | ["collarbone"] | ["collar", "bone"] => {
            (Role::Shoulder, 0)
        }
        ["upper", "arm"] | ["upperarm"] | ["arm"] => (Role::UpperArm, 0),
        ["upper", "chest"] | ["upperchest"] => (Role::Chest, 2),
        ["chest"] => (Role::Chest, 1),
        ["spine"] => (Role::Chest, 0),
        _ => return None,
    };
    let sided = matches!(role, Role::Shoulder | Role::UpperArm);
    if sided == (side == Side::Middle) {
        return None;
    }
    Some(Recognised {
        role,
        side,
        number,
        chest_rank,
    })
}

/// A joint of the avatar's skeleton: its name in the file and its position at bind pose, in the
/// avatar's space (metres, y up, facing +z).
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The joint's name in the file.
    pub name: String,
    /// Where the joint is at bind pose.
    pub position: Vec3,
}

/// The joints the fit reads, each the best of its role and side: the lowest-numbered neck,
/// clavicle and upper arm (the first of a chain), the highest of the spine (an upper chest before
/// a chest before a spine joint). On equal terms the first in the list wins (Rigify's `DEF-`,
/// `ORG-` and control bones of one name lie together).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Humanoid<'a> {
    pub neck: Option<&'a Joint>,
    pub chest: Option<&'a Joint>,
    pub shoulders: [Option<&'a Joint>; 2],
    pub upper_arms: [Option<&'a Joint>; 2],
}

impl<'a> Humanoid<'a> {
    /// The humanoid joints among `joints`.
    pub fn find(joints: &'a [Joint]) -> Humanoid<'a> {
        type Slot<'a> = Option<(&'a Joint, Recognised)>;
        let mut neck: Slot = None;
        let mut chest: Slot = None;
        let mut shoulders: [Slot; 2] = [None, None];
        let mut upper_arms: [Slot; 2] = [None, None];
        let first_of_chain = |slot: &mut Slot<'a>, j: &'a Joint, r: Recognised| {
            if slot.is_none_or(|(_, best)| r.number < best.number) {
                *slot = Some((j, r));
            }
        };
        for j in joints {
            let Some(r) = recognise(&j.name) else {
                continue;
            };
            let side = usize::from(r.side == Side::Right);
            match r.role {
                Role::Neck => first_of_chain(&mut neck, j, r),
                Role::Shoulder => first_of_chain(&mut shoulders[side], j, r),
                Role::UpperArm => first_of_chain(&mut upper_arms[side], j, r),
                Role::Chest => {
                    let key = |r: &Recognised| (r.chest_rank, r.number);
                    if chest.is_none_or(|(_, best)| key(&r) > key(&best)) {
                        chest = Some((j, r));
                    }
                }
            }
        }
        let joint = |slot: Slot<'a>| slot.map(|(j, _)| j);
        Humanoid {
            neck: joint(neck),
            chest: joint(chest),
            shoulders: shoulders.map(joint),
            upper_arms: upper_arms.map(joint),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn role(name: &str) -> Option<(Role, Side)> {
        recognise(name).map(|r| (r.role, r.side))
    }

    #[test]
    fn the_common_rigs_name_their_neck_shoulders_and_upper_arms() {
        use Role::*;
        use Side::*;
        let cases = [
            // Mixamo.
            ("mixamorig:Neck", Some((Neck, Middle))),
            ("mixamorig:LeftShoulder", Some((Shoulder, Left))),
            ("mixamorig:RightArm", Some((UpperArm, Right))),
            ("mixamorig:LeftForeArm", None),
            ("mixamorig:Spine2", Some((Chest, Middle))),
            ("mixamorig_LeftArm", Some((UpperArm, Left))),
            // Rigify and the metarig.
            ("neck", Some((Neck, Middle))),
            ("shoulder.L", Some((Shoulder, Left))),
            ("DEF-upper_arm.R", Some((UpperArm, Right))),
            ("ORG-upper_arm.L", Some((UpperArm, Left))),
            ("upper_arm_ik.L", None),
            ("upper_arm_fk.L", None),
            ("MCH-upper_arm_parent.L", None),
            // Unreal's mannequin.
            ("neck_01", Some((Neck, Middle))),
            ("clavicle_l", Some((Shoulder, Left))),
            ("upperarm_r", Some((UpperArm, Right))),
            ("upperarm_twist_01_l", None),
            ("spine_03", Some((Chest, Middle))),
            // VRM and Unity humanoids.
            ("Neck", Some((Neck, Middle))),
            ("LeftShoulder", Some((Shoulder, Left))),
            ("RightUpperArm", Some((UpperArm, Right))),
            ("UpperChest", Some((Chest, Middle))),
            ("J_Bip_C_Neck", Some((Neck, Middle))),
            ("J_Bip_L_Shoulder", Some((Shoulder, Left))),
            ("J_Bip_R_UpperArm", Some((UpperArm, Right))),
            ("J_Bip_L_LowerArm", None),
            // 3ds Max's Biped, capitals.
            ("Bip01 L Clavicle", Some((Shoulder, Left))),
            ("Bip01 R UpperArm", Some((UpperArm, Right))),
            ("NECK", Some((Neck, Middle))),
            // A side is needed where there are two, and wrong where there is one.
            ("Shoulder", None),
            ("LeftNeck", None),
            ("Head", None),
            ("Hips", None),
        ];
        for (name, expected) in cases {
            assert_eq!(role(name), expected, "{name}: words {:?}", words(name));
        }
    }

    #[test]
    fn the_first_of_a_chain_and_the_top_of_the_spine_are_chosen() {
        let j = |name: &str, y: f32| Joint {
            name: name.into(),
            position: Vec3::new(0.0, y, 0.0),
        };
        let joints = [
            j("spine_01", 1.0),
            j("neck_02", 1.55),
            j("spine_03", 1.3),
            j("neck_01", 1.5),
            j("spine_02", 1.2),
            j("DEF-upper_arm.L", 1.4),
            j("DEF-upper_arm.L.001", 1.3),
        ];
        let h = Humanoid::find(&joints);
        assert_eq!(h.neck.unwrap().name, "neck_01");
        assert_eq!(h.chest.unwrap().name, "spine_03");
        assert_eq!(h.upper_arms[0].unwrap().name, "DEF-upper_arm.L");
        assert_eq!(h.upper_arms[1], None);
        let mixamo = [
            j("mixamorig:Spine", 1.0),
            j("mixamorig:Spine2", 1.3),
            j("mixamorig:Spine1", 1.2),
        ];
        assert_eq!(
            Humanoid::find(&mixamo).chest.unwrap().name,
            "mixamorig:Spine2"
        );
        let vrm = [j("Chest", 1.2), j("UpperChest", 1.3), j("Spine", 1.0)];
        assert_eq!(Humanoid::find(&vrm).chest.unwrap().name, "UpperChest");
    }
}
