//! Goniometer angles: factorise a crystal orientation into Eulerian-cradle
//! (ω, χ, φ) settings and into kappa settings, and check each by rebuilding
//! the rotation.
//!
//! ```sh
//! cargo run --example factorize_goniometer
//! ```

use rotcore::{AxisSolution, Diffractometer, Kappa, RotationError, ThreeAxes, Vec3};

fn main() -> Result<(), RotationError> {
    // An Eulerian setting in degrees: R = Rz(−ω) Ry(χ) Rz(−φ); φ, nearest
    // the crystal, turns first.
    let target = Diffractometer::try_from_degrees(30.0_f64, 45.0, 60.0)?;
    let r = target.to_rotation();

    // Back from the matrix: two solutions, (ω, χ, φ) and (ω + π, −χ, φ + π).
    let f = Diffractometer::factorize(&r);
    println!("Eulerian:   {:.6}", f.angles);
    println!("            {:.6}", f.angles.alternative());
    assert!(f.gimbal_lock.is_none());

    // At χ = 0 the ω and φ axes coincide: only ω + φ is determinate, and the
    // result says so instead of inventing a split.
    let locked = Diffractometer::factorize(
        &Diffractometer::try_from_degrees(20.0_f64, 0.0, 15.0)?.to_rotation(),
    );
    if let Some(lock) = locked.gimbal_lock {
        println!(
            "χ = 0:      {:?} of the ZYZ angles = {:.6}°",
            lock.combination,
            lock.value.to_degrees()
        );
    }

    // A kappa goniometer (α = 50°) reaching the same orientation.
    let kappa = Kappa::try_new(50f64.to_radians())?;
    match kappa.kappa_settings(&target)? {
        AxisSolution::Two(solutions) => {
            for [phi, k, omega] in solutions {
                // Triples come in application order (φ_κ, κ, ω_κ).
                let back = kappa.rotation_at(omega, k, phi);
                println!(
                    "kappa:      ω_κ = {:.6}°, κ = {:.6}°, φ_κ = {:.6}°   |ΔR| = {:.1e}",
                    omega.to_degrees(),
                    k.to_degrees(),
                    phi.to_degrees(),
                    back.matrix().max_abs_diff(r.matrix())
                );
            }
        }
        other => println!("kappa:      {other:?}"),
    }
    // χ beyond 2α is out of reach, and that is an error, not a NaN.
    let far = Diffractometer::try_from_degrees(0.0, 120.0, 0.0)?;
    println!("χ = 120°:   {}", kappa.kappa_settings(&far).unwrap_err());

    // Any three designated axes (here non-orthogonal ones), a1 applied first.
    let axes = ThreeAxes::try_new(Vec3::Z, Vec3::new(1.0, 0.0, 1.0), Vec3::X)?;
    match axes.solve(&r) {
        Ok(solution) => {
            let (triples, n) = solution.triples();
            for t in &triples[..n] {
                let err = axes.rotation_at(*t).matrix().max_abs_diff(r.matrix());
                println!("Z, XZ, X:   {:.6?} rad   |ΔR| = {err:.1e}", t);
            }
        }
        Err(e) => println!("Z, XZ, X:   {e}"),
    }
    Ok(())
}
