//! Every `--json` report of `rot` is one line that serde_json reads back,
//! with its fixed keys in their fixed order, numbers printed as Rust's
//! `{}` of their value (no exponent, `2` not `2.0`, `0` for ±0) and
//! strings escaped (a `--reference-file` path with a quote, a backslash
//! and control characters reads back as the same path); the values agree
//! with testkit's SVD fit.

mod common;

use common::{protein_pdb, rot, tmpdir};
use rottraj::Frame;
use serde_json::Value;
use std::path::Path;
use testkit::kabsch;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Runs `rot args`, expects status 0 and one line of output per report.
fn ok(args: &[&str]) -> String {
    let (code, out, err) = rot(args, "");
    assert_eq!(code, 0, "{args:?}: {err}");
    assert!(out.ends_with('\n'), "{out}");
    out
}

/// Checks that the object `v` has exactly `keys`.
fn has_keys(v: &Value, keys: &[&str]) {
    let obj = v
        .as_object()
        .unwrap_or_else(|| panic!("not an object: {v}"));
    let mut got: Vec<&str> = obj.keys().map(String::as_str).collect();
    let mut want = keys.to_vec();
    got.sort_unstable();
    want.sort_unstable();
    assert_eq!(got, want, "{v}");
}

/// Checks that the first `"key": ` of each of `keys` comes in that order.
fn in_order(text: &str, keys: &[&str]) {
    let at: Vec<usize> = keys
        .iter()
        .map(|k| {
            text.find(&format!("\"{k}\": "))
                .unwrap_or_else(|| panic!("{k}: {text}"))
        })
        .collect();
    assert!(
        at.windows(2).all(|w| w[0] < w[1]),
        "key order {keys:?}: {text}"
    );
}

/// Parses one JSON line whose object has exactly `keys`, in that order.
fn parsed(line: &str, keys: &[&str]) -> Value {
    let v: Value = serde_json::from_str(line).unwrap_or_else(|e| panic!("{e}: {line}"));
    has_keys(&v, keys);
    in_order(line, keys);
    v
}

/// Every number of a JSON text, as written.
fn number_tokens(text: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let (b, mut i, mut in_string) = (text.as_bytes(), 0, false);
    while i < b.len() {
        match b[i] {
            b'\\' if in_string => i += 1,
            b'"' => in_string = !in_string,
            c if !in_string && (c == b'-' || c.is_ascii_digit()) => {
                let j = (i..b.len())
                    .find(|&j| !matches!(b[j], b'-' | b'+' | b'.' | b'e' | b'E' | b'0'..=b'9'))
                    .unwrap_or(b.len());
                out.push(&text[i..j]);
                i = j - 1;
            }
            _ => {}
        }
        i += 1;
    }
    out
}

/// Every `,` and `:` outside strings is followed by one space (`", "`
/// between items, `": "` after a key), and the text is one line.
fn assert_spaced(text: &str) {
    let (b, mut in_string, mut i) = (text.trim_end().as_bytes(), false, 0);
    assert!(!text.trim_end().contains('\n'), "{text}");
    while i < b.len() {
        match b[i] {
            b'\\' if in_string => i += 1,
            b'"' => in_string = !in_string,
            b',' | b':' if !in_string => {
                assert!(
                    b.get(i + 1) == Some(&b' ') && b.get(i + 2) != Some(&b' '),
                    "{text}"
                );
            }
            b' ' if !in_string => assert!(matches!(b[i - 1], b',' | b':'), "{text}"),
            _ => {}
        }
        i += 1;
    }
}

/// Each number is Rust's `{}` of the f64 it reads as (`0` for ±0), or of
/// the f32 it reads as (frame times).
fn assert_rust_numbers(text: &str) {
    assert_spaced(text);
    for t in number_tokens(text) {
        let x: f64 = t.parse().unwrap();
        let f64_text = if x == 0.0 {
            "0".to_owned()
        } else {
            x.to_string()
        };
        let f32_text = t.parse::<f32>().unwrap().to_string();
        assert!(
            t == f64_text || t == f32_text,
            "{t} is not Rust's {{}}: {text}"
        );
    }
}

/// The CA coordinates of model `k` (from 0) of a `protein_pdb` text.
fn ca_atoms(pdb: &str, k: usize) -> Vec<[f64; 3]> {
    let models: Vec<&str> = pdb.split("MODEL ").filter(|m| m.contains("ATOM")).collect();
    let model = models.get(k).copied().unwrap_or(pdb);
    model
        .lines()
        .filter(|l| l.starts_with("ATOM") && &l[12..16] == " CA ")
        .map(|l| [30, 38, 46].map(|a| l[a..a + 8].trim().parse().unwrap()))
        .collect()
}

/// Model k is model 0 turned by k × 20° about z, shifted, with a little
/// noise on every atom.
fn shift(k: usize, atom: usize) -> [f64; 3] {
    let a = (k as f64) * 20f64.to_radians();
    let noise = ((atom * 7919 + k * 104_729) % 97) as f64 / 97.0 - 0.5;
    let x = 8.0 * ((atom as f64) * 1.7).cos();
    let y = 8.0 * ((atom as f64) * 1.7).sin();
    [
        x * a.cos() - y * a.sin() - x + 2.0 * k as f64 + 0.05 * noise,
        x * a.sin() + y * a.cos() - y - (k as f64) + 0.03 * noise,
        0.5 * k as f64 - 0.04 * noise,
    ]
}

#[test]
fn structure_reports_read_back_with_fixed_keys_and_the_svd_values() {
    let dir = tmpdir("json-reports");
    let ens = protein_pdb(3, 12, shift);
    let (a, b) = (
        protein_pdb(1, 12, |_, i| shift(0, i)),
        protein_pdb(1, 12, |_, i| shift(2, i)),
    );
    let (pa, pb, pe) = (dir.join("a.pdb"), dir.join("b.pdb"), dir.join("ens.pdb"));
    std::fs::write(&pa, &a).unwrap();
    std::fs::write(&pb, &b).unwrap();
    std::fs::write(&pe, &ens).unwrap();

    // superpose A B: the SVD fit of the CA atoms.
    let out = ok(&["superpose", s(&pa), s(&pb), "--json"]);
    let v = parsed(
        out.trim_end(),
        &["rmsd", "atoms", "rotation", "translation", "kept"],
    );
    has_keys(&v["rotation"], &["quat", "matrix"]);
    in_order(&out, &["rotation", "quat", "matrix", "translation"]);
    assert_rust_numbers(&out);
    let (x, y) = (ca_atoms(&a, 0), ca_atoms(&b, 0));
    let (r, t, want) = kabsch(&x, &y, None);
    assert!((v["rmsd"].as_f64().unwrap() - want).abs() < 1e-9, "{out}");
    assert_eq!(v["atoms"], 12);
    assert_eq!(v["kept"], 12);
    for i in 0..3 {
        assert!(
            (v["translation"][i].as_f64().unwrap() - t[i]).abs() < 1e-6,
            "{out}"
        );
        for j in 0..3 {
            let m = v["rotation"]["matrix"][i][j].as_f64().unwrap();
            assert!((m - r[(i, j)]).abs() < 1e-9, "{out}");
        }
    }
    // A structure onto itself: exact zeros are written `0`.
    let out = ok(&["superpose", s(&pa), s(&pa), "--select", "all", "--json"]);
    assert_rust_numbers(&out);
    assert!(!out.contains("-0,") && !out.contains(".0,"), "{out}");

    // superpose --ensemble: one row a model, each the SVD RMSD onto model 1.
    let out = ok(&[
        "superpose",
        "--ensemble",
        s(&pe),
        "--device",
        "cpu",
        "--json",
    ]);
    let v = parsed(out.trim_end(), &["reference", "models"]);
    assert_rust_numbers(&out);
    assert_eq!(v["reference"], 1);
    in_order(&out, &["reference", "models", "model", "rmsd", "atoms"]);
    for (k, row) in v["models"].as_array().unwrap().iter().enumerate() {
        has_keys(row, &["model", "rmsd", "atoms"]);
        assert_eq!(row["model"], k + 1);
        let (_, _, want) = kabsch(&ca_atoms(&ens, k), &ca_atoms(&ens, 0), None);
        assert!(
            (row["rmsd"].as_f64().unwrap() - want).abs() < 1e-4,
            "{row} vs {want}"
        );
    }

    // rmsd-matrix: "models", "atoms", "rmsd" (symmetric, the SVD RMSDs).
    let out = ok(&["rmsd-matrix", s(&pe), "--device", "cpu", "--json"]);
    let v = parsed(out.trim_end(), &["models", "atoms", "rmsd"]);
    assert_rust_numbers(&out);
    assert_eq!(v["models"], serde_json::json!([1, 2, 3]));
    assert_eq!(v["atoms"], 12);
    for i in 0..3 {
        for j in 0..3 {
            let (_, _, want) = kabsch(&ca_atoms(&ens, i), &ca_atoms(&ens, j), None);
            let got = v["rmsd"][i][j].as_f64().unwrap();
            assert!((got - want).abs() < 1e-4, "{i} {j}: {got} vs {want}");
        }
    }
}

#[test]
fn symop_reports_read_back_with_fixed_keys() {
    let out = ok(&["symop", "-y,x-y,z+1/3", "y,x,-z", "--group", "--json"]);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 3, "{out}");
    lines.iter().for_each(|l| assert_spaced(l));
    let op_keys = [
        "triplet",
        "rotation",
        "translation",
        "type",
        "axis",
        "sense",
        "intrinsic",
        "location",
        "symbol",
    ];
    let v = parsed(lines[0], &op_keys);
    assert_eq!(v["translation"][2].as_f64(), Some(1.0 / 3.0));
    assert_eq!(v["sense"], "+");
    let v = parsed(lines[1], &op_keys);
    assert_eq!(v["sense"], Value::Null);
    // Fractions keep their point: `0.0`.
    assert!(
        lines[1].contains("\"translation\": [0.0, 0.0, 0.0]"),
        "{}",
        lines[1]
    );
    let g = parsed(
        lines[2],
        &[
            "order",
            "point_group",
            "point_group_order",
            "crystal_system",
            "centring_translations",
            "centrosymmetric",
            "operators",
        ],
    );
    // 3₁ and a 2 along [110] generate P3₁12's 6 operators modulo the lattice.
    assert_eq!(g["order"], 6);
    assert_eq!(g["operators"].as_array().unwrap().len(), 6);
    assert_eq!(g["centrosymmetric"], false);
}

#[test]
fn trajectory_report_escapes_the_reference_path() {
    let dir = tmpdir("json-reports-traj");
    // 6 CA atoms, 3 frames: frame k shifted by k Å along x.
    let base: Vec<[f64; 3]> = (0..6)
        .map(|i| {
            let a = i as f64;
            [10.0 + 3.0 * a.cos(), 12.0 + 3.0 * a.sin(), 8.0 + 1.5 * a]
        })
        .collect();
    let mut gro = String::from("json test\n6\n");
    let mut pdb = String::new();
    for (i, p) in base.iter().enumerate() {
        gro += &format!(
            "{:>5}{:<5}{:>5}{:>5}{:8.3}{:8.3}{:8.3}\n",
            i + 1,
            "ALA",
            "CA",
            i + 1,
            p[0] / 10.0,
            p[1] / 10.0,
            p[2] / 10.0
        );
        pdb += &format!(
            "ATOM  {:>5}  CA  ALA  {:>4}    {:8.3}{:8.3}{:8.3}  1.00  0.00           C\n",
            i + 1,
            i + 1,
            p[0],
            p[1] + 0.1 * (i % 2) as f64,
            p[2]
        );
    }
    let top = dir.join("top.gro");
    std::fs::write(&top, gro + "   5.00000   5.00000   5.00000\n").unwrap();
    let traj = dir.join("md.xtc");
    let mut w = rottraj::create(&traj).unwrap();
    for k in 0..3 {
        let pos = base
            .iter()
            .map(|p| [(p[0] + k as f64) as f32, p[1] as f32, p[2] as f32])
            .collect();
        let mut f = Frame::new(pos);
        f.time = 0.1 * k as f64;
        w.write_frame(&f).unwrap();
    }
    w.finish().unwrap();
    let reference = dir.join("ref \"q\" back\\slash\ttab\u{1}.pdb");
    std::fs::write(&reference, pdb + "END\n").unwrap();
    let args = [
        "superpose",
        "--ensemble",
        s(&traj),
        "--top",
        s(&top),
        "--reference-file",
        s(&reference),
        "--device",
        "cpu",
        "--json",
    ];
    let out = ok(&args);
    assert_eq!(out.lines().count(), 1, "{out}");
    assert!(!out.trim_end().chars().any(char::is_control), "{out}");
    assert!(
        out.contains("\\\"q\\\" back\\\\slash\\u0009tab\\u0001.pdb"),
        "{out}"
    );
    let v = parsed(out.trim_end(), &["reference", "atoms", "frames"]);
    assert_eq!(v["reference"], s(&reference));
    assert_eq!(v["atoms"], 6);
    in_order(
        &out,
        &["reference", "atoms", "frames", "frame", "time", "rmsd"],
    );
    assert_rust_numbers(&out);
    for (k, row) in v["frames"].as_array().unwrap().iter().enumerate() {
        has_keys(row, &["frame", "time", "rmsd"]);
        assert_eq!(row["frame"], k);
        // XTC stores f32 times: written as the f32's shortest digits.
        let time = ((0.1 * k as f64) as f32).to_string();
        assert!(out.contains(&format!("\"time\": {time}, ")), "{out}");
        assert!(row["rmsd"].as_f64().unwrap() < 0.1, "{row}");
    }
}
