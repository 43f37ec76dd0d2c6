//! Tests of the plots: axis ticks, and markers outside fixed limits.

use super::axis::{Label, Steps, linear_ticks, log_ticks};
use super::*;

#[test]
fn log_axis_labels_are_the_decades_of_the_data() {
    let t = log_ticks(0.3, 40.0);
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
    let t = log_ticks(1e-12, 1e9);
    assert!(t.major.len() <= 9, "{} labels", t.major.len());
    assert!(t.lo <= 1e-12 && t.hi >= 1e9);
    assert!(t.minor.is_empty());
    // A single value gets a decade on either side.
    let t = log_ticks(1.0, 1.0);
    assert_eq!(t.major.len(), 3);
}

#[test]
fn linear_ticks_are_round_and_factor_out_large_exponents() {
    let t = linear_ticks(0.0, 1.0, false, Steps::Decimal);
    let labels: Vec<Label> = t.major.iter().map(|(_, l)| l.clone()).collect();
    let expected: Vec<Label> = ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]
        .iter()
        .map(|s| Label::Plain(s.to_string()))
        .collect();
    assert_eq!(labels, expected);
    assert_eq!(t.factor_exp, None);
    let t = linear_ticks(-2.0e7, 6.0e7, false, Steps::Decimal);
    assert_eq!(t.factor_exp, Some(7));
    assert!(t.major.iter().any(|(v, l)| v.abs() < 1.0 && *l == Label::Plain("0".to_owned())));
    assert!(t.major.iter().any(|(_, l)| *l == Label::Plain("\u{2212}2".to_owned())));
    let t = linear_ticks(2.0, 7.0, true, Steps::Integer);
    assert!(t.major.iter().all(|(v, _)| v.fract().abs() < 1e-12));
    // Phases: multiples of 45° over a half turn, of 90° over a full turn.
    let t = linear_ticks(-90.0, 90.0, false, Steps::Degrees);
    assert_eq!(
        t.major.iter().map(|(v, _)| *v).collect::<Vec<_>>(),
        vec![-90.0, -45.0, 0.0, 45.0, 90.0]
    );
    let t = linear_ticks(-180.0, 180.0, false, Steps::Degrees);
    assert_eq!(
        t.major.iter().map(|(v, _)| *v).collect::<Vec<_>>(),
        vec![-180.0, -90.0, 0.0, 90.0, 180.0]
    );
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
    let out = render(&plot);
    // One in the data, one in the legend.
    assert_eq!(out.matches("<circle").count(), 2);
}
