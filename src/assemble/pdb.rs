//! PDB for `rot assemble`: atoms of the first model, the crystal the one
//! PDB reader interpreted (CRYST1, REMARK 350 BIOMT, REMARK 290 SMTRY:
//! [`crate::structure::crystal`]), CONECT; the writer copies each ATOM/HETATM (and ANISOU) record
//! with a new serial, chain and coordinates, each CONECT record once per
//! operator whose copies hold its atoms, with the new serials, and each
//! LINK and SSBOND record once per rigid unit that holds both its chains,
//! with their new chain IDs (as the mmCIF writer carries `_struct_conn`).

use super::{write_copies, Model, Names, Placed};
use crate::error::{Error, Result};
use crate::structure::atoms::Conect;
use crate::structure::hierarchy::Structure;
use crate::structure::{self, Parsed};
use rotcore::Matrix3;
use std::io::Write;

/// One atom record and its ANISOU record.
pub struct AtomLine<'a> {
    /// The ATOM/HETATM line.
    pub line: &'a str,
    /// Its ANISOU line, if any, and the model's U of the atom (Å²).
    pub anisou: Option<(&'a str, [f64; 6])>,
}

/// What the writer needs from the input.
pub struct Source<'a> {
    /// Records before the first atom (titles, remarks, CRYST1, SCALEn).
    pub header: Vec<&'a str>,
    /// The atoms of the first model.
    pub atoms: Vec<AtomLine<'a>>,
    /// CONECT records: the atom (index into `atoms`) and those bonded to
    /// it, as the model resolved them ([`structure::atoms::Conect`]; an
    /// atom not of the first model drops that bond).
    pub conect: Vec<(u32, Vec<u32>)>,
}

fn cols(line: &str, a: usize, b: usize) -> &str {
    line.get(a..b.min(line.len())).unwrap_or("")
}

/// Reads the file with the one PDB reader ([`crate::structure::pdb`]):
/// the atoms of the first model, then what its other records say.
///
/// # Errors
/// `line N: …` for a bad record.
pub fn read(text: &str) -> std::result::Result<(Model, Source<'_>), String> {
    let pdb = crate::structure::pdb::parse(text)?;
    let mut models = Structure::new(pdb.atoms()).models();
    let first = models.next().ok_or("no ATOM or HETATM records")?;
    let rec = &pdb.records;
    let line = |(a, b): (usize, usize)| &text[a..b];
    let mut notes = Vec::new();
    if models.next().is_some() {
        notes.push("only the first MODEL is assembled".to_owned());
    }
    let (mut atoms, mut coords, mut chain) = (Vec::new(), Vec::new(), Vec::new());
    let mut chain_names = Names::default();
    for ch in first.chains() {
        let c = chain_names.get(ch.id());
        for id in ch.atoms() {
            let (i, l) = (id.index, line(rec.atom_lines[id.index]));
            coords.push(pdb.positions()[i]);
            chain.push(c);
            let anisou = rec.anisou_lines[i].map(line).zip(id.aniso);
            atoms.push(AtomLine { line: l, anisou });
        }
    }
    let crystal = pdb.crystal.clone()?;
    let model = Model {
        coords,
        auth: chain.clone(),
        chain,
        chains: chain_names.into_vec(),
        crystal,
        notes,
    };
    let header_lines = text[..rec.header_end.unwrap_or(text.len())]
        .lines()
        .collect();
    let conect = first_model_conect(pdb.conect(), first.atoms().len());
    Ok((
        model,
        Source {
            header: header_lines,
            atoms,
            conect,
        },
    ))
}

/// The CONECT records among the first `n` atoms (the first model's, the
/// file's first atoms): bonds to other atoms left out, and records left
/// with none.
fn first_model_conect(conect: &[Conect], n: usize) -> Vec<(u32, Vec<u32>)> {
    #[allow(clippy::cast_possible_truncation)]
    let index = |a: usize| (a < n).then_some(a as u32);
    conect
        .iter()
        .filter_map(|c| {
            let bonded: Vec<u32> = c.bonded.iter().filter_map(|&b| index(b)).collect();
            Some((index(c.atom)?, bonded)).filter(|(_, b)| !b.is_empty())
        })
        .collect()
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
    let mut links_written = false;
    for l in &src.header {
        if connection_chains(l).is_some() {
            // Every LINK/SSBOND record, carried to each copy, where the
            // first of them stood.
            if !links_written {
                write_connections(src, placed, out)?;
                links_written = true;
            }
            continue;
        }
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
            let (p, read) = (placed.position(k, j), placed.source(k, j));
            atom_record(buf, line, &sn, chain, p, read).map_err(|v| {
                Error::input(format!(
                    "coordinate {v:.3} of copy {} does not fit the 8 PDB columns; write mmCIF",
                    k + 1
                ))
            })?;
            if let Some((an, u)) = atom.anisou {
                write_anisou(buf, an, u, &sn, chain, m)?;
            }
            serial += 1;
            last = line;
        }
        ter_record(buf, serial, chain, last);
        Ok(())
    })?;
    write_conect(src, placed, &serials, out)?;
    out.write_all(b"END\n")?;
    Ok(())
}

/// One ATOM/HETATM record: `line` with serial `sn`, `chain` and position
/// `p` (`read`: as read; an unchanged coordinate keeps its columns).
///
/// # Errors
/// The coordinate that does not fit its 8 columns.
fn atom_record(
    buf: &mut Vec<u8>,
    line: &str,
    sn: &str,
    chain: u8,
    p: [f64; 3],
    read: [f64; 3],
) -> std::result::Result<(), f64> {
    buf.extend_from_slice(&line.as_bytes()[..6]);
    buf.extend_from_slice(sn.as_bytes());
    buf.extend_from_slice(cols(line, 11, 21).as_bytes());
    buf.extend(std::iter::repeat_n(b' ', 10 - cols(line, 11, 21).len()));
    buf.push(chain);
    let mid = cols(line, 22, 30);
    buf.extend_from_slice(mid.as_bytes());
    buf.extend(std::iter::repeat_n(b' ', 8 - mid.len()));
    for (i, v) in p.into_iter().enumerate() {
        let old = cols(line, 30 + 8 * i, 38 + 8 * i);
        if v == read[i] && old.len() == 8 {
            buf.extend_from_slice(old.as_bytes());
        } else {
            buf.extend_from_slice(structure::fixed(v, 8, 3).ok_or(v)?.as_bytes());
        }
    }
    buf.extend_from_slice(cols(line, 54, line.len()).as_bytes());
    buf.push(b'\n');
    Ok(())
}

/// TER after a copy: its serial, and the residue name, chain and residue
/// number of the copy's last atom record `last`.
fn ter_record(buf: &mut Vec<u8>, serial: usize, chain: u8, last: &str) {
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
}

/// The columns of the two chain IDs of a LINK or SSBOND record (0-based),
/// or `None` for any other record.
fn connection_chains(line: &str) -> Option<[usize; 2]> {
    if line.starts_with("LINK  ") {
        Some([21, 51])
    } else if line.starts_with("SSBOND") {
        Some([15, 29])
    } else {
        None
    }
}

/// The LINK and SSBOND records carried to the copies, as the mmCIF writer
/// carries `_struct_conn`: a record between two atoms of the asymmetric
/// unit (no symmetry operator, or the same one on both partners) once for
/// each rigid unit ([`Placed::by_operator`]) that holds copies of both its
/// chains — (the record, the two copies) in SSBOND-then-LINK order, the
/// format's. A record to a symmetry mate is left out (its partner is
/// another copy), and a note counts them. The one rule of both writers.
pub(super) fn carried_connections<'s>(
    src: &Source<'s>,
    placed: &Placed<'_>,
) -> Vec<(&'s str, [usize; 2])> {
    let original = |k: usize| {
        let first = placed.atoms(k).first().map(|&a| src.atoms[a as usize].line);
        first
            .and_then(|l| l.as_bytes().get(21).copied())
            .unwrap_or(b' ')
    };
    let sym = |l: &str, a: usize| l.get(a..a + 6).map_or("", str::trim).to_owned();
    let groups = placed.by_operator();
    let mut carried = Vec::new();
    for (kind, group) in ["SSBOND", "LINK  "]
        .into_iter()
        .flat_map(|kind| groups.iter().map(move |g| (kind, g)))
    {
        let copy_of = |c: u8| group.iter().copied().find(|&k| original(k) == c);
        for &l in src.header.iter().filter(|l| l.starts_with(kind)) {
            let Some(cols) = connection_chains(l) else {
                continue;
            };
            if sym(l, 59) != sym(l, 66) {
                continue; // to a symmetry mate
            }
            let copies = cols.map(|c| l.as_bytes().get(c).copied().and_then(copy_of));
            if let [Some(k1), Some(k2)] = copies {
                carried.push((l, [k1, k2]));
            }
        }
    }
    let to_mates = src
        .header
        .iter()
        .filter(|l| connection_chains(l).is_some() && sym(l, 59) != sym(l, 66))
        .count();
    if to_mates > 0 {
        eprintln!(
            "note: {to_mates} LINK/SSBOND record{} to a symmetry mate left out (its partner is \
             another copy)",
            if to_mates == 1 { "" } else { "s" }
        );
    }
    carried
}

/// [`carried_connections`] as PDB records: the copies' chain IDs in the
/// chain columns, SSBOND serials renumbered. They were copied once,
/// naming only the first copies.
fn write_connections(src: &Source<'_>, placed: &Placed<'_>, out: &mut dyn Write) -> Result<()> {
    let mut ssbond = 0;
    let mut buf = Vec::new();
    for (l, copies) in carried_connections(src, placed) {
        let Some(cols) = connection_chains(l) else {
            continue;
        };
        let mut line = l.as_bytes().to_vec();
        for (c, k) in cols.into_iter().zip(copies) {
            line[c] = placed.copies[k]
                .auth
                .as_bytes()
                .first()
                .copied()
                .unwrap_or(b' ');
        }
        if l.starts_with("SSBOND") && line.len() >= 10 {
            ssbond += 1;
            line[7..10].copy_from_slice(format!("{:>3}", ssbond % 1000).as_bytes());
        }
        buf.extend_from_slice(&line);
        buf.push(b'\n');
    }
    out.write_all(&buf)?;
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

/// An ANISOU record with a new serial and chain and `U' = M U Mᵀ` (U in
/// Å² from the model; written × 10⁴ as integers).
fn write_anisou(
    buf: &mut Vec<u8>,
    line: &str,
    u: [f64; 6],
    sn: &str,
    chain: u8,
    m: &Matrix3<f64>,
) -> Result<()> {
    // The record's integers exactly as written (the model holds them × 10⁻⁴).
    let u = u.map(|x| (x * 1e4).round());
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
