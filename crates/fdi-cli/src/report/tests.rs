//! Tests of the HTML report: structure, escaping, finiteness of every coordinate, axis ticks and
//! robustness against degenerate data, on synthetic couplings built from known kernels.

use super::svg::{self, Axis, Label, Marker, Plot, Series, Steps};
use super::*;

/// A second-order kernel term K(s) = c s / (s² + 2ζω₀ s + ω₀²).
#[derive(Clone, Copy)]
struct Term {
    c: f64,
    zeta: f64,
    w0: f64,
}

impl Term {
    /// K(jω) as (re, im).
    fn k(&self, w: f64) -> (f64, f64) {
        // c jω / (ω₀² − ω² + j 2ζω₀ω)
        let (dr, di) = (self.w0 * self.w0 - w * w, 2.0 * self.zeta * self.w0 * w);
        let (nr, ni) = (0.0, self.c * w);
        let d2 = dr * dr + di * di;
        ((nr * dr + ni * di) / d2, (ni * dr - nr * di) / d2)
    }

    /// Impulse response c e^{−σt} (cos ω_d t − (σ/ω_d) sin ω_d t).
    fn impulse(&self, t: f64) -> f64 {
        let sigma = self.zeta * self.w0;
        let wd = self.w0 * (1.0 - self.zeta * self.zeta).sqrt();
        self.c * (-sigma * t).exp() * ((wd * t).cos() - sigma / wd * (wd * t).sin())
    }

    fn poles(&self) -> [(f64, f64); 2] {
        let sigma = self.zeta * self.w0;
        let wd = self.w0 * (1.0 - self.zeta * self.zeta).sqrt();
        [(-sigma, wd), (-sigma, -wd)]
    }
}

fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64)).collect()
}

/// A coupling whose data and model come from the same kernel, with `n_drop` spikes removed.
fn synthetic_coupling(i: usize, k: usize, scale: f64, n_drop: usize) -> CouplingReport {
    let terms =
        [Term { c: 2.0 * scale, zeta: 0.4, w0: 0.8 }, Term { c: 0.6 * scale, zeta: 0.25, w0: 1.9 }];
    let kernel =
        |w: f64| terms.iter().map(|t| t.k(w)).fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
    let a_inf = 3.5 * scale;
    let all_w: Vec<f64> = (0..60).map(|l| 0.2 + 0.05 * l as f64).collect();
    let drop_idx: Vec<usize> = (0..n_drop).map(|d| 50 + 3 * d).collect();
    let mut c = CouplingReport {
        i,
        k,
        order: 4,
        method: "sk".to_owned(),
        a_inf,
        a_inf_estimated: i != k,
        r2_a: 0.9987,
        r2_b: 0.9931,
        stable: true,
        passive: if i == k { Some(true) } else { None },
        ..CouplingReport::default()
    };
    for (l, &w) in all_w.iter().enumerate() {
        let kk = kernel(w);
        let (a, b) = (a_inf + kk.1 / w, kk.0);
        if drop_idx.contains(&l) {
            c.dropped.push((
                w,
                a + 4.0 * scale,
                b * 3.0,
                "isolated spike against its neighbours".to_owned(),
            ));
        } else {
            c.omega.push(w);
            c.added_mass.push(a);
            c.damping.push(b);
            c.k_data.push(kk);
        }
    }
    c.model_omega = log_grid(0.02, 30.0, 200);
    for &w in &c.model_omega {
        let kk = kernel(w);
        c.k_hat.push(kk);
        c.a_hat.push(a_inf + kk.1 / w);
        c.b_hat.push(kk.0);
    }
    c.order_scan = vec![
        (2, 0.62, 0.71, true, Some(true)),
        (3, 0.93, 0.95, true, Some(false)),
        (4, 0.9987, 0.9931, true, Some(true)),
    ];
    c.time = (0..200).map(|l| 0.1 * l as f64).collect();
    // K(t) from the damping by (9), trapezoidal rule on the data grid.
    c.k_t_data = c
        .time
        .iter()
        .map(|&t| {
            let f: Vec<f64> =
                c.omega.iter().zip(&c.damping).map(|(w, b)| b * (w * t).cos()).collect();
            let integral: f64 = c
                .omega
                .windows(2)
                .zip(f.windows(2))
                .map(|(w, f)| 0.5 * (w[1] - w[0]) * (f[0] + f[1]))
                .sum();
            2.0 / std::f64::consts::PI * integral
        })
        .collect();
    c.k_t_model = c.time.iter().map(|&t| terms.iter().map(|term| term.impulse(t)).sum()).collect();
    let num: f64 = c.k_t_model.iter().zip(&c.k_t_data).map(|(m, d)| (m - d).powi(2)).sum();
    let den: f64 = c.k_t_data.iter().map(|d| d * d).sum();
    c.k_t_rel_diff = (num / den).sqrt();
    c.poles = terms.iter().flat_map(|t| t.poles()).collect();
    if i != k {
        c.negative_bands = vec![(1.2, 2.4), (15.0, f64::INFINITY)];
    }
    c
}

fn synthetic_report() -> ReportData {
    ReportData {
        title: "fdi report: synthetic <vessel> & co".to_owned(),
        source: "demo.1 (wamit), sha256 0123abcd".to_owned(),
        options_summary: vec![
            ("method".to_owned(), "sk".to_owned()),
            ("order rule".to_owned(), "both, R\u{b2} \u{2265} 0.99".to_owned()),
        ],
        r2_threshold: 0.99,
        couplings: vec![
            synthetic_coupling(3, 3, 1e7, 2),
            synthetic_coupling(3, 5, -4e7, 0),
            synthetic_coupling(5, 5, 2e9, 1),
        ],
        mimo_min_eig: Some(
            log_grid(0.02, 30.0, 50).into_iter().map(|w| (w, 1e6 * (w - 0.05))).collect(),
        ),
        notes: vec!["A\u{221e} taken from the file".to_owned()],
    }
}

/// Checks that every element opened is closed in order (HTML void elements and `/>` excepted),
/// and that no raw `<` or `>` appears outside tags. Returns the first problem.
fn check_well_formed(html: &str) -> Result<(), String> {
    const VOID: [&str; 6] = ["meta", "br", "hr", "img", "input", "link"];
    let mut stack: Vec<String> = Vec::new();
    let mut rest = html;
    while let Some(start) = rest.find(['<', '>']) {
        if rest[start..].starts_with('>') {
            return Err(format!("stray '>' near {:?}", &rest[start.saturating_sub(40)..start + 1]));
        }
        let after = &rest[start + 1..];
        let end = after.find('>').ok_or("unterminated tag")?;
        let tag = &after[..end];
        if tag.contains('<') {
            return Err(format!("'<' inside a tag: {tag:?}"));
        }
        rest = &after[end + 1..];
        if tag.starts_with('!') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            let open = stack.pop().ok_or_else(|| format!("closing </{name}> without opening"))?;
            if open != name.trim() {
                return Err(format!("<{open}> closed by </{name}>"));
            }
            if open == "style" || open == "title" {
                continue;
            }
        } else {
            let name =
                tag.split(|c: char| c.is_whitespace() || c == '/').next().unwrap_or("").to_owned();
            if name.is_empty() {
                return Err(format!("empty tag near {tag:?}"));
            }
            if !(tag.ends_with('/') || VOID.contains(&name.as_str())) {
                stack.push(name);
            }
        }
    }
    if stack.is_empty() { Ok(()) } else { Err(format!("unclosed elements: {stack:?}")) }
}

/// Every value of a numeric SVG attribute (coordinates, sizes, points, path data).
fn numeric_attributes(html: &str) -> Vec<(String, String)> {
    const NAMES: [&str; 14] = [
        "x", "y", "x1", "y1", "x2", "y2", "cx", "cy", "r", "width", "height", "points", "d",
        "viewBox",
    ];
    let mut out = Vec::new();
    for name in NAMES {
        let pat = format!(" {name}=\"");
        let mut rest = html;
        while let Some(pos) = rest.find(&pat) {
            let after = &rest[pos + pat.len()..];
            let end = after.find('"').expect("attribute closed");
            out.push((name.to_owned(), after[..end].to_owned()));
            rest = &after[end..];
        }
    }
    out
}

fn assert_finite_coordinates(html: &str) {
    let attrs = numeric_attributes(html);
    assert!(attrs.len() > 10, "expected SVG coordinates");
    for (name, value) in attrs {
        for token in value.split([' ', ',', 'M', 'L']).filter(|t| !t.is_empty()) {
            let v: f64 = token
                .parse()
                .unwrap_or_else(|_| panic!("{name}={value:?}: {token:?} is not a number"));
            assert!(v.is_finite() && v.abs() <= 1e5, "{name}={value:?} out of range");
        }
    }
}

/// The HTML of the section with the given anchor.
fn section<'a>(html: &'a str, id: &str) -> &'a str {
    let open = format!("<section class=\"coupling\" id=\"{id}\">");
    let start = html.find(&open).unwrap_or_else(|| panic!("no section {id}"));
    let len = html[start..].find("</section>").expect("section closed");
    &html[start..start + len]
}

/// The `<svg>` elements of `html` whose title contains `title`.
fn plots_titled<'a>(html: &'a str, title: &str) -> Vec<&'a str> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(pos) = rest.find("<svg") {
        let len = rest[pos..].find("</svg>").expect("svg closed") + "</svg>".len();
        let plot = &rest[pos..pos + len];
        if plot.contains(&format!("<title>{title}")) {
            out.push(plot);
        }
        rest = &rest[pos + len..];
    }
    out
}

#[test]
fn page_is_well_formed_and_self_contained() {
    let html = render_html(&synthetic_report());
    check_well_formed(&html).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    // 4 panels + order scan + impulse response per coupling, plus the MIMO plot.
    assert_eq!(html.matches("<svg").count(), 3 * 6 + 1);
    assert_eq!(html.matches("</svg>").count(), 3 * 6 + 1);
    let without_xmlns = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
    assert!(!without_xmlns.contains("http://") && !without_xmlns.contains("https://"));
    for forbidden in ["<script", "<link", "<img", "@import", "url(http", "@font-face"] {
        assert!(!html.contains(forbidden), "page contains {forbidden}");
    }
    assert!(!html.contains("NaN"), "page contains NaN");
    assert_finite_coordinates(&html);
}

#[test]
fn well_formedness_check_catches_errors() {
    // The checker used above must be able to fail.
    assert!(check_well_formed("<div><p>a</div>").is_err());
    assert!(check_well_formed("<div>a").is_err());
    assert!(check_well_formed("<p>a < b</p>").is_err());
    assert!(check_well_formed("<div><meta charset=\"utf-8\"><svg><rect/></svg></div>").is_ok());
}

#[test]
fn one_section_and_summary_row_per_coupling() {
    let data = synthetic_report();
    let html = render_html(&data);
    assert_eq!(html.matches("<section class=\"coupling\"").count(), 3);
    let start = html.find("<table class=\"summary\">").expect("summary table");
    let table = &html[start..start + html[start..].find("</table>").unwrap()];
    assert_eq!(table.matches("<tr>").count(), 1 + 3, "header plus one row per coupling");
    for (c, id) in data.couplings.iter().zip(["coupling-3-3", "coupling-3-5", "coupling-5-5"]) {
        assert!(table.contains(&format!("<a href=\"#{id}\">{}-{}</a>", c.i, c.k)), "{id} link");
        let s = section(&html, id);
        assert!(s.contains(&format!("<h2>Coupling {}-{}</h2>", c.i, c.k)));
    }
    // Estimated and given A∞ are told apart, the drop count is "removed of total".
    assert!(table.contains("<td>2 of 60</td>") && table.contains("<td>0 of 60</td>"));
    assert!(table.contains("estimated") && table.contains("given"));
}

#[test]
fn duplicate_couplings_get_distinct_anchors() {
    let mut data = synthetic_report();
    data.couplings.push(synthetic_coupling(3, 3, 1.0, 0));
    let html = render_html(&data);
    assert!(html.contains("id=\"coupling-3-3\"") && html.contains("id=\"coupling-3-3-2\""));
    check_well_formed(&html).unwrap();
}

#[test]
fn text_is_escaped() {
    let mut data = synthetic_report();
    data.notes.push("<script>alert(1)</script>".to_owned());
    data.couplings[0].dropped[0].3 = "B < 0 & \"odd\"".to_owned();
    let html = render_html(&data);
    assert!(!html.contains("<script>"));
    assert!(html.contains("&lt;script&gt;alert(1)&lt;/script&gt;"));
    assert!(html.contains("B &lt; 0 &amp; &quot;odd&quot;"));
    assert!(html.contains("synthetic &lt;vessel&gt; &amp; co"));
    check_well_formed(&html).unwrap();
}

#[test]
fn log_axis_labels_are_the_decades_of_the_data() {
    let t = svg::log_ticks(0.3, 40.0);
    assert_eq!(
        t.major.iter().map(|(_, l)| l.clone()).collect::<Vec<_>>(),
        (-1..=2).map(Label::Power).collect::<Vec<_>>()
    );
    assert!((t.lo - 0.1).abs() < 1e-15 && (t.hi - 100.0).abs() < 1e-12);
    assert!(
        t.minor.iter().any(|m| (m - 0.2).abs() < 1e-15)
            && t.minor.iter().any(|m| (m - 90.0).abs() < 1e-12)
    );
    // Many decades: at most nine labels, still decades, still covering the data.
    let t = svg::log_ticks(1e-12, 1e9);
    assert!(t.major.len() <= 9, "{} labels", t.major.len());
    assert!(t.lo <= 1e-12 && t.hi >= 1e9);
    assert!(t.minor.is_empty());
    // A single value gets a decade on either side.
    let t = svg::log_ticks(1.0, 1.0);
    assert_eq!(t.major.len(), 3);

    // In the page: the model grid runs 0.02..30 rad/s, so the |K| panel is labelled 10⁻²..10².
    let html = render_html(&synthetic_report());
    let mag = plots_titled(section(&html, "coupling-3-3"), "|K");
    assert_eq!(mag.len(), 1);
    for e in ["\u{2212}2", "\u{2212}1", "0", "1", "2"] {
        assert!(
            mag[0].contains(&format!(">10<tspan dy=\"-5\" font-size=\"8.5\">{e}</tspan></text>")),
            "decade {e}"
        );
    }
    assert!(
        !mag[0].contains("font-size=\"8.5\">\u{2212}3<")
            && !mag[0].contains("font-size=\"8.5\">3<")
    );
}

#[test]
fn linear_ticks_are_round_and_factor_out_large_exponents() {
    let t = svg::linear_ticks(0.0, 1.0, false, Steps::Decimal);
    let labels: Vec<Label> = t.major.iter().map(|(_, l)| l.clone()).collect();
    let expected: Vec<Label> = ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]
        .iter()
        .map(|s| Label::Plain(s.to_string()))
        .collect();
    assert_eq!(labels, expected);
    assert_eq!(t.factor_exp, None);
    let t = svg::linear_ticks(-2.0e7, 6.0e7, false, Steps::Decimal);
    assert_eq!(t.factor_exp, Some(7));
    assert!(t.major.iter().any(|(v, l)| v.abs() < 1.0 && *l == Label::Plain("0".to_owned())));
    assert!(t.major.iter().any(|(_, l)| *l == Label::Plain("\u{2212}2".to_owned())));
    let t = svg::linear_ticks(2.0, 7.0, true, Steps::Integer);
    assert!(t.major.iter().all(|(v, _)| v.fract().abs() < 1e-12));
    // Phases: multiples of 45° over a half turn, of 90° over a full turn.
    let t = svg::linear_ticks(-90.0, 90.0, false, Steps::Degrees);
    assert_eq!(
        t.major.iter().map(|(v, _)| *v).collect::<Vec<_>>(),
        vec![-90.0, -45.0, 0.0, 45.0, 90.0]
    );
    let t = svg::linear_ticks(-180.0, 180.0, false, Steps::Degrees);
    assert_eq!(
        t.major.iter().map(|(v, _)| *v).collect::<Vec<_>>(),
        vec![-180.0, -90.0, 0.0, 90.0, 180.0]
    );
}

#[test]
fn removed_points_are_drawn_and_listed() {
    let data = synthetic_report();
    let html = render_html(&data);
    let s = section(&html, "coupling-3-3");
    for title in ["added mass", "damping", "|K", "phase"] {
        let plots = plots_titled(s, title);
        assert_eq!(plots.len(), 1, "{title}");
        // A cross is one path with two strokes; one per removed point in the legend plus the data.
        let crosses = plots[0].matches("<path d=\"M").count();
        assert_eq!(crosses, 2 + 1, "{title}: crosses");
        assert!(plots[0].contains(">removed</text>"));
    }
    let table_start = s.find("<table class=\"dropped\">").expect("dropped table");
    let table = &s[table_start..];
    assert_eq!(table[..table.find("</table>").unwrap()].matches("isolated spike").count(), 2);
    // The coupling without removed points says so and has no crosses.
    let s = section(&html, "coupling-3-5");
    assert!(s.contains("no points removed"));
    assert!(!s.contains("<path d=\"M"));
}

#[test]
fn a_inf_line_is_labelled_given_or_estimated() {
    let html = render_html(&synthetic_report());
    let a33 = plots_titled(section(&html, "coupling-3-3"), "added mass")[0];
    assert!(a33.contains("A\u{221e} (given) = 3.500e7"), "{a33}");
    assert!(a33.contains("stroke-dasharray=\"6 4\""));
    let a35 = plots_titled(section(&html, "coupling-3-5"), "added mass")[0];
    assert!(a35.contains("A\u{221e} (estimated) = \u{2212}1.400e8"));
}

#[test]
fn passivity_verdicts() {
    let mut data = synthetic_report();
    data.couplings[2].passive = Some(false);
    data.couplings[2].negative_bands = vec![(0.5, 0.81)];
    let html = render_html(&data);
    assert!(section(&html, "coupling-3-3").contains("passive: Re K\u{302}(j\u{3c9}) \u{2265} 0"));
    assert!(
        section(&html, "coupling-3-5")
            .contains("passivity not checked; Re K\u{302}(j\u{3c9}) &lt; 0 on 1.20\u{2013}2.40 rad/s, 15.0\u{2013}\u{221e} rad/s")
    );
    assert!(
        section(&html, "coupling-5-5")
            .contains("not passive: Re K\u{302}(j\u{3c9}) &lt; 0 on 0.500\u{2013}0.810 rad/s")
    );
}

#[test]
fn order_scan_marks_the_selected_order() {
    let html = render_html(&synthetic_report());
    let s = section(&html, "coupling-3-3");
    assert_eq!(s.matches("<tr class=\"sel\"><td>4</td>").count(), 1);
    let scan = plots_titled(s, "R\u{b2} of the reconstruction")[0];
    assert!(scan.contains(">threshold 0.990</text>"));
    // Integer ticks only, 2..4.
    for n in ["2", "3", "4"] {
        assert!(scan.contains(&format!("text-anchor=\"middle\">{n}</text>")), "tick {n}");
    }
    assert!(!scan.contains("text-anchor=\"middle\">2.5</text>"));
}

/// Couplings with all-zero, NaN/infinite, single-point, mismatched and empty data.
fn degenerate_report() -> ReportData {
    let mut zeros = CouplingReport { i: 1, k: 1, ..CouplingReport::default() };
    zeros.omega = vec![0.0, 0.0, 0.0];
    zeros.added_mass = vec![0.0; 3];
    zeros.damping = vec![0.0; 3];
    zeros.k_data = vec![(0.0, 0.0); 3];
    zeros.model_omega = vec![0.0; 3];
    zeros.a_hat = vec![0.0; 3];
    zeros.b_hat = vec![0.0; 3];
    zeros.k_hat = vec![(0.0, 0.0); 3];
    zeros.order_scan = vec![(2, f64::NAN, -1e30, false, None)];
    zeros.time = vec![0.0; 3];
    zeros.k_t_data = vec![0.0; 3];
    zeros.k_t_model = vec![0.0; 3];
    zeros.k_t_rel_diff = f64::NAN;

    let mut nan = synthetic_coupling(2, 2, 1.0, 1);
    nan.damping[3] = f64::NAN;
    nan.added_mass[4] = f64::INFINITY;
    nan.k_data[5] = (f64::NAN, 1.0);
    nan.a_hat[7] = f64::NAN;
    nan.k_hat[9] = (-1.0, f64::NEG_INFINITY);
    nan.b_hat.iter_mut().for_each(|b| *b = -*b); // negative damping: fine on a linear axis
    nan.a_inf = f64::NAN;
    nan.r2_a = f64::NAN;
    nan.poles = vec![(0.0, 0.0), (f64::NAN, 1.0)];

    let mut single = synthetic_coupling(4, 4, 1.0, 0);
    for v in
        [&mut single.omega, &mut single.added_mass, &mut single.damping, &mut single.model_omega]
    {
        v.truncate(1);
    }
    single.k_data.truncate(1);
    single.k_hat.truncate(1);
    single.a_hat.truncate(1);
    single.b_hat.truncate(1);
    single.time.truncate(1);
    single.k_t_data.truncate(1);
    single.k_t_model.truncate(1);
    single.order_scan.truncate(1);

    let mut mismatched = synthetic_coupling(6, 6, 1.0, 0);
    mismatched.added_mass.truncate(5);
    mismatched.k_hat.clear();

    let empty = CouplingReport::default();

    ReportData {
        couplings: vec![zeros, nan, single, mismatched, empty],
        mimo_min_eig: Some(vec![(f64::NAN, f64::NAN)]),
        r2_threshold: f64::NAN,
        ..ReportData::default()
    }
}

#[test]
fn degenerate_data_does_not_break_the_page() {
    let data = degenerate_report();
    let html = render_html(&data);
    check_well_formed(&html).unwrap();
    assert!(!html.contains("NaN") && !html.contains("inf<") && !html.contains("\"inf"));
    assert_finite_coordinates(&html);
    // All-zero magnitudes cannot go on a log axis: the panel says so instead of plotting.
    let s = section(&html, "coupling-1-1");
    assert!(plots_titled(s, "|K")[0].contains("no data to plot"));
    // The NaN coupling counts what it could not show.
    let s = section(&html, "coupling-2-2");
    let p = plots_titled(s, "damping")[0];
    assert!(
        p.contains("1 point missing or not positive, not shown"),
        "damping panel: {}",
        &p[p.len().saturating_sub(400)..]
    );
    assert!(s.contains("<b class=\"poor\">n/a</b>"), "R²_A of NaN shows as n/a");
    // A single point still gets axes.
    let s = section(&html, "coupling-4-4");
    assert!(!plots_titled(s, "damping")[0].contains("no data to plot"));
    // An empty coupling gets an empty-but-valid section.
    assert_eq!(html.matches("<section class=\"coupling\"").count(), 5);
    // No couplings at all.
    let html = render_html(&ReportData::default());
    check_well_formed(&html).unwrap();
    assert!(html.contains("no couplings were identified"));
}

#[test]
fn phase_lines_break_where_the_phase_wraps() {
    let w = vec![1.0, 2.0, 3.0, 4.0];
    // 170° then −170°: a wrap, not a 340° swing.
    let k: Vec<(f64, f64)> = [170.0f64, 179.0, -170.0, -160.0]
        .iter()
        .map(|d| (d.to_radians().cos(), d.to_radians().sin()))
        .collect();
    let pts = phase_points(&w, &k);
    assert_eq!(pts.len(), 5);
    assert!(pts[2].0.is_nan() && pts[2].1.is_nan());
    let mut plot = Plot::new("t", "phase", Axis::log("w"), Axis::linear("deg"));
    plot.series.push(Series::line("model", "#000", pts));
    let out = svg::render(&plot);
    assert_eq!(out.matches("<polyline").count(), 2);
    assert!(!out.contains("not shown"), "a break is not a missing point");
}

#[test]
fn markers_outside_a_fixed_range_are_not_drawn() {
    let mut plot = Plot::new(
        "t",
        "fixed",
        Axis::linear("x").with_range(0.0, 1.0),
        Axis::linear("y").with_range(0.0, 1.0),
    );
    plot.series.push(Series::markers(
        "m",
        "#000",
        Marker::Dot,
        vec![(0.5, 0.5), (2.0, 0.5), (0.5, -1.0)],
    ));
    let out = svg::render(&plot);
    // One in the data, one in the legend.
    assert_eq!(out.matches("<circle").count(), 2);
}

#[test]
fn number_formatting() {
    assert_eq!(fmt_sig(3.5e7, 4), "3.500e7");
    assert_eq!(fmt_sig(-0.0123456, 3), "\u{2212}0.0123");
    assert_eq!(fmt_sig(12.345, 4), "12.35");
    assert_eq!(fmt_sig(0.0, 4), "0");
    assert_eq!(fmt_sig(f64::NAN, 4), "n/a");
    assert_eq!(fmt_sig(f64::INFINITY, 4), "\u{221e}");
    assert_eq!(fmt_sig(2.5e-5, 2), "2.5e\u{2212}5");
    assert_eq!(fmt_r2(0.99874), "0.9987");
    assert_eq!(fmt_r2(-1e30), "\u{2212}1.00e30");
    assert_eq!(subscript(3, 5), "\u{2083}\u{2085}");
    assert_eq!(subscript(12, 3), "\u{2081}\u{2082},\u{2083}");
}

/// Writes the synthetic report to `$FDI_WRITE_REPORT` (or /tmp/fdi-report-test.html when the
/// variable is set but not a path ending in .html), and the degenerate one next to it with a
/// `-degenerate` suffix, for looking at them in a browser; see scripts/check_report.sh.
#[test]
fn write_report_for_inspection() {
    let Ok(target) = std::env::var("FDI_WRITE_REPORT") else { return };
    let path =
        if target.ends_with(".html") { target } else { "/tmp/fdi-report-test.html".to_owned() };
    std::fs::write(&path, render_html(&synthetic_report()))
        .unwrap_or_else(|e| panic!("writing {path}: {e}"));
    let degenerate = path.replace(".html", "-degenerate.html");
    std::fs::write(&degenerate, render_html(&degenerate_report()))
        .unwrap_or_else(|e| panic!("writing {degenerate}: {e}"));
}
