//! `fdi convert`: any hydrodynamic file fdi reads, written as the tool-neutral JSON
//! (`docs/hydro-db-json.md`), to a file (atomically) or to stdout (`-o -`).
//!
//! The reader's warnings and a one-line summary go to stderr, so stdout carries only the JSON.

use fdi_io::{Format, HydroDatabase};

use super::inspect::rho_source;
use super::targets::Targets;
use crate::args::ConvertArgs;
use crate::output;
use crate::render::fmt::{Style::Text, sig};

/// Runs `fdi convert`.
pub(crate) fn run(args: &ConvertArgs) -> anyhow::Result<()> {
    let read_options = crate::options::read_options(&args.read)?;
    // The target is resolved before the input is read: `-o INPUT` fails at once.
    let mut targets = Targets::new(&[&args.input])?;
    let target = targets.add("-o", &args.output)?;
    let fdi_io::Read { database: mut db, reader, name: file, companions, .. } =
        super::read_database(&args.input, &read_options)?;
    let axes = args.axes.unwrap_or_default();
    if let Some(to) = axes.target() {
        fdi_io::convention::convert_axes(&mut db, to).map_err(|e| {
            anyhow::anyhow!(
                "{file}: {e} (--axes {}): leave out --axes, or write the data in the axes wanted",
                axes.name()
            )
        })?;
    }
    for companion in &companions {
        targets.protect(companion)?;
    }
    let json = fdi_io::neutral::to_json(&db)?;
    let to_stdout = targets.writes_stdout();
    for w in &db.warnings {
        let at = w.line.map(|l| format!(":{l}")).unwrap_or_default();
        output::note(&format!("note: {file}{at}: {} ({})", w.message, w.code));
    }
    targets.stage_json(&target, json)?;
    targets.commit()?;
    let target = if to_stdout { "stdout".to_string() } else { args.output.display().to_string() };
    output::note(&format!("wrote {target}: {}", summary(&db, reader, args)));
    Ok(())
}

/// `6 DOFs, 58 frequencies 0.0383..5.98 rad/s, A∞ present, rho 1025 kg/m³ (default, --rho)`.
fn summary(db: &HydroDatabase, reader: Format, args: &ConvertArgs) -> String {
    let freqs = match (db.omega.first(), db.omega.last()) {
        (Some(lo), Some(hi)) => {
            format!(
                "{} frequencies {}..{} rad/s",
                db.n_freqs(),
                sig(*lo, 3, Text),
                sig(*hi, 3, Text)
            )
        }
        _ => "no finite frequencies".to_string(),
    };
    let limits = match (db.a_inf.is_some(), db.a_zero.is_some()) {
        (true, true) => "A∞ and A(0) present",
        (true, false) => "A∞ present",
        (false, true) => "no A∞, A(0) present",
        (false, false) => "no A∞",
    };
    let conversions = fdi_io::convention::conversions(db);
    let axes = match (conversions.is_empty(), fdi_io::convention::axes(db)) {
        (false, Some(a)) => {
            format!(", in {} axes (converted: {})", a.name(), conversions.join(", "))
        }
        _ => String::new(),
    };
    format!(
        "{} DOFs, {freqs}, {limits}, rho {} kg/m³ ({}){axes}",
        db.n_dofs(),
        db.rho,
        rho_source(db, reader, &args.read)
    )
}
