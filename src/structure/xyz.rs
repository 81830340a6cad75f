//! Plain XYZ: a count line, a comment line, then `element x y z` lines.
//! A number that changes is rewritten in place with the most decimals any
//! of its atom's three had, and at least 3; one that does not keeps its
//! text, and the separators stay as they were.

use super::{finite, AtomRef, Edit, Parsed};
use rotcore::{Matrix3, Vec3};

/// Where one atom's numbers sit: the byte range of each.
struct Span {
    numbers: [(usize, usize); 3],
    decimals: usize,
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
        self.positions.push(p);
        self.names.push(fields[0].1.to_owned());
        self.spans.push(Span {
            numbers: [1, 2, 3].map(|k| (at + fields[k].0, at + fields[k].0 + fields[k].1.len())),
            decimals,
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
            .flat_map(|((p, s), old)| {
                // A value unchanged keeps its text.
                (0..3).filter(|&k| p[k] != old[k]).map(|k| Edit {
                    start: s.numbers[k].0,
                    end: s.numbers[k].1,
                    text: super::decimal(p[k], s.decimals),
                })
            })
            .collect())
    }
}
