//! Convert one rotation between every form of docs/SPEC.md, and compose
//! rotations in the order the names say.
//!
//! ```sh
//! cargo run --example convert_forms
//! ```

use rotcore::{
    AxisAngle, Diffractometer, EulerAngleSpec, EulerAngles, GibbsVector, Mrp, Pqr, Quaternion,
    RotationError, RotationForm, RotationVector, Vec3,
};

fn main() -> Result<(), RotationError> {
    // 120° about [111]: the cyclic permutation X → Y → Z → X.
    // The axis is normalised here; angles are radians unless a name says degrees.
    let a = AxisAngle::try_from_degrees(Vec3::new(1.0_f64, 1.0, 1.0), 120.0)?;
    println!("axis-angle     {a:.6}");

    // Active reading: the matrix turns the object, so column J is where
    // axis J goes. Column 0 here is (0, 1, 0): X is carried to Y.
    let r = a.to_rotation();
    println!("matrix (rows)\n{r:.6}");
    println!("R X            {:.6}", r.rotate(Vec3::X));

    // The other forms, all through the same conversion interface.
    let q: Quaternion<f64> = a.convert()?;
    println!("quaternion     {q:.6}   (scalar last)");
    let g: GibbsVector<f64> = a.convert()?;
    println!("Gibbs vector   {g:.6}   (axis · tan θ/2)");
    let v: RotationVector<f64> = a.convert()?;
    println!("rotation vec.  {v:.6}");
    let m: Mrp<f64> = a.convert()?;
    println!("MRP            {m:.6}   (axis · tan θ/4)");
    let p: Pqr<f64> = a.convert()?;
    println!("diagonal form  {p:.6}");
    let d: Diffractometer<f64> = a.convert()?;
    println!("diffractometer {d:.6}");

    // Euler angles: lower case = extrinsic (fixed axes, angles in the order
    // applied), upper case = intrinsic (moving axes), as scipy reads them.
    for text in ["zyx", "ZYX", "zyz"] {
        let spec: EulerAngleSpec = text.parse()?;
        let f = EulerAngles::factorize(spec, &r);
        print!("Euler {text}      {:.6}", f.angles);
        if let Some(lock) = f.gimbal_lock {
            let (what, deg) = (lock.combination, lock.value.to_degrees());
            print!(
                "   gimbal lock: only the {what:?} of angles 1 and 3 = {deg:.6}° is determinate"
            );
        }
        println!();
    }

    // Composition: `a.then(&b)` applies a first; it equals the product b * a.
    let x90 = Quaternion::try_from_euler_degrees("xyz".parse()?, [90.0, 0.0, 0.0])?;
    let y90 = Quaternion::try_from_euler_degrees("xyz".parse()?, [0.0, 90.0, 0.0])?;
    let both = x90.then(&y90);
    assert!(both.approx_eq(&(y90 * x90), 1e-15));
    println!("X90 then Y90   {:.6}", AxisAngle::from_quaternion(&both));

    // The same product by the Gibbs-vector law of §5, r1 first.
    let g1 = GibbsVector::try_new(Vec3::new(1.0, 0.0, 0.0))?;
    let g2 = GibbsVector::try_new(Vec3::new(0.0, 1.0, 0.0))?;
    let g12 = g1.then(&g2).finite()?;
    println!("by §5          {g12:.6}   (= (1, 1, -1))");
    // A half-turn has no finite Gibbs vector: it is reported, never inf/NaN.
    println!("X90 then X90   {:?}", g1.then(&g1));
    Ok(())
}
