//! The USD export, as `.usda` text written here (no maintained Rust crate
//! writes USD; the text format is documented and stable, and the tests read
//! every file back through Pixar's own `pxr` library). Two forms:
//!
//! - [`usd_stage`]: a self-contained stage — the rig's meshes with their
//!   morph targets as UsdSkel `BlendShape`s, a skeleton (`Root`, `Root/Head`
//!   at the neck pivot, an eye joint per eye), skin bindings, one
//!   `UsdPreviewSurface` material per part, and the `SkelAnimation`.
//! - [`usd_animation`]: the `SkelAnimation` alone, as the default prim of
//!   its layer, for a studio to compose onto its own asset: UsdSkel maps an
//!   animation onto a skeleton by joint path and blend-shape name, so the
//!   names are chosen by flag (canonical, ARKit, a rig's own).
//!
//! Both state `upAxis = "Y"` and `metersPerUnit = 1` (DESIGN.md's axes and
//! units, so points and rotations are written as they are), and time code
//! k is frame k at `timeCodesPerSecond = framesPerSecond = fps`; an NTSC
//! rate is also kept as its exact fraction in the layer's
//! `customLayerData`. Joint rotations follow the head-pose convention (the
//! head joint turns about the pivot by `q_y(yaw) q_x(pitch) q_z(roll)`; the
//! eye joints by the gaze, inside the head); translations and scales are
//! the rest pose.

use super::take::{ShapeNaming, Take};
use super::ExportError;
use crate::face::{AlphaMode, Attach, Part, Rig};
use crate::track::{FrameRate, Track};
use glam::{Mat4, Quat, Vec3};
use std::fmt::Write;

/// The skeleton every export uses: joint paths, rest transforms (local)
/// and bind transforms (in the stage's space).
struct Skeleton {
    joints: Vec<String>,
    rest: Vec<Mat4>,
    bind: Vec<Mat4>,
    /// Eye joints: (centre, joint index), one per distinct eye centre.
    eyes: Vec<(Vec3, usize)>,
}

const ROOT: usize = 0;
const HEAD: usize = 1;

impl Skeleton {
    fn of(rig: &Rig) -> Skeleton {
        let mut centres: Vec<Vec3> = Vec::new();
        for p in &rig.parts {
            if let Attach::Eye { centre } = p.attach {
                if !centres.iter().any(|c| c.distance(centre) < 1e-6) {
                    centres.push(centre);
                }
            }
        }
        // The subject's left (+X) first.
        centres.sort_by(|a, b| b.x.total_cmp(&a.x));
        let names: Vec<String> = if centres.len() == 2 && centres[0].x > 0.0 && centres[1].x < 0.0 {
            vec!["LeftEye".into(), "RightEye".into()]
        } else {
            (1..=centres.len()).map(|i| format!("Eye{i}")).collect()
        };
        let mut s = Skeleton {
            joints: vec!["Root".into(), "Root/Head".into()],
            rest: vec![Mat4::IDENTITY, Mat4::from_translation(rig.pivot)],
            bind: vec![Mat4::IDENTITY, Mat4::from_translation(rig.pivot)],
            eyes: Vec::new(),
        };
        for (c, name) in centres.into_iter().zip(names) {
            s.eyes.push((c, s.joints.len()));
            s.joints.push(format!("Root/Head/{name}"));
            s.rest.push(Mat4::from_translation(c - rig.pivot));
            s.bind.push(Mat4::from_translation(c));
        }
        s
    }

    /// The joint that carries a rigid part.
    fn joint_of(&self, part: &Part) -> usize {
        match part.attach {
            Attach::Static => ROOT,
            Attach::Head => HEAD,
            Attach::Eye { centre } => self
                .eyes
                .iter()
                .min_by(|a, b| a.0.distance(centre).total_cmp(&b.0.distance(centre)))
                .map_or(HEAD, |e| e.1),
        }
    }
}

/// The layer's metadata: axes, units, the time range and rate.
fn header(out: &mut String, default_prim: &str, frames: usize, fps: FrameRate, doc: &str) {
    const CONVENTION: &str = "head joint R = Ry(yaw) Rx(pitch) Rz(roll) about the neck pivot; +pitch face down, +yaw toward the subject's left, +roll toward the subject's right shoulder; +Y up, face along +Z, metres; time code k = frame k at t = k / fps";
    let rate = fps.as_f64();
    let doc = quote_free(doc);
    let last = frames.saturating_sub(1);
    let _ = write!(
        out,
        "#usda 1.0\n(\n    customLayerData = {{\n        string headmotionConvention = \"{CONVENTION}\"\n        string headmotionFrameRate = \"{fps}\"\n    }}\n    defaultPrim = \"{default_prim}\"\n    doc = \"{doc}\"\n    endTimeCode = {last}\n    framesPerSecond = {rate}\n    metersPerUnit = 1\n    startTimeCode = 0\n    timeCodesPerSecond = {rate}\n    upAxis = \"Y\"\n)\n\n",
    );
}

/// A self-contained stage: the rig `rig` (named `rig_name` in messages)
/// with the animation of `track` at `fps`. Blend shapes go by the rig's
/// own names, driven as `render` drives them.
pub fn usd_stage(
    rig: &Rig,
    rig_name: &str,
    track: &Track,
    fps: FrameRate,
) -> Result<String, ExportError> {
    if rig.parts.is_empty() {
        return Err(ExportError::new(
            rig_name,
            "the rig has no meshes to export",
        ));
    }
    let has_eyes = rig
        .parts
        .iter()
        .any(|p| matches!(p.attach, Attach::Eye { .. }));
    let take = Take::new(
        track,
        fps,
        &ShapeNaming::Rig(rig.shape_names.clone()),
        !has_eyes,
    );
    let skeleton = Skeleton::of(rig);
    let root = "/Head";
    let mut out = String::new();
    header(
        &mut out,
        "Head",
        take.len(),
        fps,
        "headmotion export: the head rig with its UsdSkel animation",
    );
    let _ = write!(
        out,
        "def SkelRoot \"Head\" (\n    kind = \"component\"\n)\n{{\n"
    );
    let (lo, hi) = rig.bounds();
    let _ = writeln!(out, "    float3[] extent = [{}, {}]", vec3(lo), vec3(hi));
    // The skeleton and its animation.
    let _ = write!(
        out,
        "\n    def Skeleton \"Skeleton\" (\n        prepend apiSchemas = [\"SkelBindingAPI\"]\n    )\n    {{\n"
    );
    let _ = writeln!(
        out,
        "        uniform token[] joints = {}",
        tokens(&skeleton.joints)
    );
    let _ = writeln!(
        out,
        "        uniform matrix4d[] bindTransforms = {}",
        matrices(&skeleton.bind)
    );
    let _ = writeln!(
        out,
        "        uniform matrix4d[] restTransforms = {}",
        matrices(&skeleton.rest)
    );
    let _ = writeln!(out, "        rel skel:animationSource = <{root}/Animation>");
    out.push_str("    }\n\n");
    animation(&mut out, "    ", "Animation", &take, &skeleton);
    // Materials.
    let names = unique_names(rig.parts.iter().map(|p| p.name.as_str()));
    out.push_str("\n    def Scope \"Looks\"\n    {\n");
    for (part, name) in rig.parts.iter().zip(&names) {
        material(&mut out, &format!("{root}/Looks/{name}"), name, part);
    }
    out.push_str("    }\n");
    // Meshes.
    for (part, name) in rig.parts.iter().zip(&names) {
        mesh(&mut out, root, name, part, rig, &skeleton);
    }
    out.push_str("}\n");
    Ok(out)
}

/// An animation-only layer: the `SkelAnimation` of `track` at `fps` as the
/// layer's default prim, with the joints of `rig`'s skeleton (their rest
/// translations from `rig`) and blend shapes named by `naming`.
pub fn usd_animation(rig: &Rig, track: &Track, fps: FrameRate, naming: &ShapeNaming) -> String {
    let take = Take::new(track, fps, naming, true);
    let skeleton = Skeleton::of(rig);
    let mut out = String::new();
    header(
        &mut out,
        "Animation",
        take.len(),
        fps,
        "headmotion export: a UsdSkel animation to bind to a skeleton by joint path and blend-shape name (skel:animationSource)",
    );
    animation(&mut out, "", "Animation", &take, &skeleton);
    out
}

fn animation(out: &mut String, indent: &str, name: &str, take: &Take, skeleton: &Skeleton) {
    let i2 = format!("{indent}    ");
    let _ = write!(out, "{indent}def SkelAnimation \"{name}\"\n{indent}{{\n");
    let _ = writeln!(
        out,
        "{i2}uniform token[] joints = {}",
        tokens(&skeleton.joints)
    );
    let translations: Vec<String> = skeleton
        .rest
        .iter()
        .map(|m| vec3(m.w_axis.truncate()))
        .collect();
    let _ = writeln!(
        out,
        "{i2}float3[] translations = [{}]",
        translations.join(", ")
    );
    let scales = vec!["(1, 1, 1)"; skeleton.joints.len()];
    let _ = writeln!(out, "{i2}half3[] scales = [{}]", scales.join(", "));
    let head = take.head_rotations();
    let eyes = take.eye_rotations();
    let _ = writeln!(out, "{i2}quatf[] rotations.timeSamples = {{");
    for k in 0..take.len() {
        let mut row = vec![quat(Quat::IDENTITY), quat(head[k])];
        row.extend(skeleton.eyes.iter().map(|_| quat(eyes[k])));
        let _ = writeln!(out, "{i2}    {k}: [{}],", row.join(", "));
    }
    let _ = writeln!(out, "{i2}}}");
    let _ = writeln!(
        out,
        "{i2}uniform token[] blendShapes = {}",
        tokens(&take.names)
    );
    let _ = writeln!(out, "{i2}float[] blendShapeWeights.timeSamples = {{");
    for (k, row) in take.weights.iter().enumerate() {
        let _ = writeln!(out, "{i2}    {k}: [{}],", floats(row));
    }
    let _ = writeln!(out, "{i2}}}");
    let _ = writeln!(out, "{indent}}}");
}

/// A `UsdPreviewSurface` reading the part's vertex colours (its
/// `displayColor` primvar, linear as USD expects) and its opacity.
fn material(out: &mut String, path: &str, name: &str, part: &Part) {
    let _ = write!(out, "        def Material \"{name}\"\n        {{\n");
    let _ = writeln!(
        out,
        "            token outputs:surface.connect = <{path}/Surface.outputs:surface>"
    );
    out.push_str("\n            def Shader \"Surface\"\n            {\n");
    out.push_str("                uniform token info:id = \"UsdPreviewSurface\"\n");
    let _ = writeln!(
        out,
        "                color3f inputs:diffuseColor.connect = <{path}/Color.outputs:result>"
    );
    match part.alpha {
        AlphaMode::Opaque => {}
        AlphaMode::Mask(cutoff) => {
            let _ = writeln!(
                out,
                "                float inputs:opacity.connect = <{path}/Opacity.outputs:result>"
            );
            let _ = writeln!(
                out,
                "                float inputs:opacityThreshold = {cutoff}"
            );
        }
        AlphaMode::Blend => {
            let _ = writeln!(
                out,
                "                float inputs:opacity.connect = <{path}/Opacity.outputs:result>"
            );
        }
    }
    let eye = matches!(part.attach, Attach::Eye { .. });
    let _ = writeln!(
        out,
        "                float inputs:roughness = {}",
        if eye { 0.1 } else { 0.5 }
    );
    out.push_str("                token outputs:surface\n            }\n");
    out.push_str("\n            def Shader \"Color\"\n            {\n");
    out.push_str("                uniform token info:id = \"UsdPrimvarReader_float3\"\n");
    out.push_str("                string inputs:varname = \"displayColor\"\n");
    out.push_str("                float3 outputs:result\n            }\n");
    if part.alpha != AlphaMode::Opaque {
        out.push_str("\n            def Shader \"Opacity\"\n            {\n");
        out.push_str("                uniform token info:id = \"UsdPrimvarReader_float\"\n");
        out.push_str("                string inputs:varname = \"displayOpacity\"\n");
        out.push_str("                float outputs:result\n            }\n");
    }
    out.push_str("        }\n");
}

fn mesh(out: &mut String, root: &str, name: &str, part: &Part, rig: &Rig, skeleton: &Skeleton) {
    let path = format!("{root}/{name}");
    let _ = write!(
        out,
        "\n    def Mesh \"{name}\" (\n        prepend apiSchemas = [\"SkelBindingAPI\", \"MaterialBindingAPI\"]\n    )\n    {{\n"
    );
    let i2 = "        ";
    let (lo, hi) = crate::face::point_bounds(&part.positions);
    let _ = writeln!(out, "{i2}float3[] extent = [{}, {}]", vec3(lo), vec3(hi));
    let _ = writeln!(
        out,
        "{i2}uniform bool doubleSided = {}",
        part.double_sided as u8
    );
    let _ = writeln!(
        out,
        "{i2}int[] faceVertexCounts = [{}]",
        vec!["3"; part.indices.len() / 3].join(", ")
    );
    let _ = writeln!(
        out,
        "{i2}int[] faceVertexIndices = [{}]",
        ints(&part.indices)
    );
    let _ = writeln!(out, "{i2}point3f[] points = {}", vec3s(&part.positions));
    let _ = writeln!(
        out,
        "{i2}normal3f[] normals = {} (\n{i2}    interpolation = \"vertex\"\n{i2})",
        vec3s(&part.normals)
    );
    let colors: Vec<Vec3> = part
        .colors
        .iter()
        .map(|c| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32) / 255.0)
        .collect();
    let _ = writeln!(
        out,
        "{i2}color3f[] primvars:displayColor = {} (\n{i2}    interpolation = \"vertex\"\n{i2})",
        vec3s(&colors)
    );
    if part.alpha != AlphaMode::Opaque {
        let alpha: Vec<f32> = part.colors.iter().map(|c| c[3] as f32 / 255.0).collect();
        let _ = writeln!(out, "{i2}float[] primvars:displayOpacity = [{}] (\n{i2}    interpolation = \"vertex\"\n{i2})", floats(&alpha));
    }
    if part.uvs.len() == part.positions.len() && !part.uvs.is_empty() {
        // USD's t runs up the image; glTF's v runs down.
        let st: Vec<String> = part
            .uvs
            .iter()
            .map(|uv| format!("({}, {})", uv[0], 1.0 - uv[1]))
            .collect();
        let _ = writeln!(
            out,
            "{i2}texCoord2f[] primvars:st = [{}] (\n{i2}    interpolation = \"vertex\"\n{i2})",
            st.join(", ")
        );
    }
    out.push_str("        uniform token subdivisionScheme = \"none\"\n");
    let _ = writeln!(out, "{i2}rel material:binding = <{root}/Looks/{name}>");
    let _ = writeln!(out, "{i2}rel skel:skeleton = <{root}/Skeleton>");
    let identity = matrix(Mat4::IDENTITY);
    let _ = writeln!(
        out,
        "{i2}matrix4d primvars:skel:geomBindTransform = {identity}"
    );
    if part.head_weights.len() == part.positions.len() && !part.head_weights.is_empty() {
        // Blended between the root (still) and the head, per vertex.
        let joints: Vec<String> = (0..part.positions.len())
            .map(|_| format!("{ROOT}, {HEAD}"))
            .collect();
        let weights: Vec<String> = part
            .head_weights
            .iter()
            .map(|w| format!("{}, {}", 1.0 - w, w))
            .collect();
        let _ = writeln!(out, "{i2}int[] primvars:skel:jointIndices = [{}] (\n{i2}    elementSize = 2\n{i2}    interpolation = \"vertex\"\n{i2})", joints.join(", "));
        let _ = writeln!(out, "{i2}float[] primvars:skel:jointWeights = [{}] (\n{i2}    elementSize = 2\n{i2}    interpolation = \"vertex\"\n{i2})", weights.join(", "));
    } else {
        let j = skeleton.joint_of(part);
        let _ = writeln!(out, "{i2}int[] primvars:skel:jointIndices = [{j}] (\n{i2}    elementSize = 1\n{i2}    interpolation = \"constant\"\n{i2})");
        let _ = writeln!(out, "{i2}float[] primvars:skel:jointWeights = [1] (\n{i2}    elementSize = 1\n{i2}    interpolation = \"constant\"\n{i2})");
    }
    if !part.targets.is_empty() {
        let shape_names: Vec<String> = part
            .targets
            .iter()
            .map(|t| rig.shape_names.get(t.shape).cloned().unwrap_or_default())
            .collect();
        let prims = unique_names(shape_names.iter().map(String::as_str));
        let targets: Vec<String> = prims.iter().map(|p| format!("<{path}/{p}>")).collect();
        let _ = writeln!(
            out,
            "{i2}uniform token[] skel:blendShapes = {}",
            tokens(&shape_names)
        );
        let _ = writeln!(
            out,
            "{i2}rel skel:blendShapeTargets = [{}]",
            targets.join(", ")
        );
        for (t, prim) in part.targets.iter().zip(&prims) {
            let _ = write!(out, "\n{i2}def BlendShape \"{prim}\"\n{i2}{{\n");
            let _ = writeln!(
                out,
                "{i2}    uniform vector3f[] offsets = {}",
                vec3s(&t.positions)
            );
            let _ = writeln!(
                out,
                "{i2}    uniform vector3f[] normalOffsets = {}",
                vec3s(&t.normals)
            );
            let _ = writeln!(
                out,
                "{i2}    uniform int[] pointIndices = [{}]",
                ints(&t.indices)
            );
            let _ = writeln!(out, "{i2}}}");
        }
    }
    out.push_str("    }\n");
}

// ---------------------------------------------------------------------------
// Text of values. Floats print as Rust's shortest round-trip form, so a
// reader gets back the exact f32 that was written.

fn vec3(v: Vec3) -> String {
    format!("({}, {}, {})", v.x, v.y, v.z)
}

fn vec3s(v: &[Vec3]) -> String {
    let items: Vec<String> = v.iter().map(|v| vec3(*v)).collect();
    format!("[{}]", items.join(", "))
}

/// USD writes quaternions real part first: (w, x, y, z).
fn quat(q: Quat) -> String {
    format!("({}, {}, {}, {})", q.w, q.x, q.y, q.z)
}

fn floats(v: &[f32]) -> String {
    let items: Vec<String> = v.iter().map(|x| x.to_string()).collect();
    items.join(", ")
}

fn ints(v: &[u32]) -> String {
    let items: Vec<String> = v.iter().map(|x| x.to_string()).collect();
    items.join(", ")
}

/// A 4×4 matrix as USD writes it: row vectors, so glam's columns are its
/// rows (the translation is the last row).
fn matrix(m: Mat4) -> String {
    let rows: Vec<String> = m
        .to_cols_array_2d()
        .iter()
        .map(|c| {
            format!(
                "({}, {}, {}, {})",
                c[0] as f64, c[1] as f64, c[2] as f64, c[3] as f64
            )
        })
        .collect();
    format!("( {} )", rows.join(", "))
}

fn matrices(m: &[Mat4]) -> String {
    let items: Vec<String> = m.iter().map(|m| matrix(*m)).collect();
    format!("[{}]", items.join(", "))
}

/// A token array; names are quoted strings, so any rig name survives.
fn tokens(names: &[String]) -> String {
    let items: Vec<String> = names.iter().map(|n| format!("\"{}\"", escape(n))).collect();
    format!("[{}]", items.join(", "))
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\")
        .replace('"', "\\\"")
        .replace('\n', "\\n")
}

fn quote_free(s: &str) -> String {
    s.replace(['"', '\\', '\n'], " ")
}

/// Prim names: identifiers (letters, digits, `_`, not starting with a
/// digit), made unique by a numeric suffix.
fn unique_names<'a>(names: impl Iterator<Item = &'a str>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for name in names {
        let mut id: String = name
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        if id.is_empty() || id.starts_with(|c: char| c.is_ascii_digit()) {
            id.insert(0, '_');
        }
        let mut candidate = id.clone();
        let mut n = 2;
        while out.contains(&candidate) {
            candidate = format!("{id}_{n}");
            n += 1;
        }
        out.push(candidate);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prim_names_are_identifiers_and_unique() {
        let names = unique_names(["Skin", "blendShape1.jawOpen", "Skin", "3eyes", ""].into_iter());
        assert_eq!(
            names,
            ["Skin", "blendShape1_jawOpen", "Skin_2", "_3eyes", "_"]
        );
    }

    #[test]
    fn matrices_are_written_as_row_vectors() {
        let m = Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(
            matrix(m),
            "( (1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (1, 2, 3, 1) )"
        );
        assert_eq!(
            quat(Quat::from_xyzw(0.1, 0.2, 0.3, 0.9)),
            "(0.9, 0.1, 0.2, 0.3)"
        );
    }

    #[test]
    fn the_stage_states_axes_units_and_the_exact_rate() {
        let rig = crate::face::bundled::bundled_head().unwrap();
        let track = Track {
            times: vec![0.0, 0.1],
            poses: vec![crate::motion::Pose::NEUTRAL; 2],
            ..Default::default()
        };
        let fps = FrameRate::new(24000, 1001).unwrap();
        let text = usd_animation(&rig, &track, fps, &ShapeNaming::Arkit);
        assert!(text.starts_with("#usda 1.0\n"));
        assert!(text.contains("upAxis = \"Y\""));
        assert!(text.contains("metersPerUnit = 1\n"));
        assert!(
            text.contains("timeCodesPerSecond = 23.976023976023978\n"),
            "{}",
            &text[..900]
        );
        assert!(text.contains("headmotionFrameRate = \"24000/1001\""));
        // 0.1 s at 23.976 fps: frames 0, 1 and 2 (2 · 1001/24000 = 0.083 s).
        assert!(text.contains("endTimeCode = 2\n"));
        assert!(text.contains("\"jawOpen\""));
        assert!(text.contains("\"Root/Head/LeftEye\""));
    }
}
