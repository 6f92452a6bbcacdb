//! Base-colour textures of user rigs: decoded once at load (PNG or JPEG),
//! kept as sRGB-encoded RGBA8 for the GPU to decode when it samples, with
//! the sampler's wrap and filter modes.

use std::path::Path;

/// Largest texture side accepted, pixels (also the GPU's usual limit).
pub const MAX_SIDE: u32 = 8192;

/// How texture coordinates outside 0..1 are read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    Repeat,
    Clamp,
    Mirror,
}

/// A decoded texture.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    pub width: u32,
    pub height: u32,
    /// sRGB-encoded RGBA8, rows top to bottom (glTF's and OBJ's v = 0 is
    /// the top row after the loaders' flip).
    pub rgba: Vec<u8>,
    /// Wrap along u and v.
    pub wrap: [Wrap; 2],
    /// Nearest-texel magnification instead of bilinear.
    pub nearest: bool,
}

/// Decodes `bytes` (PNG or JPEG); `name` names it in errors. Images with a
/// side over [`MAX_SIDE`] are refused before they are decoded.
pub fn decode(bytes: &[u8], name: &str) -> Result<Texture, String> {
    let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| format!("texture {name}: cannot read: {e}"))?;
    if reader.format().is_none() {
        return Err(format!("texture {name}: not a PNG or JPEG image"));
    }
    let mut reader = reader;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    limits.max_alloc = Some(512 * 1024 * 1024);
    reader.limits(limits);
    let img = reader.decode().map_err(|e| match e {
        image::ImageError::Limits(_) => {
            format!("texture {name}: larger than {MAX_SIDE}x{MAX_SIDE} pixels")
        }
        other => format!("texture {name}: cannot decode: {other}"),
    })?;
    let rgba = img.to_rgba8();
    Ok(Texture {
        width: rgba.width(),
        height: rgba.height(),
        rgba: rgba.into_raw(),
        wrap: [Wrap::Repeat; 2],
        nearest: false,
    })
}

/// Reads and decodes the image file at `path`.
pub fn read(path: &Path) -> Result<Texture, String> {
    let bytes =
        std::fs::read(path).map_err(|e| format!("texture {}: cannot read: {e}", path.display()))?;
    decode(&bytes, &path.display().to_string())
}
