//! The robot's mass: the body's own share of the whole-robot mass and centre of mass the
//! robot file gives, and the whole robot's centre of mass in any state.
//!
//! `BodySpec::mass` is the whole robot (body and legs) and `BodySpec::com_in_body` its
//! centre of mass at the standing pose, in the body frame. The legs' links carry their
//! own inertials, so the body's own part is what is left:
//!
//! - m_body = M − Σ m_i (every link of the six legs), which must be positive;
//! - c_body = (M·c − Σ m_i·c_i) / m_body, with c_i each link's centre of mass in the body
//!   frame at the standing joint angles, so that the whole robot standing has its centre
//!   of mass at c;
//! - I_body: a uniform box of mass m_body spanning the outline's bounding rectangle and
//!   `BodySpec::thickness`, I = m/12 · diag(ly² + lz², lx² + lz², lx² + ly²), about c_body.

use crate::hexapod::robot::{leg_frames_in_world, BodySpec, HexapodModel, HexapodState, RobotError};
use crate::model::Inertial;
use alloc::format;
use nalgebra::{IsometryMatrix3, Point3, Vector2, Vector3};

/// Mass of every link of the six legs together, kg.
///
/// ```
/// let robot = hexabot::HexapodModel::default_robot();
/// // six legs of 60 + 80 + 40 g
/// assert!((hexabot::hexapod::mass::legs_mass(&robot) - 1.08).abs() < 1e-12);
/// ```
pub fn legs_mass(model: &HexapodModel) -> f64 {
    model
        .legs()
        .0
        .iter()
        .flat_map(|leg| leg.model.frames().iter().filter_map(|f| f.inertial))
        .map(|i| i.mass())
        .sum()
}

/// The box of the body: its full extents (m) along the body's x, y, z and its centre
/// (the middle of the outline's bounding rectangle, on the hip plane z = 0).
pub fn body_box(body: &BodySpec) -> (Vector3<f64>, Vector3<f64>) {
    let lo = body
        .outline_in_body
        .iter()
        .fold(Vector2::repeat(f64::INFINITY), |a, p| a.inf(p));
    let hi = body
        .outline_in_body
        .iter()
        .fold(Vector2::repeat(f64::NEG_INFINITY), |a, p| a.sup(p));
    let extents = Vector3::new(hi.x - lo.x, hi.y - lo.y, body.thickness);
    let centre = Vector3::new((hi.x + lo.x) / 2.0, (hi.y + lo.y) / 2.0, 0.0);
    (extents, centre)
}

/// The body's own mass (kg), centre of mass (m, body frame) and inertia (kg·m², about its
/// centre of mass): the whole robot less its legs, as the module's text derives.
///
/// ```
/// use hexabot::hexapod::mass::{body_inertial, legs_mass};
/// let robot = hexabot::HexapodModel::default_robot();
/// let body = body_inertial(&robot);
/// assert!((body.mass() + legs_mass(&robot) - robot.body().mass).abs() < 1e-12);
/// ```
pub fn body_inertial(model: &HexapodModel) -> Inertial {
    body_share(model).expect("checked at construction")
}

/// [`body_inertial`], or why the spec leaves no positive mass for the body (checked once
/// by [`HexapodModel::new`]).
pub(crate) fn body_share(model: &HexapodModel) -> Result<Inertial, RobotError> {
    let body = model.body();
    let legs = legs_mass(model);
    let own = body.mass - legs;
    if own <= 0.0 {
        return Err(RobotError::LegsOutweighRobot { total: body.mass, legs });
    }
    // the legs' first moment Σ m_i c_i in the body frame, standing
    let standing = HexapodState {
        world_from_body: IsometryMatrix3::identity(),
        ..model.standing_state()
    };
    let (_, legs_moment) = legs_first_moment(model, &standing);
    let com = (body.com_in_body * body.mass - legs_moment) / own;
    let (extents, _) = body_box(body);
    let shape = Inertial::solid_box(own, extents, com).map_err(|e| RobotError::NonFinite {
        what: format!("body's own inertia ({e})"),
        value: own,
    })?;
    Inertial::new(own, com, shape.inertia_com()).map_err(|e| RobotError::NonFinite {
        what: format!("body's own inertia ({e})"),
        value: own,
    })
}

/// Σ m_i and Σ m_i·c_i (kg, kg·m, world frame) over every link of the six legs.
fn legs_first_moment(model: &HexapodModel, state: &HexapodState) -> (f64, Vector3<f64>) {
    let frames = leg_frames_in_world(model, state).expect("a valid state's joints are in the domain");
    let mut mass = 0.0;
    let mut moment = Vector3::zeros();
    for (id, leg) in model.legs().iter() {
        // frames[id][0] is the leg base; DH frame i (1-based) is frames[id][i]
        for (f, world_from_frame) in leg.model.frames().iter().zip(&frames[id][1..]) {
            if let Some(i) = f.inertial {
                mass += i.mass();
                moment += (world_from_frame * Point3::from(i.com())).coords * i.mass();
            }
        }
    }
    (mass, moment)
}

/// The whole robot's mass (kg) and centre of mass in the world (m) in a state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Total mass, kg (the robot file's `mass_kg`).
    pub mass: f64,
    /// Centre of mass in the world frame, m.
    pub com_in_world: Vector3<f64>,
}

/// The whole robot's mass and centre of mass in a state: the body's own share at
/// `world_from_body`, every link at its frame.
///
/// ```
/// use hexabot::hexapod::mass::centre_of_mass;
/// let robot = hexabot::HexapodModel::default_robot();
/// let standing = robot.standing_state();
/// let m = centre_of_mass(&robot, &standing).unwrap();
/// // standing, the whole robot's centre of mass is where the robot file puts it
/// let c = standing.world_from_body * nalgebra::Point3::from(robot.body().com_in_body);
/// assert!((m.com_in_world - c.coords).norm() < 1e-12);
/// ```
pub fn centre_of_mass(model: &HexapodModel, state: &HexapodState) -> Result<MassProperties, crate::model::ModelError> {
    for (id, leg) in model.legs().iter() {
        leg.model.check_joints(state.q[id].as_slice(), false)?;
    }
    let body = body_inertial(model);
    let (legs, legs_moment) = legs_first_moment(model, state);
    let body_com = (state.world_from_body * Point3::from(body.com())).coords;
    let mass = body.mass() + legs;
    Ok(MassProperties {
        mass,
        com_in_world: (body_com * body.mass() + legs_moment) / mass,
    })
}
