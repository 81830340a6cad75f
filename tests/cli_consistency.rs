//! One behaviour across subcommands: `--rotation` reads every form `rot
//! convert` reads; standard input is read once; `--format` is per input;
//! the identity transform is byte-exact; non-UTF-8 standard input is
//! status 2 with its line in every line-reading command.

mod common;

use common::{fresh_dir, pdb_atom, pdb_to_cif, protein_pdb, rot, rot_in};
use std::path::Path;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `rot transform INP -o OUT --rotation SPEC` with `extra`.
fn transform(d: &Path, inp: &Path, out: &Path, spec: &str, extra: &[&str]) -> (i32, String) {
    let mut args = vec!["transform", s(inp), "-o", s(out), "--rotation", spec];
    args.extend(extra);
    let (code, _, err) = rot_in(d, &args, b"");
    (code, err)
}

fn coords(pdb: &str) -> Vec<[f64; 3]> {
    pdb.lines()
        .filter(|l| l.starts_with("ATOM") || l.starts_with("HETATM"))
        .map(|l| [30, 38, 46].map(|a| l[a..a + 8].trim().parse().unwrap()))
        .collect()
}

#[test]
fn transform_reads_euler_and_every_convert_form() {
    let d = fresh_dir("cli-euler");
    let mut pdb = String::new();
    for (i, p) in [[10.0, 0.0, 0.0], [0.0, 10.0, 0.0], [0.0, 0.0, 10.0]]
        .iter()
        .enumerate()
    {
        pdb += &pdb_atom("ATOM", i + 1, "CA", "ALA", "A", i as i64 + 1, *p, "C");
    }
    let inp = d.join("axes.pdb");
    std::fs::write(&inp, &pdb).unwrap();
    for (form, values) in [
        ("euler:zyx", "30,40,50"),
        ("euler:ZXZ", "10,-20,30"),
        ("diffractometer", "15,25,35"),
        ("axis-angle", "0.6,0,0.8,40"),
        ("pqr", "0.1,0.2,0.3,++++"),
    ] {
        let (code, m, err) = rot(
            &["convert", "--from", form, "--to", "matrix", "--degrees"],
            &format!("{}\n", values.replace(',', " ")),
        );
        assert_eq!(code, 0, "{form}: {err}");
        let r: Vec<f64> = m.split_whitespace().map(|t| t.parse().unwrap()).collect();
        let out = d.join("out.pdb");
        let spec = format!("{form}:{values}");
        let (code, err) = transform(&d, &inp, &out, &spec, &["--degrees"]);
        assert_eq!(code, 0, "{spec}: {err}");
        let got = coords(&std::fs::read_to_string(&out).unwrap());
        // Atom j is 10 e_j, so its image is 10 × column j of R.
        for (j, p) in got.iter().enumerate() {
            for i in 0..3 {
                assert!(
                    (p[i] / 10.0 - r[3 * i + j]).abs() < 1e-4,
                    "{spec}: R[{i}][{j}]"
                );
            }
        }
    }
}

#[test]
fn standard_input_is_read_once_and_format_is_per_input() {
    let d = fresh_dir("cli-stdin");
    #[allow(clippy::cast_precision_loss)]
    let moving = protein_pdb(1, 8, |_, a| [1.0, -2.0 + 0.0 * a as f64, 0.5]);
    let fixed = protein_pdb(1, 8, |_, _| [0.0; 3]);
    let b = d.join("b.pdb");
    std::fs::write(&b, &fixed).unwrap();
    let out = d.join("out.pdb");
    let args = ["superpose", "-", s(&b), "--format", "pdb", "-o", s(&out)];
    let (code, _, err) = rot_in(&d, &args, moving.as_bytes());
    assert_eq!(code, 0, "{err}");
    for (p, q) in coords(&std::fs::read_to_string(&out).unwrap())
        .iter()
        .zip(coords(&fixed))
    {
        for i in 0..3 {
            assert!((p[i] - q[i]).abs() < 2e-3, "{p:?} vs {q:?}");
        }
    }
    // One --format for standard input; FIXED's name tells its own.
    let c = d.join("b.cif");
    std::fs::write(&c, pdb_to_cif(&fixed)).unwrap();
    let args = ["superpose", "-", s(&c), "--format", "pdb", "--json"];
    let (code, json, err) = rot_in(&d, &args, moving.as_bytes());
    assert_eq!(code, 0, "{err}");
    assert!(String::from_utf8(json).unwrap().contains("\"rmsd\": "));
    // One per input, for names that tell nothing.
    let (m2, f2) = (d.join("m.txt"), d.join("f.txt"));
    std::fs::write(&m2, &moving).unwrap();
    std::fs::write(&f2, pdb_to_cif(&fixed)).unwrap();
    let args = [
        "superpose",
        s(&m2),
        s(&f2),
        "--format",
        "pdb",
        "--format",
        "cif",
    ];
    let (code, _, err) = rot_in(&d, &args, b"");
    assert_eq!(code, 0, "{err}");
    // Both from standard input: refused, not read twice.
    let (code, _, err) = rot_in(
        &d,
        &["superpose", "-", "-", "--format", "pdb"],
        moving.as_bytes(),
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("standard input"), "{err}");
}

#[test]
fn the_identity_keeps_every_byte() {
    let d = fresh_dir("cli-identity");
    let pdb = "\
CRYST1   50.000   60.000   70.000  90.00  90.00  90.00 P 1           1
SCALE1      0.020000  0.000000  0.000000        0.00000
SCALE2      0.000000  0.016667  0.000000        0.00000
SCALE3      0.000000  0.000000  0.014286        0.00000
ATOM      1  N   ALA A   1      -0.000   1.500  -2.250  1.00 20.00           N
ANISOU    1  N   ALA A   1     2000   1500   1800     -0    100   -200       N
ATOM      2  CA  ALA A   1       0.000  -0.000   0.001  1.00 20.00           C
END
";
    let cif = "\
data_t
_cell.length_a 50.0
loop_
_atom_site.group_PDB
_atom_site.id
_atom_site.type_symbol
_atom_site.label_atom_id
_atom_site.label_comp_id
_atom_site.label_asym_id
_atom_site.label_seq_id
_atom_site.Cartn_x
_atom_site.Cartn_y
_atom_site.Cartn_z
ATOM 1 N N ALA A 1 -0.000 1.5 2.00e0
ATOM 2 C CA ALA A 1 1.23456 -0.0 3
#
";
    for (name, text) in [("id.pdb", pdb), ("id.cif", cif)] {
        let inp = d.join(name);
        std::fs::write(&inp, text).unwrap();
        let out = d.join(format!("out-{name}"));
        let (code, err) = transform(&d, &inp, &out, "quat:0,0,0,1", &[]);
        assert_eq!(code, 0, "{name}: {err}");
        assert_eq!(std::fs::read_to_string(&out).unwrap(), text, "{name}");
    }
}

#[test]
fn non_utf8_standard_input_is_status_2_with_its_line() {
    let runs: [(&[&str], &[u8]); 2] = [
        (&["symop"], b"x,y,z\n\xff\xfe\n"),
        (
            &["convert", "--from", "quat", "--to", "matrix"],
            b"0 0 0 1\n\xff\xfe\n",
        ),
    ];
    for (args, input) in runs {
        let d = fresh_dir("cli-utf8");
        let (code, _, err) = rot_in(&d, args, input);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("line 2"), "{args:?}: {err}");
        assert!(err.contains("UTF-8"), "{args:?}: {err}");
    }
}

#[test]
fn every_device_using_command_names_its_device_on_stderr() {
    let d = fresh_dir("cli-device");
    #[allow(clippy::cast_precision_loss)]
    let ens = protein_pdb(3, 6, |m, a| [0.01 * (m * a) as f64, 0.0, 0.0]);
    let p = d.join("ens.pdb");
    std::fs::write(&p, ens).unwrap();
    let runs: [(&[&str], &str); 3] = [
        (
            &["rmsd-matrix", s(&p), "--device", "cpu"],
            "pairs of 3 models on cpu",
        ),
        (
            &["superpose", "--ensemble", s(&p), "--device", "cpu"],
            "3 models fitted on cpu",
        ),
        (
            &["superpose", "--ensemble", s(&p), "--weights", "mass"],
            "3 models fitted on cpu",
        ),
    ];
    for (args, line) in runs {
        let (code, out, err) = rot_in(&d, args, b"");
        assert_eq!(code, 0, "{args:?}: {err}");
        assert!(err.contains(line), "{args:?}: {err}");
        assert!(!String::from_utf8(out).unwrap().contains(line), "{args:?}");
    }
}

#[test]
fn a_negative_number_is_an_options_value_in_every_subcommand() {
    // As `--about -1,2,3`: `--count -1` or `--reference -1` is the option's
    // value, refused by the option's own check (status 2 naming it), not
    // "unexpected argument '-1'" with a tip to write `-- -1` (which would
    // pass -1 as an input file).
    let d = fresh_dir("negative-values");
    let pdb = d.join("p.pdb");
    std::fs::write(
        &pdb,
        protein_pdb(2, 8, |m, a| [0.01 * (m * a) as f64, 0.0, 0.0]),
    )
    .unwrap();
    let p = s(&pdb);
    let cases: [(&[&str], &str); 4] = [
        (&["random", "--count", "-1"], "--count"),
        (&["demo", "--atoms", "-5", "--device", "cpu"], "--atoms"),
        (
            &["superpose", "--ensemble", p, "--reference", "-1"],
            "model -1",
        ),
        (&["superpose", p, p, "--trim", "-2"], "-2"),
    ];
    for (args, needle) in cases {
        let (code, _, err) = rot_in(&d, args, b"");
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {needle:?} not in {err}");
        assert!(!err.contains("unexpected argument"), "{args:?}: {err}");
    }
}
