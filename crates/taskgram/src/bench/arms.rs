//! `arms`: the figure-1 task on the vendor arms of `scenarios/vendor-fig1/`, whole runs in
//! alternating rounds: the Panda as its scenario is now, and the Panda as it ran before issue
//! 19 (its collision meshes as triangle meshes, four solver substeps of one iteration, no SRDF),
//! side by side; the xArm7 and the UR5 as they are.

use std::io::Write;
use std::path::{Path, PathBuf};

use taskgram_exec::{NoRecorder, Scenario};

use super::table::Table;
use super::{BenchConfig, Target, edit_scenario, load, median, table_mut, timed_run, write_error};
use crate::InputError;

/// The vendor scenarios measured, under the programs directory.
const ARMS: [(&str, &str); 3] = [
    ("Panda", "vendor-fig1/panda-nominal.toml"),
    ("xArm7", "vendor-fig1/xarm7-nominal.toml"),
    ("UR5", "vendor-fig1/ur5-nominal.toml"),
];

/// The Panda's scenario as it ran before issue 19's speed work: link meshes as triangle meshes,
/// four substeps of one iteration (the old default), every pair of links tested.
fn before_issue_19(text: &str) -> Result<String, InputError> {
    edit_scenario(text, |doc| {
        let world = table_mut(doc, &["world"])?;
        world.insert("solver_iterations".into(), 4.into());
        world.insert("iterations_per_substep".into(), 1.into());
        let robot = table_mut(doc, &["world", "robot"])?;
        robot.insert("collision".into(), "mesh".into());
        robot.remove("srdf");
        Ok(())
    })
}

fn scenario(path: &Path, text: String) -> Result<Scenario, InputError> {
    Scenario::from_text(path, text)
        .map_err(|e| InputError::Other(format!("{}: {e}", path.display())))
}

pub(super) fn section(
    cfg: &BenchConfig,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<Vec<Target>, InputError> {
    let rounds = if cfg.quick { 1 } else { 5 };
    let mut runs: Vec<(String, &str, Scenario)> = Vec::new();
    for (i, (arm, file)) in ARMS.iter().enumerate() {
        let path: PathBuf = cfg.programs_dir.join(file);
        let sc = load(&path)?;
        if i == 0 {
            let before = scenario(&path, before_issue_19(&sc.text)?)?;
            runs.push((
                (*arm).to_string(),
                "before issue 19: meshes, 4 × 1 iterations, no SRDF",
                before,
            ));
        }
        runs.push(((*arm).to_string(), "as bundled", sc));
    }
    let mut walls = vec![Vec::new(); runs.len()];
    let mut first = Vec::new();
    for round in 0..rounds {
        for (i, (arm, setting, sc)) in runs.iter().enumerate() {
            let _ = writeln!(
                progress,
                "[arms] round {}/{rounds}: {arm}, {setting}",
                round + 1
            );
            let r = timed_run(sc, &mut NoRecorder, 0, false)?;
            walls[i].push(r.wall_secs);
            if round == 0 {
                let trace: Vec<String> = r.report.events.iter().map(|e| e.label.clone()).collect();
                first.push((r.sim_secs, trace.join(" "), r.report.passed()));
            }
        }
    }
    writeln!(
        out,
        "\n## arms: the figure-1 task on the vendor arms of scenarios/vendor-fig1 (whole runs, no recording, {rounds} alternating rounds)\n"
    )
    .map_err(write_error)?;
    let mut table = Table::start(
        out,
        &[
            "arm",
            "setting",
            "trace",
            "expected",
            "sim s",
            "wall s (median)",
            "real-time factor",
        ],
    )?;
    let mut factors = Vec::new();
    for (i, (arm, setting, _)) in runs.iter().enumerate() {
        let w = median(&mut walls[i]);
        let (sim_secs, trace, passed) = &first[i];
        factors.push(sim_secs / w);
        table.row([
            arm.clone(),
            (*setting).to_string(),
            trace.clone(),
            if *passed { "met" } else { "NOT met" }.to_string(),
            format!("{sim_secs:.3}"),
            format!("{w:.3}"),
            format!("{:.1}×", sim_secs / w),
        ])?;
    }
    // Rows 0 and 1 are the Panda before and now; per round, so that the ratio is side by side.
    let per_round: Vec<f64> = walls[0]
        .iter()
        .zip(&walls[1])
        .map(|(before, now)| before / now)
        .collect();
    let speedup = median(&mut per_round.clone());
    writeln!(
        out,
        "\nPanda, as bundled against before issue 19, per round: {} (median {speedup:.2}×)",
        per_round
            .iter()
            .map(|r| format!("{r:.2}×"))
            .collect::<Vec<_>>()
            .join(", ")
    )
    .map_err(write_error)?;
    Ok(vec![
        Target {
            what: "vendor Panda figure-1 real-time factor (median)".into(),
            measured: format!("{:.1}×", factors[1]),
            goal: "≥ 20× (issue 18)",
            met: factors[1] >= 20.0,
        },
        Target {
            what: "vendor Panda figure-1, as bundled against before issue 19 (median of rounds)"
                .into(),
            measured: format!("{speedup:.2}×"),
            goal: "≥ 3× (issue 19)",
            met: speedup >= 3.0,
        },
    ])
}
