//! PDB for `rot assemble`: atoms of the first model, REMARK 350 BIOMT
//! (assemblies), REMARK 290 SMTRY (space-group operators, Cartesian) and
//! CRYST1, CONECT; the writer copies each ATOM/HETATM (and ANISOU) record
//! with a new serial, chain and coordinates, and each CONECT record once per
//! operator whose copies hold its atoms, with the new serials.

use super::{write_copies, Assembly, Model, Names, Operator, Part, Placed};
use crate::error::{Error, Result};
use crate::structure;
use rotcore::{Matrix3, UnitCell};
use std::io::Write;

/// One atom record and its ANISOU record.
pub struct AtomLine<'a> {
    /// The ATOM/HETATM line.
    pub line: &'a str,
    /// Its ANISOU line, if any.
    pub anisou: Option<&'a str>,
}

/// What the writer needs from the input.
pub struct Source<'a> {
    /// Records before the first atom (titles, remarks, CRYST1, SCALEn).
    pub header: Vec<&'a str>,
    /// The atoms of the first model.
    pub atoms: Vec<AtomLine<'a>>,
    /// CONECT records: the atom (index into `atoms`) and those bonded to
    /// it, as the file lists them (a serial not among the atoms of the
    /// first model drops that bond).
    pub conect: Vec<(u32, Vec<u32>)>,
}

/// The serial fields of a CONECT record (columns 7-11, then 12-31 in
/// fields of five).
fn conect_serials(line: &str) -> impl Iterator<Item = &str> {
    (0..5)
        .map(move |i| cols(line, 6 + 5 * i, 11 + 5 * i).trim())
        .filter(|s| !s.is_empty())
}

/// The CONECT records resolved to atom indices by `serial`.
fn resolve_conect(
    lines: &[&str],
    serial: &std::collections::HashMap<&str, u32>,
) -> Vec<(u32, Vec<u32>)> {
    lines
        .iter()
        .filter_map(|l| {
            let mut it = conect_serials(l);
            let centre = *serial.get(it.next()?)?;
            let bonded: Vec<u32> = it.filter_map(|s| serial.get(s).copied()).collect();
            (!bonded.is_empty()).then_some((centre, bonded))
        })
        .collect()
}

fn cols(line: &str, a: usize, b: usize) -> &str {
    line.get(a..b.min(line.len())).unwrap_or("")
}

fn number(line: &str, a: usize, b: usize, what: &str) -> std::result::Result<f64, String> {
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
    fn add(&mut self, toks: &[&str], tag: &str) -> std::result::Result<Option<Operator>, String> {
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

/// Reads the file.
///
/// # Errors
/// `line N: …` for a bad record.
#[allow(clippy::too_many_lines)]
pub fn read(text: &str) -> std::result::Result<(Model, Source<'_>), String> {
    let mut header = Vec::new();
    let mut atoms: Vec<AtomLine<'_>> = Vec::new();
    let mut coords = Vec::new();
    let mut chain_names = Names::default();
    let mut chain = Vec::new();
    let mut cell = None;
    let mut space_group = String::new();
    let mut assemblies: Vec<Assembly> = Vec::new();
    let mut biomt = Rows::default();
    let mut smtry = Rows::default();
    let mut symmetry = Vec::new();
    let mut models = 0;
    let mut in_first_model = true;
    let mut notes = Vec::new();
    let mut conect = Vec::new();
    let mut serial = std::collections::HashMap::new();
    for (n, line) in text.lines().enumerate() {
        let at = |e: String| format!("line {}: {e}", n + 1);
        let rec = cols(line, 0, 6);
        match rec {
            "MODEL " => {
                models += 1;
                in_first_model = models == 1;
                if models == 2 {
                    notes.push("only the first MODEL is assembled".to_owned());
                }
            }
            "ATOM  " | "HETATM" if in_first_model => {
                if !line.is_ascii() {
                    return Err(at("the atom record is not ASCII".into()));
                }
                let x = number(line, 30, 38, "x").map_err(at)?;
                let y = number(line, 38, 46, "y").map_err(at)?;
                let z = number(line, 46, 54, "z").map_err(at)?;
                #[allow(clippy::cast_possible_truncation)]
                serial.insert(cols(line, 6, 11).trim(), atoms.len() as u32);
                coords.push([x, y, z]);
                chain.push(chain_names.get(cols(line, 21, 22)));
                atoms.push(AtomLine { line, anisou: None });
            }
            "ANISOU" if in_first_model => {
                if let Some(a) = atoms.last_mut() {
                    if line.is_ascii() && cols(line, 6, 27) == cols(a.line, 6, 27) {
                        a.anisou = Some(line);
                    }
                }
            }
            "CONECT" if line.is_ascii() => conect.push(line),
            "CRYST1" => {
                let v: Vec<f64> = [(6, 15), (15, 24), (24, 33), (33, 40), (40, 47), (47, 54)]
                    .iter()
                    .map(|&(a, b)| number(line, a, b, "CRYST1 value"))
                    .collect::<std::result::Result<_, _>>()
                    .map_err(at)?;
                space_group = cols(line, 55, 66).trim().to_owned();
                // 1 1 1 90 90 90 is the PDB's "no cell" placeholder.
                if v[..3] != [1.0, 1.0, 1.0] {
                    cell = Some(
                        UnitCell::try_new(v[0], v[1], v[2], v[3], v[4], v[5])
                            .map_err(|e| at(format!("CRYST1: {e}")))?,
                    );
                }
            }
            "REMARK" if cols(line, 6, 10) == " 350" => {
                let body = cols(line, 10, line.len()).trim();
                if let Some(id) = body.strip_prefix("BIOMOLECULE:") {
                    assemblies.push(Assembly {
                        id: id.trim().to_owned(),
                        parts: Vec::new(),
                    });
                } else if let Some(list) = body.strip_prefix("APPLY THE FOLLOWING TO CHAINS:") {
                    let asm = assemblies
                        .last_mut()
                        .ok_or_else(|| at("APPLY before BIOMOLECULE".into()))?;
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
                    if let Some(op) = biomt.add(&toks, "BIOMT").map_err(at)? {
                        let asm = assemblies
                            .last_mut()
                            .ok_or_else(|| at("BIOMT before BIOMOLECULE".into()))?;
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
            }
            "REMARK" if cols(line, 6, 10) == " 290" => {
                let body = cols(line, 10, line.len()).trim();
                if body.starts_with("SMTRY") {
                    let toks: Vec<&str> = body.split_whitespace().collect();
                    if let Some(op) = smtry.add(&toks, "SMTRY").map_err(at)? {
                        symmetry.push(op);
                    }
                }
            }
            _ => {}
        }
        if atoms.is_empty() && models == 0 && !matches!(rec, "ATOM  " | "HETATM") {
            header.push(line);
        }
    }
    if atoms.is_empty() {
        return Err("no ATOM or HETATM records".into());
    }
    assemblies.retain(|a| a.parts.iter().any(|p| !p.ops.is_empty()));
    for a in &mut assemblies {
        a.parts.retain(|p| !p.ops.is_empty());
    }
    // REMARK 290 SMTRY, else the group named in CRYST1 columns 56–66.
    let symmetry = match (&cell, symmetry.is_empty(), space_group.is_empty()) {
        (_, false, _) => Ok(symmetry),
        (Some(c), true, false) => crate::assemble::space_group_operators(&space_group, c),
        _ => Err("the file has no REMARK 290 SMTRY records or CRYST1 space group".to_owned()),
    };
    let chains = chain_names.into_vec();
    let conect = resolve_conect(&conect, &serial);
    let model = Model {
        coords,
        auth: chain.clone(),
        chain,
        chains,
        cell,
        assemblies,
        symmetry,
        notes,
    };
    Ok((
        model,
        Source {
            header,
            atoms,
            conect,
        },
    ))
}

/// Hybrid-36 serial in five columns (decimal up to 99999, then A0000…).
pub fn hy36(n: usize) -> Option<String> {
    const UP: &[u8; 36] = b"0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ";
    const LOW: &[u8; 36] = b"0123456789abcdefghijklmnopqrstuvwxyz";
    let p4 = 36usize.pow(4);
    if n < 100_000 {
        return Some(format!("{n:5}"));
    }
    let (mut v, digits) = if n < 100_000 + 26 * p4 {
        (n - 100_000 + 10 * p4, UP)
    } else if n < 100_000 + 52 * p4 {
        (n - 100_000 - 26 * p4 + 10 * p4, LOW)
    } else {
        return None;
    };
    let mut s = [b'0'; 5];
    for c in s.iter_mut().rev() {
        *c = digits[v % 36];
        v /= 36;
    }
    Some(String::from_utf8_lossy(&s).into_owned())
}

/// Writes the assembly as PDB.
///
/// # Errors
/// A coordinate that does not fit its columns, a serial beyond hybrid-36,
/// or an I/O error.
pub fn write(
    src: &Source<'_>,
    placed: &Placed<'_>,
    out: &mut dyn Write,
    bar: &indicatif::ProgressBar,
) -> Result<()> {
    for l in &src.header {
        out.write_all(l.as_bytes())?;
        out.write_all(b"\n")?;
    }
    let serials = placed.first_serials(1);
    write_copies(placed, out, bar, |k, buf| {
        let copy = &placed.copies[k];
        let chain = copy.auth.as_bytes().first().copied().unwrap_or(b' ');
        let m = placed.matrix(k);
        let mut serial = serials[k];
        let mut last: &str = "";
        for (j, &a) in placed.atoms(k).iter().enumerate() {
            let atom = &src.atoms[a as usize];
            let line = atom.line;
            let sn = hy36(serial).ok_or_else(|| {
                Error::input("more than 87 million atoms: beyond PDB serial numbers; write mmCIF")
            })?;
            let p = placed.position(k, j);
            buf.extend_from_slice(&line.as_bytes()[..6]);
            buf.extend_from_slice(sn.as_bytes());
            buf.extend_from_slice(cols(line, 11, 21).as_bytes());
            buf.extend(std::iter::repeat_n(b' ', 10 - cols(line, 11, 21).len()));
            buf.push(chain);
            let mid = cols(line, 22, 30);
            buf.extend_from_slice(mid.as_bytes());
            buf.extend(std::iter::repeat_n(b' ', 8 - mid.len()));
            let read = placed.source(k, j);
            for (i, v) in p.into_iter().enumerate() {
                let old = cols(line, 30 + 8 * i, 38 + 8 * i);
                let text = if v == read[i] && old.len() == 8 {
                    old.to_owned()
                } else {
                    structure::fixed(v, 8, 3).ok_or_else(|| {
                        Error::input(format!(
                            "coordinate {v:.3} of copy {} does not fit the 8 PDB columns; write mmCIF",
                            k + 1
                        ))
                    })?
                };
                buf.extend_from_slice(text.as_bytes());
            }
            buf.extend_from_slice(cols(line, 54, line.len()).as_bytes());
            buf.push(b'\n');
            if let Some(an) = atom.anisou {
                write_anisou(buf, an, &sn, chain, m)?;
            }
            serial += 1;
            last = line;
        }
        // TER: serial, residue name, chain, residue number of the last atom.
        let sn = hy36(serial).unwrap_or_else(|| "*****".into());
        buf.extend_from_slice(b"TER   ");
        buf.extend_from_slice(sn.as_bytes());
        buf.extend_from_slice(b"      ");
        let res = cols(last, 17, 20);
        buf.extend_from_slice(res.as_bytes());
        buf.extend(std::iter::repeat_n(b' ', 3 - res.len()));
        buf.push(b' ');
        buf.push(chain);
        buf.extend_from_slice(cols(last, 22, 27).as_bytes());
        buf.push(b'\n');
        Ok(())
    })?;
    write_conect(src, placed, &serials, out)?;
    out.write_all(b"END\n")?;
    Ok(())
}

/// The CONECT records of every operator: a record is written for the
/// copies of one operator when they hold its first atom, with the bonded
/// atoms they hold (new serials, atom `j` of copy `k` being
/// `serials[k] + j`).
fn write_conect(
    src: &Source<'_>,
    placed: &Placed<'_>,
    serials: &[usize],
    out: &mut dyn Write,
) -> Result<()> {
    if src.conect.is_empty() {
        return Ok(());
    }
    // Per source atom: its chain and place within it.
    let mut at = vec![(u32::MAX, 0usize); src.atoms.len()];
    for (c, m) in placed.members.iter().enumerate() {
        for (j, &a) in m.iter().enumerate() {
            #[allow(clippy::cast_possible_truncation)]
            let c = c as u32;
            at[a as usize] = (c, j);
        }
    }
    let mut buf = Vec::new();
    for group in placed.by_operator() {
        let copy_of: std::collections::HashMap<u32, usize> =
            group.iter().map(|&k| (placed.copies[k].chain, k)).collect();
        let new_serial = |a: u32| {
            let (c, j) = at[a as usize];
            copy_of.get(&c).map(|&k| serials[k] + j)
        };
        for (centre, bonded) in &src.conect {
            let Some(s0) = new_serial(*centre) else {
                continue;
            };
            let bonded: Vec<usize> = bonded.iter().filter_map(|&b| new_serial(b)).collect();
            for group in bonded.chunks(4) {
                buf.extend_from_slice(b"CONECT");
                for s in std::iter::once(s0).chain(group.iter().copied()) {
                    let sn =
                        hy36(s).ok_or_else(|| Error::input("CONECT serial beyond hybrid-36"))?;
                    buf.extend_from_slice(sn.as_bytes());
                }
                buf.push(b'\n');
            }
        }
    }
    out.write_all(&buf)?;
    Ok(())
}

/// An ANISOU record with a new serial and chain and `U' = M U Mᵀ`.
fn write_anisou(
    buf: &mut Vec<u8>,
    line: &str,
    sn: &str,
    chain: u8,
    m: &Matrix3<f64>,
) -> Result<()> {
    let mut u = [0.0; 6];
    for (i, ui) in u.iter_mut().enumerate() {
        let a = 28 + 7 * i;
        *ui = cols(line, a, a + 7)
            .trim()
            .parse::<f64>()
            .map_err(|_| Error::input(format!("ANISOU of atom {}: bad value", sn.trim())))?;
    }
    let r = crate::structure::rotate_tensor(m, u);
    buf.extend_from_slice(b"ANISOU");
    buf.extend_from_slice(sn.as_bytes());
    buf.extend_from_slice(cols(line, 11, 21).as_bytes());
    buf.push(chain);
    buf.extend_from_slice(cols(line, 22, 28).as_bytes());
    for v in r {
        let s = format!("{:7}", v.round() as i64);
        if s.len() > 7 {
            return Err(Error::input(
                "a rotated ANISOU value does not fit 7 columns",
            ));
        }
        buf.extend_from_slice(s.as_bytes());
    }
    buf.extend_from_slice(cols(line, 70, line.len()).as_bytes());
    buf.push(b'\n');
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::hy36;

    #[test]
    fn hybrid36_serials() {
        assert_eq!(hy36(99_999).unwrap(), "99999");
        assert_eq!(hy36(100_000).unwrap(), "A0000");
        assert_eq!(hy36(100_001).unwrap(), "A0001");
        assert_eq!(hy36(100_000 + 26 * 36usize.pow(4) - 1).unwrap(), "ZZZZZ");
        assert_eq!(hy36(100_000 + 26 * 36usize.pow(4)).unwrap(), "a0000");
        assert!(hy36(100_000 + 52 * 36usize.pow(4)).is_none());
    }
}
