//! Issue 14, the screw family (`scenarios/screw/`): grip a square nut, then turn about the
//! tool's z with a torque limit until the nut, seated, resists beyond a threshold. The nut is
//! held to the world by a revolute joint with friction and a limit (its thread and its seat).
//! Every scenario's realized trace is a member of the predicted language and equals its
//! expectation; together they cover every outcome point of the program (see the family's
//! README). The nut seats at its limit, a seized one does not turn under the full torque, a
//! stripped one turns past its seat, and a rounded one stays put while the fingers slip.

mod common;

use taskgram_exec::RunReport;
use taskgram_record::TickSample;

const FAMILY: &str = "screw";

const SCENARIOS: &[&str] = &[
    "nominal",
    "nut-missing",
    "tab",
    "seized",
    "stripped",
    "rounded",
    "detach",
    "push",
];

/// Every outcome point is realized.
const NOT_REALIZED: &[(&str, &str)] = &[];

/// The nut's yaw (its turn about world z, rad) and the wrist's torque about world z at the
/// tool point (N·m), every tick.
#[derive(Default)]
struct NutTrack {
    samples: Vec<(u64, f64, f64)>,
}

fn yaw_of(q: [f64; 4]) -> f64 {
    let [x, y, z, w] = q;
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

fn run_tracked(name: &str) -> (RunReport, NutTrack) {
    let (_, report, samples) = common::track(FAMILY, name, |bodies, sample: &TickSample| {
        let nut = common::body_pose(bodies, sample, "nut")?;
        Some((
            sample.tick,
            yaw_of(nut.rotation_xyzw),
            sample.torque_world_nm[2],
        ))
    });
    (report, NutTrack { samples })
}

/// The largest turn of the nut from where it started, either way, rad.
fn largest_turn(track: &NutTrack) -> f64 {
    track
        .samples
        .iter()
        .map(|(_, yaw, _)| yaw.abs())
        .fold(0.0, f64::max)
}

#[test]
fn every_screw_scenario_realizes_its_expected_trace_and_together_they_cover_the_program() {
    common::assert_family_covers_program(FAMILY, SCENARIOS, NOT_REALIZED);
}

#[test]
fn the_nominal_nut_seats_after_its_run_of_one_radian() {
    let (report, track) = run_tracked("nominal");
    let seated = common::tick_of(&report, "G_turn");
    let (_, yaw, _) = track
        .samples
        .iter()
        .find(|(t, _, _)| *t == seated)
        .expect("a sample at G_turn");
    // Clockwise seen from above (a right-hand thread tightening), stopped by its seat.
    assert!((yaw + 1.0).abs() < 0.01, "the nut is at {yaw} rad");
}

#[test]
fn the_seized_nut_takes_the_whole_torque_and_does_not_turn() {
    let (_, track) = run_tracked("seized");
    assert!(
        largest_turn(&track) < 0.01,
        "it turned {} rad",
        largest_turn(&track)
    );
    // The wrist feels the torque limit: about world z, the nut pushes back on the tool with
    // the 0.4 N·m the law applies (world +z: the tool's z points down).
    let held = track
        .samples
        .iter()
        .map(|(_, _, tz)| *tz)
        .fold(0.0, f64::max);
    assert!(held > 0.38, "the wrist read at most {held} N·m");
}

#[test]
fn the_stripped_nut_turns_past_where_it_would_seat() {
    let (_, track) = run_tracked("stripped");
    assert!(
        largest_turn(&track) > 1.4,
        "it turned {} rad",
        largest_turn(&track)
    );
}

#[test]
fn the_rounded_nut_stays_put_while_the_fingers_slide_round_it() {
    let (_, track) = run_tracked("rounded");
    assert!(
        largest_turn(&track) < 0.01,
        "it turned {} rad",
        largest_turn(&track)
    );
}
