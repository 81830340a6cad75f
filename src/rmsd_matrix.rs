//! `rot rmsd-matrix`: the all-pairs RMSD matrix (after superposition) of
//! the models of one file, as text, CSV, JSON or a heat map.

use crate::device::{self, progress_bar};
use crate::error::{Error, Result};
use crate::output::Outputs;
use crate::structure::atoms::Selection;
use crate::structure::Format;
use crate::superpose::{json_array, load, Ensemble, WeightKind};
use std::fmt::Write as _;
use std::path::PathBuf;

/// The options of `rot rmsd-matrix`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  rot rmsd-matrix nmr.pdb                       # the matrix as a table
  rot rmsd-matrix traj.cif.gz --select backbone --csv rmsd.csv --png rmsd.png
  rot rmsd-matrix nmr.pdb --json

Every pair of models is superposed on the selected atoms common to all models
(paired by chain, residue number, insertion code and name) and the RMSD after
the fit, in Å, is reported. --json prints {\"models\": [k, ...], \"atoms\": n,
\"rmsd\": [[...], ...]}; --csv writes a header row of model numbers and one row
per model; --png draws a heat map with a colour bar. `-` writes standard
output (then the report goes to standard error); no two outputs may name
the same file, and none is written unless all succeed.
Exit status: 0 success, 1 I/O failure, 2 bad input or usage.")]
pub struct Args {
    /// The multi-model file (PDB or mmCIF, optionally .gz).
    input: PathBuf,
    /// The atoms to fit and score on.
    #[arg(long, value_enum, default_value = "ca", value_name = "SEL")]
    select: Selection,
    /// Weights of the fits.
    #[arg(long, value_enum, default_value = "none")]
    weights: WeightKind,
    /// Write the matrix as CSV here.
    #[arg(long, value_name = "OUT")]
    csv: Option<PathBuf>,
    /// Print the matrix as one JSON object.
    #[arg(long)]
    json: bool,
    /// Draw a heat map (PNG) here.
    #[arg(long, value_name = "OUT")]
    png: Option<PathBuf>,
    /// auto, cpu or gpu (auto: a hardware GPU where the job favours it,
    /// else the CPU).
    #[arg(long, default_value = "auto")]
    device: rotgpu::DeviceChoice,
    /// pdb or cif (default: from the file name).
    #[arg(long)]
    format: Option<Format>,
}

impl Args {
    /// Runs `rot rmsd-matrix`.
    ///
    /// # Errors
    /// Status 2 for bad options or input, 1 for I/O failures.
    pub fn run(&self) -> Result {
        let mut outputs = Outputs::new(&[&self.input]);
        let csv = self
            .csv
            .as_ref()
            .map(|p| outputs.open(p, None))
            .transpose()?;
        let png = self
            .png
            .as_ref()
            .map(|p| outputs.open(p, None))
            .transpose()?;
        let e = load(&self.input, self.format)?;
        let first = e.model(None)?;
        let ens = Ensemble::new(&e, first, self.select, self.weights)?;
        let f = ens.models.len();
        if f < 2 {
            eprintln!(
                "warning: {} has one model; the matrix is 1 × 1",
                self.input.display()
            );
        }
        let pairs = f * f.saturating_sub(1) / 2;
        let rotator = device::batch(self.device, self.weights == WeightKind::Mass)?;
        let on_gpu = rotator
            .as_ref()
            .and_then(|r| r.device_for(rotgpu::Workload::RmsdMatrix))
            .is_some();
        eprintln!(
            "{pairs} pairs of {f} models on {}",
            device::describe(
                rotator.as_ref().filter(|_| on_gpu),
                rotgpu::Workload::RmsdMatrix
            )
        );
        let m = match &rotator {
            Some(r) if on_gpu => r
                .rmsd_matrix(&ens.coords, ens.atoms)
                .map_err(|x| Error::io(format!("{}: {x}", self.input.display())))?,
            _ => {
                let long = pairs * ens.atoms >= 200_000_000;
                let bar = progress_bar(pairs as u64, long, "pairs");
                let m = rotgpu::superpose_cpu::rmsd_matrix_with_progress(
                    &ens.coords,
                    ens.atoms,
                    ens.weights.as_deref(),
                    |n| bar.inc(n as u64),
                )
                .map_err(|x| Error::input(format!("{}: {x}", self.input.display())))?;
                bar.finish_and_clear();
                m
            }
        };
        if let Some(slot) = csv {
            let mut s = String::from("model");
            for k in &ens.models {
                let _ = write!(s, ",{k}");
            }
            s.push('\n');
            for (i, k) in ens.models.iter().enumerate() {
                let _ = write!(s, "{k}");
                for v in m.row(i) {
                    let _ = write!(s, ",{v:.6}");
                }
                s.push('\n');
            }
            outputs.write(slot, s.as_bytes())?;
        }
        if let (Some(slot), Some(p)) = (png, &self.png) {
            let png = crate::heatmap::draw(&m, &ens.models)
                .map_err(|x| Error::io(format!("{}: {x}", p.display())))?;
            outputs.write(slot, &png)?;
        }
        let mut s = String::new();
        if self.json {
            let rows: Vec<String> = (0..f).map(|i| json_array(m.row(i))).collect();
            let numbers: Vec<String> = ens.models.iter().map(ToString::to_string).collect();
            let _ = writeln!(
                s,
                "{{\"models\": [{}], \"atoms\": {}, \"rmsd\": [{}]}}",
                numbers.join(", "),
                ens.atoms,
                rows.join(", ")
            );
        } else if self.csv.is_none() && self.png.is_none() {
            let _ = writeln!(
                s,
                "RMSD/Å after superposition on {} {} atoms, {f} models",
                ens.atoms,
                self.select.name()
            );
            let _ = write!(s, "{:>6}", "model");
            for k in &ens.models {
                let _ = write!(s, " {k:>7}");
            }
            s.push('\n');
            for (i, k) in ens.models.iter().enumerate() {
                let _ = write!(s, "{k:>6}");
                for v in m.row(i) {
                    let _ = write!(s, " {v:>7.3}");
                }
                s.push('\n');
            }
        } else {
            let _ = writeln!(
                s,
                "{f} models, {} {} atoms, largest RMSD {:.3} Å{}{}",
                ens.atoms,
                self.select.name(),
                m.max(),
                self.csv
                    .as_ref()
                    .map_or(String::new(), |p| format!("; wrote {}", p.display())),
                self.png
                    .as_ref()
                    .map_or(String::new(), |p| format!("; drew {}", p.display())),
            );
        }
        outputs.report(&s);
        outputs.commit()
    }
}
