//! The summary `fdi fit` prints: one line per coupling, then the notes.

use std::fmt::Write as _;

use fdi_io::HydroDatabase;
use fdi_io::model::{ModelFile, StepLimitsFile};
use fdi_radiation::PassivityMode;
use fdi_radiation::pipeline::{Identification, Note, Plan};
use fdi_radiation::survey;

use crate::render::fmt::{Style::Text, sig};

/// A 1-based `i-k` list of zero-based couplings.
fn names(couplings: &[(usize, usize)]) -> String {
    let names: Vec<String> =
        couplings.iter().map(|(i, k)| format!("{}-{}", i + 1, k + 1)).collect();
    names.join(", ")
}

/// The text of a note on a fit of `file` as `plan` asked.
pub(crate) fn note(note: &Note, file: &str, plan: &Plan) -> String {
    match note {
        Note::SolverNoise { couplings } => {
            let what = if couplings.len() == 1 {
                "1 coupling was".to_string()
            } else {
                format!("{} couplings were", couplings.len())
            };
            format!(
                "{what} left out as solver noise, below {:e} of their diagonals or {:e} of the largest coefficient (name them in --couplings to fit them): {}",
                survey::NEGLIGIBLE_PAIR,
                survey::NEGLIGIBLE_GLOBAL,
                names(couplings)
            )
        }
        Note::AInfEstimated => {
            format!("{file} has no A∞: it is estimated jointly with K(s) for every coupling")
        }
        Note::ZeroCoupling { i, k } => {
            format!("coupling {}-{} is zero at every frequency and was skipped", i + 1, k + 1)
        }
        Note::NoMemory { couplings } => format!(
            "{} coupling(s) have no fluid memory (|B| below {:.0e} of ω|A|): K = 0 with zero states, the added mass alone: {}",
            couplings.len(),
            survey::NO_MEMORY,
            names(couplings)
        ),
        Note::NonPhysical { i, k, band } => format!(
            "coupling {}-{} of {file} is not physical and was NOT fitted: {band}; leave the band out with --wmin/--wmax, or name the coupling in --couplings to fit it anyway",
            i + 1,
            k + 1
        ),
        Note::Thinned { from, to, stride } => format!(
            "{file} has {from} frequencies: every coupling is fitted to {to} of them (one in {stride}, and the highest; the most fdi fits is {})",
            fdi_radiation::pipeline::MAX_FIT_FREQUENCIES
        ),
        Note::NotPassive { couplings } => {
            debug_assert_eq!(plan.passivity, PassivityMode::Check);
            format!(
                "{} of the diagonal models are not passive (Re K(jω) < 0 at some ω): {}; --passivity enforce makes them passive, --passivity select takes the lowest order that is",
                couplings.len(),
                names(couplings)
            )
        }
        Note::MatrixNotPassive { bands, enforced, data_limited, rejected, too_large } => {
            let worst = bands.iter().min_by(|a, b| a.worst.total_cmp(&b.worst));
            let (w, v) = worst.map_or((f64::NAN, f64::NAN), |b| (b.omega_worst, b.worst));

            let rejected_text = rejected.map(|((i, k), b, a)| {
                format!(
                    "enforcement was not applied: it would have lowered min(R²_A, R²_B) of {}-{} from {b:.4} to {a:.4}",
                    i + 1,
                    k + 1
                )
            });
            let too_large_text = too_large.map(|n| {
                format!(
                    "whole-matrix enforcement was not tried: {n} states, more than {}",
                    fdi_radiation::mimo::MAX_ENFORCE_STATES
                )
            });
            let advice = if let Some(text) = too_large_text.as_ref().or(rejected_text.as_ref()) {
                text.as_str()
            } else if *data_limited {
                "as the data are not; enforcement kept it no less passive than the data"
            } else if *enforced {
                "enforcement could not remove it"
            } else {
                "--passivity enforce makes the whole matrix passive"
            };
            let over = bands_text(bands);
            format!(
                "the whole matrix is NOT passive: the Hermitian part of K(jω) has a negative eigenvalue {over}, down to {v:.3e} of the diagonal damping peaks at ω = {w:.4} rad/s; a coupled simulation can gain energy ({advice})"
            )
        }
        Note::MatrixEnforced { worst_before, target, largest_loss } => {
            let level = if *target < 0.0 {
                format!("as passive as the data ({target:.3e})")
            } else {
                "passive".to_string()
            };
            let loss = loss_text(*largest_loss);
            format!(
                "the whole matrix was made {level}: its smallest eigenvalue was {worst_before:.3e} of the diagonal damping peaks{loss}"
            )
        }
        Note::Compacted {
            method,
            candidates,
            states,
            block_states,
            bound,
            largest_loss,
            repaired,
        } => {
            use fdi_radiation::reduce::CompactMethod as M;
            let loss = loss_text(*largest_loss);
            let how = match method {
                M::Columns => "a common set of poles per motion DOF".to_owned(),
                M::ColumnsBalanced => format!(
                    "balanced truncation of the common poles per motion DOF, error bound {bound:.2e} of the diagonal peaks"
                ),
                _ => format!("balanced truncation, error bound {bound:.2e} of the diagonal peaks"),
            };
            let tried: Vec<String> = ["balanced", "columns", "columns+balanced"]
                .iter()
                .zip(candidates)
                .map(|(name, c)| match c {
                    Some(n) => format!("{name} {n}"),
                    None => format!("{name} -"),
                })
                .collect();
            let repair = if repaired.is_empty() {
                String::new()
            } else {
                let names: Vec<String> =
                    repaired.iter().map(|k| format!("{0}-{0}", k + 1)).collect();
                format!("; the output matrix changed to keep {} passive", names.join(", "))
            };
            format!(
                "compact realisation: {states} states instead of {block_states} ({how}; states of the candidates: {}){repair}{loss}; the model file and the .ss hold it",
                tried.join(", ")
            )
        }
        Note::CompactRejected { block_states, reason } => {
            use fdi_radiation::pipeline::CompactRejection as R;
            let why = match reason {
                R::NotSmaller => format!(
                    "no realisation with fewer than {block_states} states keeps every coupling within {} of its own min(R²_A, R²_B)",
                    fdi_radiation::reduce::DEFAULT_TOLERANCE
                ),
                R::DiagonalNotPassive(k) => {
                    format!(
                        "the smaller realisations accurate enough make the diagonal {0}-{0} non-passive",
                        k + 1
                    )
                }
                R::LessPassive { compact, blocks } => format!(
                    "the smaller realisations accurate enough are less passive as a matrix (down to {compact:.3e} against {blocks:.3e} of the diagonal damping peaks)"
                ),
                _ => "the reduction failed numerically".to_owned(),
            };
            format!(
                "no compact realisation: {why}; the {block_states} states of the block sum are written"
            )
        }
        Note::DataNotPassive { level } => format!(
            "the data of {file} are not passive as a matrix: the Hermitian part of B + jω(A − A∞) has an eigenvalue of {:.3e} of the diagonal damping peaks at ω = {:.4} rad/s, beyond solver rounding ({:e}); the models are kept no less passive than the data",
            level.min,
            level.omega,
            fdi_radiation::mimo::DATA_TOLERANCE
        ),
    }
}

/// The time-step hint: the largest stable steps (rounded down, as on the `.ss` title line)
/// and the pole that limits HydroDyn's ABM4.
pub(crate) fn step_line(model: &ModelFile, l: &StepLimitsFile) -> String {
    let [re, im] = l.limiting_pole;
    let pole = if im > 0.0 {
        format!("{} ± {}j", sig(re, 4, Text), sig(im, 4, Text))
    } else {
        sig(re, 4, Text)
    };
    let owners = limiting_couplings(model, l);
    let of = if owners.is_empty() { String::new() } else { format!(" of {owners}") };
    format!(
        "{} (HydroDyn integrates with ABM4; limited by the pole {pole} rad/s{of})",
        fdi_io::hydrodyn::step_hint(l)
    )
}

/// The couplings (`i-k`, 1-based, comma-separated) whose poles include the one that limits
/// the ABM4 step (within 1e-9 relative; the assembled matrix's eigenvalues are computed anew),
/// at most four named.
pub(crate) fn limiting_couplings(model: &ModelFile, l: &StepLimitsFile) -> String {
    let [re, im] = l.limiting_pole;
    let scale = re.hypot(im);
    let names: Vec<String> = model
        .couplings
        .iter()
        .filter(|c| c.poles.iter().any(|p| (p[0] - re).hypot(p[1].abs() - im) <= 1e-9 * scale))
        .map(|c| format!("{}-{}", c.i, c.k))
        .collect();
    if names.len() > 4 {
        format!("{} and {} more", names[..3].join(", "), names.len() - 3)
    } else {
        names.join(", ")
    }
}

/// `, in z-down axes (converted: z_up_to_z_down)` when the data were converted before the fit,
/// else nothing (the input's own axes, as the format says).
pub(crate) fn axes_clause(model: &ModelFile) -> String {
    if model.source.conversions.is_empty() {
        return String::new();
    }
    let axes = model.axes.as_deref().unwrap_or("unknown");
    format!(", in {axes} axes (converted: {})", model.source.conversions.join(", "))
}

/// The human-readable summary: one line per coupling, the totals, the notes.
pub(crate) fn fit(
    model: &ModelFile,
    identification: &Identification,
    db: &HydroDatabase,
    seconds: f64,
    notes: &[String],
    list_removed: bool,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {} format, {} DOFs, {} frequencies {:.4} .. {:.4} rad/s{}",
        model.source.file,
        model.source.format,
        db.n_dofs(),
        db.n_freqs(),
        db.omega[0],
        db.omega[db.n_freqs() - 1],
        axes_clause(model)
    );
    let _ = writeln!(
        s,
        "{:>5} {:>5} {:>8} {:>8} {:>6} {:>7} {:>12} {:>8} {:>7} {:>7}",
        "i-k", "order", "R2_A", "R2_B", "stable", "passive", "A_inf", "dropped", "K(t)", "verdict"
    );
    for c in &model.couplings {
        let dropped =
            identification.job(c.i - 1, c.k - 1).map(|j| j.samples.removed.len()).unwrap_or(0);
        let passive = match c.passive {
            Some(true) => "yes",
            Some(false) => "NO",
            None => "-",
        };
        let _ = writeln!(
            s,
            "{:>5} {:>5} {:>8.4} {:>8.4} {:>6} {:>7} {:>12.4e}{} {:>7} {:>7} {:>7}",
            format!("{}-{}", c.i, c.k),
            c.order,
            c.r2_a,
            c.r2_b,
            if c.stable { "yes" } else { "NO" },
            passive,
            c.ainf,
            if c.ainf_estimated { "*" } else { " " },
            dropped,
            c.impulse_error.map(|e| format!("{:.1}%", 100.0 * e)).unwrap_or_else(|| "-".into()),
            match c.verdict.as_deref() {
                Some("fail") => "FAIL",
                Some(v) => v,
                None => "-",
            }
        );
    }
    if model.couplings.iter().any(|c| c.ainf_estimated) {
        let _ = writeln!(s, "* A_inf estimated from the data");
    }
    let states = model.state_space.as_ref().map(|ss| ss.n_states).unwrap_or(0);
    let realised = match model.state_space.as_ref().and_then(|ss| ss.compact.as_ref()) {
        Some(c) => {
            format!("{states} states in the compact model ({} in the block sum)", c.block_states)
        }
        None => format!("{states} states in the assembled model"),
    };
    let _ = writeln!(
        s,
        "{} couplings identified in {:.1} ms; {realised}",
        model.couplings.len(),
        seconds * 1e3,
    );
    if let Some(l) = model.state_space.as_ref().and_then(|ss| ss.step_limits.as_ref()) {
        let _ = writeln!(s, "{}", step_line(model, l));
    }
    if list_removed {
        for c in &model.couplings {
            for r in &c.removed {
                let _ =
                    writeln!(s, "removed {}-{} at {:.4} rad/s: {}", c.i, c.k, r.omega, r.reason);
            }
        }
    }
    for c in &model.couplings {
        for concern in &c.concerns {
            let _ = writeln!(s, "{} {}-{}: {}", concern.severity, c.i, c.k, concern.message);
        }
    }
    for n in notes {
        let _ = writeln!(s, "note: {n}");
    }
    if model.verdict.as_deref() == Some("fail") {
        let _ = writeln!(
            s,
            "FAILED: some models above are not fit to simulate with (exit code {})",
            crate::error::EXIT_FAILED_MODELS
        );
    }
    s
}

/// Where a whole-matrix test found negative eigenvalues, as a phrase: "over 0..0.4356,
/// 5.012..∞ rad/s", or "at every frequency" for one band covering all of them.
pub(crate) fn bands_text(bands: &[fdi_radiation::mimo::MimoBand]) -> String {
    if let [b] = bands
        && b.lo <= 0.0
        && b.hi.is_infinite()
    {
        return "at every frequency".to_owned();
    }
    let spans: Vec<String> =
        bands.iter().map(|b| format!("{}..{}", sig(b.lo, 4, Text), sig(b.hi, 4, Text))).collect();
    format!("over {} rad/s", spans.join(", "))
}

/// "; largest loss of min(R²_A, R²_B): 2-6 0.9960 → 0.9941", or nothing.
fn loss_text(largest_loss: Option<((usize, usize), f64, f64)>) -> String {
    largest_loss
        .map(|((i, k), b, a)| {
            format!("; largest loss of min(R²_A, R²_B): {}-{} {b:.4} → {a:.4}", i + 1, k + 1)
        })
        .unwrap_or_default()
}
