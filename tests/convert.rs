//! `rot convert` end to end: every form to every other and back, edge
//! cases, degrees, error lines and exit codes.

mod common;
use common::rot;

fn quats(text: &str) -> Vec<[f64; 4]> {
    text.lines()
        .map(|l| {
            let v: Vec<f64> = l.split(' ').map(|t| t.parse().expect("a number")).collect();
            assert_eq!(v.len(), 4, "{l}");
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

/// Same rotation up to the sign of q.
fn same(a: [f64; 4], b: [f64; 4], tol: f64) -> bool {
    let d = |s: f64| (0..4).all(|i| (a[i] - s * b[i]).abs() <= tol);
    d(1.0) || d(-1.0)
}

fn random_quats(n: usize, seed: u64) -> Vec<[f64; 4]> {
    let mut g = common::SplitMix64(seed);
    (0..n).map(|_| g.unit_quaternion()).collect()
}

fn lines(qs: &[[f64; 4]]) -> String {
    qs.iter()
        .map(|q| format!("{} {} {} {}\n", q[0], q[1], q[2], q[3]))
        .collect()
}

const FORMS: [&str; 13] = [
    "matrix",
    "quat",
    "axis-angle",
    "rotvec",
    "gibbs",
    "mrp",
    "diffractometer",
    "pqr",
    "euler:xyz",
    "euler:ZYX",
    "euler:zyz",
    "euler:XZX",
    "euler:yxy",
];

/// Edge cases of docs/SPEC.md §8 that every form holds (no half-turn: Gibbs
/// cannot): identity, tiny angle, near π, gimbal-locked Euler settings.
fn edge_quats() -> Vec<[f64; 4]> {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let near_pi = (1e-7f64 / 2.0).sin();
    vec![
        [0.0, 0.0, 0.0, 1.0],
        [1e-9, 0.0, 0.0, 1.0],
        [0.0, (1.0 - near_pi * near_pi).sqrt(), 0.0, near_pi],
        [0.0, h, 0.0, h], // 90° about Y: lock for xyz/ZYX
        [0.0, 0.0, h, h], // about Z: lock for zyz
        [0.6, 0.0, 0.0, 0.8],
    ]
}

#[test]
fn every_form_to_every_other_and_back() {
    let mut qs = random_quats(40, 11);
    qs.extend(edge_quats());
    let input = lines(&qs);
    // Each form's text from the quaternions.
    let mut texts = Vec::new();
    for f in FORMS {
        let (code, out, err) = rot(&["convert", "--from", "quat", "--to", f], &input);
        assert_eq!(code, 0, "quat -> {f}: {err}");
        assert_eq!(out.lines().count(), qs.len(), "{f}");
        texts.push(out);
    }
    for (a, text) in FORMS.iter().zip(&texts) {
        for b in FORMS {
            let (code, out, err) = rot(&["convert", "--from", a, "--to", b], text);
            assert_eq!(code, 0, "{a} -> {b}: {err}");
            let (code, back, err) = rot(&["convert", "--from", b, "--to", "quat"], &out);
            assert_eq!(code, 0, "{b} -> quat: {err}");
            // pqr loses accuracy where a component of q is tiny (its
            // conditioning, docs/SPEC.md §4); everything else is near f64 rounding.
            let tol = if *a == "pqr" || b == "pqr" {
                1e-7
            } else {
                1e-12
            };
            for (i, (q, r)) in qs.iter().zip(quats(&back)).enumerate() {
                assert!(
                    same(*q, r, tol),
                    "{a} -> {b} -> quat, line {}: {q:?} vs {r:?}",
                    i + 1
                );
            }
            // Canonical quaternion output: ρ ≥ 0.
            assert!(quats(&back).iter().all(|q| q[3] >= 0.0));
        }
    }
}

#[test]
fn euler_sequences_all_round_trip_and_match_scipy_conventions() {
    let qs = random_quats(20, 5);
    let input = lines(&qs);
    for seq in [
        "xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz",
    ] {
        for s in [seq.to_owned(), seq.to_uppercase()] {
            let form = format!("euler:{s}");
            let (code, out, err) = rot(&["convert", "--from", "quat", "--to", &form], &input);
            assert_eq!(code, 0, "{err}");
            let (_, back, _) = rot(&["convert", "--from", &form, "--to", "quat"], &out);
            for (q, r) in qs.iter().zip(quats(&back)) {
                assert!(same(*q, r, 1e-12), "{form}");
            }
        }
    }
    // Extrinsic xyz (a, b, c) is Rz(c) Ry(b) Rx(a); intrinsic XYZ (a, b, c)
    // is Rx(a) Ry(b) Rz(c). 90° about x then 90° about the fixed z takes
    // the y axis to z then stays on z; checked through the matrix.
    let (_, m, _) = rot(
        &[
            "convert",
            "--from",
            "euler:xyz",
            "--to",
            "matrix",
            "--degrees",
        ],
        "90 0 90\n",
    );
    let m: Vec<f64> = m.split_whitespace().map(|t| t.parse().unwrap()).collect();
    // Rz(90) Rx(90) = [[0,0,1],[1,0,0],[0,1,0]]
    let want = [0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    assert!(
        m.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-15),
        "{m:?}"
    );
    let (_, m2, _) = rot(
        &[
            "convert",
            "--from",
            "euler:XYZ",
            "--to",
            "matrix",
            "--degrees",
        ],
        "90 0 90\n",
    );
    let m2: Vec<f64> = m2.split_whitespace().map(|t| t.parse().unwrap()).collect();
    // Rx(90) Rz(90) = [[0,-1,0],[0,0,-1],[1,0,0]]
    let want2 = [0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0];
    assert!(
        m2.iter().zip(want2).all(|(a, b)| (a - b).abs() < 1e-15),
        "{m2:?}"
    );
}

#[test]
fn degrees_and_worked_examples() {
    let (code, out, _) = rot(
        &[
            "convert",
            "--from",
            "gibbs",
            "--to",
            "axis-angle",
            "--degrees",
        ],
        "1 0 0\n1,1,1\n",
    );
    assert_eq!(code, 0);
    let rows: Vec<Vec<f64>> = out
        .lines()
        .map(|l| l.split(' ').map(|t| t.parse().unwrap()).collect())
        .collect();
    assert!((rows[0][3] - 90.0).abs() < 1e-12 && (rows[0][0] - 1.0).abs() < 1e-15);
    assert!((rows[1][3] - 120.0).abs() < 1e-12);
    let (_, rad, _) = rot(
        &["convert", "--from", "gibbs", "--to", "axis-angle"],
        "1 0 0\n",
    );
    let theta: f64 = rad.split(' ').nth(3).unwrap().trim().parse().unwrap();
    assert!((theta - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    // Diffractometer: ω χ φ in degrees round trip.
    let (_, q, _) = rot(
        &[
            "convert",
            "--from",
            "diffractometer",
            "--to",
            "quat",
            "--degrees",
        ],
        "30 45 60\n",
    );
    let (_, d, _) = rot(
        &[
            "convert",
            "--from",
            "quat",
            "--to",
            "diffractometer",
            "--degrees",
        ],
        &q,
    );
    let d: Vec<f64> = d.split_whitespace().map(|t| t.parse().unwrap()).collect();
    assert!(
        (d[0] - 30.0).abs() < 1e-9 && (d[1] - 45.0).abs() < 1e-9 && (d[2] - 60.0).abs() < 1e-9,
        "{d:?}"
    );
}

#[test]
fn comments_blank_lines_separators_and_shortest_numbers() {
    let (code, out, _) = rot(
        &["convert", "--from", "quat", "--to", "quat"],
        "# header\n\n0,0,0,1\n0\t0\t0\t-1\n",
    );
    assert_eq!(code, 0);
    assert_eq!(out, "0 0 0 1\n0 0 0 1\n");
}

#[test]
fn gimbal_lock_is_reported_once_per_line_and_is_not_an_error() {
    let (code, out, err) = rot(
        &[
            "convert",
            "--from",
            "euler:zyz",
            "--to",
            "euler:xyz",
            "--degrees",
        ],
        "0 90 0\n10 0 20\n",
    );
    assert_eq!(code, 0);
    assert_eq!(out.lines().count(), 2);
    let locks: Vec<&str> = err.lines().filter(|l| l.contains("gimbal lock")).collect();
    assert_eq!(locks.len(), 1, "{err}");
    assert!(
        locks[0].starts_with("line 1:") && locks[0].contains("xyz"),
        "{err}"
    );
    let (_, _, err) = rot(
        &[
            "convert",
            "--from",
            "euler:zyz",
            "--to",
            "euler:zyz",
            "--degrees",
        ],
        "10 0 20\n",
    );
    assert!(err.starts_with("line 1: gimbal lock"), "{err}");
    let value: f64 = err
        .split("first + third = ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((value - 30.0).abs() < 1e-9, "{err}");
}

#[test]
fn bad_lines_stop_with_status_2_and_say_what_is_wrong() {
    let cases: [(&[&str], &str, &str); 7] = [
        (
            &["--from", "quat", "--to", "matrix"],
            "0 0 0 1\n0 0 x 1\n0 0 0 1\n",
            "line 2: \"x\" is not a number",
        ),
        (
            &["--from", "quat", "--to", "matrix"],
            "0 0 1\n",
            "line 1: expected 4 values for quat, found 3",
        ),
        (
            &["--from", "quat", "--to", "matrix"],
            "0 0 0 2\n",
            "must be unit",
        ),
        (
            &["--from", "matrix", "--to", "quat"],
            "1 0 0 0 1 0 0 0 1.001\n",
            "not orthogonal",
        ),
        (
            &["--from", "matrix", "--to", "quat"],
            "-1 0 0 0 -1 0 0 0 -1\n",
            "improper",
        ),
        (
            &["--from", "pqr", "--to", "quat"],
            "1 1 1.5 ++++\n",
            "outside the tetrahedron",
        ),
        (
            &["--from", "quat", "--to", "gibbs"],
            "1 0 0 0\n",
            "half-turn",
        ),
    ];
    for (args, input, want) in cases {
        let mut a = vec!["convert"];
        a.extend_from_slice(args);
        let (code, out, err) = rot(&a, input);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err:?} lacks {want:?}");
        // Nothing after the bad line is written.
        if want.starts_with("line 2") {
            assert_eq!(out.lines().count(), 1, "{out}");
        } else {
            assert!(out.is_empty(), "{out}");
        }
    }
    // --orthonormalize accepts a noisy matrix (4 significant digits).
    let (code, out, err) = rot(
        &[
            "convert",
            "--from",
            "matrix",
            "--to",
            "axis-angle",
            "--orthonormalize",
            "--degrees",
        ],
        "0.7071 -0.7071 0 0.7071 0.7071 0 0 0 1\n",
    );
    assert_eq!(code, 0, "{err}");
    let v: Vec<f64> = out.split_whitespace().map(|t| t.parse().unwrap()).collect();
    assert!(
        (v[3] - 45.0).abs() < 1e-9 && (v[2] - 1.0).abs() < 1e-12,
        "{v:?}"
    );
    // Unknown forms are refused by the argument parser.
    let (code, _, err) = rot(&["convert", "--from", "euler:xxy", "--to", "quat"], "");
    assert_ne!(code, 0);
    assert!(err.contains("Euler sequence"), "{err}");
}

#[test]
fn orthonormalize_refuses_improper_singular_and_far_matrices() {
    let args = [
        "convert",
        "--from",
        "matrix",
        "--to",
        "quat",
        "--orthonormalize",
    ];
    for (m, why) in [
        ("1 0 0 0 1 0 0 0 -1", "determinant -1"),
        ("1 0 0 0 1 0 0 0 0", "determinant 0"),
        (
            "2 0 0 0 1 0 0 0 1",
            "far from orthogonal: max |MᵀM − I| = 3",
        ),
        ("0.9 0.1 0 -0.1 0.9 0 0 0 1", "far from orthogonal"),
    ] {
        let (code, out, err) = rot(&args, &format!("{m}\n"));
        assert_eq!(code, 2, "{m}: {out}");
        assert!(err.contains(why), "{m}: {err}");
    }
    // A 5-decimal MTRIX-style matrix (a 30° turn about z) is projected.
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let m = format!("{c:.5} {:.5} 0 {s:.5} {c:.5} 0 0 0 1", -s);
    let (code, out, err) = rot(&args, &format!("{m}\n"));
    assert_eq!(code, 0, "{err}");
    let q = quats(&out)[0];
    let want = [0.0, 0.0, 15f64.to_radians().sin(), 15f64.to_radians().cos()];
    assert!(same(q, want, 1e-5), "{q:?}");
}

#[test]
fn transform_takes_orthonormalize_for_a_few_decimal_matrix() {
    let d = std::env::temp_dir().join(format!("rot-ortho-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let inp = d.join("in.xyz");
    std::fs::write(&inp, "1\nx\nC 10.000 0.000 0.000\n").unwrap();
    let m = "matrix:0.86603,-0.5,0,0.5,0.86603,0,0,0,1";
    let base = [
        "transform",
        inp.to_str().unwrap(),
        "-o",
        "-",
        "--device=cpu",
        "--rotation",
        m,
    ];
    let (code, _, err) = rot(&base, "");
    assert_eq!(
        code, 2,
        "without --orthonormalize the 5-decimal matrix is refused"
    );
    assert!(err.contains("orthogonal"), "{err}");
    let mut with = base.to_vec();
    with.push("--orthonormalize");
    let (code, out, err) = rot(&with, "");
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().nth(2).unwrap(), "C 8.660 5.000 0.000");
    let _ = std::fs::remove_dir_all(&d);
}
