//! Reading inputs and writing outputs by path, with the Unix conventions: `-` is standard input
//! or output, and an existing file is overwritten only when asked.

use crate::error::{Error, Result};
use std::io::{Read, Write};
use std::path::Path;

/// The path that stands for standard input or output.
pub const STDIO: &str = "-";

/// Whether `path` is `-` (standard input or output).
pub fn is_stdio(path: &Path) -> bool {
    path.as_os_str() == STDIO
}

/// The whole text of `path`, or of standard input for `-`; a text longer than the run's
/// memory budget ([`crate::memory`]) is refused before it is read.
pub fn read_text(path: &Path) -> Result<String> {
    let bytes = read_bytes(path)?;
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let line = 1 + bytes[..at].iter().filter(|&&b| b == b'\n').count();
        Error::parse(
            crate::error::Location::new(Some(path.to_path_buf()), Some(line)),
            format!(
                "not UTF-8 text: byte 0x{:02X} (save the file as UTF-8)",
                bytes[at]
            ),
        )
    })
}

/// The whole content of `path`, or of standard input for `-`, if it fits the run's memory
/// budget ([`crate::memory`]): a file's size is checked before it is read, standard input
/// while it is.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let limit = crate::memory::limit();
    let too_big = |size: u64| {
        crate::memory::check(size, "holding the file").map_err(|m| {
            Error::parse(
                crate::error::Location::new(Some(path.to_path_buf()), None),
                m,
            )
        })
    };
    if is_stdio(path) {
        let mut bytes = Vec::new();
        std::io::stdin()
            .lock()
            .take(limit.saturating_add(1))
            .read_to_end(&mut bytes)
            .map_err(io)?;
        too_big(bytes.len() as u64)?;
        Ok(bytes)
    } else {
        let file = std::fs::File::open(path).map_err(io)?;
        let size = file.metadata().map_err(io)?.len();
        too_big(size)?;
        let mut bytes = Vec::with_capacity(size as usize);
        // A file that grows while it is read still stops at the budget.
        file.take(limit.saturating_add(1))
            .read_to_end(&mut bytes)
            .map_err(io)?;
        too_big(bytes.len() as u64)?;
        Ok(bytes)
    }
}

/// An error unless `path` may be written: standard output always may, a file that exists only
/// with `force`.
pub fn check_writable(path: &Path, force: bool) -> Result<()> {
    if !is_stdio(path) && path.exists() && !force {
        return Err(Error::OutputExists {
            path: path.to_path_buf(),
        });
    }
    Ok(())
}

/// Writes `bytes` to `path` (creating its folder), or to standard output for `-`.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |source| Error::Write {
        path: path.to_path_buf(),
        source,
    };
    if is_stdio(path) {
        let mut out = std::io::stdout().lock();
        out.write_all(bytes).and_then(|()| out.flush()).map_err(io)
    } else {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        std::fs::write(path, bytes).map_err(io)
    }
}

/// [`check_writable`], then [`write_bytes`].
pub fn write_new(path: &Path, bytes: &[u8], force: bool) -> Result<()> {
    check_writable(path, force)?;
    write_bytes(path, bytes)
}

/// Serialisable records as CSV text: a header from the field names, one line per record.
pub fn csv_text<T: serde::Serialize>(records: &[T]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in records {
        w.serialize(r)
            .map_err(|e| Error::Internal(format!("a record did not serialise as CSV: {e}")))?;
    }
    w.into_inner()
        .map_err(|e| Error::Internal(format!("CSV buffer: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_existing_file_is_kept_unless_forced() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_new(&p, b"one", false).unwrap();
        let e = write_new(&p, b"two", false).unwrap_err();
        assert!(matches!(e, Error::OutputExists { .. }), "{e}");
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "one");
        write_new(&p, b"two", true).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "two");
        assert!(check_writable(Path::new("-"), false).is_ok());
    }

    #[test]
    fn csv_has_a_header_and_one_line_per_record() {
        #[derive(serde::Serialize)]
        struct R {
            a: u32,
            b: f64,
        }
        let text = csv_text(&[R { a: 1, b: 0.5 }, R { a: 2, b: 1.0 }]).unwrap();
        assert_eq!(String::from_utf8(text).unwrap(), "a,b\n1,0.5\n2,1.0\n");
    }
}
