//! Tests of the text of `fdi inspect` on a hand-made view: the coupling marks, the grouping of
//! wild points, and the symmetry line that names a wild point.

use super::*;

fn view() -> Inspection {
    let asym = |pair: &str, omega: Option<f64>| Asymmetry {
        relative: 0.068,
        pair: pair.to_owned(),
        omega,
        pair_relative: 0.5,
        symmetric: false,
    };
    let wild = |coupling: &str, quantity: &'static str, omega: f64| WildPoint {
        coupling: coupling.to_owned(),
        quantity,
        omega,
        value: 1.0,
        expected: 0.5,
        deviation_relative: 0.123,
    };
    Inspection {
        path: "x.1".into(),
        reader: "wamit",
        source: SourceOut { path: None, format: "wamit", metadata: serde_json::Map::new() },
        bodies: vec!["ship".into()],
        n_dofs: 2,
        dof_labels: vec!["Heave".into(), "Pitch".into()],
        n_freqs: 3,
        omega_min: Some(0.0383),
        omega_max: Some(5.98),
        period_min: Some(1.05),
        period_max: Some(163.9),
        a_inf: true,
        a_zero: false,
        rho: 1025.0,
        rho_source: "option --rho".into(),
        g: 9.81,
        depth: None,
        forward_speed: 0.0,
        couplings: vec!["1-1".into(), "1-2".into(), "2-1".into(), "2-2".into()],
        negligible: vec!["1-2".into()],
        symmetry: Symmetry {
            tolerance: 1e-2,
            a: Some(asym("1-2", Some(1.5))),
            b: None,
            a_inf: Some(asym("1-2", None)),
            one_sided: Vec::new(),
        },
        negative_damping: Vec::new(),
        wild_points: vec![wild("2-1", "A", 1.5), wild("2-1", "A", 2.0), wild("2-2", "B", 2.0)],
        warnings: Vec::new(),
    }
}

#[test]
fn the_text_groups_wild_points_and_names_them_in_the_symmetry_line() {
    let text = view().text();
    assert!(
        text.contains("frequencies: 3, 0.0383 .. 5.98 rad/s (periods 1.05 .. 164 s)\n"),
        "{text}"
    );
    assert!(text.contains("\n      1  2\n   1  x  ~\n   2  x  x\n"), "{text}");
    assert!(text.contains("    ~: data, but negligible (mesh noise; not checked)\n"), "{text}");
    // The wild point of 2-1 at 1.5 rad/s is where A is least symmetric.
    assert!(
        text.contains(
            "  A: 0.068 at 1-2, 1.5 rad/s (0.5 of that pair, a suspected wild point): NOT symmetric\n"
        ),
        "{text}"
    );
    assert!(text.contains("  B: no pair with (non-negligible) data both ways\n"), "{text}");
    assert!(text.contains("  A∞: 0.068 at 1-2 (0.5 of that pair): NOT symmetric\n"), "{text}");
    assert!(text.contains("suspected wild points: 3 (ω in rad/s"), "{text}");
    assert!(text.contains("\n  2-1 A: 1.5 (12%), 2 (12%)\n  2-2 B: 2 (12%)\n"), "{text}");
    assert!(text.ends_with("reader warnings: none\n"), "{text}");
}
