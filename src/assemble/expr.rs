//! Operator files for `--ops`: one operator per line.

use super::Operator;
use rotcore::{SymOp, UnitCell};

/// An operator file: one per line, an xyz triplet (fractional; needs the
/// cell) or 12 numbers `r11 r12 r13 t1 … r31 r32 r33 t3` (Cartesian).
/// Blank lines and `#` comments are skipped.
///
/// # Errors
/// `line N: …` for the first bad line.
pub fn read_ops_file(text: &str, cell: Option<&UnitCell<f64>>) -> Result<Vec<Operator>, String> {
    let mut ops = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let at = |e: String| format!("line {}: {e}", n + 1);
        let has_var = line.bytes().any(|b| b"xyzXYZ".contains(&b));
        let op = if has_var {
            let s: SymOp = line
                .parse()
                .map_err(|e: rotcore::SymmetryError| at(e.to_string()))?;
            let cell = cell.ok_or_else(|| {
                at("an xyz operator needs the unit cell of the structure (CRYST1 or _cell)".into())
            })?;
            let c = cell.cartesian_op(&s).map_err(|e| at(e.to_string()))?;
            Operator {
                name: s.to_string(),
                op: c,
            }
        } else {
            let v: Vec<f64> = line
                .split(|c: char| c.is_whitespace() || c == ',')
                .filter(|t| !t.is_empty())
                .map(|t| {
                    t.parse::<f64>()
                        .map_err(|_| at(format!("{t:?} is not a number")))
                })
                .collect::<Result<_, _>>()?;
            if v.len() != 12 {
                return Err(at(format!(
                    "expected an xyz triplet or 12 numbers (3 rows of r r r t), found {}",
                    v.len()
                )));
            }
            Operator::from_rows(
                (ops.len() + 1).to_string(),
                [
                    [v[0], v[1], v[2], v[3]],
                    [v[4], v[5], v[6], v[7]],
                    [v[8], v[9], v[10], v[11]],
                ],
            )
        };
        super::check_operator(&op).map_err(|e| at(e.to_string()))?;
        ops.push(op);
    }
    if ops.is_empty() {
        return Err("no operators".into());
    }
    Ok(ops)
}
