//! `taskgram bench`: the end-to-end figures of `BENCHMARKS.md`, measured side by side in one
//! run and printed as Markdown tables ([`table::Table`]), one section per file:
//!
//! - [`tick`]: the bare rapier step of the figure-1 world against `Sim::step` (servo update,
//!   kinematics, sensing) and against the executor's whole tick, timed inside every real tick.
//! - [`record`]: the whole run with MCAP and rerun recording off and on, alternating runs.
//! - [`arms`]: the figure-1 task on the vendor arms, and the Panda against its setting before
//!   issue 19, alternating whole runs.
//! - [`solver`]: the real-time factor at the scenario's step for several solver iteration
//!   counts, with the contact quality during C_R (normal force mean and noise).
//! - [`analysis`]: the `traces` summary and `check` on generated programs of growing size, and
//!   `check` on traces of 100, 1,000 and 10,000 events of the bundled recursive programs.
//! - [`memory`]: the peak resident memory of a 60-simulated-second run of the figure-1 world
//!   with and without recording, each in a child process.
//!
//! The figures issues 18 and 19 set targets for are gathered at the end in one table,
//! `## targets`, each with the goal and whether this run met it.
//!
//! The sections edit scenarios as TOML tables ([`edit_scenario`]), never as lines of text. The
//! hooks they time the simulator with (`Sim::begin_step`, `Run::tick_with`, ...) exist only with
//! the `bench` feature of `taskgram-exec` and `taskgram-sim`, which this binary turns on.
//!
//! Wall-clock time is measured here only; nothing the runs compute depends on it.

mod analysis;
mod arms;
mod memory;
mod record;
mod solver;
mod table;
mod tick;

use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use taskgram_exec::{RunOptions, RunReport, Scenario};
use taskgram_record::Recorder;

use crate::InputError;
use crate::commands::run as run_cmd;

pub use analysis::walk_trace;
pub use memory::memory_child;

/// The sections, in the order they run.
pub const SECTIONS: [&str; 6] = ["tick", "record", "arms", "solver", "analysis", "memory"];

/// What `taskgram bench` was asked to measure.
#[derive(Debug, Clone)]
pub struct BenchConfig {
    /// The figure-1 scenario (its world, its program, its task `R`).
    pub scenario: PathBuf,
    /// Directory of the bundled scenarios, searched for recursive programs.
    pub programs_dir: PathBuf,
    /// Sections to run; empty: all.
    pub only: Vec<String>,
    /// Small sizes and single runs: checks that the suite works, measures little.
    pub quick: bool,
}

/// The task of figure 1 whose ticks the `tick` section measures (the compliant slide).
const SLIDE_TASK: &str = "R";

/// A figure with a target, as a section measured it.
struct Target {
    what: String,
    measured: String,
    goal: &'static str,
    met: bool,
}

/// A section: measures, writes its tables to `out` and its progress to `progress`, and returns
/// the figures it measured that have targets.
type Section = fn(&BenchConfig, &mut dyn Write, &mut dyn Write) -> Result<Vec<Target>, InputError>;

/// Runs the suite, tables to `out`, progress to `progress`.
pub fn run(
    cfg: &BenchConfig,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<(), InputError> {
    for s in &cfg.only {
        if !SECTIONS.contains(&s.as_str()) {
            return Err(InputError::Other(format!(
                "unknown bench section `{s}` (sections: {})",
                SECTIONS.join(", ")
            )));
        }
    }
    let wanted = |s: &str| cfg.only.is_empty() || cfg.only.iter().any(|o| o == s);
    writeln!(
        out,
        "taskgram bench{}: {} ({} build), {} CPUs, load average {}",
        if cfg.quick { " --quick" } else { "" },
        cfg.scenario.display(),
        if cfg!(debug_assertions) {
            "debug"
        } else {
            "release"
        },
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        load_average()
    )
    .map_err(write_error)?;
    let sections: [(&str, Section); 6] = [
        ("tick", tick::section),
        ("record", record::section),
        ("arms", arms::section),
        ("solver", solver::section),
        ("analysis", analysis::section),
        ("memory", memory::section),
    ];
    let mut targets = Vec::new();
    for (name, section) in sections {
        if wanted(name) {
            targets.extend(section(cfg, out, progress)?);
            out.flush().map_err(write_error)?;
        }
    }
    if !targets.is_empty() {
        writeln!(
            out,
            "\n## targets: what this run measured against issues 18 and 19\n"
        )
        .map_err(write_error)?;
        let mut table = table::Table::start(out, &["figure", "measured", "target", "met"])?;
        for t in targets {
            table.row([
                t.what,
                t.measured,
                t.goal.to_string(),
                if t.met { "met" } else { "**not met**" }.to_string(),
            ])?;
        }
    }
    writeln!(out, "\nload average at the end: {}", load_average()).map_err(write_error)?;
    Ok(())
}

// ----- shared by the sections -----

fn other(e: impl std::fmt::Display) -> InputError {
    InputError::Other(e.to_string())
}

fn write_error(e: io::Error) -> InputError {
    InputError::Other(format!("writing output: {e}"))
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

fn load(path: &Path) -> Result<Scenario, InputError> {
    Scenario::load(path).map_err(|e| InputError::Other(format!("{}: {e}", path.display())))
}

/// The scenario text `text` with `edit` applied to its TOML document (comments and layout
/// are not kept: the result is for loading, not for reading).
fn edit_scenario(
    text: &str,
    edit: impl FnOnce(&mut toml::Table) -> Result<(), String>,
) -> Result<String, InputError> {
    let mut doc: toml::Table = text.parse().map_err(other)?;
    edit(&mut doc).map_err(InputError::Other)?;
    toml::to_string(&doc).map_err(other)
}

/// The table at `path` (`["world", "robot"]`) of `doc`, which must exist.
fn table_mut<'t>(doc: &'t mut toml::Table, path: &[&str]) -> Result<&'t mut toml::Table, String> {
    let mut table = doc;
    for (i, key) in path.iter().enumerate() {
        table = table
            .get_mut(*key)
            .and_then(toml::Value::as_table_mut)
            .ok_or_else(|| format!("the scenario has no [{}] table", path[..=i].join(".")))?;
    }
    Ok(table)
}

fn median(xs: &mut [f64]) -> f64 {
    if xs.is_empty() {
        return f64::NAN;
    }
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}

fn micros(d: Duration) -> f64 {
    d.as_secs_f64() * 1e6
}

/// The median wall time of `reps` calls of `f`, µs.
fn time_median<T>(reps: usize, mut f: impl FnMut() -> T) -> f64 {
    let mut xs: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(f());
            micros(t.elapsed())
        })
        .collect();
    median(&mut xs)
}

/// A whole run of a scenario and its wall time.
struct TimedRun {
    wall_secs: f64,
    sim_secs: f64,
    report: RunReport,
}

fn timed_run(
    sc: &Scenario,
    recorder: &mut dyn Recorder,
    log_every: u64,
    keep_samples: bool,
) -> Result<TimedRun, InputError> {
    let sim = sc.build_sim().map_err(other)?;
    let opts = RunOptions {
        log_every,
        stop: None,
        keep_samples,
    };
    let f = run_cmd::execute(sc, sim, recorder, &opts);
    Ok(TimedRun {
        wall_secs: f.wall_secs,
        sim_secs: f.report.sim_secs,
        report: f.report,
    })
}

/// A scratch directory of this process for recordings and generated scenarios.
fn scratch_dir() -> Result<PathBuf, InputError> {
    let dir = std::env::temp_dir().join(format!("taskgram-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)
        .map_err(|e| InputError::Other(format!("{}: {e}", dir.display())))?;
    Ok(dir)
}

/// Files under `dir` (recursively) with extension `ext`.
/// The scenarios under `dir`, found as `taskgram test` finds them (a coverage file or other
/// TOML that is no scenario is left out), in name order; none when `dir` cannot be read.
fn bundled_scenarios(dir: &Path) -> Vec<PathBuf> {
    taskgram_suite::plan::discover(&[dir.to_path_buf()])
        .map(|found| found.scenarios)
        .unwrap_or_default()
}

fn bundled_files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(bundled_files(&p, ext));
        } else if p.extension().is_some_and(|x| x == ext) {
            out.push(p);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_scenario_sets_values_in_nested_tables_and_keeps_the_rest() {
        let text = "program = \"a.task\" # the program\n[world]\ndt_secs = 0.001\n\
                    [world.robot]\nurdf = \"r.urdf\"\n[[world.objects]]\nname = \"table\"\n\
                    shape = { box = { size = [1.2, 1.2, 0.05] } }\n";
        let edited = edit_scenario(text, |doc| {
            table_mut(doc, &["world"])?.insert("solver_iterations".into(), 8.into());
            table_mut(doc, &["world", "robot"])?.insert("urdf".into(), "/abs/r.urdf".into());
            Ok(())
        })
        .unwrap();
        let doc: toml::Table = edited.parse().unwrap();
        let mut expected: toml::Table = text.parse().unwrap();
        expected["world"]
            .as_table_mut()
            .unwrap()
            .insert("solver_iterations".into(), 8.into());
        expected["world"]["robot"]
            .as_table_mut()
            .unwrap()
            .insert("urdf".into(), "/abs/r.urdf".into());
        assert_eq!(doc, expected);
    }

    #[test]
    fn edit_scenario_names_a_missing_table() {
        let err = edit_scenario("[world]\n", |doc| {
            table_mut(doc, &["world", "robot"]).map(|_| ())
        })
        .unwrap_err();
        assert!(err.to_string().contains("no [world.robot] table"), "{err}");
    }
}
