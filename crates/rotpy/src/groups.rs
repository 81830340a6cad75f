//! scipy's rotation groups (`Rotation.create_group`) and the reduction of
//! rotations by them (`Rotation.reduce`).

use pyo3::exceptions::PyValueError;
use pyo3::PyResult;
use rotcore::{Quaternion, Vec3};
use std::f64::consts::{PI, TAU};

/// The coordinate axis named by scipy's `axis` argument.
fn axis_vec(axis: &str) -> PyResult<Vec3<f64>> {
    match axis {
        "X" | "x" => Ok(Vec3::X),
        "Y" | "y" => Ok(Vec3::Y),
        "Z" | "z" => Ok(Vec3::Z),
        _ => Err(PyValueError::new_err(format!(
            "`axis` must be one of 'X', 'Y', 'Z', got {axis}"
        ))),
    }
}

/// Every product of `gens` (a finite group's generators), identity first.
fn closure(gens: &[Quaternion<f64>]) -> Vec<Quaternion<f64>> {
    let mut all = vec![Quaternion::IDENTITY];
    let mut k = 0;
    while k < all.len() {
        for g in gens {
            let p = g.after(&all[k]);
            if !all.iter().any(|q| q.dot(&p).abs() > 1.0 - 1e-12) {
                all.push(p);
            }
        }
        k += 1;
    }
    all
}

/// The rotations of scipy's group `name` (`I`, `O`, `T`, `Cn`, `Dn`;
/// `Cn`/`Dn` about `axis`, the D two-fold axes at multiples of π/n from
/// the next coordinate axis).
pub fn group(name: &str, axis: &str) -> PyResult<Vec<Quaternion<f64>>> {
    let turn = Quaternion::from_axis_angle_unchecked;
    let diag = Vec3::new(1.0, 1.0, 1.0) * (1.0 / 3f64.sqrt());
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let five = Vec3::new(0.0, 1.0, phi) * (1.0 / (1.0 + phi * phi).sqrt());
    let bad = || {
        PyValueError::new_err(format!(
            "`group` must be one of 'I', 'O', 'T', 'Dn', 'Cn', with n a positive integer, got {name}"
        ))
    };
    let q = match name {
        "I" => closure(&[
            turn(Vec3::Z, PI),
            turn(diag, TAU / 3.0),
            turn(five, TAU / 5.0),
        ]),
        "O" => closure(&[turn(Vec3::Z, PI / 2.0), turn(diag, TAU / 3.0)]),
        "T" => closure(&[turn(Vec3::Z, PI), turn(diag, TAU / 3.0)]),
        _ => {
            let (kind, n) = name.split_at(name.len().min(1));
            let n: u32 = n.parse().ok().filter(|&n| n > 0).ok_or_else(bad)?;
            let a = axis_vec(axis)?;
            let mut q: Vec<_> = (0..n)
                .map(|k| turn(a, TAU * f64::from(k) / f64::from(n)))
                .collect();
            match kind {
                "C" => {}
                "D" => {
                    // Two-fold axes perpendicular to `a`, from the next axis.
                    let e = Vec3::new(a.z, a.x, a.y);
                    q.extend(
                        (0..n)
                            .map(|k| turn(turn(a, PI * f64::from(k) / f64::from(n)).rotate(e), PI)),
                    );
                }
                _ => return Err(bad()),
            }
            q
        }
    };
    Ok(q)
}

/// scipy's reduction of `p`: the element `l · p · r` (`l` of `left`, `r`
/// of `right`) of smallest angle, and the indices of `l` and `r` (the
/// first best pair in row-major order, as scipy's argmax).
pub fn reduce(
    p: &Quaternion<f64>,
    left: &[Quaternion<f64>],
    right: &[Quaternion<f64>],
) -> (Quaternion<f64>, usize, usize) {
    let mut best = (f64::NEG_INFINITY, 0, 0);
    for (i, l) in left.iter().enumerate() {
        let lp = l.after(p);
        for (j, r) in right.iter().enumerate() {
            let w = lp.after(r).to_array()[3].abs();
            if w > best.0 {
                best = (w, i, j);
            }
        }
    }
    let (_, i, j) = best;
    (left[i].after(p).after(&right[j]), i, j)
}
