//! Development check on the MSS FPSO (WAMIT) data against the original toolbox under GNU Octave
//! (`shared/data/baseline/mss-octave-fpso.json`): with the toolbox's order rule, every coupling's
//! `min(R²_A, R²_B)` must be at least the original's at the same order, wherever the original
//! model is stable (ours always are, so an unstable original is not a fair target).
//! Returns early when the data are not there.

use std::path::Path;

use fdi_radiation::{
    OrderRule, RadiationData, RadiationModel, RadiationOptions, identify, identify_estimating_a_inf,
};
use serde_json::Value;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");

fn load(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// The original's `(R²_A, R²_B, stable)` at `order`, from its sweep (orders 2–20) or its model.
fn original_at(c: &Value, order: usize) -> Option<(f64, f64, bool)> {
    let pick = |m: &Value| {
        (m["R2A"].as_f64().unwrap(), m["R2B"].as_f64().unwrap(), m["stable"].as_bool().unwrap())
    };
    if let Some(s) =
        c["sweep"].as_array().unwrap().iter().find(|s| s["order"].as_u64() == Some(order as u64))
    {
        return Some(pick(s));
    }
    (c["model_and"]["order"].as_u64() == Some(order as u64)).then(|| pick(&c["model_and"]))
}

fn run(data: &RadiationData, a_inf: Option<f64>, o: &RadiationOptions) -> RadiationModel {
    match a_inf {
        Some(a) => identify(data, a, o).unwrap(),
        None => identify_estimating_a_inf(data, o).unwrap(),
    }
}

#[test]
// The development check prints its comparison table (visible with --nocapture).
#[allow(clippy::print_stdout)]
fn fpso_matches_or_beats_the_original_toolbox() {
    let dir = Path::new(DATA);
    let (fpso, base) =
        (dir.join("mss-fpso-demo/fpso.json"), dir.join("baseline/mss-octave-fpso.json"));
    if !fpso.exists() || !base.exists() {
        return;
    }
    let d = load(&fpso);
    let b = load(&base);
    // The MSS demos drop ω = 0 (the first entry) before fitting.
    let freqs = f64s(&d["freqs"]);
    assert!(freqs[0].abs() < 1e-12, "the first MSS frequency is w = 0");
    let omega = freqs[1..].to_vec();
    let mut either = RadiationOptions::default();
    either.order_rule = OrderRule::Either;
    println!(
        "{:<5} {:<3} | {:>3} {:>8} {:>8} {:>3} | {:>3} {:>8} {:>8} {:>8} | {:>3} {:>8} {:>8} {:>8} | {:>12} {:>12}",
        "i-j",
        "",
        "n&",
        "R2A",
        "R2B",
        "st",
        "n",
        "R2A",
        "R2B",
        "orig@n",
        "n&",
        "R2A",
        "R2B",
        "orig",
        "A_inf",
        "A_inf ref"
    );
    let mut failures = Vec::new();
    let (mut worst_auto, mut worst_fixed) = (f64::INFINITY, f64::INFINITY);
    for c in b["couplings"].as_array().unwrap() {
        let (i, j) = (c["i"].as_u64().unwrap() as usize - 1, c["j"].as_u64().unwrap() as usize - 1);
        let method = c["method"].as_str().unwrap();
        let a = f64s(&d["A"][i][j])[1..].to_vec();
        let bb = f64s(&d["B"][i][j])[1..].to_vec();
        let data = RadiationData::new(omega.clone(), a, bb).unwrap();
        let a_ref = d["Ainf"][i][j].as_f64().unwrap();
        let a_inf = (method == "WA").then_some(a_ref);
        let order_and = c["order_and"].as_u64().unwrap() as usize;
        let (oa, ob, ostable) = original_at(c, order_and).unwrap();
        // The original's model at its order may have poles the samples cannot support (the
        // admissibility rule of fdi_radiation::admissible); fdi does not match those.
        let band = fdi_radiation::admissible::Band::new(&omega);
        let poles: Vec<fdi_radiation::Complex64> = f64s(&c["model_and"]["poles_re"])
            .into_iter()
            .zip(f64s(&c["model_and"]["poles_im"]))
            .map(|(re, im)| fdi_radiation::Complex64::new(re, im))
            .collect();
        let oadmissible = band.check_all(&poles).iter().all(|p| p.admissible());

        // (1) Our automatic order with the toolbox's rule, against the original at that order.
        let auto = run(&data, a_inf, &either);
        let at_ours = original_at(c, auto.order);
        // (2) The original's automatic order, fixed.
        let mut fixed_o = either.clone();
        fixed_o.fixed_order = Some(order_and);
        let fixed = run(&data, a_inf, &fixed_o);
        assert!(auto.stable && fixed.stable);

        let ours_auto = auto.r2_a.min(auto.r2_b);
        let ours_fixed = fixed.r2_a.min(fixed.r2_b);
        if let Some((ra, rb, st)) = at_ours
            && st
        {
            worst_auto = worst_auto.min(ours_auto - ra.min(rb));
            if ours_auto < ra.min(rb) {
                failures.push(format!(
                    "{}-{} {method}: auto order {}: {ours_auto:.4} < {:.4}",
                    i + 1,
                    j + 1,
                    auto.order,
                    ra.min(rb)
                ));
            }
        }
        if ostable && oadmissible {
            worst_fixed = worst_fixed.min(ours_fixed - oa.min(ob));
            if ours_fixed < oa.min(ob) {
                failures.push(format!(
                    "{}-{} {method}: order {order_and}: {ours_fixed:.4} < {:.4}",
                    i + 1,
                    j + 1,
                    oa.min(ob)
                ));
            }
        }
        println!(
            "{:<5} {:<3} | {:>3} {:>8.4} {:>8.4} {:>3} | {:>3} {:>8.4} {:>8.4} {:>8} | {:>3} {:>8.4} {:>8.4} {:>8.4} | {:>12.5e} {:>12.5e}",
            format!("{}-{}", i + 1, j + 1),
            method,
            order_and,
            oa,
            ob,
            match (ostable, oadmissible) {
                (false, _) => "N",
                (true, false) => "Y†",
                (true, true) => "Y",
            },
            auto.order,
            auto.r2_a,
            auto.r2_b,
            at_ours
                .map(|(ra, rb, st)| format!("{:.4}{}", ra.min(rb), if st { "" } else { "*" }))
                .unwrap_or("-".into()),
            order_and,
            fixed.r2_a,
            fixed.r2_b,
            oa.min(ob),
            fixed.a_inf,
            a_ref,
        );
    }
    println!("(* = the original model at that order is unstable; not compared)");
    println!("(† = the original model has an inadmissible pole; not compared at its order)");
    println!(
        "worst margin over the original: auto order {worst_auto:+.4}, original's order {worst_fixed:+.4}"
    );
    assert!(failures.is_empty(), "{failures:#?}");
}
