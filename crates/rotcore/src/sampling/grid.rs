//! Deterministic orientation grids of SO(3): the Hopf-fibration grid of
//! Yershova, Jain, LaValle & Mitchell (2010, "Generating uniform
//! incremental grids on SO(3) using the Hopf fibration", Int. J. Robotics
//! Research 29, 801–812), as orientation searches in molecular replacement,
//! docking and cryo-EM use.
//!
//! **Construction.** SO(3) is a circle bundle over the sphere S²: in Hopf
//! coordinates (θ, φ) on S² and ψ on the fibre,
//!
//! ```text
//! ρ = cos(θ/2) cos(ψ/2)    λ = cos(θ/2) sin(ψ/2)
//! μ = sin(θ/2) cos(φ + ψ/2)    ν = sin(θ/2) sin(φ + ψ/2)
//! ```
//!
//! with ψ ∈ [0, 2π) covering every rotation once. The grid of level `r` is
//! the product of the HEALPix pixel centres of S² at `N_side = 2^r`
//! (12·4^r equal-area pixels, Górski et al. 2005, ring scheme) and
//! `6·2^r` equally spaced fibre angles ψ = (k + ½)·2π/(6·2^r): `72·8^r`
//! rotations, each level halving the spacing.
//!
//! **Covering radius.** [`HopfGrid::covering_radius`] is the largest angle
//! from any rotation to its nearest grid point (Yershova's *dispersion*),
//! as measured: the largest nearest-point distance found over 10⁶ uniform
//! random rotations and a local ascent from the worst hundred, plus 2 %
//! margin; `tests/grid.rs` checks it against fresh random rotations.
//! [`HopfGrid::min_separation`] is the smallest angle between two grid
//! points, measured over all pairs of neighbours.
//!
//! | level | rotations | covering radius | min. separation |
//! |---|---|---|---|
//! | 0 | 72 | 1.0021 rad (57.4°) | 1.0168 rad |
//! | 1 | 576 | 0.4962 rad (28.4°) | 0.4858 rad |
//! | 2 | 4 608 | 0.2476 rad (14.2°) | 0.2211 rad |
//! | 3 | 36 864 | 0.1237 rad (7.09°) | 0.1062 rad |
//! | 4 | 294 912 | 0.0619 rad (3.55°) | 0.0520 rad |
//!
//! Each level halves both; the ratio of covering radius to separation
//! stays near 1.1–1.2, the mark of a near-uniform grid.
//!
//! ```
//! use rotcore::{HopfGrid, Quaternion};
//! // The coarsest grid that keeps every rotation within 10° of a point.
//! let g = HopfGrid::with_covering_radius(10f64.to_radians()).unwrap();
//! assert_eq!(g.level(), 3);
// Level 3 is 36 864 rotations, 0.1237 rad apart at most.
//! assert_eq!(g.len(), 36_864);
//! let first: Quaternion<f64> = g.rotation(0);
//! assert!(first.angle() > 0.0);
//! assert_eq!(g.iter::<f32>().count(), g.len());
//! ```

use crate::{Quaternion, Real, Vec3};

/// Measured covering radius (radians) of levels 0, 1, 2, … (see the module
/// documentation for how), 2 % margin included.
const COVERING: [f64; 5] = [1.0021, 0.4962, 0.2476, 0.1237, 0.0619];

/// Measured smallest angle between two points of levels 0, 1, 2, …
const SEPARATION: [f64; 5] = [1.0168, 0.4858, 0.2211, 0.1062, 0.0520];

/// The Hopf-fibration grid of SO(3) at a level `0 ..= HopfGrid::MAX_LEVEL`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct HopfGrid {
    level: u32,
}

impl HopfGrid {
    /// The finest level offered (72·8⁴ = 294 912 rotations).
    pub const MAX_LEVEL: u32 = 4;

    /// The grid of `level` (72·8^level rotations), or `None` above
    /// [`HopfGrid::MAX_LEVEL`].
    #[must_use]
    pub const fn new(level: u32) -> Option<Self> {
        if level <= Self::MAX_LEVEL {
            Some(Self { level })
        } else {
            None
        }
    }

    /// The coarsest grid whose covering radius is at most `angle`
    /// (radians), or `None` when even the finest is coarser.
    #[must_use]
    pub fn with_covering_radius<T: Real>(angle: T) -> Option<Self> {
        (0..=Self::MAX_LEVEL)
            .find(|&l| COVERING[l as usize] <= angle.to_f64())
            .map(|level| Self { level })
    }

    /// The level.
    #[must_use]
    pub const fn level(&self) -> u32 {
        self.level
    }

    /// `N_side = 2^level` of the HEALPix sphere grid.
    #[must_use]
    pub const fn n_side(&self) -> usize {
        1 << self.level
    }

    /// Number of points on the sphere (12·N_side²).
    #[must_use]
    pub const fn sphere_points(&self) -> usize {
        12 * self.n_side() * self.n_side()
    }

    /// Number of fibre angles (6·N_side).
    #[must_use]
    pub const fn circle_points(&self) -> usize {
        6 * self.n_side()
    }

    /// Number of rotations, 72·8^level.
    #[must_use]
    pub const fn len(&self) -> usize {
        self.sphere_points() * self.circle_points()
    }

    /// Always `false` (every level has points).
    #[must_use]
    pub const fn is_empty(&self) -> bool {
        false
    }

    /// The measured covering radius (radians): every rotation lies within
    /// this angle of some grid point.
    #[must_use]
    pub fn covering_radius<T: Real>(&self) -> T {
        T::from_f64(COVERING[self.level as usize])
    }

    /// The measured smallest angle (radians) between two grid points.
    #[must_use]
    pub fn min_separation<T: Real>(&self) -> T {
        T::from_f64(SEPARATION[self.level as usize])
    }

    /// Pixel centre `p` of the HEALPix ring scheme as (cos θ, φ).
    #[allow(clippy::cast_precision_loss)]
    fn pixel_centre<T: Real>(&self, p: usize) -> (T, T) {
        let ns = self.n_side();
        let npix = self.sphere_points();
        let ncap = 2 * ns * (ns - 1);
        let f = |x: usize| T::from_f64(x as f64);
        let nsf = f(ns);
        let three = T::from_u32(3);
        if p < ncap {
            // North polar cap: ring i (1 ..= N_side − 1) holds 4i pixels.
            let i = ring_of(p);
            let j = p - 2 * i * (i - 1);
            let z = T::ONE - f(i * i) / (three * nsf * nsf);
            let phi = (f(j) + T::HALF) * T::FRAC_PI_2 / f(i);
            (z, phi)
        } else if p < npix - ncap {
            let q = p - ncap;
            let i = q / (4 * ns) + ns;
            let j = q % (4 * ns);
            let shift = if (i - ns).is_multiple_of(2) {
                T::HALF
            } else {
                T::ZERO
            };
            let z = (f(4 * ns) - f(2 * i)) / (three * nsf);
            let phi = (f(j) + shift) * T::FRAC_PI_2 / nsf;
            (z, phi)
        } else {
            // South cap, mirrored.
            let q = npix - 1 - p;
            let i = ring_of(q);
            let j = 4 * i - 1 - (q - 2 * i * (i - 1));
            let z = f(i * i) / (three * nsf * nsf) - T::ONE;
            let phi = (f(j) + T::HALF) * T::FRAC_PI_2 / f(i);
            (z, phi)
        }
    }

    /// Rotation `i` (0 ≤ i < len), sphere pixel `i / circle_points()` and
    /// fibre angle `i % circle_points()`.
    ///
    /// # Panics
    /// If `i >= len()`.
    #[must_use]
    #[allow(clippy::cast_precision_loss)]
    pub fn rotation<T: Real>(&self, i: usize) -> Quaternion<T> {
        assert!(i < self.len(), "grid index {i} out of range");
        let m = self.circle_points();
        let (z, phi) = self.pixel_centre::<T>(i / m);
        let psi = (T::from_f64((i % m) as f64) + T::HALF) * T::TAU / T::from_f64(m as f64);
        hopf(z, phi, psi)
    }

    /// Every rotation of the grid, in index order.
    pub fn iter<T: Real>(&self) -> impl Iterator<Item = Quaternion<T>> + '_ {
        (0..self.len()).map(|i| self.rotation(i))
    }
}

/// Ring (1-based) of polar-cap pixel `p`: the largest `i` with
/// `2i(i − 1) ≤ p`.
fn ring_of(p: usize) -> usize {
    let mut i = 1;
    while 2 * (i + 1) * i <= p {
        i += 1;
    }
    i
}

/// The rotation at Hopf coordinates (cos θ, φ, ψ).
fn hopf<T: Real>(z: T, phi: T, psi: T) -> Quaternion<T> {
    // cos(θ/2) = √((1 + z)/2), sin(θ/2) = √((1 − z)/2).
    let c = ((T::ONE + z) * T::HALF).max(T::ZERO).sqrt();
    let s = ((T::ONE - z) * T::HALF).max(T::ZERO).sqrt();
    let (sp, cp) = (psi * T::HALF).sin_cos();
    let (sa, ca) = (phi + psi * T::HALF).sin_cos();
    Quaternion::from_parts_normalized(Vec3::new(c * sp, s * ca, s * sa), c * cp)
}
