//! mmCIF for `rot assemble`: a small reader of the first data block
//! (categories as tables of value tokens, loops and single items), the
//! atoms (first model), `_pdbx_struct_assembly_gen` +
//! `_pdbx_struct_oper_list`, `_space_group_symop.operation_xyz` /
//! `_symmetry_equiv.pos_as_xyz` with `_cell`; writers that replace the
//! `_atom_site` loop (and `_atom_site_anisotrop`, tensors rotated) by the
//! copies (every other category kept) or build one from PDB records.

use super::pdb;
use super::{expr, fixed3, write_copies, Assembly, Model, Names, Operator, Part, Placed};
use crate::error::{Error, Result};
use rotcore::{SymOp, UnitCell};
use std::io::Write;

/// A token: byte range in the text (quotes and `;` fields included).
#[derive(Clone, Copy, Debug)]
struct Tok {
    start: u32,
    end: u32,
}

/// One category: its tags (lower case) and values, row-major.
struct Table {
    tags: Vec<String>,
    /// The tags as written (loops only).
    tag_toks: Vec<Tok>,
    values: Vec<Tok>,
    is_loop: bool,
    /// Byte range from `loop_` (or the first tag) to the end of the last value.
    span: (usize, usize),
}

impl Table {
    fn rows(&self) -> usize {
        self.values.len() / self.tags.len().max(1)
    }
    /// The column of `_category.name`.
    fn col(&self, name: &str) -> Option<usize> {
        self.tags
            .iter()
            .position(|t| t.split_once('.').map(|x| x.1) == Some(name))
    }
}

/// The tables of the first data block.
struct Doc<'a> {
    text: &'a str,
    tables: Vec<Table>,
}

fn tokenize(text: &str) -> std::result::Result<Vec<Tok>, String> {
    if u32::try_from(text.len()).is_err() {
        return Err("file too large for the mmCIF reader (4 GiB)".into());
    }
    let toks = crate::structure::cif::tokenize(text)?;
    #[allow(clippy::cast_possible_truncation)]
    Ok(toks
        .into_iter()
        .map(|(t, _)| Tok {
            start: t.start as u32,
            end: t.end as u32,
        })
        .collect())
}

impl<'a> Doc<'a> {
    fn raw(&self, t: Tok) -> &'a str {
        &self.text[t.start as usize..t.end as usize]
    }
    /// The value: quotes and `;` delimiters removed; `None` for `.` and `?`.
    fn value(&self, t: Tok) -> Option<&'a str> {
        let r = self.raw(t);
        let b = r.as_bytes();
        if r == "." || r == "?" {
            return None;
        }
        Some(match b[0] {
            b'\'' | b'"' if b.len() >= 2 => &r[1..r.len() - 1],
            b';' => r[1..r.len() - 2].trim_matches(['\r', '\n']),
            _ => r,
        })
    }

    fn parse(text: &'a str) -> std::result::Result<Self, String> {
        let toks = tokenize(text)?;
        let mut doc = Doc {
            text,
            tables: Vec::new(),
        };
        let kind = |r: &str| -> u8 {
            let l = r.as_bytes();
            if l.first() == Some(&b'_') {
                1
            } else if r.eq_ignore_ascii_case("loop_")
                || r.get(..5).is_some_and(|p| p.eq_ignore_ascii_case("data_"))
                || r.get(..5).is_some_and(|p| p.eq_ignore_ascii_case("save_"))
                || r.eq_ignore_ascii_case("stop_")
                || r.eq_ignore_ascii_case("global_")
            {
                2
            } else {
                0
            }
        };
        let mut blocks = 0;
        let mut single: Vec<(String, Table)> = Vec::new();
        let mut i = 0;
        while i < toks.len() {
            let r = doc.raw(toks[i]);
            match kind(r) {
                2 if r.get(..5).is_some_and(|p| p.eq_ignore_ascii_case("data_")) => {
                    blocks += 1;
                    if blocks > 1 {
                        break;
                    }
                    i += 1;
                }
                2 if r.eq_ignore_ascii_case("loop_") => {
                    let start = toks[i].start as usize;
                    i += 1;
                    let mut tags = Vec::new();
                    let t0 = i;
                    while i < toks.len() && kind(doc.raw(toks[i])) == 1 {
                        tags.push(doc.raw(toks[i]).to_ascii_lowercase());
                        i += 1;
                    }
                    let tag_toks = toks[t0..i].to_vec();
                    let v0 = i;
                    while i < toks.len() && kind(doc.raw(toks[i])) == 0 {
                        i += 1;
                    }
                    if tags.is_empty() || (i - v0) % tags.len() != 0 {
                        return Err(format!(
                            "loop of {} has {} values, not a multiple of its {} tags",
                            tags.first().map_or("?", String::as_str),
                            i - v0,
                            tags.len()
                        ));
                    }
                    let end = if i > v0 {
                        toks[i - 1].end as usize
                    } else {
                        start
                    };
                    doc.tables.push(Table {
                        tags,
                        tag_toks,
                        values: toks[v0..i].to_vec(),
                        is_loop: true,
                        span: (start, end),
                    });
                }
                1 => {
                    let tag = r.to_ascii_lowercase();
                    let v = toks
                        .get(i + 1)
                        .filter(|t| kind(doc.raw(**t)) == 0)
                        .ok_or_else(|| format!("{tag} has no value"))?;
                    let cat = tag.split('.').next().unwrap_or(&tag).to_owned();
                    let span = (toks[i].start as usize, v.end as usize);
                    match single.iter_mut().find(|(c, _)| *c == cat) {
                        Some((_, t)) => {
                            t.tags.push(tag);
                            t.values.push(*v);
                            t.span.1 = span.1;
                        }
                        None => single.push((
                            cat,
                            Table {
                                tags: vec![tag],
                                tag_toks: Vec::new(),
                                values: vec![*v],
                                is_loop: false,
                                span,
                            },
                        )),
                    }
                    i += 2;
                }
                _ => i += 1,
            }
        }
        doc.tables.extend(single.into_iter().map(|(_, t)| t));
        Ok(doc)
    }

    /// The table holding `tag` (either `_cat.item` or `_cat_item` spelling)
    /// and the column.
    fn find(&self, tag: &str) -> Option<(&Table, usize)> {
        let norm = |s: &str| s.to_ascii_lowercase().replace('.', "_");
        let want = norm(tag);
        self.tables
            .iter()
            .find_map(|t| t.tags.iter().position(|x| norm(x) == want).map(|c| (t, c)))
    }
    fn table(&self, tag: &str) -> Option<&Table> {
        self.find(tag).map(|(t, _)| t)
    }
    fn get(&self, t: &Table, row: usize, col: usize) -> Option<&'a str> {
        self.value(t.values[row * t.tags.len() + col])
    }
    fn number(&self, tag: &str) -> Option<f64> {
        let (t, c) = self.find(tag)?;
        let v = self.get(t, 0, c)?;
        v.split('(').next()?.parse().ok()
    }
}

/// What the writer needs from the input.
pub struct Source<'a> {
    doc: Doc<'a>,
    /// Index of the `_atom_site` table.
    atom_site: usize,
    /// Rows of the first model.
    rows: Vec<u32>,
    /// Columns to replace: id, x, y, z, label_asym_id, auth_asym_id.
    cols: [Option<usize>; 6],
    /// Loops left out of the output.
    removed: Vec<(usize, usize)>,
    /// The `_atom_site_anisotrop` loop, written again for the copies.
    aniso: Option<Aniso>,
}

/// The `_atom_site_anisotrop` loop: which of its rows belongs to each atom
/// (by `id`), and the columns that change.
struct Aniso {
    table: usize,
    /// Per source atom: its anisotrop row.
    row_of: Vec<Option<u32>>,
    id: usize,
    /// U11, U22, U33, U12, U13, U23 (or the B equivalents).
    u: [usize; 6],
    label: Option<usize>,
    auth: Option<usize>,
}

const TENSOR: [&str; 6] = ["[1][1]", "[2][2]", "[3][3]", "[1][2]", "[1][3]", "[2][3]"];

/// Finds the anisotrop loop and matches its rows to the atoms.
fn aniso_of(doc: &Doc<'_>, atom_site: usize, rows: &[u32], id_col: Option<usize>) -> Option<Aniso> {
    let table = doc
        .tables
        .iter()
        .position(|t| t.is_loop && t.tags.iter().any(|x| x == "_atom_site_anisotrop.id"))?;
    let t = &doc.tables[table];
    let col = |n: &str| {
        t.tags
            .iter()
            .position(|x| *x == format!("_atom_site_anisotrop.{n}"))
    };
    let u = ["u", "b"].iter().find_map(|letter| {
        let c: Option<Vec<usize>> = TENSOR
            .iter()
            .map(|e| col(&format!("{letter}{e}")))
            .collect();
        c.map(|c| [c[0], c[1], c[2], c[3], c[4], c[5]])
    })?;
    let id = col("id")?;
    let by_id: std::collections::HashMap<&str, u32> = (0..t.rows())
        .filter_map(|r| doc.get(t, r, id).map(|v| (v, r as u32)))
        .collect();
    let a = &doc.tables[atom_site];
    let id_col = id_col?;
    let row_of = rows
        .iter()
        .map(|&r| {
            doc.get(a, r as usize, id_col)
                .and_then(|v| by_id.get(v).copied())
        })
        .collect();
    Some(Aniso {
        table,
        row_of,
        id,
        u,
        label: col("pdbx_label_asym_id"),
        auth: col("pdbx_auth_asym_id"),
    })
}

fn cell_of(doc: &Doc<'_>) -> std::result::Result<Option<UnitCell<f64>>, String> {
    let names = [
        "length_a",
        "length_b",
        "length_c",
        "angle_alpha",
        "angle_beta",
        "angle_gamma",
    ];
    let v: Vec<Option<f64>> = names
        .iter()
        .map(|n| doc.number(&format!("_cell.{n}")))
        .collect();
    if v.iter().all(Option::is_none) {
        return Ok(None);
    }
    let v: Vec<f64> = v
        .into_iter()
        .collect::<Option<_>>()
        .ok_or_else(|| "_cell is incomplete".to_owned())?;
    if v[..3] == [1.0, 1.0, 1.0] {
        return Ok(None);
    }
    UnitCell::try_new(v[0], v[1], v[2], v[3], v[4], v[5])
        .map(Some)
        .map_err(|e| format!("_cell: {e}"))
}

fn oper_list(doc: &Doc<'_>) -> std::result::Result<Vec<Operator>, String> {
    let Some(t) = doc.table("_pdbx_struct_oper_list.id") else {
        return Ok(Vec::new());
    };
    let id = t.col("id").ok_or("_pdbx_struct_oper_list.id is missing")?;
    let mut cols = [[0usize; 4]; 3];
    for (i, row) in cols.iter_mut().enumerate() {
        for (j, c) in row.iter_mut().enumerate() {
            let tag = if j < 3 {
                format!("_pdbx_struct_oper_list.matrix[{}][{}]", i + 1, j + 1)
            } else {
                format!("_pdbx_struct_oper_list.vector[{}]", i + 1)
            };
            *c = t
                .tags
                .iter()
                .position(|x| *x == tag)
                .ok_or_else(|| format!("{tag} is missing"))?;
        }
    }
    let mut ops = Vec::new();
    for r in 0..t.rows() {
        let name = doc.get(t, r, id).unwrap_or("?").to_owned();
        let mut m = [[0.0; 4]; 3];
        for i in 0..3 {
            for j in 0..4 {
                let v = doc.get(t, r, cols[i][j]).unwrap_or("");
                m[i][j] = v
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        format!("_pdbx_struct_oper_list {name}: {v:?} is not a number")
                    })?;
            }
        }
        ops.push(Operator::from_rows(name, m));
    }
    Ok(ops)
}

fn assemblies(doc: &Doc<'_>) -> std::result::Result<Vec<Assembly>, String> {
    let Some(t) = doc.table("_pdbx_struct_assembly_gen.oper_expression") else {
        return Ok(Vec::new());
    };
    let table = oper_list(doc)?;
    let (ia, ie, il) = (
        t.col("assembly_id")
            .ok_or("_pdbx_struct_assembly_gen.assembly_id is missing")?,
        t.col("oper_expression")
            .ok_or("oper_expression is missing")?,
        t.col("asym_id_list")
            .ok_or("_pdbx_struct_assembly_gen.asym_id_list is missing")?,
    );
    let mut out: Vec<Assembly> = Vec::new();
    for r in 0..t.rows() {
        let id = doc.get(t, r, ia).unwrap_or("?").to_owned();
        let e = doc.get(t, r, ie).unwrap_or("");
        let groups = expr::parse_expression(e)?;
        let ops = expr::combine(&groups, &table).map_err(|x| format!("assembly {id}: {x}"))?;
        let chains = doc
            .get(t, r, il)
            .unwrap_or("")
            .split(',')
            .map(str::trim)
            .filter(|c| !c.is_empty())
            .map(str::to_owned)
            .collect();
        let part = Part { ops, chains };
        match out.iter_mut().find(|a| a.id == id) {
            Some(a) => a.parts.push(part),
            None => out.push(Assembly {
                id,
                parts: vec![part],
            }),
        }
    }
    Ok(out)
}

/// The space-group operators: the file's list (`_space_group_symop`,
/// `_symmetry_equiv`), else the group named by its H-M or Hall symbol.
fn symmetry(
    doc: &Doc<'_>,
    cell: Option<&UnitCell<f64>>,
) -> std::result::Result<Vec<Operator>, String> {
    let list = [
        "_space_group_symop.operation_xyz",
        "_symmetry_equiv.pos_as_xyz",
        "_symmetry_equiv_pos_as_xyz",
        "_space_group_symop_operation_xyz",
    ]
    .iter()
    .find_map(|tag| doc.find(tag));
    let symbol = [
        "_symmetry.space_group_name_H-M",
        "_space_group.name_H-M_alt",
        "_symmetry_space_group_name_H-M",
        "_space_group.name_Hall",
        "_symmetry.space_group_name_Hall",
        "_symmetry_space_group_name_Hall",
    ]
    .iter()
    .find_map(|tag| doc.find(tag).and_then(|(t, c)| doc.get(t, 0, c)))
    .filter(|s| !s.trim().is_empty());
    let cell = match (list, symbol, cell) {
        (None, None, _) => {
            return Err("the file has no _space_group_symop.operation_xyz, \
                 _symmetry_equiv.pos_as_xyz or space-group symbol"
                .to_owned())
        }
        (_, _, None) => return Err("the file has no _cell".to_owned()),
        (_, _, Some(cell)) => cell,
    };
    let Some((t, c)) = list else {
        return crate::assemble::space_group_operators(symbol.unwrap_or_default(), cell);
    };
    let ops = (0..t.rows())
        .map(|r| {
            let s = doc.get(t, r, c).unwrap_or("");
            s.parse::<SymOp>()
                .map_err(|e| format!("symmetry operator {s:?}: {e}"))
        })
        .collect::<std::result::Result<Vec<_>, _>>()?;
    crate::assemble::cartesian_operators(&ops, cell)
}

/// Reads the file.
///
/// # Errors
/// A message for malformed CIF, a missing or bad `_atom_site`, bad
/// operators.
pub fn read(text: &str) -> std::result::Result<(Model, Source<'_>), String> {
    let doc = Doc::parse(text)?;
    let atom_site = doc
        .tables
        .iter()
        .position(|t| t.tags.iter().any(|x| x == "_atom_site.cartn_x"))
        .ok_or("no _atom_site.Cartn_x")?;
    let t = &doc.tables[atom_site];
    if !t.is_loop {
        return Err("_atom_site must be a loop".into());
    }
    let col = |n: &str| t.tags.iter().position(|x| *x == format!("_atom_site.{n}"));
    let (cx, cy, cz) = (
        col("cartn_x").ok_or("no _atom_site.Cartn_x")?,
        col("cartn_y").ok_or("no _atom_site.Cartn_y")?,
        col("cartn_z").ok_or("no _atom_site.Cartn_z")?,
    );
    let (label, auth) = (col("label_asym_id"), col("auth_asym_id"));
    let chain_col = label
        .or(auth)
        .ok_or("no _atom_site.label_asym_id or auth_asym_id")?;
    let auth_col = auth.unwrap_or(chain_col);
    let model_col = col("pdbx_pdb_model_num");
    let first_model = model_col.and_then(|m| doc.get(t, 0, m)).map(str::to_owned);
    let mut coords = Vec::new();
    let mut rows = Vec::new();
    let mut chains = Names::default();
    let mut auths = Names::default();
    let mut chain = Vec::new();
    let mut auth_of = Vec::new();
    let mut notes = Vec::new();
    for r in 0..t.rows() {
        if let Some(m) = model_col {
            if doc.get(t, r, m).map(str::to_owned) != first_model {
                if !notes
                    .iter()
                    .any(|n: &String| n.starts_with("only the first"))
                {
                    notes.push("only the first model is assembled".to_owned());
                }
                continue;
            }
        }
        let mut p = [0.0; 3];
        for (k, &c) in [cx, cy, cz].iter().enumerate() {
            let v = doc.get(t, r, c).unwrap_or("?");
            p[k] = v
                .split('(')
                .next()
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    format!("_atom_site row {}: coordinate {v:?} is not a number", r + 1)
                })?;
        }
        coords.push(p);
        chain.push(chains.get(doc.get(t, r, chain_col).unwrap_or(".")));
        auth_of.push(auths.get(doc.get(t, r, auth_col).unwrap_or(".")));
        #[allow(clippy::cast_possible_truncation)]
        rows.push(r as u32);
    }
    if coords.is_empty() {
        return Err("_atom_site has no atoms".into());
    }
    let cell = cell_of(&doc)?;
    let assemblies = assemblies(&doc)?;
    let symmetry = symmetry(&doc, cell.as_ref());
    let mut removed = Vec::new();
    let aniso = aniso_of(&doc, atom_site, &rows, col("id"));
    if let Some(a) = &aniso {
        removed.push(doc.tables[a.table].span);
    } else if doc.tables.iter().any(|t| {
        t.tags
            .iter()
            .any(|x| x.starts_with("_atom_site_anisotrop."))
    }) {
        notes.push(
            "_atom_site_anisotrop (not a loop keyed by id with U or B columns) is kept as it is"
                .to_owned(),
        );
    }
    let cols = [col("id"), Some(cx), Some(cy), Some(cz), label, auth];
    let model = Model {
        coords,
        chain,
        chains: chains.into_vec(),
        auth: auth_of,
        cell,
        assemblies,
        symmetry,
        notes,
    };
    Ok((
        model,
        Source {
            doc,
            atom_site,
            rows,
            cols,
            removed,
            aniso,
        },
    ))
}

/// Writes `text[a..b]` without the removed spans.
fn write_between(
    out: &mut dyn Write,
    text: &str,
    a: usize,
    b: usize,
    removed: &[(usize, usize)],
) -> Result<()> {
    let mut at = a;
    for &(s, e) in removed {
        if s >= at && e <= b {
            out.write_all(&text.as_bytes()[at..s])?;
            at = e;
        }
    }
    out.write_all(&text.as_bytes()[at..b])?;
    Ok(())
}

/// Writes the assembly as mmCIF: the input with its `_atom_site` loop
/// replaced.
///
/// # Errors
/// I/O errors.
pub fn write(
    src: &Source<'_>,
    placed: &Placed<'_>,
    out: &mut dyn Write,
    bar: &indicatif::ProgressBar,
) -> Result<()> {
    let doc = &src.doc;
    let t = &doc.tables[src.atom_site];
    let text = doc.text;
    let mut removed = src.removed.clone();
    removed.sort_unstable();
    write_between(out, text, 0, t.span.0, &removed)?;
    out.write_all(b"loop_\n")?;
    for &tag in &t.tag_toks {
        out.write_all(doc.raw(tag).as_bytes())?;
        out.write_all(b"\n")?;
    }
    let ncol = t.tags.len();
    let [c_id, cx, cy, cz, c_label, c_auth] = src.cols;
    let serial_start = placed.first_serials(0);
    write_copies(placed, out, bar, |k, buf| {
        let copy = &placed.copies[k];
        let mut tmp = [0u8; 24];
        for (j, &a) in placed.atoms(k).iter().enumerate() {
            let row = src.rows[a as usize] as usize;
            let p = placed.position(k, j);
            for c in 0..ncol {
                if c > 0 {
                    buf.push(b' ');
                }
                if Some(c) == c_id {
                    buf.extend_from_slice((serial_start[k] + j).to_string().as_bytes());
                } else if let Some(axis) = [cx, cy, cz].iter().position(|x| *x == Some(c)) {
                    let d = fixed3(p[axis], &mut tmp)
                        .ok_or_else(|| Error::input("non-finite coordinate"))?;
                    buf.extend_from_slice(d);
                } else if Some(c) == c_label {
                    buf.extend_from_slice(copy.label.as_bytes());
                } else if Some(c) == c_auth {
                    buf.extend_from_slice(copy.auth.as_bytes());
                } else {
                    let raw = doc.raw(t.values[row * ncol + c]);
                    if raw.starts_with(';') {
                        buf.push(b'\n');
                        buf.extend_from_slice(raw.as_bytes());
                        buf.push(b'\n');
                    } else {
                        buf.extend_from_slice(raw.as_bytes());
                    }
                }
            }
            buf.push(b'\n');
        }
        Ok(())
    })?;
    // The rows end with a newline already.
    let rest = t.span.1
        + text[t.span.1..].find('\n').map_or(0, |k| {
            if text[t.span.1..t.span.1 + k].trim().is_empty() {
                k + 1
            } else {
                0
            }
        });
    if let Some(a) = &src.aniso {
        write_aniso(src, a, placed, &serial_start, out, bar)?;
    }
    write_between(out, text, rest, text.len(), &removed)?;
    if !text.ends_with('\n') {
        out.write_all(b"\n")?;
    }
    Ok(())
}

/// The anisotrop loop for the copies: new ids and chains, `U' = M U Mᵀ`.
fn write_aniso(
    src: &Source<'_>,
    a: &Aniso,
    placed: &Placed<'_>,
    serial_start: &[usize],
    out: &mut dyn Write,
    bar: &indicatif::ProgressBar,
) -> Result<()> {
    let doc = &src.doc;
    let t = &doc.tables[a.table];
    out.write_all(b"#\nloop_\n")?;
    for &tag in &t.tag_toks {
        out.write_all(doc.raw(tag).as_bytes())?;
        out.write_all(b"\n")?;
    }
    let ncol = t.tags.len();
    write_copies(placed, out, &indicatif::ProgressBar::hidden(), |k, buf| {
        let copy = &placed.copies[k];
        let m = placed.matrix(k);
        for (j, &atom) in placed.atoms(k).iter().enumerate() {
            let Some(row) = a.row_of[atom as usize] else {
                continue;
            };
            let row = row as usize;
            let mut u = [0.0; 6];
            for (e, &c) in u.iter_mut().zip(&a.u) {
                let v = doc.get(t, row, c).unwrap_or("?");
                *e = v
                    .split('(')
                    .next()
                    .and_then(|x| x.parse::<f64>().ok())
                    .ok_or_else(|| {
                        Error::input(format!("_atom_site_anisotrop: {v:?} is not a number"))
                    })?;
            }
            let r = crate::structure::rotate_tensor(m, u);
            for c in 0..ncol {
                if c > 0 {
                    buf.push(b' ');
                }
                if c == a.id {
                    buf.extend_from_slice((serial_start[k] + j).to_string().as_bytes());
                } else if let Some(e) = a.u.iter().position(|x| *x == c) {
                    buf.extend_from_slice(crate::structure::decimal(r[e], 4).as_bytes());
                } else if Some(c) == a.label {
                    buf.extend_from_slice(copy.label.as_bytes());
                } else if Some(c) == a.auth {
                    buf.extend_from_slice(copy.auth.as_bytes());
                } else {
                    buf.extend_from_slice(doc.raw(t.values[row * ncol + c]).as_bytes());
                }
            }
            buf.push(b'\n');
        }
        Ok(())
    })?;
    bar.tick();
    Ok(())
}

/// A CIF value: bare when it can be, quoted otherwise.
fn cif_value(s: &str) -> String {
    let s = s.trim();
    if s.is_empty() {
        return "?".into();
    }
    let special = s.starts_with(['_', '#', '$', '\'', '"', ';', '[', ']'])
        || s.contains(char::is_whitespace)
        || s.eq_ignore_ascii_case("loop_")
        || s.get(..5)
            .is_some_and(|p| p.eq_ignore_ascii_case("data_") || p.eq_ignore_ascii_case("save_"));
    if !special {
        s.to_owned()
    } else if !s.contains('"') {
        format!("\"{s}\"")
    } else {
        format!("'{s}'")
    }
}

const FROM_PDB_TAGS: [&str; 21] = [
    "group_PDB",
    "id",
    "type_symbol",
    "label_atom_id",
    "label_alt_id",
    "label_comp_id",
    "label_asym_id",
    "label_seq_id",
    "pdbx_PDB_ins_code",
    "Cartn_x",
    "Cartn_y",
    "Cartn_z",
    "occupancy",
    "B_iso_or_equiv",
    "pdbx_formal_charge",
    "auth_seq_id",
    "auth_comp_id",
    "auth_asym_id",
    "auth_atom_id",
    "pdbx_PDB_model_num",
    "pdbx_PDB_residue_name",
];

fn cols(line: &str, a: usize, b: usize) -> &str {
    line.get(a..b.min(line.len())).unwrap_or("").trim()
}

/// Writes an assembly read from PDB as mmCIF.
///
/// # Errors
/// I/O errors.
pub fn write_from_pdb(
    src: &pdb::Source<'_>,
    model: &Model,
    placed: &Placed<'_>,
    out: &mut dyn Write,
    bar: &indicatif::ProgressBar,
) -> Result<()> {
    writeln!(out, "data_assembly\n#")?;
    if let Some(c) = &model.cell {
        let [a, b, cc] = c.lengths();
        let [al, be, ga] = c.angles();
        writeln!(
            out,
            "_cell.length_a {a}\n_cell.length_b {b}\n_cell.length_c {cc}\n_cell.angle_alpha {al}\n\
             _cell.angle_beta {be}\n_cell.angle_gamma {ga}\n#"
        )?;
    }
    if let Some(sg) = src
        .header
        .iter()
        .find(|l| l.starts_with("CRYST1"))
        .map(|l| cols(l, 55, 66))
    {
        if !sg.is_empty() {
            writeln!(out, "_symmetry.space_group_name_H-M {}\n#", cif_value(sg))?;
        }
    }
    writeln!(out, "loop_")?;
    for t in FROM_PDB_TAGS {
        writeln!(out, "_atom_site.{t}")?;
    }
    if src.atoms.iter().any(|a| a.anisou.is_some()) {
        eprintln!("note: ANISOU records are not carried to mmCIF output");
    }
    let serial_start = placed.first_serials(0);
    write_copies(placed, out, bar, |k, buf| {
        let copy = &placed.copies[k];
        let mut tmp = [0u8; 24];
        for (j, &a) in placed.atoms(k).iter().enumerate() {
            let l = src.atoms[a as usize].line;
            let name = cols(l, 12, 16);
            let element = match cols(l, 76, 78) {
                "" => name
                    .trim_start_matches(|c: char| c.is_ascii_digit())
                    .get(..1)
                    .unwrap_or("X"),
                e => e,
            };
            let charge = match cols(l, 78, 80).as_bytes() {
                [d, b'+'] if d.is_ascii_digit() => (*d as char).to_string(),
                [d, b'-'] if d.is_ascii_digit() => format!("-{}", *d as char),
                _ => "?".into(),
            };
            let opt = |s: &str| {
                if s.is_empty() {
                    ".".to_owned()
                } else {
                    cif_value(s)
                }
            };
            let p = placed.position(k, j);
            let mut xyz = String::with_capacity(40);
            for v in p {
                let d = fixed3(v, &mut tmp).ok_or_else(|| Error::input("non-finite coordinate"))?;
                xyz.push_str(std::str::from_utf8(d).unwrap_or("?"));
                xyz.push(' ');
            }
            let res = cif_value(cols(l, 17, 20));
            let seq = cif_value(cols(l, 22, 26));
            let line = format!(
                "{} {} {} {} {} {res} {} {seq} {} {xyz}{} {} {charge} {seq} {res} {} {} 1 {res}\n",
                cols(l, 0, 6),
                serial_start[k] + j,
                cif_value(element),
                cif_value(name),
                opt(cols(l, 16, 17)),
                copy.label,
                match cols(l, 26, 27) {
                    "" => "?".to_owned(),
                    c => cif_value(c),
                },
                cif_value(cols(l, 54, 60)),
                cif_value(cols(l, 60, 66)),
                copy.auth,
                cif_value(name),
            );
            buf.extend_from_slice(line.as_bytes());
        }
        Ok(())
    })?;
    writeln!(out, "#")?;
    Ok(())
}
