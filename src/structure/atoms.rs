//! Atoms with their identities, for pairing two structures (or the models
//! of one) atom by atom: model, record type, chain, residue number,
//! insertion code, atom name, alternate location and element. They are
//! read by the one reader of each format ([`super::pdb::parse`],
//! [`super::cif::parse`]) in the same pass as the coordinates it edits, so
//! `index` addresses the file's coordinates.
//!
//! mmCIF uses the author's chain, residue number and atom name
//! (`auth_asym_id`, `auth_seq_id`, `auth_atom_id`) where present, as the
//! PDB format does, and the label items otherwise.
//!
//! Selections: `ca` and `backbone` take polymer atoms only — in mmCIF
//! with entities, the atoms whose `label_entity_id` is a polymer entity
//! (`_entity.type` `polymer`, or listed in `_entity_poly`), modified
//! residues written HETATM included; otherwise ATOM records (PDB columns
//! 1–4, mmCIF `_atom_site.group_PDB`), or, where the file does not say,
//! the standard amino-acid residues and MSE — so that waters and ligands
//! with atoms named N, CA, C or O are never counted.

use std::collections::HashMap;

/// One atom record.
#[derive(Clone, Debug, PartialEq)]
pub struct Atom {
    /// Model number (1 when the file has no models).
    pub model: i64,
    /// Record type: `ATOM` or `HETATM` (PDB columns 1–6, mmCIF
    /// `_atom_site.group_PDB`); empty where the file has none (GRO, or an
    /// mmCIF without `group_PDB`).
    pub record: String,
    /// Atom serial number, as written (PDB columns 7–11, mmCIF
    /// `_atom_site.id`, GRO columns 16–20).
    pub serial: String,
    /// Chain identifier: the author's (PDB columns 22, mmCIF
    /// `auth_asym_id`, else `label_asym_id`).
    pub chain: String,
    /// The label chain (mmCIF `label_asym_id`, else `auth_asym_id`; the
    /// chain identifier in PDB, empty in GRO).
    pub label_chain: String,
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
    /// Occupancy (PDB columns 55–60, mmCIF `_atom_site.occupancy`);
    /// `None` where the file has none or it is not a finite number.
    pub occupancy: Option<f64>,
    /// Isotropic displacement B, Å² (PDB columns 61–66, mmCIF
    /// `_atom_site.B_iso_or_equiv`); `None` where the file has none or it
    /// is not a finite number.
    pub b_iso: Option<f64>,
    /// Anisotropic displacement U11, U22, U33, U12, U13, U23, Å² (PDB
    /// ANISOU record right after the atom naming it, columns 29–70 × 10⁻⁴;
    /// mmCIF `_atom_site_anisotrop` row of the atom's `id`, `U[i][j]`, or
    /// `B[i][j]` / 8π²); `None` where the file has none.
    pub aniso: Option<[f64; 6]>,
    /// Position among the file's atoms (the order of its coordinate edits).
    pub index: usize,
    /// Line number, for messages.
    pub line: usize,
    /// A polymer atom: of a polymer entity (mmCIF with entities), else an
    /// ATOM record, or a standard residue where the file has no record type.
    pub polymer: bool,
}

/// One CONECT record (PDB) resolved to atoms: the atom and those bonded
/// to it, as indices into the file's atoms ([`Atom::index`]), in the
/// record's order. A serial resolves to the first atom with that serial
/// (in a file of models, the first model's); a bonded serial that names
/// no atom is left out, and a record whose first serial names none, or
/// whose bonded serials all name none, is not kept.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Conect {
    /// The atom the record is about (columns 7–11).
    pub atom: usize,
    /// The atoms bonded to it (columns 12–31, five columns each).
    pub bonded: Vec<usize>,
    /// The record's line, for messages.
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

/// The standard amino acids (and selenomethionine, written HETATM in PDB
/// files but part of the chain).
const STANDARD: [&str; 21] = [
    "ALA", "ARG", "ASN", "ASP", "CYS", "GLN", "GLU", "GLY", "HIS", "ILE", "LEU", "LYS", "MET",
    "PHE", "PRO", "SER", "THR", "TRP", "TYR", "VAL", "MSE",
];

/// Whether an atom of residue `resname` belongs to the polymer: `record`
/// is `ATOM`, or `HETATM` of a standard residue (MSE), or (no record type
/// in the file: `None`) a standard residue.
pub fn is_polymer(record: Option<&str>, resname: &str) -> bool {
    let standard = STANDARD.iter().any(|r| resname.eq_ignore_ascii_case(r));
    match record {
        Some(r) if r.eq_ignore_ascii_case("ATOM") => true,
        _ => standard,
    }
}

/// Which atoms take part: `ca`, `backbone` (N CA C O), `heavy` (no H/D), `all`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Selection {
    /// Cα atoms (name CA, element C) of the polymer (mmCIF: polymer
    /// entities; else ATOM records or standard residues).
    Ca,
    /// N, CA, C and O of the polymer (not waters or ligands).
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
            Self::Ca => a.polymer && a.name == "CA" && a.element == "C",
            Self::Backbone => {
                a.polymer
                    && matches!(a.name.as_str(), "N" | "CA" | "C" | "O")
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

/// The element of an atom: the file's own symbol, upper-cased, unless it
/// is missing or unknown (empty, `?`, `.`, or `X` as gemmi writes for a
/// PDB file without element columns), then [`element_from_name`] of the
/// name field `raw_name` (PDB columns 13–16, or the name after a space).
pub fn element_of(given: &str, raw_name: &str, resname: &str) -> String {
    if is_known_element(given) {
        given.to_ascii_uppercase()
    } else {
        element_from_name(raw_name, resname)
    }
}

/// Whether the file's element symbol `given` is one (not empty, `?`, `.`,
/// `X`), so that [`element_of`] takes it as it is.
pub fn is_known_element(given: &str) -> bool {
    !matches!(given, "" | "?" | "." | "X" | "x")
}

/// The element from a PDB atom name (columns 13–16) when columns 77–78 are
/// blank: a name starting in column 13 has a two-letter element, one
/// starting in column 14 a one-letter element.
pub fn element_from_name(raw: &str, resname: &str) -> String {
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

/// The model numbers present, in file order (each once, though a
/// model's records may be split: [`super::hierarchy::Structure::models`]).
pub fn models(atoms: &[Atom]) -> Vec<i64> {
    let mut out: Vec<i64> = Vec::new();
    for m in super::hierarchy::Structure::new(atoms).models() {
        if !out.contains(&m.number()) {
            out.push(m.number());
        }
    }
    out
}

/// A number field: `Some` for a finite number, `None` for an empty,
/// unknown (`?`, `.`) or malformed one.
pub fn number(field: &str) -> Option<f64> {
    field.trim().parse::<f64>().ok().filter(|x| x.is_finite())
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
        for unknown in ["", "?", ".", "X"] {
            assert_eq!(element_of(unknown, " CA ", "ALA"), "C");
        }
        assert_eq!(element_of("se", " SE ", "MSE"), "SE");
        assert_eq!(element_from_name("CA  ", "CA"), "CA");
        assert_eq!(element_from_name("HG21", "THR"), "H");
        assert_eq!(element_from_name("1HB ", "ALA"), "H");
        assert_eq!(element_from_name("ZN  ", "ZN"), "ZN");
    }
}
