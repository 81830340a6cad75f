//! `rot assemble` and `rot symop` end to end: a made-up three-chain
//! structure with five operators, written as PDB (REMARK 350 BIOMT) and as
//! mmCIF (`_pdbx_struct_assembly_gen` + `_pdbx_struct_oper_list`); the
//! output coordinates are checked against `M x + t` computed here in f64,
//! and the two readers against each other.

mod common;

use common::{cif_atoms as read_cif, pdb_atoms as read_pdb, rot, tmpdir};
use std::path::Path;

/// Chains A (4 atoms), B (3), C (2): (chain, residue, atom name, x, y, z).
const ATOMS: [(&str, &str, &str, [f64; 3]); 9] = [
    ("A", "ALA", "N", [11.104, 6.134, -6.504]),
    ("A", "ALA", "CA", [11.639, 6.071, -5.147]),
    ("A", "ALA", "C", [13.159, 5.948, -5.197]),
    ("A", "ALA", "O", [13.708, 5.523, -6.214]),
    ("B", "GLY", "N", [-3.25, 17.5, 2.125]),
    ("B", "GLY", "CA", [-4.0, 18.75, 2.5]),
    ("B", "GLY", "C", [-5.5, 18.0, 3.0]),
    ("C", "HOH", "O", [20.0, -10.0, 7.5]),
    ("C", "HOH", "O", [21.5, -11.25, 8.0]),
];

/// Five operators (rows r r r t), six decimals as BIOMT writes them.
fn operators() -> Vec<[[f64; 4]; 3]> {
    let rot = |axis: [f64; 3], deg: f64, t: [f64; 3]| {
        let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        let [x, y, z] = axis.map(|a| a / n);
        let (s, c) = deg.to_radians().sin_cos();
        let v = 1.0 - c;
        let m = [
            [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
            [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
            [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
        ];
        let r6 = |v: f64| (v * 1e6).round() / 1e6;
        [0, 1, 2].map(|i| [r6(m[i][0]), r6(m[i][1]), r6(m[i][2]), r6(t[i])])
    };
    vec![
        rot([0.0, 0.0, 1.0], 0.0, [0.0, 0.0, 0.0]),
        rot([0.0, 0.0, 1.0], 90.0, [10.0, 0.0, 0.0]),
        rot([1.0, 0.0, 0.0], 180.0, [0.0, -5.5, 2.0]),
        rot([1.0, 1.0, 1.0], 120.0, [1.25, 2.5, -3.75]),
        rot([0.3, -0.5, 0.8], 73.0, [-20.0, 15.0, 4.0]),
    ]
}

fn pdb_atoms() -> String {
    let mut s = String::new();
    for (i, (ch, res, name, p)) in ATOMS.iter().enumerate() {
        let rec = if *res == "HOH" { "HETATM" } else { "ATOM  " };
        let resseq = if *res == "HOH" { 100 + i } else { 1 };
        s.push_str(&format!(
            "{rec}{:5} {:<4} {res} {ch}{resseq:4}    {:8.3}{:8.3}{:8.3}  1.00 20.00           {}\n",
            i + 1,
            format!(" {name}"),
            p[0],
            p[1],
            p[2],
            &name[..1]
        ));
    }
    s
}

/// The assembly: operators 1-5 on chains A and B, operators 1 and 3 on C.
fn pdb_file() -> String {
    let ops = operators();
    let mut s = String::from(
        "HEADER    MADE-UP TEST ASSEMBLY\nCRYST1   80.000   90.000  100.000  90.00  90.00  90.00 P 1           1\n\
         REMARK 350 BIOMOLECULE: 1\nREMARK 350 APPLY THE FOLLOWING TO CHAINS: A,\nREMARK 350                    AND CHAINS: B\n",
    );
    let biomt = |s: &mut String, serial: usize, m: &[[f64; 4]; 3]| {
        for (i, r) in m.iter().enumerate() {
            s.push_str(&format!(
                "REMARK 350   BIOMT{}{serial:4}{:10.6}{:10.6}{:10.6}{:15.5}\n",
                i + 1,
                r[0],
                r[1],
                r[2],
                r[3]
            ));
        }
    };
    for (k, m) in ops.iter().enumerate() {
        biomt(&mut s, k + 1, m);
    }
    s.push_str("REMARK 350 APPLY THE FOLLOWING TO CHAINS: C\n");
    biomt(&mut s, 1, &ops[0]);
    biomt(&mut s, 2, &ops[2]);
    s.push_str(&pdb_atoms());
    s.push_str("END\n");
    s
}

fn cif_atoms() -> String {
    let mut s = String::from(
        "loop_\n_atom_site.group_PDB\n_atom_site.id\n_atom_site.type_symbol\n_atom_site.label_atom_id\n\
         _atom_site.label_comp_id\n_atom_site.label_asym_id\n_atom_site.label_seq_id\n_atom_site.Cartn_x\n\
         _atom_site.Cartn_y\n_atom_site.Cartn_z\n_atom_site.auth_asym_id\n_atom_site.pdbx_PDB_model_num\n",
    );
    for (i, (ch, res, name, p)) in ATOMS.iter().enumerate() {
        let rec = if *res == "HOH" { "HETATM" } else { "ATOM" };
        s.push_str(&format!(
            "{rec} {} {} {name} {res} {ch} 1 {:.3} {:.3} {:.3} {ch} 1\n",
            i + 1,
            &name[..1],
            p[0],
            p[1],
            p[2]
        ));
    }
    s
}

fn cif_file(expression_ab: &str, expression_c: &str) -> String {
    let ops = operators();
    let mut s = String::from(
        "data_TEST\n#\n_cell.length_a 80.0\n_cell.length_b 90.0\n_cell.length_c 100.0\n_cell.angle_alpha 90\n\
         _cell.angle_beta 90\n_cell.angle_gamma 90\n#\nloop_\n_pdbx_struct_assembly_gen.assembly_id\n\
         _pdbx_struct_assembly_gen.oper_expression\n_pdbx_struct_assembly_gen.asym_id_list\n",
    );
    s.push_str(&format!("1 '{expression_ab}' A,B\n1 '{expression_c}' C\n#\nloop_\n_pdbx_struct_oper_list.id\n_pdbx_struct_oper_list.type\n"));
    for i in 1..=3 {
        for j in 1..=3 {
            s.push_str(&format!("_pdbx_struct_oper_list.matrix[{i}][{j}]\n"));
        }
        s.push_str(&format!("_pdbx_struct_oper_list.vector[{i}]\n"));
    }
    for (k, m) in ops.iter().enumerate() {
        s.push_str(&format!("{} 'point symmetry operation'", k + 1));
        for r in m {
            s.push_str(&format!(" {:.6} {:.6} {:.6} {:.5}", r[0], r[1], r[2], r[3]));
        }
        s.push('\n');
    }
    s.push_str("#\n");
    s.push_str(&cif_atoms());
    s.push_str("#\n_struct.title 'kept as it is'\n");
    s
}

fn apply(m: &[[f64; 4]; 3], p: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2] + m[i][3])
}

/// The expected (chain ID, position) list: copies in operator order, chains
/// in order within each.
fn expected() -> Vec<(String, [f64; 3])> {
    let ops = operators();
    let ids = "ABCDEFGHIJKL";
    let mut v = Vec::new();
    let mut k = 0;
    for m in &ops {
        for ch in ["A", "B"] {
            let id = &ids[k..=k];
            for a in ATOMS.iter().filter(|a| a.0 == ch) {
                v.push((id.to_owned(), apply(m, a.3)));
            }
            k += 1;
        }
    }
    for m in [&ops[0], &ops[2]] {
        let id = &ids[k..=k];
        for a in ATOMS.iter().filter(|a| a.0 == "C") {
            v.push((id.to_owned(), apply(m, a.3)));
        }
        k += 1;
    }
    v
}

fn assemble(
    dir: &Path,
    input: &str,
    name: &str,
    out: &str,
    extra: &[&str],
) -> (i32, String, String) {
    let i = dir.join(name);
    std::fs::write(&i, input).unwrap();
    let o = dir.join(out);
    let mut args = vec!["assemble", i.to_str().unwrap(), "-o", o.to_str().unwrap()];
    args.extend_from_slice(extra);
    let (code, _, err) = rot(&args, "");
    let text = std::fs::read_to_string(&o).unwrap_or_default();
    (code, text, err)
}

fn close(a: [f64; 3], b: [f64; 3]) -> bool {
    // Three decimals written; f32 rotation of offsets from the centroid.
    (0..3).all(|i| (a[i] - b[i]).abs() <= 6e-4)
}

#[test]
fn biomt_assembly_gives_the_expected_coordinates() {
    let dir = tmpdir("biomt");
    let (code, out, err) = assemble(&dir, &pdb_file(), "in.pdb", "out.pdb", &[]);
    assert_eq!(code, 0, "{err}");
    let got = read_pdb(&out);
    let want = expected();
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g.0, w.0);
        assert!(close(g.1, w.1), "{g:?} vs {w:?}");
    }
    // Header kept, one TER per chain, serials continue.
    assert!(out.starts_with("HEADER    MADE-UP TEST ASSEMBLY\n"));
    assert_eq!(out.lines().filter(|l| l.starts_with("TER")).count(), 12);
    assert!(out.ends_with("END\n"));
    assert!(err.contains("12 copies, 12 chains, 39 atoms"), "{err}");
}

#[test]
fn oper_list_assembly_gives_the_same_as_biomt() {
    let dir = tmpdir("operlist");
    let (code, out, err) = assemble(&dir, &cif_file("(1-5)", "1,3"), "in.cif", "out.cif", &[]);
    assert_eq!(code, 0, "{err}");
    let got = read_cif(&out);
    let want = expected();
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g.0, w.0);
        assert_eq!(g.1, w.0, "one label chain per copy");
        assert!(close(g.2, w.1), "{g:?} vs {w:?}");
    }
    assert!(out.contains("_struct.title 'kept as it is'"));
    assert!(out.contains("_pdbx_struct_oper_list.vector[3]"));
    // Both readers on the same assembly: identical coordinates.
    let (_, pdb_out, _) = assemble(&dir, &pdb_file(), "in.pdb", "out.pdb", &[]);
    let from_pdb = read_pdb(&pdb_out);
    for (a, b) in got.iter().zip(&from_pdb) {
        assert_eq!(a.0, b.0);
        assert_eq!(a.2, b.1);
    }
    // PDB input written as mmCIF agrees too.
    let (code, pdb_cif, err) = assemble(&dir, &pdb_file(), "in.pdb", "from-pdb.cif", &[]);
    assert_eq!(code, 0, "{err}");
    let c = read_cif(&pdb_cif);
    assert_eq!(c.len(), got.len());
    for (a, b) in c.iter().zip(&got) {
        assert_eq!((&a.0, a.2), (&b.0, b.2));
    }
}

#[test]
fn operator_products_apply_the_right_most_first() {
    let dir = tmpdir("product");
    // (2,3)(4,5) on A and B: 2·4, 2·5, 3·4, 3·5; C gets 1 alone.
    let (code, out, err) = assemble(&dir, &cif_file("(2,3)(4,5)", "1"), "in.cif", "out.cif", &[]);
    assert_eq!(code, 0, "{err}");
    let ops = operators();
    let got = read_cif(&out);
    let mut k = 0;
    for (a, b) in [(1, 3), (1, 4), (2, 3), (2, 4)] {
        for ch in ["A", "B"] {
            for atom in ATOMS.iter().filter(|x| x.0 == ch) {
                let want = apply(&ops[a], apply(&ops[b], atom.3));
                assert!(close(got[k].2, want), "{a}x{b} {ch}");
                k += 1;
            }
        }
    }
    assert_eq!(got.len(), k + 2);
}

#[test]
fn more_than_62_chains_need_mmcif() {
    let dir = tmpdir("many");
    // 40 operators on two chains: 80 chains.
    let mut pdb =
        String::from("REMARK 350 BIOMOLECULE: 1\nREMARK 350 APPLY THE FOLLOWING TO CHAINS: A, B\n");
    for k in 1..=40 {
        for i in 1..=3 {
            let r: Vec<String> = (1..=3)
                .map(|j| format!("{:10.6}", f64::from(u8::from(i == j))))
                .collect();
            pdb.push_str(&format!(
                "REMARK 350   BIOMT{i}{k:4}{}{:15.5}\n",
                r.join(""),
                f64::from(k) * 3.0
            ));
        }
    }
    pdb.push_str(&pdb_atoms());
    let (code, _, err) = assemble(&dir, &pdb, "in.pdb", "out.pdb", &[]);
    assert_eq!(code, 2);
    assert!(err.contains("80 chains") && err.contains("mmCIF"), "{err}");
    assert!(!dir.join("out.pdb").exists());
    let (code, out, err) = assemble(&dir, &pdb, "in.pdb", "out.cif", &[]);
    assert_eq!(code, 0, "{err}");
    let c = read_cif(&out);
    assert_eq!(c.len(), 40 * 7);
    let mut ids: Vec<&str> = c.iter().map(|r| r.0.as_str()).collect();
    ids.dedup();
    assert_eq!(ids.len(), 80);
    assert_eq!(ids[62], "AA");
}

#[test]
fn unit_cell_from_space_group_operators() {
    let dir = tmpdir("symmetry");
    // P 21 21 21 with its four operators; one chain near the origin.
    let cif = format!(
        "data_X\n_cell.length_a 30\n_cell.length_b 40\n_cell.length_c 50\n_cell.angle_alpha 90\n\
         _cell.angle_beta 90\n_cell.angle_gamma 90\nloop_\n_space_group_symop.id\n_space_group_symop.operation_xyz\n\
         1 x,y,z\n2 -x+1/2,-y,z+1/2\n3 -x,y+1/2,-z+1/2\n4 x+1/2,-y+1/2,-z\n{}",
        cif_atoms()
    );
    let (code, out, err) = assemble(&dir, &cif, "in.cif", "out.cif", &["--symmetry"]);
    assert_eq!(code, 0, "{err}");
    let got: Vec<[f64; 3]> = read_cif(&out).into_iter().map(|a| a.2).collect();
    check_p212121_cell(&got);
}

/// `got` is the P 21 21 21 cell of `ATOMS` in a 30 × 40 × 50 Å cell: the
/// ITA general positions, typed here, each copy shifted by the lattice
/// vector that puts its chain's centroid in the cell.
fn check_p212121_cell(got: &[[f64; 3]]) {
    assert_eq!(got.len(), 4 * ATOMS.len());
    let cell = [30.0, 40.0, 50.0];
    let ops: [fn([f64; 3]) -> [f64; 3]; 4] = [
        |p| p,
        |p| [-p[0] + 15.0, -p[1], p[2] + 25.0],
        |p| [-p[0], p[1] + 20.0, -p[2] + 25.0],
        |p| [p[0] + 15.0, -p[1] + 20.0, -p[2]],
    ];
    // The copy of every chain under `op`, in the order of `ATOMS`.
    let copy = |op: fn([f64; 3]) -> [f64; 3]| -> Vec<[f64; 3]> {
        let mut out = Vec::new();
        for ch in ["A", "B", "C"] {
            let atoms: Vec<[f64; 3]> = ATOMS
                .iter()
                .filter(|a| a.0 == ch)
                .map(|a| op(a.3))
                .collect();
            let n = atoms.len() as f64;
            let shift: Vec<f64> = (0..3)
                .map(|i| -(atoms.iter().map(|p| p[i]).sum::<f64>() / n / cell[i]).floor() * cell[i])
                .collect();
            out.extend(atoms.iter().map(|p| [0, 1, 2].map(|i| p[i] + shift[i])));
        }
        out
    };
    // Each copy in the output is one operator's (in any order), each once.
    let mut used = [false; 4];
    for block in got.chunks(ATOMS.len()) {
        let k = (0..4)
            .find(|&k| !used[k] && copy(ops[k]).iter().zip(block).all(|(w, g)| close(*g, *w)))
            .unwrap_or_else(|| panic!("a copy matches no P 21 21 21 operator: {block:?}"));
        used[k] = true;
    }
}

#[test]
fn unit_cell_from_the_space_group_symbol_alone() {
    let dir = tmpdir("symbol");
    // mmCIF with `_cell` and the H-M symbol, no operator list (as wwPDB
    // entries are distributed).
    let cif = format!(
        "data_X\n_cell.length_a 30\n_cell.length_b 40\n_cell.length_c 50\n_cell.angle_alpha 90\n\
         _cell.angle_beta 90\n_cell.angle_gamma 90\n_symmetry.space_group_name_H-M 'P 21 21 21'\n{}",
        cif_atoms()
    );
    let (code, out, err) = assemble(&dir, &cif, "in.cif", "out.cif", &["--symmetry"]);
    assert_eq!(code, 0, "{err}");
    let got: Vec<[f64; 3]> = read_cif(&out).into_iter().map(|a| a.2).collect();
    check_p212121_cell(&got);
    // PDB with CRYST1 (the symbol in columns 56–66) and no REMARK 290.
    let pdb = pdb_file().replace(
        "CRYST1   80.000   90.000  100.000  90.00  90.00  90.00 P 1           1",
        "CRYST1   30.000   40.000   50.000  90.00  90.00  90.00 P 21 21 21    4",
    );
    let (code, out, err) = assemble(&dir, &pdb, "in.pdb", "out.pdb", &["--symmetry"]);
    assert_eq!(code, 0, "{err}");
    let got: Vec<[f64; 3]> = read_pdb(&out).into_iter().map(|a| a.1).collect();
    check_p212121_cell(&got);
    // An unknown symbol is an error naming it.
    let bad = cif.replace("'P 21 21 21'", "'P 9 9 9'");
    let (code, _, err) = assemble(&dir, &bad, "bad.cif", "bad.cif.out", &["--symmetry"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("P 9 9 9"), "{err}");
}

#[test]
fn operator_files_and_errors() {
    let dir = tmpdir("opsfile");
    let ops = dir.join("ops.txt");
    std::fs::write(&ops, "# two copies\nx,y,z\n1 0 0 5  0 1 0 0  0 0 1 0\n").unwrap();
    let (code, out, err) = assemble(
        &dir,
        &pdb_file(),
        "in.pdb",
        "out.pdb",
        &["--ops", ops.to_str().unwrap()],
    );
    assert_eq!(code, 0, "{err}");
    let got = read_pdb(&out);
    assert_eq!(got.len(), 2 * ATOMS.len());
    assert!(close(
        got[ATOMS.len()].1,
        [ATOMS[0].3[0] + 5.0, ATOMS[0].3[1], ATOMS[0].3[2]]
    ));
    // Bad inputs: status 2 and a message, no output file.
    std::fs::write(&ops, "1 0 0 5  0 2 0 0  0 0 1 0\n").unwrap();
    let (code, _, err) = assemble(
        &dir,
        &pdb_file(),
        "in.pdb",
        "bad.pdb",
        &["--ops", ops.to_str().unwrap()],
    );
    assert_eq!(code, 2);
    assert!(err.contains("not a rotation"), "{err}");
    let (code, _, err) = assemble(&dir, &pdb_atoms(), "plain.pdb", "bad2.pdb", &[]);
    assert_eq!(code, 2);
    assert!(err.contains("no assembly"), "{err}");
    let (code, _, err) = assemble(
        &dir,
        &pdb_file(),
        "in.pdb",
        "bad3.pdb",
        &["--assembly", "7"],
    );
    assert_eq!(code, 2);
    assert!(err.contains("no assembly \"7\""), "{err}");
    // No SMTRY and no space group in CRYST1: nothing to build the cell from.
    let no_group = pdb_file().replace("P 1           1", "              1");
    let (code, _, err) = assemble(&dir, &no_group, "in.pdb", "bad4.pdb", &["--symmetry"]);
    assert_eq!(code, 2);
    assert!(err.contains("SMTRY"), "{err}");
    assert!(!dir.join("bad.pdb").exists() && !dir.join("bad4.pdb").exists());
}

#[test]
fn symop_json_has_the_fixed_keys() {
    let (code, out, err) = rot(&["symop", "-y,x-y,z+1/3", "x,-y+1/2,z+1/2", "--json"], "");
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 2);
    assert_eq!(
        lines[0],
        "{\"triplet\": \"-y,x-y,z+1/3\", \"rotation\": [[0, -1, 0], [1, -1, 0], [0, 0, 1]], \
         \"translation\": [0.0, 0.0, 0.3333333333333333], \"type\": 3, \"axis\": [0, 0, 1], \"sense\": \"+\", \
         \"intrinsic\": [0.0, 0.0, 0.3333333333333333], \"location\": [0.0, 0.0, 0.0], \
         \"symbol\": \"3+(0,0,1/3) 0,0,z\"}"
    );
    assert!(lines[1].contains("\"type\": -2") && lines[1].contains("\"sense\": null"));
    assert!(
        lines[1].contains("\"symbol\": \"c x,1/4,z\""),
        "{}",
        lines[1]
    );
    // Text form, from standard input.
    let (code, out, _) = rot(&["symop"], "x+1/2, -y, z\n");
    assert_eq!(code, 0);
    assert!(
        out.contains("x+1/2,-y,z") && out.contains("symbol       a x,0,z"),
        "{out}"
    );
    // Group closure.
    let (code, out, _) = rot(&["symop", "--group", "-y,x-y,z+1/3", "y,x,-z"], "");
    assert_eq!(code, 0);
    assert!(
        out.contains("order 6") && out.contains("point group 32"),
        "{out}"
    );
    // A bad operator: status 2 and the position.
    let (code, _, err) = rot(&["symop", "x,y+q,z"], "");
    assert_eq!(code, 2);
    assert!(err.contains("byte 4"), "{err}");
}

/// `-o /dev/null` once replaced /dev/null by a regular file (the output
/// was written beside it and renamed over it). Outputs that exist and are
/// not regular files are now written in place; a FIFO stands in for
/// /dev/null here so that a regression cannot damage the test machine.
#[cfg(unix)]
#[test]
fn outputs_that_are_not_regular_files_are_written_in_place() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tmpdir("fifo");
    let input = dir.join("in.pdb");
    std::fs::write(&input, pdb_file()).unwrap();
    for (k, cmd) in [
        vec!["assemble"],
        vec![
            "transform",
            "--rotation",
            "axis-angle:0,0,1,90",
            "--degrees",
        ],
    ]
    .into_iter()
    .enumerate()
    {
        let fifo = dir.join(format!("out{k}.pdb"));
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(made.success());
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
        };
        let mut args = cmd.clone();
        args.extend([input.to_str().unwrap(), "-o", fifo.to_str().unwrap()]);
        let (code, _, err) = rot(&args, "");
        assert_eq!(code, 0, "{cmd:?}: {err}");
        // Checked before waiting for the reader, which a replaced FIFO
        // would leave blocked.
        assert!(
            std::fs::metadata(&fifo).unwrap().file_type().is_fifo(),
            "{cmd:?}: the FIFO was replaced"
        );
        let text = reader.join().unwrap();
        assert!(text.contains("ATOM  "), "{cmd:?}");
    }
}

/// `--device gpu` writes the very bytes of the CPU: the copies are
/// `M x + t` in f64 with the file's operators whatever the device (it once
/// rotated f32 offsets on the device, and the last digit differed), and
/// the device choice is answered with a note.
#[test]
fn the_device_choice_does_not_change_the_bytes() {
    let dir = tmpdir("gpu");
    let input = dir.join("in.cif");
    std::fs::write(&input, cif_file("(1-5)", "1,3")).unwrap();
    let run = |out: &str, device: &str| {
        let o = dir.join(out);
        let (code, _, err) = rot(
            &[
                "assemble",
                input.to_str().unwrap(),
                "-o",
                o.to_str().unwrap(),
                "--device",
                device,
            ],
            "",
        );
        assert_eq!(code, 0, "{device}: {err}");
        (std::fs::read(o).unwrap(), err)
    };
    let (gpu, err) = run("gpu.cif", "gpu");
    assert!(err.contains("in f64 on the CPU"), "{err}");
    let (cpu, _) = run("cpu.cif", "cpu");
    assert_eq!(gpu, cpu);
}

/// mmCIF anisotropic tensors follow their atoms: one row per copied atom,
/// the new id and chains, and U' = M U Mᵀ (a quarter turn about z swaps
/// U11 and U22 and turns U12 → −U12, U13 → −U23, U23 → U13).
#[test]
fn anisotropic_tensors_are_copied_and_rotated() {
    let dir = tmpdir("aniso");
    let cif = format!(
        "{}#\nloop_\n_atom_site_anisotrop.id\n_atom_site_anisotrop.type_symbol\n\
         _atom_site_anisotrop.pdbx_label_asym_id\n_atom_site_anisotrop.U[1][1]\n_atom_site_anisotrop.U[2][2]\n\
         _atom_site_anisotrop.U[3][3]\n_atom_site_anisotrop.U[1][2]\n_atom_site_anisotrop.U[1][3]\n\
         _atom_site_anisotrop.U[2][3]\n2 C A 0.1000 0.2000 0.3000 0.0100 0.0200 0.0300\n#\n",
        cif_file("1,2", "1")
    );
    let (code, out, err) = assemble(&dir, &cif, "in.cif", "out.cif", &[]);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<Vec<&str>> = out
        .lines()
        .skip_while(|l| !l.starts_with("_atom_site_anisotrop.U[2][3]"))
        .skip(1)
        .take_while(|l| !l.starts_with('#'))
        .map(|l| l.split_whitespace().collect())
        .collect();
    // Atom 2 is the second atom of chain A: serial 2 in copy 1 (chain A),
    // serial 2 + 7 in copy 2 (chain C: A and B of operator 1, then A of 2).
    assert_eq!(rows.len(), 2, "{out}");
    assert_eq!(
        rows[0],
        ["2", "C", "A", "0.1000", "0.2000", "0.3000", "0.0100", "0.0200", "0.0300"]
    );
    assert_eq!(
        rows[1],
        ["9", "C", "C", "0.2000", "0.1000", "0.3000", "-0.0100", "-0.0300", "0.0200"]
    );
    assert!(!err.contains("anisotrop"), "{err}");
}

/// CONECT records follow the copies: each record once per operator whose
/// copies hold its first atom, its bonded atoms those that operator's
/// copies hold, every serial renumbered as the copy's atoms are (with a
/// TER after each copy). A bond from chain C to chain A is kept where one
/// operator makes both copies (operators 1 and 3) and dropped elsewhere.
/// (CONECT records were dropped.)
#[test]
fn conect_records_follow_each_copy() {
    let dir = tmpdir("conect");
    // Atoms 1, 2: N, CA of chain A; 8, 9: the waters of chain C.
    let pdb = pdb_file().replace(
        "END\n",
        "CONECT    1    2\nCONECT    2    1    8\nCONECT    8    2    9\nEND\n",
    );
    let (code, out, err) = assemble(&dir, &pdb, "in.pdb", "out.pdb", &[]);
    assert_eq!(code, 0, "{err}");
    // Copies: operators 1-5 on A (4 atoms) and B (3), then 1 and 3 on C (2).
    let sizes = [4, 3, 4, 3, 4, 3, 4, 3, 4, 3, 2, 2];
    let first: Vec<usize> = sizes
        .iter()
        .scan(1, |next, n| {
            let s = *next;
            *next += n + 1;
            Some(s)
        })
        .collect();
    let mut want = Vec::new();
    let line = |serials: &[usize]| {
        let mut l = String::from("CONECT");
        for s in serials {
            l.push_str(&format!("{s:5}"));
        }
        l
    };
    for op in 0..5 {
        let a = first[2 * op];
        let c = match op {
            0 => Some(first[10]),
            2 => Some(first[11]),
            _ => None,
        };
        want.push(line(&[a, a + 1]));
        match c {
            Some(c) => {
                want.push(line(&[a + 1, a, c]));
                want.push(line(&[c, a + 1, c + 1]));
            }
            None => want.push(line(&[a + 1, a])),
        }
    }
    let got: Vec<&str> = out.lines().filter(|l| l.starts_with("CONECT")).collect();
    assert_eq!(got, want);
    // The serials name the atoms they named: N and CA of a chain-A copy.
    let serial_name = |s: usize| {
        out.lines()
            .find(|l| l.starts_with("ATOM") && l[6..11].trim() == s.to_string())
            .map(|l| l[12..16].trim().to_owned())
    };
    assert_eq!(serial_name(first[4]).as_deref(), Some("N"));
    assert_eq!(serial_name(first[4] + 1).as_deref(), Some("CA"));
    assert!(out.ends_with("END\n"));
}

/// PDB ANISOU records follow their atoms (read by the one PDB reader):
/// each copy's record has the copy's serial and chain and U' = M U Mᵀ (a
/// quarter turn about z: U11 ↔ U22, U12 → −U12, U13 → −U23, U23 → U13).
#[test]
fn pdb_anisou_records_follow_their_atoms() {
    let dir = tmpdir("anisou");
    let atom2 = pdb_atoms().lines().nth(1).unwrap().to_owned();
    let anisou = format!(
        "ANISOU{}{:7}{:7}{:7}{:7}{:7}{:7}       C",
        &atom2[6..28],
        1000,
        2000,
        3000,
        100,
        200,
        300
    );
    let mut pdb = String::from(
        "REMARK 350 BIOMOLECULE: 1\nREMARK 350 APPLY THE FOLLOWING TO CHAINS: A\n\
         REMARK 350   BIOMT1   1  1.000000  0.000000  0.000000        0.00000\n\
         REMARK 350   BIOMT2   1  0.000000  1.000000  0.000000        0.00000\n\
         REMARK 350   BIOMT3   1  0.000000  0.000000  1.000000        0.00000\n\
         REMARK 350   BIOMT1   2  0.000000 -1.000000  0.000000        0.00000\n\
         REMARK 350   BIOMT2   2  1.000000  0.000000  0.000000        0.00000\n\
         REMARK 350   BIOMT3   2  0.000000  0.000000  1.000000        0.00000\n",
    );
    for (i, l) in pdb_atoms().lines().enumerate() {
        pdb.push_str(l);
        pdb.push('\n');
        if i == 1 {
            pdb.push_str(&anisou);
            pdb.push('\n');
        }
    }
    let (code, out, err) = assemble(&dir, &pdb, "in.pdb", "out.pdb", &[]);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<&str> = out.lines().filter(|l| l.starts_with("ANISOU")).collect();
    assert_eq!(rows.len(), 2, "{out}");
    // Copy 1 (chain A): serial 2, unchanged; copy 2 (chain B): serial 2 + 4 + 1 (TER).
    assert_eq!(rows[0], anisou);
    assert_eq!(&rows[1][6..11], "    7");
    assert_eq!(&rows[1][21..22], "B");
    let u: Vec<i64> = (0..6)
        .map(|i| rows[1][28 + 7 * i..35 + 7 * i].trim().parse().unwrap())
        .collect();
    assert_eq!(u, [2000, 1000, 3000, -100, -300, 200]);
}
