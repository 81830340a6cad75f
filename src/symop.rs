//! `rot symop`: read symmetry operators and show what they are (normalised
//! triplet, Seitz matrix, ITA classification and symbol).

use crate::error::{Error, Result};
use crate::report::{self, Floats};
use rotcore::{Fraction, SymOp, SymOpGroup};
use serde::Serialize;
use std::fmt::Write as _;
use std::io::Write;

/// The options of `rot symop`.
#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  rot symop '-y,x-y,z+1/3'
  rot symop 'x+1/2,-y,z' '1/2+X, Y, -Z' --json
  rot symop '(0 -1 0; 1 -1 0; 0 0 1 | 0 0 1/3)'
  printf 'x,y,z\\n-y,x,z+1/4\\n' | rot symop --group

Operators are read as xyz triplets (any case, spaces, `1/2+x` or `x+0.5`),
as `(R|t)` pairs or as Seitz matrices of 12 or 16 numbers; translations
must be multiples of 1/24. With no operator arguments, one operator per
line is read from standard input.

For each operator: the triplet, the 4x4 Seitz matrix, the rotation type (1,
2, 3, 4, 6, -1, -2 = m, -3, -4, -6), the axis (smallest integer vector,
first nonzero component positive; 0 0 0 for 1 and -1), the sense of
rotation about it (+ counter-clockwise looking down the axis, for 3, 4, 6
and their rotoinversions), the intrinsic (screw/glide) part
w = (1/n) sum R^k t, the location part t - w and the ITA symbol.

--json writes one object per line:
  {\"triplet\": \"...\", \"rotation\": [[...]], \"translation\": [...], \"type\": n,
   \"axis\": [u, v, w], \"sense\": \"+\"|\"-\"|null, \"intrinsic\": [...],
   \"location\": [...], \"symbol\": \"...\"}
(translations as floats).

Exit status: 0 success, 1 I/O failure, 2 an operator that cannot be read.")]
pub struct Args {
    /// Operators (xyz triplets, `(R|t)` or Seitz matrices).
    #[arg(allow_hyphen_values = true)]
    operators: Vec<String>,
    /// One JSON object per operator, one per line.
    #[arg(long)]
    json: bool,
    /// Also close the operators under composition (modulo lattice
    /// translations) and report the order, point group and crystal system.
    #[arg(long)]
    group: bool,
}

impl Args {
    /// Runs `rot symop` on the standard streams.
    ///
    /// # Errors
    /// Status 2 for an operator that cannot be read, 1 on I/O.
    pub fn run(&self) -> Result {
        // Operators may start with '-', so the positional list takes what
        // follows it; the flags are picked out of it here.
        let flag = |f: &str| self.operators.iter().any(|o| o == f);
        let (json, group) = (self.json || flag("--json"), self.group || flag("--group"));
        let operators: Vec<String> = self
            .operators
            .iter()
            .filter(|o| *o != "--json" && *o != "--group")
            .cloned()
            .collect();
        let texts: Vec<String> = if operators.is_empty() {
            crate::lines::read_lines(std::io::stdin().lock())?
        } else {
            operators
        };
        let mut out = std::io::BufWriter::new(std::io::stdout().lock());
        let text = render(&texts, json, group)?;
        out.write_all(text.as_bytes())?;
        out.flush()?;
        Ok(())
    }
}

/// Reads each operator; the message names the one that fails.
///
/// # Errors
/// Status 2.
pub fn parse_all(texts: &[String]) -> Result<Vec<SymOp>> {
    texts
        .iter()
        .map(|t| {
            t.trim()
                .parse::<SymOp>()
                .map_err(|e| Error::input(format!("operator {t:?}: {e}")))
        })
        .collect()
}

fn fractions(v: &[Fraction; 3]) -> String {
    let f: Vec<String> = v.iter().map(ToString::to_string).collect();
    f.join(" ")
}

/// One operator, a line of the JSON report (fixed keys).
#[derive(Serialize)]
struct OpJson {
    triplet: String,
    rotation: [[i32; 3]; 3],
    translation: [f64; 3],
    #[serde(rename = "type")]
    rotation_type: i32,
    axis: [i32; 3],
    sense: Option<&'static str>,
    intrinsic: [f64; 3],
    location: [f64; 3],
    symbol: String,
}

impl OpJson {
    fn new(op: &SymOp) -> Self {
        let info = op.classify();
        let floats = |v: [Fraction; 3]| v.map(|x| x.to_f64());
        Self {
            triplet: op.to_string(),
            rotation: op.rotation(),
            translation: floats(op.translation()),
            rotation_type: info.rotation_type.value(),
            axis: info.axis,
            sense: info.sense.map(|x| x.as_str()),
            intrinsic: floats(info.intrinsic),
            location: floats(info.location),
            symbol: info.symbol().to_string(),
        }
    }
}

/// The closed group, the last line of the JSON report (fixed keys).
#[derive(Serialize)]
struct GroupJson<'a> {
    order: usize,
    point_group: &'a str,
    point_group_order: usize,
    crystal_system: &'a str,
    centring_translations: usize,
    centrosymmetric: bool,
    operators: Vec<String>,
}

/// The text report of one operator.
pub fn text(op: &SymOp) -> String {
    let info = op.classify();
    let mut s = String::new();
    let _ = writeln!(s, "{op}");
    let t = op.translation();
    let cells: Vec<[String; 4]> = op
        .rotation()
        .iter()
        .zip(t)
        .map(|(r, ti)| {
            [
                r[0].to_string(),
                r[1].to_string(),
                r[2].to_string(),
                ti.to_string(),
            ]
        })
        .chain(std::iter::once(["0", "0", "0", "1"].map(str::to_owned)))
        .collect();
    let w = cells.iter().flatten().map(String::len).max().unwrap_or(1);
    for (i, row) in cells.iter().enumerate() {
        let label = if i == 0 {
            "  Seitz matrix "
        } else {
            "               "
        };
        let _ = writeln!(
            s,
            "{label}| {:>w$} {:>w$} {:>w$} | {:>w$} |",
            row[0], row[1], row[2], row[3]
        );
    }
    let _ = writeln!(s, "  (R|t)        {}", op.seitz());
    let _ = writeln!(
        s,
        "  type {}  axis [{} {} {}]  sense {}",
        info.rotation_type.value(),
        info.axis[0],
        info.axis[1],
        info.axis[2],
        info.sense.map_or("none", |x| x.as_str())
    );
    let _ = writeln!(
        s,
        "  intrinsic    {}\n  location     {}",
        fractions(&info.intrinsic),
        fractions(&info.location)
    );
    let _ = writeln!(s, "  symbol       {}", info.symbol());
    s
}

/// The whole output for a list of operator texts.
///
/// # Errors
/// Status 2 for an operator that cannot be read or a set that does not
/// close within 192 operators.
pub fn render(texts: &[String], as_json: bool, group: bool) -> Result<String> {
    let ops = parse_all(texts)?;
    let mut s = String::new();
    for (i, op) in ops.iter().enumerate() {
        if as_json {
            s += &report::json(&OpJson::new(op), Floats::Point)?;
        } else {
            if i > 0 {
                s.push('\n');
            }
            s.push_str(&text(op));
        }
    }
    if group {
        let g = SymOpGroup::<192>::generate(&ops).map_err(|e| Error::input(e.to_string()))?;
        let pg = g.point_group();
        let name = pg.name().unwrap_or("?");
        let system = pg
            .crystal_system()
            .map_or_else(|| "?".to_owned(), |c| format!("{c:?}").to_lowercase());
        let centring = g.centring_translations().count();
        if as_json {
            let report = GroupJson {
                order: g.order(),
                point_group: name,
                point_group_order: pg.order(),
                crystal_system: &system,
                centring_translations: centring,
                centrosymmetric: g.is_centrosymmetric(),
                operators: g.ops().iter().map(ToString::to_string).collect(),
            };
            s += &report::json(&report, Floats::Point)?;
        } else {
            let _ = writeln!(
                s,
                "\ngroup: order {} modulo lattice translations; point group {name} (order {}), {system}, \
                 {centring} centring translation(s){}",
                g.order(),
                pg.order(),
                if g.is_centrosymmetric() {
                    ", centrosymmetric"
                } else {
                    ""
                }
            );
            for o in g.ops() {
                let _ = writeln!(s, "  {:<24} {}", o.to_string(), o.classify().symbol());
            }
        }
    }
    Ok(s)
}
