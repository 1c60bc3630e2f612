//! The calibration: the pulse map against the line written out by hand, the round trip
//! pulse → angle within the quantisation of 1 µs, and every check of `Calibration::new`
//! naming the servo and the field.

use hexabot::{HexapodModel, LegId, PerLeg};
use hexabot_hw::calibration::{
    nominal_servos, Calibration, CalibrationError, Channel, Field, Joint, NOMINAL_US_PER_RAD,
};
use nalgebra::Vector3;
use proptest::prelude::*;

/// A pulse is rounded to the whole µs: its angle is within half a µs's worth of the
/// angle asked, plus the rounding of (p − zero)/k (a few ulps of ~3 rad).
fn quantisation_rad(us_per_rad: f64) -> f64 {
    0.5 / us_per_rad.abs() + 1e-12
}

fn robot() -> HexapodModel {
    HexapodModel::default_robot()
}

#[test]
fn the_pulse_is_zero_plus_gain_times_angle_rounded() {
    let robot = robot();
    let mut servos = nominal_servos(&robot);
    // lf femur: 1400 µs at 0, −700 µs/rad (mirrored), so q = 0.3 rad → 1400 − 210 = 1190 µs;
    // its limits [−60°, 90°] map to 1400 + 733.04 = 2133.04 and 1400 − 1099.56 = 300.44 µs
    servos[1].zero_us = 1400.0;
    servos[1].us_per_rad = -700.0;
    servos[1].min_us = 300.0;
    servos[1].max_us = 2200.0;
    let cal = Calibration::new(&robot, &servos).unwrap();
    assert_eq!(cal.pulse_us(LegId::LeftFront, Joint::Femur, 0.3).unwrap(), 1190);
    // 0.3007 rad → 1189.51 µs → 1190 (to nearest); 0.3008 → 1189.44 → 1189
    assert_eq!(cal.pulse_us(LegId::LeftFront, Joint::Femur, 0.3007).unwrap(), 1190);
    assert_eq!(cal.pulse_us(LegId::LeftFront, Joint::Femur, 0.3008).unwrap(), 1189);
}

proptest! {
    #[test]
    fn a_pulse_gives_back_its_angle_within_half_a_microsecond(leg in 0usize..6, joint in 0usize..3, s in 0.0f64..=1.0) {
        let robot = robot();
        let cal = Calibration::new(&robot, &nominal_servos(&robot)).unwrap();
        let (leg, joint) = (LegId::ALL[leg], Joint::ALL[joint]);
        let l = robot.leg(leg).model.joint(joint.index()).limits.unwrap();
        let q = l.lower + s * (l.upper - l.lower); // every angle inside the limits has a pulse
        let p = cal.pulse_us(leg, joint, q).unwrap();
        let back = cal.angle(leg, joint, f64::from(p));
        prop_assert!((back - q).abs() <= quantisation_rad(NOMINAL_US_PER_RAD), "{q} → {p} µs → {back}");
    }
}

#[test]
fn an_angle_beyond_the_range_is_refused_with_its_pulse() {
    let robot = robot();
    let cal = Calibration::new(&robot, &nominal_servos(&robot)).unwrap();
    // lf coxa: 1500 + (2000/π)·q, so q = 2 rad → 2773.24 µs > 2500
    let e = cal.pulse_us(LegId::LeftFront, Joint::Coxa, 2.0).unwrap_err();
    assert!((e.pulse_us - (1500.0 + 4000.0 / std::f64::consts::PI)).abs() < 1e-9);
    assert!(cal.pulse_us(LegId::LeftFront, Joint::Coxa, f64::NAN).is_err());
    assert!(cal.pulse_us(LegId::LeftFront, Joint::Coxa, f64::INFINITY).is_err());
    let mut q = robot.standing_state().q;
    q[LegId::RightRear].z = 0.5; // 500 − (2000/π)·0.5 = 181.7 µs < 500
    assert_eq!(cal.pulses(&q).unwrap_err().leg, LegId::RightRear);
}

#[test]
fn every_joint_must_be_mapped_once() {
    let robot = robot();
    let mut servos = nominal_servos(&robot);
    servos.remove(7); // lr femur
    assert_eq!(
        Calibration::new(&robot, &servos).unwrap_err(),
        CalibrationError::Unmapped {
            leg: LegId::LeftRear,
            joint: Joint::Femur
        }
    );
    let mut servos = nominal_servos(&robot);
    servos[7].joint = Joint::Coxa; // lr coxa twice: entries 6 and 7
    servos[7].output.channel = 15;
    let e = Calibration::new(&robot, &servos).unwrap_err();
    assert_eq!(e.location(), Some((7, Field::Joint)));
    assert!(matches!(e, CalibrationError::MappedTwice { first: 6, .. }), "{e}");
}

#[test]
fn no_channel_may_drive_two_joints() {
    let robot = robot();
    let mut servos = nominal_servos(&robot);
    servos[4].output = servos[0].output;
    let e = Calibration::new(&robot, &servos).unwrap_err();
    assert_eq!(e.location(), Some((4, Field::Channel)));
    assert!(
        e.to_string()
            .contains("board 0 channel 0 is used twice (servo 1 and servo 5"),
        "{e}"
    );
}

#[test]
fn boards_and_channels_beyond_the_outputs_are_refused() {
    let robot = robot();
    let mut servos = nominal_servos(&robot);
    servos[2].output = Channel { board: 2, channel: 0 };
    assert_eq!(
        Calibration::new(&robot, &servos).unwrap_err().location(),
        Some((2, Field::Board))
    );
    servos[2].output = Channel { board: 0, channel: 16 };
    assert_eq!(
        Calibration::new(&robot, &servos).unwrap_err().location(),
        Some((2, Field::Channel))
    );
}

#[test]
fn the_joint_limits_must_map_inside_the_pulse_range() {
    let robot = robot();
    let mut servos = nominal_servos(&robot);
    // lm femur: 1500 µs at the middle of [−60°, 90°] (15°), so the upper limit is 75° above
    // it: 1500 + (2000/π)·(75π/180) = 1500 + 833.33 µs
    servos[4].max_us = 2300.0;
    let e = Calibration::new(&robot, &servos).unwrap_err();
    assert_eq!(e.location(), Some((4, Field::MaxUs)));
    match e {
        CalibrationError::LimitOutsideRange { side, pulse_us, .. } => {
            assert_eq!(side, "upper");
            assert!((pulse_us - (1500.0 + 2000.0 * 75.0 / 180.0)).abs() < 1e-9);
        }
        e => panic!("{e}"),
    }
    // mirrored right side: the lower limit gives the longest pulse
    let mut servos = nominal_servos(&robot);
    servos[10].min_us = 700.0; // rf femur: upper limit → 1500 − 833.33 = 666.67 µs
    let e = Calibration::new(&robot, &servos).unwrap_err();
    assert_eq!(e.location(), Some((10, Field::MinUs)));
}

#[test]
fn pulse_numbers_outside_their_domain_are_refused_by_field() {
    let robot = robot();
    type Change = fn(&mut hexabot_hw::calibration::ServoSpec);
    let cases: [(Change, Field); 6] = [
        (|s| s.zero_us = f64::NAN, Field::ZeroUs),
        (|s| s.us_per_rad = 0.0, Field::UsPerRad),
        (|s| s.us_per_rad = f64::INFINITY, Field::UsPerRad),
        (|s| s.min_us = -1.0, Field::MinUs),
        (|s| s.max_us = 1e6, Field::MaxUs),
        (|s| (s.min_us, s.max_us) = (2000.0, 1000.0), Field::MinUs),
    ];
    for (change, field) in cases {
        let mut servos = nominal_servos(&robot);
        change(&mut servos[3]);
        let e = Calibration::new(&robot, &servos).unwrap_err();
        assert_eq!(e.location(), Some((3, field)), "{e}");
    }
}

#[test]
fn the_nominal_map_centres_every_joint() {
    // 1500 µs at the middle of every joint's range, by construction of nominal_servos,
    // checked through the public map
    let robot = robot();
    let cal = Calibration::new(&robot, &nominal_servos(&robot)).unwrap();
    let mid = PerLeg::from_fn(|leg| {
        let m = &robot.leg(leg).model;
        Vector3::from_fn(|j, _| {
            let l = m.joint(j).limits.unwrap();
            0.5 * (l.lower + l.upper)
        })
    });
    assert!(cal.pulses(&mid).unwrap().0.iter().flatten().all(|&p| p == 1500));
}
