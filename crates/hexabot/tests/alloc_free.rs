//! The model API does not allocate: forward kinematics, Jacobians and the singularity
//! classification of a `LegModel` with up to `MAX_JOINTS` joints return fixed-capacity
//! values. A counting global allocator (per thread, so parallel tests do not disturb each
//! other) checks it for the report's leg (closed form), its generic twin (the DH product),
//! the six-joint arm of `models/arm6.toml` and a seven-joint chain; and `LegModel::new`
//! refuses a table beyond the capacity, naming it.

use hexabot::kinematics::singularity::{classify, Tolerance};
use hexabot::kinematics::{fk, jacobian};
use hexabot::model::leg::domain::{MAX_FRAMES, MAX_JOINTS};
use hexabot::{DhFrame, JointKind, LegModel, LegSpec, ModelError};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::f64::consts::FRAC_PI_2;

/// The system allocator, counting the allocations of the calling thread.
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    // `try_with`: a thread being torn down has no counter, and its allocations do not matter
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: every call forwards to `System` with the caller's arguments unchanged; the
// counter is a const-initialised thread-local `Cell` (no allocation, no destructor).
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        // SAFETY: the caller's contract for `alloc` is passed on unchanged.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count_one();
        // SAFETY: as above.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        // SAFETY: as above; `ptr` came from this allocator, that is from `System`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by this thread while `f` runs.
fn allocations_in<R>(f: impl FnOnce() -> R) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    let r = f();
    let after = ALLOCATIONS.with(Cell::get);
    std::hint::black_box(r);
    after - before
}

fn row(name: &str, joint: JointKind, d: f64, alpha: f64, r: f64) -> DhFrame {
    DhFrame {
        name: name.into(),
        joint,
        d,
        alpha,
        r,
        ..Default::default()
    }
}

/// The six-joint arm of `models/arm6.toml` (m, rad).
fn arm6() -> LegModel {
    let d = FRAC_PI_2 / 90.0;
    let rows = [
        ("waist", JointKind::Revolute, 0.0, 0.0, 0.0),
        ("shoulder", JointKind::Revolute, 0.0, -90.0 * d, 0.0),
        ("elbow", JointKind::Revolute, 0.4318, 0.0, 0.1491),
        ("wrist1", JointKind::Revolute, 0.0203, -90.0 * d, 0.4331),
        ("wrist2", JointKind::Revolute, 0.0, 90.0 * d, 0.0),
        ("wrist3", JointKind::Revolute, 0.0, -90.0 * d, 0.0),
        ("tool", JointKind::Fixed, 0.0, 0.0, 0.05625),
    ];
    let frames = rows.iter().map(|&(n, j, dd, a, r)| row(n, j, dd, a, r)).collect();
    LegModel::new(LegSpec {
        name: "arm6".into(),
        frames,
        ..Default::default()
    })
    .unwrap()
}

/// A chain of `joints` revolute joints (alternating twists, a prismatic one in the
/// middle) and `fixed` fixed rows at the end.
fn chain_spec(joints: usize, fixed: usize) -> LegSpec {
    let mut frames: Vec<DhFrame> = (0..joints)
        .map(|i| {
            let kind = if i == joints / 2 {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            };
            let alpha = if i % 2 == 0 { 0.0 } else { FRAC_PI_2 };
            row(&format!("j{}", i + 1), kind, 0.05, alpha, 0.01)
        })
        .collect();
    frames.extend((0..fixed).map(|i| row(&format!("tip{}", i + 1), JointKind::Fixed, 0.03, 0.0, 0.0)));
    LegSpec {
        name: "chain".into(),
        frames,
        ..Default::default()
    }
}

/// The seed leg with an extra fixed frame: no closed form, the generic DH product.
fn seed_generic() -> LegModel {
    let mut spec = hexabot::model::seed_spec(0.02, 0.05, 0.09, 0.14);
    spec.frames.push(row("tip", JointKind::Fixed, 0.0, 0.0, 0.0));
    let m = LegModel::new(spec).unwrap();
    assert!(m.geometry().is_none());
    m
}

/// Every model-API call on `model` at `q` succeeds without allocating.
fn assert_allocation_free(model: &LegModel, q: &[f64]) {
    let tol = Tolerance::default();
    let name = model.name();
    let calls: [(&str, &dyn Fn() -> bool); 6] = [
        ("frame_poses", &|| fk::frame_poses(model, q).is_ok()),
        ("foot_transform", &|| fk::foot_transform(model, q).is_ok()),
        ("foot_position", &|| fk::foot_position(model, q).is_ok()),
        ("geometric_jacobian", &|| jacobian::geometric_jacobian(model, q).is_ok()),
        ("position_jacobian", &|| jacobian::position_jacobian(model, q).is_ok()),
        ("classify", &|| classify(model, q, &tol).is_ok()),
    ];
    for (call, f) in calls {
        let mut ok = false;
        let n = allocations_in(|| ok = f());
        assert!(ok, "{call} on '{name}' failed");
        assert_eq!(n, 0, "{call} on '{name}' ({} joints) allocated {n} times", model.dof());
    }
}

#[test]
fn the_counting_allocator_sees_an_allocation() {
    // the test's own premise: a Vec does allocate, and is counted
    assert_eq!(allocations_in(|| vec![1.0f64; 8]), 1);
}

#[test]
fn three_joint_leg_closed_form_does_not_allocate() {
    assert_allocation_free(&LegModel::seed_default(), &[0.5, 0.35, -1.9]);
    // on a singular locus too (rank-deficient Jacobian)
    assert_allocation_free(&LegModel::seed_default(), &[0.5, 0.35, 0.0]);
}

#[test]
fn three_joint_leg_dh_product_does_not_allocate() {
    assert_allocation_free(&seed_generic(), &[0.5, 0.35, -1.9]);
}

#[test]
fn six_joint_arm_does_not_allocate() {
    assert_allocation_free(&arm6(), &[0.1, -0.4, 0.3, 0.7, -0.2, 0.5]);
}

#[test]
fn seven_joint_chain_at_capacity_does_not_allocate() {
    let m = LegModel::new(chain_spec(MAX_JOINTS, MAX_FRAMES - MAX_JOINTS)).unwrap();
    assert_eq!(m.dof(), MAX_JOINTS);
    assert_eq!(m.frames().len(), MAX_FRAMES);
    assert_allocation_free(&m, &[0.1, -0.4, 0.3, 0.02, -0.2, 0.5, 0.9]);
}

#[test]
fn models_beyond_the_capacity_are_refused_with_it() {
    let too_many_joints = LegModel::new(chain_spec(MAX_JOINTS + 1, 0));
    assert_eq!(
        too_many_joints,
        Err(ModelError::OverCapacity {
            frames: MAX_JOINTS + 1,
            joints: MAX_JOINTS + 1,
            max_frames: MAX_FRAMES,
            max_joints: MAX_JOINTS,
        })
    );
    let too_many_frames = LegModel::new(chain_spec(3, MAX_FRAMES - 2)).unwrap_err();
    assert!(matches!(too_many_frames, ModelError::OverCapacity { frames, .. } if frames == MAX_FRAMES + 1));
    let message = too_many_frames.to_string();
    assert!(
        message.contains(&format!("at most {MAX_FRAMES} frames and {MAX_JOINTS} joints")),
        "{message}"
    );
}
