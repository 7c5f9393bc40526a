//! The MCAP sink: a chunked, zstd-compressed file with summary and indexes.
//!
//! Channels (all protobuf; schemas are in the file; taskgram's own are the
//! messages of `proto/taskgram/record.proto`, see [`crate::proto`]):
//!
//! | topic | schema | when |
//! | --- | --- | --- |
//! | `/scene` | `foxglove.SceneUpdate` | once: every body's shapes, frame-locked to the body's frame; a deletion when a body leaves the world |
//! | `/tf` | `foxglove.FrameTransforms` | every logged tick: `world` → each body still in the world, `world` → tool frame |
//! | `/log` | `foxglove.Log` | every trace event; failures at level ERROR |
//! | `/taskgram/events` | `taskgram.TraceEvent` | every trace event, with tick and time |
//! | `/taskgram/wrench` | `taskgram.Wrench` | every logged tick |
//! | `/taskgram/joint_states` | `taskgram.JointStates` | every logged tick |
//! | `/taskgram/command/<task>` | `taskgram.ServoCommand` | every logged tick the servo runs |
//! | `/taskgram/predicate/<name>` | `taskgram.PredicateValue` | every logged tick it is monitored |
//! | `/taskgram/active_tasks` | `taskgram.ActiveTasks` | every logged tick |
//!
//! Message log times are simulated nanoseconds from the run's start.
//! Attachments hold the header's files (program, scenario, URDF); metadata
//! record [`RUN_METADATA`] holds the scenario name, the program text, `dt`
//! and frame names, [`USER_METADATA`] the header's free-form pairs, and
//! [`SUMMARY_METADATA`] (written by `finish`) the run's outcome.
//!
//! The file is flushed (its chunk closed) after `begin` and after every
//! trace event, so that a process killed mid-run leaves a file from which
//! [`crate::read_trace`] recovers the whole trace up to the kill; ticks
//! after the last event may be lost with the open chunk.

mod scene;

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use foxglove::Encode;
use foxglove::messages as fg;
use prost::Name;

use crate::proto;
use crate::{EventRecord, Pose, RecordError, Recorder, RunHeader, RunSummary, TickSample};
use scene::fg_pose;

pub const TOPIC_SCENE: &str = "/scene";
pub const TOPIC_TF: &str = "/tf";
pub const TOPIC_LOG: &str = "/log";
pub const TOPIC_EVENTS: &str = "/taskgram/events";
pub const TOPIC_WRENCH: &str = "/taskgram/wrench";
pub const TOPIC_JOINT_STATES: &str = "/taskgram/joint_states";
pub const TOPIC_ACTIVE_TASKS: &str = "/taskgram/active_tasks";
/// Followed by the task's name.
pub const TOPIC_COMMAND_PREFIX: &str = "/taskgram/command/";
/// Followed by the predicate's name.
pub const TOPIC_PREDICATE_PREFIX: &str = "/taskgram/predicate/";
/// The frame every pose is given in.
pub const WORLD_FRAME: &str = "world";

/// Metadata record with the run's header: `scenario_name`, `program_text`,
/// `dt_secs`, `tool_frame`, `sensor_frame`, `joint_names`, `body_names`
/// (names one per line).
pub const RUN_METADATA: &str = "taskgram.run";
/// Metadata record with the header's free-form key/value pairs.
pub const USER_METADATA: &str = "taskgram.metadata";
/// Metadata record with the run's summary: `outcome`, `member`, `ticks`,
/// `sim_secs`, when the run stopped early, `error`, and for each property of the
/// program checked on the realized trace, `property.NAME` (`holds` or `violated`)
/// with `property.NAME.formula`.
pub const SUMMARY_METADATA: &str = "taskgram.summary";
/// The summary's key of a property's verdict is this prefix and the property's name.
pub const PROPERTY_PREFIX: &str = "property.";
/// Appended to a property's key for its formula.
pub const FORMULA_SUFFIX: &str = ".formula";

/// Records a run into an MCAP file. See the [module docs](self).
pub struct McapRecorder {
    path: PathBuf,
    /// `None` once finished.
    writer: Option<mcap::Writer<BufWriter<File>>>,
    state: Option<Begun>,
    /// Reused across messages so encoding does not allocate per message.
    buf: Vec<u8>,
    sequence: u32,
    /// The last tick logged and its time, for the summary written on drop.
    last_tick: (u64, f64),
}

/// What `begin` set up.
struct Begun {
    fixed: FixedChannels,
    servo_command_schema: u16,
    predicate_value_schema: u16,
    /// Channels of servos and predicates by task or predicate name, added
    /// when first seen, each with its message.
    commands: HashMap<String, (u16, proto::ServoCommand)>,
    predicates: HashMap<String, (u16, proto::PredicateValue)>,
    /// The per-tick messages, reused: names and frames are filled in once,
    /// each tick overwrites the numbers (no string is built per tick).
    /// `transforms` has one transform per body, then the tool's.
    transforms: fg::FrameTransforms,
    /// Per body of the header: it has left the world, its scene entity is deleted.
    removed: Vec<bool>,
    wrench: proto::Wrench,
    joints: proto::JointStates,
    active: proto::ActiveTasks,
}

/// Where a message goes: the parts of the recorder a write needs, borrowed
/// apart from [`Begun`] so that its reused messages can be written in place.
struct Out<'a> {
    writer: &'a mut mcap::Writer<BufWriter<File>>,
    /// Reused across messages so encoding does not allocate per message.
    buf: &'a mut Vec<u8>,
    sequence: &'a mut u32,
    path: &'a Path,
}

impl Out<'_> {
    fn write(
        &mut self,
        channel_id: u16,
        time_secs: f64,
        message: &impl prost::Message,
    ) -> Result<(), RecordError> {
        self.buf.clear();
        // Encoding into a Vec cannot run out of space.
        message.encode(self.buf).expect("Vec grows as needed");
        *self.sequence = self.sequence.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: *self.sequence,
            log_time: log_time_ns(time_secs),
            publish_time: log_time_ns(time_secs),
        };
        self.writer
            .write_to_known_channel(&header, self.buf)
            .map_err(|source| RecordError::Mcap {
                path: self.path.display().to_string(),
                source,
            })
    }

    /// The channel and reused message of the topic `prefix` + `name` (one per servo, one per
    /// predicate), the channel created the first time the name is seen. Looked up by `&str`,
    /// so a known name costs no allocation.
    fn per_name<'c, M>(
        &mut self,
        cache: &'c mut HashMap<String, (u16, M)>,
        schema_id: u16,
        prefix: &str,
        name: &str,
        first_message: impl FnOnce() -> M,
    ) -> Result<&'c mut (u16, M), RecordError> {
        if !cache.contains_key(name) {
            let channel = self.add_channel(schema_id, &format!("{prefix}{name}"))?;
            cache.insert(name.to_owned(), (channel, first_message()));
        }
        Ok(cache.get_mut(name).expect("inserted above"))
    }

    fn add_channel(&mut self, schema_id: u16, topic: &str) -> Result<u16, RecordError> {
        self.writer
            .add_channel(schema_id, topic, "protobuf", &BTreeMap::new())
            .map_err(|source| RecordError::Mcap {
                path: self.path.display().to_string(),
                source,
            })
    }
}

struct FixedChannels {
    scene: u16,
    tf: u16,
    log: u16,
    events: u16,
    wrench: u16,
    joint_states: u16,
    active_tasks: u16,
}

impl std::fmt::Debug for McapRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapRecorder")
            .field("path", &self.path)
            .field("finished", &self.writer.is_none())
            .finish_non_exhaustive()
    }
}

/// Simulated seconds as MCAP's nanosecond log time; negative clamps to 0.
fn log_time_ns(time_secs: f64) -> u64 {
    (time_secs.max(0.0) * 1e9).round() as u64
}

fn timestamp(time_secs: f64) -> fg::Timestamp {
    let ns = log_time_ns(time_secs);
    fg::Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// Overwrites a transform's time and pose, keeping its frame ids.
fn set_frame(transform: &mut fg::FrameTransform, stamp: Option<fg::Timestamp>, pose: &Pose) {
    let fg::Pose {
        position,
        orientation,
    } = fg_pose(pose);
    transform.timestamp = stamp;
    transform.translation = position;
    transform.rotation = orientation;
}

fn media_type(name: &str) -> &'static str {
    match Path::new(name).extension().and_then(|e| e.to_str()) {
        Some("toml") => "application/toml",
        Some("urdf" | "xml") => "application/xml",
        Some("json") => "application/json",
        _ => "text/plain",
    }
}

impl McapRecorder {
    /// Creates (or truncates) the file at `path`. Nothing but the MCAP
    /// header is written until [`Recorder::begin`].
    pub fn create(path: &Path) -> Result<Self, RecordError> {
        let file = File::create(path).map_err(|source| RecordError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .library(concat!("taskgram-record ", env!("CARGO_PKG_VERSION")))
            // Smaller than the default 768 KiB so that a killed run loses
            // at most this much (compressed, ~1 s of 1 kHz ticks).
            .chunk_size(Some(256 * 1024))
            // zstd's fastest level and no worker threads: the simulation runs beside this
            // sink, and on a 2-core machine every instruction spent here slows it. Level 1
            // against the default 3 costs 2.5 % more bytes; worker threads only add their
            // hand-over to chunks this small (BENCHMARKS.md, "Recording's own work").
            .compression_level(1)
            .compression_threads(0);
        let writer = options
            .create(BufWriter::new(file))
            .map_err(|source| RecordError::Mcap {
                path: path.display().to_string(),
                source,
            })?;
        Ok(McapRecorder {
            path: path.to_owned(),
            writer: Some(writer),
            state: None,
            buf: Vec::with_capacity(4096),
            sequence: 0,
            last_tick: (0, 0.0),
        })
    }

    fn mcap_error(&self, source: mcap::McapError) -> RecordError {
        RecordError::Mcap {
            path: self.path.display().to_string(),
            source,
        }
    }

    fn finished_error(&self) -> RecordError {
        RecordError::Write {
            path: self.path.display().to_string(),
            message: "the recording is already finished".to_owned(),
        }
    }

    fn writer(&mut self) -> Result<&mut mcap::Writer<BufWriter<File>>, RecordError> {
        if self.writer.is_none() {
            return Err(self.finished_error());
        }
        Ok(self.writer.as_mut().expect("checked above"))
    }

    /// The begun state and where to write, borrowed apart.
    fn parts(&mut self, call: &'static str) -> Result<(&mut Begun, Out<'_>), RecordError> {
        let state = self.state.as_mut().ok_or(RecordError::NotBegun { call })?;
        let writer = self.writer.as_mut().ok_or_else(|| RecordError::Write {
            path: self.path.display().to_string(),
            message: "the recording is already finished".to_owned(),
        })?;
        let out = Out {
            writer,
            buf: &mut self.buf,
            sequence: &mut self.sequence,
            path: &self.path,
        };
        Ok((state, out))
    }

    fn write_metadata(
        &mut self,
        name: &str,
        pairs: BTreeMap<String, String>,
    ) -> Result<(), RecordError> {
        let metadata = mcap::records::Metadata {
            name: name.to_owned(),
            metadata: pairs,
        };
        let result = self.writer()?.write_metadata(&metadata);
        result.map_err(|e| self.mcap_error(e))
    }

    fn flush(&mut self) -> Result<(), RecordError> {
        let result = self.writer()?.flush();
        result.map_err(|e| self.mcap_error(e))
    }
}

impl Recorder for McapRecorder {
    fn begin(&mut self, header: &RunHeader) -> Result<(), RecordError> {
        let path = self.path.display().to_string();
        let mcap_err = |source| RecordError::Mcap {
            path: path.clone(),
            source,
        };
        let writer = self.writer()?;

        // Every message of record.proto gets a schema record holding the whole file.
        let mut schema_ids = HashMap::new();
        for message in proto::message_names() {
            let id = writer
                .add_schema(&message, "protobuf", proto::FILE_DESCRIPTOR_SET)
                .map_err(mcap_err)?;
            schema_ids.insert(message, id);
        }
        let mut foxglove_channel = |topic: &str, schema: Option<foxglove::Schema>| {
            let schema = schema.expect("foxglove's well-known messages have schemas");
            let schema_id = writer.add_schema(&schema.name, &schema.encoding, &schema.data)?;
            writer.add_channel(schema_id, topic, "protobuf", &BTreeMap::new())
        };
        let scene =
            foxglove_channel(TOPIC_SCENE, fg::SceneUpdate::get_schema()).map_err(mcap_err)?;
        let tf = foxglove_channel(TOPIC_TF, fg::FrameTransforms::get_schema()).map_err(mcap_err)?;
        let log = foxglove_channel(TOPIC_LOG, fg::Log::get_schema()).map_err(mcap_err)?;
        let mut own_channel = |topic: &str, message: &str| {
            writer.add_channel(schema_ids[message], topic, "protobuf", &BTreeMap::new())
        };
        let fixed = FixedChannels {
            scene,
            tf,
            log,
            events: own_channel(TOPIC_EVENTS, &proto::TraceEvent::full_name()).map_err(mcap_err)?,
            wrench: own_channel(TOPIC_WRENCH, &proto::Wrench::full_name()).map_err(mcap_err)?,
            joint_states: own_channel(TOPIC_JOINT_STATES, &proto::JointStates::full_name())
                .map_err(mcap_err)?,
            active_tasks: own_channel(TOPIC_ACTIVE_TASKS, &proto::ActiveTasks::full_name())
                .map_err(mcap_err)?,
        };

        // Attachments and metadata go outside chunks, before any message,
        // so that even a file cut short right after `begin` holds them.
        for (name, contents) in &header.attachments {
            let attachment = mcap::Attachment {
                log_time: 0,
                create_time: 0,
                name: name.clone(),
                media_type: media_type(name).to_owned(),
                data: std::borrow::Cow::Borrowed(contents.as_bytes()),
            };
            writer.attach(&attachment).map_err(mcap_err)?;
        }
        let body_names: Vec<String> = header.bodies.iter().map(|b| b.name.clone()).collect();
        let run = BTreeMap::from([
            ("scenario_name".to_owned(), header.scenario_name.clone()),
            ("program_text".to_owned(), header.program_text.clone()),
            ("dt_secs".to_owned(), header.dt_secs.to_string()),
            ("tool_frame".to_owned(), header.tool_frame.clone()),
            ("sensor_frame".to_owned(), header.sensor_frame.clone()),
            ("joint_names".to_owned(), header.joint_names.join("\n")),
            ("body_names".to_owned(), body_names.join("\n")),
        ]);
        self.write_metadata(RUN_METADATA, run)?;
        self.write_metadata(USER_METADATA, header.metadata.iter().cloned().collect())?;

        let frame = |child: &str| fg::FrameTransform {
            parent_frame_id: WORLD_FRAME.to_owned(),
            child_frame_id: child.to_owned(),
            ..Default::default()
        };
        let mut transforms: Vec<fg::FrameTransform> =
            body_names.iter().map(|name| frame(name)).collect();
        transforms.push(frame(&header.tool_frame));
        let scene = fixed.scene;
        self.state = Some(Begun {
            fixed,
            servo_command_schema: schema_ids[&proto::ServoCommand::full_name()],
            predicate_value_schema: schema_ids[&proto::PredicateValue::full_name()],
            commands: HashMap::new(),
            predicates: HashMap::new(),
            transforms: fg::FrameTransforms { transforms },
            removed: vec![false; header.bodies.len()],
            wrench: proto::Wrench {
                sensor_frame: header.sensor_frame.clone(),
                ..Default::default()
            },
            joints: proto::JointStates {
                name: header.joint_names.clone(),
                ..Default::default()
            },
            active: proto::ActiveTasks::default(),
        });

        let update = scene::scene_update(&header.bodies);
        let (_, mut out) = self.parts("begin")?;
        out.write(scene, 0.0, &update)?;
        self.flush()
    }

    fn event(&mut self, event: &EventRecord) -> Result<(), RecordError> {
        let (state, mut out) = self.parts("event")?;
        let (events, log) = (state.fixed.events, state.fixed.log);
        let t = event.time_secs;
        out.write(
            events,
            t,
            &proto::TraceEvent {
                tick: event.tick,
                time_secs: t,
                label: event.label.clone(),
                kind: event.kind.as_str().to_owned(),
                subject: event.subject.clone(),
                detail: event.detail.clone(),
                decided_by: event.decided_by.clone(),
                margin: event.margin.unwrap_or(0.0),
            },
        )?;
        let level = if event.kind.is_failure() {
            fg::log::Level::Error
        } else {
            fg::log::Level::Info
        };
        let message = if event.detail.is_empty() {
            event.label.clone()
        } else {
            format!("{}: {}", event.label, event.detail)
        };
        out.write(
            log,
            t,
            &fg::Log {
                timestamp: Some(timestamp(t)),
                level: level as i32,
                message,
                name: event.subject.clone(),
                file: String::new(),
                line: 0,
            },
        )?;
        // The trace is what a cut-short recording must not lose.
        self.flush()
    }

    fn tick(&mut self, sample: &TickSample) -> Result<(), RecordError> {
        self.last_tick = (sample.tick, sample.time_secs);
        let (state, mut out) = self.parts("tick")?;
        let (tick, t) = (sample.tick, sample.time_secs);
        let stamp = Some(timestamp(t));

        let (tool, bodies) = state
            .transforms
            .transforms
            .split_last_mut()
            .expect("begin adds the tool's transform");
        let mut any_removed = false;
        let poses = bodies
            .iter_mut()
            .zip(&sample.body_poses)
            .zip(&mut state.removed);
        for ((transform, pose), removed) in poses {
            let Some(pose) = pose else {
                any_removed = true;
                if !*removed {
                    // The body left the world: its geometry goes from the scene.
                    *removed = true;
                    let deletion = fg::SceneEntityDeletion {
                        timestamp: stamp,
                        r#type: fg::scene_entity_deletion::Type::MatchingId as i32,
                        id: transform.child_frame_id.clone(),
                    };
                    let update = fg::SceneUpdate {
                        deletions: vec![deletion],
                        entities: Vec::new(),
                    };
                    out.write(state.fixed.scene, t, &update)?;
                }
                continue;
            };
            set_frame(transform, stamp, pose);
        }
        set_frame(tool, stamp, &sample.tool_pose);
        if any_removed {
            // Rare: only the frames still in the world.
            let mut present = state.transforms.clone();
            let mut keep = sample.body_poses.iter().map(Option::is_some).chain([true]);
            present.transforms.retain(|_| keep.next().unwrap_or(true));
            out.write(state.fixed.tf, t, &present)?;
        } else {
            out.write(state.fixed.tf, t, &state.transforms)?;
        }

        let w = &mut state.wrench;
        (w.tick, w.time_secs) = (tick, t);
        w.force_sensor_n = Some(sample.force_sensor_n.into());
        w.torque_sensor_nm = Some(sample.torque_sensor_nm.into());
        w.force_world_n = Some(sample.force_world_n.into());
        w.torque_world_nm = Some(sample.torque_world_nm.into());
        out.write(state.fixed.wrench, t, w)?;

        let j = &mut state.joints;
        (j.tick, j.time_secs) = (tick, t);
        // `clone_from` reuses the vectors' allocations.
        j.position_rad.clone_from(&sample.joint_positions_rad);
        j.velocity_radps.clone_from(&sample.joint_velocities_radps);
        out.write(state.fixed.joint_states, t, j)?;

        for command in &sample.commands {
            let (channel, message) = out.per_name(
                &mut state.commands,
                state.servo_command_schema,
                TOPIC_COMMAND_PREFIX,
                &command.task,
                || proto::ServoCommand {
                    task: command.task.clone(),
                    ..Default::default()
                },
            )?;
            (message.tick, message.time_secs) = (tick, t);
            message.linear_mps = Some(command.linear_mps.into());
            message.angular_radps = Some(command.angular_radps.into());
            out.write(*channel, t, message)?;
        }
        for predicate in &sample.predicates {
            let (channel, message) = out.per_name(
                &mut state.predicates,
                state.predicate_value_schema,
                TOPIC_PREDICATE_PREFIX,
                &predicate.name,
                || proto::PredicateValue {
                    name: predicate.name.clone(),
                    ..Default::default()
                },
            )?;
            (message.tick, message.time_secs) = (tick, t);
            if message.role != predicate.role.as_str() {
                message.role = predicate.role.as_str().to_owned();
            }
            message.value = predicate.value;
            message.margin = predicate.margin;
            out.write(*channel, t, message)?;
        }

        let a = &mut state.active;
        (a.tick, a.time_secs) = (tick, t);
        a.tasks.clone_from(&sample.active_tasks);
        out.write(state.fixed.active_tasks, t, a)
    }

    fn finish(&mut self, summary: &RunSummary) -> Result<(), RecordError> {
        if self.writer.is_none() {
            return Ok(());
        }
        let mut pairs = BTreeMap::from([
            ("outcome".to_owned(), summary.outcome.clone()),
            ("member".to_owned(), summary.member.to_string()),
            ("ticks".to_owned(), summary.ticks.to_string()),
            ("sim_secs".to_owned(), summary.sim_secs.to_string()),
        ]);
        if let Some(error) = &summary.error {
            pairs.insert("error".to_owned(), error.clone());
        }
        for p in &summary.properties {
            pairs.insert(
                format!("{PROPERTY_PREFIX}{}", p.name),
                p.verdict().to_owned(),
            );
            pairs.insert(
                format!("{PROPERTY_PREFIX}{}{FORMULA_SUFFIX}", p.name),
                p.formula.clone(),
            );
        }
        // Write the summary even if metadata fails, then close regardless:
        // the file must end with its summary section and footer.
        let metadata_result = self.write_metadata(SUMMARY_METADATA, pairs);
        let mut writer = self.writer.take().expect("checked above");
        let finish_result = writer.finish().map_err(|e| self.mcap_error(e));
        let close_result = writer
            .into_inner()
            .into_inner()
            .map_err(|e| e.into_error())
            .and_then(|file| file.sync_all())
            .map_err(|source| RecordError::Io {
                path: self.path.display().to_string(),
                source,
            });
        metadata_result
            .and(finish_result.map(drop))
            .and(close_result)
    }
}

impl Drop for McapRecorder {
    fn drop(&mut self) {
        if self.writer.is_some() {
            // Nobody is left to report to; the summary says why it ended.
            let _ = self.finish(&RunSummary {
                outcome: "aborted".to_owned(),
                member: false,
                ticks: self.last_tick.0,
                sim_secs: self.last_tick.1,
                error: Some("the recorder was dropped before `finish`".to_owned()),
                properties: Vec::new(),
            });
        }
    }
}
