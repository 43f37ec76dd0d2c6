//! The verdict on each identified coupling: `pass`, `warn` or `fail`, with the reasons.
//!
//! A model can meet the R² rule at the samples and still be one nobody should simulate with.
//! Every model is judged on what a simulator will see:
//!
//! | concern | warn | fail |
//! |---|---|---|
//! | `min(R²_A, R²_B)` | below the plan's threshold | below [`R2_FAIL`] |
//! | pole not admissible ([`crate::admissible`]) or unstable | | always |
//! | impulse response against `K(t)` of the damping data (eq. 9), `‖ΔK‖/‖K‖` | above [`IMPULSE_WARN`] | above [`IMPULSE_FAIL`], unless the samples have a gap |
//! | a gap in the samples ([`crate::admissible::Band::gaps`]) | always | |
//! | diagonal not passive (exact test) | | always |
//! | estimated A∞ of a diagonal | farther from `A(ω_max)` than the range of `A` and [`AINF_TREND`] of it | negative |
//! | the file's A∞, where no order meets the R² rule with it and one does with A∞ estimated | always | |
//! | samples removed | more than [`REMOVED_WARN`] | more than [`REMOVED_FAIL`] |
//! | order at the largest allowed without meeting the rule | always | |
//! | diagonal damping data negative over a band ([`crate::survey::non_physical_band`]) | | always |
//!
//! The impulse-response check compares the model's `K̂(t)` with the cosine transform of the
//! damping data, continued beyond the data by the model ([`crate::time`]): it is independent of
//! the fit's own cost, and it sees what the R² at the samples does not (a resonance between
//! the samples rings in `K̂(t)`).

use std::fmt;

use crate::pipeline::SampleSet;
use crate::time::{Tail, compare_impulse, default_time_grid};
use crate::{MatrixData, RadiationData, RadiationModel};

/// An estimated A∞ of a diagonal is off the trend when it is farther from `A(ω_max)` than
/// both the range of `A` and this fraction of `|A(ω_max)|`.
pub const AINF_TREND: f64 = 0.1;

/// Below this `min(R²_A, R²_B)` a model fails.
pub const R2_FAIL: f64 = 0.9;

/// Above this normalised impulse-response difference a model is questioned.
pub const IMPULSE_WARN: f64 = 0.2;

/// Above this normalised impulse-response difference a model fails.
pub const IMPULSE_FAIL: f64 = 0.5;

/// More than this fraction of the samples removed is questioned.
pub const REMOVED_WARN: f64 = 0.10;

/// More than this fraction of the samples removed fails.
pub const REMOVED_FAIL: f64 = 0.25;

/// The verdict on a coupling, ordered from best to worst.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Verdict {
    /// Nothing to report.
    Pass,
    /// Usable, with a concern the user should look at.
    Warn,
    /// Not a model to simulate with.
    Fail,
}

impl Verdict {
    /// `pass`, `warn` or `fail`.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Warn => "warn",
            Verdict::Fail => "fail",
        }
    }
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One reason for a verdict other than `pass`.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Concern {
    /// `min(R²_A, R²_B)` below the threshold.
    LowR2 {
        /// R² of the added mass.
        r2_a: f64,
        /// R² of the damping.
        r2_b: f64,
        /// The plan's threshold.
        threshold: f64,
    },
    /// A pole is unstable or not admissible.
    InadmissiblePole {
        /// Its natural frequency, rad/s.
        omega_n: f64,
        /// Its damping ratio.
        zeta: f64,
        /// The smallest admissible damping ratio there.
        zeta_min: f64,
        /// The largest admissible natural frequency, rad/s.
        omega_max: f64,
    },
    /// The model's impulse response disagrees with `K(t)` from the damping data.
    ImpulseResponse {
        /// `‖K̂ − K‖₂/‖K‖₂` on the time grid.
        error: f64,
        /// Whether the samples have a gap: then `K(t)` of the data (the damping interpolated
        /// linearly across the gap) is no better than the model's, and the concern is a warning.
        gap: bool,
    },
    /// The samples have gaps ([`crate::admissible::Band::gaps`]): between their ends the model
    /// is an interpolation the data cannot check.
    Gaps {
        /// The gaps, rad/s.
        gaps: Vec<(f64, f64)>,
    },
    /// A diagonal model that is not passive.
    NotPassive {
        /// Frequency bands where `Re K̂(jω) < 0`, rad/s.
        bands: Vec<(f64, f64)>,
    },
    /// The estimated A∞ of a diagonal is negative.
    NegativeAInf {
        /// The estimate.
        value: f64,
    },
    /// The estimated A∞ of a diagonal is far from the data's high-frequency added mass.
    AInfOffTrend {
        /// The estimate.
        value: f64,
        /// `A(ω_max)`.
        a_last: f64,
        /// `max A − min A` over the samples.
        range: f64,
    },
    /// No order meets the R² rule with the file's A∞, and one does with A∞ estimated from the
    /// same samples: the file's A∞ does not belong with these data (a model with A∞ estimated
    /// is `--ainf estimate`'s; this one is kept).
    AInfGivenDisagrees {
        /// The file's A∞.
        given: f64,
        /// The estimate.
        estimated: f64,
        /// `min(R²_A, R²_B)` with the estimate.
        r2: f64,
    },
    /// Many samples were removed.
    SamplesRemoved {
        /// Removed (in the range).
        removed: usize,
        /// In the range.
        total: usize,
    },
    /// A diagonal whose damping data are negative over a band (fitted because it was asked for).
    NonPhysicalData(crate::survey::NegativeBand),
    /// The order search ended at the largest order without meeting the rule.
    OrderAtLimit {
        /// The order.
        order: usize,
    },
}

impl Concern {
    /// A stable machine-readable name, e.g. `low_r2`.
    pub fn code(&self) -> &'static str {
        match self {
            Concern::LowR2 { .. } => "low_r2",
            Concern::InadmissiblePole { .. } => "inadmissible_pole",
            Concern::ImpulseResponse { .. } => "impulse_response",
            Concern::Gaps { .. } => "gaps",
            Concern::NotPassive { .. } => "not_passive",
            Concern::NegativeAInf { .. } => "negative_ainf",
            Concern::AInfOffTrend { .. } => "ainf_off_trend",
            Concern::AInfGivenDisagrees { .. } => "ainf_given_disagrees",
            Concern::SamplesRemoved { .. } => "samples_removed",
            Concern::OrderAtLimit { .. } => "order_at_limit",
            Concern::NonPhysicalData(_) => "non_physical",
        }
    }

    /// The verdict this concern alone gives.
    pub fn severity(&self) -> Verdict {
        match self {
            Concern::LowR2 { r2_a, r2_b, .. } if r2_a.min(*r2_b) < R2_FAIL => Verdict::Fail,
            Concern::ImpulseResponse { error, gap: false } if *error > IMPULSE_FAIL => {
                Verdict::Fail
            }
            Concern::SamplesRemoved { removed, total }
                if *removed as f64 > REMOVED_FAIL * *total as f64 =>
            {
                Verdict::Fail
            }
            Concern::InadmissiblePole { .. }
            | Concern::NotPassive { .. }
            | Concern::NegativeAInf { .. }
            | Concern::NonPhysicalData(_) => Verdict::Fail,
            _ => Verdict::Warn,
        }
    }
}

impl fmt::Display for Concern {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Concern::LowR2 { r2_a, r2_b, threshold } => {
                write!(f, "R² {:.4} below {threshold}", r2_a.min(*r2_b))
            }
            Concern::InadmissiblePole { omega_n, omega_max, .. } if omega_n > omega_max => write!(
                f,
                "pole at {omega_n:.4} rad/s, faster than {omega_max:.4} rad/s (10 times the highest frequency)"
            ),
            Concern::InadmissiblePole { omega_n, zeta, zeta_min, .. } => write!(
                f,
                "pole at {omega_n:.4} rad/s with damping ratio {zeta:.2e} (at least {zeta_min:.2e} needed)"
            ),
            Concern::ImpulseResponse { error, gap } => write!(
                f,
                "impulse response differs from K(t) of the damping data by {:.0} %{}",
                100.0 * error,
                if *gap { " (K(t) of data with a gap)" } else { "" }
            ),
            Concern::Gaps { gaps } => {
                let list: Vec<String> =
                    gaps.iter().map(|(lo, hi)| format!("{lo:.3}-{hi:.3}")).collect();
                write!(f, "no samples at {} rad/s: the model there is unchecked", list.join(", "))
            }
            Concern::NotPassive { bands } => {
                let list: Vec<String> =
                    bands.iter().map(|(lo, hi)| format!("{lo:.3}-{hi:.3}")).collect();
                write!(f, "not passive: Re K(jω) < 0 at {} rad/s", list.join(", "))
            }
            Concern::NegativeAInf { value } => {
                write!(f, "estimated A∞ {value:.4e} is negative")
            }
            Concern::AInfOffTrend { value, a_last, range } => write!(
                f,
                "estimated A∞ {value:.4e} is far from A(ω_max) = {a_last:.4e} (range of A {range:.4e})"
            ),
            Concern::AInfGivenDisagrees { given, estimated, r2 } => write!(
                f,
                "the file's A∞ {given:.4e} does not fit these data: with A∞ estimated from them \
                 ({estimated:.4e}, {:+.1} %) R² is {r2:.4} (--ainf estimate)",
                100.0 * (estimated - given) / given.abs()
            ),
            Concern::SamplesRemoved { removed, total } => {
                write!(f, "{removed} of {total} samples removed")
            }
            Concern::NonPhysicalData(band) => write!(f, "non-physical data: {band}"),
            Concern::OrderAtLimit { order } => {
                write!(f, "order {order} is the largest allowed and the R² rule is not met")
            }
        }
    }
}

/// The judgement of one coupling's model.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Assessment {
    /// The worst severity of the concerns (`Pass` when there are none).
    pub verdict: Verdict,
    /// Every concern, in the order of the table in the module docs.
    pub concerns: Vec<Concern>,
    /// `‖K̂ − K‖₂/‖K‖₂` of the impulse responses.
    pub impulse_error: f64,
}

impl Assessment {
    /// Adds a concern found outside [`assess`] (it needs another fit), the verdict with it.
    pub(crate) fn add(&mut self, concern: Concern) {
        self.verdict = self.verdict.max(concern.severity());
        self.concerns.push(concern);
    }
}

/// Judges the model of coupling `(i, k)` fitted to `samples` of `data`.
pub(crate) fn assess(
    data: &MatrixData,
    i: usize,
    k: usize,
    model: &RadiationModel,
    samples: &SampleSet,
    threshold: f64,
    max_order: usize,
) -> Assessment {
    let (a, b, w) = (data.added_mass(i, k), data.damping(i, k), data.omega());
    let at = |idx: &[usize], v: &[f64]| idx.iter().map(|&f| v[f]).collect::<Vec<f64>>();
    let pick = |v: &[f64]| at(&samples.kept, v);
    // The data's own samples in the range, removed ones included.
    let in_range: Vec<usize> = (0..w.len())
        .filter(|&f| samples.range.is_none_or(|(lo, hi)| w[f] >= lo && w[f] <= hi))
        .collect();
    let (ak, bk) = (pick(a), pick(b));
    let mut concerns = Vec::new();
    if model.r2_a.min(model.r2_b) < threshold {
        concerns.push(Concern::LowR2 { r2_a: model.r2_a, r2_b: model.r2_b, threshold });
    }
    for c in &model.admissibility.checks {
        if !c.admissible() || c.pole.re >= 0.0 {
            concerns.push(Concern::InadmissiblePole {
                omega_n: c.omega_n,
                zeta: c.zeta,
                zeta_min: c.zeta_min,
                omega_max: c.omega_max,
            });
        }
    }
    let impulse_error = match RadiationData::new(pick(w), ak.clone(), bk) {
        Ok(kept) => {
            // Every fourth time of the report's grid: the same span, a quarter of the cost.
            let t: Vec<f64> = default_time_grid(model).into_iter().step_by(4).collect();
            compare_impulse(&kept, model, &t, Tail::Model(&model.kernel)).normalized_difference
        }
        Err(_) => f64::NAN,
    };
    // Gaps of the data's own grid in the range (removed samples do not make one).
    let gaps = crate::admissible::Band::new(&at(&in_range, w)).gaps();
    if impulse_error > IMPULSE_WARN {
        concerns.push(Concern::ImpulseResponse { error: impulse_error, gap: !gaps.is_empty() });
    }
    if !gaps.is_empty() {
        concerns.push(Concern::Gaps { gaps });
    }
    if i == k
        && let Some(p) = &model.passivity
        && !p.passive
    {
        concerns.push(Concern::NotPassive { bands: p.negative_bands.clone() });
    }
    if i == k
        && let Some(band) = crate::survey::non_physical_band(&at(&in_range, w), &at(&in_range, b))
    {
        concerns.push(Concern::NonPhysicalData(band));
    }
    if i == k && model.a_inf_estimated {
        let (lo, hi) = ak
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        let a_last = ak.last().copied().unwrap_or(f64::NAN);
        if model.a_inf < 0.0 {
            concerns.push(Concern::NegativeAInf { value: model.a_inf });
        } else if (model.a_inf - a_last).abs() > (hi - lo).max(AINF_TREND * a_last.abs()) {
            concerns.push(Concern::AInfOffTrend { value: model.a_inf, a_last, range: hi - lo });
        }
    }
    let total = samples.kept.len() + samples.removed.len();
    let removed = samples.removed.len();
    if removed as f64 > REMOVED_WARN * total as f64 {
        concerns.push(Concern::SamplesRemoved { removed, total });
    }
    if model.selection == crate::OrderSelection::BestAvailable && model.order >= max_order {
        concerns.push(Concern::OrderAtLimit { order: model.order });
    }
    let verdict = concerns.iter().map(Concern::severity).max().unwrap_or(Verdict::Pass);
    Assessment { verdict, concerns, impulse_error }
}
