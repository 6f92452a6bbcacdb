//! USDZ packaging: a zip archive as the USDZ specification restricts it —
//! entries stored (no compression, no encryption), each file's data
//! starting at a multiple of 64 bytes so readers can map it in place, and
//! the stage's root layer first. Written here rather than through a zip
//! crate because the format needs only that stored subset plus the
//! alignment padding (about fifty lines); `crc32fast` computes the checksums.

/// Zip bytes holding `files` (name, content) in order, the first being the
/// package's root layer. Names are ASCII paths with `/` separators.
pub fn usdz(files: &[(&str, &[u8])]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    for (name, data) in files {
        let offset = out.len() as u32;
        let crc = crc32fast::hash(data);
        // Pad with an extra field (id 0x1986, as Pixar's writer does) so the
        // data starts on a 64-byte boundary; a field is at least 4 bytes.
        let unpadded = out.len() + 30 + name.len();
        let mut pad = (64 - unpadded % 64) % 64;
        if pad != 0 && pad < 4 {
            pad += 64;
        }
        let header = |sig: u32, buf: &mut Vec<u8>, central: bool| {
            buf.extend(sig.to_le_bytes());
            if central {
                buf.extend(20u16.to_le_bytes()); // made by: zip 2.0
            }
            buf.extend(10u16.to_le_bytes()); // needed: stored
            buf.extend(0u16.to_le_bytes()); // flags
            buf.extend(0u16.to_le_bytes()); // method: stored
            buf.extend(0u16.to_le_bytes()); // time
            buf.extend(0x21u16.to_le_bytes()); // date: 1980-01-01
            buf.extend(crc.to_le_bytes());
            buf.extend((data.len() as u32).to_le_bytes());
            buf.extend((data.len() as u32).to_le_bytes());
            buf.extend((name.len() as u16).to_le_bytes());
        };
        header(0x0403_4b50, &mut out, false);
        out.extend((pad as u16).to_le_bytes());
        out.extend(name.as_bytes());
        if pad > 0 {
            out.extend(0x1986u16.to_le_bytes());
            out.extend(((pad - 4) as u16).to_le_bytes());
            out.resize(out.len() + pad - 4, 0);
        }
        debug_assert_eq!(out.len() % 64, 0);
        out.extend_from_slice(data);
        header(0x0201_4b50, &mut central, true);
        central.extend(0u16.to_le_bytes()); // extra length
        central.extend(0u16.to_le_bytes()); // comment length
        central.extend(0u16.to_le_bytes()); // disk
        central.extend(0u16.to_le_bytes()); // internal attributes
        central.extend(0u32.to_le_bytes()); // external attributes
        central.extend(offset.to_le_bytes());
        central.extend(name.as_bytes());
    }
    let central_offset = out.len() as u32;
    out.extend_from_slice(&central);
    out.extend(0x0605_4b50u32.to_le_bytes());
    out.extend(0u16.to_le_bytes());
    out.extend(0u16.to_le_bytes());
    out.extend((files.len() as u16).to_le_bytes());
    out.extend((files.len() as u16).to_le_bytes());
    out.extend((central.len() as u32).to_le_bytes());
    out.extend(central_offset.to_le_bytes());
    out.extend(0u16.to_le_bytes());
    out
}

/// Largest package [`usdz`] writes: the zip fields it uses are 32-bit.
pub const MAX_USDZ_BYTES: usize = u32::MAX as usize - (1 << 20);

#[cfg(test)]
mod tests {
    use super::*;

    fn u32_at(b: &[u8], at: usize) -> u32 {
        u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
    }

    fn u16_at(b: &[u8], at: usize) -> usize {
        u16::from_le_bytes(b[at..at + 2].try_into().unwrap()) as usize
    }

    #[test]
    fn entries_are_stored_and_64_byte_aligned() {
        let a = b"#usda 1.0\n".to_vec();
        let b = vec![7u8; 1000];
        let zip = usdz(&[("take.usda", &a), ("textures/a.png", &b)]);
        // Walk the local headers.
        let mut at = 0;
        for (name, data) in [("take.usda", &a), ("textures/a.png", &b)] {
            assert_eq!(u32_at(&zip, at), 0x0403_4b50);
            assert_eq!(u16_at(&zip, at + 8), 0, "stored");
            assert_eq!(u32_at(&zip, at + 14), crc32fast::hash(data));
            let (n, extra) = (u16_at(&zip, at + 26), u16_at(&zip, at + 28));
            assert_eq!(&zip[at + 30..at + 30 + n], name.as_bytes());
            let start = at + 30 + n + extra;
            assert_eq!(start % 64, 0, "{name}");
            assert_eq!(&zip[start..start + data.len()], &data[..]);
            at = start + data.len();
        }
        assert_eq!(u32_at(&zip, at), 0x0201_4b50, "central directory follows");
        let end = zip.len() - 22;
        assert_eq!(u32_at(&zip, end), 0x0605_4b50);
        assert_eq!(u32_at(&zip, end + 16) as usize, at);
    }
}
