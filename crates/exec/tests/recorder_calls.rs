//! What the executor tells a recorder: one pose per header body, matched by
//! name also after a `remove` fault; and a recorder's failure reaches the
//! report without stopping the run.

use std::path::{Path, PathBuf};
use taskgram_exec::{NoRecorder, Scenario, run};
use taskgram_record::{EventRecord, RecordError, Recorder, RunHeader, RunSummary, TickSample};

fn scenario(name: &str) -> Scenario {
    let path: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/paper-fig1")
        .join(name);
    Scenario::load(&path).unwrap_or_else(|e| panic!("{name}: {e:?}"))
}

/// Keeps the header's body names and every tick's poses.
#[derive(Default)]
struct Keep {
    bodies: Vec<String>,
    ticks: Vec<TickSample>,
    /// Fail on this logged tick, and on every one after it.
    fail_from: Option<usize>,
}

impl Recorder for Keep {
    fn begin(&mut self, header: &RunHeader) -> Result<(), RecordError> {
        self.bodies = header.bodies.iter().map(|b| b.name.clone()).collect();
        Ok(())
    }
    fn event(&mut self, _: &EventRecord) -> Result<(), RecordError> {
        Ok(())
    }
    fn tick(&mut self, sample: &TickSample) -> Result<(), RecordError> {
        self.ticks.push(sample.clone());
        match self.fail_from {
            Some(n) if self.ticks.len() > n => Err(RecordError::Other("disk full".to_owned())),
            _ => Ok(()),
        }
    }
    fn finish(&mut self, _: &RunSummary) -> Result<(), RecordError> {
        Ok(())
    }
}

/// Regression: after the wall was removed, the sim listed one body fewer and
/// every later pose was shifted onto the wrong name (the rerun sink then
/// failed every batch).
#[test]
fn a_removed_object_keeps_the_other_poses_matched_to_their_names() {
    let sc = scenario("r-no-wall.toml");
    let mut keep = Keep::default();
    let report = run(&sc, &mut keep, &Default::default()).expect("runs");
    assert_eq!(report.recording_error, None);
    let wall = keep
        .bodies
        .iter()
        .position(|b| b == "wall")
        .expect("a wall");
    let table = keep
        .bodies
        .iter()
        .position(|b| b == "table")
        .expect("a table");
    assert!(!keep.ticks.is_empty());
    for sample in &keep.ticks {
        assert_eq!(
            sample.body_poses.len(),
            keep.bodies.len(),
            "tick {}",
            sample.tick
        );
        // The first sample is the state the run starts from; the fault at t = 0 removes the
        // wall in the first tick, before its step.
        if sample.tick == 0 {
            assert!(
                sample.body_poses[wall].is_some(),
                "the wall before the fault"
            );
        } else {
            assert_eq!(sample.body_poses[wall], None, "removed at t = 0");
        }
        let table_m = sample.body_poses[table]
            .expect("the table stays")
            .translation;
        assert!(
            // rapier keeps f32 positions.
            (table_m[0] - 0.3).abs() < 1e-6 && (table_m[2] + 0.025).abs() < 1e-6,
            "the table's own pose, not a neighbour's: {table_m:?}"
        );
    }
}

#[test]
fn a_failing_recorder_is_reported_and_the_run_goes_on() {
    let sc = scenario("nominal.toml");
    let mut failing = Keep {
        fail_from: Some(100),
        ..Keep::default()
    };
    let report = run(&sc, &mut failing, &Default::default()).expect("runs");
    let unrecorded = run(&sc, &mut NoRecorder, &Default::default()).expect("runs");
    let error = report
        .recording_error
        .as_deref()
        .expect("the error is reported");
    assert!(error.contains("disk full"), "{error}");
    assert_eq!(report.trace(), unrecorded.trace(), "the run went on");
    assert_eq!(report.ticks, unrecorded.ticks);
    assert_eq!(unrecorded.recording_error, None);
}
