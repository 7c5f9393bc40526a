//! `solver`: the real-time factor of the figure-1 run by solver iteration count, the contact
//! quality during the slide C_R, and which bundled scenarios still meet their expectation at
//! each setting.

use std::io::Write;
use std::path::PathBuf;

use taskgram_exec::run::StatSample;
use taskgram_exec::{
    DEFAULT_ITERATIONS_PER_SUBSTEP, DEFAULT_SOLVER_ITERATIONS, NoRecorder, RunReport, Scenario,
};

use super::table::Table;
use super::{
    BenchConfig, SLIDE_TASK, Target, bundled_scenarios, edit_scenario, load, median, table_mut,
    timed_run, write_error,
};
use crate::InputError;

/// The scenario's text with `solver_iterations` set in its `[world]` table.
fn with_solver_iterations(text: &str, n: usize) -> Result<String, InputError> {
    let n = i64::try_from(n).map_err(|e| InputError::Other(e.to_string()))?;
    edit_scenario(text, |doc| {
        table_mut(doc, &["world"])?.insert("solver_iterations".into(), n.into());
        Ok(())
    })
}

/// The normal force during the slide and the height of the tool point.
struct SlideForce {
    mean_n: f64,
    std_n: f64,
    peak_to_peak_n: f64,
    /// Mean height of the tool point (the table top is z = 0), m.
    tool_z_m: f64,
}

/// The z force during the slide, from the run's per-tick samples, after the first
/// `skip_secs` of the slide.
fn slide_force(r: &RunReport, skip_secs: f64) -> Option<SlideForce> {
    let start = r
        .stats
        .samples
        .iter()
        .find(|s| s.tasks.iter().any(|t| t == SLIDE_TASK))?
        .time_secs;
    let slide: Vec<&StatSample> = r
        .stats
        .samples
        .iter()
        .filter(|s| s.time_secs >= start + skip_secs && s.tasks.iter().any(|t| t == SLIDE_TASK))
        .collect();
    let fz: Vec<f64> = slide.iter().map(|s| s.force_world_n[2]).collect();
    let z = slide.iter().map(|s| s.tool_position[2]).sum::<f64>() / slide.len().max(1) as f64;
    if fz.is_empty() {
        return None;
    }
    let n = fz.len() as f64;
    let mean = fz.iter().sum::<f64>() / n;
    let var = fz.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / n;
    let lo = fz.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = fz.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some(SlideForce {
        mean_n: mean,
        std_n: var.sqrt(),
        peak_to_peak_n: hi - lo,
        tool_z_m: z,
    })
}

pub(super) fn section(
    cfg: &BenchConfig,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<Vec<Target>, InputError> {
    let base = load(&cfg.scenario)?;
    let iterations: &[usize] = if cfg.quick {
        &[DEFAULT_SOLVER_ITERATIONS]
    } else {
        &[1, 2, 4, 8, 12]
    };
    let rounds = if cfg.quick { 1 } else { 3 };
    let mut scenarios = Vec::new();
    for &n in iterations {
        let text = with_solver_iterations(&base.text, n)?;
        let sc = Scenario::from_text(&base.path, text)
            .map_err(|e| InputError::Other(format!("{}: {e}", base.path.display())))?;
        scenarios.push((n, sc));
    }
    let mut walls = vec![Vec::new(); scenarios.len()];
    let mut reports = Vec::new();
    for round in 0..rounds {
        for (i, (n, sc)) in scenarios.iter().enumerate() {
            let _ = writeln!(
                progress,
                "[solver] round {}/{rounds}: {n} iterations",
                round + 1
            );
            let r = timed_run(sc, &mut NoRecorder, 0, true)?;
            walls[i].push(r.wall_secs);
            if round == 0 {
                reports.push((r.sim_secs, r.report));
            }
        }
    }
    // Every bundled scenario at each setting: which still meet their expectation.
    let mut files: Vec<PathBuf> = bundled_scenarios(&cfg.programs_dir);
    if cfg.quick {
        files.truncate(2);
    }
    let mut bundled = Vec::new();
    for &n in iterations {
        let _ = writeln!(
            progress,
            "[solver] {} bundled scenarios at {n} iterations",
            files.len()
        );
        let (mut passed, mut failed) = (0usize, Vec::new());
        for f in &files {
            let Ok(sc) = Scenario::load(f) else { continue };
            let Ok(text) = with_solver_iterations(&sc.text, n) else {
                continue;
            };
            let Ok(sc) = Scenario::from_text(f, text) else {
                continue;
            };
            let r = timed_run(&sc, &mut NoRecorder, 0, false)?;
            if r.report.passed() {
                passed += 1;
            } else {
                failed.push(
                    f.strip_prefix(&cfg.programs_dir)
                        .unwrap_or(f)
                        .display()
                        .to_string(),
                );
            }
        }
        bundled.push((passed, failed));
    }
    writeln!(
        out,
        "\n## solver: real-time factor and contact quality by solver substeps ({}, dt = {} s, {} iterations per substep, no recording, {rounds} alternating rounds)\n",
        base.path.display(),
        base.file.world.dt_secs,
        base.file
            .world
            .iterations_per_substep
            .unwrap_or(DEFAULT_ITERATIONS_PER_SUBSTEP)
    )
    .map_err(write_error)?;
    let slide_fz_mean = format!("C_{SLIDE_TASK} fz mean N");
    let mut table = Table::start(
        out,
        &[
            "substeps (`solver_iterations`)",
            "trace",
            "expected",
            "sim s",
            "wall s (median)",
            "real-time factor",
            &slide_fz_mean,
            "fz std N",
            "fz peak-to-peak N",
            "tool z mm",
            "bundled scenarios passing",
        ],
    )?;
    for (i, (n, _)) in scenarios.iter().enumerate() {
        let w = median(&mut walls[i]);
        let (sim_secs, r) = &reports[i];
        let ok = r.expectation.as_ref().is_some_and(|e| e.ok);
        let force = slide_force(r, 0.5).map_or_else(
            || ["-".to_string(), "-".into(), "-".into(), "-".into()],
            |f| {
                [
                    format!("{:.2}", f.mean_n),
                    format!("{:.3}", f.std_n),
                    format!("{:.2}", f.peak_to_peak_n),
                    format!("{:.3}", f.tool_z_m * 1e3),
                ]
            },
        );
        let (passed, failed) = &bundled[i];
        let mut row = vec![
            format!(
                "{n}{}",
                if *n == DEFAULT_SOLVER_ITERATIONS {
                    " (default)"
                } else {
                    ""
                }
            ),
            r.trace().join(" "),
            (if ok { "met" } else { "missed" }).to_string(),
            format!("{sim_secs:.3}"),
            format!("{w:.3}"),
            format!("{:.1}×", sim_secs / w),
        ];
        row.extend(force);
        row.push(format!(
            "{passed}/{}{}",
            passed + failed.len(),
            if failed.is_empty() {
                String::new()
            } else {
                format!(" (failing: {})", failed.join(", "))
            }
        ));
        table.row(row)?;
    }
    writeln!(
        out,
        "\ntarget: at least 20× real time at the default; force and tool height (z of the tool point; the table top is z = 0) from 0.5 s into C_{SLIDE_TASK} to its end, the probe's meeting the wall included (a window that ends before the wall is quieter, BENCHMARKS.md § Solver settings); bundled scenarios: every scenario under {} run once at each setting",
        cfg.programs_dir.display()
    )
    .map_err(write_error)?;
    Ok(Vec::new())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn every_bundled_scenario_loads_with_its_solver_iterations_set() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
        let files = bundled_scenarios(&dir);
        assert!(files.len() > 10, "found {files:?}");
        for f in files {
            let sc = Scenario::load(&f).unwrap();
            let text = with_solver_iterations(&sc.text, 8).unwrap();
            let edited =
                Scenario::from_text(&f, text).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            assert_eq!(
                edited.file.world.solver_iterations,
                Some(8),
                "{}",
                f.display()
            );
            // Everything else (world, run, faults, expectation) reads back the same.
            let mut file = edited.file.clone();
            file.world.solver_iterations = sc.file.world.solver_iterations;
            assert_eq!(
                format!("{file:?}"),
                format!("{:?}", sc.file),
                "{}",
                f.display()
            );
        }
    }
}
