//! `fdi fit`: from a hydrodynamic file to a validated model file, a report, a HydroDyn file and
//! a WEC-Sim BEMIO file.
//!
//! The steps, each a library call: the merged configuration ([`crate::options`]), the
//! database ([`fdi_io::read`]) as radiation data, the configuration's typed plan
//! ([`FitConfig::to_plan`]), the pipeline ([`fdi_radiation::pipeline::run`]), the model file
//! ([`ModelFile::from_identification`]) and the writers. What is left here is choosing exit
//! classes, the progress bar and rendering. The merged configuration, with the wild points
//! found turned into explicit drops, is recorded in the model file, so
//! `fdi fit INPUT --config model.json` reproduces it.

mod report;

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, anyhow};
use fdi_io::config::FitConfig;
use fdi_io::convention::{Axes, AxesRequest};
use fdi_io::model::{ModelFile, SourceInfo};
use fdi_io::{HydroDatabase, WarningCode};
use fdi_radiation::pipeline::{self, Identification, PlanError};

use super::targets::{Target, Targets};
use crate::args::FitArgs;
use crate::error::{EXIT_FAILED_MODELS, usage};
use crate::options::{self, Outputs, config_error};
use crate::output;
use crate::render::table;

/// Runs `fdi fit`; the exit code is 0, or [`EXIT_FAILED_MODELS`] when some coupling failed.
pub(crate) fn run(args: &FitArgs) -> anyhow::Result<u8> {
    let settings = options::fit(args)?;
    if settings.config.compact == Some(true) {
        // Both formats hold one realisation per coupling; the compact one has shared states.
        for (flag, path, format) in [
            ("--mss", &settings.outputs.mss, "MSS's vesselABC cells"),
            ("--bemio", &settings.outputs.bemio, "BEMIO's state_space blocks"),
        ] {
            if path.is_some() {
                return Err(usage(format!(
                    "{flag} writes one realisation per coupling ({format}); the compact realisation of --compact shares its states between couplings: leave out --compact for {flag}"
                )));
            }
        }
    }
    // The outputs are resolved before any work: an input, a directory or two outputs naming one
    // file fail now, not after the fit.
    let mut inputs = vec![args.input.as_path()];
    inputs.extend(args.config.as_deref());
    let mut targets = FitTargets::resolve(&settings.outputs, &inputs)?;
    if !settings.outputs.single_thread {
        // Start the worker threads now, so that they are up while the file is read rather than
        // inside the identification.
        rayon::spawn(|| ());
    }
    let mut read = super::read_database(&args.input, &settings.config.read_options())?;
    convert_axes(&mut read, settings.config.axes.unwrap_or_default())?;
    check_z_up_outputs(&settings.outputs, &read)?;
    for companion in &read.companions {
        targets.targets.protect(companion)?;
    }
    // The table shows no reader warnings; these two say that the data may not be the run the
    // user thinks (a `.out` of another run beside the `.1`) or that the file's A∞ was not used
    // (HAMS's finite-depth limits), so they are printed before the fit.
    let shown = |code: &WarningCode| {
        matches!(code, WarningCode::BodyWithoutData | WarningCode::HamsDeepLimits)
    };
    for w in read.database.warnings.iter().filter(|w| shown(&w.code)) {
        output::note(&format!("warning: {}: {} ({})", read.name, w.message, w.code));
    }
    let source = SourceInfo::from_read(&read);
    let db = read.database;
    let executed = execute(&db, source, settings.config, &settings.outputs, targets)?;
    Ok(if executed.model.verdict.as_deref() == Some("fail") { EXIT_FAILED_MODELS } else { 0 })
}

/// Converts the data of `read` to the axes `request` names (`--axes`), before anything is
/// fitted. Data whose axes cannot be told (fdi's CSV layout) cannot be converted: a data error
/// naming the file (the data cannot support the request).
fn convert_axes(read: &mut fdi_io::Read, request: AxesRequest) -> anyhow::Result<()> {
    let Some(to) = request.target() else { return Ok(()) };
    fdi_io::convention::convert_axes(&mut read.database, to).map_err(|e| {
        anyhow!(
            "{}: {e} (--axes {}): leave out --axes, or write the data in the axes wanted",
            read.name,
            request.name()
        )
    })?;
    Ok(())
}

/// `--wamit` and `--bemio` write formats whose readers take z-up axes (HydroDyn reads the `.1`
/// with the `.ss` in one frame; WEC-Sim's BEMIO data are z-up): data in z-down axes are
/// refused for them, a usage error, rather than converted back behind the user's back.
fn check_z_up_outputs(outputs: &Outputs, read: &fdi_io::Read) -> anyhow::Result<()> {
    if fdi_io::convention::axes(&read.database) != Some(Axes::ZDown) {
        return Ok(());
    }
    for (flag, path, what) in [
        (
            "--wamit",
            &outputs.wamit,
            "a WAMIT .1, in WAMIT's z-up axes (HydroDyn reads it with the .ss in one frame)",
        ),
        ("--bemio", &outputs.bemio, "a BEMIO .h5, in WEC-Sim's z-up axes"),
    ] {
        if path.is_some() {
            return Err(usage(format!(
                "{flag} writes {what}, but the data of {} are in z-down axes: use --axes z-up, or leave out {flag}",
                read.name
            )));
        }
    }
    Ok(())
}

/// Outcome of [`execute`], for the demo's summary.
#[derive(Debug)]
pub(crate) struct Executed {
    /// The model document written.
    pub(crate) model: ModelFile,
    /// Identification time (all couplings), seconds.
    pub(crate) seconds: f64,
}

/// The output targets of `fdi fit` (and `fdi demo`), resolved before any work.
#[derive(Debug)]
pub(crate) struct FitTargets {
    /// The set they belong to.
    targets: Targets,
    /// `-o`.
    model: Option<Target>,
    /// `--hydrodyn`.
    hydrodyn: Option<Target>,
    /// `--report`.
    report: Option<Target>,
    /// `--mss`.
    mss: Option<Target>,
    /// `--wamit`.
    wamit: Option<Target>,
    /// `--bemio`.
    bemio: Option<Target>,
}

impl FitTargets {
    /// Resolves the targets of `outputs`, none of which may overwrite `inputs`; at most one may
    /// be `-` (stdout), and none with `--json`, which prints the model there.
    pub(crate) fn resolve(outputs: &Outputs, inputs: &[&Path]) -> anyhow::Result<FitTargets> {
        let mut targets = Targets::new(inputs)?;
        let model = add(&mut targets, "-o", outputs.model.as_deref())?;
        let hydrodyn = add(&mut targets, "--hydrodyn", outputs.hydrodyn.as_deref())?;
        let report = add(&mut targets, "--report", outputs.report.as_deref())?;
        let mss = add(&mut targets, "--mss", outputs.mss.as_deref())?;
        let wamit = add(&mut targets, "--wamit", outputs.wamit.as_deref())?;
        let bemio = add(&mut targets, "--bemio", outputs.bemio.as_deref())?;
        if let (true, Some(flag)) = (outputs.json, targets.stdout_flag()) {
            return Err(usage(format!("--json and {flag} - both write to stdout")));
        }
        Ok(FitTargets { targets, model, hydrodyn, report, mss, wamit, bemio })
    }
}

fn add(
    targets: &mut Targets,
    flag: &'static str,
    path: Option<&Path>,
) -> anyhow::Result<Option<Target>> {
    // The extension after the target, so that an input or two outputs naming one file is said
    // first.
    let add =
        |p| targets.add(flag, p).and_then(|t| super::targets::check_extension(flag, p).map(|()| t));
    path.map(add).transpose()
}

/// Identifies the couplings of `db` as `config` says and writes `outputs` to `targets`.
pub(crate) fn execute(
    db: &HydroDatabase,
    source: SourceInfo,
    mut config: FitConfig,
    outputs: &Outputs,
    targets: FitTargets,
) -> anyhow::Result<Executed> {
    let file = source.file.clone();
    let data = db.to_matrix_data()?;
    let mut plan = config.to_plan(db.n_dofs()).map_err(config_error)?;
    plan.parallel = !outputs.single_thread;
    let started = Instant::now();
    let progress = progress_bar(db.n_dofs() * db.n_dofs());
    let identification = match &progress {
        Some(bar) => pipeline::run_with_progress(&data, Some(&db.has_data), &plan, &|done, n| {
            bar.set_length(n as u64);
            bar.set_position(done as u64);
        }),
        None => pipeline::run(&data, Some(&db.has_data), &plan),
    };
    if let Some(p) = progress {
        p.finish_and_clear();
    }
    let identification = identification.map_err(|e| plan_error(e, &file))?;
    let seconds = started.elapsed().as_secs_f64();
    let mut notes: Vec<String> =
        identification.notes.iter().map(|n| table::note(n, &file, &plan)).collect();
    if let Some(p) = &outputs.wamit {
        let a_zero =
            if db.a_zero.is_some() { "" } else { "; A(0) from the model (the input has none)" };
        notes.push(format!(
            "{} is nondimensional with ρ = {} kg/m³ and ULEN = 1 m (HydroDyn: WtrDens = {}, WAMITULEN = 1){a_zero}",
            p.display(), db.rho, db.rho
        ));
    }

    config.record_cleaning(&identification);
    // Every effective option, defaults filled in, and the version that used them: the model
    // file given back as `--config` reproduces this file byte for byte.
    let recorded = FitConfig {
        fdi_version: Some(env!("CARGO_PKG_VERSION").to_string()),
        ..config.effective()
    };
    let options_json = serde_json::to_value(&recorded)?;
    let mut model = ModelFile::from_identification(
        env!("CARGO_PKG_VERSION"),
        source,
        options_json,
        db.dof_labels.clone(),
        &identification,
    );
    // The axes the data were fitted in: the input's, or those `--axes` converted them to.
    let axes = fdi_io::convention::axes(db);
    model.axes = axes.map(|a| a.name().to_string());
    if let (Some(p), Some(AxesRequest::ZUp)) = (&outputs.mss, config.axes) {
        // MSS needs its own axes: the `.mat` is converted back (`MssRadiation::from_model`).
        notes.push(format!(
            "{} is in MSS's z-down axes (MSS needs them); the other outputs are in z-up axes (--axes z-up)",
            p.display()
        ));
    }
    model.notes = notes.clone();
    model.validate().context("the model file failed its own validation")?;
    let to_stdout = targets.targets.writes_stdout();
    write_outputs(db, &data, &model, &identification, &config, &notes, targets)?;
    if outputs.json {
        output::stdout_json(&(fdi_io::model::to_json_string(&model)? + "\n"))?;
    } else {
        let table = table::fit(&model, &identification, db, seconds, &notes, outputs.list_removed);
        // stdout carries an output file (`-o -`): the table goes to stderr.
        if to_stdout { output::stderr(&table)? } else { output::stdout(&table)? }
    }
    Ok(Executed { model, seconds })
}

/// Writes the model file, the HydroDyn, MSS, WAMIT and BEMIO files and the report, as asked: all of
/// them or none.
///
/// Everything that can fail (the `.ss` blocks of a model HydroDyn cannot take, the report,
/// serialisation, the temporary files beside the targets) happens before the commit renames the
/// first file into place.
fn write_outputs(
    db: &HydroDatabase,
    data: &fdi_radiation::MatrixData,
    model: &ModelFile,
    identification: &Identification,
    config: &FitConfig,
    notes: &[String],
    targets: FitTargets,
) -> anyhow::Result<()> {
    let FitTargets { mut targets, model: model_target, hydrodyn, report, mss, wamit, bemio } =
        targets;
    if let Some(t) = &model_target {
        if fdi_io::model::is_msgpack_path(t.path()) {
            let bytes = fdi_io::model::to_bytes_for(t.path(), model)
                .with_context(|| format!("writing {}", t.path().display()))?;
            targets.stage(t, bytes)?;
        } else {
            let json = fdi_io::model::to_json_string(model)
                .with_context(|| format!("writing {}", t.path().display()))?;
            targets.stage_json(t, json)?;
        }
    }
    if let Some(t) = &hydrodyn {
        let path = t.path();
        let ss = model.state_space.as_ref().ok_or_else(|| anyhow!("no state space to write"))?;
        let blocks = fdi_io::hydrodyn::StateSpaceBlocks::from_state_space(ss, db.n_dofs())
            .with_context(|| format!("writing {}", path.display()))?;
        // The axes early on line 1, ahead of the step hint: a reader that keeps only the first
        // 200 characters still has them.
        let axes = match &model.axes {
            Some(a) => format!("{a} axes"),
            None => "the input's axes (not recorded)".to_string(),
        };
        let mut title = format!(
            "fdi {} radiation state space of {} in {axes}",
            env!("CARGO_PKG_VERSION"),
            model.source.file
        );
        // Line 1 is the one line HydroDyn reads whole and ignores: the step hint goes there.
        if let Some(limits) = &ss.step_limits {
            title.push_str("; ");
            title.push_str(&fdi_io::hydrodyn::step_hint(limits));
        }
        let text = fdi_io::hydrodyn::to_ss_string(&title, &blocks)
            .with_context(|| format!("writing {}", path.display()))?;
        targets.stage(t, text.into_bytes())?;
    }
    if let Some(t) = &mss {
        let bytes = fdi_io::mat::MssRadiation::from_model(db, model)
            .and_then(|m| fdi_io::mat::to_mat_bytes(&std::env::temp_dir(), "vesselABC", &m))
            .with_context(|| format!("writing {}", t.path().display()))?;
        targets.stage(t, bytes)?;
    }
    if let Some(t) = &wamit {
        let file = fdi_io::wamit1::to_wamit_1(db, model)
            .with_context(|| format!("writing {}", t.path().display()))?;
        targets.stage(t, file.text.into_bytes())?;
    }
    if let Some(t) = &bemio {
        let bytes = fdi_io::bemio::Bemio::from_fit(db, identification)
            .and_then(|b| b.to_bytes())
            .with_context(|| format!("writing {}", t.path().display()))?;
        targets.stage(t, bytes)?;
    }
    if let Some(t) = &report {
        let diagnostics = pipeline::diagnostics(data, identification);
        let n_rigid = fdi_io::convention::n_rigid_dofs(db);
        let view =
            report::view(model, identification, &diagnostics, config, notes.to_vec(), n_rigid);
        let html = crate::render::html::render_html(&view);
        targets.stage(t, html.into_bytes())?;
    }
    targets.commit()
}

/// A plan error with its exit class: what the user asked that the data cannot give is a usage
/// error, everything else a data error naming the file.
fn plan_error(e: PlanError, file: &str) -> anyhow::Error {
    match e {
        PlanError::NoData { i, k } => {
            anyhow!("coupling {}-{} has no data in {file}", i + 1, k + 1)
        }
        PlanError::NoAInf => anyhow!(
            "{file} has no infinite-frequency added mass (A∞); use --ainf estimate to estimate it with K(s)"
        ),
        PlanError::NotFitted { .. }
        | PlanError::EmptyRange { .. }
        | PlanError::NoSampleNear { .. } => usage(e.to_string()),
        _ => anyhow!("{file}: {e}"),
    }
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
