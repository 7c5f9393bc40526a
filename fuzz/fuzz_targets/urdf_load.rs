//! Any bytes as a URDF file, loaded as the robot of a world (`Sim::new`, through
//! `taskgram-sim`'s URDF loading: xacro refusal, parsing, the tree check, the multibody) and
//! as a fixture (`FixtureSpec::load`): never a panic, only errors. The tool and sensor link
//! are the last `<link name="…">` of the text, so that a robot the loader accepts is built.

#![no_main]

use libfuzzer_sys::fuzz_target;
use taskgram_sim::{FixtureSpec, RobotSpec, Sim, WorldSpec};

/// The name of the last `<link name="…">`, or `tool`.
fn last_link(text: &str) -> String {
    text.rmatch_indices("<link name=\"")
        .next()
        .and_then(|(i, m)| text[i + m.len()..].split('"').next())
        .unwrap_or("tool")
        .to_string()
}

fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir().join(format!("taskgram-fuzz-urdf-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join("input.urdf");
    if std::fs::write(&path, data).is_err() {
        return;
    }
    let link = last_link(&String::from_utf8_lossy(data));
    let mut spec = WorldSpec::with_robot(RobotSpec {
        urdf: path.clone(),
        tool_link: link.clone(),
        sensor_link: link,
        ..RobotSpec::ur5e_probe()
    });
    spec.gravity = [0.0; 3];
    if let Ok(mut sim) = Sim::new(&spec, &dir) {
        // A few steps of what loaded: the multibody must at least step without panicking
        // outside the guarded physics step.
        for _ in 0..3 {
            if sim.try_step().is_err() {
                break;
            }
        }
    }
    let _ = FixtureSpec::new(&path, [0.0; 3]).load(&dir);
});
