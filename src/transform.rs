//! `rot transform`: the command-line side of structure-file rotation (the
//! options and how they become a [`structure::Job`]).

use crate::error::{Error, Result};
use crate::forms::{self, Options};
use crate::structure;
use rotcore::Vec3;
use std::path::PathBuf;

/// The options of `rot transform`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  rot transform in.pdb -o out.pdb --rotation axis-angle:0,0,1,90 --degrees --about centroid
  rot transform in.cif -o out.cif --rotation quat:0,0,0.6,0.8 --translate -10,0,2.5
  rot transform in.xyz -o - --rotation matrix:0,-1,0,1,0,0,0,0,1

Only coordinates, anisotropic tensors and the crystal frame (SCALEn/ORIGXn,
_atom_sites.fract_transf_*, Cartn_transf_*) are rewritten; every other byte
is kept. Coordinates are computed in f64 and written with at least 3
decimals (or the input's, whichever is more), correctly rounded.
Exit status: 0 success, 1 I/O or device failure, 2 bad input or usage.")]
pub struct Args {
    /// Input structure file (`-`: standard input, with --format).
    input: PathBuf,
    /// Output file (never the input; `-`: standard output).
    #[arg(short, long)]
    output: PathBuf,
    /// The rotation as FORM:v1,v2,..., FORM any form `rot convert` reads
    /// (e.g. axis-angle:0,0,1,90 or euler:zyx:30,40,50 with --degrees).
    #[arg(long, allow_hyphen_values = true)]
    rotation: String,
    /// Angles in degrees (reduced modulo 360).
    #[arg(long)]
    degrees: bool,
    /// Project a matrix given with few decimals (e.g. MTRIX) to the nearest rotation.
    #[arg(long)]
    orthonormalize: bool,
    /// Centre of rotation: `centroid` or `x,y,z` (default: the origin).
    #[arg(long, allow_hyphen_values = true)]
    about: Option<String>,
    /// Translation x,y,z applied after the rotation.
    #[arg(long, allow_hyphen_values = true)]
    translate: Option<String>,
    /// Apply the inverse transform (the passive reading).
    #[arg(long)]
    inverse: bool,
    /// auto, gpu or cpu (files are computed in f64: on a GPU only when it has SHADER_F64).
    #[arg(long, default_value = "auto")]
    device: rotgpu::DeviceChoice,
    /// pdb, cif, xyz or gro (default: from the file name).
    #[arg(long)]
    format: Option<structure::Format>,
}

impl Args {
    /// The job these options describe.
    ///
    /// # Errors
    /// Status 2 with a message for a bad option value.
    pub fn job(&self) -> Result<structure::Job> {
        let opt = Options {
            degrees: self.degrees,
            orthonormalize: self.orthonormalize,
        };
        let q = forms::parse_spec(&self.rotation, opt)
            .map_err(|e| Error::input(format!("--rotation: {e}")))?;
        let about = match self.about.as_deref() {
            None => structure::About::Origin,
            Some("centroid") => structure::About::Centroid,
            Some(p) => {
                structure::About::Point(forms::parse_vec3(p, "--about").map_err(Error::input)?)
            }
        };
        let translate = self
            .translate
            .as_deref()
            .map_or(Ok(Vec3::ZERO), |t| forms::parse_vec3(t, "--translate"))
            .map_err(Error::input)?;
        Ok(structure::Job {
            input: self.input.clone(),
            output: self.output.clone(),
            format: self.format,
            rotation: q,
            about,
            translate,
            inverse: self.inverse,
            device: self.device,
        })
    }

    /// Runs `rot transform`.
    ///
    /// # Errors
    /// Status 2 for bad options or input, 1 for I/O or device failures.
    pub fn run(&self) -> Result {
        let job = self.job()?;
        crate::output::summary(&structure::run(&job)?)
    }
}
