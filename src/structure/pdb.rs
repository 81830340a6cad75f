//! PDB: coordinates (ATOM/HETATM columns 31–54, %8.3f), ANISOU (columns
//! 29–70, U × 10⁴ as integers), SCALEn and ORIGXn (columns 11–55).

use super::{fixed, reframe, rotate_tensor, Edit, Parsed};
use rotcore::{Matrix3, Vec3};

/// A parsed PDB file: where each value sits.
pub struct Pdb {
    positions: Vec<[f64; 3]>,
    /// Byte offset of column 31 of each atom line.
    atom_at: Vec<usize>,
    /// (byte offset of column 29, U11..U23) of each ANISOU record.
    anisou: Vec<(usize, [f64; 6])>,
    /// SCALE1..3 and ORIGX1..3: (byte offset of column 11 of each row, rows).
    frames: Vec<Frame>,
}

struct Frame {
    rows: [Option<(usize, [f64; 4])>; 3],
}

fn field(line: &str, a: usize, b: usize, n: usize, what: &str) -> Result<f64, String> {
    let s = line
        .get(a..b)
        .ok_or_else(|| format!("line {n}: {what} record too short"))?;
    s.trim().parse().map_err(|_| {
        format!(
            "line {n}: {what} field {:?} (columns {}-{}) is not a number",
            s,
            a + 1,
            b
        )
    })
}

/// Finds every value the transform changes.
///
/// # Errors
/// A message naming the line of a malformed record.
pub fn parse(text: &str) -> Result<Pdb, String> {
    let mut pdb = Pdb {
        positions: Vec::new(),
        atom_at: Vec::new(),
        anisou: Vec::new(),
        frames: vec![Frame { rows: [None; 3] }, Frame { rows: [None; 3] }],
    };
    let mut offset = 0;
    for (i, line) in text.split_inclusive('\n').enumerate() {
        let n = i + 1;
        let rec = line.get(..6).unwrap_or(line);
        if rec == "ATOM  " || rec == "HETATM" {
            let p = [
                field(line, 30, 38, n, "ATOM")?,
                field(line, 38, 46, n, "ATOM")?,
                field(line, 46, 54, n, "ATOM")?,
            ];
            pdb.positions.push(p);
            pdb.atom_at.push(offset + 30);
        } else if rec == "ANISOU" {
            let mut u = [0.0; 6];
            for (k, v) in u.iter_mut().enumerate() {
                *v = field(line, 28 + 7 * k, 35 + 7 * k, n, "ANISOU")? * 1e-4;
            }
            pdb.anisou.push((offset + 28, u));
        } else if let Some((which, row)) = frame_record(rec) {
            let mut v = [0.0; 4];
            for (k, x) in v.iter_mut().take(3).enumerate() {
                *x = field(line, 10 + 10 * k, 20 + 10 * k, n, rec.trim())?;
            }
            v[3] = field(line, 45, 55, n, rec.trim())?;
            pdb.frames[which].rows[row] = Some((offset + 10, v));
        }
        offset += line.len();
    }
    Ok(pdb)
}

fn frame_record(rec: &str) -> Option<(usize, usize)> {
    let which = match rec.get(..5)? {
        "SCALE" => 0,
        "ORIGX" => 1,
        _ => return None,
    };
    let row = match rec.get(5..6)? {
        "1" => 0,
        "2" => 1,
        "3" => 2,
        _ => return None,
    };
    Some((which, row))
}

impl Parsed for Pdb {
    fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }

    fn edits(&self, new: &[[f64; 3]], r: &Matrix3<f64>, t: Vec3<f64>) -> Result<Vec<Edit>, String> {
        let mut edits = Vec::with_capacity(new.len() + self.anisou.len() + 6);
        for (p, at) in new.iter().zip(&self.atom_at) {
            let mut s = String::with_capacity(24);
            for x in p {
                s.push_str(&fixed(*x, 8, 3).ok_or_else(|| {
                    format!(
                        "coordinate {x:.3} does not fit the PDB %8.3f field; write mmCIF instead"
                    )
                })?);
            }
            edits.push(Edit {
                start: *at,
                end: at + 24,
                text: s,
            });
        }
        for (at, u) in &self.anisou {
            let u2 = rotate_tensor(r, *u);
            let mut s = String::with_capacity(42);
            for v in u2 {
                #[allow(clippy::cast_possible_truncation)]
                let k = (v * 1e4).round() as i64;
                let f = format!("{k:>7}");
                if f.len() > 7 {
                    return Err(format!("ANISOU value {k} does not fit its 7 columns"));
                }
                s.push_str(&f);
            }
            edits.push(Edit {
                start: *at,
                end: at + 42,
                text: s,
            });
        }
        for frame in &self.frames {
            let rows: Vec<_> = frame.rows.iter().flatten().collect();
            if rows.len() != 3 {
                continue; // absent (or incomplete) records are left alone
            }
            let s = Matrix3::from_rows(core::array::from_fn(|i| {
                [rows[i].1[0], rows[i].1[1], rows[i].1[2]]
            }));
            let u = Vec3::new(rows[0].1[3], rows[1].1[3], rows[2].1[3]);
            let (s2, u2) = reframe(&s, u, r, t);
            for (i, (at, _)) in rows.iter().enumerate() {
                let mut text = String::with_capacity(45);
                for j in 0..3 {
                    text.push_str(
                        &fixed(s2.m[i][j], 10, 6).ok_or("SCALE/ORIGX element too large")?,
                    );
                }
                text.push_str("     ");
                text.push_str(&fixed(u2[i], 10, 5).ok_or("SCALE/ORIGX vector too large")?);
                edits.push(Edit {
                    start: *at,
                    end: at + 45,
                    text,
                });
            }
        }
        Ok(edits)
    }
}
