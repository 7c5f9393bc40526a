//! A five-joint arm (the vendor's SO-100, its URDF unchanged, a 5 mm ball mounted at the
//! fixed jaw's tip by `[world.robot.tool]`) does figure 1 (`scenarios/so100-fig1/`): a move, a
//! guarded compliant move down onto a pad pressing with force, a compliant slide in x to a
//! wall. The program gives laws for x, y and z only; the controller does them first and holds
//! the orientation as far as five joints can (issue 19). Started with the jaw 23° off the
//! vertical, plain damped least squares over all six axes never reached P's target.

use std::path::{Path, PathBuf};
use taskgram_exec::{NoRecorder, RunEnd, RunReport, Scenario, run};

fn path(name: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    match name.strip_prefix("family/") {
        Some(file) => root.join("scenarios/so100-fig1").join(file),
        None => root.join("tests/data/so100").join(name),
    }
}

fn run_file(name: &str) -> RunReport {
    let sc = Scenario::load(&path(name)).unwrap_or_else(|e| panic!("{name}: {e:?}"));
    run(&sc, &mut NoRecorder, &Default::default()).expect("the simulation runs")
}

fn assert_succeeds(file: &str) -> RunReport {
    let r = run_file(file);
    for e in &r.events {
        println!("{} at {:.3} s", e.label, e.time_secs);
    }
    let e = r.expectation.as_ref().expect("an expected trace");
    assert!(
        e.ok,
        "{file}: expected {}, got {:?} ({:?})",
        e.expected,
        r.trace(),
        r.end
    );
    assert!(r.member);
    r
}

#[test]
fn the_so100_presses_onto_the_pad_and_slides_to_the_wall() {
    // G_Q: the ball pressed on the pad with 2 N (low-passed) for 50 ms; G_R: it slid from
    // x = 0 to the wall's face at x = 0.03 and pressed on it with 1 N.
    let r = assert_succeeds("family/nominal.toml");
    let tool_z_at_touch = r
        .stats
        .samples
        .iter()
        .find(|s| s.time_secs >= common_time(&r, "G_Q"))
        .map(|s| s.tool_position[2])
        .expect("a sample at G_Q");
    // The ball's centre is its radius above the pad's top (z = 0) when it presses on it.
    assert!(
        (tool_z_at_touch - 0.005).abs() < 5e-4,
        "the ball's centre at {tool_z_at_touch} m"
    );
}

#[test]
fn started_with_the_jaw_tilted_the_so100_still_reaches_every_goal() {
    // Six held axes are more than five joints can do from here; the position comes first.
    assert_succeeds("family/tilted.toml");
}

fn common_time(r: &RunReport, label: &str) -> f64 {
    r.events
        .iter()
        .find(|e| e.label == label)
        .unwrap_or_else(|| panic!("no {label}"))
        .time_secs
}

#[test]
fn six_commanded_axes_for_five_joints_end_the_run_saying_which() {
    let r = run_file("six_axes.toml");
    let RunEnd::SimError(message) = &r.end else {
        panic!("not refused: {:?} {:?}", r.end, r.trace());
    };
    println!("{message}");
    assert_eq!(r.trace(), ["C_press"], "it ends as the servo starts");
    assert!(
        message.starts_with(
            "the arm cannot do what its task asks: `press` commands x, y, z, rx, ry, rz in the world frame, 6 independent tool motions, but at this configuration its 5 joints that move the tool give only 5 along them"
        ),
        "{message}"
    );
}
