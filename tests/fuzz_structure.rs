//! A mutation fuzzer for the structure readers (PDB, mmCIF, XYZ) and the
//! `convert` line parser, run in-process on the tool's own modules.
//!
//! Seeds are small valid files; each case applies a few random mutations
//! (byte flips, inserted tokens from a dictionary, deleted or repeated
//! ranges, cut lines). The property, for every case:
//!
//! * never a panic;
//! * a reader either fails with a message, or finds atoms whose rotated
//!   file keeps every line ending, parses again to the same number of
//!   atoms, and holds each rotated coordinate to within half a unit of the
//!   written last decimal (5e-4 Å: at least 3 decimals are written);
//! * a `convert` line either fails with a message, or gives a finite unit
//!   quaternion that every output form writes without NaN or infinity.
//!
//! `ROT_FUZZ_CASES` sets the number of cases (default 20,000, a few
//! seconds); `ROT_FUZZ_SEED` the seed. A failing case is printed escaped.

#![allow(dead_code, unused_imports, clippy::all, missing_docs)]

#[path = "../src/device.rs"]
mod device;
#[path = "../src/error.rs"]
mod error;
#[path = "../src/forms.rs"]
mod forms;
#[path = "../src/output.rs"]
mod output;
#[path = "../src/report/mod.rs"]
mod report;
#[path = "../src/structure/mod.rs"]
mod structure;

use rotcore::{Quaternion, RigidTransform, Vec3};
use structure::{apply_edits, cif, gro, pdb, xyz, Format, Parsed};

use testkit::SplitMix64 as Rng;

const PDB: &str = "\
HEADER    FUZZ SEED                               14-DEC-26   XXXX              
CRYST1   50.000   60.000   70.000  90.00  90.00  90.00 P 1           1          
SCALE1      0.020000  0.000000  0.000000        0.00000                         
SCALE2      0.000000  0.016667  0.000000        0.00000                         
SCALE3      0.000000  0.000000  0.014286        0.00000                         
ATOM      1  N   ALA A   1      11.104   6.134  -6.504  1.00  0.00           N  
ANISOU    1  N   ALA A   1     2406   1892   1614    198    519   -328       N  
ATOM 100000  CA  ALA A   1      11.639   6.071  -5.147  0.50  0.00           C  
HETATM    6  O   HOH A 101      -1.234  22.222 -13.131  1.00 20.00           O  
END
";

const CIF: &str = "data_FUZZ
_atom_sites.fract_transf_matrix[1][1] 0.020000
_atom_sites.fract_transf_matrix[1][2] 0.000000
_atom_sites.fract_transf_matrix[1][3] 0.000000
_atom_sites.fract_transf_matrix[2][1] 0.000000
_atom_sites.fract_transf_matrix[2][2] 0.016667
_atom_sites.fract_transf_matrix[2][3] 0.000000
_atom_sites.fract_transf_matrix[3][1] 0.000000
_atom_sites.fract_transf_matrix[3][2] 0.000000
_atom_sites.fract_transf_matrix[3][3] 0.014286
_atom_sites.fract_transf_vector[1] 0.00000
_atom_sites.fract_transf_vector[2] 0.00000
_atom_sites.fract_transf_vector[3] 0.00000
loop_
_atom_site.group_PDB
_atom_site.id
_atom_site.label_atom_id
_atom_site.Cartn_x
_atom_site.Cartn_y
_atom_site.Cartn_z
ATOM   1 N   11.104  6.134   -6.504
ATOM   2 \"O5'\" 2E0 -7.5  3.250(4)
HETATM 3 O   -1.234\t22.222  -13.131
#
loop_
_atom_site_anisotrop.id
_atom_site_anisotrop.U[1][1]
_atom_site_anisotrop.U[2][2]
_atom_site_anisotrop.U[3][3]
_atom_site_anisotrop.U[1][2]
_atom_site_anisotrop.U[1][3]
_atom_site_anisotrop.U[2][3]
1 0.2406 0.1892 0.1614 0.0198 0.0519 -0.0328
_struct.title
;
a text field 1.000 2.000
;
";

const XYZ: &str =
    "3\ncomment 1 2 3\nC 0.1173 0 5\r\nO -1.5 2.25 3.125\nH 1e1 2 3\n\n1\nsecond frame\nN 1 2 3\n";

const DICT: &[&str] = &[
    " ",
    "  ",
    "\n",
    "\r\n",
    "\t",
    "-",
    ".",
    "0",
    "9",
    "e",
    "E",
    "+",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "1e-320",
    "(3)",
    "'",
    "\"",
    ";",
    "#",
    "_",
    "?",
    "ATOM  ",
    "HETATM",
    "ATOM",
    "ANISOU",
    "SCALE1",
    "ORIGX2",
    "MTRIX1",
    "loop_",
    "data_X",
    "_atom_site.Cartn_x",
    "_atom_site.Cartn_z",
    "_atom_site_anisotrop.U[1][2]",
    "_atom_sites.fract_transf_matrix[1][1]",
    "\u{feff}",
    "é",
    "99999999",
    "-999.999",
    "\u{0}",
];

fn mutate(rng: &mut Rng, seed: &str) -> Vec<u8> {
    let mut b = seed.as_bytes().to_vec();
    for _ in 0..=rng.below(4) {
        let at = rng.below(b.len() + 1);
        match rng.below(7) {
            0 if !b.is_empty() => {
                let i = at.min(b.len() - 1);
                b[i] ^= 1 << rng.below(8);
            }
            1 | 2 => {
                let t = DICT[rng.below(DICT.len())].as_bytes();
                b.splice(at..at, t.iter().copied());
            }
            3 => {
                let end = (at + rng.below(12)).min(b.len());
                b.drain(at..end);
            }
            4 => {
                let end = (at + rng.below(40)).min(b.len());
                let copy = b[at..end].to_vec();
                b.splice(at..at, copy);
            }
            5 => {
                // Cut a line short: drop the bytes before the next newline.
                if let Some(nl) = b[at..].iter().position(|c| *c == b'\n') {
                    let cut = rng.below(nl + 1);
                    b.drain(at + nl - cut..at + nl);
                }
            }
            _ if !b.is_empty() => {
                let i = at.min(b.len() - 1);
                b[i] = b"0123456789 .-\n"[rng.below(14)];
            }
            _ => {}
        }
    }
    b
}

fn parse(format: Format, text: &str) -> Result<Box<dyn Parsed>, String> {
    Ok(match format {
        Format::Pdb => Box::new(pdb::parse(text)?),
        Format::Cif => Box::new(cif::parse(text)?),
        Format::Xyz => Box::new(xyz::parse(text)?),
        Format::Gro => Box::new(gro::parse(text)?),
    })
}

fn transform() -> RigidTransform<f64> {
    let q = Quaternion::try_from_unnormalized(0.3, -0.5, 0.7, 0.4).unwrap();
    RigidTransform::new(q, Vec3::new(1.5, -2.0, 0.25))
}

/// The property for one structure text; `Err` describes a violation.
fn check_structure(cpu: &rotgpu::Rotator, format: Format, text: &str) -> Result<(), String> {
    let parsed = match parse(format, text) {
        Ok(p) => p,
        Err(msg) if msg.is_empty() => return Err("an empty error message".into()),
        Err(_) => return Ok(()),
    };
    let pos = parsed.positions();
    if pos.is_empty() {
        return Ok(()); // refused by the tool as "no atoms"
    }
    if pos.iter().flatten().any(|x| !x.is_finite()) {
        return Err("a non-finite coordinate was accepted".into());
    }
    let t = transform();
    let mut new = vec![[0.0f64; 3]; pos.len()];
    cpu.transform_f64(pos, &t, &mut new)
        .map_err(|e| e.to_string())?;
    if new.iter().flatten().any(|x| !x.is_finite()) {
        return Ok(()); // refused by the tool: "not finite"
    }
    let edits = match parsed.edits(&new, &t.rotation.to_matrix(), t.translation) {
        Ok(e) => e,
        Err(msg) if msg.is_empty() => return Err("an empty error message".into()),
        Err(_) => return Ok(()),
    };
    if edits.iter().any(|e| e.text.contains(['\n', '\r'])) {
        return Err("an edit writes a line ending".into());
    }
    let out = apply_edits(text, edits).map_err(|e| format!("apply_edits: {e}"))?;
    for c in ['\n', '\r'] {
        if out.matches(c).count() != text.matches(c).count() {
            return Err(format!("line endings ({c:?}) changed"));
        }
    }
    let again = parse(format, &out).map_err(|e| format!("the output does not parse again: {e}"))?;
    let back = again.positions();
    if back.len() != new.len() {
        return Err(format!(
            "{} atoms in, {} after rewriting",
            new.len(),
            back.len()
        ));
    }
    for (i, (a, b)) in new.iter().zip(back).enumerate() {
        for k in 0..3 {
            let tol = 5e-4 * (1.0 + 1e-9) + 4.0 * f64::EPSILON * a[k].abs();
            if (a[k] - b[k]).abs() > tol {
                return Err(format!("atom {i}: wrote {} for {}", b[k], a[k]));
            }
        }
    }
    Ok(())
}

const FORMS: &[&str] = &[
    "matrix",
    "quat",
    "axis-angle",
    "rotvec",
    "gibbs",
    "mrp",
    "euler:ZYX",
    "euler:xyz",
    "euler:ZXZ",
    "diffractometer",
    "pqr",
];

/// The property for one `convert` line.
fn check_line(line: &str) -> Result<(), String> {
    let toks: Vec<&str> = forms::tokens(line).collect();
    for from in FORMS {
        let from: forms::Form = from.parse().unwrap();
        for degrees in [false, true] {
            for orthonormalize in [false, true] {
                let opt = forms::Options {
                    degrees,
                    orthonormalize,
                };
                let q = match forms::parse(from, &toks, opt) {
                    Ok(q) => q,
                    Err(msg) if msg.is_empty() => return Err("an empty error message".into()),
                    Err(_) => continue,
                };
                let a = q.to_array();
                let n: f64 = a.iter().map(|x| x * x).sum();
                if !a.iter().all(|x| x.is_finite()) || (n - 1.0).abs() > 1e-9 {
                    return Err(format!("{from}: {a:?} is not a finite unit quaternion"));
                }
                for to in FORMS {
                    let to: forms::Form = to.parse().unwrap();
                    let mut notes = forms::Notes::default();
                    if let Ok(s) = forms::format(to, &q, opt, &mut notes) {
                        let l = s.to_ascii_lowercase();
                        if l.contains("nan") || l.contains("inf") {
                            return Err(format!("{from} -> {to}: {s}"));
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

const LINES: &[&str] = &[
    "0 0 0 1",
    "1 0 0 0",
    "0.5 0.5 0.5 0.5",
    "0 0 1 90",
    "1 1 1",
    "0 0 0 ++++",
    "1 0 0 0 1 0 0 0 1",
    "0 -1 0 1 0 0 0 0 1",
    "30 45 60",
    "1e200 0 0",
    "0.7071 -0.7071 0 0.7071 0.7071 0 0 0 1",
];

#[test]
fn fuzz_readers_and_the_line_parser() {
    let cases: usize = std::env::var("ROT_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000);
    let seed: u64 = std::env::var("ROT_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x5EED_F00D);
    let mut rng = Rng(seed | 1);
    let cpu = rotgpu::Rotator::new(rotgpu::DeviceChoice::Cpu).expect("the CPU path");
    let seeds = [(Format::Pdb, PDB), (Format::Cif, CIF), (Format::Xyz, XYZ)];
    let mut accepted = [0usize; 3];
    let trace = std::env::var_os("ROT_FUZZ_TRACE").is_some();
    for case in 0..cases {
        let (result, what) = if case % 4 == 3 {
            let base = LINES[rng.below(LINES.len())];
            let line = mutate(&mut rng, base);
            let line = String::from_utf8_lossy(&line).into_owned();
            (
                std::panic::catch_unwind(|| check_line(&line)),
                format!("line {line:?}"),
            )
        } else {
            let k = rng.below(3);
            let (format, seed_text) = seeds[k];
            let bytes = mutate(&mut rng, seed_text);
            let Ok(text) = String::from_utf8(bytes) else {
                continue; // the tool refuses non-UTF-8 before parsing
            };
            if trace {
                eprintln!("case {case}: {format:?} {text:?}");
            }
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                check_structure(&cpu, format, &text)
            }));
            if matches!(r, Ok(Ok(())))
                && parse(format, &text).is_ok_and(|p| !p.positions().is_empty())
            {
                accepted[k] += 1;
            }
            (r, format!("{format:?} {text:?}"))
        };
        match result {
            Ok(Ok(())) => {}
            Ok(Err(v)) => panic!("case {case} (seed {seed}): {v}\ninput: {what}"),
            Err(_) => panic!("case {case} (seed {seed}): panic\ninput: {what}"),
        }
    }
    eprintln!("{cases} cases, rewritten and checked: {accepted:?} (PDB, mmCIF, XYZ)");
    // The mutations must leave many files valid, or the check says little.
    if cases >= 1000 {
        assert!(accepted.iter().all(|a| *a * 20 > cases / 4), "{accepted:?}");
    }
}

/// Cases the fuzzer found, kept: each once looped, panicked or wrote a
/// line ending.
#[test]
fn found_cases_stay_fixed() {
    let cpu = rotgpu::Rotator::new(rotgpu::DeviceChoice::Cpu).expect("the CPU path");
    let form_feed = format!("{}\u{c}\n", CIF); // a form feed once made an empty token forever
    let multibyte = CIF.replace(
        "_atom_sites.fract_transf_matrix[1][2]",
        "_atoém_sites.fract_transf_matrix[1][2]",
    );
    let cr_pdb = PDB.replace("  -5.147", "  \r5.147");
    let cr_xyz = XYZ.replace("O -1.5", "O \r1.5");
    for (format, text) in [
        (Format::Cif, form_feed),
        (Format::Cif, multibyte),
        (Format::Pdb, cr_pdb),
        (Format::Xyz, cr_xyz),
    ] {
        check_structure(&cpu, format, &text)
            .unwrap_or_else(|e| panic!("{format:?}: {e}\n{text:?}"));
    }
    check_line("91e210 0 0").unwrap();
}
