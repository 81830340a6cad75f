//! The text building blocks every report is written with: aligned tables
//! (per-model and per-frame RMSDs, the RMSD matrix, Seitz matrices,
//! operator lists), labelled fields, a rigid transform in its several
//! forms, and the line that names an output written.

use rotcore::RigidTransform;
use std::fmt::{Display, Write as _};
use std::path::Path;

/// How a cell sits in its column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    /// Padded on the right.
    Left,
    /// Padded on the left (numbers).
    Right,
}

/// One column of a [`Table`]: the text before it, its width (in
/// characters; a wider cell is written whole), its alignment and the
/// decimals of its real numbers.
#[derive(Clone, Copy, Debug)]
pub struct Column {
    sep: &'static str,
    width: usize,
    align: Align,
    decimals: usize,
}

impl Column {
    /// A right-aligned column (numbers with `decimals` decimals).
    pub const fn right(sep: &'static str, width: usize, decimals: usize) -> Self {
        Self {
            sep,
            width,
            align: Align::Right,
            decimals,
        }
    }

    /// A left-aligned column (labels).
    pub const fn left(sep: &'static str, width: usize) -> Self {
        Self {
            sep,
            width,
            align: Align::Left,
            decimals: 0,
        }
    }
}

/// One cell of a [`Table`] row.
#[derive(Clone, Copy, Debug)]
pub enum Cell<'a> {
    /// An integer (a model, frame or matrix entry).
    Int(i64),
    /// A real, with its column's decimals.
    Real(f64),
    /// Text as given (a header, a label, a triplet).
    Text(&'a str),
}

/// A table of aligned columns, written a row at a time (a row has one
/// cell per column), each row ended by `end` and a newline.
#[derive(Clone, Debug)]
pub struct Table {
    columns: Vec<Column>,
    end: &'static str,
}

impl Table {
    /// A table of these columns.
    pub fn new(columns: Vec<Column>) -> Self {
        Self { columns, end: "" }
    }

    /// The same table with `end` written after the last cell of each row
    /// (a unit, a closing bar).
    pub fn ending(mut self, end: &'static str) -> Self {
        self.end = end;
        self
    }

    /// Appends one row.
    pub fn row(&self, out: &mut String, cells: &[Cell<'_>]) {
        debug_assert_eq!(cells.len(), self.columns.len());
        for (c, cell) in self.columns.iter().zip(cells) {
            out.push_str(c.sep);
            let (w, p) = (c.width, c.decimals);
            let _ = match (cell, c.align) {
                (Cell::Int(v), Align::Right) => write!(out, "{v:>w$}"),
                (Cell::Int(v), Align::Left) => write!(out, "{v:<w$}"),
                (Cell::Real(v), Align::Right) => write!(out, "{v:>w$.p$}"),
                (Cell::Real(v), Align::Left) => write!(out, "{v:<w$.p$}"),
                (Cell::Text(t), Align::Right) => write!(out, "{t:>w$}"),
                (Cell::Text(t), Align::Left) => write!(out, "{t:<w$}"),
            };
        }
        out.push_str(self.end);
        out.push('\n');
    }

    /// Appends a header row: `names` aligned as the columns' cells.
    pub fn header(&self, out: &mut String, names: &[&str]) {
        let cells: Vec<Cell<'_>> = names.iter().map(|n| Cell::Text(n)).collect();
        self.row(out, &cells);
    }
}

/// The width of a field's label: `  LABEL        value`.
const LABEL: usize = 13;

/// Appends `  LABEL value`, the value in the column after the longest
/// label (`rot symop`'s `(R|t)`, `intrinsic`, `symbol`, ...).
pub fn field(out: &mut String, label: &str, value: impl Display) {
    let _ = writeln!(out, "  {label:<LABEL$}{value}");
}

/// Appends `R` (3 × 3, rows), `t` (Å), the quaternion (λ μ ν ρ) and the
/// axis and angle of `t`, one form a line, indented.
pub fn rigid(out: &mut String, t: &RigidTransform<f64>) {
    let (q, r, tr) = (
        t.rotation.to_array(),
        t.rotation.to_matrix().m,
        t.translation.to_array(),
    );
    let row = |decimals| {
        let c = Column::right(" ", 12, decimals);
        let mut cols = vec![Column::left("  ", 0), Column::right("  ", 12, decimals)];
        cols.extend([c, c]);
        Table::new(cols)
    };
    let reals = |label, v: [f64; 3]| {
        [
            Cell::Text(label),
            Cell::Real(v[0]),
            Cell::Real(v[1]),
            Cell::Real(v[2]),
        ]
    };
    let matrix = row(8);
    for v in r {
        matrix.row(out, &reals("R", v));
    }
    row(6).ending(" Å").row(out, &reals("t", tr));
    let _ = writeln!(
        out,
        "  quaternion (λ μ ν ρ)  {:.10} {:.10} {:.10} {:.10}",
        q[0], q[1], q[2], q[3]
    );
    let aa = t.rotation.to_rotation().to_axis_angle();
    let axis = aa.axis();
    let _ = writeln!(
        out,
        "  rotation  {:.6}° about ({:.6}, {:.6}, {:.6})",
        aa.angle().to_degrees(),
        axis.x,
        axis.y,
        axis.z
    );
}

/// One row of an RMSD table: a model or frame number, its time (ps; the
/// frames of a trajectory) and its RMSD (Å).
#[derive(Clone, Copy, Debug)]
pub struct RmsdRow {
    pub number: i64,
    pub time: Option<f64>,
    pub rmsd: f64,
}

/// Appends the table of RMSDs per model or frame (`word`): a header, one
/// row each, with a time column when the rows have times.
pub fn rmsd_table(out: &mut String, word: &str, rows: &[RmsdRow]) {
    let timed = rows.first().is_some_and(|r| r.time.is_some());
    if timed {
        let table = Table::new(vec![
            Column::right("", 5, 0),
            Column::right(" ", 11, 3),
            Column::right(" ", 8, 4),
        ]);
        table.header(out, &[word, "time/ps", "RMSD/Å"]);
        for r in rows {
            let t = r.time.unwrap_or(f64::NAN);
            table.row(
                out,
                &[Cell::Int(r.number), Cell::Real(t), Cell::Real(r.rmsd)],
            );
        }
    } else {
        let table = Table::new(vec![Column::right("", 5, 0), Column::right("  ", 0, 4)]);
        table.header(out, &[word, "RMSD/Å"]);
        for r in rows {
            table.row(out, &[Cell::Int(r.number), Cell::Real(r.rmsd)]);
        }
    }
}

/// The report of many fits onto one reference (the models of an
/// ensemble, the frames of a trajectory).
pub struct Fits<'a> {
    /// `"model"` or `"frame"`.
    pub word: &'a str,
    /// The reference, in words (`model 1`, `frame 0`, a path).
    pub onto: &'a str,
    /// The atoms fitted on, and their selection's name.
    pub atoms: usize,
    pub select: &'a str,
    pub rows: &'a [RmsdRow],
    /// The aligned output written, if any.
    pub output: Option<&'a Path>,
}

impl Fits<'_> {
    /// Appends `N WORDs onto ONTO over A SEL atoms`, the RMSD table and
    /// the line naming the aligned output.
    pub fn write(&self, out: &mut String) {
        let (n, word, onto) = (self.rows.len(), self.word, self.onto);
        let (atoms, select) = (self.atoms, self.select);
        let _ = writeln!(out, "{n} {word}s onto {onto} over {atoms} {select} atoms");
        rmsd_table(out, word, self.rows);
        if let Some(p) = self.output {
            wrote(out, p, &format!("with every {word} aligned"));
        }
    }
}

/// Appends `VERB PATH` (`wrote out.csv`, `drew map.png`): how every report
/// names an output it wrote.
pub fn output(out: &mut String, verb: &str, path: &Path) {
    let _ = write!(out, "{verb} {}", path.display());
}

/// Appends the line `wrote PATH WHAT`.
pub fn wrote(out: &mut String, path: &Path, what: &str) {
    output(out, "wrote", path);
    let _ = writeln!(out, " {what}");
}

#[cfg(test)]
mod tests;
