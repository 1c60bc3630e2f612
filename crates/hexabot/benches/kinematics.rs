//! Kinematics benchmarks on the default leg: `cargo bench -p hexabot --bench kinematics`.

use divan::black_box;
use hexabot::LegModel;
use nalgebra::Vector3;

fn main() {
    divan::main();
}

#[divan::bench]
fn foot_and_jacobian_closed_form(b: divan::Bencher) {
    let g = *LegModel::seed_default().geometry().expect("seed structure");
    let q = Vector3::new(0.5, 0.35, -1.9);
    b.bench(|| g.foot_and_jacobian(black_box(&q)));
}
