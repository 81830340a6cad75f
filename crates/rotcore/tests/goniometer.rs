//! Factorisation about designated axes: random targets and axis sets,
//! unreachable targets, families, kappa ↔ Euler, Newton, Euler sequences.
//!
//! Tolerance: a solution reproduces its target to `1e4 ε` in matrix
//! elements. The closed form loses accuracy as 1/ρ where ρ = √(A² + B²)
//! (axes close to parallel) and through acos near the edge of reach; the
//! axes drawn here keep consecutive axes ≥ 0.3 rad apart (ρ ≳ 0.1), where
//! measured errors stay near 100 ε.

mod common;
use common::*;
use proptest::prelude::*;
use rotcore::goniometer::{rotation_about_axis, solve_with_known};
use rotcore::*;

fn same_angles(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    (0..3).all(|i| angle_diff(a[i], b[i]) <= tol)
}

fn axis_seed() -> impl Strategy<Value = [[f64; 3]; 3]> {
    prop::array::uniform3(vec_seed(1.0)).prop_filter("separated, non-zero axes", |a| {
        let v: Vec<Vec3<f64>> = a.iter().map(|x| Vec3::from_array(*x)).collect();
        v.iter().all(|x| x.norm() > 0.2)
            && [(0, 1), (1, 2)].iter().all(|&(i, j)| {
                let c = v[i].dot(v[j]) / (v[i].norm() * v[j].norm());
                c.abs() < 0.3f64.cos()
            })
    })
}

/// Whether triples `a` and `b` are the same solution up to its conditioning:
/// every point of the segment between them (angles taken the short way
/// round) reproduces `target` within `tol`. Near the edge of reach θ1 and
/// θ3 are ill-determined (only θ3 ± θ1 is sharp): the flat valley of
/// equivalent triples then holds both, while two distinct solutions are
/// separated by a ridge the segment crosses.
fn same_solution<T: Real>(
    g: &ThreeAxes<T>,
    a: [f64; 3],
    b: [f64; 3],
    target: &Rotation3<T>,
    tol: f64,
) -> bool {
    let step: [f64; 3] = core::array::from_fn(|i| {
        let d = (b[i] - a[i]).rem_euclid(std::f64::consts::TAU);
        if d > std::f64::consts::PI {
            d - std::f64::consts::TAU
        } else {
            d
        }
    });
    (0..=8).all(|k| {
        let f = f64::from(k) / 8.0;
        let t: [T; 3] = core::array::from_fn(|i| T::from_f64(a[i] + f * step[i]));
        mat_diff(&g.rotation_at(t), target) <= tol
    })
}

fn check_random<T: Real>(axes: [[f64; 3]; 3], angles: [f64; 3]) -> Result<(), TestCaseError> {
    let g = ThreeAxes::try_new(vec3::<T>(axes[0]), vec3::<T>(axes[1]), vec3::<T>(axes[2])).unwrap();
    let th = angles.map(T::from_f64);
    let target = g.rotation_at(th);
    let tol = eps::<T>(1e4);
    let sol = g.solve(&target);
    prop_assert!(
        sol.is_ok(),
        "a product of the axes must be reachable: {sol:?}"
    );
    let sol = sol.unwrap();
    let (triples, n) = sol.triples();
    for t in &triples[..n] {
        prop_assert!(
            mat_diff(&g.rotation_at(*t), &target) <= tol,
            "{}: solution {t:?} off by {}",
            T::NAME,
            mat_diff(&g.rotation_at(*t), &target)
        );
    }
    match sol {
        AxisSolution::Family { .. } => {}
        _ => {
            // The angles are only as well determined as the problem allows:
            // equal within √tol, or joined by a segment of triples that all
            // reproduce the target (see `same_solution`).
            let input = th.map(|x| x.to_f64().rem_euclid(std::f64::consts::TAU));
            let found = triples[..n].iter().any(|t| {
                let t = t.map(|x| x.to_f64());
                same_angles(t, input, tol.sqrt()) || same_solution(&g, t, input, &target, tol)
            });
            prop_assert!(found, "input {input:?} not among {triples:?}");
        }
    }
    // Newton from the identity start converges to one of the closed-form
    // solutions.
    let newton = g.solve_newton(&target, [T::ZERO; 3], 200);
    prop_assert!(newton.is_ok(), "{}: {newton:?}", T::NAME);
    if let Ok(nt) = newton {
        prop_assert!(mat_diff(&g.rotation_at(nt), &target) <= tol);
        if !matches!(sol, AxisSolution::Family { .. }) {
            let nt = nt.map(|x| x.to_f64());
            let found = triples[..n].iter().any(|t| {
                let t = t.map(|x| x.to_f64());
                same_angles(t, nt, tol.sqrt()) || same_solution(&g, t, nt, &target, tol)
            });
            prop_assert!(found, "Newton {nt:?} not among {triples:?}");
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_axes_and_angles_are_always_found(axes in axis_seed(), angles in prop::array::uniform3(-3.1f64..3.1)) {
        both!(check_random(axes, angles));
    }

    #[test]
    fn near_the_edge_of_reach_inputs_are_found_within_their_conditioning(seed in 0u32..4) {
        // Axes found by a search where the input [0, 1.2165, 0] (and others)
        // lie next to the edge of reach: in f32 the returned triples differ
        // from the input by up to 0.36 rad in θ1 and θ3 while reproducing
        // the target to 30–500 ε.
        let cases = [
            ([[0.9436005264650589, 0.30422809424873787, 0.44438819590935696],
              [0.9179748626328352, -0.8442463046933686, -0.3269030153141115],
              [0.26897302938192125, -0.5195143611504309, 0.7985430878646267]],
             [0.0, 1.2165, 0.0]),
            ([[-0.8299852577203333, 0.7627801484507335, -0.032966135065578106],
              [0.77755859590748, 0.9818677999858456, 0.8901151764534492],
              [-0.021157794580250133, -0.9565583720287136, 0.9793536757208816]],
             [-1.284527063369751, -1.0692784786224365, 0.9240818023681641]),
            ([[0.22207915435974757, -0.04866184848992927, -0.0846611047008361],
              [0.5433329816965613, 0.13963246642031013, 0.029311573562093907],
              [-0.9479335313505894, -0.5398759892822651, 0.602702241484429]],
             [2.2295563220977783, 1.233214020729065, -1.5627920627593994]),
            ([[0.6639558555597971, -0.7578569271995925, 0.7442631679175724],
              [0.9931125204219993, -0.5083590741709747, -0.4627510549549507],
              [0.6844709807079286, -0.03068923652903366, 0.5157920592181662]],
             [2.246117115020752, -0.7212910652160645, -2.139270305633545]),
        ];
        let (axes, angles) = cases[seed as usize];
        both!(check_random(axes, angles));
    }

    #[test]
    fn newton_converges_for_reachable_targets_of_orthogonal_axes(angles in prop::array::uniform3(-3.0f64..3.0)) {
        // Davenport axes z, x, z: reach every rotation.
        let g = ThreeAxes::try_new(Vec3::<f64>::Z, Vec3::X, Vec3::Z).unwrap();
        let target = g.rotation_at(angles);
        let nt = g.solve_newton(&target, [0.0; 3], 200);
        prop_assert!(nt.is_ok(), "{nt:?}");
        prop_assert!(mat_diff(&g.rotation_at(nt.unwrap()), &target) <= 1e-12);
    }

    #[test]
    fn euler_sequences_agree_with_the_general_solver(seed in quat_seed()) {
        fn check<T: Real>(seed: [f64; 4]) -> Result<(), TestCaseError> {
            let r = quat::<T>(seed).to_rotation();
            for seq in EulerSequence::ALL {
                let [i, j, k] = seq.axes();
                let g = ThreeAxes::try_new(i.unit::<T>(), j.unit(), k.unit()).unwrap();
                let spec = EulerAngleSpec::new(seq, EulerFrame::Extrinsic);
                let f = EulerAngles::factorize(spec, &r);
                let sol = g.solve(&r).unwrap();
                let (t, n) = sol.triples();
                let tol = eps::<T>(1e4).sqrt();
                for e in [f.angles, f.angles.alternative()] {
                    let e = e.angles.map(|x| x.to_f64());
                    prop_assert!(t[..n].iter().any(|s| same_angles(s.map(|x| x.to_f64()), e, tol)),
                        "{seq}: Euler {e:?} not among {t:?}");
                }
            }
            Ok(())
        }
        both!(check(seed));
    }

    #[test]
    fn kappa_and_euler_round_trip(om in -3.0f64..3.0, ka in -2.9f64..2.9, ph in -3.0f64..3.0) {
        let k = Kappa::try_new(50f64.to_radians()).unwrap();
        let r = k.rotation_at(om, ka, ph);
        for d in k.eulerian_settings(om, ka, ph) {
            prop_assert!(mat_diff(&d.to_rotation(), &r) <= 1e-12);
            prop_assert!(d.chi.abs() <= 100f64.to_radians() + 1e-12);
            let sol = k.kappa_settings(&d).unwrap();
            let (t, n) = sol.triples();
            prop_assert!(t[..n].iter().all(|s| mat_diff(&k.axes().rotation_at(*s), &r) <= 1e-11));
            prop_assert!(t[..n].iter().any(|s| same_angles(*s, [ph, ka, om], 1e-6)), "{t:?}");
        }
    }

    #[test]
    fn two_axes_found_or_refused(a in -3.0f64..3.0, b in -3.0f64..3.0, seed in quat_seed()) {
        let g = TwoAxes::try_new(Vec3::new(0.0, 0.6, 0.8), Vec3::new(1.0, 0.0, 0.2)).unwrap();
        let t = g.rotation_at([a, b]);
        let s = g.solve(&t, 1e-9).unwrap();
        prop_assert!(same_angles([s[0], s[1], 0.0], [a, b, 0.0], 1e-9));
        // A generic rotation is not a product of two fixed-axis rotations.
        let r = quat::<f64>(seed).to_rotation();
        let a1 = Vec3::new(0.0, 0.6, 0.8);
        let a2 = Vec3::new(1.0, 0.0, 0.2).try_normalize().unwrap();
        let reachable = (a2.dot(r.rotate(a1)) - a2.dot(a1)).abs() <= 1e-9;
        prop_assert_eq!(g.solve(&r, 1e-9).is_ok(), reachable);
    }

    #[test]
    fn four_axes_with_one_angle_given(angles in prop::array::uniform4(-3.0f64..3.0)) {
        let axes = [Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.6, 0.8), Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 0.0, 1.0)];
        let target = (0..4).fold(Rotation3::IDENTITY, |acc, i| rotation_about_axis(axes[i], angles[i]) * acc);
        for known in 0..4 {
            let given: Vec<Option<f64>> = (0..4).map(|i| (i == known).then_some(angles[i])).collect();
            let (sol, idx) = solve_with_known(&axes, &given, &target).unwrap();
            let (t, n) = sol.triples();
            for s in &t[..n] {
                let mut all = given.clone();
                for (slot, v) in idx.iter().zip(s) { all[*slot] = Some(*v); }
                let r = (0..4).fold(Rotation3::IDENTITY, |acc, i| rotation_about_axis(axes[i], all[i].unwrap()) * acc);
                prop_assert!(mat_diff(&r, &target) <= 1e-11);
            }
        }
    }
}

#[test]
fn unreachable_targets_are_reported() {
    // a1 = a3 = Z, a2 tilted 20° from Z: only tilts of Z up to 40° are reachable.
    let t = 20f64.to_radians();
    let g = ThreeAxes::try_new(Vec3::Z, Vec3::new(t.sin(), 0.0, t.cos()), Vec3::Z).unwrap();
    let target = Rotation3::about_x(60f64.to_radians());
    assert!(matches!(
        g.solve(&target),
        Err(RotationError::Unreachable { .. })
    ));
    assert!(matches!(
        g.solve_newton(&target, [0.0; 3], 50),
        Err(RotationError::NoConvergence { .. })
    ));
    let ok = Rotation3::about_x(35f64.to_radians());
    assert!(g.solve(&ok).is_ok());
    // Kappa at α = 50° reaches |χ| ≤ 100° only.
    let k = Kappa::try_new(50f64.to_radians()).unwrap();
    // Beyond it the error says why (the kappa rule, not the generic three-axis one),
    // just beyond and far beyond; just inside, both settings are found.
    for chi in [100.01_f64, 120.0, 179.0] {
        let far = Diffractometer::try_new(0.3, chi.to_radians(), -0.2).unwrap();
        match k.kappa_settings(&far) {
            Err(RotationError::Unreachable { reason }) => {
                assert_eq!(
                    reason, "|chi| exceeds twice the kappa tilt alpha",
                    "χ = {chi}°"
                );
            }
            other => panic!("χ = {chi}°: {other:?}"),
        }
    }
    let near = Diffractometer::try_new(0.3, 99.99f64.to_radians(), -0.2).unwrap();
    assert!(matches!(k.kappa_settings(&near), Ok(AxisSolution::Two(_))));
    // Parallel consecutive axes cannot be separated.
    assert!(ThreeAxes::try_new(Vec3::<f64>::Z, Vec3::Z, Vec3::X).is_err());
    assert!(ThreeAxes::try_new(Vec3::<f64>::Z, Vec3::ZERO, Vec3::X).is_err());
}

#[test]
fn aligned_first_and_third_axes_give_a_family() {
    let g = ThreeAxes::try_new(Vec3::Z, Vec3::X, Vec3::Z).unwrap();
    let target = Rotation3::about_z(0.7);
    match g.solve(&target).unwrap() {
        AxisSolution::Family {
            theta2,
            combination,
            value,
            example,
        } => {
            assert!(theta2.abs() < 1e-12);
            assert_eq!(combination, LockedCombination::Sum);
            assert!((value - 0.7).abs() < 1e-12);
            assert!(mat_diff(&g.rotation_at(example), &target) < 1e-12);
        }
        other => panic!("expected a family, got {other:?}"),
    }
    // Half-turn about X in between: θ3 − θ1 is determinate.
    let target = Rotation3::about_z(0.4)
        * Rotation3::about_x(std::f64::consts::PI)
        * Rotation3::about_z(0.1);
    match g.solve(&target).unwrap() {
        AxisSolution::Family {
            combination,
            value,
            example,
            ..
        } => {
            assert_eq!(combination, LockedCombination::Difference);
            assert!((value - 0.3).abs() < 1e-9, "{value}");
            assert!(mat_diff(&g.rotation_at(example), &target) < 1e-12);
        }
        other => panic!("expected a family, got {other:?}"),
    }
}

#[test]
fn kappa_reaching_chi_90_matches_the_textbook_relations() {
    // Independent derivation (kappa axis tilted by α from ω, φ = ω axis at
    // κ = 0; quaternion of R(k, κ) matched to Rz Ry Rz):
    //   sin(χ/2) = sin α sin(κ/2),  δ = atan(cos α tan(κ/2)),
    //   ω = ω_κ + δ,  φ = φ_κ + δ.
    let alpha = 50f64.to_radians();
    let k = Kappa::try_new(alpha).unwrap();
    let chi = 90f64.to_radians();
    let kappa = 2.0 * ((chi / 2.0).sin() / alpha.sin()).asin();
    assert!(
        (kappa.to_degrees() - 134.76).abs() < 0.01,
        "{}",
        kappa.to_degrees()
    );
    let delta = (alpha.cos() * (kappa / 2.0).tan()).atan();
    let (omega, phi) = (10f64.to_radians(), -25f64.to_radians());
    let want_a = [phi - delta, kappa, omega - delta];
    // The second: −κ, reached through the alternative Euler setting.
    let want_b = [
        phi + delta + std::f64::consts::PI,
        -kappa,
        omega + delta + std::f64::consts::PI,
    ];
    let d = Diffractometer::try_new(omega, chi, phi).unwrap();
    let sol = k.kappa_settings(&d).unwrap();
    let (t, n) = sol.triples();
    assert_eq!(n, 2);
    assert!(
        t.iter().any(|s| same_angles(*s, want_a, 1e-12)),
        "{t:?} vs {want_a:?}"
    );
    assert!(
        t.iter().any(|s| same_angles(*s, want_b, 1e-12)),
        "{t:?} vs {want_b:?}"
    );
    // And back: the kappa setting gives χ = 90° (or its alternative −90°).
    let e = k.eulerian_settings(want_a[2], want_a[1], want_a[0]);
    assert!(e
        .iter()
        .any(|d| (d.chi - chi).abs() < 1e-12 && angle_diff(d.omega, omega) < 1e-12));
}

#[test]
fn kappa_reaches_exactly_twice_alpha() {
    let alpha = 50f64.to_radians();
    let k = Kappa::try_new(alpha).unwrap();
    let at = |chi: f64| k.kappa_settings(&Diffractometer::try_new(0.3, chi, -0.2).unwrap());
    let sol = at(2.0 * alpha).expect("χ = 2α is the edge of reach");
    let (t, n) = sol.triples();
    let target = Diffractometer::try_new(0.3, 2.0 * alpha, -0.2)
        .unwrap()
        .to_rotation();
    for s in &t[..n] {
        assert!(mat_diff(&k.axes().rotation_at(*s), &target) <= 1e-9);
    }
    assert!(matches!(
        at(2.0 * alpha + 1e-9),
        Err(RotationError::Unreachable { .. })
    ));
    assert!(matches!(
        at(-(2.0 * alpha + 1e-9)),
        Err(RotationError::Unreachable { .. })
    ));
    assert!(at(2.0 * alpha - 1e-3).is_ok());
}

#[test]
fn edge_of_reach_gives_one_solution_and_inside_gives_two() {
    // Axes z, x, z: a3·R(a2, θ2)a1 = cos θ2; θ2 = 0 is the edge (a1 carried
    // onto a3: the family), so use tilted axes whose edge is a tangency.
    let g = ThreeAxes::try_new(Vec3::new(0.0, 0.6, 0.8f64), Vec3::X, Vec3::Z).unwrap();
    let f = |t: f64| {
        Vec3::Z.dot(goniometer::rotation_about_axis(Vec3::X, t).rotate(Vec3::new(0.0, 0.6, 0.8)))
    };
    // a3·R a1 = 0.8 cos t + 0.6 sin t: extreme at t = atan2(0.6, 0.8).
    let edge = 0.6f64.atan2(0.8);
    assert!((f(edge) - 1.0).abs() <= 4.0 * EPS);
    // At the edge: a1 lands on a3 — a family (θ1, θ3 locked).
    let on = g.solve(&g.rotation_at([0.2, edge, 0.4])).unwrap();
    assert!(matches!(on, AxisSolution::Family { .. }), "{on:?}");
    // A tangency without lock: a3 tilted so that the extreme keeps a1 off a3.
    let a1 = Vec3::new(0.0, 0.6, 0.8f64);
    let a3 = Vec3::new(0.6, 0.0, 0.8f64);
    let g = ThreeAxes::try_new(a1, Vec3::X, a3).unwrap();
    let reach = |t: f64| a3.dot(goniometer::rotation_about_axis(Vec3::X, t).rotate(a1));
    // 0.8 (0.6 sin t + 0.8 cos t) = 0.64 cos t + 0.48 sin t, extreme 0.8 at
    // t = atan2(0.48, 0.64): a1 is then 0.8-aligned with a3, no lock.
    let edge = 0.48f64.atan2(0.64);
    assert!((reach(edge) - 0.8).abs() <= 4.0 * EPS);
    let one = g.solve(&g.rotation_at([0.2, edge, 0.4])).unwrap();
    match one {
        AxisSolution::One(t) => {
            assert!(mat_diff(&g.rotation_at(t), &g.rotation_at([0.2, edge, 0.4])) <= 1e-7);
        }
        other => panic!("at the edge of reach: {other:?}"),
    }
    // Well inside: two distinct solutions, both exact.
    let target = g.rotation_at([0.2, edge + 0.3, 0.4]);
    match g.solve(&target).unwrap() {
        AxisSolution::Two(t) => {
            assert!((t[0][1] - t[1][1]).abs() > 0.1);
            for s in t {
                assert!(mat_diff(&g.rotation_at(s), &target) <= 1e-12);
            }
        }
        other => panic!("inside: {other:?}"),
    }
    // Beyond the edge: a target taking a1 onto a3 (a3·R a1 = 1 > 0.8).
    let far = unreachable_target(a1, a3);
    assert!(matches!(
        g.solve(&far),
        Err(RotationError::Unreachable { .. })
    ));
}

/// The rotation taking unit `a1` onto unit `a3`, outside the reach of axes
/// whose middle axis cannot bring them together.
fn unreachable_target(a1: Vec3<f64>, a3: Vec3<f64>) -> Rotation3<f64> {
    Quaternion::try_from_axis_angle(a1.cross(a3), a1.dot(a3).acos())
        .unwrap()
        .to_rotation()
}

#[test]
fn newton_terminates_on_an_unreachable_target() {
    // Two parallel-ish outer axes reach only a thin set; Newton must stop
    // with an error within its caps rather than loop.
    let a1 = Vec3::new(0.0, 0.6, 0.8f64);
    let a3 = Vec3::new(0.6, 0.0, 0.8f64);
    let g = ThreeAxes::try_new(a1, Vec3::X, a3).unwrap();
    let far = unreachable_target(a1, a3);
    match g.solve_newton(&far, [0.0; 3], 500) {
        Err(RotationError::NoConvergence {
            iterations,
            residual,
        }) => {
            assert!(iterations <= 500);
            assert!(residual > 1e-3, "{residual}");
        }
        other => panic!("{other:?}"),
    }
    // And it converges on a reachable one from far away.
    let target = g.rotation_at([2.0, 0.7, -2.5]);
    let t = g.solve_newton(&target, [0.0; 3], 500).unwrap();
    assert!(mat_diff(&g.rotation_at(t), &target) <= 1e-12);
}

/// Targets that carry a1 perpendicular to a3 (θ2 = ±π/2 for the Z, X, Z axes), where the
/// projections of the third turn lie in the plane normal to a3 with nothing along it:
/// every solution reproduces the target to rounding, for orthogonal and tilted axes.
#[test]
fn a1_carried_perpendicular_to_a3_is_solved_to_rounding() {
    let tilted = Vec3::new(0.6, 0.0, 0.8f64);
    for (a1, a2, a3) in [
        (Vec3::Z, Vec3::X, Vec3::Z),
        (Vec3::new(0.0, 0.6, 0.8f64), Vec3::X, tilted),
        (tilted, Vec3::Y, Vec3::new(0.0, 0.8, 0.6)),
    ] {
        let g = ThreeAxes::try_new(a1, a2, a3).unwrap();
        // θ2 where a3·R(a2, θ2) a1 = 0, by bisection on the sign change.
        let f = |t: f64| a3.dot(goniometer::rotation_about_axis(a2, t).rotate(a1));
        let mut roots = Vec::new();
        for k in 0..64 {
            let (mut lo, mut hi) = (f64::from(k) * 0.1 - 3.2, f64::from(k + 1) * 0.1 - 3.2);
            if f(lo).signum() == f(hi).signum() {
                continue;
            }
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if f(mid).signum() == f(lo).signum() {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            roots.push(lo);
        }
        assert!(!roots.is_empty());
        for t2 in roots {
            for (t1, t3) in [(0.3, 0.5), (-1.2, 2.0), (2.9, -0.1)] {
                let target = g.rotation_at([t1, t2, t3]);
                let sols = match g.solve(&target).unwrap() {
                    AxisSolution::One(s) => vec![s],
                    AxisSolution::Two([a, b]) => vec![a, b],
                    other => panic!("{other:?}"),
                };
                for s in sols {
                    assert!(
                        mat_diff(&g.rotation_at(s), &target) < 1e-12,
                        "{s:?} for {:?}",
                        [t1, t2, t3]
                    );
                }
            }
        }
    }
}

/// A target 1e-6 rad off the set two axes reach: `TwoAxes::solve` refuses it when
/// a2ᵀ R a1 differs from a2·a1 by more than the tolerance, as documented, even where the
/// angles it would find reproduce the target to that tolerance element by element
/// (a2ᵀ E a1 can exceed E's largest element up to threefold); with a looser tolerance the
/// same target is solved.
#[test]
fn two_axes_refuse_a_target_whose_a2_a1_dot_moved_beyond_the_tolerance() {
    let a1 = Vec3::new(0.3618095651838905, 0.8358374451782479, -0.4128796480566021);
    let a2 = Vec3::new(
        -0.8190446730370902,
        0.26451736273197046,
        -0.5091133354989726,
    );
    let g = TwoAxes::try_new(a1, a2).unwrap();
    let p = Quaternion::try_new(
        -0.5758136809791116,
        0.021580566403118482,
        0.7906195480959047,
        0.20710773553789338,
    )
    .unwrap();
    let w = Vec3::new(
        8.870257891441923e-7,
        1.988970812371793e-7,
        -5.291502535064791e-7,
    );
    let target = Quaternion::exp(w).to_rotation() * p.to_rotation();
    let moved = (a2.dot(target.rotate(a1)) - a2.dot(a1)).abs();
    assert!(moved > 1e-7, "{moved}");
    assert!(matches!(
        g.solve(&target, 0.7 * moved),
        Err(RotationError::Unreachable { .. })
    ));
    let loose = 10.0 * moved;
    let angles = g.solve(&target, loose).unwrap();
    assert!(g.rotation_at(angles).matrix().max_abs_diff(target.matrix()) <= loose);
}

/// The other half of `TwoAxes::solve`'s check: for axes 0.04 rad apart, a target 8.6e-7 rad
/// off the reachable set can keep a2·R a1 within the tolerance (1.8e-8 moved, tolerance
/// 2.7e-8) while no pair of angles reproduces it to that tolerance; the residual check
/// refuses it. With a tolerance above the offset the same target is solved.
#[test]
fn two_axes_refuse_a_target_their_angles_do_not_reproduce() {
    let a1 = Vec3::new(-0.5984381503714093, 0.4750792485054931, -0.64511354645481);
    let a2 = Vec3::new(-0.5655464756432195, 0.4977953798504487, -0.6575385492023116);
    let g = TwoAxes::try_new(a1, a2).unwrap();
    let p = Quaternion::try_new(
        -0.3701484450952888,
        0.27396187494280483,
        -0.41815754097942004,
        0.7829937998435283,
    )
    .unwrap();
    let w = Vec3::new(
        -2.512496746940467e-7,
        1.9071635503796623e-7,
        8.031251282029647e-7,
    );
    let target = Quaternion::exp(w).to_rotation() * p.to_rotation();
    let moved = (a2.dot(target.rotate(a1)) - a2.dot(a1)).abs();
    assert!(moved < 2e-8, "{moved}");
    assert!(matches!(
        g.solve(&target, 1.5 * moved),
        Err(RotationError::Unreachable { .. })
    ));
    let angles = g.solve(&target, 1e-5).unwrap();
    assert!(g.rotation_at(angles).matrix().max_abs_diff(target.matrix()) <= 1e-5);
}

/// `solve_newton`'s steps move no angle by more than 1 rad, as documented:
/// from a start d = 2.5 or −2.2 rad away along θ1 alone (the error is then
/// exactly |d| rad about R3 R2 a1, and the Gauss–Newton step is d along θ1),
/// one and two iterations leave |d| − 1 and |d| − 2 rad (to 0.05: the
/// damping λ bends the step a little off θ1 where JᵀJ is less well
/// conditioned, by up to 0.037 here), and more converge to the target's
/// angles. Without the cap one step went
/// all the way and every test passed.
#[test]
fn newton_steps_move_no_angle_by_more_than_a_radian() {
    let tilted = Vec3::new(0.6, 0.0, 0.8f64);
    for g in [
        ThreeAxes::try_new(Vec3::Z, Vec3::X, Vec3::Z).unwrap(),
        ThreeAxes::try_new(Vec3::new(0.0, 0.6, 0.8f64), Vec3::X, tilted).unwrap(),
    ] {
        for (start, d) in [([0.3, 0.8, 0.2], 2.5), ([-1.0, 1.1, 0.4], -2.2)] {
            let want = [start[0] + d, start[1], start[2]];
            let target = g.rotation_at(want);
            for (iterations, left) in [(1, d.abs() - 1.0), (2, d.abs() - 2.0)] {
                match g.solve_newton(&target, start, iterations) {
                    Err(RotationError::NoConvergence { residual, .. }) => {
                        assert!((residual - left).abs() <= 0.05, "{iterations}: {residual}");
                    }
                    other => panic!("{iterations} iterations: {other:?}"),
                }
            }
            let t = g.solve_newton(&target, start, 50).unwrap();
            assert!(same_angles(t, want, 1e-9), "{t:?} vs {want:?}");
        }
    }
}
