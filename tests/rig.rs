//! The bundled head, rig loading (glTF and OBJ sets), the ARKit name map,
//! and clear errors for broken rigs.

mod common;

use glam::Vec3;
use headmotion::face::bundled;
use headmotion::face::load::{load_gltf_bytes, load_rig};
use headmotion::face::{
    morph_part, morph_part_reference, Attach, Rig, Shape, ShapeMap, SHAPE_NAMES,
};
use headmotion::render::{Background, FrameInput, RenderConfig};
use std::fmt::Write as _;
use std::path::Path;

fn head_part(rig: &Rig) -> &headmotion::face::Part {
    rig.parts
        .iter()
        .find(|p| !p.targets.is_empty())
        .expect("a morphed part")
}

#[test]
fn bundled_head_structure() {
    let rig = common::bundled_rig();
    assert_eq!(
        rig.shape_names,
        SHAPE_NAMES.map(String::from).to_vec(),
        "the 46 names, in order"
    );
    assert!(
        rig.triangle_count() >= 8000,
        "{} triangles",
        rig.triangle_count()
    );
    let eyes: Vec<Vec3> = rig
        .parts
        .iter()
        .filter_map(|p| match p.attach {
            Attach::Eye { centre } => Some(centre),
            _ => None,
        })
        .collect();
    assert_eq!(eyes.len(), 2, "two eyeball nodes");
    for (got, want) in eyes.iter().zip(bundled::EYE_CENTRES) {
        assert!(
            (*got - want).length() < 1e-5,
            "eye at {got}, expected {want}"
        );
    }
    assert!(
        (rig.pivot - bundled::PIVOT).length() < 1e-6,
        "pivot {}",
        rig.pivot
    );
    assert!((rig.camera.position - bundled::CAMERA_POSITION).length() < 1e-6);
    assert!((rig.camera.yfov - bundled::CAMERA_YFOV).abs() < 1e-6);
    assert!(
        rig.parts.iter().any(|p| p.attach == Attach::Static),
        "a static neck"
    );
    assert_eq!(head_part(&rig).targets.len(), 46);
}

/// The ICT-FaceKit archive the bundled head is built from, when present.
fn kit() -> Option<headmotion::headkit::Kit> {
    let archive = Path::new(env!("CARGO_MANIFEST_DIR")).join(headmotion::headkit::KIT_ARCHIVE);
    let present = archive.exists();
    common::available("data", present, &format!("{} is absent", archive.display()))
        .then(|| headmotion::headkit::read_kit(&archive).unwrap())
}

#[test]
fn committed_head_rebuilds_from_the_kit() {
    let Some(kit) = kit() else { return };
    let bytes = headmotion::headkit::build_glb(&kit).unwrap();
    let committed = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/head.glb")).unwrap();
    assert!(
        bytes == committed,
        "assets/head.glb is stale: run `cargo run --release --bin make-head`"
    );
}

#[test]
fn culled_triangles_are_never_seen() {
    let Some(kit) = kit() else { return };
    let whole = headmotion::headkit::build_glb_whole(&kit).unwrap();
    let whole = load_gltf_bytes(&whole, Path::new("whole.glb")).unwrap();
    let culled = common::bundled_rig();
    assert!(
        culled.triangle_count() * 10 < whole.triangle_count() * 8,
        "{} of {} triangles kept",
        culled.triangle_count(),
        whole.triangle_count()
    );
    // Poses (pitch, yaw, roll), gazes and expressions between those the
    // culling looked from.
    type Case = (f32, f32, f32, (f32, f32), &'static [(&'static str, f32)]);
    let cases: [Case; 8] = [
        (8.0, 37.0, 8.0, (0.0, 0.0), &[]),
        // The jaw dropped without the lips parted (`jawOpen`), turned: the
        // teeth it uncovers were once left out and showed as shards.
        (0.0, 20.0, 0.0, (0.0, 0.0), &[("AU26_JawDrop", 0.4)]),
        (-6.0, -28.0, 0.0, (0.0, 0.0), &[("AU26_JawDrop", 0.85)]),
        (
            28.0,
            -52.0,
            -18.0,
            (10.0, -5.0),
            &[("AU27_MouthStretch", 1.0), ("AU25_LipsPart", 1.0)],
        ),
        (-40.0, 20.0, 0.0, (-20.0, 15.0), &[("AU19_TongueShow", 1.0)]),
        (
            0.0,
            82.0,
            12.0,
            (0.0, 0.0),
            &[("AU26_JawDrop", 0.7), ("AU25_LipsPart", 1.0)],
        ),
        (
            -12.0,
            -68.0,
            25.0,
            (25.0, 0.0),
            &[("AU45_Blink_L", 0.6), ("AU12_LipCornerPuller_R", 1.0)],
        ),
        (
            15.0,
            5.0,
            -25.0,
            (0.0, -20.0),
            &[("AU5_UpperLidRaiser_L", 1.0), ("AU5_UpperLidRaiser_R", 1.0)],
        ),
    ];
    for (pitch, yaw, roll, gaze, weights) in cases {
        let mut input = FrameInput {
            pose: headmotion::motion::Pose::new(pitch, yaw, roll),
            gaze,
            ..Default::default()
        };
        for (n, w) in weights {
            input.weights[Shape::named(n).unwrap()] = *w;
        }
        let Some(score) = flip_between(whole.clone(), culled.clone(), 384, &input) else {
            return;
        };
        assert!(
            score.mean < 5e-4 && score.p99 < 0.01,
            "pitch {pitch}, yaw {yaw}, roll {roll}, {weights:?}: {score:?}"
        );
    }
    // `--framing bust` (the culled head's, for both) sees the whole bust
    // down to its lower edge.
    let (mut whole, mut culled) = (whole, culled);
    culled.camera = culled.framed_camera(headmotion::face::Framing::Bust, 1.0, 24f32.to_radians());
    whole.camera = culled.camera;
    let score = flip_between(whole.clone(), culled.clone(), 384, &FrameInput::default()).unwrap();
    assert!(
        score.mean < 5e-4 && score.p99 < 0.01,
        "bust framing: {score:?}"
    );
    // The camera orbited (`--camera-yaw`, `--camera-pitch`) to a
    // three-quarter view from above and a profile from below, between the
    // orbits the culling looked from.
    let (lo, hi) = culled.framing_box(headmotion::face::Framing::Head);
    for (yaw, pitch) in [(52.0, 17.0), (-80.0, -12.0)] {
        culled.camera = whole.camera.orbited((lo + hi) * 0.5, yaw, pitch);
        let mut whole = whole.clone();
        whole.camera = culled.camera;
        let score = flip_between(whole, culled.clone(), 384, &FrameInput::default()).unwrap();
        assert!(
            score.mean < 5e-4 && score.p99 < 0.01,
            "camera yaw {yaw}, pitch {pitch}: {score:?}"
        );
    }
}

fn target_displacements(rig: &Rig, name: &str) -> Vec<(Vec3, Vec3)> {
    let part = head_part(rig);
    let shape = rig.shape_names.iter().position(|n| n == name).unwrap();
    let t = part.targets.iter().find(|t| t.shape == shape).unwrap();
    t.indices
        .iter()
        .zip(&t.positions)
        .map(|(&i, d)| (part.positions[i as usize], *d))
        .collect()
}

#[test]
fn blendshapes_are_local_and_plausible() {
    let rig = common::bundled_rig();
    for name in SHAPE_NAMES {
        let moved = target_displacements(&rig, name);
        let significant: Vec<_> = moved.iter().filter(|(_, d)| d.length() > 1e-4).collect();
        assert!(!significant.is_empty(), "{name} moves nothing");
        let max = significant
            .iter()
            .map(|(_, d)| d.length())
            .fold(0.0, f32::max);
        assert!(max < 0.05, "{name} moves a vertex {max} m");
        // Each shape stays in its part of the face: brows and lids above
        // the mouth, mouth, jaw and cheeks below the brows.
        let au: u32 = name
            .strip_prefix("AU")
            .and_then(|r| r.split('_').next())
            .and_then(|n| n.parse().ok())
            .unwrap_or(0);
        let (low, high) = match au {
            1 | 2 | 4 | 5 | 7 | 45 => (-0.03, 1.0),
            // The cheek raiser and the nose shapes draw the whole cheek.
            6 | 9 | 38 => (-1.0, 1.0),
            _ => (-1.0, 0.045),
        };
        // Visible movement, over 1 mm (1.5 pixels at 512x512 in the
        // default view): the scan's shapes also move the rest of the head
        // by fractions of a millimetre.
        for (p, d) in significant.iter().filter(|(_, d)| d.length() > 1e-3) {
            assert!(
                p.y > low && p.y < high,
                "{name} moves a vertex at y = {} by {d}",
                p.y
            );
        }
        // One-sided shapes stay on their side (_L = +X, the subject's
        // left): their movement is centred on that side and reaches at
        // most 2 cm across the mid-line (the scan's left and right
        // shapes share the skin between the brows and over the lips); for
        // jaw sideways the suffix is a direction, the whole jaw moves.
        let side = if name.starts_with("AU30") {
            0.0
        } else if name.ends_with("_L") {
            1.0
        } else if name.ends_with("_R") {
            -1.0
        } else {
            0.0
        };
        if side != 0.0 {
            let (sum, weight) = significant.iter().fold((0.0, 0.0), |(s, w), (p, d)| {
                (s + p.x * d.length(), w + d.length())
            });
            assert!(
                sum / weight * side > 0.01,
                "{name} centred at x = {}",
                sum / weight
            );
            for (p, d) in significant.iter().filter(|(_, d)| d.length() > 1e-3) {
                assert!(
                    p.x * side > -0.02,
                    "{name} moves a vertex at x = {} by {d}",
                    p.x
                );
            }
        }
    }
    // Blink: upper-lid vertices near the eye move down.
    for (name, eye) in [
        ("AU45_Blink_L", bundled::EYE_CENTRES[0]),
        ("AU45_Blink_R", bundled::EYE_CENTRES[1]),
    ] {
        let moved = target_displacements(&rig, name);
        for (p, d) in moved.iter().filter(|(_, d)| d.length() > 1e-3) {
            assert!(
                (*p - eye).length() < 0.036,
                "{name} moves a vertex at {p} by {d}, far from its eye"
            );
        }
        let down = moved
            .iter()
            .filter(|(p, d)| p.y > eye.y + 0.004 && d.y < -0.004)
            .count();
        assert!(
            down > 10,
            "{name}: only {down} upper-lid vertices move down"
        );
    }
    // Jaw drop: the chin goes down and back.
    let jaw = target_displacements(&rig, "AU26_JawDrop");
    // The chin: the most forward point well below the lips, on the mid-line.
    let chin = jaw
        .iter()
        .filter(|(p, _)| p.x.abs() < 0.01 && p.y < -0.065 && p.y > -0.09)
        .max_by(|a, b| a.0.z.total_cmp(&b.0.z))
        .unwrap();
    assert!(chin.1.y < -0.01, "chin at {} moves {:?}", chin.0, chin.1);
    assert!(chin.1.z < -0.005, "chin does not move back: {:?}", chin.1);
    // Smile: the left lip corner goes up and back.
    let smile = target_displacements(&rig, "AU12_LipCornerPuller_L");
    let biggest = smile
        .iter()
        .max_by(|a, b| a.1.length().total_cmp(&b.1.length()))
        .unwrap();
    assert!(
        biggest.1.y > 0.003 && biggest.1.z < 0.0 && biggest.1.x > 0.0,
        "{:?}",
        biggest.1
    );
}

#[test]
fn sparse_morph_matches_dense_reference() {
    let rig = common::bundled_rig();
    let part = head_part(&rig);
    let mut weights = vec![0.0; rig.shape_names.len()];
    weights[Shape::JawDrop.index()] = 0.7;
    weights[Shape::BlinkL.index()] = 1.0;
    weights[Shape::LipCornerPullerR.index()] = -0.3;
    let mut fast = Vec::new();
    morph_part(part, &weights, &mut fast);
    let slow = morph_part_reference(part, &weights);
    assert_eq!(fast.len(), slow.len());
    for (a, b) in fast.iter().zip(&slow) {
        for k in 0..6 {
            assert!((a[k] - b[k]).abs() < 1e-6);
        }
    }
}

/// Writes a rig as an OBJ blendshape folder (the inverse of the loader).
fn write_obj_set(rig: &Rig, dir: &Path) {
    let write = |path: &Path, shape: Option<usize>| {
        let mut s = String::new();
        let mut base = 1;
        for part in &rig.parts {
            let mut pos = part.positions.clone();
            let mut nrm = part.normals.clone();
            if let Some(shape) = shape {
                for t in part.targets.iter().filter(|t| t.shape == shape) {
                    for ((&i, dp), dn) in t.indices.iter().zip(&t.positions).zip(&t.normals) {
                        pos[i as usize] += *dp;
                        nrm[i as usize] += *dn;
                    }
                }
            }
            writeln!(s, "o {}", part.name).unwrap();
            for (p, c) in pos.iter().zip(&part.colors) {
                let f = |x: u8| x as f32 / 255.0;
                writeln!(
                    s,
                    "v {:.8} {:.8} {:.8} {:.6} {:.6} {:.6}",
                    p.x,
                    p.y,
                    p.z,
                    f(c[0]),
                    f(c[1]),
                    f(c[2])
                )
                .unwrap();
            }
            for n in &nrm {
                writeln!(s, "vn {:.7} {:.7} {:.7}", n.x, n.y, n.z).unwrap();
            }
            for t in part.indices.chunks(3) {
                let [a, b, c] = [t[0] + base, t[1] + base, t[2] + base];
                writeln!(s, "f {a}//{a} {b}//{b} {c}//{c}").unwrap();
            }
            base += pos.len() as u32;
        }
        std::fs::write(path, s).unwrap();
    };
    write(&dir.join("neutral.obj"), None);
    for (i, name) in rig.shape_names.iter().enumerate() {
        write(&dir.join(format!("{name}.obj")), Some(i));
    }
}

#[test]
fn obj_set_and_gltf_give_the_same_render() {
    let gltf_rig = common::bundled_rig();
    let dir = common::scratch("obj-set");
    write_obj_set(&gltf_rig, &dir);
    let mut obj_rig = load_rig(&dir).unwrap();
    let mut names = obj_rig.shape_names.clone();
    names.sort();
    let mut want = gltf_rig.shape_names.clone();
    want.sort();
    assert_eq!(names, want);
    assert_eq!(obj_rig.triangle_count(), gltf_rig.triangle_count());
    assert_eq!(obj_rig.parts.len(), gltf_rig.parts.len());
    // OBJ carries no pivot, camera or node attachments: take them over.
    // Nor the bundled head's look masks (its detail shading of hair, brows
    // and skin, drawn only for the bundled head) and its mouth's second
    // colours (`_NARROW`): compare the geometry and colours both loaders
    // give, without them.
    obj_rig.pivot = gltf_rig.pivot;
    obj_rig.camera = gltf_rig.camera;
    let mut gltf_rig = gltf_rig;
    for (o, g) in obj_rig.parts.iter_mut().zip(gltf_rig.parts.iter_mut()) {
        assert!(o.look.is_none(), "an OBJ part has look masks");
        assert!(o.narrow.is_none(), "an OBJ part has narrow colours");
        g.look = None;
        g.narrow = None;
        o.attach = g.attach;
        // The neck's head weights (a skin in the GLB) follow the height.
        if !g.head_weights.is_empty() {
            o.head_weights = o
                .positions
                .iter()
                .map(|p| headmotion::headkit::neck_weight(p.y))
                .collect();
        }
    }
    let mut input = FrameInput {
        pose: headmotion::motion::Pose::new(8.0, -15.0, 4.0),
        gaze: (10.0, 5.0),
        ..Default::default()
    };
    input.weights[Shape::JawDrop] = 0.8;
    input.weights[Shape::BlinkR] = 1.0;
    let Some(score) = flip_between(gltf_rig, obj_rig, 192, &input) else {
        return;
    };
    assert!(score.mean < 0.001 && score.p99 < 0.01, "{score:?}");
}

#[test]
fn arkit_named_rig_is_driven_by_the_canonical_set() {
    let dir = common::scratch("arkit-rig");
    let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    std::fs::write(dir.join("neutral.obj"), tri).unwrap();
    std::fs::write(
        dir.join("jawOpen.obj"),
        "v 0 -0.5 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("eyeBlinkLeft.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 0.5 0\nf 1 2 3\n",
    )
    .unwrap();
    let rig = load_rig(&dir).unwrap();
    let map = ShapeMap::new(&rig.shape_names);
    assert_eq!(map.missing.len(), 44, "two of the 46 are present");
    let mut canonical = [0.0; 46];
    canonical[Shape::JawDrop] = 0.75;
    let mut out = vec![0.0; rig.shape_names.len()];
    map.apply(&canonical, &mut out);
    let jaw = rig.shape_names.iter().position(|n| n == "jawOpen").unwrap();
    let blink = rig
        .shape_names
        .iter()
        .position(|n| n == "eyeBlinkLeft")
        .unwrap();
    assert_eq!(out[jaw], 0.75);
    assert_eq!(out[blink], 0.0);
}

/// The FLIP score between renders of two rigs of the same `input` at
/// `size`², transparent background, every triangle drawn (the level of
/// detail would simplify two different meshes differently; None: no
/// renderer here).
fn flip_between(
    a: Rig,
    b: Rig,
    size: u32,
    input: &FrameInput,
) -> Option<headmotion::compare::FlipScore> {
    let config = RenderConfig {
        width: size,
        height: size,
        msaa: 1,
        background: Background::Transparent,
        lod_pixels: 0.0,
        ..Default::default()
    };
    let mut ra = common::renderer(a, config.clone())?;
    let mut rb = common::renderer(b, config)?;
    let ia = image::RgbaImage::from_raw(size, size, ra.render_frame(input).unwrap().rgba).unwrap();
    let ib = image::RgbaImage::from_raw(size, size, rb.render_frame(input).unwrap().rgba).unwrap();
    Some(headmotion::compare::flip_images(&ia, &ib).0)
}

fn error_of(path: &Path) -> String {
    match load_rig(path) {
        Ok(_) => panic!("{} loaded but is broken", path.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn broken_rigs_give_clear_errors() {
    let dir = common::scratch("bad-rigs");
    // Shape with a different vertex count.
    let set = dir.join("mismatch");
    std::fs::create_dir_all(&set).unwrap();
    std::fs::write(
        set.join("neutral.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(
        set.join("AU26_JawDrop.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n",
    )
    .unwrap();
    let e = error_of(&set);
    assert!(
        e.contains("AU26_JawDrop.obj") && e.contains("vertices"),
        "{e}"
    );

    // NaN positions.
    let nan = dir.join("nan.obj");
    std::fs::write(&nan, "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let e = error_of(&nan);
    assert!(e.contains("nan.obj") && e.contains("NaN"), "{e}");

    // A glTF with no mesh.
    let empty = dir.join("empty.gltf");
    std::fs::write(
        &empty,
        r#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"name":"x"}]}"#,
    )
    .unwrap();
    let e = error_of(&empty);
    assert!(e.contains("empty.gltf") && e.contains("no mesh"), "{e}");

    // One triangle whose POSITION accessor reads 36 bytes of `uri`.
    let one_triangle = |uri: &str, bytes: usize| {
        format!(
            r#"{{"asset":{{"version":"2.0"}},"buffers":[{{"uri":"{uri}","byteLength":{bytes}}}],
            "bufferViews":[{{"buffer":0,"byteLength":{bytes}}}],
            "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
            "nodes":[{{"mesh":0}}],"scenes":[{{"nodes":[0]}}],"scene":0}}"#
        )
    };
    // A glTF whose .bin is missing.
    let missing = dir.join("missing-bin.gltf");
    std::fs::write(&missing, one_triangle("gone.bin", 36)).unwrap();
    let e = error_of(&missing);
    assert!(
        e.contains("missing-bin.gltf") && e.contains("buffer"),
        "{e}"
    );

    // An accessor reaching past its buffer view.
    std::fs::write(dir.join("short.bin"), [0u8; 24]).unwrap();
    let short = dir.join("short.gltf");
    std::fs::write(&short, one_triangle("short.bin", 24)).unwrap();
    let e = error_of(&short);
    assert!(e.contains("short.gltf") && e.contains("bytes"), "{e}");

    // Not glTF at all, and an unknown extension.
    let junk = dir.join("junk.glb");
    std::fs::write(&junk, b"definitely not a glb").unwrap();
    let e = error_of(&junk);
    assert!(e.contains("junk.glb") && e.contains("glTF"), "{e}");
    let e = error_of(&dir.join("head.fbx"));
    assert!(
        e.contains("head.fbx") && e.contains("unknown rig format"),
        "{e}"
    );
    assert!(load_gltf_bytes(&[], Path::new("zero.glb")).is_err());
}

/// A UV sphere (positions, normals, indices) of `radius` about `centre`.
fn sphere(
    centre: Vec3,
    radius: f32,
    rings: u32,
    segments: u32,
) -> (Vec<Vec3>, Vec<Vec3>, Vec<u32>) {
    let (mut p, mut n, mut idx) = (Vec::new(), Vec::new(), Vec::new());
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let d = Vec3::new(
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            );
            p.push(centre + d * radius);
            n.push(d);
        }
    }
    let w = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let (a, b) = (r * w + s, (r + 1) * w + s);
            idx.extend_from_slice(&[a, b, a + 1, a + 1, b, b + 1]);
        }
    }
    (p, n, idx)
}

/// One GLB primitive from plain arrays, coloured `rgba`, with optional
/// morph targets (position offsets).
fn glb_primitive(
    b: &mut headmotion::face::glb::GlbBuilder,
    mesh: &(Vec<Vec3>, Vec<Vec3>, Vec<u32>),
    rgba: [u8; 4],
    material: usize,
    targets: &[Vec<Vec3>],
) -> serde_json::Value {
    let arr = |v: &[Vec3]| v.iter().map(|v| v.to_array()).collect::<Vec<_>>();
    let pos = b.vec3(&arr(&mesh.0), true);
    let nrm = b.vec3(&arr(&mesh.1), false);
    let col = b.rgba8(&vec![rgba; mesh.0.len()]);
    let idx = b.indices(&mesh.2);
    let mut prim = serde_json::json!({
        "attributes": { "POSITION": pos, "NORMAL": nrm, "COLOR_0": col },
        "indices": idx,
        "material": material,
    });
    if !targets.is_empty() {
        let t: Vec<_> = targets
            .iter()
            .map(|d| serde_json::json!({ "POSITION": b.vec3(&arr(d), true) }))
            .collect();
        prim["targets"] = serde_json::json!(t);
    }
    prim
}

fn materials(names: &[&str]) -> serde_json::Value {
    serde_json::json!(names
        .iter()
        .map(
            |n| serde_json::json!({ "name": n, "pbrMetallicRoughness": { "metallicFactor": 0.0 } })
        )
        .collect::<Vec<_>>())
}

/// A head ball with a morph target, a "tooth" ball in front of it, and a
/// body ball below: as sibling nodes, or (`merged`) the head and the tooth
/// as one mesh.
fn sibling_rig(merged: bool) -> Vec<u8> {
    let mut b = headmotion::face::glb::GlbBuilder::default();
    let head = sphere(Vec3::new(0.0, 0.0, 0.0), 0.08, 16, 24);
    let tooth = sphere(Vec3::new(0.03, -0.02, 0.085), 0.015, 8, 12);
    let body = sphere(Vec3::new(0.0, -0.2, -0.02), 0.1, 12, 16);
    let jaw: Vec<Vec3> = head
        .0
        .iter()
        .map(|p| {
            if p.y < -0.04 {
                Vec3::new(0.0, -0.01, 0.0)
            } else {
                Vec3::ZERO
            }
        })
        .collect();
    let head_prim = glb_primitive(
        &mut b,
        &head,
        [200, 150, 120, 255],
        0,
        std::slice::from_ref(&jaw),
    );
    let tooth_targets = [vec![Vec3::ZERO; tooth.0.len()]];
    let tooth_prim = glb_primitive(&mut b, &tooth, [250, 250, 240, 255], 0, &tooth_targets);
    let body_prim = glb_primitive(&mut b, &body, [60, 60, 140, 255], 0, &[]);
    let (nodes, meshes, roots) = if merged {
        (
            serde_json::json!([
                { "name": "Head", "mesh": 0 },
                { "name": "Body", "mesh": 1 },
            ]),
            serde_json::json!([
                { "name": "Head", "primitives": [head_prim, tooth_prim], "extras": { "targetNames": ["jawOpen"] } },
                { "name": "Body", "primitives": [body_prim] },
            ]),
            serde_json::json!([0, 1]),
        )
    } else {
        (
            serde_json::json!([
                { "name": "Head", "mesh": 0 },
                { "name": "Teeth", "mesh": 1 },
                { "name": "Body", "mesh": 2 },
            ]),
            serde_json::json!([
                { "name": "Head", "primitives": [head_prim], "extras": { "targetNames": ["blendShape1.jawopen"] } },
                { "name": "Teeth", "primitives": [tooth_prim], "extras": { "targetNames": ["jawOpen"] } },
                { "name": "Body", "primitives": [body_prim] },
            ]),
            serde_json::json!([0, 1, 2]),
        )
    };
    b.finish(serde_json::json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": roots }],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials(&["Skin"]),
    }))
}

#[test]
fn sibling_parts_turn_with_the_head_and_the_body_stays() {
    let path = Path::new("siblings.glb");
    let split = load_gltf_bytes(&sibling_rig(false), path).unwrap();
    let attach: Vec<(String, Attach)> = split
        .parts
        .iter()
        .map(|p| (p.name.clone(), p.attach))
        .collect();
    assert_eq!(
        attach,
        vec![
            ("Head".to_string(), Attach::Head),
            ("Teeth".to_string(), Attach::Head),
            ("Body".to_string(), Attach::Static),
        ]
    );
    // Maya's `blendShape1.` prefix and the plain name both drive the jaw.
    let map = ShapeMap::new(&split.shape_names);
    assert!(map.sources.iter().all(|s| s == &[Shape::JawDrop]));
    // Split and merged render alike with the head turned.
    let mut merged = load_gltf_bytes(&sibling_rig(true), path).unwrap();
    merged.pivot = split.pivot;
    merged.camera = split.camera;
    let mut input = FrameInput {
        pose: headmotion::motion::Pose::new(10.0, 30.0, 5.0),
        ..Default::default()
    };
    input.weights[Shape::JawDrop] = 1.0;
    let Some(score) = flip_between(split, merged, 160, &input) else {
        return;
    };
    assert!(score.p99 <= 0.1, "split vs merged at a 30° turn: {score:?}");
}

#[test]
fn eyes_of_several_pieces_turn_as_one_ball_and_gaze_moves_the_iris() {
    let mut b = headmotion::face::glb::GlbBuilder::default();
    let head = sphere(Vec3::new(0.0, 0.0, -0.04), 0.09, 16, 24);
    let mut prims = Vec::new();
    let mut nodes = vec![serde_json::json!({ "name": "Head", "mesh": 0 })];
    let jaw = vec![Vec3::new(0.0, -0.001, 0.0); head.0.len()];
    let head_prim = glb_primitive(&mut b, &head, [200, 150, 120, 255], 0, &[jaw]);
    let mut meshes = vec![
        serde_json::json!({ "name": "Face", "primitives": [head_prim], "extras": { "targetNames": ["jawOpen"] } }),
    ];
    for (k, (x, node)) in [(0.03f32, "LeftEye"), (-0.03, "Eye_R")].iter().enumerate() {
        let centre = Vec3::new(*x, 0.02, 0.04);
        let sclera = sphere(centre, 0.012, 12, 16);
        // The iris: a small ball on the front of the eyeball.
        let iris = sphere(centre + Vec3::new(0.0, 0.0, 0.011), 0.005, 8, 12);
        let s = glb_primitive(&mut b, &sclera, [240, 240, 240, 255], 1, &[]);
        let i = glb_primitive(&mut b, &iris, [30, 60, 220, 255], 2, &[]);
        prims.push((s, i));
        nodes.push(serde_json::json!({ "name": node, "mesh": k + 1 }));
    }
    for (s, i) in prims {
        meshes.push(serde_json::json!({ "name": "Ball", "primitives": [s, i] }));
    }
    let bytes = b.finish(serde_json::json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": [0, 1, 2] }],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials(&["Skin", "Sclera", "Iris"]),
    }));
    let rig = load_gltf_bytes(&bytes, Path::new("eyes.glb")).unwrap();
    let centres: Vec<Vec3> = rig
        .parts
        .iter()
        .filter_map(|p| match p.attach {
            Attach::Eye { centre } => Some(centre),
            _ => None,
        })
        .collect();
    assert_eq!(centres.len(), 4, "sclera and iris of both eyes are eyes");
    for (c, x) in centres.iter().zip([0.03, 0.03, -0.03, -0.03]) {
        // The middle of ball and iris together: the ball's centre, pushed
        // forward a little by the iris that sticks out of it.
        assert!((c.x - x).abs() < 1e-4 && (c.y - 0.02).abs() < 1e-4, "{c}");
        assert!((c.z - 0.04).abs() < 0.003, "{c}");
    }
    let config = RenderConfig {
        width: 160,
        height: 160,
        msaa: 1,
        background: Background::Transparent,
        ..Default::default()
    };
    let Some(mut r) = common::renderer(rig, config) else {
        return;
    };
    let iris_x = |r: &mut headmotion::render::Renderer, gaze: (f32, f32)| {
        let f = r
            .render_frame(&FrameInput {
                gaze,
                ..Default::default()
            })
            .unwrap();
        let img = image::RgbaImage::from_raw(160, 160, f.rgba).unwrap();
        let blue: Vec<u32> = img
            .enumerate_pixels()
            .filter(|(_, _, p)| p[2] > 120 && p[0] < 90)
            .map(|(x, _, _)| x)
            .collect();
        assert!(
            blue.len() > 10,
            "the irises are visible ({} pixels)",
            blue.len()
        );
        blue.iter().sum::<u32>() as f32 / blue.len() as f32
    };
    let ahead = iris_x(&mut r, (0.0, 0.0));
    let left = iris_x(&mut r, (30.0, 0.0));
    assert!(
        left > ahead + 1.5,
        "gaze +30° moves the irises right: {ahead} -> {left}"
    );
}

#[test]
fn obj_materials_colour_their_faces_and_name_the_eyes() {
    let dir = common::scratch("obj-materials");
    std::fs::write(
        dir.join("kit.mtl"),
        "newmtl M_Skin\nKd 0.8 0.5 0.4\nnewmtl M_IrisLeft\nKd 0.1 0.2 0.9\nnewmtl M_EyeLashes\nKd 0 0 0\n",
    )
    .unwrap();
    let obj = "mtllib kit.mtl\no face\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nv 3 0 0\nv 2 1 0\nv 4 0 0\nv 5 0 0\nv 4 1 0\n\
               usemtl M_Skin\nf 1 2 3\nusemtl M_IrisLeft\nf 4 5 6\nusemtl M_EyeLashes\nf 7 8 9\n";
    std::fs::write(dir.join("neutral.obj"), obj).unwrap();
    let rig = load_rig(&dir).unwrap();
    let parts: Vec<(String, [u8; 4], bool)> = rig
        .parts
        .iter()
        .map(|p| {
            (
                p.name.clone(),
                p.colors[0],
                matches!(p.attach, Attach::Eye { .. }),
            )
        })
        .collect();
    assert_eq!(
        parts,
        vec![
            ("face/M_Skin".to_string(), [204, 128, 102, 255], false),
            ("face/M_IrisLeft".to_string(), [26, 51, 230, 255], true),
            ("face/M_EyeLashes".to_string(), [0, 0, 0, 255], false),
        ]
    );
}

/// PNG bytes of a 2x2 checker: red and green on the top row, green and
/// red below.
fn checker_png() -> Vec<u8> {
    let img = image::RgbaImage::from_fn(2, 2, |x, y| {
        if (x + y) % 2 == 0 {
            image::Rgba([255, 0, 0, 255])
        } else {
            image::Rgba([0, 255, 0, 255])
        }
    });
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .unwrap();
    bytes
}

/// A quad facing the camera with texture coordinates 0..1, textured with
/// `image` (GLB-embedded bytes, or a file name beside the glTF).
fn textured_quad(embedded: Option<&[u8]>, uri: Option<&str>) -> Vec<u8> {
    let mut b = headmotion::face::glb::GlbBuilder::default();
    let pos = b.vec3(
        &[
            [-0.1, -0.1, 0.0],
            [0.1, -0.1, 0.0],
            [0.1, 0.1, 0.0],
            [-0.1, 0.1, 0.0],
        ],
        true,
    );
    let nrm = b.vec3(&[[0.0, 0.0, 1.0]; 4], false);
    let uv_view = b.view(
        bytemuck::cast_slice(&[0.0f32, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0]),
        Some(34962),
    );
    b.accessors.push(serde_json::json!({
        "bufferView": uv_view, "componentType": 5126, "count": 4, "type": "VEC2"
    }));
    let uv = b.accessors.len() - 1;
    let idx = b.indices(&[0, 1, 2, 0, 2, 3]);
    let image = match (embedded, uri) {
        (Some(bytes), _) => {
            let view = b.view(bytes, None);
            serde_json::json!({ "bufferView": view, "mimeType": "image/png" })
        }
        (None, Some(uri)) => serde_json::json!({ "uri": uri }),
        (None, None) => unreachable!(),
    };
    b.finish(serde_json::json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "name": "Head", "mesh": 0 }],
        "meshes": [{ "name": "Face", "primitives": [{
            "attributes": { "POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv },
            "indices": idx, "material": 0
        }] }],
        "materials": [{ "name": "Skin", "pbrMetallicRoughness": {
            "baseColorTexture": { "index": 0 }, "metallicFactor": 0.0
        } }],
        "textures": [{ "source": 0, "sampler": 0 }],
        "samplers": [{ "magFilter": 9728, "minFilter": 9728 }],
        "images": [image],
    }))
}

#[test]
fn a_textured_rig_shows_its_texture_and_bad_textures_are_clear_errors() {
    let png = checker_png();
    let rig = load_gltf_bytes(&textured_quad(Some(&png), None), Path::new("quad.glb")).unwrap();
    let part = &rig.parts[0];
    assert_eq!(part.uvs.len(), 4);
    let tex = part.texture.as_ref().expect("the texture is read");
    assert_eq!((tex.width, tex.height), (2, 2));
    let config = RenderConfig {
        width: 96,
        height: 96,
        msaa: 1,
        background: Background::Transparent,
        ..Default::default()
    };
    if let Some(mut r) = common::renderer(rig, config) {
        let f = r.render_frame(&FrameInput::default()).unwrap();
        let img = image::RgbaImage::from_raw(96, 96, f.rgba).unwrap();
        let (mut red, mut green) = ((0u64, 0u64, 0u32), (0u64, 0u64, 0u32));
        for (x, y, p) in img.enumerate_pixels() {
            if p[3] == 255 && p[0] > 60 && p[0] as u32 > 2 * p[1] as u32 {
                red = (red.0 + x as u64, red.1 + y as u64, red.2 + 1);
            } else if p[3] == 255 && p[1] > 60 && p[1] as u32 > 2 * p[0] as u32 {
                green = (green.0 + x as u64, green.1 + y as u64, green.2 + 1);
            }
        }
        assert!(
            red.2 > 200 && green.2 > 200,
            "red {} and green {} pixels",
            red.2,
            green.2
        );
        // The top-left quarter is red (v = 0 is the image's top row).
        let (rx, ry) = (red.0 / red.2 as u64, red.1 / red.2 as u64);
        let (gx, gy) = (green.0 / green.2 as u64, green.1 / green.2 as u64);
        assert!(
            (rx as i64 - gx as i64).abs() < 4 && (ry as i64 - gy as i64).abs() < 4,
            "checker: both colours on both diagonals"
        );
        let top_left = img.get_pixel(48 - 12, 48 - 12);
        assert!(
            top_left[0] > 2 * top_left[1],
            "top left is red: {top_left:?}"
        );
    }
    // Files: a texture beside the glTF; missing; not an image.
    let dir = common::scratch("textures");
    std::fs::write(dir.join("skin.png"), &png).unwrap();
    std::fs::write(dir.join("rig.glb"), textured_quad(None, Some("skin.png"))).unwrap();
    assert!(load_rig(&dir.join("rig.glb")).unwrap().parts[0]
        .texture
        .is_some());
    std::fs::write(
        dir.join("missing.glb"),
        textured_quad(None, Some("gone.png")),
    )
    .unwrap();
    let e = error_of(&dir.join("missing.glb"));
    assert!(
        e.contains("missing.glb") && e.contains("gone.png: cannot read"),
        "{e}"
    );
    std::fs::write(dir.join("junk.png"), b"not an image").unwrap();
    std::fs::write(dir.join("junk.glb"), textured_quad(None, Some("junk.png"))).unwrap();
    let e = error_of(&dir.join("junk.glb"));
    assert!(e.contains("not a PNG or JPEG image"), "{e}");
    // OBJ: map_Kd beside the .mtl.
    let set = dir.join("obj");
    std::fs::create_dir_all(&set).unwrap();
    std::fs::write(set.join("skin.png"), &png).unwrap();
    std::fs::write(
        set.join("m.mtl"),
        "newmtl Skin\nKd 1 1 1\nmap_Kd skin.png\n",
    )
    .unwrap();
    std::fs::write(
        set.join("neutral.obj"),
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nusemtl Skin\nf 1/1 2/2 3/3\n",
    )
    .unwrap();
    let obj = load_rig(&set).unwrap();
    assert!(obj.parts[0].texture.is_some());
    assert_eq!(obj.parts[0].uvs[2], [1.0, 0.0], "OBJ v flipped to run down");
    std::fs::write(set.join("m.mtl"), "newmtl Skin\nmap_Kd nowhere.png\n").unwrap();
    let e = error_of(&set);
    assert!(e.contains("nowhere.png: cannot read"), "{e}");
}

#[test]
fn a_rig_without_eyeballs_looks_through_its_eye_direction_shapes() {
    let dir = common::scratch("gaze-shapes");
    let tri = |dy: f32| {
        format!(
            "v -0.05 {} 0\nv 0.05 {} 0\nv 0 {} 0\nf 1 2 3\n",
            -0.03 + dy,
            -0.03 + dy,
            0.04 + dy
        )
    };
    std::fs::write(dir.join("neutral.obj"), tri(0.0)).unwrap();
    std::fs::write(dir.join("eyeLookUp_L.obj"), tri(0.03)).unwrap();
    let rig = load_rig(&dir).unwrap();
    let config = RenderConfig {
        width: 96,
        height: 96,
        msaa: 1,
        background: Background::Transparent,
        ..Default::default()
    };
    let Some(mut r) = common::renderer(rig, config) else {
        return;
    };
    let mut top = |gaze: (f32, f32)| {
        let f = r
            .render_frame(&FrameInput {
                gaze,
                ..Default::default()
            })
            .unwrap();
        let img = image::RgbaImage::from_raw(96, 96, f.rgba).unwrap();
        img.enumerate_pixels()
            .filter(|(_, _, p)| p[3] > 0)
            .map(|(_, y, _)| y)
            .min()
            .expect("the triangle is drawn")
    };
    let ahead = top((0.0, 0.0));
    let up = top((0.0, 30.0));
    assert!(
        up + 5 < ahead,
        "looking up raises the shape: top row {ahead} -> {up}"
    );
    assert_eq!(
        top((0.0, -30.0)),
        ahead,
        "looking down leaves an up-only rig alone"
    );
}

/// One flat quad at depth `z` (facing +Z when `front`, else facing away),
/// RGBA `rgba`, as a glTF primitive with material `material`.
fn flat_quad(
    b: &mut headmotion::face::glb::GlbBuilder,
    z: f32,
    half: f32,
    front: bool,
    rgba: [u8; 4],
    material: usize,
) -> serde_json::Value {
    let p = [
        [-half, -half, z],
        [half, -half, z],
        [half, half, z],
        [-half, half, z],
    ];
    let n = if front { 1.0 } else { -1.0 };
    let idx: &[u32] = if front {
        &[0, 1, 2, 0, 2, 3]
    } else {
        &[0, 2, 1, 0, 3, 2]
    };
    let pos = b.vec3(&p, true);
    let nrm = b.vec3(&[[0.0, 0.0, n]; 4], false);
    let col = b.rgba8(&[rgba; 4]);
    let idx = b.indices(idx);
    serde_json::json!({
        "attributes": { "POSITION": pos, "NORMAL": nrm, "COLOR_0": col },
        "indices": idx,
        "material": material,
    })
}

/// Renders the quads (each with its material) seen from +Z; the centre
/// pixel.
fn centre_pixel(
    quads: &[(f32, f32, bool, [u8; 4])],
    materials: serde_json::Value,
) -> Option<[u8; 4]> {
    let mut b = headmotion::face::glb::GlbBuilder::default();
    let prims: Vec<_> = quads
        .iter()
        .enumerate()
        .map(|(i, q)| flat_quad(&mut b, q.0, q.1, q.2, q.3, i))
        .collect();
    let nodes: Vec<_> = (0..prims.len())
        .map(|i| serde_json::json!({ "name": format!("Part{i}"), "mesh": i }))
        .collect();
    let meshes: Vec<_> = prims
        .into_iter()
        .map(|p| serde_json::json!({ "primitives": [p] }))
        .collect();
    let roots: Vec<usize> = (0..nodes.len()).collect();
    let bytes = b.finish(serde_json::json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": roots }],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "cameras": [{ "type": "perspective", "perspective": { "yfov": 0.5, "znear": 0.1, "zfar": 10.0 } }],
    }));
    let mut rig = load_gltf_bytes(&bytes, Path::new("quads.glb")).unwrap();
    rig.camera = headmotion::face::Camera {
        position: Vec3::new(0.0, 0.0, 1.0),
        rotation: glam::Quat::IDENTITY,
        yfov: 0.5,
        znear: 0.1,
        zfar: 10.0,
    };
    let config = RenderConfig {
        width: 32,
        height: 32,
        msaa: 1,
        background: Background::Solid([0, 0, 0]),
        ..Default::default()
    };
    let mut r = common::renderer(rig, config)?;
    let f = r.render_frame(&FrameInput::default()).unwrap();
    let i = (16 * 32 + 16) * 4;
    Some([f.rgba[i], f.rgba[i + 1], f.rgba[i + 2], f.rgba[i + 3]])
}

#[test]
fn alpha_modes_and_double_sided_materials_are_honoured() {
    let m = |mode: &str, extra: serde_json::Value| {
        let mut v = serde_json::json!({ "alphaMode": mode, "pbrMetallicRoughness": { "metallicFactor": 0.0 } });
        for (k, val) in extra.as_object().unwrap() {
            v[k] = val.clone();
        }
        v
    };
    let none = serde_json::json!({});
    let white = [255, 255, 255, 255];
    // A quad facing away: culled unless double-sided.
    let Some(culled) = centre_pixel(
        &[(0.0, 0.1, false, white)],
        serde_json::json!([m("OPAQUE", none.clone())]),
    ) else {
        return;
    };
    assert!(culled[0] < 10, "single-sided back face drawn: {culled:?}");
    let two = centre_pixel(
        &[(0.0, 0.1, false, white)],
        serde_json::json!([m("OPAQUE", serde_json::json!({ "doubleSided": true }))]),
    )
    .unwrap();
    assert!(two[0] > 60, "double-sided back face not drawn: {two:?}");
    // Mask: alpha 0.2 under the cutoff 0.5 is not drawn, 0.8 is.
    let faint = centre_pixel(
        &[(0.0, 0.1, true, [255, 255, 255, 51])],
        serde_json::json!([m("MASK", serde_json::json!({ "alphaCutoff": 0.5 }))]),
    )
    .unwrap();
    assert!(faint[0] < 10, "masked-out pixel drawn: {faint:?}");
    let solid = centre_pixel(
        &[(0.0, 0.1, true, [255, 255, 255, 204])],
        serde_json::json!([m("MASK", serde_json::json!({ "alphaCutoff": 0.5 }))]),
    )
    .unwrap();
    assert!(solid[0] > 60, "masked-in pixel not drawn: {solid:?}");
    // Blend: half-transparent blue over opaque red shows both, whatever
    // the order of the parts in the file.
    for order in [false, true] {
        let red = (-0.2, 0.2, true, [255, 0, 0, 255]);
        let blue = (0.0, 0.1, true, [0, 0, 255, 128]);
        let (quads, mats) = if order {
            (
                vec![blue, red],
                serde_json::json!([m("BLEND", none.clone()), m("OPAQUE", none.clone())]),
            )
        } else {
            (
                vec![red, blue],
                serde_json::json!([m("OPAQUE", none.clone()), m("BLEND", none.clone())]),
            )
        };
        let mixed = centre_pixel(&quads, mats).unwrap();
        assert!(
            mixed[0] > 40 && mixed[2] > 40,
            "blend order {order}: {mixed:?}"
        );
    }
}

#[test]
fn a_skinned_avatar_turns_its_head_at_the_head_joint_and_keeps_its_body() {
    // A column of four rings (y = 0, 0.1, 0.2, 0.3) skinned to Hips >
    // Neck > Head: the lower two rings to the hips, the third half to the
    // neck and half to the head, the top ring to the head.
    let bytes = common::skinned_column();
    let rig = load_gltf_bytes(&bytes, Path::new("avatar.glb")).unwrap();
    assert!(
        (rig.pivot - Vec3::new(0.0, 0.2, 0.0)).length() < 1e-6,
        "pivot {}",
        rig.pivot
    );
    let part = &rig.parts[0];
    assert_eq!(part.attach, Attach::Static);
    let w: Vec<f32> = (0..4).map(|r| part.head_weights[r * 8]).collect();
    assert_eq!(w, vec![0.0, 0.0, 0.5, 1.0]);
    assert!(
        (part.positions[31]
            - Vec3::new(
                0.04 * (std::f32::consts::TAU * 7.0 / 8.0).sin(),
                0.3,
                0.04 * (std::f32::consts::TAU * 7.0 / 8.0).cos()
            ))
        .length()
            < 1e-6
    );
    let config = RenderConfig {
        width: 96,
        height: 96,
        msaa: 1,
        background: Background::Transparent,
        ..Default::default()
    };
    let Some(mut r) = common::renderer(rig, config) else {
        return;
    };
    // Centroid x of the drawn pixels in the top and bottom fifth.
    let mut centroids = |roll: f32| {
        let f = r
            .render_frame(&FrameInput {
                pose: headmotion::motion::Pose::new(0.0, 0.0, roll),
                ..Default::default()
            })
            .unwrap();
        let img = image::RgbaImage::from_raw(96, 96, f.rgba).unwrap();
        let drawn: Vec<(u32, u32)> = img
            .enumerate_pixels()
            .filter(|(_, _, p)| p[3] > 0)
            .map(|(x, y, _)| (x, y))
            .collect();
        let (top, bottom) = (
            drawn.iter().map(|p| p.1).min().unwrap(),
            drawn.iter().map(|p| p.1).max().unwrap(),
        );
        let band = |lo: u32, hi: u32| {
            let xs: Vec<f32> = drawn
                .iter()
                .filter(|p| p.1 >= lo && p.1 <= hi)
                .map(|p| p.0 as f32)
                .collect();
            xs.iter().sum::<f32>() / xs.len() as f32
        };
        (band(top, top + 6), band(bottom - 6, bottom))
    };
    let (top0, bottom0) = centroids(0.0);
    let (top1, bottom1) = centroids(30.0);
    assert!(
        (top1 - top0).abs() > 3.0,
        "the head end tilts: {top0} -> {top1}"
    );
    assert!(
        (bottom1 - bottom0).abs() < 0.5,
        "the hips stay: {bottom0} -> {bottom1}"
    );
}

/// The box (x0, x1, y0, y1) of the pixels `rig` covers at rest in a `w`×`h`
/// frame on a transparent background (None: no renderer here).
fn drawn_box(rig: Rig, w: u32, h: u32) -> Option<(u32, u32, u32, u32)> {
    let config = RenderConfig {
        width: w,
        height: h,
        background: Background::Transparent,
        ..Default::default()
    };
    let mut r = common::renderer(rig, config)?;
    let f = r.render_frame(&FrameInput::default()).unwrap();
    let img = image::RgbaImage::from_raw(w, h, f.rgba).unwrap();
    let drawn: Vec<(u32, u32)> = img
        .enumerate_pixels()
        .filter(|(_, _, p)| p[3] > 0)
        .map(|(x, y, _)| (x, y))
        .collect();
    Some((
        drawn.iter().map(|p| p.0).min().unwrap(),
        drawn.iter().map(|p| p.0).max().unwrap(),
        drawn.iter().map(|p| p.1).min().unwrap(),
        drawn.iter().map(|p| p.1).max().unwrap(),
    ))
}

#[test]
fn framing_fills_the_frame_at_any_aspect_ratio() {
    use headmotion::face::Framing;
    for (w, h) in [(160u32, 90u32), (90, 160)] {
        let mut rig = common::bundled_rig();
        rig.camera = rig.framed_camera(Framing::Head, w as f32 / h as f32, 24f32.to_radians());
        let Some((x0, x1, y0, y1)) = drawn_box(rig, w, h) else {
            return;
        };
        // The head's box fills the tighter side to within the margin (the
        // neck below it is in view too, so the drawn height may reach the
        // frame's edge).
        let fill = ((x1 - x0 + 1) as f32 / w as f32).max((y1 - y0 + 1) as f32 / h as f32);
        assert!(
            fill > 0.85,
            "{w}x{h}: the head fills {fill:.2} of the frame"
        );
        assert!(
            ((x0 + x1) as f32 / 2.0 - w as f32 / 2.0).abs() < 3.0,
            "{w}x{h}: centred ({x0}..{x1})"
        );
        assert!(y0 > 0, "{w}x{h}: the top of the head is in the frame");
    }
}

/// The default view of a tall frame: the rig's camera keeps the view
/// across of a square frame, so the bundled bust is whole and centred, its
/// shoulders inside the frame with room above the head.
#[test]
fn tall_frames_show_the_whole_bust_by_default() {
    let rig = common::bundled_rig();
    assert_eq!(rig.camera.fitted(16.0 / 9.0), rig.camera);
    assert_eq!(rig.camera.fitted(1.0), rig.camera);
    let (w, h) = (90u32, 160u32);
    let mut tall = rig.clone();
    tall.camera = rig.camera.fitted(w as f32 / h as f32);
    assert!(tall.camera.yfov > rig.camera.yfov);
    let Some((x0, x1, y0, _)) = drawn_box(tall, w, h) else {
        return;
    };
    assert!(x0 > 0 && x1 < w - 1, "the shoulders are cut: {x0}..{x1}");
    assert!(
        (x1 - x0 + 1) as f32 > 0.6 * w as f32,
        "the bust is small: {x0}..{x1}"
    );
    assert!(
        ((x0 + x1) as f32 / 2.0 - w as f32 / 2.0).abs() < 3.0,
        "off centre: {x0}..{x1}"
    );
    assert!(
        y0 as f32 > 0.1 * h as f32,
        "no room above the head: top at {y0}"
    );
}

#[test]
fn weights_can_name_the_rigs_own_shapes() {
    let dir = common::scratch("own-shapes");
    let tri = |x: f32| format!("v -0.05 -0.03 0\nv {x} -0.03 0\nv 0 0.04 0\nf 1 2 3\n");
    std::fs::write(dir.join("neutral.obj"), tri(0.05)).unwrap();
    // A shape with no canonical counterpart.
    std::fs::write(dir.join("PupilDilate_L.obj"), tri(0.09)).unwrap();
    let rig = dir.to_str().unwrap();
    let still = |name: &str, weights: &str| -> (i32, Vec<u8>, String) {
        let out = dir.join(name);
        let o = common::run(&[
            "still",
            "--head",
            rig,
            "-o",
            out.to_str().unwrap(),
            "--size",
            "64x64",
            "--weights",
            weights,
        ]);
        let bytes = std::fs::read(&out).unwrap_or_default();
        (
            o.status.code().unwrap_or(-1),
            bytes,
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    if !common::gpu_available() {
        return;
    }
    let (code, plain, err) = still("plain.png", "");
    assert_eq!(code, 0, "{err}");
    let (code, dilated, err) = still("dilated.png", "PupilDilate_L=1");
    assert_eq!(code, 0, "{err}");
    assert_ne!(plain, dilated, "the rig's own shape changes the render");
    let (code, folded, err) = still("folded.png", "pupildilate-l=1");
    assert_eq!(code, 0, "{err}");
    assert_eq!(folded, dilated, "the own name matches after folding");
    let (code, _, err) = still("nope.png", "Nope=1");
    assert_eq!(code, 2);
    assert!(
        err.contains("unknown shape `Nope`") && err.contains("nor a shape of"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    // A track's columns may name the rig's own shapes too (folded); other
    // number columns are named in a warning, text columns in another.
    let track = dir.join("track.csv");
    std::fs::write(
        &track,
        "time_s,pitch_deg,yaw_deg,roll_deg,pupildilate-l,Nope,note\n0,0,0,0,1,0.5,start\n0.5,0,0,0,1,0.5,end\n",
    )
    .unwrap();
    let frames = dir.join("frames");
    let o = common::run(&[
        "render",
        "--track",
        track.to_str().unwrap(),
        "--head",
        rig,
        "--size",
        "64x64",
        "--frames",
        "0..0",
        "-q",
        "-o",
        frames.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("no shape of the rig: Nope") && err.contains("hold no numbers: note"),
        "{err}"
    );
    let pixels = |p: &Path| image::open(p).unwrap().to_rgba8().into_raw();
    assert_eq!(
        pixels(&frames.join("frame_000000.png")),
        pixels(&dir.join("dilated.png")),
        "the track's own-shape column renders like --weights"
    );
}

#[test]
fn malformed_skins_and_texture_coordinates_are_errors_not_panics() {
    // JOINTS_0 as floats, TEXCOORD_0 as VEC3: the glTF reader would stop
    // at an unreachable branch; the loader refuses them by name.
    let column = String::from_utf8_lossy(&common::skinned_column()).into_owned();
    assert!(column.contains("\"componentType\":5123"));
    let bad = common::skinned_column()
        .windows(20)
        .position(|w| w == b"\"componentType\":5123")
        .map(|at| {
            let mut v = common::skinned_column();
            v[at + 16..at + 20].copy_from_slice(b"5126");
            v
        })
        .unwrap();
    let e = load_gltf_bytes(&bad, Path::new("bad-skin.glb"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("JOINTS_0") && e.contains("VEC4 of u8 or u16"),
        "{e}"
    );
    let quad = textured_quad(Some(&checker_png()), None);
    let at = quad
        .windows(13)
        .position(|w| w == b"\"type\":\"VEC2\"")
        .expect("the texture coordinates' accessor");
    let mut bad = quad.clone();
    bad[at + 8..at + 12].copy_from_slice(b"VEC3");
    let e = load_gltf_bytes(&bad, Path::new("bad-uv.glb"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("TEXCOORD_0"), "{e}");
}

/// `export --head` of a skinned rig keys the joint `render` turns it at
/// (`Head`, not `Neck` 10 cm below it).
#[test]
fn export_of_a_skinned_rig_keys_the_joint_render_turns() {
    let dir = common::scratch("export-skinned");
    let rig = dir.join("avatar.glb");
    std::fs::write(&rig, common::skinned_column()).unwrap();
    let out = dir.join("anim.glb");
    let audio = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sample.wav");
    let o = common::run(&[
        "export",
        audio.to_str().unwrap(),
        "--head",
        rig.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--fps",
        "10",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let gltf = gltf::Gltf::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    let turned: Vec<String> = gltf
        .animations()
        .flat_map(|a| a.channels().collect::<Vec<_>>())
        .filter(|c| c.target().property() == gltf::animation::Property::Rotation)
        .map(|c| c.target().node().name().unwrap_or("").to_string())
        .collect();
    assert_eq!(turned, ["Head"], "rotation channels");
}
