//! Checks made before the `gltf` crate reads anything: accessor indices,
//! element types and byte ranges. The crate indexes and computes some of
//! these unchecked (and asserts on a type mismatch), so a broken file would
//! panic; checked first, it is a one-line error instead.

/// What is wrong with an accessor, in words.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct CheckError(pub String);

impl From<&str> for CheckError {
    fn from(s: &str) -> Self {
        CheckError(s.to_string())
    }
}

/// The glTF crate's validation indexes the accessor list with the indices
/// primitives give, unchecked: make sure each names an existing accessor
/// (`json` is the document, the JSON chunk of a GLB).
pub(super) fn check_primitive_accessors(json: &[u8]) -> Result<(), CheckError> {
    // Malformed JSON is left to the parser, which reports it. (The parser
    // skips unknown fields without checking their UTF-8, so read lossily.)
    let text = String::from_utf8_lossy(json);
    let Ok(doc) = serde_json::from_str::<serde_json::Value>(&text) else {
        return Ok(());
    };
    let accessors = doc["accessors"].as_array().map_or(0, |a| a.len());
    let check = |v: &serde_json::Value, what: &str| -> Result<(), CheckError> {
        match v.as_u64() {
            Some(i) if (i as usize) < accessors => Ok(()),
            _ => Err(CheckError(format!(
                "{what} names accessor {v}, but there are {accessors}"
            ))),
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
pub(super) enum Kind {
    /// Positions, normals, morph targets: float VEC3.
    Vec3F32,
    /// Vertex colours: VEC3 or VEC4 of float, or normalised u8/u16.
    Color,
    /// Indices: SCALAR u8/u16/u32.
    Index,
    /// Texture coordinates: VEC2 of float, or normalised u8/u16.
    TexCoord,
    /// Skin joints: VEC4 of u8/u16.
    Joints,
    /// Skin weights: VEC4 of float, or normalised u8/u16.
    Weights,
    /// Not read.
    Any,
}

/// Checks an accessor's element type before it is read (the reader
/// asserts on a mismatch instead of failing).
pub(super) fn check_kind(a: &gltf::Accessor, kind: Kind) -> Result<(), CheckError> {
    use gltf::accessor::{DataType as D, Dimensions as N};
    let (dims, ty) = (a.dimensions(), a.data_type());
    let ok = match kind {
        Kind::Vec3F32 => dims == N::Vec3 && ty == D::F32,
        Kind::Color => matches!(dims, N::Vec3 | N::Vec4) && matches!(ty, D::F32 | D::U8 | D::U16),
        Kind::Index => dims == N::Scalar && matches!(ty, D::U8 | D::U16 | D::U32),
        Kind::TexCoord => dims == N::Vec2 && matches!(ty, D::F32 | D::U8 | D::U16),
        Kind::Joints => dims == N::Vec4 && matches!(ty, D::U8 | D::U16),
        Kind::Weights => dims == N::Vec4 && matches!(ty, D::F32 | D::U8 | D::U16),
        Kind::Any => true,
    };
    if ok {
        Ok(())
    } else {
        let want = match kind {
            Kind::Vec3F32 => "VEC3 of float",
            Kind::Color => "VEC3/VEC4 of float, u8 or u16",
            Kind::Index => "SCALAR of u8, u16 or u32",
            Kind::TexCoord => "VEC2 of float, u8 or u16",
            Kind::Joints => "VEC4 of u8 or u16",
            Kind::Weights => "VEC4 of float, u8 or u16",
            Kind::Any => "",
        };
        let dims_name = match dims {
            N::Scalar => "SCALAR",
            N::Vec2 => "VEC2",
            N::Vec3 => "VEC3",
            N::Vec4 => "VEC4",
            N::Mat2 => "MAT2",
            N::Mat3 => "MAT3",
            N::Mat4 => "MAT4",
        };
        let type_name = match ty {
            D::I8 => "i8",
            D::U8 => "u8",
            D::I16 => "i16",
            D::U16 => "u16",
            D::U32 => "u32",
            D::F32 => "float",
        };
        Err(CheckError(format!(
            "accessor {} is {dims_name} of {type_name}, expected {want}",
            a.index()
        )))
    }
}

/// Checks that an accessor's bytes lie inside its view and buffer.
pub(super) fn check_accessor(a: &gltf::Accessor, buffers: &[Vec<u8>]) -> Result<(), CheckError> {
    let elem = a.size();
    let count = a.count();
    // The gltf reader computes count − 1 unchecked.
    if count == 0 {
        return Err(CheckError(format!(
            "accessor {} has no elements",
            a.index()
        )));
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
                return Err(CheckError(format!(
                    "buffer view {} ends at byte {view_end}, past its buffer of {buffer_len} bytes",
                    view.index()
                )));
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
                return Err(CheckError(format!(
                    "accessor needs {need} bytes of buffer view {}, which has {}",
                    view.index(),
                    view.length()
                )));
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
            return Err(CheckError(format!(
                "sparse accessor has {n} entries for {count} elements"
            )));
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
                return Err(CheckError(format!(
                    "sparse index {i} out of range ({count} elements)"
                )));
            }
        }
    }
    Ok(())
}
