//! `fdi fit`: from a hydrodynamic file to a validated model file, a report and a HydroDyn file.
//!
//! The steps: merge the configuration file and the command line into one [`FitConfig`] (flags
//! win), read the database, resolve the couplings, frequency ranges, dropped samples and wild
//! points into per-coupling overrides, identify all couplings with fdi-radiation, and write
//! what was asked. The merged configuration, with the wild points found turned into explicit
//! drops, is recorded in the model file, so `fdi fit INPUT --config model.json` reproduces it.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, anyhow, bail};
use fdi_io::HydroDatabase;
use fdi_io::model::{
    CouplingModel, CouplingStates, ModelFile, OrderScanEntry, SourceInfo, StateSpaceFile,
};
use fdi_radiation::clean::{CleanOptions, detect_wild_points};
use fdi_radiation::{
    CouplingOverride, MatrixData, MatrixModel, MatrixOptions, OrderRule, PassivityMode,
    RadiationOptions,
};
use serde::{Deserialize, Serialize};

use crate::args::{AinfArg, FitArgs, FormatArg, MethodArg, OrderRuleArg, PassivityArg, ReadArgs};
use crate::error::usage;
use crate::output;
use crate::report::{CouplingReport, ReportData, render_html};

/// Every choice of a fit, as a TOML configuration file holds it and as the model file records it.
/// Fields left out take the defaults of `fdi fit --help`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FitConfig {
    /// Input format.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) format: Option<FormatArg>,
    /// Water density for nondimensional formats, kg/m³.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) rho: Option<f64>,
    /// WAMIT length scale, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) ulen: Option<f64>,
    /// Forward speed, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) speed: Option<f64>,
    /// A∞ given or estimated.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) ainf: Option<AinfArg>,
    /// `all`, `diag` or `3-3,5-3`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) couplings: Option<String>,
    /// Largest order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) max_order: Option<usize>,
    /// R² threshold.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) r2: Option<f64>,
    /// Order rule.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) order_rule: Option<OrderRuleArg>,
    /// Method.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) method: Option<MethodArg>,
    /// Lowest frequency, rad/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) wmin: Option<f64>,
    /// Highest frequency, rad/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) wmax: Option<f64>,
    /// Detect and remove wild points.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) auto_clean: Option<bool>,
    /// Passivity handling.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) passivity: Option<PassivityArg>,
    /// Fixed orders, `"3-3" = 4`.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub(crate) orders: BTreeMap<String, usize>,
    /// Dropped samples, `"3-3@2.51"` or `"*@2.51"`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(crate) drop: Vec<String>,
    /// Per-coupling settings, keyed `"5-3"`.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub(crate) coupling: BTreeMap<String, CouplingConfig>,
}

/// Settings of one coupling in a configuration file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CouplingConfig {
    /// Lowest frequency, rad/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) wmin: Option<f64>,
    /// Highest frequency, rad/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) wmax: Option<f64>,
    /// Fixed order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) order: Option<usize>,
    /// Frequencies to drop, rad/s.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(crate) drop: Vec<f64>,
}

impl FitConfig {
    /// Reads a configuration: TOML, or the `options` of a model file written by `fdi fit` (JSON
    /// or MessagePack), which reproduces that fit.
    fn load(path: &Path) -> anyhow::Result<Self> {
        if !path.exists() {
            return Err(usage(format!("{}: no such file", path.display())));
        }
        let is_model =
            path.extension().is_some_and(|e| e == "json" || e == "msgpack" || e == "mpk");
        if is_model {
            let model = fdi_io::model::read_model(path)?;
            return serde_json::from_value(model.options).with_context(|| {
                format!("{}: the model file's options are not a fit configuration", path.display())
            });
        }
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        toml::from_str(&text)
            .map_err(|e| usage(format!("{}: {}", path.display(), e.to_string().trim_end())))
    }

    /// Overrides the configuration with the flags given on the command line.
    fn apply_args(&mut self, args: &FitArgs) {
        let r = &args.read;
        set(&mut self.format, r.format);
        set(&mut self.rho, r.rho);
        set(&mut self.ulen, r.ulen);
        set(&mut self.speed, r.speed);
        set(&mut self.ainf, args.ainf);
        set(&mut self.couplings, args.couplings.clone());
        set(&mut self.max_order, args.max_order);
        set(&mut self.r2, args.r2);
        set(&mut self.order_rule, args.order_rule);
        set(&mut self.method, args.method);
        set(&mut self.wmin, args.wmin);
        set(&mut self.wmax, args.wmax);
        set(&mut self.passivity, args.passivity);
        if args.auto_clean {
            self.auto_clean = Some(true);
        }
        for o in &args.orders {
            if let Some((c, n)) = o.split_once('=') {
                self.orders.insert(c.trim().to_string(), n.trim().parse().unwrap_or(usize::MAX));
            } else {
                self.orders.insert(o.clone(), usize::MAX);
            }
        }
        self.drop.extend(args.drops.iter().cloned());
    }

    /// The reader options of this configuration.
    fn read_args(&self) -> ReadArgs {
        ReadArgs { format: self.format, rho: self.rho, ulen: self.ulen, speed: self.speed }
    }
}

fn set<T>(slot: &mut Option<T>, value: Option<T>) {
    if value.is_some() {
        *slot = value;
    }
}

/// What to write besides the summary.
#[derive(Debug, Default)]
pub(crate) struct Outputs {
    /// Model file (`.json` or `.msgpack`).
    pub(crate) model: Option<PathBuf>,
    /// HTML report.
    pub(crate) report: Option<PathBuf>,
    /// HydroDyn `.ss` file.
    pub(crate) hydrodyn: Option<PathBuf>,
    /// Print the model document on stdout.
    pub(crate) json: bool,
    /// Run on one thread.
    pub(crate) single_thread: bool,
}

/// Runs `fdi fit`.
pub(crate) fn run(args: &FitArgs) -> anyhow::Result<()> {
    let mut config = match &args.config {
        Some(p) => FitConfig::load(p)?,
        None => FitConfig::default(),
    };
    config.apply_args(args);
    if !args.single_thread {
        // Start the worker threads now, so that they are up while the file is read rather than
        // inside the identification.
        rayon::spawn(|| ());
    }
    let db = super::read_database(&args.input, &config.read_args())?.database;
    let source = SourceInfo::from_file(&args.input, db.source.format.name())?;
    let outputs = Outputs {
        model: args.output.clone(),
        report: args.report.clone(),
        hydrodyn: args.hydrodyn.clone(),
        json: args.json,
        single_thread: args.single_thread,
    };
    execute(&db, source, config, &outputs).map(|_| ())
}

/// One coupling to identify, resolved against the database (0-based indices).
#[derive(Debug, Clone)]
struct Job {
    i: usize,
    k: usize,
    /// Indices (into `db.omega`) removed, with the reason.
    dropped: Vec<(usize, String)>,
    range: Option<(f64, f64)>,
    order: Option<usize>,
}

/// Outcome of [`execute`], for the demo's summary.
#[derive(Debug)]
pub(crate) struct Executed {
    /// The model document written.
    pub(crate) model: ModelFile,
    /// Identification time (all couplings), seconds.
    pub(crate) seconds: f64,
}

/// Identifies the couplings of `db` as `config` says and writes `outputs`.
pub(crate) fn execute(
    db: &HydroDatabase,
    source: SourceInfo,
    mut config: FitConfig,
    outputs: &Outputs,
) -> anyhow::Result<Executed> {
    let n = db.n_dofs();
    let file = source.file.clone();
    let noise = super::noise::noise(db);
    let selected =
        select_couplings(db, &noise, config.couplings.as_deref().unwrap_or("all"), &file)?;
    let estimate = match config.ainf {
        Some(AinfArg::Estimate) => true,
        Some(AinfArg::Given) if db.a_inf.is_none() => {
            bail!(
                "{file} has no infinite-frequency added mass (A∞); use --ainf estimate to estimate it with K(s)"
            )
        }
        Some(AinfArg::Given) => false,
        None => db.a_inf.is_none(),
    };
    let mut jobs = resolve_jobs(db, &config, &selected)?;
    let mut notes = Vec::new();
    let spec = config.couplings.as_deref().unwrap_or("all").trim();
    if spec == "all" || spec == "diag" {
        let left_out: Vec<String> = (0..n)
            .flat_map(|i| (0..n).map(move |k| (i, k)))
            .filter(|&(i, k)| (spec == "all" || i == k) && noise[i * n + k])
            .map(|(i, k)| format!("{}-{}", i + 1, k + 1))
            .collect();
        if !left_out.is_empty() {
            let what = if left_out.len() == 1 {
                "1 coupling was".to_string()
            } else {
                format!("{} couplings were", left_out.len())
            };
            notes.push(format!(
                "{what} left out as solver noise, below {:e} of their diagonals or {:e} of the largest coefficient (name them in --couplings to fit them): {}",
                super::noise::NEGLIGIBLE_PAIR,
                super::noise::NEGLIGIBLE_GLOBAL,
                left_out.join(", ")
            ));
        }
    }
    if estimate && config.ainf.is_none() {
        notes.push(format!(
            "{file} has no A∞: it is estimated jointly with K(s) for every coupling"
        ));
    }
    if config.auto_clean == Some(true) {
        let removed = auto_clean(db, &mut jobs);
        // Record the wild points as explicit drops, so the recorded configuration reproduces
        // the fit without rerunning the detector.
        for (i, k, w) in removed {
            config.drop.push(format!("{}-{}@{}", i + 1, k + 1, w));
        }
        config.auto_clean = Some(false);
    }

    let data = MatrixData::new(
        n,
        db.omega.clone(),
        db.added_mass.values.clone(),
        db.damping.values.clone(),
        if estimate { None } else { db.a_inf.as_ref().map(|m| m.values.clone()) },
    )?;
    let options = matrix_options(&config, &jobs, n, estimate, outputs.single_thread)?;
    let started = Instant::now();
    let progress = progress_bar(jobs.len());
    let matrix = match &progress {
        Some(bar) => fdi_radiation::identify_matrix_with_progress(&data, &options, &|done, _| {
            bar.set_position(done as u64);
        }),
        None => fdi_radiation::identify_matrix(&data, &options),
    };
    if let Some(p) = progress {
        p.finish_and_clear();
    }
    let matrix = matrix?;
    let seconds = started.elapsed().as_secs_f64();
    if !matrix.failures.is_empty() {
        let list: Vec<String> = matrix
            .failures
            .iter()
            .map(|f| format!("{}-{}: {}", f.i + 1, f.k + 1, f.error))
            .collect();
        bail!("identification failed for {} coupling(s): {}", list.len(), list.join("; "));
    }
    for &(i, k) in &matrix.zero_couplings {
        if selected.contains(&(i, k)) {
            notes.push(format!(
                "coupling {}-{} is zero at every frequency and was skipped",
                i + 1,
                k + 1
            ));
        }
    }

    let not_passive: Vec<String> = matrix
        .couplings
        .iter()
        .filter(|c| c.i == c.k && c.model.passivity.as_ref().is_some_and(|p| !p.passive))
        .map(|c| format!("{}-{}", c.i + 1, c.k + 1))
        .collect();
    if !not_passive.is_empty()
        && config.passivity.unwrap_or(PassivityArg::Check) == PassivityArg::Check
    {
        notes.push(format!(
            "{} of the diagonal models are not passive (Re K(jω) < 0 at some ω): {}; --passivity enforce makes them passive, --passivity select takes the lowest order that is",
            not_passive.len(),
            not_passive.join(", ")
        ));
    }

    let options_json = serde_json::to_value(&config)?;
    let model = model_file(db, source, options_json, &matrix, &jobs)?;
    if let Some(path) = &outputs.model {
        super::wrote(path, fdi_io::model::write_model(path, &model))?;
    }
    if let Some(path) = &outputs.hydrodyn {
        let ss = model.state_space.as_ref().ok_or_else(|| anyhow!("no state space to write"))?;
        let blocks = fdi_io::hydrodyn::StateSpaceBlocks::from_state_space(ss, n)
            .with_context(|| format!("writing {}", path.display()))?;
        let title = format!("fdi {} radiation state space of {}", env!("CARGO_PKG_VERSION"), file);
        super::wrote(path, fdi_io::hydrodyn::write_ss(path, &title, &blocks))?;
    }
    if let Some(path) = &outputs.report {
        let html =
            render_html(&report_data(db, &model, &matrix, &data, &jobs, &config, notes.clone())?);
        super::wrote(path, fdi_io::write_atomic(path, html.as_bytes()))?;
    }
    if outputs.json {
        output::stdout(&(fdi_io::model::to_json_string(&model)? + "\n"))?;
    } else {
        output::stdout(&table(&model, &jobs, db, seconds, &notes))?;
    }
    Ok(Executed { model, seconds })
}

/// A progress bar on stderr, one tick per identified coupling, only when stderr is a terminal
/// (a large multi-body file takes seconds; a single vessel a few milliseconds).
fn progress_bar(n_couplings: usize) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let p = indicatif::ProgressBar::new(n_couplings as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "identifying {bar:30} {pos}/{len} couplings {elapsed}",
    ) {
        p.set_style(style);
    }
    // Redrawn at most ten times a second, so that drawing costs nothing next to the work.
    p.set_draw_target(indicatif::ProgressDrawTarget::stderr_with_hz(10));
    Some(p)
}

/// Parses `all`, `diag` or `3-3,5-3` into 0-based couplings, checking each has data; `all` and
/// `diag` leave out the couplings flagged in `noise` (see [`super::noise::noise`]).
fn select_couplings(
    db: &HydroDatabase,
    noise: &[bool],
    spec: &str,
    file: &str,
) -> anyhow::Result<Vec<(usize, usize)>> {
    let n = db.n_dofs();
    let has = |i: usize, k: usize| {
        db.coupling_has_data(i, k)
            && (db
                .added_mass
                .coupling(i, k)
                .iter()
                .chain(db.damping.coupling(i, k))
                .any(|&v| v != 0.0))
    };
    let kept = |i: usize, k: usize| has(i, k) && !noise[i * n + k];
    match spec.trim() {
        "all" => Ok((0..n)
            .flat_map(|i| (0..n).map(move |k| (i, k)))
            .filter(|&(i, k)| kept(i, k))
            .collect()),
        "diag" => Ok((0..n).map(|i| (i, i)).filter(|&(i, k)| kept(i, k)).collect()),
        list => {
            let mut out = Vec::new();
            for item in list.split(',') {
                let (i, k) = parse_coupling(item.trim(), n)?;
                if !has(i, k) {
                    bail!("coupling {}-{} has no data in {file}", i + 1, k + 1);
                }
                out.push((i, k));
            }
            Ok(out)
        }
    }
}

/// Parses a 1-based `i-k` into 0-based indices.
fn parse_coupling(s: &str, n: usize) -> anyhow::Result<(usize, usize)> {
    let parsed = s.split_once('-').and_then(|(a, b)| {
        Some((a.trim().parse::<usize>().ok()?, b.trim().parse::<usize>().ok()?))
    });
    match parsed {
        Some((i, k)) if (1..=n).contains(&i) && (1..=n).contains(&k) => Ok((i - 1, k - 1)),
        Some((i, k)) => {
            Err(usage(format!("coupling {i}-{k} is out of range: the file has DOFs 1..{n}")))
        }
        None => Err(usage(format!(
            "invalid coupling `{s}`: expected `i-k` with 1-based DOF numbers, e.g. 3-5"
        ))),
    }
}

/// Resolves ranges, orders and explicit drops of the selected couplings.
fn resolve_jobs(
    db: &HydroDatabase,
    config: &FitConfig,
    selected: &[(usize, usize)],
) -> anyhow::Result<Vec<Job>> {
    let n = db.n_dofs();
    let mut jobs: Vec<Job> = selected
        .iter()
        .map(|&(i, k)| Job { i, k, dropped: Vec::new(), range: None, order: None })
        .collect();
    let find = |jobs: &mut Vec<Job>, i: usize, k: usize, what: &str| -> anyhow::Result<usize> {
        jobs.iter().position(|j| j.i == i && j.k == k).ok_or_else(|| {
            usage(format!(
                "{what} names coupling {}-{}, which is not among the couplings fitted",
                i + 1,
                k + 1
            ))
        })
    };
    for (c, &order) in &config.orders {
        let (i, k) = parse_coupling(c, n)?;
        if order == usize::MAX || order < 1 {
            return Err(usage(format!(
                "invalid order `{c}={order}`: expected `i-k=N` with N >= 2"
            )));
        }
        let idx = find(&mut jobs, i, k, &format!("--order {c}={order}"))?;
        jobs[idx].order = Some(order);
    }
    let global = (config.wmin, config.wmax);
    for j in &mut jobs {
        let per = config.coupling.get(&format!("{}-{}", j.i + 1, j.k + 1));
        let lo = per.and_then(|p| p.wmin).or(global.0);
        let hi = per.and_then(|p| p.wmax).or(global.1);
        if lo.is_some() || hi.is_some() {
            let (lo, hi) = (lo.unwrap_or(0.0), hi.unwrap_or(f64::INFINITY));
            if lo >= hi {
                return Err(usage(format!(
                    "empty frequency range {lo} .. {hi} rad/s for coupling {}-{}",
                    j.i + 1,
                    j.k + 1
                )));
            }
            j.range = Some((lo, hi));
        }
    }
    for (c, cc) in &config.coupling {
        let (i, k) = parse_coupling(c, n)?;
        let idx = find(&mut jobs, i, k, &format!("[coupling.\"{c}\"]"))?;
        if let Some(o) = cc.order {
            jobs[idx].order = Some(o);
        }
        for &w in &cc.drop {
            let f = nearest(&db.omega, w, &format!("coupling {c} drop {w}"))?;
            jobs[idx].dropped.push((f, "dropped by the configuration".into()));
        }
    }
    for d in &config.drop {
        let (c, w) = d.split_once('@').ok_or_else(|| {
            usage(format!("invalid --drop `{d}`: expected `i-k@omega` or `*@omega`"))
        })?;
        let w: f64 = w
            .trim()
            .parse()
            .map_err(|_| usage(format!("invalid --drop `{d}`: `{w}` is not a frequency")))?;
        let f = nearest(&db.omega, w, &format!("--drop {d}"))?;
        let targets: Vec<usize> = if c.trim() == "*" {
            (0..jobs.len()).collect()
        } else {
            let (i, k) = parse_coupling(c.trim(), n)?;
            vec![find(&mut jobs, i, k, &format!("--drop {d}"))?]
        };
        for t in targets {
            if !jobs[t].dropped.iter().any(|(x, _)| *x == f) {
                jobs[t].dropped.push((f, "dropped by the user".into()));
            }
        }
    }
    Ok(jobs)
}

/// Index of the frequency within 0.5 % of `w`.
fn nearest(omega: &[f64], w: f64, what: &str) -> anyhow::Result<usize> {
    let (idx, dist) = omega
        .iter()
        .enumerate()
        .map(|(f, &x)| (f, (x - w).abs()))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or_else(|| anyhow!("{what}: no frequencies"))?;
    if dist > 5e-3 * w.abs() {
        bail!("{what}: no frequency within 0.5 % of {w} rad/s (nearest {} rad/s)", omega[idx]);
    }
    Ok(idx)
}

/// Runs the wild-point detector on every job (within its range, after explicit drops) and adds
/// what it finds to the job's drops. Returns the removed (i, k, ω).
fn auto_clean(db: &HydroDatabase, jobs: &mut [Job]) -> Vec<(usize, usize, f64)> {
    let mut removed = Vec::new();
    for j in jobs.iter_mut() {
        let idx: Vec<usize> = (0..db.n_freqs())
            .filter(|&f| j.range.is_none_or(|(lo, hi)| db.omega[f] >= lo && db.omega[f] <= hi))
            .filter(|f| !j.dropped.iter().any(|(d, _)| d == f))
            .collect();
        let pick = |v: &[f64]| idx.iter().map(|&f| v[f]).collect::<Vec<f64>>();
        let Ok(data) = fdi_radiation::RadiationData::new(
            pick(&db.omega),
            pick(db.added_mass.coupling(j.i, j.k)),
            pick(db.damping.coupling(j.i, j.k)),
        ) else {
            continue;
        };
        for p in detect_wild_points(&data, &CleanOptions::new(j.i == j.k)) {
            let f = idx[p.index];
            j.dropped.push((f, format!("auto-clean: {}", p.reason)));
            removed.push((j.i, j.k, db.omega[f]));
        }
        j.dropped.sort_by_key(|d| d.0);
    }
    removed
}

fn matrix_options(
    config: &FitConfig,
    jobs: &[Job],
    n: usize,
    estimate: bool,
    single_thread: bool,
) -> anyhow::Result<MatrixOptions> {
    let mut base = RadiationOptions::default();
    base.method = config.method.unwrap_or(MethodArg::Sk).to_method();
    if let Some(m) = config.max_order {
        if m < 2 {
            return Err(usage(format!(
                "--max-order {m}: the smallest radiation model has order 2"
            )));
        }
        base.max_order = m;
    }
    if let Some(r2) = config.r2 {
        if !(r2 > 0.0 && r2 <= 1.0) {
            return Err(usage(format!("--r2 {r2}: expected a threshold in (0, 1]")));
        }
        base.r2_threshold = r2;
    }
    base.order_rule = match config.order_rule.unwrap_or(OrderRuleArg::Both) {
        OrderRuleArg::Both => OrderRule::Both,
        OrderRuleArg::Either => OrderRule::Either,
    };
    let mut diagonal = base.clone();
    diagonal.passivity = match config.passivity.unwrap_or(PassivityArg::Check) {
        PassivityArg::Check => PassivityMode::Check,
        PassivityArg::Select => PassivityMode::Select,
        PassivityArg::Enforce => PassivityMode::Enforce,
    };
    let mut off_diagonal = base;
    off_diagonal.passivity = PassivityMode::Ignore;
    let mut overrides = Vec::new();
    for i in 0..n {
        for k in 0..n {
            let mut o = CouplingOverride::new(i, k);
            match jobs.iter().find(|j| j.i == i && j.k == k) {
                None => o.skip = true,
                Some(j) => {
                    o.fixed_order = j.order;
                    o.drop_indices = j.dropped.iter().map(|d| d.0).collect();
                    o.omega_range = j.range;
                }
            }
            overrides.push(o);
        }
    }
    let mut options = MatrixOptions::default();
    options.diagonal = diagonal;
    options.off_diagonal = off_diagonal;
    options.estimate_a_inf = estimate;
    options.overrides = overrides;
    options.parallel = !single_thread;
    Ok(options)
}

fn model_file(
    db: &HydroDatabase,
    source: SourceInfo,
    options: serde_json::Value,
    matrix: &MatrixModel,
    jobs: &[Job],
) -> anyhow::Result<ModelFile> {
    let mut file =
        ModelFile::new(env!("CARGO_PKG_VERSION"), source, options, db.dof_labels.clone());
    for c in &matrix.couplings {
        let m = &c.model;
        let job = jobs.iter().find(|j| j.i == c.i && j.k == c.k);
        file.couplings.push(CouplingModel {
            i: c.i + 1,
            k: c.k + 1,
            order: m.order,
            method: m.fit_report.method.name().to_string(),
            ainf: m.a_inf,
            ainf_estimated: m.a_inf_estimated,
            num: m.kernel.num.padded(m.order).iter().rev().copied().collect(),
            den: m.kernel.den.to_descending(),
            poles: m.poles.iter().map(|p| [p.re, p.im]).collect(),
            r2_a: m.r2_a,
            r2_b: m.r2_b,
            stable: m.stable,
            passive: m.passivity.as_ref().map(|p| p.passive),
            dropped: job
                .map(|j| j.dropped.iter().map(|d| db.omega[d.0]).collect())
                .unwrap_or_default(),
            order_scan: m
                .order_scan
                .iter()
                .map(|e| OrderScanEntry {
                    order: e.order,
                    r2_a: e.r2_a,
                    r2_b: e.r2_b,
                    stable: e.stable,
                    passive: e.passive,
                })
                .collect(),
            negative_bands: m
                .passivity
                .as_ref()
                .map(|p| {
                    p.negative_bands.iter().map(|b| (b.0, b.1.is_finite().then_some(b.1))).collect()
                })
                .unwrap_or_default(),
            rms_rel_error: Some(m.fit_report.rms_rel_error),
            n_points: Some(m.n_freqs),
        });
    }
    let ss = matrix.to_state_space();
    let sys = &ss.system;
    let rows = |v: &[f64], r: usize, c: usize| {
        (0..r).map(|i| v[i * c..(i + 1) * c].to_vec()).collect::<Vec<_>>()
    };
    file.state_space = Some(StateSpaceFile {
        a: rows(&sys.a, sys.n_states, sys.n_states),
        b: rows(&sys.b, sys.n_states, sys.n_inputs),
        c: rows(&sys.c, sys.n_outputs, sys.n_states),
        n_states: sys.n_states,
        states_per_coupling: ss
            .blocks
            .iter()
            .map(|b| CouplingStates {
                i: b.i + 1,
                k: b.k + 1,
                start: b.offset,
                n_states: b.n_states,
            })
            .collect(),
    });
    file.validate().context("the model file failed its own validation")?;
    Ok(file)
}

fn report_data(
    db: &HydroDatabase,
    model: &ModelFile,
    matrix: &MatrixModel,
    data: &MatrixData,
    jobs: &[Job],
    config: &FitConfig,
    notes: Vec<String>,
) -> anyhow::Result<ReportData> {
    let mut couplings = Vec::new();
    for c in &matrix.couplings {
        let m = &c.model;
        let job = jobs.iter().find(|j| j.i == c.i && j.k == c.k);
        let dropped_idx: Vec<usize> =
            job.map(|j| j.dropped.iter().map(|d| d.0).collect()).unwrap_or_default();
        let (lo, hi) = m.omega_range;
        let kept: Vec<usize> = (0..db.n_freqs())
            .filter(|&f| db.omega[f] >= lo && db.omega[f] <= hi && !dropped_idx.contains(&f))
            .collect();
        let a = db.added_mass.coupling(c.i, c.k);
        let b = db.damping.coupling(c.i, c.k);
        let omega: Vec<f64> = kept.iter().map(|&f| db.omega[f]).collect();
        let grid = log_grid(lo / 10.0, hi * 10.0, 400);
        let rec = m.reconstruct(&grid);
        let t = fdi_radiation::time::default_time_grid(m);
        // K(t) from the damping samples the fit used (range and dropped points applied).
        let cd = fdi_radiation::RadiationData::new(
            omega.clone(),
            kept.iter().map(|&f| a[f]).collect(),
            kept.iter().map(|&f| b[f]).collect(),
        )
        .unwrap_or_else(|_| data.coupling(c.i, c.k));
        let imp = fdi_radiation::time::compare_impulse(
            &cd,
            m,
            &t,
            fdi_radiation::time::Tail::Model(&m.kernel),
        );
        couplings.push(CouplingReport {
            i: c.i + 1,
            k: c.k + 1,
            order: m.order,
            method: m.fit_report.method.name().to_string(),
            a_inf: m.a_inf,
            a_inf_estimated: m.a_inf_estimated,
            r2_a: m.r2_a,
            r2_b: m.r2_b,
            stable: m.stable,
            passive: m.passivity.as_ref().map(|p| p.passive),
            negative_bands: m
                .passivity
                .as_ref()
                .map(|p| p.negative_bands.clone())
                .unwrap_or_default(),
            k_data: kept.iter().map(|&f| (b[f], db.omega[f] * (a[f] - m.a_inf))).collect(),
            added_mass: kept.iter().map(|&f| a[f]).collect(),
            damping: kept.iter().map(|&f| b[f]).collect(),
            omega,
            dropped: job
                .map(|j| {
                    j.dropped
                        .iter()
                        .map(|(f, why)| (db.omega[*f], a[*f], b[*f], why.clone()))
                        .collect()
                })
                .unwrap_or_default(),
            a_hat: rec.added_mass.clone(),
            b_hat: rec.damping.clone(),
            k_hat: rec.kernel.iter().map(|k| (k.re, k.im)).collect(),
            model_omega: grid,
            order_scan: m
                .order_scan
                .iter()
                .map(|e| (e.order, e.r2_a, e.r2_b, e.stable, e.passive))
                .collect(),
            time: imp.t.clone(),
            k_t_data: imp.from_data.clone(),
            k_t_model: imp.from_model.clone(),
            k_t_rel_diff: imp.normalized_difference,
            poles: m.poles.iter().map(|p| (p.re, p.im)).collect(),
        });
    }
    let (lo, hi) = (db.omega[0], db.omega[db.n_freqs() - 1]);
    let mimo = matrix.mimo_passivity(&log_grid(lo / 10.0, hi * 10.0, 200)).ok();
    let mut options_summary: Vec<(String, String)> = Vec::new();
    if let serde_json::Value::Object(map) = &model.options {
        for (key, value) in map {
            if key == "drop" || key == "auto_clean" {
                continue;
            }
            options_summary.push((key.clone(), value.to_string()));
        }
    }
    let cleaned =
        jobs.iter().flat_map(|j| &j.dropped).filter(|d| d.1.starts_with("auto-clean")).count();
    options_summary.push((
        "auto_clean".into(),
        if cleaned > 0 {
            format!("{cleaned} wild points removed (recorded as explicit drops)")
        } else {
            "off".into()
        },
    ));
    options_summary.push(("dropped samples".into(), config.drop.len().to_string()));
    Ok(ReportData {
        title: format!("fdi radiation models of {}", model.source.file),
        source: format!(
            "{} ({}), sha256 {}",
            model.source.file, model.source.format, model.source.sha256
        ),
        options_summary,
        r2_threshold: config.r2.unwrap_or(0.99),
        couplings,
        mimo_min_eig: mimo
            .map(|p| p.omega.iter().copied().zip(p.min_eigenvalue.iter().copied()).collect()),
        notes,
    })
}

fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (a, b) = (lo.ln(), hi.ln());
    (0..n).map(|k| (a + (b - a) * k as f64 / (n - 1) as f64).exp()).collect()
}

/// The human-readable summary: one line per coupling.
fn table(
    model: &ModelFile,
    jobs: &[Job],
    db: &HydroDatabase,
    seconds: f64,
    notes: &[String],
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {} format, {} DOFs, {} frequencies {:.4} .. {:.4} rad/s",
        model.source.file,
        model.source.format,
        db.n_dofs(),
        db.n_freqs(),
        db.omega[0],
        db.omega[db.n_freqs() - 1]
    );
    let _ = writeln!(
        s,
        "{:>5} {:>5} {:>8} {:>8} {:>6} {:>7} {:>12} {:>8}",
        "i-k", "order", "R2_A", "R2_B", "stable", "passive", "A_inf", "dropped"
    );
    for c in &model.couplings {
        let total = jobs
            .iter()
            .find(|j| j.i + 1 == c.i && j.k + 1 == c.k)
            .map(|j| j.dropped.len())
            .unwrap_or(0);
        let passive = match c.passive {
            Some(true) => "yes",
            Some(false) => "NO",
            None => "-",
        };
        let _ = writeln!(
            s,
            "{:>5} {:>5} {:>8.4} {:>8.4} {:>6} {:>7} {:>12.4e}{} {:>7}",
            format!("{}-{}", c.i, c.k),
            c.order,
            c.r2_a,
            c.r2_b,
            if c.stable { "yes" } else { "NO" },
            passive,
            c.ainf,
            if c.ainf_estimated { "*" } else { " " },
            total
        );
    }
    if model.couplings.iter().any(|c| c.ainf_estimated) {
        let _ = writeln!(s, "* A_inf estimated from the data");
    }
    let states = model.state_space.as_ref().map(|ss| ss.n_states).unwrap_or(0);
    let _ = writeln!(
        s,
        "{} couplings identified in {:.1} ms; {} states in the assembled model",
        model.couplings.len(),
        seconds * 1e3,
        states
    );
    for n in notes {
        let _ = writeln!(s, "note: {n}");
    }
    s
}
