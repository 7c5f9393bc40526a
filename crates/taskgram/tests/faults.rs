//! A run that goes wrong still ends well: a simulation that explodes is
//! caught within a tick and reported with that tick, Ctrl-C stops a run (or
//! a suite) at once, and in each case the partial result is printed and the
//! MCAP recording (or the suite's report) is finalized and reads back.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Send SIGINT, as Ctrl-C does, and wait (at most 20 s) for the child to exit.
fn interrupt(child: &mut std::process::Child) -> std::process::ExitStatus {
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let sent = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        if sent.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            panic!("the process did not stop within 20 s of Ctrl-C");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// `taskgram COMMAND tests/data/faults/long_run.toml OPTION PATH` (an hour-long run), with
/// its output piped.
fn spawn_on_long_run(command: &str, option: &str, path: &Path) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_taskgram"))
        .arg(command)
        .arg(repo().join("tests/data/faults/long_run.toml"))
        .arg(option)
        .arg(path)
        .env("NO_COLOR", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Ctrl-C: the child must exit with 1, without a panic; its stdout.
fn interrupt_and_expect_exit_1(mut child: std::process::Child) -> String {
    let status = interrupt(&mut child);
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(status.code(), Some(1), "{stdout}\n{stderr}");
    stdout
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("taskgram-faults-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn an_exploding_simulation_ends_the_run_at_its_tick_and_the_mcap_is_finalized() {
    let dir = scratch("diverge");
    let mcap = dir.join("run.mcap");
    let out = Command::new(env!("CARGO_BIN_EXE_taskgram"))
        .arg("run")
        .arg(repo().join("tests/data/faults/runaway_force.toml"))
        .args(["--format", "json", "--mcap"])
        .arg(&mcap)
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["end"], "diverged", "{report}");
    assert_eq!(report["outcome"], serde_json::Value::Null, "{report}");
    // The push starts with the step after t = 0.5 s (tick 500) and lasts a second: the
    // runaway is caught while it pushes, as a joint that turns too fast.
    let ticks = report["ticks"].as_u64().unwrap();
    assert!(
        (501..1500).contains(&ticks),
        "caught at tick {ticks}: {report}"
    );
    let message = report["message"].as_str().unwrap();
    assert!(
        message.starts_with(&format!("the simulation diverged at tick {ticks} "))
            && message.contains("rad/s"),
        "{message}"
    );
    let run = taskgram_record::read_trace(&mcap).unwrap();
    assert!(run.complete, "the MCAP was not finalized");
    let summary = run.summary.expect("a summary");
    assert_eq!(summary.outcome, "aborted");
    assert_eq!(summary.ticks, ticks);
    assert_eq!(summary.error.as_deref(), Some(message));
    // What happened before the push is all there.
    let labels: Vec<&str> = run.events.iter().map(|e| e.label.as_str()).collect();
    assert_eq!(labels.first(), Some(&"C_P"), "{labels:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A disk that fills up: the run still ends and reports its trace, but the
/// recording lost data, which the user is told of and which fails the run.
#[test]
#[cfg(target_os = "linux")]
fn a_recording_that_cannot_be_written_fails_a_run_that_otherwise_passed() {
    let out = Command::new(env!("CARGO_BIN_EXE_taskgram"))
        .arg("run")
        .arg(repo().join("scenarios/paper-fig1/nominal.toml"))
        .args(["--format", "json", "--mcap", "/dev/full"])
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["outcome"], "success", "{report}");
    assert_eq!(report["expected_ok"], true, "{report}");
    let error = report["recording_error"]
        .as_str()
        .expect("a recording error");
    assert!(error.contains("/dev/full"), "{error}");
    assert!(
        stderr.contains("warning: the recording is incomplete: "),
        "{stderr}"
    );
    assert_eq!(out.status.code(), Some(1), "{stderr}");
}

#[test]
fn ctrl_c_stops_a_run_prints_the_partial_result_and_finalizes_the_mcap() {
    let dir = scratch("interrupt");
    let mcap = dir.join("run.mcap");
    let child = spawn_on_long_run("run", "--mcap", &mcap);
    // The recording exists once the world is built and the run has begun.
    let start = Instant::now();
    while !mcap.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the run never started"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(1000));
    let stdout = interrupt_and_expect_exit_1(child);
    assert!(stdout.contains("end: interrupted"), "{stdout}");
    assert!(stdout.contains("C_wait"), "the partial trace: {stdout}");
    let run = taskgram_record::read_trace(&mcap).unwrap();
    assert!(run.complete, "the MCAP was not finalized");
    let summary = run.summary.expect("a summary");
    assert_eq!(summary.outcome, "aborted");
    assert_eq!(summary.error.as_deref(), Some("interrupted"));
    assert!(summary.sim_secs > 0.0 && summary.sim_secs < 3600.0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn ctrl_c_stops_a_suite_and_writes_its_partial_report() {
    let dir = scratch("interrupt-suite");
    let report = dir.join("report.json");
    let child = spawn_on_long_run("test", "--output", &report);
    std::thread::sleep(Duration::from_millis(1500));
    let stdout = interrupt_and_expect_exit_1(child);
    assert!(stdout.contains("interrupted"), "{stdout}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let run = &report["scenarios"][0];
    // Interrupted while running, or (on a slow machine) before it started.
    let message = run["message"].as_str().unwrap_or_default();
    assert!(
        run["end"] == "interrupted" || message.contains("interrupted"),
        "{run}"
    );
    assert_eq!(report["summary"]["failed"], 1, "{report}");
    let _ = std::fs::remove_dir_all(&dir);
}
