//! The few OBJ statements the converter needs: `v`, `f` (the position
//! of each `v/vt/vn` corner) and `usemtl`. The kit's 58 files share one global vertex
//! numbering, which is what ties a shape to the neutral mesh, so positions
//! are kept in file order (a general loader such as `tobj` renumbers them
//! per material group).

use glam::Vec3;

/// The neutral mesh: positions (centimetres, file order) and triangles
/// with the index of their material name.
pub struct ObjMesh {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<([u32; 3], usize)>,
    pub materials: Vec<String>,
}

fn floats<const N: usize>(rest: &str, line: usize) -> Result<[f32; N], String> {
    let mut out = [0f32; N];
    let mut it = rest.split_whitespace();
    for v in &mut out {
        *v = it
            .next()
            .and_then(|s| s.parse().ok())
            .filter(|x: &f32| x.is_finite())
            .ok_or(format!("line {line}: expected {N} numbers"))?;
    }
    Ok(out)
}

/// The `v` lines of an OBJ file.
pub fn positions(text: &str) -> Result<Vec<Vec3>, String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if let Some(rest) = line.strip_prefix("v ") {
            out.push(Vec3::from_array(floats::<3>(rest, i + 1)?));
        }
    }
    Ok(out)
}

/// The whole neutral mesh; polygons are fanned into triangles.
pub fn mesh(text: &str) -> Result<ObjMesh, String> {
    let positions = positions(text)?;
    let mut triangles = Vec::new();
    let mut materials: Vec<String> = Vec::new();
    let mut current = None;
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        if let Some(rest) = line.strip_prefix("usemtl ") {
            let name = rest.trim().to_string();
            current = Some(match materials.iter().position(|m| *m == name) {
                Some(k) => k,
                None => {
                    materials.push(name);
                    materials.len() - 1
                }
            });
        } else if let Some(rest) = line.strip_prefix("f ") {
            let material = current.ok_or(format!("line {line_no}: a face before any usemtl"))?;
            let mut corners = Vec::new();
            for corner in rest.split_whitespace() {
                let v: usize = corner
                    .split('/')
                    .next()
                    .and_then(|s| s.parse().ok())
                    .filter(|v| (1..=positions.len()).contains(v))
                    .ok_or(format!("line {line_no}: bad vertex index `{corner}`"))?;
                corners.push(v as u32 - 1);
            }
            if corners.len() < 3 {
                return Err(format!("line {line_no}: a face with under 3 corners"));
            }
            for k in 1..corners.len() - 1 {
                triangles.push(([corners[0], corners[k], corners[k + 1]], material));
            }
        }
    }
    Ok(ObjMesh {
        positions,
        triangles,
        materials,
    })
}
