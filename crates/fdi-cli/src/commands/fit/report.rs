//! The report's view of a fit: the library's numbers ([`Diagnostics`]) and the model file's
//! verdicts copied into the plain data the HTML renderer takes. No numerics here.

use fdi_io::config::FitConfig;
use fdi_io::model::ModelFile;
use fdi_radiation::pipeline::{Diagnostics, Identification, Removal};

use crate::render::html::{CouplingReport, CouplingUnits, ReportData, StepLimitsReport};

/// The report of `model`, fitted as `identification` says, with `diagnostics` of it, to data
/// whose first `n_rigid` DOFs are rigid-body DOFs (the units of the couplings).
pub(super) fn view(
    model: &ModelFile,
    identification: &Identification,
    diagnostics: &Diagnostics,
    config: &FitConfig,
    notes: Vec<String>,
    n_rigid: usize,
) -> ReportData {
    let couplings = diagnostics
        .couplings
        .iter()
        .filter_map(|d| {
            // The verdicts as the model file records them; the curves from the diagnostics.
            let m = model.couplings.iter().find(|c| (c.i, c.k) == (d.i + 1, d.k + 1))?;
            let rec = &d.reconstruction;
            Some(CouplingReport {
                i: m.i,
                k: m.k,
                order: m.order,
                verdict: m.verdict.clone().unwrap_or_default(),
                concerns: m
                    .concerns
                    .iter()
                    .map(|c| (c.severity.clone(), c.message.clone()))
                    .collect(),
                method: m.method.clone(),
                a_inf: m.ainf,
                a_inf_estimated: m.ainf_estimated,
                r2_a: m.r2_a,
                r2_b: m.r2_b,
                stable: m.stable,
                passive: m.passive,
                negative_bands: m
                    .negative_bands
                    .iter()
                    .map(|&(lo, hi)| (lo, hi.unwrap_or(f64::INFINITY)))
                    .collect(),
                k_data: d.kernel_data.iter().map(|k| (k.re, k.im)).collect(),
                added_mass: d.added_mass.clone(),
                damping: d.damping.clone(),
                omega: d.omega.clone(),
                dropped: d
                    .removed
                    .iter()
                    .map(|r| (r.omega, r.added_mass, r.damping, r.reason.to_string()))
                    .collect(),
                a_hat: rec.added_mass.clone(),
                b_hat: rec.damping.clone(),
                k_hat: rec.kernel.iter().map(|k| (k.re, k.im)).collect(),
                model_omega: rec.omega.clone(),
                order_scan: m
                    .order_scan
                    .iter()
                    .map(|e| (e.order, e.r2_a, e.r2_b, e.stable, e.passive))
                    .collect(),
                time: d.impulse.t.clone(),
                k_t_data: d.impulse.from_data.clone(),
                k_t_model: d.impulse.from_model.clone(),
                k_t_rel_diff: d.impulse.normalized_difference,
                poles: m.poles.iter().map(|p| (p[0], p[1])).collect(),
                units: CouplingUnits::of(m.i, m.k, n_rigid),
            })
        })
        .collect();
    let mut options_summary: Vec<(String, String)> = Vec::new();
    if let serde_json::Value::Object(map) = &model.options {
        for (key, value) in map {
            if key == "drop" || key == "auto_clean" {
                continue;
            }
            options_summary.push((key.clone(), value.to_string()));
        }
    }
    let cleaned = identification
        .jobs
        .iter()
        .flat_map(|j| &j.samples.removed)
        .filter(|r| matches!(r.1, Removal::WildPoint(_) | Removal::Recorded(_)))
        .count();
    options_summary.push((
        "auto_clean".into(),
        if cleaned > 0 {
            format!("{cleaned} wild points removed (recorded as explicit drops)")
        } else {
            "off".into()
        },
    ));
    options_summary.push(("dropped samples".into(), config.drop.len().to_string()));
    ReportData {
        title: format!("fdi radiation models of {}", model.source.file),
        source: format!(
            "{} ({}), sha256 {}; {}",
            model.source.file,
            model.source.format,
            model.source.sha256,
            match (&model.axes, model.source.conversions.is_empty()) {
                (Some(a), true) => format!("data in {a} axes, as in the input"),
                (Some(a), false) => {
                    format!("data in {a} axes (converted: {})", model.source.conversions.join(", "))
                }
                (None, _) => "data in the input's axes (not recorded)".to_string(),
            }
        ),
        options_summary,
        r2_threshold: config.r2.unwrap_or(0.99),
        couplings,
        mimo_min_eig: diagnostics
            .mimo
            .as_ref()
            .map(|p| p.omega.iter().copied().zip(p.min_eigenvalue.iter().copied()).collect()),
        mimo_verdict: identification.whole_matrix.as_ref().map(|w| {
            let t = w.test();
            match t.worst() {
                None => (true, "exact test: the Hermitian part of K\u{302}(j\u{3c9}) is positive semi-definite at every frequency".to_owned()),
                Some((omega, v)) => {

                    (
                        w.acceptable() && w.target < 0.0,
                        format!(
                            "exact test: a negative eigenvalue {}, down to {v:.3e} (relative to the diagonal damping peaks) at \u{3c9} = {omega:.4} rad/s{}",
                            crate::render::table::bands_text(&t.bands),
                            if w.target < 0.0 { "; the data are not passive either" } else { "" }
                        ),
                    )
                }
            }
        }),
        notes,
        step_limits: model.state_space.as_ref().and_then(|ss| {
            ss.step_limits.map(|l| StepLimitsReport {
                n_states: ss.n_states,
                forward_euler: l.forward_euler,
                rk4: l.rk4,
                abm4: l.abm4,
                limiting_pole: (l.limiting_pole[0], l.limiting_pole[1]),
                limiting_couplings: crate::render::table::limiting_couplings(model, &l),
            })
        }),
    }
}
