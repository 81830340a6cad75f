//! Helpers shared by rotgpu's integration tests: the workspace's one
//! generator, and the inputs they build from it.
#![allow(dead_code)]

use rotcore::{Quaternion, RigidTransform, Vec3};
pub use testkit::SplitMix64 as Rng;

/// Coordinates and transforms drawn from an [`Rng`].
pub trait Inputs {
    /// `n` points with coordinates uniform in [−r, r), as f32.
    fn points(&mut self, n: usize, r: f64) -> Vec<[f32; 3]>;
    /// A random rotation (four uniform numbers normalised).
    fn rotation(&mut self) -> Quaternion<f64>;
    /// A random rotation with a translation of up to `shift` per axis.
    fn rigid(&mut self, shift: f64) -> RigidTransform<f64>;
}

impl Inputs for Rng {
    #[allow(clippy::cast_possible_truncation)]
    fn points(&mut self, n: usize, r: f64) -> Vec<[f32; 3]> {
        (0..n)
            .map(|_| [0; 3].map(|_| (r * self.unit()) as f32))
            .collect()
    }

    fn rotation(&mut self) -> Quaternion<f64> {
        loop {
            if let Ok(q) = Quaternion::try_from_unnormalized(
                self.unit(),
                self.unit(),
                self.unit(),
                self.unit(),
            ) {
                return q;
            }
        }
    }

    fn rigid(&mut self, shift: f64) -> RigidTransform<f64> {
        let q = self.rotation();
        RigidTransform::new(
            q,
            Vec3::new(
                shift * self.unit(),
                shift * self.unit(),
                shift * self.unit(),
            ),
        )
    }
}
