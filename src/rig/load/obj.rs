//! OBJ rigs: a folder with `neutral.obj` and one `<ShapeName>.obj` per
//! shape (the same vertices in the same order in every file), or one `.obj`
//! without shapes. Vertex colours written as `v x y z r g b` are read; else
//! each material's `.mtl` diffuse colour `Kd` colours its faces (every
//! `usemtl` run is a part of its own, named `object/material`).

use super::{
    bbox_centre, default_pivot, invalid, is_eye_name, sparse_target, unify_eyes, RigError,
};
use crate::rig::texture::Texture;
use crate::rig::{parts_bounds, AlphaMode, Attach, Part, Rig};
use glam::Vec3;
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub(super) fn load_obj_set(dir: &Path) -> Result<Rig, RigError> {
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
    /// The `.mtl` material's name and diffuse colour, when it has one.
    material: Option<(String, Option<[f32; 3]>)>,
    /// The material's dissolve `d` (1: opaque).
    dissolve: f32,
    /// The material's diffuse texture (`map_Kd`), resolved relative to the
    /// `.mtl` that names it.
    texture: Option<PathBuf>,
    uvs: Vec<[f32; 2]>,
    positions: Vec<Vec3>,
    normals: Option<Vec<Vec3>>,
    colors: Option<Vec<[u8; 4]>>,
    indices: Vec<u32>,
}

/// The folder of the `.mtl` file that defines each material of the OBJ at
/// `obj` (`mtllib` paths are relative to the OBJ; the texture paths inside
/// a `.mtl` are relative to the `.mtl`). Unreadable files are left out.
fn mtl_folders(obj: &Path) -> std::collections::HashMap<String, PathBuf> {
    let base = obj.parent().unwrap_or(Path::new("."));
    let mut folders = std::collections::HashMap::new();
    let Ok(text) = std::fs::read_to_string(obj) else {
        return folders;
    };
    for lib in text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("mtllib "))
    {
        let mtl = base.join(lib.trim());
        let Ok(mtl_text) = std::fs::read_to_string(&mtl) else {
            continue;
        };
        let folder = mtl.parent().unwrap_or(base).to_path_buf();
        for name in mtl_text
            .lines()
            .filter_map(|l| l.trim().strip_prefix("newmtl "))
        {
            folders
                .entry(name.trim().to_string())
                .or_insert_with(|| folder.clone());
        }
    }
    folders
}

/// Where material `material`'s texture `file` is: beside the `.mtl` that
/// names it, as the format says; a file found only beside the OBJ (as some
/// exporters leave them) is taken from there.
fn texture_path(
    obj: &Path,
    mtl_folders: &std::collections::HashMap<String, PathBuf>,
    material: &str,
    file: &str,
) -> PathBuf {
    let beside_obj = obj.parent().unwrap_or(Path::new(".")).join(file);
    match mtl_folders.get(material).map(|d| d.join(file)) {
        Some(p) if p.is_file() || !beside_obj.is_file() => p,
        _ => beside_obj,
    }
}

fn read_obj(path: &Path) -> Result<Vec<ObjModel>, RigError> {
    let opts = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, materials) =
        tobj::load_obj(path, &opts).map_err(|e| invalid(path, format!("cannot read OBJ: {e}")))?;
    // A missing or unreadable `.mtl` leaves the default colours.
    let materials = materials.unwrap_or_default();
    let mtl_folders = mtl_folders(path);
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
        let mat = mesh.material_id.and_then(|i| materials.get(i));
        let material = mat.map(|mat| {
            (
                mat.name.clone(),
                mat.diffuse.filter(|d| d.iter().all(|v| v.is_finite())),
            )
        });
        let dissolve = mat
            .and_then(|m| m.dissolve)
            .filter(|d| d.is_finite())
            .map_or(1.0, |d| d.clamp(0.0, 1.0));
        let texture = mat.and_then(|m| {
            let t = m.diffuse_texture.as_deref()?.trim();
            (!t.is_empty()).then(|| texture_path(path, &mtl_folders, &m.name, t))
        });
        // OBJ's v runs up from the bottom row; textures here run down.
        let uvs: Vec<[f32; 2]> = if mesh.texcoords.len() == positions.len() * 2 {
            mesh.texcoords
                .chunks_exact(2)
                .map(|c| [c[0], 1.0 - c[1]])
                .collect()
        } else {
            Vec::new()
        };
        out.push(ObjModel {
            name: m.name,
            material,
            dissolve,
            texture,
            uvs,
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
    let mut textures: Vec<(PathBuf, Arc<Texture>)> = Vec::new();
    for m in &base {
        if let Some(t) = &m.texture {
            if m.uvs.is_empty() || textures.iter().any(|(p, _)| p == t) {
                continue;
            }
            let tex = crate::rig::texture::read(t).map_err(|e| invalid(neutral, e))?;
            textures.push((t.clone(), Arc::new(tex)));
        }
    }
    let mut parts: Vec<Part> = base
        .iter()
        .map(|m| {
            let texture = m.texture.as_ref().and_then(|t| {
                textures
                    .iter()
                    .find(|(p, _)| p == t)
                    .map(|(_, tex)| tex.clone())
            });
            let normals = m
                .normals
                .clone()
                .unwrap_or_else(|| crate::rig::mesh_normals(&m.positions, &m.indices));
            let q = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
            let diffuse = m.material.as_ref().and_then(|(_, kd)| *kd);
            let colors = m.colors.clone().unwrap_or_else(|| {
                let c = diffuse.map_or([200, 130, 100, 255], |d| {
                    [q(d[0]), q(d[1]), q(d[2]), q(m.dissolve)]
                });
                vec![c; m.positions.len()]
            });
            let material = m.material.as_ref().map_or("", |(n, _)| n.as_str());
            let is_eye = is_eye_name(&[&m.name, material]);
            Part {
                name: if material.is_empty() {
                    m.name.clone()
                } else {
                    format!("{}/{material}", m.name)
                },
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
                uvs: if texture.is_some() {
                    m.uvs.clone()
                } else {
                    Vec::new()
                },
                texture,
                alpha: if m.dissolve < 1.0 {
                    AlphaMode::Blend
                } else {
                    AlphaMode::Opaque
                },
                double_sided: false,
                look: None,
                narrow: None,
                opening: Vec::new(),
                head_weights: Vec::new(),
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
                .unwrap_or_else(|| crate::rig::mesh_normals(&m.positions, &b.indices));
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
    unify_eyes(&mut parts);
    let (lo, hi) = parts_bounds(&parts);
    Ok(Rig {
        parts,
        shape_names,
        pivot: default_pivot(lo, hi),
        camera: Rig::framing_camera(lo, hi),
    })
}

#[cfg(test)]
mod mtl_tests {
    use super::*;

    /// `mtllib materials/m.mtl` naming `map_Kd skin.png`: the texture is
    /// `materials/skin.png`, not `skin.png` beside the OBJ.
    #[test]
    fn textures_are_found_beside_their_mtl() {
        let dir = std::env::temp_dir().join(format!("headmotion-mtl-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("materials")).unwrap();
        std::fs::write(
            dir.join("materials/m.mtl"),
            "newmtl Skin\nKd 1 1 1\nmap_Kd skin.png\n",
        )
        .unwrap();
        let obj = dir.join("head.obj");
        std::fs::write(&obj, "mtllib materials/m.mtl\nv 0 0 0\nusemtl Skin\n").unwrap();
        let folders = mtl_folders(&obj);
        assert_eq!(folders.get("Skin"), Some(&dir.join("materials")));
        // Neither file exists yet: the format's place.
        let want = dir.join("materials/skin.png");
        assert_eq!(texture_path(&obj, &folders, "Skin", "skin.png"), want);
        // Only beside the OBJ: taken from there.
        std::fs::write(dir.join("skin.png"), b"x").unwrap();
        assert_eq!(
            texture_path(&obj, &folders, "Skin", "skin.png"),
            dir.join("skin.png")
        );
        // Beside the .mtl wins when both exist.
        std::fs::write(&want, b"x").unwrap();
        assert_eq!(texture_path(&obj, &folders, "Skin", "skin.png"), want);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
