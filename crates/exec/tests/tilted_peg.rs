//! Issue 14, the tilted-peg family (`scenarios/tilted-peg/`): a rigid peg held
//! 3° off the hole's axis. Inserted with torque compliance about x and y at its
//! tip (`compliant.task`) the walls turn it as it goes and it reaches the bottom;
//! inserted with the rotations held (`rigid.task`, otherwise the same program) it
//! wedges about 20 mm deep, as the geometry says. Every scenario's realized trace
//! is a member of its program's language and equals its expectation, and each
//! program's scenarios together realize all of its outcome points.

mod common;

use taskgram_exec::RunReport;
use taskgram_record::TickSample;

const FAMILY: &str = "tilted-peg";

/// The scenarios of `compliant.task`.
const COMPLIANT: &[&str] = &[
    "nominal",
    "push",
    "hole-off",
    "shallow",
    "approach-obstacle",
    "approach-unreachable",
];

/// The scenarios of `rigid.task`.
const RIGID: &[&str] = &[
    "rigid-jam",
    "rigid-upright",
    "rigid-push",
    "rigid-obstacle",
    "rigid-unreachable",
];

/// The hole's bottom (the base's top face) and top (the rims' top faces), m.
const HOLE_BOTTOM_Z: f64 = 0.02;
const HOLE_TOP_Z: f64 = 0.05;

/// The tool's tilt (the angle between its z axis and world −z, rad) and its
/// position, per tick.
#[derive(Default)]
struct ToolTrack {
    ticks: Vec<(u64, f64, [f64; 3])>,
}

fn tilt(s: &TickSample) -> f64 {
    // the z component of the tool's z axis, from the quaternion (x, y, z, w)
    let [x, y, _, _] = s.tool_pose.rotation_xyzw;
    let zz = 1.0 - 2.0 * (x * x + y * y);
    (-zz).clamp(-1.0, 1.0).acos()
}

fn run_tracked(name: &str) -> (RunReport, ToolTrack) {
    let (_, report, ticks) = common::track(FAMILY, name, |_, s: &TickSample| {
        Some((s.tick, tilt(s), s.tool_pose.translation))
    });
    (report, ToolTrack { ticks })
}

fn at(track: &ToolTrack, tick: u64) -> (f64, [f64; 3]) {
    let &(_, t, p) = track
        .ticks
        .iter()
        .find(|(k, _, _)| *k >= tick)
        .expect("a sample at or after the tick");
    (t, p)
}

const DEG: f64 = std::f64::consts::PI / 180.0;

#[test]
fn every_compliant_scenario_realizes_its_trace_and_together_they_cover_the_program() {
    common::assert_family_covers_program(FAMILY, COMPLIANT, &[]);
}

#[test]
fn every_rigid_scenario_realizes_its_trace_and_together_they_cover_the_program() {
    common::assert_family_covers_program(FAMILY, RIGID, &[]);
}

#[test]
fn with_torque_compliance_the_tilted_peg_turns_as_it_goes_and_reaches_the_bottom() {
    let (report, track) = run_tracked("nominal");
    let (start_tilt, _) = at(&track, common::tick_of(&report, "C_insert"));
    assert!(
        (start_tilt - 3.0 * DEG).abs() < 0.05 * DEG,
        "the peg starts 3° off: {:.3}°",
        start_tilt / DEG
    );
    let (end_tilt, end) = at(&track, common::tick_of(&report, "G_insert"));
    // 3° off, a 30 mm peg fits the 31 mm hole only about 21 mm below the
    // chamfer; at the bottom, 30 mm deep, 1.9° is the most it can lean
    assert!(
        end_tilt < 2.0 * DEG && end_tilt > 0.5 * DEG,
        "the walls turned it about its tip to {:.3}°",
        end_tilt / DEG
    );
    // the tool point is the centre of the peg's face: within a millimetre of the bottom
    assert!(
        end[2] - HOLE_BOTTOM_Z < 0.001,
        "the face's centre at z = {:.4}",
        end[2]
    );
}

#[test]
fn with_the_rotations_held_the_same_peg_wedges_about_20_mm_deep() {
    let (report, track) = run_tracked("rigid-jam");
    let from = common::tick_of(&report, "C_insert");
    let tilts = track.ticks.iter().filter(|(k, _, _)| *k >= from);
    let (lo, hi) = tilts.fold((f64::MAX, f64::MIN), |(lo, hi), (_, t, _)| {
        (lo.min(*t), hi.max(*t))
    });
    assert!(
        lo > 2.9 * DEG && hi < 3.1 * DEG,
        "the held orientation stays 3° off: {:.3}°..{:.3}°",
        lo / DEG,
        hi / DEG
    );
    let deepest = track
        .ticks
        .iter()
        .filter(|(k, _, _)| *k >= from)
        .map(|(_, _, p)| p[2])
        .fold(f64::MAX, f64::min);
    // more than 20 mm below the top, and more than 3 mm above the bottom
    assert!(
        deepest < HOLE_TOP_Z - 0.020 && deepest > HOLE_BOTTOM_Z + 0.003,
        "the face's centre stopped at z = {deepest:.4}"
    );
}

#[test]
fn on_a_flat_plate_the_torque_compliant_peg_lays_its_face_flat() {
    let (report, track) = run_tracked("shallow");
    let (t, p) = track.ticks.last().map(|&(_, t, p)| (t, p)).unwrap();
    assert_eq!(
        report.point.as_deref(),
        Some("C_insert"),
        "it runs past its timeout"
    );
    assert!(t < 0.1 * DEG, "the face lies flat: {:.3}°", t / DEG);
    assert!(
        (p[2] - (HOLE_BOTTOM_Z + 0.005)).abs() < 0.0005,
        "on the 5 mm plate: z = {:.4}",
        p[2]
    );
}
