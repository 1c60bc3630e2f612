//! The robot model, the body pose and the support polygon against independent sources:
//! hand-computed polygons (a square, a right triangle and its incircle, points outside),
//! a naive O(n³) hull, FK of the body-pose IK (round trip), and the model's validation.

use hexabot::hexapod::body_pose::{solve_body_pose, BodyPose, LegPoseError};
use hexabot::hexapod::robot::{default_spec, feet_in_world, RobotError};
use hexabot::hexapod::support_polygon::SupportPolygon;
use hexabot::ik::IkError;
use hexabot::{HexapodModel, LegId};
use nalgebra::{Point3, Vector2, Vector3};
use proptest::prelude::*;

/// Margins of hand-computed cases: a few products of O(1) numbers.
const HAND_TOL: f64 = 1e-12;
/// A cross product of unit-square points treated as zero (collinear) in the naive hull:
/// products of numbers ≤ 2 in magnitude round to ~4e-16; 1e-15.
const COLLINEAR_TOL: f64 = 1e-15;
/// Body-pose IK then FK: closed forms of ~0.3 m lengths, a few ulp each.
const ROUND_TRIP_TOL_M: f64 = 1e-9;
/// The body pose solved and the pose asked for: the same few products of O(1) rotation
/// entries and 0.03 m translations, to a few ulp.
const POSE_ROUNDING: f64 = 1e-15;
/// The wide range of body poses, m and rad: twice the ±3 cm, ±0.15 rad range.
const WIDE_TRANSLATION_M: f64 = 0.06;
const WIDE_ANGLE_RAD: f64 = 0.3;

fn v(x: f64, y: f64) -> Vector2<f64> {
    Vector2::new(x, y)
}

#[test]
fn margin_of_a_square() {
    let hull = SupportPolygon::hull(&[v(0.0, 0.0), v(2.0, 0.0), v(2.0, 2.0), v(0.0, 2.0)]);
    assert_eq!(hull.vertices().len(), 4);
    assert!((hull.area() - 4.0).abs() < HAND_TOL);
    let m = |x, y| hull.margin(&v(x, y)).unwrap();
    assert!((m(1.0, 1.0) - 1.0).abs() < HAND_TOL); // centre: half the side
    assert!((m(1.5, 1.0) - 0.5).abs() < HAND_TOL); // nearer the right edge
    assert!(m(2.0, 1.0).abs() < HAND_TOL); // on the edge
    assert!((m(3.0, 1.0) + 1.0).abs() < HAND_TOL); // outside, beside an edge
    assert!((m(3.0, 3.0) + 2f64.sqrt()).abs() < HAND_TOL); // outside, beyond a corner
}

#[test]
fn margin_of_a_right_triangle_is_its_inradius_at_the_incentre() {
    // Legs 3 and 4, hypotenuse 5: inradius (3 + 4 − 5) / 2 = 1, incentre (1, 1).
    let hull = SupportPolygon::hull(&[v(0.0, 0.0), v(4.0, 0.0), v(0.0, 3.0)]);
    assert!((hull.area() - 6.0).abs() < HAND_TOL);
    assert!((hull.margin(&v(1.0, 1.0)).unwrap() - 1.0).abs() < HAND_TOL);
    // Outside beyond the hypotenuse 3x + 4y = 12: the point (4, 3) is (12 + 12 − 12)/5 away.
    assert!((hull.margin(&v(4.0, 3.0)).unwrap() + 12.0 / 5.0).abs() < HAND_TOL);
}

#[test]
fn degenerate_polygons_have_no_interior() {
    let seg = SupportPolygon::hull(&[v(0.0, 0.0), v(2.0, 0.0), v(1.0, 0.0)]);
    assert_eq!(seg.vertices().len(), 2);
    assert!((seg.margin(&v(1.0, 0.5)).unwrap() + 0.5).abs() < HAND_TOL);
    assert!(seg.margin(&v(1.0, 0.0)).unwrap().abs() < HAND_TOL);
    let point = SupportPolygon::hull(&[v(1.0, 1.0), v(1.0, 1.0)]);
    assert_eq!(point.vertices().len(), 1);
    assert!((point.margin(&v(4.0, 5.0)).unwrap() + 5.0).abs() < HAND_TOL);
    assert_eq!(SupportPolygon::hull(&[]).margin(&v(0.0, 0.0)), None);
}

/// Naive hull: the ordered pair (i, j) is a counter-clockwise edge when every other
/// point lies strictly left of i→j, or on the segment between them.
fn naive_hull_edges(p: &[Vector2<f64>]) -> Vec<(Vector2<f64>, Vector2<f64>)> {
    let mut edges = Vec::new();
    for i in 0..p.len() {
        for j in 0..p.len() {
            if p[i] == p[j] {
                continue;
            }
            let ok = p.iter().all(|k| {
                let c = (p[j] - p[i]).perp(&(k - p[i]));
                let on_segment = c.abs() < COLLINEAR_TOL && (k - p[i]).dot(&(k - p[j])) <= 0.0;
                c > COLLINEAR_TOL || on_segment
            });
            if ok && !edges.contains(&(p[i], p[j])) {
                edges.push((p[i], p[j]));
            }
        }
    }
    edges
}

fn seg_dist(p: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

proptest! {
    #[test]
    fn hull_matches_a_naive_hull_and_margins_match_brute_force(
        pts in proptest::collection::vec((-1.0..1.0f64, -1.0..1.0f64), 3..=6),
        c in (-1.5..1.5f64, -1.5..1.5f64),
    ) {
        let p: Vec<_> = pts.iter().map(|&(x, y)| v(x, y)).collect();
        let hull = SupportPolygon::hull(&p);
        let edges = naive_hull_edges(&p);
        let verts = hull.vertices();
        prop_assume!(verts.len() >= 3);
        prop_assert_eq!(edges.len(), verts.len());
        for i in 0..verts.len() {
            let e = (verts[i], verts[(i + 1) % verts.len()]);
            prop_assert!(edges.contains(&e), "edge {:?} not in the naive hull", e);
        }
        // Every input point is inside or on the hull.
        for q in &p {
            prop_assert!(hull.margin(q).unwrap() >= -HAND_TOL);
        }
        // Margin by brute force: inside iff left of every naive edge; |margin| = distance to
        // the nearest edge.
        let c = v(c.0, c.1);
        let inside = edges.iter().all(|(a, b)| (b - a).perp(&(c - a)) >= 0.0);
        let d = edges.iter().map(|(a, b)| seg_dist(&c, a, b)).fold(f64::INFINITY, f64::min);
        let expected = if inside { d } else { -d };
        prop_assert!((hull.margin(&c).unwrap() - expected).abs() < HAND_TOL);
    }
}

/// Body-pose IK then FK for one pose: `true` when the pose is feasible (and then every
/// foot is back where it was planted, inside the joint limits, and the body where it was
/// asked to be); `false` when it is not, after checking that every reported violation is
/// a real one.
fn body_pose_round_trip(pose: &BodyPose) -> bool {
    let robot = HexapodModel::default_robot();
    let planted = feet_in_world(&robot, &robot.standing_state());
    let state = match solve_body_pose(&robot, pose) {
        Ok(state) => state,
        Err(e) => {
            for id in LegId::ALL {
                match &e.legs[id] {
                    None => {}
                    Some(LegPoseError::Ik(IkError::OutsideLimits { violation, .. })) => {
                        let beyond = match violation.side {
                            hexabot::ik::LimitSide::Upper => violation.value > violation.bound,
                            hexabot::ik::LimitSide::Lower => violation.value < violation.bound,
                        };
                        assert!(beyond, "{id}: reported violation is not beyond its bound: {pose:?}");
                    }
                    Some(other) => assert!(
                        !matches!(other, LegPoseError::Ik(IkError::NonFiniteTarget { .. })),
                        "{id}: {other}"
                    ),
                }
            }
            assert!(LegId::ALL.iter().any(|&id| e.legs[id].is_some()));
            return false;
        }
    };
    // FK of every leg through the mount and the body pose: the foot has not moved.
    for id in LegId::ALL {
        let leg = robot.leg(id);
        let foot =
            state.world_from_body * leg.body_from_leg_base * Point3::from(leg.geometry.foot_position(&state.q[id]));
        assert!((foot.coords - planted[id]).norm() < ROUND_TRIP_TOL_M, "{id}: {pose:?}");
        for j in 0..3 {
            let l = leg.model.joint(j).limits.unwrap();
            assert!(l.contains(state.q[id][j]), "{id} joint {j}: {pose:?}");
        }
    }
    // The body is where it was asked to be (the same rotation and translation composed).
    let expected = pose.world_from_body(robot.body_height());
    assert!((state.world_from_body.to_homogeneous() - expected.to_homogeneous()).norm() < POSE_ROUNDING);
    true
}

/// `CASES` random body poses within ±`translation_m` and ±`angle_rad` (roll, pitch;
/// yaw ±4/3 of it), drawn from a fixed seed: each round-trips or is refused for a real
/// reason; returns how many are feasible.
fn feasible_poses(cases: usize, translation_m: f64, angle_rad: f64) -> usize {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let (t, a) = (translation_m, angle_rad);
    let strategy = ((-t..t, -t..t, -t..t), (-a..a, -a..a, -a * 4.0 / 3.0..a * 4.0 / 3.0));
    let mut runner = TestRunner::deterministic();
    (0..cases)
        .filter(|_| {
            let ((tx, ty, tz), (roll, pitch, yaw)) = strategy.new_tree(&mut runner).unwrap().current();
            body_pose_round_trip(&BodyPose {
                translation: Vector3::new(tx, ty, tz),
                roll,
                pitch,
                yaw,
            })
        })
        .count()
}

/// Within ±3 cm and ±0.15 rad (±0.2 rad of yaw) every pose of the default robot is
/// feasible (128 of 128 with this seed): the standing feet are far from the reach shell
/// and the limits. Twice as far, some knees reach their limits: with this seed both
/// outcomes occur, and each is checked (feasible ones round-trip, refused ones name a
/// real violation): at least a quarter of the cases each way.
#[test]
fn body_pose_ik_round_trips_through_fk_for_all_six_legs() {
    const CASES: usize = 128;
    assert_eq!(feasible_poses(CASES, 0.03, 0.15), CASES);
    let wide = feasible_poses(CASES, WIDE_TRANSLATION_M, WIDE_ANGLE_RAD);
    // 78 feasible and 50 refused with this seed; at least a quarter of each
    assert!(
        wide >= CASES / 4 && CASES - wide >= CASES / 4,
        "{wide} of {CASES} wide poses feasible"
    );
}

#[test]
fn a_body_pose_out_of_reach_is_reported_per_leg() {
    let robot = HexapodModel::default_robot();
    // Lifting the body 0.2 m: every foot is farther than L2 + L3 from its femur joint.
    let up = BodyPose {
        translation: Vector3::new(0.0, 0.0, 0.2),
        ..Default::default()
    };
    let err = solve_body_pose(&robot, &up).unwrap_err();
    assert_eq!(err.count(), 6);
    for (_, e) in err.legs.iter() {
        match e {
            Some(LegPoseError::Ik(IkError::Unreachable {
                distance, max_reach, ..
            })) => {
                assert!(distance > max_reach && (*max_reach - 0.23).abs() < HAND_TOL);
            }
            other => panic!("expected unreachable, got {other:?}"),
        }
    }
    // Shifting the body 135 mm left brings the left middle foot within 15 mm of its hip
    // axis (150 − 135): inside the 20 mm singularity margin, or past a joint limit.
    let left = BodyPose {
        translation: Vector3::new(0.0, 0.135, 0.0),
        ..Default::default()
    };
    let err = solve_body_pose(&robot, &left).unwrap_err();
    assert!(
        matches!(
            err.legs[LegId::LeftMiddle],
            Some(LegPoseError::NearSingular { .. } | LegPoseError::Ik(IkError::OutsideLimits { .. }))
        ),
        "{err}"
    );
    assert!(err.to_string().contains("cannot take the body pose") && err.to_string().contains("lm: "));
}

#[test]
fn default_robot_stands_on_the_ground_away_from_singularities() {
    let robot = HexapodModel::default_robot();
    let standing = robot.standing_state();
    let feet = feet_in_world(&robot, &standing);
    for (id, f) in feet.iter() {
        assert!(f.z.abs() < ROUND_TRIP_TOL_M, "{id}: z = {}", f.z);
        let leg = robot.leg(id);
        let q = standing.q[id];
        // Knee bent well away from 0 and π, foot well away from the hip axis (by hand:
        // rho = 150 mm, |sin q3| ≈ 0.99 for the 100 mm standing height).
        assert!(q.z.sin().abs() > 0.9);
        assert!((leg.geometry.rho(&q) - 0.150).abs() < ROUND_TRIP_TOL_M);
        // Left legs on the left.
        let left = matches!(id, LegId::LeftFront | LegId::LeftMiddle | LegId::LeftRear);
        assert_eq!(f.y > 0.0, left);
    }
    // The standing support polygon contains the centre of mass by a wide margin.
    let xy: Vec<_> = feet.0.iter().map(|f| v(f.x, f.y)).collect();
    assert!(SupportPolygon::hull(&xy).margin(&v(0.0, 0.0)).unwrap() > 0.1);
}

#[test]
fn robot_validation_names_what_is_wrong() {
    let mut spec = default_spec();
    spec.legs.pop();
    assert_eq!(
        HexapodModel::new(spec).unwrap_err(),
        RobotError::MissingLeg(LegId::RightRear)
    );
    let mut spec = default_spec();
    spec.legs[5].id = LegId::LeftFront;
    assert_eq!(
        HexapodModel::new(spec).unwrap_err(),
        RobotError::DuplicateLeg(LegId::LeftFront)
    );
    let mut spec = default_spec();
    spec.body.mass = 0.0;
    assert_eq!(HexapodModel::new(spec).unwrap_err(), RobotError::NonPositiveMass(0.0));
    let mut spec = default_spec();
    spec.body_height = 0.3; // the feet 0.3 m below the hips: out of reach
    assert!(matches!(
        HexapodModel::new(spec).unwrap_err(),
        RobotError::BadStandingPose {
            leg: LegId::LeftFront,
            ..
        }
    ));
    let mut spec = default_spec();
    let mut leg = hexabot::model::seed_spec(0.02, 0.05, 0.09, 0.14);
    leg.frames.push(hexabot::DhFrame {
        name: "tip".into(),
        ..Default::default()
    });
    spec.legs[2].model = hexabot::LegModel::new(leg).unwrap();
    assert!(matches!(
        HexapodModel::new(spec).unwrap_err(),
        RobotError::NotReportStructure {
            leg: LegId::LeftRear,
            ..
        }
    ));
    let mut spec = default_spec();
    spec.body.com_in_body.x = f64::NAN;
    assert!(matches!(
        HexapodModel::new(spec).unwrap_err(),
        RobotError::NonFinite { .. }
    ));
}

/// Is `p` inside or on the triangle a b c (signs of the three cross products agree)?
fn in_triangle(p: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>, c: Vector2<f64>) -> bool {
    let cross = |o: Vector2<f64>, u: Vector2<f64>, w: Vector2<f64>| (u - o).perp(&(w - o));
    let (d1, d2, d3) = (cross(a, b, p), cross(b, c, p), cross(c, a, p));
    let neg = d1 < 0.0 || d2 < 0.0 || d3 < 0.0;
    let pos = d1 > 0.0 || d2 > 0.0 || d3 > 0.0;
    !(neg && pos)
}

proptest! {
    /// The hull's vertices are exactly the input points that lie in no triangle of the
    /// other points (the brute-force definition of a convex hull's vertex, for points in
    /// general position: random reals are, with probability one), in any input order,
    /// counter-clockwise (positive area by the shoelace formula).
    #[test]
    fn the_hull_is_the_brute_force_hull_in_any_order(
        pts in prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 3..=6),
        rotate in 0usize..6,
        reverse in any::<bool>(),
    ) {
        let mut p: Vec<Vector2<f64>> = pts.iter().map(|&(x, y)| Vector2::new(x, y)).collect();
        let n = p.len();
        p.rotate_left(rotate % n);
        if reverse { p.reverse(); }
        let mut expect: Vec<Vector2<f64>> = Vec::new();
        for i in 0..n {
            let others: Vec<_> = (0..n).filter(|&j| j != i).collect();
            let mut inside = false;
            for a in 0..others.len() {
                for b in a + 1..others.len() {
                    for c in b + 1..others.len() {
                        inside |= in_triangle(p[i], p[others[a]], p[others[b]], p[others[c]]);
                    }
                }
            }
            if !inside { expect.push(p[i]); }
        }
        let hull = SupportPolygon::hull(&p);
        let got = hull.vertices();
        prop_assert_eq!(got.len(), expect.len(), "{:?} → {:?}, expected {:?}", p, got, expect);
        for v in &expect {
            prop_assert!(got.contains(v), "{:?} missing from {:?}", v, got);
        }
        let shoelace: f64 = (0..got.len()).map(|i| got[i].perp(&got[(i + 1) % got.len()])).sum::<f64>() / 2.0;
        prop_assert!(shoelace > 0.0, "not counter-clockwise: {:?}", got);
    }
}

#[test]
fn two_distinct_feet_make_a_segment_hull() {
    let v = Vector2::new;
    for (a, b) in [(v(0.0, 0.0), v(1.0, 0.5)), (v(1.0, 0.5), v(0.0, 0.0))] {
        let hull = SupportPolygon::hull(&[a, b]);
        assert_eq!(hull.vertices().len(), 2, "{:?}", hull.vertices());
        // the margin of the segment's midpoint is minus its distance to it: 0
        assert!(hull.margin(&((a + b) / 2.0)).unwrap().abs() < 1e-15);
    }
}

#[test]
fn a_foot_on_the_hip_axis_is_near_singular() {
    let robot = HexapodModel::default_robot();
    // The left middle hip is at y = 60 mm and its foot at y = 210 mm (150 mm out, along
    // y): shifting the body 150 mm left puts the hip axis through the foot.
    let pose = BodyPose {
        translation: Vector3::new(0.0, 0.150, 0.0),
        ..Default::default()
    };
    let err = solve_body_pose(&robot, &pose).unwrap_err();
    match &err.legs[LegId::LeftMiddle] {
        Some(LegPoseError::NearSingular {
            locus: hexabot::kinematics::singularity::Locus::FootOnCoxaAxis,
            distance,
            margin,
        }) => {
            assert!(distance.abs() < HAND_TOL, "{distance} m from the axis");
            assert_eq!(*margin, robot.limits().singularity.coxa_distance);
        }
        other => panic!("expected near_singular on the hip axis, got {other:?}"),
    }
}

#[test]
fn a_body_pose_below_the_ground_is_refused_with_the_depth() {
    let robot = HexapodModel::default_robot();
    // Lowering the level body 110 mm from its 100 mm standing height puts its whole
    // outline 10 mm under the ground.
    let down = BodyPose {
        translation: Vector3::new(0.0, 0.0, -0.110),
        ..Default::default()
    };
    let err = solve_body_pose(&robot, &down).unwrap_err();
    let body = err.body_below_ground.expect("the body is below the ground");
    assert!((body.depth - 0.010).abs() < HAND_TOL, "{body:?}");
    assert!(err.to_string().contains("below the ground"), "{err}");
    // Legs hung 80 mm under the body, their feet 190 mm out (the femur limit of 90° then
    // holds with the hip low): lowering the body 50 mm puts each mount (the top of its
    // coxa link) at 100 − 50 − 80 = −30 mm, while the body stays 50 mm up.
    let mut spec = default_spec();
    for leg in &mut spec.legs {
        leg.body_from_leg_base.translation.vector.z = -0.080;
        let out = (leg.body_from_leg_base.rotation * Vector3::x()).xy();
        leg.neutral_foot_xy_in_body = leg.body_from_leg_base.translation.vector.xy() + out * 0.190;
    }
    let hung = HexapodModel::new(spec).unwrap();
    let lower = BodyPose {
        translation: Vector3::new(0.0, 0.0, -0.050),
        ..Default::default()
    };
    let err = solve_body_pose(&hung, &lower).unwrap_err();
    assert!(err.body_below_ground.is_none());
    for id in LegId::ALL {
        match &err.legs[id] {
            Some(LegPoseError::BelowGround { frame, depth }) => {
                assert_eq!(*frame, 0, "{id}: the mount is the deepest point");
                assert!((depth - 0.030).abs() < HAND_TOL, "{id}: {depth} m");
            }
            other => panic!("{id}: expected below_ground, got {other:?}"),
        }
    }
    // Standing, every part of it is above the ground.
    assert!(solve_body_pose(&hung, &BodyPose::default()).is_ok());
}

#[test]
fn a_tilted_mount_puts_the_neutral_foot_at_the_reach_from_its_hip_axis() {
    // Every mount of the default robot pitched −10°: x0 points 10° up, the hip axis z0
    // leans 10° towards the body. The neutral foot 150 mm from the hip axis along x0, on
    // the ground 100 mm under the body, lies horizontally d = reach / cos θ + h · tan θ
    // from the mount (by hand: the foot (reach, 0, z) in the base frame, z = −(h + reach
    // sin θ) / cos θ), 169.95 mm: 19.95 mm beyond the 150 mm of a level mount.
    let (reach, h, theta) = (0.150, 0.100, 10f64.to_radians());
    let mut spec = default_spec();
    for leg in &mut spec.legs {
        let m = leg.body_from_leg_base.translation.vector;
        let (_, _, yaw) = leg.body_from_leg_base.rotation.euler_angles();
        leg.body_from_leg_base = hexabot::hexapod::robot::mount_pose([m.x, m.y, m.z], [0.0, -theta, yaw]);
        leg.neutral_foot_xy_in_body =
            hexabot::hexapod::robot::neutral_foot_at_reach(&leg.body_from_leg_base, reach, h).unwrap();
        let d = (leg.neutral_foot_xy_in_body - m.xy()).norm();
        assert!(
            (d - (reach / theta.cos() + h * theta.tan())).abs() < HAND_TOL,
            "{:?}: {d} m",
            leg.id
        );
    }
    let robot = HexapodModel::new(spec).unwrap();
    let standing = robot.standing_state();
    let feet = feet_in_world(&robot, &standing);
    for id in LegId::ALL {
        let leg = robot.leg(id);
        let foot_in_base = leg.geometry.foot_position(&standing.q[id]);
        assert!(standing.q[id].x.abs() < HAND_TOL, "{id}: q1 = {}", standing.q[id].x);
        assert!(
            (foot_in_base.x - reach).abs() < HAND_TOL && foot_in_base.y.abs() < HAND_TOL,
            "{id}: {foot_in_base:?}"
        );
        assert!(
            feet[id].z.abs() < HAND_TOL,
            "{id}: the foot is {} m off the ground",
            feet[id].z
        );
    }
    // A mount turned so that its hip axis is horizontal has no such foot.
    let sideways = hexabot::hexapod::robot::mount_pose([0.0, 0.06, 0.0], [std::f64::consts::FRAC_PI_2, 0.0, 0.0]);
    assert!(hexabot::hexapod::robot::neutral_foot_at_reach(&sideways, reach, h).is_none());
}

/// Settling a pose built by the body-pose IK against that pose, m or rad: the IK puts the
/// feet on the ground to ~1e-15 m; the plane through three of them, 0.1–0.4 m apart,
/// turns that into ~1e-14 rad; 1e-10 leaves room and is far below anything visible.
const SETTLE_TOL: f64 = 1e-10;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Joint angles from the body-pose IK (all six feet planted on the ground) settle back
    /// to that body pose, all six feet on the ground, given the pose's x, y and heading
    /// (flat ground does not fix them).
    #[test]
    fn settling_the_body_pose_iks_joints_gives_back_the_pose(
        tx in -0.03..0.03f64, ty in -0.03..0.03f64, tz in -0.03..0.03f64,
        roll in -0.15..0.15f64, pitch in -0.15..0.15f64, yaw in -0.2..0.2f64,
    ) {
        use hexabot::hexapod::body_trajectory::PlanarPose;
        let robot = HexapodModel::default_robot();
        let pose = BodyPose { translation: Vector3::new(tx, ty, tz), roll, pitch, yaw };
        let solved = solve_body_pose(&robot, &pose);
        prop_assume!(solved.is_ok()); // a few corners of the box put a knee past its limit
        let state = solved.unwrap();
        let rest = hexabot::hexapod::settle::settle(&robot, &state.q, &PlanarPose { x: tx, y: ty, yaw }).unwrap();
        let expected = pose.world_from_body(robot.body_height()).to_homogeneous();
        let got = rest.world_from_body.to_homogeneous();
        prop_assert!((got - expected).amax() < SETTLE_TOL, "{got} vs {expected}");
        prop_assert!(rest.contact.0.iter().all(|&c| c));
        prop_assert!((rest.roll - roll).abs() < SETTLE_TOL && (rest.pitch - pitch).abs() < SETTLE_TOL);
        // The feet by FK through the settled pose are on the ground.
        for (id, f) in feet_in_world(&robot, &hexabot::HexapodState { world_from_body: rest.world_from_body, q: state.q }).iter() {
            prop_assert!(f.z.abs() < SETTLE_TOL, "{id}: {} m", f.z);
        }
    }
}

#[test]
fn a_lifted_leg_leaves_the_robot_on_its_other_five_feet() {
    use hexabot::hexapod::settle::settle;
    let robot = HexapodModel::default_robot();
    let mut q = robot.standing_state().q;
    q[LegId::LeftFront].y += 0.3; // femur up: that foot rises off the ground
    let rest = settle(&robot, &q, &Default::default()).unwrap();
    // The other five stand where they stood: level, at the standing height.
    assert!(!rest.contact[LegId::LeftFront]);
    assert_eq!(rest.contact.0.iter().filter(|&&c| c).count(), 5);
    assert!((rest.height - robot.body_height()).abs() < SETTLE_TOL);
    assert!(rest.roll.abs() < SETTLE_TOL && rest.pitch.abs() < SETTLE_TOL);
    assert!(rest.margin > 0.0);
}

#[test]
fn a_centre_of_mass_beyond_the_front_feet_tips_the_robot_forward() {
    use hexabot::hexapod::settle::{settle, SettleError};
    // The front feet stand at x = 100 + 150 cos 45° = 206 mm; a centre of mass at 300 mm
    // is beyond every plane the feet make.
    let mut spec = default_spec();
    spec.body.com_in_body = Vector3::new(0.300, 0.0, 0.0);
    let robot = HexapodModel::new(spec).unwrap();
    match settle(&robot, &robot.standing_state().q, &Default::default()) {
        Err(SettleError::Tips {
            side,
            distance,
            direction,
            legs,
        }) => {
            assert_eq!(side, "front");
            assert!(direction.abs() < 0.1, "{direction} rad");
            // 300 − 206.07 mm outside the edge through the front feet.
            let front = 0.100 + 0.150 * std::f64::consts::FRAC_PI_4.cos();
            assert!((distance - (0.300 - front)).abs() < 1e-9, "{distance} m");
            assert!(legs.0.iter().all(|&c| c));
        }
        other => panic!("expected the robot to tip forward, got {other:?}"),
    }
}
