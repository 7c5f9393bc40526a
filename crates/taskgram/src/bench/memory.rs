//! `memory`: the peak resident memory of a long run of the figure-1 world (P, Q, then
//! pressing on the table until the run's limit), recording off and on, each in a child process
//! (`taskgram bench --memory-child DIR`) so that one run's peak does not hide another's.

use std::io::Write;
use std::path::Path;

use taskgram_exec::{NoRecorder, Scenario};

use super::record::VARIANTS;
use super::table::Table;
use super::{
    BenchConfig, Target, edit_scenario, load, other, scratch_dir, table_mut, timed_run, write_error,
};
use crate::commands::run as run_cmd;
use crate::{Format, InputError};

/// A program that holds the probe pressed on the figure-1 table until the run's limit.
const HOLD_PROGRAM: &str = "\
task P {
    control   move_to(target = [0.50, 0.133, 0.01], gain = 3, max_speed = 0.15)
    goal      at(target = [0.50, 0.133, 0.01], tol = 0.002)
    invariant not contact()
    timeout   4
}
task Q {
    control   comply(x = force(0), y = force(0), z = force(-10, q = 0.0005, max_speed = 0.005))
    goal      E against table(force = 5, dwell = 0.05)
    invariant abs(fx) < 5 and abs(fy) < 5
    timeout   5
}
task H {
    // press on the table at 10 N; the goal never holds: the run ends at its limit
    control   comply(x = force(0), y = force(0), z = force(-10, q = 0.0002, max_speed = 0.01))
    goal      E against wall(force = 3)
    invariant abs(fx) < 20 and abs(fy) < 20
}
grammar hold {
    start h
    h -> C_P C_Q C_H
}
";

/// The figure-1 scenario with `HOLD_PROGRAM`, a run limit of `secs` and no expectation, its
/// robot's files (URDF, SRDF) made absolute so the text can live in a scratch directory.
fn hold_scenario(base: &Scenario, program: &Path, secs: f64) -> Result<String, InputError> {
    let absolute = |file: &Path| {
        let path = base.dir().join(file);
        path.canonicalize()
            .map_err(|e| InputError::Other(format!("{}: {e}", path.display())))
    };
    let robot = &base.file.world.robot;
    let urdf = absolute(&robot.urdf)?;
    let srdf = robot.srdf.as_deref().map(absolute).transpose()?;
    edit_scenario(&base.text, |doc| {
        doc.remove("expect");
        doc.insert("program".into(), program.display().to_string().into());
        doc.entry("run")
            .or_insert_with(|| toml::Table::new().into())
            .as_table_mut()
            .ok_or("the scenario's `run` is not a table")?
            .insert("max_sim_secs".into(), secs.into());
        let robot = table_mut(doc, &["world", "robot"])?;
        robot.insert("urdf".into(), urdf.display().to_string().into());
        if let Some(srdf) = &srdf {
            robot.insert("srdf".into(), srdf.display().to_string().into());
        }
        Ok(())
    })
}

/// This process's peak resident set (`VmHWM`), KiB; Linux only.
fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The child of the `memory` section: runs the hold scenario (recording to `dir` when
/// `log_every` is given) and prints `ticks sim_secs peak_kib mcap_bytes rrd_bytes trace`.
pub fn memory_child(
    scenario: &Path,
    dir: &Path,
    secs: f64,
    log_every: Option<u64>,
    out: &mut dyn Write,
) -> Result<(), InputError> {
    let base = load(scenario)?;
    let program = dir.join("hold.task");
    std::fs::write(&program, HOLD_PROGRAM).map_err(other)?;
    let path = dir.join("hold.toml");
    let text = hold_scenario(&base, &program, secs)?;
    std::fs::write(&path, &text).map_err(other)?;
    let sc = load(&path)?;
    let (mcap, rrd) = (dir.join("hold.mcap"), dir.join("hold.rrd"));
    let r = match log_every {
        None => timed_run(&sc, &mut NoRecorder, 0, false)?,
        Some(n) => {
            let rc = run_cmd::RunConfig {
                scenario: path.clone(),
                format: Format::Json,
                mcap: Some(mcap.clone()),
                rrd: Some(rrd.clone()),
                spawn: false,
                log_every: n,
            };
            let mut fan = run_cmd::recorders(&rc)?;
            let r = timed_run(&sc, &mut fan, n, false)?;
            drop(fan);
            r
        }
    };
    let size = |p: &Path| std::fs::metadata(p).map_or(0, |m| m.len());
    writeln!(
        out,
        "{} {} {} {} {} {}",
        r.report.ticks,
        r.sim_secs,
        peak_rss_kib().unwrap_or(0),
        size(&mcap),
        size(&rrd),
        r.report.trace().join(",")
    )
    .map_err(other)?;
    Ok(())
}

pub(super) fn section(
    cfg: &BenchConfig,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<Vec<Target>, InputError> {
    let secs = if cfg.quick { 2.0 } else { 60.0 };
    let exe = std::env::current_exe().map_err(other)?;
    let dir = scratch_dir()?;
    writeln!(
        out,
        "\n## memory: peak resident memory of a {secs}-simulated-second run (figure-1 world, P, Q, then pressing on the table until the limit), one child process each\n"
    )
    .map_err(write_error)?;
    let mut table = Table::start(
        out,
        &[
            "recording",
            "ticks",
            "peak RSS MiB",
            "MCAP",
            ".rrd",
            "trace",
        ],
    )?;
    for (name, log_every) in VARIANTS {
        let _ = writeln!(progress, "[memory] {secs} s run, recording {name}");
        let mut cmd = std::process::Command::new(&exe);
        cmd.arg("bench")
            .arg("--memory-child")
            .arg(&dir)
            .arg("--memory-secs")
            .arg(secs.to_string())
            .arg("--scenario")
            .arg(&cfg.scenario);
        if let Some(n) = log_every {
            cmd.arg("--memory-log-every").arg(n.to_string());
        }
        let o = cmd.output().map_err(other)?;
        if !o.status.success() {
            let _ = std::fs::remove_dir_all(&dir);
            return Err(InputError::Other(format!(
                "the memory child failed: {}",
                String::from_utf8_lossy(&o.stderr)
            )));
        }
        let line = String::from_utf8_lossy(&o.stdout).trim().to_string();
        let f: Vec<&str> = line.split_whitespace().collect();
        let num = |i: usize| {
            f.get(i)
                .and_then(|x| x.parse::<f64>().ok())
                .unwrap_or(f64::NAN)
        };
        let kib = |b: f64| {
            if b > 0.0 {
                format!("{:.0} KiB", b / 1024.0)
            } else {
                "-".into()
            }
        };
        table.row([
            name.to_string(),
            num(0).to_string(),
            format!("{:.1}", num(2) / 1024.0),
            kib(num(3)),
            kib(num(4)),
            f.get(5).copied().unwrap_or("").replace(',', " "),
        ])?;
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(Vec::new())
}
