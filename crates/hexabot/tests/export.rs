//! The robot's exports: structure (every joint once, its limits, the servos, the contact
//! pairs), the masses summing to the robot file's total, and the URDF's kinematics and
//! centre of mass through an independent reader (`urdf-rs` and the `k` crate's FK)
//! against hexabot's `leg_frames_in_world` and `mass::centre_of_mass`, at random joint
//! angles and body poses. MuJoCo and Pinocchio check the same files in
//! `scripts/check_robot_export.py`.

use hexabot::export::{robot_mjcf, robot_urdf, RobotExport};
use hexabot::hexapod::mass::{body_inertial, centre_of_mass, legs_mass};
use hexabot::hexapod::robot::{leg_frames_in_world, mount_pose};
use hexabot::{HexapodModel, HexapodState, LegId};
use nalgebra::{Point3, Vector3};
use proptest::prelude::*;
use std::collections::BTreeSet;

/// Sums of a few dozen masses of ~0.1 kg in float64: rounding of a few ulps.
const MASS_TOL_KG: f64 = 1e-12;
/// Two float implementations (k composes quaternions from the URDF's roll-pitch-yaw,
/// printed with 17 digits; hexabot rotation matrices) of ~0.5 m chains: ~1e-15 m apart;
/// the issue asks 1e-9 m.
const FK_TOL_M: f64 = 1e-9;

const JOINTS: [&str; 3] = ["coxa", "femur", "tibia"];

fn urdf() -> urdf_rs::Robot {
    let text = robot_urdf(&HexapodModel::default_robot(), &RobotExport::default()).unwrap();
    urdf_rs::read_from_string(&text).expect("urdf-rs reads the export")
}

#[test]
fn robot_urdf_has_every_joint_once_with_its_limits_rate_and_effort() {
    let robot = HexapodModel::default_robot();
    let u = urdf();
    let moving: Vec<_> = u
        .joints
        .iter()
        .filter(|j| !matches!(j.joint_type, urdf_rs::JointType::Fixed))
        .collect();
    assert_eq!(moving.len(), 18);
    let names: BTreeSet<_> = moving.iter().map(|j| j.name.clone()).collect();
    let want: BTreeSet<_> = LegId::ALL
        .iter()
        .flat_map(|id| JOINTS.map(|j| format!("{id}_{j}_joint")))
        .collect();
    assert_eq!(names, want, "each of the 18 joints exactly once");
    for id in LegId::ALL {
        for (k, j) in JOINTS.iter().enumerate() {
            let joint = moving.iter().find(|x| x.name == format!("{id}_{j}_joint")).unwrap();
            let lim = robot.leg(id).model.joint(k).limits.unwrap();
            assert!(matches!(joint.joint_type, urdf_rs::JointType::Revolute));
            assert_eq!(
                (joint.limit.lower, joint.limit.upper),
                (lim.lower, lim.upper),
                "{id} {j}"
            );
            assert_eq!(joint.limit.velocity, robot.limits().joint_rate[k]);
            assert_eq!(joint.limit.effort, RobotExport::default().servo.torque_limit);
        }
    }
    // one root: every link but `body` is some joint's child, exactly once
    let children: Vec<_> = u.joints.iter().map(|j| j.child.link.clone()).collect();
    let unique: BTreeSet<_> = children.iter().cloned().collect();
    assert_eq!(children.len(), unique.len());
    let roots: Vec<_> = u.links.iter().filter(|l| !unique.contains(&l.name)).collect();
    assert_eq!(roots.len(), 1);
    assert_eq!(roots[0].name, "body");
    // geometry: the body's box, a box per link, a sphere per foot
    let spheres = u
        .links
        .iter()
        .flat_map(|l| &l.visual)
        .filter(|v| matches!(v.geometry, urdf_rs::Geometry::Sphere { .. }))
        .count();
    let boxes = u
        .links
        .iter()
        .flat_map(|l| &l.collision)
        .filter(|v| matches!(v.geometry, urdf_rs::Geometry::Box { .. }))
        .count();
    assert_eq!((spheres, boxes), (6, 1 + 18));
}

#[test]
fn robot_masses_sum_to_the_robot_files_total() {
    let robot = HexapodModel::default_robot();
    // by hand: six legs of 60 + 80 + 40 g (models/hexabot.toml), the whole robot 1.5 kg
    let legs = 6.0 * (0.060 + 0.080 + 0.040);
    assert!((legs_mass(&robot) - legs).abs() < MASS_TOL_KG);
    assert!((body_inertial(&robot).mass() - (1.5 - legs)).abs() < MASS_TOL_KG);
    let total: f64 = urdf().links.iter().map(|l| l.inertial.mass.value).sum();
    assert!((total - 1.5).abs() < MASS_TOL_KG, "URDF total {total} kg");
}

#[test]
fn body_centre_of_mass_is_what_the_legs_leave_of_the_files_point() {
    // by hand, standing: every link's centre of mass height above the hip plane from the
    // closed forms (a coxa frame r0 up; femur and tibia in the leg's vertical plane), the
    // body's own share (M·0 − Σ m_i z_i) / m_body; x and y cancel by the left-right and
    // front-rear symmetry of the mounts.
    let robot = HexapodModel::default_robot();
    let q = robot.standing_state().q[LegId::LeftMiddle];
    let (r0, l2) = (0.020, 0.090);
    let z_coxa = r0;
    let z_femur = r0 + 0.045 * q.y.sin();
    let z_tibia = r0 + l2 * q.y.sin() + 0.070 * (q.y + q.z).sin();
    let legs_moment = 6.0 * (0.060 * z_coxa + 0.080 * z_femur + 0.040 * z_tibia);
    let m_body = 1.5 - 1.08;
    let want = Vector3::new(0.0, 0.0, -legs_moment / m_body);
    let got = body_inertial(&robot).com();
    assert!((got - want).amax() < 1e-12, "{got} vs {want}");
}

#[test]
fn robot_mjcf_has_the_free_base_18_servos_the_floor_and_its_pairs() {
    let robot = HexapodModel::default_robot();
    let count = |t: &str, s: &str| t.matches(s).count();
    let text = robot_mjcf(&robot, &RobotExport::default()).unwrap();
    assert_eq!(count(&text, "<freejoint "), 1);
    assert_eq!(count(&text, "<joint "), 18);
    assert_eq!(count(&text, "<position "), 18);
    assert_eq!(count(&text, r#"type="plane""#), 1);
    assert_eq!(count(&text, "<pair "), 6 + 1, "six feet and the body");
    for id in LegId::ALL {
        for j in JOINTS {
            let name = format!("{id}_{j}");
            assert_eq!(count(&text, &format!(r#"<joint name="{name}" "#)), 1);
            assert_eq!(count(&text, &format!(r#"joint="{name}" "#)), 1, "one servo on {name}");
        }
        assert_eq!(count(&text, &format!(r#"geom1="{id}_foot" geom2="floor""#)), 1);
    }
    let all = RobotExport {
        link_contacts: true,
        ..RobotExport::default()
    };
    let text = robot_mjcf(&robot, &all).unwrap();
    assert_eq!(count(&text, "<pair "), 6 + 1 + 18, "and every link");
}

/// Every link's world pose by `k` from the URDF, keyed by link name.
fn k_link_poses(
    u: &urdf_rs::Robot,
    q: &[f64; 18],
    world_from_body: &nalgebra::IsometryMatrix3<f64>,
) -> Vec<(String, nalgebra::Matrix4<f64>)> {
    let chain: k::Chain<f64> = u.into();
    for (i, id) in LegId::ALL.iter().enumerate() {
        for (k, j) in JOINTS.iter().enumerate() {
            chain
                .find(&format!("{id}_{j}_joint"))
                .unwrap()
                .set_joint_position(q[3 * i + k])
                .unwrap();
        }
    }
    chain.update_transforms();
    u.joints
        .iter()
        .map(|j| {
            let t = chain.find(&j.name).unwrap().world_transform().unwrap();
            // k's nalgebra is another version: its matrix entries, column-major, into ours
            let t = nalgebra::Matrix4::from_iterator(t.to_homogeneous().iter().copied());
            (j.child.link.clone(), world_from_body.to_homogeneous() * t)
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn urdf_fk_and_centre_of_mass_through_k_equal_hexabots(
        unit in prop::array::uniform18(0.0..1.0f64),
        base in prop::array::uniform3(-1.0..1.0f64),
        rpy in prop::array::uniform3(-3.0..3.0f64),
    ) {
        let robot = HexapodModel::default_robot();
        let q: [f64; 18] = std::array::from_fn(|k| {
            let l = robot.leg(LegId::ALL[k / 3]).model.joint(k % 3).limits.unwrap();
            l.lower + unit[k] * (l.upper - l.lower)
        });
        let world_from_body = mount_pose(base, rpy);
        let state = HexapodState::from_joints(&robot, world_from_body, &q).unwrap();
        let u = urdf();
        let poses = k_link_poses(&u, &q, &world_from_body);
        let frames = leg_frames_in_world(&robot, &state).unwrap();
        for (id, leg) in robot.legs().iter() {
            let names = std::iter::once("base".to_string()).chain(leg.model.frames().iter().map(|f| f.name.clone()));
            for (name, pose) in names.zip(&frames[id]) {
                let (_, k_pose) = poses.iter().find(|(n, _)| *n == format!("{id}_{name}")).unwrap();
                let err = (k_pose - pose.to_homogeneous()).amax();
                prop_assert!(err < FK_TOL_M, "{id} {name}: {err:e}");
            }
        }
        // the centre of mass by hand over the URDF's links (k's poses)
        let mut moment = Vector3::zeros();
        let mut mass = 0.0;
        for link in &u.links {
            let m = link.inertial.mass.value;
            let c = Point3::from(Vector3::from(*link.inertial.origin.xyz));
            let world = match poses.iter().find(|(n, _)| *n == link.name) {
                Some((_, t)) => t.transform_point(&c),
                None => world_from_body * c, // the root, `body`
            };
            mass += m;
            moment += world.coords * m;
        }
        let got = centre_of_mass(&robot, &state).unwrap();
        prop_assert!((got.mass - mass).abs() < MASS_TOL_KG);
        prop_assert!((got.com_in_world - moment / mass).amax() < FK_TOL_M);
    }
}
