//! The crystal and assembly side of the model: the unit cell, the space
//! group (its symbol and its operators, Cartesian) and the assemblies
//! (named operators applied to lists of chains), interpreted once from
//! the records each format's reader finds — PDB CRYST1, REMARK 290 SMTRY
//! and REMARK 350 BIOMT ([`Crystal::from_pdb`]); mmCIF `_cell`,
//! `_symmetry`/`_space_group`, `_space_group_symop`/`_symmetry_equiv`,
//! `_pdbx_struct_oper_list` and `_pdbx_struct_assembly_gen`
//! ([`Crystal::from_cif`]). `rot assemble` builds its copies from it.

mod cif;
mod expr;
mod pdb;

pub use expr::{combine, parse_expression};

use rotcore::{CartesianOp, UnitCell};

/// A named Cartesian operator `p ↦ M p + t` (`M` orthogonal, proper or
/// improper): the name it has in the file (`1`, `X0`, `1x2`, an SMTRY
/// serial, a triplet) and the rotcore operator.
#[derive(Clone, Debug)]
pub struct Operator {
    /// Its name in the file.
    pub name: String,
    /// The operator, as the file writes it (not projected).
    pub op: CartesianOp<f64>,
}

impl Operator {
    /// From three rows `m11 m12 m13 t1` … (BIOMT, SMTRY, oper_list).
    pub fn from_rows(name: String, m: [[f64; 4]; 3]) -> Self {
        Self {
            name,
            op: CartesianOp::from_rows(m),
        }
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

/// The space-group symbols a file writes, trimmed (`None` where absent or
/// blank): Hermann–Mauguin (PDB CRYST1 columns 56–66; mmCIF
/// `_symmetry.space_group_name_H-M`, `_space_group.name_H-M_alt`,
/// `_symmetry_space_group_name_H-M`) and Hall (mmCIF
/// `_space_group.name_Hall`, `_symmetry.space_group_name_Hall`,
/// `_symmetry_space_group_name_Hall`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SpaceGroupName {
    /// The H-M symbol, as written (either setting's spelling).
    pub hm: Option<String>,
    /// The Hall symbol, as written.
    pub hall: Option<String>,
}

impl SpaceGroupName {
    /// The symbol the group is named and looked up by: H-M, else Hall.
    pub fn symbol(&self) -> Option<&str> {
        self.hm.as_deref().or(self.hall.as_deref())
    }
}

/// What a file says about its crystal and its assemblies.
#[derive(Clone, Debug)]
pub struct Crystal {
    /// The unit cell, when the file has one (none for the 1 1 1 90 90 90
    /// placeholder).
    pub cell: Option<UnitCell<f64>>,
    /// The space group's symbols, as the file writes them (kept whether
    /// or not its operators come from them).
    pub space_group: SpaceGroupName,
    /// The assemblies, in file order.
    pub assemblies: Vec<Assembly>,
    /// The space-group operators (Cartesian): the file's list, else those
    /// of the group its symbol names; or why there are none.
    pub symmetry: Result<Vec<Operator>, String>,
}

/// The Cartesian operators of symmetry operators `ops` in `cell`, each
/// named by its triplet: the one conversion of both formats (an operator
/// list in the file, or the space group's from its symbol).
///
/// # Errors
/// The operator that `cell` cannot carry (another crystal system).
pub fn cartesian_operators<'o>(
    ops: impl IntoIterator<Item = &'o rotcore::SymOp>,
    cell: &UnitCell<f64>,
) -> Result<Vec<Operator>, String> {
    ops.into_iter()
        .map(|op| {
            let co = cell
                .cartesian_op(op)
                .map_err(|e| format!("symmetry operator {op}: {e}"))?;
            Ok(Operator {
                name: op.to_string(),
                op: co,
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
pub fn space_group_operators(symbol: &str, cell: &UnitCell<f64>) -> Result<Vec<Operator>, String> {
    let sg = rotcore::SpaceGroup::from_symbol_for_cell(symbol, cell)
        .map_err(|e| format!("space group {symbol:?}: {e}"))?;
    cartesian_operators(sg.operators().ops(), cell)
}

#[cfg(test)]
mod tests;
