//! Hall symbols (S. R. Hall 1981, Acta A37, 517; ITB Vol. B §A1.4.2.3):
//! the lattice symbol, up to four matrix symbols and an optional origin
//! shift, read into generators and closed into the group. No allocation.
//!
//! ```text
//! Hall symbol  := "-"? L  N+  ("(" v v v ")")?      e.g.  -P 2ac 2n,  P 61 2 (0 0 -1)
//! L            := P A B C I R S T F                  (lattice centring)
//! N            := "-"? n screw? (axis | translation)*  n ∈ 1 2 3 4 6
//! axis         := x y z ' " *      (^ and = are read as ' and ")
//! translation  := a b c n u v w d
//! ```
//!
//! Default axes: the first matrix is along z; a 2-fold second is along x
//! after a 2 or a 4 and along a−b (`'`) after a 3 or a 6; a 3-fold third is
//! along the body diagonal (`*`). `'` and `"` are the face diagonals
//! perpendicular to the preceding axis. The shift `(v₁ v₂ v₃)` in twelfths
//! moves the origin: every generator `(R, t)` becomes `(R, t + v − R v)`.

use crate::{SymOp, SymOpGroup, SymmetryError};

/// At most: the inversion, three centring vectors and four matrices.
const MAX_GENERATORS: usize = 8;
const DEN: i32 = crate::TRANSLATION_DENOMINATOR;

fn hall_error(position: usize, reason: &'static str) -> SymmetryError {
    SymmetryError::Hall { position, reason }
}

/// The generators read from a Hall symbol.
pub(crate) struct Generators {
    ops: [SymOp; MAX_GENERATORS],
    len: usize,
}

impl Generators {
    fn push(&mut self, op: SymOp) {
        // Capacity: 1 inversion + 3 centrings + 4 matrices (checked by the reader).
        self.ops[self.len] = op;
        self.len += 1;
    }
    /// The generators, in the order read.
    pub(crate) fn ops(&self) -> &[SymOp] {
        &self.ops[..self.len]
    }
}

/// Where a matrix symbol points.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Axis {
    /// x, y or z (0, 1, 2).
    Principal(usize),
    /// `'`: the face diagonal a−b (for a preceding z; b−c, c−a cyclically).
    Prime,
    /// `"`: the face diagonal a+b (b+c, c+a).
    DoublePrime,
    /// `*`: the body diagonal a+b+c.
    Star,
}

/// The n-fold rotations about z (n = 1, 2, 3, 4, 6), ITB Table A1.4.2.4.
fn about_z(n: u8) -> [[i32; 3]; 3] {
    match n {
        2 => [[-1, 0, 0], [0, -1, 0], [0, 0, 1]],
        3 => [[0, -1, 0], [1, -1, 0], [0, 0, 1]],
        4 => [[0, -1, 0], [1, 0, 0], [0, 0, 1]],
        6 => [[1, -1, 0], [1, 0, 0], [0, 0, 1]],
        _ => [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
    }
}

/// The rotation part of `n` about `axis`; `reference` is the preceding
/// principal axis (for `'` and `"`).
fn rotation(n: u8, axis: Axis, reference: usize) -> Option<[[i32; 3]; 3]> {
    match axis {
        _ if n == 1 => Some(about_z(1)),
        Axis::Principal(k) => {
            // Relabel z's matrix: its x, y, z become axes k+1, k+2, k.
            let z = about_z(n);
            let mut m = [[0; 3]; 3];
            for (i, row) in z.iter().enumerate() {
                for (j, &e) in row.iter().enumerate() {
                    m[(i + k + 1) % 3][(j + k + 1) % 3] = e;
                }
            }
            Some(m)
        }
        Axis::Prime | Axis::DoublePrime if n == 2 => {
            // ITB Table A1.4.2.5: `'` and `"` about a preceding x, y or z.
            let s = if axis == Axis::Prime { -1 } else { 1 };
            let (p, q, r) = ((reference + 1) % 3, (reference + 2) % 3, reference);
            let mut m = [[0; 3]; 3];
            m[r][r] = -1;
            m[p][q] = s;
            m[q][p] = s;
            Some(m)
        }
        Axis::Star if n == 3 => Some([[0, 0, 1], [1, 0, 0], [0, 1, 0]]),
        _ => None,
    }
}

/// One translation symbol in 1/24: a b c n u v w d.
fn translation_symbol(c: u8) -> Option<[i32; 3]> {
    let (h, q) = (DEN / 2, DEN / 4);
    Some(match c {
        b'a' => [h, 0, 0],
        b'b' => [0, h, 0],
        b'c' => [0, 0, h],
        b'n' => [h, h, h],
        b'u' => [q, 0, 0],
        b'v' => [0, q, 0],
        b'w' => [0, 0, q],
        b'd' => [q, q, q],
        _ => return None,
    })
}

/// The centring vectors (in 1/24) of a lattice symbol, ITB Table A1.4.2.2.
fn centring(lattice: u8) -> Option<&'static [[i32; 3]]> {
    const H: i32 = DEN / 2;
    const T: i32 = DEN / 3;
    Some(match lattice {
        b'P' => &[],
        b'A' => &[[0, H, H]],
        b'B' => &[[H, 0, H]],
        b'C' => &[[H, H, 0]],
        b'I' => &[[H, H, H]],
        b'R' => &[[2 * T, T, T], [T, 2 * T, 2 * T]],
        b'S' => &[[T, T, 2 * T], [2 * T, 2 * T, T]],
        b'T' => &[[T, 2 * T, T], [2 * T, T, 2 * T]],
        b'F' => &[[0, H, H], [H, 0, H], [H, H, 0]],
        _ => return None,
    })
}

/// What a matrix symbol says before its axis is resolved.
struct MatrixSymbol {
    improper: bool,
    n: u8,
    screw: u8,
    axis: Option<Axis>,
    shift: [i32; 3],
}

/// Reads one matrix symbol such as `-4bd`, `61`, `2"c`, `3*`.
fn read_matrix_symbol(token: &[u8], at: usize) -> Result<MatrixSymbol, SymmetryError> {
    let (improper, rest) = match token.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, token),
    };
    let off = at + usize::from(improper);
    let n = match rest.first() {
        Some(&d @ (b'1' | b'2' | b'3' | b'4' | b'6')) => d - b'0',
        _ => return Err(hall_error(off, "expected a rotation order 1, 2, 3, 4 or 6")),
    };
    let mut s = MatrixSymbol {
        improper,
        n,
        screw: 0,
        axis: None,
        shift: [0; 3],
    };
    for (i, &c) in rest.iter().enumerate().skip(1) {
        let pos = off + i;
        match c {
            b'1'..=b'5' if i == 1 && c - b'0' < n => s.screw = c - b'0',
            b'x' | b'y' | b'z' | b'\'' | b'"' | b'^' | b'=' | b'*' if s.axis.is_none() => {
                s.axis = Some(match c {
                    b'x' => Axis::Principal(0),
                    b'y' => Axis::Principal(1),
                    b'z' => Axis::Principal(2),
                    b'\'' | b'^' => Axis::Prime,
                    b'"' | b'=' => Axis::DoublePrime,
                    _ => Axis::Star,
                });
            }
            _ => {
                let t = translation_symbol(c).ok_or_else(|| {
                    hall_error(
                        pos,
                        "expected an axis (x y z ' \" *) or a translation (a b c n u v w d)",
                    )
                })?;
                for (e, d) in s.shift.iter_mut().zip(t) {
                    *e += d;
                }
            }
        }
    }
    Ok(s)
}

/// The default axis of the `index`-th matrix symbol after one of order
/// `previous` (Hall's rules; `None` where the symbol must name one).
fn default_axis(index: usize, n: u8, previous: u8) -> Option<Axis> {
    match (index, n, previous) {
        (0, _, _) => Some(Axis::Principal(2)),
        (1, 2, 2 | 4) => Some(Axis::Principal(0)),
        (1, 2, 3 | 6) => Some(Axis::Prime),
        (2, 3, _) => Some(Axis::Star),
        _ => None,
    }
}

/// The operator of a matrix symbol, its axis resolved.
fn matrix_operator(
    s: &MatrixSymbol,
    axis: Axis,
    reference: usize,
    at: usize,
) -> Result<SymOp, SymmetryError> {
    let mut r = rotation(s.n, axis, reference)
        .ok_or_else(|| hall_error(at, "this axis takes no rotation of this order"))?;
    let mut t = s.shift;
    if s.screw > 0 {
        let Axis::Principal(k) = axis else {
            return Err(hall_error(at, "a screw needs the axis x, y or z"));
        };
        t[k] += DEN * i32::from(s.screw) / i32::from(s.n);
    }
    if s.improper {
        r = r.map(|row| row.map(|e| -e));
    }
    SymOp::try_from_parts(r, t)
}

/// Reads the origin shift `(v₁ v₂ v₃)` (twelfths) that follows `(` at `at`.
fn read_shift(text: &str, at: usize) -> Result<[i32; 3], SymmetryError> {
    let inner = text
        .strip_suffix(')')
        .ok_or_else(|| hall_error(at + text.len(), "expected ) closing the origin shift"))?;
    let mut v = [0; 3];
    let mut words = inner.split_whitespace();
    for e in &mut v {
        let w = words
            .next()
            .ok_or_else(|| hall_error(at, "an origin shift needs three numbers (in twelfths)"))?;
        let k: i32 = w
            .parse()
            .ok()
            .filter(|k: &i32| k.abs() <= 1000)
            .ok_or_else(|| hall_error(at, "origin shift components are integers (twelfths)"))?;
        *e = k * (DEN / 12);
    }
    if words.next().is_some() {
        return Err(hall_error(at, "an origin shift has three numbers"));
    }
    Ok(v)
}

/// `(R, t) ↦ (R, t + v − R v)`: the operator with the origin moved by `v`.
fn shifted(op: &SymOp, v: [i32; 3]) -> SymOp {
    let r = op.rotation();
    let t = op.translation_24ths();
    let rv = [0, 1, 2].map(|i| (0..3).map(|k| r[i][k] * v[k]).sum::<i32>());
    op.with_translation_24ths([0, 1, 2].map(|i| t[i] + v[i] - rv[i]))
}

/// The lattice token: optional `-` (a centre of symmetry at the origin) and
/// a centring letter. Pushes the inversion and the centring vectors.
fn read_lattice(token: &str, at: usize, g: &mut Generators) -> Result<(), SymmetryError> {
    let b = token.as_bytes();
    let (centric, letter) = match b {
        [b'-', l] => (true, *l),
        [l] => (false, *l),
        _ => {
            return Err(hall_error(
                at,
                "expected a lattice symbol (P A B C I R S T F)",
            ))
        }
    };
    let vectors = centring(letter.to_ascii_uppercase())
        .ok_or_else(|| hall_error(at, "expected a lattice symbol (P A B C I R S T F)"))?;
    if centric {
        g.push(SymOp::INVERSION);
    }
    for &c in vectors {
        g.push(SymOp::IDENTITY.with_translation_24ths(c));
    }
    Ok(())
}

/// Reads a Hall symbol into its generators (lattice, matrices, shift).
pub(crate) fn generators(text: &str) -> Result<Generators, SymmetryError> {
    let mut g = Generators {
        ops: [SymOp::IDENTITY; MAX_GENERATORS],
        len: 0,
    };
    let (symbol, shift) = match text.find('(') {
        Some(i) => (&text[..i], Some(read_shift(&text[i + 1..], i + 1)?)),
        None => (text, None),
    };
    let mut tokens = tokens(symbol);
    let (at, lattice) = tokens
        .next()
        .ok_or_else(|| hall_error(0, "expected a lattice symbol (P A B C I R S T F)"))?;
    read_lattice(lattice, at, &mut g)?;
    // (order, axis) of the preceding matrix symbol.
    let mut previous: Option<(u8, Axis)> = None;
    for (index, (at, token)) in tokens.enumerate() {
        if index >= 4 {
            return Err(hall_error(
                at,
                "a Hall symbol has at most four matrix symbols",
            ));
        }
        let s = read_matrix_symbol(token.as_bytes(), at)?;
        let (prev_n, prev_axis) = previous.unwrap_or((0, Axis::Principal(2)));
        let axis = s
            .axis
            .or(if s.n == 1 {
                Some(Axis::Principal(2))
            } else {
                None
            })
            .or_else(|| default_axis(index, s.n, prev_n))
            .ok_or_else(|| hall_error(at, "this matrix symbol needs an explicit axis"))?;
        let reference = match prev_axis {
            Axis::Principal(k) => k,
            _ => 2,
        };
        g.push(matrix_operator(&s, axis, reference, at)?);
        previous = Some((s.n, axis));
    }
    if previous.is_none() {
        return Err(hall_error(
            text.len(),
            "expected a matrix symbol after the lattice",
        ));
    }
    if let Some(v) = shift {
        for op in &mut g.ops[..g.len] {
            *op = shifted(op, v);
        }
    }
    Ok(g)
}

/// Whitespace-separated words with their byte offsets.
fn tokens(s: &str) -> impl Iterator<Item = (usize, &str)> {
    s.split_ascii_whitespace()
        .map(move |w| (w.as_ptr() as usize - s.as_ptr() as usize, w))
}

impl<const N: usize> SymOpGroup<N> {
    /// The group of a Hall symbol (ITB Vol. B §A1.4.2.3): every operator
    /// modulo lattice translations, centring translations included, e.g.
    /// `-P 2ybc` (`P 1 21/c 1`), `F 4d 2 3 -1d` (`F d -3 m`, origin 1),
    /// `P 61 2 (0 0 -1)` (`P 61 2 2`). `"` may be written `=` and `'` `^`.
    ///
    /// ```
    /// use rotcore::{SymOp, SymOpGroup};
    /// let g = SymOpGroup::<192>::from_hall("-P 2ybc").unwrap();
    /// assert_eq!(g.order(), 4);
    /// assert!(g.contains(&"-x,y+1/2,-z+1/2".parse::<SymOp>().unwrap()));
    /// assert_eq!(SymOpGroup::<192>::from_hall("F 4d 2 3 -1d").unwrap().order(), 192);
    /// assert!(SymOpGroup::<192>::from_hall("P 5").is_err());
    /// ```
    ///
    /// # Errors
    /// [`SymmetryError::Hall`] with the byte offset for text that is not a
    /// Hall symbol; [`SymmetryError::TooLarge`] if the group exceeds `N`.
    pub fn from_hall(text: &str) -> Result<Self, SymmetryError> {
        Self::generate(generators(text)?.ops())
    }
}
