//! The one structure reader and its selections: `ca` and `backbone` are
//! polymer atoms only (ATOM records, mmCIF `group_PDB`, else standard
//! residues), so waters and ligands whose atoms are named N, CA, C or O
//! never enter a fit. The reference is the construction: the files differ
//! only in their HETATM waters and ligand, so the polymer RMSD is 0.
//! In mmCIF the entities decide (`_entity.type`, `_entity_poly` and
//! `label_entity_id`): checked against gemmi's reading of a real entry.

mod common;

use common::{fresh_dir, have_gemmi, pdb_to_cif, protein_pdb, rot_in};
use std::path::Path;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

const RESIDUES: usize = 10;

/// The protein, and a copy whose waters and ligand (the last 6 atoms of
/// each model) are moved by several Å.
fn waters_moved() -> (String, String) {
    let still = protein_pdb(1, RESIDUES, |_, _| [0.0; 3]);
    let moved = protein_pdb(1, RESIDUES, |_, a| {
        if a >= RESIDUES * 5 {
            [4.0, -3.0, 2.5]
        } else {
            [0.0; 3]
        }
    });
    (still, moved)
}

fn json_number(json: &str, key: &str) -> f64 {
    let at = json.find(&format!("\"{key}\": ")).expect(key) + key.len() + 4;
    let end = json[at..].find([',', '}']).unwrap() + at;
    json[at..end].trim().parse().unwrap()
}

#[test]
fn backbone_and_ca_leave_out_waters_and_ligands() {
    let d = fresh_dir("model-sel");
    let (still, moved) = waters_moved();
    for (ext, conv) in [("pdb", false), ("cif", true)] {
        let (a, b) = (d.join(format!("a.{ext}")), d.join(format!("b.{ext}")));
        let text = |t: &str| if conv { pdb_to_cif(t) } else { t.to_owned() };
        std::fs::write(&a, text(&moved)).unwrap();
        std::fs::write(&b, text(&still)).unwrap();
        for (sel, per_residue) in [("backbone", 4), ("ca", 1)] {
            let args = ["superpose", s(&a), s(&b), "--select", sel, "--json"];
            let (code, out, err) = rot_in(&d, &args, b"");
            assert_eq!(code, 0, "{ext} {sel}: {err}");
            let json = String::from_utf8(out).unwrap();
            assert_eq!(
                json_number(&json, "atoms"),
                (RESIDUES * per_residue) as f64,
                "{json}"
            );
            assert!(json_number(&json, "rmsd") < 1e-6, "{ext} {sel}: {json}");
        }
        // `all` does count them.
        let (code, out, err) = rot_in(
            &d,
            &["superpose", s(&a), s(&b), "--select", "all", "--json"],
            b"",
        );
        assert_eq!(code, 0, "{err}");
        let json = String::from_utf8(out).unwrap();
        assert!(json_number(&json, "rmsd") > 0.1, "{json}");
    }
}

#[test]
fn rmsd_matrix_backbone_ignores_moving_waters() {
    let d = fresh_dir("model-matrix");
    let models = protein_pdb(3, RESIDUES, |m, a| {
        if a >= RESIDUES * 5 {
            [m as f64 * 2.0, 1.0, -(m as f64)]
        } else {
            [0.0; 3]
        }
    });
    let p = d.join("ens.pdb");
    std::fs::write(&p, &models).unwrap();
    let (code, out, err) = rot_in(
        &d,
        &["rmsd-matrix", s(&p), "--select", "backbone", "--json"],
        b"",
    );
    assert_eq!(code, 0, "{err}");
    let json = String::from_utf8(out).unwrap();
    assert_eq!(json_number(&json, "atoms"), (RESIDUES * 4) as f64, "{json}");
    let rows = &json[json.find("\"rmsd\"").unwrap()..];
    let worst = rows
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
        .filter_map(|t| t.parse::<f64>().ok())
        .fold(0.0f64, f64::max);
    assert!(worst < 1e-4, "{json}");
}

#[test]
fn without_a_record_type_standard_residues_are_the_polymer() {
    let d = fresh_dir("model-norecord");
    let (still, moved) = waters_moved();
    // mmCIF without _atom_site.group_PDB: the residue name decides.
    let strip = |t: &str| {
        let cif = pdb_to_cif(t);
        let mut out = String::new();
        for l in cif.lines() {
            if l == "_atom_site.group_PDB" {
                continue;
            }
            match l.split_once(' ') {
                Some((r, rest)) if r == "ATOM" || r == "HETATM" => out += rest,
                _ => out += l,
            }
            out.push('\n');
        }
        out
    };
    let (a, b) = (d.join("a.cif"), d.join("b.cif"));
    std::fs::write(&a, strip(&moved)).unwrap();
    std::fs::write(&b, strip(&still)).unwrap();
    let args = ["superpose", s(&a), s(&b), "--select", "backbone", "--json"];
    let (code, out, err) = rot_in(&d, &args, b"");
    assert_eq!(code, 0, "{err}");
    let json = String::from_utf8(out).unwrap();
    assert_eq!(json_number(&json, "atoms"), (RESIDUES * 4) as f64, "{json}");
    assert!(json_number(&json, "rmsd") < 1e-6, "{json}");
}

#[test]
fn an_unknown_element_symbol_falls_back_to_the_atom_name() {
    // gemmi writes `X` (and other writers `?` or `.`) as the type_symbol of
    // a PDB file without element columns; the Cα atoms are then known by
    // their name, as in a PDB file with blank element columns.
    let d = fresh_dir("model-unknown-element");
    let (still, _) = waters_moved();
    let mut files = Vec::new();
    for (k, unknown) in ["X", "?", "."].iter().enumerate() {
        let cif: String = pdb_to_cif(&still)
            .lines()
            .map(|l| {
                let mut f: Vec<&str> = l.split(' ').collect();
                if f.len() > 3 && (f[0] == "ATOM" || f[0] == "HETATM") {
                    f[2] = unknown;
                }
                f.join(" ") + "\n"
            })
            .collect();
        let p = d.join(format!("u{k}.cif"));
        std::fs::write(&p, cif).unwrap();
        files.push(p);
    }
    let pdb = d.join("still.pdb");
    std::fs::write(&pdb, &still).unwrap();
    for p in &files {
        let args = ["superpose", s(p), s(&pdb), "--select", "ca", "--json"];
        let (code, out, err) = rot_in(&d, &args, b"");
        assert_eq!(code, 0, "{}: {err}", p.display());
        let json = String::from_utf8(out).unwrap();
        assert_eq!(json_number(&json, "atoms"), RESIDUES as f64, "{json}");
        assert!(json_number(&json, "rmsd") < 1e-6, "{json}");
    }
}

/// gemmi's count of the `ca` and `backbone` atoms of `path`: atoms of
/// residues whose entity is a polymer, one per (chain, residue, insertion
/// code, name), the first alternate location kept.
const GEMMI_POLYMER: &str = r#"
import sys, gemmi
st = gemmi.read_structure(sys.argv[1])
st.setup_entities()
for sel in ("ca", "backbone"):
    keys = set()
    for ch in st[0]:
        for r in ch:
            if r.entity_type != gemmi.EntityType.Polymer:
                continue
            for a in r:
                el = a.element.name.upper()
                if sel == "ca":
                    ok = a.name == "CA" and el == "C"
                else:
                    ok = a.name in ("N", "CA", "C", "O") and not a.is_hydrogen() and el != "CA"
                if ok:
                    keys.add((ch.name, r.seqid.num, r.seqid.icode, a.name))
    print(sel, len(keys))
"#;

fn gemmi_polymer_counts(path: &Path) -> Vec<(String, usize)> {
    let out = std::process::Command::new("python3")
        .args(["-c", GEMMI_POLYMER, s(path)])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| {
            let (sel, n) = l.split_once(' ').unwrap();
            (sel.to_owned(), n.parse().unwrap())
        })
        .collect()
}

/// 1PFE: echinomycin (a polymer entity) is mostly HETATM residues (DSN,
/// N2C, NCY, MVA), and its quinoxaline ligands (QUI, a non-polymer entity
/// of the same author chain) are here rewritten as ATOM records with an
/// atom renamed CA. The entities decide: the peptide's Cα atoms count, the
/// ligand's never; gemmi agrees atom for atom. (The record type once
/// decided: 2 Cα atoms, and 4 in the rewritten file.)
#[test]
fn mmcif_entities_decide_the_polymer() {
    if !have_gemmi() {
        return;
    }
    let d = fresh_dir("model-entities");
    let raw = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/1pfe.cif.gz"))
        .unwrap();
    let mut text = String::new();
    std::io::Read::read_to_string(&mut flate2::read::GzDecoder::new(&raw[..]), &mut text).unwrap();
    let ligand_as_atom: String = text
        .lines()
        .map(|l| {
            let mut f: Vec<&str> = l.split_whitespace().collect();
            if f.first() == Some(&"HETATM") && f.get(5) == Some(&"QUI") {
                f[0] = "ATOM";
                if f[3] == "C2" {
                    (f[3], f[19]) = ("CA", "CA");
                }
                return f.join(" ") + "\n";
            }
            l.to_owned() + "\n"
        })
        .collect();
    assert!(ligand_as_atom.contains("ATOM 240 C CA . QUI"));
    let (orig, edited) = (d.join("1pfe.cif"), d.join("1pfe-ligand-atom.cif"));
    std::fs::write(&orig, &text).unwrap();
    std::fs::write(&edited, &ligand_as_atom).unwrap();
    for p in [&orig, &edited] {
        let reference = gemmi_polymer_counts(p);
        assert_eq!(reference.len(), 2);
        for (sel, n) in reference {
            let args = ["superpose", s(p), s(p), "--select", &sel, "--json"];
            let (code, out, err) = rot_in(&d, &args, b"");
            assert_eq!(code, 0, "{sel}: {err}");
            let json = String::from_utf8(out).unwrap();
            assert_eq!(
                json_number(&json, "atoms"),
                n as f64,
                "{}: {sel}: {json}",
                p.display()
            );
        }
    }
}
