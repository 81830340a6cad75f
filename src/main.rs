//! The `rot` command-line tool: a rotation calculator for pipelines, a
//! structure-file transformer, and the GPU/CPU demo.

mod convert;
mod demo;
mod factorize;
mod forms;
mod structure;

use clap::{Parser, Subcommand};
use forms::{Form, Options};
use rotcore::Vec3;
use std::path::PathBuf;
use std::process::ExitCode;

/// Rotations for crystallography (ITC Vol. B §3.3.1.2): convert between
/// forms, rotate structure files, and run the GPU demo.
#[derive(Parser)]
#[command(name = "rot", version, about)]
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
    /// a word of four +/- for the signs of P Q R S, e.g. `0.5 0.5 -0.5 ++-+`).
    Convert {
        /// Form of the input lines.
        #[arg(long)]
        from: Form,
        /// Form of the output lines.
        #[arg(long)]
        to: Form,
        /// Angles in degrees (rotvec lengths too).
        #[arg(long)]
        degrees: bool,
        /// Project non-orthogonal input matrices to the nearest rotation.
        #[arg(long)]
        orthonormalize: bool,
    },
    /// Rotate a PDB, mmCIF or XYZ file (optionally .gz); every other byte is kept.
    Transform(TransformArgs),
    /// Goniometer angles reaching target rotations read from standard input.
    ///
    /// Prints every solution, one per line (a blank line between targets):
    /// ω χ φ for `--geometry euler`, ω_κ κ φ_κ for `--geometry kappa`, and
    /// θ1 θ2 θ3 (a1 applied first) for `--axes`. Exit status 1 when a
    /// target is unreachable.
    Factorize {
        /// Form of the input lines (as for convert).
        #[arg(long, default_value = "quat")]
        from: Form,
        /// A preset: euler or kappa.
        #[arg(long)]
        geometry: Option<String>,
        /// Kappa tilt α in degrees.
        #[arg(long, default_value_t = 50.0)]
        alpha: f64,
        /// Three axes x,y,z;x,y,z;x,y,z, the first applied first (nearest the crystal).
        #[arg(long, allow_hyphen_values = true)]
        axes: Option<String>,
        /// Angles in degrees, input and output.
        #[arg(long)]
        degrees: bool,
    },
    /// Rotate a synthetic structure on the GPU and the CPU and check them.
    Demo {
        /// Number of atoms.
        #[arg(long, default_value_t = 10_000_000)]
        atoms: usize,
        /// Seed of the synthetic structure.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// auto, gpu or cpu.
        #[arg(long, default_value = "auto")]
        device: rotgpu::Device,
    },
}

fn parse_vec3(s: &str, what: &str) -> Result<Vec3<f64>, String> {
    let v: Vec<f64> = forms::tokens(s)
        .map(|t| t.parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(|| format!("{what} {s:?}: expected three finite numbers x,y,z"))?;
    match v[..] {
        [x, y, z] => Ok(Vec3::new(x, y, z)),
        _ => Err(format!("{what} {s:?}: expected three numbers x,y,z")),
    }
}

/// The options of `rot transform`.
#[derive(clap::Args)]
struct TransformArgs {
    /// Input structure file.
    input: PathBuf,
    /// Output file (never the input).
    #[arg(short, long)]
    output: PathBuf,
    /// The rotation as FORM:v1,v2,... (e.g. axis-angle:0,0,1,90 with --degrees).
    #[arg(long)]
    rotation: String,
    /// Angles in degrees.
    #[arg(long)]
    degrees: bool,
    /// Centre of rotation: `centroid` or `x,y,z` (default: the origin).
    #[arg(long)]
    about: Option<String>,
    /// Translation x,y,z applied after the rotation.
    #[arg(long)]
    translate: Option<String>,
    /// Apply the inverse transform (the passive reading).
    #[arg(long)]
    inverse: bool,
    /// auto, gpu or cpu.
    #[arg(long, default_value = "auto")]
    device: rotgpu::Device,
    /// pdb, cif or xyz (default: from the file name).
    #[arg(long)]
    format: Option<structure::Format>,
}

fn run_transform(a: TransformArgs) -> Result<(), String> {
    let opt = Options {
        degrees: a.degrees,
        orthonormalize: false,
    };
    let (form, values) = a
        .rotation
        .rsplit_once(':')
        .ok_or_else(|| format!("--rotation {:?}: expected FORM:v1,v2,...", a.rotation))?;
    let form: Form = form.parse()?;
    let toks: Vec<&str> = forms::tokens(values).collect();
    let q = forms::parse(form, &toks, opt).map_err(|e| format!("--rotation: {e}"))?;
    let about = match a.about.as_deref() {
        None => structure::About::Origin,
        Some("centroid") => structure::About::Centroid,
        Some(p) => structure::About::Point(parse_vec3(p, "--about")?),
    };
    let translate = a
        .translate
        .as_deref()
        .map_or(Ok(Vec3::ZERO), |t| parse_vec3(t, "--translate"))?;
    let job = structure::Job {
        input: a.input,
        output: a.output,
        format: a.format,
        rotation: q,
        about,
        translate,
        inverse: a.inverse,
        device: a.device,
    };
    let s = structure::run(&job)?;
    eprintln!(
        "{} atoms transformed on {} in {:.3} s",
        s.atoms, s.device, s.seconds
    );
    Ok(())
}

/// The exit status of a subcommand that reports one, or 1 on an I/O error.
fn status(r: std::io::Result<i32>) -> ExitCode {
    match r {
        Ok(code) => ExitCode::from(u8::try_from(code).unwrap_or(1)),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Convert {
            from,
            to,
            degrees,
            orthonormalize,
        } => {
            let opt = Options {
                degrees,
                orthonormalize,
            };
            let stdin = std::io::stdin().lock();
            let mut out = std::io::BufWriter::new(std::io::stdout().lock());
            let mut err = std::io::stderr().lock();
            status(convert::run(from, to, opt, stdin, &mut out, &mut err))
        }
        Command::Transform(args) => match run_transform(args) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
        Command::Factorize {
            from,
            geometry,
            alpha,
            axes,
            degrees,
        } => {
            let opt = Options {
                degrees,
                orthonormalize: false,
            };
            let g =
                match factorize::Geometry::from_args(geometry.as_deref(), axes.as_deref(), alpha) {
                    Ok(g) => g,
                    Err(e) => {
                        eprintln!("error: {e}");
                        return ExitCode::from(2);
                    }
                };
            let mut out = std::io::BufWriter::new(std::io::stdout().lock());
            status(factorize::run(
                &g,
                from,
                opt,
                std::io::stdin().lock(),
                &mut out,
                &mut std::io::stderr().lock(),
            ))
        }
        Command::Demo {
            atoms,
            seed,
            device,
        } => ExitCode::from(u8::try_from(demo::run(atoms, seed, device)).unwrap_or(1)),
    }
}
