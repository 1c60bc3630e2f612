//! The user examples in `examples/` run as tests: each is compiled here as a module and
//! its `main` called, so a change that breaks a documented task fails the suite. Each
//! example checks its own property (FK round trip, no violation on the walk, servo
//! torques within the limit, the seed's singular crossing time).

#[path = "../examples/ik_branches.rs"]
mod ik_branches;
#[path = "../examples/seed_experiment.rs"]
mod seed_experiment;
#[path = "../examples/servo_run.rs"]
mod servo_run;
#[path = "../examples/tripod_walk.rs"]
mod tripod_walk;

#[test]
fn example_seed_experiment_runs() {
    seed_experiment::main();
}

#[test]
fn example_tripod_walk_runs() {
    tripod_walk::main();
}

#[test]
fn example_ik_branches_runs() {
    ik_branches::main();
}

#[test]
fn example_servo_run_runs() {
    servo_run::main();
}
