//! `rot assemble` files read back: real wwPDB entries (tests/data: 1PFE,
//! P 63 2 2 with anisotropic tensors, connections and nonpolymer schemes;
//! 5I55, twenty copies of four chains; 1ORC as PDB, written as mmCIF; the
//! copies of gemmi's test data) assembled and read by gemmi, the
//! independent reader (`tests/assemble_gemmi.py` compares with gemmi's own
//! `make_assembly` and checks every chain-naming category); coordinates
//! against f64 references to the last written digit.

mod common;

use common::{have_gemmi, rot, tmpdir};
use std::path::{Path, PathBuf};
use std::process::Command;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn assemble(args: &[&str]) -> String {
    let mut all = vec!["assemble"];
    all.extend_from_slice(args);
    let (code, _, err) = rot(&all, "");
    assert_eq!(code, 0, "{args:?}: {err}");
    err
}

/// 1PFE, 5I55 and 1ORC (PDB in, mmCIF out) assembled: gemmi finds the atoms of its own assembly, a
/// `_struct_asym` row per chain, schemes, connections and tensors naming
/// only chains and atoms that exist, and one assembly (the identity). The
/// output assembled again is the same file. (The input's `_struct_asym`,
/// `_pdbx_struct_assembly_gen` and `_pdbx_struct_oper_list` were once
/// copied unchanged: the output named chains it did not have and its
/// assembly made twenty copies again.)
#[test]
fn gemmi_reads_real_assemblies_back() {
    if !have_gemmi() {
        return;
    }
    let dir = tmpdir("asm-gemmi");
    for (input, atoms) in [
        ("1pfe.cif.gz", "684 4"),
        ("5i55.cif", "4360 20"),
        ("1orc.pdb", "559 1"),
    ] {
        let src = data(input);
        let out = dir.join(format!("{input}.out.cif"));
        let err = assemble(&[
            src.to_str().unwrap(),
            "--assembly",
            "1",
            "-o",
            out.to_str().unwrap(),
        ]);
        let check = Command::new("python3")
            .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/assemble_gemmi.py"))
            .args([src.to_str().unwrap(), "1", out.to_str().unwrap()])
            .output()
            .unwrap();
        let said = String::from_utf8_lossy(&check.stdout);
        assert!(
            check.status.success(),
            "{input}: {said}{}",
            String::from_utf8_lossy(&check.stderr)
        );
        assert_eq!(said.trim(), format!("ok {atoms}"), "{input}");
        // The categories naming the input's chains that are not rewritten
        // are named.
        assert!(
            input.ends_with(".pdb") || err.contains("left out"),
            "{input}: {err}"
        );
        let again = dir.join(format!("{input}.again.cif"));
        assemble(&[
            out.to_str().unwrap(),
            "--assembly",
            "1",
            "-o",
            again.to_str().unwrap(),
        ]);
        assert!(
            std::fs::read(&out).unwrap() == std::fs::read(&again).unwrap(),
            "{input}: assembly 1 of the output is not the output"
        );
    }
}

/// A 30° turn about z and a shift, matrix entries as wwPDB writes them (ten
/// decimals, so not exactly orthogonal).
fn turn() -> [[f64; 4]; 3] {
    let (s, c) = 30f64.to_radians().sin_cos();
    let r10 = |v: f64| (v * 1e10).round() / 1e10;
    [
        [r10(c), r10(-s), 0.0, 12.5],
        [r10(s), r10(c), 0.0, -3.25],
        [0.0, 0.0, 1.0, 101.0],
    ]
}

/// `M p + t` in f64 (the reference).
fn apply(m: &[[f64; 4]; 3], p: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2] + m[i][3])
}

/// `x` with `d` decimals, `-0` written as `0`.
fn text(x: f64, d: usize) -> String {
    let s = format!("{x:.d$}");
    if s.trim_start_matches('-')
        .bytes()
        .all(|b| b == b'0' || b == b'.')
    {
        s.trim_start_matches('-').to_owned()
    } else {
        s
    }
}

/// Pseudo-random coordinates far from the origin (where f32 has ~5e-5 Å
/// steps) with `d` decimals.
fn positions(n: usize, d: i32) -> Vec<[f64; 3]> {
    let mut rng = common::SplitMix64(18);
    let q = 10f64.powi(d);
    (0..n)
        .map(|_| [0, 1, 2].map(|i| ((rng.range(400.0) + 500.0 * f64::from(i)) * q).round() / q))
        .collect()
}

/// An mmCIF with six-decimal coordinates (a few written as `-0.000000`,
/// `1.5` and `2.00e1`) and an assembly of the identity and [`turn`]: the
/// identity copy keeps every coordinate's bytes, the turned one has six
/// decimals, each the f64 reference's. (Three decimals were written, and
/// rotated offsets in f32 were off by one in the last digit.)
#[test]
fn mmcif_coordinates_keep_their_decimals_and_round_from_f64() {
    let dir = tmpdir("asm-decimals");
    let mut p = positions(400, 6);
    p[0] = [-0.0, 1.5, 20.0];
    let written = |i: usize, p: &[f64; 3]| -> [String; 3] {
        if i == 0 {
            ["-0.000000".into(), "1.5".into(), "2.00e1".into()]
        } else {
            p.map(|x| format!("{x:.6}"))
        }
    };
    let m = turn();
    let mut cif = String::from(
        "data_D\nloop_\n_pdbx_struct_assembly_gen.assembly_id\n_pdbx_struct_assembly_gen.oper_expression\n\
         _pdbx_struct_assembly_gen.asym_id_list\n1 1,2 A\n#\nloop_\n_pdbx_struct_oper_list.id\n",
    );
    for i in 1..=3 {
        for j in 1..=3 {
            cif.push_str(&format!("_pdbx_struct_oper_list.matrix[{i}][{j}]\n"));
        }
        cif.push_str(&format!("_pdbx_struct_oper_list.vector[{i}]\n"));
    }
    cif.push_str("1 1.0000000000 0.0 0.0 0.0 0.0 1.0000000000 0.0 0.0 0.0 0.0 1.0000000000 0.0\n2");
    for r in &m {
        cif.push_str(&format!(
            " {:.10} {:.10} {:.10} {:.10}",
            r[0], r[1], r[2], r[3]
        ));
    }
    cif.push_str("\n#\nloop_\n_atom_site.group_PDB\n_atom_site.id\n_atom_site.label_atom_id\n_atom_site.label_asym_id\n\
                  _atom_site.Cartn_x\n_atom_site.Cartn_y\n_atom_site.Cartn_z\n");
    for (i, q) in p.iter().enumerate() {
        let [x, y, z] = written(i, q);
        cif.push_str(&format!("ATOM {} CA A {x} {y} {z}\n", i + 1));
    }
    let input = dir.join("in.cif");
    std::fs::write(&input, &cif).unwrap();
    let out = dir.join("out.cif");
    assemble(&[input.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    let got = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<Vec<&str>> = got
        .lines()
        .filter(|l| l.starts_with("ATOM "))
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert_eq!(rows.len(), 2 * p.len());
    for (i, q) in p.iter().enumerate() {
        assert_eq!(
            rows[i][4..7],
            written(i, q),
            "identity copy, atom {}",
            i + 1
        );
        let want = apply(&m, *q).map(|x| text(x, 6));
        assert_eq!(rows[p.len() + i][4..7], want, "turned copy, atom {}", i + 1);
    }
}

/// PDB: the turned copy of 3000 atoms far from the origin, every
/// coordinate the f64 reference's `%8.3f` (once rounded through f32 and a
/// projected rotation matrix).
#[test]
fn pdb_coordinates_round_from_f64() {
    let dir = tmpdir("asm-pdb-f64");
    let p = positions(3000, 3);
    let m = turn();
    let mut pdb =
        String::from("REMARK 350 BIOMOLECULE: 1\nREMARK 350 APPLY THE FOLLOWING TO CHAINS: A\n");
    for (i, r) in m.iter().enumerate() {
        pdb.push_str(&format!(
            "REMARK 350   BIOMT{}   1{:10.6}{:10.6}{:10.6}{:15.5}\n",
            i + 1,
            r[0],
            r[1],
            r[2],
            r[3]
        ));
    }
    for (i, q) in p.iter().enumerate() {
        pdb.push_str(&common::pdb_atom(
            "ATOM",
            i + 1,
            "CA",
            "ALA",
            "A",
            i64::try_from(i % 9999).unwrap() + 1,
            *q,
            "C",
        ));
    }
    let input = dir.join("in.pdb");
    std::fs::write(&input, &pdb).unwrap();
    let out = dir.join("out.pdb");
    assemble(&[input.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    let got = std::fs::read_to_string(&out).unwrap();
    // BIOMT as read: six decimals.
    let m6 = m.map(|r| r.map(|v| (v * 1e6).round() / 1e6));
    let atoms: Vec<&str> = got.lines().filter(|l| l.starts_with("ATOM")).collect();
    assert_eq!(atoms.len(), p.len());
    for (l, q) in atoms.iter().zip(&p) {
        let want: String = apply(&m6, *q)
            .iter()
            .map(|x| format!("{:>8}", text(*x, 3)))
            .collect();
        assert_eq!(&l[30..54], want, "{l}");
    }
}

/// The `--symmetry` report names the space group the file gives (CRYST1
/// columns 56–66; `_symmetry.space_group_name_H-M`) with the number of
/// its operators (the group's order: 2 for P 1 21 1, 8 for I 2 2 2, 12
/// for P 63 2 2).
#[test]
fn the_unit_cell_report_names_the_space_group() {
    let dir = tmpdir("asm-sg-name");
    for (input, name, ops) in [
        ("5e5z.pdb", "P 1 21 1", 2),
        ("4oz7.pdb", "I 2 2 2", 8),
        ("1pfe.cif.gz", "P 63 2 2", 12),
    ] {
        let out = dir.join(format!(
            "{input}.cell.{}",
            if input.contains(".cif") { "cif" } else { "pdb" }
        ));
        let err = assemble(&[
            data(input).to_str().unwrap(),
            "--symmetry",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(
            err.contains(&format!("unit cell of {name} ({ops} operators): ")),
            "{input}: {err}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// gemmi's reading of the input and of the assembled PDB: every CONECT
/// bond of the output joins two atoms of one copy that the input bonds
/// (same residue number, residue and atom names), at the input's length
/// (to the 3 decimals written);
/// each of the `ops` operators carries every input bond.
const CONECT_CHECK: &str = r#"
import sys, gemmi
def bonds(path):
    st = gemmi.read_structure(path)
    at = {a.serial: (ch.name, r.seqid.num, r.name, a.name, a.pos)
          for ch in st[0] for r in ch for a in r}
    return [(at[k], at[v]) for k, vs in st.conect_map.items() for v in vs]
src, out, ops = bonds(sys.argv[1]), bonds(sys.argv[2]), int(sys.argv[3])
key = lambda a: a[1:4]
length = {}
for a, b in src:  # both chains' ligands: the same names, their own lengths
    length.setdefault((key(a), key(b)), []).append(a[4].dist(b[4]))
assert len(out) == ops * len(src), (len(out), len(src))
for a, b in out:
    assert a[0] == b[0], ("bond across copies", a, b)
    d = length[(key(a), key(b))]
    assert min(abs(a[4].dist(b[4]) - x) for x in d) < 2e-3, (a, b, d)
print("ok", len(out))
"#;

/// 4OZ7's CONECT records (its ligands) through the model to each copy of
/// the unit cell, checked by gemmi.
#[test]
fn conect_bonds_follow_every_copy_of_a_real_file() {
    if !have_gemmi() {
        return;
    }
    let dir = tmpdir("asm-conect");
    unit_cell_checked_by_gemmi(&dir, "4oz7.pdb", "pdb", CONECT_CHECK, 8);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `input` (tests/data) assembled with `--symmetry` into `dir` as `ext`,
/// then the gemmi script `check` run on the input, the output and the
/// number of operators: it must print `ok …`.
fn unit_cell_checked_by_gemmi(dir: &Path, input: &str, ext: &str, check: &str, ops: usize) {
    let (src, out) = (data(input), dir.join(format!("{input}.cell.{ext}")));
    assemble(&[
        src.to_str().unwrap(),
        "--symmetry",
        "-o",
        out.to_str().unwrap(),
    ]);
    let run = Command::new("python3")
        .args(["-c", check])
        .args([src.to_str().unwrap(), out.to_str().unwrap()])
        .arg(ops.to_string())
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{input}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(String::from_utf8_lossy(&run.stdout).starts_with("ok "));
}

/// gemmi's reading of the input and of the unit cell: every output chain
/// is a rigid copy of an input author chain (its atoms, matched by
/// residue and atom, superpose onto that chain's within the written
/// decimals), and every connection within the asymmetric unit (mmCIF
/// `_struct_conn`, PDB LINK and SSBOND) is carried to each of the `ops`
/// copies at the input's length.
const RIGID_CHECK: &str = r#"
import sys, gemmi, numpy as np
def chains(path):
    st = gemmi.read_structure(path)
    out = {}
    for ch in st[0]:
        for r in ch:
            for a in r:
                key = (r.seqid.num, r.seqid.icode, r.name, a.name, a.altloc)
                out.setdefault(ch.name, {})[key] = a.pos.tolist()
    return out, st
(src, sst), (out, ost), ops = chains(sys.argv[1]), chains(sys.argv[2]), int(sys.argv[3])
def rmsd(p, q):
    p, q = p - p.mean(0), q - q.mean(0)
    u, s, vt = np.linalg.svd(p.T @ q)
    d = np.sign(np.linalg.det(u @ vt))
    return np.sqrt(max((p**2).sum() + (q**2).sum() - 2 * (s[0] + s[1] + d * s[2]), 0) / len(p))
assert len(out) == ops * len(src), (len(out), len(src))
for name, atoms in out.items():
    keys = sorted(atoms)
    fits = [rmsd(np.array([atoms[k] for k in keys]), np.array([c[k] for k in keys]))
            for c in src.values() if sorted(c) == keys]
    assert fits and min(fits) < 2e-3, ("chain not a rigid copy", name, fits)
def bond(st, c):
    a, b = (st[0].find_cra(p) for p in (c.partner1, c.partner2))
    return (a.residue.name, a.atom.name, b.residue.name, b.atom.name), a.atom.pos.dist(b.atom.pos)
same = [c for c in sst.connections if c.asu == gemmi.Asu.Same]
carried = list(ost.connections)
assert len(carried) == ops * len(same), (len(carried), len(same))
length = {}
for c in same:
    k, d = bond(sst, c)
    length.setdefault(k, []).append(d)
for c in carried:
    k, d = bond(ost, c)
    assert min(abs(d - x) for x in length[k]) < 2e-3, (c.name, k, d, length[k])
print("ok", len(out))
"#;

/// `--symmetry` moves each copy of a chain as one unit with its ligands
/// and waters: in mmCIF they are label chains of their own (1PFE's
/// quinoxaline ligands are bonded to its peptide; 5I55's MPD and acetate
/// touch it). Each label chain was once shifted into the cell on its own
/// centroid: ligands 28–42 Å from their chain, even in the identity copy,
/// and their covalent connections dropped. PDB input (4OZ7) alike, whose
/// LINK and SSBOND records were once copied only once (naming the first
/// copies).
#[test]
fn each_chain_of_the_unit_cell_moves_as_one_rigid_copy() {
    if !have_gemmi() {
        return;
    }
    let dir = tmpdir("asm-rigid");
    // What is not carried is said: 4OZ7's four Cu links to symmetry mates
    // (they were dropped silently), in PDB and in mmCIF output.
    for (ext, note) in [
        (
            "pdb",
            "note: 4 LINK/SSBOND records to a symmetry mate left out",
        ),
        (
            "cif",
            "note: 4 LINK/SSBOND records to a symmetry mate left out",
        ),
    ] {
        let out = dir.join(format!("notes.{ext}"));
        let err = assemble(&[
            data("4oz7.pdb").to_str().unwrap(),
            "--symmetry",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(err.contains(note), "{ext}: {err}");
    }
    // PDB in, mmCIF out: the LINK and SSBOND records as `_struct_conn`
    // (they were left out).
    for (input, ext, ops) in [
        ("1pfe.cif.gz", "cif", 12),
        ("5i55.cif", "cif", 2),
        ("4oz7.pdb", "pdb", 8),
        ("4oz7.pdb", "cif", 8),
    ] {
        unit_cell_checked_by_gemmi(&dir, input, ext, RIGID_CHECK, ops);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
