//! `fdi inspect`: what a hydrodynamic file holds, and what in it looks wrong.
//!
//! Reports the format and provenance, bodies and DOFs, the frequency grid, whether A∞ and A(0)
//! are present, the environment (ρ, g, depth, forward speed), which couplings carry data, and
//! the checks of [`fdi_radiation::survey`]: solver noise, symmetry of A, B and A∞, negative
//! diagonal damping, suspected wild points. This module reads the file, runs the survey and
//! copies its results into the view [`Inspection`], which [`crate::render::inspect`] writes as
//! text, or `--json` prints as one JSON object.

use std::path::Path;

use fdi_io::{Format, HydroDatabase, WarningCode};
use fdi_radiation::survey::{self, SYMMETRY_TOLERANCE, Survey};

use crate::args::{InspectArgs, ReadArgs};
use crate::output;
use crate::render::inspect::{
    Asymmetry, Inspection, NegativeDamping, SourceOut, Symmetry, WarningOut, WildPoint,
};

/// Runs `fdi inspect`.
pub(crate) fn run(args: &InspectArgs) -> anyhow::Result<()> {
    let fdi_io::Read { database: db, reader, name, .. } =
        super::read_database(&args.input, &crate::options::read_options(&args.read)?)?;
    // A file with only the limits ω = 0 and ω = ∞ has no samples a MatrixData could hold.
    let survey = if db.omega.is_empty() {
        Survey::without_frequencies(db.n_dofs(), &db.has_data)
    } else {
        survey::survey(&db.to_matrix_data()?, &db.has_data)
    };
    let report = view(&db, &survey, Path::new(&name), reader, &args.read);
    if args.json {
        output::stdout_json(&(serde_json::to_string_pretty(&report)? + "\n"))
    } else {
        output::stdout(&report.text())
    }
}

/// Where ρ came from, in words: the reader's [`fdi_io::Source::rho_source`], else the option
/// for WAMIT (whose files are nondimensional), else the file.
pub(crate) fn rho_source(db: &HydroDatabase, reader: Format, args: &ReadArgs) -> String {
    if let Some(s) = &db.source.rho_source {
        return s.to_string();
    }
    if db.warnings.iter().any(|w| w.code == WarningCode::MissingRho) {
        return "not in the file; the code's default".to_string();
    }
    match reader {
        Format::Wamit if args.rho.is_some() => "option --rho".to_string(),
        Format::Wamit => "default option; set with --rho".to_string(),
        _ => "from the file".to_string(),
    }
}

/// A 1-based coupling name `i-k` of zero-based DOFs.
fn coupling_name(i: usize, k: usize) -> String {
    format!("{}-{}", i + 1, k + 1)
}

/// The view of `db` and its survey, for the text and the JSON.
fn view(
    db: &HydroDatabase,
    survey: &Survey,
    path: &Path,
    reader: Format,
    args: &ReadArgs,
) -> Inspection {
    let n = db.n_dofs();
    let names = |flags: &[bool]| -> Vec<String> {
        (0..n * n).filter(|&ik| flags[ik]).map(|ik| coupling_name(ik / n, ik % n)).collect()
    };
    let asymmetry = |a: &Option<survey::Asymmetry>| {
        a.as_ref().map(|a| Asymmetry {
            relative: a.relative,
            pair: coupling_name(a.i, a.k),
            omega: a.omega,
            pair_relative: a.pair_relative,
            symmetric: a.symmetric,
        })
    };
    let symmetry = Symmetry {
        tolerance: SYMMETRY_TOLERANCE,
        a: asymmetry(&survey.a),
        b: asymmetry(&survey.b),
        a_inf: asymmetry(&survey.a_inf),
        one_sided: survey.one_sided.iter().map(|&(i, k)| coupling_name(i, k)).collect(),
    };
    let negative_damping = survey
        .negative_damping
        .iter()
        .map(|d| NegativeDamping {
            dof: d.dof + 1,
            label: db.dof_labels.get(d.dof).cloned().unwrap_or_default(),
            omega: d.omega.clone(),
            min: d.min,
            min_relative: d.min_relative,
        })
        .collect();
    let wild_points = survey
        .wild_points
        .iter()
        .flat_map(|g| {
            g.points.iter().map(|p| WildPoint {
                coupling: coupling_name(g.i, g.k),
                quantity: g.quantity.symbol(),
                omega: p.omega,
                value: p.value,
                expected: p.expected,
                deviation_relative: p.deviation_relative,
            })
        })
        .collect();
    let two_pi = 2.0 * std::f64::consts::PI;
    Inspection {
        path: path.display().to_string(),
        reader: reader.name(),
        source: SourceOut {
            path: db.source.path.clone(),
            format: db.source.format.name(),
            metadata: db
                .source
                .metadata_with_rho_source()
                .into_iter()
                .map(|(k, v)| (k.to_string(), serde_json::Value::String(v.to_string())))
                .collect(),
        },
        bodies: db.bodies.clone(),
        n_dofs: n,
        dof_labels: db.dof_labels.clone(),
        n_freqs: db.n_freqs(),
        omega_min: db.omega.first().copied(),
        omega_max: db.omega.last().copied(),
        period_min: db.omega.last().map(|w| two_pi / w),
        period_max: db.omega.first().map(|w| two_pi / w),
        a_inf: db.a_inf.is_some(),
        a_zero: db.a_zero.is_some(),
        rho: db.rho,
        rho_source: rho_source(db, reader, args),
        g: db.g,
        depth: db.depth,
        forward_speed: db.forward_speed,
        couplings: names(&db.has_data),
        negligible: names(&survey.noise),
        symmetry,
        negative_damping,
        wild_points,
        warnings: db
            .warnings
            .iter()
            .map(|w| WarningOut {
                line: w.line,
                code: w.code.to_string(),
                message: w.message.clone(),
            })
            .collect(),
    }
}
