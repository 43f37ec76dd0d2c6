//! Detection of wild points: samples a BEM code got wrong (irregular frequencies, ill-conditioned
//! panels), which the toolbox's `EditAB` lets the user click away.
//!
//! The tests, applied per coupling by [`detect_wild_points`] in this order:
//! - **negative damping** on a diagonal coupling (`Bᵢᵢ(ω) < 0` is impossible for a passive body);
//! - **irregular-frequency bands** ([`bands`], in `clean/band.rs`): a run of 2 to
//!   [`BAND_MAX_LEN`] neighbouring samples that departs together from the cubic through the
//!   samples on both sides of it, by far more than the coupling's typical deviation (median),
//!   by more than [`BAND_RANGE_FRACTION`] of its range at both ends of the run, and by
//!   [`BAND_CONTRAST`] times more than the neighbours deviate once the run is left out (a band
//!   seen in A and B at the same samples needs only [`BAND_JOINT_CONTRAST`] in each). Why: the
//!   spike test below predicts each sample from its neighbours, and inside a band the
//!   neighbours are bad too, so it misses bands or finds them one sample at a time by luck.
//!   The contrast is what keeps a resolved resonance peak: its flanks curve as much as the
//!   peak departs from the cubic through them;
//! - **isolated spikes** ([`spikes`]): a sample that deviates from the cubic through its two
//!   nearest neighbours on each side by far more than the coupling's typical deviation (median),
//!   by a noticeable fraction of the coupling's range, by [`WILD_CONTRAST`] times more than
//!   its neighbours do once it is left out, and whose removal clearly smooths its
//!   neighbourhood. Removal is iterative, so short clusters of bad points are found one by one;
//! - **Kramers–Kronig consistency** ([`kramers_kronig`], in `clean/kk.rs`), only when
//!   [`CleanOptions::kramers_kronig`] is set: samples where A and B contradict each other, the
//!   one predicted from the other by the Hilbert transform. It is off by default because the
//!   piecewise-linear transform is inaccurate near a resonance sampled by only a few points
//!   across its bandwidth, where it would flag good samples (see its documentation).
//!
//! Every threshold was checked against 2000 exact rational kernels of orders 2 to 8 sampled on
//! 30 to 100 log or linear points, every pole resolved by the grid (a pair by at least three
//! samples across its half-power bandwidth, 404 of them with a ζ = 0.05 pair), in the
//! `clean/random.rs` loop: the band test flags nothing, nor does the Kramers–Kronig check on
//! the 740 with ten samples or more across every bandwidth. The spike test, which flagged
//! samples in 133 of them (6.7 %, up to 3 samples each), still flags one or two samples in 25
//! (1.3 %), next to an end or where a pair has only three samples across its bandwidth, at 16
//! to 42 % of the range: the cubic through four neighbours cannot follow those curves, and a
//! single sample cannot be told from a spike by its neighbours alone. A light resonance
//! (ζ = 0.1) with 2.5 samples or more across its bandwidth is not flagged; with 2, and the
//! peak between samples, its top sample is taken for a spike.
//!
//! `fdi inspect` reports the spikes that `fdi fit --auto-clean` removes (the bands and the
//! Kramers–Kronig check are `fdi fit`'s only for now).
//!
//! The number removed is capped (default 15 % of the samples), strongest first within each
//! test; a band is removed whole or not at all.

use crate::RadiationData;

mod band;
mod kk;
#[cfg(test)]
mod random;

pub use band::{
    BAND_CONTRAST, BAND_JOINT_CONTRAST, BAND_MAX_LEN, BAND_RANGE_FRACTION, Band, bands,
};
pub use kk::{KK_K_FRACTION, KK_MAD_FACTOR, KkCheck, KkFlag, kramers_kronig};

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
        /// `|value − expected|` as a fraction of the coupling's range.
        relative: f64,
    },
    /// A sample of an irregular-frequency band ([`bands`]); every sample of the band carries
    /// the band's description.
    Band {
        /// The quantity the band departs most in.
        quantity: Quantity,
        /// Whether A and B both show it.
        both: bool,
        /// Frequency of the band's first sample, rad/s.
        first_omega: f64,
        /// Frequency of its last sample, rad/s.
        last_omega: f64,
        /// Number of samples in the band.
        samples: usize,
        /// The value of the band's sample furthest from the smooth curve.
        peak_value: f64,
        /// The smooth curve's value there.
        peak_expected: f64,
        /// `|peak_value − peak_expected|` as a fraction of the coupling's range.
        relative: f64,
    },
    /// A and B contradict each other at this sample ([`kramers_kronig`]).
    KramersKronig {
        /// The quantity that disagrees with what the other implies.
        quantity: Quantity,
        /// Its value.
        value: f64,
        /// What the other quantity implies.
        expected: f64,
        /// The residual in the units of `K(jω)` as a fraction of `max |K(jω)|`.
        relative: f64,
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
            WildReason::Spike { quantity, value, expected, relative } => write!(
                f,
                "spike in {}: {value:.4e} where the neighbours give {expected:.4e} ({:.0} % of the range)",
                quantity.symbol(),
                100.0 * relative
            ),
            WildReason::Band {
                quantity,
                both,
                first_omega,
                last_omega,
                samples,
                peak_value,
                peak_expected,
                relative,
            } => {
                write!(
                    f,
                    "irregular-frequency band {first_omega:.3}-{last_omega:.3} rad/s ({samples} samples{}): ",
                    if both { ", in A and B" } else { "" }
                )?;
                let q = quantity.symbol();
                let pct = 100.0 * relative;
                // A ratio reads well only where the smooth curve is clearly away from zero and
                // the band has the same sign.
                let ratio = peak_value / peak_expected;
                if ratio.is_finite() && ratio > 0.0 && peak_expected.abs() > 0.1 * peak_value.abs()
                {
                    write!(
                        f,
                        "{q} {ratio:.2}x the smooth curve ({peak_value:.4e} where it gives {peak_expected:.4e}, {pct:.0} % of the range)"
                    )
                } else {
                    write!(
                        f,
                        "{q} {peak_value:.4e} where the smooth curve gives {peak_expected:.4e} ({pct:.0} % of the range)"
                    )
                }
            }
            WildReason::KramersKronig { quantity, value, expected, relative } => {
                let (q, other) = match quantity {
                    Quantity::AddedMass => ("A", "B"),
                    Quantity::Damping => ("B", "A"),
                };
                write!(
                    f,
                    "A and B inconsistent (Kramers-Kronig): {q} {value:.4e} where {other} implies {expected:.4e} ({:.0} % of max |K|)",
                    100.0 * relative
                )
            }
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
    /// At most this fraction of the samples is removed (default 0.15).
    pub max_fraction: f64,
    /// Whether the coupling is diagonal (then negative damping is wild).
    pub diagonal: bool,
    /// Whether to run the Kramers–Kronig check ([`kramers_kronig`]) after the other tests
    /// (default `false`: it needs several samples across every resonance).
    pub kramers_kronig: bool,
}

impl CleanOptions {
    /// The defaults for a diagonal (`true`) or off-diagonal coupling.
    pub fn new(diagonal: bool) -> Self {
        CleanOptions { max_fraction: 0.15, diagonal, kramers_kronig: false }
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
    // Irregular-frequency bands, A and B together, on the samples left: strongest first, each
    // whole or not at all.
    let mut found_bands = bands(
        omega,
        data.added_mass(),
        data.damping(),
        &kept.iter().map(|k| !k).collect::<Vec<_>>(),
    );
    found_bands.sort_by(|x, y| y.relative.total_cmp(&x.relative));
    for band in found_bands {
        let members: Vec<usize> = (band.first..=band.last).filter(|&j| kept[j]).collect();
        if found.len() + members.len() > cap {
            continue;
        }
        let reason = WildReason::Band {
            quantity: band.quantity,
            both: band.both,
            first_omega: omega[band.first],
            last_omega: omega[band.last],
            samples: members.len(),
            peak_value: band.peak_value,
            peak_expected: band.peak_expected,
            relative: band.relative,
        };
        for j in members {
            kept[j] = false;
            found.push(WildPoint { index: j, omega: omega[j], reason });
        }
    }
    // Spikes in A and in B, on the samples left, strongest first (deviation relative to the
    // coupling's range), up to the cap.
    let idx: Vec<usize> = (0..n).filter(|&j| kept[j]).collect();
    let w: Vec<f64> = idx.iter().map(|&j| omega[j]).collect();
    let mut spiky: Vec<(usize, WildReason, f64)> = Vec::new();
    for (quantity, x) in
        [(Quantity::AddedMass, data.added_mass()), (Quantity::Damping, data.damping())]
    {
        let v: Vec<f64> = idx.iter().map(|&j| x[j]).collect();
        let (lo, hi) = kept_range(&v);
        let range = (hi - lo).max(f64::MIN_POSITIVE);
        for o in spikes(&w, &v) {
            let j = idx[o.index];
            let reason = WildReason::Spike {
                quantity,
                value: x[j],
                expected: o.expected,
                relative: o.deviation / range,
            };
            spiky.push((j, reason, o.deviation / range));
        }
    }
    spiky.sort_by(|a, b| b.2.total_cmp(&a.2));
    for (j, reason, _) in spiky {
        if found.len() >= cap {
            break;
        }
        if kept[j] {
            kept[j] = false;
            found.push(WildPoint { index: j, omega: omega[j], reason });
        }
    }
    // Kramers–Kronig, when asked for, on the samples left (worst first).
    if options.kramers_kronig && found.len() < cap {
        let idx: Vec<usize> = (0..n).filter(|&j| kept[j]).collect();
        let pick = |v: &[f64]| idx.iter().map(|&j| v[j]).collect::<Vec<f64>>();
        if let Ok(rest) =
            RadiationData::new(pick(omega), pick(data.added_mass()), pick(data.damping()))
        {
            for flag in kramers_kronig(&rest).flagged {
                if found.len() >= cap {
                    break;
                }
                let j = idx[flag.index];
                kept[j] = false;
                found.push(WildPoint {
                    index: j,
                    omega: omega[j],
                    reason: WildReason::KramersKronig {
                        quantity: flag.quantity,
                        value: flag.value,
                        expected: flag.expected,
                        relative: flag.relative,
                    },
                });
            }
        }
    }
    // An irregular frequency disturbs its neighbours too, less and less with distance: a run
    // of two or more removed samples grows while the next sample out is still off the curve
    // that the samples beyond it predict, in A or in B.
    grow_runs(data, &mut kept, &mut found, cap);
    found
}

/// A detected band grows by at most this many samples on each side ...
const BAND_GROW: usize = 3;

/// ... each off the cubic of the samples beyond it by more than this fraction of the cubic's
/// value (and by 2 % of the coupling's range).
const BAND_GROW_FRACTION: f64 = 0.1;

/// The growth of runs of removed samples (see [`detect_wild_points`]).
fn grow_runs(data: &RadiationData, kept: &mut [bool], found: &mut Vec<WildPoint>, cap: usize) {
    let omega = data.omega();
    let n = omega.len();
    let quantities = [data.added_mass(), data.damping()];
    let ranges: Vec<f64> = quantities
        .iter()
        .map(|x| {
            let (lo, hi) = kept_range(x);
            hi - lo
        })
        .collect();
    let mut j = 0;
    while j < n {
        if kept[j] {
            j += 1;
            continue;
        }
        let first = j;
        while j < n && !kept[j] {
            j += 1;
        }
        let last = j - 1;
        if last == first {
            continue;
        }
        let reason = found.iter().find(|w| w.index == first).map(|w| w.reason);
        let Some(reason) = reason else { continue };
        for step in [-1isize, 1] {
            let mut edge = if step < 0 { first } else { last };
            for _ in 0..BAND_GROW {
                let Some(m) = edge.checked_add_signed(step).filter(|&m| m < n && kept[m]) else {
                    break;
                };
                if found.len() >= cap || m == 0 || m + 1 == n {
                    break;
                }
                let excluded: Vec<bool> = kept.iter().map(|k| !k).collect();
                let off = quantities.iter().zip(&ranges).any(|(x, &range)| {
                    predict(omega, x, &excluded, m).is_some_and(|expected| {
                        let dev = (x[m] - expected).abs();
                        dev > BAND_GROW_FRACTION * expected.abs() && dev > 0.02 * range
                    })
                });
                if !off {
                    break;
                }
                kept[m] = false;
                found.push(WildPoint { index: m, omega: omega[m], reason });
                edge = m;
            }
        }
        j = last + 1 + BAND_GROW;
    }
}

fn kept_range(x: &[f64]) -> (f64, f64) {
    x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)))
}

/// A wild point deviates from the cubic through its neighbours by more than this many times
/// the median deviation of its coupling ...
pub const WILD_MEDIAN_FACTOR: f64 = 10.0;

/// ... and by more than this fraction of the coupling's range (max − min over frequency).
pub const WILD_RANGE_FRACTION: f64 = 0.02;

/// A candidate wild point is flagged only if leaving it out brings the largest deviation of
/// its neighbours below this fraction of what it was (a clear improvement, not a tie).
pub const WILD_SMOOTHING: f64 = 0.8;

/// A wild point deviates by more than this many times the largest deviation of the interior
/// samples within two places of it, once it (and any neighbour that stays above the
/// thresholds without it, the rest of a short cluster) is left out of their stencils: the
/// curve without it is smooth. Without this rule a smooth curve that bends within a few
/// samples, typically next to the first sample of a linear grid where the relative spacing is
/// coarse, gave false spikes on exact rational kernels (133 of 2000 random clean couplings).
pub const WILD_CONTRAST: f64 = 3.0;

/// Within two samples of an end (where one side of the stencil has one or two samples and the
/// cubic leans on an end sample), a wild point must deviate by this fraction of the range
/// rather than [`WILD_RANGE_FRACTION`]: there the smooth curves of clean exact kernels on
/// coarse linear grids missed the cubic by up to 14 % of the range in the random loop.
pub const WILD_END_RANGE_FRACTION: f64 = 0.15;

/// A sample that stands out from its neighbours (see [`spikes`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Outlier {
    /// Index of the sample.
    pub index: usize,
    /// Value of the cubic through the two nearest accepted neighbours on each side.
    pub expected: f64,
    /// |value − expected|.
    pub deviation: f64,
}

/// The cubic through `(x[j], y[j])` for the four `nodes`, evaluated at `x0` (Lagrange form).
pub(crate) fn cubic_at(x: &[f64], y: &[f64], nodes: [usize; 4], x0: f64) -> f64 {
    let mut sum = 0.0;
    for (a, &na) in nodes.iter().enumerate() {
        let mut w = 1.0;
        for (b, &nb) in nodes.iter().enumerate() {
            if a != b {
                w *= (x0 - x[nb]) / (x[na] - x[nb]);
            }
        }
        sum += w * y[na];
    }
    sum
}

/// The first `N` indices of `range` that are not `excluded`, and how many there are (no
/// allocation: the cleaning searches ask for every candidate stencil).
pub(crate) fn nearest_kept<const N: usize>(
    excluded: &[bool],
    range: impl Iterator<Item = usize>,
) -> ([usize; N], usize) {
    let (mut found, mut len) = ([0usize; N], 0);
    for m in range.filter(|&m| !excluded[m]).take(N) {
        found[len] = m;
        len += 1;
    }
    (found, len)
}

/// The cubic prediction of sample `j` from its four nearest samples that are not `excluded`:
/// two on each side, or more on one side near the ends (extrapolating at the first and last
/// sample); `None` when there are fewer than four.
pub(crate) fn predict(omega: &[f64], values: &[f64], excluded: &[bool], j: usize) -> Option<f64> {
    // The nearest four kept samples on each side.
    let (below, nb) = nearest_kept::<4>(excluded, (0..j).rev());
    let (above, na) = nearest_kept::<4>(excluded, j + 1..values.len());
    let (below, above) = (&below[..nb], &above[..na]);
    let n_below = below.len().min(2).max(4usize.saturating_sub(above.len()));
    let n_above = 4usize.checked_sub(n_below)?;
    if n_below > below.len() || n_above > above.len() {
        return None;
    }
    let mut nodes = [0; 4];
    for (slot, &m) in nodes.iter_mut().zip(below[..n_below].iter().chain(&above[..n_above])) {
        *slot = m;
    }
    Some(cubic_at(omega, values, nodes, omega[j]))
}

/// Suspected wild points of one coupling sampled at ascending `omega`: samples whose value
/// deviates from the cubic through the two nearest neighbours on each side by more than
/// [`WILD_MEDIAN_FACTOR`] times the median deviation of the coupling AND by more than
/// [`WILD_RANGE_FRACTION`] of its range (max − min). Next to the ends, where a side has one
/// sample, the cubic goes through it and three on the other side. The first and last samples
/// are not tested: a cubic extrapolated to them is too unreliable on the coarse grids of BEM
/// runs (their deviations do count in the smoothness test below, so that a spike at an end
/// does not get its neighbour flagged).
///
/// A spike also pulls the cubics of its neighbours, whose stencils contain it. So a
/// candidate (a sample above both thresholds) is flagged only when leaving it out makes its
/// neighbourhood clearly smoother: the largest deviation of the samples within two places of
/// it falls below [`WILD_SMOOTHING`] times what it was. Of the candidates that pass, the one
/// whose removal smooths its neighbourhood most is flagged first and left out of the stencils
/// from then on, and the search repeats. A candidate must also stand out from its
/// neighbourhood by [`WILD_CONTRAST`] (see there): its deviation is more than that many times
/// the largest deviation of the interior samples within two places of it once it, and the
/// neighbours that are candidates too (the rest of a short cluster), are left out. Within two
/// samples of an end the range threshold is [`WILD_END_RANGE_FRACTION`].
/// An under-resolved but smooth feature fails the test (leaving a sample out widens the
/// neighbours' stencils and makes them worse); an isolated spike passes it, and its
/// neighbours do not (leaving one of them out keeps the spike). At most a third of the
/// samples are flagged; fewer than five samples, or a constant coupling, give none. Returns
/// the outliers in ascending index order.
///
/// A peak sampled by fewer than about four points across its half-height width can still
/// look like a spike; radiation coefficients rarely have such peaks, except near irregular
/// frequencies and in narrow gaps between bodies.
pub fn spikes(omega: &[f64], values: &[f64]) -> Vec<Outlier> {
    let n = values.len().min(omega.len());
    let (omega, values) = (&omega[..n], &values[..n]);
    if n < 5 {
        return Vec::new();
    }
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let range = hi - lo;
    if !(range.is_finite() && range > 0.0) {
        return Vec::new();
    }
    let mut excluded = vec![false; n];
    let deviation = |excluded: &[bool], j: usize| {
        predict(omega, values, excluded, j).map(|p| (p, (values[j] - p).abs()))
    };
    // Interior samples only: the ends are never candidates.
    let initial: Vec<Option<f64>> = (0..n)
        .map(|j| if j == 0 || j == n - 1 { None } else { deviation(&excluded, j).map(|d| d.1) })
        .collect();
    let mut sorted: Vec<f64> = initial.iter().flatten().copied().collect();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let threshold = (WILD_MEDIAN_FACTOR * median).max(WILD_RANGE_FRACTION * range);
    let end_threshold = threshold.max(WILD_END_RANGE_FRACTION * range);
    let threshold_at = |j: usize| if j < 3 || j + 3 >= n { end_threshold } else { threshold };
    let mut candidate: Vec<bool> =
        initial.iter().enumerate().map(|(j, d)| d.is_some_and(|d| d > threshold_at(j))).collect();
    // The largest deviation of the samples within two places of `j` (not `j` itself).
    let roughness = |excluded: &[bool], j: usize| {
        (j.saturating_sub(2)..(j + 3).min(n))
            .filter(|&m| m != j && !excluded[m])
            .filter_map(|m| deviation(excluded, m).map(|d| d.1))
            .fold(0.0_f64, f64::max)
    };
    // The largest deviation of the interior samples within two places of `j` with `j` and
    // its fellow candidates (those still above the threshold without `j`) left out.
    let quietness = |excluded: &mut [bool], candidate: &[bool], j: usize| {
        let near = || (j.saturating_sub(2)..(j + 3).min(n)).filter(|&m| m != j);
        excluded[j] = true;
        let fellows: Vec<usize> = near()
            .filter(|&m| {
                !excluded[m]
                    && candidate[m]
                    && deviation(excluded, m).is_some_and(|d| d.1 > threshold)
            })
            .collect();
        for &m in &fellows {
            excluded[m] = true;
        }
        let quiet = near()
            .filter(|&m| m != 0 && m != n - 1 && !excluded[m])
            .filter_map(|m| deviation(excluded, m).map(|d| d.1))
            .fold(0.0_f64, f64::max);
        for &m in &fellows {
            excluded[m] = false;
        }
        excluded[j] = false;
        quiet
    };
    let mut found = Vec::new();
    while found.len() < n / 3 {
        // (index, expected, deviation, improvement of the neighbourhood)
        let mut best: Option<(usize, f64, f64, f64)> = None;
        for j in (0..n).filter(|&j| candidate[j]) {
            let Some((expected, dev)) = deviation(&excluded, j).filter(|d| d.1 > threshold_at(j))
            else {
                continue;
            };
            let before = roughness(&excluded, j);
            excluded[j] = true;
            let after = roughness(&excluded, j);
            excluded[j] = false;
            let quiet = quietness(&mut excluded, &candidate, j);
            if after < WILD_SMOOTHING * before
                && dev > WILD_CONTRAST * quiet
                && best.is_none_or(|b| before - after > b.3)
            {
                best = Some((j, expected, dev, before - after));
            }
        }
        let Some((index, expected, dev, _)) = best else { break };
        excluded[index] = true;
        candidate[index] = false;
        found.push(Outlier { index, expected, deviation: dev });
    }
    found.sort_by_key(|o| o.index);
    found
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

    /// `n` equally spaced frequencies from `w0` with step `dw`.
    fn grid(w0: f64, dw: f64, n: usize) -> Vec<f64> {
        (0..n).map(|j| w0 + dw * j as f64).collect()
    }

    /// A smooth, added-mass-like curve.
    fn smooth_curve(omega: &[f64]) -> Vec<f64> {
        omega.iter().map(|w| 1000.0 + 500.0 / (1.0 + w * w) + 40.0 * (2.0 * w).sin()).collect()
    }

    fn range(v: &[f64]) -> f64 {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        hi - lo
    }

    #[test]
    fn a_smooth_curve_has_no_spikes() {
        let omega = grid(0.1, 0.075, 40);
        assert_eq!(spikes(&omega, &smooth_curve(&omega)), []);
    }

    #[test]
    fn an_injected_spike_is_found_alone_with_the_value_it_replaced() {
        let omega = grid(0.1, 0.075, 40);
        let clean = smooth_curve(&omega);
        let mut values = clean.clone();
        let spike = 0.05 * range(&clean);
        values[17] += spike;
        let found = spikes(&omega, &values);
        // Only the spike: its neighbours, whose stencils contain it, are not flagged with it.
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].index, 17);
        assert!((found[0].expected - clean[17]).abs() < 1e-3 * range(&clean), "{found:?}");
        assert!((found[0].deviation - spike).abs() < 1e-3 * range(&clean), "{found:?}");
    }

    #[test]
    fn a_spike_below_two_percent_of_the_range_is_not_flagged() {
        let omega = grid(0.1, 0.075, 40);
        let mut values = smooth_curve(&omega);
        values[20] -= 0.015 * range(&values);
        assert_eq!(spikes(&omega, &values), []);
    }

    #[test]
    fn two_separate_spikes_and_a_downward_one_are_all_found() {
        // Non-uniform grid (equal periods, as WAMIT files often have).
        let omega: Vec<f64> =
            (0..50).rev().map(|j| 2.0 * std::f64::consts::PI / (3.0 + 0.5 * j as f64)).collect();
        let clean = smooth_curve(&omega);
        let mut values = clean.clone();
        let r = range(&clean);
        values[10] += 0.3 * r;
        values[30] -= 0.1 * r;
        values[31] += 0.1 * r;
        let idx: Vec<usize> = spikes(&omega, &values).iter().map(|o| o.index).collect();
        assert_eq!(idx, [10, 30, 31]);
    }

    #[test]
    fn a_resolved_resonance_peak_is_not_flagged() {
        // Damping of a second-order resonance, ζ = 0.1 at 1 rad/s: a peak 0.2 rad/s wide at half
        // height, sampled every 0.02 rad/s; the peak is 60 times the low-frequency values.
        let omega = grid(0.05, 0.02, 150);
        let zeta = 0.1;
        let b: Vec<f64> = omega
            .iter()
            .map(|w| 2.0 * zeta * w.powi(3) / ((1.0 - w * w).powi(2) + (2.0 * zeta * w).powi(2)))
            .collect();
        assert!(b.iter().copied().fold(0.0, f64::max) > 4.0);
        assert_eq!(spikes(&omega, &b), []);
        // The same peak with one corrupted sample on its flank: found.
        let mut spiked = b.clone();
        spiked[40] += 0.2 * range(&b);
        let idx: Vec<usize> = spikes(&omega, &spiked).iter().map(|o| o.index).collect();
        assert_eq!(idx, [40]);
    }

    #[test]
    fn an_under_resolved_smooth_step_is_not_flagged() {
        // A step about one sample wide on a grid of equal period steps (12 s to 2 s), like the
        // fall of an added mass where the wavelength passes the hull length: the cubics through
        // the neighbours miss it by more than 2 % of the range, but no sample is isolated.
        let omega: Vec<f64> =
            (0..41).map(|j| 2.0 * std::f64::consts::PI / (12.0 - 0.25 * j as f64)).collect();
        let values: Vec<f64> =
            omega.iter().map(|w| 1.0 + 0.9 * ((w - 1.2) / 0.05).tanh()).collect();
        let stencil_misses = (2..39).any(|j| {
            let p = cubic_at(&omega, &values, [j - 2, j - 1, j + 1, j + 2], omega[j]);
            (values[j] - p).abs() > 0.02 * range(&values)
        });
        assert!(stencil_misses);
        assert_eq!(spikes(&omega, &values), []);
    }

    #[test]
    fn spikes_next_to_the_ends_are_found_without_their_neighbours() {
        let omega = grid(0.1, 0.1, 20);
        let clean = smooth_curve(&omega);
        let r = range(&clean);
        for at in [1, 2, 17, 18] {
            let mut values = clean.clone();
            values[at] -= 0.2 * r;
            let idx: Vec<usize> = spikes(&omega, &values).iter().map(|o| o.index).collect();
            assert_eq!(idx, [at]);
        }
        // The end samples themselves are not tested.
        for at in [0, 19] {
            let mut values = clean.clone();
            values[at] -= 0.2 * r;
            let idx: Vec<usize> = spikes(&omega, &values).iter().map(|o| o.index).collect();
            assert!(idx.is_empty(), "spike at {at}: {idx:?}");
        }
    }

    #[test]
    fn short_series_and_constants_have_no_spikes() {
        let omega = grid(0.1, 0.1, 20);
        let mut values = smooth_curve(&omega);
        values[2] += 1e4;
        assert_eq!(spikes(&omega[..4], &values[..4]), []);
        assert_eq!(spikes(&omega, &[7.0; 20]), []);
    }

    #[test]
    fn the_cubic_reproduces_a_cubic() {
        let x = [0.0, 1.0, 3.0, 4.5];
        let y: Vec<f64> = x.iter().map(|t| 2.0 - t + 0.5 * t * t - 0.25 * t * t * t).collect();
        let t = 2.0;
        let want = 2.0 - t + 0.5 * t * t - 0.25 * t * t * t;
        assert!((cubic_at(&x, &y, [0, 1, 2, 3], t) - want).abs() < 1e-12);
    }
}
