//! The one writer of the `rot` tool: every output of a run (structure
//! files, CSV, PNG, JSON or text written to a file) goes through one
//! [`Outputs`], so that a failure never leaves a wrong or partial file.
//!
//! * A regular file (or a name that does not exist yet) is written to a
//!   temporary file beside its target (`.NAME.rot-tmp-PID`): written,
//!   flushed, the gzip stream finished (`.gz` names) with its error
//!   reported, fsynced, and renamed onto the target only at
//!   [`Outputs::commit`]. The new file takes the input's permission bits
//!   when the caller names a file to copy them from.
//! * A symlink is written through: its final target is replaced, the link
//!   kept.
//! * `-` (standard output), a device node, a FIFO or a terminal is written
//!   as a stream (no temporary, no rename), at commit.
//! * Two outputs of one run that resolve to the same file, or an output
//!   that is one of the inputs, are refused (status 2); so is a directory.
//! * [`Outputs::commit`] finishes every temporary first and writes the
//!   streams and renames the files only when all succeeded; dropping an
//!   uncommitted [`Outputs`] removes its temporaries.
//! * SIGINT and SIGTERM remove every temporary of the process and exit
//!   with 130 and 143 ([`install_signal_handlers`]).
//! * The report (text or JSON) goes to standard output, or to standard
//!   error when an output of the run is standard output.

use crate::error::{Error, Result};
use crate::report::Report;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Every temporary file of the process, for the signal handler.
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn register(p: &Path) {
    if let Ok(mut g) = TEMPORARIES.lock() {
        g.push(p.to_owned());
    }
}

fn unregister(p: &Path) {
    if let Ok(mut g) = TEMPORARIES.lock() {
        g.retain(|t| t != p);
    }
}

/// On SIGINT or SIGTERM: removes every temporary file, says so, and exits
/// with 128 + the signal number (130, 143). Called once, at start-up.
pub fn install_signal_handlers() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return; // the default action (end the process) stays
    };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            if let Ok(g) = TEMPORARIES.lock() {
                for p in g.iter() {
                    let _ = std::fs::remove_file(p);
                }
            }
            eprintln!("rot: interrupted; no output written");
            std::process::exit(128 + sig);
        }
    });
}

/// `-`: the standard stream.
pub fn is_std(p: &Path) -> bool {
    p.as_os_str() == "-"
}

/// Where writing `p` really goes: the final target of a chain of symlinks.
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

/// The identity of a file for comparisons: its canonical path, or (for a
/// name that does not exist yet) its directory's canonical path and name.
fn identity(p: &Path) -> Option<PathBuf> {
    if is_std(p) {
        return None;
    }
    let p = resolve(p);
    if let Ok(c) = p.canonicalize() {
        return Some(c);
    }
    let dir = p.parent().filter(|d| !d.as_os_str().is_empty());
    let dir = dir.unwrap_or(Path::new(".")).canonicalize().ok()?;
    Some(dir.join(p.file_name()?))
}

/// A temporary file's writer: plain or gzip.
enum FileWriter {
    Plain(BufWriter<std::fs::File>),
    Gz(flate2::write::GzEncoder<BufWriter<std::fs::File>>),
}

impl FileWriter {
    fn as_write(&mut self) -> &mut dyn Write {
        match self {
            Self::Plain(w) => w,
            Self::Gz(w) => w,
        }
    }
    /// Finishes the gzip stream, flushes and fsyncs.
    fn finish(self) -> std::io::Result<()> {
        let buf = match self {
            Self::Plain(w) => w,
            Self::Gz(w) => w.finish()?,
        };
        buf.into_inner()
            .map_err(std::io::IntoInnerError::into_error)?
            .sync_all()
    }
}

/// Where one output goes.
enum Sink {
    /// A temporary beside `target`, renamed onto it at commit.
    Temp {
        tmp: PathBuf,
        target: PathBuf,
        w: Option<FileWriter>,
    },
    /// Standard output (`to` = None), a device or a FIFO: the bytes,
    /// written at commit.
    Stream { to: Option<PathBuf>, buf: Vec<u8> },
}

/// One output of a run.
struct Item {
    /// The name as given, for messages.
    name: PathBuf,
    /// Its identity (None: standard output).
    id: Option<PathBuf>,
    sink: Sink,
}

/// A handle to one output of an [`Outputs`].
#[derive(Clone, Copy, Debug)]
pub struct Slot(usize);

/// The outputs of one run, committed together.
pub struct Outputs {
    inputs: Vec<(PathBuf, PathBuf)>,
    items: Vec<Item>,
    gzip: flate2::Compression,
    report: Vec<u8>,
}

impl Outputs {
    /// The outputs of a run that reads `inputs` (which it refuses to
    /// overwrite).
    pub fn new(inputs: &[&Path]) -> Self {
        Self {
            inputs: inputs
                .iter()
                .filter_map(|p| Some((p.to_path_buf(), identity(p)?)))
                .collect(),
            items: Vec::new(),
            gzip: flate2::Compression::default(),
            report: Vec::new(),
        }
    }

    /// The gzip level of the `.gz` outputs opened after this call.
    pub fn set_gzip_level(&mut self, level: flate2::Compression) {
        self.gzip = level;
    }

    /// Whether an output of the run is standard output.
    pub fn uses_stdout(&self) -> bool {
        self.items.iter().any(|i| i.id.is_none())
    }

    /// Opens an output: `p` (`-`: standard output), with the permission
    /// bits of `like` when given.
    ///
    /// # Errors
    /// Status 2 for an input, a second output to the same file or a
    /// directory; 1 when the temporary file cannot be created (the message
    /// names `p`).
    pub fn open(&mut self, p: &Path, like: Option<&Path>) -> Result<Slot> {
        let id = identity(p);
        self.refuse_clash(p, id.as_ref())?;
        let sink = if is_std(p) {
            Sink::Stream {
                to: None,
                buf: Vec::new(),
            }
        } else {
            self.file_sink(p, like)?
        };
        self.items.push(Item {
            name: p.to_owned(),
            id,
            sink,
        });
        Ok(Slot(self.items.len() - 1))
    }

    /// [`Self::open`] for an optional output.
    ///
    /// # Errors
    /// As [`Self::open`].
    pub fn open_if(&mut self, p: Option<&PathBuf>, like: Option<&Path>) -> Result<Option<Slot>> {
        p.map(|p| self.open(p, like)).transpose()
    }

    fn refuse_clash(&self, p: &Path, id: Option<&PathBuf>) -> Result<()> {
        if let Some(id) = id {
            if let Some((input, _)) = self.inputs.iter().find(|(_, i)| i == id) {
                return Err(Error::input(format!(
                    "refusing to overwrite the input file {}",
                    input.display()
                )));
            }
        }
        if let Some(other) = self.items.iter().find(|i| i.id.as_ref() == id) {
            return Err(Error::input(format!(
                "{} and {} are the same {}: one run writes each output once",
                other.name.display(),
                p.display(),
                if id.is_some() {
                    "file"
                } else {
                    "stream (standard output)"
                }
            )));
        }
        Ok(())
    }

    /// A temporary beside the final target, or a stream for a device,
    /// FIFO or terminal.
    fn file_sink(&self, p: &Path, like: Option<&Path>) -> Result<Sink> {
        let target = resolve(p);
        if let Ok(m) = std::fs::metadata(&target) {
            if m.is_dir() {
                return Err(Error::input(format!("{}: is a directory", p.display())));
            }
            if !m.is_file() {
                return Ok(Sink::Stream {
                    to: Some(target),
                    buf: Vec::new(),
                });
            }
        }
        let tmp = temp_beside(&target)
            .ok_or_else(|| Error::input(format!("{}: not a file name", p.display())))?;
        let f = std::fs::File::create(&tmp)
            .map_err(|e| Error::io(format!("{}: cannot create: {e}", p.display())))?;
        register(&tmp);
        let perm = like
            .filter(|l| !is_std(l))
            .and_then(|l| std::fs::metadata(l).ok());
        if let Some(m) = perm {
            let _ = f.set_permissions(m.permissions());
        }
        let buf = BufWriter::with_capacity(1 << 20, f);
        let gz = target
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("gz"));
        let w = if gz {
            FileWriter::Gz(flate2::write::GzEncoder::new(buf, self.gzip))
        } else {
            FileWriter::Plain(buf)
        };
        Ok(Sink::Temp {
            tmp,
            target,
            w: Some(w),
        })
    }

    /// The writer of `slot`, for streaming formatters.
    pub fn writer(&mut self, slot: Slot) -> &mut dyn Write {
        match &mut self.items[slot.0].sink {
            Sink::Temp { w: Some(w), .. } => w.as_write(),
            // Only after commit, which consumes `self`; a zero-sized writer
            // that refuses every byte (leaking it allocates nothing).
            Sink::Temp { w: None, .. } => Box::leak(Box::new(NoWriter)),
            Sink::Stream { buf, .. } => buf,
        }
    }

    /// The temporary file of `slot` as a seekable writer, for formats whose
    /// header is completed at the end (DCD's frame count); `None` for a
    /// stream (standard output, a FIFO) or a `.gz` name.
    pub fn seekable(&mut self, slot: Slot) -> Option<&mut BufWriter<std::fs::File>> {
        match &mut self.items[slot.0].sink {
            Sink::Temp {
                w: Some(FileWriter::Plain(w)),
                ..
            } => Some(w),
            _ => None,
        }
    }

    /// Writes `bytes` to `slot`.
    ///
    /// # Errors
    /// Status 1 naming the output.
    pub fn write(&mut self, slot: Slot, bytes: &[u8]) -> Result<()> {
        let name = self.items[slot.0].name.clone();
        self.writer(slot)
            .write_all(bytes)
            .map_err(|e| Error::io(format!("{}: {e}", name.display())))
    }

    /// Adds `report` (its JSON when `json`, else its text) to what is
    /// printed after the outputs are committed: the one place every
    /// report of a run is written.
    ///
    /// # Errors
    /// As [`crate::report::render`].
    pub fn report(&mut self, report: &impl Report, json: bool) -> Result<()> {
        let text = crate::report::render(report, json)?;
        self.report.extend_from_slice(text.as_bytes());
        Ok(())
    }

    /// Commits every output: finishes and fsyncs each temporary, then (only
    /// when all succeeded) writes the streams and renames the files into
    /// place; then prints the report (to standard error when an output was
    /// standard output).
    ///
    /// # Errors
    /// Status 1 naming the output that failed (no file is replaced); a
    /// closed standard output is quiet (141).
    pub fn commit(mut self) -> Result<()> {
        for item in &mut self.items {
            if let Sink::Temp { w, .. } = &mut item.sink {
                if let Some(w) = w.take() {
                    w.finish()
                        .map_err(|e| Error::io(format!("{}: {e}", item.name.display())))?;
                }
            }
        }
        for item in &mut self.items {
            if let Sink::Stream { to, buf } = &mut item.sink {
                write_stream(to.as_deref(), &item.name, buf)?;
            }
        }
        for item in &self.items {
            if let Sink::Temp { tmp, target, .. } = &item.sink {
                std::fs::rename(tmp, target)
                    .map_err(|e| Error::io(format!("{}: {e}", item.name.display())))?;
                unregister(tmp);
            }
        }
        let report = std::mem::take(&mut self.report);
        if self.uses_stdout() {
            std::io::stderr().lock().write_all(&report)?;
        } else {
            print(&report)?;
        }
        Ok(())
    }
}

/// Prints the text of `report` on standard error: the summary of a
/// command whose product is a structure file (`transform`, `assemble`),
/// after its outputs are committed.
///
/// # Errors
/// As [`crate::report::render`], or status 1 on I/O.
pub fn summary(report: &impl Report) -> Result<()> {
    let text = crate::report::render(report, false)?;
    std::io::stderr().lock().write_all(text.as_bytes())?;
    Ok(())
}

/// Prints `bytes` on standard output.
///
/// # Errors
/// Status 1, or 141 for a closed pipe.
pub fn print(bytes: &[u8]) -> Result<()> {
    let mut o = std::io::stdout().lock();
    o.write_all(bytes)?;
    o.flush()?;
    Ok(())
}

fn write_stream(to: Option<&Path>, name: &Path, buf: &[u8]) -> Result<()> {
    let Some(to) = to else {
        return print(buf);
    };
    let io = |e: std::io::Error| Error::io(format!("{}: {e}", name.display()));
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .open(to)
        .map_err(io)?;
    f.write_all(buf).and_then(|()| f.flush()).map_err(io)
}

impl Drop for Outputs {
    /// Removes the temporaries of an uncommitted (or failed) run.
    fn drop(&mut self) {
        for item in &mut self.items {
            if let Sink::Temp { tmp, w, .. } = &mut item.sink {
                drop(w.take());
                if std::fs::remove_file(&*tmp).is_ok() || !tmp.exists() {
                    unregister(tmp);
                }
            }
        }
    }
}

/// The temporary file beside `target`.
fn temp_beside(target: &Path) -> Option<PathBuf> {
    let dir = target
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = target.file_name()?;
    Some(dir.join(format!(
        ".{}.rot-tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    )))
}

/// The writer of a slot whose temporary is already finished.
struct NoWriter;

impl Write for NoWriter {
    fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
        Err(std::io::Error::other(
            "internal error: output already finished",
        ))
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}
