//! `rot factorize` end to end.

mod common;
use common::rot;

fn nums(l: &str) -> Vec<f64> {
    l.split_whitespace().map(|t| t.parse().unwrap()).collect()
}

#[test]
fn euler_geometry_gives_both_settings() {
    let (code, out, err) = rot(
        &[
            "factorize",
            "--from",
            "diffractometer",
            "--geometry",
            "euler",
            "--degrees",
        ],
        "30 45 60\n",
    );
    assert_eq!(code, 0, "{err}");
    let lines: Vec<Vec<f64>> = out.lines().map(nums).collect();
    assert_eq!(lines.len(), 2);
    assert!(
        lines.iter().any(|v| (v[0] - 30.0).abs() < 1e-9
            && (v[1] - 45.0).abs() < 1e-9
            && (v[2] - 60.0).abs() < 1e-9),
        "{out}"
    );
    assert!(lines.iter().any(|v| (v[1] + 45.0).abs() < 1e-9), "{out}");
}

/// Kappa geometry at α = 50°, diffractometer targets in degrees.
const KAPPA50: [&str; 8] = [
    "factorize",
    "--from",
    "diffractometer",
    "--geometry",
    "kappa",
    "--alpha",
    "50",
    "--degrees",
];

#[test]
fn kappa_geometry_and_reach() {
    // χ = 90° is reachable at α = 50°: two kappa settings, κ = ±134.76°.
    let (code, out, err) = rot(&KAPPA50, "0 90 0\n");
    assert_eq!(code, 0, "{err}");
    let lines: Vec<Vec<f64>> = out.lines().map(nums).collect();
    assert_eq!(lines.len(), 2);
    let k = rotcore::Kappa::try_new(50f64.to_radians()).unwrap();
    let want = rotcore::Diffractometer::try_new(0.0, 90f64.to_radians(), 0.0)
        .unwrap()
        .to_rotation();
    for v in &lines {
        assert!((v[1].abs() - 134.7559).abs() < 1e-3, "{out}");
        // Each printed setting (ω_κ κ φ_κ) reaches the target.
        let r = k.rotation_at(v[0].to_radians(), v[1].to_radians(), v[2].to_radians());
        assert!(r.matrix().max_abs_diff(want.matrix()) < 1e-12, "{v:?}");
    }
    // χ = 120° is not (|χ| ≤ 2α = 100°): exit 2 (bad input) with the reason.
    let (code, out, err) = rot(&KAPPA50, "0 120 0\n");
    assert_eq!(code, 2);
    assert!(out.is_empty());
    assert!(err.contains("exceeds twice the kappa tilt"), "{err}");
}

#[test]
fn explicit_axes_solutions_reproduce_the_target() {
    use rotcore::goniometer::rotation_about_axis;
    use rotcore::Vec3;
    let axes = "0,0,1;0,0.6,0.8;1,0,0";
    let a = [
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.0, 0.6, 0.8),
        Vec3::new(1.0, 0.0, 0.0),
    ];
    let target = rotation_about_axis(a[2], 0.4)
        * rotation_about_axis(a[1], 1.1)
        * rotation_about_axis(a[0], -0.7);
    let text: Vec<String> = target
        .matrix()
        .to_row_major()
        .iter()
        .map(|x| format!("{x}"))
        .collect();
    let (code, out, err) = rot(
        &["factorize", "--from", "matrix", "--axes", axes],
        &format!("{}\n", text.join(" ")),
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().count(), 2, "{out}");
    for l in out.lines() {
        let t = nums(l);
        let r = rotation_about_axis(a[2], t[2])
            * rotation_about_axis(a[1], t[1])
            * rotation_about_axis(a[0], t[0]);
        assert!(r.matrix().max_abs_diff(target.matrix()) < 1e-12, "{l}");
    }
    // Unreachable: a1 = a3 = z, a2 tilted 20° from z; a 60° tilt of z.
    let (code, _, err) = rot(
        &[
            "factorize",
            "--from",
            "axis-angle",
            "--degrees",
            "--axes",
            "0,0,1;0.3420201433256687,0,0.9396926207859084;0,0,1",
        ],
        "1 0 0 60\n",
    );
    assert_eq!(code, 2);
    assert!(err.contains("no solution"), "{err}");
    // A family: a1 = a3 = z, a2 = x, target about z.
    let (code, out, err) = rot(
        &[
            "factorize",
            "--from",
            "axis-angle",
            "--degrees",
            "--axes",
            "0,0,1;1,0,0;0,0,1",
        ],
        "0 0 1 40\n",
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().count(), 1);
    assert!(
        err.contains("one-parameter family") && err.contains("theta1 + theta3 = 40"),
        "{err}"
    );
}

#[test]
fn unreachable_lines_are_reported_and_later_lines_still_solved() {
    // χ = 120° is out of reach at α = 50°; the lines around it are not.
    let (code, out, err) = rot(&KAPPA50, "0 90 0\n0 120 0\n# comment\n0 60 0\n");
    assert_eq!(code, 2, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    let groups: Vec<&[&str]> = lines.split(|l| l.is_empty()).collect();
    assert_eq!(groups.len(), 3, "{out:?}");
    assert_eq!(groups[0].len(), 2);
    assert!(
        groups[1].is_empty(),
        "the unreachable target leaves its group empty"
    );
    assert_eq!(groups[2].len(), 2);
    assert!(
        err.contains("line 2: ") && err.contains("exceeds twice the kappa tilt"),
        "{err}"
    );
    assert!(
        !err.contains("line 1:") && !err.contains("line 4:"),
        "{err}"
    );
}

#[test]
fn at_the_edge_of_reach_one_solution_and_a_note() {
    // χ = 2α exactly: the two kappa settings are one.
    let (code, out, err) = rot(&KAPPA50, "0 100 0\n");
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().count(), 1, "{out}");
    assert!(err.contains("coincide"), "{err}");
    let v = nums(out.lines().next().unwrap());
    assert!((v[1].abs() - 180.0).abs() < 1e-9, "{v:?}");
}
