//! `record`: the whole figure-1 run with recording off and on, in alternating rounds, with the
//! sizes of the files written.

use std::io::Write;
use std::path::Path;

use taskgram_record::Fanout;

use super::table::Table;
use super::{BenchConfig, Target, load, median, scratch_dir, timed_run, write_error};
use crate::commands::run as run_cmd;
use crate::{Format, InputError};

/// The recording settings compared, by the options that select them (`None`: off).
pub(super) const VARIANTS: [(&str, Option<u64>); 3] = [
    ("off", None),
    ("`--mcap --rrd --log-every 10`", Some(10)),
    ("`--mcap --rrd --log-every 1`", Some(1)),
];

/// `123 KiB`, or `-` for no file.
fn kib(bytes: u64) -> String {
    if bytes == 0 {
        "-".to_string()
    } else {
        format!("{} KiB", bytes / 1024)
    }
}

pub(super) fn section(
    cfg: &BenchConfig,
    out: &mut dyn Write,
    progress: &mut dyn Write,
) -> Result<Vec<Target>, InputError> {
    let sc = load(&cfg.scenario)?;
    let dir = scratch_dir()?;
    // Nine: a run lasts a tenth of a second here, and this machine's speed moves by 1.5×
    // within minutes; the median of nine rounds' ratios moves less than that of five.
    let rounds = if cfg.quick { 1 } else { 9 };
    let mut walls = vec![Vec::new(); VARIANTS.len()];
    let mut sizes = vec![(0u64, 0u64); VARIANTS.len()];
    let mut sim_secs = 0.0;
    for round in 0..rounds {
        for (v, (name, log_every)) in VARIANTS.iter().enumerate() {
            let _ = writeln!(progress, "[record] round {}/{rounds}: {name}", round + 1);
            let r = match log_every {
                // As `taskgram run` without a sink: no tick is logged.
                None => timed_run(&sc, &mut Fanout::default(), 0, false)?,
                Some(n) => {
                    let rc = run_cmd::RunConfig {
                        scenario: sc.path.clone(),
                        format: Format::Json,
                        mcap: Some(dir.join("bench.mcap")),
                        rrd: Some(dir.join("bench.rrd")),
                        spawn: false,
                        log_every: *n,
                    };
                    let mut fan = run_cmd::recorders(&rc)?;
                    let r = timed_run(&sc, &mut fan, *n, false)?;
                    drop(fan);
                    let size = |p: &Path| std::fs::metadata(p).map_or(0, |m| m.len());
                    sizes[v] = (size(&dir.join("bench.mcap")), size(&dir.join("bench.rrd")));
                    r
                }
            };
            sim_secs = r.sim_secs;
            walls[v].push(r.wall_secs);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    writeln!(
        out,
        "\n## record: the whole run, recording off and on ({sim_secs:.3} s simulated, {rounds} alternating rounds)\n"
    )
    .map_err(write_error)?;
    let mut table = Table::start(
        out,
        &[
            "recording",
            "wall s (median)",
            "real-time factor",
            "ratio to off",
            "MCAP",
            ".rrd",
        ],
    )?;
    let base = median(&mut walls[0].clone());
    // Per round, the default recording against off in the same round: side by side.
    let mut per_round: Vec<f64> = walls[1]
        .iter()
        .zip(&walls[0])
        .map(|(on, off)| on / off)
        .collect();
    let default_ratio = median(&mut per_round);
    for (v, (name, _)) in VARIANTS.iter().enumerate() {
        let w = median(&mut walls[v]);
        let (m, r) = sizes[v];
        table.row([
            (*name).to_string(),
            format!("{w:.3}"),
            format!("{:.1}×", sim_secs / w),
            format!("{:.2}", w / base),
            kib(m),
            kib(r),
        ])?;
    }
    writeln!(
        out,
        "\nrecording at the default (`--log-every 10`) against off, median of the rounds' ratios: {default_ratio:.2}× (target: at most 1.1×)"
    )
    .map_err(write_error)?;
    let factor = sim_secs / base;
    Ok(vec![
        Target {
            what: format!("figure-1 real-time factor, no recording (median of {rounds} rounds)"),
            measured: format!("{factor:.1}×"),
            goal: "≥ 50× (issue 18)",
            met: factor >= 50.0,
        },
        Target {
            what: "recording at the default (`--mcap --rrd`, every 10th tick) over off".into(),
            measured: format!("{default_ratio:.2}×"),
            goal: "≤ 1.1× (issue 18)",
            met: default_ratio <= 1.1,
        },
    ])
}
