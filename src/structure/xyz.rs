//! Plain XYZ: a count line, a comment line, then `element x y z` lines.

use super::{Edit, Parsed};
use rotcore::{Matrix3, Vec3};

/// A parsed XYZ file.
pub struct Xyz {
    positions: Vec<[f64; 3]>,
    /// Byte range of the three numbers of each atom line and their decimals.
    spans: Vec<(usize, usize, [usize; 3], String)>,
}

/// Reads every frame of a (possibly multi-frame) XYZ file.
///
/// # Errors
/// A message naming the line of a malformed record.
pub fn parse(text: &str) -> Result<Xyz, String> {
    let mut xyz = Xyz {
        positions: Vec::new(),
        spans: Vec::new(),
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
        let count: usize = head
            .parse()
            .map_err(|_| format!("line {}: expected the atom count, found {head:?}", i + 1))?;
        i += 2;
        for _ in 0..count {
            let (at, line) = *lines
                .get(i)
                .ok_or_else(|| format!("line {}: file ends inside a frame", i + 1))?;
            let body = line.trim_end_matches(['\n', '\r']);
            let fields: Vec<(usize, &str)> = body
                .split_whitespace()
                .map(|f| (f.as_ptr() as usize - body.as_ptr() as usize, f))
                .collect();
            if fields.len() < 4 {
                return Err(format!("line {}: expected `element x y z`", i + 1));
            }
            let mut p = [0.0; 3];
            let mut dec = [0; 3];
            for k in 0..3 {
                let f = fields[k + 1].1;
                p[k] = f
                    .parse()
                    .map_err(|_| format!("line {}: {f:?} is not a number", i + 1))?;
                dec[k] = f.split_once('.').map_or(0, |(_, d)| d.len());
            }
            let start = at + fields[1].0;
            let end = at + fields[3].0 + fields[3].1.len();
            let sep = body[fields[1].0 + fields[1].1.len()..fields[2].0].to_owned();
            xyz.positions.push(p);
            xyz.spans.push((start, end, dec, sep));
            i += 1;
        }
    }
    Ok(xyz)
}

impl Parsed for Xyz {
    fn positions(&self) -> &[[f64; 3]] {
        &self.positions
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
            .map(|(p, (start, end, dec, sep))| {
                let num = |k: usize| super::decimal(p[k], dec[k].max(3));
                Edit {
                    start: *start,
                    end: *end,
                    text: format!("{}{sep}{}{sep}{}", num(0), num(1), num(2)),
                }
            })
            .collect())
    }
}
