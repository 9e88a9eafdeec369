//! A `.npz` archive's arrays checked against the bytes it holds, before any is read: each
//! `.npy` entry's header (format: <https://numpy.org/doc/stable/reference/generated/numpy.lib.format.html>)
//! claims a shape and an element size, and ndarray-npy allocates that many bytes at once, so a
//! 100-byte archive could otherwise ask for gigabytes.

use crate::error::{Error, Location, Result};
use std::io::Read;
use std::path::Path;

/// The largest array agvplan reads from an archive: 512 MiB.
pub const MAX_ARRAY_BYTES: u64 = 512 << 20;

/// The bytes an `.npy` header claims: the product of its shape times its element size; `None`
/// when the header is not one agvplan can read (ndarray-npy then reports it).
pub fn claimed_bytes(header: &[u8]) -> Option<(u128, usize)> {
    if header.len() < 10 || &header[..6] != b"\x93NUMPY" {
        return None;
    }
    let (len, start) = match header[6] {
        1 => (u16::from_le_bytes([header[8], header[9]]) as usize, 10),
        2 | 3 if header.len() >= 12 => (
            u32::from_le_bytes([header[8], header[9], header[10], header[11]]) as usize,
            12,
        ),
        _ => return None,
    };
    let text = std::str::from_utf8(header.get(start..start + len)?).ok()?;
    let descr = text.split("'descr'").nth(1)?;
    let descr = descr.split('\'').nth(1)?;
    let item: u128 = descr
        .trim_start_matches(['<', '>', '|', '='])
        .trim_start_matches(char::is_alphabetic)
        .parse()
        .ok()?;
    let shape = text.split("'shape'").nth(1)?;
    let shape = &shape[shape.find('(')? + 1..shape.find(')')?];
    let mut count: u128 = 1;
    for dim in shape.split(',').map(str::trim).filter(|d| !d.is_empty()) {
        count = count.saturating_mul(dim.parse::<u128>().ok()?);
    }
    Some((count.saturating_mul(item), start + len))
}

/// Checks every `.npy` entry of the archive at `path`: its claimed size must fit in the bytes
/// the entry holds and under [`MAX_ARRAY_BYTES`].
pub fn check_npz(path: &Path) -> Result<()> {
    let bad = |m: String| Error::parse(Location::new(Some(path.to_path_buf()), None), m);
    let file = std::fs::File::open(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut archive =
        zip::ZipArchive::new(file).map_err(|e| bad(format!("not an npz archive: {e}")))?;
    for i in 0..archive.len() {
        let mut entry = archive
            .by_index(i)
            .map_err(|e| bad(format!("entry {i}: {e}")))?;
        let name = entry.name().to_string();
        if !name.ends_with(".npy") {
            continue;
        }
        let held = entry.size();
        let mut header = Vec::new();
        (&mut entry)
            .take(65_536)
            .read_to_end(&mut header)
            .map_err(|e| bad(format!("entry {name:?}: {e}")))?;
        let Some((claimed, header_len)) = claimed_bytes(&header) else {
            continue;
        };
        let body = u128::from(held.saturating_sub(header_len as u64));
        if claimed > body {
            return Err(bad(format!(
                "entry {name:?}: its header claims {claimed} bytes of data, the archive holds {body}"
            )));
        }
        if claimed > u128::from(MAX_ARRAY_BYTES) {
            return Err(bad(format!(
                "entry {name:?}: {claimed} bytes, more than the {MAX_ARRAY_BYTES} agvplan reads"
            )));
        }
        // Read as it is, then as f64 elevations with their mask: at most one cell a byte.
        let claimed = claimed as u64;
        crate::memory::check(
            claimed.saturating_add(claimed.saturating_mul(crate::io::raster::READ_BYTES_PER_CELL)),
            &format!("reading entry {name:?}"),
        )
        .map_err(&bad)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_give_their_claimed_size() {
        let mut h = b"\x93NUMPY\x01\x00".to_vec();
        let dict = b"{'descr': '<i2', 'fortran_order': False, 'shape': (344, 403), }";
        h.extend_from_slice(&(dict.len() as u16).to_le_bytes());
        h.extend_from_slice(dict);
        assert_eq!(claimed_bytes(&h), Some((344 * 403 * 2, 10 + dict.len())));
        let scalar = b"{'descr': '<f8', 'fortran_order': False, 'shape': (), }";
        let mut s = b"\x93NUMPY\x01\x00".to_vec();
        s.extend_from_slice(&(scalar.len() as u16).to_le_bytes());
        s.extend_from_slice(scalar);
        assert_eq!(claimed_bytes(&s).map(|c| c.0), Some(8));
        assert_eq!(claimed_bytes(b"not numpy"), None);
    }
}
