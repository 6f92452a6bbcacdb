//! The 46 blendshape names every part of the pipeline agrees on, and the
//! look-up that lets users and foreign rigs refer to them loosely.
//!
//! The set follows FACS action units with left/right splits
//! (docs/DESIGN.md, The 46 blendshapes).
//! Names are `AU<n>_<Description>[_L|_R]`; `_L` is the subject's left (+X).
//! They are stable: model files, tracks and user rigs refer to them.
//! Apple ARKit's 52 names map onto this set so ARKit-rigged heads and
//! Live Link Face captures can be driven too.

/// The canonical shape names, in the order of the weight vector.
pub const SHAPE_NAMES: [&str; 46] = [
    // brows (6)
    "AU1_InnerBrowRaiser_L",
    "AU1_InnerBrowRaiser_R",
    "AU2_OuterBrowRaiser_L",
    "AU2_OuterBrowRaiser_R",
    "AU4_BrowLowerer_L",
    "AU4_BrowLowerer_R",
    // eyes (8)
    "AU5_UpperLidRaiser_L",
    "AU5_UpperLidRaiser_R",
    "AU6_CheekRaiser_L",
    "AU6_CheekRaiser_R",
    "AU7_LidTightener_L",
    "AU7_LidTightener_R",
    "AU45_Blink_L",
    "AU45_Blink_R",
    // nose (3)
    "AU9_NoseWrinkler_L",
    "AU9_NoseWrinkler_R",
    "AU38_NostrilDilator",
    // lips (19)
    "AU10_UpperLipRaiser_L",
    "AU10_UpperLipRaiser_R",
    "AU12_LipCornerPuller_L",
    "AU12_LipCornerPuller_R",
    "AU14_Dimpler_L",
    "AU14_Dimpler_R",
    "AU15_LipCornerDepressor_L",
    "AU15_LipCornerDepressor_R",
    "AU16_LowerLipDepressor_L",
    "AU16_LowerLipDepressor_R",
    "AU17_ChinRaiser",
    "AU18_LipPucker",
    "AU20_LipStretcher_L",
    "AU20_LipStretcher_R",
    "AU22_LipFunneler",
    "AU23_LipTightener",
    "AU24_LipPressor",
    "AU25_LipsPart",
    "AU28_LipSuck",
    // jaw (5)
    "AU26_JawDrop",
    "AU27_MouthStretch",
    "AU29_JawThrust",
    "AU30_JawSideways_L",
    "AU30_JawSideways_R",
    // cheeks (2)
    "AU33_CheekBlow",
    "AU35_CheekSuck",
    // tongue and mouth (3)
    "AU19_TongueShow",
    "MouthLeft",
    "MouthRight",
];

/// Number of canonical shapes.
pub const SHAPE_COUNT: usize = SHAPE_NAMES.len();

/// ARKit blendshape name → canonical shape it drives (with a gain).
/// ARKit's `Left` is the subject's left, as here. Shapes with no
/// counterpart (e.g. `eyeLookInLeft`, which is gaze, not a blendshape here)
/// are absent.
pub const ARKIT_MAP: &[(&str, &str, f32)] = &[
    ("browInnerUp", "AU1_InnerBrowRaiser_L", 1.0),
    ("browInnerUp", "AU1_InnerBrowRaiser_R", 1.0),
    ("browOuterUpLeft", "AU2_OuterBrowRaiser_L", 1.0),
    ("browOuterUpRight", "AU2_OuterBrowRaiser_R", 1.0),
    ("browDownLeft", "AU4_BrowLowerer_L", 1.0),
    ("browDownRight", "AU4_BrowLowerer_R", 1.0),
    ("eyeWideLeft", "AU5_UpperLidRaiser_L", 1.0),
    ("eyeWideRight", "AU5_UpperLidRaiser_R", 1.0),
    ("cheekSquintLeft", "AU6_CheekRaiser_L", 1.0),
    ("cheekSquintRight", "AU6_CheekRaiser_R", 1.0),
    ("eyeSquintLeft", "AU7_LidTightener_L", 1.0),
    ("eyeSquintRight", "AU7_LidTightener_R", 1.0),
    ("eyeBlinkLeft", "AU45_Blink_L", 1.0),
    ("eyeBlinkRight", "AU45_Blink_R", 1.0),
    ("noseSneerLeft", "AU9_NoseWrinkler_L", 1.0),
    ("noseSneerRight", "AU9_NoseWrinkler_R", 1.0),
    ("mouthUpperUpLeft", "AU10_UpperLipRaiser_L", 1.0),
    ("mouthUpperUpRight", "AU10_UpperLipRaiser_R", 1.0),
    ("mouthSmileLeft", "AU12_LipCornerPuller_L", 1.0),
    ("mouthSmileRight", "AU12_LipCornerPuller_R", 1.0),
    ("mouthDimpleLeft", "AU14_Dimpler_L", 1.0),
    ("mouthDimpleRight", "AU14_Dimpler_R", 1.0),
    ("mouthFrownLeft", "AU15_LipCornerDepressor_L", 1.0),
    ("mouthFrownRight", "AU15_LipCornerDepressor_R", 1.0),
    ("mouthLowerDownLeft", "AU16_LowerLipDepressor_L", 1.0),
    ("mouthLowerDownRight", "AU16_LowerLipDepressor_R", 1.0),
    ("mouthShrugLower", "AU17_ChinRaiser", 1.0),
    ("mouthPucker", "AU18_LipPucker", 1.0),
    ("mouthStretchLeft", "AU20_LipStretcher_L", 1.0),
    ("mouthStretchRight", "AU20_LipStretcher_R", 1.0),
    ("mouthFunnel", "AU22_LipFunneler", 1.0),
    ("mouthPressLeft", "AU24_LipPressor", 0.5),
    ("mouthPressRight", "AU24_LipPressor", 0.5),
    ("mouthRollLower", "AU28_LipSuck", 0.5),
    ("mouthRollUpper", "AU28_LipSuck", 0.5),
    ("mouthClose", "AU23_LipTightener", 1.0),
    ("jawOpen", "AU26_JawDrop", 1.0),
    ("jawForward", "AU29_JawThrust", 1.0),
    ("jawLeft", "AU30_JawSideways_L", 1.0),
    ("jawRight", "AU30_JawSideways_R", 1.0),
    ("cheekPuff", "AU33_CheekBlow", 1.0),
    ("tongueOut", "AU19_TongueShow", 1.0),
    ("mouthLeft", "MouthLeft", 1.0),
    ("mouthRight", "MouthRight", 1.0),
];

/// Index of a canonical shape from a user-typed name.
///
/// Accepts the exact name, any capitalisation, the name without its
/// `AU<n>_` prefix (`JawDrop`, `Blink_L`), and the bare action-unit code
/// when it names one shape (`AU26`) or one side (`AU45_L`).
pub fn shape_index(name: &str) -> Option<usize> {
    let wanted = name.trim();
    if let Some(i) = SHAPE_NAMES.iter().position(|n| *n == wanted) {
        return Some(i);
    }
    let lower = wanted.to_ascii_lowercase();
    let mut hits = SHAPE_NAMES.iter().enumerate().filter(|(_, n)| {
        let n = n.to_ascii_lowercase();
        if n == lower || strip_au(&n) == lower {
            return true;
        }
        // "au45_l" → code "au45" and side "_l".
        let (code, rest) = split_au(&n);
        match lower.strip_prefix(code) {
            Some("") => true,
            Some(side) if !code.is_empty() => rest.ends_with(side) && side.starts_with('_'),
            _ => false,
        }
    });
    let first = hits.next()?;
    // An ambiguous short form (e.g. "AU45" for both eyes) is not a match.
    if hits.next().is_some() {
        return None;
    }
    Some(first.0)
}

/// Canonical shapes an ARKit name drives, with gains.
pub fn arkit_targets(name: &str) -> impl Iterator<Item = (usize, f32)> + '_ {
    ARKIT_MAP
        .iter()
        .filter(move |(arkit, _, _)| arkit.eq_ignore_ascii_case(name))
        .filter_map(|(_, canonical, gain)| shape_index(canonical).map(|i| (i, *gain)))
}

/// The canonical shapes a name drives, with gains, as rigs and users name
/// them: a canonical name in any of its loose forms ([`shape_index`]), an
/// ARKit name, or either after folding — the part after the last `.`
/// (Maya's `blendShape1.mouthsmile_l`), any case, separators dropped, and a
/// side suffix `Left`, `_L`, `_l`, `-L`, `Right`, `_R`, … read as the side.
/// A sided name whose unsided form is an ARKit shape drives that shape's
/// own side only (`browInnerUp_L` → `AU1_InnerBrowRaiser_L`); empty when
/// nothing matches.
pub fn shape_targets(name: &str) -> Vec<(usize, f32)> {
    if let Some(i) = shape_index(name) {
        return vec![(i, 1.0)];
    }
    let exact: Vec<(usize, f32)> = arkit_targets(name.trim()).collect();
    if !exact.is_empty() {
        return exact;
    }
    let key = fold(name);
    if key.0.is_empty() {
        return Vec::new();
    }
    for (i, canonical) in SHAPE_NAMES.iter().enumerate() {
        let lower = canonical.to_ascii_lowercase();
        if fold(canonical) == key || fold(strip_au(&lower)) == key {
            return vec![(i, 1.0)];
        }
    }
    let folded: Vec<(usize, f32)> = ARKIT_MAP
        .iter()
        .filter(|(arkit, _, _)| fold(arkit) == key)
        .filter_map(|(_, canonical, gain)| shape_index(canonical).map(|i| (i, *gain)))
        .collect();
    if !folded.is_empty() {
        return folded;
    }
    // A side added to an unsided shape: that side's half of it, or all of
    // it when it has no halves.
    let Some(side) = key.1 else {
        return Vec::new();
    };
    let unsided: Vec<(usize, f32)> = ARKIT_MAP
        .iter()
        .filter(|(arkit, _, _)| fold(arkit) == (key.0.clone(), None))
        .filter_map(|(_, canonical, gain)| shape_index(canonical).map(|i| (i, *gain)))
        .collect();
    let suffix = if side == Side::Left { "_L" } else { "_R" };
    let own: Vec<(usize, f32)> = unsided
        .iter()
        .copied()
        .filter(|(i, _)| SHAPE_NAMES[*i].ends_with(suffix))
        .collect();
    let any_sided = unsided
        .iter()
        .any(|(i, _)| SHAPE_NAMES[*i].ends_with("_L") || SHAPE_NAMES[*i].ends_with("_R"));
    if any_sided {
        own
    } else {
        unsided
    }
}

/// Whether two shape names are the same after folding (prefix, case,
/// separators, side suffix), as a rig's own names are matched.
pub fn same_name(a: &str, b: &str) -> bool {
    let (fa, fb) = (fold(a), fold(b));
    !fa.0.is_empty() && fa == fb
}

/// Where an eye-direction shape turns its eye (ARKit's `eyeLook*`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GazeShape {
    /// Toward the nose.
    In,
    /// Away from the nose.
    Out,
    Up,
    Down,
}

/// An eye-direction shape's direction and eye (`true`: the subject's
/// left), by the folded name: `eyeLookInLeft`, `eyeLookIn_L`,
/// `blendShape1.eyelookup_r`.
pub fn gaze_shape(name: &str) -> Option<(GazeShape, bool)> {
    let (stem, side) = fold(name);
    let dir = match stem.as_str() {
        "eyelookin" => GazeShape::In,
        "eyelookout" => GazeShape::Out,
        "eyelookup" => GazeShape::Up,
        "eyelookdown" => GazeShape::Down,
        _ => return None,
    };
    Some((dir, side? == Side::Left))
}

/// The subject's side a shape name carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    Left,
    Right,
}

/// A name folded for matching: (stem without separators, side).
fn fold(name: &str) -> (String, Option<Side>) {
    let base = name.trim().rsplit('.').next().unwrap_or("");
    let lower = base.to_ascii_lowercase();
    let squash = |s: &str| -> String {
        s.chars()
            .filter(|c| !matches!(c, '_' | '-' | ' '))
            .collect()
    };
    const SUFFIXES: [(&str, Side); 10] = [
        ("_left", Side::Left),
        ("-left", Side::Left),
        ("left", Side::Left),
        ("_right", Side::Right),
        ("-right", Side::Right),
        ("right", Side::Right),
        ("_l", Side::Left),
        ("-l", Side::Left),
        ("_r", Side::Right),
        ("-r", Side::Right),
    ];
    for (suffix, side) in SUFFIXES {
        if let Some(stem) = lower.strip_suffix(suffix) {
            let stem = squash(stem);
            if !stem.is_empty() {
                return (stem, Some(side));
            }
        }
    }
    (squash(&lower), None)
}

fn split_au(name: &str) -> (&str, &str) {
    if name.starts_with("au") {
        if let Some(pos) = name.find('_') {
            return (&name[..pos], &name[pos..]);
        }
    }
    ("", name)
}

fn strip_au(name: &str) -> &str {
    let (code, rest) = split_au(name);
    if code.is_empty() {
        rest
    } else {
        &rest[1..]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forty_six_unique_names() {
        let mut names: Vec<_> = SHAPE_NAMES.to_vec();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), 46);
    }

    #[test]
    fn loose_names_resolve() {
        let jaw = SHAPE_NAMES
            .iter()
            .position(|n| *n == "AU26_JawDrop")
            .unwrap();
        assert_eq!(shape_index("AU26_JawDrop"), Some(jaw));
        assert_eq!(shape_index("au26_jawdrop"), Some(jaw));
        assert_eq!(shape_index("JawDrop"), Some(jaw));
        assert_eq!(shape_index("AU26"), Some(jaw));
        let blink_l = SHAPE_NAMES
            .iter()
            .position(|n| *n == "AU45_Blink_L")
            .unwrap();
        assert_eq!(shape_index("AU45_L"), Some(blink_l));
        assert_eq!(shape_index("blink_l"), Some(blink_l));
        assert_eq!(shape_index("AU45"), None, "both eyes: ambiguous");
        assert_eq!(shape_index("MouthLeft"), Some(44));
        assert_eq!(shape_index("nonsense"), None);
    }

    #[test]
    fn rig_names_match_after_folding_prefix_case_and_side() {
        let one = |name: &str| -> Vec<&str> {
            shape_targets(name)
                .iter()
                .map(|(i, _)| SHAPE_NAMES[*i])
                .collect()
        };
        // ICT-FaceKit style, Maya style, ARKit, canonical short forms.
        assert_eq!(one("mouthSmile_L"), ["AU12_LipCornerPuller_L"]);
        assert_eq!(one("blendShape1.mouthsmile_l"), ["AU12_LipCornerPuller_L"]);
        assert_eq!(one("mouthSmileRight"), ["AU12_LipCornerPuller_R"]);
        assert_eq!(one("Head.eyeBlink-R"), ["AU45_Blink_R"]);
        assert_eq!(one("lipcornerpuller_left"), ["AU12_LipCornerPuller_L"]);
        assert_eq!(one("jawLeft"), ["AU30_JawSideways_L"]);
        assert_eq!(one("blendShape1.jawopen"), ["AU26_JawDrop"]);
        assert_eq!(one("mouth_right"), ["MouthRight"]);
        // A side on an unsided ARKit shape: that side's half, or all of it.
        assert_eq!(one("browInnerUp_L"), ["AU1_InnerBrowRaiser_L"]);
        assert_eq!(one("browInnerUp_R"), ["AU1_InnerBrowRaiser_R"]);
        assert_eq!(one("cheekPuff_L"), ["AU33_CheekBlow"]);
        assert_eq!(one("cheekRaiser_R"), ["AU6_CheekRaiser_R"]);
        // Not shapes here: gaze, the pupils, nonsense, an empty name.
        for name in [
            "eyeLookIn_L",
            "PupilDilate_L",
            "nonsense",
            "",
            "blendShape1.",
        ] {
            assert!(one(name).is_empty(), "{name}: {:?}", one(name));
        }
    }

    #[test]
    fn arkit_map_names_are_canonical() {
        for (_, canonical, _) in ARKIT_MAP {
            assert!(shape_index(canonical).is_some(), "{canonical}");
        }
        let targets: Vec<_> = arkit_targets("jawOpen").collect();
        assert_eq!(targets, vec![(shape_index("AU26_JawDrop").unwrap(), 1.0)]);
        assert_eq!(arkit_targets("browInnerUp").count(), 2);
    }
}
