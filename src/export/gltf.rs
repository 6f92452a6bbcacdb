//! The glTF export: the rig itself (the bundled head, or a user's GLB) with
//! one animation added: the pivot node's rotation (the head pose, in the
//! DESIGN.md convention, which is glTF's own axes), the eye nodes' rotation
//! (gaze) and the morph weights of every morphed mesh, keyed at the output
//! rate with LINEAR interpolation. Blender, three.js and other glTF tools
//! play it as it is.

use super::ExportError;
use crate::face::glb::GlbBuilder;
use crate::face::ShapeMap;
use crate::motion::gaze_quat;
use crate::track::Track;
use glam::Quat;
use serde_json::{json, Value};

/// Splits GLB bytes into the JSON document and the binary chunk.
pub fn split_glb(bytes: &[u8], name: &str) -> Result<(Value, Vec<u8>), ExportError> {
    let err = |m: &str| ExportError::new(name, m);
    if !bytes.starts_with(b"glTF") {
        return Err(err("not a GLB file (export needs a binary .glb rig)"));
    }
    let chunks = crate::face::glb::read_chunks(bytes).map_err(|m| err(&m.0))?;
    let doc: Value =
        serde_json::from_slice(chunks.json).map_err(|e| err(&format!("bad JSON chunk: {e}")))?;
    if doc["buffers"]
        .as_array()
        .is_some_and(|b| b.iter().any(|x| x.get("uri").is_some()))
    {
        return Err(err(
            "the rig refers to external buffers; export needs a self-contained .glb",
        ));
    }
    Ok((doc, chunks.bin.unwrap_or_default().to_vec()))
}

fn node_rotation(node: &Value) -> Quat {
    match node["rotation"].as_array() {
        Some(r) if r.len() == 4 => {
            let f = |i: usize| r[i].as_f64().unwrap_or(0.0) as f32;
            Quat::from_xyzw(f(0), f(1), f(2), f(3)).normalize()
        }
        _ => Quat::IDENTITY,
    }
}

/// The rig `rig_glb` with the animation of `track` at `fps` added.
pub fn animated_glb(
    rig_glb: &[u8],
    rig_name: &str,
    track: &Track,
    fps: f64,
) -> Result<Vec<u8>, ExportError> {
    let (mut doc, bin) = split_glb(rig_glb, rig_name)?;
    let mut b = GlbBuilder {
        bin,
        buffer_views: doc["bufferViews"].as_array().cloned().unwrap_or_default(),
        accessors: doc["accessors"].as_array().cloned().unwrap_or_default(),
    };
    let samples: Vec<_> = track.frames(fps).collect();
    let times: Vec<f32> = samples.iter().map(|(t, _)| *t as f32).collect();
    let nodes = doc["nodes"].as_array().cloned().unwrap_or_default();
    let name_of = |n: &Value| n["name"].as_str().unwrap_or("").to_ascii_lowercase();
    let pivot = ["headpivot", "neck", "head"]
        .iter()
        .find_map(|want| nodes.iter().position(|n| name_of(n) == *want))
        .ok_or_else(|| {
            ExportError::new(
                rig_name,
                "no node named HeadPivot, neck or head to carry the head rotation",
            )
        })?;
    let time_acc = b.scalars(&times);
    let mut channels = Vec::new();
    let mut samplers = Vec::new();
    let mut add = |node: usize, path: &str, output: usize| {
        samplers.push(json!({ "input": time_acc, "output": output, "interpolation": "LINEAR" }));
        channels.push(
            json!({ "sampler": samplers.len() - 1, "target": { "node": node, "path": path } }),
        );
    };
    // Head pose on the pivot (composed with its rest rotation).
    let rest = node_rotation(&nodes[pivot]);
    let mut prev = Quat::IDENTITY;
    let rotations: Vec<[f32; 4]> = samples
        .iter()
        .map(|(_, f)| {
            let mut q = (f.pose.to_quat() * rest).normalize();
            if q.dot(prev) < 0.0 {
                q = -q; // keep consecutive keys in one hemisphere for LINEAR
            }
            prev = q;
            q.to_array()
        })
        .collect();
    let out = b.vec4(&rotations);
    add(pivot, "rotation", out);
    // Gaze on the eye nodes.
    for (i, n) in nodes.iter().enumerate() {
        if name_of(n).contains("eye") && n.get("mesh").is_some() {
            let rest = node_rotation(n);
            let r: Vec<[f32; 4]> = samples
                .iter()
                .map(|(_, f)| {
                    (gaze_quat(f.gaze.0, f.gaze.1) * rest)
                        .normalize()
                        .to_array()
                })
                .collect();
            let out = b.vec4(&r);
            add(i, "rotation", out);
        }
    }
    // Morph weights on every node whose mesh has named targets.
    let meshes = doc["meshes"].as_array().cloned().unwrap_or_default();
    for (i, n) in nodes.iter().enumerate() {
        let Some(m) = n["mesh"].as_u64().and_then(|m| meshes.get(m as usize)) else {
            continue;
        };
        let Some(names) = m["extras"]["targetNames"].as_array() else {
            continue;
        };
        let names: Vec<String> = names
            .iter()
            .map(|v| v.as_str().unwrap_or("").to_string())
            .collect();
        if names.is_empty() {
            continue;
        }
        let map = ShapeMap::new(&names);
        let mut flat = Vec::with_capacity(samples.len() * names.len());
        let mut row = vec![0f32; names.len()];
        for (_, f) in &samples {
            map.apply(&f.weights, &mut row);
            flat.extend_from_slice(&row);
        }
        let out = b.scalars(&flat);
        add(i, "weights", out);
    }
    let animations = doc["animations"].as_array().cloned().unwrap_or_default();
    let mut animations = animations;
    animations.push(json!({ "name": "headmotion", "channels": channels, "samplers": samplers }));
    doc["animations"] = Value::Array(animations);
    doc["asset"]["generator"] = json!("headmotion export");
    Ok(b.finish(doc))
}
