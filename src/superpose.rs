//! `rot superpose`: the least-squares fit of one structure onto another
//! (atoms paired by chain, residue number, insertion code and name), or of
//! every model of an ensemble onto one of them.

use crate::error::{Error, Result};
use crate::output::Outputs;
use crate::report::text::{self, RmsdRow};
use crate::report::{Report, Time};
use crate::structure::atoms::{self, Atom, Selection};
use crate::structure::hierarchy::Structure;
use crate::structure::{self, Format};
use crate::traj::{self, FrameArgs};
use rotcore::{RigidTransform, Trim, Vec3};
use serde::Serialize;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The options of `rot superpose`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  rot superpose model.pdb target.cif                  # Cα fit, RMSD and transform
  rot superpose a.pdb b.pdb --fit-on ca --score-on heavy --json
  rot superpose a.cif.gz b.cif.gz --trim 2 --cycles 5 -o a_on_b.cif.gz
  rot superpose --ensemble nmr.pdb --reference 1 -o aligned.pdb
  rot superpose --ensemble md.xtc --top md.gro -o fitted.xtc --json
  rot superpose --ensemble md.dcd --top md.pdb --reference-file xtal.cif --step 10

Trajectories (.xtc, .trr, .dcd, with --top TOP: a PDB, mmCIF or GRO file with the
same atoms in the same order): frames are numbered from 0; --start, --stop
and --step select them as Python's range (stop exclusive); --reference K is
a frame number (default 0). Each frame is fitted on --select and every atom
of it moved by that fit; -o writes .xtc, .trr or .dcd (box, time, step kept;
positions only: a TRR's velocities and forces are not carried),
multi-model .cif (frame k as pdbx_PDB_model_num k+1) or, from a PDB
topology, multi-model .pdb (frame k as MODEL k+1), a window of frames at a
time. --json prints {\"reference\": K, \"atoms\": n,
\"frames\": [{\"frame\": i, \"time\": t_ps, \"rmsd\": r}, ...]}. A truncated or
corrupt frame, a NaN or another atom count is status 2, and no output.

Atoms are paired by (chain, residue number, insertion code, atom name); the
first alternate location is used. The transform is active: x' = R x + t
takes MOVING onto FIXED. -o writes MOVING (or every model of the ensemble)
moved, every other byte kept; with --ensemble the anisotropic tensors and
the crystal frame are left as they are, since each model moves differently.
Exit status: 0 success, 1 I/O failure, 2 bad input or usage.")]
pub struct Args {
    /// The structure to move (PDB or mmCIF, optionally .gz).
    #[arg(required_unless_present = "ensemble", conflicts_with = "ensemble")]
    moving: Option<PathBuf>,
    /// The structure to fit onto.
    #[arg(required_unless_present = "ensemble")]
    fixed: Option<PathBuf>,
    /// Fit every model of this multi-model file (PDB, mmCIF), or every
    /// frame of this trajectory (.xtc, .trr, .dcd, with --top), onto --reference.
    #[arg(long, value_name = "FILE")]
    ensemble: Option<PathBuf>,
    /// What the ensemble is fitted onto: a model number of a multi-model
    /// file (default 1), a frame number of a trajectory (from 0, default 0).
    #[arg(long, requires = "ensemble", value_name = "K")]
    reference: Option<i64>,
    /// Fit a trajectory onto this structure (PDB, mmCIF or GRO) instead:
    /// its selected atoms paired with the topology's by chain, residue
    /// number, insertion code and name.
    #[arg(
        long,
        value_name = "REF",
        requires = "ensemble",
        conflicts_with = "reference"
    )]
    reference_file: Option<PathBuf>,
    /// Trajectory input: the topology and the frames.
    #[command(flatten)]
    frames: FrameArgs,
    /// Write the moved structure here (never an input).
    #[arg(short, long, value_name = "OUT")]
    output: Option<PathBuf>,
    /// The atoms to fit and score on.
    #[arg(long, value_enum, default_value = "ca", value_name = "SEL")]
    select: Selection,
    /// The atoms to fit on (default: --select).
    #[arg(long, value_enum, value_name = "SEL", conflicts_with = "ensemble")]
    fit_on: Option<Selection>,
    /// The atoms to score the RMSD on (default: the fit atoms).
    #[arg(long, value_enum, value_name = "SEL", conflicts_with = "ensemble")]
    score_on: Option<Selection>,
    /// Weights of the fit and the RMSD.
    #[arg(long, value_enum, default_value = "none")]
    weights: WeightKind,
    /// Drop pairs farther apart than CUTOFF × RMSD and refit (gemmi style).
    #[arg(long, value_name = "CUTOFF", conflicts_with = "ensemble")]
    trim: Option<f64>,
    /// Fit fewer than 3 pairs, collinear ones or a --trim that keeps fewer
    /// than 3 anyway (the rotation about the line, or all of it, is then
    /// arbitrary).
    #[arg(long)]
    allow_degenerate: bool,
    /// Trimming cycles (with --trim).
    #[arg(long, value_name = "N", requires = "trim")]
    cycles: Option<u32>,
    /// The model of MOVING to fit (default: the first).
    #[arg(long, value_name = "K", conflicts_with = "ensemble")]
    model_moving: Option<i64>,
    /// The model of FIXED to fit onto (default: the first).
    #[arg(long, value_name = "K", conflicts_with = "ensemble")]
    model_fixed: Option<i64>,
    /// One JSON object on standard output instead of text.
    #[arg(long)]
    json: bool,
    /// auto, cpu or gpu for --ensemble (auto: a hardware GPU where the job
    /// favours it, else the CPU).
    #[arg(long, default_value = "auto", requires = "ensemble")]
    device: rotgpu::DeviceChoice,
    /// pdb or cif: once for every input whose name does not tell its
    /// format (standard input, another extension), or once per input in
    /// order (MOVING then FIXED), e.g. `--format pdb --format cif`.
    #[arg(long, value_name = "FMT", action = clap::ArgAction::Append)]
    format: Vec<Format>,
}

/// The weights of a fit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum WeightKind {
    /// Every atom weighs 1.
    None,
    /// Atomic masses.
    Mass,
}

/// A structure file read for pairing.
pub struct Loaded {
    /// The file, read once.
    pub input: structure::Input,
    /// The path, for messages.
    pub path: PathBuf,
    /// Every atom record.
    pub atoms: Vec<Atom>,
    /// The format reader's result the atoms came from (for writing).
    parsed: Box<dyn structure::Parsed>,
}

/// The format given for input `k` of `n` by repeated `--format` values:
/// one value per input, or one for the inputs whose name does not tell.
///
/// # Errors
/// Status 2 for more values than inputs.
pub fn format_for(given: &[Format], k: usize, n: usize, path: &Path) -> Result<Option<Format>> {
    match given {
        [] => Ok(None),
        [f] if n > 1 => Ok(Format::from_path(path)
            .filter(|_| !structure::io::is_std(path))
            .or(Some(*f))),
        v if v.len() == n => Ok(Some(v[k])),
        [f] => Ok(Some(*f)),
        v => Err(Error::input(format!(
            "--format given {} times for {n} input{}: give it once, or once per input",
            v.len(),
            if n == 1 { "" } else { "s" }
        ))),
    }
}

/// Reads `path` (format from the name unless given).
///
/// # Errors
/// Status 1 for an unreadable file, 2 for a bad record or no atoms.
pub fn load(path: &Path, format: Option<Format>) -> Result<Loaded> {
    let input = structure::Input::load(path, format)?;
    if input.format == Format::Xyz {
        return Err(input.error(
            "XYZ files have no chain, residue or atom names to pair atoms by; use PDB or mmCIF",
        ));
    }
    let parsed = input.parse()?;
    let atoms = parsed.atoms().to_vec();
    if atoms.is_empty() {
        return Err(input.error("no atoms found (no ATOM/HETATM records or _atom_site loop)"));
    }
    Ok(Loaded {
        path: path.to_owned(),
        input,
        atoms,
        parsed,
    })
}

impl Loaded {
    /// A PDB topology's records before its first atom or model (written
    /// once at the top of a multi-model output).
    pub fn pdb_header(&self) -> String {
        let atoms = ["ATOM", "HETATM", "MODEL", "TER", "ANISOU", "END"];
        let lines = self.input.text.split_inclusive('\n');
        lines
            .take_while(|l| !atoms.iter().any(|r| l.starts_with(r)))
            .collect()
    }

    /// Frame `f` (number `k`, written as MODEL k + 1) as one model of this
    /// PDB topology: its first model's ATOM, HETATM and TER records with
    /// the frame's positions, through the topology's own edit path
    /// (ANISOU records are left out: each frame moves differently).
    ///
    /// # Errors
    /// Status 2 for a position that does not fit its field.
    pub fn pdb_model(&self, f: &rottraj::Frame, k: usize) -> Result<String> {
        let mut new = self.parsed.positions().to_vec();
        for (p, q) in new.iter_mut().zip(&f.positions) {
            *p = q.map(f64::from);
        }
        let i = rotcore::Matrix3::IDENTITY;
        let text = self
            .input
            .rewrite(self.parsed.as_ref(), &new, &i, Vec3::ZERO)?;
        let mut s = format!("MODEL     {:>4}\n", k + 1);
        let mut seen = false;
        for l in text.split_inclusive('\n') {
            if ["ATOM", "HETATM", "TER"].iter().any(|r| l.starts_with(r)) {
                s.push_str(l);
                seen = true;
            } else if seen && (l.starts_with("ENDMDL") || l.starts_with("MODEL")) {
                break; // the first model only
            }
        }
        s.push_str("ENDMDL\n");
        Ok(s)
    }

    /// The first model alone, its atoms numbered 0, 1, … in file order
    /// (the order of a trajectory frame's positions).
    pub fn first_model(mut self) -> Self {
        let first = Structure::new(&self.atoms)
            .models()
            .next()
            .map_or(0, |m| m.atoms().len());
        self.atoms.truncate(first);
        for (j, a) in self.atoms.iter_mut().enumerate() {
            a.index = j;
        }
        self
    }

    /// `model`, or the first model when `None`; an error lists the models there are.
    ///
    /// # Errors
    /// Status 2 when the file has no such model.
    pub fn model(&self, model: Option<i64>) -> Result<i64> {
        let models = atoms::models(&self.atoms);
        match model {
            None => Ok(models[0]),
            Some(k) if models.contains(&k) => Ok(k),
            Some(k) => Err(Error::input(format!(
                "{}: no model {k}; the file has model{} {}",
                self.path.display(),
                if models.len() == 1 { "" } else { "s" },
                list(&models)
            ))),
        }
    }
}

fn list(models: &[i64]) -> String {
    if models.len() <= 12 {
        models
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join(", ")
    } else {
        format!(
            "{}..{} ({} in all)",
            models[0],
            models[models.len() - 1],
            models.len()
        )
    }
}

/// The weight of an atom.
///
/// # Errors
/// Status 2 for an element with no mass in the table.
pub fn weight_of(a: &Atom, kind: WeightKind, path: &Path) -> Result<f64> {
    match kind {
        WeightKind::None => Ok(1.0),
        WeightKind::Mass => atoms::mass(&a.element).ok_or_else(|| {
            Error::input(format!(
                "{}: line {}: no mass for element {:?} of atom {}; use --weights none",
                path.display(),
                a.line,
                a.element,
                a.name
            ))
        }),
    }
}

/// Paired atoms of two models under one selection: (moving, fixed) refs.
struct Pairs<'a> {
    moving: Vec<&'a Atom>,
    fixed: Vec<&'a Atom>,
}

/// One side of a pairing, for its messages: the file, the model, how
/// many atoms the selection found there and which of them have no partner.
struct Side<'a> {
    path: &'a Path,
    model: i64,
    selected: usize,
    unpaired: Vec<String>,
}

impl Side<'_> {
    /// Up to five of the unpaired atoms, and how many there are in all.
    fn sample(&self) -> String {
        let v = &self.unpaired;
        let mut s = v.iter().take(5).cloned().collect::<Vec<_>>().join(", ");
        if v.len() > 5 {
            let _ = write!(s, ", ... ({} in all)", v.len());
        }
        s
    }

    /// "FILE model K has N (a, b, ...)" for the no-pairs error.
    fn has(&self) -> String {
        let which = if self.selected == 0 {
            "none".to_owned()
        } else {
            self.sample()
        };
        let (p, k, n) = (self.path.display(), self.model, self.selected);
        format!("{p} model {k} has {n} ({which})")
    }
}

/// Pairs the selected atoms of two models by key, in MOVING's order.
fn pair<'a>(
    m: &'a Loaded,
    mm: i64,
    f: &'a Loaded,
    fm: i64,
    sel: Selection,
    role: &str,
) -> Result<Pairs<'a>> {
    let in_file = |l: &Loaded, e: String| Error::input(format!("{}: {e}", l.path.display()));
    let (ml, _) = atoms::index_model(&m.atoms, mm, sel).map_err(|e| in_file(m, e))?;
    let (fl, fmap) = atoms::index_model(&f.atoms, fm, sel).map_err(|e| in_file(f, e))?;
    let mut out = Pairs {
        moving: Vec::new(),
        fixed: Vec::new(),
    };
    let mut missing = Vec::new();
    let mut found = vec![false; fl.len()];
    for a in &ml {
        if let Some(&j) = fmap.get(&a.key()) {
            out.moving.push(a);
            out.fixed.push(fl[j]);
            found[j] = true;
        } else {
            missing.push(atoms::describe(&a.key()));
        }
    }
    let extra = fl.iter().zip(&found).filter(|(_, f)| !**f);
    let sides = [
        Side {
            path: &m.path,
            model: mm,
            selected: ml.len(),
            unpaired: missing,
        },
        Side {
            path: &f.path,
            model: fm,
            selected: fl.len(),
            unpaired: extra.map(|(a, _)| atoms::describe(&a.key())).collect(),
        },
    ];
    if out.moving.is_empty() {
        return Err(Error::input(format!(
            "no {role} atoms ({}) pair up: {}, {}; \
             atoms are paired by chain, residue number, insertion code and name",
            sel.name(),
            sides[0].has(),
            sides[1].has(),
        )));
    }
    warn_residue_names(&out, role);
    warn_unpaired(out.moving.len(), &sides, role);
    Ok(out)
}

/// Warns when some selected atoms of either side have no partner.
fn warn_unpaired(paired: usize, [m, f]: &[Side<'_>; 2], role: &str) {
    if m.unpaired.is_empty() && f.unpaired.is_empty() {
        return;
    }
    eprintln!(
        "warning: {paired} {role} atoms paired; {} of {} have no partner ({}), {} of {} have none ({})",
        m.unpaired.len(),
        m.path.display(),
        m.sample(),
        f.unpaired.len(),
        f.path.display(),
        f.sample()
    );
}

/// Refuses a fit set that does not determine a rotation: fewer than 3
/// points, or points on one line (rotcore's [`rotcore::determined`]).
fn determined(p: &[[f64; 3]], sel: Selection, path: &Path) -> Result<()> {
    let why = match rotcore::determined(p, None) {
        Ok(()) => return Ok(()),
        Err(rotcore::SuperposeError::Undetermined {
            count: n,
            collinear: true,
        }) => format!(
            "the {n} paired {} atoms of {} are (nearly) collinear",
            sel.name(),
            path.display()
        ),
        Err(_) => {
            let n = p.len();
            format!(
                "only {n} paired {} atom{}",
                sel.name(),
                if n == 1 { "" } else { "s" }
            )
        }
    };
    Err(Error::input(format!(
        "cannot fit: {why}; a rigid fit needs at least 3 atoms not on one line, else the \
         rotation is arbitrary (--allow-degenerate fits anyway)"
    )))
}

/// Warns about paired atoms whose residue names differ (VAL against ILE
/// `CG1`): the pairing by chain, number and name matched different
/// residues.
fn warn_residue_names(p: &Pairs<'_>, role: &str) {
    let odd: Vec<String> = p
        .moving
        .iter()
        .zip(&p.fixed)
        .filter(|(a, b)| a.resname != b.resname)
        .map(|(a, b)| {
            format!(
                "{} {} vs {}",
                atoms::describe(&a.key()),
                a.resname,
                b.resname
            )
        })
        .collect();
    if !odd.is_empty() {
        let more = if odd.len() > 5 { ", ..." } else { "" };
        eprintln!(
            "warning: {} paired atoms have different residue names ({role} atoms; {}{more})",
            odd.len(),
            odd[..odd.len().min(5)].join(", ")
        );
    }
}

/// The result of a pair fit, for the report.
struct PairFit {
    rmsd: f64,
    atoms: usize,
    kept: usize,
    fitted: usize,
    fit_sel: Selection,
    score_sel: Selection,
    fit: rotcore::Superposition<f64>,
}

/// The report of a pair fit: its JSON (fixed keys) and, skipped there,
/// what the text adds.
#[derive(Serialize)]
struct PairReport<'a> {
    rmsd: f64,
    atoms: usize,
    rotation: RotationJson,
    translation: [f64; 3],
    kept: usize,
    #[serde(skip)]
    words: PairWords<'a>,
}

/// What the text report of a pair fit says beyond the JSON.
struct PairWords<'a> {
    /// The atoms scored and fitted on, in words.
    how: String,
    /// det M < 0: a mirror image would fit better.
    mirror: bool,
    transform: RigidTransform<f64>,
    moving: &'a Path,
    fixed: &'a Path,
    output: Option<&'a Path>,
}

/// A rotation as its quaternion (λ, μ, ν, ρ) and its matrix in rows.
#[derive(Serialize)]
struct RotationJson {
    quat: [f64; 4],
    matrix: [[f64; 3]; 3],
}

impl PairFit {
    /// The report of this fit of `moving` onto `fixed`.
    fn report<'a>(&self, a: &'a Args, moving: &'a Path, fixed: &'a Path) -> PairReport<'a> {
        let t = self.fit.transform;
        let (fit, score) = (self.fit_sel.name(), self.score_sel.name());
        let how = if a.trim.is_some() {
            format!(
                "{} {fit} atoms kept of {} after trimming",
                self.kept, self.fitted
            )
        } else if self.score_sel == self.fit_sel {
            format!("{fit} atoms, fitted on the same")
        } else {
            format!("{score} atoms, fitted on {} {fit} atoms", self.fitted)
        };
        PairReport {
            rmsd: self.rmsd,
            atoms: self.atoms,
            rotation: RotationJson {
                quat: t.rotation.to_array(),
                matrix: t.rotation.to_matrix().m,
            },
            translation: t.translation.to_array(),
            kept: self.kept,
            words: PairWords {
                how,
                mirror: self.fit.det_sign < 0,
                transform: t,
                moving,
                fixed,
                output: a.output.as_deref(),
            },
        }
    }
}

impl Report for PairReport<'_> {
    fn text(&self, s: &mut String) {
        let w = &self.words;
        let _ = writeln!(
            s,
            "RMSD {:.4} Å over {} atoms ({})",
            self.rmsd, self.atoms, w.how
        );
        if w.mirror {
            s.push_str(
                "note: det M < 0: a mirror image would fit better than any proper rotation\n",
            );
        }
        let _ = writeln!(
            s,
            "transform x' = R x + t, taking {} onto {}:",
            w.moving.display(),
            w.fixed.display()
        );
        text::rigid(s, &w.transform);
        if let Some(out) = w.output {
            text::wrote(s, out, &format!("moved onto {}", w.fixed.display()));
        }
    }
}

/// The coordinates of paired atoms.
fn xyz(v: &[&Atom]) -> Vec<[f64; 3]> {
    v.iter().map(|a| a.xyz).collect()
}

/// MOVING's text moved by `t` (on the CPU, in f64), every other byte kept.
fn moved_text(m: &Loaded, t: &RigidTransform<f64>, out: &Path) -> Result<String> {
    let job = structure::Job {
        input: m.path.clone(),
        output: out.to_owned(),
        format: Some(m.input.format),
        rotation: t.rotation,
        about: structure::About::Origin,
        translate: t.translation,
        inverse: false,
        device: rotgpu::DeviceChoice::Cpu,
    };
    structure::transform(&m.input, &job).map(|(text, _)| text)
}

impl Args {
    /// Runs `rot superpose`.
    ///
    /// # Errors
    /// Status 2 for bad options or input, 1 for I/O failures.
    pub fn run(&self) -> Result {
        if self.ensemble.is_none() && (self.frames.top.is_some() || self.frames.any_range()) {
            return Err(Error::input(
                "--top, --start, --stop and --step are for --ensemble TRAJ",
            ));
        }
        match &self.ensemble {
            Some(path) => {
                if self.weights != WeightKind::Mass {
                    crate::device::probe_early(self.device); // overlaps the reading
                }
                self.run_ensemble(path)
            }
            None => self.run_pair(),
        }
    }

    fn run_pair(&self) -> Result {
        let (Some(mp), Some(fp)) = (&self.moving, &self.fixed) else {
            return Err(Error::input("give MOVING and FIXED, or --ensemble FILE"));
        };
        let mut outputs = Outputs::new(&[mp, fp]);
        let slot = outputs.open_if(self.output.as_ref(), Some(mp))?;
        let m = load(mp, format_for(&self.format, 0, 2, mp)?)?;
        let f = if structure::io::is_std(fp) && structure::io::is_std(mp) {
            return Err(Error::input(
                "MOVING and FIXED are both standard input, which is read once",
            ));
        } else {
            load(fp, format_for(&self.format, 1, 2, fp)?)?
        };
        let fit = self.fit_pair(&m, &f)?;
        if let (Some(out), Some(slot)) = (&self.output, slot) {
            let text = moved_text(&m, &fit.fit.transform, out)?;
            outputs.write(slot, text.as_bytes())?;
        }
        outputs.report(&fit.report(self, mp, fp), self.json)?;
        outputs.commit()
    }

    /// The weights of the atoms of `atoms` (None when unweighted).
    fn weights_of(&self, atoms: &[&Atom], path: &Path) -> Result<Option<Vec<f64>>> {
        if self.weights == WeightKind::None {
            return Ok(None);
        }
        let w = atoms.iter().map(|a| weight_of(a, self.weights, path));
        w.collect::<Result<_>>().map(Some)
    }

    /// Pairs, checks, fits (trimmed when asked) and scores MOVING onto
    /// FIXED; prints nothing but warnings.
    fn fit_pair(&self, m: &Loaded, f: &Loaded) -> Result<PairFit> {
        let (mm, fm) = (m.model(self.model_moving)?, f.model(self.model_fixed)?);
        let fit_sel = self.fit_on.unwrap_or(self.select);
        let score_sel = self.score_on.unwrap_or(fit_sel);
        let fit_pairs = pair(m, mm, f, fm, fit_sel, "fit")?;
        let (fx, fy) = (xyz(&fit_pairs.moving), xyz(&fit_pairs.fixed));
        let w = self.weights_of(&fit_pairs.moving, &m.path)?;
        if !self.allow_degenerate {
            determined(&fx, fit_sel, &m.path).and(determined(&fy, fit_sel, &f.path))?;
        }
        let fit = self.fit_set(&fx, &fy, w.as_deref())?;
        let kept = if self.trim.is_some() {
            fit.count
        } else {
            fx.len()
        };
        let (rmsd, atoms) = if self.trim.is_some() || score_sel == fit_sel {
            (fit.rmsd, fit.count)
        } else {
            let sp = pair(m, mm, f, fm, score_sel, "score")?;
            let (sx, sy) = (xyz(&sp.moving), xyz(&sp.fixed));
            let sw = self.weights_of(&sp.moving, &m.path)?;
            let r = rotcore::rmsd_with(&fit.transform, &sx, &sy, sw.as_deref())
                .map_err(|e| Error::input(format!("cannot score: {e}")))?;
            (r, sx.len())
        };
        Ok(PairFit {
            rmsd,
            atoms,
            kept,
            fitted: fx.len(),
            fit_sel,
            score_sel,
            fit,
        })
    }

    /// The fit of the paired points, trimmed when `--trim` is given.
    fn fit_set(
        &self,
        fx: &[[f64; 3]],
        fy: &[[f64; 3]],
        weights: Option<&[f64]>,
    ) -> Result<rotcore::Superposition<f64>> {
        let bad = |e: rotcore::SuperposeError| Error::input(format!("cannot fit: {e}"));
        let Some(cutoff) = self.trim else {
            return rotcore::superpose(fx, fy, weights).map_err(bad);
        };
        let trim = Trim {
            cutoff,
            cycles: self.cycles.unwrap_or(5),
        };
        let mut mask = vec![true; fx.len()];
        let fit = match rotcore::superpose_trimmed(fx, fy, weights, trim, &mut mask) {
            Err(rotcore::SuperposeError::TrimmedAway { kept, .. }) => {
                let of_weight = if kept > 0 {
                    ", none of non-zero weight"
                } else {
                    ""
                };
                return Err(Error::input(format!(
                    "cannot fit: --trim {cutoff} keeps {kept} of {} pairs{of_weight}; \
                     raise the cutoff",
                    fx.len()
                )));
            }
            fit => fit.map_err(bad)?,
        };
        if fit.count < 3 && !self.allow_degenerate {
            return Err(Error::input(format!(
                "cannot fit: --trim {cutoff} keeps {} of {} pairs; a rigid fit needs at \
                 least 3 (raise the cutoff, or --allow-degenerate)",
                fit.count,
                fx.len()
            )));
        }
        Ok(fit)
    }

    fn run_ensemble(&self, path: &Path) -> Result {
        if traj::is_trajectory(path, &self.frames) {
            return self.run_trajectory(path);
        }
        if self.frames.any_range() || self.reference_file.is_some() {
            return Err(Error::input(format!(
                "{}: --start, --stop, --step and --reference-file are for trajectories \
                 (.xtc, .trr, .dcd, with --top)",
                path.display()
            )));
        }
        // Parse: the output (refused before any work), the file, the fit set.
        let mut outputs = Outputs::new(&[path]);
        let slot = outputs.open_if(self.output.as_ref(), Some(path))?;
        let e = load(path, format_for(&self.format, 0, 1, path)?)?;
        if let Some(out) = &self.output {
            e.input.format.check_output(out)?;
        }
        let reference = e.model(Some(self.reference.unwrap_or(1)))?;
        let ens = Ensemble::new(&e, reference, self.select, self.weights)?;
        if !self.allow_degenerate {
            ens.determined(self.select, path)?;
        }
        // Compute: every model's fit on the device, said on standard error.
        let w = rotgpu::Workload::Align;
        let (rotator, on) = crate::device::batch(self.device, self.weights == WeightKind::Mass, w)?;
        eprintln!("{} models fitted on {on}", ens.models.len());
        let fits = ens.fit(&rotator, path)?;
        // Write, report, commit.
        if let Some(slot) = slot {
            let text = write_models(&e, &ens.models, &fits)?;
            outputs.write(slot, text.as_bytes())?;
        }
        outputs.report(&self.ensemble_report(&ens, &fits, reference), self.json)?;
        outputs.commit()
    }

    /// The report of an ensemble fit.
    fn ensemble_report<'a>(
        &'a self,
        ens: &Ensemble,
        fits: &[rotgpu::FrameFit],
        reference: i64,
    ) -> EnsembleReport<'a> {
        let models = ens.models.iter().zip(fits).map(|(&model, f)| ModelJson {
            model,
            rmsd: f.rmsd,
            atoms: ens.atoms,
        });
        EnsembleReport {
            reference,
            models: models.collect(),
            atoms: ens.atoms,
            aligned: Aligned {
                select: self.select,
                output: self.output.as_deref(),
            },
        }
    }
}

/// The selected atoms common to every model of an ensemble, as F × N f32
/// coordinates relative to the reference's centroid (so that f32 keeps
/// its digits far from the origin).
pub struct Ensemble {
    /// The model numbers, in file order.
    pub models: Vec<i64>,
    /// Atoms per model.
    pub atoms: usize,
    /// F × N coordinates minus `origin`.
    pub coords: Vec<[f32; 3]>,
    /// The shift taken off every coordinate.
    pub origin: [f64; 3],
    /// The reference model's index in `models`.
    pub reference: usize,
    /// Per-atom weights (None: unweighted).
    pub weights: Option<Vec<f32>>,
}

impl Ensemble {
    /// Pairs every model with `reference` under `sel`.
    ///
    /// # Errors
    /// Status 2 for duplicates, no common atoms, or an element without a mass.
    pub fn new(e: &Loaded, reference: i64, sel: Selection, kind: WeightKind) -> Result<Self> {
        let file = e.path.display();
        let models = atoms::models(&e.atoms);
        let in_file = |x: String| Error::input(format!("{file}: {x}"));
        let (rl, _) = atoms::index_model(&e.atoms, reference, sel).map_err(in_file)?;
        let maps: Vec<_> = models
            .iter()
            .map(|&k| atoms::index_model(&e.atoms, k, sel).map_err(in_file))
            .collect::<Result<_>>()?;
        let common = common_atoms(e, &rl, &maps, reference, sel)?;
        let origin = centroid(&common);
        let mut coords = Vec::with_capacity(models.len() * common.len());
        for (list, map) in &maps {
            for a in &common {
                let b = list[map[&a.key()]];
                #[allow(clippy::cast_possible_truncation)]
                coords.push(std::array::from_fn(|i| (b.xyz[i] - origin[i]) as f32));
            }
        }
        let weights = match kind {
            WeightKind::None => None,
            #[allow(clippy::cast_possible_truncation)]
            WeightKind::Mass => Some(
                common
                    .iter()
                    .map(|a| weight_of(a, kind, &e.path).map(|w| w as f32))
                    .collect::<Result<Vec<f32>>>()?,
            ),
        };
        Ok(Self {
            reference: models.iter().position(|k| *k == reference).unwrap_or(0),
            models,
            atoms: common.len(),
            coords,
            origin,
            weights,
        })
    }

    /// Refuses a reference whose fit set does not determine a rotation
    /// (it decides every model's rotation).
    fn determined(&self, sel: Selection, path: &Path) -> Result {
        let n = self.atoms;
        let r = &self.coords[self.reference * n..(self.reference + 1) * n];
        let p: Vec<[f64; 3]> = r.iter().map(|p| p.map(f64::from)).collect();
        determined(&p, sel, path)
    }

    /// Fits every model onto the reference through `rotator` (with a
    /// progress bar for long ensembles); transforms in file coordinates.
    ///
    /// # Errors
    /// Status 2 for a failed fit, 1 for a device failure.
    pub fn fit(&self, rotator: &rotgpu::Rotator, file: &Path) -> Result<Vec<rotgpu::FrameFit>> {
        let n = self.atoms;
        let reference = &self.coords[self.reference * n..(self.reference + 1) * n];
        let bar = crate::device::progress_bar(
            self.models.len() as u64,
            self.models.len() * n >= 5_000_000,
            "models",
        );
        let inc = |k: usize| bar.inc(k as u64);
        let options = rotgpu::FitOptions::new()
            .with_weights(self.weights.as_deref())
            .with_progress(&inc);
        let mut fits = rotator
            .fit_trajectory_with(&self.coords, n, reference, &options)
            .map_err(|e| crate::device::fit_error(file, &e))?;
        bar.finish_and_clear();
        // Undo the shift: R (x − o) + t' ≈ y − o  ⇒  R x + (t' + o − R o) ≈ y.
        let o = Vec3::from_array(self.origin);
        for f in &mut fits {
            let t = f.transform;
            f.transform = RigidTransform::new(t.rotation, t.translation + o - t.rotation.rotate(o));
        }
        Ok(fits)
    }
}

/// The atoms of the reference's list `rl` that every model has (a
/// warning names some that are missing somewhere).
fn common_atoms<'a>(
    e: &Loaded,
    rl: &[&'a Atom],
    maps: &[(Vec<&Atom>, HashMap<atoms::Key, usize>)],
    reference: i64,
    sel: Selection,
) -> Result<Vec<&'a Atom>> {
    let file = e.path.display();
    let common: Vec<&Atom> = rl
        .iter()
        .copied()
        .filter(|a| {
            let key = a.key();
            maps.iter().all(|(_, m)| m.contains_key(&key))
        })
        .collect();
    if common.is_empty() {
        return Err(Error::input(format!(
            "{file}: no {} atoms of model {reference} are present in every model \
             (model {reference} has {}); atoms are paired by chain, residue number, \
             insertion code and name",
            sel.name(),
            rl.len()
        )));
    }
    if common.len() < rl.len() {
        let gone: Vec<String> = rl
            .iter()
            .filter(|a| !common.iter().any(|c| std::ptr::eq(*c, **a)))
            .take(5)
            .map(|a| atoms::describe(&a.key()))
            .collect();
        eprintln!(
            "warning: {} of the {} {} atoms of model {reference} are missing from some models \
             (e.g. {}); fitting on the {} common to all",
            rl.len() - common.len(),
            rl.len(),
            sel.name(),
            gone.join(", "),
            common.len()
        );
    }
    Ok(common)
}

/// The centroid of the atoms (each coordinate divided by the count as it
/// is summed).
fn centroid(atoms: &[&Atom]) -> [f64; 3] {
    #[allow(clippy::cast_precision_loss)]
    let n = atoms.len() as f64;
    atoms.iter().fold([0.0; 3], |s, a| {
        [
            s[0] + a.xyz[0] / n,
            s[1] + a.xyz[1] / n,
            s[2] + a.xyz[2] / n,
        ]
    })
}

/// The text of `e` with every model moved by its own fit, every other
/// byte kept.
fn write_models(e: &Loaded, models: &[i64], fits: &[rotgpu::FrameFit]) -> Result<String> {
    // The atoms and the edits come from one reading of the file.
    let parsed = &e.parsed;
    let positions = parsed.positions();
    let by_model: std::collections::HashMap<i64, RigidTransform<f64>> = models
        .iter()
        .copied()
        .zip(fits.iter().map(|f| f.transform))
        .collect();
    let mut new = positions.to_vec();
    for a in &e.atoms {
        let t = by_model[&a.model];
        new[a.index] = t.transform_point(Vec3::from_array(a.xyz)).to_array();
    }
    e.input.rewrite(
        parsed.as_ref(),
        &new,
        &rotcore::Matrix3::IDENTITY,
        Vec3::ZERO,
    )
}

/// The fit set of a trajectory: the frame atoms fitted on, the reference's
/// coordinates of them, their weights and the reference as the report
/// names it.
struct TrajFit {
    idx: Vec<usize>,
    reference: Vec<[f32; 3]>,
    weights: Option<Vec<f32>>,
    /// The reference as the JSON report names it.
    reference_json: ReferenceJson,
    /// The reference in words.
    text: String,
}

/// What a trajectory was fitted onto, as the JSON report names it.
#[derive(Serialize)]
#[serde(untagged)]
enum ReferenceJson {
    /// A frame number of the trajectory.
    Frame(usize),
    /// The path of `--reference-file`.
    File(String),
}

/// One fitted frame: its number in the file, time (ps) and RMSD (Å); a
/// row of the JSON report.
#[derive(Serialize)]
struct FrameRow {
    frame: usize,
    time: Time,
    rmsd: f64,
}

/// The report of a trajectory fit: its JSON (fixed keys) and, skipped
/// there, what the text adds.
#[derive(Serialize)]
struct TrajectoryReport<'a> {
    reference: &'a ReferenceJson,
    atoms: usize,
    frames: &'a [FrameRow],
    /// The reference in words.
    #[serde(skip)]
    onto: &'a str,
    #[serde(skip)]
    aligned: Aligned<'a>,
}

/// What the text of a report of many fits adds to its JSON: the atoms
/// fitted on and the aligned output.
struct Aligned<'a> {
    select: Selection,
    output: Option<&'a Path>,
}

impl Report for TrajectoryReport<'_> {
    fn text(&self, s: &mut String) {
        let rows = self.frames.iter().map(|r| RmsdRow {
            number: i64::try_from(r.frame).unwrap_or(i64::MAX),
            time: Some(r.time.0),
            rmsd: r.rmsd,
        });
        text::Fits {
            word: "frame",
            onto: self.onto,
            atoms: self.atoms,
            select: self.aligned.select.name(),
            rows: &rows.collect::<Vec<_>>(),
            output: self.aligned.output,
        }
        .write(s);
    }
}

/// The report of an ensemble fit: its JSON (fixed keys) and, skipped
/// there, what the text adds.
#[derive(Serialize)]
struct EnsembleReport<'a> {
    reference: i64,
    models: Vec<ModelJson>,
    #[serde(skip)]
    atoms: usize,
    #[serde(skip)]
    aligned: Aligned<'a>,
}

impl Report for EnsembleReport<'_> {
    fn text(&self, s: &mut String) {
        let rows = self.models.iter().map(|m| RmsdRow {
            number: m.model,
            time: None,
            rmsd: m.rmsd,
        });
        text::Fits {
            word: "model",
            onto: &format!("model {}", self.reference),
            atoms: self.atoms,
            select: self.aligned.select.name(),
            rows: &rows.collect::<Vec<_>>(),
            output: self.aligned.output,
        }
        .write(s);
    }
}

/// One model of an ensemble fit.
#[derive(Serialize)]
struct ModelJson {
    model: i64,
    rmsd: f64,
    atoms: usize,
}

impl Args {
    /// `--ensemble TRAJ --top TOP`: every selected frame fitted on SEL
    /// onto the reference and every atom of it moved by that fit, a
    /// window of frames at a time (read → fit → move → write), so memory
    /// does not grow with the number of frames.
    fn run_trajectory(&self, path: &Path) -> Result {
        // Parse: the outputs (refused before any work), the topology, the
        // trajectory (atom counts checked), the frames, the fit set.
        let top_path = self.frames.top.as_deref().ok_or_else(|| {
            Error::input(format!(
                "{}: a trajectory needs --top TOP (PDB, mmCIF or GRO)",
                path.display()
            ))
        })?;
        let mut inputs = vec![path, top_path];
        inputs.extend(self.reference_file.as_deref());
        let mut outputs = Outputs::new(&inputs);
        let top = traj::topology(top_path)?;
        let out_format = self.output.as_deref();
        let out_format = out_format.map(|p| traj::out_format(p, top.input.format));
        let out_format = out_format.transpose()?;
        let slot = outputs.open_if(self.output.as_ref(), Some(path))?;
        let mut reader = traj::open(path, &top)?;
        let range = self.frames.range()?;
        let total = traj::frames_selected(path, &mut reader, range)?;
        let fit = self.trajectory_fit_set(path, &top)?;
        if self.output.is_none() {
            // Fit only: each frame decoded up to the last atom fitted on.
            reader.set_needed(fit.idx.iter().max().map(|&last| last + 1));
        }
        // The device, said on standard error.
        let w = rotgpu::Workload::Align;
        let (rotator, on) = crate::device::batch(self.device, fit.weights.is_some(), w)?;
        // The output: XTC, DCD, TRR, PDB or mmCIF into the temporary beside OUT
        // (refused, as a FIFO is, before the device line and any work).
        let models = out_format.and_then(|f| traj::Models::new(f, &top));
        let sink = match (slot, out_format) {
            (Some(slot), Some(f)) => {
                Some(self.trajectory_sink(&mut outputs, slot, f, models.as_ref())?)
            }
            _ => None,
        };
        eprintln!("{total} frames of {} fitted on {on}", path.display());
        // Stream the frames through the fit.
        let long = total * top.atoms.len() >= 1_000_000;
        let bar = crate::device::progress_bar(total as u64, long, "frames");
        let mut rows = Vec::with_capacity(total);
        let mut each = |w: &mut traj::Window| {
            self.fit_window(w, &fit, &rotator, path, &mut rows)?;
            if let Some(m) = &models {
                m.fill(w)?;
            }
            bar.inc(w.frames.len() as u64);
            Ok(())
        };
        let sink = traj::stream(&mut reader, range, &mut each, sink)?;
        bar.finish_and_clear();
        if let Some(s) = sink {
            s.finish()?;
        }
        // Report, then commit the output.
        outputs.report(&self.trajectory_report(&fit, &rows), self.json)?;
        outputs.commit()
    }

    /// The writer of `-o` into `slot`'s temporary (a PDB or mmCIF output
    /// starts with its `models`' header).
    fn trajectory_sink<'a>(
        &self,
        outputs: &'a mut Outputs,
        slot: crate::output::Slot,
        f: traj::OutFormat,
        models: Option<&traj::Models<'_>>,
    ) -> Result<traj::Sink<'a>> {
        let p = self.output.as_deref().unwrap_or(Path::new("-"));
        let file = outputs.seekable(slot).ok_or_else(|| {
            Error::input(format!(
                "{}: trajectories are written to files",
                p.display()
            ))
        })?;
        let mut sink = traj::Sink::new(f, file, p);
        if let Some(m) = models {
            sink.put(&m.header())?;
        }
        Ok(sink)
    }

    /// The frame atoms fitted on and the reference: frame --reference of
    /// the trajectory, or the paired atoms of --reference-file.
    fn trajectory_fit_set(&self, path: &Path, top: &Loaded) -> Result<TrajFit> {
        let (idx, reference, reference_json, text) = if let Some(rp) = &self.reference_file {
            let r = load(rp, None)?;
            let p = pair(
                top,
                top.model(None)?,
                &r,
                r.model(None)?,
                self.select,
                "fit",
            )?;
            let idx: Vec<usize> = p.moving.iter().map(|a| a.index).collect();
            #[allow(clippy::cast_possible_truncation)]
            let reference = p.fixed.iter().map(|a| a.xyz.map(|x| x as f32)).collect();
            let name = rp.display().to_string();
            (idx, reference, ReferenceJson::File(name.clone()), name)
        } else {
            let k = self.reference.unwrap_or(0);
            let k = usize::try_from(k).map_err(|_| {
                Error::input(format!("--reference {k}: frames are numbered from 0"))
            })?;
            let idx = traj::selected(top, self.select)?;
            let mut reference = Vec::with_capacity(idx.len());
            traj::gather(&traj::frame_at(path, k)?, &idx, &mut reference);
            (
                idx,
                reference,
                ReferenceJson::Frame(k),
                format!("frame {k}"),
            )
        };
        if !self.allow_degenerate {
            let p: Vec<[f64; 3]> = reference.iter().map(|p| p.map(f64::from)).collect();
            determined(&p, self.select, path)?;
        }
        let atoms: Vec<&Atom> = idx.iter().map(|&i| &top.atoms[i]).collect();
        #[allow(clippy::cast_possible_truncation)]
        let weights = self
            .weights_of(&atoms, &top.path)?
            .map(|w| w.iter().map(|x| *x as f32).collect());
        Ok(TrajFit {
            idx,
            reference,
            weights,
            reference_json,
            text,
        })
    }

    /// Fits the frames of one window on the fit set and (with -o) moves
    /// every atom of each by its fit; one row a frame.
    fn fit_window(
        &self,
        w: &mut traj::Window,
        fit: &TrajFit,
        rotator: &rotgpu::Rotator,
        path: &Path,
        rows: &mut Vec<FrameRow>,
    ) -> Result {
        let n = fit.idx.len();
        let mut sel = Vec::with_capacity(w.frames.len() * n);
        for f in &w.frames {
            traj::gather(f, &fit.idx, &mut sel);
        }
        let options = rotgpu::FitOptions::new().with_weights(fit.weights.as_deref());
        let bad = |e: rotgpu::GpuError| crate::device::fit_error(path, &e);
        let fits = rotator
            .fit_trajectory_with(&sel, n, &fit.reference, &options)
            .map_err(bad)?;
        for ((f, &frame), r) in w.frames.iter_mut().zip(&w.index).zip(&fits) {
            if self.output.is_some() {
                rotator
                    .transform_in_place(&mut f.positions, &r.transform)
                    .map_err(bad)?;
            }
            rows.push(FrameRow {
                frame,
                time: Time(f.time),
                rmsd: r.rmsd,
            });
        }
        Ok(())
    }

    /// The report of a trajectory fit.
    fn trajectory_report<'a>(
        &'a self,
        fit: &'a TrajFit,
        rows: &'a [FrameRow],
    ) -> TrajectoryReport<'a> {
        TrajectoryReport {
            reference: &fit.reference_json,
            atoms: fit.idx.len(),
            frames: rows,
            onto: &fit.text,
            aligned: Aligned {
                select: self.select,
                output: self.output.as_deref(),
            },
        }
    }
}
