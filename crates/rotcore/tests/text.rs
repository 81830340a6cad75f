//! Text forms (`Display`, `FromStr` for `EulerSequence`), the axis and sign
//! parsers, and the degrees constructors.

use rotcore::{
    Axis, AxisAngle, DiamondS, DiamondT, Diffractometer, EulerAngleSpec, EulerAngles, EulerFrame,
    EulerSequence, GibbsVector, Handedness, Matrix4, Mrp, Orthogonal3, Pqr, Quaternion,
    RigidTransform, Rotation3, RotationError, RotationVector, Sign, Vec3,
};

/// The numbers in a printed value, in order.
fn numbers(s: &str) -> Vec<f64> {
    s.split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))
        .filter_map(|w| w.parse().ok())
        .collect()
}

#[test]
fn matrices_print_rows_in_order_aligned() {
    let q = Quaternion::try_from_unnormalized(0.3f64, -0.5, 0.7, 0.4).unwrap();
    let r = q.to_rotation();
    for (text, tol) in [
        (format!("{r}"), 0.0),
        (format!("{:.4}", r), 5e-5),
        (format!("{}", r.matrix()), 0.0),
    ] {
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3, "{text}");
        // Aligned: every row has the same width, columns end at the same place.
        assert!(
            lines
                .iter()
                .all(|l| l.chars().count() == lines[0].chars().count()),
            "{text}"
        );
        let got = numbers(&text);
        let want = r.matrix().to_row_major();
        assert_eq!(got.len(), 9);
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() <= tol, "{g} vs {w} in\n{text}");
        }
    }
    // Right-aligned columns two spaces apart: the widest entry of the first column
    // starts right after the bracket.
    let text = format!("{r}");
    assert!(text.lines().any(|l| !l[1..].starts_with(' ')), "{text}");
    // The other matrix forms print the same way: an improper orthogonal matrix (three
    // rows) and Diamond's 4×4 S and T (four rows), every entry in row order.
    let o = Orthogonal3::from_rotation(&r, Handedness::Improper);
    let s4 = DiamondS::from_quaternion(q);
    let t4 = DiamondT::from_quaternion(q);
    for (text, want) in [
        (o.to_string(), o.matrix().to_row_major().to_vec()),
        (s4.to_string(), s4.matrix().m.concat()),
        (t4.to_string(), t4.matrix().m.concat()),
    ] {
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len() * lines.len(), want.len(), "{text}");
        assert!(
            lines
                .iter()
                .all(|l| l.chars().count() == lines[0].chars().count()),
            "{text}"
        );
        assert_eq!(numbers(&text), want, "{text}");
    }
    // A cell longer than the 48-byte buffer: the rows are printed unaligned, in full.
    let text = format!("{r:.60}");
    assert_eq!(text.lines().count(), 3, "{text}");
    let got = numbers(&text);
    assert_eq!(got.len(), 9, "{text}");
    for (g, w) in got.iter().zip(r.matrix().to_row_major()) {
        assert_eq!(*g, w, "{text}");
    }
    let m4 = RigidTransform::new(q, Vec3::new(10.0, -200.5, 3.0)).to_matrix4();
    let text = format!("{m4:.3}");
    assert_eq!(text.lines().count(), 4);
    assert_eq!(numbers(&text)[3], 10.0);
    assert!(text.lines().last().unwrap().ends_with("1.000]"), "{text}");
    let _ = Matrix4::<f32>::IDENTITY.to_string();
}

#[test]
fn forms_print_their_numbers_scalar_last_and_angles_in_degrees() {
    let h = 0.5f64.sqrt();
    let q = Quaternion::try_new(0.0, 0.0, h, h).unwrap();
    assert_eq!(
        format!("{q:.4}"),
        "(λ, μ, ν, ρ) = (0.0000, 0.0000, 0.7071, 0.7071)"
    );
    let a = AxisAngle::try_from_degrees(Vec3::new(0.0, 0.0, 2.0), 90.0).unwrap();
    assert_eq!(format!("{a:.1}"), "90.0° about (0.0, 0.0, 1.0)");
    let e = EulerAngles::try_from_degrees("ZYX".parse().unwrap(), [30.0, 20.0, 10.0]).unwrap();
    assert_eq!(format!("{e:.2}"), "ZYX (30.00°, 20.00°, 10.00°)");
    let d = Diffractometer::try_from_degrees(30.0f64, 45.0, 60.0).unwrap();
    assert_eq!(format!("{d:.0}"), "ω = 30°, χ = 45°, φ = 60°");
    let g = GibbsVector::try_new(Vec3::new(1.0f64, 1.0, 1.0)).unwrap();
    assert_eq!(g.to_string(), "r = (1, 1, 1)");
    // The half-turn about Z: diagonal (−1, −1, 1), exact.
    let p = Pqr::from_quaternion(&Quaternion::try_new(0.0f64, 0.0, 1.0, 0.0).unwrap());
    assert_eq!(
        p.to_string(),
        "(p, q, r) = (-1, -1, 1), signs (P, Q, R, S) = ++++"
    );
    let t = RigidTransform::new(q, Vec3::new(1.0, 2.0, 3.0));
    assert_eq!(
        format!("{t:.1}"),
        "p ↦ R p + t, R: (λ, μ, ν, ρ) = (0.0, 0.0, 0.7, 0.7), t = (1.0, 2.0, 3.0)"
    );
    assert_eq!(
        format!("{}", Vec3::new(1.5f32, -2.0, 0.25)),
        "(1.5, -2, 0.25)"
    );
    let v = RotationVector::try_new(Vec3::new(0.0f64, 0.0, 1.5)).unwrap();
    assert_eq!(v.to_string(), "θ·axis = (0, 0, 1.5) rad");
    let m = Mrp::try_new(Vec3::new(0.0f64, -0.25, 0.5)).unwrap();
    assert_eq!(m.to_string(), "σ = (0, -0.25, 0.5)");
    let names: Vec<String> = [Axis::X, Axis::Y, Axis::Z]
        .iter()
        .map(ToString::to_string)
        .collect();
    assert_eq!(names, ["X", "Y", "Z"]);
    assert_eq!(EulerFrame::Extrinsic.to_string(), "extrinsic");
    assert_eq!(EulerFrame::Intrinsic.to_string(), "intrinsic");
}

#[test]
fn euler_sequences_parse_in_either_case() {
    for s in EulerSequence::ALL {
        let text = s.to_string();
        assert_eq!(text.parse::<EulerSequence>(), Ok(s));
        assert_eq!(text.to_lowercase().parse::<EulerSequence>(), Ok(s));
    }
    for bad in ["", "ZY", "ZYXZ", "ZZX", "ZyX", "ABC", "z y x"] {
        assert!(
            matches!(
                bad.parse::<EulerSequence>(),
                Err(RotationError::InvalidSequence { .. })
            ),
            "{bad:?}"
        );
    }
}

#[test]
fn degrees_constructors_equal_the_radian_ones() {
    let spec: EulerAngleSpec = "zxz".parse().unwrap();
    let deg = [12.5f64, -70.0, 181.0];
    let want = EulerAngles::try_new(spec, deg.map(f64::to_radians)).unwrap();
    let got = EulerAngles::try_from_degrees(spec, deg).unwrap();
    assert_eq!(got.to_rotation(), want.to_rotation());
    for (g, d) in got.angles_degrees().iter().zip(deg) {
        assert!((g - d).abs() < 1e-12);
    }
    let r = Rotation3::try_from_euler_degrees(spec, deg).unwrap();
    assert!(r.matrix().max_abs_diff(want.to_rotation().matrix()) < 1e-15);
    let q = Quaternion::try_from_euler_degrees(spec, deg).unwrap();
    assert!(q.to_matrix().max_abs_diff(want.to_rotation().matrix()) < 1e-15);
    // Independent check: 90° about Z takes X to Y (active, right-hand rule).
    let a = AxisAngle::try_from_degrees(Vec3::Z, 90.0f32).unwrap();
    assert!((a.rotate(Vec3::X) - Vec3::Y).max_abs() < 1e-6);
    assert!((a.angle_degrees() - 90.0).abs() < 1e-4);
    let d = Diffractometer::try_from_degrees(30.0f64, 45.0, 60.0).unwrap();
    let back = d.to_degrees();
    assert!((back[0] - 30.0).abs() < 1e-12 && (back[2] - 60.0).abs() < 1e-12);
    // The matrix of docs/SPEC.md §3 for (ω, χ, φ) = (30°, 45°, 60°).
    let m = d.to_rotation();
    assert!((m.element(0, 1) - 0.780_330).abs() < 1e-6);
    assert!((m.element(2, 0) + 0.353_553).abs() < 1e-6);
    assert!(matches!(
        AxisAngle::try_from_degrees(Vec3::<f64>::ZERO, 10.0),
        Err(RotationError::Zero { .. })
    ));
    assert!(EulerAngles::try_from_degrees(spec, [f64::NAN, 0.0, 0.0]).is_err());
}

#[test]
fn axis_sequence_and_sign_parsers() {
    assert_eq!(Axis::from_index(0), Some(Axis::X));
    assert_eq!(Axis::from_index(1), Some(Axis::Y));
    assert_eq!(Axis::from_index(2), Some(Axis::Z));
    assert_eq!(Axis::from_index(3), None);
    for a in [Axis::X, Axis::Y, Axis::Z] {
        assert_eq!(Axis::from_index(a.index()), Some(a));
    }
    for seq in EulerSequence::ALL {
        for frame in [EulerFrame::Extrinsic, EulerFrame::Intrinsic] {
            let spec = EulerAngleSpec::new(seq, frame);
            let text = spec.to_string();
            let letters: String = seq
                .axes()
                .iter()
                .map(|a| ['x', 'y', 'z'][a.index()])
                .collect();
            let want = match frame {
                EulerFrame::Extrinsic => letters.clone(),
                EulerFrame::Intrinsic => letters.to_uppercase(),
            };
            assert_eq!(text, want);
            assert_eq!(text.parse::<EulerAngleSpec>().unwrap(), spec);
            assert_eq!(seq.to_string(), letters.to_uppercase());
        }
    }
    for bad in ["", "xy", "xyzx", "xYz", "xxz", "abc", "zzz", "x y"] {
        assert!(
            matches!(
                bad.parse::<EulerAngleSpec>(),
                Err(RotationError::InvalidSequence { .. })
            ),
            "{bad:?}"
        );
    }
    assert_eq!(Sign::from_char('+'), Some(Sign::Plus));
    assert_eq!(Sign::from_char('-'), Some(Sign::Minus));
    assert_eq!(Sign::from_char('x'), None);
    for s in [Sign::Plus, Sign::Minus] {
        assert_eq!(Sign::from_char(s.to_char()), Some(s));
    }
}
