//! Helpers shared by rotgpu's integration tests.
#![allow(dead_code)]

use rotcore::{Quaternion, RigidTransform, Vec3};

/// Deterministic pseudo-random numbers (SplitMix64).
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in [−1, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        #[allow(clippy::cast_precision_loss)]
        let u = (z >> 11) as f64 / (1u64 << 53) as f64;
        2.0 * u - 1.0
    }

    /// A random rotation with a translation of up to `shift` per axis.
    pub fn rigid(&mut self, shift: f64) -> RigidTransform<f64> {
        let q = loop {
            if let Ok(q) = Quaternion::try_from_unnormalized(
                self.unit(),
                self.unit(),
                self.unit(),
                self.unit(),
            ) {
                break q;
            }
        };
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
