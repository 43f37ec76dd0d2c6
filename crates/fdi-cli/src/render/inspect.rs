//! The text summary of `fdi inspect`, and [`Inspection`], the view it is written from: plain
//! serializable data filled by the command from the database and [`fdi_radiation::survey`],
//! which `--json` prints as it is.

use std::fmt::Write as _;

use serde::Serialize;

use crate::render::fmt::{Style::Text, sig};

#[cfg(test)]
mod tests;

/// The largest asymmetry of a set of matrices (one per frequency, or A∞).
#[derive(Debug, Clone, Serialize)]
pub(crate) struct Asymmetry {
    /// max |X_ik − X_ki| / sqrt(max |X_ii| · max |X_kk|) over the pairs where both couplings
    /// carry data and are not negligible (see [`fdi_radiation::survey::asymmetry`]).
    pub(crate) relative: f64,
    /// The pair where the maximum is reached, `i-k` with i < k (1-based).
    pub(crate) pair: String,
    /// The frequency where it is reached, rad/s (`None` for a single matrix such as A∞).
    pub(crate) omega: Option<f64>,
    /// The same difference relative to max(|X_ik|, |X_ki|) of that pair over frequency.
    pub(crate) pair_relative: f64,
    /// `relative` ≤ [`fdi_radiation::survey::SYMMETRY_TOLERANCE`].
    pub(crate) symmetric: bool,
}

/// Negative diagonal damping of one DOF.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct NegativeDamping {
    /// DOF, 1-based.
    pub(crate) dof: usize,
    /// Its label.
    pub(crate) label: String,
    /// Frequencies (rad/s) where B_ii < 0.
    pub(crate) omega: Vec<f64>,
    /// The most negative B_ii, SI.
    pub(crate) min: f64,
    /// That value relative to the largest B_ii of the DOF (e.g. −0.05: 5 % of the peak).
    pub(crate) min_relative: f64,
}

/// One suspected wild point.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct WildPoint {
    /// Coupling `i-k`, 1-based (i = force, k = motion).
    pub(crate) coupling: String,
    /// `A` (added mass) or `B` (damping).
    pub(crate) quantity: &'static str,
    /// Frequency, rad/s.
    pub(crate) omega: f64,
    /// Value in the file, SI.
    pub(crate) value: f64,
    /// What the cubic through the neighbours gives there.
    pub(crate) expected: f64,
    /// |value − expected| relative to the coupling's range over frequency.
    pub(crate) deviation_relative: f64,
}

/// The `source` part of the JSON.
#[derive(Debug, Serialize)]
pub(crate) struct SourceOut {
    /// Path of the original file, as the database records it.
    pub(crate) path: Option<String>,
    /// The reader that produced the database.
    pub(crate) format: &'static str,
    /// The reader's metadata, as strings.
    pub(crate) metadata: serde_json::Map<String, serde_json::Value>,
}

/// The reader's warnings, as in the database.
#[derive(Debug, Serialize)]
pub(crate) struct WarningOut {
    /// Line in the input (1-based), when one line is concerned.
    pub(crate) line: Option<usize>,
    /// Short machine-readable name.
    pub(crate) code: String,
    /// Human-readable explanation.
    pub(crate) message: String,
}

/// The symmetry checks.
#[derive(Debug, Serialize)]
pub(crate) struct Symmetry {
    /// [`fdi_radiation::survey::SYMMETRY_TOLERANCE`].
    pub(crate) tolerance: f64,
    /// Asymmetry of A(ω).
    pub(crate) a: Option<Asymmetry>,
    /// Asymmetry of B(ω).
    pub(crate) b: Option<Asymmetry>,
    /// Asymmetry of A∞.
    pub(crate) a_inf: Option<Asymmetry>,
    /// Pairs `i-k` where only one of i-k, k-i carries data.
    pub(crate) one_sided: Vec<String>,
}

/// Everything `fdi inspect` reports; serialised as is for `--json`.
#[derive(Debug, Serialize)]
pub(crate) struct Inspection {
    /// The file inspected, as given.
    pub(crate) path: String,
    /// The reader used (`json` for a converted file, whose `source` keeps the original).
    pub(crate) reader: &'static str,
    /// Where the data came from.
    pub(crate) source: SourceOut,
    /// Body names.
    pub(crate) bodies: Vec<String>,
    /// Number of DOFs.
    pub(crate) n_dofs: usize,
    /// One label per DOF.
    pub(crate) dof_labels: Vec<String>,
    /// Number of finite positive frequencies.
    pub(crate) n_freqs: usize,
    /// Lowest frequency, rad/s.
    pub(crate) omega_min: Option<f64>,
    /// Highest frequency, rad/s.
    pub(crate) omega_max: Option<f64>,
    /// Shortest period, s.
    pub(crate) period_min: Option<f64>,
    /// Longest period, s.
    pub(crate) period_max: Option<f64>,
    /// Whether A∞ is present.
    pub(crate) a_inf: bool,
    /// Whether A(0) is present.
    pub(crate) a_zero: bool,
    /// Water density, kg/m³.
    pub(crate) rho: f64,
    /// Where ρ came from, in words.
    pub(crate) rho_source: String,
    /// Gravity, m/s².
    pub(crate) g: f64,
    /// m, `null` for infinite or unknown.
    pub(crate) depth: Option<f64>,
    /// Forward speed, m/s.
    pub(crate) forward_speed: f64,
    /// Couplings with data, `i-k` 1-based (i = force, k = motion), row by row.
    pub(crate) couplings: Vec<String>,
    /// Couplings with data whose A and B are both negligible (mesh noise of couplings that
    /// vanish by symmetry).
    pub(crate) negligible: Vec<String>,
    /// The symmetry checks.
    pub(crate) symmetry: Symmetry,
    /// Negative diagonal damping, per DOF.
    pub(crate) negative_damping: Vec<NegativeDamping>,
    /// Suspected wild points, by coupling and quantity, in ascending frequency.
    pub(crate) wild_points: Vec<WildPoint>,
    /// The reader's warnings.
    pub(crate) warnings: Vec<WarningOut>,
}

impl Inspection {
    /// The text summary.
    pub(crate) fn text(&self) -> String {
        let mut s = String::new();
        let converted = if self.reader == self.source.format {
            String::new()
        } else {
            format!(
                ", converted from {} `{}`",
                self.source.format,
                self.source.path.as_deref().unwrap_or("?")
            )
        };
        let _ = writeln!(s, "{}: {}{converted}", self.path, self.reader);
        let _ = writeln!(
            s,
            "{} {}: {}; {} DOFs",
            self.bodies.len(),
            if self.bodies.len() == 1 { "body" } else { "bodies" },
            self.bodies.join(", "),
            self.n_dofs
        );
        let labels: Vec<String> =
            self.dof_labels.iter().enumerate().map(|(d, l)| format!("{} {l}", d + 1)).collect();
        let _ = writeln!(s, "DOFs: {}", labels.join(", "));
        match (self.omega_min, self.omega_max, self.period_min, self.period_max) {
            (Some(w0), Some(w1), Some(t0), Some(t1)) => {
                let _ = writeln!(
                    s,
                    "frequencies: {}, {} .. {} rad/s (periods {} .. {} s)",
                    self.n_freqs,
                    sig(w0, 3, Text),
                    sig(w1, 3, Text),
                    sig(t0, 3, Text),
                    sig(t1, 3, Text)
                );
            }
            _ => {
                let _ = writeln!(s, "frequencies: none (only limits)");
            }
        }
        let yes = |b: bool| if b { "present" } else { "absent" };
        let _ = writeln!(s, "A∞ {}, A(0) {}", yes(self.a_inf), yes(self.a_zero));
        let depth = self.depth.map_or("infinite".to_string(), |d| format!("{d} m"));
        let _ = writeln!(
            s,
            "rho {} kg/m³ ({}), g {} m/s², depth {depth}, forward speed {} m/s",
            self.rho, self.rho_source, self.g, self.forward_speed
        );
        if !self.source.metadata.is_empty() {
            let meta: Vec<String> = self
                .source
                .metadata
                .iter()
                .map(|(k, v)| {
                    let v = v.as_str().unwrap_or_default();
                    let v = if v.chars().count() > 60 {
                        format!("{}...", v.chars().take(57).collect::<String>())
                    } else {
                        v.to_string()
                    };
                    format!("{k} = {v}")
                })
                .collect();
            let _ = writeln!(s, "metadata: {}", meta.join("; "));
        }
        self.human_couplings(&mut s);
        self.human_checks(&mut s);
        s
    }

    /// The coupling matrix (or list) and the negligible couplings.
    fn human_couplings(&self, s: &mut String) {
        let n = self.n_dofs;
        let _ = writeln!(
            s,
            "couplings with data: {} of {} (i-k: i = force DOF, k = motion DOF)",
            self.couplings.len(),
            n * n
        );
        // A matrix of marks up to five bodies (30 DOFs, 94 columns); a list beyond.
        if n <= 30 {
            let _ = write!(s, "    ");
            for k in 1..=n {
                let _ = write!(s, "{k:>3}");
            }
            let _ = writeln!(s);
            for i in 1..=n {
                let _ = write!(s, "{i:>4}");
                for k in 1..=n {
                    let name = format!("{i}-{k}");
                    let mark = if self.negligible.contains(&name) {
                        "~"
                    } else if self.couplings.contains(&name) {
                        "x"
                    } else {
                        "."
                    };
                    let _ = write!(s, "{mark:>3}");
                }
                let _ = writeln!(s);
            }
            if !self.negligible.is_empty() {
                let _ = writeln!(s, "    ~: data, but negligible (mesh noise; not checked)");
            }
        } else {
            let _ = writeln!(s, "  {}", self.couplings.join(" "));
            if !self.negligible.is_empty() {
                let _ = writeln!(
                    s,
                    "  negligible (mesh noise; not checked): {}",
                    self.negligible.join(" ")
                );
            }
        }
    }

    /// Whether the pair `i-k` (either way round) has a suspected wild point of `quantity` at
    /// frequency `omega`.
    fn is_wild(&self, pair: &str, quantity: &str, omega: f64) -> bool {
        let reversed = pair.split_once('-').map(|(i, k)| format!("{k}-{i}")).unwrap_or_default();
        self.wild_points.iter().any(|p| {
            (p.coupling == pair || p.coupling == reversed)
                && p.quantity == quantity
                && (p.omega - omega).abs() <= 1e-12 * omega
        })
    }

    /// Symmetry, negative damping, wild points and warnings.
    fn human_checks(&self, s: &mut String) {
        let sym = &self.symmetry;
        let _ = writeln!(
            s,
            "symmetry (max |X_ik - X_ki| relative to sqrt(max |X_ii| max |X_kk|), tolerance {}):",
            sig(sym.tolerance, 1, Text)
        );
        for (name, a) in [("A", &sym.a), ("B", &sym.b), ("A∞", &sym.a_inf)] {
            match a {
                Some(a) => {
                    let at =
                        a.omega.map(|w| format!(", {} rad/s", sig(w, 3, Text))).unwrap_or_default();
                    let wild = a.omega.is_some_and(|w| self.is_wild(&a.pair, name, w));
                    let _ = writeln!(
                        s,
                        "  {name}: {} at {}{at} ({} of that pair{}): {}",
                        sig(a.relative, 2, Text),
                        a.pair,
                        sig(a.pair_relative, 2, Text),
                        if wild { ", a suspected wild point" } else { "" },
                        if a.symmetric { "symmetric" } else { "NOT symmetric" }
                    );
                }
                None if name == "A∞" && !self.a_inf => {}
                None => {
                    let _ = writeln!(s, "  {name}: no pair with (non-negligible) data both ways");
                }
            }
        }
        if !sym.one_sided.is_empty() {
            let _ = writeln!(s, "  data one way only: {}", sym.one_sided.join(" "));
        }
        if self.negative_damping.is_empty() {
            let _ = writeln!(s, "negative diagonal damping: none");
        } else {
            let _ = writeln!(s, "negative diagonal damping:");
            for d in &self.negative_damping {
                let list: Vec<String> = d.omega.iter().map(|w| sig(*w, 3, Text)).collect();
                let _ = writeln!(
                    s,
                    "  {}-{} {}: {} of {} frequencies ({} rad/s), down to {} = {}% of the largest",
                    d.dof,
                    d.dof,
                    d.label,
                    d.omega.len(),
                    self.n_freqs,
                    list.join(", "),
                    sig(d.min, 3, Text),
                    sig(100.0 * d.min_relative, 2, Text)
                );
            }
        }
        if self.wild_points.is_empty() {
            let _ = writeln!(s, "suspected wild points: none");
        } else {
            let _ = writeln!(
                s,
                "suspected wild points: {} (ω in rad/s, deviation from the neighbours' cubic in % of the coupling's range):",
                self.wild_points.len()
            );
            let mut rest = self.wild_points.as_slice();
            while let Some(first) = rest.first() {
                let same = rest
                    .iter()
                    .take_while(|p| p.coupling == first.coupling && p.quantity == first.quantity)
                    .count();
                let list: Vec<String> = rest[..same]
                    .iter()
                    .map(|p| {
                        format!(
                            "{} ({}%)",
                            sig(p.omega, 3, Text),
                            sig(100.0 * p.deviation_relative, 2, Text)
                        )
                    })
                    .collect();
                let _ = writeln!(s, "  {} {}: {}", first.coupling, first.quantity, list.join(", "));
                rest = &rest[same..];
            }
        }
        if self.warnings.is_empty() {
            let _ = writeln!(s, "reader warnings: none");
        } else {
            let _ = writeln!(s, "reader warnings:");
            for w in &self.warnings {
                let line = w.line.map(|l| format!(" (line {l})")).unwrap_or_default();
                let _ = writeln!(s, "  {}{line}: {}", w.code, w.message);
            }
        }
    }
}
