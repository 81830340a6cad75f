//! PDB: CRYST1 (cell and space-group symbol), REMARK 350 (BIOMOLECULE,
//! chain lists, BIOMT rows) and REMARK 290 SMTRY rows, from the lines the
//! PDB reader keeps ([`crate::structure::pdb::Records`]).

use super::{space_group_operators, Assembly, Crystal, Operator, Part, SpaceGroupName};
use crate::structure::pdb::Records;
use rotcore::UnitCell;

fn cols(line: &str, a: usize, b: usize) -> &str {
    line.get(a..b.min(line.len())).unwrap_or("")
}

fn number(line: &str, a: usize, b: usize, what: &str) -> Result<f64, String> {
    let t = cols(line, a, b).trim();
    t.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("{what} {t:?} (columns {}-{}) is not a number", a + 1, b))
}

/// BIOMT/SMTRY rows `TAGn serial a b c t` into operators.
#[derive(Default)]
struct Rows {
    pending: Vec<(String, [[f64; 4]; 3], u8)>,
}

impl Rows {
    /// Adds one row; returns the operator when its third row arrives.
    fn add(&mut self, toks: &[&str], tag: &str) -> Result<Option<Operator>, String> {
        let row = toks
            .first()
            .and_then(|t| t.strip_prefix(tag))
            .and_then(|d| d.parse::<usize>().ok())
            .filter(|d| (1..=3).contains(d))
            .ok_or_else(|| format!("bad {tag} record"))?;
        if toks.len() < 6 {
            return Err(format!("{tag}{row}: expected a serial and four numbers"));
        }
        let serial = toks[1].to_owned();
        let mut v = [0.0; 4];
        for (k, t) in toks[2..6].iter().enumerate() {
            v[k] = t
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("{tag}{row} {serial}: {t:?} is not a number"))?;
        }
        let i = match self.pending.iter().position(|p| p.0 == serial) {
            Some(i) => i,
            None => {
                self.pending.push((serial.clone(), [[0.0; 4]; 3], 0));
                self.pending.len() - 1
            }
        };
        let p = &mut self.pending[i];
        p.1[row - 1] = v;
        p.2 |= 1 << (row - 1);
        if p.2 == 0b111 {
            let (name, m, _) = self.pending.remove(i);
            return Ok(Some(Operator::from_rows(name, m)));
        }
        Ok(None)
    }
}

fn chain_list(s: &str) -> impl Iterator<Item = String> + '_ {
    s.split(',')
        .map(str::trim)
        .filter(|c| !c.is_empty())
        .map(str::to_owned)
}

/// What the records say before the symmetry rule is applied.
#[derive(Default)]
struct Header {
    cell: Option<UnitCell<f64>>,
    space_group: String,
    assemblies: Vec<Assembly>,
    smtry: Vec<Operator>,
}

/// CRYST1: the cell (none for the PDB's 1 1 1 90 90 90 placeholder) and
/// the space-group symbol of columns 56–66.
fn cryst1(line: &str, h: &mut Header) -> Result<(), String> {
    let v: Vec<f64> = [(6, 15), (15, 24), (24, 33), (33, 40), (40, 47), (47, 54)]
        .iter()
        .map(|&(a, b)| number(line, a, b, "CRYST1 value"))
        .collect::<Result<_, _>>()?;
    h.space_group = cols(line, 55, 66).trim().to_owned();
    if v[..3] != [1.0, 1.0, 1.0] {
        h.cell = Some(
            UnitCell::try_new(v[0], v[1], v[2], v[3], v[4], v[5])
                .map_err(|e| format!("CRYST1: {e}"))?,
        );
    }
    Ok(())
}

/// One REMARK 350 line: a BIOMOLECULE, its chain lists and BIOMT rows.
fn remark350(body: &str, assemblies: &mut Vec<Assembly>, biomt: &mut Rows) -> Result<(), String> {
    if let Some(id) = body.strip_prefix("BIOMOLECULE:") {
        assemblies.push(Assembly {
            id: id.trim().to_owned(),
            parts: Vec::new(),
        });
    } else if let Some(list) = body.strip_prefix("APPLY THE FOLLOWING TO CHAINS:") {
        let asm = assemblies.last_mut().ok_or("APPLY before BIOMOLECULE")?;
        asm.parts.push(Part {
            ops: Vec::new(),
            chains: chain_list(list).collect(),
        });
    } else if let Some(list) = body.strip_prefix("AND CHAINS:") {
        if let Some(p) = assemblies.last_mut().and_then(|a| a.parts.last_mut()) {
            p.chains.extend(chain_list(list));
        }
    } else if body.starts_with("BIOMT") {
        let toks: Vec<&str> = body.split_whitespace().collect();
        if let Some(op) = biomt.add(&toks, "BIOMT")? {
            let asm = assemblies.last_mut().ok_or("BIOMT before BIOMOLECULE")?;
            if asm.parts.is_empty() {
                asm.parts.push(Part {
                    ops: Vec::new(),
                    chains: Vec::new(),
                });
            }
            if let Some(p) = asm.parts.last_mut() {
                p.ops.push(op);
            }
        }
    }
    Ok(())
}

/// Interprets the CRYST1 and REMARK 350/290 lines the reader kept.
fn header(text: &str, records: &Records) -> Result<Header, String> {
    let mut h = Header::default();
    let (mut biomt, mut smtry) = (Rows::default(), Rows::default());
    for &(n, (a, b)) in &records.other {
        let line = &text[a..b];
        let at = |e: String| format!("line {n}: {e}");
        let body = cols(line, 10, line.len()).trim();
        match (cols(line, 0, 6), cols(line, 6, 10)) {
            ("CRYST1", _) => cryst1(line, &mut h).map_err(at)?,
            ("REMARK", " 350") => remark350(body, &mut h.assemblies, &mut biomt).map_err(at)?,
            ("REMARK", " 290") if body.starts_with("SMTRY") => {
                let toks: Vec<&str> = body.split_whitespace().collect();
                h.smtry.extend(smtry.add(&toks, "SMTRY").map_err(at)?);
            }
            _ => {}
        }
    }
    h.assemblies
        .retain(|a| a.parts.iter().any(|p| !p.ops.is_empty()));
    for a in &mut h.assemblies {
        a.parts.retain(|p| !p.ops.is_empty());
    }
    Ok(h)
}

impl Crystal {
    /// The crystal of a PDB file from the CRYST1 and REMARK 350/290 lines
    /// its reader kept: the space-group operators are REMARK 290 SMTRY,
    /// else those of the group named in CRYST1 columns 56–66.
    ///
    /// # Errors
    /// `line N: …` for a bad CRYST1, BIOMT or SMTRY record.
    pub(crate) fn from_pdb(text: &str, records: &Records) -> Result<Self, String> {
        let h = header(text, records)?;
        let symmetry = match (&h.cell, h.smtry.is_empty(), h.space_group.is_empty()) {
            (_, false, _) => Ok(h.smtry),
            (Some(c), true, false) => space_group_operators(&h.space_group, c),
            _ => Err("the file has no REMARK 290 SMTRY records or CRYST1 space group".to_owned()),
        };
        let hm = Some(h.space_group).filter(|s| !s.is_empty());
        Ok(Self {
            cell: h.cell,
            space_group: SpaceGroupName { hm, hall: None },
            assemblies: h.assemblies,
            symmetry,
        })
    }
}
