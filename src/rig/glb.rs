//! A small GLB (binary glTF 2.0) writer: a JSON document plus one binary
//! buffer, assembled by [`GlbBuilder`]. Used for the bundled head and for
//! exports; reading goes through the `gltf` crate.

use serde_json::{json, Value};

/// The chunks of a GLB file.
pub struct GlbChunks<'a> {
    pub json: &'a [u8],
    pub bin: Option<&'a [u8]>,
}

fn u32_at(bytes: &[u8], i: usize) -> Option<u32> {
    bytes
        .get(i..i.checked_add(4)?)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// What is wrong with a GLB container, in words.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct GlbError(pub String);

impl From<&str> for GlbError {
    fn from(s: &str) -> Self {
        GlbError(s.to_string())
    }
}

/// Splits GLB bytes into their JSON and BIN chunks, with every length
/// checked (the gltf crate does some of this arithmetic unchecked).
pub fn read_chunks(bytes: &[u8]) -> Result<GlbChunks<'_>, GlbError> {
    if !bytes.starts_with(b"glTF") {
        return Err("not a GLB file (no glTF magic)".into());
    }
    let declared = u32_at(bytes, 8).ok_or("truncated GLB header")?;
    if declared < 12 {
        return Err(GlbError(format!(
            "the GLB header declares {declared} bytes, less than the header itself"
        )));
    }
    let json_len = u32_at(bytes, 12).ok_or("truncated GLB header")? as usize;
    if u32_at(bytes, 16) != Some(0x4E4F_534A) {
        return Err("the first chunk is not JSON".into());
    }
    let json_end = 20usize.saturating_add(json_len);
    let json = bytes
        .get(20..json_end)
        .ok_or("the JSON chunk is truncated")?;
    let bin = match (u32_at(bytes, json_end), u32_at(bytes, json_end + 4)) {
        (Some(len), Some(0x004E_4942)) => {
            let start = json_end + 8;
            Some(
                bytes
                    .get(start..start.saturating_add(len as usize))
                    .ok_or("the BIN chunk is truncated")?,
            )
        }
        _ => None,
    };
    Ok(GlbChunks { json, bin })
}

/// Morph-target names from a mesh's `extras.targetNames` (the convention
/// of Blender and three.js); empty when there are none.
pub fn target_names(extras: &Option<Box<serde_json::value::RawValue>>) -> Vec<String> {
    extras
        .as_ref()
        .and_then(|raw| serde_json::from_str::<Value>(raw.get()).ok())
        .and_then(|v| {
            v.get("targetNames")?.as_array().map(|a| {
                a.iter()
                    .map(|s| s.as_str().unwrap_or("").to_string())
                    .collect()
            })
        })
        .unwrap_or_default()
}

/// glTF component types.
pub const FLOAT: u32 = 5126;
pub const UNSIGNED_INT: u32 = 5125;
pub const UNSIGNED_BYTE: u32 = 5121;

/// Collects buffer views and accessors for one binary buffer.
#[derive(Default)]
pub struct GlbBuilder {
    pub bin: Vec<u8>,
    pub buffer_views: Vec<Value>,
    pub accessors: Vec<Value>,
}

impl GlbBuilder {
    /// Appends bytes as a buffer view (4-byte aligned); returns its index.
    pub fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut v = json!({
            "buffer": 0,
            "byteOffset": self.bin.len(),
            "byteLength": bytes.len(),
        });
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.bin.extend_from_slice(bytes);
        self.buffer_views.push(v);
        self.buffer_views.len() - 1
    }

    fn accessor(&mut self, value: Value) -> usize {
        self.accessors.push(value);
        self.accessors.len() - 1
    }

    /// A VEC3 float accessor with min/max (required for POSITION).
    pub fn vec3(&mut self, data: &[[f32; 3]], with_bounds: bool) -> usize {
        let view = self.view(bytemuck::cast_slice(data), Some(34962));
        let mut a = json!({
            "bufferView": view,
            "componentType": FLOAT,
            "count": data.len(),
            "type": "VEC3",
        });
        if with_bounds {
            let (min, max) = bounds(data);
            a["min"] = json!(min);
            a["max"] = json!(max);
        }
        self.accessor(a)
    }

    /// Normalised RGBA8 colours.
    pub fn rgba8(&mut self, data: &[[u8; 4]]) -> usize {
        let view = self.view(bytemuck::cast_slice(data), Some(34962));
        self.accessor(json!({
            "bufferView": view,
            "componentType": UNSIGNED_BYTE,
            "normalized": true,
            "count": data.len(),
            "type": "VEC4",
        }))
    }

    pub fn indices(&mut self, data: &[u32]) -> usize {
        let view = self.view(bytemuck::cast_slice(data), Some(34963));
        self.accessor(json!({
            "bufferView": view,
            "componentType": UNSIGNED_INT,
            "count": data.len(),
            "type": "SCALAR",
        }))
    }

    /// Skin joint indices, four unsigned bytes per vertex.
    pub fn joints_u8(&mut self, data: &[[u8; 4]]) -> usize {
        let view = self.view(bytemuck::cast_slice(data), Some(34962));
        self.accessor(json!({
            "bufferView": view,
            "componentType": UNSIGNED_BYTE,
            "count": data.len(),
            "type": "VEC4",
        }))
    }

    /// Column-major 4×4 float matrices (a skin's inverse bind matrices).
    pub fn mat4s(&mut self, data: &[[f32; 16]]) -> usize {
        let view = self.view(bytemuck::cast_slice(data), None);
        self.accessor(json!({
            "bufferView": view,
            "componentType": FLOAT,
            "count": data.len(),
            "type": "MAT4",
        }))
    }

    /// A scalar float accessor (animation times, weights), with bounds.
    pub fn scalars(&mut self, data: &[f32]) -> usize {
        let view = self.view(bytemuck::cast_slice(data), None);
        let min = data.iter().copied().fold(f32::INFINITY, f32::min);
        let max = data.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        self.accessor(json!({
            "bufferView": view,
            "componentType": FLOAT,
            "count": data.len(),
            "type": "SCALAR",
            "min": [min],
            "max": [max],
        }))
    }

    /// A VEC4 float accessor (rotations).
    pub fn vec4(&mut self, data: &[[f32; 4]]) -> usize {
        let view = self.view(bytemuck::cast_slice(data), None);
        self.accessor(json!({
            "bufferView": view,
            "componentType": FLOAT,
            "count": data.len(),
            "type": "VEC4",
        }))
    }

    /// A sparse VEC3 accessor of `count` elements that are zero except at
    /// `indices` (ascending). Morph targets touch few vertices, so this keeps
    /// the file small.
    pub fn sparse_vec3(&mut self, count: usize, indices: &[u32], values: &[[f32; 3]]) -> usize {
        debug_assert_eq!(indices.len(), values.len());
        let (min, max) = if values.is_empty() {
            ([0.0; 3], [0.0; 3])
        } else {
            let (mut min, mut max) = bounds(values);
            // The implicit zeros count too.
            if indices.len() < count {
                for k in 0..3 {
                    min[k] = min[k].min(0.0);
                    max[k] = max[k].max(0.0);
                }
            }
            (min, max)
        };
        let mut a = json!({
            "componentType": FLOAT,
            "count": count,
            "type": "VEC3",
            "min": min,
            "max": max,
        });
        if !indices.is_empty() {
            let iv = self.view(bytemuck::cast_slice(indices), None);
            let vv = self.view(bytemuck::cast_slice(values), None);
            a["sparse"] = json!({
                "count": indices.len(),
                "indices": { "bufferView": iv, "componentType": UNSIGNED_INT },
                "values": { "bufferView": vv },
            });
        }
        self.accessor(a)
    }

    /// Finishes the document: `doc` gets `buffers`, `bufferViews` and
    /// `accessors`, and the whole is packed as GLB bytes.
    pub fn finish(mut self, mut doc: Value) -> Vec<u8> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        doc["buffers"] = json!([{ "byteLength": self.bin.len() }]);
        doc["bufferViews"] = Value::Array(self.buffer_views);
        doc["accessors"] = Value::Array(self.accessors);
        let mut json_bytes = serde_json::to_vec(&doc).expect("JSON of plain values serialises");
        while !json_bytes.len().is_multiple_of(4) {
            json_bytes.push(b' ');
        }
        let total = 12 + 8 + json_bytes.len() + 8 + self.bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(json_bytes.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&json_bytes);
        out.extend_from_slice(&(self.bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&self.bin);
        out
    }
}

fn bounds(data: &[[f32; 3]]) -> ([f32; 3], [f32; 3]) {
    let mut min = [f32::INFINITY; 3];
    let mut max = [f32::NEG_INFINITY; 3];
    for v in data {
        for k in 0..3 {
            min[k] = min[k].min(v[k]);
            max[k] = max[k].max(v[k]);
        }
    }
    (min, max)
}
