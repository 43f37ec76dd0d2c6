//! Known rational functions and sampling grids for fdi's tests and benchmarks.
//!
//! Depends on fdi-poly only and returns fdi-poly types and plain `Vec`s, never fdi-fit types:
//! fdi-fit dev-depends on this crate, and a testkit using fdi-fit types would compile a second,
//! incompatible copy of it.

use fdi_poly::{Complex64, Polynomial, RationalFunction};

/// `n` logarithmically spaced frequencies from `lo` to `hi` (rad/s), both included.
///
/// # Panics
///
/// Panics unless `0 < lo < hi` and `n >= 2` (caller bug).
pub fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    assert!(lo > 0.0 && hi > lo && n >= 2, "log_grid needs 0 < lo < hi and n >= 2");
    let (a, b) = (lo.ln(), hi.ln());
    (0..n).map(|k| (a + (b - a) * k as f64 / (n - 1) as f64).exp()).collect()
}

/// A pole specification: a real pole at `-omega_n` (`zeta >= 1` is treated as real), or a
/// complex pair with natural frequency `omega_n` (rad/s) and damping ratio `zeta`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoleSpec {
    /// Natural frequency, rad/s.
    pub omega_n: f64,
    /// Damping ratio; `>= 1` means one real pole at `-omega_n`.
    pub zeta: f64,
}

/// The poles described by `specs` (pairs give two conjugate poles).
pub fn poles(specs: &[PoleSpec]) -> Vec<Complex64> {
    let mut v = Vec::new();
    for s in specs {
        if s.zeta >= 1.0 {
            v.push(Complex64::new(-s.omega_n, 0.0));
        } else {
            let re = -s.zeta * s.omega_n;
            let im = s.omega_n * (1.0 - s.zeta * s.zeta).sqrt();
            v.push(Complex64::new(re, im));
            v.push(Complex64::new(re, -im));
        }
    }
    v
}

/// The stable rational function `num(s) / Π(s - pᵢ)` with monic denominator.
///
/// # Panics
///
/// Panics if `specs` has non-finite entries (caller bug).
pub fn rational(num: Polynomial, specs: &[PoleSpec]) -> RationalFunction {
    let den = Polynomial::from_roots(&poles(specs)).expect("pole specs give conjugate pairs");
    RationalFunction::new(num, den)
}

/// Samples `h` on the imaginary axis at `omega`.
pub fn sample(h: &RationalFunction, omega: &[f64]) -> Vec<Complex64> {
    h.freq_response(omega)
}

/// A small deterministic pseudo-random generator (SplitMix64) for seeded test inputs.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator with the given seed.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    /// Next value uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Next value uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// A standard normal value (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(f64::MIN_POSITIVE);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// Adds complex Gaussian noise of relative level `level` to each sample:
/// `h · (1 + level · (n₁ + j n₂)/√2)`, so the expected relative error is `level`.
pub fn add_noise(h: &[Complex64], level: f64, rng: &mut Rng) -> Vec<Complex64> {
    h.iter()
        .map(|&v| {
            let n = Complex64::new(rng.normal(), rng.normal()) * (level / std::f64::consts::SQRT_2);
            v * (Complex64::new(1.0, 0.0) + n)
        })
        .collect()
}

/// A fluid-memory-like kernel `K(s) = s P'(s)/Q(s)` of order `n = specs` poles count, with
/// `deg P' = n - 2` chosen so that `K` is passive-looking: numerator `gain · s · Π(s + zᵢ)`.
pub fn kernel(gain: f64, zeros: &[f64], specs: &[PoleSpec]) -> RationalFunction {
    let mut num = Polynomial::new(vec![0.0, gain]);
    for &z in zeros {
        num = &num * &Polynomial::new(vec![z, 1.0]);
    }
    rational(num, specs)
}
