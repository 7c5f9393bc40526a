//! Every bundled scenario's world builds: none starts with the robot inside itself or an
//! object (the simulator refuses that, E0422), none names a link or joint its URDF lacks.

use std::path::{Path, PathBuf};

use taskgram_exec::Scenario;

fn scenario_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("scenarios/ is readable")
        .map(|e| e.expect("entry").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            scenario_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "toml") {
            out.push(path);
        }
    }
}

#[test]
fn every_bundled_scenario_builds_its_world() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut files = Vec::new();
    scenario_files(&root, &mut files);
    let mut built = 0;
    let mut failures = Vec::new();
    for file in &files {
        // Files that are not scenarios (suite or coverage tables) fail to load as one; only
        // the world of those that do is at stake here.
        let Ok(scenario) = Scenario::load(file) else {
            continue;
        };
        match scenario.build_sim() {
            Ok(_) => built += 1,
            Err(e) => failures.push(format!("{}: {e:?}", file.display())),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(
        built >= 30,
        "only {built} of {} files built a world",
        files.len()
    );
}
