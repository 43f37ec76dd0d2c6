//! `fdi fresp fit`: a generic rational fit of a frequency response read from CSV.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, bail};
use fdi_fit::{Complex64, FitOptions, FrequencyResponse, Stability};
use serde::Serialize;

use crate::args::FrespFitArgs;
use crate::error::usage;
use crate::output;

/// Samples read from the CSV file.
struct Samples {
    omega: Vec<f64>,
    response: Vec<Complex64>,
    weights: Option<Vec<f64>>,
}

/// Runs `fdi fresp fit`.
pub(crate) fn fit(args: &FrespFitArgs) -> anyhow::Result<()> {
    let path = &args.data;
    if args.zeros_at_origin > args.num {
        return Err(usage(format!(
            "--zeros-at-origin {} exceeds the numerator degree --num {}",
            args.zeros_at_origin, args.num
        )));
    }
    if path.as_os_str() != "-" && !path.exists() {
        return Err(usage(format!("{}: no such file", path.display())));
    }
    let text = fdi_io::read_text_input(path)?;
    // Messages name standard input as the readers do.
    let shown = if path.as_os_str() == "-" { Path::new("<stdin>") } else { path.as_path() };
    let path = shown;
    let samples = parse_csv(&text).map_err(|e| anyhow::anyhow!("{}:{e}", path.display()))?;
    if !samples.response.is_empty() && samples.response.iter().all(|h| h.norm() == 0.0) {
        bail!("{}: the response is zero at every frequency: nothing to fit", path.display());
    }
    let mut data = FrequencyResponse::new(samples.omega, samples.response)
        .with_context(|| format!("invalid data in {}", path.display()))?;
    if let Some(w) = samples.weights {
        data = data
            .with_weights(w)
            .with_context(|| format!("invalid weights in {}", path.display()))?;
    }
    let mut options = FitOptions::new(args.num, args.den);
    options.zeros_at_origin = args.zeros_at_origin;
    options.method = args.method;
    options.max_iterations = args.iterations;
    options.stability = if args.stable { Stability::Enforce } else { Stability::Ignore };
    let result = fdi_fit::fit(&data, &options).map_err(|e| match e {
        fdi_fit::FitError::NotStrictlyProper { .. }
        | fdi_fit::FitError::TooManyZerosAtOrigin { .. } => usage(e.to_string()),
        _ => anyhow::anyhow!("{}: fit failed: {e}", path.display()),
    })?;
    let poles =
        result.poles().map_err(|e| anyhow::anyhow!("{}: fit failed: {e}", path.display()))?;
    let summary = Summary::new(&result, &poles, &data, &options);
    if args.json {
        output::stdout_json(&(serde_json::to_string_pretty(&summary)? + "\n"))
    } else {
        output::stdout(&summary.human(path))
    }
}

/// The JSON document of `fdi fresp fit --json`.
#[derive(Debug, Serialize)]
struct Summary {
    method: &'static str,
    num_degree: usize,
    den_degree: usize,
    /// Numerator coefficients, highest power first (numpy.polyval order).
    num: Vec<f64>,
    /// Monic denominator coefficients, highest power first.
    den: Vec<f64>,
    poles: Vec<[f64; 2]>,
    rel_rms_error: f64,
    max_rel_error: f64,
    stable: bool,
    poles_reflected: usize,
    iterations: usize,
    termination: &'static str,
    condition: f64,
    n_freqs: usize,
    omega_min: f64,
    omega_max: f64,
}

impl Summary {
    fn new(
        fit: &fdi_fit::Fit,
        poles: &[fdi_fit::Complex64],
        data: &FrequencyResponse,
        options: &FitOptions,
    ) -> Self {
        let r = &fit.report;
        Summary {
            method: r.method.name(),
            num_degree: options.num_degree,
            den_degree: options.den_degree,
            num: fit.model.num.to_descending(),
            den: fit.model.den.to_descending(),
            poles: poles.iter().map(|p| [p.re, p.im]).collect(),
            rel_rms_error: r.rms_rel_error,
            max_rel_error: r.max_rel_error,
            stable: r.stable,
            poles_reflected: r.n_reflected_poles,
            iterations: r.iterations,
            termination: match r.termination {
                fdi_fit::Termination::Converged => "converged",
                fdi_fit::Termination::MaxIterations => "max-iterations",
                fdi_fit::Termination::Stalled => "stalled",
            },
            condition: r.condition,
            n_freqs: data.len(),
            omega_min: data.omega()[0],
            omega_max: data.omega()[data.len() - 1],
        }
    }

    fn human(&self, path: &Path) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{}: {} frequencies, {:.4} .. {:.4} rad/s; method {}, numerator degree {}, denominator degree {}",
            path.display(),
            self.n_freqs,
            self.omega_min,
            self.omega_max,
            self.method,
            self.num_degree,
            self.den_degree
        );
        let coeffs = |v: &[f64]| v.iter().map(|c| format!("{c:.6e}")).collect::<Vec<_>>().join(" ");
        let _ = writeln!(s, "numerator   (highest power first): {}", coeffs(&self.num));
        let _ = writeln!(s, "denominator (highest power first): {}", coeffs(&self.den));
        let _ = writeln!(s, "poles:");
        for p in &self.poles {
            let wn = p[0].hypot(p[1]);
            let zeta = if wn > 0.0 { -p[0] / wn } else { 0.0 };
            let _ = writeln!(
                s,
                "  {:>14.6e} {:+.6e}j   (ωn {:.6e} rad/s, ζ {:.4})",
                p[0], p[1], wn, zeta
            );
        }
        let _ = writeln!(
            s,
            "relative RMS error {:.3e}, max relative error {:.3e}; {} after {} iterations; stable: {}{}",
            self.rel_rms_error,
            self.max_rel_error,
            self.termination,
            self.iterations,
            if self.stable { "yes" } else { "no" },
            if self.poles_reflected > 0 {
                format!(" ({} poles reflected)", self.poles_reflected)
            } else {
                String::new()
            }
        );
        s
    }
}

/// Parses `omega,re,im` (optional `weight`) CSV with a header naming the columns (any order, any case).
/// Errors are `line: message` strings (the caller prefixes the path).
fn parse_csv(text: &str) -> anyhow::Result<Samples> {
    // A byte-order mark (spreadsheets write one) is not part of the header.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines =
        text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty());
    let Some((hline, header)) = lines.next() else {
        bail!("1: the file is empty; expected a header `omega,re,im`")
    };
    let names: Vec<String> = header.split(',').map(|h| h.trim().to_ascii_lowercase()).collect();
    let col = |name: &str| names.iter().position(|n| n == name);
    let (Some(iw), Some(ire), Some(iim)) = (col("omega"), col("re"), col("im")) else {
        bail!(
            "{hline}: expected a header with columns `omega,re,im` (optional `weight`), found `{header}`"
        )
    };
    let iweight = col("weight");
    let mut s =
        Samples { omega: Vec::new(), response: Vec::new(), weights: iweight.map(|_| Vec::new()) };
    for (line, text) in lines {
        let fields: Vec<&str> = text.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            bail!(
                "{line}: expected {} fields `{}`, found {}",
                names.len(),
                names.join(","),
                fields.len()
            );
        }
        let num = |idx: usize| -> anyhow::Result<f64> {
            let f = fields[idx];
            let v: f64 = f.parse().map_err(|_| {
                anyhow::anyhow!("{line}: expected a number in column `{}`, found `{f}`", names[idx])
            })?;
            if !v.is_finite() {
                bail!("{line}: non-finite value `{f}` in column `{}`", names[idx]);
            }
            Ok(v)
        };
        s.omega.push(num(iw)?);
        s.response.push(Complex64::new(num(ire)?, num(iim)?));
        if let (Some(i), Some(w)) = (iweight, s.weights.as_mut()) {
            w.push(num(i)?);
        }
    }
    if s.omega.is_empty() {
        bail!("{}: no data rows after the header", hline + 1);
    }
    Ok(s)
}
