//! Run scenarios one after another in one process and print, for each, whether it passed, its
//! wall and simulated time and its realized trace (a tuning aid: the same trace for every
//! bundled scenario under a changed solver setting; under callgrind, the instructions a run
//! takes without the CLI's recording and reports). BENCHMARKS.md § solver settings.
//!
//! `cargo run --release -p taskgram-exec --example sweep -- [--as-run] SCENARIO...`
//!
//! By default every tick is logged (to no recorder) and its stats sample kept, as the suite's
//! runs do; `--as-run` runs as `taskgram run` without a sink does: no tick logged, no samples.
use std::path::Path;
use std::time::Instant;

fn main() {
    let (mut wall_total, mut sim_total, mut failed) = (0.0, 0.0, 0);
    let args: Vec<String> = std::env::args().skip(1).collect();
    let as_run = args.iter().any(|a| a == "--as-run");
    let opts = if as_run {
        taskgram_exec::RunOptions {
            log_every: 0,
            stop: None,
            keep_samples: false,
        }
    } else {
        taskgram_exec::RunOptions::default()
    };
    for arg in args.into_iter().filter(|a| a != "--as-run") {
        let sc = match taskgram_exec::Scenario::load(Path::new(&arg)) {
            Ok(sc) => sc,
            Err(e) => {
                println!("LOAD-ERROR {arg}: {e:?}");
                failed += 1;
                continue;
            }
        };
        let start = Instant::now();
        let report = match taskgram_exec::run(&sc, &mut taskgram_exec::NoRecorder, &opts) {
            Ok(r) => r,
            Err(e) => {
                println!("RUN-ERROR {arg}: {e:?}");
                failed += 1;
                continue;
            }
        };
        let wall = start.elapsed().as_secs_f64();
        wall_total += wall;
        sim_total += report.sim_secs;
        if !report.passed() {
            failed += 1;
        }
        println!(
            "{} {wall:6.3} {:6.2} {:>6.1}x {arg} {}",
            if report.passed() { "ok  " } else { "FAIL" },
            report.sim_secs,
            report.sim_secs / wall,
            report.trace().join(" ")
        );
    }
    println!("total wall {wall_total:.2} s, simulated {sim_total:.2} s, {failed} failed");
}
