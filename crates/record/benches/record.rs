//! Recording cost: time per logged tick of each sink on the synthetic
//! 7-body sample, then file size per simulated second at 1 kHz with every
//! tick logged (`--log-every 1`) and every tenth (`--log-every 10`).
//!
//! Run with `cargo bench -p taskgram-record --bench record`.

use std::path::Path;

use criterion::{Criterion, criterion_group};
use taskgram_record::{McapRecorder, Recorder, RerunRecorder, synthetic};

const DT_SECS: f64 = 0.001;

fn per_tick(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("tempdir");
    let samples: Vec<_> = (0..1000)
        .map(|tick| synthetic::sample(tick, DT_SECS))
        .collect();
    let header = synthetic::header(DT_SECS);

    let mut sinks: Vec<(&str, Box<dyn Recorder>)> = vec![
        (
            "mcap",
            Box::new(McapRecorder::create(&dir.path().join("bench.mcap")).expect("mcap")),
        ),
        (
            "rerun",
            Box::new(
                RerunRecorder::create(&dir.path().join("bench.rrd"), "taskgram_bench")
                    .expect("rerun"),
            ),
        ),
    ];
    let mut group = c.benchmark_group("tick");
    for (name, sink) in &mut sinks {
        sink.begin(&header).expect("begin");
        let mut i = 0usize;
        group.bench_function(*name, |b| {
            b.iter(|| {
                let mut sample = samples[i % samples.len()].clone();
                // Keep time moving forward, as a run does.
                sample.tick = i as u64;
                sample.time_secs = i as f64 * DT_SECS;
                i += 1;
                sink.tick(&sample).expect("tick");
            });
        });
    }
    group.finish();
    for (_, sink) in &mut sinks {
        sink.finish(&synthetic::summary(0, DT_SECS))
            .expect("finish");
    }
}

/// Bytes of a 10 s run at 1 kHz, per simulated second.
fn bytes_per_sim_sec(path: &Path, recorder: &mut dyn Recorder, log_every: u64) -> f64 {
    const SECS: u64 = 10;
    let ticks = SECS * 1000;
    synthetic::drive(recorder, ticks, DT_SECS, log_every).expect("drive");
    recorder
        .finish(&synthetic::summary(ticks, DT_SECS))
        .expect("finish");
    std::fs::metadata(path).expect("size").len() as f64 / SECS as f64
}

fn file_sizes() {
    let dir = tempfile::tempdir().expect("tempdir");
    println!("file size per simulated second, 1 kHz, synthetic 7-body run:");
    for log_every in [1, 10] {
        let mcap_path = dir.path().join(format!("size-{log_every}.mcap"));
        let rrd_path = dir.path().join(format!("size-{log_every}.rrd"));
        let mcap = bytes_per_sim_sec(
            &mcap_path,
            &mut McapRecorder::create(&mcap_path).expect("mcap"),
            log_every,
        );
        let rrd = bytes_per_sim_sec(
            &rrd_path,
            &mut RerunRecorder::create(&rrd_path, "taskgram_bench").expect("rerun"),
            log_every,
        );
        println!(
            "  --log-every {log_every:>2}: mcap {:>8.1} KiB/s, rrd {:>8.1} KiB/s",
            mcap / 1024.0,
            rrd / 1024.0
        );
    }
}

criterion_group!(benches, per_tick);

fn main() {
    file_sizes();
    benches();
    Criterion::default().configure_from_args().final_summary();
}
