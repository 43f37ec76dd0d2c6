//! The HTML report of `fdi fit`: one self-contained page (inline SVG and CSS, no scripts, no
//! network) with a summary table of all couplings and, per coupling, the four panels of the
//! Perez & Fossen (2009) report figures (|K| and phase of K(jω), data and model; A(ω) with the
//! A∞ line and B(ω), data and reconstruction over an extended range), the order scan, the
//! passivity verdict, the poles, the removed points and the impulse response K̂(t) against K(t)
//! computed from the damping by eq. (9).
//!
//! The page is built from plain data ([`ReportData`]) filled by the fit command, so this module
//! knows nothing about fitting. Reconstruction follows the method: K(jω) = B + jω(A − A∞) (10),
//! Â = A∞ + Im K̂(jω)/ω, B̂ = Re K̂(jω).

mod svg;
#[cfg(test)]
mod tests;

use std::collections::HashMap;
use std::fmt::Write as _;

use svg::{Axis, Marker, Plot, RefLine, Series};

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
    /// Free-text remarks (for example "A∞ estimated: the file has none").
    pub(crate) notes: Vec<String>,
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
}

// Colours of the plots (colour-blind-safe pairs: blue data, vermilion model).
const C_DATA: &str = "#1f5fbf";
const C_MODEL: &str = "#d1492e";
const C_DROPPED: &str = "#8e44ad";
const C_REF: &str = "#6b7280";
const C_R2B: &str = "#0f8a5f";

/// Escapes text for HTML content and attribute values.
pub(crate) fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// `v` to `sig` significant digits; scientific notation outside [1e-3, 1e5); never "NaN".
pub(crate) fn fmt_sig(v: f64, sig: usize) -> String {
    let sig = sig.max(1);
    let text = if v.is_nan() {
        return "n/a".to_owned();
    } else if v.is_infinite() {
        return if v > 0.0 { "\u{221e}".to_owned() } else { "\u{2212}\u{221e}".to_owned() };
    } else if v.abs() < f64::MIN_POSITIVE {
        "0".to_owned()
    } else if (1e-3..1e5).contains(&v.abs()) {
        let decimals = (sig as i32 - 1 - v.abs().log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.*e}", sig - 1)
    };
    text.replace('-', "\u{2212}")
}

/// An R² value to 4 decimals (to 3 significant digits when it is hugely negative).
fn fmt_r2(v: f64) -> String {
    if !v.is_finite() {
        "n/a".to_owned()
    } else if v.abs() >= 1e4 {
        fmt_sig(v, 3)
    } else {
        format!("{v:.4}").replace('-', "\u{2212}")
    }
}

/// CSS class of an R² value: at least the threshold, at least 0.95, or worse.
fn r2_class(v: f64, threshold: f64) -> &'static str {
    if v >= threshold {
        "good"
    } else if v >= 0.95 {
        "fair"
    } else {
        "poor"
    }
}

fn yes_no(v: bool) -> &'static str {
    if v { "yes" } else { "no" }
}

fn passive_text(p: Option<bool>) -> &'static str {
    match p {
        Some(true) => "yes",
        Some(false) => "no",
        None => "not checked",
    }
}

fn passive_class(p: Option<bool>) -> &'static str {
    match p {
        Some(true) => "good",
        Some(false) => "poor",
        None => "muted",
    }
}

/// The verdict cells of one coupling, shared by the summary row and the coupling's header:
/// the R² values and their classes, stability, passivity, A∞ and its source.
struct Verdicts {
    ca: &'static str,
    r2a: String,
    cb: &'static str,
    r2b: String,
    cs: &'static str,
    stable: &'static str,
    cp: &'static str,
    passive: &'static str,
    a_inf: String,
    a_src: &'static str,
}

impl Verdicts {
    fn of(c: &CouplingReport, threshold: f64) -> Self {
        Verdicts {
            ca: r2_class(c.r2_a, threshold),
            r2a: fmt_r2(c.r2_a),
            cb: r2_class(c.r2_b, threshold),
            r2b: fmt_r2(c.r2_b),
            cs: if c.stable { "good" } else { "poor" },
            stable: yes_no(c.stable),
            cp: passive_class(c.passive),
            passive: passive_text(c.passive),
            a_inf: fmt_sig(c.a_inf, 4),
            a_src: if c.a_inf_estimated { "estimated" } else { "given" },
        }
    }
}

/// Subscript digits of a coupling, "₃₅" (or "₁₂,₃" when an index has two digits).
fn subscript(i: usize, k: usize) -> String {
    let sub = |n: usize| -> String {
        n.to_string()
            .chars()
            .map(|c| char::from_u32(0x2080 + (c as u32 - '0' as u32)).unwrap_or(c))
            .collect()
    };
    if i < 10 && k < 10 {
        format!("{}{}", sub(i), sub(k))
    } else {
        format!("{},{}", sub(i), sub(k))
    }
}

/// Phase in degrees in (−180, 180], with line breaks where consecutive values wrap.
fn phase_points(omega: &[f64], k: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(omega.len());
    let mut prev: Option<f64> = None;
    for (&w, &(re, im)) in omega.iter().zip(k) {
        let deg = im.atan2(re).to_degrees();
        if let (Some(p), true) = (prev, deg.is_finite())
            && (deg - p).abs() > 180.0
        {
            out.push(svg::BREAK);
        }
        if deg.is_finite() {
            prev = Some(deg);
        }
        out.push((w, deg));
    }
    out
}

/// K(jω) = B + jω(A − A∞) (10) at the removed points.
fn dropped_k(c: &CouplingReport) -> Vec<(f64, (f64, f64))> {
    c.dropped.iter().map(|&(w, a, b, _)| (w, (b, w * (a - c.a_inf)))).collect()
}

fn zip_xy(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    x.iter().copied().zip(y.iter().copied()).collect()
}

/// The four frequency-domain panels of one coupling.
fn frequency_panels(c: &CouplingReport, id: &str) -> [Plot; 4] {
    let sub = subscript(c.i, c.k);
    let w_axis = || Axis::log("\u{3c9} (rad/s)");
    let dropped = dropped_k(c);
    let has_dropped = !c.dropped.is_empty();

    let mag = |k: &(f64, f64)| k.0.hypot(k.1);
    let mut p_mag = Plot::new(
        &format!("{id}-mag"),
        &format!("|K{sub}(j\u{3c9})|"),
        w_axis(),
        Axis::log(&format!("|K{sub}(j\u{3c9})|")),
    );
    p_mag.series.push(Series::line(
        "model K\u{302}",
        C_MODEL,
        c.model_omega.iter().zip(&c.k_hat).map(|(&w, k)| (w, mag(k))).collect(),
    ));
    p_mag.series.push(Series::markers(
        "data",
        C_DATA,
        Marker::Circle,
        c.omega.iter().zip(&c.k_data).map(|(&w, k)| (w, mag(k))).collect(),
    ));
    if has_dropped {
        p_mag.series.push(Series::markers(
            "removed",
            C_DROPPED,
            Marker::Cross,
            dropped.iter().map(|(w, k)| (*w, mag(k))).collect(),
        ));
    }

    let mut p_phase = Plot::new(
        &format!("{id}-phase"),
        &format!("phase of K{sub}(j\u{3c9})"),
        w_axis(),
        Axis::degrees("phase (deg)"),
    );
    p_phase.series.push(Series::line(
        "model K\u{302}",
        C_MODEL,
        phase_points(&c.model_omega, &c.k_hat),
    ));
    p_phase.series.push(Series::markers(
        "data",
        C_DATA,
        Marker::Circle,
        phase_points(&c.omega, &c.k_data).into_iter().filter(|p| !p.0.is_nan()).collect(),
    ));
    if has_dropped {
        let (w, k): (Vec<f64>, Vec<(f64, f64)>) = dropped.iter().copied().unzip();
        p_phase.series.push(Series::markers(
            "removed",
            C_DROPPED,
            Marker::Cross,
            phase_points(&w, &k).into_iter().filter(|p| !p.0.is_nan()).collect(),
        ));
    }

    let a_inf_name = format!(
        "A\u{221e} {} = {}",
        if c.a_inf_estimated { "(estimated)" } else { "(given)" },
        fmt_sig(c.a_inf, 4)
    );
    let mut p_a = Plot::new(
        &format!("{id}-a"),
        &format!("added mass A{sub}(\u{3c9})"),
        w_axis(),
        Axis::linear(&format!("A{sub}")),
    );
    p_a.ref_lines.push(RefLine::horizontal(c.a_inf, &a_inf_name, C_REF));
    p_a.series.push(Series::line("model \u{c2}", C_MODEL, zip_xy(&c.model_omega, &c.a_hat)));
    p_a.series.push(Series::markers(
        "data",
        C_DATA,
        Marker::Circle,
        zip_xy(&c.omega, &c.added_mass),
    ));
    if has_dropped {
        p_a.series.push(Series::markers(
            "removed",
            C_DROPPED,
            Marker::Cross,
            c.dropped.iter().map(|&(w, a, _, _)| (w, a)).collect(),
        ));
    }

    let mut p_b = Plot::new(
        &format!("{id}-b"),
        &format!("damping B{sub}(\u{3c9})"),
        w_axis(),
        Axis::linear(&format!("B{sub}")),
    );
    p_b.ref_lines.push(RefLine::horizontal(0.0, "", "#c7cbd1"));
    p_b.series.push(Series::line("model B\u{302}", C_MODEL, zip_xy(&c.model_omega, &c.b_hat)));
    p_b.series.push(Series::markers("data", C_DATA, Marker::Circle, zip_xy(&c.omega, &c.damping)));
    if has_dropped {
        p_b.series.push(Series::markers(
            "removed",
            C_DROPPED,
            Marker::Cross,
            c.dropped.iter().map(|&(w, _, b, _)| (w, b)).collect(),
        ));
    }
    [p_mag, p_phase, p_a, p_b]
}

/// R²_A and R²_B against the order, with the threshold and the selected order.
fn order_scan_plot(c: &CouplingReport, id: &str, threshold: f64) -> Plot {
    let finite_min = c
        .order_scan
        .iter()
        .flat_map(|&(_, a, b, ..)| [a, b])
        .filter(|v| v.is_finite())
        .fold(f64::INFINITY, f64::min);
    // Bad fits can have R² far below zero; show [max(min R², 0), 1] and pin lower values at the
    // bottom edge (the table next to the plot has the exact numbers).
    let low = finite_min.min(threshold - 0.01);
    let lo = if low.is_finite() { (low - 0.05 * (1.0 - low)).clamp(0.0, 0.98) } else { 0.0 };
    let hi = 1.0 + 0.04 * (1.0 - lo);
    let pin = |v: f64| if v.is_finite() { v.clamp(lo, 1.0) } else { v };
    let orders: Vec<f64> = c.order_scan.iter().map(|s| s.0 as f64).collect();
    let (o_lo, o_hi) =
        orders.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &o| (a.min(o), b.max(o)));
    let mut x = Axis::linear("order n").with_integer_ticks();
    if o_lo.is_finite() {
        x = x.with_range(o_lo - 0.5, o_hi.max(o_lo + 1.0) + 0.5);
    }
    let mut p = Plot::new(
        &format!("{id}-scan"),
        "R\u{b2} of the reconstruction against the order",
        x,
        Axis::linear("R\u{b2}").with_range(lo, hi),
    );
    p.width = 440.0;
    p.height = 300.0;
    p.ref_lines.push(RefLine::horizontal(
        threshold,
        &format!("threshold {}", fmt_sig(threshold, 3)),
        C_REF,
    ));
    p.ref_lines.push(RefLine::vertical(c.order as f64, "selected order", "#c58b00"));
    p.series.push(
        Series::line(
            "R\u{b2}_A",
            C_DATA,
            c.order_scan.iter().map(|s| (s.0 as f64, pin(s.1))).collect(),
        )
        .with_marker(Marker::Dot),
    );
    p.series.push(
        Series::line(
            "R\u{b2}_B",
            C_R2B,
            c.order_scan.iter().map(|s| (s.0 as f64, pin(s.2))).collect(),
        )
        .with_marker(Marker::Circle),
    );
    p
}

fn impulse_plot(c: &CouplingReport, id: &str) -> Plot {
    let sub = subscript(c.i, c.k);
    let mut p = Plot::new(
        &format!("{id}-kt"),
        &format!("impulse response K{sub}(t)"),
        Axis::linear("t (s)"),
        Axis::linear(&format!("K{sub}(t)")),
    );
    p.width = 700.0;
    p.ref_lines.push(RefLine::horizontal(0.0, "", "#c7cbd1"));
    p.series.push(Series::line(
        "K(t) from B(\u{3c9}), eq. (9)",
        C_DATA,
        zip_xy(&c.time, &c.k_t_data),
    ));
    p.series.push(Series::dashed("model impulse response", C_MODEL, zip_xy(&c.time, &c.k_t_model)));
    p
}

fn mimo_plot(values: &[(f64, f64)]) -> Plot {
    let mut p = Plot::new(
        "mimo",
        "smallest eigenvalue of the Hermitian part of K\u{302}(j\u{3c9})",
        Axis::log("\u{3c9} (rad/s)"),
        Axis::linear("\u{3bb}_min"),
    );
    p.width = 700.0;
    p.ref_lines.push(RefLine::horizontal(0.0, "zero", C_REF));
    p.series.push(Series::line(
        "\u{3bb}_min(\u{bd}(K\u{302} + K\u{302}\u{1d34}))",
        C_MODEL,
        values.to_vec(),
    ));
    p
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
    summary_section(&mut out, data, &ids, threshold);
    options_section(&mut out, data);
    if let Some(values) = &data.mimo_min_eig {
        mimo_section(&mut out, values);
    }
    for (idx, (c, id)) in data.couplings.iter().zip(&ids).enumerate() {
        coupling_section(&mut out, c, id, &format!("p{idx}"), threshold);
    }
    let _ = write!(
        out,
        "<footer>generated by fdi {}; method: Perez &amp; Fossen (2009), frequency-domain identification \
         of radiation-force models</footer>\n</main>\n</body>\n</html>\n",
        env!("CARGO_PKG_VERSION")
    );
    out
}

fn summary_section(out: &mut String, data: &ReportData, ids: &[String], threshold: f64) {
    out.push_str("<section id=\"summary\"><h2>Summary</h2>\n");
    if data.couplings.is_empty() {
        out.push_str("<p class=\"note\">no couplings were identified</p></section>\n");
        return;
    }
    out.push_str(
        "<table class=\"summary\"><thead><tr><th class=\"l\">coupling i-k</th><th>order</th><th class=\"l\">method</th>\
         <th>R\u{b2}_A</th><th>R\u{b2}_B</th><th>stable</th><th>passive</th><th>A\u{221e}</th>\
         <th class=\"l\">A\u{221e} source</th><th>points dropped</th></tr></thead><tbody>\n",
    );
    for (c, id) in data.couplings.iter().zip(ids) {
        let n_total = c.omega.len() + c.dropped.len();
        let v = Verdicts::of(c, threshold);
        let _ = writeln!(
            out,
            "<tr><td class=\"l\"><a href=\"#{id}\">{i}-{k}</a></td><td>{order}</td><td class=\"l\">{method}</td>\
             <td class=\"{ca}\">{r2a}</td><td class=\"{cb}\">{r2b}</td><td class=\"{cs}\">{stable}</td>\
             <td class=\"{cp}\">{passive}</td><td>{a_inf}</td><td class=\"l\">{a_src}</td><td>{nd} of {n_total}</td></tr>",
            id = escape(id),
            i = c.i,
            k = c.k,
            order = c.order,
            method = escape(&c.method),
            ca = v.ca,
            r2a = v.r2a,
            cb = v.cb,
            r2b = v.r2b,
            cs = v.cs,
            stable = v.stable,
            cp = v.cp,
            passive = v.passive,
            a_inf = v.a_inf,
            a_src = v.a_src,
            nd = c.dropped.len(),
        );
    }
    out.push_str("</tbody></table></section>\n");
}

fn options_section(out: &mut String, data: &ReportData) {
    if data.options_summary.is_empty() && data.notes.is_empty() {
        return;
    }
    out.push_str("<section id=\"options\"><h2>Options</h2>\n");
    if !data.options_summary.is_empty() {
        out.push_str("<table><tbody>\n");
        for (name, value) in &data.options_summary {
            let _ = writeln!(
                out,
                "<tr><th class=\"l\">{}</th><td class=\"l\">{}</td></tr>",
                escape(name),
                escape(value)
            );
        }
        out.push_str("</tbody></table>\n");
    }
    if !data.notes.is_empty() {
        out.push_str("<h3>Notes</h3><ul>\n");
        for note in &data.notes {
            let _ = writeln!(out, "<li>{}</li>", escape(note));
        }
        out.push_str("</ul>\n");
    }
    out.push_str("</section>\n");
}

fn mimo_section(out: &mut String, values: &[(f64, f64)]) {
    out.push_str("<section id=\"mimo\"><h2>Passivity of the whole matrix</h2>\n");
    let finite: Vec<(f64, f64)> =
        values.iter().copied().filter(|(w, v)| w.is_finite() && v.is_finite()).collect();
    match finite.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1)) {
        None => out.push_str("<p class=\"note\">no values</p>\n"),
        Some((w_min, v_min)) => {
            let n_neg = finite.iter().filter(|(_, v)| *v < 0.0).count();
            let class = if n_neg == 0 { "good" } else { "poor" };
            let verdict = if n_neg == 0 {
                "the Hermitian part of K\u{302}(j\u{3c9}) is positive semi-definite at every frequency of the grid".to_owned()
            } else {
                format!(
                    "the Hermitian part of K\u{302}(j\u{3c9}) has a negative eigenvalue at {n_neg} of {} frequencies",
                    finite.len()
                )
            };
            let _ = writeln!(
                out,
                "<p class=\"verdict {class}\">{}; smallest eigenvalue {} at \u{3c9} = {} rad/s</p>",
                escape(&verdict),
                fmt_sig(v_min, 4),
                fmt_sig(w_min, 4)
            );
        }
    }
    out.push_str(&svg::render(&mimo_plot(values)));
    out.push_str("</section>\n");
}

fn coupling_section(out: &mut String, c: &CouplingReport, id: &str, plot_id: &str, threshold: f64) {
    let _ = writeln!(
        out,
        "<section class=\"coupling\" id=\"{}\"><h2>Coupling {}-{}</h2>",
        escape(id),
        c.i,
        c.k
    );
    let range =
        c.omega.iter().copied().filter(|w| w.is_finite()).fold(None, |r: Option<(f64, f64)>, w| {
            Some(r.map_or((w, w), |(a, b)| (a.min(w), b.max(w))))
        });
    let range_text = match range {
        Some((a, b)) => format!("{}\u{2013}{} rad/s", fmt_sig(a, 3), fmt_sig(b, 3)),
        None => "none".to_owned(),
    };
    let v = Verdicts::of(c, threshold);
    let _ = writeln!(
        out,
        "<ul class=\"facts\"><li><span>order</span>{order}</li><li><span>method</span>{method}</li>\
         <li><span>A\u{221e}</span>{a_inf} ({a_src})</li>\
         <li><span>R\u{b2}_A</span><b class=\"{ca}\">{r2a}</b></li><li><span>R\u{b2}_B</span><b class=\"{cb}\">{r2b}</b></li>\
         <li><span>stable</span><b class=\"{cs}\">{stable}</b></li><li><span>passive</span><b class=\"{cp}\">{passive}</b></li>\
         <li><span>points</span>{n_kept} kept, {n_drop} removed</li><li><span>data range</span>{range_text}</li></ul>",
        order = c.order,
        method = escape(&c.method),
        a_inf = v.a_inf,
        a_src = v.a_src,
        ca = v.ca,
        r2a = v.r2a,
        cb = v.cb,
        r2b = v.r2b,
        cs = v.cs,
        stable = v.stable,
        cp = v.cp,
        passive = v.passive,
        n_kept = c.omega.len(),
        n_drop = c.dropped.len(),
    );

    out.push_str("<div class=\"panels\">\n");
    for panel in frequency_panels(c, plot_id) {
        out.push_str(&svg::render(&panel));
        out.push('\n');
    }
    out.push_str("</div>\n");

    // Order scan and passivity.
    out.push_str("<div class=\"row\"><div><h3>Order scan</h3>\n");
    if c.order_scan.is_empty() {
        out.push_str("<p class=\"note\">no order scan (order given)</p>\n");
    } else {
        out.push_str(
            "<table><thead><tr><th>order</th><th>R\u{b2}_A</th><th>R\u{b2}_B</th><th>stable</th><th>passive</th></tr></thead><tbody>\n",
        );
        for &(n, a, b, stable, passive) in &c.order_scan {
            let sel = if n == c.order { " class=\"sel\"" } else { "" };
            let _ = writeln!(
                out,
                "<tr{sel}><td>{n}</td><td class=\"{}\">{}</td><td class=\"{}\">{}</td><td class=\"{}\">{}</td><td class=\"{}\">{}</td></tr>",
                r2_class(a, threshold),
                fmt_r2(a),
                r2_class(b, threshold),
                fmt_r2(b),
                if stable { "good" } else { "poor" },
                yes_no(stable),
                passive_class(passive),
                passive_text(passive),
            );
        }
        out.push_str("</tbody></table>\n");
    }
    out.push_str("</div>\n");
    if !c.order_scan.is_empty() {
        out.push_str("<div>");
        let plot = order_scan_plot(c, plot_id, threshold);
        out.push_str(&svg::render(&plot));
        let lo = plot.y.fixed.map_or(0.0, |(lo, _)| lo);
        if c.order_scan.iter().any(|s| s.1 < lo || s.2 < lo) {
            let lo = fmt_sig(lo, 2);
            let _ = write!(out, "<p class=\"note\">R\u{b2} below {lo} is drawn at {lo}</p>");
        }
        out.push_str("</div>\n");
    }
    out.push_str("<div><h3>Passivity</h3>\n");
    passivity_verdict(out, c);
    poles_table(out, c);
    out.push_str("</div></div>\n");

    out.push_str("<h3>Impulse response</h3>\n");
    out.push_str(&svg::render(&impulse_plot(c, plot_id)));
    let _ = writeln!(
        out,
        "<p class=\"note\">normalised difference between the model's impulse response and K(t) from the damping: {}</p>",
        fmt_sig(c.k_t_rel_diff, 3)
    );

    out.push_str("<h3>Removed points</h3>\n");
    if c.dropped.is_empty() {
        out.push_str("<p class=\"note\">no points removed</p>\n");
    } else {
        out.push_str(
            "<table class=\"dropped\"><thead><tr><th>\u{3c9} (rad/s)</th><th>A</th><th>B</th><th class=\"l\">reason</th></tr></thead><tbody>\n",
        );
        for (w, a, b, reason) in &c.dropped {
            let _ = writeln!(
                out,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td></tr>",
                fmt_sig(*w, 4),
                fmt_sig(*a, 4),
                fmt_sig(*b, 4),
                escape(reason)
            );
        }
        out.push_str("</tbody></table>\n");
    }
    out.push_str("</section>\n");
}

fn passivity_verdict(out: &mut String, c: &CouplingReport) {
    let bands: Vec<String> = c
        .negative_bands
        .iter()
        .map(|&(a, b)| format!("{}\u{2013}{} rad/s", fmt_sig(a, 3), fmt_sig(b, 3)))
        .collect();
    let text = match c.passive {
        Some(true) => "passive: Re K\u{302}(j\u{3c9}) \u{2265} 0 at all frequencies".to_owned(),
        Some(false) if bands.is_empty() => "not passive".to_owned(),
        Some(false) => format!("not passive: Re K\u{302}(j\u{3c9}) < 0 on {}", bands.join(", ")),
        None if bands.is_empty() => "passivity not checked".to_owned(),
        None => format!("passivity not checked; Re K\u{302}(j\u{3c9}) < 0 on {}", bands.join(", ")),
    };
    let _ =
        writeln!(out, "<p class=\"verdict {}\">{}</p>", passive_class(c.passive), escape(&text));
}

fn poles_table(out: &mut String, c: &CouplingReport) {
    if c.poles.is_empty() {
        out.push_str("<p class=\"note\">no poles</p>\n");
        return;
    }
    out.push_str(
        "<table class=\"poles\"><thead><tr><th>pole (rad/s)</th><th>|\u{3bb}| (rad/s)</th><th>\u{3b6}</th></tr></thead><tbody>\n",
    );
    for &(re, im) in &c.poles {
        let modulus = re.hypot(im);
        let zeta = if modulus > 0.0 { -re / modulus } else { f64::NAN };
        let sign = if im < 0.0 { "\u{2212}" } else { "+" };
        let _ = writeln!(
            out,
            "<tr><td class=\"{}\">{} {sign} {}j</td><td>{}</td><td>{}</td></tr>",
            if re < 0.0 { "" } else { "poor" },
            fmt_sig(re, 4),
            fmt_sig(im.abs(), 4),
            fmt_sig(modulus, 4),
            fmt_sig(zeta, 3)
        );
    }
    out.push_str("</tbody></table>\n");
}
