//! Snapshots of the identification of the demo couplings 3-3, 3-5, 5-3 and 5-5 (the paper's
//! heave-pitch set) from the project's own Capytaine demo data, with A∞ given and estimated.

use std::fmt::Write as _;
use std::path::Path;

use fdi_radiation::{PassivityMode, RadiationData, RadiationModel, RadiationOptions};

fn demo() -> fdi_io::HydroDatabase {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates/fdi-cli/demo/demo.nc");
    fdi_io::capytaine::read(&path).expect("the demo data read")
}

/// Four significant figures, the way the snapshot shows numbers.
fn sig(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    format!("{x:.3e}")
}

fn summary(i: usize, k: usize, m: &RadiationModel) -> String {
    let mut s = String::new();
    let mut poles: Vec<_> = m.poles.iter().filter(|p| p.im >= 0.0).collect();
    poles.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
    let _ = writeln!(
        s,
        "{}-{}: order {} R2_A {:.4} R2_B {:.4} stable {} passive {:?} A_inf {} ({})",
        i + 1,
        k + 1,
        m.order,
        m.r2_a,
        m.r2_b,
        m.stable,
        m.passivity.as_ref().map(|p| p.passive),
        sig(m.a_inf),
        if m.a_inf_estimated { "estimated" } else { "given" }
    );
    for p in poles {
        let _ = writeln!(s, "    pole {} {:+}j", sig(p.re), sig(p.im));
    }
    let scan: Vec<String> =
        m.order_scan.iter().map(|e| format!("{}:{:.4}/{:.4}", e.order, e.r2_a, e.r2_b)).collect();
    let _ = writeln!(s, "    scan {}", scan.join(" "));
    s
}

fn identify_demo(estimate: bool) -> String {
    let db = demo();
    let mut out = String::new();
    for (i, k) in [(2, 2), (2, 4), (4, 2), (4, 4)] {
        let data = RadiationData::new(
            db.omega.clone(),
            db.added_mass.coupling(i, k).to_vec(),
            db.damping.coupling(i, k).to_vec(),
        )
        .expect("valid coupling data");
        let mut options = RadiationOptions::default();
        options.passivity = if i == k { PassivityMode::Check } else { PassivityMode::Ignore };
        let model = if estimate {
            fdi_radiation::identify_estimating_a_inf(&data, &options)
        } else {
            fdi_radiation::identify(
                &data,
                db.a_inf.as_ref().expect("demo has A_inf").get(i, k),
                &options,
            )
        }
        .expect("identification succeeds");
        assert!(model.stable, "{}-{} must be stable", i + 1, k + 1);
        if estimate {
            // Capytaine computed A∞ itself (ω = ∞ in the file); the estimate from 0.1..2.7 rad/s
            // must land near it.
            let truth = db.a_inf.as_ref().expect("demo has A_inf").get(i, k);
            let rel = (model.a_inf - truth).abs() / truth.abs();
            assert!(
                rel < 0.05,
                "{}-{}: A_inf estimated {} vs {truth} ({rel:.3})",
                i + 1,
                k + 1,
                model.a_inf
            );
        }
        assert!(model.r2_a >= 0.99 && model.r2_b >= 0.99, "{}", summary(i, k, &model));
        out.push_str(&summary(i, k, &model));
    }
    out
}

#[test]
fn demo_heave_pitch_couplings_with_given_a_inf() {
    insta::assert_snapshot!("demo_given_a_inf", identify_demo(false));
}

#[test]
fn demo_heave_pitch_couplings_with_estimated_a_inf() {
    let text = identify_demo(true);
    insta::assert_snapshot!("demo_estimated_a_inf", text);
}
