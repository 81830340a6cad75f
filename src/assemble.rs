//! `rot assemble`: a biological assembly (mmCIF `_pdbx_struct_assembly_gen`
//! with `_pdbx_struct_oper_list`, PDB REMARK 350 BIOMT), the unit-cell contents
//! (space-group operators of the file with its cell) or the copies given by
//! an operator file, written one chain per copy.
//!
//! The data path, parse → compute → write (`Args::run`): the readers
//! (`assemble/pdb.rs` on the one PDB reader, `assemble/cif.rs`) return the
//! atoms, their chains and every operator of the file as a named
//! [`rotcore::CartesianOp`]; `layout` makes the copies (operator × chain)
//! and, for `--symmetry`, the lattice shift that puts each copy's centroid
//! in the cell (one shift per output author chain, so a chain's ligands
//! and waters move with it); the writers format copies in parallel, each position
//! `M x + t` in f64 with the operator as the file writes it, rounded from
//! f64 to the input's decimals, into the run's output slot (a temporary
//! file renamed into place).

mod cif;
pub(crate) use cif::{cif_value, FROM_PDB_TAGS};
mod expr;
mod pdb;

use crate::error::{Error, Result};
use crate::output::Outputs;
pub use crate::structure::crystal::{Crystal, Operator, Part};
use crate::structure::{self, Format};
use rayon::prelude::*;
use rotcore::{CartesianOp, Matrix3, Vec3};
use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// The options of `rot assemble`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  rot assemble 1abc.cif -o 1abc-assembly1.cif
  rot assemble 2xyz.pdb.gz -o capsid.cif --assembly 1
  rot assemble crystal.cif -o cell.cif --symmetry
  rot assemble model.pdb -o ncs.pdb --ops ops.txt

Operators come from the file: mmCIF _pdbx_struct_assembly_gen with
_pdbx_struct_oper_list (expressions such as 1,2,5 or (1-60) or (1,2)(3,4),
the right-most applied first), or PDB REMARK 350 BIOMT (--assembly picks
the assembly or BIOMOLECULE id; default: the first). --symmetry uses the
space-group operators instead (_space_group_symop.operation_xyz or
_symmetry_equiv.pos_as_xyz with _cell, or REMARK 290 SMTRY with CRYST1;
without a list, those of the space group the file names, by H-M or Hall
symbol in _symmetry.space_group_name_H-M or CRYST1 columns 56-66) and
moves each copy of a chain by a lattice vector so that its centroid lies
in the unit cell (a chain with its ligands and waters: in mmCIF all label
chains of one auth_asym_id move together). --ops FILE reads one operator per line, applied to every chain:
an xyz triplet (fractional, needs the cell of the file) or 12 numbers
r11 r12 r13 t1 r21 r22 r23 t2 r31 r32 r33 t3 (Cartesian, Angstrom).

Each copy of each chain becomes one chain: copies in operator order, the
chains of the input in order within each; new chain IDs A-Z, a-z, 0-9 then
AA, AB, ... (mmCIF auth_asym_id and label_asym_id). PDB output holds at most
62 chains: larger assemblies must be written as mmCIF. The output format
follows the output name (.pdb/.ent or .cif, optionally .gz), else the
input's. Only the first model is used. Coordinates are M x + t in f64,
rounded to the input's decimals. mmCIF output renames the chains in
_struct_asym, the _pdbx_*_scheme tables, _struct_conn and _entity_poly,
and carries its own assembly 1 (the identity on every chain); other
categories naming chains are left out (a note names them). PDB output
carries CONECT records per copy.
Exit status: 0 success, 1 I/O or device failure, 2 bad input or usage.")]
pub struct Args {
    /// Input structure file: PDB or mmCIF (optionally .gz).
    input: PathBuf,
    /// Output file (never the input; `-`: standard output, in the input's format).
    #[arg(short, long)]
    output: PathBuf,
    /// The assembly (mmCIF `_pdbx_struct_assembly.id`, PDB BIOMOLECULE number).
    #[arg(long)]
    assembly: Option<String>,
    /// Operators from a file instead of the assembly records.
    #[arg(long, conflicts_with_all = ["symmetry", "assembly"])]
    ops: Option<PathBuf>,
    /// The unit cell from the space-group operators of the file (its
    /// operator list, else its space-group symbol).
    #[arg(long, conflicts_with = "assembly")]
    symmetry: bool,
    /// auto, cpu or gpu: accepted for compatibility; the copies are
    /// computed in f64 on the CPU whatever the device (a note says so).
    #[arg(long, default_value = "cpu")]
    device: rotgpu::DeviceChoice,
    /// Format of the input: pdb or cif (default: from its name).
    #[arg(long)]
    format: Option<Format>,
}

/// What a reader finds, whatever the format.
pub struct Model {
    /// Atom positions (first model), file order.
    pub coords: Vec<[f64; 3]>,
    /// Per atom: its chain (index into `chains`): label_asym_id or PDB chain.
    pub chain: Vec<u32>,
    /// Chain names, in order of first appearance.
    pub chains: Vec<String>,
    /// Per atom: its author chain (PDB chain, mmCIF auth_asym_id) as an
    /// index of its own.
    pub auth: Vec<u32>,
    /// The cell, space group and assemblies, as the one reader of the
    /// format read them.
    pub crystal: Crystal,
    /// Things the output will not carry (for a note on standard error).
    pub notes: Vec<String>,
}

/// Interns names in order of first appearance.
#[derive(Default)]
pub struct Names {
    names: Vec<String>,
    index: std::collections::HashMap<String, u32>,
}

impl Names {
    /// The index of `name`, added if new.
    pub fn get(&mut self, name: &str) -> u32 {
        if let Some(&i) = self.index.get(name) {
            return i;
        }
        #[allow(clippy::cast_possible_truncation)]
        let i = self.names.len() as u32;
        self.names.push(name.to_owned());
        self.index.insert(name.to_owned(), i);
        i
    }
    /// The names.
    pub fn into_vec(self) -> Vec<String> {
        self.names
    }
}

/// One copy: an operator applied to one chain.
pub struct CopyPlan {
    /// Index into the operator list.
    pub op: usize,
    /// The input chain.
    pub chain: u32,
    /// New label chain (mmCIF label_asym_id).
    pub label: String,
    /// New author chain (PDB chain, mmCIF auth_asym_id).
    pub auth: String,
}

/// Everything a writer needs: the copies and how to place each atom.
pub struct Placed<'a> {
    /// The copies in output order.
    pub copies: &'a [CopyPlan],
    /// The operators.
    pub ops: &'a [Operator],
    /// Per input chain: its atoms (source indices).
    pub members: &'a [Vec<u32>],
    /// The input coordinates (f64, as read).
    pub coords: &'a [[f64; 3]],
    /// Per copy: the lattice shift added after its operator (zero unless
    /// the copies are packed into the cell).
    pub shifts: &'a [Vec3<f64>],
}

impl Placed<'_> {
    /// The final position of atom `j` of copy `k`: `M p + t + shift` in
    /// f64 with the operator as the file writes it (the identity gives
    /// back `p` exactly).
    pub fn position(&self, k: usize, j: usize) -> [f64; 3] {
        let c = &self.copies[k];
        let p = Vec3::from_array(self.coords[self.atoms(k)[j] as usize]);
        (self.ops[c.op].op.transform_point(p) + self.shifts[k]).to_array()
    }
    /// The input position of atom `j` of copy `k`.
    pub fn source(&self, k: usize, j: usize) -> [f64; 3] {
        self.coords[self.atoms(k)[j] as usize]
    }
    /// The atoms of copy `k` (source indices).
    pub fn atoms(&self, k: usize) -> &[u32] {
        &self.members[self.copies[k].chain as usize]
    }
    /// The serial number of each copy's first atom, counting `per_copy`
    /// extra records (e.g. TER) after each copy.
    pub fn first_serials(&self, per_copy: usize) -> Vec<usize> {
        let mut s = Vec::with_capacity(self.copies.len());
        let mut next = 1;
        for k in 0..self.copies.len() {
            s.push(next);
            next += self.atoms(k).len() + per_copy;
        }
        s
    }
    /// The matrix of copy `k`.
    pub fn matrix(&self, k: usize) -> &Matrix3<f64> {
        &self.ops[self.copies[k].op].op.matrix
    }
    /// The copies grouped by operator (in order of first appearance):
    /// copies made by equal operators — whatever their names, which PDB
    /// numbers per chain list — form one rigid unit, so an mmCIF
    /// connection or PDB CONECT between two of its chains is carried to
    /// them.
    pub fn by_operator(&self) -> Vec<Vec<usize>> {
        type Unit = (CartesianOp<f64>, Vec3<f64>);
        let mut groups: Vec<(Unit, Vec<usize>)> = Vec::new();
        for (k, c) in self.copies.iter().enumerate() {
            // The lattice shift too: copies packed into the cell apart are
            // not one unit.
            let op = (self.ops[c.op].op, self.shifts[k]);
            match groups.iter_mut().find(|g| g.0 == op) {
                Some(g) => g.1.push(k),
                None => groups.push((op, vec![k])),
            }
        }
        groups.into_iter().map(|g| g.1).collect()
    }
}

/// `x` with `decimals` places (correctly rounded from the f64, never
/// `-0.000`), or the text `old` when `x` equals the value it was read as
/// (an unchanged coordinate keeps its bytes: `-0.000`, `1.5`, `2.00e0`).
pub fn coordinate_text<'a>(
    x: f64,
    read: f64,
    old: &'a str,
    decimals: usize,
) -> std::borrow::Cow<'a, str> {
    if x == read && !old.is_empty() {
        std::borrow::Cow::Borrowed(old)
    } else {
        std::borrow::Cow::Owned(structure::decimal(x, decimals))
    }
}

/// The chain ID of the k-th new chain: A–Z, a–z, 0–9 (62), then two
/// characters, then three.
pub fn chain_id(k: usize) -> String {
    const A: &[u8; 62] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
    let mut k = k;
    let mut len = 1;
    let mut span = 62;
    while k >= span {
        k -= span;
        len += 1;
        span *= 62;
    }
    let mut s = vec![b'A'; len];
    for c in s.iter_mut().rev() {
        *c = A[k % 62];
        k /= 62;
    }
    String::from_utf8(s).unwrap_or_default()
}

/// The most chains a PDB file can name.
pub const PDB_MAX_CHAINS: usize = 62;

/// The orthogonality tolerance of file operators (BIOMT has six decimals).
const OPERATOR_TOLERANCE: f64 = 1e-4;

/// Checks an operator from a file: finite, orthogonal within 1e-4.
///
/// # Errors
/// Status 2 with the operator's name.
pub fn check_operator(op: &Operator) -> Result<()> {
    let m = &op.op.matrix;
    if !m.is_finite() || !op.op.translation.is_finite() {
        return Err(Error::input(format!(
            "operator {}: non-finite value",
            op.name
        )));
    }
    let d = m.orthogonality_deviation();
    if d > OPERATOR_TOLERANCE {
        return Err(Error::input(format!(
            "operator {}: the matrix is not a rotation (max |M^T M - I| = {d:.2e}, tolerance {OPERATOR_TOLERANCE:e})",
            op.name
        )));
    }
    Ok(())
}

/// The source records of the input, for the writer.
enum Source<'a> {
    Pdb(pdb::Source<'a>),
    Cif(Box<cif::Source<'a>>),
}

fn read_model<'a>(text: &'a str, format: Format, name: &str) -> Result<(Model, Source<'a>)> {
    match format {
        Format::Pdb => {
            let (m, s) = pdb::read(text).map_err(|e| Error::input(format!("{name}: {e}")))?;
            Ok((m, Source::Pdb(s)))
        }
        Format::Cif => {
            let (m, s) = cif::read(text).map_err(|e| Error::input(format!("{name}: {e}")))?;
            Ok((m, Source::Cif(Box::new(s))))
        }
        Format::Xyz | Format::Gro => Err(Error::input(format!(
            "{name}: XYZ and GRO files have no chains or operators; use PDB or mmCIF"
        ))),
    }
}

/// The operators and chains to apply.
fn select_parts(model: &Model, a: &Args) -> Result<(String, Vec<Part>, bool)> {
    let crystal = &model.crystal;
    if let Some(path) = &a.ops {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::io(format!("{}: {e}", path.display())))?;
        let ops = expr::read_ops_file(&text, crystal.cell.as_ref())
            .map_err(|e| Error::input(format!("{}: {e}", path.display())))?;
        let label = format!("operators of {}", path.display());
        return Ok((
            label,
            vec![Part {
                ops,
                chains: Vec::new(),
            }],
            false,
        ));
    }
    if a.symmetry {
        let ops = crystal
            .symmetry
            .clone()
            .map_err(|e| Error::input(format!("--symmetry: {e}")))?;
        if crystal.cell.is_none() {
            return Err(Error::input(
                "--symmetry: the file has no unit cell (CRYST1 or _cell)",
            ));
        }
        return Ok((
            match crystal.space_group.symbol() {
                Some(name) => format!("unit cell of {name} ({} operators)", ops.len()),
                None => format!("unit cell ({} operators)", ops.len()),
            },
            vec![Part {
                ops,
                chains: Vec::new(),
            }],
            true,
        ));
    }
    if crystal.assemblies.is_empty() {
        return Err(Error::input(
            "the file has no assembly (no _pdbx_struct_assembly_gen or REMARK 350 BIOMT); \
             use --symmetry or --ops FILE",
        ));
    }
    let asm = match &a.assembly {
        None => &crystal.assemblies[0],
        Some(id) => crystal
            .assemblies
            .iter()
            .find(|x| x.id == *id)
            .ok_or_else(|| {
                let ids: Vec<&str> = crystal.assemblies.iter().map(|x| x.id.as_str()).collect();
                Error::input(format!(
                    "no assembly {id:?} in the file (it has {})",
                    ids.join(", ")
                ))
            })?,
    };
    Ok((format!("assembly {}", asm.id), asm.parts.clone(), false))
}

/// Output format: from the output name, else the input's.
fn output_format(a: &Args, input: Format) -> Result<Format> {
    if a.output.as_os_str() == "-" {
        return Ok(input);
    }
    match Format::from_path(&a.output) {
        Some(Format::Xyz | Format::Gro) => Err(Error::input(
            "assemblies are written as PDB or mmCIF, not XYZ or GRO",
        )),
        Some(f) => Ok(f),
        None => Ok(input),
    }
}

/// A read input and what was asked of it (the parse step).
struct Job<'a> {
    model: Model,
    source: Source<'a>,
    /// What is assembled, for messages (`assembly 1`, `unit cell of P 1 21 1
    /// (2 operators)`, `unit cell (4 operators)` when the file names no
    /// group).
    what: String,
    parts: Vec<Part>,
    /// Move each copy by a lattice vector so its centroid lies in the cell.
    pack: bool,
    out_format: Format,
}

/// The copies to write (the compute step): operators, copies in output
/// order, the atoms of each input chain, each copy's lattice shift.
struct Layout {
    ops: Vec<Operator>,
    copies: Vec<CopyPlan>,
    members: Vec<Vec<u32>>,
    shifts: Vec<Vec3<f64>>,
    /// Author chains of the output.
    n_chains: usize,
}

impl Layout {
    fn placed<'a>(&'a self, model: &'a Model) -> Placed<'a> {
        Placed {
            copies: &self.copies,
            ops: &self.ops,
            members: &self.members,
            coords: &model.coords,
            shifts: &self.shifts,
        }
    }
    fn atoms(&self) -> usize {
        self.copies
            .iter()
            .map(|c| self.members[c.chain as usize].len())
            .sum()
    }
}

/// A copy to make: (index of its operator, input chain).
type CopyOf = (usize, u32);

/// The operators of every part (checked) and the copies they make:
/// (operator, chain) in part, operator, chain order.
fn expand_parts(model: &Model, parts: &[Part], what: &str) -> Result<(Vec<Operator>, Vec<CopyOf>)> {
    let mut ops: Vec<Operator> = Vec::new();
    let mut plan = Vec::new();
    for part in parts {
        let chains: Vec<u32> = if part.chains.is_empty() {
            (0..model.chains.len()).map(|c| c as u32).collect()
        } else {
            part.chains
                .iter()
                .map(|c| {
                    model
                        .chains
                        .iter()
                        .position(|x| x == c)
                        .map(|i| i as u32)
                        .ok_or_else(|| {
                            Error::input(format!("{what}: chain {c:?} is not in the file"))
                        })
                })
                .collect::<Result<_>>()?
        };
        for op in &part.ops {
            check_operator(op)?;
            ops.push(op.clone());
            plan.extend(chains.iter().map(|&c| (ops.len() - 1, c)));
        }
    }
    if plan.is_empty() {
        return Err(Error::input(format!("{what}: no operators")));
    }
    Ok((ops, plan))
}

/// New chain IDs: one label chain per copy; one author chain per
/// (operator, author chain). Also returns the number of author chains.
fn name_copies(
    model: &Model,
    members: &[Vec<u32>],
    plan: &[(usize, u32)],
) -> (Vec<CopyPlan>, usize) {
    let mut auth_names = std::collections::HashMap::new();
    let copies = plan
        .iter()
        .enumerate()
        .map(|(k, &(op, chain))| {
            let first = members[chain as usize].first().copied();
            let auth_chain = first.map_or(u32::MAX, |a| model.auth[a as usize]);
            let n = auth_names.len();
            let auth = auth_names
                .entry((op, auth_chain))
                .or_insert_with(|| chain_id(n))
                .clone();
            CopyPlan {
                op,
                chain,
                label: chain_id(k),
                auth,
            }
        })
        .collect();
    (copies, auth_names.len())
}

/// The compute step: the copies, their chains and lattice shifts.
fn layout(job: &Job<'_>) -> Result<Layout> {
    let model = &job.model;
    let (ops, plan) = expand_parts(model, &job.parts, &job.what)?;
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); model.chains.len()];
    for (i, &c) in model.chain.iter().enumerate() {
        members[c as usize].push(i as u32);
    }
    let (copies, n_chains) = name_copies(model, &members, &plan);
    let shifts = match (&model.crystal.cell, job.pack) {
        (Some(cell), true) => {
            // One shift per output author chain — one operator on one
            // input author chain, with all its label chains (polymer,
            // ligands, waters) — so that a chain moves as one rigid unit
            // whether the file is PDB (one chain) or mmCIF (a label chain
            // each).
            // Each unit: its operator (one per author chain) and chains.
            let mut units: std::collections::HashMap<&str, (usize, Vec<u32>)> =
                std::collections::HashMap::new();
            for c in &copies {
                units
                    .entry(&c.auth)
                    .or_insert((c.op, Vec::new()))
                    .1
                    .push(c.chain);
            }
            let shift: std::collections::HashMap<&str, Vec3<f64>> = units
                .into_iter()
                .map(|(auth, (op, chains))| {
                    let points = chains
                        .iter()
                        .flat_map(|&ch| &members[ch as usize])
                        .map(|&i| Vec3::from_array(model.coords[i as usize]));
                    let s = cell.shift_copy_into_cell(&ops[op].op, points);
                    (auth, s.unwrap_or(Vec3::ZERO))
                })
                .collect();
            copies.iter().map(|c| shift[c.auth.as_str()]).collect()
        }
        _ => vec![Vec3::ZERO; copies.len()],
    };
    Ok(Layout {
        ops,
        copies,
        members,
        shifts,
        n_chains,
    })
}

/// The write step: the copies in the output format.
fn write_output(
    source: &Source<'_>,
    format: Format,
    model: &Model,
    placed: &Placed<'_>,
    w: &mut dyn Write,
    bar: &indicatif::ProgressBar,
) -> Result<()> {
    match (source, format) {
        (Source::Pdb(s), Format::Pdb) => pdb::write(s, placed, w, bar),
        (Source::Pdb(s), _) => cif::write_from_pdb(s, model, placed, w, bar),
        (Source::Cif(s), Format::Cif) => cif::write(s, placed, w, bar),
        (Source::Cif(_), _) => Err(Error::input(
            "writing PDB from mmCIF input is not supported; write mmCIF (.cif)",
        )),
    }
}

/// What `rot assemble` did: its report (on standard error).
#[derive(serde::Serialize)]
struct Summary<'a> {
    /// The assembly or unit cell, in words.
    what: &'a str,
    copies: usize,
    chains: usize,
    atoms: usize,
    seconds: f64,
    /// The notes of the reading (categories left out, ...).
    notes: &'a [String],
    /// The `--device` asked for when it is not the CPU (the copies are
    /// computed on the CPU whatever it is).
    device: Option<&'static str>,
}

impl crate::report::Report for Summary<'_> {
    fn text(&self, s: &mut String) {
        for n in self.notes {
            let _ = writeln!(s, "note: {n}");
        }
        if let Some(d) = self.device {
            let _ = writeln!(
                s,
                "note: --device {d}: copies are computed as M x + t in f64 on the CPU \
                 (the file's operators as written), so that every coordinate is rounded from f64"
            );
        }
        let _ = writeln!(
            s,
            "{}: {} copies, {} chains, {} atoms in f64 on the cpu in {:.3} s",
            self.what, self.copies, self.chains, self.atoms, self.seconds,
        );
    }
}

impl Args {
    /// Runs `rot assemble`: parse (read the input, pick the operators),
    /// compute (lay out the copies), write.
    ///
    /// # Errors
    /// Status 2 for bad input or usage, 1 for I/O failures.
    pub fn run(&self) -> Result {
        let start = Instant::now();
        let mut outputs = Outputs::new(&[&self.input]);
        outputs.set_gzip_level(flate2::Compression::fast());
        let slot = outputs.open(&self.output, None)?;
        let input = structure::Input::load(&self.input, self.format)?;
        let job = self.parse(&input)?;
        let layout = layout(&job)?;
        self.check_chain_count(&job, &layout)?;
        let total = layout.atoms();
        let bar = crate::device::atom_bar(total);
        bar.set_message("writing");
        let placed = layout.placed(&job.model);
        let model = &job.model;
        write_output(
            &job.source,
            job.out_format,
            model,
            &placed,
            outputs.writer(slot),
            &bar,
        )?;
        outputs.commit()?;
        bar.finish_and_clear();
        let device = match self.device {
            rotgpu::DeviceChoice::Cpu => None,
            rotgpu::DeviceChoice::Gpu => Some("gpu"),
            rotgpu::DeviceChoice::Auto => Some("auto"),
        };
        crate::output::summary(&Summary {
            what: &job.what,
            copies: layout.copies.len(),
            chains: layout.n_chains,
            atoms: total,
            seconds: start.elapsed().as_secs_f64(),
            notes: &model.notes,
            device,
        })
    }

    /// The parse step: the model of the input and the operators to apply.
    fn parse<'a>(&self, input: &'a structure::Input) -> Result<Job<'a>> {
        let name = structure::shown(&self.input);
        let (model, source) = read_model(&input.text, input.format, &name)?;
        let (what, parts, pack) = select_parts(&model, self)?;
        let out_format = output_format(self, input.format)?;
        Ok(Job {
            model,
            source,
            what,
            parts,
            pack,
            out_format,
        })
    }

    /// A PDB file names at most 62 chains.
    fn check_chain_count(&self, job: &Job<'_>, layout: &Layout) -> Result<()> {
        let n = layout.n_chains;
        if job.out_format == Format::Pdb && n > PDB_MAX_CHAINS {
            return Err(Error::input(format!(
                "{} has {n} chains but a PDB file can name at most {PDB_MAX_CHAINS} \
                 (A-Z, a-z, 0-9); write mmCIF instead (e.g. -o {}.cif)",
                job.what,
                self.output
                    .file_stem()
                    .map_or_else(|| "assembly".into(), |s| s.to_string_lossy())
            )));
        }
        Ok(())
    }
}

/// Formats copies in parallel, a batch at a time, and writes them in order.
///
/// # Errors
/// The first formatting error, or an I/O error.
pub fn write_copies(
    placed: &Placed<'_>,
    out: &mut dyn Write,
    bar: &indicatif::ProgressBar,
    format_copy: impl Fn(usize, &mut Vec<u8>) -> Result<()> + Sync,
) -> Result<()> {
    let n = placed.copies.len();
    let batch = (rayon::current_num_threads() * 2).max(2);
    let mut k0 = 0;
    while k0 < n {
        let k1 = (k0 + batch).min(n);
        let bufs: Vec<Result<Vec<u8>>> = (k0..k1)
            .into_par_iter()
            .map(|k| {
                let mut b = Vec::with_capacity(placed.atoms(k).len() * 90 + 100);
                format_copy(k, &mut b).map(|()| b)
            })
            .collect();
        for (k, b) in (k0..k1).zip(bufs) {
            out.write_all(&b?)?;
            bar.inc(placed.atoms(k).len() as u64);
        }
        k0 = k1;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    /// The one decimal formatter against `format!`, which rounds the exact
    /// binary value (half to even on exact ties): random values, values
    /// next to halves (`0.0005`, `2.5`), negatives that round to zero.
    #[test]
    fn decimals_are_those_of_format() {
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut values = vec![
            0.0005, 1.0005, 2.5, 0.5, -0.0004, -0.0, 1e14, 123.4565, 9.9995, -2.0005,
        ];
        for _ in 0..200_000 {
            #[allow(clippy::cast_precision_loss)]
            let u = (next() >> 11) as f64 / (1u64 << 53) as f64;
            #[allow(clippy::cast_precision_loss)]
            let k = (next() % 2_000_000) as f64;
            values.push((u - 0.5) * 2000.0);
            values.push((k + 0.5) / 1000.0 - 1000.0);
        }
        for x in values {
            for d in [0, 1, 3, 4, 6] {
                let want = format!("{x:.d$}");
                let want = match want.strip_prefix('-') {
                    Some(r) if r.bytes().all(|c| c == b'0' || c == b'.') => r.to_owned(),
                    _ => want,
                };
                assert_eq!(crate::structure::decimal(x, d), want, "{x:e} with {d}");
            }
        }
    }
}
