//! Wall time per simulated second of the vendor Panda's figure-1 run
//! (`scenarios/vendor-fig1/panda-nominal.toml`: the URDF unchanged, its collision meshes) for
//! each robot `collision` (`hull`, `mesh`, `decomposition`), side by side: rounds of one run
//! of each, alternating, in one process (BENCHMARKS.md, issue 19).
//!
//! `cargo run --release -p taskgram-exec --example collision_bench -- [ROUNDS] [SCENARIO]`

use std::path::{Path, PathBuf};
use std::time::Instant;

use taskgram_exec::{NoRecorder, Scenario, run_with_sim};
use taskgram_sim::MeshCollision;

const COLLISIONS: [(&str, MeshCollision); 3] = [
    ("hull", MeshCollision::Hull),
    ("mesh", MeshCollision::Trimesh),
    ("decomposition", MeshCollision::Decomposition),
];

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .map_or(3, |a| a.parse().expect("ROUNDS is a number"));
    let path = std::env::args().nth(2).map_or_else(
        || {
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../scenarios/vendor-fig1/panda-nominal.toml")
        },
        PathBuf::from,
    );
    println!("round collision     build_s  run_s  sim_s  wall_per_sim_s  trace");
    for round in 1..=rounds {
        for (name, collision) in COLLISIONS {
            let mut sc = Scenario::load(&path).unwrap_or_else(|e| panic!("{name}: {e:?}"));
            sc.file.world.robot.collision = collision;
            // Building the world (loading the meshes, V-HACD for a decomposition) is timed
            // apart from running it.
            let start = Instant::now();
            let sim = sc.build_sim().unwrap_or_else(|e| panic!("{name}: {e:?}"));
            let build_s = start.elapsed().as_secs_f64();
            let start = Instant::now();
            let report = run_with_sim(&sc, sim, &mut NoRecorder, &Default::default());
            let run_s = start.elapsed().as_secs_f64();
            let per_sim = run_s / report.sim_secs;
            println!(
                "{round:>5} {name:<13} {build_s:>7.2} {run_s:>6.2} {:>6.2} {per_sim:>15.3}  {}",
                report.sim_secs,
                report.trace().join(" ")
            );
        }
    }
}
