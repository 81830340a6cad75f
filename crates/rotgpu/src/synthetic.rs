//! Seeded synthetic coordinates for demos, benchmarks and tests
//! (reproducible on every platform: xorshift64, no dependencies).

/// xorshift64: a tiny, fast, seeded generator of uniform numbers.
#[derive(Clone, Debug)]
pub struct Xorshift(u64);

impl Xorshift {
    /// A generator from `seed` (0 is replaced by 1: xorshift needs a non-zero state).
    #[must_use]
    pub const fn new(seed: u64) -> Self {
        Self(if seed == 0 { 1 } else { seed })
    }
    /// Uniform in [−1, 1).
    pub fn symmetric(&mut self) -> f64 {
        let mut s = self.0;
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        self.0 = s;
        #[allow(clippy::cast_precision_loss)]
        let u = (s >> 11) as f64 / (1u64 << 53) as f64;
        u * 2.0 - 1.0
    }
}

/// `n` points uniform in the cube [−half, half)³.
#[must_use]
pub fn cube(n: usize, half: f64, seed: u64) -> Vec<[f32; 3]> {
    let mut r = Xorshift::new(seed);
    #[allow(clippy::cast_possible_truncation)]
    (0..n)
        .map(|_| [r.symmetric(), r.symmetric(), r.symmetric()].map(|x| (x * half) as f32))
        .collect()
}

/// `n` atoms uniform in a ball of `radius` Å (a globular molecule).
#[must_use]
pub fn globule(n: usize, radius: f64, seed: u64) -> Vec<[f32; 3]> {
    let mut r = Xorshift::new(seed);
    (0..n)
        .map(|_| loop {
            let p = [r.symmetric(), r.symmetric(), r.symmetric()];
            if p.iter().map(|x| x * x).sum::<f64>() <= 1.0 {
                #[allow(clippy::cast_possible_truncation)]
                return p.map(|x| (x * radius) as f32);
            }
        })
        .collect()
}
