//! PDB: coordinates (ATOM/HETATM columns 31–54, %8.3f), ANISOU (columns
//! 29–70, U × 10⁴ as integers), SCALEn and ORIGXn (columns 11–55).
//!
//! Records are recognised the way common readers do: `ATOM` by its first
//! four columns (so six-digit and hybrid-36 serials that spill into column
//! 6 are still atoms), `HETATM` by six, case-insensitively. A record too
//! short to hold the fields it needs is an error: an edit never reaches a
//! line ending.

use super::atoms::{element_of, is_polymer, number, Atom, Conect};
use super::crystal::Crystal;
use super::{finite, fixed, reframe, rotate_tensor, AtomRef, Edit, Parsed};
use rotcore::{Matrix3, Vec3};

/// A parsed PDB file: where each value sits.
pub struct Pdb {
    positions: Vec<[f64; 3]>,
    /// Byte offset of column 31 of each atom line.
    atom_at: Vec<usize>,
    /// Line number and atom name (columns 13–16) of each atom.
    atoms: Vec<AtomRef>,
    /// The identity of each atom (model, chain, residue, name, ...).
    idents: Vec<Atom>,
    /// The CONECT records, resolved to atoms.
    conect: Vec<Conect>,
    /// (byte offset of column 29, line number, U11..U23) of each ANISOU record.
    anisou: Vec<(usize, usize, [f64; 6])>,
    /// SCALE1..3 and ORIGX1..3.
    frames: [CrystalRows; 2],
    /// First line of MTRIXn and of REMARK 350 BIOMTn records, if any.
    operators: [Option<usize>; 2],
    /// What `rot assemble` builds copies from, as read.
    pub(crate) records: Records,
    /// The cell, space group and assemblies (CRYST1, REMARK 290 and 350),
    /// or why they cannot be read (only `rot assemble` needs them).
    pub crystal: Result<Crystal, String>,
}

/// The records of a PDB file that describe copies and bonds, kept as
/// byte ranges of the text (lines without their endings) for `rot
/// assemble`, which interprets them.
#[derive(Default)]
pub(crate) struct Records {
    /// Each atom's line.
    pub(crate) atom_lines: Vec<(usize, usize)>,
    /// Per atom: its ANISOU line (the ANISOU record right after it that
    /// names the same atom, columns 7–27).
    pub(crate) anisou_lines: Vec<Option<(usize, usize)>>,
    /// CRYST1, REMARK 350 and REMARK 290 lines, in file order, with their
    /// line numbers.
    pub(crate) other: Vec<(usize, (usize, usize))>,
    /// Where the first ATOM/HETATM or MODEL record starts (the header ends).
    pub(crate) header_end: Option<usize>,
}

/// The three SCALEn or ORIGXn records: (byte offset of column 11, line
/// number, S_n1 S_n2 S_n3 U_n) of each row present.
#[derive(Default)]
struct CrystalRows {
    rows: [Option<(usize, usize, [f64; 4])>; 3],
}

/// The line without its ending (LF or CRLF).
fn body(line: &str) -> &str {
    let l = line.strip_suffix('\n').unwrap_or(line);
    l.strip_suffix('\r').unwrap_or(l)
}

/// Checks that `body` holds columns 1..=`last` as plain text.
fn needs(body: &str, last: usize, n: usize, what: &str, fields: &str) -> Result<(), String> {
    if body.len() < last {
        return Err(format!(
            "line {n}: {what} record ends at column {}; {fields} need columns up to {last}",
            body.len()
        ));
    }
    if !body.is_char_boundary(last) || !body[..last].is_ascii() {
        return Err(format!(
            "line {n}: {what} record has non-ASCII text within columns 1-{last}"
        ));
    }
    Ok(())
}

fn field(body: &str, a: usize, b: usize, n: usize, what: &str) -> Result<f64, String> {
    let s = &body[a..b];
    if s.contains('\r') {
        return Err(format!(
            "line {n}: {what} field {s:?} (columns {}-{b}) holds a carriage return",
            a + 1
        ));
    }
    let v: f64 = s.trim().parse().map_err(|_| {
        format!(
            "line {n}: {what} field {s:?} (columns {}-{b}) is not a number",
            a + 1
        )
    })?;
    finite(v).map_err(|()| {
        format!(
            "line {n}: {what} field {s:?} (columns {}-{b}) is not a finite number",
            a + 1
        )
    })
}

/// Is this line an ATOM or HETATM record?
fn is_atom(line: &str) -> bool {
    let b = line.as_bytes();
    (b.len() >= 4 && b[..4].eq_ignore_ascii_case(b"ATOM"))
        || (b.len() >= 6 && b[..6].eq_ignore_ascii_case(b"HETATM"))
}

/// Finds every value the transform changes.
///
/// # Errors
/// A message naming the line of a malformed or short record.
pub fn parse(text: &str) -> Result<Pdb, String> {
    let mut pdb = Pdb {
        positions: Vec::new(),
        atom_at: Vec::new(),
        atoms: Vec::new(),
        idents: Vec::new(),
        conect: Vec::new(),
        anisou: Vec::new(),
        frames: Default::default(),
        operators: [None; 2],
        records: Records::default(),
        crystal: Err(String::new()),
    };
    let mut offset = 0;
    let mut model = 1;
    let mut conect = Vec::new();
    for (i, line) in text.split_inclusive('\n').enumerate() {
        let n = i + 1;
        let b = body(line);
        let head = b.get(..6).unwrap_or(b).to_ascii_uppercase();
        let span = (offset, offset + b.len());
        if head.starts_with("MODEL") && b.as_bytes().get(5).is_none_or(|c| *c == b' ') {
            pdb.records.header_end.get_or_insert(offset);
            model = model_number(b, n, model)?;
        } else if is_atom(b) {
            pdb.push_atom(b, n, span, model)?;
        } else if head == "ANISOU" {
            pdb.push_anisou(text, b, n, span)?;
        } else if head == "CONECT" {
            conect.push((n, b));
        } else if head == "CRYST1" || head == "REMARK" {
            if head != "REMARK" || matches!(b.get(6..10), Some(" 350" | " 290")) {
                pdb.records.other.push((n, span));
            }
            if head == "REMARK" && b.get(6..10) == Some(" 350") && b.contains("BIOMT") {
                pdb.operators[1].get_or_insert(n);
            }
        } else if head.starts_with("MTRIX") {
            pdb.operators[0].get_or_insert(n);
        } else if let Some((which, row)) = frame_record(&head) {
            let what = head.trim();
            needs(b, 55, n, what, "the matrix and vector (columns 11-55)")?;
            let mut v = [0.0; 4];
            for (k, x) in v.iter_mut().take(3).enumerate() {
                *x = field(b, 10 + 10 * k, 20 + 10 * k, n, what)?;
            }
            v[3] = field(b, 45, 55, n, what)?;
            pdb.frames[which].rows[row] = Some((offset + 10, n, v));
        }
        offset += line.len();
    }
    pdb.crystal = Crystal::from_pdb(text, &pdb.records);
    pdb.conect = resolve_conect(&conect, &pdb.idents);
    Ok(pdb)
}

/// The serial fields of a CONECT record body (columns 7–11, then 12–31 in
/// fields of five), blank ones skipped.
fn conect_serials(b: &str) -> impl Iterator<Item = &str> {
    (0..5)
        .map(move |i| column(b, 6 + 5 * i, 11 + 5 * i))
        .filter(|s| !s.is_empty())
}

/// The CONECT records (line number, body) resolved to atoms by serial
/// (the first atom with each serial), as [`Conect`] describes.
fn resolve_conect(records: &[(usize, &str)], atoms: &[Atom]) -> Vec<Conect> {
    if records.is_empty() {
        return Vec::new();
    }
    let mut by_serial = std::collections::HashMap::new();
    for a in atoms {
        by_serial.entry(a.serial.as_str()).or_insert(a.index);
    }
    records
        .iter()
        .filter_map(|&(line, b)| {
            let mut it = conect_serials(b);
            let atom = *by_serial.get(it.next()?)?;
            let bonded: Vec<usize> = it.filter_map(|s| by_serial.get(s).copied()).collect();
            (!bonded.is_empty()).then_some(Conect { atom, bonded, line })
        })
        .collect()
}

impl Pdb {
    /// An ATOM/HETATM record: line `n`, body `b` at `span` of the text.
    fn push_atom(
        &mut self,
        b: &str,
        n: usize,
        span: (usize, usize),
        model: i64,
    ) -> Result<(), String> {
        self.records.header_end.get_or_insert(span.0);
        self.records.atom_lines.push(span);
        self.records.anisou_lines.push(None);
        needs(b, 54, n, "ATOM/HETATM", "the coordinates (columns 31-54)")?;
        let p = [
            field(b, 30, 38, n, "x")?,
            field(b, 38, 46, n, "y")?,
            field(b, 46, 54, n, "z")?,
        ];
        self.idents
            .push(identity(b, model, p, self.positions.len(), n));
        self.positions.push(p);
        self.atom_at.push(span.0 + 30);
        self.atoms.push(AtomRef {
            line: n,
            name: b[12..16].trim().to_owned(),
        });
        Ok(())
    }

    /// An ANISOU record, the last atom's when it names the same atom.
    fn push_anisou(
        &mut self,
        text: &str,
        b: &str,
        n: usize,
        span: (usize, usize),
    ) -> Result<(), String> {
        needs(b, 70, n, "ANISOU", "the six U values (columns 29-70)")?;
        let mut u = [0.0; 6];
        for (k, v) in u.iter_mut().enumerate() {
            *v = field(b, 28 + 7 * k, 35 + 7 * k, n, "ANISOU")? * 1e-4;
        }
        self.anisou.push((span.0 + 28, n, u));
        if let (Some(&(a, _)), Some(last), Some(atom)) = (
            self.records.atom_lines.last(),
            self.records.anisou_lines.last_mut(),
            self.idents.last_mut(),
        ) {
            if text.get(a + 6..a + 27) == b.get(6..27) && last.is_none() {
                *last = Some(span);
                atom.aniso = Some(u);
            }
        }
        Ok(())
    }
}

/// The serial of a MODEL record (blank: the one after `previous`).
fn model_number(b: &str, n: usize, previous: i64) -> Result<i64, String> {
    let field = column(b, 6, 80);
    if field.is_empty() {
        return Ok(previous + 1);
    }
    field
        .parse()
        .map_err(|_| format!("line {n}: MODEL record with serial {field:?}, not a number"))
}

/// Columns `from..to` (0-based, clipped to the line), trimmed.
fn column(b: &str, from: usize, to: usize) -> &str {
    b.get(from..to.min(b.len())).unwrap_or("").trim()
}

/// The identity of the atom on line `n` (columns 1–54 checked ASCII).
fn identity(b: &str, model: i64, xyz: [f64; 3], index: usize, n: usize) -> Atom {
    let resname = column(b, 17, 20).to_owned();
    let element = element_of(column(b, 76, 78), &b[12..16], &resname);
    let record = if b[..4].eq_ignore_ascii_case("ATOM") {
        "ATOM"
    } else {
        "HETATM"
    };
    Atom {
        model,
        record: record.to_owned(),
        serial: column(b, 6, 11).to_owned(),
        occupancy: number(column(b, 54, 60)),
        b_iso: number(column(b, 60, 66)),
        aniso: None,
        chain: column(b, 21, 22).to_owned(),
        label_chain: column(b, 21, 22).to_owned(),
        resnum: column(b, 22, 26).to_owned(),
        icode: column(b, 26, 27).to_owned(),
        name: column(b, 12, 16).to_owned(),
        altloc: column(b, 16, 17).to_owned(),
        polymer: is_polymer(Some(record), &resname),
        resname,
        element,
        xyz,
        index,
        line: n,
    }
}

fn frame_record(rec: &str) -> Option<(usize, usize)> {
    let which = match rec.get(..5)? {
        "SCALE" => 0,
        "ORIGX" => 1,
        _ => return None,
    };
    let row = match rec.get(5..6)? {
        "1" => 0,
        "2" => 1,
        "3" => 2,
        _ => return None,
    };
    Some((which, row))
}

impl Parsed for Pdb {
    fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }

    fn atom(&self, i: usize) -> AtomRef {
        self.atoms[i].clone()
    }

    fn atoms(&self) -> &[Atom] {
        &self.idents
    }

    fn conect(&self) -> &[Conect] {
        &self.conect
    }

    fn untouched(&self) -> Vec<(String, usize)> {
        ["MTRIXn", "REMARK 350 BIOMTn"]
            .iter()
            .zip(self.operators)
            .filter_map(|(w, l)| Some(((*w).to_owned(), l?)))
            .collect()
    }

    fn edits(&self, new: &[[f64; 3]], r: &Matrix3<f64>, t: Vec3<f64>) -> Result<Vec<Edit>, String> {
        let mut edits = Vec::with_capacity(new.len() + self.anisou.len() + 6);
        self.coordinate_edits(new, &mut edits)?;
        self.anisou_edits(r, &mut edits)?;
        for frame in &self.frames {
            frame.edits(r, t, &mut edits)?;
        }
        Ok(edits)
    }
}

impl Pdb {
    /// The `%8.3f` fields of the atoms whose coordinates change.
    fn coordinate_edits(&self, new: &[[f64; 3]], edits: &mut Vec<Edit>) -> Result<(), String> {
        for (k, (p, at)) in new.iter().zip(&self.atom_at).enumerate() {
            for (i, x) in p.iter().enumerate() {
                if *x == self.positions[k][i] {
                    continue; // an unchanged value keeps its text (and sign)
                }
                let text = fixed(*x, 8, 3).ok_or_else(|| {
                    format!(
                        "{}: coordinate {} does not fit the PDB %8.3f field (-999.999 to \
                         9999.999 Å); the output keeps the input's format, so move the \
                         structure less far (--translate) or give it as mmCIF",
                        self.atoms[k],
                        crate::forms::fmt_msg(*x)
                    )
                })?;
                let start = at + 8 * i;
                edits.push(Edit {
                    start,
                    end: start + 8,
                    text,
                });
            }
        }
        Ok(())
    }

    /// The ANISOU values that change under rotation `r`.
    fn anisou_edits(&self, r: &Matrix3<f64>, edits: &mut Vec<Edit>) -> Result<(), String> {
        for (at, n, u) in &self.anisou {
            let u2 = rotate_tensor(r, *u);
            for (i, v) in u2.iter().enumerate() {
                if *v == u[i] {
                    continue;
                }
                let text = fixed(v * 1e4, 7, 0).ok_or_else(|| {
                    format!(
                        "line {n}: ANISOU value {} does not fit its 7 columns",
                        crate::forms::fmt_msg(v * 1e4)
                    )
                })?;
                let start = at + 7 * i;
                edits.push(Edit {
                    start,
                    end: start + 7,
                    text,
                });
            }
        }
        Ok(())
    }
}

impl CrystalRows {
    /// The rows of a complete SCALEn/ORIGXn set that change when the
    /// coordinates move by x' = R x + t (absent or incomplete sets are left
    /// alone).
    fn edits(&self, r: &Matrix3<f64>, t: Vec3<f64>, edits: &mut Vec<Edit>) -> Result<(), String> {
        let rows: Vec<_> = self.rows.iter().flatten().collect();
        if rows.len() != 3 {
            return Ok(());
        }
        let s = Matrix3::from_rows(core::array::from_fn(|i| {
            [rows[i].2[0], rows[i].2[1], rows[i].2[2]]
        }));
        let u = Vec3::new(rows[0].2[3], rows[1].2[3], rows[2].2[3]);
        let (s2, u2) = reframe(&s, u, r, t);
        for (i, (at, n, old)) in rows.iter().enumerate() {
            let new_row = [s2.m[i][0], s2.m[i][1], s2.m[i][2], u2[i]];
            if new_row == *old {
                continue; // an unchanged row keeps its text
            }
            let too_large = |x: f64| {
                format!(
                    "line {n}: SCALE/ORIGX value {} does not fit its 10 columns",
                    crate::forms::fmt_msg(x)
                )
            };
            let mut text = String::with_capacity(45);
            for x in &new_row[..3] {
                text.push_str(&fixed(*x, 10, 6).ok_or_else(|| too_large(*x))?);
            }
            text.push_str("     ");
            text.push_str(&fixed(u2[i], 10, 5).ok_or_else(|| too_large(u2[i]))?);
            edits.push(Edit {
                start: *at,
                end: at + 45,
                text,
            });
        }
        Ok(())
    }
}
