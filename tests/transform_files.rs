//! `rot transform` on files that once came back wrong with exit status 0:
//! short records, six-digit serials, non-finite numbers, f64 precision,
//! several mmCIF data blocks, decimals, and files without atoms.

use std::path::Path;

mod common;
use common::{rot_vulkan as rot, tmpdir, SplitMix64};

/// Writes `text` to `dir/name`, runs `rot transform` on it with `extra`
/// (CPU), and returns (status, output text if any, stderr).
fn transform(dir: &Path, name: &str, text: &str, extra: &[&str]) -> (i32, Option<String>, String) {
    let inp = dir.join(name);
    let out = dir.join(format!("out-{name}"));
    let _ = std::fs::remove_file(&out);
    std::fs::write(&inp, text).unwrap();
    let mut args = vec![
        "transform",
        inp.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--device=cpu",
    ];
    args.extend_from_slice(extra);
    let (code, _, err) = rot(&args);
    (code, std::fs::read_to_string(&out).ok(), err)
}

/// Fails with status 2, names `name` and `line N`, and writes nothing.
fn refused(dir: &Path, name: &str, text: &str, extra: &[&str], line: Option<usize>, why: &str) {
    let (code, out, err) = transform(dir, name, text, extra);
    assert_eq!(code, 2, "{name}: {err}");
    assert!(out.is_none(), "{name}: an output was written");
    assert!(
        err.contains(name),
        "{name}: the message lacks the file: {err}"
    );
    if let Some(n) = line {
        assert!(
            err.contains(&format!("line {n}")),
            "{name}: lacks line {n}: {err}"
        );
    }
    assert!(err.contains(why), "{name}: {err:?} lacks {why:?}");
}

const HALF_TURN_Z: [&str; 2] = ["--rotation", "quat:0,0,1,0"];

const ATOM1: &str =
    "ATOM      1  N   ALA A   1      11.104   6.134  -6.504  1.00  0.00           N  ";
const ANISOU1: &str =
    "ANISOU    1  N   ALA A   1     2406   1892   1614    198    519   -328       N  ";
const SCALE: [&str; 3] = [
    "SCALE1      0.020000  0.000000  0.000000        0.00000                         ",
    "SCALE2      0.000000  0.016667  0.000000        0.00000                         ",
    "SCALE3      0.000000  0.000000  0.014286        0.00000                         ",
];

#[test]
fn a_record_one_column_short_is_an_error_and_never_eats_a_line_ending() {
    let d = tmpdir("short");
    for eol in ["\n", "\r\n"] {
        // ATOM ending right after the 7th column of z (53 characters).
        let text = format!("REMARK   1{eol}{}{eol}END{eol}", &ATOM1[..53]);
        refused(&d, "atom.pdb", &text, &HALF_TURN_Z, Some(2), "column");
        // ANISOU one short of column 70.
        let text = format!("{ATOM1}{eol}{}{eol}END{eol}", &ANISOU1[..69]);
        refused(&d, "anisou.pdb", &text, &HALF_TURN_Z, Some(2), "column");
        // SCALE2 one short of column 55.
        let text = format!(
            "{}{eol}{}{eol}{}{eol}{ATOM1}{eol}",
            SCALE[0],
            &SCALE[1][..54],
            SCALE[2]
        );
        refused(&d, "scale.pdb", &text, &HALF_TURN_Z, Some(2), "column");
    }
    // Exactly 54 (ATOM), 70 (ANISOU) and 55 (SCALE) columns are enough, and
    // every line ending stays where it was.
    let text = format!(
        "{}\r\n{}\r\n{}\r\n{}\r\n{}\r\nEND\r\n",
        &SCALE[0][..55],
        &SCALE[1][..55],
        &SCALE[2][..55],
        &ATOM1[..54],
        &ANISOU1[..70]
    );
    let (code, out, err) = transform(&d, "exact.pdb", &text, &HALF_TURN_Z);
    assert_eq!(code, 0, "{err}");
    let out = out.unwrap();
    assert_eq!(out.matches("\r\n").count(), 6, "{out:?}");
    assert!(out.contains(" -11.104  -6.134  -6.504\r\n"), "{out:?}");
}

#[test]
fn six_digit_and_hybrid_36_serials_are_rotated() {
    let d = tmpdir("serial");
    let lines = [
        "ATOM  99999  N   ALA A   1      11.104   6.134  -6.504  1.00  0.00           N  ",
        "ATOM 100000  CA  ALA A   1      11.639   6.071  -5.147  1.00  0.00           C  ",
        "ATOMA0000  C   ALA A   1      12.000   7.500   3.250  1.00  0.00           C  ",
        "HETATM100001  O  HOH A 101      -1.234  22.222 -13.131  1.00 20.00           O  ",
    ];
    let text = lines.join("\n") + "\n";
    let (code, out, err) = transform(&d, "serial.pdb", &text, &HALF_TURN_Z);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("4 atoms"), "{err}");
    let out = out.unwrap();
    for (a, b) in lines.iter().zip(out.lines()) {
        assert_eq!(a[..30], b[..30]);
        assert_eq!(a[54..], b[54..]);
        let x = |l: &str, c: usize| l[c..c + 8].trim().parse::<f64>().unwrap();
        assert_eq!(x(b, 30), -x(a, 30), "{b}");
        assert_eq!(x(b, 38), -x(a, 38), "{b}");
        assert_eq!(x(b, 46), x(a, 46), "{b}");
    }
}

const CIF_HEAD: &str = "data_T
loop_
_atom_site.group_PDB
_atom_site.id
_atom_site.Cartn_x
_atom_site.Cartn_y
_atom_site.Cartn_z
";

#[test]
fn non_finite_coordinates_and_results_are_errors() {
    let d = tmpdir("nan");
    for bad in ["     nan", "     inf", "    -inf", "     NaN"] {
        let atom = format!("{}{bad}{}", &ATOM1[..38], &ATOM1[46..]);
        refused(
            &d,
            "nan.pdb",
            &format!("{ATOM1}\n{atom}\n"),
            &["--rotation", "quat:0,0,0,1", "--about", "centroid"],
            Some(2),
            "finite",
        );
    }
    for bad in ["nan", "inf", "-Infinity"] {
        let cif = format!("{CIF_HEAD}ATOM 1 1.0 2.0 3.0\nATOM 2 {bad} 2.0 3.0\n");
        refused(&d, "nan.cif", &cif, &HALF_TURN_Z, Some(9), "finite");
        let xyz = format!("2\ncomment\nC 1.0 2.0 3.0\nC 1.0 {bad} 3.0\n");
        refused(&d, "nan.xyz", &xyz, &HALF_TURN_Z, Some(4), "finite");
    }
    // Finite input, overflowing result: R c − c overflows for a huge centre.
    let cif = format!("{CIF_HEAD}ATOM 1 1.0 2.0 3.0\n");
    refused(
        &d,
        "big.cif",
        &cif,
        &["--rotation", "quat:0,0,1,0", "--about", "1e308,1e308,0"],
        None,
        "finite",
    );
    let text = format!("{}\n{}\n{}\n{ATOM1}\n", SCALE[0], SCALE[1], SCALE[2]);
    refused(
        &d,
        "big.pdb",
        &text,
        &["--rotation", "quat:0,0,1,0", "--about", "1e308,1e308,0"],
        None,
        "finite",
    );
}

/// Deterministic six-decimal coordinates of a few hundred ångström.
fn six_decimal_xyz(n: usize) -> String {
    let mut s = format!("{n}\nsix decimals\n");
    let mut g = SplitMix64(0x9E37_79B9_7F4A_7C15);
    for _ in 0..n {
        let v = g.point(450.0);
        s += &format!("C {:.6} {:.6} {:.6}\n", v[0], v[1], v[2]);
    }
    s
}

#[test]
fn f64_coordinates_are_computed_in_f64_on_the_cpu() {
    let d = tmpdir("f64");
    let text = six_decimal_xyz(2000);
    // The identity is byte-exact, about the origin and about the centroid.
    for extra in [
        &["--rotation", "quat:0,0,0,1"][..],
        &["--rotation", "quat:0,0,0,1", "--about", "centroid"],
    ] {
        let (code, out, err) = transform(&d, "six.xyz", &text, extra);
        assert_eq!(code, 0, "{err}");
        let out = out.unwrap();
        let changed = text
            .lines()
            .zip(out.lines())
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(changed, 0, "{extra:?}: {changed} of 2000 lines changed");
        assert_eq!(out, text);
    }
    // An exact quarter turn (matrix of 0, ±1) moves the written digits
    // exactly: x' = −y, y' = x.
    let (code, out, err) = transform(
        &d,
        "six.xyz",
        &text,
        &["--rotation", "matrix:0,-1,0,1,0,0,0,0,1"],
    );
    assert_eq!(code, 0, "{err}");
    let neg = |s: &str| {
        s.strip_prefix('-')
            .map_or_else(|| format!("-{s}"), str::to_owned)
    };
    for (a, b) in text.lines().skip(2).zip(out.unwrap().lines().skip(2)) {
        let a: Vec<&str> = a.split_whitespace().collect();
        let b: Vec<&str> = b.split_whitespace().collect();
        assert_eq!(b[1], neg(a[2]));
        assert_eq!(b[2], a[1]);
        assert_eq!(b[3], a[3]);
    }
    // +90° then −90° about z gives the input back, byte for byte.
    let (code, out, err) = transform(
        &d,
        "six.xyz",
        &text,
        &["--rotation", "axis-angle:0,0,1,90", "--degrees"],
    );
    assert_eq!(code, 0, "{err}");
    let (code, back, err) = transform(
        &d,
        "turned.xyz",
        &out.unwrap(),
        &["--rotation", "axis-angle:0,0,1,-90", "--degrees"],
    );
    assert_eq!(code, 0, "{err}");
    let back = back.unwrap();
    let changed = text
        .lines()
        .zip(back.lines())
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(changed, 0, "{changed} of 2000 lines changed");
    // About a general axis, each written value is the rotated coordinate
    // rounded to the 6 decimals it had (the f64 reference here is within
    // 1e-12 of exact; f32 arithmetic would miss by up to 3e-5).
    let axis = [0.48, 0.6, 0.64];
    let (code, out, err) = transform(
        &d,
        "six.xyz",
        &text,
        &["--rotation", "axis-angle:0.48,0.6,0.64,37", "--degrees"],
    );
    assert_eq!(code, 0, "{err}");
    let (s, c) = 37f64.to_radians().sin_cos();
    let r: [[f64; 3]; 3] = core::array::from_fn(|i| {
        core::array::from_fn(|j| {
            let k = 3 - i - j;
            let cross = match (i, j) {
                (0, 1) | (1, 2) | (2, 0) => -axis[k % 3],
                (1, 0) | (2, 1) | (0, 2) => axis[k % 3],
                _ => 0.0,
            };
            let id = if i == j { c } else { 0.0 };
            id + (1.0 - c) * axis[i] * axis[j] + s * cross
        })
    });
    for (a, b) in text.lines().skip(2).zip(out.unwrap().lines().skip(2)) {
        let p: Vec<f64> = a
            .split_whitespace()
            .skip(1)
            .map(|t| t.parse().unwrap())
            .collect();
        let q: Vec<f64> = b
            .split_whitespace()
            .skip(1)
            .map(|t| t.parse().unwrap())
            .collect();
        for i in 0..3 {
            let want = r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2];
            assert!((q[i] - want).abs() <= 0.5e-6 + 1e-9, "{a} -> {b}: {want}");
        }
    }
}

#[test]
fn every_mmcif_data_block_gets_its_own_frame_updated() {
    let d = tmpdir("blocks");
    let block = |name: &str, s11: &str| {
        let mut b = format!("data_{name}\n");
        for i in 1..=3 {
            for j in 1..=3 {
                let v = match (i, j) {
                    (1, 1) => s11,
                    (2, 2) => "0.016667",
                    (3, 3) => "0.014286",
                    _ => "0.000000",
                };
                b += &format!("_atom_sites.fract_transf_matrix[{i}][{j}] {v}\n");
            }
        }
        for i in 1..=3 {
            b += &format!("_atom_sites.fract_transf_vector[{i}] 0.00000\n");
        }
        b + &CIF_HEAD[7..] + "ATOM 1 1.000 2.000 3.000\n"
    };
    let text = block("A", "0.020000") + &block("B", "0.010000");
    // A half-turn about z: S' = S Rᵀ negates the first two columns.
    let (code, out, err) = transform(&d, "blocks.cif", &text, &HALF_TURN_Z);
    assert_eq!(code, 0, "{err}");
    let out = out.unwrap();
    let s11: Vec<&str> = out
        .lines()
        .filter(|l| l.starts_with("_atom_sites.fract_transf_matrix[1][1]"))
        .map(|l| l.split_whitespace().nth(1).unwrap())
        .collect();
    assert_eq!(s11, ["-0.020000", "-0.010000"], "{out}");
    let s22 = out
        .lines()
        .filter(|l| l.starts_with("_atom_sites.fract_transf_matrix[2][2]"))
        .filter(|l| l.contains("-0.016667"))
        .count();
    assert_eq!(s22, 2, "{out}");
}

#[test]
fn written_values_keep_at_least_three_decimals_and_the_inputs_precision() {
    let d = tmpdir("decimals");
    // mmCIF integers and exponents: the rotated values keep 3 decimals.
    let cif = format!("{CIF_HEAD}ATOM 1 11 6 -6\nATOM 2 2E0 1.5e1 0.25\n");
    let (code, out, err) = transform(
        &d,
        "int.cif",
        &cif,
        &["--rotation", "axis-angle:0,0,1,30", "--degrees"],
    );
    assert_eq!(code, 0, "{err}");
    let out = out.unwrap();
    let rows: Vec<Vec<f64>> = out
        .lines()
        .filter(|l| l.starts_with("ATOM"))
        .map(|l| {
            l.split_whitespace()
                .skip(2)
                .map(|t| t.parse().unwrap())
                .collect()
        })
        .collect();
    let (s, c) = 30f64.to_radians().sin_cos();
    for (row, p) in rows.iter().zip([[11.0, 6.0, -6.0], [2.0, 15.0, 0.25]]) {
        let want = [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]];
        for k in 0..3 {
            assert!((row[k] - want[k]).abs() <= 0.0005, "{out}");
        }
    }
    // XYZ: a value moved into a column written with fewer decimals keeps
    // the atom's precision (a quarter turn about z moves x into y); the
    // unchanged z keeps its text, and the tab and spaces between the
    // numbers stay (z was once rewritten `5.0000`, the separators made
    // the first one's, unlike mmCIF and PDB).
    let xyz = "1\nmixed\nC 0.1173\t0   5\n";
    let (code, out, err) = transform(
        &d,
        "mixed.xyz",
        xyz,
        &["--rotation", "matrix:0,-1,0,1,0,0,0,0,1"],
    );
    assert_eq!(code, 0, "{err}");
    let out = out.unwrap();
    assert_eq!(out.lines().nth(2), Some("C 0.0000\t0.1173   5"), "{out}");
}

#[test]
fn finding_no_atoms_or_a_malformed_atom_table_is_an_error() {
    let d = tmpdir("noatoms");
    let pdb = format!("HEADER    X\n{ATOM1}\nEND\n");
    refused(
        &d,
        "pdb-as.cif",
        &pdb,
        &["--format", "cif", "--rotation", "quat:0,0,0,1"],
        None,
        "no atoms",
    );
    refused(
        &d,
        "empty.pdb",
        "HEADER    NOTHING\nEND\n",
        &HALF_TURN_Z,
        None,
        "no atoms",
    );
    let no_z = "data_T\nloop_\n_atom_site.id\n_atom_site.Cartn_x\n_atom_site.Cartn_y\n1 1.0 2.0\n";
    refused(&d, "noz.cif", no_z, &HALF_TURN_Z, Some(3), "Cartn_z");
    let single = "data_T\n_atom_site.id 1\n_atom_site.Cartn_x 1.0\n_atom_site.Cartn_y 2.0\n_atom_site.Cartn_z 3.0\n";
    refused(&d, "single.cif", single, &HALF_TURN_Z, Some(3), "loop");
    let open = format!("{CIF_HEAD}ATOM 1 1.0 2.0 3.0\n_struct.title\n;\nnever closed\n");
    refused(&d, "open.cif", &open, &HALF_TURN_Z, Some(10), "text field");
    refused(
        &d,
        "empty.xyz",
        "0\nno atoms\n",
        &HALF_TURN_Z,
        None,
        "no atoms",
    );
}

#[test]
fn cartn_transf_operators_uncertainties_tabs_and_padded_gzip() {
    let d = tmpdir("rare");
    // Cartn_transf is the inverse of fract_transf and stays so: C' = R C.
    let mut cif = String::from("data_T\n_cell.length_a\t50.000(3)\n");
    for (name, diag) in [
        ("fract", ["0.020000", "0.016667", "0.014286"]),
        ("Cartn", ["50.0000", "60.0000", "70.0000"]),
    ] {
        for i in 1..=3 {
            for j in 1..=3 {
                let v = if i == j { diag[i - 1] } else { "0.000000" };
                cif += &format!("_atom_sites.{name}_transf_matrix[{i}][{j}] {v}\n");
            }
        }
        for i in 1..=3 {
            cif += &format!("_atom_sites.{name}_transf_vector[{i}] 0.00000\n");
        }
    }
    cif += "loop_\n_pdbx_struct_oper_list.id\n_pdbx_struct_oper_list.matrix[1][1]\n1 1.0\n";
    cif += "loop_\n_atom_site.id\n_atom_site.Cartn_x\n_atom_site.Cartn_y\n_atom_site.Cartn_z\n_atom_site.occupancy\n";
    cif += "1\t1.000\t2.000\t3.000\t0.5(1)\n";
    let (code, out, err) = transform(&d, "frames.cif", &cif, &HALF_TURN_Z);
    assert_eq!(code, 0, "{err}");
    let out = out.unwrap();
    let value = |tag: &str| -> f64 {
        out.lines()
            .find(|l| l.starts_with(tag))
            .and_then(|l| l.split_whitespace().nth(1))
            .unwrap()
            .parse()
            .unwrap()
    };
    assert_eq!(
        value("_atom_sites.Cartn_transf_matrix[1][1]"),
        -50.0,
        "{out}"
    );
    assert_eq!(
        value("_atom_sites.Cartn_transf_matrix[2][2]"),
        -60.0,
        "{out}"
    );
    assert_eq!(
        value("_atom_sites.Cartn_transf_matrix[3][3]"),
        70.0,
        "{out}"
    );
    assert_eq!(
        value("_atom_sites.fract_transf_matrix[1][1]"),
        -0.02,
        "{out}"
    );
    // Non-coordinate values, their uncertainties and the tabs are kept.
    assert!(out.contains("_cell.length_a\t50.000(3)\n"), "{out}");
    assert!(
        out.contains("1\t-1.000\t-2.000\t3.000\t0.5(1)\n"),
        "{out:?}"
    );
    assert!(
        err.contains("_pdbx_struct_oper_list") && err.contains("left untouched"),
        "{err}"
    );
    // PDB MTRIX and BIOMT are named in the same warning.
    let pdb = format!(
        "REMARK 350   BIOMT1   1  1.000000  0.000000  0.000000        0.00000\n\
         MTRIX1   1  1.000000  0.000000  0.000000        0.00000    1\n{ATOM1}\n"
    );
    let (code, _, err) = transform(&d, "ops.pdb", &pdb, &HALF_TURN_Z);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("MTRIXn (from line 2)") && err.contains("BIOMTn (from line 1)"),
        "{err}"
    );
    // gzip with trailing zero padding is read as gzip reads it.
    use std::io::Write;
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(format!("{ATOM1}\n").as_bytes()).unwrap();
    let mut bytes = gz.finish().unwrap();
    bytes.extend_from_slice(&[0u8; 512]);
    let inp = d.join("padded.pdb.gz");
    std::fs::write(&inp, bytes).unwrap();
    let (code, stdout, err) = rot(&[
        "transform",
        inp.to_str().unwrap(),
        "-o",
        "-",
        "--device=cpu",
        "--rotation",
        "quat:0,0,1,0",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains(" -11.104  -6.134  -6.504"), "{stdout}");
}

#[test]
fn an_output_named_for_another_format_is_refused_not_mislabelled() {
    // `transform` and `superpose -o` keep the input's format: a PDB written
    // into `out.cif` (or an mmCIF into `out.pdb`) is a wrong file that a
    // reader of the name misreads, so such a name is status 2 and nothing
    // is written; the input's own format (also gzip'd), a name of no
    // format and `-` still work.
    let dir = tmpdir("transform-format-names");
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let (pdb, cif) = (src.join("1orc.pdb"), src.join("5i55.cif"));
    let rotation = ["--rotation", "quat:0,0,1,0", "--device=cpu"];
    let cases = [
        (&pdb, "out.cif", "mmCIF"),
        (&pdb, "out.xyz.gz", "XYZ"),
        (&cif, "out.pdb", "PDB"),
        (&cif, "out.gro", "GRO"),
    ];
    for (input, name, said) in cases {
        let out = dir.join(name);
        let (i, o) = (input.to_str().unwrap(), out.to_str().unwrap());
        for args in [
            vec!["transform", i, "-o", o],
            vec!["superpose", i, i, "-o", o],
        ] {
            let mut args = args;
            args.extend_from_slice(&rotation[usize::from(args[0] == "superpose") * 2..]);
            let (code, _, err) = rot(&args);
            assert_eq!(code, 2, "{args:?}: {err}");
            assert!(err.contains(name) && err.contains(said), "{args:?}: {err}");
            assert!(!out.exists(), "{args:?} wrote {name}");
        }
    }
    // The aligned models of a multi-model file, likewise.
    let text = std::fs::read_to_string(&pdb).unwrap();
    let atoms: String = text
        .lines()
        .filter(|l| l.starts_with("ATOM"))
        .map(|l| format!("{l}\n"))
        .collect();
    let nmr = dir.join("nmr.pdb");
    std::fs::write(
        &nmr,
        format!("MODEL        1\n{atoms}ENDMDL\nMODEL        2\n{atoms}ENDMDL\nEND\n"),
    )
    .unwrap();
    let out = dir.join("models.cif");
    let args = [
        "superpose",
        "--ensemble",
        nmr.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--device=cpu",
    ];
    let (code, _, err) = rot(&args);
    assert_eq!(code, 2, "{args:?}: {err}");
    assert!(err.contains("models.cif") && err.contains("mmCIF"), "{err}");
    assert!(!out.exists(), "{args:?} wrote models.cif");
    for (input, name, first) in [
        (&pdb, "ok.pdb.gz", None),
        (&pdb, "ok.txt", Some("HEADER")),
        (&cif, "ok.cif", Some("data_5I55")),
    ] {
        let out = dir.join(name);
        let (i, o) = (input.to_str().unwrap(), out.to_str().unwrap());
        let mut args = vec!["transform", i, "-o", o];
        args.extend_from_slice(&rotation);
        let (code, _, err) = rot(&args);
        assert_eq!(code, 0, "{args:?}: {err}");
        if let Some(first) = first {
            assert!(std::fs::read_to_string(&out).unwrap().starts_with(first));
        }
    }
}

/// GRO velocities turn with the positions (the rotation only, no
/// translation), written as GROMACS writes them (the positions' width,
/// one decimal more); a line without velocities stays without, and the
/// box line is kept. They were once left in the old frame.
#[test]
fn gro_velocities_turn_with_the_positions() {
    let d = tmpdir("gro-vel");
    let gro = "water\n    2\n    1SOL     OW    1   0.126   1.624   1.679  0.1227 -0.0580  0.0434\n    1SOL    HW1    2   0.190   1.661   1.747\n   1.86206   1.86206   1.86206\n";
    let (code, out, err) = transform(
        &d,
        "v.gro",
        gro,
        &[
            "--rotation",
            "axis-angle:0.6,0,0.8,40",
            "--degrees",
            "--translate",
            "5,0,0",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let out = out.unwrap();
    let lines: Vec<&str> = out.lines().collect();
    // The f64 reference: Rodrigues' rotation about (0.6, 0, 0.8) by 40°.
    let (s, c) = 40f64.to_radians().sin_cos();
    let u = [0.6, 0.0, 0.8];
    let turn = |v: [f64; 3]| -> [f64; 3] {
        let dot = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
        let cross = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        [0, 1, 2].map(|k| v[k] * c + cross[k] * s + u[k] * dot * (1.0 - c))
    };
    let field = |l: &str, k: usize| -> f64 { l[20 + 8 * k..28 + 8 * k].trim().parse().unwrap() };
    let p = turn([0.126, 1.624, 1.679]);
    let v = turn([0.1227, -0.0580, 0.0434]);
    for k in 0..3 {
        // Å in the translation: 5 Å is 0.5 nm.
        let want = p[k] + if k == 0 { 0.5 } else { 0.0 };
        assert!((field(lines[2], k) - want).abs() <= 0.0005 + 1e-9, "{out}");
        assert!(
            (field(lines[2], 3 + k) - v[k]).abs() <= 0.00005 + 1e-9,
            "{out}"
        );
    }
    assert_eq!(lines[2].len(), 20 + 6 * 8, "{out}");
    assert_eq!(lines[3].len(), 20 + 3 * 8, "{out}");
    assert_eq!(lines[4], "   1.86206   1.86206   1.86206");
}

/// A PDB coordinate moved past its `%8.3f` field is refused naming the
/// field's range and what the user can do; the hint once said "write
/// mmCIF instead", which `transform` refuses (it keeps the input's format).
#[test]
fn a_pdb_coordinate_past_its_field_names_what_to_do() {
    let d = tmpdir("pdb-overflow");
    let pdb = format!("HEADER    X\n{ATOM1}\nEND\n");
    refused(
        &d,
        "far.pdb",
        &pdb,
        &["--rotation", "quat:0,0,0,1", "--translate", "20000,0,0"],
        Some(2),
        "does not fit the PDB %8.3f field (-999.999 to 9999.999 Å)",
    );
    let args = ["--rotation", "quat:0,0,0,1", "--translate", "20000,0,0"];
    let (_, _, err) = transform(&d, "far.pdb", &pdb, &args);
    assert!(
        err.contains("less far (--translate) or give it as mmCIF")
            && !err.contains("write mmCIF instead"),
        "{err}"
    );
}
