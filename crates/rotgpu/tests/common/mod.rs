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
    /// A protein-like chain of `n` atoms near `at`.
    fn chain(&mut self, n: usize, at: [f64; 3]) -> Vec<[f32; 3]>;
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

    /// A protein-like chain: a random walk of 3.8 Å steps that keeps
    /// turning back (so it stays globular), centred near `at`.
    #[allow(clippy::cast_possible_truncation)]
    fn chain(&mut self, n: usize, at: [f64; 3]) -> Vec<[f32; 3]> {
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
