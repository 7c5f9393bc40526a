//! Wall time per simulated second of a figure-1 run on the vendor Panda with meshes, for each
//! robot `collision` (`hull`, `mesh`, `decomposition`), side by side: rounds of one run of
//! each, alternating, in one process (BENCHMARKS.md, issue 19).
//!
//! `TASKGRAM_PANDA_SHARE=…/cmeel.prefix/share cargo run --release -p taskgram-exec --example
//! collision_bench -- [ROUNDS]`
//!
//! The directory is the one `pip install example-robot-data` makes, holding
//! `example-robot-data/robots/panda_description/urdf/panda.urdf`; the scenario is written at
//! run time into a temporary directory, so no machine's path is in the repository. The world
//! is `scenarios/paper-fig1/nominal.toml`'s (table, wall, program) with the Panda at the
//! origin as `robots/README.md` sets it up.

use std::path::{Path, PathBuf};
use std::time::Instant;

use taskgram_exec::{NoRecorder, Scenario, run_with_sim};

const COLLISIONS: [&str; 3] = ["hull", "mesh", "decomposition"];

fn scenario_text(share: &Path, program: &Path, collision: &str) -> String {
    let urdf = share.join("example-robot-data/robots/panda_description/urdf/panda.urdf");
    format!(
        r#"program = "{program}"
[run]
max_sim_secs = 25
[world]
dt_secs = 0.001
[world.sensor]
lowpass_hz = 20
[world.robot]
urdf = "{urdf}"
package_paths = ["{share}"]
collision = "{collision}"
tool_link = "panda_hand_tcp"
sensor_link = "panda_hand"
initial_joints = {{ panda_joint2 = -0.3, panda_joint4 = -2.2, panda_joint6 = 2.0, panda_joint7 = 0.785, panda_finger_joint1 = 0.02 }}
[[world.objects]]
name = "table"
shape = {{ box = {{ size = [1.2, 1.2, 0.05] }} }}
position = [0.3, 0.0, -0.025]
[[world.objects]]
name = "wall"
shape = {{ box = {{ size = [0.05, 0.8, 0.06] }} }}
position = [0.625, 0.133, 0.03]
"#,
        program = program.display(),
        urdf = urdf.display(),
        share = share.display(),
    )
}

fn main() {
    let Some(share) = std::env::var_os("TASKGRAM_PANDA_SHARE").map(PathBuf::from) else {
        eprintln!("set TASKGRAM_PANDA_SHARE to the `share` directory holding example-robot-data");
        std::process::exit(2);
    };
    let rounds: usize = std::env::args()
        .nth(1)
        .map_or(3, |a| a.parse().expect("ROUNDS is a number"));
    let program =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-fig1/fig1.task");
    let dir = std::env::temp_dir().join(format!("taskgram-collision-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    println!("round collision     build_s  run_s  sim_s  wall_per_sim_s  trace");
    for round in 1..=rounds {
        for collision in COLLISIONS {
            let path = dir.join(format!("panda-{collision}.toml"));
            std::fs::write(&path, scenario_text(&share, &program, collision)).expect("write");
            let sc = Scenario::load(&path).unwrap_or_else(|e| panic!("{collision}: {e:?}"));
            // Building the world (loading the meshes, V-HACD for a decomposition) is timed
            // apart from running it.
            let start = Instant::now();
            let sim = sc
                .build_sim()
                .unwrap_or_else(|e| panic!("{collision}: {e:?}"));
            let build_s = start.elapsed().as_secs_f64();
            let start = Instant::now();
            let report = run_with_sim(&sc, sim, &mut NoRecorder, &Default::default());
            let run_s = start.elapsed().as_secs_f64();
            let per_sim = run_s / report.sim_secs;
            println!(
                "{round:>5} {collision:<13} {build_s:>7.2} {run_s:>6.2} {:>6.2} {per_sim:>15.3}  {}",
                report.sim_secs,
                report.trace().join(" ")
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
