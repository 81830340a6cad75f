//! The hierarchy, the occupancy, B and ANISOU fields and the CONECT bonds
//! against gemmi's reading of the same files (gemmi's chain parts not
//! merged: a chain is a run).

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
    run_gemmi(GEMMI, path)
}

/// The output of gemmi's `script` on `path` (`None` when gemmi is not
/// installed, outside CI).
fn run_gemmi(script: &str, path: &Path) -> Option<String> {
    let out = std::process::Command::new("python3")
        .args(["-c", script])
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

/// Per atom `serial auth_asym_id label_asym_id U11 U22 U33 U12 U13 U23`
/// (the chain's name, the residue's subchain — in mmCIF files; a PDB
/// file's label chain is its chain, where gemmi makes up subchain names —
/// and U in Å², as gemmi keeps it:
/// f32, zeros for an atom without a tensor), then per CONECT'd atom
/// `conect serial: bonded serials`.
const GEMMI_ATOMS: &str = r#"
import sys, gemmi
st = gemmi.read_structure(sys.argv[1], merge_chain_parts=False)
cif = ".cif" in sys.argv[1]
for m in st:
    for ch in m:
        for r in ch:
            for a in r:
                u = a.aniso
                print(a.serial, ch.name, r.subchain if cif else ch.name,
                      *(f"{x:.9f}" for x in (u.u11, u.u22, u.u33, u.u12, u.u13, u.u23)))
for k, v in sorted(st.conect_map.items()):
    print(f"conect {k}:", *v)
"#;

/// The same lines from our model.
fn ours_atoms(atoms: &[Atom], conect: &[crate::structure::atoms::Conect]) -> String {
    let mut s = String::new();
    for a in atoms {
        write!(s, "{} {} {}", a.serial, a.chain, a.label_chain).unwrap();
        for x in a.aniso.unwrap_or([0.0; 6]) {
            write!(s, " {x:.9}").unwrap();
        }
        s.push('\n');
    }
    let mut bonds: std::collections::BTreeMap<i64, Vec<&str>> = Default::default();
    for c in conect {
        let entry = bonds
            .entry(atoms[c.atom].serial.parse().unwrap())
            .or_default();
        entry.extend(c.bonded.iter().map(|&b| atoms[b].serial.as_str()));
    }
    for (k, v) in bonds {
        writeln!(s, "conect {k}: {}", v.join(" ")).unwrap();
    }
    s
}

/// The two readings agree: the same words, numbers within 1e-7 Å² (gemmi
/// computes U in f32; the files' steps are 1e-4 and 1e-5).
fn assert_same(ours: &str, theirs: &str, name: &str) {
    let (a, b): (Vec<_>, Vec<_>) = (ours.lines().collect(), theirs.lines().collect());
    assert_eq!(a.len(), b.len(), "{name}");
    for (x, y) in a.iter().zip(&b) {
        let (wx, wy): (Vec<_>, Vec<_>) = (x.split(' ').collect(), y.split(' ').collect());
        let same = wx.len() == wy.len()
            && wx.iter().zip(&wy).all(|(p, q)| {
                p == q
                    || (p.contains('.')
                        && (p.parse::<f64>().unwrap() - q.parse::<f64>().unwrap()).abs() < 1e-7)
            });
        assert!(same, "{name}: ours {x:?}, gemmi {y:?}");
    }
}

/// Each atom's ANISOU U, author and label chains (`rot assemble`
/// renames the label chains of the model) and the CONECT bonds equal
/// gemmi's: 5E5Z (PDB, ANISOU records), 1PFE (mmCIF,
/// `_atom_site_anisotrop`, label chains other than the author's), 5I55
/// (mmCIF), 4OZ7 (PDB, CONECT records of its ligands).
#[test]
fn aniso_chains_and_conect_equal_gemmi() {
    for (name, tensors, records) in [
        ("5e5z.pdb", 47, 0),
        ("1pfe.cif.gz", 342, 0),
        ("5i55.cif", 0, 0),
        ("4oz7.pdb", 0, 68),
    ] {
        let path = data(name);
        let parsed = Input::load(&path, None).unwrap().parse().unwrap();
        let (atoms, conect) = (parsed.atoms(), parsed.conect());
        let with_u = atoms.iter().filter(|a| a.aniso.is_some()).count();
        assert_eq!((with_u, conect.len()), (tensors, records), "{name}");
        if name.ends_with(".cif") || name.ends_with(".cif.gz") {
            assert!(atoms.iter().any(|a| a.chain != a.label_chain), "{name}");
        }
        if let Some(reference) = run_gemmi(GEMMI_ATOMS, &path) {
            assert_same(&ours_atoms(atoms, conect), &reference, name);
        }
    }
}

/// A PDB ANISOU record is the atom's only when it follows it and names
/// it (columns 7–27); a CONECT serial naming no atom drops that bond.
#[test]
fn aniso_follows_its_atom_and_conect_names_atoms() {
    let text = "\
ATOM      1  N   ALA A   1       0.000   0.000   0.000  1.00 10.00           N
ANISOU    1  N   ALA A   1      100    200    300     -1      2     -3       N
ATOM      2  CA  ALA A   1       1.000   0.000   0.000  1.00 10.00           C
ANISOU    1  N   ALA A   1      100    200    300     -1      2     -3       N
CONECT    1    2    9
CONECT    9    1
CONECT    2    9
";
    let p = crate::structure::pdb::parse(text).unwrap();
    let atoms = crate::structure::Parsed::atoms(&p);
    let u = atoms[0].aniso.unwrap();
    let want = [0.01, 0.02, 0.03, -0.0001, 0.0002, -0.0003];
    assert!(
        u.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-15),
        "{u:?}"
    );
    assert_eq!(atoms[1].aniso, None);
    let conect = crate::structure::Parsed::conect(&p);
    assert_eq!(conect.len(), 1);
    assert_eq!(
        (conect[0].atom, conect[0].bonded.clone(), conect[0].line),
        (0, vec![1], 5)
    );
}
