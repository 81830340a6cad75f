//! `rot rmsd-matrix`: the all-pairs RMSD matrix (after superposition) of
//! the models of one file, as text, CSV, JSON or a heat map.

use crate::device::{self, progress_bar};
use crate::error::{Error, Result};
use crate::output::Outputs;
use crate::structure::atoms::Selection;
use crate::structure::Format;
use crate::superpose::{json_array, load, Ensemble, WeightKind};
use rotgpu::RmsdMatrix;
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
        // Parse: the outputs (refused before any work when they clash),
        // the ensemble.
        let mut outputs = Outputs::new(&[&self.input]);
        let csv = outputs.open_if(self.csv.as_ref(), None)?;
        let png = outputs.open_if(self.png.as_ref(), None)?;
        let e = load(&self.input, self.format)?;
        let first = e.model(None)?;
        let ens = Ensemble::new(&e, first, self.select, self.weights)?;
        if ens.models.len() < 2 {
            eprintln!(
                "warning: {} has one model; the matrix is 1 × 1",
                self.input.display()
            );
        }
        // Compute.
        let m = self.matrix(&ens)?;
        // Report and write.
        if let Some(slot) = csv {
            outputs.write(slot, csv_text(&m, &ens.models).as_bytes())?;
        }
        if let (Some(slot), Some(p)) = (png, &self.png) {
            let png = crate::heatmap::draw(&m, &ens.models)
                .map_err(|x| Error::io(format!("{}: {x}", p.display())))?;
            outputs.write(slot, &png)?;
        }
        outputs.report(&self.report(&m, &ens));
        outputs.commit()
    }

    /// The matrix on the chosen device (its line on stderr), with a
    /// progress bar for long CPU runs.
    fn matrix(&self, ens: &Ensemble) -> Result<RmsdMatrix> {
        let f = ens.models.len();
        let pairs = f * f.saturating_sub(1) / 2;
        let w = rotgpu::Workload::RmsdMatrix;
        let (rotator, on) = device::batch(self.device, self.weights == WeightKind::Mass, w)?;
        eprintln!("{pairs} pairs of {f} models on {on}");
        let long = pairs * ens.atoms >= 200_000_000;
        let bar = progress_bar(pairs as u64, long, "pairs");
        let inc = |n: usize| bar.inc(n as u64);
        let options = rotgpu::FitOptions::new()
            .with_weights(ens.weights.as_deref())
            .with_progress(&inc);
        let m = rotator
            .rmsd_matrix_with(&ens.coords, ens.atoms, &options)
            .map_err(|e| device::fit_error(&self.input, &e))?;
        bar.finish_and_clear();
        Ok(m)
    }

    /// The report: JSON, the table, or a summary when the matrix went to
    /// files.
    fn report(&self, m: &RmsdMatrix, ens: &Ensemble) -> String {
        let f = ens.models.len();
        if self.json {
            let rows: Vec<String> = (0..f).map(|i| json_array(m.row(i))).collect();
            let numbers: Vec<String> = ens.models.iter().map(ToString::to_string).collect();
            return format!(
                "{{\"models\": [{}], \"atoms\": {}, \"rmsd\": [{}]}}\n",
                numbers.join(", "),
                ens.atoms,
                rows.join(", ")
            );
        }
        if self.csv.is_some() || self.png.is_some() {
            let shown = |p: &Option<PathBuf>, verb: &str| {
                p.as_ref()
                    .map_or(String::new(), |p| format!("; {verb} {}", p.display()))
            };
            return format!(
                "{f} models, {} {} atoms, largest RMSD {:.3} Å{}{}\n",
                ens.atoms,
                self.select.name(),
                m.max(),
                shown(&self.csv, "wrote"),
                shown(&self.png, "drew"),
            );
        }
        let mut s = format!(
            "RMSD/Å after superposition on {} {} atoms, {f} models\n",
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
        s
    }
}

/// The matrix as CSV: a header row of model numbers, one row per model.
fn csv_text(m: &RmsdMatrix, models: &[i64]) -> String {
    let mut s = String::from("model");
    for k in models {
        let _ = write!(s, ",{k}");
    }
    s.push('\n');
    for (i, k) in models.iter().enumerate() {
        let _ = write!(s, "{k}");
        for v in m.row(i) {
            let _ = write!(s, ",{v:.6}");
        }
        s.push('\n');
    }
    s
}
