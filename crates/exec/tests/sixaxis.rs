//! Issue 14, six-axis compliance: rotation laws converge, torques are taken about the tool
//! point, the orientation signals and goal, and the task frames `world`, `tool`, `start` and
//! an object's, each on the simulated arm.

use std::path::{Path, PathBuf};

use taskgram_exec::{RunReport, Scenario, run};
use taskgram_record::{EventRecord, RecordError, Recorder, RunHeader, RunSummary, TickSample};
use taskgram_sim::nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// A scenario on the bundled probe over a table, with `program` as its program, written to a
/// directory of its own under the target's temporary directory.
fn probe_scenario(test: &str, program: &str, extra_toml: &str) -> Scenario {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("sixaxis-{test}"));
    std::fs::create_dir_all(&dir).unwrap();
    let robots: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    std::fs::write(dir.join("p.task"), program).unwrap();
    let toml = format!(
        r#"program = "p.task"
[run]
max_sim_secs = 10
[world]
dt_secs = 0.001
[world.robot]
urdf = "{}"
tool_link = "tcp"
sensor_link = "ft_sensor"
initial_joints = [0.0, -1.68, 2.17, -2.0608, -1.5707963, 0.0]
[[world.objects]]
name = "table"
shape = {{ box = {{ size = [1.2, 1.2, 0.05] }} }}
position = [0.3, 0.0, -0.025]
{extra_toml}
"#,
        robots.join("ur5e_probe/ur5e_probe.urdf").display()
    );
    let path = dir.join("s.toml");
    std::fs::write(&path, &toml).unwrap();
    Scenario::load(&path).unwrap_or_else(|e| panic!("{test}: {e:?}"))
}

/// Every logged tick.
#[derive(Default)]
struct Ticks(Vec<TickSample>);

impl Recorder for Ticks {
    fn begin(&mut self, _: &RunHeader) -> Result<(), RecordError> {
        Ok(())
    }
    fn event(&mut self, _: &EventRecord) -> Result<(), RecordError> {
        Ok(())
    }
    fn tick(&mut self, s: &TickSample) -> Result<(), RecordError> {
        self.0.push(s.clone());
        Ok(())
    }
    fn finish(&mut self, _: &RunSummary) -> Result<(), RecordError> {
        Ok(())
    }
}

fn rotation(s: &TickSample) -> UnitQuaternion<f64> {
    let [x, y, z, w] = s.tool_pose.rotation_xyzw;
    UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z))
}

fn run_ticks(sc: &Scenario) -> (RunReport, Vec<TickSample>) {
    let mut ticks = Ticks::default();
    let report = run(sc, &mut ticks, &Default::default()).expect("runs");
    (report, ticks.0)
}

/// The rotation from the first tick's orientation to `s`'s, as a rotation vector in world axes.
fn turned(first: &TickSample, s: &TickSample) -> Vector3<f64> {
    (rotation(s) * rotation(first).inverse()).scaled_axis()
}

/// `rx = offset(0.1)` in the world frame: the tool turns 0.1 rad about world x from where it
/// started and stays there; the commanded rate decays with the error (it used to command
/// `gain × 0.1` rad/s for as long as the task ran).
#[test]
fn rx_offset_ends_within_a_milliradian_of_its_target_and_the_commanded_rate_decays() {
    let sc = probe_scenario(
        "rx-offset",
        "task turn { control comply(rx = offset(0.1)) goal elapsed > 5 }\nmain turn\n",
        "",
    );
    let (report, ticks) = run_ticks(&sc);
    assert_eq!(report.trace(), ["C_turn", "G_turn"]);
    let first = &ticks[0];
    let rate = |s: &TickSample| s.commands.first().map_or(0.0, |c| c.angular_radps[0]);
    // Stays: every tick of the last second within 1 mrad of the target, about x only.
    for s in ticks.iter().filter(|s| s.time_secs >= 4.0) {
        let r = turned(first, s);
        assert!(
            (r.x - 0.1).abs() < 1e-3 && r.yz().norm() < 1e-4,
            "at {:.3} s turned {r:?}",
            s.time_secs
        );
    }
    let end = turned(first, ticks.last().unwrap());
    assert!((end.x - 0.1).abs() < 1e-3, "ends at {end:?}");
    // The commanded rate decays: after its first peak every second's largest is smaller
    // than the one before, and the last is under a hundredth of the first.
    let per_second: Vec<f64> = (0..5)
        .map(|k| {
            ticks
                .iter()
                .filter(|s| s.time_secs > f64::from(k) && s.time_secs <= f64::from(k + 1))
                .map(|s| rate(s).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    assert!(
        per_second.windows(2).all(|w| w[1] < w[0]),
        "largest commanded rate per second: {per_second:?}"
    );
    assert!(per_second[4] < 0.01 * per_second[0], "{per_second:?}");
}

/// The same law in the `tool` frame converges too: the frame turns with the tool, and the
/// rotation since the start has the same components in the tool's axes at every instant.
#[test]
fn ry_offset_in_the_moving_tool_frame_converges_about_the_tools_y() {
    let sc = probe_scenario(
        "ry-offset-tool",
        "task turn { control comply(ry = offset(-0.08), frame = tool) goal elapsed > 4 }\nmain turn\n",
        "",
    );
    let (report, ticks) = run_ticks(&sc);
    assert_eq!(report.trace(), ["C_turn", "G_turn"]);
    let (first, last) = (&ticks[0], ticks.last().unwrap());
    // In the start tool's axes (the same as the end tool's: the axis of the turn is fixed).
    let in_tool = rotation(first).inverse() * turned(first, last);
    assert!(
        (in_tool - Vector3::new(0.0, -0.08, 0.0)).norm() < 1e-3,
        "turned {in_tool:?} in the tool's axes"
    );
}

/// The probe pressed on the table with 20 N and dragged along it: friction pushes its tip (the
/// tool point, the bottom of the ball) sideways with about 10 N. With `rx` and `ry` torque
/// compliant the tool does not turn: about the tool point that force has no lever. (About the
/// sensor, 125 mm up, it is 1.25 N·m, which the torque law would have turned the tool by.)
///
/// A free push on the tool cannot show this on the simulated arm: its joint servos give way
/// under a sustained sideways force at the tool (about 7 mrad per N), whatever the laws say;
/// against the table the arm is propped up, as when figure 1's R slides.
#[test]
fn a_10_n_sideways_force_at_the_tip_does_not_turn_a_tool_torque_compliant_in_rx_and_ry() {
    let sc = probe_scenario(
        "tip-friction",
        "\
task above {
    control move_to(target = [0.5, 0.133, 0.01], gain = 3, max_speed = 0.15)
    goal    at(target = [0.5, 0.133, 0.01], tol = 0.002)
    timeout 4
}
task down {
    control comply(z = force(-20, q = 0.0005, max_speed = 0.02))
    goal    E against table(force = 18, dwell = 0.3)
    timeout 8
}
task drag {
    control comply(x = velocity(0.01), y = force(0), z = force(-20), rx = force(0), ry = force(0))
    goal    elapsed > 1.5
}
grammar g { start s  s -> C_above C_down C_drag }
",
        "[world.sensor]\nlowpass_hz = 20\n",
    );
    let (report, ticks) = run_ticks(&sc);
    assert_eq!(
        report.trace(),
        ["C_above", "G_above", "C_down", "G_down", "C_drag", "G_drag"]
    );
    let drag_from = report.events[4].time_secs;
    // Once the slide is under way (0.3 s in), to its end.
    let sliding: Vec<&TickSample> = ticks
        .iter()
        .filter(|s| s.time_secs > drag_from + 0.3)
        .collect();
    let from = sliding[0];
    let mut most: f64 = 0.0;
    for s in &sliding {
        // Friction drags the tip back against the motion: about 10 N along -x.
        assert!(
            (s.force_world_n[0] + 10.0).abs() < 2.0,
            "at {:.3} s fx = {}",
            s.time_secs,
            s.force_world_n[0]
        );
        // About the sensor the lever is there: |ty| near 1.25 N·m.
        assert!(s.torque_world_nm[1].abs() > 1.0, "{:?}", s.torque_world_nm);
        most = most.max(turned(from, s).norm());
    }
    assert!(most < 1e-3, "the tool turned {most} rad while dragged");
}
