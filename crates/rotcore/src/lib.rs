//! # rotcore — every rotation form of ITC Vol. B §3.3.1.2
//!
//! A `no_std` library of 3-D rotations in `f32` and `f64`, following the
//! project's specification (`SPEC.md`, after R. Diamond, International Tables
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
//! ## One form per module
//! | form | type | module |
//! |---|---|---|
//! | proper rotation matrix | [`Rotation3`] | `rotation` |
//! | orthogonal matrix (±) | [`Orthogonal3`] | `orthogonal` |
//! | axis–angle (l, m, n, θ) | [`AxisAngle`] | `axis_angle` |
//! | primitive products, 12 sequences | [`EulerAngles`] | `euler` |
//! | diffractometer (ω, χ, φ) | [`Diffractometer`] | `diffractometer` |
//! | diagonal form (p, q, r) | [`Pqr`] | `pqr` |
//! | rotation (Gibbs) vector | [`GibbsVector`] | `gibbs` |
//! | (λ, μ, ν, ρ) | [`Quaternion`] | `quaternion` |
//! | Diamond's S and T | [`DiamondS`], [`DiamondT`] | `diamond` |
//! | rotation vector θ·axis | [`RotationVector`] | `rotvec` |
//! | modified Rodrigues parameters | [`Mrp`] | `mrp` |
//! | rigid transform / 4×4 | [`RigidTransform`] | `rigid` |
//! | power series | [`series::rotate_by_series`] | `series` |
//! | superposition of paired point sets (QCP) | [`superpose`], [`Superposition`] | `superpose` |
//! | factorisation about designated axes | [`ThreeAxes`], [`TwoAxes`], [`Kappa`] | `goniometer` |
//!
//! ```
//! use rotcore::{AxisAngle, GibbsVector, RotationForm, Vec3};
//! // r = (1, 1, 1) is 120° about [111] (SPEC.md §5).
//! let g = GibbsVector::try_new(Vec3::new(1.0_f64, 1.0, 1.0)).unwrap();
//! let aa: AxisAngle<f64> = g.convert().unwrap();
//! assert!((aa.angle() - 120f64.to_radians()).abs() < 1e-14);
//! // It takes X to Y.
//! let y = g.rotate(Vec3::X);
//! assert!((y - Vec3::Y).norm() < 1e-15);
//! ```
#![no_std]
#![forbid(unsafe_code)]
#![cfg_attr(docsrs, feature(doc_cfg))]

#[cfg(not(any(feature = "std", feature = "libm")))]
compile_error!("rotcore needs a math backend: enable the `std` (default) or the `libm` feature");

#[cfg(feature = "std")]
extern crate std;

mod align_vectors;
pub mod axis_angle;
pub mod diamond;
pub mod diffractometer;
pub mod distance;
pub mod error;
pub mod euler;
pub mod form;
pub mod gibbs;
#[cfg(feature = "glam")]
pub mod glam_interop;
pub mod goniometer;
pub mod grid;
pub mod interpolate;
pub mod jacobian;
pub mod matrix3;
pub mod matrix4;
pub mod mean;
pub mod mrp;
pub mod nearest;
pub mod orthogonal;
pub mod power;
pub mod pqr;
pub mod quaternion;
pub mod random;
pub mod real;
pub mod rigid;
pub mod rotation;
pub mod rotvec;
pub mod series;
mod superpose;
pub mod vector;

mod cell;
mod fraction;
mod group;
mod symelement;
mod symerror;
mod symop;
mod symop_parse;

pub use align_vectors::{align_vectors, AlignError, Alignment};
pub use axis_angle::AxisAngle;
pub use diamond::{t_chain, DiamondS, DiamondT};
pub use diffractometer::{Diffractometer, DiffractometerFactorization};
pub use distance::{chordal_distance, geodesic_distance, quaternion_distance, RotationMetric};
pub use error::RotationError;
pub use euler::{
    Axis, EulerAngleSpec, EulerAngles, EulerFactorization, EulerSequence, Frame, GimbalLock,
    LockedCombination,
};
pub use form::RotationForm;
pub use gibbs::{GibbsComposition, GibbsVector};
pub use goniometer::{AxisSolution, Kappa, ThreeAxes, TwoAxes};
pub use grid::HopfGrid;
pub use interpolate::{InterpolationError, Slerp};
pub use matrix3::Matrix3;
pub use matrix4::Matrix4;
pub use mean::{chordal_mean, geodesic_mean, ChordalMean, Mean, MeanError};
pub use mrp::Mrp;
pub use orthogonal::{Handedness, Orthogonal3};
pub use pqr::{Pqr, Sign};
pub use quaternion::Quaternion;
#[cfg(feature = "rand")]
pub use random::RandSource;
pub use random::{random_rotations, UniformSource};
pub use real::Real;
pub use rigid::RigidTransform;
pub use rotation::Rotation3;
pub use rotvec::RotationVector;
pub use superpose::{
    rmsd_with, superpose, superpose_trimmed, superposed_rmsd, Correlation, KeySolution, Point3,
    Solver, SuperposeError, Superposition, Trim,
};
pub use vector::Vec3;

pub use cell::{CartesianOp, UnitCell};
pub use fraction::Fraction;
pub use group::{
    CrystalSystem, PointGroup, SymOpGroup, MAX_POINT_GROUP_ORDER, MAX_SPACE_GROUP_ORDER,
};
pub use symelement::{Element, OperatorInfo, RotationType, Sense, Symbol};
pub use symerror::SymmetryError;
pub use symop::{SeitzPair, SymOp, TRANSLATION_DENOMINATOR};
