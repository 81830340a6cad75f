//! mmCIF: `_atom_site.Cartn_x/y/z`, `_atom_site_anisotrop.U[i][j]` (or
//! `B[i][j]`), and in every data block `_atom_sites.fract_transf_matrix[i][j]`
//! / `_vector[i]` and `_atom_sites.Cartn_transf_matrix[i][j]` / `_vector[i]`.
//! The one mmCIF reader: [`Document`] holds every category of every data
//! block (loops and single items) with the byte span of each value, on a
//! small tokenizer (quotes, `;` text fields, comments); [`parse`] builds
//! the structure model on it and `rot assemble` rewrites its categories.
//! Each changed value is rewritten in its own place, padded to keep the
//! columns aligned. Coordinates are written with the most decimals any of the
//! atom's three had, and at least 3; tensor elements with at least 4.

use super::atoms::{element_of, is_known_element, is_polymer, Atom};
use super::{finite, reframe, rotate_tensor, AtomRef, Edit, Parsed};
use rotcore::{Matrix3, Vec3};

/// A token: byte range (quotes and `;` fields included), the run of
/// spaces after it and its line, in 16 bytes (texts up to 4 GiB).
#[derive(Clone, Copy, Debug)]
pub struct Tok {
    start: u32,
    end: u32,
    /// Spaces (not newlines) after the token.
    pad: u32,
    /// Line number (from 1).
    line: u32,
}

impl Tok {
    /// A token of a text under 4 GiB (so every number fits).
    #[allow(clippy::cast_possible_truncation)]
    const fn new(start: usize, end: usize, pad: usize, line: usize) -> Self {
        Self {
            start: start as u32,
            end: end as u32,
            pad: pad as u32,
            line: line as u32,
        }
    }
    /// Byte offset of the token.
    pub const fn start(self) -> usize {
        self.start as usize
    }
    /// Byte offset after it.
    pub const fn end(self) -> usize {
        self.end as usize
    }
    /// Spaces (not newlines) after the token.
    const fn pad(self) -> usize {
        self.pad as usize
    }
    /// Line number (from 1).
    pub const fn line(self) -> usize {
        self.line as usize
    }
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
    /// Each `_atom_site_anisotrop` row's `id` and U (Å²), for the atoms.
    aniso_ids: Vec<(String, [f64; 6])>,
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

/// The end of the `;` text field that starts at `i` (after its closing `;`).
fn text_field_end(text: &str, i: usize, line: usize) -> Result<usize, String> {
    let close = text[i + 1..]
        .find("\n;")
        .ok_or_else(|| format!("line {line}: a text field (;) that is never closed"))?;
    Ok(i + 1 + close + 2)
}

/// The end of the quoted value that starts at `i`: after the closing quote
/// that is followed by whitespace, or the line end (which is kept).
fn quoted_end(b: &[u8], i: usize) -> usize {
    let c = b[i];
    let mut j = i + 1;
    while j < b.len()
        && !(b[j] == c && (j + 1 == b.len() || b[j + 1].is_ascii_whitespace()))
        && b[j] != b'\n'
    {
        j += 1;
    }
    let end = (j + 1).min(b.len());
    if b.get(end - 1) == Some(&b'\n') {
        end - 1
    } else {
        end
    }
}

/// The end of the token that starts at `i` (not a space, newline or `#`).
fn token_end(text: &str, i: usize, line_start: bool, line: usize) -> Result<usize, String> {
    let b = text.as_bytes();
    Ok(match b[i] {
        b';' if line_start => text_field_end(text, i, line)?,
        b'\'' | b'"' => quoted_end(b, i),
        _ => {
            let mut j = i;
            while j < b.len() && !is_space(b[j]) && b[j] != b'\n' {
                j += 1;
            }
            j
        }
    })
}

/// The tokens of a CIF text (quotes and `;` text fields included in each
/// token's range; comments dropped).
///
/// # Errors
/// A message for an unterminated text field or a text over 4 GiB.
pub fn tokenize(text: &str) -> Result<Vec<Tok>, String> {
    if u32::try_from(text.len()).is_err() {
        return Err("file too large for the mmCIF reader (4 GiB)".into());
    }
    let b = text.as_bytes();
    let mut out = Vec::new();
    let (mut i, mut line, mut line_start) = (0, 1, true);
    while i < b.len() {
        match b[i] {
            b'\n' => {
                line_start = true;
                line += 1;
                i += 1;
            }
            c if is_space(c) => {
                line_start = false;
                i += 1;
            }
            b'#' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            _ => {
                let start = i;
                i = token_end(text, i, line_start, line)?;
                line_start = false;
                // Spaces only: a tab after a value is kept as it is.
                let pad = b[i..].iter().take_while(|&&c| c == b' ').count();
                out.push(Tok::new(start, i, pad, line));
                line += text[start..i].matches('\n').count();
            }
        }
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

/// What a token is: a tag, a reserved word (`loop_`, `data_`, …) or a value.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Tag,
    Reserved,
    Value,
}

fn kind(raw: &str) -> Kind {
    if raw.starts_with('_') {
        Kind::Tag
    } else if is_reserved(raw) {
        Kind::Reserved
    } else {
        Kind::Value
    }
}

/// One category of a data block: a loop, or the single items of one
/// category gathered; its tags (lower case) and value tokens, row-major.
pub struct Table {
    /// The tags, lower case.
    pub tags: Vec<String>,
    /// The tags as written.
    pub tag_toks: Vec<Tok>,
    /// The values, row-major.
    pub values: Vec<Tok>,
    /// Whether it is a `loop_`.
    pub is_loop: bool,
    /// Byte range from `loop_` (or the first tag) to the end of the last value.
    pub span: (usize, usize),
    /// Its data block: the number of `data_` headers before it.
    pub block: usize,
}

impl Table {
    /// The number of rows.
    pub fn rows(&self) -> usize {
        self.values.len() / self.tags.len().max(1)
    }
    /// The column of `_category.name`.
    pub fn col(&self, name: &str) -> Option<usize> {
        self.tags
            .iter()
            .position(|t| t.split_once('.').map(|x| x.1) == Some(name))
    }
    /// The column of the full tag `tag` (lower case).
    fn tag_col(&self, tag: &str) -> Option<usize> {
        self.tags.iter().position(|t| t == tag)
    }
    /// The line of its first tag.
    fn line(&self) -> usize {
        self.tag_toks.first().map_or(0, |t| t.line())
    }
}

/// A parsed CIF text: every category of every data block, each value with
/// its byte span. Per data block, its loops in file order, then its
/// single-item categories.
pub struct Document<'a> {
    /// The text.
    pub text: &'a str,
    /// The categories.
    pub tables: Vec<Table>,
    /// The byte offset of each `data_` header.
    block_starts: Vec<usize>,
    /// Single items with no value: the tag (lower case) and its block.
    pub missing: Vec<(String, usize)>,
}

impl<'a> Document<'a> {
    /// Reads every category of `text`.
    ///
    /// # Errors
    /// A message naming the line for an unclosed text field or a loop whose
    /// values do not fill its rows.
    pub fn parse(text: &'a str) -> Result<Self, String> {
        let toks = tokenize(text)?;
        let mut doc = Document {
            text,
            tables: Vec::new(),
            block_starts: Vec::new(),
            missing: Vec::new(),
        };
        let mut single: Vec<(String, Table)> = Vec::new();
        let mut i = 0;
        while i < toks.len() {
            let r = doc.raw(toks[i]);
            match kind(r) {
                Kind::Reserved if r.get(..5).is_some_and(|p| p.eq_ignore_ascii_case("data_")) => {
                    doc.tables.extend(single.drain(..).map(|(_, t)| t));
                    doc.block_starts.push(toks[i].start());
                    i += 1;
                }
                Kind::Reserved if r.eq_ignore_ascii_case("loop_") => {
                    let (table, next) = doc.read_loop(&toks, i)?;
                    doc.tables.push(table);
                    i = next;
                }
                Kind::Tag => i = doc.add_single(&toks, i, &mut single),
                _ => i += 1,
            }
        }
        doc.tables.extend(single.into_iter().map(|(_, t)| t));
        Ok(doc)
    }

    /// The loop whose `loop_` is token `i`, and the token after it.
    fn read_loop(&self, toks: &[Tok], i: usize) -> Result<(Table, usize), String> {
        let start = toks[i].start();
        let t0 = i + 1;
        let mut i = t0;
        while i < toks.len() && kind(self.raw(toks[i])) == Kind::Tag {
            i += 1;
        }
        let tags: Vec<String> = toks[t0..i]
            .iter()
            .map(|t| self.raw(*t).to_ascii_lowercase())
            .collect();
        let v0 = i;
        while i < toks.len() && kind(self.raw(toks[i])) == Kind::Value {
            i += 1;
        }
        if !tags.is_empty() && !(i - v0).is_multiple_of(tags.len()) {
            return Err(format!(
                "line {}: loop of {} has {} values, not a multiple of its {} tags",
                toks[t0].line(),
                tags[0],
                i - v0,
                tags.len()
            ));
        }
        let end = if i > v0 { toks[i - 1].end() } else { start };
        let table = Table {
            tags,
            tag_toks: toks[t0..v0].to_vec(),
            values: toks[v0..i].to_vec(),
            is_loop: true,
            span: (start, end),
            block: self.block_starts.len(),
        };
        Ok((table, i))
    }

    /// Adds the single item whose tag is token `i` to its category's table
    /// (or to `missing`); the token after it.
    fn add_single(&mut self, toks: &[Tok], i: usize, single: &mut Vec<(String, Table)>) -> usize {
        let tag = self.raw(toks[i]).to_ascii_lowercase();
        let Some(v) = toks
            .get(i + 1)
            .filter(|t| kind(self.raw(**t)) == Kind::Value)
        else {
            self.missing.push((tag, self.block_starts.len()));
            return i + 1;
        };
        let cat = tag.split('.').next().unwrap_or(&tag).to_owned();
        match single.iter_mut().find(|(c, _)| *c == cat) {
            Some((_, t)) => {
                t.tags.push(tag);
                t.tag_toks.push(toks[i]);
                t.values.push(*v);
                t.span.1 = v.end();
            }
            None => single.push((
                cat,
                Table {
                    tags: vec![tag],
                    tag_toks: vec![toks[i]],
                    values: vec![*v],
                    is_loop: false,
                    span: (toks[i].start(), v.end()),
                    block: self.block_starts.len(),
                },
            )),
        }
        i + 2
    }

    /// Only the first data block (and anything before its header).
    #[must_use]
    pub fn first_block(mut self) -> Self {
        self.tables.retain(|t| t.block <= 1);
        self.missing.retain(|m| m.1 <= 1);
        self
    }

    /// Where the first data block ends (the start of the second, or the
    /// end of the text).
    pub fn block_end(&self) -> usize {
        self.block_starts.get(1).copied().unwrap_or(self.text.len())
    }

    /// The token's text as written.
    pub fn raw(&self, t: Tok) -> &'a str {
        &self.text[t.start()..t.end()]
    }

    /// The value: quotes and `;` delimiters removed; `None` for `.` and `?`.
    pub fn value(&self, t: Tok) -> Option<&'a str> {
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

    /// The table of the first data block holding `tag` (either `_cat.item`
    /// or `_cat_item` spelling) and the column.
    pub fn find(&self, tag: &str) -> Option<(&Table, usize)> {
        let norm = |s: &str| s.to_ascii_lowercase().replace('.', "_");
        let want = norm(tag);
        self.tables
            .iter()
            .filter(|t| t.block <= 1)
            .find_map(|t| t.tags.iter().position(|x| norm(x) == want).map(|c| (t, c)))
    }
    /// The table of the first data block holding `tag`.
    pub fn table(&self, tag: &str) -> Option<&Table> {
        self.find(tag).map(|(t, _)| t)
    }
    /// The value at `row`, `col` of `t`.
    pub fn get(&self, t: &Table, row: usize, col: usize) -> Option<&'a str> {
        self.value(t.values[row * t.tags.len() + col])
    }
    /// The number in the first row of `tag`.
    pub fn number(&self, tag: &str) -> Option<f64> {
        let (t, c) = self.find(tag)?;
        let v = self.get(t, 0, c)?;
        v.split('(').next()?.parse().ok()
    }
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
            tok.line(),
            crate::forms::show(t)
        )
    })?;
    finite(x).map_err(|()| {
        format!(
            "line {}: {what} {} is not a finite number",
            tok.line(),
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

/// A fresh pair of crystal frames for a data block.
const fn new_frames() -> [CrystalFrame; 2] {
    [
        CrystalFrame::new(FrameKind::Fractional),
        CrystalFrame::new(FrameKind::Cartesian),
    ]
}

/// Finds every value the transform changes.
///
/// # Errors
/// A message naming the line for malformed loops, an incomplete or
/// non-looped atom table, non-numeric or non-finite values, an unclosed
/// text field.
pub fn parse(text: &str) -> Result<Cif, String> {
    from_document(&Document::parse(text)?)
}

/// [`parse`] of a document already read (every data block of it, or the
/// blocks a caller kept: `rot assemble` reads the first).
///
/// # Errors
/// As [`parse`].
pub fn from_document(doc: &Document<'_>) -> Result<Cif, String> {
    if let Some((tag, _)) = doc
        .missing
        .iter()
        .find(|(t, _)| t.starts_with("_atom_sites.") || t.starts_with("_atom_site.cartn_"))
    {
        return Err(format!("{tag} has no value"));
    }
    let mut cif = Cif {
        positions: Vec::new(),
        coords: Vec::new(),
        idents: Vec::new(),
        aniso: Vec::new(),
        aniso_ids: Vec::new(),
        frames: Vec::new(),
        operators: Vec::new(),
    };
    let polymers = polymer_entities(doc);
    let mut block = new_frames();
    let mut current = 0;
    for t in &doc.tables {
        if t.block != current {
            cif.frames.extend(block.iter().filter(|f| f.complete()));
            block = new_frames();
            current = t.block;
        }
        if t.tags.is_empty() {
            continue;
        }
        if t.is_loop {
            loop_values(&mut cif, doc, t, polymers.as_deref())?;
            note_operators(&mut cif, &t.tags, t.line());
        } else {
            single_values(&mut cif, &mut block, doc, t)?;
        }
    }
    cif.frames.extend(block.iter().filter(|f| f.complete()));
    attach_aniso(&mut cif);
    Ok(cif)
}

/// Gives each atom the U of the `_atom_site_anisotrop` row whose `id` is
/// its `_atom_site.id` (the first atom of that id).
fn attach_aniso(cif: &mut Cif) {
    if cif.aniso_ids.is_empty() {
        return;
    }
    let mut by_id = std::collections::HashMap::new();
    for (k, a) in cif.idents.iter().enumerate() {
        by_id.entry(a.serial.clone()).or_insert(k);
    }
    for (id, u) in std::mem::take(&mut cif.aniso_ids) {
        if let Some(&k) = by_id.get(&id) {
            cif.idents[k].aniso.get_or_insert(u);
        }
    }
}

/// Reads the crystal-frame items of one single-item category.
fn single_values(
    cif: &mut Cif,
    block: &mut [CrystalFrame; 2],
    doc: &Document<'_>,
    t: &Table,
) -> Result<(), String> {
    for ((tag, tag_tok), &vtok) in t.tags.iter().zip(&t.tag_toks).zip(&t.values) {
        let (raw, v) = (doc.raw(*tag_tok), doc.raw(vtok));
        if tag.starts_with("_atom_site.cartn_") {
            return Err(format!(
                "line {}: {raw} is not in a loop; the atom table (_atom_site) must be looped",
                tag_tok.line()
            ));
        }
        note_operators(cif, std::slice::from_ref(tag), tag_tok.line());
        for (f, name) in block.iter_mut().zip(["fract_transf", "cartn_transf"]) {
            if let Some(rest) = tag.strip_prefix(&format!("_atom_sites.{name}_matrix[")) {
                if let [i, j] = indices(rest)[..] {
                    f.m.m[i - 1][j - 1] = value(vtok, v, raw)?;
                    f.m_tok[i - 1][j - 1] = Some((vtok, decimals(v)));
                }
            } else if let Some(rest) = tag.strip_prefix(&format!("_atom_sites.{name}_vector[")) {
                if let [i] = indices(rest)[..] {
                    f.v[i - 1] = value(vtok, v, raw)?;
                    f.v_tok[i - 1] = Some((vtok, decimals(v)));
                }
            }
        }
    }
    Ok(())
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
    doc: &Document<'_>,
    t: &Table,
    polymers: Option<&[&str]>,
) -> Result<(), String> {
    let xyz = ["x", "y", "z"].map(|c| t.tag_col(&format!("_atom_site.cartn_{c}")));
    if t.tags.iter().any(|t| t.starts_with("_atom_site.")) {
        if let Some(c) = xyz.iter().position(Option::is_none) {
            return Err(format!(
                "line {}: the _atom_site loop has no _atom_site.Cartn_{} column",
                t.line(),
                ["x", "y", "z"][c]
            ));
        }
    }
    if let [Some(x), Some(y), Some(z)] = xyz {
        atom_rows(cif, doc, t, [x, y, z], polymers)?;
    }
    aniso_rows(cif, doc, t)
}

/// Reads the atoms of an `_atom_site` loop whose coordinates are in
/// columns `xyz`.
fn atom_rows(
    cif: &mut Cif,
    doc: &Document<'_>,
    t: &Table,
    xyz: [usize; 3],
    polymers: Option<&[&str]>,
) -> Result<(), String> {
    let ident = Columns::new(t, polymers);
    cif.positions.reserve(t.rows());
    cif.idents.reserve(t.rows());
    cif.coords.reserve(t.rows());
    for row in t.values.chunks(t.tags.len()) {
        let mut p = [0.0; 3];
        let mut tk = [row[0]; 3];
        let mut dec = 3;
        for (i, c) in xyz.into_iter().enumerate() {
            let s = doc.raw(row[c]);
            p[i] = value(row[c], s, "coordinate")?;
            tk[i] = row[c];
            dec = dec.max(decimals(s));
        }
        let atom = ident.atom(doc, row, p, cif.positions.len())?;
        cif.idents.push(atom);
        cif.positions.push(p);
        cif.coords.push((tk, dec));
    }
    Ok(())
}

/// Reads the tensors of an `_atom_site_anisotrop` loop (none in another).
fn aniso_rows(cif: &mut Cif, doc: &Document<'_>, t: &Table) -> Result<(), String> {
    let col = |letter: &str, s: &str| t.tag_col(&format!("_atom_site_anisotrop.{letter}{s}"));
    let is_b = ANISO.iter().all(|s| col("u", s).is_none());
    let aniso: Vec<Option<usize>> = ANISO
        .iter()
        .map(|s| col("u", s).or_else(|| col("b", s)))
        .collect();
    let present = aniso.iter().filter(|c| c.is_some()).count();
    if present > 0 && present < 6 {
        return Err(format!(
            "line {}: the _atom_site_anisotrop loop has {present} of the six tensor \
             elements U[i][j] (or B[i][j]); all six are needed to rotate it",
            t.line()
        ));
    }
    if present == 6 {
        let cols: Vec<usize> = aniso.into_iter().flatten().collect();
        let id = t.tag_col("_atom_site_anisotrop.id");
        // B = 8π² U.
        let scale = if is_b {
            1.0 / (8.0 * std::f64::consts::PI * std::f64::consts::PI)
        } else {
            1.0
        };
        for row in t.values.chunks(t.tags.len()) {
            let mut u = [0.0; 6];
            let mut tk = [row[0]; 6];
            let mut dec = 4;
            for (i, c) in cols.iter().enumerate() {
                let s = doc.raw(row[*c]);
                u[i] = value(row[*c], s, "tensor element")?;
                tk[i] = row[*c];
                dec = dec.max(decimals(s));
            }
            if let Some(v) = id.and_then(|c| doc.value(row[c])) {
                cif.aniso_ids.push((v.to_owned(), u.map(|x| x * scale)));
            }
            cif.aniso.push((tk, dec, u));
        }
    }
    Ok(())
}

/// The identity columns of an `_atom_site` loop: the author's items where
/// present, else the label items.
struct Columns<'p> {
    chain: Option<usize>,
    label_chain: Option<usize>,
    resnum: Option<usize>,
    name: Option<usize>,
    resname: Option<usize>,
    icode: Option<usize>,
    altloc: Option<usize>,
    element: Option<usize>,
    model: Option<usize>,
    record: Option<usize>,
    serial: Option<usize>,
    occupancy: Option<usize>,
    b_iso: Option<usize>,
    /// `label_entity_id` and the polymer entities, when the file lists
    /// its entities.
    entity: Option<(usize, &'p [&'p str])>,
}

impl<'p> Columns<'p> {
    fn new(t: &Table, polymers: Option<&'p [&'p str]>) -> Self {
        let item = |n: &str| t.tag_col(&format!("_atom_site.{n}"));
        let pick = |a: &str, b: &str| item(a).or_else(|| item(b));
        Self {
            chain: pick("auth_asym_id", "label_asym_id"),
            label_chain: pick("label_asym_id", "auth_asym_id"),
            resnum: pick("auth_seq_id", "label_seq_id"),
            name: pick("auth_atom_id", "label_atom_id"),
            resname: pick("auth_comp_id", "label_comp_id"),
            icode: item("pdbx_pdb_ins_code"),
            altloc: item("label_alt_id"),
            element: item("type_symbol"),
            model: item("pdbx_pdb_model_num"),
            record: item("group_pdb"),
            serial: item("id"),
            occupancy: item("occupancy"),
            b_iso: item("b_iso_or_equiv"),
            entity: item("label_entity_id").zip(polymers),
        }
    }

    /// The atom of one row.
    fn atom(
        &self,
        doc: &Document<'_>,
        row: &[Tok],
        xyz: [f64; 3],
        index: usize,
    ) -> Result<Atom, String> {
        let line = row[0].line();
        let text = |c: usize| doc.value(row[c]).unwrap_or("");
        let get = |c: Option<usize>| c.map_or("", text).to_owned();
        let model = match self.model {
            None => 1,
            Some(c) => text(c).parse().map_err(|_| {
                format!(
                    "line {line}: model number {:?} is not a number",
                    doc.raw(row[c])
                )
            })?,
        };
        let (resname, name) = (get(self.resname), get(self.name));
        let given = self.element.map_or("", text);
        let element = if is_known_element(given) {
            given.to_ascii_uppercase()
        } else {
            element_of(given, &format!(" {name}"), &resname)
        };
        let polymer = match self.entity {
            Some((c, polymers)) => polymers.contains(&text(c)),
            None => is_polymer(self.record.map(text), &resname),
        };
        Ok(Atom {
            model,
            record: self.record.map_or("", text).to_ascii_uppercase(),
            serial: get(self.serial),
            occupancy: self
                .occupancy
                .and_then(|c| number(text(c)).filter(|x| x.is_finite())),
            b_iso: self
                .b_iso
                .and_then(|c| number(text(c)).filter(|x| x.is_finite())),
            aniso: None,
            chain: get(self.chain),
            label_chain: get(self.label_chain),
            resnum: get(self.resnum),
            icode: get(self.icode),
            altloc: get(self.altloc),
            polymer,
            name,
            resname,
            element,
            xyz,
            index,
            line,
        })
    }
}

/// The polymer entities of the first data block: `_entity.id` whose
/// `_entity.type` is `polymer`, and every `_entity_poly.entity_id`; `None`
/// when the file lists neither (then the record type or the residue name
/// decides, [`is_polymer`]).
fn polymer_entities<'a>(doc: &Document<'a>) -> Option<Vec<&'a str>> {
    let column = |tag: &str| {
        let (t, c) = doc.find(tag)?;
        Some((0..t.rows()).map(move |r| doc.get(t, r, c)))
    };
    let types = column("_entity.type");
    let poly = column("_entity_poly.entity_id");
    if types.is_none() && poly.is_none() {
        return None;
    }
    let mut out: Vec<&str> = poly.into_iter().flatten().flatten().collect();
    if let (Some(ids), Some(types)) = (column("_entity.id"), types) {
        out.extend(
            ids.zip(types)
                .filter(|(_, ty)| ty.is_some_and(|ty| ty.eq_ignore_ascii_case("polymer")))
                .filter_map(|(id, _)| id),
        );
    }
    Some(out)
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
    let width = tok.end() - tok.start();
    let room = width + tok.pad();
    let keep_space = usize::from(tok.pad() > 0);
    let text = if s.len() + keep_space <= room {
        format!("{s:<room$}")
    } else {
        format!("{s}{}", " ".repeat(keep_space))
    };
    Some(Edit {
        start: tok.start(),
        end: tok.end() + tok.pad(),
        text,
    })
}

impl Parsed for Cif {
    fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }

    fn atom(&self, i: usize) -> AtomRef {
        AtomRef {
            line: self.coords[i].0[0].line(),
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
        tok.line()
    )
}

#[cfg(test)]
mod tests {
    use super::Document;
    use std::process::Command;

    /// A second data block that mixes loops and single items of one
    /// category, quotes, a text field, `.`/`?` and comments.
    const EXTRA: &str = "\ndata_second\n_cell.length_a 7.0 # a comment\nloop_\n_x.id\n_x.name\n\
        1 'it''s a' 2 \"b c\"\n3 .\n4 ?\n_cell.length_b 8\n_note.text\n;line one\nline two\n;\n";

    /// `(block, tag, value)` of every value, grouped by block and tag in
    /// file order, newlines shown as `\n`.
    fn ours(text: &str) -> Vec<String> {
        let doc = Document::parse(text).unwrap();
        let mut out: Vec<(usize, String, String)> = Vec::new();
        for t in &doc.tables {
            for (c, tag) in t.tags.iter().enumerate() {
                for r in 0..t.rows() {
                    let v = doc.get(t, r, c).unwrap_or("").replace('\n', "\\n");
                    out.push((t.block, tag.clone(), v));
                }
            }
        }
        out.sort_by(|a, b| (a.0, &a.1).cmp(&(b.0, &b.1)));
        out.into_iter()
            .map(|(b, t, v)| format!("{b}\t{t}\t{v}"))
            .collect()
    }

    const GEMMI: &str = r#"
import sys, gemmi
doc = gemmi.cif.read_string(sys.stdin.read())
out = []
for b, block in enumerate(doc):
    for item in block:
        if item.pair is not None:
            tags, rows = [item.pair[0]], [[item.pair[1]]]
        elif item.loop is not None:
            l = item.loop
            tags = list(l.tags)
            rows = [[l[r, c] for c in range(l.width())] for r in range(l.length())]
        else:
            continue
        for c, tag in enumerate(tags):
            for row in rows:
                v = gemmi.cif.as_string(row[c]).replace("\n", "\\n")
                out.append((b + 1, tag.lower(), v))
out.sort(key=lambda x: (x[0], x[1]))
for b, t, v in out:
    print(f"{b}\t{t}\t{v}")
"#;

    /// Every value of a real wwPDB entry and of a block of odd syntax, as
    /// the one reader sees it, equals gemmi's reading.
    #[test]
    fn every_value_matches_gemmi() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/5i55.cif");
        let text = std::fs::read_to_string(path).unwrap() + EXTRA;
        let run = Command::new("python3")
            .args(["-c", GEMMI])
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .spawn();
        let Ok(mut child) = run else {
            assert!(
                std::env::var_os("CI").is_none(),
                "python3 is required under CI"
            );
            return;
        };
        std::io::Write::write_all(&mut child.stdin.take().unwrap(), text.as_bytes()).unwrap();
        let out = child.wait_with_output().unwrap();
        if !out.status.success() {
            assert!(
                std::env::var_os("CI").is_none(),
                "gemmi is required under CI"
            );
            eprintln!("skipped: gemmi is not installed");
            return;
        }
        let theirs: Vec<String> = String::from_utf8(out.stdout)
            .unwrap()
            .lines()
            .map(str::to_owned)
            .collect();
        let ours = ours(&text);
        assert!(ours.len() > 1000, "{} values", ours.len());
        assert_eq!(ours, theirs);
    }

    /// A loop whose values do not fill its rows is an error naming its line.
    #[test]
    fn a_short_loop_names_its_line() {
        let e = Document::parse("data_a\n\nloop_\n_x.a\n_x.b\n1 2 3\n")
            .err()
            .unwrap();
        assert!(e.starts_with("line 4: loop of _x.a has 3 values"), "{e}");
    }
}
