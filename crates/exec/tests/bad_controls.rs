//! The bad inputs of issue 19's controller, from the corpus `tests/data/bad/scenario/` (which
//! `crates/taskgram/tests/bad_inputs.rs` runs through the binary): the loader or the world it
//! builds refuses them with the code, place and message their `# expect:` line gives.

use std::path::{Path, PathBuf};
use taskgram_exec::{LoadError, Scenario};

fn bad(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/bad/scenario")
        .join(name)
}

/// `(code, FILE:LINE:COL or LINE:COL, message)` of a scenario's `# expect:` line.
fn expectation(path: &Path) -> (String, String, String) {
    let text = std::fs::read_to_string(path).expect("the bad file is readable");
    let line = text
        .lines()
        .find_map(|l| l.strip_prefix("# expect: "))
        .expect("an expect line");
    let mut parts = line.splitn(3, ' ');
    let mut next = || parts.next().expect("code, place, message").to_string();
    (next(), next(), next())
}

/// Loads the scenario and builds its world; returns the one error's code, place and message.
fn refusal(path: &Path) -> (String, String, String) {
    let err = Scenario::load(path)
        .and_then(|sc| sc.build_sim().map(|_| ()))
        .expect_err("the scenario is refused");
    let LoadError::Diagnostics { file, diagnostics } = err else {
        panic!("not a diagnostic: {err}");
    };
    let d = &diagnostics[0];
    let before = &file.text[..d.span.start];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    let name = Path::new(&file.name)
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let place = if path
        .file_name()
        .is_some_and(|n| n.to_string_lossy() == name)
    {
        format!("{line}:{column}")
    } else {
        format!("{name}:{line}:{column}")
    };
    (d.code.to_string(), place, d.message.clone())
}

fn assert_refused_as_expected(name: &str) {
    let path = bad(name);
    let (code, place, message) = expectation(&path);
    let (got_code, got_place, got_message) = refusal(&path);
    assert_eq!(
        (got_code.as_str(), got_place.as_str()),
        (code.as_str(), place.as_str()),
        "{got_message}"
    );
    assert!(got_message.starts_with(&message), "{got_message}");
}

#[test]
fn free_given_to_a_strategy_without_axes_to_release_is_refused_at_its_place() {
    assert_refused_as_expected("free_outside_comply.toml");
}

#[test]
fn a_posture_of_the_wrong_length_is_refused_at_the_posture() {
    assert_refused_as_expected("robot_posture_wrong_length.toml");
}

#[test]
fn a_tool_mounted_on_no_link_or_named_like_one_is_refused_at_its_place() {
    assert_refused_as_expected("robot_tool_unknown_parent.toml");
    assert_refused_as_expected("robot_tool_name_taken.toml");
}

#[test]
fn a_mounted_tool_of_a_mesh_is_refused_at_its_shape() {
    assert_refused_as_expected("robot_tool_mesh_shape.toml");
}

#[test]
fn a_gripper_width_beyond_what_the_fingers_or_the_jaw_reach_is_refused_at_the_width() {
    assert_refused_as_expected("fingers_too_wide.toml");
    assert_refused_as_expected("jaw_too_wide.toml");
}
