//! GROMACS GRO (one frame): a title line, the atom count, one fixed-column
//! line per atom — residue number (columns 1–5), residue name (6–10), atom
//! name (11–15), atom number (16–20), then x, y, z in nm (and optionally
//! velocities) in fields as wide as the distance between two decimal
//! points (8 for GROMACS' `%8.3f`) — and the box line. Positions are
//! reported in Å (×10), as every other reader reports them; the edits
//! write nm back with the file's field width and decimals. Only the first
//! frame of a multi-frame file is read (a topology); GRO has no chains, so
//! every atom's chain is empty. Velocities, where an atom line has them
//! (the three fields after the positions, as wide, one decimal more, as
//! GROMACS writes them), are turned by the rotation of an edit (no
//! translation), so that they stay in the frame of the positions.

use super::atoms::{element_from_name, is_polymer, Atom};
use super::{finite, AtomRef, Edit, Parsed};
use rotcore::{Matrix3, Vec3};

/// A parsed GRO frame.
pub struct Gro {
    positions: Vec<[f64; 3]>,
    atoms: Vec<Atom>,
    /// Byte offset of each atom's x field.
    starts: Vec<usize>,
    /// Each atom's velocity (nm/ps), where its line has one.
    velocities: Vec<Option<[f64; 3]>>,
    /// Field width and decimals of the coordinates.
    width: usize,
    decimals: usize,
}

/// The lines of `text` with their byte offsets, line endings cut.
fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.split_inclusive('\n').scan(0, |off, l| {
        let at = *off;
        *off += l.len();
        Some((at, l.trim_end_matches(['\n', '\r'])))
    })
}

/// The coordinate field width of an atom line: the distance between the
/// first two decimal points after column 20.
fn field_width(line: &str, n: usize) -> Result<usize, String> {
    let tail = line.get(20..).unwrap_or("");
    let dots: Vec<usize> = tail.match_indices('.').map(|(i, _)| i).take(2).collect();
    match dots[..] {
        [a, b] if b > a + 1 && b - a >= 5 => Ok(b - a),
        _ => Err(format!(
            "line {n}: expected x, y, z in fixed columns after column 20"
        )),
    }
}

/// Reads the first frame of a GRO file.
///
/// # Errors
/// A message naming the line of a malformed record or a count the file
/// does not hold.
pub fn parse(text: &str) -> Result<Gro, String> {
    let mut it = lines(text);
    it.next()
        .ok_or("line 1: empty file (expected the title line)")?;
    let (_, count) = it.next().ok_or("line 2: expected the atom count")?;
    let count: usize = count
        .trim()
        .parse()
        .map_err(|_| format!("line 2: expected the atom count, found {count:?}"))?;
    let mut gro = Gro {
        positions: Vec::with_capacity(count),
        atoms: Vec::with_capacity(count),
        starts: Vec::with_capacity(count),
        velocities: Vec::with_capacity(count),
        width: 8,
        decimals: 3,
    };
    for k in 0..count {
        let n = k + 3;
        let (at, line) = it
            .next()
            .ok_or_else(|| format!("line {n}: the file ends after {k} of {count} atoms"))?;
        if k == 0 {
            gro.width = field_width(line, n)?;
            gro.decimals = gro.width - 5;
        }
        let (atom, p) = atom_line(line, n, gro.width, k)?;
        gro.velocities.push(velocity(line, n, gro.width)?);
        gro.positions.push(p);
        gro.atoms.push(atom);
        gro.starts.push(at + 20);
    }
    let (_, cell) = it
        .next()
        .ok_or_else(|| format!("line {}: expected the box line", count + 3))?;
    if cell.split_ascii_whitespace().count() < 3 {
        return Err(format!(
            "line {}: expected the box line (3 or 9 numbers), found {cell:?}",
            count + 3
        ));
    }
    Ok(gro)
}

/// The velocity of an atom line (`n`: its line number) with fields `w`
/// wide: `None` where the line ends after the positions.
fn velocity(line: &str, n: usize, w: usize) -> Result<Option<[f64; 3]>, String> {
    let start = 20 + 3 * w;
    if line.get(start..).is_none_or(|rest| rest.trim().is_empty()) {
        return Ok(None);
    }
    let mut v = [0.0; 3];
    for (i, x) in v.iter_mut().enumerate() {
        let s = line
            .get(start + i * w..start + (i + 1) * w)
            .map(str::trim)
            .ok_or_else(|| format!("line {n}: the line ends inside velocity {}", i + 1))?;
        let value: f64 = s
            .parse()
            .map_err(|_| format!("line {n}: velocity {s:?} is not a number"))?;
        *x = finite(value).map_err(|()| format!("line {n}: velocity {s:?} is not finite"))?;
    }
    Ok(Some(v))
}

/// One atom line (`n`: its line number, `k`: the atom's position).
fn atom_line(line: &str, n: usize, w: usize, k: usize) -> Result<(Atom, [f64; 3]), String> {
    let field = |a: usize, b: usize| line.get(a..b).map(str::trim);
    let (Some(resnum), Some(resname), Some(name)) = (field(0, 5), field(5, 10), field(10, 15))
    else {
        return Err(format!("line {n}: too short for a GRO atom line"));
    };
    let mut p = [0.0; 3];
    for (i, v) in p.iter_mut().enumerate() {
        let s = field(20 + i * w, 20 + (i + 1) * w)
            .ok_or_else(|| format!("line {n}: the line ends before coordinate {}", i + 1))?;
        let x: f64 = s
            .parse()
            .map_err(|_| format!("line {n}: {s:?} is not a number"))?;
        *v = 10.0 * finite(x).map_err(|()| format!("line {n}: {s:?} is not finite"))?;
    }
    let atom = Atom {
        model: 1,
        record: String::new(),
        serial: field(15, 20).unwrap_or("").to_owned(),
        occupancy: None,
        b_iso: None,
        aniso: None,
        chain: String::new(),
        label_chain: String::new(),
        resnum: resnum.to_owned(),
        icode: String::new(),
        name: name.to_owned(),
        altloc: String::new(),
        resname: resname.to_owned(),
        element: element_from_name(name, resname),
        xyz: p,
        index: k,
        line: n,
        polymer: is_polymer(None, resname),
    };
    Ok((atom, p))
}

impl Parsed for Gro {
    fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }

    fn atom(&self, i: usize) -> AtomRef {
        AtomRef::of(&self.atoms[i])
    }

    fn atoms(&self) -> &[Atom] {
        &self.atoms
    }

    fn edits(
        &self,
        new: &[[f64; 3]],
        r: &Matrix3<f64>,
        _t: Vec3<f64>,
    ) -> Result<Vec<Edit>, String> {
        let (w, d) = (self.width, self.decimals);
        // Three fields from `start`, each `w` wide with `d` decimals.
        let fields = |v: &[f64; 3], start: usize, d: usize, what: &str, line: usize| {
            let mut text = String::with_capacity(3 * w);
            for x in v {
                let s = super::fixed(*x, w, d).ok_or_else(|| {
                    format!("line {line}: {what} {x} does not fit GRO's {w}-column field")
                })?;
                text.push_str(&s);
            }
            Ok::<_, String>(Edit {
                start,
                end: start + 3 * w,
                text,
            })
        };
        let mut edits = Vec::with_capacity(new.len());
        for (((p, &start), a), v) in new
            .iter()
            .zip(&self.starts)
            .zip(&self.atoms)
            .zip(&self.velocities)
        {
            // Unchanged values keep their text.
            if *p != a.xyz {
                edits.push(fields(
                    &p.map(|x| x / 10.0),
                    start,
                    d,
                    "x/y/z (nm)",
                    a.line,
                )?);
            }
            if let Some(v) = v {
                let turned = r.mul_vec(Vec3::from_array(*v)).to_array();
                if turned != *v {
                    edits.push(fields(&turned, start + 3 * w, d + 1, "velocity", a.line)?);
                }
            }
        }
        Ok(edits)
    }
}
