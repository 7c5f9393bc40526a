//! Cost of one physics step of the bundled arm pressing its probe on the table, alone and with
//! the simulator's servo update, kinematics (Jacobian, damped least squares) and F/T sensing.
//!
//! Run: `cargo bench -p taskgram-sim --features bench --bench step` (the `bench` feature
//! exposes `Sim::step_physics_only`).

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use taskgram_sim::nalgebra::Vector3;
use taskgram_sim::{Sim, WorldSpec};

/// The arm with its probe resting on the table at about 20 N, holding in Cartesian mode.
fn pressing_sim() -> Sim {
    let mut sim =
        Sim::new(&WorldSpec::ur5e_probe_over_table(), Path::new(".")).expect("bundled world");
    sim.command_tool_twist(Vector3::new(0.0, 0.0, -0.05), Vector3::zeros());
    while sim.wrench().force_world_n.z < 20.0 {
        sim.step();
        assert!(sim.time_secs() < 10.0, "never reached the table");
    }
    sim.hold();
    for _ in 0..500 {
        sim.step();
    }
    assert!(!sim.contacts().is_empty(), "still touching the table");
    sim
}

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step_touching_table");
    let mut physics = pressing_sim();
    group.bench_function("physics_only", |b| b.iter(|| physics.step_physics_only()));
    let mut full = pressing_sim();
    group.bench_function("with_sensing_and_kinematics", |b| b.iter(|| full.step()));
    group.finish();
    assert!(
        !full.contacts().is_empty(),
        "the measured steps were in contact"
    );
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
