//! `rot random`, `rot mean`, `rot slerp` and `rot distance` end to end,
//! checked against rotcore computed here.

mod common;
use common::rot;
use rotcore::{Quaternion, RotationMetric, Vec3};
use std::f64::consts::PI;

fn parse_lines(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .map(|l| l.split(' ').map(|t| t.parse().expect("a number")).collect())
        .collect()
}

fn quat(v: &[f64]) -> Quaternion<f64> {
    Quaternion::try_new(v[0], v[1], v[2], v[3]).expect("unit quaternion")
}

#[test]
fn random_is_reproducible_and_uniform() {
    let (c, a, _) = rot(&["random", "--count", "2000", "--seed", "42"], "");
    assert_eq!(c, 0);
    let (_, b, _) = rot(&["random", "--count", "2000", "--seed", "42"], "");
    assert_eq!(a, b, "same seed, same lines");
    let (_, other, _) = rot(&["random", "--count", "2000", "--seed", "43"], "");
    assert_ne!(a, other);
    let qs: Vec<_> = parse_lines(&a).iter().map(|v| quat(v)).collect();
    assert_eq!(qs.len(), 2000);
    // E[θ] of a uniform rotation is π/2 + 2/π (density (1 − cos θ)/π);
    // the standard error of the mean of 2000 is 0.013.
    let mean: f64 = qs.iter().map(RotationMetric::magnitude).sum::<f64>() / 2000.0;
    assert!(
        (mean - (PI / 2.0 + 2.0 / PI)).abs() < 0.06,
        "mean angle {mean}"
    );
    // Every form is available, and it is the same stream.
    let (c, m, _) = rot(
        &["random", "--count", "3", "--seed", "42", "--to", "matrix"],
        "",
    );
    assert_eq!(c, 0);
    for (row, q) in parse_lines(&m).iter().zip(&qs) {
        let r = q.to_matrix().to_row_major();
        assert!(row.iter().zip(r).all(|(x, y)| (x - y).abs() < 4e-15));
    }
    let (c, e, _) = rot(
        &[
            "random",
            "--count",
            "2",
            "--seed",
            "42",
            "--to",
            "euler:ZYZ",
            "--degrees",
        ],
        "",
    );
    assert_eq!(c, 0);
    assert!(parse_lines(&e)
        .iter()
        .all(|v| v.len() == 3 && v.iter().all(|x| x.abs() <= 180.0)));
}

#[test]
fn mean_of_lines() {
    // The same rotation in two forms; its mean is itself.
    let (c, o, e) = rot(
        &["mean", "--from", "axis-angle", "--degrees"],
        "0 0 1 30\n0 0 1 30\n# comment\n\n0 0 1 30\n",
    );
    assert_eq!((c, e.as_str()), (0, ""));
    let v = &parse_lines(&o)[0];
    assert!(
        v[..3] == [0.0, 0.0, 1.0] && (v[3] - 30.0).abs() < 1e-12,
        "{o}"
    );
    // Weighted mean against the library.
    let qs = [
        Quaternion::exp(Vec3::new(0.1, 0.2, 0.0)),
        Quaternion::exp(Vec3::new(-0.3, 0.0, 0.4)),
        Quaternion::exp(Vec3::new(0.0, 0.5, 0.1)),
    ];
    let w = [1.0, 2.5, 0.5];
    let input: String = qs
        .iter()
        .zip(w)
        .map(|(q, w)| {
            let a = q.to_array();
            format!("{} {} {} {} {w}\n", a[0], a[1], a[2], a[3])
        })
        .collect();
    let (c, o, _) = rot(
        &["mean", "--from", "quat", "--weights", "--to", "quat"],
        &input,
    );
    assert_eq!(c, 0);
    let got = quat(&parse_lines(&o)[0]);
    let want = rotcore::chordal_mean(&qs, Some(&w)).unwrap().rotation;
    assert!(got.angle_between(&want) < 1e-15);
}

#[test]
fn mean_errors() {
    let (c, _, e) = rot(&["mean", "--from", "quat"], "0 0 0 1\n1 0 0 0\n");
    assert_eq!(c, 2);
    assert!(e.contains("not unique"), "{e}");
    let (c, _, e) = rot(
        &["mean", "--from", "quat", "--weights"],
        "0 0 0 1 1\n0 0 0 1 -2\n",
    );
    assert_eq!(c, 2);
    assert!(e.starts_with("line 2: "), "{e}");
    let (c, _, e) = rot(&["mean", "--from", "quat", "--weights"], "0 0 0 1\n");
    assert_eq!(c, 2);
    assert!(e.starts_with("line 1: "), "{e}");
    let (c, _, e) = rot(&["mean", "--from", "quat"], "0 0 0 1\n0 0 0 2\n");
    assert_eq!(c, 2);
    assert!(e.starts_with("line 2: "), "{e}");
    let (c, _, e) = rot(&["mean", "--from", "quat"], "");
    assert_eq!(c, 2);
    assert!(e.contains("no rotations"), "{e}");
}

#[test]
fn slerp_at_times() {
    let keys = "0 0 0 0\n1 0 0 90\n3 90 0 90\n";
    let (c, o, e) = rot(
        &[
            "slerp",
            "--from",
            "rotvec",
            "--degrees",
            "--at",
            "0,0.5,1,2,3",
        ],
        keys,
    );
    assert_eq!((c, e.as_str()), (0, ""));
    let got: Vec<_> = parse_lines(&o)
        .iter()
        .map(|v| Quaternion::exp(Vec3::new(v[0], v[1], v[2]) * PI / 180.0))
        .collect();
    let k = [
        Quaternion::IDENTITY,
        Quaternion::exp(Vec3::new(0.0, 0.0, PI / 2.0)),
        Quaternion::exp(Vec3::new(PI / 2.0, 0.0, PI / 2.0)),
    ];
    let want = [
        k[0],
        k[0].slerp(&k[1], 0.5),
        k[1],
        k[1].slerp(&k[2], 0.5),
        k[2],
    ];
    for (g, w) in got.iter().zip(&want) {
        assert!(g.angle_between(w) < 1e-14, "{g:?} vs {w:?}");
    }
    let (c, o, _) = rot(
        &[
            "slerp",
            "--from",
            "rotvec",
            "--degrees",
            "--to",
            "quat",
            "--at",
            "0.25",
        ],
        keys,
    );
    assert_eq!(c, 0);
    assert!(quat(&parse_lines(&o)[0]).angle_between(&k[0].slerp(&k[1], 0.25)) < 1e-15);
}

#[test]
fn slerp_errors() {
    let keys = "0 0 0 0\n1 0 0 1\n";
    let (c, _, e) = rot(&["slerp", "--from", "rotvec", "--at", "1.5"], keys);
    assert_eq!(c, 2);
    assert!(e.contains("outside"), "{e}");
    let (c, _, e) = rot(&["slerp", "--from", "rotvec", "--at", "-0.5"], keys);
    assert_eq!(c, 2);
    assert!(e.contains("outside"), "{e}");
    let (c, _, e) = rot(
        &["slerp", "--from", "rotvec", "--at", "0.5"],
        "0 0 0 0\n0 0 0 1\n",
    );
    assert_eq!(c, 2);
    assert!(e.starts_with("line 2: "), "{e}");
    let (c, _, e) = rot(
        &["slerp", "--from", "rotvec", "--at", "0.5"],
        "0 0 0 0\n1 0 0\n",
    );
    assert_eq!(c, 2);
    assert!(e.starts_with("line 2: "), "{e}");
    let (c, _, e) = rot(&["slerp", "--from", "rotvec", "--at", "0"], "0 0 0 0\n");
    assert_eq!(c, 2);
    assert!(e.contains("keyframe"), "{e}");
    let (c, _, _) = rot(&["slerp", "--from", "rotvec", "--at", "a"], keys);
    assert_eq!(c, 2);
}

#[test]
fn distance_between_pairs() {
    let (c, o, e) = rot(
        &["distance", "--from", "axis-angle", "--degrees"],
        "0 0 1 10 0 0 1 40\n1 0 0 170 -1 0 0 170\n0 0 1 0 1 0 0 180\n",
    );
    assert_eq!((c, e.as_str()), (0, ""));
    let d: Vec<f64> = o.lines().map(|l| l.parse().unwrap()).collect();
    assert!((d[0] - 30.0).abs() < 1e-12 && (d[1] - 20.0).abs() < 1e-12);
    assert!((d[2] - 180.0).abs() < 1e-12);
    let (c, o, _) = rot(&["distance", "--from", "quat"], "0 0 0 1 0 0 0 -1\n");
    assert_eq!((c, o.trim()), (0, "0"));
    let (c, _, e) = rot(
        &["distance", "--from", "quat"],
        "0 0 0 1 0 0 0 1\n0 0 0 1\n",
    );
    assert_eq!(c, 2);
    assert!(e.starts_with("line 2: "), "{e}");
    let (c, _, e) = rot(&["distance", "--from", "quat"], "0 0 0 1 0 0 0 3\n");
    assert_eq!(c, 2);
    assert!(e.starts_with("line 1: second rotation"), "{e}");
}
