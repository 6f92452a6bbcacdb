//! The bundled head, rig loading (glTF and OBJ sets), the ARKit name map,
//! and clear errors for broken rigs.

mod common;

use glam::Vec3;
use headmotion::face::load::{load_gltf_bytes, load_rig};
use headmotion::face::{
    morph_part, morph_part_reference, shape_index, Attach, Rig, ShapeMap, SHAPE_NAMES,
};
use headmotion::headgen;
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
    for (got, want) in eyes.iter().zip(headgen::EYE_CENTRES) {
        assert!(
            (*got - want).length() < 1e-5,
            "eye at {got}, expected {want}"
        );
    }
    assert!(
        (rig.pivot - headgen::PIVOT).length() < 1e-6,
        "pivot {}",
        rig.pivot
    );
    assert!((rig.camera.position - headgen::CAMERA_POSITION).length() < 1e-6);
    assert!((rig.camera.yfov - headgen::CAMERA_YFOV).abs() < 1e-6);
    assert!(
        rig.parts.iter().any(|p| p.attach == Attach::Static),
        "a static neck"
    );
    assert_eq!(head_part(&rig).targets.len(), 46);
}

#[test]
fn committed_head_matches_its_generator() {
    let bytes = headgen::head_glb(&headgen::build_head());
    let committed = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/head.glb")).unwrap();
    assert!(
        bytes == committed,
        "assets/head.glb is stale: run `cargo run --release --bin make-head`"
    );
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
    let total = head_part(&rig).positions.len();
    for name in SHAPE_NAMES {
        let moved = target_displacements(&rig, name);
        let significant: Vec<_> = moved.iter().filter(|(_, d)| d.length() > 1e-4).collect();
        assert!(!significant.is_empty(), "{name} moves nothing");
        assert!(
            significant.len() < total / 4,
            "{name} moves {} of {total} vertices",
            significant.len()
        );
        let max = significant
            .iter()
            .map(|(_, d)| d.length())
            .fold(0.0, f32::max);
        assert!(max < 0.05, "{name} moves a vertex {max} m");
        // One-sided shapes stay on their side (_L = +X, the subject's left);
        // for jaw sideways the suffix is a direction, the whole jaw moves.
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
            for (p, d) in &significant {
                assert!(
                    p.x * side > -0.004,
                    "{name} moves a vertex at x = {} by {d}",
                    p.x
                );
            }
        }
    }
    // Blink: upper-lid vertices near the eye move down.
    for (name, eye) in [
        ("AU45_Blink_L", headgen::EYE_CENTRES[0]),
        ("AU45_Blink_R", headgen::EYE_CENTRES[1]),
    ] {
        let moved = target_displacements(&rig, name);
        for (p, d) in moved.iter().filter(|(_, d)| d.length() > 1e-5) {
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
        .filter(|(p, _)| p.x.abs() < 0.01 && p.y < -0.10)
        .max_by(|a, b| a.0.z.total_cmp(&b.0.z))
        .unwrap();
    assert!(chin.1.y < -0.01, "chin at {} moves {:?}", chin.0, chin.1);
    assert!(
        chin.1.y.abs() > chin.1.z.abs(),
        "chin moves more back than down: {:?}",
        chin.1
    );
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
    weights[shape_index("AU26_JawDrop").unwrap()] = 0.7;
    weights[shape_index("AU45_Blink_L").unwrap()] = 1.0;
    weights[shape_index("AU12_LipCornerPuller_R").unwrap()] = -0.3;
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
    obj_rig.pivot = gltf_rig.pivot;
    obj_rig.camera = gltf_rig.camera;
    for (o, g) in obj_rig.parts.iter_mut().zip(&gltf_rig.parts) {
        o.attach = g.attach;
    }
    let config = RenderConfig {
        width: 192,
        height: 192,
        msaa: 1,
        background: Background::Transparent,
    };
    let Some(mut a) = common::renderer(gltf_rig, config) else {
        return;
    };
    let Some(mut b) = common::renderer(obj_rig, config) else {
        return;
    };
    let mut input = FrameInput {
        pose: headmotion::motion::Pose::new(8.0, -15.0, 4.0),
        gaze: (10.0, 5.0),
        ..Default::default()
    };
    input.weights[shape_index("AU26_JawDrop").unwrap()] = 0.8;
    input.weights[shape_index("AU45_Blink_R").unwrap()] = 1.0;
    let fa = a.render_frame(&input).unwrap();
    let fb = b.render_frame(&input).unwrap();
    let ia = image::RgbaImage::from_raw(192, 192, fa.rgba).unwrap();
    let ib = image::RgbaImage::from_raw(192, 192, fb.rgba).unwrap();
    let (score, _) = headmotion::compare::flip_images(&ia, &ib);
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
    canonical[shape_index("AU26_JawDrop").unwrap()] = 0.75;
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
