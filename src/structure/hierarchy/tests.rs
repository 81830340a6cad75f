//! The hierarchy and the occupancy and B fields against gemmi's reading
//! of the same files (gemmi's chain parts not merged: a chain is a run).

use super::Structure;
use crate::structure::atoms::Atom;
use crate::structure::Input;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Per model `model N chains residues atoms`, then per atom
/// `serial occupancy B`, as gemmi reads the file.
const GEMMI: &str = r#"
import sys, gemmi
st = gemmi.read_structure(sys.argv[1], merge_chain_parts=False)
for m in st:
    chains = list(m)
    res = [r for ch in chains for r in ch]
    atoms = [a for r in res for a in r]
    print("model", m.num, len(chains), len(res), len(atoms))
for m in st:
    for ch in m:
        for r in ch:
            for a in r:
                print(a.serial, f"{a.occ:.2f}", f"{a.b_iso:.2f}")
"#;

fn gemmi(path: &Path) -> Option<String> {
    let out = std::process::Command::new("python3")
        .args(["-c", GEMMI])
        .arg(path)
        .output()
        .ok()?;
    if !out.status.success() && std::env::var_os("CI").is_none() {
        return None; // gemmi is not installed (required under CI)
    }
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    Some(String::from_utf8(out.stdout).unwrap())
}

/// The same lines from our reading.
fn ours(atoms: &[Atom]) -> String {
    let mut s = String::new();
    for m in Structure::new(atoms).models() {
        let chains = m.chains().count();
        let residues: usize = m.chains().map(|c| c.residues().count()).sum();
        let n: usize = m
            .chains()
            .flat_map(|c| c.residues())
            .map(|r| r.atoms().len())
            .sum();
        writeln!(s, "model {} {chains} {residues} {n}", m.number()).unwrap();
    }
    for a in atoms {
        let (o, b) = (a.occupancy.unwrap(), a.b_iso.unwrap());
        writeln!(s, "{} {o:.2} {b:.2}", a.serial).unwrap();
    }
    s
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn check(path: &Path) {
    let input = Input::load(path, None).unwrap();
    let parsed = input.parse().unwrap();
    let atoms = parsed.atoms();
    assert!(!atoms.is_empty());
    if let Some(reference) = gemmi(path) {
        assert_eq!(ours(atoms), reference, "{}", path.display());
    }
}

#[test]
fn counts_occupancy_and_b_equal_gemmi() {
    for name in ["1orc.pdb", "5i55.cif", "1pfe.cif.gz"] {
        check(&data(name));
    }
}

/// A multi-model file: 1ORC's atoms as three models, model 2 without its
/// waters and ligands.
#[test]
fn models_equal_gemmi() {
    let text = std::fs::read_to_string(data("1orc.pdb")).unwrap();
    let atoms: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("ATOM") || l.starts_with("HETATM"))
        .collect();
    let mut nmr = String::new();
    for m in 1..=3 {
        writeln!(nmr, "MODEL     {m:>4}").unwrap();
        for l in &atoms {
            if m != 2 || l.starts_with("ATOM") {
                writeln!(nmr, "{l}").unwrap();
            }
        }
        nmr.push_str("ENDMDL\n");
    }
    nmr.push_str("END\n");
    let dir = std::env::temp_dir().join(format!("rot-hierarchy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("nmr.pdb");
    std::fs::write(&path, nmr).unwrap();
    let parsed = Input::load(&path, None).unwrap().parse().unwrap();
    assert_eq!(Structure::new(parsed.atoms()).models().count(), 3);
    check(&path);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn levels_are_runs_of_consecutive_atoms() {
    let text = "\
ATOM      1  N   ALA A   1       0.000   0.000   0.000  1.00 10.00           N
ATOM      2  CA  ALA A   1       1.000   0.000   0.000  0.50 11.00           C
ATOM      3  N   GLY A   1A      2.000   0.000   0.000  1.00 12.00           N
ATOM      4  N   GLY B   1       3.000   0.000   0.000  1.00 13.00           N
HETATM    5  O   HOH A   2       4.000   0.000   0.000                       O
";
    let p = crate::structure::pdb::parse(text).unwrap();
    let atoms = crate::structure::Parsed::atoms(&p);
    let models: Vec<_> = Structure::new(atoms).models().collect();
    assert_eq!(models.len(), 1);
    let chains: Vec<_> = models[0].chains().map(|c| c.id()).collect();
    assert_eq!(chains, ["A", "B", "A"]);
    let first = models[0].chains().next().unwrap();
    let res: Vec<_> = first
        .residues()
        .map(|r| (r.name(), r.number(), r.icode(), r.atoms().len()))
        .collect();
    assert_eq!(res, [("ALA", "1", "", 2), ("GLY", "1", "A", 1)]);
    assert_eq!(atoms[1].occupancy, Some(0.5));
    assert_eq!(atoms[3].b_iso, Some(13.0));
    assert_eq!((atoms[4].occupancy, atoms[4].b_iso), (None, None));
    assert_eq!(
        (atoms[4].record.as_str(), atoms[4].serial.as_str()),
        ("HETATM", "5")
    );
}
