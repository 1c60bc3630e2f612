//! Walking benchmarks on the default robot: `cargo bench -p hexabot --bench gait`.
//!
//! * `control_tick`: one whole control tick (gait phase, swing and stance targets, the
//!   resolved-rate step of 18 joints, support polygon and margin, feasibility checks);
//! * `walk_60s_tripod_1khz`: a whole 60 s tripod walk at 1 kHz (60 001 ticks);
//!   `walk_60s_bare_ticks` its ticks alone, `walk_60s_rate_only_ticks` the same with the
//!   legs on resolved rate alone (no Newton steps onto the footholds);
//! * peers in the same run: the tick's leg step through the closed forms against the
//!   generic DH product (`legs_step_*`), the 18-joint closed-form IK (the alternative way
//!   to drive the stance legs), and the monotone-chain hull against a naive O(n³) hull.
//!
//! The allocation profiler shows that a tick allocates nothing.

use divan::black_box;
use hexabot::control::resolved_rate::RateControl;
use hexabot::hexapod::body_trajectory::{BodyCommand, Scenario};
use hexabot::hexapod::gait::{Gait, GaitKind};
use hexabot::hexapod::support_polygon::SupportPolygon;
use hexabot::hexapod::walk::{leg_control, run, WalkParams, Walker};
use hexabot::{kinematics::fk, kinematics::jacobian, HexapodModel, LegId};
use nalgebra::{Matrix3, Vector2, Vector3};

#[global_allocator]
static ALLOC: divan::AllocProfiler = divan::AllocProfiler::system();

fn main() {
    divan::main();
}

fn forward(duration: f64) -> Scenario {
    Scenario::constant(
        BodyCommand {
            forward: 0.05,
            lateral: 0.01,
            yaw_rate: 0.05,
        },
        duration,
    )
    .unwrap()
}

#[divan::bench]
fn control_tick(b: divan::Bencher) {
    let robot = HexapodModel::default_robot();
    let scenario = forward(86_400.0); // the longest scenario the domain allows (a day): more ticks than a bench runs
    let params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.05);
    let mut walker = Walker::new(&robot, params, &scenario).unwrap();
    b.bench_local(|| black_box(walker.tick()).margin);
}

#[divan::bench(sample_count = 10, sample_size = 1)]
fn walk_60s_tripod_1khz(b: divan::Bencher) {
    let robot = HexapodModel::default_robot();
    let scenario = forward(60.0);
    let params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.05);
    b.bench(|| {
        let mut worst = f64::INFINITY;
        let r = run(&robot, params, black_box(&scenario), 0, |d| worst = worst.min(d.margin)).unwrap();
        (r.ticks, worst)
    });
}

/// `walk_60s_bare_ticks` with the legs on resolved rate alone, as the walk before exact
/// footholds ran them: a leg control equal to the default but for a joint-rate limit no
/// leg reaches, which turns the Newton steps onto the footholds off
/// (`Walker::with_leg_control`). The like-with-like peer of the old code's walk.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn walk_60s_rate_only_ticks(b: divan::Bencher) {
    let robot = HexapodModel::default_robot();
    let scenario = forward(60.0);
    let params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.05);
    const NEVER_REACHED: f64 = 1e6; // rad/s
    let control = RateControl {
        max_joint_rate: Some(NEVER_REACHED),
        ..leg_control(params.tick)
    };
    b.bench(|| {
        let mut walker = Walker::new(&robot, params, black_box(&scenario))
            .unwrap()
            .with_leg_control(control);
        let mut worst = f64::INFINITY;
        for _ in 0..60_001 {
            worst = worst.min(walker.tick().margin);
        }
        worst
    });
}

/// The configuration and target of every leg a little into a walk.
fn legs_and_targets() -> (HexapodModel, [Vector3<f64>; 6], [Vector3<f64>; 6]) {
    let robot = HexapodModel::default_robot();
    let s = robot.standing_state();
    let q = s.q.0.map(|q| q + Vector3::new(0.05, -0.03, 0.04));
    let targets = LegId::ALL.map(|id| robot.leg(id).geometry.foot_position(&s.q[id]));
    (robot, q, targets)
}

/// The tick's leg step, closed forms: FK and J in one pass, J⁻¹ Δx, for six legs.
#[divan::bench]
fn legs_step_closed_form(b: divan::Bencher) {
    let (robot, q, targets) = legs_and_targets();
    b.bench(|| {
        let mut out = [Vector3::zeros(); 6];
        for (i, id) in LegId::ALL.iter().enumerate() {
            let g = &robot.leg(*id).geometry;
            let (foot, jac) = g.foot_and_jacobian(black_box(&q[i]));
            out[i] = jac.try_inverse().unwrap_or_else(Matrix3::zeros) * (targets[i] - foot);
        }
        out
    });
}

/// Peer: the same step through the generic DH product (`fk::foot_position`,
/// `jacobian::position_jacobian` on a model without the closed-form structure).
#[divan::bench]
fn legs_step_generic_dh(b: divan::Bencher) {
    let (robot, q, targets) = legs_and_targets();
    // The default leg with an extra zero-length fixed row: same kinematics, no closed form.
    let mut spec = hexabot::model::seed_spec(0.02, 0.05, 0.09, 0.14);
    spec.frames.push(hexabot::DhFrame {
        name: "tip".into(),
        ..Default::default()
    });
    let generic = hexabot::LegModel::new(spec).unwrap();
    assert!(generic.geometry().is_none());
    let _ = &robot;
    b.bench(|| {
        let mut out = [Vector3::zeros(); 6];
        for i in 0..6 {
            let qi = black_box(&q[i]);
            let foot = fk::foot_position(&generic, qi.as_slice()).unwrap();
            let j = jacobian::position_jacobian(&generic, qi.as_slice()).unwrap();
            let jac = Matrix3::from_column_slice(j.as_slice());
            out[i] = jac.try_inverse().unwrap_or_else(Matrix3::zeros) * (targets[i] - foot);
        }
        out
    });
}

/// Alternative stance drive: 18-joint closed-form IK of the six foot targets.
#[divan::bench]
fn legs_analytic_ik(b: divan::Bencher) {
    let (robot, q, targets) = legs_and_targets();
    let limits = LegId::ALL.map(|id| hexabot::ik::limits3(&robot.leg(id).model));
    b.bench(|| {
        let mut out = [Vector3::zeros(); 6];
        for (i, id) in LegId::ALL.iter().enumerate() {
            let g = &robot.leg(*id).geometry;
            let set = hexabot::ik::solve_all(g, &limits[i], black_box(&targets[i]), q[i].x).unwrap();
            out[i] = set.nearest(&q[i]).q;
        }
        out
    });
}

fn feet() -> [Vector2<f64>; 6] {
    let robot = HexapodModel::default_robot();
    let s = robot.standing_state();
    let f = hexabot::hexapod::robot::feet_in_world(&robot, &s);
    f.0.map(|p| Vector2::new(p.x + 0.003, p.y - 0.002))
}

#[divan::bench]
fn support_polygon_monotone_chain(b: divan::Bencher) {
    let pts = feet();
    let c = Vector2::new(0.01, -0.02);
    b.bench(|| SupportPolygon::hull(black_box(&pts)).margin(black_box(&c)));
}

/// Peer: a naive hull (every ordered pair tested against every point, O(n³)) and the
/// margin as the signed distance to its edges.
#[divan::bench]
fn support_polygon_naive(b: divan::Bencher) {
    let pts = feet();
    let c = Vector2::new(0.01, -0.02);
    b.bench(|| {
        let p = black_box(&pts);
        let c = black_box(&c);
        let mut inside = true;
        let mut d = f64::INFINITY;
        for a in p {
            for bb in p {
                if a == bb {
                    continue;
                }
                let e = bb - a;
                if p.iter().all(|k| e.perp(&(k - a)) >= 0.0) {
                    inside &= e.perp(&(c - a)) >= 0.0;
                    let t = ((c - a).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
                    d = d.min((c - (a + e * t)).norm());
                }
            }
        }
        if inside {
            d
        } else {
            -d
        }
    });
}

/// The 60 s walk as bare ticks (no report, no sink): what `run` adds on top.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn walk_60s_bare_ticks(b: divan::Bencher) {
    let robot = HexapodModel::default_robot();
    let scenario = forward(60.0);
    let params = WalkParams::for_speed(Gait::of(GaitKind::Tripod), 0.05);
    b.bench(|| {
        let mut walker = Walker::new(&robot, params, black_box(&scenario)).unwrap();
        let mut worst = f64::INFINITY;
        for _ in 0..60_001 {
            worst = worst.min(walker.tick().margin);
        }
        worst
    });
}
