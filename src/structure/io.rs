//! Reading a structure file (or standard input); writing goes through
//! [`crate::output`].
//!
//! * Input: `-` is standard input. gzip is recognised by its magic bytes;
//!   several members are read in turn and trailing zero padding (as tape
//!   and block devices leave) is ignored, as gzip does. A UTF-8 byte-order
//!   mark is kept in the output but not parsed.

use crate::error::Error;
pub use crate::output::is_std;
use std::io::Read;
use std::path::Path;

/// Decompresses every gzip member of `raw`, stopping at trailing zeros.
fn gunzip(raw: &[u8]) -> std::io::Result<Vec<u8>> {
    let mut out = Vec::new();
    let mut rest = raw;
    while !rest.is_empty() && rest.iter().any(|b| *b != 0) {
        let mut d = flate2::bufread::GzDecoder::new(rest);
        d.read_to_end(&mut out)?;
        rest = d.into_inner();
    }
    Ok(out)
}

/// The bytes of a file, allocated fallibly: a file too large for memory is
/// an error, not an abort.
fn read_file(p: &Path) -> std::io::Result<Vec<u8>> {
    let mut f = std::fs::File::open(p)?;
    let len = f.metadata().map_or(0, |m| m.len());
    let mut v = Vec::new();
    v.try_reserve_exact(usize::try_from(len).unwrap_or(usize::MAX))
        .map_err(|_| std::io::Error::other(format!("not enough memory to read {len} bytes")))?;
    f.read_to_end(&mut v)?;
    Ok(v)
}

/// The text of the input and the length of a byte-order mark at its start.
///
/// # Errors
/// Status 1 when it cannot be read; 2 for bad gzip or text that is not
/// UTF-8 (naming the line).
pub fn read_text(p: &Path) -> Result<String, Error> {
    let name = p.display();
    let raw = if is_std(p) {
        let mut v = Vec::new();
        std::io::stdin()
            .lock()
            .read_to_end(&mut v)
            .map_err(|e| Error::io(format!("standard input: {e}")))?;
        v
    } else {
        read_file(p).map_err(|e| Error::io(format!("{name}: {e}")))?
    };
    let bytes = if raw.starts_with(&[0x1f, 0x8b]) {
        gunzip(&raw).map_err(|e| Error::input(format!("{name}: not valid gzip: {e}")))?
    } else {
        raw
    };
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let b = e.as_bytes();
        let line = b[..at].iter().filter(|c| **c == b'\n').count() + 1;
        let col = at
            - b[..at]
                .iter()
                .rposition(|c| *c == b'\n')
                .map_or(0, |i| i + 1)
            + 1;
        Error::input(format!(
            "{name}: line {line}: not UTF-8 text (invalid byte at column {col})"
        ))
    })
}
