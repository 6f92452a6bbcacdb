//! The 46 blendshape names every part of the pipeline agrees on, and the
//! look-up that lets users and foreign rigs refer to them loosely.
//!
//! The set follows FACS action units with left/right splits
//! (docs/DESIGN.md, The 46 blendshapes).
//! Names are `AU<n>_<Description>[_L|_R]`; `_L` is the subject's left (+X).
//! They are stable: model files, tracks and user rigs refer to them.
//! Apple ARKit's 52 names map onto this set so ARKit-rigged heads and
//! Live Link Face captures can be driven too.

/// Declares the canonical shapes once: the [`Shape`] enum, its names and its
/// order, so the three cannot drift apart.
macro_rules! canonical_shapes {
    ($($variant:ident => $name:literal,)*) => {
        /// A canonical shape: its place in the 46-weight vector, checked at
        /// compile time (`Shape::JawDrop`, a typo fails the build). Weight
        /// arrays index by it directly: `weights[Shape::JawDrop]`.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Shape {
            $($variant,)*
        }

        /// The canonical shape names, in the order of the weight vector.
        pub const SHAPE_NAMES: [&str; SHAPE_COUNT] = [$($name,)*];

        impl Shape {
            /// Every shape, in the order of the weight vector.
            pub const ALL: [Shape; SHAPE_COUNT] = [$(Shape::$variant,)*];
        }
    };
}

/// Number of canonical shapes.
pub const SHAPE_COUNT: usize = 46;

canonical_shapes! {
    // brows (6)
    InnerBrowRaiserL => "AU1_InnerBrowRaiser_L",
    InnerBrowRaiserR => "AU1_InnerBrowRaiser_R",
    OuterBrowRaiserL => "AU2_OuterBrowRaiser_L",
    OuterBrowRaiserR => "AU2_OuterBrowRaiser_R",
    BrowLowererL => "AU4_BrowLowerer_L",
    BrowLowererR => "AU4_BrowLowerer_R",
    // eyes (8)
    UpperLidRaiserL => "AU5_UpperLidRaiser_L",
    UpperLidRaiserR => "AU5_UpperLidRaiser_R",
    CheekRaiserL => "AU6_CheekRaiser_L",
    CheekRaiserR => "AU6_CheekRaiser_R",
    LidTightenerL => "AU7_LidTightener_L",
    LidTightenerR => "AU7_LidTightener_R",
    BlinkL => "AU45_Blink_L",
    BlinkR => "AU45_Blink_R",
    // nose (3)
    NoseWrinklerL => "AU9_NoseWrinkler_L",
    NoseWrinklerR => "AU9_NoseWrinkler_R",
    NostrilDilator => "AU38_NostrilDilator",
    // lips (19)
    UpperLipRaiserL => "AU10_UpperLipRaiser_L",
    UpperLipRaiserR => "AU10_UpperLipRaiser_R",
    LipCornerPullerL => "AU12_LipCornerPuller_L",
    LipCornerPullerR => "AU12_LipCornerPuller_R",
    DimplerL => "AU14_Dimpler_L",
    DimplerR => "AU14_Dimpler_R",
    LipCornerDepressorL => "AU15_LipCornerDepressor_L",
    LipCornerDepressorR => "AU15_LipCornerDepressor_R",
    LowerLipDepressorL => "AU16_LowerLipDepressor_L",
    LowerLipDepressorR => "AU16_LowerLipDepressor_R",
    ChinRaiser => "AU17_ChinRaiser",
    LipPucker => "AU18_LipPucker",
    LipStretcherL => "AU20_LipStretcher_L",
    LipStretcherR => "AU20_LipStretcher_R",
    LipFunneler => "AU22_LipFunneler",
    LipTightener => "AU23_LipTightener",
    LipPressor => "AU24_LipPressor",
    LipsPart => "AU25_LipsPart",
    LipSuck => "AU28_LipSuck",
    // jaw (5)
    JawDrop => "AU26_JawDrop",
    MouthStretch => "AU27_MouthStretch",
    JawThrust => "AU29_JawThrust",
    JawSidewaysL => "AU30_JawSideways_L",
    JawSidewaysR => "AU30_JawSideways_R",
    // cheeks (2)
    CheekBlow => "AU33_CheekBlow",
    CheekSuck => "AU35_CheekSuck",
    // tongue and mouth (3)
    TongueShow => "AU19_TongueShow",
    MouthLeft => "MouthLeft",
    MouthRight => "MouthRight",
}

/// ARKit blendshape name → canonical shape it drives (with a gain).
/// ARKit's `Left` is the subject's left, as here. Shapes with no
/// counterpart (e.g. `eyeLookInLeft`, which is gaze, not a blendshape here)
/// are absent.
pub const ARKIT_MAP: &[(&str, Shape, f32)] = &[
    ("browInnerUp", Shape::InnerBrowRaiserL, 1.0),
    ("browInnerUp", Shape::InnerBrowRaiserR, 1.0),
    ("browOuterUpLeft", Shape::OuterBrowRaiserL, 1.0),
    ("browOuterUpRight", Shape::OuterBrowRaiserR, 1.0),
    ("browDownLeft", Shape::BrowLowererL, 1.0),
    ("browDownRight", Shape::BrowLowererR, 1.0),
    ("eyeWideLeft", Shape::UpperLidRaiserL, 1.0),
    ("eyeWideRight", Shape::UpperLidRaiserR, 1.0),
    ("cheekSquintLeft", Shape::CheekRaiserL, 1.0),
    ("cheekSquintRight", Shape::CheekRaiserR, 1.0),
    ("eyeSquintLeft", Shape::LidTightenerL, 1.0),
    ("eyeSquintRight", Shape::LidTightenerR, 1.0),
    ("eyeBlinkLeft", Shape::BlinkL, 1.0),
    ("eyeBlinkRight", Shape::BlinkR, 1.0),
    ("noseSneerLeft", Shape::NoseWrinklerL, 1.0),
    ("noseSneerRight", Shape::NoseWrinklerR, 1.0),
    ("mouthUpperUpLeft", Shape::UpperLipRaiserL, 1.0),
    ("mouthUpperUpRight", Shape::UpperLipRaiserR, 1.0),
    ("mouthSmileLeft", Shape::LipCornerPullerL, 1.0),
    ("mouthSmileRight", Shape::LipCornerPullerR, 1.0),
    ("mouthDimpleLeft", Shape::DimplerL, 1.0),
    ("mouthDimpleRight", Shape::DimplerR, 1.0),
    ("mouthFrownLeft", Shape::LipCornerDepressorL, 1.0),
    ("mouthFrownRight", Shape::LipCornerDepressorR, 1.0),
    ("mouthLowerDownLeft", Shape::LowerLipDepressorL, 1.0),
    ("mouthLowerDownRight", Shape::LowerLipDepressorR, 1.0),
    ("mouthShrugLower", Shape::ChinRaiser, 1.0),
    ("mouthPucker", Shape::LipPucker, 1.0),
    ("mouthStretchLeft", Shape::LipStretcherL, 1.0),
    ("mouthStretchRight", Shape::LipStretcherR, 1.0),
    ("mouthFunnel", Shape::LipFunneler, 1.0),
    ("mouthPressLeft", Shape::LipPressor, 0.5),
    ("mouthPressRight", Shape::LipPressor, 0.5),
    ("mouthRollLower", Shape::LipSuck, 0.5),
    ("mouthRollUpper", Shape::LipSuck, 0.5),
    ("mouthClose", Shape::LipTightener, 1.0),
    ("jawOpen", Shape::JawDrop, 1.0),
    ("jawForward", Shape::JawThrust, 1.0),
    ("jawLeft", Shape::JawSidewaysL, 1.0),
    ("jawRight", Shape::JawSidewaysR, 1.0),
    ("cheekPuff", Shape::CheekBlow, 1.0),
    ("tongueOut", Shape::TongueShow, 1.0),
    ("mouthLeft", Shape::MouthLeft, 1.0),
    ("mouthRight", Shape::MouthRight, 1.0),
];

impl Shape {
    /// The shape's place in the weight vector.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The canonical name (`AU26_JawDrop`).
    pub const fn name(self) -> &'static str {
        SHAPE_NAMES[self as usize]
    }

    /// The shape at a place in the weight vector.
    pub fn from_index(index: usize) -> Option<Shape> {
        Shape::ALL.get(index).copied()
    }

    /// A canonical shape from a user-typed name.
    ///
    /// Accepts the exact name, any capitalisation, the name without its
    /// `AU<n>_` prefix (`JawDrop`, `Blink_L`), and the bare action-unit code
    /// when it names one shape (`AU26`) or one side (`AU45_L`).
    pub fn named(name: &str) -> Option<Shape> {
        let wanted = name.trim();
        if let Some(i) = SHAPE_NAMES.iter().position(|n| *n == wanted) {
            return Some(Shape::ALL[i]);
        }
        let lower = wanted.to_ascii_lowercase();
        let mut hits = Shape::ALL.iter().filter(|s| {
            let n = s.name().to_ascii_lowercase();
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
        let first = *hits.next()?;
        // An ambiguous short form (e.g. "AU45" for both eyes) is not a match.
        if hits.next().is_some() {
            return None;
        }
        Some(first)
    }

    /// Whether the shape is one side of a left/right pair.
    fn is_sided(self) -> bool {
        self.name().ends_with("_L") || self.name().ends_with("_R")
    }
}

impl std::fmt::Display for Shape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Weight vectors index by shape: `weights[Shape::JawDrop]`.
impl std::ops::Index<Shape> for [f32; SHAPE_COUNT] {
    type Output = f32;
    fn index(&self, shape: Shape) -> &f32 {
        &self[shape as usize]
    }
}

impl std::ops::IndexMut<Shape> for [f32; SHAPE_COUNT] {
    fn index_mut(&mut self, shape: Shape) -> &mut f32 {
        &mut self[shape as usize]
    }
}

/// Canonical shapes an ARKit name drives, with gains.
pub fn arkit_targets(name: &str) -> impl Iterator<Item = (Shape, f32)> + '_ {
    ARKIT_MAP
        .iter()
        .filter(move |(arkit, _, _)| arkit.eq_ignore_ascii_case(name))
        .map(|(_, shape, gain)| (*shape, *gain))
}

/// The canonical shapes a name drives, with gains, as rigs and users name
/// them: a canonical name in any of its loose forms ([`Shape::named`]), an
/// ARKit name, or either after folding — the part after the last `.`
/// (Maya's `blendShape1.mouthsmile_l`), any case, separators dropped, and a
/// side suffix `Left`, `_L`, `_l`, `-L`, `Right`, `_R`, … read as the side.
/// A sided name whose unsided form is an ARKit shape drives that shape's
/// own side only (`browInnerUp_L` → `AU1_InnerBrowRaiser_L`); empty when
/// nothing matches.
pub fn shape_targets(name: &str) -> Vec<(Shape, f32)> {
    if let Some(shape) = Shape::named(name) {
        return vec![(shape, 1.0)];
    }
    let exact: Vec<(Shape, f32)> = arkit_targets(name.trim()).collect();
    if !exact.is_empty() {
        return exact;
    }
    let key = fold(name);
    if key.0.is_empty() {
        return Vec::new();
    }
    for shape in Shape::ALL {
        let lower = shape.name().to_ascii_lowercase();
        if fold(shape.name()) == key || fold(strip_au(&lower)) == key {
            return vec![(shape, 1.0)];
        }
    }
    let arkit_folded = |key: &(String, Option<Side>)| -> Vec<(Shape, f32)> {
        ARKIT_MAP
            .iter()
            .filter(|(arkit, _, _)| fold(arkit) == *key)
            .map(|(_, shape, gain)| (*shape, *gain))
            .collect()
    };
    let folded = arkit_folded(&key);
    if !folded.is_empty() {
        return folded;
    }
    // A side added to an unsided shape: that side's half of it, or all of
    // it when it has no halves.
    let Some(side) = key.1 else {
        return Vec::new();
    };
    let unsided = arkit_folded(&(key.0.clone(), None));
    if !unsided.iter().any(|(s, _)| s.is_sided()) {
        return unsided;
    }
    let suffix = if side == Side::Left { "_L" } else { "_R" };
    unsided
        .into_iter()
        .filter(|(s, _)| s.name().ends_with(suffix))
        .collect()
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
    fn the_enum_the_names_and_the_order_agree() {
        for (i, shape) in Shape::ALL.iter().enumerate() {
            assert_eq!(shape.index(), i);
            assert_eq!(shape.name(), SHAPE_NAMES[i]);
            assert_eq!(Shape::from_index(i), Some(*shape));
        }
        assert_eq!(Shape::from_index(SHAPE_COUNT), None);
        assert_eq!(Shape::JawDrop.name(), "AU26_JawDrop");
        assert_eq!(Shape::BlinkL.name(), "AU45_Blink_L");
        let mut w = [0f32; SHAPE_COUNT];
        w[Shape::JawDrop] = 0.5;
        assert_eq!(w[Shape::JawDrop.index()], 0.5);
    }

    #[test]
    fn loose_names_resolve() {
        let jaw = Some(Shape::JawDrop);
        assert_eq!(Shape::named("AU26_JawDrop"), jaw);
        assert_eq!(Shape::named("au26_jawdrop"), jaw);
        assert_eq!(Shape::named("JawDrop"), jaw);
        assert_eq!(Shape::named("AU26"), jaw);
        assert_eq!(Shape::named("AU45_L"), Some(Shape::BlinkL));
        assert_eq!(Shape::named("blink_l"), Some(Shape::BlinkL));
        assert_eq!(Shape::named("AU45"), None, "both eyes: ambiguous");
        assert_eq!(Shape::named("MouthLeft"), Some(Shape::MouthLeft));
        assert_eq!(Shape::named("nonsense"), None);
    }

    #[test]
    fn rig_names_match_after_folding_prefix_case_and_side() {
        let one = |name: &str| -> Vec<&str> {
            shape_targets(name).iter().map(|(s, _)| s.name()).collect()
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
        // Every ARKit name maps; none twice onto the same shape.
        for (arkit, shape, _) in ARKIT_MAP {
            let hits = ARKIT_MAP
                .iter()
                .filter(|(a, s, _)| a == arkit && s == shape);
            assert_eq!(hits.count(), 1, "{arkit}");
        }
        let targets: Vec<_> = arkit_targets("jawOpen").collect();
        assert_eq!(targets, vec![(Shape::JawDrop, 1.0)]);
        assert_eq!(arkit_targets("browInnerUp").count(), 2);
    }
}
