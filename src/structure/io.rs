//! Reading a structure file (or standard input) and writing the result
//! (or standard output) so that a failure never leaves a wrong file.
//!
//! * Input: `-` is standard input. gzip is recognised by its magic bytes;
//!   several members are read in turn and trailing zero padding (as tape
//!   and block devices leave) is ignored, as gzip does. A UTF-8 byte-order
//!   mark is kept in the output but not parsed.
//! * Output: `-` is standard output. A file is written to a temporary file
//!   beside it and renamed into place; an existing symlink is written
//!   through (its target is replaced, the link kept); the new file takes
//!   the input's permission bits; SIGINT/SIGTERM remove the temporary file.

use crate::error::Error;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// `-`: the standard stream.
pub fn is_std(p: &Path) -> bool {
    p.as_os_str() == "-"
}

fn has_gz_name(p: &Path) -> bool {
    p.extension().is_some_and(|e| e.eq_ignore_ascii_case("gz"))
}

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

/// The temporary file being written, for the signal handler.
static PENDING: Mutex<Option<PathBuf>> = Mutex::new(None);

fn set_pending(p: Option<PathBuf>) {
    if let Ok(mut g) = PENDING.lock() {
        *g = p;
    }
}

/// Removes the temporary file on SIGINT/SIGTERM, then exits (130).
fn install_cleanup() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = ctrlc::set_handler(|| {
            if let Ok(g) = PENDING.lock() {
                if let Some(p) = g.as_ref() {
                    let _ = std::fs::remove_file(p);
                }
            }
            eprintln!("rot: interrupted; no output written");
            std::process::exit(130);
        });
    });
}

/// Where writing `p` really goes: the final target of a symlink.
fn resolve(p: &Path) -> PathBuf {
    let mut p = p.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => match std::fs::read_link(&p) {
                Ok(t) if t.is_absolute() => p = t,
                Ok(t) => p = p.parent().unwrap_or(Path::new("")).join(t),
                Err(_) => break,
            },
            _ => break,
        }
    }
    p
}

/// The temporary file beside `p` that is renamed to `p` once written, or
/// `None` when `p` exists and is not a regular file (`/dev/null`, a FIFO, a
/// terminal): those are written in place, never replaced by a rename.
///
/// # Errors
/// Status 2 when `p` names no file or is a directory.
pub fn temp_path(p: &Path) -> Result<Option<PathBuf>, Error> {
    if let Ok(m) = std::fs::metadata(p) {
        if m.is_dir() {
            return Err(Error::input(format!("{}: is a directory", p.display())));
        }
        if !m.is_file() {
            return Ok(None);
        }
    }
    let dir = p
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = p
        .file_name()
        .ok_or_else(|| Error::input(format!("{}: not a file name", p.display())))?;
    Ok(Some(dir.join(format!(
        ".{}.rot-tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ))))
}

/// Writes `text` to `p` (`-`: standard output). A file is written beside
/// its target and renamed into place, with the permission bits of `like`
/// when given.
///
/// # Errors
/// Status 1 on an I/O failure (the temporary file is removed); a closed
/// standard output is quiet (141).
pub fn write_output(p: &Path, text: &str, like: Option<&Path>) -> Result<(), Error> {
    if is_std(p) {
        let mut out = std::io::stdout().lock();
        out.write_all(text.as_bytes())?;
        out.flush()?;
        return Ok(());
    }
    let target = resolve(p);
    let Some(tmp) = temp_path(&target)? else {
        // /dev/null, a FIFO, a terminal: written in place.
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .open(&target)
            .map_err(|e| Error::io(format!("{}: {e}", p.display())))?;
        return f
            .write_all(text.as_bytes())
            .map_err(|e| Error::io(format!("{}: {e}", p.display())));
    };
    install_cleanup();
    set_pending(Some(tmp.clone()));
    let result = (|| -> std::io::Result<()> {
        let f = std::fs::File::create(&tmp)?;
        if let Some(perm) = like
            .filter(|l| !is_std(l))
            .and_then(|l| std::fs::metadata(l).ok())
            .map(|m| m.permissions())
        {
            f.set_permissions(perm)?;
        }
        let mut w = std::io::BufWriter::new(f);
        if has_gz_name(&target) {
            let mut gz = flate2::write::GzEncoder::new(&mut w, flate2::Compression::default());
            gz.write_all(text.as_bytes())?;
            gz.finish()?;
        } else {
            w.write_all(text.as_bytes())?;
        }
        w.into_inner()
            .map_err(std::io::IntoInnerError::into_error)?
            .sync_all()?;
        std::fs::rename(&tmp, &target)
    })();
    let result = result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(format!("{}: {e}", p.display()))
    });
    set_pending(None);
    result
}
