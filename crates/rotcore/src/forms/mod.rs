//! Every rotation form of docs/SPEC.md, one file each, and the `RotationForm` hub.

pub(crate) mod axis_angle;
pub(crate) mod degrees;
pub(crate) mod diamond;
pub(crate) mod diffractometer;
pub(crate) mod euler;
pub(crate) mod form;
pub(crate) mod gibbs;
pub(crate) mod mrp;
pub(crate) mod orthogonal;
pub(crate) mod pqr;
pub(crate) mod quaternion;
pub(crate) mod rigid;
pub(crate) mod rotation;
pub(crate) mod rotvec;
pub(crate) mod text;
