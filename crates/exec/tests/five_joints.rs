//! A five-joint arm (the SO-100) does figure 1: a move, a guarded compliant move down onto a
//! pad pressing with force, a compliant slide in x to a wall. The program gives laws for x, y
//! and z only; the controller does them first and holds the orientation as far as five joints
//! can (issue 19). With plain damped least squares over all six axes it stalled above the pad.

use std::path::{Path, PathBuf};
use taskgram_exec::{NoRecorder, RunEnd, RunReport, Scenario, run};

fn path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/so100")
        .join(name)
}

fn run_file(name: &str) -> RunReport {
    let sc = Scenario::load(&path(name)).unwrap_or_else(|e| panic!("{name}: {e:?}"));
    run(&sc, &mut NoRecorder, &Default::default()).expect("the simulation runs")
}

#[test]
fn the_so100_presses_onto_the_pad_and_slides_to_the_wall() {
    let r = run_file("fig1.toml");
    for e in &r.events {
        println!("{} at {:.3} s", e.label, e.time_secs);
    }
    let e = r.expectation.as_ref().expect("an expected trace");
    // G_Q: the jaw tip pressed on the pad with 2 N (low-passed) for 50 ms; G_R: it slid from
    // x = 0 to the wall's face at x = 0.03 and pressed on it with 1 N.
    assert!(
        e.ok,
        "expected {}, got {:?} ({:?})",
        e.expected,
        r.trace(),
        r.end
    );
    assert!(r.member);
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
