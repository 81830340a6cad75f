//! `rot assemble`: a biological assembly (mmCIF `_pdbx_struct_assembly_gen`
//! with `_pdbx_struct_oper_list`, PDB REMARK 350 BIOMT), the unit-cell contents
//! (space-group operators of the file with its cell) or the copies given by
//! an operator file, written one chain per copy.
//!
//! The data path: the readers (`assemble/pdb.rs`, `assemble/cif.rs`) return
//! the atoms, their chains and every operator of the file as Cartesian
//! `(M, t)`; the copies (operator × chain) are laid out one after another
//! as f32 offsets from the centroid of the input, and all are rotated at
//! once through rotgpu's grouped path (point i by the rotation of its copy;
//! CPU by default, `--device gpu`). The large translations `M c + t` are
//! added in f64 when the coordinates are written, so f32 only carries the
//! extent of the input. Improper operators (mirror, inversion, from
//! `--symmetry` of a centrosymmetric group) rotate the negated offsets by
//! the proper part `−M`. Copies are formatted in parallel and streamed to a
//! temporary file that is renamed into place.

mod cif;
mod expr;
mod pdb;

use crate::error::{Error, Result};
use crate::output::Outputs;
use crate::structure::{self, Format};
use rayon::prelude::*;
use rotcore::{Matrix3, RigidTransform, Rotation3, UnitCell, Vec3};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// The options of `rot assemble`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  rot assemble 1abc.cif -o 1abc-assembly1.cif
  rot assemble 2xyz.pdb.gz -o capsid.cif --assembly 1 --device gpu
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
moves each copy by a lattice vector so that its centroid lies in the unit
cell. --ops FILE reads one operator per line, applied to every chain:
an xyz triplet (fractional, needs the cell of the file) or 12 numbers
r11 r12 r13 t1 r21 r22 r23 t2 r31 r32 r33 t3 (Cartesian, Angstrom).

Each copy of each chain becomes one chain: copies in operator order, the
chains of the input in order within each; new chain IDs A-Z, a-z, 0-9 then
AA, AB, ... (mmCIF auth_asym_id and label_asym_id). PDB output holds at most
62 chains: larger assemblies must be written as mmCIF. The output format
follows the output name (.pdb/.ent or .cif, optionally .gz), else the
input's. Only the first model is used.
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
    /// auto, cpu or gpu (auto: a hardware GPU where the job favours it,
    /// never a software adapter; the device that ran is printed).
    #[arg(long, default_value = "cpu")]
    device: rotgpu::DeviceChoice,
    /// Format of the input: pdb or cif (default: from its name).
    #[arg(long)]
    format: Option<Format>,
}

/// A Cartesian operator `p ↦ M p + t`, `M` orthogonal (proper or improper).
#[derive(Clone, Debug)]
pub struct Operator {
    /// Its name in the file (`1`, `X0`, `1x2`, an SMTRY serial, a triplet).
    pub name: String,
    /// The matrix.
    pub matrix: Matrix3<f64>,
    /// The translation.
    pub translation: Vec3<f64>,
}

impl Operator {
    /// From three rows `m11 m12 m13 t1` … (BIOMT, SMTRY, oper_list).
    pub fn from_rows(name: String, m: [[f64; 4]; 3]) -> Self {
        Self {
            name,
            matrix: Matrix3::from_rows([
                [m[0][0], m[0][1], m[0][2]],
                [m[1][0], m[1][1], m[1][2]],
                [m[2][0], m[2][1], m[2][2]],
            ]),
            translation: Vec3::new(m[0][3], m[1][3], m[2][3]),
        }
    }
    /// `self · o` (`o` first).
    pub fn after(&self, o: &Self) -> Self {
        Self {
            name: format!("{}x{}", self.name, o.name),
            matrix: self.matrix.mul_mat(&o.matrix),
            translation: self.matrix.mul_vec(o.translation) + self.translation,
        }
    }
    fn apply(&self, p: Vec3<f64>) -> Vec3<f64> {
        self.matrix.mul_vec(p) + self.translation
    }
}

/// One line of an assembly: operators applied to a list of chains.
#[derive(Clone, Debug)]
pub struct Part {
    /// The operators, in order.
    pub ops: Vec<Operator>,
    /// The chains (mmCIF label_asym_id, PDB chain ID); empty: every chain.
    pub chains: Vec<String>,
}

/// An assembly of the file.
#[derive(Clone, Debug)]
pub struct Assembly {
    /// Its id.
    pub id: String,
    /// Its parts.
    pub parts: Vec<Part>,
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
    /// The unit cell, when the file has one.
    pub cell: Option<UnitCell<f64>>,
    /// The assemblies.
    pub assemblies: Vec<Assembly>,
    /// The space-group operators (Cartesian), or why there are none.
    pub symmetry: std::result::Result<Vec<Operator>, String>,
    /// Things the output will not carry (for a note on standard error).
    pub notes: Vec<String>,
}

/// The Cartesian operators of symmetry operators `ops` in `cell`, each
/// named by its triplet: the one conversion of both readers (an operator
/// list in the file, or the space group's from its symbol).
///
/// # Errors
/// The operator that `cell` cannot carry (another crystal system).
pub fn cartesian_operators<'o>(
    ops: impl IntoIterator<Item = &'o rotcore::SymOp>,
    cell: &UnitCell<f64>,
) -> std::result::Result<Vec<Operator>, String> {
    ops.into_iter()
        .map(|op| {
            let co = cell
                .cartesian_op(op)
                .map_err(|e| format!("symmetry operator {op}: {e}"))?;
            Ok(Operator {
                name: op.to_string(),
                matrix: co.matrix,
                translation: co.translation,
            })
        })
        .collect()
}

/// The operators of the space group named `symbol` (H-M in either setting,
/// or Hall) in `cell`: what `--symmetry` uses when the file carries only
/// the symbol (CRYST1 columns 56–66, `_symmetry.space_group_name_H-M`).
/// A bare symbol means the setting gemmi and cctbx read (origin choice 1;
/// hexagonal or rhombohedral axes as the cell's angles say).
///
/// # Errors
/// An unknown symbol, or an operator the cell cannot carry.
pub fn space_group_operators(
    symbol: &str,
    cell: &UnitCell<f64>,
) -> std::result::Result<Vec<Operator>, String> {
    let sg = rotcore::SpaceGroup::from_symbol_for_cell(symbol, cell)
        .map_err(|e| format!("space group {symbol:?}: {e}"))?;
    cartesian_operators(sg.operators().ops(), cell)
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

/// Everything a writer needs.
pub struct Placed<'a> {
    /// The copies in output order.
    pub copies: &'a [CopyPlan],
    /// The operators.
    pub ops: &'a [Operator],
    /// Per input chain: its atoms (source indices).
    pub members: &'a [Vec<u32>],
    /// Per copy: where its atoms start in `rotated`.
    pub offsets: &'a [usize],
    /// Rotated offsets from the centroid (f32), all copies.
    pub rotated: &'a [[f32; 3]],
    /// Per copy: the f64 translation to add (M c + t + lattice shift).
    pub shifts: &'a [Vec3<f64>],
}

impl Placed<'_> {
    /// The final position of atom `j` of copy `k`.
    pub fn position(&self, k: usize, j: usize) -> [f64; 3] {
        let r = self.rotated[self.offsets[k] + j];
        let s = self.shifts[k];
        [
            f64::from(r[0]) + s.x,
            f64::from(r[1]) + s.y,
            f64::from(r[2]) + s.z,
        ]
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
        &self.ops[self.copies[k].op].matrix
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
    let m = &op.matrix;
    if !m.is_finite() || !op.translation.is_finite() {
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
    if let Some(path) = &a.ops {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::io(format!("{}: {e}", path.display())))?;
        let ops = expr::read_ops_file(&text, model.cell.as_ref())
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
        let ops = model
            .symmetry
            .clone()
            .map_err(|e| Error::input(format!("--symmetry: {e}")))?;
        if model.cell.is_none() {
            return Err(Error::input(
                "--symmetry: the file has no unit cell (CRYST1 or _cell)",
            ));
        }
        return Ok((
            format!("unit cell ({} operators)", ops.len()),
            vec![Part {
                ops,
                chains: Vec::new(),
            }],
            true,
        ));
    }
    if model.assemblies.is_empty() {
        return Err(Error::input(
            "the file has no assembly (no _pdbx_struct_assembly_gen or REMARK 350 BIOMT); \
             use --symmetry or --ops FILE",
        ));
    }
    let asm = match &a.assembly {
        None => &model.assemblies[0],
        Some(id) => model
            .assemblies
            .iter()
            .find(|x| x.id == *id)
            .ok_or_else(|| {
                let ids: Vec<&str> = model.assemblies.iter().map(|x| x.id.as_str()).collect();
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

/// Rotates every copy through the grouped bulk path.
fn rotate_grouped(
    rotator: &rotgpu::Rotator,
    input: &[[f32; 3]],
    groups: &[u32],
    transforms: &[RigidTransform<f64>],
    output: &mut [[f32; 3]],
) -> Result<()> {
    rotator
        .transform_grouped(input, groups, transforms, output)
        .map_err(|e| Error::io(e.to_string()))
}

/// Seconds since `t`, restarting it.
fn lap(t: &mut Instant) -> f64 {
    let s = t.elapsed().as_secs_f64();
    *t = Instant::now();
    s
}

impl Args {
    /// Runs `rot assemble`.
    ///
    /// # Errors
    /// Status 2 for bad input or usage, 1 for I/O and device failures.
    #[allow(clippy::too_many_lines)]
    pub fn run(&self) -> Result {
        let start = Instant::now();
        let mut clock = Instant::now();
        let mut outputs = Outputs::new(&[&self.input]);
        outputs.set_gzip_level(flate2::Compression::fast());
        let slot = outputs.open(&self.output, None)?;
        let input = structure::Input::load(&self.input, self.format)?;
        let (text, in_format) = (&input.text, input.format);
        let name = structure::shown(&self.input);
        let (model, source) = read_model(text, in_format, &name)?;
        let (what, parts, pack) = select_parts(&model, self)?;
        let out_format = output_format(self, in_format)?;
        let t_read = lap(&mut clock);

        // Copies: operator × chain, in part, operator, chain order.
        let mut ops: Vec<Operator> = Vec::new();
        let mut plan: Vec<(usize, u32)> = Vec::new();
        for part in &parts {
            let chains: Vec<u32> = if part.chains.is_empty() {
                (0..model.chains.len()).map(|c| c as u32).collect()
            } else {
                let mut v = Vec::new();
                for c in &part.chains {
                    match model.chains.iter().position(|x| x == c) {
                        Some(i) => v.push(i as u32),
                        None => {
                            return Err(Error::input(format!(
                                "{what}: chain {c:?} is not in the file"
                            )))
                        }
                    }
                }
                v
            };
            for op in &part.ops {
                check_operator(op)?;
                ops.push(op.clone());
                for &c in &chains {
                    plan.push((ops.len() - 1, c));
                }
            }
        }
        if plan.is_empty() {
            return Err(Error::input(format!("{what}: no operators")));
        }
        let mut members: Vec<Vec<u32>> = vec![Vec::new(); model.chains.len()];
        for (i, &c) in model.chain.iter().enumerate() {
            members[c as usize].push(i as u32);
        }
        // New chain IDs: one label chain per copy; one author chain per
        // (operator, author chain).
        let mut auth_names = std::collections::HashMap::new();
        let copies: Vec<CopyPlan> = plan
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
        let n_chains = auth_names.len();
        if out_format == Format::Pdb && n_chains > PDB_MAX_CHAINS {
            return Err(Error::input(format!(
                "{what} has {n_chains} chains but a PDB file can name at most {PDB_MAX_CHAINS} \
                 (A-Z, a-z, 0-9); write mmCIF instead (e.g. -o {}.cif)",
                self.output
                    .file_stem()
                    .map_or_else(|| "assembly".into(), |s| s.to_string_lossy())
            )));
        }

        // Offsets from the centroid, f32, laid out copy after copy; the
        // improper copies take the negated offsets.
        let n_in = model.coords.len().max(1);
        #[allow(clippy::cast_precision_loss)]
        let centroid = model
            .coords
            .iter()
            .fold(Vec3::ZERO, |s, p| s + Vec3::from_array(*p))
            / n_in as f64;
        let total: usize = copies.iter().map(|c| members[c.chain as usize].len()).sum();
        let bar = crate::device::atom_bar(total);
        bar.set_message("rotating");
        let mut offsets = Vec::with_capacity(copies.len());
        let mut input: Vec<[f32; 3]> = Vec::new();
        input
            .try_reserve_exact(total)
            .map_err(|_| Error::io(format!("not enough memory for {total} atoms")))?;
        let mut groups: Vec<u32> = Vec::with_capacity(total);
        let mut transforms = Vec::with_capacity(copies.len());
        let mut shifts = Vec::with_capacity(copies.len());
        for (k, c) in copies.iter().enumerate() {
            let op = &ops[c.op];
            let improper = op.matrix.determinant() < 0.0;
            let proper = if improper {
                op.matrix.scale(-1.0)
            } else {
                op.matrix
            };
            let q = Rotation3::try_nearest(&proper)
                .map_err(|e| Error::input(format!("operator {}: {e}", op.name)))?
                .to_quaternion();
            transforms.push(RigidTransform::from_rotation(q));
            let mut shift = op.apply(centroid);
            if pack {
                if let Some(cell) = &model.cell {
                    // Centroid of this copy's chain in the unit cell.
                    let atoms = &members[c.chain as usize];
                    #[allow(clippy::cast_precision_loss)]
                    let cc = atoms.iter().fold(Vec3::ZERO, |s, &i| {
                        s + Vec3::from_array(model.coords[i as usize])
                    }) / atoms.len().max(1) as f64;
                    if let Some(into_cell) = cell.shift_into_cell(op.apply(cc)) {
                        shift += into_cell;
                    }
                }
            }
            shifts.push(shift);
            offsets.push(input.len());
            let sign = if improper { -1.0 } else { 1.0 };
            for &i in &members[c.chain as usize] {
                let p = model.coords[i as usize];
                #[allow(clippy::cast_possible_truncation)]
                input.push([
                    (sign * (p[0] - centroid.x)) as f32,
                    (sign * (p[1] - centroid.y)) as f32,
                    (sign * (p[2] - centroid.z)) as f32,
                ]);
            }
            #[allow(clippy::cast_possible_truncation)]
            groups.resize(input.len(), k as u32);
        }
        let t_layout = lap(&mut clock);
        let rotator = rotgpu::Rotator::new(self.device).map_err(|e| Error::io(e.to_string()))?;
        let t_device = lap(&mut clock);
        let mut rotated = vec![[0.0f32; 3]; total];
        rotate_grouped(&rotator, &input, &groups, &transforms, &mut rotated)?;
        drop(input);
        drop(groups);
        let t_rotate = lap(&mut clock);

        let placed = Placed {
            copies: &copies,
            ops: &ops,
            members: &members,
            offsets: &offsets,
            rotated: &rotated,
            shifts: &shifts,
        };
        bar.set_message("writing");
        let w = outputs.writer(slot);
        match (&source, out_format) {
            (Source::Pdb(s), Format::Pdb) => pdb::write(s, &placed, w, &bar),
            (Source::Pdb(s), _) => cif::write_from_pdb(s, &model, &placed, w, &bar),
            (Source::Cif(s), Format::Cif) => cif::write(s, &placed, w, &bar),
            (Source::Cif(_), _) => Err(Error::input(
                "writing PDB from mmCIF input is not supported; write mmCIF (.cif)",
            )),
        }?;
        outputs.commit()?;
        bar.finish_and_clear();
        let t_write = lap(&mut clock);
        for n in &model.notes {
            eprintln!("note: {n}");
        }
        eprintln!(
            "{what}: {} copies, {n_chains} chains, {total} atoms on {} in {:.3} s \
             (read {t_read:.3} s, layout {t_layout:.3} s, device {t_device:.3} s, \
             rotate {t_rotate:.3} s, format+write {t_write:.3} s)",
            copies.len(),
            rotator.describe_for(rotgpu::Workload::Grouped),
            start.elapsed().as_secs_f64(),
        );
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

/// `x` with three decimals (rounded half away from zero, never `-0.000`)
/// written into `tmp`; `None` for a non-finite or huge value.
pub fn fixed3(x: f64, tmp: &mut [u8; 24]) -> Option<&[u8]> {
    let scaled = (x * 1000.0).round();
    if !scaled.is_finite() || scaled.abs() >= 1e15 {
        return None;
    }
    #[allow(clippy::cast_possible_truncation)]
    let v = scaled as i64;
    let mut u = v.unsigned_abs();
    let mut i = tmp.len();
    for k in 0..4 {
        i -= 1;
        if k == 3 {
            tmp[i] = b'.';
        } else {
            tmp[i] = b'0' + (u % 10) as u8;
            u /= 10;
        }
    }
    loop {
        i -= 1;
        tmp[i] = b'0' + (u % 10) as u8;
        u /= 10;
        if u == 0 {
            break;
        }
    }
    if v < 0 {
        i -= 1;
        tmp[i] = b'-';
    }
    Some(&tmp[i..])
}

/// [`fixed3`] right-aligned in `width`; `false` if it does not fit.
pub fn push_fixed3(buf: &mut Vec<u8>, x: f64, width: usize) -> bool {
    let mut tmp = [0u8; 24];
    match fixed3(x, &mut tmp) {
        Some(d) if d.len() <= width => {
            buf.extend(std::iter::repeat_n(b' ', width - d.len()));
            buf.extend_from_slice(d);
            true
        }
        _ => false,
    }
}
