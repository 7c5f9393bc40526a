//! The harness the issue-5 scenario families share: run a family's scenarios,
//! check each realized trace against the predicted language and its
//! expectation, and check that together they cover the program's outcome points.
// Each test crate that includes this module uses only part of it.
#![allow(dead_code)]

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use taskgram_exec::{NoRecorder, RunReport, Scenario, run};

/// `scenarios/FAMILY/NAME.toml`.
pub fn scenario_path(family: &str, name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(family)
        .join(format!("{name}.toml"))
}

/// Loads and runs one scenario of a family (no recording).
pub fn run_scenario(family: &str, name: &str) -> (Scenario, RunReport) {
    let sc = Scenario::load(&scenario_path(family, name))
        .unwrap_or_else(|e| panic!("{family}/{name}: {e}"));
    let report = run(&sc, &mut NoRecorder, &Default::default()).expect("the simulation runs");
    (sc, report)
}

/// The tick of the first event labelled `label` in a run's trace.
pub fn tick_of(report: &RunReport, label: &str) -> u64 {
    report
        .events
        .iter()
        .find(|e| e.label == label)
        .unwrap_or_else(|| panic!("no {label} in {:?}", report.trace()))
        .tick
}

/// The realized trace is a member of the predicted language and meets the
/// scenario's expectation.
pub fn assert_member_and_expected(name: &str, report: &RunReport) {
    assert!(
        report.member,
        "{name}: {:?} is not a member: {:?}",
        report.trace(),
        report.defect
    );
    let e = report
        .expectation
        .as_ref()
        .expect("every scenario has an expectation");
    assert!(
        e.ok,
        "{name}: expected {}, got {:?}",
        e.expected,
        report.trace()
    );
}

/// Runs every scenario of the family, asserts each with
/// [`assert_member_and_expected`], and asserts that together they realize every
/// outcome point of the program except the `excused` ones (point, reason), each
/// of which must be a point of the program that no scenario realizes.
/// Returns the reports, in the order of `names`.
pub fn assert_family_covers_program(
    family: &str,
    names: &[&str],
    excused: &[(&str, &str)],
) -> Vec<RunReport> {
    let mut realized = BTreeSet::new();
    let mut predicted = BTreeSet::new();
    let mut reports = Vec::new();
    for name in names {
        let (sc, report) = run_scenario(family, name);
        assert_member_and_expected(name, &report);
        realized.insert(report.point.clone().expect("an outcome point"));
        predicted.extend(
            sc.analysis
                .points
                .iter()
                .map(|p| p.name(&sc.analysis.language)),
        );
        reports.push(report);
    }
    let excused_set: BTreeSet<String> = excused.iter().map(|(p, _)| (*p).to_string()).collect();
    for (p, _) in excused {
        assert!(
            predicted.contains(*p),
            "`{p}` is not a point of the program"
        );
        assert!(
            !realized.contains(*p),
            "`{p}` is realized now: drop it from the list"
        );
    }
    let missing: Vec<&String> = predicted
        .iter()
        .filter(|p| !realized.contains(*p) && !excused_set.contains(*p))
        .collect();
    assert!(
        missing.is_empty(),
        "outcome points no scenario realizes: {missing:?}"
    );
    reports
}

/// Runs one scenario of `family`, keeping what `sample` takes from each tick (given the run's
/// body names, the order of `TickSample::body_poses`; `None`: nothing this tick), and checks
/// that the realized trace is a member and equals the expectation.
pub fn track<T>(
    family: &str,
    name: &str,
    mut sample: impl FnMut(&[String], &taskgram_record::TickSample) -> Option<T>,
) -> (Scenario, RunReport, Vec<T>) {
    let sc = Scenario::load(&scenario_path(family, name)).expect("scenario loads");
    let mut samples = Vec::new();
    let mut on_tick = OnTick::new(|bodies: &[String], s: &taskgram_record::TickSample| {
        samples.extend(sample(bodies, s));
    });
    let report = run(&sc, &mut on_tick, &Default::default()).expect("the simulation runs");
    drop(on_tick);
    assert_member_and_expected(name, &report);
    (sc, report, samples)
}

/// The pose of body `name` in this tick's sample, if it is in the world.
pub fn body_pose<'s>(
    bodies: &[String],
    sample: &'s taskgram_record::TickSample,
    name: &str,
) -> Option<&'s taskgram_record::Pose> {
    let i = bodies.iter().position(|b| b == name)?;
    sample.body_poses.get(i)?.as_ref()
}

/// A recorder that hands every tick sample to a closure, with the names of the run's bodies
/// (the order of `TickSample::body_poses`): what the recording sinks receive, for tests to
/// assert on.
pub struct OnTick<F: FnMut(&[String], &taskgram_record::TickSample)> {
    bodies: Vec<String>,
    f: F,
}

impl<F: FnMut(&[String], &taskgram_record::TickSample)> OnTick<F> {
    pub fn new(f: F) -> Self {
        OnTick {
            bodies: Vec::new(),
            f,
        }
    }
}

impl<F: FnMut(&[String], &taskgram_record::TickSample)> taskgram_record::Recorder for OnTick<F> {
    fn begin(
        &mut self,
        header: &taskgram_record::RunHeader,
    ) -> Result<(), taskgram_record::RecordError> {
        self.bodies = header.bodies.iter().map(|b| b.name.clone()).collect();
        Ok(())
    }
    fn event(
        &mut self,
        _: &taskgram_record::EventRecord,
    ) -> Result<(), taskgram_record::RecordError> {
        Ok(())
    }
    fn tick(
        &mut self,
        sample: &taskgram_record::TickSample,
    ) -> Result<(), taskgram_record::RecordError> {
        (self.f)(&self.bodies, sample);
        Ok(())
    }
    fn finish(
        &mut self,
        _: &taskgram_record::RunSummary,
    ) -> Result<(), taskgram_record::RecordError> {
        Ok(())
    }
}
