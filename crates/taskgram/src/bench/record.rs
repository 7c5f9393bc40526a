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

/// Ticks a run of `ticks` logs at every `n`th: its start, then every `n`th tick.
fn logged_ticks(ticks: u64, n: u64) -> f64 {
    #[allow(clippy::cast_precision_loss)]
    let logged = (1 + ticks / n) as f64;
    logged
}

/// The extra wall time of recording as `a + b × logged ticks`, solved per round from the two
/// recorded variants against the unrecorded run of the same round: the medians of `a` (ms a
/// run) and `b` (µs a logged tick). `None` without rounds or with equal logging rates.
fn cost_split(walls: &[Vec<f64>], ticks: u64) -> Option<(f64, f64)> {
    let (Some(n1), Some(n2)) = (VARIANTS[1].1, VARIANTS[2].1) else {
        return None;
    };
    let (l1, l2) = (logged_ticks(ticks, n1), logged_ticks(ticks, n2));
    if walls[0].is_empty() || l1 == l2 {
        return None;
    }
    let (mut a, mut b): (Vec<f64>, Vec<f64>) = walls[0]
        .iter()
        .zip(&walls[1])
        .zip(&walls[2])
        .map(|((off, w1), w2)| {
            let per_tick = ((w2 - off) - (w1 - off)) / (l2 - l1);
            ((w1 - off) - per_tick * l1, per_tick)
        })
        .unzip();
    Some((median(&mut a) * 1e3, median(&mut b) * 1e6))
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
    let mut ticks = 0;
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
            ticks = r.report.ticks;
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
    // What recording costs a run and what it costs a logged tick, from the two logging rates
    // in the same rounds: the extra wall time of each is a + b × (the ticks it logged).
    if let Some((per_run_ms, per_tick_us)) = cost_split(&walls, ticks) {
        writeln!(
            out,
            "recording's cost, split by the two logging rates side by side: {per_run_ms:.1} ms a run (mostly closing the files: rerun's last chunks and footer, the MCAP summary; opening them is not timed) and {per_tick_us:.2} µs a logged tick"
        )
        .map_err(write_error)?;
    }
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

#[cfg(test)]
mod tests {
    use super::{cost_split, logged_ticks};

    #[test]
    fn the_cost_split_recovers_a_cost_per_run_and_per_logged_tick() {
        // 8,683 ticks log 869 at every 10th and 8,684 at every tick.
        assert_eq!(logged_ticks(8683, 10), 869.0);
        assert_eq!(logged_ticks(8683, 1), 8684.0);
        // Three rounds of a run that costs 12 ms a file and 4 µs a logged tick, on a machine
        // whose speed moves from round to round (the unrecorded run 0.10, 0.15, 0.12 s).
        let (a, b) = (0.012, 4e-6);
        let off = [0.10, 0.15, 0.12];
        let walls = vec![
            off.to_vec(),
            off.iter().map(|o| o + a + b * 869.0).collect(),
            off.iter().map(|o| o + a + b * 8684.0).collect(),
        ];
        let (per_run_ms, per_tick_us) = cost_split(&walls, 8683).unwrap();
        assert!((per_run_ms - 12.0).abs() < 1e-9, "{per_run_ms}");
        assert!((per_tick_us - 4.0).abs() < 1e-9, "{per_tick_us}");
        assert_eq!(cost_split(&[vec![], vec![], vec![]], 8683), None);
    }
}
