//! # rotcore — every rotation form of ITC Vol. B §3.3.1.2
//!
//! A `no_std` library of 3-D rotations in `f32` and `f64`, following the
//! project's specification (`docs/SPEC.md`, after R. Diamond, International Tables
//! for Crystallography Vol. B §3.3.1.2).
//!
//! ## Conventions (binding on every type)
//! * Right-handed axes, column vectors, `v' = R v`.
//! * **Active** reading by default: a rotation turns the object, axes fixed.
//!   The passive reading is the inverse (transpose); each type's `inverse`
//!   gives it.
//! * Positive angle = right-hand rule about the axis.
//! * **Product order**: `R2 * R1` (and `q2 * q1`) applies `R1` first.
//! * Quaternions are stored **scalar last**: (λ, μ, ν, ρ).
//!
//! ## Where each concept lives
//! Every type is at the crate root (one path per type); a module is public
//! only where free functions whose subject is the module are its API
//! ([`goniometer`], [`series`]).
//!
//! | concept | items |
//! |---|---|
//! | proper rotation matrix | [`Rotation3`] |
//! | orthogonal matrix (±), inversion split | [`Orthogonal3`], [`Handedness`] |
//! | axis–angle (l, m, n, θ) | [`AxisAngle`] |
//! | primitive products, 12 sequences, gimbal lock | [`EulerAngles`], [`EulerAngleSpec`], [`EulerSequence`], [`EulerFrame`], [`Axis`], [`EulerFactorization`], [`GimbalLock`], [`LockedCombination`] |
//! | diffractometer (ω, χ, φ) | [`Diffractometer`], [`DiffractometerFactorization`] |
//! | diagonal form (p, q, r) | [`Pqr`], [`Sign`] |
//! | rotation (Gibbs) vector and its composition laws | [`GibbsVector`], [`GibbsComposition`] |
//! | (λ, μ, ν, ρ), the hub of every conversion | [`Quaternion`] |
//! | Diamond's S and T | [`DiamondS`], [`DiamondT`], [`t_chain`] |
//! | rotation vector θ·axis | [`RotationVector`] |
//! | modified Rodrigues parameters | [`Mrp`] |
//! | rigid transform, `[R \| t]` rows, 4×4 | [`RigidTransform`], [`Matrix4`] |
//! | power series (no matrix) | [`series`] |
//! | factorisation about designated axes | [`ThreeAxes`], [`TwoAxes`], [`Kappa`], [`AxisSolution`], [`goniometer`] |
//! | distances, means, interpolation, uniform sampling | [`geodesic_distance`], [`chordal_distance`], [`RotationMetric`], [`geodesic_mean`], [`chordal_mean`], [`Slerp`], [`random_rotations`], [`UniformSource`] |
//! | superposition of paired point sets (QCP) | [`superpose`], [`Superposition`] |
//! | crystallographic symmetry operators (R, t), ITA classification, unit cells, groups | [`SymOp`], [`OperatorInfo`], [`RotationType`], [`Sense`], [`Element`], [`Fraction`], [`UnitCell`], [`CartesianOp`], [`SymOpGroup`], [`PointGroup`], [`CrystalSystem`], [`SpaceGroup`], [`SettingPreference`], [`SymmetryError`] |
//! | any form ↔ any form | [`RotationForm`] |
//! | small linear algebra, scalar trait, errors | [`Vec3`], [`Matrix3`], [`Real`], [`RotationError`], [`levi_civita`] |
//!
//! ## Naming vocabulary (one word, one meaning)
//! * `from_*` builds `Self` from input that cannot be invalid; `try_*`
//!   builds `Self` from input that is checked and returns
//!   `Result<Self, RotationError>`; `*_unchecked` trusts the caller with the
//!   invariant. `try_new` checks that the input already satisfies the
//!   invariant (e.g. unit norm); `try_from_unnormalized` normalises it.
//! * `to_*` converts `self` to another form.
//! * `factorize` splits a rotation into angles about given axes and returns
//!   a factorisation result (both solutions, gimbal lock), never `Self`
//!   alone; `solve` does the same for designated goniometer axes.
//! * `rotation_at(angles)` is the rotation an axis set produces at a setting.
//! * **Composition order is in the name**: `a.then(&b)` applies `a` first,
//!   then `b`; `b.after(&a)` is the same product. Both equal `b * a`: the
//!   operator reads like the matrix product, `R2 * R1` applies `R1` first.
//! * `rotate` turns a vector actively; `inverse` is the passive reading.
//! * `…_about_axis` takes a direction, `…_about_point` a centre.
//!
//! ## The model in one page
//! * **A rotation is a value with an invariant.** Every form holds a proper
//!   rotation (unit quaternion, orthogonal matrix with det +1, unit axis, …).
//!   Values built from user data go through a `try_*` constructor that
//!   checks finiteness, unit norm or orthogonality within
//!   [`Real::TOLERANCE`] (`1e-5` for `f32`, `1e-9` for `f64`) and returns a
//!   [`RotationError`] saying what was wrong; a `try_from_unnormalized`
//!   constructor normalises on purpose instead. Nothing returns NaN for bad
//!   input, and nothing panics on user data.
//! * **One hub.** Every form converts to and from the unit quaternion
//!   ([`RotationForm`]), so `a.convert::<B>()` works between any two forms;
//!   where a form has a direct formula (axis–angle, Gibbs vector, (p, q, r)
//!   → matrix; primitive products) it is used. Matrix → quaternion is
//!   Shepperd's method, accurate at every angle including θ = π.
//! * **Degenerate cases are values.** Gimbal lock ([`GimbalLock`]), the
//!   infinite Gibbs vector of a half-turn ([`GibbsComposition::HalfTurn`]),
//!   one-parameter families and unreachable targets of a goniometer
//!   ([`AxisSolution`], [`RotationError::Unreachable`]) are returned, not
//!   hidden.
//! * **Active, column vectors, `R2 * R1` applies `R1` first,** scalar-last
//!   quaternions: the conventions above, with the worked numbers of every
//!   formula, are `docs/SPEC.md` in the source repository; each type's page
//!   shows the convention that matters for it in an example.
//! * **Radians everywhere**, except functions whose name says degrees
//!   (`AxisAngle::try_from_degrees`, `EulerAngles::try_from_degrees`,
//!   `Rotation3::try_from_euler_degrees`, `Diffractometer::try_from_degrees`
//!   and their `…_degrees` accessors). `Display` prints angles in degrees
//!   and matrices as aligned rows; a precision applies to every number
//!   (`format!("{:.4}", r)`).
//! * **`f32` and `f64`** through one generic [`Real`] trait; `cast` moves a
//!   value between them (re-projected onto the rotations of the target type).
//!
//! ## Features
//! | feature | what it adds |
//! |---|---|
//! | `std` (default) | the standard library's math |
//! | `libm` | math from `libm`, for `no_std` (`--no-default-features --features libm`) |
//! | `glam` | `From`/`TryFrom` with `Vec3`, `Vec3A`, `Mat3`, `Mat4`, `Quat`, `Affine3A` and their `D…` twins |
//! | `nalgebra` | `From`/`TryFrom` with `Vector3`, `Point3`, `Matrix3`, `Matrix4`, `UnitQuaternion`, `Rotation3`, `Isometry3` |
//! | `mint` | `From`/`TryFrom` with mint's vectors, row and column matrices, quaternions |
//! | `serde` | `Serialize`/`Deserialize` for every form (`no_std`); reading checks the invariant |
//! | `bytemuck` | `Pod`/`Zeroable` for [`Vec3`], [`Matrix3`], [`Matrix4`]; `NoUninit` for the rotation types |
//! | `rand` | any `rand_core` generator as the source of uniform random rotations |
//!
//! Conversions into rotcore's rotation types are `TryFrom` (the other
//! crate's value is checked like user input); conversions out are `From`.
//!
//! ```
//! use rotcore::{AxisAngle, GibbsVector, RotationForm, Vec3};
//! // r = (1, 1, 1) is 120° about [111] (docs/SPEC.md §5).
//! let g = GibbsVector::try_new(Vec3::new(1.0_f64, 1.0, 1.0)).unwrap();
//! let aa: AxisAngle<f64> = g.convert().unwrap();
//! assert!((aa.angle() - 120f64.to_radians()).abs() < 1e-14);
//! // It takes X to Y.
//! let y = g.rotate(Vec3::X);
//! assert!((y - Vec3::Y).norm() < 1e-15);
//! ```
#![no_std]
// `unsafe` is denied except in three modules, each block with its safety
// argument: src/linalg/sse.rs (the f32 quaternion product in SSE
// registers), src/fit/avx.rs (the superposition sums in AVX2, chosen at
// run time) and the `bytemuck` feature's marker impls
// (src/interop/bytemuck.rs).
#![deny(unsafe_code)]
#![cfg_attr(docsrs, feature(doc_cfg))]

#[cfg(not(any(feature = "std", feature = "libm")))]
compile_error!("rotcore needs a math backend: enable the `std` (default) or the `libm` feature");

#[cfg(feature = "std")]
extern crate std;

#[cfg(feature = "alloc")]
extern crate alloc;

mod error;
mod interop;

mod compose;
mod fit;
mod forms;
pub mod goniometer;
mod linalg;
mod sampling;
mod symmetry;

pub use compose::series;
pub use sampling::jacobian;

pub use error::RotationError;
pub use fit::align_vectors::{align_vectors, AlignError, Alignment};
pub use fit::superpose::{
    determined, rmsd_with, superpose, superpose_determined, superpose_trimmed, superposed_rmsd,
    weight_unit, Correlation, KeySolution, Point3, Rounding, Solver, SuperposeError, Superposition,
    Trim,
};
pub use forms::axis_angle::AxisAngle;
pub use forms::diamond::{t_chain, DiamondS, DiamondT};
pub use forms::diffractometer::{Diffractometer, DiffractometerFactorization};
pub use forms::euler::{
    levi_civita, Axis, EulerAngleSpec, EulerAngles, EulerFactorization, EulerFrame, EulerSequence,
    GimbalLock, LockedCombination,
};
pub use forms::form::RotationForm;
pub use forms::gibbs::{GibbsComposition, GibbsVector};
pub use forms::mrp::Mrp;
pub use forms::orthogonal::{Handedness, Orthogonal3};
pub use forms::pqr::{Pqr, Sign};
pub use forms::quaternion::Quaternion;
pub use forms::rigid::RigidTransform;
pub use forms::rotation::Rotation3;
pub use forms::rotvec::RotationVector;
pub use goniometer::axes::{AxisSolution, Kappa, ThreeAxes, TwoAxes};
pub use linalg::matrix3::Matrix3;
pub use linalg::matrix4::Matrix4;
pub use linalg::nearest::nearest_rotation_quaternion;
pub use linalg::real::Real;
pub use linalg::vector::Vec3;
pub use sampling::distance::{
    chordal_distance, geodesic_distance, quaternion_distance, RotationMetric,
};
pub use sampling::grid::HopfGrid;
pub use sampling::interpolate::{InterpolationError, Slerp};
pub use sampling::mean::{chordal_mean, geodesic_mean, ChordalMean, Mean, MeanError};
#[cfg(feature = "rand")]
pub use sampling::random::RandSource;
pub use sampling::random::{random_rotations, UniformSource};
#[cfg(feature = "alloc")]
pub use sampling::spline::{RotationSpline, SplineSample};

pub use symmetry::cell::{CartesianOp, UnitCell};
pub use symmetry::fraction::Fraction;
pub use symmetry::group::{
    CrystalSystem, PointGroup, SymOpGroup, MAX_POINT_GROUP_ORDER, MAX_SPACE_GROUP_ORDER,
};
pub use symmetry::spacegroup::{SettingPreference, SpaceGroup};
pub use symmetry::symelement::{Element, OperatorInfo, RotationType, Sense, Symbol};
pub use symmetry::symerror::SymmetryError;
pub use symmetry::symop::{SeitzPair, SymOp, TRANSLATION_DENOMINATOR};
