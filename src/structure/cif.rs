//! mmCIF: `_atom_site.Cartn_x/y/z`, `_atom_site_anisotrop.U[i][j]` (or
//! `B[i][j]`), and in every data block `_atom_sites.fract_transf_matrix[i][j]`
//! / `_vector[i]` and `_atom_sites.Cartn_transf_matrix[i][j]` / `_vector[i]`.
//! A small tokenizer (quotes, `;` text fields, comments) finds the value
//! tokens; each is rewritten in its own place, padded to keep the columns
//! aligned. Coordinates are written with the most decimals any of the
//! atom's three had, and at least 3; tensor elements with at least 4.

use super::atoms::{element_from_name, is_polymer, Atom};
use super::{finite, reframe, rotate_tensor, AtomRef, Edit, Parsed};
use rotcore::{Matrix3, Vec3};

/// A value token: byte range, the run of spaces after it and its line.
#[derive(Clone, Copy, Debug)]
pub struct Tok {
    /// Byte offset of the token.
    pub start: usize,
    /// Byte offset after it.
    pub end: usize,
    /// Spaces (not newlines) after the token.
    pad: usize,
    /// Line number (from 1).
    pub(crate) line: usize,
}

/// A parsed mmCIF file.
pub struct Cif {
    positions: Vec<[f64; 3]>,
    /// The three coordinate tokens of each atom and the decimals to write.
    coords: Vec<([Tok; 3], usize)>,
    /// The identity of each atom.
    idents: Vec<Atom>,
    /// The six tensor tokens, the decimals to write, and U11..U23.
    aniso: Vec<([Tok; 6], usize, [f64; 6])>,
    /// The crystal frames of every data block.
    frames: Vec<CrystalFrame>,
    /// Operator categories left untouched, with their first line.
    operators: Vec<(String, usize)>,
}

/// Which matrix a [`CrystalFrame`] holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum FrameKind {
    /// `fract_transf`: fractional = S x + u.
    Fractional,
    /// `Cartn_transf`: x = C f + c.
    Cartesian,
}

/// One `_atom_sites` matrix and vector of a data block, with their tokens.
#[derive(Clone, Copy)]
struct CrystalFrame {
    kind: FrameKind,
    m: Matrix3<f64>,
    v: Vec3<f64>,
    m_tok: [[Option<(Tok, usize)>; 3]; 3],
    v_tok: [Option<(Tok, usize)>; 3],
}

impl CrystalFrame {
    const fn new(kind: FrameKind) -> Self {
        Self {
            kind,
            m: Matrix3::IDENTITY,
            v: Vec3::ZERO,
            m_tok: [[None; 3]; 3],
            v_tok: [None; 3],
        }
    }
    fn complete(&self) -> bool {
        self.m_tok.iter().flatten().all(Option::is_some)
    }
}

/// Whitespace between tokens on a line (every ASCII space character but
/// the newline, so a form feed can never start an empty token).
const fn is_space(c: u8) -> bool {
    matches!(c, b' ' | b'\t' | b'\r' | 0x0b | 0x0c)
}

/// The tokens of a CIF text (quotes and `;` text fields included in each
/// token's range; comments dropped).
///
/// # Errors
/// A message for an unterminated quote or text field.
pub fn tokenize(text: &str) -> Result<Vec<(Tok, &str)>, String> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let mut line = 1;
    let mut line_start = true;
    while i < b.len() {
        let c = b[i];
        if c == b'\n' {
            line_start = true;
            line += 1;
            i += 1;
            continue;
        }
        if is_space(c) {
            line_start = false;
            i += 1;
            continue;
        }
        let start = i;
        let first_line = line;
        if line_start && c == b';' {
            // Text field: up to a line that starts with ';'.
            let close = text[i + 1..]
                .find("\n;")
                .ok_or_else(|| format!("line {line}: a text field (;) that is never closed"))?;
            let end = i + 1 + close + 2;
            line += text[i..end].matches('\n').count();
            i = end;
        } else if c == b'#' {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
            continue;
        } else if c == b'\'' || c == b'"' {
            let mut j = i + 1;
            while j < b.len()
                && !(b[j] == c && (j + 1 == b.len() || b[j + 1].is_ascii_whitespace()))
                && b[j] != b'\n'
            {
                j += 1;
            }
            i = (j + 1).min(b.len());
            if b.get(i - 1) == Some(&b'\n') {
                // An unterminated quote ends at the line end, which is kept.
                i -= 1;
            }
        } else {
            while i < b.len() && !is_space(b[i]) && b[i] != b'\n' {
                i += 1;
            }
        }
        line_start = false;
        // Spaces only: a tab after a value is kept as it is.
        let mut pad = 0;
        while i + pad < b.len() && b[i + pad] == b' ' {
            pad += 1;
        }
        out.push((
            Tok {
                start,
                end: i,
                pad,
                line: first_line,
            },
            &text[start..i],
        ));
    }
    Ok(out)
}

pub(crate) fn is_reserved(t: &str) -> bool {
    let l = t.to_ascii_lowercase();
    l == "loop_"
        || l.starts_with("data_")
        || l.starts_with("save_")
        || l == "global_"
        || l == "stop_"
}

/// The value of a numeric token (a standard uncertainty `(n)` ignored).
fn number(t: &str) -> Option<f64> {
    let core = t.split('(').next()?;
    core.parse().ok()
}

/// A finite number from token `t`, or a message naming its line.
fn value(tok: Tok, t: &str, what: &str) -> Result<f64, String> {
    let x = number(t).ok_or_else(|| {
        format!(
            "line {}: {what} {} is not a number",
            tok.line,
            crate::forms::show(t)
        )
    })?;
    finite(x).map_err(|()| {
        format!(
            "line {}: {what} {} is not a finite number",
            tok.line,
            crate::forms::show(t)
        )
    })
}

const ANISO: [&str; 6] = ["[1][1]", "[2][2]", "[3][3]", "[1][2]", "[1][3]", "[2][3]"];

/// The `[i][j]` (or `[i]`) indices at the end of a tag, each 1..=3.
fn indices(rest: &str) -> Vec<usize> {
    rest.trim_end_matches(']')
        .split("][")
        .filter_map(|d| d.parse().ok())
        .filter(|d| (1..=3).contains(d))
        .collect()
}

/// Finds every value the transform changes.
///
/// # Errors
/// A message naming the line for malformed loops, an incomplete or
/// non-looped atom table, non-numeric or non-finite values, an unclosed
/// text field.
pub fn parse(text: &str) -> Result<Cif, String> {
    let toks = tokenize(text)?;
    let mut cif = Cif {
        positions: Vec::new(),
        coords: Vec::new(),
        idents: Vec::new(),
        aniso: Vec::new(),
        frames: Vec::new(),
        operators: Vec::new(),
    };
    let mut block = [
        CrystalFrame::new(FrameKind::Fractional),
        CrystalFrame::new(FrameKind::Cartesian),
    ];
    let mut k = 0;
    while k < toks.len() {
        let (tok, t) = toks[k];
        if t.as_bytes()
            .get(..5)
            .is_some_and(|p| p.eq_ignore_ascii_case(b"data_"))
        {
            cif.frames.extend(block.iter().filter(|f| f.complete()));
            block = [
                CrystalFrame::new(FrameKind::Fractional),
                CrystalFrame::new(FrameKind::Cartesian),
            ];
            k += 1;
            continue;
        }
        if t.eq_ignore_ascii_case("loop_") {
            let mut tags = Vec::new();
            k += 1;
            while k < toks.len() && toks[k].1.starts_with('_') {
                tags.push(toks[k].1.to_ascii_lowercase());
                k += 1;
            }
            let vstart = k;
            while k < toks.len() && !toks[k].1.starts_with('_') && !is_reserved(toks[k].1) {
                k += 1;
            }
            let values = &toks[vstart..k];
            if tags.is_empty() {
                continue;
            }
            let head_line = toks[vstart - tags.len()].0.line;
            if !values.len().is_multiple_of(tags.len()) {
                return Err(format!(
                    "line {head_line}: loop has {} values for {} tags",
                    values.len(),
                    tags.len()
                ));
            }
            loop_values(&mut cif, &tags, values, head_line)?;
            note_operators(&mut cif, &tags, head_line);
            continue;
        }
        if t.starts_with('_') {
            let tag = t.to_ascii_lowercase();
            if tag.starts_with("_atom_site.cartn_") {
                return Err(format!(
                    "line {}: {t} is not in a loop; the atom table (_atom_site) must be looped",
                    tok.line
                ));
            }
            note_operators(&mut cif, std::slice::from_ref(&tag), tok.line);
            let Some(&(vtok, v)) = toks.get(k + 1) else {
                break;
            };
            for (f, name) in block.iter_mut().zip(["fract_transf", "cartn_transf"]) {
                if let Some(rest) = tag.strip_prefix(&format!("_atom_sites.{name}_matrix[")) {
                    if let [i, j] = indices(rest)[..] {
                        f.m.m[i - 1][j - 1] = value(vtok, v, t)?;
                        f.m_tok[i - 1][j - 1] = Some((vtok, decimals(v)));
                    }
                } else if let Some(rest) = tag.strip_prefix(&format!("_atom_sites.{name}_vector["))
                {
                    if let [i] = indices(rest)[..] {
                        f.v[i - 1] = value(vtok, v, t)?;
                        f.v_tok[i - 1] = Some((vtok, decimals(v)));
                    }
                }
            }
            k += 2;
            continue;
        }
        k += 1;
    }
    cif.frames.extend(block.iter().filter(|f| f.complete()));
    Ok(cif)
}

/// Records an operator category (NCS or assembly) that is not rewritten.
fn note_operators(cif: &mut Cif, tags: &[String], line: usize) {
    for cat in ["_pdbx_struct_oper_list.", "_struct_ncs_oper."] {
        let name = cat.trim_end_matches('.');
        if tags
            .iter()
            .any(|t| t.starts_with(cat) && t.contains("matrix"))
            && !cif.operators.iter().any(|(w, _)| w == name)
        {
            cif.operators.push((name.to_owned(), line));
        }
    }
}

/// Reads the coordinates and tensors of one loop.
fn loop_values(
    cif: &mut Cif,
    tags: &[String],
    values: &[(Tok, &str)],
    head_line: usize,
) -> Result<(), String> {
    let col = |name: &str| tags.iter().position(|t| t == name);
    let xyz = ["x", "y", "z"].map(|c| col(&format!("_atom_site.cartn_{c}")));
    if tags.iter().any(|t| t.starts_with("_atom_site.")) {
        if let Some(c) = xyz.iter().position(Option::is_none) {
            return Err(format!(
                "line {head_line}: the _atom_site loop has no _atom_site.Cartn_{} column",
                ["x", "y", "z"][c]
            ));
        }
    }
    if let [Some(x), Some(y), Some(z)] = xyz {
        let ident = Columns::new(&col);
        cif.positions.reserve(values.len() / tags.len());
        for row in values.chunks(tags.len()) {
            let mut p = [0.0; 3];
            let mut tk = [row[0].0; 3];
            let mut dec = 3;
            for (i, c) in [x, y, z].into_iter().enumerate() {
                let (tok, s) = row[c];
                p[i] = value(tok, s, "coordinate")?;
                tk[i] = tok;
                dec = dec.max(decimals(s));
            }
            let atom = ident.atom(row, p, cif.positions.len())?;
            cif.idents.push(atom);
            cif.positions.push(p);
            cif.coords.push((tk, dec));
        }
    }
    let aniso: Vec<Option<usize>> = ANISO
        .iter()
        .map(|s| {
            col(&format!("_atom_site_anisotrop.u{s}"))
                .or_else(|| col(&format!("_atom_site_anisotrop.b{s}")))
        })
        .collect();
    let present = aniso.iter().filter(|c| c.is_some()).count();
    if present > 0 && present < 6 {
        return Err(format!(
            "line {head_line}: the _atom_site_anisotrop loop has {present} of the six tensor \
             elements U[i][j] (or B[i][j]); all six are needed to rotate it"
        ));
    }
    if present == 6 {
        let cols: Vec<usize> = aniso.into_iter().flatten().collect();
        for row in values.chunks(tags.len()) {
            let mut u = [0.0; 6];
            let mut tk = [row[0].0; 6];
            let mut dec = 4;
            for (i, c) in cols.iter().enumerate() {
                let (tok, s) = row[*c];
                u[i] = value(tok, s, "tensor element")?;
                tk[i] = tok;
                dec = dec.max(decimals(s));
            }
            cif.aniso.push((tk, dec, u));
        }
    }
    Ok(())
}

/// A CIF value without its quotes; `.` and `?` are empty.
fn unquote(v: &str) -> &str {
    let b = v.as_bytes();
    if b.len() >= 2 && (b[0] == b'\'' || b[0] == b'"') && b[b.len() - 1] == b[0] {
        &v[1..v.len() - 1]
    } else if v == "." || v == "?" {
        ""
    } else {
        v
    }
}

/// The identity columns of an `_atom_site` loop: the author's items where
/// present, else the label items.
struct Columns {
    chain: Option<usize>,
    resnum: Option<usize>,
    name: Option<usize>,
    resname: Option<usize>,
    icode: Option<usize>,
    altloc: Option<usize>,
    element: Option<usize>,
    model: Option<usize>,
    record: Option<usize>,
}

impl Columns {
    fn new(col: &dyn Fn(&str) -> Option<usize>) -> Self {
        let item = |n: &str| col(&format!("_atom_site.{n}"));
        let pick = |a: &str, b: &str| item(a).or_else(|| item(b));
        Self {
            chain: pick("auth_asym_id", "label_asym_id"),
            resnum: pick("auth_seq_id", "label_seq_id"),
            name: pick("auth_atom_id", "label_atom_id"),
            resname: pick("auth_comp_id", "label_comp_id"),
            icode: item("pdbx_pdb_ins_code"),
            altloc: item("label_alt_id"),
            element: item("type_symbol"),
            model: item("pdbx_pdb_model_num"),
            record: item("group_pdb"),
        }
    }

    /// The atom of one row.
    fn atom(&self, row: &[(Tok, &str)], xyz: [f64; 3], index: usize) -> Result<Atom, String> {
        let line = row[0].0.line;
        let get = |c: Option<usize>| c.map_or("", |c| unquote(row[c].1)).to_owned();
        let model = match self.model {
            None => 1,
            Some(c) => unquote(row[c].1)
                .parse()
                .map_err(|_| format!("line {line}: model number {:?} is not a number", row[c].1))?,
        };
        let (resname, name) = (get(self.resname), get(self.name));
        let element = match get(self.element) {
            e if e.is_empty() => element_from_name(&format!(" {name}"), &resname),
            e => e.to_ascii_uppercase(),
        };
        let record = self.record.map(|c| unquote(row[c].1));
        Ok(Atom {
            model,
            chain: get(self.chain),
            resnum: get(self.resnum),
            icode: get(self.icode),
            altloc: get(self.altloc),
            polymer: is_polymer(record, &resname),
            name,
            resname,
            element,
            xyz,
            index,
            line,
        })
    }
}

/// The decimal places a number token is written with: digits after the
/// point, less the exponent (`1.5e1` has 0, `25E-3` has 3).
pub(crate) fn decimals(s: &str) -> usize {
    let core = s.split('(').next().unwrap_or(s);
    let (mantissa, exp) = match core.find(['e', 'E']) {
        Some(i) => (&core[..i], core[i + 1..].parse::<i64>().unwrap_or(0)),
        None => (core, 0),
    };
    let digits = mantissa.split_once('.').map_or(0, |(_, d)| {
        d.chars().take_while(char::is_ascii_digit).count()
    });
    let d = i64::try_from(digits).unwrap_or(0) - exp;
    usize::try_from(d.clamp(0, 30)).unwrap_or(0)
}

/// Rewrites one token with `decimals` places, keeping the column: the new
/// text takes the token's width plus the spaces after it, leaving at least
/// one space where there was one. A value equal to `old` keeps its text
/// (`-0.000`, `1.5`, `2.00e0` stay as written).
fn edit(tok: Tok, decimals: usize, x: f64, old: f64) -> Option<Edit> {
    if x == old {
        return None;
    }
    let s = super::decimal(x, decimals);
    let width = tok.end - tok.start;
    let room = width + tok.pad;
    let keep_space = usize::from(tok.pad > 0);
    let text = if s.len() + keep_space <= room {
        format!("{s:<room$}")
    } else {
        format!("{s}{}", " ".repeat(keep_space))
    };
    Some(Edit {
        start: tok.start,
        end: tok.end + tok.pad,
        text,
    })
}

impl Parsed for Cif {
    fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }

    fn atom(&self, i: usize) -> AtomRef {
        AtomRef {
            line: self.coords[i].0[0].line,
            name: String::new(),
        }
    }

    fn atoms(&self) -> &[Atom] {
        &self.idents
    }

    fn untouched(&self) -> Vec<(String, usize)> {
        self.operators.clone()
    }

    fn edits(&self, new: &[[f64; 3]], r: &Matrix3<f64>, t: Vec3<f64>) -> Result<Vec<Edit>, String> {
        let mut edits = Vec::with_capacity(3 * new.len());
        for ((p, (toks, dec)), old) in new.iter().zip(&self.coords).zip(&self.positions) {
            for i in 0..3 {
                edits.extend(edit(toks[i], *dec, p[i], old[i]));
            }
        }
        for (toks, dec, u) in &self.aniso {
            let u2 = rotate_tensor(r, *u);
            for i in 0..6 {
                edits.extend(edit(toks[i], *dec, u2[i], u[i]));
            }
        }
        for f in &self.frames {
            let (m2, v2) = match f.kind {
                FrameKind::Fractional => reframe(&f.m, f.v, r, t),
                FrameKind::Cartesian => (r.mul_mat(&f.m), r.mul_vec(f.v) + t),
            };
            let vec_dec = if f.kind == FrameKind::Fractional {
                5
            } else {
                3
            };
            for i in 0..3 {
                for j in 0..3 {
                    if let Some((tok, d)) = f.m_tok[i][j] {
                        let x = finite(m2.m[i][j]).map_err(|()| non_finite(tok))?;
                        edits.extend(edit(tok, d.max(6), x, f.m.m[i][j]));
                    }
                }
                if let Some((tok, d)) = f.v_tok[i] {
                    let x = finite(v2[i]).map_err(|()| non_finite(tok))?;
                    edits.extend(edit(tok, d.max(vec_dec), x, f.v[i]));
                }
            }
        }
        Ok(edits)
    }
}

fn non_finite(tok: Tok) -> String {
    format!(
        "line {}: the new crystal-frame value is not finite",
        tok.line
    )
}
