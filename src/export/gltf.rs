//! The glTF export: the rig itself (the bundled head, or a user's GLB) with
//! one animation added: the pivot node's rotation (the head pose, in the
//! convention of docs/DESIGN.md, Conventions, in glTF's own axes), the eye
//! nodes' rotation (gaze) and the morph weights of every morphed mesh, keyed
//! at the output rate with LINEAR interpolation. Blender, three.js and other
//! glTF tools play it as it is.
//!
//! The document is read into and written from the `gltf-json` types (re-
//! exported by the `gltf` crate), so everything else in the rig — materials,
//! extras, extensions, cameras — passes through as it was.

use super::ExportError;
use crate::face::ShapeMap;
use crate::motion::gaze_quat;
use crate::track::{FrameRate, Track};
use gj::validation::{Checked::Valid, USize64};
use glam::Quat;
use gltf::json as gj;
use std::borrow::Cow;

/// Splits GLB bytes into the glTF document and the binary chunk.
pub fn split_glb(bytes: &[u8], name: &str) -> Result<(gj::Root, Vec<u8>), ExportError> {
    let err = |m: &str| ExportError::new(name, m);
    if !bytes.starts_with(b"glTF") {
        return Err(err("not a GLB file (export needs a binary .glb rig)"));
    }
    let chunks = crate::face::glb::read_chunks(bytes).map_err(|m| err(&m.0))?;
    let root =
        gj::Root::from_slice(chunks.json).map_err(|e| err(&format!("bad JSON chunk: {e}")))?;
    if root.buffers.iter().any(|b| b.uri.is_some()) {
        return Err(err(
            "the rig refers to external buffers; export needs a self-contained .glb",
        ));
    }
    Ok((root, chunks.bin.unwrap_or_default().to_vec()))
}

fn node_rotation(node: &gj::Node) -> Quat {
    node.rotation
        .map(|r| Quat::from_array(r.0).normalize())
        .unwrap_or(Quat::IDENTITY)
}

/// Appends accessors (tightly packed, 4-byte aligned) to the binary chunk.
struct Keys<'a> {
    root: &'a mut gj::Root,
    bin: &'a mut Vec<u8>,
}

impl Keys<'_> {
    fn accessor(
        &mut self,
        bytes: &[u8],
        count: usize,
        type_: gj::accessor::Type,
        bounds: Option<(f32, f32)>,
    ) -> gj::Index<gj::Accessor> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let view = self.root.push(gj::buffer::View {
            buffer: gj::Index::new(0),
            byte_length: USize64::from(bytes.len()),
            byte_offset: Some(USize64::from(self.bin.len())),
            byte_stride: None,
            name: None,
            target: None,
            extensions: None,
            extras: Default::default(),
        });
        self.bin.extend_from_slice(bytes);
        self.root.push(gj::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(count),
            component_type: Valid(gj::accessor::GenericComponentType(
                gj::accessor::ComponentType::F32,
            )),
            extensions: None,
            extras: Default::default(),
            type_: Valid(type_),
            min: bounds.map(|(lo, _)| serde_json::json!([lo])),
            max: bounds.map(|(_, hi)| serde_json::json!([hi])),
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// Key times (with the bounds glTF requires of animation inputs).
    fn times(&mut self, data: &[f32]) -> gj::Index<gj::Accessor> {
        let lo = data.iter().copied().fold(f32::INFINITY, f32::min);
        let hi = data.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        self.accessor(
            bytemuck::cast_slice(data),
            data.len(),
            gj::accessor::Type::Scalar,
            Some((lo, hi)),
        )
    }

    fn rotations(&mut self, data: &[[f32; 4]]) -> gj::Index<gj::Accessor> {
        self.accessor(
            bytemuck::cast_slice(data),
            data.len(),
            gj::accessor::Type::Vec4,
            None,
        )
    }

    fn weights(&mut self, data: &[f32]) -> gj::Index<gj::Accessor> {
        self.accessor(
            bytemuck::cast_slice(data),
            data.len(),
            gj::accessor::Type::Scalar,
            None,
        )
    }
}

/// The rest rotation of node `k`'s parent in world axes (the product of
/// its ancestors' rotations; identity at the root).
fn ancestors_rotation(nodes: &[gj::Node], k: usize) -> Quat {
    let parent = |c: usize| {
        nodes
            .iter()
            .position(|n| n.children.iter().flatten().any(|x| x.value() == c))
    };
    let mut q = Quat::IDENTITY;
    let mut at = k;
    // A malformed file could hold a cycle; no chain is longer than the
    // node count.
    for _ in 0..nodes.len() {
        match parent(at) {
            Some(p) => {
                q = node_rotation(&nodes[p]) * q;
                at = p;
            }
            None => break,
        }
    }
    q
}

/// The rig `rig_glb` with the animation of `track` at `fps` added.
pub fn animated_glb(
    rig_glb: &[u8],
    rig_name: &str,
    track: &Track,
    fps: FrameRate,
) -> Result<Vec<u8>, ExportError> {
    let (mut root, mut bin) = split_glb(rig_glb, rig_name)?;
    let samples: Vec<_> = track.frames(fps).collect();
    let times: Vec<f32> = samples.iter().map(|(t, _)| *t as f32).collect();
    let nodes = root.nodes.clone();
    let meshes = root.meshes.clone();
    let name_of = |n: &gj::Node| n.name.as_deref().unwrap_or("").to_ascii_lowercase();
    // A skinned rig turns at its skin's head joint when rendered, so that
    // joint carries the rotation here too; else the node the head hangs
    // from.
    let skin_head = root.skins.first().and_then(|skin| {
        let names: Vec<&str> = skin
            .joints
            .iter()
            .map(|j| {
                nodes
                    .get(j.value())
                    .and_then(|n| n.name.as_deref())
                    .unwrap_or("")
            })
            .collect();
        crate::face::load::pick_head_joint(&names).map(|k| skin.joints[k].value())
    });
    let pivot = skin_head
        .or_else(|| {
            ["headpivot", "neck", "head"]
                .iter()
                .find_map(|want| nodes.iter().position(|n| name_of(n) == *want))
        })
        .ok_or_else(|| {
            ExportError::new(
                rig_name,
                "no node named HeadPivot, neck or head, nor a skin's head joint, to carry the head rotation",
            )
        })?;
    // The pose is a rotation in world axes; a joint's rotation is in its
    // parent's axes, so the pose is carried into them.
    let parent_rotation = ancestors_rotation(&nodes, pivot);
    if root.buffers.is_empty() {
        root.buffers.push(gj::Buffer {
            byte_length: USize64(0),
            name: None,
            uri: None,
            extensions: None,
            extras: Default::default(),
        });
    }
    let mut keys = Keys {
        root: &mut root,
        bin: &mut bin,
    };
    let time_acc = keys.times(&times);
    let mut channels: Vec<(usize, gj::animation::Property, gj::Index<gj::Accessor>)> = Vec::new();
    // Head pose on the pivot (composed with its rest rotation).
    let rest = node_rotation(&nodes[pivot]);
    let mut prev = Quat::IDENTITY;
    let rotations: Vec<[f32; 4]> = samples
        .iter()
        .map(|(_, f)| {
            let pose = parent_rotation.inverse() * f.pose.to_quat() * parent_rotation;
            let mut q = (pose * rest).normalize();
            if q.dot(prev) < 0.0 {
                q = -q; // keep consecutive keys in one hemisphere for LINEAR
            }
            prev = q;
            q.to_array()
        })
        .collect();
    let out = keys.rotations(&rotations);
    channels.push((pivot, gj::animation::Property::Rotation, out));
    // Gaze on the eye nodes.
    for (i, n) in nodes.iter().enumerate() {
        if name_of(n).contains("eye") && n.mesh.is_some() {
            let rest = node_rotation(n);
            let r: Vec<[f32; 4]> = samples
                .iter()
                .map(|(_, f)| {
                    (gaze_quat(f.gaze.0, f.gaze.1) * rest)
                        .normalize()
                        .to_array()
                })
                .collect();
            let out = keys.rotations(&r);
            channels.push((i, gj::animation::Property::Rotation, out));
        }
    }
    // Morph weights on every node whose mesh has named targets.
    for (i, n) in nodes.iter().enumerate() {
        let Some(m) = n.mesh.and_then(|m| meshes.get(m.value())) else {
            continue;
        };
        let names = crate::face::glb::target_names(&m.extras);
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
        let out = keys.weights(&flat);
        channels.push((i, gj::animation::Property::MorphTargetWeights, out));
    }
    let mut animation = gj::Animation {
        extensions: None,
        extras: Default::default(),
        channels: Vec::new(),
        name: Some("headmotion".into()),
        samplers: Vec::new(),
    };
    for (node, property, output) in channels {
        animation.samplers.push(gj::animation::Sampler {
            extensions: None,
            extras: Default::default(),
            input: time_acc,
            interpolation: Valid(gj::animation::Interpolation::Linear),
            output,
        });
        animation.channels.push(gj::animation::Channel {
            sampler: gj::Index::new(animation.samplers.len() as u32 - 1),
            target: gj::animation::Target {
                extensions: None,
                extras: Default::default(),
                node: gj::Index::new(node as u32),
                path: Valid(property),
            },
            extensions: None,
            extras: Default::default(),
        });
    }
    root.animations.push(animation);
    root.asset.generator = Some("headmotion export".into());
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    root.buffers[0].byte_length = USize64::from(bin.len());
    let json = root
        .to_vec()
        .map_err(|e| ExportError::new(rig_name, &format!("cannot write the glTF JSON: {e}")))?;
    gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: 0,
        },
        json: Cow::Owned(json),
        bin: Some(Cow::Owned(bin)),
    }
    .to_vec()
    .map_err(|e| ExportError::new(rig_name, &format!("cannot write the GLB: {e}")))
}
