//! Rig loading: glTF 2.0 / GLB files, and OBJ blendshape sets, into one
//! [`Rig`].
//!
//! glTF: every triangle primitive of the default scene becomes a part in
//! rig space. Morph-target names come from `mesh.extras.targetNames` (the
//! convention of Blender and three.js), else from the mesh name plus an
//! index. The neck pivot is the node named `HeadPivot`, `neck` or `head`
//! (any case) above the morphed mesh; parts below it turn with the head,
//! nodes named `*eye*` turn with the gaze, the rest stay. The first camera
//! node is the default view.
//!
//! OBJ set: a folder with `neutral.obj` and one `<ShapeName>.obj` per shape,
//! every file with the same vertices in the same order (vertex colours as
//! `v x y z r g b`, linear, are read when present). Objects whose name
//! contains `eye` become eyes.
//!
//! Every accessor range is checked before it is read, so a broken file gives
//! an error naming the file and the problem, never a panic.

use super::{parts_bounds, point_bounds, Attach, Camera, Part, PartTarget, Rig};
use glam::{Mat3, Mat4, Vec3};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum RigError {
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
}

fn invalid(path: &Path, message: impl Into<String>) -> RigError {
    RigError::Invalid {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Loads a rig from a `.glb`/`.gltf` file, an OBJ set folder, or one `.obj`.
pub fn load_rig(path: &Path) -> Result<Rig, RigError> {
    if path.is_dir() {
        return load_obj_set(path);
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "obj" => load_obj_files(path, &[]),
        "glb" | "gltf" => {
            let bytes =
                std::fs::read(path).map_err(|e| invalid(path, format!("cannot read: {e}")))?;
            load_gltf_bytes(&bytes, path)
        }
        _ => Err(invalid(
            path,
            "unknown rig format (expected .glb, .gltf, .obj or a folder with neutral.obj)",
        )),
    }
}

// ---------------------------------------------------------------------------
// glTF

/// Loads a glTF rig from bytes; `path` names it in errors and is the base
/// for external buffers.
pub fn load_gltf_bytes(bytes: &[u8], path: &Path) -> Result<Rig, RigError> {
    // The gltf crate does part of the GLB length arithmetic unchecked and
    // indexes accessors unchecked in its validation: check both first.
    let json = if bytes.starts_with(b"glTF") {
        super::glb::read_chunks(bytes)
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
    let buffers: Vec<Vec<u8>> = buffers.into_iter().map(|b| b.0).collect();
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next())
        .ok_or_else(|| invalid(path, "no scene"))?;

    // Walk the node tree, collecting world transforms and ancestry.
    struct Visit<'a> {
        node: gltf::Node<'a>,
        world: Mat4,
        ancestors: Vec<usize>,
    }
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

    let is_pivot_name = |n: &str| {
        let n = n.to_ascii_lowercase();
        n == "headpivot" || n == "neck" || n == "head" || n == "head_pivot"
    };
    // The pivot: a pivot-named node that is an ancestor of (or is) a mesh
    // node with morph targets; else any pivot-named node.
    let morph_node = visits.iter().find(|v| {
        v.node
            .mesh()
            .is_some_and(|m| m.primitives().any(|p| p.morph_targets().next().is_some()))
    });
    let pivot_node = visits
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
        .map(|v| (v.node.index(), v.world.transform_point3(Vec3::ZERO)));

    let mut parts = Vec::new();
    let mut shape_names: Vec<String> = Vec::new();
    for v in &visits {
        let Some(mesh) = v.node.mesh() else { continue };
        let node_name = v.node.name().unwrap_or("").to_string();
        let mesh_name = mesh.name().unwrap_or("").to_string();
        let target_names = target_names(&mesh);
        let is_eye = [&node_name, &mesh_name]
            .iter()
            .any(|n| n.to_ascii_lowercase().contains("eye"));
        let under_pivot = match pivot_node {
            Some((pi, _)) => v.ancestors.contains(&pi) || v.node.index() == pi,
            None => true,
        };
        let normal_matrix = Mat3::from_mat4(v.world).inverse().transpose();
        let linear = Mat3::from_mat4(v.world);
        for (pi, prim) in mesh.primitives().enumerate() {
            let label = format!("mesh {} ('{}') primitive {}", mesh.index(), mesh_name, pi);
            if prim.mode() != gltf::mesh::Mode::Triangles {
                continue;
            }
            for (semantic, accessor) in prim.attributes() {
                let kind = match semantic {
                    gltf::Semantic::Positions | gltf::Semantic::Normals => Kind::Vec3F32,
                    gltf::Semantic::Colors(_) => Kind::Color,
                    _ => Kind::Any,
                };
                check_kind(&accessor, kind)
                    .and_then(|_| check_accessor(&accessor, &buffers))
                    .map_err(|m| invalid(path, format!("{label} {semantic:?}: {m}")))?;
            }
            if let Some(a) = prim.indices() {
                check_kind(&a, Kind::Index)
                    .and_then(|_| check_accessor(&a, &buffers))
                    .map_err(|m| invalid(path, format!("{label} indices: {m}")))?;
            }
            let reader = prim.reader(|b| buffers.get(b.index()).map(|d| d.as_slice()));
            let positions: Vec<Vec3> = reader
                .read_positions()
                .ok_or_else(|| invalid(path, format!("{label}: no POSITION attribute")))?
                .map(|p| v.world.transform_point3(Vec3::from(p)))
                .collect();
            let count = positions.len();
            if positions.iter().any(|p| !p.is_finite()) {
                return Err(invalid(
                    path,
                    format!("{label}: NaN or infinite vertex positions"),
                ));
            }
            let indices: Vec<u32> = match reader.read_indices() {
                Some(ix) => ix.into_u32().collect(),
                None => (0..count as u32).collect(),
            };
            if !indices.len().is_multiple_of(3) {
                return Err(invalid(
                    path,
                    format!(
                        "{label}: index count {} is not a multiple of 3",
                        indices.len()
                    ),
                ));
            }
            if let Some(bad) = indices.iter().find(|&&i| i as usize >= count) {
                return Err(invalid(
                    path,
                    format!("{label}: index {bad} out of range (the mesh has {count} vertices)"),
                ));
            }
            let normals: Vec<Vec3> = match reader.read_normals() {
                Some(n) => n
                    .map(|n| (normal_matrix * Vec3::from(n)).normalize_or(Vec3::Y))
                    .collect(),
                None => super::mesh_normals(&positions, &indices),
            };
            if normals.len() != count {
                return Err(invalid(
                    path,
                    format!("{label}: {} normals for {count} vertices", normals.len()),
                ));
            }
            let base_color = prim.material().pbr_metallic_roughness().base_color_factor();
            let colors: Vec<[u8; 4]> = match reader.read_colors(0) {
                Some(c) => c
                    .into_rgba_f32()
                    .map(|c| {
                        let q = |x: f32, f: f32| ((x * f).clamp(0.0, 1.0) * 255.0).round() as u8;
                        [
                            q(c[0], base_color[0]),
                            q(c[1], base_color[1]),
                            q(c[2], base_color[2]),
                            255,
                        ]
                    })
                    .collect(),
                None => {
                    let q = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
                    vec![[q(base_color[0]), q(base_color[1]), q(base_color[2]), 255]; count]
                }
            };
            if colors.len() != count {
                return Err(invalid(
                    path,
                    format!("{label}: {} colours for {count} vertices", colors.len()),
                ));
            }
            let mut targets = Vec::new();
            for (ti, target) in prim.morph_targets().enumerate() {
                let name = target_names.get(ti).cloned().unwrap_or_else(|| {
                    format!(
                        "{}{}",
                        if mesh_name.is_empty() {
                            "target"
                        } else {
                            &mesh_name
                        },
                        ti
                    )
                });
                for a in [target.positions(), target.normals()].into_iter().flatten() {
                    check_kind(&a, Kind::Vec3F32)
                        .and_then(|_| check_accessor(&a, &buffers))
                        .map_err(|m| invalid(path, format!("{label} target '{name}': {m}")))?;
                    if a.count() != count {
                        return Err(invalid(
                            path,
                            format!(
                                "{label} target '{name}': {} vertices, the mesh has {count}",
                                a.count()
                            ),
                        ));
                    }
                }
            }
            for (ti, (dpos, dnrm, _)) in reader.read_morph_targets().enumerate() {
                let name = target_names.get(ti).cloned().unwrap_or_else(|| {
                    format!(
                        "{}{}",
                        if mesh_name.is_empty() {
                            "target"
                        } else {
                            &mesh_name
                        },
                        ti
                    )
                });
                let shape = match shape_names.iter().position(|n| *n == name) {
                    Some(i) => i,
                    None => {
                        shape_names.push(name.clone());
                        shape_names.len() - 1
                    }
                };
                let dpos: Vec<Vec3> = match dpos {
                    Some(it) => it.map(|d| linear * Vec3::from(d)).collect(),
                    None => vec![Vec3::ZERO; count],
                };
                let dnrm: Vec<Vec3> = match dnrm {
                    Some(it) => it.map(|d| normal_matrix * Vec3::from(d)).collect(),
                    None => vec![Vec3::ZERO; count],
                };
                if dpos.len() != count || dnrm.len() != count {
                    return Err(invalid(
                        path,
                        format!("{label} target '{name}': wrong length"),
                    ));
                }
                if dpos.iter().chain(&dnrm).any(|d| !d.is_finite()) {
                    return Err(invalid(
                        path,
                        format!("{label} target '{name}': NaN or infinite values"),
                    ));
                }
                targets.push(sparse_target(shape, &dpos, &dnrm));
            }
            let attach = if is_eye && targets.is_empty() {
                Attach::Eye {
                    centre: bbox_centre(&positions),
                }
            } else if under_pivot {
                Attach::Head
            } else {
                Attach::Static
            };
            parts.push(Part {
                name: if node_name.is_empty() {
                    mesh_name.clone()
                } else {
                    node_name.clone()
                },
                attach,
                positions,
                normals,
                colors,
                indices,
                targets,
            });
        }
    }
    if parts.iter().all(|p| p.indices.is_empty()) {
        return Err(invalid(path, "no mesh with triangles in the scene"));
    }
    let (lo, hi) = parts_bounds(&parts);
    let pivot = pivot_node
        .map(|(_, p)| p)
        .unwrap_or_else(|| default_pivot(lo, hi));
    let camera = visits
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
        .unwrap_or_else(|| Rig::framing_camera(lo, hi));
    Ok(Rig {
        parts,
        shape_names,
        pivot,
        camera,
    })
}

fn target_names(mesh: &gltf::Mesh) -> Vec<String> {
    mesh.extras()
        .as_ref()
        .and_then(|raw| serde_json::from_str::<serde_json::Value>(raw.get()).ok())
        .and_then(|v| {
            v.get("targetNames")?.as_array().map(|a| {
                a.iter()
                    .map(|s| s.as_str().unwrap_or("").to_string())
                    .collect()
            })
        })
        .unwrap_or_default()
}

/// The glTF crate's validation indexes the accessor list with the indices
/// primitives give, unchecked: make sure each names an existing accessor
/// (`json` is the document, the JSON chunk of a GLB).
fn check_primitive_accessors(json: &[u8]) -> Result<(), String> {
    // Malformed JSON is left to the parser, which reports it. (The parser
    // skips unknown fields without checking their UTF-8, so read lossily.)
    let text = String::from_utf8_lossy(json);
    let Ok(doc) = serde_json::from_str::<serde_json::Value>(&text) else {
        return Ok(());
    };
    let accessors = doc["accessors"].as_array().map_or(0, |a| a.len());
    let check = |v: &serde_json::Value, what: &str| -> Result<(), String> {
        match v.as_u64() {
            Some(i) if (i as usize) < accessors => Ok(()),
            _ => Err(format!(
                "{what} names accessor {v}, but there are {accessors}"
            )),
        }
    };
    for (m, mesh) in doc["meshes"].as_array().into_iter().flatten().enumerate() {
        for (p, prim) in mesh["primitives"]
            .as_array()
            .into_iter()
            .flatten()
            .enumerate()
        {
            let at = format!("mesh {m} primitive {p}");
            for (name, v) in prim["attributes"].as_object().into_iter().flatten() {
                check(v, &format!("{at} attribute {name}"))?;
            }
            if !prim["indices"].is_null() {
                check(&prim["indices"], &format!("{at} indices"))?;
            }
            for (t, target) in prim["targets"].as_array().into_iter().flatten().enumerate() {
                for (name, v) in target.as_object().into_iter().flatten() {
                    check(v, &format!("{at} target {t} {name}"))?;
                }
            }
        }
    }
    Ok(())
}

/// What an accessor must hold for the way it is read.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    /// Positions, normals, morph targets: float VEC3.
    Vec3F32,
    /// Vertex colours: VEC3 or VEC4 of float, or normalised u8/u16.
    Color,
    /// Indices: SCALAR u8/u16/u32.
    Index,
    /// Not read.
    Any,
}

/// Checks an accessor's element type before it is read (the reader
/// asserts on a mismatch instead of failing).
fn check_kind(a: &gltf::Accessor, kind: Kind) -> Result<(), String> {
    use gltf::accessor::{DataType as D, Dimensions as N};
    let (dims, ty) = (a.dimensions(), a.data_type());
    let ok = match kind {
        Kind::Vec3F32 => dims == N::Vec3 && ty == D::F32,
        Kind::Color => matches!(dims, N::Vec3 | N::Vec4) && matches!(ty, D::F32 | D::U8 | D::U16),
        Kind::Index => dims == N::Scalar && matches!(ty, D::U8 | D::U16 | D::U32),
        Kind::Any => true,
    };
    if ok {
        Ok(())
    } else {
        let want = match kind {
            Kind::Vec3F32 => "VEC3 of float",
            Kind::Color => "VEC3/VEC4 of float, u8 or u16",
            Kind::Index => "SCALAR of u8, u16 or u32",
            Kind::Any => "",
        };
        Err(format!(
            "accessor {} is {dims:?} of {ty:?}, expected {want}",
            a.index()
        ))
    }
}

/// Checks that an accessor's bytes lie inside its view and buffer.
fn check_accessor(a: &gltf::Accessor, buffers: &[Vec<u8>]) -> Result<(), String> {
    let elem = a.size();
    let count = a.count();
    // The gltf reader computes count − 1 unchecked.
    if count == 0 {
        return Err(format!("accessor {} has no elements", a.index()));
    }
    let check_view =
        |view: &gltf::buffer::View, offset: usize, stride: usize, n: usize, size: usize| {
            let buffer_len = buffers
                .get(view.buffer().index())
                .map(|b| b.len())
                .unwrap_or(0);
            let view_end = view
                .offset()
                .checked_add(view.length())
                .ok_or("buffer view range overflows")?;
            if view_end > buffer_len {
                return Err(format!(
                    "buffer view {} ends at byte {view_end}, past its buffer of {buffer_len} bytes",
                    view.index()
                ));
            }
            if n == 0 {
                return Ok(());
            }
            let need = (n - 1)
                .checked_mul(stride)
                .and_then(|x| x.checked_add(offset))
                .and_then(|x| x.checked_add(size))
                .ok_or("accessor range overflows")?;
            if need > view.length() {
                return Err(format!(
                    "accessor needs {need} bytes of buffer view {}, which has {}",
                    view.index(),
                    view.length()
                ));
            }
            Ok(())
        };
    if let Some(view) = a.view() {
        let stride = view.stride().unwrap_or(elem);
        check_view(&view, a.offset(), stride, count, elem)?;
    }
    if let Some(sparse) = a.sparse() {
        let n = sparse.count();
        if n > count {
            return Err(format!(
                "sparse accessor has {n} entries for {count} elements"
            ));
        }
        let idx = sparse.indices();
        let isize = match idx.index_type() {
            gltf::accessor::sparse::IndexType::U8 => 1,
            gltf::accessor::sparse::IndexType::U16 => 2,
            gltf::accessor::sparse::IndexType::U32 => 4,
        };
        check_view(&idx.view(), idx.offset(), isize, n, isize)?;
        let vals = sparse.values();
        check_view(&vals.view(), vals.offset(), elem, n, elem)?;
        // Every sparse index must address an element.
        let view = idx.view();
        let data = &buffers[view.buffer().index()][view.offset() + idx.offset()..];
        for k in 0..n {
            let i = match isize {
                1 => data[k] as usize,
                2 => u16::from_le_bytes([data[2 * k], data[2 * k + 1]]) as usize,
                _ => u32::from_le_bytes([
                    data[4 * k],
                    data[4 * k + 1],
                    data[4 * k + 2],
                    data[4 * k + 3],
                ]) as usize,
            };
            if i >= count {
                return Err(format!("sparse index {i} out of range ({count} elements)"));
            }
        }
    }
    Ok(())
}

fn sparse_target(shape: usize, dpos: &[Vec3], dnrm: &[Vec3]) -> PartTarget {
    let mut t = PartTarget {
        shape,
        ..Default::default()
    };
    for (i, (p, n)) in dpos.iter().zip(dnrm).enumerate() {
        if *p != Vec3::ZERO || *n != Vec3::ZERO {
            t.indices.push(i as u32);
            t.positions.push(*p);
            t.normals.push(*n);
        }
    }
    t
}

fn bbox_centre(points: &[Vec3]) -> Vec3 {
    let (lo, hi) = point_bounds(points);
    (lo + hi) * 0.5
}

/// Where a neck pivot usually is, for rigs that do not say: on the
/// mid-line, a fifth of the way up and a little behind the centre.
fn default_pivot(lo: Vec3, hi: Vec3) -> Vec3 {
    let c = (lo + hi) * 0.5;
    Vec3::new(c.x, lo.y + 0.2 * (hi.y - lo.y), c.z - 0.1 * (hi.z - lo.z))
}

// ---------------------------------------------------------------------------
// OBJ

fn load_obj_set(dir: &Path) -> Result<Rig, RigError> {
    let neutral = dir.join("neutral.obj");
    if !neutral.is_file() {
        return Err(invalid(dir, "an OBJ blendshape folder needs neutral.obj"));
    }
    let mut shapes: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| invalid(dir, format!("cannot list: {e}")))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj"))
                && p.file_name().is_some_and(|n| n != "neutral.obj")
        })
        .collect();
    shapes.sort();
    load_obj_files(&neutral, &shapes)
}

struct ObjModel {
    name: String,
    positions: Vec<Vec3>,
    normals: Option<Vec<Vec3>>,
    colors: Option<Vec<[u8; 4]>>,
    indices: Vec<u32>,
}

fn read_obj(path: &Path) -> Result<Vec<ObjModel>, RigError> {
    let opts = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _) =
        tobj::load_obj(path, &opts).map_err(|e| invalid(path, format!("cannot read OBJ: {e}")))?;
    let mut out = Vec::new();
    for m in models {
        let mesh = m.mesh;
        let positions: Vec<Vec3> = mesh
            .positions
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect();
        if positions.iter().any(|p| !p.is_finite()) {
            return Err(invalid(
                path,
                format!("object '{}': NaN or infinite vertex positions", m.name),
            ));
        }
        let count = positions.len();
        if let Some(bad) = mesh.indices.iter().find(|&&i| i as usize >= count) {
            return Err(invalid(
                path,
                format!("object '{}': index {bad} out of range", m.name),
            ));
        }
        let normals = (mesh.normals.len() == positions.len() * 3).then(|| {
            mesh.normals
                .chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2]).normalize_or(Vec3::Y))
                .collect()
        });
        let colors = (mesh.vertex_color.len() == positions.len() * 3).then(|| {
            let q = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
            mesh.vertex_color
                .chunks_exact(3)
                .map(|c| [q(c[0]), q(c[1]), q(c[2]), 255])
                .collect()
        });
        out.push(ObjModel {
            name: m.name,
            positions,
            normals,
            colors,
            indices: mesh.indices,
        });
    }
    if out.iter().all(|m| m.indices.is_empty()) {
        return Err(invalid(path, "no faces"));
    }
    Ok(out)
}

/// Loads a neutral OBJ and shape OBJs (same vertices, same order).
pub fn load_obj_files(neutral: &Path, shapes: &[PathBuf]) -> Result<Rig, RigError> {
    let base = read_obj(neutral)?;
    let mut parts: Vec<Part> = base
        .iter()
        .map(|m| {
            let normals = m
                .normals
                .clone()
                .unwrap_or_else(|| super::mesh_normals(&m.positions, &m.indices));
            let colors = m
                .colors
                .clone()
                .unwrap_or_else(|| vec![[200, 130, 100, 255]; m.positions.len()]);
            let is_eye = m.name.to_ascii_lowercase().contains("eye");
            Part {
                name: m.name.clone(),
                attach: if is_eye {
                    Attach::Eye {
                        centre: bbox_centre(&m.positions),
                    }
                } else {
                    Attach::Head
                },
                positions: m.positions.clone(),
                normals,
                colors,
                indices: m.indices.clone(),
                targets: Vec::new(),
            }
        })
        .collect();
    let mut shape_names = Vec::new();
    for shape_path in shapes {
        let name = shape_path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("shape")
            .to_string();
        let models = read_obj(shape_path)?;
        if models.len() != base.len() {
            return Err(invalid(
                shape_path,
                format!("{} objects, neutral.obj has {}", models.len(), base.len()),
            ));
        }
        let shape = shape_names.len();
        shape_names.push(name);
        for (k, (m, b)) in models.iter().zip(&base).enumerate() {
            if m.positions.len() != b.positions.len() {
                return Err(invalid(
                    shape_path,
                    format!(
                        "object '{}' has {} vertices, the neutral has {}",
                        m.name,
                        m.positions.len(),
                        b.positions.len()
                    ),
                ));
            }
            let dpos: Vec<Vec3> = m
                .positions
                .iter()
                .zip(&b.positions)
                .map(|(a, b)| *a - *b)
                .collect();
            let shape_normals = m
                .normals
                .clone()
                .unwrap_or_else(|| super::mesh_normals(&m.positions, &b.indices));
            let dnrm: Vec<Vec3> = shape_normals
                .iter()
                .zip(&parts[k].normals)
                .map(|(a, b)| *a - *b)
                .collect();
            let t = sparse_target(shape, &dpos, &dnrm);
            if !t.indices.is_empty() {
                parts[k].targets.push(t);
            }
        }
    }
    let (lo, hi) = parts_bounds(&parts);
    Ok(Rig {
        parts,
        shape_names,
        pivot: default_pivot(lo, hi),
        camera: Rig::framing_camera(lo, hi),
    })
}
