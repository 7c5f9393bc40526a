//! `taskgram export RUN.mcap --csv DIR`: a recording's signals as one CSV
//! file per signal group, for users who plot with pandas or a spreadsheet.
//! The signals are read through the recording crate's MCAP reader
//! ([`taskgram_record::read_signals`]); this module only lays them out.
//!
//! Every file starts with `tick,time_secs` and a header row whose column
//! names carry their frame and unit (`fx_world_n`, `z_world_m`). Numbers are
//! written in Rust's shortest form that reads back to the same `f64`.

use crate::input::InputError;
use std::io::Write;
use std::path::{Path, PathBuf};
use taskgram_record::Signals;

/// `taskgram export --help`, after the options.
pub const EXPORT_HELP: &str = "Example:\n  \
taskgram run scenarios/paper-fig1/q-push.toml --mcap run.mcap --log-every 1\n  \
taskgram export run.mcap --csv run-csv/\n  \
python3 -c \"import pandas as pd; print(pd.read_csv('run-csv/wrench.csv').describe())\"\n\n\
Files (one row per logged tick unless said; every file begins with tick,time_secs):\n  \
wrench.csv          the wrist wrench in the sensor and the world frame (fx_sensor_n, ..., tz_world_nm)\n  \
joints.csv          each joint's <name>_position_rad, then each <name>_velocity_radps\n  \
tool_pose.csv       the tool frame in the world: x_world_m, y_world_m, z_world_m, qx, qy, qz, qw\n  \
servo_commands.csv  one row per running servo and tick: task, the commanded twist in the world frame\n  \
predicates.csv      one row per monitored predicate and tick: predicate, role, holds, margin\n                      \
(the margin is in the unit of the quantity the predicate compares; positive when it holds)\n  \
events.csv          one row per trace event: event, kind, subject, detail (timeout notes: kind timeout, no event)\n  \
active_tasks.csv    the tasks whose servos run, outermost first, separated by spaces\n\n\
Existing files of these names in DIR are replaced; DIR is created if needed.\n\
Exit status: 0; 2 for a file that is not a taskgram MCAP recording, or DIR that cannot be written.";

/// The files `export` writes, in the order it writes them.
pub const FILES: &[&str] = &[
    "wrench.csv",
    "joints.csv",
    "tool_pose.csv",
    "servo_commands.csv",
    "predicates.csv",
    "events.csv",
    "active_tasks.csv",
];

/// One CSV file: its header and rows, every field as text.
struct Table {
    name: &'static str,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn new(name: &'static str, columns: &[&str]) -> Table {
        let mut header = vec!["tick".to_string(), "time_secs".to_string()];
        header.extend(columns.iter().map(|c| c.to_string()));
        Table {
            name,
            header,
            rows: Vec::new(),
        }
    }

    fn row(&mut self, tick: u64, time_secs: f64, fields: impl IntoIterator<Item = String>) {
        let mut row = vec![tick.to_string(), num(time_secs)];
        row.extend(fields);
        self.rows.push(row);
    }
}

fn num(x: f64) -> String {
    x.to_string()
}

fn vec3(v: Option<taskgram_record::proto::Vector3>) -> [String; 3] {
    let v = v.unwrap_or_default();
    [num(v.x), num(v.y), num(v.z)]
}

/// The signal groups of a recording as tables.
fn tables(s: &Signals) -> Vec<Table> {
    let mut wrench = Table::new(
        "wrench.csv",
        &[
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
        ],
    );
    for w in &s.wrench {
        let fields = [
            vec3(w.force_sensor_n),
            vec3(w.torque_sensor_nm),
            vec3(w.force_world_n),
            vec3(w.torque_world_nm),
        ];
        wrench.row(w.tick, w.time_secs, fields.into_iter().flatten());
    }

    let joint_columns: Vec<String> = s
        .joint_names
        .iter()
        .map(|n| format!("{n}_position_rad"))
        .chain(s.joint_names.iter().map(|n| format!("{n}_velocity_radps")))
        .collect();
    let joint_columns: Vec<&str> = joint_columns.iter().map(String::as_str).collect();
    let mut joints = Table::new("joints.csv", &joint_columns);
    for j in &s.joints {
        let fields = j
            .position_rad
            .iter()
            .chain(&j.velocity_radps)
            .map(|x| num(*x));
        joints.row(j.tick, j.time_secs, fields);
    }

    let mut pose = Table::new(
        "tool_pose.csv",
        &[
            "x_world_m",
            "y_world_m",
            "z_world_m",
            "qx_world",
            "qy_world",
            "qz_world",
            "qw_world",
        ],
    );
    for p in &s.tool_poses {
        let fields = p
            .position_world_m
            .iter()
            .chain(&p.orientation_world_xyzw)
            .map(|x| num(*x));
        pose.row(p.tick, p.time_secs, fields);
    }

    let mut commands = Table::new(
        "servo_commands.csv",
        &[
            "task",
            "vx_world_mps",
            "vy_world_mps",
            "vz_world_mps",
            "wx_world_radps",
            "wy_world_radps",
            "wz_world_radps",
        ],
    );
    for c in &s.commands {
        let fields = std::iter::once(c.task.clone())
            .chain(vec3(c.linear_mps))
            .chain(vec3(c.angular_radps));
        commands.row(c.tick, c.time_secs, fields);
    }

    let mut predicates = Table::new("predicates.csv", &["predicate", "role", "holds", "margin"]);
    for p in &s.predicates {
        let fields = [
            p.name.clone(),
            p.role.clone(),
            p.value.to_string(),
            num(p.margin),
        ];
        predicates.row(p.tick, p.time_secs, fields);
    }

    let mut events = Table::new("events.csv", &["event", "kind", "subject", "detail"]);
    for e in &s.events {
        let fields = [
            e.label.clone(),
            e.kind.clone(),
            e.subject.clone(),
            e.detail.clone(),
        ];
        events.row(e.tick, e.time_secs, fields);
    }

    let mut active = Table::new("active_tasks.csv", &["tasks"]);
    for a in &s.active_tasks {
        active.row(a.tick, a.time_secs, [a.tasks.join(" ")]);
    }

    vec![wrench, joints, pose, commands, predicates, events, active]
}

/// Export the recording at `recording` into `dir`; says on `out` what it
/// wrote.
pub fn run(recording: &Path, dir: &Path, out: &mut dyn Write) -> Result<(), InputError> {
    let signals =
        taskgram_record::read_signals(recording).map_err(|e| InputError::Other(e.to_string()))?;
    std::fs::create_dir_all(dir).map_err(|e| {
        InputError::Other(format!("cannot create directory `{}`: {e}", dir.display()))
    })?;
    let tables = tables(&signals);
    debug_assert_eq!(
        tables.iter().map(|t| t.name).collect::<Vec<_>>(),
        FILES,
        "FILES lists the tables"
    );
    for t in &tables {
        let path: PathBuf = dir.join(t.name);
        let cannot = |e: &dyn std::fmt::Display| {
            InputError::Other(format!("cannot write `{}`: {e}", path.display()))
        };
        let mut w = csv::Writer::from_path(&path).map_err(|e| cannot(&e))?;
        w.write_record(&t.header).map_err(|e| cannot(&e))?;
        for row in &t.rows {
            w.write_record(row).map_err(|e| cannot(&e))?;
        }
        w.flush().map_err(|e| cannot(&e))?;
        writeln!(out, "{}  {} rows", path.display(), t.rows.len())
            .map_err(|e| InputError::Other(format!("writing output: {e}")))?;
    }
    if !signals.complete {
        writeln!(
            out,
            "note: `{}` was cut short (no data-end record): the files hold what its complete chunks held",
            recording.display()
        )
        .map_err(|e| InputError::Other(format!("writing output: {e}")))?;
    }
    Ok(())
}
