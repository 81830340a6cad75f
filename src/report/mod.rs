//! The one renderer of every report: a report is a `#[derive(Serialize)]`
//! type of its command that implements [`Report`]; [`render`] writes it
//! as JSON (`--json`) by serde_json through [`Style`], a formatter that
//! keeps the tool's bytes (`": "` after a key, `", "` between items, one
//! object on one line, numbers as Rust prints them, control characters as
//! `\u00XX`), or as text by its [`Report::text`], built from the blocks
//! of [`text`] (aligned tables, labelled fields, a rigid transform, the
//! "wrote" line) that every command shares.

pub mod text;

use crate::error::{Error, Result};
use serde::{Serialize, Serializer};
use serde_json::ser::{CharEscape, Formatter};
use std::io::{self, Write};

/// How a report writes its floats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Floats {
    /// Rust's `{}`: the shortest digits that read back to the same value,
    /// never an exponent, `2` for 2.0 and `0` for ±0 (fits, RMSDs, times).
    Shortest,
    /// Rust's `{:?}`: the same digits, always with a point (`0.0`, `0.5`;
    /// `rot symop`'s fractional translations).
    Point,
}

/// The serde_json formatter of the reports.
struct Style(Floats);

impl Formatter for Style {
    fn write_f64<W: ?Sized + Write>(&mut self, w: &mut W, x: f64) -> io::Result<()> {
        match self.0 {
            Floats::Shortest if x == 0.0 => w.write_all(b"0"),
            Floats::Shortest => write!(w, "{x}"),
            Floats::Point => write!(w, "{x:?}"),
        }
    }

    fn write_f32<W: ?Sized + Write>(&mut self, w: &mut W, x: f32) -> io::Result<()> {
        match self.0 {
            Floats::Shortest if x == 0.0 => w.write_all(b"0"),
            Floats::Shortest => write!(w, "{x}"),
            Floats::Point => write!(w, "{x:?}"),
        }
    }

    fn write_char_escape<W: ?Sized + Write>(&mut self, w: &mut W, c: CharEscape) -> io::Result<()> {
        let control = |b: u8| format!("\\u{b:04x}");
        let s = match c {
            CharEscape::Quote => "\\\"".to_owned(),
            CharEscape::ReverseSolidus => "\\\\".to_owned(),
            CharEscape::Solidus => "/".to_owned(),
            CharEscape::Backspace => control(0x08),
            CharEscape::FormFeed => control(0x0c),
            CharEscape::LineFeed => control(0x0a),
            CharEscape::CarriageReturn => control(0x0d),
            CharEscape::Tab => control(0x09),
            CharEscape::AsciiControl(b) => control(b),
        };
        w.write_all(s.as_bytes())
    }

    fn begin_array_value<W: ?Sized + Write>(&mut self, w: &mut W, first: bool) -> io::Result<()> {
        if first {
            Ok(())
        } else {
            w.write_all(b", ")
        }
    }

    fn begin_object_key<W: ?Sized + Write>(&mut self, w: &mut W, first: bool) -> io::Result<()> {
        self.begin_array_value(w, first)
    }

    fn begin_object_value<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        w.write_all(b": ")
    }
}

/// The report of a command: serialised as its JSON (`--json`; fields the
/// text alone needs are `#[serde(skip)]`), or written as text.
pub trait Report: Serialize {
    /// How the JSON writes floats.
    const FLOATS: Floats = Floats::Shortest;

    /// Appends the text form to `out`.
    fn text(&self, out: &mut String);

    /// The JSON form: one line (a report of one object per line, as
    /// `rot symop`'s, writes each).
    ///
    /// # Errors
    /// As [`json`].
    fn json(&self) -> Result<String> {
        json(self, Self::FLOATS)
    }
}

/// `report` as JSON (`as_json`) or as its text: what every command prints.
///
/// # Errors
/// As [`json`].
pub fn render<R: Report + ?Sized>(report: &R, as_json: bool) -> Result<String> {
    if as_json {
        return report.json();
    }
    let mut out = String::new();
    report.text(&mut out);
    Ok(out)
}

/// `value` as one line of JSON (with its newline).
///
/// # Errors
/// Status 1 if serde refuses the value (a report type with a map whose
/// keys are not strings, which none has).
pub fn json<T: Serialize + ?Sized>(value: &T, floats: Floats) -> Result<String> {
    let mut out = Vec::new();
    let mut ser = serde_json::Serializer::with_formatter(&mut out, Style(floats));
    value
        .serialize(&mut ser)
        .map_err(|e| Error::io(format!("internal error: the JSON report: {e}")))?;
    out.push(b'\n');
    String::from_utf8(out).map_err(|e| Error::io(format!("internal error: the JSON report: {e}")))
}

/// A frame time: the shortest digits of its f32 value when it is one (XTC
/// stores f32 times, so 100.00001 rather than 100.00000762939453), else
/// of the f64 (DCD times are computed in f64).
#[derive(Clone, Copy, Debug)]
pub struct Time(pub f64);

impl Serialize for Time {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        #[allow(clippy::cast_possible_truncation)]
        let f = self.0 as f32;
        if f64::from(f) == self.0 {
            s.serialize_f32(f)
        } else {
            s.serialize_f64(self.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{json, Floats, Time};

    #[derive(serde::Serialize)]
    struct Sample<'a> {
        name: &'a str,
        xs: [f64; 4],
        time: [Time; 3],
        none: Option<u8>,
        nested: [[i32; 2]; 2],
    }

    #[test]
    fn numbers_strings_and_separators_as_the_tool_prints_them() {
        let v = Sample {
            name: "a\"b\\c\td\u{1}é/",
            xs: [2.0, -0.0, 1e-7, 0.1 + 0.2],
            time: [
                Time(100.000_007_629_394_53),
                Time(0.999_999_911_920_018_6),
                Time(-0.0),
            ],
            none: None,
            nested: [[1, -2], [3, 4]],
        };
        let s = json(&v, Floats::Shortest).unwrap();
        // Every number is Rust's `{}` of its value (`{}` of the f32 for an
        // f32-exact time), zero without a sign; strings escaped by hand.
        let want = format!(
            "{{\"name\": \"a\\\"b\\\\c\\u0009d\\u0001é/\", \"xs\": [2, 0, {}, {}], \
             \"time\": [{}, {}, 0], \"none\": null, \"nested\": [[1, -2], [3, 4]]}}\n",
            1e-7_f64,
            0.1_f64 + 0.2,
            100.000_01_f32,
            0.999_999_911_920_018_6_f64
        );
        assert_eq!(s, want);
        // It reads back as the same values.
        let back: serde_json::Value = serde_json::from_str(&s).unwrap();
        assert_eq!(back["name"], "a\"b\\c\td\u{1}é/");
        assert_eq!(back["xs"][3].as_f64(), Some(0.1 + 0.2));
        assert_eq!(back["xs"][2].as_f64(), Some(1e-7));
    }

    #[test]
    fn point_style_keeps_the_decimal_point() {
        let s = json(&[0.0, 0.5, 1.0 / 3.0, -0.0], Floats::Point).unwrap();
        assert_eq!(s, format!("[0.0, 0.5, {:?}, -0.0]\n", 1.0_f64 / 3.0));
    }
}
