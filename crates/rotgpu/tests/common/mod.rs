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

    /// A protein-like chain: a random walk of 3.8 Å steps that keeps
    /// turning back (so it stays globular), centred near `at`.
    #[allow(clippy::cast_possible_truncation)]
    pub fn chain(&mut self, n: usize, at: [f64; 3]) -> Vec<[f32; 3]> {
        let mut p = at;
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            let d = loop {
                let d = [self.unit(), self.unit(), self.unit()];
                let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                if l > 0.1 && l <= 1.0 {
                    break d.map(|x| 3.8 * x / l);
                }
            };
            // Pull back towards `at` (radius of gyration ~ 20 Å).
            for k in 0..3 {
                p[k] += d[k] - 0.02 * (p[k] - at[k]);
            }
            out.push(p.map(|x| x as f32));
        }
        out
    }
}

/// `t` applied to `points` in f64, with uniform noise of up to `noise` Å
/// per coordinate.
pub fn moved(
    points: &[[f32; 3]],
    t: &RigidTransform<f64>,
    noise: f64,
    rng: &mut Rng,
) -> Vec<[f32; 3]> {
    #[allow(clippy::cast_possible_truncation)]
    points
        .iter()
        .map(|p| {
            let q = t.transform_point(Vec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])));
            [q.x, q.y, q.z].map(|x| (x + noise * rng.unit()) as f32)
        })
        .collect()
}
