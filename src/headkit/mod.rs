//! The converter that builds the bundled head, `assets/head.glb`, from the
//! ICT Face Model Light (ICT-FaceKit, MIT licence, USC Institute for
//! Creative Technologies; `../shared/data/ict-facekit/`).
//!
//! The kit is a scanned-topology bust in centimetres with the project's axes
//! (docs/DESIGN.md, Conventions: +Y up, face toward +Z, +X the subject's
//! left): skin, gums and tongue, teeth, eyeballs, lashes, and 57 ARKit-style
//! expression shapes sharing one vertex order. The converter keeps the skin,
//! mouth, teeth, lashes and eyeballs (the translucent overlay shells over
//! the eyes are left out), scales to metres, colours the vertices (skin,
//! lips, brows, short hair, sclera, iris and pupil, teeth, gums), and makes
//! exactly the 46 canonical shapes from the kit's shapes by the FACS
//! relation of its documentation (left and right kept apart), deriving the
//! ones the kit lacks. The eyeballs sit on nodes of their own that gaze
//! rotates; the skin is skinned to two joints, the body and the head, with
//! the head's share falling from 1 under the jaw to 0 at the base of the
//! neck, so the neck bends smoothly when the head turns.
//!
//! Run with `cargo run --release --bin make-head` (reads the archive,
//! writes `assets/head.glb`). The same archive gives the same bytes, which a
//! test checks against the committed file when the kit is present.

mod cull;
mod obj;
mod occlusion;

use crate::face::bundled::{CAMERA_POSITION, CAMERA_YFOV, JAW_DROP_DEG, MOUTH_STRETCH_DEG, PIVOT};
use crate::face::glb::GlbBuilder;
use crate::face::names::SHAPE_NAMES;
use crate::face::{mesh_normals, point_bounds, srgb_to_linear};
use glam::{Vec2, Vec3};
use serde_json::json;
use std::collections::BTreeMap;
use std::io::Read;
use std::path::Path;

/// Where the kit's archive lies beside the repository.
pub const KIT_ARCHIVE: &str = "../shared/data/ict-facekit/ict-facekit-light.tar.gz";
/// The folder inside the archive.
const KIT_DIR: &str = "ict-facekit-light/";
/// Centimetres to metres.
const SCALE: f32 = 0.01;
/// A shape keeps a vertex that moves more than this (metres, 0.05 mm) or
/// whose normal turns by more than [`NORMAL_EPS`].
pub const DISPLACEMENT_EPS: f32 = 5e-5;
pub const NORMAL_EPS: f32 = 5e-3;
/// The kit's `jawOpen` turns the jaw by this much (degrees): a rigid fit
/// (Kabsch, in the sagittal plane) of its lower teeth between the neutral
/// mesh and `jawOpen`, made once in development; the hinge it found is
/// [`crate::face::bundled::JAW_JOINT`].
pub const KIT_JAW_OPEN_DEG: f32 = 25.3;
/// The head's share of the neck: 0 at and below `NECK_LOW`, 1 at and above
/// `NECK_HIGH` (heights in metres), smooth between.
pub const NECK_LOW: f32 = -0.125;
pub const NECK_HIGH: f32 = -0.055;

/// The kit as read from its archive.
pub struct Kit {
    neutral: obj::ObjMesh,
    shapes: BTreeMap<String, Vec<Vec3>>,
    landmarks: Vec<usize>,
}

/// Reads the kit from its `.tar.gz`.
pub fn read_kit(archive: &Path) -> Result<Kit, String> {
    let err = |m: String| format!("{}: {m}", archive.display());
    let file = std::fs::File::open(archive).map_err(|e| err(format!("cannot open: {e}")))?;
    let mut tar = tar::Archive::new(flate2::read::GzDecoder::new(file));
    let mut files: BTreeMap<String, String> = BTreeMap::new();
    for entry in tar
        .entries()
        .map_err(|e| err(format!("not a tar.gz: {e}")))?
    {
        let mut entry = entry.map_err(|e| err(format!("bad entry: {e}")))?;
        let name = entry
            .path()
            .map_err(|e| err(format!("bad entry name: {e}")))?
            .to_string_lossy()
            .into_owned();
        let Some(name) = name.strip_prefix(KIT_DIR).map(str::to_string) else {
            continue;
        };
        if name.ends_with(".obj") || name.ends_with(".json") {
            let mut text = String::new();
            entry
                .read_to_string(&mut text)
                .map_err(|e| err(format!("{name}: {e}")))?;
            files.insert(name, text);
        }
    }
    let text = |name: &str| files.get(name).ok_or(err(format!("{name} is missing")));
    let neutral = obj::mesh(text("generic_neutral_mesh.obj")?)
        .map_err(|m| err(format!("generic_neutral_mesh.obj: {m}")))?;
    let mut shapes = BTreeMap::new();
    for (name, body) in &files {
        let Some(stem) = name.strip_suffix(".obj") else {
            continue;
        };
        if stem == "generic_neutral_mesh" || stem.starts_with("identity") {
            continue;
        }
        let p = obj::positions(body).map_err(|m| err(format!("{name}: {m}")))?;
        if p.len() != neutral.positions.len() {
            return Err(err(format!(
                "{name} has {} vertices, the neutral mesh {}",
                p.len(),
                neutral.positions.len()
            )));
        }
        shapes.insert(stem.to_string(), p);
    }
    let indices: serde_json::Value = serde_json::from_str(text("vertex_indices.json")?)
        .map_err(|e| err(format!("vertex_indices.json: {e}")))?;
    let landmarks: Vec<usize> = indices["idx_to_landmark_verts"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|v| v.as_u64())
                .map(|v| v as usize)
                .collect()
        })
        .unwrap_or_default();
    if landmarks.len() != 68 || landmarks.iter().any(|&i| i >= neutral.positions.len()) {
        return Err(err(
            "vertex_indices.json: expected 68 landmark vertices".into()
        ));
    }
    Ok(Kit {
        neutral,
        shapes,
        landmarks,
    })
}

/// Each canonical shape as a sum of the kit's shapes (weights on their
/// displacements). The relation is the kit's FACS table; where the kit has
/// no shape for an action unit it is made from the nearest ones (AU23,
/// AU25, AU27, AU35) or built here (AU19's tongue, AU38's nostrils).
/// `AU26` is the kit's `jawOpen` scaled to [`JAW_DROP_DEG`] and `AU27` to
/// [`MOUTH_STRETCH_DEG`] with the lips stretched, so they differ.
fn recipe(name: &str) -> Vec<(&'static str, f32)> {
    let jaw_drop = JAW_DROP_DEG / KIT_JAW_OPEN_DEG;
    let stretch = MOUTH_STRETCH_DEG / KIT_JAW_OPEN_DEG;
    let side = |l: &'static str, r: &'static str| if name.ends_with("_L") { l } else { r };
    match name.trim_end_matches("_L").trim_end_matches("_R") {
        "AU1_InnerBrowRaiser" => vec![(side("browInnerUp_L", "browInnerUp_R"), 1.0)],
        "AU2_OuterBrowRaiser" => vec![(side("browOuterUp_L", "browOuterUp_R"), 1.0)],
        "AU4_BrowLowerer" => vec![(side("browDown_L", "browDown_R"), 1.0)],
        "AU5_UpperLidRaiser" => vec![(side("eyeWide_L", "eyeWide_R"), 1.0)],
        "AU6_CheekRaiser" => vec![(side("cheekSquint_L", "cheekSquint_R"), 1.0)],
        "AU7_LidTightener" => vec![(side("eyeSquint_L", "eyeSquint_R"), 1.0)],
        "AU45_Blink" => vec![(side("eyeBlink_L", "eyeBlink_R"), 1.0)],
        "AU9_NoseWrinkler" => vec![(side("noseSneer_L", "noseSneer_R"), 1.0)],
        "AU38_NostrilDilator" => vec![],
        "AU10_UpperLipRaiser" => vec![(side("mouthUpperUp_L", "mouthUpperUp_R"), 1.0)],
        "AU12_LipCornerPuller" => vec![(side("mouthSmile_L", "mouthSmile_R"), 1.0)],
        "AU14_Dimpler" => vec![(side("mouthDimple_L", "mouthDimple_R"), 1.0)],
        "AU15_LipCornerDepressor" => vec![(side("mouthFrown_L", "mouthFrown_R"), 1.0)],
        "AU16_LowerLipDepressor" => vec![(side("mouthLowerDown_L", "mouthLowerDown_R"), 1.0)],
        "AU17_ChinRaiser" => vec![("mouthShrugLower", 1.0)],
        "AU18_LipPucker" => vec![("mouthPucker", 1.0)],
        "AU20_LipStretcher" => vec![(side("mouthStretch_L", "mouthStretch_R"), 1.0)],
        "AU22_LipFunneler" => vec![("mouthFunnel", 1.0)],
        // Tightened, narrowed lips: pressed and a little rolled in.
        "AU23_LipTightener" => vec![
            ("mouthPress_L", 0.4),
            ("mouthPress_R", 0.4),
            ("mouthRollUpper", 0.3),
            ("mouthRollLower", 0.3),
        ],
        "AU24_LipPressor" => vec![("mouthPress_L", 1.0), ("mouthPress_R", 1.0)],
        // Lips apart with the teeth nearly together: the kit's `mouthClose`
        // (the lips drawn shut over an open jaw) reversed in part, with the
        // upper lip lifted.
        "AU25_LipsPart" => vec![
            ("mouthClose", -0.22),
            ("mouthUpperUp_L", 0.25),
            ("mouthUpperUp_R", 0.25),
        ],
        "AU28_LipSuck" => vec![("mouthRollLower", 1.0), ("mouthRollUpper", 1.0)],
        "AU26_JawDrop" => vec![("jawOpen", jaw_drop)],
        "AU27_MouthStretch" => vec![
            ("jawOpen", stretch),
            ("mouthStretch_L", 0.5),
            ("mouthStretch_R", 0.5),
        ],
        "AU29_JawThrust" => vec![("jawForward", 1.0)],
        "AU30_JawSideways" => vec![(side("jawLeft", "jawRight"), 1.0)],
        "AU33_CheekBlow" => vec![("cheekPuff_L", 1.0), ("cheekPuff_R", 1.0)],
        // Cheeks drawn in: the puff reversed, the lips a little pursed.
        "AU35_CheekSuck" => vec![
            ("cheekPuff_L", -0.6),
            ("cheekPuff_R", -0.6),
            ("mouthPucker", 0.3),
        ],
        // The jaw a third open; the tongue is moved forward in `derived`.
        "AU19_TongueShow" => vec![("jawOpen", 0.35)],
        "MouthLeft" => vec![("mouthLeft", 1.0)],
        "MouthRight" => vec![("mouthRight", 1.0)],
        other => unreachable!("no recipe for {other}"),
    }
}

/// The head's share of a skin vertex at height `y` (metres).
pub fn neck_weight(y: f32) -> f32 {
    smoothstep(NECK_LOW, NECK_HIGH, y)
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Smooth value noise in [0, 1) over cells of unit size: a hash of each
/// cell's corners, blended with smoothstep weights. Deterministic.
fn value_noise(p: Vec3) -> f32 {
    fn hash(x: i32, y: i32, z: i32) -> f32 {
        let mut h = (x as u32).wrapping_mul(0x8da6_b343)
            ^ (y as u32).wrapping_mul(0xd816_3841)
            ^ (z as u32).wrapping_mul(0xcb1a_b31f);
        h = (h ^ (h >> 16)).wrapping_mul(0x7feb_352d);
        h = (h ^ (h >> 15)).wrapping_mul(0x846c_a68b);
        h ^= h >> 16;
        (h >> 8) as f32 / 16_777_216.0
    }
    let c = p.floor();
    let f = p - c;
    let s = f * f * (Vec3::splat(3.0) - 2.0 * f);
    let (x, y, z) = (c.x as i32, c.y as i32, c.z as i32);
    let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
    let plane = |z: i32| {
        let near = lerp(hash(x, y, z), hash(x + 1, y, z), s.x);
        let far = lerp(hash(x, y + 1, z), hash(x + 1, y + 1, z), s.x);
        lerp(near, far, s.y)
    };
    lerp(plane(z), plane(z + 1), s.z)
}

/// The parts of the bundled head and the kit materials each is made of.
const PARTS: [(&str, &[&str]); 6] = [
    ("Skin", &["M_Face", "M_BackHead"]),
    ("Mouth", &["M_GumsTongue"]),
    ("Teeth", &["M_Teeth"]),
    ("Lashes", &["M_EyeLashes"]),
    // The kit's "iris" is the whole eyeball (its "sclera" a clear outer
    // shell for a refraction shader, left out): coloured here.
    ("Eye_L", &["M_IrisLeft"]),
    ("Eye_R", &["M_IrisRight"]),
];

/// One part: its kit vertices (ascending), triangles over them and colours.
struct PartMesh {
    name: &'static str,
    kit_vertices: Vec<usize>,
    indices: Vec<u32>,
}

fn part_meshes(kit: &Kit) -> Result<Vec<PartMesh>, String> {
    let n = &kit.neutral;
    PARTS
        .iter()
        .map(|(name, mats)| {
            let wanted: Vec<usize> = mats
                .iter()
                .map(|m| {
                    n.materials
                        .iter()
                        .position(|x| x == m)
                        .ok_or(format!("the kit has no material {m}"))
                })
                .collect::<Result<_, _>>()?;
            let mut tris: Vec<[u32; 3]> = n
                .triangles
                .iter()
                .filter(|(_, m)| wanted.contains(m))
                .map(|(t, _)| *t)
                .collect();
            if *name == "Lashes" {
                // The lower lashes are a broad opaque card without the
                // kit's alpha texture: only the upper lashes are kept.
                tris.retain(|t| {
                    let y = t.iter().map(|&v| n.positions[v as usize].y).sum::<f32>() / 3.0;
                    y > 3.75
                });
            }
            let mut kit_vertices: Vec<usize> = tris.iter().flatten().map(|&v| v as usize).collect();
            kit_vertices.sort_unstable();
            kit_vertices.dedup();
            let mut local = vec![u32::MAX; n.positions.len()];
            for (i, &v) in kit_vertices.iter().enumerate() {
                local[v] = i as u32;
            }
            let indices = tris.iter().flatten().map(|&v| local[v as usize]).collect();
            Ok(PartMesh {
                name,
                kit_vertices,
                indices,
            })
        })
        .collect()
}

/// The kit vertices of an eyeball's inside: the corners of its triangles
/// that face into the ball (within 60° of the direction to its centre, the
/// middle of its bounds). The kit's pupil is an opening, a short tube
/// through the iris into a shell that lines the ball; through it one sees
/// that lining, which must be dark wherever the eye turns (coloured by its
/// angle like the outside, it showed as a pink disc inside a dark ring once
/// the eye turned 10°).
fn inside_vertices(tris: &[u32], positions: &[Vec3]) -> std::collections::BTreeSet<usize> {
    let (lo, hi) = point_bounds(tris.iter().map(|&v| &positions[v as usize]));
    let centre = (lo + hi) * 0.5;
    let mut inside = std::collections::BTreeSet::new();
    for t in tris.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|v| positions[v as usize]);
        let normal = (b - a).cross(c - a).normalize_or_zero();
        let out = ((a + b + c) / 3.0 - centre).normalize_or_zero();
        if normal.dot(out) < -0.5 {
            inside.extend(t.iter().map(|&v| v as usize));
        }
    }
    inside
}

/// Normals of a part with coincident vertices (the kit's seams between
/// face and back of the head) welded, so no seam shows in the shading.
/// Welded per shape: seams that a shape opens (the lips) stay apart.
fn welded_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let key = |p: &Vec3| {
        let q = (*p / 1e-6).round();
        (q.x as i64, q.y as i64, q.z as i64)
    };
    let mut first: BTreeMap<(i64, i64, i64), u32> = BTreeMap::new();
    let rep: Vec<u32> = positions
        .iter()
        .enumerate()
        .map(|(i, p)| *first.entry(key(p)).or_insert(i as u32))
        .collect();
    let welded: Vec<u32> = indices.iter().map(|&i| rep[i as usize]).collect();
    let n = mesh_normals(positions, &welded);
    rep.iter().map(|&r| n[r as usize]).collect()
}

/// The kit's displacement field of a canonical shape (centimetres, whole
/// mesh), with the derived parts added.
fn shape_field(kit: &Kit, name: &str, tongue: &[f32]) -> Result<Vec<Vec3>, String> {
    let base = &kit.neutral.positions;
    let mut d = vec![Vec3::ZERO; base.len()];
    for (kit_name, w) in recipe(name) {
        let s = kit
            .shapes
            .get(kit_name)
            .ok_or(format!("the kit has no shape {kit_name}"))?;
        for ((d, s), b) in d.iter_mut().zip(s).zip(base) {
            *d += (*s - *b) * w;
        }
    }
    match name {
        "AU38_NostrilDilator" => {
            // The alae pushed outward around the nostril corners (landmarks
            // 31 and 35), up to 1.6 mm, fading over 1.2 cm.
            for corner in [kit.landmarks[31], kit.landmarks[35]] {
                let c = base[corner];
                let out = Vec3::new(c.x.signum(), 0.0, 0.0);
                for (i, p) in base.iter().enumerate().take(FACE.end() + 1) {
                    let r = (*p - c).length();
                    let w = 1.0 - smoothstep(0.0, 1.2, r);
                    if w > 0.0 && p.x * c.x > 0.0 {
                        d[i] += out * (0.16 * w);
                    }
                }
            }
        }
        "AU19_TongueShow" => {
            // The tongue slides forward and up between the parted teeth.
            for (i, w) in tongue.iter().enumerate() {
                if *w > 0.0 {
                    d[i] += Vec3::new(0.0, 0.35, 1.5) * *w;
                }
            }
        }
        _ => {}
    }
    Ok(d)
}

/// Whether kit vertex `v` rides with the lower jaw: the kit's `jawOpen`
/// (`jaw`, its positions) moves it over 3 mm.
fn rides_jaw(kit: &Kit, jaw: &[Vec3], v: usize) -> bool {
    (jaw[v] - kit.neutral.positions[v]).length() > 0.3
}

/// How much of each kit vertex is tongue (0..1): the vertices of the gums
/// and tongue material that ride with the lower jaw (`jawOpen` moves them
/// over 3 mm) and lie away from the lower teeth (fully from 7 mm), which
/// leaves the gums that hold the teeth in place.
fn tongue_weights(kit: &Kit, mouth: &PartMesh, teeth: &PartMesh) -> Result<Vec<f32>, String> {
    let base = &kit.neutral.positions;
    let jaw = kit
        .shapes
        .get("jawOpen")
        .ok_or("the kit has no shape jawOpen")?;
    let rides = |v: usize| rides_jaw(kit, jaw, v);
    let lower_teeth: Vec<Vec3> = teeth
        .kit_vertices
        .iter()
        .filter(|&&v| rides(v))
        .map(|&v| base[v])
        .collect();
    let mut w = vec![0f32; base.len()];
    for &v in mouth.kit_vertices.iter().filter(|&&v| rides(v)) {
        let d = lower_teeth
            .iter()
            .map(|t| (*t - base[v]).length())
            .fold(f32::INFINITY, f32::min);
        w[v] = smoothstep(0.3, 0.7, d);
    }
    Ok(w)
}

/// How long the lashes are kept: the kit's cards, without their alpha
/// texture, read as a dark band at full length; the renderer cuts them into
/// tapering strands (`shaders/head.wgsl`), which read as lashes at this
/// share of it (0.45 when they were drawn as opaque cards).
const LASH_LENGTH: f32 = 0.6;

/// Each lash vertex's root: the nearest skin vertex of the upper lids
/// (above the eyes' centres, moved by a blink over 1 mm), so the lashes
/// ride the lid.
fn lash_roots(kit: &Kit, lashes: &PartMesh, skin: &PartMesh) -> BTreeMap<usize, usize> {
    let base = &kit.neutral.positions;
    let blinks: Vec<&Vec<Vec3>> = ["eyeBlink_L", "eyeBlink_R"]
        .iter()
        .filter_map(|n| kit.shapes.get(*n))
        .collect();
    let near: Vec<usize> = skin
        .kit_vertices
        .iter()
        .copied()
        .filter(|&u| base[u].y > 3.6 && blinks.iter().any(|b| (b[u] - base[u]).length() > 0.1))
        .collect();
    lashes
        .kit_vertices
        .iter()
        .map(|&v| {
            let root = near
                .iter()
                .copied()
                .min_by(|&a, &b| {
                    (base[a] - base[v])
                        .length_squared()
                        .total_cmp(&(base[b] - base[v]).length_squared())
                        .then(a.cmp(&b))
                })
                .unwrap_or(v);
            (v, root)
        })
        .collect()
}

/// Linear-light colour from 8-bit sRGB.
fn srgb(r: u8, g: u8, b: u8) -> Vec3 {
    let lin = |c: u8| srgb_to_linear(c) as f32;
    Vec3::new(lin(r), lin(g), lin(b))
}

fn rgba8(c: Vec3) -> [u8; 4] {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    [q(c.x), q(c.y), q(c.z), 255]
}

/// Distance from `p` to the segment a–b (2-D).
fn segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
    (p - (a + ab * t)).length()
}

/// Whether `p` lies inside the polygon (2-D, even-odd rule).
fn inside(p: Vec2, poly: &[Vec2]) -> bool {
    let mut odd = false;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
            odd = !odd;
        }
    }
    odd
}

/// Kit vertices of the face mask and of the mouth socket (the kit's
/// README).
const FACE: std::ops::RangeInclusive<usize> = 0..=9408;
const MOUTH_SOCKET: std::ops::RangeInclusive<usize> = 11248..=13293;

/// A skin vertex's paint: its colour with the hair and brows painted on
/// (what other tools show), the colour beneath them (what the renderer's
/// detail shading draws its strands over), and the shares of hair, brow
/// and lip.
struct SkinPaint {
    colour: Vec3,
    beneath: Vec3,
    hair: f32,
    brow: f32,
    lip: f32,
}

/// Skin colours: the lips inside the outer lip contour (landmarks 48–59,
/// seen from the front), brows along the brow landmarks (17–21, 22–26),
/// short dark hair over the crown and the back of the head, a little warmth
/// on the cheeks, nose and ears.
fn skin_colour(kit: &Kit, v: usize) -> SkinPaint {
    let p = kit.neutral.positions[v];
    let xy = Vec2::new(p.x, p.y);
    let lm = |i: usize| {
        let q = kit.neutral.positions[kit.landmarks[i]];
        Vec2::new(q.x, q.y)
    };
    let skin = srgb(212, 160, 136);
    let warm = srgb(208, 132, 114);
    let lip = srgb(170, 94, 88);
    let brow = srgb(66, 44, 30);
    let hair = srgb(52, 38, 30);
    let mut c = skin;
    // Where the blood shows: cheeks, nose tip and ears redder (the thin
    // skin of the ears most); the shaved jaw and upper lip a little blue
    // grey, as the beard's roots show through.
    for (centre, r, w) in [
        (Vec3::new(4.3, -0.6, 9.0), 2.8, 0.6),
        (Vec3::new(-4.3, -0.6, 9.0), 2.8, 0.6),
        (Vec3::new(0.0, 0.3, 12.8), 1.8, 0.55),
        (Vec3::new(7.8, 1.5, 0.5), 3.6, 0.7),
        (Vec3::new(-7.8, 1.5, 0.5), 3.6, 0.7),
    ] {
        c = c.lerp(warm, w * (1.0 - smoothstep(0.0, r, (p - centre).length())));
    }
    let jaw = smoothstep(-2.5, -5.5, p.y)
        * (1.0 - smoothstep(-9.5, -12.0, p.y))
        * smoothstep(1.0, 4.0, p.z);
    let upper_lip = (1.0 - smoothstep(0.6, 1.6, (xy - Vec2::new(0.0, -2.2)).length() / 2.2))
        * smoothstep(10.0, 11.5, p.z);
    c = c.lerp(srgb(178, 150, 146), 0.4 * jaw.max(0.6 * upper_lip));
    // Lips: the face's front surface inside the contour, half lip colour on
    // the contour itself, feathered over 1.2 mm either side.
    let contour: Vec<Vec2> = (48..60).map(lm).collect();
    let mut lip_share = 0.0;
    if p.z > 8.6 && FACE.contains(&v) {
        let edge = (0..contour.len())
            .map(|i| segment_distance(xy, contour[i], contour[(i + 1) % contour.len()]))
            .fold(f32::INFINITY, f32::min);
        let feather = smoothstep(0.0, 0.12, edge);
        let w = if inside(xy, &contour) {
            0.5 + 0.5 * feather
        } else {
            0.5 * (1.0 - feather)
        };
        c = c.lerp(lip, w);
        lip_share = w;
    }
    // The mouth socket behind the lips: a darker, moist red.
    if MOUTH_SOCKET.contains(&v) {
        c = srgb(120, 52, 52);
    }
    let beneath = c;
    let mut brow_share: f32 = 0.0;
    // Brows: a band above each eye, thicker at the head of the brow.
    for (a, b) in [(17usize, 21usize), (22, 26)] {
        if p.z < 6.0 {
            continue;
        }
        let pts: Vec<Vec2> = (a..=b).map(lm).collect();
        let mut best = f32::INFINITY;
        let mut along = 0.0;
        for i in 0..pts.len() - 1 {
            let dist = segment_distance(xy + Vec2::new(0.0, -0.25), pts[i], pts[i + 1]);
            if dist < best {
                best = dist;
                along = i as f32 / (pts.len() - 2) as f32;
            }
        }
        // Head of the brow (toward the nose) is the thicker end.
        let inner_end = if a == 17 { along } else { 1.0 - along };
        let half = 0.24 + 0.18 * inner_end;
        let w = (0.7 + 0.25 * inner_end) * (1.0 - smoothstep(half * 0.4, half, best));
        c = c.lerp(brow, w);
        brow_share = brow_share.max(w);
    }
    // Short hair: the crown and back of the head above a hairline that
    // runs from the forehead top down behind the ears.
    // Heights of the hairline by depth: the forehead, the temples above
    // the ears, the nape.
    let hairline = if p.z >= 7.0 {
        10.6 - 1.2 * (p.x / 6.0).powi(2).min(1.0)
    } else if p.z >= 2.0 {
        let t = smoothstep(7.0, 2.0, p.z);
        (10.6 - 1.2 * (p.x / 6.0).powi(2).min(1.0)) * (1.0 - t) + 5.8 * t
    } else {
        5.8 - 8.8 * smoothstep(2.0, -6.0, p.z)
    };
    // A hairline is no drawn arc: it wanders by up to 7 mm in waves of a
    // centimetre or two, and draws back at the temples, as a man's does.
    let temple = (1.0 - smoothstep(0.0, 2.0, (p.x.abs() - 4.7).abs())) * smoothstep(4.0, 7.5, p.z);
    let hairline = hairline + 0.7 * value_noise(p / 1.1) + 0.6 * temple;
    // A soft edge, wider than the back of the head's triangles, so the
    // hairline does not follow their edges.
    let w = 0.95 * smoothstep(hairline - 0.8, hairline + 1.4, p.y);
    c = c.lerp(hair, w);
    // The bust ends in a soft falloff into shadow rather than at its cut:
    // the chest darkens toward the kit's open lower edge (at 14 to 19 cm
    // below the origin) and the shoulders toward its flat sides (±12.4 cm).
    let bottom = smoothstep(-10.5, -17.5, p.y);
    let side = smoothstep(8.0, 12.2, p.x.abs()) * smoothstep(-5.0, -10.0, p.y);
    let fade = 1.0 - 0.92 * bottom.max(side);
    SkinPaint {
        colour: c * fade,
        beneath: beneath * fade,
        hair: w,
        brow: brow_share,
        lip: lip_share,
    }
}

/// A skin vertex's look masks for the renderer's detail shading
/// (`shaders/head.wgsl`, `VsInDetail`): hair share, brow share, gloss
/// (0.25 on the rough cheeks to 0.75 on the oily T-zone of forehead, nose
/// and chin; toward 1 on the lips) and the wet line (the lower lids' margin
/// against the eyeball; `eyes` are the balls' centres and radii, cm).
fn skin_look(kit: &Kit, v: usize, paint: &SkinPaint, eyes: &[(Vec3, f32)]) -> [u8; 4] {
    let p = kit.neutral.positions[v];
    let xy = Vec2::new(p.x, p.y);
    let lm = |i: usize| {
        let q = kit.neutral.positions[kit.landmarks[i]];
        Vec2::new(q.x, q.y)
    };
    let front = FACE.contains(&v) && p.z > 6.0;
    let brow_top = lm(19).y.max(lm(24).y);
    let forehead =
        (1.0 - smoothstep(2.5, 4.5, p.x.abs())) * smoothstep(brow_top, brow_top + 1.0, p.y);
    let nose = (1.0 - smoothstep(0.5, 1.5, segment_distance(xy, lm(27), lm(30))))
        * smoothstep(9.0, 10.5, p.z);
    let chin = 1.0 - smoothstep(0.8, 2.4, (xy - lm(8) - Vec2::new(0.0, 1.2)).length());
    let tzone = if front {
        forehead.max(nose).max(0.8 * chin)
    } else {
        0.0
    };
    let gloss = (0.25 + 0.5 * tzone) * (1.0 - paint.lip) + paint.lip;
    let wet = eyes
        .iter()
        .map(|&(c, r)| {
            let gap = (p - c).length() - r;
            let below = smoothstep(-0.2 * r, -0.4 * r, p.y - c.y);
            (1.0 - smoothstep(0.02, 0.16, gap)) * below * if p.z > c.z { 1.0 } else { 0.0 }
        })
        .fold(0.0, f32::max);
    let wet = if FACE.contains(&v) { wet } else { 0.0 };
    let q = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    // The painted hair reaches 0.95 of the hair colour: that is full hair.
    [q(paint.hair / 0.95), q(paint.brow), q(gloss), q(wet)]
}

/// The teeth's colour at their biting edges, as a share of the body's: the
/// enamel there has no dentin behind it and lets the dark of the mouth
/// through, greyer and bluer (`srgb(180, 184, 192)` over the body's
/// `srgb(222, 214, 194)`, linear channel by channel).
const ENAMEL_EDGE: Vec3 = Vec3::new(0.625, 0.713, 0.977);

/// How far each of the teeth's vertices lies within its tooth's biting
/// edge, 0 to 1: full within 0.3 mm of the lowest point of the upper teeth
/// about it (within 2.5 mm across), or of the highest of the lower teeth
/// (those `jawOpen` moves), none from 1.5 mm. Only the front teeth show
/// it: the back ones are darkened by depth.
fn incisal_edges(kit: &Kit, teeth: &PartMesh) -> Vec<f32> {
    let base = &kit.neutral.positions;
    let jaw = kit.shapes.get("jawOpen");
    // Each tooth vertex's position and row (true: the lower).
    let teeth: Vec<(Vec3, bool)> = teeth
        .kit_vertices
        .iter()
        .map(|&v| (base[v], jaw.is_some_and(|j| rides_jaw(kit, j, v))))
        .collect();
    teeth
        .iter()
        .map(|&(p, lower)| {
            let down = if lower { -1.0 } else { 1.0 };
            // The edge: the furthest the same row of teeth reaches about
            // p, toward the other row.
            let edge = teeth
                .iter()
                .filter(|&&(q, row)| {
                    row == lower && Vec2::new(q.x - p.x, q.z - p.z).length() < 0.25
                })
                .map(|(q, _)| q.y * down)
                .fold(p.y * down, f32::min);
            1.0 - smoothstep(0.03, 0.15, p.y * down - edge)
        })
        .collect()
}

/// Colours of the rigid parts; `eye` is the eyeball's centre and axis.
fn part_colour(kit: &Kit, part: &str, v: usize, eye: (Vec3, Vec3)) -> Vec3 {
    let p = kit.neutral.positions[v];
    match part {
        // Gums and tongue darken with depth behind the front teeth (the
        // kit's mouth runs from 10.8 cm forward to 1 cm), on top of the
        // baked occlusion: light reaches the back of a mouth through the
        // lips only.
        "Mouth" => {
            srgb(188, 96, 98).lerp(srgb(150, 70, 74), smoothstep(-3.0, -4.5, p.y))
                * (1.0 - 0.7 * smoothstep(10.0, 5.0, p.z))
        }
        // Teeth are not white: an ivory that greys toward the molars.
        "Teeth" => srgb(222, 214, 194) * (1.0 - 0.6 * smoothstep(10.2, 7.0, p.z)),
        "Lashes" => srgb(36, 26, 22),
        _ => {
            // Eyeballs: the pupil, a grey-blue iris with a dark limbal
            // ring, white beyond, a little pink toward the corners; angles
            // from the eye's own axis (it looks 13° outward).
            let off = (p - eye.0).normalize_or(Vec3::Z);
            let angle = off.dot(eye.1).clamp(-1.0, 1.0).acos().to_degrees();
            let pupil = 1.0 - smoothstep(8.5, 10.0, angle);
            let limbus = smoothstep(23.0, 25.5, angle);
            let white = smoothstep(26.0, 28.0, angle);
            let iris = srgb(92, 118, 148).lerp(srgb(62, 88, 124), smoothstep(10.0, 22.0, angle));
            let sclera =
                srgb(238, 234, 228).lerp(srgb(222, 186, 178), smoothstep(50.0, 90.0, angle));
            // The back of the ball, seen through the pupil's opening, dark.
            let back = smoothstep(130.0, 150.0, angle);
            iris.lerp(srgb(44, 38, 32), limbus)
                .lerp(sclera, white)
                .lerp(srgb(6, 6, 8), pupil.max(back))
        }
    }
}

fn arr(v: &[Vec3]) -> Vec<[f32; 3]> {
    v.iter().map(|v| v.to_array()).collect()
}

/// One blendshape of one part: the vertices it moves and by how much.
struct Target {
    name: &'static str,
    indices: Vec<u32>,
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
}

/// Builds the bundled head's GLB bytes from the kit.
pub fn build_glb(kit: &Kit) -> Result<Vec<u8>, String> {
    build(kit, true)
}

/// The head with every triangle, the ones no view sees too (to check the
/// culling against).
pub fn build_glb_whole(kit: &Kit) -> Result<Vec<u8>, String> {
    build(kit, false)
}

fn build(kit: &Kit, cull: bool) -> Result<Vec<u8>, String> {
    let parts = part_meshes(kit)?;
    let part = |name: &str| parts.iter().find(|p| p.name == name).expect("part");
    let tongue = tongue_weights(kit, part("Mouth"), part("Teeth"))?;
    let lash_roots = lash_roots(kit, part("Lashes"), part("Skin"));
    let fields: Vec<(&'static str, Vec<Vec3>)> = SHAPE_NAMES
        .iter()
        .map(|n| Ok((*n, shape_field(kit, n, &tongue)?)))
        .collect::<Result<_, String>>()?;
    // Pass 1: every part whole, at rest and under each shape, with the
    // normals of the whole part (so culling below leaves the shading of
    // what remains as it was).
    // The eyeballs' centres and radii (half their width), centimetres.
    let eyes: Vec<(Vec3, f32)> = ["Eye_L", "Eye_R"]
        .iter()
        .map(|name| {
            let p = part(name);
            let (lo, hi) = point_bounds(p.kit_vertices.iter().map(|&v| &kit.neutral.positions[v]));
            ((lo + hi) * 0.5, (hi.x - lo.x) * 0.5)
        })
        .collect();
    let mut geometry: Vec<Geometry> = parts
        .iter()
        .map(|part| part_geometry(kit, part, &fields, &lash_roots, &eyes))
        .collect();
    bake_occlusion(&mut geometry, &parts);
    if let Some(skin) = parts.iter().position(|p| p.name == "Skin") {
        geometry[skin].opening = lips_opening(kit, &parts[skin])?;
    }
    let lip_gap = lip_gap(kit, &fields);
    // Pass 2: the triangles some view can see.
    let visible = if cull {
        visible_triangles(&parts, &geometry)
    } else {
        parts
            .iter()
            .map(|p| vec![true; p.indices.len() / 3])
            .collect()
    };
    // Pass 3: what is seen, packed.
    Ok(pack(&parts, &geometry, &visible, &fields, &lip_gap))
}

/// One part in full, before culling: node-local positions and normals at
/// rest, linear colours and, for every shape, the moved positions and their
/// normals.
struct Geometry {
    /// The node's origin in rig space: the pivot, the eye's centre, or zero
    /// for the skin.
    origin: Vec3,
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    /// Linear colours, before the occlusion is baked in.
    colors: Vec<Vec3>,
    /// The skin's colours beneath the painted hair and brows, and the
    /// look masks (skin and lashes; empty for the other parts).
    beneath: Vec<Vec3>,
    masks: Vec<[u8; 4]>,
    /// The mouth and teeth: their colours (occlusion baked in) when the
    /// lips nearly meet over a dropped jaw (`_NARROW`; empty for the
    /// other parts). `colors` are those of the mouth open wide.
    narrow: Vec<Vec3>,
    /// Per vertex of `narrow`: the share of the way from the narrow gap to
    /// the wide one at which its colours are the wide ones (`_NARROW`'s
    /// alpha).
    narrow_span: Vec<f32>,
    /// The skin: its vertices along the lips' inner contour, where the
    /// mouth shows through (`extras.lipsOpening`; empty for the other
    /// parts).
    opening: Vec<u32>,
    shapes: Vec<(Vec<Vec3>, Vec<Vec3>)>,
}

/// Pass 1 for one part: its geometry at rest and under each of `fields`
/// (the shapes' displacements, centimetres), with the lashes drawn toward
/// their roots; `eyes` are the eyeballs' centres and radii (for the wet
/// line of the skin's look masks).
fn part_geometry(
    kit: &Kit,
    part: &PartMesh,
    fields: &[(&'static str, Vec<Vec3>)],
    lash_roots: &BTreeMap<usize, usize>,
    eyes: &[(Vec3, f32)],
) -> Geometry {
    let is_eye = part.name.starts_with("Eye");
    let eye_axis = if is_eye {
        eye_axis(kit, part)
    } else {
        (Vec3::ZERO, Vec3::Z)
    };
    let centre_cm = eye_axis.0;
    // Node-local origin: the pivot, or the eye's centre.
    let origin = if part.name == "Skin" {
        Vec3::ZERO
    } else if is_eye {
        centre_cm * SCALE
    } else {
        PIVOT
    };
    // A vertex of the part, moved by `field` (centimetres) or not: lashes
    // are drawn toward their roots on the lid.
    let at = |v: usize, field: Option<&[Vec3]>| -> Vec3 {
        let moved = |u: usize| kit.neutral.positions[u] + field.map_or(Vec3::ZERO, |f| f[u]);
        let p = match lash_roots.get(&v) {
            Some(&r) if part.name == "Lashes" => moved(r) + (moved(v) - moved(r)) * LASH_LENGTH,
            _ => moved(v),
        };
        p * SCALE - origin
    };
    let positions: Vec<Vec3> = part.kit_vertices.iter().map(|&v| at(v, None)).collect();
    // Eyeballs shade as the sphere of their cornea (normals from the
    // centre), so the key light and the catch light sit on a curved,
    // wet surface rather than on the flat iris under it.
    let normals = if is_eye {
        positions.iter().map(|p| p.normalize_or(Vec3::Z)).collect()
    } else {
        welded_normals(&positions, &part.indices)
    };
    let inside = if is_eye {
        inside_vertices(&part.indices, &positions)
    } else {
        Default::default()
    };
    let paints: Vec<SkinPaint> = if part.name == "Skin" {
        part.kit_vertices
            .iter()
            .map(|&v| skin_colour(kit, v))
            .collect()
    } else {
        Vec::new()
    };
    let masks: Vec<[u8; 4]> = match part.name {
        "Skin" => part
            .kit_vertices
            .iter()
            .zip(&paints)
            .map(|(&v, paint)| skin_look(kit, v, paint, eyes))
            .collect(),
        // Lashes: how far along the lash, root to tip.
        "Lashes" => {
            let base = &kit.neutral.positions;
            let length = |v: &usize| (base[*v] - base[lash_roots[v]]).length();
            let longest = part.kit_vertices.iter().map(length).fold(1e-6, f32::max);
            part.kit_vertices
                .iter()
                .map(|v| [(length(v) / longest * 255.0).round() as u8, 0, 0, 0])
                .collect()
        }
        _ => Vec::new(),
    };
    let beneath: Vec<Vec3> = paints.iter().map(|p| p.beneath).collect();
    let edges = if part.name == "Teeth" {
        incisal_edges(kit, part)
    } else {
        Vec::new()
    };
    let colors: Vec<Vec3> = part
        .kit_vertices
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            if part.name == "Skin" {
                paints[i].colour
            } else if inside.contains(&i) {
                // The lining seen through the pupil.
                srgb(6, 6, 8)
            } else {
                let c = part_colour(kit, part.name, v, eye_axis);
                match edges.get(i) {
                    Some(&e) => c * Vec3::ONE.lerp(ENAMEL_EDGE, e),
                    None => c,
                }
            }
        })
        .collect();
    let shapes = if is_eye {
        Vec::new()
    } else {
        fields
            .iter()
            .map(|(_, field)| {
                let moved: Vec<Vec3> = part
                    .kit_vertices
                    .iter()
                    .map(|&v| at(v, Some(field)))
                    .collect();
                let moved_normals = welded_normals(&moved, &part.indices);
                (moved, moved_normals)
            })
            .collect()
    };
    Geometry {
        origin,
        positions,
        normals,
        colors,
        beneath,
        masks,
        narrow: Vec::new(),
        narrow_span: Vec::new(),
        opening: Vec::new(),
        shapes,
    }
}

/// An eyeball's centre (the middle of its bounds, kit centimetres) and its
/// axis: toward the front bulge (cornea and iris), the vertices within 1 mm
/// of the farthest from the centre.
fn eye_axis(kit: &Kit, part: &PartMesh) -> (Vec3, Vec3) {
    let (lo, hi) = point_bounds(part.kit_vertices.iter().map(|&v| &kit.neutral.positions[v]));
    let centre_cm = (lo + hi) * 0.5;
    let off: Vec<Vec3> = part
        .kit_vertices
        .iter()
        .map(|&v| kit.neutral.positions[v] - centre_cm)
        .collect();
    let far = off.iter().map(|o| o.length()).fold(0.0, f32::max);
    let front: Vec3 = off.iter().filter(|o| o.length() > far - 0.1).copied().sum();
    (centre_cm, front.normalize_or(Vec3::Z))
}

/// The mouth's occlusion is baked at two openings of the lips, and the
/// renderer blends between them by the lips' gap (`lipGap`): wide, the jaw
/// dropped and the lips parted (the front teeth in the light) ...
const WIDE_POSE: [(&str, f32); 2] = [("AU26_JawDrop", 0.7), ("AU25_LipsPart", 1.0)];
/// ... and narrow, the jaw dropped with the lips nearly together (`still
/// --weights jawOpen=0.4`), where the light reaches the tongue and the
/// floor of the mouth through a slit only.
const NARROW_POSE: [(&str, f32); 1] = [("AU26_JawDrop", 0.4)];

/// Bakes ambient occlusion into the colours: the skin, lashes and eyes at
/// rest; the mouth and teeth with the jaw dropped and the lips parted, as
/// they are whenever they are seen (at rest they lie in the dark), and for
/// the mouth and teeth a second set (`Geometry::narrow`) with the lips
/// nearly together.
fn bake_occlusion(geometry: &mut [Geometry], parts: &[PartMesh]) {
    let at_rest = occlusion_when_posed(geometry, parts, &[]);
    let mouth_open = occlusion_when_posed(geometry, parts, &WIDE_POSE);
    let mouth_narrow = occlusion_when_posed(geometry, parts, &NARROW_POSE);
    for ((g, part), ((rest, open), narrow)) in geometry
        .iter_mut()
        .zip(parts)
        .zip(at_rest.iter().zip(&mouth_open).zip(&mouth_narrow))
    {
        // Inside the mouth, mostly the open mouth's occlusion, a little of
        // the closed one's: a mouth is seldom as wide open as that bake.
        let (rest_share, floor) = match part.name {
            "Mouth" => (0.3, 0.12),
            "Teeth" => (0.3, 0.22),
            "Skin" => (1.0, 0.3),
            "Lashes" => (1.0, 1.0),
            _ => (1.0, 0.45),
        };
        // Through the slit: the narrow pose's occlusion alone, over a floor
        // low enough that the cavity reads dark (Cycles shows it nearly
        // black).
        let narrow_floor = match part.name {
            "Mouth" => Some(0.03),
            "Teeth" => Some(0.06),
            _ => None,
        };
        // Depth behind the part's front (metres), for the mouth and teeth.
        let depth: Vec<f32> = {
            let front = g.positions.iter().map(|p| p.z).fold(f32::MIN, f32::max);
            g.positions.iter().map(|p| front - p.z).collect()
        };
        if let Some(f) = narrow_floor {
            // Behind the slit the light falls off faster than the bake's
            // maps resolve (the lips lie within the few millimetres its
            // bias lets pass): from the part's front, a twentieth of it is
            // left 1.4 cm back (the corner teeth, the floor of the mouth;
            // Cycles shows them black through a jaw drop's slit).
            g.narrow = g
                .colors
                .iter()
                .zip(narrow)
                .zip(&depth)
                .map(|((c, a), d)| {
                    let behind = 1.0 - 0.95 * smoothstep(0.002, 0.014, *d);
                    *c * (f + (1.0 - f) * a) * behind
                })
                .collect();
            // How far the lips must part before a vertex takes the wide
            // bake's colours, as a share of the way from the narrow gap to
            // the wide one: the front teeth stand in the open once the
            // lips clear them (lips parted over closed teeth show them
            // lit), the back of the mouth only as the gap widens.
            g.narrow_span = depth
                .iter()
                .map(|d| 0.25 + 0.75 * smoothstep(0.002, 0.02, *d))
                .collect();
        }
        // The wide-open mouth: the hemisphere the bake integrates lets in
        // more than the lights do, which reach the back of the mouth only
        // through the opening (Cycles shows the tongue and the side teeth
        // near black behind lit front teeth): a falloff with the depth
        // behind the front, to a tenth 3 cm back for the tongue and the
        // gums, under a sixth 1.8 cm back for the teeth.
        let wide_behind = |d: f32| match part.name {
            "Mouth" => 1.0 - 0.9 * smoothstep(0.0, 0.03, d),
            "Teeth" => 1.0 - 0.85 * smoothstep(0.001, 0.018, d),
            _ => 1.0,
        };
        let occlusion: Vec<f32> = rest
            .iter()
            .zip(open)
            .zip(&depth)
            .map(|((r, o), d)| {
                (floor + (1.0 - floor) * (rest_share * r + (1.0 - rest_share) * o))
                    * wide_behind(*d)
            })
            .collect();
        // The colours and, for the skin, the colours beneath its paint.
        for colours in [&mut g.colors, &mut g.beneath] {
            for (c, a) in colours.iter_mut().zip(&occlusion) {
                *c *= *a;
            }
        }
    }
}

/// The skin's vertices (its own indices) along the lips' inner contour, the
/// line where the lips meet or part, through which alone the mouth and
/// teeth can be seen: the shortest paths over the skin's edges from each
/// inner lip landmark (60 to 67, the corners 60 and 64) to the next, round
/// the mouth. The renderer lets the key light into the mouth only within
/// it (`src/render/lips.rs`).
fn lips_opening(kit: &Kit, skin: &PartMesh) -> Result<Vec<u32>, String> {
    let base = &kit.neutral.positions;
    let n = skin.kit_vertices.len();
    let local = |kit_vertex: usize| {
        skin.kit_vertices
            .binary_search(&kit_vertex)
            .map(|i| i as u32)
            .map_err(|_| format!("inner lip landmark vertex {kit_vertex} is not on the skin"))
    };
    let at = |v: u32| base[skin.kit_vertices[v as usize]];
    let mut next: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in skin.indices.chunks_exact(3) {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            next[a as usize].push(b);
            next[b as usize].push(a);
        }
    }
    let landmarks: Vec<u32> = (60..68)
        .map(|i| local(kit.landmarks[i]))
        .collect::<Result<_, _>>()?;
    let mut ring: Vec<u32> = Vec::new();
    for (k, &from) in landmarks.iter().enumerate() {
        let to = landmarks[(k + 1) % landmarks.len()];
        // Dijkstra over edge lengths, from `from` until `to` is settled.
        let mut dist = vec![f32::INFINITY; n];
        let mut prev = vec![u32::MAX; n];
        let mut heap = std::collections::BinaryHeap::new();
        dist[from as usize] = 0.0;
        heap.push((std::cmp::Reverse(0u64), from));
        while let Some((std::cmp::Reverse(key), v)) = heap.pop() {
            let d = f64::from_bits(key) as f32;
            if v == to {
                break;
            }
            if d > dist[v as usize] {
                continue;
            }
            for &w in &next[v as usize] {
                let nd = d + (at(w) - at(v)).length();
                if nd < dist[w as usize] {
                    dist[w as usize] = nd;
                    prev[w as usize] = v;
                    heap.push((std::cmp::Reverse((nd as f64).to_bits()), w));
                }
            }
        }
        if prev[to as usize] == u32::MAX && to != from {
            let (a, b) = (60 + k, 60 + (k + 1) % 8);
            return Err(format!(
                "no path over the skin between inner lip landmarks {a} and {b}"
            ));
        }
        let mut path = vec![to];
        let mut v = to;
        while v != from {
            v = prev[v as usize];
            path.push(v);
        }
        path.reverse();
        // Each landmark once: the path's end is the next one's start.
        ring.extend(&path[..path.len() - 1]);
    }
    Ok(ring)
}

/// How the lips' gap follows the shapes, for the renderer's blend of the
/// mouth's two bakes (the mouth and teeth meshes' `lipGap` extras): the
/// vertical gap at the midline between the inner lip contour's top and
/// bottom middle (landmarks 62 and 66), in metres, at rest and what each
/// shape at weight 1 adds to it (the shapes are linear, so under any
/// weights the gap is the rest plus their weighted sum), and the gaps of
/// the two poses the bakes are made at.
fn lip_gap(kit: &Kit, fields: &[(&'static str, Vec<Vec3>)]) -> serde_json::Value {
    let (top, bottom) = (kit.landmarks[62], kit.landmarks[66]);
    let base = &kit.neutral.positions;
    // Metres, to 0.01 mm.
    let m = |cm: f32| (cm as f64 * 1e3).round() / 1e5;
    let rest = base[top].y - base[bottom].y;
    let deltas: Vec<(&str, f32)> = fields
        .iter()
        .map(|(name, f)| (*name, f[top].y - f[bottom].y))
        .collect();
    let at = |pose: &[(&str, f32)]| {
        rest + pose
            .iter()
            .map(|(n, w)| {
                deltas
                    .iter()
                    .find(|(s, _)| s == n)
                    .map_or(0.0, |(_, d)| d * w)
            })
            .sum::<f32>()
    };
    let shapes: serde_json::Map<String, serde_json::Value> = deltas
        .iter()
        .filter(|(_, d)| m(*d) != 0.0)
        .map(|(n, d)| (n.to_string(), json!(m(*d))))
        .collect();
    json!({
        "rest": m(rest),
        "narrow": m(at(&NARROW_POSE)),
        "wide": m(at(&WIDE_POSE)),
        "shapes": shapes,
    })
}

/// The ambient occlusion of every part's vertices with the shapes set to
/// `weights` (by canonical name).
fn occlusion_when_posed(
    geometry: &[Geometry],
    parts: &[PartMesh],
    weights: &[(&str, f32)],
) -> Vec<Vec<f32>> {
    let posed: Vec<(Vec<Vec3>, Vec<Vec3>)> = geometry
        .iter()
        .map(|g| {
            let mut p: Vec<Vec3> = g.positions.iter().map(|p| *p + g.origin).collect();
            let mut n = g.normals.clone();
            for &(name, w) in weights {
                let Some(i) = SHAPE_NAMES.iter().position(|s| *s == name) else {
                    continue;
                };
                if let Some((mp, mn)) = g.shapes.get(i) {
                    for (k, (q, m)) in p.iter_mut().zip(n.iter_mut()).enumerate() {
                        *q += (mp[k] - g.positions[k]) * w;
                        *m = (*m + (mn[k] - g.normals[k]) * w).normalize_or(*m);
                    }
                }
            }
            (p, n)
        })
        .collect();
    let meshes: Vec<occlusion::Mesh> = posed
        .iter()
        .zip(parts)
        .map(|((p, n), part)| occlusion::Mesh {
            positions: p,
            normals: n,
            indices: &part.indices,
        })
        .collect();
    occlusion::ambient_occlusion(&meshes)
}

/// Pass 2: per part, which triangles some view sees, at rest or under a
/// shape. The eyeballs stay whole: a rig's eye turns about the middle of
/// its bounds, which their hidden backs hold in place.
fn visible_triangles(parts: &[PartMesh], geometry: &[Geometry]) -> Vec<Vec<bool>> {
    let world: Vec<(Vec<Vec3>, Vec<Vec<Vec3>>)> = geometry
        .iter()
        .map(|g| {
            let to_world = |v: &[Vec3]| v.iter().map(|p| *p + g.origin).collect::<Vec<_>>();
            (
                to_world(&g.positions),
                g.shapes.iter().map(|(m, _)| to_world(m)).collect(),
            )
        })
        .collect();
    let cull_parts: Vec<cull::CullPart> = parts
        .iter()
        .zip(&world)
        .zip(geometry)
        .map(|((part, (positions, shapes)), g)| cull::CullPart {
            positions,
            shapes,
            indices: &part.indices,
            kind: match part.name {
                "Skin" => cull::Kind::Skin,
                n if n.starts_with("Eye") => cull::Kind::Eye { centre: g.origin },
                _ => cull::Kind::Head,
            },
        })
        .collect();
    let mut visible = cull::visible_triangles(&cull_parts);
    for (seen, part) in visible.iter_mut().zip(parts) {
        if part.name.starts_with("Eye") {
            seen.fill(true);
        }
    }
    visible
}

/// Pass 3: the seen triangles of every part packed into the GLB, with the
/// node tree (body, head pivot, the parts, the camera), the neck skin, the
/// material and the camera; `lip_gap` goes with the mouth's narrow colours.
fn pack(
    parts: &[PartMesh],
    geometry: &[Geometry],
    visible: &[Vec<bool>],
    fields: &[(&'static str, Vec<Vec3>)],
    lip_gap: &serde_json::Value,
) -> Vec<u8> {
    let mut b = GlbBuilder::default();
    let mut meshes = Vec::new();
    let mut nodes = vec![
        json!({ "name": "Body", "children": [1] }),
        json!({ "name": "HeadPivot", "translation": PIVOT.to_array(), "children": [] }),
    ];
    for ((part, g), seen) in parts.iter().zip(geometry).zip(visible) {
        meshes.push(pack_part(&mut b, part, g, seen, fields, lip_gap));
        let mesh_index = meshes.len() - 1;
        let node_index = nodes.len();
        if part.name == "Skin" {
            nodes.push(json!({ "name": "Skin", "mesh": mesh_index, "skin": 0 }));
        } else {
            let mut node = json!({ "name": part.name, "mesh": mesh_index });
            if part.name.starts_with("Eye") {
                node["translation"] = json!((g.origin - PIVOT).to_array());
            }
            nodes.push(node);
            nodes[1]["children"]
                .as_array_mut()
                .expect("children")
                .push(json!(node_index));
        }
    }
    let skin_node = nodes
        .iter()
        .position(|n| n["name"] == "Skin")
        .expect("skin node");
    nodes.push(json!({ "name": "Camera", "camera": 0, "translation": CAMERA_POSITION.to_array() }));
    let camera_node = nodes.len() - 1;
    let ibm = b.mat4s(&[
        glam::Mat4::IDENTITY.to_cols_array(),
        glam::Mat4::from_translation(-PIVOT).to_cols_array(),
    ]);
    let doc = json!({
        "asset": {
            "version": "2.0",
            "generator": "headmotion make-head (from ICT-FaceKit)",
            "copyright": "Face model: ICT-FaceKit, (c) 2020 USC Institute for Creative Technologies, MIT licence; converted by headmotion",
        },
        "scene": 0,
        "scenes": [{ "name": "Scene", "nodes": [0, skin_node, camera_node] }],
        "nodes": nodes,
        "meshes": meshes,
        "skins": [{ "name": "Neck", "joints": [0, 1], "inverseBindMatrices": ibm }],
        "materials": [{
            "name": "Skin",
            "pbrMetallicRoughness": {
                "baseColorFactor": [1.0, 1.0, 1.0, 1.0],
                "metallicFactor": 0.0,
                "roughnessFactor": 0.6,
            },
        }],
        "cameras": [{
            "name": "Camera",
            "type": "perspective",
            "perspective": { "yfov": CAMERA_YFOV, "aspectRatio": 1.0, "znear": 0.05, "zfar": 5.0 },
        }],
    });
    b.finish(doc)
}

/// One part's mesh: its seen triangles over the vertices they use, the
/// vertex colours, the neck skin's joints and weights (skin only) and the
/// sparse morph targets of the shapes that move it; the mouth and teeth
/// also their colours when the lips nearly meet (`_NARROW`, alpha the
/// share of the gaps' range over which a vertex turns to its wide
/// colours) and how the lips' gap follows the shapes (`extras.lipGap`).
fn pack_part(
    b: &mut GlbBuilder,
    part: &PartMesh,
    g: &Geometry,
    seen: &[bool],
    fields: &[(&'static str, Vec<Vec3>)],
    lip_gap: &serde_json::Value,
) -> serde_json::Value {
    let kept: Vec<u32> = part
        .indices
        .chunks_exact(3)
        .zip(seen)
        .filter(|(_, s)| **s)
        .flat_map(|(t, _)| t.iter().copied())
        .collect();
    let mut used: Vec<u32> = kept.clone();
    used.sort_unstable();
    used.dedup();
    let mut new_index = vec![u32::MAX; g.positions.len()];
    for (i, &v) in used.iter().enumerate() {
        new_index[v as usize] = i as u32;
    }
    let indices: Vec<u32> = kept.iter().map(|&v| new_index[v as usize]).collect();
    let pick = |v: &[Vec3]| used.iter().map(|&u| v[u as usize]).collect::<Vec<_>>();
    let positions = pick(&g.positions);
    let normals = pick(&g.normals);
    let colors: Vec<[u8; 4]> = used.iter().map(|&u| rgba8(g.colors[u as usize])).collect();
    let targets: Vec<Target> = fields
        .iter()
        .zip(&g.shapes)
        .filter_map(|((name, _), (moved, moved_normals))| {
            sparse_target(
                name,
                &pick(moved),
                &pick(moved_normals),
                &positions,
                &normals,
            )
        })
        .collect();
    let pos = b.vec3(&arr(&positions), true);
    let nrm = b.vec3(&arr(&normals), false);
    let col = b.rgba8(&colors);
    let idx = b.indices(&indices);
    let mut prim = json!({
        "attributes": { "POSITION": pos, "NORMAL": nrm, "COLOR_0": col },
        "indices": idx,
        "material": 0,
        "mode": 4,
    });
    if !g.masks.is_empty() {
        let masks: Vec<[u8; 4]> = used.iter().map(|&u| g.masks[u as usize]).collect();
        prim["attributes"]["_LOOK"] = json!(b.rgba8(&masks));
    }
    if !g.beneath.is_empty() {
        let beneath: Vec<[u8; 4]> = used.iter().map(|&u| rgba8(g.beneath[u as usize])).collect();
        prim["attributes"]["_SKIN"] = json!(b.rgba8(&beneath));
    }
    if !g.narrow.is_empty() {
        let narrow: Vec<[u8; 4]> = used
            .iter()
            .map(|&u| {
                let mut c = rgba8(g.narrow[u as usize]);
                c[3] = (g.narrow_span[u as usize].clamp(0.0, 1.0) * 255.0).round() as u8;
                c
            })
            .collect();
        prim["attributes"]["_NARROW"] = json!(b.rgba8(&narrow));
    }
    if part.name == "Skin" {
        let weights: Vec<[f32; 4]> = positions
            .iter()
            .map(|p| {
                let w = neck_weight(p.y);
                [1.0 - w, w, 0.0, 0.0]
            })
            .collect();
        let joints = vec![[0u8, 1, 0, 0]; positions.len()];
        prim["attributes"]["JOINTS_0"] = json!(b.joints_u8(&joints));
        prim["attributes"]["WEIGHTS_0"] = json!(b.vec4(&weights));
    }
    if !targets.is_empty() {
        let count = positions.len();
        prim["targets"] = json!(targets
            .iter()
            .map(|t| {
                let p = b.sparse_vec3(count, &t.indices, &arr(&t.positions));
                let n = b.sparse_vec3(count, &t.indices, &arr(&t.normals));
                json!({ "POSITION": p, "NORMAL": n })
            })
            .collect::<Vec<_>>());
    }
    let names: Vec<&str> = targets.iter().map(|t| t.name).collect();
    let mut mesh = json!({ "name": part.name, "primitives": [prim] });
    if !names.is_empty() {
        mesh["weights"] = json!(vec![0.0; names.len()]);
        mesh["extras"] = json!({ "targetNames": names });
    }
    if !g.narrow.is_empty() {
        mesh["extras"]["lipGap"] = lip_gap.clone();
    }
    if !g.opening.is_empty() {
        // The opening's vertices as packed, those on seen triangles.
        let opening: Vec<u32> = g
            .opening
            .iter()
            .map(|&v| new_index[v as usize])
            .filter(|&v| v != u32::MAX)
            .collect();
        mesh["extras"]["lipsOpening"] = json!(opening);
    }
    mesh
}

/// The shape `name` as a sparse target: the vertices whose position or
/// normal it moves by more than [`DISPLACEMENT_EPS`] or [`NORMAL_EPS`];
/// `None` when it moves none.
fn sparse_target(
    name: &'static str,
    moved: &[Vec3],
    moved_normals: &[Vec3],
    positions: &[Vec3],
    normals: &[Vec3],
) -> Option<Target> {
    let mut t = Target {
        name,
        indices: Vec::new(),
        positions: Vec::new(),
        normals: Vec::new(),
    };
    for i in 0..moved.len() {
        let dp = moved[i] - positions[i];
        let dn = moved_normals[i] - normals[i];
        if dp.length() > DISPLACEMENT_EPS || dn.length() > NORMAL_EPS {
            t.indices.push(i as u32);
            t.positions.push(dp);
            t.normals.push(dn);
        }
    }
    (!t.indices.is_empty()).then_some(t)
}
