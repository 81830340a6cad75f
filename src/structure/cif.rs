//! mmCIF: `_atom_site.Cartn_x/y/z`, `_atom_site_anisotrop.U[i][j]` (or
//! `B[i][j]`) and `_atom_sites.fract_transf_matrix[i][j]` / `_vector[i]`.
//! A small tokenizer (quotes, `;` text fields, comments) finds the value
//! tokens; each is rewritten in its own place with the same number of
//! decimals, padded to keep the columns aligned.

use super::{reframe, rotate_tensor, Edit, Parsed};
use rotcore::{Matrix3, Vec3};

/// A value token: byte range and the run of spaces after it.
#[derive(Clone, Copy, Debug)]
struct Tok {
    start: usize,
    end: usize,
    /// Spaces (not newlines) after the token.
    pad: usize,
}

/// A value token and its number of decimals.
type Slot = (Tok, usize);

/// A parsed mmCIF file.
pub struct Cif {
    positions: Vec<[f64; 3]>,
    coords: Vec<[Slot; 3]>,
    aniso: Vec<([Slot; 6], [f64; 6])>,
    frame: Option<Frame>,
}

struct Frame {
    s: Matrix3<f64>,
    u: Vec3<f64>,
    s_tok: [[Option<(Tok, usize)>; 3]; 3],
    u_tok: [Option<(Tok, usize)>; 3],
}

fn tokenize(text: &str) -> Vec<(Tok, &str)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let mut line_start = true;
    while i < b.len() {
        let c = b[i];
        if c == b'\n' {
            line_start = true;
            i += 1;
            continue;
        }
        if c == b' ' || c == b'\t' || c == b'\r' {
            line_start = false;
            i += 1;
            continue;
        }
        let start = i;
        if line_start && c == b';' {
            // Text field: up to a line that starts with ';'.
            i = text[i + 1..].find("\n;").map_or(b.len(), |k| i + 1 + k + 2);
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
        } else {
            while i < b.len() && !b[i].is_ascii_whitespace() {
                i += 1;
            }
        }
        line_start = false;
        let mut pad = 0;
        while i + pad < b.len() && (b[i + pad] == b' ' || b[i + pad] == b'\t') {
            pad += 1;
        }
        out.push((Tok { start, end: i, pad }, &text[start..i]));
    }
    out
}

fn is_reserved(t: &str) -> bool {
    let l = t.to_ascii_lowercase();
    l == "loop_"
        || l.starts_with("data_")
        || l.starts_with("save_")
        || l == "global_"
        || l == "stop_"
}

fn number(t: &str) -> Option<f64> {
    let core = t.split('(').next()?;
    core.parse().ok()
}

const ANISO: [&str; 6] = ["[1][1]", "[2][2]", "[3][3]", "[1][2]", "[1][3]", "[2][3]"];

/// Finds every value the transform changes.
///
/// # Errors
/// A message for malformed loops or non-numeric coordinates.
pub fn parse(text: &str) -> Result<Cif, String> {
    let toks = tokenize(text);
    let line_of = |pos: usize| text[..pos].matches('\n').count() + 1;
    let mut cif = Cif {
        positions: Vec::new(),
        coords: Vec::new(),
        aniso: Vec::new(),
        frame: None,
    };
    let mut frame = Frame {
        s: Matrix3::IDENTITY,
        u: Vec3::ZERO,
        s_tok: [[None; 3]; 3],
        u_tok: [None; 3],
    };
    let mut k = 0;
    while k < toks.len() {
        let (_, t) = toks[k];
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
            if !values.len().is_multiple_of(tags.len()) {
                return Err(format!(
                    "line {}: loop has {} values for {} tags",
                    line_of(toks[vstart.min(toks.len() - 1)].0.start),
                    values.len(),
                    tags.len()
                ));
            }
            let col = |name: &str| tags.iter().position(|t| t == name);
            if let (Some(x), Some(y), Some(z)) = (
                col("_atom_site.cartn_x"),
                col("_atom_site.cartn_y"),
                col("_atom_site.cartn_z"),
            ) {
                for row in values.chunks(tags.len()) {
                    let mut p = [0.0; 3];
                    let mut tk = [(row[0].0, 0usize); 3];
                    for (i, c) in [x, y, z].into_iter().enumerate() {
                        let (tok, s) = row[c];
                        p[i] = number(s).ok_or_else(|| {
                            format!(
                                "line {}: coordinate {s:?} is not a number",
                                line_of(tok.start)
                            )
                        })?;
                        tk[i] = (tok, decimals(s));
                    }
                    cif.positions.push(p);
                    cif.coords.push(tk);
                }
            }
            let aniso_cols: Option<Vec<usize>> = ANISO
                .iter()
                .map(|s| {
                    col(&format!("_atom_site_anisotrop.u{s}"))
                        .or_else(|| col(&format!("_atom_site_anisotrop.b{s}")))
                })
                .collect();
            if let Some(cols) = aniso_cols {
                for row in values.chunks(tags.len()) {
                    let mut u = [0.0; 6];
                    let mut tk = [(row[0].0, 0usize); 6];
                    for (i, c) in cols.iter().enumerate() {
                        let (tok, s) = row[*c];
                        u[i] = number(s).ok_or_else(|| {
                            format!(
                                "line {}: tensor element {s:?} is not a number",
                                line_of(tok.start)
                            )
                        })?;
                        tk[i] = (tok, decimals(s));
                    }
                    cif.aniso.push((tk, u));
                }
            }
            continue;
        }
        if t.starts_with('_') && k + 1 < toks.len() {
            let tag = t.to_ascii_lowercase();
            let (vtok, v) = toks[k + 1];
            if let Some(rest) = tag.strip_prefix("_atom_sites.fract_transf_matrix[") {
                let ij: Vec<usize> = rest
                    .trim_end_matches(']')
                    .split("][")
                    .filter_map(|d| d.parse().ok())
                    .collect();
                if let [i @ 1..=3, j @ 1..=3] = ij[..] {
                    if let Some(x) = number(v) {
                        frame.s.m[i - 1][j - 1] = x;
                        frame.s_tok[i - 1][j - 1] = Some((vtok, decimals(v)));
                    }
                }
            } else if let Some(rest) = tag.strip_prefix("_atom_sites.fract_transf_vector[") {
                if let Ok(i @ 1..=3) = rest.trim_end_matches(']').parse::<usize>() {
                    if let Some(x) = number(v) {
                        frame.u[i - 1] = x;
                        frame.u_tok[i - 1] = Some((vtok, decimals(v)));
                    }
                }
            }
            k += 2;
            continue;
        }
        k += 1;
    }
    if frame.s_tok.iter().flatten().all(Option::is_some) {
        cif.frame = Some(frame);
    }
    Ok(cif)
}

fn decimals(s: &str) -> usize {
    let core = s.split('(').next().unwrap_or(s);
    core.split_once('.').map_or(0, |(_, d)| {
        d.chars().take_while(char::is_ascii_digit).count()
    })
}

/// Rewrites one token with `decimals` places, keeping the column: the new
/// text takes the token's width plus the spaces after it, leaving at least
/// one space where there was one.
fn edit(tok: Tok, decimals: usize, x: f64) -> Edit {
    let s = super::decimal(x, decimals);
    let width = tok.end - tok.start;
    let room = width + tok.pad;
    let keep_space = usize::from(tok.pad > 0);
    let text = if s.len() + keep_space <= room {
        format!("{s:<room$}")
    } else {
        format!("{s}{}", " ".repeat(keep_space))
    };
    Edit {
        start: tok.start,
        end: tok.end + tok.pad,
        text,
    }
}

impl Parsed for Cif {
    fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }

    fn edits(&self, new: &[[f64; 3]], r: &Matrix3<f64>, t: Vec3<f64>) -> Result<Vec<Edit>, String> {
        let mut edits = Vec::with_capacity(3 * new.len());
        for (p, toks) in new.iter().zip(&self.coords) {
            for i in 0..3 {
                edits.push(edit(toks[i].0, toks[i].1, p[i]));
            }
        }
        for (toks, u) in &self.aniso {
            let u2 = rotate_tensor(r, *u);
            for i in 0..6 {
                edits.push(edit(toks[i].0, toks[i].1, u2[i]));
            }
        }
        if let Some(f) = &self.frame {
            let (s2, u2) = reframe(&f.s, f.u, r, t);
            for i in 0..3 {
                for j in 0..3 {
                    if let Some((tok, d)) = f.s_tok[i][j] {
                        edits.push(edit(tok, d.max(6), s2.m[i][j]));
                    }
                }
                if let Some((tok, d)) = f.u_tok[i] {
                    edits.push(edit(tok, d.max(5), u2[i]));
                }
            }
        }
        Ok(edits)
    }
}
