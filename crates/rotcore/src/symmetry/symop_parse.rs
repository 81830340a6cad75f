//! Reading symmetry operators from text: xyz triplets, `(R|t)` pairs and
//! Seitz matrices as 12 or 16 numbers. No allocation; every error carries
//! the byte offset where reading stopped.

use crate::{Fraction, SymOp, SymmetryError};

const DEN: i64 = crate::symmetry::symop::TRANSLATION_DENOMINATOR as i64;

fn syntax(position: usize, reason: &'static str) -> SymmetryError {
    SymmetryError::Syntax { position, reason }
}

/// A number as written: exact (integer, `a/b`, or a decimal that is a
/// multiple of 1/24 exactly) or a decimal to be rounded.
#[derive(Clone, Copy)]
struct Number {
    exact: Fraction,
    value: f64,
    /// Written with a decimal point (so rounding to 1/24 is allowed).
    decimal: bool,
}

impl Number {
    fn to_24ths(self) -> Result<i32, SymmetryError> {
        let bad = SymmetryError::Translation { value: self.value };
        let v = self.exact * Fraction::from_integer(DEN);
        if v.is_integer() {
            return i32::try_from(v.numerator()).map_err(|_| bad);
        }
        if !self.decimal {
            // A written fraction such as 1/5: exact, and not allowed.
            return Err(bad);
        }
        let k = self.value * 24.0;
        let r = crate::Real::round(k);
        if r.abs() < 1e9 && (k - r).abs() <= 24.0 * 5e-4 {
            #[allow(clippy::cast_possible_truncation)]
            Ok(r as i32)
        } else {
            Err(bad)
        }
    }
    fn to_integer(self) -> Result<i32, SymmetryError> {
        let r = crate::Real::round(self.value);
        if r.abs() <= 1000.0 && (self.value - r).abs() <= 1e-6 {
            #[allow(clippy::cast_possible_truncation)]
            Ok(r as i32)
        } else {
            Err(SymmetryError::NonIntegerRotation { value: self.value })
        }
    }
}

/// A byte cursor over `text`, positions relative to the whole input.
struct Cursor<'a> {
    b: &'a [u8],
    i: usize,
    base: usize,
}

impl<'a> Cursor<'a> {
    const fn new(text: &'a str, base: usize) -> Self {
        Self {
            b: text.as_bytes(),
            i: 0,
            base,
        }
    }
    const fn pos(&self) -> usize {
        self.base + self.i
    }
    fn peek(&self) -> Option<u8> {
        self.b.get(self.i).copied()
    }
    fn skip_spaces(&mut self) {
        while self.peek().is_some_and(|c| c.is_ascii_whitespace()) {
            self.i += 1;
        }
    }
    fn digits(&mut self) -> Option<(i64, usize)> {
        let start = self.i;
        let mut v: i64 = 0;
        while let Some(c) = self.peek().filter(u8::is_ascii_digit) {
            v = v.checked_mul(10)?.checked_add(i64::from(c - b'0'))?;
            self.i += 1;
        }
        (self.i > start).then_some((v, self.i - start))
    }
    /// An unsigned number: `12`, `1/2`, `0.5`, `.25`; `None` if none starts here.
    fn number(&mut self) -> Result<Option<Number>, SymmetryError> {
        let start = self.pos();
        if !self.peek().is_some_and(|c| c.is_ascii_digit() || c == b'.') {
            return Ok(None);
        }
        let too_long = syntax(start, "number too long");
        let int = if self.peek() == Some(b'.') {
            0
        } else {
            self.digits().ok_or(too_long)?.0
        };
        if int > 1_000_000_000 {
            return Err(too_long);
        }
        let mut exact = Fraction::from_integer(int);
        let decimal = self.peek() == Some(b'.');
        if decimal {
            self.i += 1;
            // Up to 15 decimals count, fewer after a long integer part
            // (int · 10ⁿ within 10¹⁷, so the sum below, and it times 24,
            // fit an i64); further digits are below any tolerance that
            // matters here.
            let start = self.i;
            let mut most = 15;
            while int.saturating_mul(10_i64.pow(most)) > 100_000_000_000_000_000 {
                most -= 1;
            }
            while self.peek().is_some_and(|c| c.is_ascii_digit()) && self.i - start < most as usize
            {
                self.i += 1;
            }
            let (frac, n) = Cursor::new(
                core::str::from_utf8(&self.b[start..self.i]).unwrap_or(""),
                0,
            )
            .digits()
            .unwrap_or((0, 0));
            while self.peek().is_some_and(|c| c.is_ascii_digit()) {
                self.i += 1;
            }
            let scale = 10_i64.pow(u32::try_from(n).unwrap_or(0));
            exact = exact + Fraction::new(frac, scale);
        } else {
            let save = self.i;
            self.skip_spaces();
            if self.peek() == Some(b'/') {
                self.i += 1;
                self.skip_spaces();
                let at = self.pos();
                let (d, _) = self
                    .digits()
                    .ok_or_else(|| syntax(at, "expected a denominator after '/'"))?;
                if d == 0 {
                    return Err(syntax(at, "zero denominator"));
                }
                exact = Fraction::new(int, d);
            } else {
                self.i = save;
            }
        }
        Ok(Some(Number {
            exact,
            value: exact.to_f64(),
            decimal,
        }))
    }
    /// A signed number (for the matrix forms).
    fn signed_number(&mut self) -> Result<Number, SymmetryError> {
        self.skip_spaces();
        let neg = match self.peek() {
            Some(b'-') => {
                self.i += 1;
                true
            }
            Some(b'+') => {
                self.i += 1;
                false
            }
            _ => false,
        };
        self.skip_spaces();
        let at = self.pos();
        let n = self
            .number()?
            .ok_or_else(|| syntax(at, "expected a number"))?;
        Ok(if neg {
            Number {
                exact: -n.exact,
                value: -n.value,
                decimal: n.decimal,
            }
        } else {
            n
        })
    }
}

/// One triplet component, e.g. `-x+y+1/3`: (coefficients of x, y, z; translation in 24ths).
fn component(text: &str, base: usize) -> Result<([i32; 3], i32), SymmetryError> {
    let mut c = Cursor::new(text, base);
    let mut row = [0i32; 3];
    let mut t = 0i32;
    let mut first = true;
    c.skip_spaces();
    if c.peek().is_none() {
        return Err(syntax(c.pos(), "empty component"));
    }
    while c.peek().is_some() {
        let sign = match c.peek() {
            Some(b'+') => {
                c.i += 1;
                1
            }
            Some(b'-') => {
                c.i += 1;
                -1
            }
            _ if first => 1,
            _ => return Err(syntax(c.pos(), "expected '+' or '-' between terms")),
        };
        first = false;
        c.skip_spaces();
        let at = c.pos();
        let number = c.number()?;
        c.skip_spaces();
        let star = c.peek() == Some(b'*');
        if star {
            c.i += 1;
            c.skip_spaces();
        }
        let var = match c.peek() {
            Some(b'x' | b'X') => Some(0),
            Some(b'y' | b'Y') => Some(1),
            Some(b'z' | b'Z') => Some(2),
            _ => None,
        };
        match (number, var) {
            (_, Some(k)) => {
                c.i += 1;
                let coef = match number {
                    None => 1,
                    Some(n) if n.exact.is_integer() => n.to_integer()?,
                    Some(n) => return Err(SymmetryError::NonIntegerRotation { value: n.value }),
                };
                row[k] += sign * coef;
                if row[k].abs() > 1000 {
                    return Err(SymmetryError::NonIntegerRotation {
                        value: f64::from(row[k]),
                    });
                }
            }
            (Some(n), None) if !star => {
                t = t
                    .checked_add(sign * n.to_24ths()?)
                    .ok_or(SymmetryError::Translation { value: n.value })?;
            }
            _ => return Err(syntax(at, "expected a number or x, y, z")),
        }
        c.skip_spaces();
    }
    Ok((row, t))
}

/// `x,y,z`-style text.
fn triplet(text: &str, base: usize) -> Result<SymOp, SymmetryError> {
    let mut r = [[0; 3]; 3];
    let mut t = [0; 3];
    let mut n = 0;
    let mut start = 0;
    for (i, part) in text.split(',').enumerate() {
        if i >= 3 {
            return Err(syntax(base + start, "more than three components"));
        }
        let (row, ti) = component(part, base + start)?;
        r[i] = row;
        t[i] = ti;
        start += part.len() + 1;
        n = i + 1;
    }
    if n != 3 {
        return Err(syntax(
            base + text.len(),
            "expected three comma-separated components",
        ));
    }
    SymOp::try_from_parts(r, t)
}

/// Reads numbers separated by spaces, commas or semicolons into `out`;
/// returns how many.
fn numbers(text: &str, base: usize, out: &mut [Number]) -> Result<usize, SymmetryError> {
    let mut c = Cursor::new(text, base);
    let mut n = 0;
    loop {
        while c
            .peek()
            .is_some_and(|b| b.is_ascii_whitespace() || matches!(b, b',' | b';' | b'[' | b']'))
        {
            c.i += 1;
        }
        if c.peek().is_none() {
            return Ok(n);
        }
        let at = c.pos();
        let v = c.signed_number()?;
        if n == out.len() {
            return Err(syntax(at, "too many numbers"));
        }
        out[n] = v;
        n += 1;
        if c.peek()
            .is_some_and(|b| !(b.is_ascii_whitespace() || matches!(b, b',' | b';' | b'[' | b']')))
        {
            return Err(syntax(c.pos(), "expected a separator between numbers"));
        }
    }
}

fn has_variable(text: &str) -> bool {
    text.bytes()
        .any(|b| matches!(b, b'x' | b'y' | b'z' | b'X' | b'Y' | b'Z'))
}

/// Strips one pair of enclosing brackets.
fn strip_brackets(text: &str, base: usize) -> (&str, usize) {
    let lead = text.len() - text.trim_start().len();
    let t = text.trim();
    let b = t.as_bytes();
    if b.len() >= 2
        && matches!(
            (b[0], b[b.len() - 1]),
            (b'(', b')') | (b'{', b'}') | (b'[', b']')
        )
    {
        (&t[1..t.len() - 1], base + lead + 1)
    } else {
        (t, base + lead)
    }
}

const ZERO: Number = Number {
    exact: Fraction::ZERO,
    value: 0.0,
    decimal: false,
};

/// `(R|t)`.
fn pair(text: &str, base: usize) -> Result<SymOp, SymmetryError> {
    let (inner, base) = strip_brackets(text, base);
    let bar = inner.find('|').unwrap_or(inner.len());
    let (left, right) = (&inner[..bar], &inner[bar + 1..]);
    let mut tv = [ZERO; 3];
    if numbers(right, base + bar + 1, &mut tv)? != 3 {
        return Err(syntax(
            base + bar + 1,
            "expected three translation numbers after '|'",
        ));
    }
    let t = [tv[0].to_24ths()?, tv[1].to_24ths()?, tv[2].to_24ths()?];
    let (r, t0) = if has_variable(left) {
        let op = triplet(left, base)?;
        (op.rotation(), op.translation_24ths())
    } else {
        let mut rv = [ZERO; 9];
        if numbers(left, base, &mut rv)? != 9 {
            return Err(syntax(base, "expected nine rotation numbers before '|'"));
        }
        let mut r = [[0; 3]; 3];
        for (k, v) in rv.iter().enumerate() {
            r[k / 3][k % 3] = v.to_integer()?;
        }
        (r, [0; 3])
    };
    SymOp::try_from_parts(r, [0, 1, 2].map(|i| t0[i] + t[i]))
}

/// 12 or 16 numbers, row-major.
fn matrix(text: &str, base: usize) -> Result<SymOp, SymmetryError> {
    let mut v = [ZERO; 16];
    let n = numbers(text, base, &mut v)?;
    if n != 12 && n != 16 {
        return Err(syntax(
            base,
            "expected an xyz triplet, (R|t), or a Seitz matrix of 12 or 16 numbers",
        ));
    }
    let mut m = [[0.0; 4]; 4];
    for (k, x) in v[..n].iter().enumerate() {
        m[k / 4][k % 4] = x.value;
    }
    if n == 12 {
        m[3] = [0.0, 0.0, 0.0, 1.0];
    }
    // Keep exact fractions exact (1/3 is not 0.333333 rounded).
    let mut op = SymOp::try_from_seitz([
        [m[0][0], m[0][1], m[0][2], 0.0],
        [m[1][0], m[1][1], m[1][2], 0.0],
        [m[2][0], m[2][1], m[2][2], 0.0],
        m[3],
    ])?;
    let t = [v[3].to_24ths()?, v[7].to_24ths()?, v[11].to_24ths()?];
    op = op.with_translation_24ths(t);
    Ok(op)
}

pub(crate) fn parse(text: &str) -> Result<SymOp, SymmetryError> {
    if text.contains('|') {
        pair(text, 0)
    } else if has_variable(text) {
        let (inner, base) = strip_brackets(text, 0);
        triplet(inner, base)
    } else {
        let (inner, base) = strip_brackets(text, 0);
        matrix(inner, base)
    }
}
