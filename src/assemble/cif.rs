//! mmCIF for `rot assemble`, on the one reader
//! ([`crate::structure::cif::Document`], first data block): the
//! atoms (first model) and the crystal as the structure model interprets
//! it ([`Crystal::from_cif`]: `_cell`, the space group,
//! `_pdbx_struct_assembly_gen` + `_pdbx_struct_oper_list`); writers that replace the
//! `_atom_site` loop (and `_atom_site_anisotrop`, tensors rotated) by the
//! copies (every other category kept) or build one from PDB records.

use super::pdb;
use super::{coordinate_text, write_copies, CopyPlan, Crystal, Model, Names, Placed};
use crate::error::{Error, Result};
use crate::structure::atoms::Atom;
use crate::structure::cif::{Document, Table, Tok};
use crate::structure::Parsed;
use std::collections::HashMap;
use std::io::Write;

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
fn aniso_of(
    doc: &Document<'_>,
    atom_site: usize,
    rows: &[u32],
    id_col: Option<usize>,
) -> Option<Aniso> {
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

/// Per label chain: the author chain of its first atom.
fn auth_of_chains(n: usize, chain: &[u32], auth_of: &[u32], names: &[String]) -> Vec<String> {
    let mut out = vec![String::new(); n];
    for (c, a) in chain.iter().zip(auth_of).rev() {
        out[*c as usize].clone_from(&names[*a as usize]);
    }
    out
}

/// [`regions`], with notes on what the output leaves out or keeps as it is.
fn regions_noted(doc: &Document<'_>, aniso: bool, notes: &mut Vec<String>) -> Vec<Region> {
    let has_aniso = doc.tables.iter().any(|t| {
        t.tags
            .iter()
            .any(|x| x.starts_with("_atom_site_anisotrop."))
    });
    if has_aniso && !aniso {
        notes.push(
            "_atom_site_anisotrop is not a loop keyed by id with U or B columns: left out"
                .to_owned(),
        );
    }
    let (regions, dropped) = regions(doc, aniso);
    if !dropped.is_empty() {
        notes.push(format!(
            "left out (they name the input's chains or assemblies): {}",
            dropped.join(", ")
        ));
    }
    regions
}

/// The `_atom_site` table and its columns: id, x, y, z, label_asym_id,
/// auth_asym_id.
type AtomSite = (usize, [Option<usize>; 6]);

/// The `_atom_site` loop and the columns the writer replaces: id, x, y,
/// z, label_asym_id, auth_asym_id (x, y, z and one of the chains
/// present).
fn atom_site_columns(doc: &Document<'_>) -> std::result::Result<AtomSite, String> {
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
    for axis in ["x", "y", "z"] {
        col(&format!("cartn_{axis}")).ok_or_else(|| format!("no _atom_site.Cartn_{axis}"))?;
    }
    let (label, auth) = (col("label_asym_id"), col("auth_asym_id"));
    if label.or(auth).is_none() {
        return Err("no _atom_site.label_asym_id or auth_asym_id".into());
    }
    let cols = [
        col("id"),
        col("cartn_x"),
        col("cartn_y"),
        col("cartn_z"),
        label,
        auth,
    ];
    Ok((atom_site, cols))
}

/// The atoms of the first model, from the structure model: positions,
/// `_atom_site` rows, label and author chains.
struct AtomRows {
    coords: Vec<[f64; 3]>,
    rows: Vec<u32>,
    chains: Names,
    auths: Names,
    chain: Vec<u32>,
    auth_of: Vec<u32>,
}

/// `s`, or `.` for a value that does not apply (a chain without a name,
/// an atom without an alternate location).
fn or_dot(s: &str) -> &str {
    if s.is_empty() {
        "."
    } else {
        s
    }
}

/// The atoms of the first model (the first atom's) as the one mmCIF
/// reader read them ([`crate::structure::cif::from_document`]: `index`
/// is the `_atom_site` row); a chain without a value is `.`.
fn atom_rows(atoms: &[Atom]) -> std::result::Result<AtomRows, String> {
    let first = atoms.first().ok_or("_atom_site has no atoms")?.model;
    let mut a = AtomRows {
        coords: Vec::new(),
        rows: Vec::new(),
        chains: Names::default(),
        auths: Names::default(),
        chain: Vec::new(),
        auth_of: Vec::new(),
    };
    for atom in atoms.iter().filter(|x| x.model == first) {
        a.coords.push(atom.xyz);
        a.chain.push(a.chains.get(or_dot(&atom.label_chain)));
        a.auth_of.push(a.auths.get(or_dot(&atom.chain)));
        #[allow(clippy::cast_possible_truncation)]
        a.rows.push(atom.index as u32);
    }
    Ok(a)
}

/// The first data block of `text`, every loop with tags and every single
/// item with a value.
fn first_block(text: &str) -> std::result::Result<Document<'_>, String> {
    let doc = Document::parse(text)?.first_block();
    if let Some(t) = doc.tables.iter().find(|t| t.tags.is_empty()) {
        return Err(format!(
            "loop of ? has {} values, not a multiple of its 0 tags",
            t.values.len()
        ));
    }
    if let Some((tag, _)) = doc.missing.first() {
        return Err(format!("{tag} has no value"));
    }
    Ok(doc)
}

/// Reads the file.
///
/// # Errors
/// A message for malformed CIF, a missing or bad `_atom_site`, bad
/// operators.
pub fn read(text: &str) -> std::result::Result<(Model, Source<'_>), String> {
    let doc = first_block(text)?;
    let (atom_site, cols) = atom_site_columns(&doc)?;
    let t = &doc.tables[atom_site];
    let id_col = cols[0];
    let cif = crate::structure::cif::from_document(&doc)?;
    let AtomRows {
        coords,
        rows,
        chains,
        auths,
        chain,
        auth_of,
    } = atom_rows(Parsed::atoms(&cif))?;
    let mut notes = Vec::new();
    if rows.len() < t.rows() {
        notes.push("only the first model is assembled".to_owned());
    }
    let crystal = Crystal::from_cif(&doc)?;
    let aniso = aniso_of(&doc, atom_site, &rows, id_col);
    let regions = regions_noted(&doc, aniso.is_some(), &mut notes);
    let labels = chains.into_vec();
    let chain_auth = auth_of_chains(labels.len(), &chain, &auth_of, &auths.into_vec());
    let model = Model {
        coords,
        chain,
        chains: labels.clone(),
        auth: auth_of,
        crystal,
        notes,
    };
    Ok((
        model,
        Source {
            doc,
            atom_site,
            rows,
            cols,
            regions,
            aniso,
            labels,
            chain_auth,
        },
    ))
}

/// What becomes of one category of the input in the output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    /// `_atom_site`: the copies' atoms.
    AtomSite,
    /// `_atom_site_anisotrop`: one row per copied atom, tensors rotated.
    Aniso,
    /// `_pdbx_struct_assembly`, `_assembly_gen`, `_oper_list`: replaced by
    /// the output's own assembly 1 (every chain, the identity); the first
    /// of them is where it is written.
    Assembly,
    /// Rows naming chains: written once per operator whose copies hold
    /// every chain the row names, with the new names (`_struct_asym`,
    /// the `_pdbx_*_scheme` tables, `_struct_conn`).
    PerCopy,
    /// `_entity_poly.pdbx_strand_id` lists: each author chain becomes its
    /// copies.
    StrandList,
    /// About the input's chains or assemblies and not rewritten: left out
    /// (listed in a note).
    Drop,
}

/// The categories written once per operator.
const PER_COPY: [&str; 5] = [
    "_struct_asym",
    "_pdbx_poly_seq_scheme",
    "_pdbx_nonpoly_scheme",
    "_pdbx_branch_scheme",
    "_struct_conn",
];

/// The assembly categories the output's own assembly replaces.
const ASSEMBLY: [&str; 3] = [
    "_pdbx_struct_assembly",
    "_pdbx_struct_assembly_gen",
    "_pdbx_struct_oper_list",
];

/// Which items name a chain: `Some(true)` a label chain (asym), `Some(false)`
/// an author chain (strand).
fn chain_item(category: &str, item: &str) -> Option<bool> {
    if item.contains("auth_asym_id")
        || item.ends_with("strand_id")
        || item == "pdb_asym_id"
        || item == "pdb_chain_id"
    {
        Some(false)
    } else if item.contains("asym_id") || (category == "_struct_asym" && item == "id") {
        Some(true)
    } else {
        None
    }
}

/// The category of a table (lower case, `_cat` of `_cat.item`).
fn category(t: &Table) -> &str {
    t.tags
        .first()
        .and_then(|x| x.split_once('.'))
        .map_or("", |x| x.0)
}

/// The role of each table (`None`: copied as it is).
fn role(t: &Table) -> Option<Role> {
    let cat = category(t);
    let names_chains = t.tags.iter().any(|x| {
        x.split_once('.')
            .is_some_and(|(_, i)| chain_item(cat, i).is_some())
    });
    Some(match cat {
        "_atom_site" => Role::AtomSite,
        "_atom_site_anisotrop" => Role::Aniso,
        c if ASSEMBLY.contains(&c) => Role::Assembly,
        c if c.starts_with("_pdbx_struct_assembly") => Role::Drop,
        c if PER_COPY.contains(&c) => Role::PerCopy,
        "_entity_poly" => Role::StrandList,
        _ if names_chains => Role::Drop,
        _ => return None,
    })
}

/// One category of the input that the output rewrites: its table and the
/// byte range it takes (through the end of its last line).
struct Region {
    table: usize,
    span: (usize, usize),
    role: Role,
}

/// What the writer needs from the input.
pub struct Source<'a> {
    doc: Document<'a>,
    /// Index of the `_atom_site` table.
    atom_site: usize,
    /// Rows of the first model.
    rows: Vec<u32>,
    /// Columns to replace: id, x, y, z, label_asym_id, auth_asym_id.
    cols: [Option<usize>; 6],
    /// The categories rewritten, in file order.
    regions: Vec<Region>,
    /// The `_atom_site_anisotrop` loop, written again for the copies.
    aniso: Option<Aniso>,
    /// The label chains of the input.
    labels: Vec<String>,
    /// Per label chain: its author chain.
    chain_auth: Vec<String>,
}

/// The end of the line at `at` (after its newline) when only spaces
/// follow `at` on it, else `at`.
fn line_end(text: &str, at: usize) -> usize {
    let rest = &text[at..];
    match rest.find('\n') {
        Some(k) if rest[..k].trim().is_empty() => at + k + 1,
        None if rest.trim().is_empty() => text.len(),
        _ => at,
    }
}

/// The regions of the tables the output rewrites, in file order; the
/// categories left out, for a note.
fn regions(doc: &Document<'_>, aniso_ok: bool) -> (Vec<Region>, Vec<String>) {
    let text = doc.text;
    let mut out = Vec::new();
    let mut dropped = Vec::new();
    for (i, t) in doc.tables.iter().enumerate() {
        let Some(mut role) = role(t) else { continue };
        if role == Role::StrandList && t.col("pdbx_strand_id").is_none() {
            continue;
        }
        // Tensors that cannot be matched to the atoms would name the
        // input's ids: left out like the other categories.
        if role == Role::Drop || (role == Role::Aniso && !aniso_ok) {
            dropped.push(category(t).to_owned());
            role = Role::Drop;
        }
        let end = line_end(text, t.span.1);
        out.push(Region {
            table: i,
            span: (t.span.0, end),
            role,
        });
    }
    out.sort_by_key(|r| r.span.0);
    // A category left out takes the `#` separator line before it with it
    // (and so do the assembly categories after the first, where the new
    // one goes), so that assembling the output again gives the same text.
    let mut first_assembly = true;
    let mut previous_end = 0;
    for r in &mut out {
        let keep = r.role != Role::Drop && (r.role != Role::Assembly || first_assembly);
        first_assembly &= r.role != Role::Assembly;
        let before = &text[previous_end..r.span.0];
        if !keep && before.ends_with('\n') {
            let line = before[..before.len() - 1].rfind('\n').map_or(0, |k| k + 1);
            if before[line..].trim() == "#" {
                r.span.0 = previous_end + line;
            }
        }
        previous_end = r.span.1;
    }
    (out, dropped)
}

/// Writes the assembly as mmCIF: the input with `_atom_site` (and
/// `_atom_site_anisotrop`) replaced by the copies, the chain-naming
/// categories rewritten for them, the output's own assembly 1 in place of
/// the input's assemblies, and every other category kept as it was.
///
/// # Errors
/// I/O errors.
pub fn write(
    src: &Source<'_>,
    placed: &Placed<'_>,
    out: &mut dyn Write,
    bar: &indicatif::ProgressBar,
) -> Result<()> {
    let text = src.doc.text;
    let mut at = 0;
    let mut assembly = false;
    for r in &src.regions {
        out.write_all(&text.as_bytes()[at..r.span.0])?;
        at = r.span.1;
        let t = &src.doc.tables[r.table];
        match r.role {
            Role::AtomSite => write_atom_site(src, placed, out, bar)?,
            Role::Aniso => {
                if let Some(a) = &src.aniso {
                    write_aniso(src, a, placed, out)?;
                }
            }
            Role::Assembly if !assembly => {
                write_assembly(placed, out)?;
                assembly = true;
            }
            Role::PerCopy => write_per_copy(src, t, placed, out)?,
            Role::StrandList => write_strand_list(src, t, placed, out)?,
            Role::Assembly | Role::Drop => {}
        }
    }
    let end = src.doc.block_end();
    out.write_all(&text.as_bytes()[at..end])?;
    if !text[..end].ends_with('\n') {
        out.write_all(b"\n")?;
    }
    if !assembly {
        out.write_all(b"#\n")?;
        write_assembly(placed, out)?;
        out.write_all(b"#\n")?;
    }
    out.write_all(&text.as_bytes()[end..])?;
    Ok(())
}

/// `loop_` and the tags of `t` as written.
fn loop_header(doc: &Document<'_>, t: &Table, buf: &mut Vec<u8>) {
    buf.extend_from_slice(b"loop_\n");
    for &tag in &t.tag_toks {
        buf.extend_from_slice(doc.raw(tag).as_bytes());
        buf.push(b'\n');
    }
}

/// One value of a row: a `;` text field on lines of its own.
fn push_value(buf: &mut Vec<u8>, first: bool, raw: &str) {
    if raw.starts_with(';') {
        buf.push(b'\n');
        buf.extend_from_slice(raw.as_bytes());
        buf.push(b'\n');
    } else {
        if !first && buf.last() != Some(&b'\n') {
            buf.push(b' ');
        }
        buf.extend_from_slice(raw.as_bytes());
    }
}

/// One row for atom `serial` of `copy`: `row` as read, with the serial in
/// column `ids[0]`, the copy's label and author chains in `ids[1]` and
/// `ids[2]`, and each `(column, text)` of `values`.
fn push_copy_row(
    buf: &mut Vec<u8>,
    doc: &Document<'_>,
    row: &[Tok],
    ids: [Option<usize>; 3],
    serial: usize,
    copy: &CopyPlan,
    values: &[(usize, std::borrow::Cow<'_, str>)],
) {
    let serial = serial.to_string();
    for (c, tok) in row.iter().enumerate() {
        let text = match ids.iter().position(|x| *x == Some(c)) {
            Some(0) => serial.as_str(),
            Some(1) => copy.label.as_str(),
            Some(_) => copy.auth.as_str(),
            None => values
                .iter()
                .find(|v| v.0 == c)
                .map_or_else(|| doc.raw(*tok), |v| v.1.as_ref()),
        };
        push_value(buf, c == 0, text);
    }
    buf.push(b'\n');
}

/// The `_atom_site` loop of the copies: new ids, chains and coordinates
/// (each with the decimals its atom had, at least 3; unchanged values
/// keep their text).
fn write_atom_site(
    src: &Source<'_>,
    placed: &Placed<'_>,
    out: &mut dyn Write,
    bar: &indicatif::ProgressBar,
) -> Result<()> {
    let doc = &src.doc;
    let t = &doc.tables[src.atom_site];
    let mut head = Vec::new();
    loop_header(doc, t, &mut head);
    out.write_all(&head)?;
    let ncol = t.tags.len();
    let [c_id, cx, cy, cz, c_label, c_auth] = src.cols;
    let xyz = [cx, cy, cz];
    let serial_start = placed.first_serials(0);
    write_copies(placed, out, bar, |k, buf| {
        let copy = &placed.copies[k];
        for (j, &a) in placed.atoms(k).iter().enumerate() {
            let row = &t.values[src.rows[a as usize] as usize * ncol..][..ncol];
            let (p, read) = (placed.position(k, j), placed.source(k, j));
            let raw_xyz = xyz.map(|c| c.map_or("", |c| doc.raw(row[c])));
            let dec = raw_xyz
                .iter()
                .map(|r| crate::structure::cif::decimals(r))
                .fold(3, usize::max);
            let mut values = Vec::with_capacity(3);
            for (i, c) in xyz.iter().enumerate() {
                if !p[i].is_finite() {
                    return Err(Error::input("non-finite coordinate"));
                }
                if let Some(c) = *c {
                    values.push((c, coordinate_text(p[i], read[i], doc.raw(row[c]), dec)));
                }
            }
            let ids = [c_id, c_label, c_auth];
            push_copy_row(buf, doc, row, ids, serial_start[k] + j, copy, &values);
        }
        Ok(())
    })
}

/// The anisotrop loop for the copies: new ids and chains, `U' = M U Mᵀ`
/// (the decimals of the row, at least 4; unchanged values keep their text).
fn write_aniso(
    src: &Source<'_>,
    a: &Aniso,
    placed: &Placed<'_>,
    out: &mut dyn Write,
) -> Result<()> {
    let doc = &src.doc;
    let t = &doc.tables[a.table];
    let mut head = Vec::new();
    loop_header(doc, t, &mut head);
    out.write_all(&head)?;
    let ncol = t.tags.len();
    let serial_start = placed.first_serials(0);
    write_copies(placed, out, &indicatif::ProgressBar::hidden(), |k, buf| {
        let copy = &placed.copies[k];
        for (j, &atom) in placed.atoms(k).iter().enumerate() {
            let Some(row) = a.row_of[atom as usize] else {
                continue;
            };
            let row = &t.values[row as usize * ncol..][..ncol];
            let raw_u = a.u.map(|c| doc.raw(row[c]));
            let mut u = [0.0; 6];
            for (e, v) in u.iter_mut().zip(raw_u) {
                *e = v
                    .split('(')
                    .next()
                    .and_then(|x| x.parse::<f64>().ok())
                    .ok_or_else(|| {
                        Error::input(format!("_atom_site_anisotrop: {v:?} is not a number"))
                    })?;
            }
            let dec = raw_u
                .iter()
                .map(|r| crate::structure::cif::decimals(r))
                .fold(4, usize::max);
            let r = crate::structure::rotate_tensor(placed.matrix(k), u);
            let values: Vec<_> = (0..6)
                .map(|e| (a.u[e], coordinate_text(r[e], u[e], raw_u[e], dec)))
                .collect();
            let ids = [Some(a.id), a.label, a.auth];
            push_copy_row(buf, doc, row, ids, serial_start[k] + j, copy, &values);
        }
        Ok(())
    })
}

/// The output's own assembly: number 1, every chain, the identity — so
/// that `--assembly 1` of the output gives the output again.
fn write_assembly(placed: &Placed<'_>, out: &mut dyn Write) -> Result<()> {
    let mut s = String::from(
        "_pdbx_struct_assembly.id 1\n\
         _pdbx_struct_assembly.details software_defined_assembly\n\
         _pdbx_struct_assembly.method_details 'rot assemble'\n\
         _pdbx_struct_assembly.oligomeric_details ?\n\
         _pdbx_struct_assembly.oligomeric_count ?\n#\nloop_\n\
         _pdbx_struct_assembly_gen.assembly_id\n_pdbx_struct_assembly_gen.oper_expression\n\
         _pdbx_struct_assembly_gen.asym_id_list\n",
    );
    // Rows of at most 100 chains keep lines well under CIF's 2048 columns.
    for group in placed.copies.chunks(100) {
        let labels: Vec<&str> = group.iter().map(|c| c.label.as_str()).collect();
        s.push_str("1 1 ");
        s.push_str(&labels.join(","));
        s.push('\n');
    }
    s.push_str("#\nloop_\n_pdbx_struct_oper_list.id\n_pdbx_struct_oper_list.type\n");
    s.push_str("_pdbx_struct_oper_list.name\n_pdbx_struct_oper_list.symmetry_operation\n");
    for i in 1..=3 {
        for j in 1..=3 {
            s.push_str(&format!("_pdbx_struct_oper_list.matrix[{i}][{j}]\n"));
        }
        s.push_str(&format!("_pdbx_struct_oper_list.vector[{i}]\n"));
    }
    s.push_str("1 'identity operation' 1_555 x,y,z 1 0 0 0 0 1 0 0 0 0 1 0\n");
    out.write_all(s.as_bytes())?;
    Ok(())
}

/// The chains of the copies `group` (those of one operator): source label
/// chain → new label chain, source author chain → new author chain.
fn chain_maps<'p>(
    src: &'p Source<'_>,
    placed: &'p Placed<'_>,
    group: &[usize],
) -> (HashMap<&'p str, &'p str>, HashMap<&'p str, &'p str>) {
    let (mut labels, mut auths) = (HashMap::new(), HashMap::new());
    for &k in group {
        let c = &placed.copies[k];
        let chain = c.chain as usize;
        labels.insert(src.labels[chain].as_str(), c.label.as_str());
        auths
            .entry(src.chain_auth[chain].as_str())
            .or_insert(c.auth.as_str());
    }
    (labels, auths)
}

/// A table whose rows name chains, written once per operator: a row is
/// written for the copies of an operator when they hold every chain it
/// names (its label and author chains renamed; its `id` given the suffix
/// `_n` for the n-th operator after the first). A row naming a symmetry
/// mate (`ptnr2_symmetry` other than `1_555`) is left out.
fn write_per_copy(
    src: &Source<'_>,
    t: &Table,
    placed: &Placed<'_>,
    out: &mut dyn Write,
) -> Result<()> {
    let doc = &src.doc;
    let cat = category(t);
    let item = |x: &String| x.split_once('.').map_or("", |p| p.1).to_owned();
    let kinds: Vec<Option<bool>> = t.tags.iter().map(|x| chain_item(cat, &item(x))).collect();
    let symmetry: Vec<usize> = (0..t.tags.len())
        .filter(|&c| item(&t.tags[c]).contains("symmetry"))
        .collect();
    let id_col = t.col("id").filter(|&c| kinds[c].is_none());
    let ncol = t.tags.len();
    let mut buf = Vec::new();
    loop_header(doc, t, &mut buf);
    for (n, group) in placed.by_operator().iter().enumerate() {
        let (labels, auths) = chain_maps(src, placed, group);
        for row in t.values.chunks(ncol) {
            if symmetry
                .iter()
                .any(|&c| doc.value(row[c]).is_some_and(|v| v != "1_555"))
            {
                continue;
            }
            let Some(new) = renamed(doc, row, &kinds, (&labels, &auths), n == 0) else {
                continue;
            };
            for (c, v) in new.iter().enumerate() {
                match id_col {
                    Some(i) if i == c && n > 0 => {
                        let id = doc.value(row[c]).unwrap_or("");
                        push_value(&mut buf, c == 0, &cif_value(&format!("{id}_{}", n + 1)));
                    }
                    _ => push_value(&mut buf, c == 0, v),
                }
            }
            buf.push(b'\n');
        }
    }
    out.write_all(&buf)?;
    Ok(())
}

/// A row with its chains renamed (`kinds`: which columns name label or
/// author chains), or `None` when `maps` do not hold every chain it names
/// (a row naming none is written with the first operator only, `first`).
fn renamed(
    doc: &Document<'_>,
    row: &[Tok],
    kinds: &[Option<bool>],
    maps: (&HashMap<&str, &str>, &HashMap<&str, &str>),
    first: bool,
) -> Option<Vec<String>> {
    let mut refs = 0;
    let mut new = Vec::with_capacity(row.len());
    for (tok, kind) in row.iter().zip(kinds) {
        match (kind, doc.value(*tok)) {
            (Some(label), Some(v)) => {
                refs += 1;
                let map = if *label { maps.0 } else { maps.1 };
                new.push((*map.get(v)?).to_owned());
            }
            _ => new.push(doc.raw(*tok).to_owned()),
        }
    }
    (refs > 0 || first).then_some(new)
}

/// `_entity_poly` with each `pdbx_strand_id` list naming the copies of its
/// author chains (in operator order).
fn write_strand_list(
    src: &Source<'_>,
    t: &Table,
    placed: &Placed<'_>,
    out: &mut dyn Write,
) -> Result<()> {
    let doc = &src.doc;
    let col = t.col("pdbx_strand_id");
    let groups = placed.by_operator();
    let maps: Vec<_> = groups
        .iter()
        .map(|g| chain_maps(src, placed, g).1)
        .collect();
    let mut buf = Vec::new();
    loop_header(doc, t, &mut buf);
    for row in t.values.chunks(t.tags.len()) {
        for (c, tok) in row.iter().enumerate() {
            if Some(c) != col {
                push_value(&mut buf, c == 0, doc.raw(*tok));
                continue;
            }
            let list = doc.value(*tok).unwrap_or("");
            let mut new: Vec<&str> = Vec::new();
            for m in &maps {
                new.extend(list.split(',').filter_map(|a| m.get(a.trim()).copied()));
            }
            let v = if new.is_empty() {
                "?".to_owned()
            } else {
                cif_value(&new.join(","))
            };
            push_value(&mut buf, c == 0, &v);
        }
        buf.push(b'\n');
    }
    out.write_all(&buf)?;
    Ok(())
}

/// A CIF value: bare when it can be, quoted otherwise (`?` when empty).
pub(crate) fn cif_value(s: &str) -> String {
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

/// The `_atom_site` items of an mmCIF built from atom records, in row order.
pub(crate) const FROM_PDB_TAGS: [&str; 21] = [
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

/// The cell and space group of a PDB input, as mmCIF items.
fn write_pdb_header(src: &pdb::Source<'_>, model: &Model, out: &mut dyn Write) -> Result<()> {
    writeln!(out, "data_assembly\n#")?;
    if let Some(c) = &model.crystal.cell {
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
    Ok(())
}

/// One `_atom_site` row (the tags of [`FROM_PDB_TAGS`]) from PDB record
/// `l`, with its new serial, chains and position (`read`: as read).
fn pdb_row(l: &str, serial: usize, copy: &CopyPlan, p: [f64; 3], read: [f64; 3]) -> Result<String> {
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
    let mut xyz = String::with_capacity(40);
    for (i, v) in p.into_iter().enumerate() {
        if !v.is_finite() {
            return Err(Error::input("non-finite coordinate"));
        }
        xyz.push_str(&coordinate_text(
            v,
            read[i],
            cols(l, 30 + 8 * i, 38 + 8 * i),
            3,
        ));
        xyz.push(' ');
    }
    let res = cif_value(cols(l, 17, 20));
    let seq = cif_value(cols(l, 22, 26));
    Ok(format!(
        "{} {serial} {} {} {} {res} {} {seq} {} {xyz}{} {} {charge} {seq} {res} {} {} 1 {res}\n",
        cols(l, 0, 6),
        cif_value(element),
        cif_value(name),
        cif_value(or_dot(cols(l, 16, 17))),
        copy.label,
        cif_value(cols(l, 26, 27)),
        cif_value(cols(l, 54, 60)),
        cif_value(cols(l, 60, 66)),
        copy.auth,
        cif_value(name),
    ))
}

/// Writes an assembly read from PDB as mmCIF: the cell, the copies'
/// `_atom_site`, `_struct_asym` and the output's own assembly 1.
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
    write_pdb_header(src, model, out)?;
    writeln!(out, "loop_")?;
    for t in FROM_PDB_TAGS {
        writeln!(out, "_atom_site.{t}")?;
    }
    if src.atoms.iter().any(|a| a.anisou.is_some()) {
        eprintln!("note: ANISOU records are not carried to mmCIF output");
    }
    let serial_start = placed.first_serials(0);
    write_copies(placed, out, bar, |k, buf| {
        for (j, &a) in placed.atoms(k).iter().enumerate() {
            let l = src.atoms[a as usize].line;
            let (p, read) = (placed.position(k, j), placed.source(k, j));
            let row = pdb_row(l, serial_start[k] + j, &placed.copies[k], p, read)?;
            buf.extend_from_slice(row.as_bytes());
        }
        Ok(())
    })?;
    writeln!(out, "#\nloop_\n_struct_asym.id")?;
    for c in placed.copies {
        writeln!(out, "{}", c.label)?;
    }
    writeln!(out, "#")?;
    write_struct_conn(src, placed, out)?;
    write_assembly(placed, out)?;
    writeln!(out, "#")?;
    if !src.conect.is_empty() {
        eprintln!("note: CONECT records are not carried to mmCIF output");
    }
    Ok(())
}

/// The `_struct_conn` tags of [`write_struct_conn`].
const STRUCT_CONN_TAGS: [&str; 21] = [
    "id",
    "conn_type_id",
    "ptnr1_label_asym_id",
    "ptnr1_label_comp_id",
    "ptnr1_label_seq_id",
    "ptnr1_label_atom_id",
    "pdbx_ptnr1_label_alt_id",
    "pdbx_ptnr1_PDB_ins_code",
    "ptnr1_auth_asym_id",
    "ptnr1_auth_seq_id",
    "ptnr1_symmetry",
    "ptnr2_label_asym_id",
    "ptnr2_label_comp_id",
    "ptnr2_label_seq_id",
    "ptnr2_label_atom_id",
    "pdbx_ptnr2_label_alt_id",
    "pdbx_ptnr2_PDB_ins_code",
    "ptnr2_auth_asym_id",
    "ptnr2_auth_seq_id",
    "ptnr2_symmetry",
    "pdbx_dist_value",
];

/// The LINK and SSBOND records of PDB input, carried to the copies by the
/// one rule of both writers ([`pdb::carried_connections`]), as
/// `_struct_conn` rows naming each partner as [`pdb_row`] writes its atom
/// (label and auth chain of its copy, residue, sequence number, atom,
/// alternate location): `disulf` for SSBOND (the SG atoms), `covale` for
/// LINK. They were left out.
fn write_struct_conn(
    src: &pdb::Source<'_>,
    placed: &Placed<'_>,
    out: &mut dyn Write,
) -> Result<()> {
    let carried = pdb::carried_connections(src, placed);
    if carried.is_empty() {
        return Ok(());
    }
    writeln!(out, "loop_")?;
    for t in STRUCT_CONN_TAGS {
        writeln!(out, "_struct_conn.{t}")?;
    }
    let (mut covale, mut disulf) = (0, 0);
    for (l, copies) in carried {
        let c = |a: usize, b: usize| cols(l, a, b);
        // (atom, alternate location, residue, sequence number, insertion
        // code) of each partner, in the record's columns.
        let (id, partners) = if l.starts_with("SSBOND") {
            disulf += 1;
            let p = |r: usize| ("SG", "", c(r, r + 3), c(r + 6, r + 10), c(r + 10, r + 11));
            (format!("disulf{disulf}"), [p(11), p(25)])
        } else {
            covale += 1;
            let p = |a: usize| {
                (
                    c(a, a + 4),
                    c(a + 4, a + 5),
                    c(a + 5, a + 8),
                    c(a + 10, a + 14),
                    c(a + 14, a + 15),
                )
            };
            (format!("covale{covale}"), [p(12), p(42)])
        };
        let kind = if id.starts_with("disulf") {
            "disulf"
        } else {
            "covale"
        };
        let mut row = format!("{id} {kind}");
        for ((atom, alt, res, seq, icode), k) in partners.into_iter().zip(copies) {
            let copy = &placed.copies[k];
            row.push_str(&format!(
                " {} {} {} {} {} {} {} {} 1_555",
                cif_value(&copy.label),
                cif_value(res),
                cif_value(seq),
                cif_value(atom),
                cif_value(or_dot(alt)),
                cif_value(icode),
                cif_value(&copy.auth),
                cif_value(seq),
            ));
        }
        writeln!(out, "{row} {}", cif_value(c(73, 78)))?;
    }
    writeln!(out, "#")?;
    Ok(())
}
