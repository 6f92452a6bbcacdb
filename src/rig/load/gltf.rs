//! glTF 2.0 / GLB rigs, read in named steps: [`parse`] (pre-checks, the
//! parser, the buffers), [`walk_nodes`] (world transforms and ancestry),
//! [`find_pivot`] (the neck), [`read_primitive`] for every triangle
//! primitive (geometry, colours, morph targets, what moves it), and
//! [`find_camera`].

use super::checks::{check_accessor, check_kind, check_primitive_accessors, Kind};
use super::{
    bbox_centre, default_pivot, invalid, is_eye_name, sparse_target, unify_eyes, RigError,
};
use crate::rig::texture::{Texture, Wrap};
use crate::rig::{parts_bounds, AlphaMode, Attach, Camera, Part, Rig};
use glam::{Mat3, Mat4, Vec3};
use std::path::Path;
use std::sync::Arc;

/// Loads a glTF rig from bytes; `path` names it in errors and is the base
/// for external buffers.
pub fn load_gltf_bytes(bytes: &[u8], path: &Path) -> Result<Rig, RigError> {
    let (document, buffers) = parse(bytes, path)?;
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next())
        .ok_or_else(|| invalid(path, "no scene"))?;
    let visits = walk_nodes(&scene, path)?;
    let pivot_node = find_pivot(&visits);
    // What turns with the head: the subtree of the head joint. When the
    // pivot-named node is the face mesh itself, the joint is its parent, so
    // teeth, tongue, lashes and eyes beside the face turn with it; without
    // a parent, every root. Nodes named as the body stay in any case.
    let head_root = pivot_node.map(
        |(pi, _)| match visits.iter().find(|v| v.node.index() == pi) {
            Some(v) if v.node.mesh().is_some() => v.ancestors.last().copied(),
            _ => Some(pi),
        },
    );
    let textures = load_textures(&document, &buffers, path)?;
    let mut parts = Vec::new();
    let mut shape_names: Vec<String> = Vec::new();
    for v in &visits {
        let Some(mesh) = v.node.mesh() else { continue };
        let in_head = match head_root {
            Some(Some(root)) => v.ancestors.contains(&root) || v.node.index() == root,
            Some(None) | None => true,
        };
        let body = [v.node.name(), mesh.name()]
            .into_iter()
            .flatten()
            .any(is_body_name);
        let under_pivot = in_head && !body;
        let extras: Option<serde_json::Value> = mesh
            .extras()
            .as_ref()
            .and_then(|raw| serde_json::from_str(raw.get()).ok());
        for (pi, prim) in mesh.primitives().enumerate() {
            if prim.mode() != gltf::mesh::Mode::Triangles {
                continue;
            }
            let context = PrimitiveContext {
                path,
                buffers: &buffers,
                visit: v,
                mesh: &mesh,
                textures: &textures,
                visits: &visits,
                under_pivot,
                label: format!(
                    "mesh {} ('{}') primitive {pi}",
                    mesh.index(),
                    mesh.name().unwrap_or("")
                ),
                extras: extras.as_ref(),
            };
            parts.push(read_primitive(&context, &prim, &mut shape_names)?);
        }
    }
    if parts.iter().all(|p| p.indices.is_empty()) {
        return Err(invalid(path, "no mesh with triangles in the scene"));
    }
    unify_eyes(&mut parts);
    let (lo, hi) = parts_bounds(&parts);
    // A skinned avatar turns its head about its head joint.
    let skin_head = visits.iter().find_map(|v| {
        let h = head_joint(&v.node.skin()?)?;
        visits
            .iter()
            .find(|j| j.node.index() == h)
            .map(|j| j.world.transform_point3(Vec3::ZERO))
    });
    let pivot = skin_head
        .or(pivot_node.map(|(_, p)| p))
        .unwrap_or_else(|| default_pivot(lo, hi));
    let camera = find_camera(&visits).unwrap_or_else(|| Rig::framing_camera(lo, hi));
    Ok(Rig {
        parts,
        shape_names,
        pivot,
        camera,
    })
}

/// The document and its buffers. The gltf crate does part of the GLB length
/// arithmetic unchecked and indexes accessors unchecked in its validation:
/// both are checked first.
fn parse(bytes: &[u8], path: &Path) -> Result<(gltf::Document, Vec<Vec<u8>>), RigError> {
    let json = if bytes.starts_with(b"glTF") {
        crate::rig::glb::read_chunks(bytes)
            .map_err(|m| invalid(path, format!("not a valid glTF file: {m}")))?
            .json
    } else {
        bytes
    };
    check_primitive_accessors(json)
        .map_err(|m| invalid(path, format!("not a valid glTF file: {m}")))?;
    // Last line of defence against panics inside the parser on malformed
    // documents the checks above do not anticipate.
    let parsed = std::panic::catch_unwind(|| gltf::Gltf::from_slice(bytes)).map_err(|_| {
        invalid(
            path,
            "not a valid glTF file: the glTF parser failed on malformed content",
        )
    })?;
    let gltf = parsed.map_err(|e| invalid(path, format!("not a valid glTF file: {e}")))?;
    let base = path.parent().unwrap_or(Path::new("."));
    let gltf::Gltf { document, blob } = gltf;
    let buffers = gltf::import_buffers(&document, Some(base), blob)
        .map_err(|e| invalid(path, format!("buffer: {e}")))?;
    Ok((document, buffers.into_iter().map(|b| b.0).collect()))
}

/// A node with its world transform and the indices of its ancestors.
struct Visit<'a> {
    node: gltf::Node<'a>,
    world: Mat4,
    ancestors: Vec<usize>,
}

/// Every node of the scene, in index order, with world transforms; cycles,
/// absurd depths and non-finite transforms are errors.
fn walk_nodes<'a>(scene: &gltf::Scene<'a>, path: &Path) -> Result<Vec<Visit<'a>>, RigError> {
    let mut visits = Vec::new();
    let mut stack: Vec<(gltf::Node, Mat4, Vec<usize>)> = scene
        .nodes()
        .map(|n| (n, Mat4::IDENTITY, Vec::new()))
        .collect();
    let mut guard = 0usize;
    while let Some((node, parent, ancestors)) = stack.pop() {
        guard += 1;
        if guard > 100_000 || ancestors.contains(&node.index()) {
            return Err(invalid(path, "node hierarchy has a cycle or is too deep"));
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if !world.is_finite() {
            return Err(invalid(
                path,
                format!("node {} has a non-finite transform", node.index()),
            ));
        }
        let mut child_ancestors = ancestors.clone();
        child_ancestors.push(node.index());
        for child in node.children() {
            stack.push((child, world, child_ancestors.clone()));
        }
        visits.push(Visit {
            node,
            world,
            ancestors,
        });
    }
    visits.sort_by_key(|v| v.node.index());
    Ok(visits)
}

/// The neck pivot (node index, world position): a pivot-named node that is
/// an ancestor of (or is) a mesh node with morph targets; else any
/// pivot-named node.
fn find_pivot(visits: &[Visit]) -> Option<(usize, Vec3)> {
    let is_pivot_name = |n: &str| {
        let n = n.to_ascii_lowercase();
        n == "headpivot" || n == "neck" || n == "head" || n == "head_pivot"
    };
    let morph_node = visits.iter().find(|v| {
        v.node
            .mesh()
            .is_some_and(|m| m.primitives().any(|p| p.morph_targets().next().is_some()))
    });
    visits
        .iter()
        .filter(|v| v.node.name().is_some_and(is_pivot_name))
        .find(|v| {
            morph_node.is_some_and(|m| {
                m.node.index() == v.node.index() || m.ancestors.contains(&v.node.index())
            })
        })
        .or_else(|| {
            visits
                .iter()
                .find(|v| v.node.name().is_some_and(is_pivot_name))
        })
        .map(|v| (v.node.index(), v.world.transform_point3(Vec3::ZERO)))
}

/// Whether a node or mesh name names the body below the head (which stays
/// when the head turns): neck, body, torso, chest, shoulders, spine, hips.
fn is_body_name(name: &str) -> bool {
    let n = name.to_ascii_lowercase();
    [
        "neck", "body", "torso", "chest", "shoulder", "spine", "hips", "pelvis",
    ]
    .iter()
    .any(|k| n.contains(k))
}

/// The first perspective camera node with sane settings.
fn find_camera(visits: &[Visit]) -> Option<Camera> {
    visits
        .iter()
        .find_map(|v| {
            let cam = v.node.camera()?;
            let (yfov, znear, zfar) = match cam.projection() {
                gltf::camera::Projection::Perspective(p) => (p.yfov(), p.znear(), p.zfar()),
                gltf::camera::Projection::Orthographic(_) => return None,
            };
            let (_, rotation, position) = v.world.to_scale_rotation_translation();
            let far = zfar.unwrap_or(znear * 1e4);
            Some(Camera {
                position,
                rotation: rotation.normalize(),
                yfov,
                znear,
                zfar: far,
            })
        })
        .filter(|c| {
            c.yfov > 0.0
                && c.yfov < 3.1
                && c.znear > 0.0
                && c.zfar > c.znear
                && c.position.is_finite()
        })
}

/// What one primitive is read with.
struct PrimitiveContext<'a> {
    path: &'a Path,
    buffers: &'a [Vec<u8>],
    visit: &'a Visit<'a>,
    mesh: &'a gltf::Mesh<'a>,
    /// Every texture of the document, decoded (`None`: not a base colour).
    textures: &'a [Option<Arc<Texture>>],
    /// Every node of the scene (for skins' joints).
    visits: &'a [Visit<'a>],
    under_pivot: bool,
    /// "mesh 0 ('Face') primitive 1", for messages.
    label: String,
    /// The mesh's extras as JSON (`None`: none, or not JSON).
    extras: Option<&'a serde_json::Value>,
}

impl PrimitiveContext<'_> {
    fn error(&self, what: impl std::fmt::Display) -> RigError {
        invalid(self.path, format!("{} {what}", self.label))
    }
}

/// One triangle primitive as a part in rig space: its accessors checked,
/// geometry and colours read, morph targets added to `shape_names`, and
/// what moves it (an eye, the head, nothing).
fn read_primitive(
    c: &PrimitiveContext,
    prim: &gltf::Primitive,
    shape_names: &mut Vec<String>,
) -> Result<Part, RigError> {
    check_primitive(c, prim)?;
    let world = c.visit.world;
    let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
    let reader = prim.reader(|b| c.buffers.get(b.index()).map(|d| d.as_slice()));
    let local: Vec<Vec3> = reader
        .read_positions()
        .ok_or_else(|| c.error(": no POSITION attribute"))?
        .map(Vec3::from)
        .collect();
    let count = local.len();
    // A skinned mesh: each vertex placed by its joints at the rest pose
    // (the node's own transform does not apply), and how much of it the
    // head joint carries.
    let skin = read_skin(c, &reader, count)?;
    let vertex_matrix = |i: usize| skin.as_ref().map_or(world, |s| s.matrices[i]);
    let positions: Vec<Vec3> = local
        .iter()
        .enumerate()
        .map(|(i, p)| vertex_matrix(i).transform_point3(*p))
        .collect();
    if positions.iter().any(|p| !p.is_finite()) {
        return Err(c.error(": NaN or infinite vertex positions"));
    }
    let indices: Vec<u32> = match reader.read_indices() {
        Some(ix) => ix.into_u32().collect(),
        None => (0..count as u32).collect(),
    };
    if !indices.len().is_multiple_of(3) {
        return Err(c.error(format!(
            ": index count {} is not a multiple of 3",
            indices.len()
        )));
    }
    if let Some(bad) = indices.iter().find(|&&i| i as usize >= count) {
        return Err(c.error(format!(
            ": index {bad} out of range (the mesh has {count} vertices)"
        )));
    }
    let normals: Vec<Vec3> = match reader.read_normals() {
        Some(n) => n
            .enumerate()
            .map(|(i, n)| {
                let m = match &skin {
                    Some(_) => Mat3::from_mat4(vertex_matrix(i)).inverse().transpose(),
                    None => normal_matrix,
                };
                (m * Vec3::from(n)).normalize_or(Vec3::Y)
            })
            .collect(),
        None => crate::rig::mesh_normals(&positions, &indices),
    };
    if normals.len() != count {
        return Err(c.error(format!(": {} normals for {count} vertices", normals.len())));
    }
    let colors = read_colors(prim, &reader, count);
    if colors.len() != count {
        return Err(c.error(format!(": {} colours for {count} vertices", colors.len())));
    }
    let look = read_look(c, prim, &colors)?;
    let narrow = read_narrow(c, prim, count)?;
    let opening = read_opening(c, count)?;
    let linear: Vec<Mat3> = match &skin {
        Some(s) => s.matrices.iter().map(|m| Mat3::from_mat4(*m)).collect(),
        None => vec![Mat3::from_mat4(world)],
    };
    let normal_linear: Vec<Mat3> = linear.iter().map(|m| m.inverse().transpose()).collect();
    let targets = read_targets(c, &reader, count, (&linear, &normal_linear), shape_names)?;
    // The base-colour texture and the coordinates it reads.
    let (uvs, texture) = match prim
        .material()
        .pbr_metallic_roughness()
        .base_color_texture()
    {
        Some(info) => {
            let texture = c.textures.get(info.texture().index()).cloned().flatten();
            let uvs: Vec<[f32; 2]> = reader
                .read_tex_coords(info.tex_coord())
                .map(|t| t.into_f32().collect())
                .unwrap_or_default();
            if uvs.is_empty() {
                return Err(c.error(format!(
                    ": the base colour texture reads TEXCOORD_{}, which the primitive lacks",
                    info.tex_coord()
                )));
            }
            if uvs.len() != count || uvs.iter().flatten().any(|v| !v.is_finite()) {
                return Err(c.error(format!(
                    ": TEXCOORD_{} has {} finite pairs for {count} vertices",
                    info.tex_coord(),
                    uvs.len()
                )));
            }
            (uvs, texture)
        }
        None => (Vec::new(), None),
    };
    let node_name = c.visit.node.name().unwrap_or("").to_string();
    let mesh_name = c.mesh.name().unwrap_or("").to_string();
    let material_name = prim.material().name().unwrap_or("").to_string();
    let is_eye = is_eye_name(&[&node_name, &mesh_name, &material_name]);
    // Skinned parts carried wholly by the head (or not at all) are rigid;
    // the rest blend per vertex.
    let eye = is_eye && targets.is_empty();
    let turns = match &skin {
        Some(s) => s.head.iter().all(|w| *w >= 0.999),
        None => c.under_pivot,
    };
    let still = skin
        .as_ref()
        .is_some_and(|s| s.head.iter().all(|w| *w <= 0.001));
    let (attach, head_weights) = match skin {
        Some(s) if !turns && !still => (Attach::Static, s.head),
        _ if still => (Attach::Static, Vec::new()),
        _ if eye => (
            Attach::Eye {
                centre: bbox_centre(&positions),
            },
            Vec::new(),
        ),
        _ if turns => (Attach::Head, Vec::new()),
        _ => (Attach::Static, Vec::new()),
    };
    Ok(Part {
        name: if node_name.is_empty() {
            mesh_name
        } else {
            node_name
        },
        attach,
        positions,
        normals,
        colors,
        indices,
        targets,
        uvs,
        texture,
        alpha: match prim.material().alpha_mode() {
            gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
            gltf::material::AlphaMode::Mask => {
                AlphaMode::Mask(prim.material().alpha_cutoff().unwrap_or(0.5))
            }
            gltf::material::AlphaMode::Blend => AlphaMode::Blend,
        },
        double_sided: prim.material().double_sided(),
        head_weights,
        look,
        narrow,
        opening,
    })
}

/// A skinned primitive at its rest pose: per vertex, the blended joint
/// matrix (Σ wᵢ · joint worldᵢ · inverse bindᵢ) and the share of the
/// weights on the head joint and the joints below it.
struct RestSkin {
    matrices: Vec<Mat4>,
    head: Vec<f32>,
}

/// The node index of a skin's head joint: a joint named `Head` (any case,
/// after a `prefix:` such as Mixamo's `mixamorig:`), else one whose name
/// contains `head` but is not an end or top marker.
fn head_joint(skin: &gltf::Skin) -> Option<usize> {
    let joints: Vec<gltf::Node> = skin.joints().collect();
    let names: Vec<&str> = joints.iter().map(|n| n.name().unwrap_or("")).collect();
    pick_head_joint(&names).map(|k| joints[k].index())
}

/// Which of a skin's joint names is the head joint (its position in
/// `names`), by the rule [`head_joint`] states; `export` keys the same one.
pub fn pick_head_joint(names: &[&str]) -> Option<usize> {
    let base = |n: &str| n.rsplit(':').next().unwrap_or(n).to_ascii_lowercase();
    names.iter().position(|n| base(n) == "head").or_else(|| {
        names.iter().position(|n| {
            let b = base(n);
            b.contains("head") && !b.contains("end") && !b.contains("top")
        })
    })
}

/// The rest pose of the primitive's skin, when its node has one and the
/// primitive has JOINTS_0 and WEIGHTS_0.
fn read_skin<'a, 's, F>(
    c: &PrimitiveContext,
    reader: &gltf::mesh::Reader<'a, 's, F>,
    count: usize,
) -> Result<Option<RestSkin>, RigError>
where
    F: Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>,
{
    let Some(skin) = c.visit.node.skin() else {
        return Ok(None);
    };
    let (Some(joints), Some(weights)) = (reader.read_joints(0), reader.read_weights(0)) else {
        return Ok(None);
    };
    let joints: Vec<[u16; 4]> = joints.into_u16().collect();
    let weights: Vec<[f32; 4]> = weights.into_f32().collect();
    if joints.len() != count || weights.len() != count {
        return Err(c.error(format!(
            ": JOINTS_0/WEIGHTS_0 have {}/{} entries for {count} vertices",
            joints.len(),
            weights.len()
        )));
    }
    let nodes: Vec<gltf::Node> = skin.joints().collect();
    let ibm: Vec<Mat4> = match skin.inverse_bind_matrices() {
        Some(a) => {
            check_accessor(&a, c.buffers)
                .map_err(|m| c.error(format!("inverse bind matrices: {m}")))?;
            if a.dimensions() != gltf::accessor::Dimensions::Mat4
                || a.data_type() != gltf::accessor::DataType::F32
                || a.count() < nodes.len()
            {
                return Err(c.error(format!(
                    "skin {}: inverse bind matrices must be {} MAT4 floats",
                    skin.index(),
                    nodes.len()
                )));
            }
            let r = skin.reader(|b| c.buffers.get(b.index()).map(|d| d.as_slice()));
            r.read_inverse_bind_matrices()
                .map(|m| m.map(|m| Mat4::from_cols_array_2d(&m)).collect())
                .unwrap_or_default()
        }
        None => vec![Mat4::IDENTITY; nodes.len()],
    };
    let world_of = |n: &gltf::Node| {
        c.visits
            .iter()
            .find(|v| v.node.index() == n.index())
            .map(|v| v.world)
    };
    let mut joint_matrix = Vec::with_capacity(nodes.len());
    for (k, n) in nodes.iter().enumerate() {
        let w = world_of(n).ok_or_else(|| {
            c.error(format!(
                "skin {}: joint {k} is not in the scene",
                skin.index()
            ))
        })?;
        joint_matrix.push(w * ibm.get(k).copied().unwrap_or(Mat4::IDENTITY));
    }
    let head = head_joint(&skin);
    let in_head: Vec<bool> = nodes
        .iter()
        .map(|n| {
            head.is_some_and(|h| {
                n.index() == h
                    || c.visits
                        .iter()
                        .find(|v| v.node.index() == n.index())
                        .is_some_and(|v| v.ancestors.contains(&h))
            })
        })
        .collect();
    let mut matrices = Vec::with_capacity(count);
    let mut head_share = Vec::with_capacity(count);
    for (j, w) in joints.iter().zip(&weights) {
        let total: f32 = w.iter().filter(|v| v.is_finite() && **v > 0.0).sum();
        if total <= 0.0 {
            return Err(c.error(": a vertex has no positive skin weight"));
        }
        let mut m = Mat4::ZERO;
        let mut share = 0.0;
        for k in 0..4 {
            let wk = if w[k].is_finite() && w[k] > 0.0 {
                w[k] / total
            } else {
                0.0
            };
            if wk == 0.0 {
                continue;
            }
            let ji = j[k] as usize;
            let jm = joint_matrix.get(ji).ok_or_else(|| {
                c.error(format!(
                    ": joint {ji} out of range (the skin has {})",
                    nodes.len()
                ))
            })?;
            m += *jm * wk;
            if in_head[ji] {
                share += wk;
            }
        }
        matrices.push(m);
        head_share.push(share);
    }
    Ok(Some(RestSkin {
        matrices,
        head: head_share,
    }))
}

/// Decodes every texture the materials use as base colour, by texture
/// index, with its sampler's wrap and filter modes. Images are read from a
/// buffer view (GLB) or a file beside the glTF; a missing, undecodable or
/// oversized image is an error naming it.
fn load_textures(
    document: &gltf::Document,
    buffers: &[Vec<u8>],
    path: &Path,
) -> Result<Vec<Option<Arc<Texture>>>, RigError> {
    let used: Vec<usize> = document
        .materials()
        .filter_map(|m| m.pbr_metallic_roughness().base_color_texture())
        .map(|info| info.texture().index())
        .collect();
    let json = document.as_json();
    let mut out = vec![None; document.textures().count()];
    for texture in document.textures() {
        if !used.contains(&texture.index()) {
            continue;
        }
        let image_index = json.textures[texture.index()].source.value();
        let image: &gltf::json::Image = json
            .images
            .get(image_index)
            .ok_or_else(|| invalid(path, format!("texture {} has no image", texture.index())))?;
        let label = format!("image {image_index}");
        let bytes: Vec<u8> = match (&image.buffer_view, &image.uri) {
            (Some(view), _) => {
                let view = json
                    .buffer_views
                    .get(view.value())
                    .ok_or_else(|| invalid(path, format!("{label}: no such buffer view")))?;
                let buffer = buffers
                    .get(view.buffer.value())
                    .ok_or_else(|| invalid(path, format!("{label}: no such buffer")))?;
                let start = view.byte_offset.map_or(0, |o| o.0 as usize);
                let end = start.checked_add(view.byte_length.0 as usize);
                match end {
                    Some(end) if end <= buffer.len() => buffer[start..end].to_vec(),
                    _ => return Err(invalid(path, format!("{label}: buffer view past its buffer"))),
                }
            }
            (None, Some(uri)) if uri.starts_with("data:") => {
                return Err(invalid(
                    path,
                    format!("{label}: images as data: URIs are not read; pack the rig as GLB or keep the image as a file"),
                ))
            }
            (None, Some(uri)) => {
                let file = path
                    .parent()
                    .unwrap_or(Path::new("."))
                    .join(uri.replace("%20", " "));
                std::fs::read(&file).map_err(|e| {
                    invalid(path, format!("texture {}: cannot read: {e}", file.display()))
                })?
            }
            (None, None) => return Err(invalid(path, format!("{label} has neither a buffer view nor a uri"))),
        };
        let name = image.name.clone().unwrap_or(label);
        let mut decoded =
            crate::rig::texture::decode(&bytes, &name).map_err(|e| invalid(path, e))?;
        let sampler = texture.sampler();
        let wrap = |w: gltf::texture::WrappingMode| match w {
            gltf::texture::WrappingMode::ClampToEdge => Wrap::Clamp,
            gltf::texture::WrappingMode::MirroredRepeat => Wrap::Mirror,
            gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        };
        decoded.wrap = [wrap(sampler.wrap_s()), wrap(sampler.wrap_t())];
        decoded.nearest = sampler.mag_filter() == Some(gltf::texture::MagFilter::Nearest);
        out[texture.index()] = Some(Arc::new(decoded));
    }
    Ok(out)
}

/// Checks every accessor the primitive will be read through.
fn check_primitive(c: &PrimitiveContext, prim: &gltf::Primitive) -> Result<(), RigError> {
    for (semantic, accessor) in prim.attributes() {
        let kind = match semantic {
            gltf::Semantic::Positions | gltf::Semantic::Normals => Kind::Vec3F32,
            gltf::Semantic::Colors(_) => Kind::Color,
            gltf::Semantic::TexCoords(_) => Kind::TexCoord,
            gltf::Semantic::Joints(_) => Kind::Joints,
            gltf::Semantic::Weights(_) => Kind::Weights,
            _ => Kind::Any,
        };
        check_kind(&accessor, kind)
            .and_then(|_| check_accessor(&accessor, c.buffers))
            .map_err(|m| c.error(format!("{}: {m}", semantic.to_string())))?;
    }
    if let Some(a) = prim.indices() {
        check_kind(&a, Kind::Index)
            .and_then(|_| check_accessor(&a, c.buffers))
            .map_err(|m| c.error(format!("indices: {m}")))?;
    }
    let count = prim
        .get(&gltf::Semantic::Positions)
        .map_or(0, |a| a.count());
    let names = target_names(c.mesh);
    for (ti, target) in prim.morph_targets().enumerate() {
        let name = target_name(&names, c.mesh, ti);
        for a in [target.positions(), target.normals()].into_iter().flatten() {
            check_kind(&a, Kind::Vec3F32)
                .and_then(|_| check_accessor(&a, c.buffers))
                .map_err(|m| c.error(format!("target '{name}': {m}")))?;
            if a.count() != count {
                return Err(c.error(format!(
                    "target '{name}': {} vertices, the mesh has {count}",
                    a.count()
                )));
            }
        }
    }
    Ok(())
}

/// An application-specific attribute `_NAME` of normalised unsigned-byte
/// VEC4 values, one per vertex (`count`), if the primitive has it.
fn read_rgba8(
    c: &PrimitiveContext,
    prim: &gltf::Primitive,
    name: &str,
    count: usize,
) -> Result<Option<Vec<[u8; 4]>>, RigError> {
    let Some(a) = prim.get(&gltf::Semantic::Extras(name.to_string())) else {
        return Ok(None);
    };
    if a.data_type() != gltf::accessor::DataType::U8
        || a.dimensions() != gltf::accessor::Dimensions::Vec4
        || a.count() != count
    {
        return Err(c.error(format!(
            ": _{name} must be {count} unsigned-byte VEC4 values, one per vertex"
        )));
    }
    gltf::accessor::Iter::<[u8; 4]>::new(a, |b| c.buffers.get(b.index()).map(|d| d.as_slice()))
        .map(|it| it.collect::<Vec<_>>())
        .filter(|v| v.len() == count)
        .map(Some)
        .ok_or_else(|| c.error(format!(": _{name} could not be read")))
}

/// The bundled head's look attributes: `_LOOK` (masks) and `_SKIN` (the
/// colours under the painted hair; `colors` where absent), each
/// normalised unsigned-byte VEC4 with one value per vertex.
fn read_look(
    c: &PrimitiveContext,
    prim: &gltf::Primitive,
    colors: &[[u8; 4]],
) -> Result<Option<crate::face::Look>, RigError> {
    let Some(masks) = read_rgba8(c, prim, "LOOK", colors.len())? else {
        return Ok(None);
    };
    let base = read_rgba8(c, prim, "SKIN", colors.len())?.unwrap_or_else(|| colors.to_vec());
    Ok(Some(crate::face::Look { masks, base }))
}

/// The bundled head's mouth colours with the lips nearly together
/// (`_NARROW`) and the mesh's `lipGap` extras (`rest`, `narrow` and `wide`
/// gaps in metres, `shapes`: what each shape adds to the gap), which go
/// together: either without the other is an error.
fn read_narrow(
    c: &PrimitiveContext,
    prim: &gltf::Primitive,
    count: usize,
) -> Result<Option<crate::rig::Narrow>, RigError> {
    let colors = read_rgba8(c, prim, "NARROW", count)?;
    let gap = c.extras.and_then(|e| e.get("lipGap"));
    let (colors, gap) = match (colors, gap) {
        (None, None) => return Ok(None),
        (Some(colors), Some(gap)) => (colors, gap),
        _ => {
            return Err(c.error(
                ": _NARROW colours and the mesh's lipGap extras come together (one is missing)",
            ))
        }
    };
    let bad =
        || c.error(": lipGap must hold finite numbers rest, narrow, wide and an object of shapes");
    let number = |key: &str| {
        gap.get(key)
            .and_then(|v| v.as_f64())
            .map(|v| v as f32)
            .filter(|v| v.is_finite())
            .ok_or_else(bad)
    };
    let shapes = gap
        .get("shapes")
        .and_then(|s| s.as_object())
        .ok_or_else(bad)?
        .iter()
        .map(|(name, d)| {
            d.as_f64()
                .map(|d| d as f32)
                .filter(|d| d.is_finite())
                .map(|d| (name.clone(), d))
                .ok_or_else(bad)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Some(crate::rig::Narrow {
        colors,
        gap: crate::rig::LipGap {
            rest: number("rest")?,
            narrow: number("narrow")?,
            wide: number("wide")?,
            shapes,
        },
    }))
}

/// The vertices along the lips' inner contour (the bundled head's skin,
/// the mesh's `lipsOpening` extras: indices under `count`); empty when the
/// mesh has none.
fn read_opening(c: &PrimitiveContext, count: usize) -> Result<Vec<u32>, RigError> {
    let Some(list) = c.extras.and_then(|e| e.get("lipsOpening")) else {
        return Ok(Vec::new());
    };
    list.as_array()
        .and_then(|a| {
            a.iter()
                .map(|v| {
                    v.as_u64()
                        .filter(|&v| (v as usize) < count)
                        .map(|v| v as u32)
                })
                .collect::<Option<Vec<u32>>>()
        })
        .ok_or_else(|| {
            c.error(format!(
                ": lipsOpening must be a list of vertex indices under {count}"
            ))
        })
}

/// Vertex colours (COLOR_0 times the base colour factor), or the base
/// colour for every vertex.
fn read_colors<'a, 's, F>(
    prim: &gltf::Primitive,
    reader: &gltf::mesh::Reader<'a, 's, F>,
    count: usize,
) -> Vec<[u8; 4]>
where
    F: Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>,
{
    let base_color = prim.material().pbr_metallic_roughness().base_color_factor();
    match reader.read_colors(0) {
        Some(c) => c
            .into_rgba_f32()
            .map(|c| {
                let q = |x: f32, f: f32| ((x * f).clamp(0.0, 1.0) * 255.0).round() as u8;
                [
                    q(c[0], base_color[0]),
                    q(c[1], base_color[1]),
                    q(c[2], base_color[2]),
                    q(c[3], base_color[3]),
                ]
            })
            .collect(),
        None => {
            let q = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
            vec![
                [
                    q(base_color[0]),
                    q(base_color[1]),
                    q(base_color[2]),
                    q(base_color[3]),
                ];
                count
            ]
        }
    }
}

/// The primitive's morph targets as sparse targets in rig space; each
/// target's name is added to `shape_names` if new.
fn read_targets<'a, 's, F>(
    c: &PrimitiveContext,
    reader: &gltf::mesh::Reader<'a, 's, F>,
    count: usize,
    (linear, normal_linear): (&[Mat3], &[Mat3]),
    shape_names: &mut Vec<String>,
) -> Result<Vec<crate::rig::PartTarget>, RigError>
where
    F: Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>,
{
    // One matrix for a rigid part, one per vertex for a skinned one.
    let at = |i: usize| linear[i.min(linear.len() - 1)];
    let normal_at = |i: usize| normal_linear[i.min(normal_linear.len() - 1)];
    let names = target_names(c.mesh);
    let mut targets = Vec::new();
    for (ti, (dpos, dnrm, _)) in reader.read_morph_targets().enumerate() {
        let name = target_name(&names, c.mesh, ti);
        let shape = match shape_names.iter().position(|n| *n == name) {
            Some(i) => i,
            None => {
                shape_names.push(name.clone());
                shape_names.len() - 1
            }
        };
        let dpos: Vec<Vec3> = match dpos {
            Some(it) => it.enumerate().map(|(i, d)| at(i) * Vec3::from(d)).collect(),
            None => vec![Vec3::ZERO; count],
        };
        let dnrm: Vec<Vec3> = match dnrm {
            Some(it) => it
                .enumerate()
                .map(|(i, d)| normal_at(i) * Vec3::from(d))
                .collect(),
            None => vec![Vec3::ZERO; count],
        };
        if dpos.len() != count || dnrm.len() != count {
            return Err(c.error(format!("target '{name}': wrong length")));
        }
        if dpos.iter().chain(&dnrm).any(|d| !d.is_finite()) {
            return Err(c.error(format!("target '{name}': NaN or infinite values")));
        }
        targets.push(sparse_target(shape, &dpos, &dnrm));
    }
    Ok(targets)
}

/// Target `ti`'s name: from `targetNames`, else the mesh name and index.
fn target_name(names: &[String], mesh: &gltf::Mesh, ti: usize) -> String {
    names.get(ti).cloned().unwrap_or_else(|| {
        let base = match mesh.name() {
            Some(n) if !n.is_empty() => n,
            _ => "target",
        };
        format!("{base}{ti}")
    })
}

fn target_names(mesh: &gltf::Mesh) -> Vec<String> {
    crate::rig::glb::target_names(mesh.extras())
}
