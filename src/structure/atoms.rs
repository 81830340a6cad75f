//! Atoms with their identities, for pairing two structures (or the models
//! of one) atom by atom: model, chain, residue number, insertion code, atom
//! name, alternate location and element, read from PDB or mmCIF in the
//! same order as the coordinate edits of [`super::pdb`] and [`super::cif`],
//! so that `index` addresses the file's coordinates.
//!
//! mmCIF uses the author's chain, residue number and atom name
//! (`auth_asym_id`, `auth_seq_id`, `auth_atom_id`) where present, as the
//! PDB format does, and the label items otherwise.

use super::{cif, Format};
use std::collections::HashMap;

/// One atom record.
#[derive(Clone, Debug, PartialEq)]
pub struct Atom {
    /// Model number (1 when the file has no models).
    pub model: i64,
    /// Chain identifier.
    pub chain: String,
    /// Residue number, as written.
    pub resnum: String,
    /// Insertion code (empty when none).
    pub icode: String,
    /// Atom name.
    pub name: String,
    /// Alternate location (empty when none).
    pub altloc: String,
    /// Residue name.
    pub resname: String,
    /// Element symbol, upper case (from the atom name when the file has none).
    pub element: String,
    /// Coordinates, Å.
    pub xyz: [f64; 3],
    /// Position among the file's atoms (the order of its coordinate edits).
    pub index: usize,
    /// Line number, for messages.
    pub line: usize,
}

/// The identity atoms are paired by: (chain, residue number, insertion
/// code, atom name).
pub type Key = (String, String, String, String);

impl Atom {
    /// The pairing key.
    pub fn key(&self) -> Key {
        (
            self.chain.clone(),
            self.resnum.clone(),
            self.icode.clone(),
            self.name.clone(),
        )
    }
    /// Hydrogen or deuterium.
    pub fn is_hydrogen(&self) -> bool {
        self.element == "H" || self.element == "D"
    }
}

/// `chain/resnum[icode] name` for messages.
pub fn describe(k: &Key) -> String {
    let chain = if k.0.is_empty() { "_" } else { &k.0 };
    format!("{chain}/{}{} {}", k.1, k.2, k.3)
}

/// Which atoms take part: `ca`, `backbone` (N CA C O), `heavy` (no H/D), `all`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Selection {
    /// Cα atoms (name CA, element C).
    Ca,
    /// N, CA, C and O.
    Backbone,
    /// Every atom but hydrogen and deuterium.
    Heavy,
    /// Every atom.
    All,
}

impl Selection {
    /// Whether `a` is selected.
    pub fn contains(self, a: &Atom) -> bool {
        match self {
            Self::Ca => a.name == "CA" && a.element == "C",
            Self::Backbone => {
                matches!(a.name.as_str(), "N" | "CA" | "C" | "O")
                    && !a.is_hydrogen()
                    && a.element != "CA"
            }
            Self::Heavy => !a.is_hydrogen(),
            Self::All => true,
        }
    }
    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ca => "ca",
            Self::Backbone => "backbone",
            Self::Heavy => "heavy",
            Self::All => "all",
        }
    }
}

/// The element from a PDB atom name (columns 13–16) when columns 77–78 are
/// blank: a name starting in column 13 has a two-letter element, one
/// starting in column 14 a one-letter element.
fn element_from_name(raw: &str, resname: &str) -> String {
    let b = raw.as_bytes();
    let letters: String = raw.chars().filter(char::is_ascii_alphabetic).collect();
    if letters.is_empty() {
        return String::new();
    }
    let first = letters[..1].to_ascii_uppercase();
    if b.first().is_some_and(|c| *c == b' ' || c.is_ascii_digit()) {
        return first;
    }
    // Column 13 holds a letter: a two-letter element only for ions whose
    // residue is the element itself (CA, ZN, FE, ...); otherwise hydrogens
    // named HG21 and the like.
    let two = letters.get(..2).unwrap_or(&letters).to_ascii_uppercase();
    if resname.trim().eq_ignore_ascii_case(&two) {
        two
    } else {
        first
    }
}

fn column(b: &str, from: usize, to: usize) -> &str {
    b.get(from..to.min(b.len())).unwrap_or("").trim()
}

/// Reads the atoms of a PDB file.
fn pdb_atoms(text: &str) -> Result<Vec<Atom>, String> {
    let mut out = Vec::new();
    let mut model = 1;
    let mut index = 0;
    for (i, line) in text.split_inclusive('\n').enumerate() {
        let n = i + 1;
        let b = line.trim_end_matches(['\n', '\r']);
        let u = b.as_bytes();
        if u.len() >= 5
            && u[..5].eq_ignore_ascii_case(b"MODEL")
            && u.get(5).is_none_or(|c| *c == b' ')
        {
            let field = column(b, 6, 80);
            model = field.parse().map_err(|_| {
                format!("line {n}: MODEL record with serial {field:?}, not a number")
            })?;
            continue;
        }
        let is_atom = (u.len() >= 4 && u[..4].eq_ignore_ascii_case(b"ATOM"))
            || (u.len() >= 6 && u[..6].eq_ignore_ascii_case(b"HETATM"));
        if !is_atom {
            continue;
        }
        if b.len() < 54 || !b.is_char_boundary(54) || !b[..54].is_ascii() {
            return Err(format!(
                "line {n}: ATOM/HETATM record too short for its coordinates"
            ));
        }
        let num = |a: usize, z: usize, what: &str| -> Result<f64, String> {
            let s = &b[a..z];
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("line {n}: {what} {s:?} is not a finite number"))
        };
        let xyz = [num(30, 38, "x")?, num(38, 46, "y")?, num(46, 54, "z")?];
        let resname = column(b, 17, 20).to_owned();
        let element = match column(b, 76, 78) {
            "" => element_from_name(&b[12..16], &resname),
            e => e.to_ascii_uppercase(),
        };
        out.push(Atom {
            model,
            chain: column(b, 21, 22).to_owned(),
            resnum: column(b, 22, 26).to_owned(),
            icode: column(b, 26, 27).to_owned(),
            name: column(b, 12, 16).to_owned(),
            altloc: column(b, 16, 17).to_owned(),
            resname,
            element,
            xyz,
            index,
            line: n,
        });
        index += 1;
    }
    Ok(out)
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

/// Reads the atoms of the `_atom_site` loops of an mmCIF file.
fn cif_atoms(text: &str) -> Result<Vec<Atom>, String> {
    let toks = cif::tokenize(text)?;
    let mut out = Vec::new();
    let mut k = 0;
    while k < toks.len() {
        if !toks[k].1.eq_ignore_ascii_case("loop_") {
            k += 1;
            continue;
        }
        k += 1;
        let mut tags = Vec::new();
        while k < toks.len() && toks[k].1.starts_with('_') {
            tags.push(toks[k].1.to_ascii_lowercase());
            k += 1;
        }
        let start = k;
        while k < toks.len() && !toks[k].1.starts_with('_') && !cif::is_reserved(toks[k].1) {
            k += 1;
        }
        let col = |name: &str| tags.iter().position(|t| t == &format!("_atom_site.{name}"));
        let (Some(x), Some(y), Some(z)) = (col("cartn_x"), col("cartn_y"), col("cartn_z")) else {
            continue;
        };
        let pick = |names: &[&str]| names.iter().find_map(|n| col(n));
        let chain = pick(&["auth_asym_id", "label_asym_id"]);
        let resnum = pick(&["auth_seq_id", "label_seq_id"]);
        let name = pick(&["auth_atom_id", "label_atom_id"]);
        let resname = pick(&["auth_comp_id", "label_comp_id"]);
        let icode = col("pdbx_pdb_ins_code");
        let altloc = col("label_alt_id");
        let element = col("type_symbol");
        let model = col("pdbx_pdb_model_num");
        let values = &toks[start..k];
        if tags.is_empty() || !values.len().is_multiple_of(tags.len()) {
            return Err("the _atom_site loop has a partial row".to_owned());
        }
        for row in values.chunks(tags.len()) {
            let line = row[0].0.line;
            let get = |c: Option<usize>| c.map_or("", |c| unquote(row[c].1)).to_owned();
            let num = |c: usize| -> Result<f64, String> {
                let s = row[c].1.split('(').next().unwrap_or("");
                s.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        format!(
                            "line {line}: coordinate {:?} is not a finite number",
                            row[c].1
                        )
                    })
            };
            let model = match model {
                None => 1,
                Some(c) => unquote(row[c].1).parse().map_err(|_| {
                    format!("line {line}: model number {:?} is not a number", row[c].1)
                })?,
            };
            let resname = get(resname);
            let name = get(name);
            let element = match get(element) {
                e if e.is_empty() => element_from_name(&format!(" {name}"), &resname),
                e => e.to_ascii_uppercase(),
            };
            out.push(Atom {
                model,
                chain: get(chain),
                resnum: get(resnum),
                icode: get(icode),
                name,
                altloc: get(altloc),
                resname,
                element,
                xyz: [num(x)?, num(y)?, num(z)?],
                index: out.len(),
                line,
            });
        }
    }
    Ok(out)
}

/// Reads every atom of a PDB or mmCIF text.
///
/// # Errors
/// A message naming the line of a malformed record; XYZ files carry no
/// atom identities and are refused.
pub fn read(text: &str, format: Format) -> Result<Vec<Atom>, String> {
    match format {
        Format::Pdb => pdb_atoms(text),
        Format::Cif => cif_atoms(text),
        Format::Xyz => Err(
            "XYZ files have no chain, residue or atom names to pair atoms by; use PDB or mmCIF"
                .to_owned(),
        ),
    }
}

/// The model numbers present, in file order.
pub fn models(atoms: &[Atom]) -> Vec<i64> {
    let mut out: Vec<i64> = Vec::new();
    for a in atoms {
        if !out.contains(&a.model) {
            out.push(a.model);
        }
    }
    out
}

/// The selected atoms of one model, one per key (the first alternate
/// location), in file order, by key.
///
/// # Errors
/// A message for an atom that appears twice with the same alternate
/// location (or none): the pairing would be ambiguous.
pub fn index_model(
    atoms: &[Atom],
    model: i64,
    sel: Selection,
) -> Result<(Vec<&Atom>, HashMap<Key, usize>), String> {
    let mut list: Vec<&Atom> = Vec::new();
    let mut by_key: HashMap<Key, usize> = HashMap::new();
    for a in atoms.iter().filter(|a| a.model == model && sel.contains(a)) {
        let key = a.key();
        if let Some(&i) = by_key.get(&key) {
            let first = list[i];
            if first.altloc == a.altloc {
                return Err(format!(
                    "atom {} appears twice in model {model} (lines {} and {}); atoms are paired \
                     by chain, residue number, insertion code and name, which must be unique",
                    describe(&key),
                    first.line,
                    a.line
                ));
            }
            continue; // a later alternate location: the first is kept
        }
        by_key.insert(key, list.len());
        list.push(a);
    }
    Ok((list, by_key))
}

/// Standard atomic masses (u) of the elements found in biomolecular
/// structures; `None` for an element not in the table.
pub fn mass(element: &str) -> Option<f64> {
    Some(match element {
        "H" => 1.008,
        "D" => 2.014,
        "C" => 12.011,
        "N" => 14.007,
        "O" => 15.999,
        "F" => 18.998,
        "NA" => 22.990,
        "MG" => 24.305,
        "AL" => 26.982,
        "SI" => 28.085,
        "P" => 30.974,
        "S" => 32.06,
        "CL" => 35.45,
        "K" => 39.098,
        "CA" => 40.078,
        "MN" => 54.938,
        "FE" => 55.845,
        "CO" => 58.933,
        "NI" => 58.693,
        "CU" => 63.546,
        "ZN" => 65.38,
        "SE" => 78.971,
        "BR" => 79.904,
        "MO" => 95.95,
        "CD" => 112.41,
        "I" => 126.90,
        "PT" => 195.08,
        "HG" => 200.59,
        "U" => 238.03,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elements_from_names() {
        assert_eq!(element_from_name(" CA ", "ALA"), "C");
        assert_eq!(element_from_name("CA  ", "CA"), "CA");
        assert_eq!(element_from_name("HG21", "THR"), "H");
        assert_eq!(element_from_name("1HB ", "ALA"), "H");
        assert_eq!(element_from_name("ZN  ", "ZN"), "ZN");
    }
}
