//! The `rot` command-line tool: a rotation calculator for pipelines, a
//! structure-file transformer, and the GPU/CPU demo.
//!
//! Each subcommand lives in its own module with its options (`Args`, a
//! `clap::Args`) and its `Args::run`; adding one is a module, a variant of
//! [`Command`] and a line of [`Command::run`].

mod assemble;
mod convert;
mod demo;
mod device;
mod distance;
mod error;
mod factorize;
mod forms;
mod heatmap;
mod lines;
mod mean;
mod output;
mod random;
mod report;
mod rmsd_matrix;
mod slerp;
mod structure;
mod superpose;
mod symop;
mod traj;
mod transform;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::process::ExitCode;

/// Rotations for crystallography (ITC Vol. B §3.3.1.2): convert between
/// forms, rotate structure files, and run the GPU demo.
#[derive(Parser)]
#[command(
    name = "rot",
    version,
    about,
    after_help = "Exit status (every subcommand): 0 success, 1 I/O or device failure, \
                  2 bad input or usage, 130 SIGINT, 143 SIGTERM (temporary files removed); \
                  141 when the reader of standard output goes away."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Convert rotations read from standard input, one per line.
    ///
    /// FORM: matrix (9, row-major, active) | quat (λ μ ν ρ, scalar last;
    /// output with ρ ≥ 0) | axis-angle (l m n θ) | rotvec (axis·θ) | gibbs
    /// (axis·tan θ/2) | mrp (axis·tan θ/4) | euler:SEQ (lower case =
    /// extrinsic, upper case = intrinsic; angles in letter order, as scipy)
    /// | diffractometer (ω χ φ, R = Rz(−ω) Ry(χ) Rz(−φ)) | pqr (p q r and
    /// a word of four +/- for the signs of P Q R S, e.g. `0 0 0 ++++`).
    Convert(convert::Args),
    /// Rotate a PDB, mmCIF, XYZ or GRO file (optionally .gz); every other byte is kept.
    Transform(transform::Args),
    /// Goniometer angles reaching target rotations read from standard input.
    ///
    /// Prints every solution, one per line (a blank line between targets):
    /// ω χ φ for `--geometry euler`, ω_κ κ φ_κ for `--geometry kappa`, and
    /// θ1 θ2 θ3 (a1 applied first) for `--axes`.
    Factorize(factorize::Args),
    /// Uniform random rotations (Shoemake's method), one per line.
    Random(random::Args),
    /// The chordal L2 mean of the rotations read from standard input.
    Mean(mean::Args),
    /// Rotations at given times from keyframes `t v1 v2 ...` (scipy Slerp).
    Slerp(slerp::Args),
    /// The angle between the two rotations on each input line.
    Distance(distance::Args),
    /// Superpose one structure onto another (or every model of an ensemble onto one).
    Superpose(superpose::Args),
    /// The all-pairs RMSD matrix of the models of a file (text, CSV, JSON, PNG heat map).
    RmsdMatrix(rmsd_matrix::Args),
    /// Rotate a synthetic structure on the GPU and the CPU and check them.
    Demo(demo::Args),
    /// Symmetry operators: normalised triplet, Seitz matrix, ITA type, axis, sense, screw/glide part, symbol.
    Symop(symop::Args),
    /// Build a biological assembly or the unit-cell contents from the operators of a PDB/mmCIF file.
    Assemble(assemble::Args),
}

impl Command {
    fn run(&self) -> error::Result {
        match self {
            Self::Convert(a) => a.run(),
            Self::Transform(a) => a.run(),
            Self::Factorize(a) => a.run(),
            Self::Random(a) => a.run(),
            Self::Mean(a) => a.run(),
            Self::Slerp(a) => a.run(),
            Self::Distance(a) => a.run(),
            Self::Superpose(a) => a.run(),
            Self::RmsdMatrix(a) => a.run(),
            Self::Demo(a) => a.run(),
            Self::Symop(a) => a.run(),
            Self::Assemble(a) => a.run(),
        }
    }
}

/// Gives the process a private runtime directory when `XDG_RUNTIME_DIR` is
/// unset or unusable, so that Mesa's Vulkan drivers do not print
/// "XDG_RUNTIME_DIR is invalid" on every GPU run. Called before any thread
/// starts.
fn private_runtime_dir() {
    use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
    let usable = |d: &std::path::Path| {
        std::fs::metadata(d).is_ok_and(|m| m.is_dir() && m.permissions().mode() & 0o777 == 0o700)
    };
    if std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| usable(d.as_ref())) {
        return;
    }
    let Ok(uid) = std::fs::metadata("/proc/self").map(|m| m.uid()) else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("rot-runtime-{uid}"));
    let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
    if std::fs::metadata(&dir).is_ok_and(|m| m.uid() == uid) && usable(&dir) {
        std::env::set_var("XDG_RUNTIME_DIR", &dir);
    }
}

/// The command line, where a negative number is always an option's value
/// (`--start -1`, `--reference -1`, as `--about -1,2,3`): refused by that
/// option's own check with its reason, never "unexpected argument '-1'"
/// with a tip to write `-- -1` (which would make it an input file).
fn parse() -> Cli {
    let negative = |a: clap::Arg| {
        if a.get_action().takes_values() {
            a.allow_negative_numbers(true)
        } else {
            a
        }
    };
    let cmd = Cli::command().mut_subcommands(|s| s.mut_args(negative));
    Cli::from_arg_matches(&cmd.get_matches()).unwrap_or_else(|e| e.exit())
}

fn main() -> ExitCode {
    private_runtime_dir();
    output::install_signal_handlers();
    let cli = parse();
    match cli.command.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => e.report(),
    }
}
