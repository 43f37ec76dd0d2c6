//! Tests of the explicit conversions on hand-built databases.

// Exact comparisons are intended: the values are read or copied, not computed.
#![allow(clippy::float_cmp)]

use super::*;
use crate::testutil::sample;

#[test]
fn z_up_to_z_down_flips_the_mss_couplings() {
    let original = sample(1, 0, 3);
    let mut db = original.clone();
    z_up_to_z_down(&mut db);
    // 1-3, 1-5, 2-4, 4-6 change sign (data/README.md); 3-5, 1-1, 2-6 do not.
    for (i, k, flips) in [
        (0, 2, true),
        (0, 4, true),
        (1, 3, true),
        (3, 5, true),
        (2, 4, false),
        (0, 0, false),
        (1, 5, false),
    ] {
        let s = if flips { -1.0 } else { 1.0 };
        for f in 0..3 {
            assert_eq!(
                db.added_mass.get(i, k, f),
                s * original.added_mass.get(i, k, f),
                "({i},{k})"
            );
            assert_eq!(db.damping.get(i, k, f), s * original.damping.get(i, k, f));
        }
        assert_eq!(
            db.a_inf.as_ref().unwrap().get(i, k),
            s * original.a_inf.as_ref().unwrap().get(i, k)
        );
        assert_eq!(
            db.a_zero.as_ref().unwrap().get(k, i),
            s * original.a_zero.as_ref().unwrap().get(k, i)
        );
    }
    assert_eq!(
        db.source.metadata.last().unwrap(),
        &("conversion".to_string(), "z_up_to_z_down".to_string())
    );
    z_up_to_z_down(&mut db);
    assert_eq!(db.added_mass, original.added_mass);
    assert_eq!(db.a_inf, original.a_inf);
}

#[test]
fn signs_repeat_per_body_and_skip_generalised_modes() {
    let original = sample(2, 1, 2);
    let mut db = original.clone();
    veres_to_fossen(&mut db);
    // DOF 6 is body 2 surge (sign -1), DOF 8 body 2 heave (-1), DOF 12 a generalised mode (+1).
    assert_eq!(db.added_mass.get(6, 7, 0), -original.added_mass.get(6, 7, 0));
    assert_eq!(db.added_mass.get(6, 8, 1), original.added_mass.get(6, 8, 1));
    assert_eq!(db.added_mass.get(0, 12, 0), -original.added_mass.get(0, 12, 0));
    assert_eq!(db.added_mass.get(1, 12, 0), original.added_mass.get(1, 12, 0));
    assert_eq!(db.added_mass.get(12, 12, 0), original.added_mass.get(12, 12, 0));
}

#[test]
fn transpose_swaps_force_and_motion() {
    let original = sample(1, 0, 2);
    let mut db = original.clone();
    db.has_data[1] = false; // (0, 1)
    transpose_couplings(&mut db);
    assert_eq!(db.added_mass.get(0, 1, 1), original.added_mass.get(1, 0, 1));
    assert_eq!(db.damping.get(4, 2, 0), original.damping.get(2, 4, 0));
    assert_eq!(db.a_inf.as_ref().unwrap().get(5, 3), original.a_inf.as_ref().unwrap().get(3, 5));
    assert!(db.coupling_has_data(0, 1));
    assert!(!db.coupling_has_data(1, 0));
    assert_eq!(db.added_mass.get(3, 3, 0), original.added_mass.get(3, 3, 0));
}

#[test]
fn moving_a_point_mass_gives_the_rigid_body_couplings() {
    // Added mass m I₃ in translation about P, zero in rotation. About O, with P at r from O,
    // Hᵀ M H = [[m I, −m S(r)], [m S(r), −m S(r)²]] (Fossen's M_RB of a point mass).
    let mut db = sample(1, 0, 1);
    let m = 7.0;
    let r = [2.0, -3.0, 5.0];
    for i in 0..6 {
        for k in 0..6 {
            let v = if i == k && i < 3 { m } else { 0.0 };
            db.added_mass.set(i, k, 0, v);
            db.damping.set(i, k, 0, 2.0 * v);
            db.a_inf.as_mut().unwrap().set(i, k, 3.0 * v);
            db.has_data[i * 6 + k] = v != 0.0;
        }
    }
    move_reference_point(&mut db, 0, r);
    let s = [[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]];
    for a in 0..3 {
        for b in 0..3 {
            let ss: f64 = (0..3).map(|c| s[a][c] * s[c][b]).sum();
            assert_eq!(db.added_mass.get(a, 3 + b, 0), -m * s[a][b]);
            assert_eq!(db.added_mass.get(3 + a, b, 0), m * s[a][b]);
            assert_eq!(db.added_mass.get(3 + a, 3 + b, 0), -m * ss);
            assert_eq!(db.damping.get(3 + a, 3 + b, 0), -2.0 * m * ss);
            assert_eq!(db.a_inf.as_ref().unwrap().get(3 + a, b), 3.0 * m * s[a][b]);
        }
    }
    assert!(db.coupling_has_data(0, 4));
    assert!(!db.coupling_has_data(0, 3));
    // Moving back restores the original.
    move_reference_point(&mut db, 0, [-r[0], -r[1], -r[2]]);
    assert_eq!(db.added_mass.get(4, 4, 0), 0.0);
    assert_eq!(db.added_mass.get(1, 1, 0), m);
    assert_eq!(db.added_mass.get(0, 4, 0), 0.0);
}

/// `db` with its source format set.
fn from(format: crate::Format) -> HydroDatabase {
    let mut db = sample(1, 0, 3);
    db.source.format = format;
    db
}

#[test]
fn veres_to_z_up_is_a_rotation_about_z_and_the_composition_of_the_named_steps() {
    // Rotations of π about x (z-up to z-down) and y (VERES to Fossen) are diagonal; their
    // product is the rotation of π about z. A proper rotation turns angular velocities as it
    // turns vectors, so the six signs are its diagonal twice.
    let rx = [1.0, -1.0, -1.0];
    let ry = [-1.0, 1.0, -1.0];
    let rz: Vec<f64> = (0..3).map(|d| rx[d] * ry[d]).collect();
    assert_eq!(rz, [-1.0, -1.0, 1.0]);
    assert_eq!(VERES_TO_Z_UP[..3], rz[..]);
    assert_eq!(VERES_TO_Z_UP[3..], rz[..]);
    for d in 0..6 {
        assert_eq!(VERES_TO_Z_UP[d], VERES_TO_FOSSEN[d] * Z_UP_TO_Z_DOWN[d]);
    }

    let original = from(crate::Format::Veres);
    let mut db = original.clone();
    assert_eq!(convert_axes(&mut db, Axes::ZUp), Ok(Axes::Veres));
    assert_eq!(axes(&db), Some(Axes::ZUp));
    assert_eq!(conversions(&db), ["veres_to_fossen", "z_up_to_z_down"]);
    let mut direct = original.clone();
    change_axis_signs(&mut direct, VERES_TO_Z_UP);
    assert_eq!(db.added_mass, direct.added_mass);
    assert_eq!(db.damping, direct.damping);
    assert_eq!(db.a_inf, direct.a_inf);
    assert_eq!(db.a_zero, direct.a_zero);
    // Surge, sway, roll and pitch reverse, heave and yaw do not: 1-3 and 3-5 flip, 1-2, 3-6
    // and surge-pitch 1-5 (both reversed) keep their sign.
    for (i, k, s) in [(0, 2, -1.0), (2, 4, -1.0), (0, 1, 1.0), (2, 5, 1.0), (0, 4, 1.0)] {
        assert_eq!(db.added_mass.get(i, k, 1), s * original.added_mass.get(i, k, 1), "({i},{k})");
    }
    // And back: z-up to VERES restores the data.
    assert_eq!(convert_axes(&mut db, Axes::Veres), Ok(Axes::ZUp));
    assert_eq!(axes(&db), Some(Axes::Veres));
    assert_eq!(db.added_mass, original.added_mass);
    assert_eq!(db.a_inf, original.a_inf);
}

#[test]
fn convert_axes_goes_between_z_up_and_z_down_and_leaves_equal_axes_alone() {
    let original = from(crate::Format::Wamit);
    let mut db = original.clone();
    assert_eq!(convert_axes(&mut db, Axes::ZUp), Ok(Axes::ZUp));
    assert_eq!(db, original);
    assert_eq!(convert_axes(&mut db, Axes::ZDown), Ok(Axes::ZUp));
    let mut direct = original.clone();
    z_up_to_z_down(&mut direct);
    assert_eq!(db, direct);
    assert_eq!(convert_axes(&mut db, Axes::ZUp), Ok(Axes::ZDown));
    assert_eq!(db.added_mass, original.added_mass);
    assert_eq!(axes(&db), Some(Axes::ZUp));

    let mut veres = from(crate::Format::Veres);
    assert_eq!(convert_axes(&mut veres, Axes::ZDown), Ok(Axes::Veres));
    assert_eq!(conversions(&veres), ["veres_to_fossen"]);
}

#[test]
fn data_of_unknown_axes_are_not_converted() {
    let original = from(crate::Format::Csv);
    let mut db = original.clone();
    let e = convert_axes(&mut db, Axes::ZDown).unwrap_err();
    assert_eq!(e, UnknownAxes { format: crate::Format::Csv, to: Axes::ZDown });
    assert_eq!(
        e.to_string(),
        "the axes of these csv data are not recorded, so they cannot be converted to z-down axes"
    );
    assert_eq!(db, original);
}

#[test]
fn axes_requests_name_their_targets() {
    let names: Vec<&str> = AxesRequest::ALL.iter().map(|a| a.name()).collect();
    assert_eq!(names, ["input", "z-down", "z-up"]);
    assert_eq!(AxesRequest::default(), AxesRequest::Input);
    assert_eq!(AxesRequest::Input.target(), None);
    assert_eq!(AxesRequest::ZDown.target(), Some(Axes::ZDown));
    assert_eq!(AxesRequest::ZUp.target().map(Axes::name), Some("z-up"));
}
