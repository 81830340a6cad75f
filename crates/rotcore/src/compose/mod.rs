//! Powers, exponentials and the §7 power series.

pub(crate) mod power;
pub mod series;
