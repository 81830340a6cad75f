//! serde (feature `serde`, `no_std`): `Serialize` and `Deserialize` for
//! every form. Deserialising checks the value exactly as the `try_*`
//! constructor of the type does (a quaternion must be unit, a matrix a
//! proper rotation, …) and reports the [`RotationError`] text, so a file
//! cannot smuggle in an invalid rotation.
//!
//! | type | serialised as |
//! |---|---|
//! | [`Vec3`], [`GibbsVector`], [`RotationVector`], [`Mrp`] | `[x, y, z]` |
//! | [`Quaternion`] | `[λ, μ, ν, ρ]` (scalar **last**) |
//! | [`Matrix3`], [`Rotation3`], [`Orthogonal3`], [`Matrix4`] | rows: `[[a11, a12, a13], …]` |
//! | [`AxisAngle`] | `{ "axis": [l, m, n], "angle": θ }` (radians) |
//! | [`EulerSequence`] | `"ZYX"` |
//! | [`EulerFrame`] | `"extrinsic"` or `"intrinsic"` |
//! | [`EulerAngleSpec`] | `"zyx"` (extrinsic) or `"ZYX"` (intrinsic) |
//! | [`EulerAngles`] | `{ "spec": "ZYX", "angles": [a, b, c] }` (radians) |
//! | [`Diffractometer`] | `{ "omega": ω, "chi": χ, "phi": φ }` (radians) |
//! | [`Pqr`] | `{ "diagonal": [p, q, r], "signs": "+++-" }` |
//! | [`RigidTransform`] | `{ "rotation": [λ, μ, ν, ρ], "translation": [x, y, z] }` |

use crate::{
    AxisAngle, Diffractometer, EulerAngleSpec, EulerAngles, EulerFrame, EulerSequence, GibbsVector,
    Matrix3, Matrix4, Mrp, Orthogonal3, Pqr, Quaternion, Real, RigidTransform, Rotation3,
    RotationVector, Sign, Vec3,
};
use core::fmt;
use serde::de::{self, Error as _};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Serialises as `$repr` taken from the value, deserialises `$repr` and
/// builds the value with a checked (or infallible) constructor.
macro_rules! via {
    ($ty:ident, $repr:ty, |$v:ident| $to:expr, |$r:ident| $from:expr) => {
        impl<T: Real + Serialize> Serialize for $ty<T> {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let $v = self;
                let repr: $repr = $to;
                repr.serialize(s)
            }
        }
        impl<'de, T: Real + Deserialize<'de>> Deserialize<'de> for $ty<T> {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let $r = <$repr>::deserialize(d)?;
                $from.map_err(D::Error::custom)
            }
        }
    };
}

via!(Vec3, [T; 3], |v| v.to_array(), |a| Ok::<
    _,
    crate::RotationError,
>(Vec3::from_array(a)));
via!(Matrix3, [[T; 3]; 3], |m| m.m, |a| Ok::<
    _,
    crate::RotationError,
>(Matrix3::from_rows(a)));
via!(Matrix4, [[T; 4]; 4], |m| m.m, |a| Ok::<
    _,
    crate::RotationError,
>(Matrix4::from_rows(a)));
via!(Quaternion, [T; 4], |q| q.to_array(), |a| {
    Quaternion::try_from_array(a)
});
via!(Rotation3, [[T; 3]; 3], |r| r.matrix().m, |a| {
    Rotation3::try_from_matrix(Matrix3::from_rows(a))
});
via!(Orthogonal3, [[T; 3]; 3], |o| o.matrix().m, |a| {
    Orthogonal3::try_from_matrix(Matrix3::from_rows(a))
});
via!(GibbsVector, [T; 3], |g| g.vector().to_array(), |a| {
    GibbsVector::try_new(Vec3::from_array(a))
});
via!(RotationVector, [T; 3], |r| r.vector().to_array(), |a| {
    RotationVector::try_new(Vec3::from_array(a))
});
via!(Mrp, [T; 3], |m| m.vector().to_array(), |a| Mrp::try_new(
    Vec3::from_array(a)
));

#[derive(Serialize, Deserialize)]
#[serde(rename = "AxisAngle")]
struct AxisAngleRepr<T> {
    axis: [T; 3],
    angle: T,
}
via!(
    AxisAngle,
    AxisAngleRepr<T>,
    |a| AxisAngleRepr {
        axis: a.axis().to_array(),
        angle: a.angle()
    },
    |r| AxisAngle::try_new(Vec3::from_array(r.axis), r.angle)
);

#[derive(Serialize, Deserialize)]
#[serde(rename = "EulerAngles")]
struct EulerAnglesRepr<T> {
    spec: EulerAngleSpec,
    angles: [T; 3],
}
via!(
    EulerAngles,
    EulerAnglesRepr<T>,
    |e| EulerAnglesRepr {
        spec: e.spec,
        angles: e.angles
    },
    |r| EulerAngles::try_new(r.spec, r.angles)
);

#[derive(Serialize, Deserialize)]
#[serde(rename = "Diffractometer")]
struct DiffractometerRepr<T> {
    omega: T,
    chi: T,
    phi: T,
}
via!(
    Diffractometer,
    DiffractometerRepr<T>,
    |d| DiffractometerRepr {
        omega: d.omega,
        chi: d.chi,
        phi: d.phi
    },
    |r| Diffractometer::try_new(r.omega, r.chi, r.phi)
);

#[derive(Serialize, Deserialize)]
#[serde(rename = "Pqr")]
struct PqrRepr<T> {
    diagonal: [T; 3],
    signs: Signs,
}
via!(
    Pqr,
    PqrRepr<T>,
    |p| PqrRepr {
        diagonal: p.diagonal().to_array(),
        signs: Signs(p.signs())
    },
    |r| Pqr::try_new(r.diagonal[0], r.diagonal[1], r.diagonal[2], r.signs.0)
);

#[derive(Serialize, Deserialize)]
#[serde(rename = "RigidTransform")]
struct RigidRepr<T> {
    rotation: [T; 4],
    translation: [T; 3],
}
via!(
    RigidTransform,
    RigidRepr<T>,
    |t| RigidRepr {
        rotation: t.rotation.to_array(),
        translation: t.translation.to_array()
    },
    |r| {
        crate::error::check_finite("translation", &r.translation).and_then(|()| {
            Quaternion::try_from_array(r.rotation)
                .map(|q| RigidTransform::new(q, Vec3::from_array(r.translation)))
        })
    }
);

/// The four signs of (P, Q, R, S) as a string such as `"+++-"`.
struct Signs([Sign; 4]);

impl Serialize for Signs {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut buf = [0u8; 4];
        for (b, sign) in buf.iter_mut().zip(self.0) {
            *b = sign.to_char() as u8;
        }
        // Always ASCII '+' or '-'.
        s.serialize_str(core::str::from_utf8(&buf).unwrap_or("++++"))
    }
}

impl<'de> Deserialize<'de> for Signs {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_str(TextVisitor(
            "four signs of (P, Q, R, S), e.g. \"+++-\"",
            |s: &str| {
                let mut signs = [Sign::Plus; 4];
                let mut n = 0;
                for c in s.chars() {
                    let sign = Sign::from_char(c)?;
                    *signs.get_mut(n)? = sign;
                    n += 1;
                }
                (n == 4).then_some(Signs(signs))
            },
        ))
    }
}

impl Serialize for EulerSequence {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}
impl<'de> Deserialize<'de> for EulerSequence {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_str(TextVisitor(
            "an Euler sequence such as \"ZYX\"",
            |s: &str| s.parse().ok(),
        ))
    }
}

impl Serialize for EulerAngleSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}
impl<'de> Deserialize<'de> for EulerAngleSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_str(TextVisitor(
            "three letters of x, y, z: lower case extrinsic, upper case intrinsic",
            |s: &str| s.parse().ok(),
        ))
    }
}

impl Serialize for EulerFrame {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(match self {
            Self::Extrinsic => "extrinsic",
            Self::Intrinsic => "intrinsic",
        })
    }
}
impl<'de> Deserialize<'de> for EulerFrame {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_str(TextVisitor(
            "\"extrinsic\" or \"intrinsic\"",
            |s: &str| match s {
                "extrinsic" => Some(Self::Extrinsic),
                "intrinsic" => Some(Self::Intrinsic),
                _ => None,
            },
        ))
    }
}

/// Accepts a string that `parse` turns into a value.
struct TextVisitor<F>(&'static str, F);

impl<V, F: FnOnce(&str) -> Option<V>> de::Visitor<'_> for TextVisitor<F> {
    type Value = V;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0)
    }
    fn visit_str<E: de::Error>(self, s: &str) -> Result<V, E> {
        (self.1)(s).ok_or_else(|| E::invalid_value(de::Unexpected::Str(s), &self.0))
    }
}
