//! `rot symop`: read symmetry operators and show what they are (normalised
//! triplet, Seitz matrix, ITA classification and symbol).

use crate::error::{Error, Result};
use crate::output::Outputs;
use crate::report::text::{self, Cell, Column, Table};
use crate::report::{self, Floats, Report};
use rotcore::{Fraction, SymOp, SymOpGroup};
use serde::Serialize;
use std::fmt::Write as _;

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
        let report = compute(&texts, group)?;
        let mut outputs = Outputs::new(&[]);
        outputs.report(&report, json)?;
        outputs.commit()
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

/// One operator: a line of the JSON report (fixed keys), and the operator
/// itself for the text.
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
    #[serde(skip)]
    op: SymOp,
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
            op: *op,
        }
    }

    /// The text report of the operator: triplet, Seitz matrix, (R|t),
    /// type, axis and sense, intrinsic and location parts, symbol.
    fn text(&self, s: &mut String) {
        let (op, info) = (&self.op, self.op.classify());
        let _ = writeln!(s, "{op}");
        let cells: Vec<[String; 4]> = op
            .rotation()
            .iter()
            .zip(op.translation())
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
        let entry = Column::right(" ", w, 0);
        let seitz = Table::new(vec![
            Column::left("", 15),
            Column::right("| ", w, 0),
            entry,
            entry,
            Column::right(" | ", w, 0),
        ])
        .ending(" |");
        for (i, row) in cells.iter().enumerate() {
            let label = if i == 0 { "  Seitz matrix" } else { "" };
            let mut c = [Cell::Text(label); 5];
            for (k, x) in row.iter().enumerate() {
                c[k + 1] = Cell::Text(x);
            }
            seitz.row(s, &c);
        }
        text::field(s, "(R|t)", op.seitz());
        let _ = writeln!(
            s,
            "  type {}  axis [{} {} {}]  sense {}",
            self.rotation_type,
            info.axis[0],
            info.axis[1],
            info.axis[2],
            info.sense.map_or("none", |x| x.as_str())
        );
        text::field(s, "intrinsic", fractions(&info.intrinsic));
        text::field(s, "location", fractions(&info.location));
        text::field(s, "symbol", &self.symbol);
    }
}

/// The closed group, the last line of the JSON report (fixed keys).
#[derive(Serialize)]
struct GroupJson {
    order: usize,
    point_group: &'static str,
    point_group_order: usize,
    crystal_system: String,
    centring_translations: usize,
    centrosymmetric: bool,
    operators: Vec<String>,
    /// The ITA symbol of each operator, for the text.
    #[serde(skip)]
    symbols: Vec<String>,
}

impl GroupJson {
    /// The group closed from `ops`.
    ///
    /// # Errors
    /// Status 2 for a set that does not close within 192 operators.
    fn new(ops: &[SymOp]) -> Result<Self> {
        let g = SymOpGroup::<192>::generate(ops).map_err(|e| Error::input(e.to_string()))?;
        let pg = g.point_group();
        let crystal_system = pg
            .crystal_system()
            .map_or_else(|| "?".to_owned(), |c| format!("{c:?}").to_lowercase());
        Ok(Self {
            order: g.order(),
            point_group: pg.name().unwrap_or("?"),
            point_group_order: pg.order(),
            crystal_system,
            centring_translations: g.centring_translations().count(),
            centrosymmetric: g.is_centrosymmetric(),
            operators: g.ops().iter().map(ToString::to_string).collect(),
            symbols: g
                .ops()
                .iter()
                .map(|o| o.classify().symbol().to_string())
                .collect(),
        })
    }

    fn text(&self, s: &mut String) {
        let _ = writeln!(
            s,
            "\ngroup: order {} modulo lattice translations; point group {} (order {}), {}, \
             {} centring translation(s){}",
            self.order,
            self.point_group,
            self.point_group_order,
            self.crystal_system,
            self.centring_translations,
            if self.centrosymmetric {
                ", centrosymmetric"
            } else {
                ""
            }
        );
        let list = Table::new(vec![Column::left("  ", 24), Column::left(" ", 0)]);
        for (o, sym) in self.operators.iter().zip(&self.symbols) {
            list.row(s, &[Cell::Text(o), Cell::Text(sym)]);
        }
    }
}

/// The report of `rot symop`: each operator and, with `--group`, the
/// group they close to. Its JSON is one object a line (each operator,
/// then the group), not one object.
#[derive(Serialize)]
struct SymopReport {
    ops: Vec<OpJson>,
    group: Option<GroupJson>,
}

impl Report for SymopReport {
    const FLOATS: Floats = Floats::Point;

    fn text(&self, s: &mut String) {
        for (i, op) in self.ops.iter().enumerate() {
            if i > 0 {
                s.push('\n');
            }
            op.text(s);
        }
        if let Some(g) = &self.group {
            g.text(s);
        }
    }

    fn json(&self) -> Result<String> {
        let mut s = String::new();
        for op in &self.ops {
            s += &report::json(op, Self::FLOATS)?;
        }
        if let Some(g) = &self.group {
            s += &report::json(g, Self::FLOATS)?;
        }
        Ok(s)
    }
}

/// The report of a list of operator texts (closed to a group with
/// `group`); prints nothing.
///
/// # Errors
/// Status 2 for an operator that cannot be read or a set that does not
/// close within 192 operators.
fn compute(texts: &[String], group: bool) -> Result<SymopReport> {
    let ops = parse_all(texts)?;
    let group = if group {
        Some(GroupJson::new(&ops)?)
    } else {
        None
    };
    let ops = ops.iter().map(OpJson::new).collect();
    Ok(SymopReport { ops, group })
}
