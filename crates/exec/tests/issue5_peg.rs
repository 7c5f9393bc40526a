//! Issue 5, the peg-in-hole family (`scenarios/peg-in-hole/`): a composite
//! task `insert` (tactical) whose grammar is an approach, a guarded move to
//! the chamfer and a compliant insertion, all under the inherited invariant
//! `holding(peg)`. Every scenario's realized trace is a member of the
//! predicted language and equals its expectation; together they cover every
//! outcome point of the program except those listed in `NOT_REALIZED` (see the
//! family's README). The nominal insertion reaches the bottom of a hole 1 mm
//! wider than the peg, and so does the one of a block read from CAD (`cad.toml`); the box-built
//! hole read from a URDF fixture (`fixture-urdf.toml`) runs as the boxes written out do.

mod common;

use taskgram_exec::{Scenario, run};
use taskgram_record::TickSample;
use taskgram_sim::ShapeSpec;

const FAMILY: &str = "peg-in-hole";

const SCENARIOS: &[&str] = &[
    "nominal",
    "cad",
    "fixture-urdf",
    "offset",
    "detach",
    "jam",
    "no-fixture",
    "obstacle",
    "peg-missing",
    "push",
    "slippery",
    "unreachable",
];

/// Outcome points no scenario realizes, with the reason (also in the README).
const NOT_REALIZED: &[(&str, &str)] = &[
    (
        "¬G_insert",
        "cannot happen: `push_in` ends with the peg against the hole's bottom, and `insert`'s \
         goal (peg.z < 0.061) is evaluated in that tick; an upright peg with its tip on the \
         bottom has its centre at 0.06, and only one tilted by 4° or more would be above \
         0.061, which 1 mm of clearance in a 30 mm deep hole does not allow (2° at most)",
    ),
    (
        "C_chamfer",
        "cannot happen: the descent is velocity-controlled at 20 mm/s, so within 2 s it either \
         gets 19 mm down past the chamfer (its goal) or is stopped by something rigid, which it feels \
         as fz > 2 (also its goal)",
    ),
];

/// The hole's bottom (the base's top face), m.
const HOLE_BOTTOM_Z: f64 = 0.02;

/// The peg's position in every tick: (tick, peg centre, world frame).
#[derive(Default)]
struct PegTrack {
    positions: Vec<(u64, [f64; 3])>,
}

fn run_tracked(name: &str) -> (Scenario, taskgram_exec::RunReport, PegTrack) {
    let sc = Scenario::load(&common::scenario_path(FAMILY, name)).expect("scenario loads");
    let mut track = PegTrack::default();
    let mut on_tick = common::OnTick::new(|bodies: &[String], sample: &TickSample| {
        let peg = bodies.iter().position(|b| b == "peg");
        if let Some(p) = peg.and_then(|i| sample.body_poses.get(i)?.as_ref()) {
            track.positions.push((sample.tick, p.translation));
        }
    });
    let report = run(&sc, &mut on_tick, &Default::default()).expect("the simulation runs");
    drop(on_tick);
    common::assert_member_and_expected(name, &report);
    (sc, report, track)
}

fn box_size(sc: &Scenario, name: &str) -> ([f64; 3], [f64; 3]) {
    let o = sc
        .file
        .world
        .objects
        .iter()
        .find(|o| o.name == name)
        .unwrap_or_else(|| panic!("no {name}"));
    match o.shape {
        ShapeSpec::Box { size } => (size, o.position),
        _ => panic!("{name} is not a box"),
    }
}

fn peg_at(track: &PegTrack, tick: u64) -> [f64; 3] {
    track
        .positions
        .iter()
        .find(|(t, _)| *t == tick)
        .unwrap_or_else(|| panic!("no sample at tick {tick}"))
        .1
}

#[test]
fn every_peg_scenario_realizes_its_expected_trace_and_together_they_cover_the_program() {
    common::assert_family_covers_program(FAMILY, SCENARIOS, NOT_REALIZED);
}

#[test]
fn the_nominal_insertion_reaches_the_bottom_of_a_hole_1_mm_wider_than_the_peg() {
    let (sc, report, track) = run_tracked("nominal");
    // The clearance, from the world: the gap between the side walls' inner
    // faces, less the peg's diameter.
    let (left, left_at) = box_size(&sc, "hole_wall_left");
    let (right, right_at) = box_size(&sc, "hole_wall_right");
    let width = (left_at[1] - left[1] / 2.0) - (right_at[1] + right[1] / 2.0);
    let peg = sc
        .file
        .world
        .objects
        .iter()
        .find(|o| o.name == "peg")
        .unwrap();
    let (radius, height) = match peg.shape {
        ShapeSpec::Cylinder { radius, height } => (radius, height),
        _ => panic!("the peg is a cylinder"),
    };
    let clearance = width - 2.0 * radius;
    assert!(
        clearance > 0.0 && clearance <= 0.001 + 1e-9,
        "clearance {clearance} m"
    );
    // When the insertion ends, the peg's tip is at the hole's bottom (within
    // 0.3 mm: the contact's give under 10 N).
    let end = peg_at(&track, common::tick_of(&report, "G_insert"));
    let tip = end[2] - height / 2.0;
    assert!(
        (tip - HOLE_BOTTOM_Z).abs() < 0.0003,
        "the peg's tip ended at z = {tip}, the bottom is at {HOLE_BOTTOM_Z}"
    );
}

#[test]
fn the_cad_hole_takes_the_peg_to_the_bottom_as_the_box_built_one_does() {
    let (_, boxes, boxes_track) = run_tracked("nominal");
    let (sc, cad, cad_track) = run_tracked("cad");
    // One mesh object in place of the thirteen boxes, named as the program's `hole_base`.
    let hole = sc.file.world.objects.iter().find(|o| o.name == "hole_base");
    assert!(
        hole.is_some_and(|o| matches!(o.shape, ShapeSpec::Mesh(_))),
        "{hole:?}"
    );
    let end = peg_at(&cad_track, common::tick_of(&cad, "G_insert"));
    let tip = end[2] - 0.04;
    assert!(
        (tip - HOLE_BOTTOM_Z).abs() < 0.0003,
        "the peg's tip ended at z = {tip}, the CAD hole's bottom is at {HOLE_BOTTOM_Z}"
    );
    let boxes_end = peg_at(&boxes_track, common::tick_of(&boxes, "G_insert"));
    for e in &cad.events {
        let other = boxes.events.iter().find(|b| b.label == e.label);
        println!(
            "{:<12} cad {:>5} boxes {:>5}",
            e.label,
            e.tick,
            other.map_or(0, |b| b.tick)
        );
    }
    println!(
        "tip at G_insert: cad {tip:.5}, boxes {:.5}",
        boxes_end[2] - 0.04
    );
}

#[test]
fn the_hole_read_from_a_urdf_fixture_runs_as_the_same_boxes_written_as_objects() {
    let (boxes_sc, boxes, boxes_track) = run_tracked("nominal");
    let (sc, urdf, urdf_track) = run_tracked("fixture-urdf");
    // The fixture's thirteen links are thirteen objects named after them, where the boxes are.
    let objects = sc.file.world.fixtures[0].objects();
    assert_eq!(objects.len(), 13);
    for o in objects {
        let (size, position) = box_size(&boxes_sc, &o.name);
        let ShapeSpec::Box { size: s } = o.shape else {
            panic!("{} is not a box", o.name)
        };
        assert_eq!(s, size, "{}", o.name);
        for (a, b) in o.position.iter().zip(position) {
            assert!((a - b).abs() < 1e-12, "{o:?}");
        }
        assert_eq!(o.friction, Some(0.1));
    }
    // The same run: every event at the same tick, the peg where it was.
    let ticks = |r: &taskgram_exec::RunReport| -> Vec<(String, u64)> {
        r.events.iter().map(|e| (e.label.clone(), e.tick)).collect()
    };
    assert_eq!(ticks(&urdf), ticks(&boxes));
    let end = common::tick_of(&urdf, "G_insert");
    let (a, b) = (peg_at(&urdf_track, end), peg_at(&boxes_track, end));
    assert!((a[2] - b[2]).abs() < 1e-4, "urdf {a:?}, boxes {b:?}");
}

#[test]
fn the_detached_peg_breaks_the_inherited_invariant_inside_the_hole() {
    let (sc, report, track) = run_tracked("detach");
    // ¬I_insert comes during the insertion step, with the peg's tip already
    // below the hole's top (the fault is mid-insertion, not before it).
    let broke = common::tick_of(&report, "¬I_insert");
    assert!(common::tick_of(&report, "C_push_in") < broke);
    let (wall, wall_at) = box_size(&sc, "hole_wall_left");
    let (rim, rim_at) = box_size(&sc, "hole_rim_left");
    let top = (wall_at[2] + wall[2] / 2.0).max(rim_at[2] + rim[2] / 2.0);
    let peg = peg_at(&track, broke);
    let tip = peg[2] - 0.04;
    assert!(
        tip < top - 0.005,
        "the peg's tip was at z = {tip}, the hole's top at {top}"
    );
}

#[test]
fn the_jammed_peg_stays_on_top_of_the_wall() {
    let (_, report, track) = run_tracked("jam");
    // Pressing for the whole of `push_in`'s timeout gets the peg no deeper
    // than the top of the hole (z = 0.05): its tip stays above it.
    let start = common::tick_of(&report, "C_push_in");
    let lowest_tip = track
        .positions
        .iter()
        .filter(|(t, _)| *t >= start)
        .map(|(_, p)| p[2] - 0.04)
        .fold(f64::INFINITY, f64::min);
    assert!(
        lowest_tip > 0.049,
        "the peg's tip went down to {lowest_tip}"
    );
}

#[test]
fn the_greased_peg_is_squeezed_but_not_held_because_it_slid_in_the_fingers() {
    let (sc, report, track) = run_tracked("slippery");
    // At the end both fingers still squeeze the peg (more than twice the
    // 15 N `holding` asks of each finger): what fails is that the peg moved
    // in the hand, from where the fingers first gripped it down to the post.
    let last = report.stats.samples.last().expect("samples");
    let squeeze: f64 = last
        .contacts
        .iter()
        .filter(|(o, _)| o == "peg")
        .map(|(_, f)| f)
        .sum();
    assert!(
        squeeze > 30.0,
        "the fingers press on the peg with {squeeze} N"
    );
    let first = track.positions.first().expect("samples").1;
    let end = track.positions.last().expect("samples").1;
    let (post, post_at) = box_size(&sc, "post");
    assert!(
        first[2] - end[2] > 0.003,
        "the peg went from {first:?} to {end:?}"
    );
    assert!(
        (end[2] - 0.04 - (post_at[2] + post[2] / 2.0)).abs() < 0.0005,
        "the peg's tip should rest on the post: {end:?}"
    );
}
