//! The hierarchy of the one structure model: models → chains → residues →
//! atoms, as views of the flat atom list the readers fill
//! ([`super::atoms::Atom`], in file order, so `index` still addresses the
//! file's coordinates and byte-faithful edits stay possible).
//!
//! Each level is a run of consecutive atoms, found in one pass: a model
//! is a run of one model number, a chain a run of one chain identifier
//! within a model, a residue a run of one (residue number, insertion
//! code, residue name) within a chain — the grouping gemmi makes of the
//! same files. A chain identifier that returns after another chain (a
//! PDB file's waters after all the chains) starts a new chain, as in
//! gemmi.

use super::atoms::Atom;

/// The atoms of a file, seen as models.
#[derive(Clone, Copy, Debug)]
pub struct Structure<'a> {
    atoms: &'a [Atom],
}

/// One model: a run of atoms with one model number.
#[derive(Clone, Copy, Debug)]
pub struct Model<'a> {
    atoms: &'a [Atom],
}

/// One chain of a model: a run of atoms with one chain identifier.
#[derive(Clone, Copy, Debug)]
pub struct Chain<'a> {
    atoms: &'a [Atom],
}

/// One residue of a chain: a run of atoms with one residue number,
/// insertion code and residue name (alternate locations included). No
/// subcommand reads the residue level yet (pairing is atom by atom).
#[cfg_attr(not(test), allow(dead_code))]
#[derive(Clone, Copy, Debug)]
pub struct Residue<'a> {
    atoms: &'a [Atom],
}

/// The runs of `atoms` over which `same` holds for neighbours.
fn runs<'a, T: 'a>(
    atoms: &'a [Atom],
    same: fn(&Atom, &Atom) -> bool,
    wrap: fn(&'a [Atom]) -> T,
) -> impl Iterator<Item = T> + 'a {
    atoms.chunk_by(same).map(wrap)
}

impl<'a> Structure<'a> {
    /// The view of `atoms` (in file order).
    pub fn new(atoms: &'a [Atom]) -> Self {
        Self { atoms }
    }
    /// Its models, in file order.
    pub fn models(self) -> impl Iterator<Item = Model<'a>> + 'a {
        runs(
            self.atoms,
            |a, b| a.model == b.model,
            |atoms| Model { atoms },
        )
    }
}

impl<'a> Model<'a> {
    /// The model number (1 when the file has no models).
    pub fn number(self) -> i64 {
        self.atoms[0].model
    }
    /// Its chains, in file order.
    pub fn chains(self) -> impl Iterator<Item = Chain<'a>> + 'a {
        runs(
            self.atoms,
            |a, b| a.chain == b.chain,
            |atoms| Chain { atoms },
        )
    }
    /// Its atoms.
    pub fn atoms(self) -> &'a [Atom] {
        self.atoms
    }
}

impl<'a> Chain<'a> {
    /// The chain identifier (empty when the file has none).
    pub fn id(self) -> &'a str {
        &self.atoms[0].chain
    }
    /// Its residues, in file order.
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn residues(self) -> impl Iterator<Item = Residue<'a>> + 'a {
        runs(
            self.atoms,
            |a, b| a.resnum == b.resnum && a.icode == b.icode && a.resname == b.resname,
            |atoms| Residue { atoms },
        )
    }
    /// Its atoms.
    pub fn atoms(self) -> &'a [Atom] {
        self.atoms
    }
}

#[cfg_attr(not(test), allow(dead_code))]
impl<'a> Residue<'a> {
    /// The residue name (the atoms' `resname`, not their `name`).
    #[allow(clippy::misnamed_getters)]
    pub fn name(self) -> &'a str {
        &self.atoms[0].resname
    }
    /// The residue number, as written.
    pub fn number(self) -> &'a str {
        &self.atoms[0].resnum
    }
    /// The insertion code (empty when none).
    pub fn icode(self) -> &'a str {
        &self.atoms[0].icode
    }
    /// Its atoms, alternate locations included.
    pub fn atoms(self) -> &'a [Atom] {
        self.atoms
    }
}

#[cfg(test)]
mod tests;
