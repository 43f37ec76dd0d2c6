//! The HTML report of `fdi fit`: one self-contained page (inline SVG and CSS, no scripts, no
//! network) with a summary table of all couplings and, per coupling, the four panels of the
//! Perez & Fossen (2009) report figures (|K| and phase of K(jω), data and model; A(ω) with the
//! A∞ line and B(ω), data and reconstruction over an extended range), the order scan, the
//! passivity verdict, the poles, the removed points and the impulse response K̂(t) against K(t)
//! computed from the damping by eq. (9).
//!
//! The page is built from plain data ([`ReportData`]) filled by the fit command, so this module
//! knows nothing about fitting. The sections are written by [`summary`] (summary, options, MIMO
//! passivity) and [`coupling`] (one per coupling), from the plots of [`plots`] and the verdict
//! cells of [`cells`]. Reconstruction follows the method: K(jω) = B + jω(A − A∞) (10),
//! Â = A∞ + Im K̂(jω)/ω, B̂ = Re K̂(jω).

mod cells;
mod coupling;
mod plots;
mod summary;
#[cfg(test)]
mod tests;

use std::collections::HashMap;
use std::fmt::Write as _;

use super::escape;

/// Everything the report shows; plain data filled by the fit command.
#[derive(Clone, Debug, Default)]
pub(crate) struct ReportData {
    /// Page title.
    pub(crate) title: String,
    /// Where the data came from: file, format, sha256.
    pub(crate) source: String,
    /// The options used, as (name, value) pairs in display order.
    pub(crate) options_summary: Vec<(String, String)>,
    /// R² threshold of the order selection (drawn in the order-scan plots); usually 0.99.
    pub(crate) r2_threshold: f64,
    /// One entry per identified coupling.
    pub(crate) couplings: Vec<CouplingReport>,
    /// (ω in rad/s, smallest eigenvalue of the Hermitian part of the model's K(jω) matrix), when
    /// the MIMO passivity of the whole matrix was evaluated.
    pub(crate) mimo_min_eig: Option<Vec<(f64, f64)>>,
    /// The exact whole-matrix test: (acceptable, sentence).
    pub(crate) mimo_verdict: Option<(bool, String)>,
    /// Free-text remarks (for example "A∞ estimated: the file has none").
    pub(crate) notes: Vec<String>,
    /// The largest stable time steps of the assembled model, when it has states.
    pub(crate) step_limits: Option<StepLimitsReport>,
}

/// The largest stable time steps (s) of explicit integrators on the assembled state space.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct StepLimitsReport {
    /// Number of states of the assembled model.
    pub(crate) n_states: usize,
    /// Forward Euler.
    pub(crate) forward_euler: f64,
    /// Classical fourth-order Runge–Kutta.
    pub(crate) rk4: f64,
    /// Adams–Bashforth–Moulton 4 (PECE), HydroDyn's integrator of the radiation states.
    pub(crate) abm4: f64,
    /// The eigenvalue (re, im ≥ 0) that limits `abm4`, rad/s.
    pub(crate) limiting_pole: (f64, f64),
    /// The couplings that have that pole (`i-k`, comma-separated); may be empty.
    pub(crate) limiting_couplings: String,
}

/// The identification of one coupling, as the report shows it.
#[derive(Clone, Debug, Default)]
pub(crate) struct CouplingReport {
    /// Force DOF, 1-based.
    pub(crate) i: usize,
    /// Motion DOF, 1-based.
    pub(crate) k: usize,
    /// Model order (degree of the denominator).
    pub(crate) order: usize,
    /// Least-squares method, e.g. "sk".
    pub(crate) method: String,
    /// Infinite-frequency added mass used or estimated.
    pub(crate) a_inf: f64,
    /// Whether `a_inf` was estimated (NA) rather than given by the file (WA).
    pub(crate) a_inf_estimated: bool,
    /// Coefficient of determination of the reconstructed added mass on the points kept.
    pub(crate) r2_a: f64,
    /// Coefficient of determination of the reconstructed damping on the points kept.
    pub(crate) r2_b: f64,
    /// All poles in the open left half-plane.
    pub(crate) stable: bool,
    /// Passivity verdict; `None` when not checked.
    pub(crate) passive: Option<bool>,
    /// Frequency bands (rad/s) where Re K̂(jω) < 0; the upper end may be infinite.
    pub(crate) negative_bands: Vec<(f64, f64)>,
    /// Data frequencies kept (rad/s).
    pub(crate) omega: Vec<f64>,
    /// Added mass A(ω) at `omega`.
    pub(crate) added_mass: Vec<f64>,
    /// Damping B(ω) at `omega`.
    pub(crate) damping: Vec<f64>,
    /// Points removed before the fit: (ω, A, B, reason).
    pub(crate) dropped: Vec<(f64, f64, f64, String)>,
    /// Frequencies (rad/s) of the model curves, usually wider than the data.
    pub(crate) model_omega: Vec<f64>,
    /// Â(ω) at `model_omega`.
    pub(crate) a_hat: Vec<f64>,
    /// B̂(ω) at `model_omega`.
    pub(crate) b_hat: Vec<f64>,
    /// K(jω) of the data (re, im) at `omega`, by (10).
    pub(crate) k_data: Vec<(f64, f64)>,
    /// K̂(jω) of the model (re, im) at `model_omega`.
    pub(crate) k_hat: Vec<(f64, f64)>,
    /// Order scan: (order, R²_A, R²_B, stable, passive).
    pub(crate) order_scan: Vec<(usize, f64, f64, bool, Option<bool>)>,
    /// Times (s) of the impulse responses.
    pub(crate) time: Vec<f64>,
    /// K(t) from the damping by (9), at `time`.
    pub(crate) k_t_data: Vec<f64>,
    /// Impulse response of the model, at `time`.
    pub(crate) k_t_model: Vec<f64>,
    /// Normalised difference between `k_t_model` and `k_t_data`.
    pub(crate) k_t_rel_diff: f64,
    /// Poles of the model (re, im) in rad/s.
    pub(crate) poles: Vec<(f64, f64)>,
    /// SI units of the coupling's quantities (empty: none shown).
    pub(crate) units: CouplingUnits,
    /// `pass`, `warn` or `fail`; empty when not judged.
    pub(crate) verdict: String,
    /// The reasons for the verdict: (severity, message).
    pub(crate) concerns: Vec<(String, String)>,
}

/// The SI units of one coupling's quantities ([`crate::render::units`]); empty strings show no
/// unit.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct CouplingUnits {
    /// Of A(ω) and A∞: kg, kg·m or kg·m².
    pub(crate) added_mass: &'static str,
    /// Of B(ω).
    pub(crate) damping: &'static str,
    /// Of K(jω).
    pub(crate) kernel: &'static str,
    /// Of K(t).
    pub(crate) impulse: &'static str,
}

impl CouplingUnits {
    /// The units of coupling `i-k` (1-based) of data whose first `n_rigid` DOFs are rigid-body
    /// DOFs.
    pub(crate) fn of(i: usize, k: usize, n_rigid: usize) -> Self {
        use crate::render::units::{Quantity, unit};
        CouplingUnits {
            added_mass: unit(i, k, Quantity::AddedMass, n_rigid),
            damping: unit(i, k, Quantity::Damping, n_rigid),
            kernel: unit(i, k, Quantity::Kernel, n_rigid),
            impulse: unit(i, k, Quantity::Impulse, n_rigid),
        }
    }
}

/// `label (unit)`, or `label` alone when `unit` is empty.
pub(crate) fn with_unit(label: &str, unit: &str) -> String {
    if unit.is_empty() { label.to_owned() } else { format!("{label} ({unit})") }
}

/// Anchor ids of the couplings, unique even if a coupling appears twice.
fn anchors(couplings: &[CouplingReport]) -> Vec<String> {
    let mut seen: HashMap<(usize, usize), usize> = HashMap::new();
    couplings
        .iter()
        .map(|c| {
            let n = seen.entry((c.i, c.k)).or_insert(0);
            *n += 1;
            if *n == 1 {
                format!("coupling-{}-{}", c.i, c.k)
            } else {
                format!("coupling-{}-{}-{}", c.i, c.k, n)
            }
        })
        .collect()
}

const CSS: &str = "
:root { --fg: #1f2937; --muted: #6b7280; --line: #e5e7eb; --bg: #f6f7f9; --good: #0f7a4f; --fair: #a05a00; --poor: #b42318; }
* { box-sizing: border-box; }
body { margin: 0; background: var(--bg); color: var(--fg);
  font: 14px/1.45 system-ui, -apple-system, 'Segoe UI', Roboto, 'Helvetica Neue', Arial, sans-serif; }
main { max-width: 1300px; margin: 0 auto; padding: 24px 28px 48px; }
h1 { font-size: 24px; margin: 0 0 4px; }
h2 { font-size: 19px; margin: 0 0 10px; border-bottom: 1px solid var(--line); padding-bottom: 6px; }
h3 { font-size: 15px; margin: 18px 0 8px; }
a { color: #1f5fbf; text-decoration: none; } a:hover { text-decoration: underline; }
.source { color: var(--muted); font-family: ui-monospace, 'SFMono-Regular', Menlo, Consolas, monospace; font-size: 12.5px; word-break: break-all; }
section { background: #fff; border: 1px solid var(--line); border-radius: 8px; padding: 18px 22px; margin: 18px 0; }
table { border-collapse: collapse; font-size: 13px; font-variant-numeric: tabular-nums; }
th, td { padding: 4px 10px; border-bottom: 1px solid var(--line); text-align: right; white-space: nowrap; }
th { background: #f3f4f6; font-weight: 600; color: #374151; }
td.l, th.l { text-align: left; white-space: normal; }
tr.sel td { background: #fff7e0; font-weight: 600; }
.good { color: var(--good); } .fair { color: var(--fair); } .poor { color: var(--poor); font-weight: 600; } .muted { color: var(--muted); }
.facts { display: flex; flex-wrap: wrap; gap: 8px 22px; margin: 0 0 12px; padding: 0; list-style: none; }
.facts li span { color: var(--muted); margin-right: 4px; }
.panels { display: grid; grid-template-columns: repeat(auto-fill, minmax(540px, 1fr)); gap: 12px 20px; }
.panels svg.plot { width: 100%; }
.row { display: flex; flex-wrap: wrap; gap: 18px 28px; align-items: flex-start; }
svg.plot { display: block; max-width: 100%; height: auto; }
.verdict { display: inline-block; padding: 6px 12px; border-radius: 6px; border: 1px solid; margin: 2px 0 8px; }
.verdict.good { background: #ecfdf3; border-color: #abefc6; }
.verdict.poor { background: #fef3f2; border-color: #fecdca; }
.verdict.muted { background: #f9fafb; border-color: var(--line); }
.note { color: var(--muted); font-size: 12.5px; margin: 4px 0; }
footer { color: var(--muted); font-size: 12px; text-align: center; margin-top: 24px; }
";

/// Renders the whole report as one HTML document.
pub(crate) fn render_html(data: &ReportData) -> String {
    let mut out = String::with_capacity(256 * 1024);
    let title = if data.title.is_empty() { "fdi report".to_owned() } else { data.title.clone() };
    let threshold = if data.r2_threshold.is_finite() && data.r2_threshold > 0.0 {
        data.r2_threshold
    } else {
        0.99
    };
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<main>\n",
        escape(&title)
    );
    let _ = write!(out, "<header><h1>{}</h1>", escape(&title));
    if !data.source.is_empty() {
        let _ = write!(out, "<p class=\"source\">{}</p>", escape(&data.source));
    }
    out.push_str("</header>\n");

    let ids = anchors(&data.couplings);
    summary::summary_section(&mut out, data, &ids, threshold);
    summary::options_section(&mut out, data);
    if let Some(values) = &data.mimo_min_eig {
        summary::mimo_section(&mut out, values, data.mimo_verdict.as_ref());
    }
    if let Some(limits) = &data.step_limits {
        summary::step_section(&mut out, limits);
    }
    for (idx, (c, id)) in data.couplings.iter().zip(&ids).enumerate() {
        coupling::coupling_section(&mut out, c, id, &format!("p{idx}"), threshold);
    }
    let _ = write!(
        out,
        "<footer>generated by fdi {}; method: Perez &amp; Fossen (2009), frequency-domain identification \
         of radiation-force models</footer>\n</main>\n</body>\n</html>\n",
        env!("CARGO_PKG_VERSION")
    );
    out
}
