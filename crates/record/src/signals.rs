//! Every signal of an MCAP recording, decoded: the rows `taskgram export
//! --csv` writes, for users who plot with pandas or a spreadsheet.
//!
//! The messages are those of taskgram's own channels
//! (`proto/taskgram/record.proto`, see [`crate::mcap_sink`]) and the tool's
//! transform on `/tf`. Like [`crate::read_trace`], the file is read linearly,
//! so a recording cut short gives what its complete chunks hold.

use std::collections::HashMap;
use std::path::Path;

use foxglove::messages as fg;

use crate::mcap_sink::{
    RUN_METADATA, TOPIC_ACTIVE_TASKS, TOPIC_COMMAND_PREFIX, TOPIC_EVENTS, TOPIC_JOINT_STATES,
    TOPIC_PREDICATE_PREFIX, TOPIC_TF, TOPIC_WRENCH,
};
use crate::read::{for_each_record, read_bytes};
use crate::{RecordError, proto};

/// The signals of one recorded run, each in the order it was logged.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Signals {
    pub scenario_name: String,
    /// The frame [`Signals::tool_poses`] is the pose of.
    pub tool_frame: String,
    /// The frame of the wrench's `*_sensor_*` fields.
    pub sensor_frame: String,
    /// The arm's joints, in the order of every [`proto::JointStates`].
    pub joint_names: Vec<String>,
    /// `/taskgram/wrench`, every logged tick.
    pub wrench: Vec<proto::Wrench>,
    /// `/taskgram/joint_states`, every logged tick.
    pub joints: Vec<proto::JointStates>,
    /// The tool's pose in the world from `/tf`, every logged tick.
    pub tool_poses: Vec<ToolPose>,
    /// `/taskgram/command/<task>`, every logged tick a servo runs, in file order.
    pub commands: Vec<proto::ServoCommand>,
    /// `/taskgram/predicate/<name>`, every logged tick a predicate is
    /// monitored, in file order.
    pub predicates: Vec<proto::PredicateValue>,
    /// `/taskgram/events`: the trace events (and timeout notes, kind `timeout`).
    pub events: Vec<proto::TraceEvent>,
    /// `/taskgram/active_tasks`, every logged tick.
    pub active_tasks: Vec<proto::ActiveTasks>,
    /// False when the file ends early (no data-end record).
    pub complete: bool,
}

/// The tool frame's pose in the world frame at one logged tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolPose {
    pub tick: u64,
    pub time_secs: f64,
    pub position_world_m: [f64; 3],
    /// A unit quaternion, `[x, y, z, w]`.
    pub orientation_world_xyzw: [f64; 4],
}

/// Reads every signal of the taskgram recording at `path`. A file that is
/// not MCAP, or an MCAP file without a taskgram run (its `taskgram.run`
/// metadata record), is an error that says so.
pub fn read_signals(path: &Path) -> Result<Signals, RecordError> {
    let display = path.display().to_string();
    let bytes = read_bytes(path)?;
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(RecordError::NotMcap { path: display });
    }
    let mut reading = Reading {
        path: &display,
        topics: HashMap::new(),
        wrench_at: HashMap::new(),
        tf: Vec::new(),
        signals: Signals::default(),
        run: false,
    };
    for_each_record(&display, &bytes, |record| reading.record(record))?;
    let Reading {
        wrench_at,
        tf,
        mut signals,
        run,
        ..
    } = reading;
    if !run {
        return Err(RecordError::NotATaskgramRecording { path: display });
    }
    // The tool's transform carries no tick: it is the tick whose wrench was
    // logged at the same time. Only a file cut short between the two has a
    // transform without its wrench, and that tick is left out.
    signals.tool_poses = tf
        .into_iter()
        .filter_map(|(log_time, pose)| {
            let &(tick, time_secs) = wrench_at.get(&log_time)?;
            Some(ToolPose {
                tick,
                time_secs,
                ..pose
            })
        })
        .collect();
    Ok(signals)
}

struct Reading<'p> {
    path: &'p str,
    /// Channel id → topic.
    topics: HashMap<u16, String>,
    /// Log time → (tick, time) of each wrench message.
    wrench_at: HashMap<u64, (u64, f64)>,
    /// The tool's pose at each `/tf` message's log time (tick and time unset).
    tf: Vec<(u64, ToolPose)>,
    signals: Signals,
    /// Whether the run's metadata record was seen.
    run: bool,
}

impl Reading<'_> {
    fn record(&mut self, record: mcap::records::Record<'_>) -> Result<(), RecordError> {
        use mcap::records::Record;
        match record {
            Record::Channel(channel) => {
                self.topics.insert(channel.id, channel.topic);
            }
            Record::Metadata(metadata) if metadata.name == RUN_METADATA => {
                self.run = true;
                let mut pairs = metadata.metadata;
                let mut take = |key: &str| pairs.remove(key).unwrap_or_default();
                let s = &mut self.signals;
                s.scenario_name = take("scenario_name");
                s.tool_frame = take("tool_frame");
                s.sensor_frame = take("sensor_frame");
                s.joint_names = take("joint_names")
                    .lines()
                    .filter(|l| !l.is_empty())
                    .map(str::to_owned)
                    .collect();
            }
            Record::Message { header, data } => {
                let Some(topic) = self.topics.get(&header.channel_id) else {
                    return Ok(());
                };
                let topic = topic.clone();
                self.message(&topic, header.log_time, &data)?;
            }
            Record::DataEnd(_) => self.signals.complete = true,
            _ => {}
        }
        Ok(())
    }

    fn message(&mut self, topic: &str, log_time: u64, data: &[u8]) -> Result<(), RecordError> {
        let s = &mut self.signals;
        match topic {
            TOPIC_WRENCH => {
                let w: proto::Wrench = decode(self.path, topic, data)?;
                self.wrench_at.insert(log_time, (w.tick, w.time_secs));
                s.wrench.push(w);
            }
            TOPIC_JOINT_STATES => s.joints.push(decode(self.path, topic, data)?),
            TOPIC_EVENTS => s.events.push(decode(self.path, topic, data)?),
            TOPIC_ACTIVE_TASKS => s.active_tasks.push(decode(self.path, topic, data)?),
            TOPIC_TF => {
                let frames: fg::FrameTransforms = decode(self.path, topic, data)?;
                // The tool's transform is the last; by name when the
                // run's metadata gave it.
                let tool = if s.tool_frame.is_empty() {
                    frames.transforms.last()
                } else {
                    frames
                        .transforms
                        .iter()
                        .find(|t| t.child_frame_id == s.tool_frame)
                };
                if let Some(t) = tool {
                    let p = t.translation.unwrap_or_default();
                    let q = t.rotation.unwrap_or_default();
                    self.tf.push((
                        log_time,
                        ToolPose {
                            tick: 0,
                            time_secs: 0.0,
                            position_world_m: [p.x, p.y, p.z],
                            orientation_world_xyzw: [q.x, q.y, q.z, q.w],
                        },
                    ));
                }
            }
            t if t.starts_with(TOPIC_COMMAND_PREFIX) => {
                s.commands.push(decode(self.path, topic, data)?);
            }
            t if t.starts_with(TOPIC_PREDICATE_PREFIX) => {
                s.predicates.push(decode(self.path, topic, data)?);
            }
            _ => {}
        }
        Ok(())
    }
}

fn decode<M: prost::Message + Default>(
    path: &str,
    topic: &str,
    data: &[u8],
) -> Result<M, RecordError> {
    M::decode(data).map_err(|e| RecordError::Decode {
        path: path.to_owned(),
        topic: topic.to_owned(),
        message: e.to_string(),
    })
}
