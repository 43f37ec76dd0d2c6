//! Detection of wild points: samples a BEM code got wrong (irregular frequencies, ill-conditioned
//! panels), which the toolbox's `EditAB` lets the user click away.
//!
//! Two tests, applied per coupling:
//! - **negative damping** on a diagonal coupling (`Bᵢᵢ(ω) < 0` is impossible for a passive body);
//! - **isolated spikes**: a sample that deviates from the cubic through its two nearest neighbours
//!   on each side by far more than the coupling's typical deviation (median) and by a noticeable
//!   fraction of the coupling's range. Removal is iterative (the worst point first, then the
//!   test is repeated without it), so short clusters of bad points are found one by one.
//!
//! The number removed is capped (default 15 % of the samples), strongest first.

use crate::RadiationData;

/// Which quantity a spike was found in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Added mass `A(ω)`.
    AddedMass,
    /// Damping `B(ω)`.
    Damping,
}

impl Quantity {
    /// `A` or `B`.
    pub fn symbol(self) -> &'static str {
        match self {
            Quantity::AddedMass => "A",
            Quantity::Damping => "B",
        }
    }
}

/// Why a sample was judged wild.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum WildReason {
    /// An isolated spike.
    Spike {
        /// Where it was seen.
        quantity: Quantity,
        /// The sample's value.
        value: f64,
        /// The value the neighbours predict.
        expected: f64,
        /// `|value − expected|` over the coupling's median deviation.
        score: f64,
    },
    /// Negative damping on a diagonal coupling.
    NegativeDamping {
        /// The sample's damping.
        value: f64,
        /// The largest damping of the coupling.
        max: f64,
    },
}

impl std::fmt::Display for WildReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            WildReason::Spike { quantity, value, expected, score } => write!(
                f,
                "spike in {}: {value:.4e} where the neighbours give {expected:.4e} ({score:.0}x the typical deviation)",
                quantity.symbol()
            ),
            WildReason::NegativeDamping { value, max } => {
                write!(f, "negative diagonal damping {value:.4e} (max {max:.4e})")
            }
        }
    }
}

/// A sample judged wild.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WildPoint {
    /// Index in the coupling's data.
    pub index: usize,
    /// Its frequency, rad/s.
    pub omega: f64,
    /// Why.
    pub reason: WildReason,
}

/// Thresholds of [`detect_wild_points`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CleanOptions {
    /// A spike deviates by more than this many median deviations (default 12).
    pub threshold: f64,
    /// ... and by more than this fraction of the coupling's range (default 0.02).
    pub min_relative: f64,
    /// At most this fraction of the samples is removed (default 0.15).
    pub max_fraction: f64,
    /// Whether the coupling is diagonal (then negative damping is wild).
    pub diagonal: bool,
}

impl CleanOptions {
    /// The defaults for a diagonal (`true`) or off-diagonal coupling.
    pub fn new(diagonal: bool) -> Self {
        CleanOptions { threshold: 12.0, min_relative: 0.02, max_fraction: 0.15, diagonal }
    }
}

/// The wild points of one coupling, in the order they were found (worst first within each test).
pub fn detect_wild_points(data: &RadiationData, options: &CleanOptions) -> Vec<WildPoint> {
    let omega = data.omega();
    let n = omega.len();
    let cap = ((n as f64) * options.max_fraction).floor() as usize;
    let mut kept = vec![true; n];
    let mut found = Vec::new();
    if options.diagonal {
        let b = data.damping();
        let max = b.iter().copied().fold(0.0, f64::max);
        let mut neg: Vec<usize> =
            (0..n).filter(|&j| b[j] < -1e-3 * max.max(f64::MIN_POSITIVE)).collect();
        neg.sort_by(|&x, &y| b[x].total_cmp(&b[y]));
        for j in neg.into_iter().take(cap) {
            kept[j] = false;
            found.push(WildPoint {
                index: j,
                omega: omega[j],
                reason: WildReason::NegativeDamping { value: b[j], max },
            });
        }
    }
    let series = [(Quantity::AddedMass, data.added_mass()), (Quantity::Damping, data.damping())];
    while found.len() < cap {
        let mut worst: Option<(usize, WildReason, f64)> = None;
        for &(quantity, x) in &series {
            let (lo, hi) = kept_range(x, &kept);
            let range = hi - lo;
            if range.is_nan() || range <= 0.0 {
                continue;
            }
            let residuals: Vec<(usize, f64, f64)> = (0..n)
                .filter(|&j| kept[j])
                .filter_map(|j| predict(omega, x, &kept, j).map(|p| (j, x[j] - p, p)))
                .collect();
            if residuals.len() < 5 {
                continue;
            }
            let mut abs: Vec<f64> = residuals.iter().map(|r| r.1.abs()).collect();
            abs.sort_by(f64::total_cmp);
            let median = abs[abs.len() / 2].max(1e-9 * range);
            for &(j, r, p) in &residuals {
                let score = r.abs() / median;
                if score > options.threshold
                    && r.abs() > options.min_relative * range
                    && worst.as_ref().is_none_or(|w| score > w.2)
                {
                    worst = Some((
                        j,
                        WildReason::Spike { quantity, value: x[j], expected: p, score },
                        score,
                    ));
                }
            }
        }
        match worst {
            Some((j, reason, _)) => {
                kept[j] = false;
                found.push(WildPoint { index: j, omega: omega[j], reason });
            }
            None => break,
        }
    }
    found
}

fn kept_range(x: &[f64], kept: &[bool]) -> (f64, f64) {
    x.iter()
        .zip(kept)
        .filter(|(_, k)| **k)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (&v, _)| (lo.min(v), hi.max(v)))
}

/// The value at `j` predicted by the Lagrange polynomial through the two nearest kept samples on
/// each side (interior points only: the prediction at the ends would be an extrapolation).
fn predict(omega: &[f64], x: &[f64], kept: &[bool], j: usize) -> Option<f64> {
    let left: Vec<usize> = (0..j).rev().filter(|&i| kept[i]).take(2).collect();
    let right: Vec<usize> = (j + 1..omega.len()).filter(|&i| kept[i]).take(2).collect();
    if left.is_empty() || right.is_empty() {
        return None;
    }
    let nodes: Vec<usize> = left.iter().chain(&right).copied().collect();
    let w = omega[j];
    let mut acc = 0.0;
    for &a in &nodes {
        let mut l = 1.0;
        for &b in &nodes {
            if a != b {
                l *= (w - omega[b]) / (omega[a] - omega[b]);
            }
        }
        acc += l * x[a];
    }
    Some(acc)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn smooth(omega: &[f64]) -> (Vec<f64>, Vec<f64>) {
        // A damped-resonance-like shape: B peaks near 1 rad/s, A dips through it.
        let b = omega.iter().map(|w| w * w / ((1.0 - w * w).powi(2) + 0.25 * w * w)).collect();
        let a = omega
            .iter()
            .map(|w| 2.0 + (1.0 - w * w) / ((1.0 - w * w).powi(2) + 0.25 * w * w))
            .collect();
        (a, b)
    }

    #[test]
    fn smooth_resonance_has_no_wild_point() {
        let omega: Vec<f64> = (1..=60).map(|k| 0.05 * k as f64).collect();
        let (a, b) = smooth(&omega);
        let d = RadiationData::new(omega, a, b).unwrap();
        assert!(detect_wild_points(&d, &CleanOptions::new(true)).is_empty());
    }

    #[test]
    fn injected_spikes_and_negative_damping_are_found() {
        let omega: Vec<f64> = (1..=60).map(|k| 0.05 * k as f64).collect();
        let (mut a, mut b) = smooth(&omega);
        b[40] *= 3.0; // a spike in B at 2.05 rad/s
        a[20] += 1.5; // a spike in A at 1.05 rad/s
        b[50] = -0.2; // negative damping at 2.55 rad/s
        let d = RadiationData::new(omega, a, b).unwrap();
        let found = detect_wild_points(&d, &CleanOptions::new(true));
        let mut idx: Vec<usize> = found.iter().map(|p| p.index).collect();
        idx.sort_unstable();
        assert_eq!(idx, vec![20, 40, 50], "{found:?}");
        assert!(matches!(found[0].reason, WildReason::NegativeDamping { .. }));
        // Off the diagonal, negative damping is physical and only spikes count.
        let found = detect_wild_points(&d, &CleanOptions::new(false));
        assert!(found.iter().all(|p| matches!(p.reason, WildReason::Spike { .. })));
    }

    #[test]
    fn removal_is_capped() {
        let omega: Vec<f64> = (1..=20).map(|k| 0.1 * k as f64).collect();
        let (a, mut b) = smooth(&omega);
        for j in [3, 6, 9, 12, 15] {
            b[j] = -1.0;
        }
        let d = RadiationData::new(omega, a, b).unwrap();
        assert_eq!(detect_wild_points(&d, &CleanOptions::new(true)).len(), 3, "15 % of 20 samples");
    }
}
