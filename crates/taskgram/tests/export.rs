//! `taskgram export RUN.mcap --csv DIR` on a real recording: a bundled
//! scenario is run and recorded every tick, exported, and the CSV files are
//! read back and checked against the run's own report (its per-tick samples
//! of the tool position and the world wrench, its trace) rather than
//! against the recording; then what is not a taskgram recording is refused.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn taskgram(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_taskgram"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// A CSV file: its header and its rows.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn read(path: &Path) -> Csv {
        let mut r =
            csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let header = r.headers().unwrap().iter().map(String::from).collect();
        let rows = r
            .records()
            .map(|rec| rec.unwrap().iter().map(String::from).collect())
            .collect();
        Csv { header, rows }
    }

    fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column `{name}` in {:?}", self.header))
    }

    fn f64(&self, row: &[String], name: &str) -> f64 {
        row[self.col(name)].parse().unwrap()
    }

    fn u64(&self, row: &[String], name: &str) -> u64 {
        row[self.col(name)].parse().unwrap()
    }

    fn ticks(&self) -> Vec<u64> {
        self.rows.iter().map(|r| self.u64(r, "tick")).collect()
    }
}

#[test]
fn a_recorded_run_exports_one_csv_per_signal_group_matching_its_report() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("run.mcap");
    let scenario = taskgram_exec::Scenario::load(&root().join("scenarios/paper-fig1/q-push.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut recorder = taskgram_record::McapRecorder::create(&mcap).unwrap();
    let opts = taskgram_exec::RunOptions {
        log_every: 1,
        keep_samples: true,
        ..Default::default()
    };
    let report = taskgram_exec::run(&scenario, &mut recorder, &opts).unwrap();
    drop(recorder);
    assert_eq!(report.recording_error, None);

    let out = dir.path().join("csv");
    let (code, stdout, stderr) = taskgram(&[
        "export",
        mcap.to_str().unwrap(),
        "--csv",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let read = |name: &str| Csv::read(&out.join(name));

    // Every logged tick: the start (tick 0) and each of the run's ticks.
    let every_tick: Vec<u64> = (0..=report.ticks).collect();
    let wrench = read("wrench.csv");
    let pose = read("tool_pose.csv");
    let joints = read("joints.csv");
    let active = read("active_tasks.csv");
    for (name, csv) in [
        ("wrench", &wrench),
        ("tool_pose", &pose),
        ("joints", &joints),
        ("active_tasks", &active),
    ] {
        assert_eq!(&csv.header[..2], ["tick", "time_secs"], "{name}");
        assert_eq!(csv.ticks(), every_tick, "{name}: one row per logged tick");
        assert!(
            stdout.contains(&format!("{name}.csv  {} rows", every_tick.len())),
            "{stdout}"
        );
    }
    assert_eq!(
        &wrench.header[2..],
        [
            "fx_sensor_n",
            "fy_sensor_n",
            "fz_sensor_n",
            "tx_sensor_nm",
            "ty_sensor_nm",
            "tz_sensor_nm",
            "fx_world_n",
            "fy_world_n",
            "fz_world_n",
            "tx_world_nm",
            "ty_world_nm",
            "tz_world_nm",
        ]
    );
    // Six joints of the arm: a position and a velocity column each.
    assert_eq!(joints.header.len(), 2 + 2 * 6, "{:?}", joints.header);
    assert!(
        joints.header[2].ends_with("_position_rad"),
        "{:?}",
        joints.header
    );
    assert!(
        joints.header[13].ends_with("_velocity_radps"),
        "{:?}",
        joints.header
    );

    // The run's own samples (one per tick after the start) against the
    // files, value for value: the tool position and the world wrench.
    assert_eq!(report.stats.samples.len() as u64, report.ticks);
    for (i, sample) in report.stats.samples.iter().enumerate() {
        let (p, w) = (&pose.rows[i + 1], &wrench.rows[i + 1]);
        assert_eq!(pose.f64(p, "time_secs"), sample.time_secs);
        assert_eq!(wrench.f64(w, "time_secs"), sample.time_secs);
        let position = ["x_world_m", "y_world_m", "z_world_m"].map(|c| pose.f64(p, c));
        assert_eq!(
            position,
            sample.tool_position,
            "tool position at tick {}",
            i + 1
        );
        let force = ["fx_world_n", "fy_world_n", "fz_world_n"].map(|c| wrench.f64(w, c));
        assert_eq!(force, sample.force_world_n, "world force at tick {}", i + 1);
    }
    let last = pose.rows.last().unwrap();
    let q = ["qx_world", "qy_world", "qz_world", "qw_world"].map(|c| pose.f64(last, c));
    let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!((norm - 1.0).abs() < 1e-9, "not a unit quaternion: {q:?}");

    // The events are the run's trace, tick for tick.
    let events = read("events.csv");
    let trace: Vec<(String, u64, f64)> = events
        .rows
        .iter()
        .filter(|r| r[events.col("kind")] != "timeout")
        .map(|r| {
            (
                r[events.col("event")].clone(),
                events.u64(r, "tick"),
                events.f64(r, "time_secs"),
            )
        })
        .collect();
    let expected: Vec<(String, u64, f64)> = report
        .events
        .iter()
        .map(|e| (e.label.clone(), e.tick, e.time_secs))
        .collect();
    assert_eq!(trace, expected);
    assert_eq!(
        trace.iter().map(|e| e.0.as_str()).collect::<Vec<_>>(),
        ["C_P", "G_P", "C_Q", "¬I_Q"]
    );

    // Q's invariant is broken in the tick of ¬I_Q: the predicate row of
    // that tick says it does not hold, with a negative margin.
    let broken = &report.events[3];
    let predicates = read("predicates.csv");
    let at_break: Vec<&Vec<String>> = predicates
        .rows
        .iter()
        .filter(|r| {
            predicates.u64(r, "tick") == broken.tick && r[predicates.col("role")] == "invariant"
        })
        .collect();
    assert!(
        !at_break.is_empty(),
        "no invariant monitored at tick {}",
        broken.tick
    );
    assert!(
        at_break
            .iter()
            .any(|r| r[predicates.col("holds")] == "false" && predicates.f64(r, "margin") < 0.0),
        "{at_break:?}"
    );

    // A servo command is logged only while its task runs: it was commanded
    // in the step of its tick, so its task ran at the tick before (it may
    // have ended in this one).
    let commands = read("servo_commands.csv");
    assert!(!commands.rows.is_empty());
    let running: BTreeSet<(u64, String)> = active
        .rows
        .iter()
        .flat_map(|r| {
            let tick = active.u64(r, "tick");
            r[active.col("tasks")]
                .split(' ')
                .map(move |t| (tick, t.to_string()))
                .collect::<Vec<_>>()
        })
        .collect();
    for r in &commands.rows {
        let (tick, task) = (commands.u64(r, "tick"), r[commands.col("task")].clone());
        assert!(
            tick > 0 && running.contains(&(tick - 1, task.clone())),
            "{task} commanded at tick {tick} but not running before"
        );
    }
}

#[test]
fn export_refuses_what_is_not_a_taskgram_recording() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("csv");
    let out = out.to_str().unwrap();

    // Not MCAP at all.
    let (code, stdout, stderr) =
        taskgram(&["export", "scenarios/paper-fig1/nominal.toml", "--csv", out]);
    assert_eq!(code, 2, "{stdout}{stderr}");
    assert!(
        stderr.contains(
            "error: `scenarios/paper-fig1/nominal.toml` is not an MCAP file (it does not begin \
             with MCAP's magic bytes)"
        ),
        "{stderr}"
    );

    // MCAP, but not ours: a channel of someone else's and no taskgram run.
    let foreign = dir.path().join("foreign.mcap");
    {
        let mut w = mcap::Writer::new(std::io::BufWriter::new(
            std::fs::File::create(&foreign).unwrap(),
        ))
        .unwrap();
        let channel = w
            .add_channel(0, "/camera/points", "json", &Default::default())
            .unwrap();
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: 0,
            log_time: 0,
            publish_time: 0,
        };
        w.write_to_known_channel(&header, b"{}").unwrap();
        w.finish().unwrap();
    }
    let (code, stdout, stderr) = taskgram(&["export", foreign.to_str().unwrap(), "--csv", out]);
    assert_eq!(code, 2, "{stdout}{stderr}");
    assert!(
        stderr.contains("holds no taskgram run (no `taskgram.run` metadata record)"),
        "{stderr}"
    );

    // A file that is not there.
    let (code, _, stderr) = taskgram(&["export", "no-such.mcap", "--csv", out]);
    assert_eq!(code, 2);
    assert!(stderr.contains("cannot open `no-such.mcap`"), "{stderr}");
    // Nothing was written for any of them.
    assert!(!Path::new(out).exists());
}
