//! Plain XYZ: a count line, a comment line, then `element x y z` lines.
//! The three numbers are rewritten with the most decimals any of them had,
//! and at least 3, separated as the first two were.

use super::{finite, AtomRef, Edit, Parsed};
use rotcore::{Matrix3, Vec3};

/// Where one atom's numbers sit.
struct Span {
    start: usize,
    end: usize,
    decimals: usize,
    sep: String,
    line: usize,
}

/// A parsed XYZ file.
pub struct Xyz {
    positions: Vec<[f64; 3]>,
    spans: Vec<Span>,
    names: Vec<String>,
}

/// Reads every frame of a (possibly multi-frame) XYZ file.
///
/// # Errors
/// A message naming the line of a malformed record.
pub fn parse(text: &str) -> Result<Xyz, String> {
    let mut xyz = Xyz {
        positions: Vec::new(),
        spans: Vec::new(),
        names: Vec::new(),
    };
    let lines: Vec<(usize, &str)> = text
        .split_inclusive('\n')
        .scan(0, |off, l| {
            let at = *off;
            *off += l.len();
            Some((at, l))
        })
        .collect();
    let mut i = 0;
    while i < lines.len() {
        let head = lines[i].1.trim();
        if head.is_empty() {
            i += 1;
            continue;
        }
        let count: usize = head.parse().map_err(|_| {
            format!(
                "line {}: expected the atom count, found {}",
                i + 1,
                crate::forms::show(head)
            )
        })?;
        i += 2;
        for _ in 0..count {
            let (at, line) = *lines
                .get(i)
                .ok_or_else(|| format!("line {}: file ends inside a frame", i + 1))?;
            xyz.push_atom(at, line, i + 1)?;
            i += 1;
        }
    }
    Ok(xyz)
}

impl Xyz {
    /// One `element x y z` line (`line`, number `n`, at byte `at`).
    fn push_atom(&mut self, at: usize, line: &str, n: usize) -> Result<(), String> {
        let body = line.strip_suffix('\n').unwrap_or(line);
        let body = body.strip_suffix('\r').unwrap_or(body);
        if body.contains(['\r', '\n']) {
            return Err(format!("line {n}: a carriage return inside the line"));
        }
        let fields: Vec<(usize, &str)> = body
            .split_ascii_whitespace()
            .map(|f| (f.as_ptr() as usize - body.as_ptr() as usize, f))
            .collect();
        if fields.len() < 4 {
            return Err(format!("line {n}: expected `element x y z`"));
        }
        let mut p = [0.0; 3];
        let mut decimals = 3;
        for k in 0..3 {
            let f = fields[k + 1].1;
            let v: f64 = f
                .parse()
                .map_err(|_| format!("line {n}: {} is not a number", crate::forms::show(f)))?;
            p[k] = finite(v).map_err(|()| {
                format!("line {n}: {} is not a finite number", crate::forms::show(f))
            })?;
            decimals = decimals.max(f.split_once('.').map_or(0, |(_, d)| d.len()));
        }
        let sep = body[fields[1].0 + fields[1].1.len()..fields[2].0].to_owned();
        self.positions.push(p);
        self.names.push(fields[0].1.to_owned());
        self.spans.push(Span {
            start: at + fields[1].0,
            end: at + fields[3].0 + fields[3].1.len(),
            decimals,
            sep,
            line: n,
        });
        Ok(())
    }
}

impl Parsed for Xyz {
    fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }

    fn atom(&self, i: usize) -> AtomRef {
        AtomRef {
            line: self.spans[i].line,
            name: self.names[i].clone(),
        }
    }

    fn edits(
        &self,
        new: &[[f64; 3]],
        _r: &Matrix3<f64>,
        _t: Vec3<f64>,
    ) -> Result<Vec<Edit>, String> {
        Ok(new
            .iter()
            .zip(&self.spans)
            .zip(&self.positions)
            .filter(|((p, _), old)| p != old) // unchanged: the text stays
            .map(|((p, s), _)| {
                let num = |k: usize| super::decimal(p[k], s.decimals);
                let sep = &s.sep;
                Edit {
                    start: s.start,
                    end: s.end,
                    text: format!("{}{sep}{}{sep}{}", num(0), num(1), num(2)),
                }
            })
            .collect())
    }
}
