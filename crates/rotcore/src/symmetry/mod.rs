//! Crystallographic symmetry: operators, their parsing and classification, fractions, unit cells, groups, space groups by symbol, errors.

pub(crate) mod cell;
pub(crate) mod fraction;
pub(crate) mod group;
pub(crate) mod hall;
pub(crate) mod sgtable;
pub(crate) mod spacegroup;
pub(crate) mod symelement;
pub(crate) mod symerror;
pub(crate) mod symop;
pub(crate) mod symop_parse;
