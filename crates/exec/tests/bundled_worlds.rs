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

#[test]
fn a_scenario_keeps_fixed_links_apart_with_fuse_fixed_links_false() {
    // Figure 1's UR5e: its sensor housing and probe are fused into the last wrist link unless
    // the scenario says otherwise; the world builds either way.
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-fig1/nominal.toml");
    let text = std::fs::read_to_string(&path).expect("bundled scenario");
    let fused = Scenario::from_text(&path, text.clone()).expect("loads");
    assert!(
        fused.file.world.robot.fuse_fixed_links,
        "fusion is the default"
    );
    let unfused_text = text.replacen(
        "[world.robot]\n",
        "[world.robot]\nfuse_fixed_links = false\n",
        1,
    );
    let unfused = Scenario::from_text(&path, unfused_text).expect("loads");
    assert!(!unfused.file.world.robot.fuse_fixed_links);
    for scenario in [&fused, &unfused] {
        let sim = scenario.build_sim().expect("the world builds");
        let links: Vec<String> = sim.bodies().into_iter().map(|b| b.name).collect();
        assert!(links.iter().any(|l| l == "probe"), "{links:?}");
    }
}
