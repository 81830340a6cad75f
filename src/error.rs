//! The one error type of the `rot` tool and the exit status it maps to.
//!
//! Every subcommand follows one convention:
//!
//! | status | meaning |
//! |---|---|
//! | 0 | success |
//! | 1 | I/O or device failure (unreadable file, full disk, GPU error) |
//! | 2 | bad input or usage (a bad line or record, a bad option, a target no setting reaches, an output that is an input, a directory or another output of the run) |
//! | 130 | SIGINT (every temporary file removed, nothing written) |
//! | 141 | the reader of standard output went away (`rot … \| head -1`): quiet, as Unix tools killed by SIGPIPE |
//! | 143 | SIGTERM (as SIGINT) |
//!
//! The signal statuses are set by [`crate::output::install_signal_handlers`].

use std::fmt;
use std::process::ExitCode;

/// The status of a closed output pipe (128 + SIGPIPE), as a shell reports it.
pub const BROKEN_PIPE: u8 = 141;

/// A failure of a subcommand: the message for standard error (none when it
/// was already reported, e.g. line by line) and the exit status.
#[derive(Debug)]
pub struct Error {
    code: u8,
    message: Option<String>,
}

impl Error {
    /// Bad input or usage (status 2).
    pub fn input(message: impl Into<String>) -> Self {
        Self {
            code: 2,
            message: Some(message.into()),
        }
    }
    /// An I/O or device failure (status 1).
    pub fn io(message: impl Into<String>) -> Self {
        Self {
            code: 1,
            message: Some(message.into()),
        }
    }
    /// A failure already reported on standard error; only the status is left.
    pub const fn reported(code: u8) -> Self {
        Self {
            code,
            message: None,
        }
    }
    /// Prints the message (if any) and returns the exit status.
    pub fn report(self) -> ExitCode {
        if let Some(m) = &self.message {
            eprintln!("error: {m}");
        }
        ExitCode::from(self.code)
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.message.as_deref().unwrap_or("(reported)"))
    }
}

impl From<std::io::Error> for Error {
    /// An I/O error on the standard streams: a closed pipe is quiet.
    fn from(e: std::io::Error) -> Self {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            Self::reported(BROKEN_PIPE)
        } else {
            Self::io(e.to_string())
        }
    }
}

/// The result of a subcommand.
pub type Result<T = ()> = std::result::Result<T, Error>;
