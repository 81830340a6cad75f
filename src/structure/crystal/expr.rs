//! Operator expressions of `_pdbx_struct_assembly_gen.oper_expression`
//! (`1`, `1,2,5`, `(1-60)`, `(1,2)(3,4)`, `(X0)(1-10,21-25)`).

use super::Operator;
use rotcore::{CartesianOp, Matrix3, Vec3};

/// The operator ids of each parenthesised group, ranges expanded.
///
/// # Errors
/// A message for unbalanced parentheses, empty groups or bad ranges.
pub fn parse_expression(s: &str) -> Result<Vec<Vec<String>>, String> {
    let s = s.trim();
    let bad = |why: &str| format!("operator expression {s:?}: {why}");
    let mut groups = Vec::new();
    if !s.contains('(') {
        groups.push(expand_list(s).map_err(|e| bad(&e))?);
        return Ok(groups);
    }
    let mut rest = s;
    while !rest.is_empty() {
        let r = rest.trim_start();
        let Some(inner) = r.strip_prefix('(') else {
            return Err(bad("expected '('"));
        };
        let close = inner.find(')').ok_or_else(|| bad("missing ')'"))?;
        groups.push(expand_list(&inner[..close]).map_err(|e| bad(&e))?);
        rest = inner[close + 1..].trim_start();
    }
    Ok(groups)
}

/// `1,2,5-7` → 1 2 5 6 7 (ranges only between integers).
fn expand_list(s: &str) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    for item in s.split(',') {
        let item = item.trim();
        if item.is_empty() {
            return Err("empty operator id".into());
        }
        match item.split_once('-') {
            Some((a, b)) if !a.trim().is_empty() => {
                let (a, b) = (a.trim(), b.trim());
                let (x, y) = match (a.parse::<u64>(), b.parse::<u64>()) {
                    (Ok(x), Ok(y)) if x <= y => (x, y),
                    _ => return Err(format!("bad range {item:?}")),
                };
                if y - x > 1_000_000 {
                    return Err(format!("range {item:?} is too long"));
                }
                out.extend((x..=y).map(|v| v.to_string()));
            }
            _ => out.push(item.to_owned()),
        }
    }
    Ok(out)
}

/// Every combination of one operator per group, composed as a matrix
/// product (the right-most group is applied first).
///
/// # Errors
/// An id that is not in `table`.
pub fn combine(groups: &[Vec<String>], table: &[Operator]) -> Result<Vec<Operator>, String> {
    let find = |id: &str| {
        table
            .iter()
            .find(|o| o.name == id)
            .ok_or_else(|| format!("operator {id:?} is not in _pdbx_struct_oper_list"))
    };
    let mut acc: Vec<Operator> = vec![Operator {
        name: String::new(),
        op: CartesianOp {
            matrix: Matrix3::IDENTITY,
            translation: Vec3::ZERO,
        },
    }];
    for g in groups {
        let ops: Vec<&Operator> = g.iter().map(|id| find(id)).collect::<Result<_, _>>()?;
        let mut next = Vec::with_capacity(acc.len() * ops.len());
        for a in &acc {
            for o in &ops {
                let name = if a.name.is_empty() {
                    o.name.clone()
                } else {
                    format!("{}x{}", a.name, o.name)
                };
                next.push(Operator {
                    name,
                    op: a.op.after(&o.op),
                });
            }
        }
        acc = next;
    }
    Ok(acc)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expressions_expand() {
        assert_eq!(parse_expression("1").unwrap(), vec![vec!["1"]]);
        assert_eq!(
            parse_expression("1,2,5").unwrap(),
            vec![vec!["1", "2", "5"]]
        );
        assert_eq!(
            parse_expression("(1-3)").unwrap(),
            vec![vec!["1", "2", "3"]]
        );
        assert_eq!(
            parse_expression("(1,2)(3-4)").unwrap(),
            vec![vec!["1", "2"], vec!["3", "4"]]
        );
        assert_eq!(
            parse_expression("(X0)(1-2,5)").unwrap(),
            vec![vec!["X0"], vec!["1", "2", "5"]]
        );
        assert!(parse_expression("(1-").is_err());
        assert!(parse_expression("(3-1)").is_err());
        assert!(parse_expression("1,,2").is_err());
    }

    #[test]
    fn combinations_apply_the_right_most_first() {
        let op = |name: &str, t: f64, rz: bool| Operator {
            name: name.into(),
            op: CartesianOp {
                matrix: if rz {
                    Matrix3::from_rows([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
                } else {
                    Matrix3::IDENTITY
                },
                translation: Vec3::new(t, 0.0, 0.0),
            },
        };
        let table = [op("1", 0.0, true), op("2", 5.0, false)];
        let c = combine(&[vec!["1".into()], vec!["2".into()]], &table).unwrap();
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].name, "1x2");
        // Translate by 5 along x first, then a quarter turn: (5,0,0) → (0,5,0).
        let p = c[0].op.transform_point(Vec3::ZERO);
        assert!((p - Vec3::new(0.0, 5.0, 0.0)).norm() < 1e-12);
        assert!(combine(&[vec!["9".into()]], &table).is_err());
    }
}
