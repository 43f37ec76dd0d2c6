//! Irregular-frequency bands: runs of 2 to [`BAND_MAX_LEN`] neighbouring samples that depart
//! together from the curve through the samples on both sides (see [`bands`]).

use super::{Quantity, WILD_MEDIAN_FACTOR, WILD_SMOOTHING, nearest_kept, predict};

/// The longest run tested, in samples. Irregular-frequency bands of BEM codes (Capytaine without
/// a lid, WAMIT without irregular-frequency removal) span 1 to 3 samples on the usual grids of
/// radiation data. Runs of 5 and 6 were tried: on clean coarse grids a run that long can hold a
/// whole resonance (peak and flanks) whose surroundings are smooth, and it was flagged (a
/// ζ = 0.2 pair at 2.5 rad/s on a 0.34 rad/s grid, in the random loop of the tests).
pub const BAND_MAX_LEN: usize = 4;

/// A run's first and last samples must each deviate from the curve through the samples around
/// it by more than this fraction of the quantity's range (max − min) ...
pub const BAND_RANGE_FRACTION: f64 = 0.03;

/// ... and by more than this many times the largest deviation of its neighbours (up to two
/// samples on each side, each predicted by the cubic through its own neighbours with the run
/// left out): the curve without the run is smooth, the run is not.
pub const BAND_CONTRAST: f64 = 4.0;

/// When A and B both show the run at the same samples (each passing the range and median
/// thresholds and the smoothing test), a contrast of this much in each is enough.
pub const BAND_JOINT_CONTRAST: f64 = 2.5;

/// A run that departs from the curve through the samples around it (see [`bands`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Index of its first sample.
    pub first: usize,
    /// Index of its last sample (inclusive).
    pub last: usize,
    /// The quantity it departs most in (relative to that quantity's range).
    pub quantity: Quantity,
    /// Whether A and B both show it.
    pub both: bool,
    /// Index of the sample of the run furthest from the smooth curve, in `quantity`.
    pub peak: usize,
    /// That sample's value.
    pub peak_value: f64,
    /// The smooth curve's value there (cubic through the two samples on each side of the run).
    pub peak_expected: f64,
    /// `|peak_value − peak_expected|` as a fraction of the range of `quantity`.
    pub relative: f64,
}

/// What one quantity says about one run.
#[derive(Debug, Clone, Copy)]
struct Evidence {
    /// The smaller deviation of the run's first and last samples.
    edge: f64,
    /// The largest deviation of the neighbours with the run left out.
    quiet: f64,
    /// The same with the run kept in.
    rough: f64,
    /// (index, value, expected) of the sample of the run that deviates most.
    peak: (usize, f64, f64),
}

/// Per-quantity thresholds and data.
struct Curve<'a> {
    quantity: Quantity,
    values: &'a [f64],
    range: f64,
    threshold: f64,
}

impl Curve<'_> {
    /// What this quantity says about `run`; `None` when the run has fewer than three kept
    /// samples on a side, a stencil cannot be formed, or its edges do not depart by the
    /// threshold (so that it would pass [`Curve::passes`] at no contrast).
    fn evidence(&self, omega: &[f64], excluded: &mut [bool], run: &[usize]) -> Option<Evidence> {
        let n = self.values.len();
        let (first, last) = (run[0], *run.last()?);
        // Three kept samples on each side of the run (so that the neighbours' own stencils do
        // not lean on an end sample), of which the two nearest are the neighbourhood.
        let nearest = |range: &mut dyn Iterator<Item = usize>| {
            let (found, len) = nearest_kept::<3>(excluded, range);
            (len == 3).then_some([found[0], found[1]])
        };
        let below = nearest(&mut (0..first).rev())?;
        let above = nearest(&mut (last + 1..n))?;
        let dev = |excluded: &[bool], m: usize| {
            predict(omega, self.values, excluded, m).map(|p| (p, (self.values[m] - p).abs()))
        };
        // Neighbours that are not end samples (their cubics would be extrapolations).
        let interior = |&m: &usize| m != 0 && m != n - 1;
        let neighbours = below.into_iter().chain(above).filter(interior);
        let worst = |excluded: &[bool]| {
            neighbours.clone().filter_map(|m| dev(excluded, m).map(|d| d.1)).fold(0.0, f64::max)
        };
        // The edges first: a run whose edges do not depart by the threshold passes at no
        // contrast, and most runs of a search end here, before the neighbours are examined.
        for &m in run {
            excluded[m] = true;
        }
        let edge_of = |excluded: &[bool], m: usize| dev(excluded, m).map(|d| d.1);
        let edges = edge_of(excluded, first).zip(edge_of(excluded, last));
        if edges.is_none_or(|(a, b)| a.min(b) <= self.threshold) {
            for &m in run {
                excluded[m] = false;
            }
            return None;
        }
        for &m in run {
            excluded[m] = false;
        }
        let rough = worst(excluded);
        for &m in run {
            excluded[m] = true;
        }
        let quiet = worst(excluded);
        let mut peak = (first, 0.0, 0.0);
        let mut peak_dev = -1.0;
        let mut edge = f64::INFINITY;
        let mut ok = true;
        for &m in run {
            let Some((p, d)) = dev(excluded, m) else {
                ok = false;
                break;
            };
            if m == first || m == last {
                edge = edge.min(d);
            }
            if d > peak_dev {
                peak_dev = d;
                peak = (m, self.values[m], p);
            }
        }
        for &m in run {
            excluded[m] = false;
        }
        ok.then_some(Evidence { edge, quiet, rough, peak })
    }

    /// Whether the evidence passes the thresholds with contrast `contrast`.
    fn passes(&self, e: &Evidence, contrast: f64) -> bool {
        e.edge > self.threshold && e.edge > contrast * e.quiet && e.quiet < WILD_SMOOTHING * e.rough
    }
}

/// Irregular-frequency bands of one coupling sampled at ascending `omega`, found in its added
/// mass and damping together, leaving out the samples already `excluded` (same length as
/// `omega`).
///
/// Leave-a-run-out: for each run of 2 to [`BAND_MAX_LEN`] consecutive kept samples with at
/// least three kept samples on each side (runs nearer the ends are not tested: the cubics
/// there lean on end samples and are unreliable on coarse grids), every sample of the run is predicted by the cubic
/// through the two nearest kept samples on each side of the run. In a quantity (A or B) the
/// run is a band when
/// - its first and last samples both deviate from that cubic by more than
///   [`WILD_MEDIAN_FACTOR`] times the quantity's median deviation (each sample against the
///   cubic through its own neighbours) and by more than [`BAND_RANGE_FRACTION`] of its range,
///   so the run jumps off the curve at both ends (a run whose end sample lies on the curve is
///   a shorter run);
/// - they deviate by more than [`BAND_CONTRAST`] times the largest deviation of the
///   neighbours (two kept samples on each side, not end samples) when the run is left out of
///   their stencils: without the run the curve is smooth. A resonance peak that the grid
///   resolves (about three samples across its half-power bandwidth or more) has flanks that
///   curve as much as the peak departs, so it fails this test;
/// - leaving the run out brings the neighbours' largest deviation below [`WILD_SMOOTHING`]
///   times what it was.
///
/// A run seen in both A and B passes with [`BAND_JOINT_CONTRAST`] in each. Of the runs that
/// pass, the one that departs most (edge deviation relative to the range) is taken first, its
/// samples are left out from then on, and the search repeats; at most a third of the samples
/// are flagged. Returns the bands in ascending order of their first sample.
///
/// A peak sampled by one or two points across its half-power width looks like a band: the data
/// cannot tell it from one.
///
/// # Panics
///
/// If the four slices differ in length (caller bug).
pub fn bands(omega: &[f64], added_mass: &[f64], damping: &[f64], excluded: &[bool]) -> Vec<Band> {
    let n = omega.len();
    assert!(
        added_mass.len() == n && damping.len() == n && excluded.len() == n,
        "bands needs slices of equal length"
    );
    let mut excluded = excluded.to_vec();
    let kept = excluded.iter().filter(|e| !**e).count();
    if kept < 9 {
        return Vec::new();
    }
    let curves: Vec<Curve<'_>> = [(Quantity::AddedMass, added_mass), (Quantity::Damping, damping)]
        .into_iter()
        .filter_map(|(quantity, values)| {
            let (lo, hi) = (0..n)
                .filter(|&j| !excluded[j])
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), j| {
                    (lo.min(values[j]), hi.max(values[j]))
                });
            let range = hi - lo;
            if !(range.is_finite() && range > 0.0) {
                return None;
            }
            let mut devs: Vec<f64> = (1..n - 1)
                .filter(|&j| !excluded[j])
                .filter_map(|j| predict(omega, values, &excluded, j).map(|p| (values[j] - p).abs()))
                .collect();
            if devs.is_empty() {
                return None;
            }
            devs.sort_by(f64::total_cmp);
            let median = devs[devs.len() / 2];
            let threshold = (WILD_MEDIAN_FACTOR * median).max(BAND_RANGE_FRACTION * range);
            Some(Curve { quantity, values, range, threshold })
        })
        .collect();
    let mut found: Vec<Band> = Vec::new();
    let mut flagged = 0;
    loop {
        let kept: Vec<usize> = (0..n).filter(|&j| !excluded[j]).collect();
        // (score, band)
        let mut best: Option<(f64, Band)> = None;
        for len in 2..=BAND_MAX_LEN {
            if flagged + len > n / 3 || kept.len() < len + 6 {
                break;
            }
            for start in 3..=kept.len() - len - 3 {
                let run = &kept[start..start + len];
                let ev: Vec<(&Curve<'_>, Evidence)> = curves
                    .iter()
                    .filter_map(|c| c.evidence(omega, &mut excluded, run).map(|e| (c, e)))
                    .collect();
                let single: Vec<&(&Curve<'_>, Evidence)> =
                    ev.iter().filter(|(c, e)| c.passes(e, BAND_CONTRAST)).collect();
                let joint =
                    ev.len() == 2 && ev.iter().all(|(c, e)| c.passes(e, BAND_JOINT_CONTRAST));
                if single.is_empty() && !joint {
                    continue;
                }
                // The quantity that departs most, relative to its range, among those that pass.
                let passing: Vec<&(&Curve<'_>, Evidence)> =
                    if joint { ev.iter().collect() } else { single };
                let Some(&&(c, e)) = passing
                    .iter()
                    .max_by(|x, y| (x.1.edge / x.0.range).total_cmp(&(y.1.edge / y.0.range)))
                else {
                    continue;
                };
                let both = joint;
                let score = e.edge / c.range;
                if best.as_ref().is_none_or(|b| score > b.0) {
                    let (peak, peak_value, peak_expected) = e.peak;
                    best = Some((
                        score,
                        Band {
                            first: run[0],
                            last: run[len - 1],
                            quantity: c.quantity,
                            both,
                            peak,
                            peak_value,
                            peak_expected,
                            relative: (peak_value - peak_expected).abs() / c.range,
                        },
                    ));
                }
            }
        }
        let Some((_, band)) = best else { break };
        for e in &mut excluded[band.first..=band.last] {
            if !*e {
                *e = true;
                flagged += 1;
            }
        }
        found.push(band);
    }
    found.sort_by_key(|b| b.first);
    found
}
