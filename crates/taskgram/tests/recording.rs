//! A real run recorded to MCAP and rrd, read back with the formats' own
//! readers: every MCAP channel has messages, one transform message per
//! logged tick, the trace read back equals the trace the run printed, and
//! `taskgram trace` / `check --recording` recover it from the file alone.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

fn taskgram(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_taskgram"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn a_recorded_run_reads_back_with_its_trace() {
    let dir = tempfile::tempdir().unwrap();
    let mcap_path = dir.path().join("run.mcap");
    let rrd_path = dir.path().join("run.rrd");
    let scenario =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-fig1/q-push.toml");
    let (code, stdout, stderr) = taskgram(&[
        "run",
        scenario.to_str().unwrap(),
        "--mcap",
        mcap_path.to_str().unwrap(),
        "--rrd",
        rrd_path.to_str().unwrap(),
        "--log-every",
        "10",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let printed: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let printed_events: Vec<(String, u64)> = printed["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["event"].as_str().unwrap().to_string(),
                e["tick"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        printed_events
            .iter()
            .map(|e| e.0.as_str())
            .collect::<Vec<_>>(),
        ["C_P", "G_P", "C_Q", "¬I_Q"]
    );
    let ticks = printed["ticks"].as_u64().unwrap();

    // MCAP, with the mcap crate's reader.
    let bytes = std::fs::read(&mcap_path).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    let stats = summary.stats.as_ref().expect("statistics");
    let mut topics = BTreeSet::new();
    for (id, channel) in &summary.channels {
        let n = stats.channel_message_counts.get(id).copied().unwrap_or(0);
        assert!(n > 0, "channel `{}` has no messages", channel.topic);
        topics.insert(channel.topic.clone());
        if channel.topic == "/tf" {
            // Every 10th tick, and the state the run starts from (tick 0).
            assert_eq!(n, ticks / 10 + 1, "one transform message per logged tick");
        }
    }
    for t in [
        "/tf",
        "/scene",
        "/log",
        "/taskgram/events",
        "/taskgram/wrench",
        "/taskgram/joint_states",
    ] {
        assert!(topics.contains(t), "no `{t}` channel in {topics:?}");
    }
    assert!(topics.iter().any(|t| t.starts_with("/taskgram/predicate/")));
    assert!(topics.iter().any(|t| t.starts_with("/taskgram/command/")));
    let run = taskgram_record::read_trace(&mcap_path).unwrap();
    let read_back: Vec<(String, u64)> = run
        .events
        .iter()
        .filter(|e| e.kind != taskgram_record::EventKind::Timeout)
        .map(|e| (e.label.clone(), e.tick))
        .collect();
    assert_eq!(
        read_back, printed_events,
        "the trace read back equals the trace the run printed"
    );
    assert!(run.program_text.contains("grammar T"));
    // The scenario was given by an absolute path: the attachments are still named as the
    // scenario names its files, not by paths of this machine.
    let names: Vec<&str> = run.attachments.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "q-push.toml",
            "fig1.task",
            "../../robots/ur5e_probe/ur5e_probe.urdf",
            "../../robots/ur5e_probe/ur5e_probe.srdf"
        ],
        "attachment names"
    );
    assert_eq!(
        run.summary.as_ref().map(|s| s.outcome.as_str()),
        Some("failure")
    );

    // The CLI recovers it from the file alone.
    let (code, out, _) = taskgram(&["trace", mcap_path.to_str().unwrap(), "--format", "json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let labels: Vec<&str> = v["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["event"].as_str().unwrap())
        .collect();
    assert_eq!(labels, ["C_P", "G_P", "C_Q", "¬I_Q"]);
    let (code, out, _) = taskgram(&[
        "check",
        "--recording",
        mcap_path.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{out}");
    assert_eq!(
        out.trim(),
        r#"{"member":true,"outcome":"failure","point":"¬I_Q"}"#
    );

    // rrd, with rerun's own decoder: the arm, the world and the plots are there.
    use re_log_encoding::DecoderApp;
    use rerun::log::LogMsg;
    let file = std::io::BufReader::new(std::fs::File::open(&rrd_path).unwrap());
    let mut entities = BTreeSet::new();
    let mut graph_chunks = Vec::new();
    for msg in DecoderApp::decode_eager(file).unwrap() {
        if let LogMsg::ArrowMsg(store, arrow) = msg.unwrap()
            && store.kind() == rerun::StoreKind::Recording
        {
            let chunk = re_chunk::Chunk::from_arrow_msg(&arrow).unwrap();
            entities.insert(chunk.entity_path().to_string());
            if chunk
                .entity_path()
                .to_string()
                .starts_with("/program_graph")
            {
                graph_chunks.push(chunk);
            }
        }
    }
    check_program_graph(&graph_chunks, &printed_events);
    for e in [
        "/world/tool",
        "/world/objects/table",
        "/world/wrist_force",
        "/events",
        "/plots/force",
        "/plots/joints",
        // The files the run was built from, each a tree of the path the scenario wrote.
        "/run/files/q-push.toml",
        "/run/files/fig1.task",
        "/run/files/../../robots/ur5e_probe/ur5e_probe.urdf",
        "/run/files/../../robots/ur5e_probe/ur5e_probe.srdf",
    ] {
        assert!(entities.contains(e), "no entity `{e}` in {entities:?}");
    }
    assert!(entities.iter().any(|e| e.starts_with("/world/links/")));
    assert!(entities.iter().any(|e| e.starts_with("/plots/margin/")));
}

/// The program's graph in the `.rrd` (figure 1's program, run into `¬I_Q`): its 14 nodes
/// (entry, exit, servo box and its `¬I` failure per network `t1`, `t2`, `t3`, and the
/// calls of `t2` and `t3`) and 13 edges, static; the dot over the running task's servo
/// box (`program_graph/active`, the node's id) from the first logged tick after its `C_t`.
fn check_program_graph(chunks: &[re_chunk::Chunk], events: &[(String, u64)]) {
    use rerun::GraphNodes;
    let ids_of = GraphNodes::descriptor_node_ids().component;
    let colors_of = GraphNodes::descriptor_colors().component;
    let edges_of = rerun::GraphEdges::descriptor_edges().component;
    let tick = || re_chunk::TimelineName::from("tick");
    let mut ids: Vec<String> = Vec::new();
    let mut edges = 0;
    let mut recoloured = 0;
    // (tick, the ids of the nodes with a dot), as logged.
    let mut highlighted: Vec<(i64, Vec<String>)> = Vec::new();
    for chunk in chunks {
        let path = chunk.entity_path().to_string();
        if path == "/program_graph" && chunk.is_static() {
            for row in chunk
                .iter_slices::<String>(ids_of)
                .filter(|r| !r.is_empty())
            {
                ids = row.iter().map(|s| s.to_string()).collect();
            }
            // Logged once: its edges (pairs of node ids) are all the list's values.
            if let Some(array) = chunk.components().get_array(edges_of) {
                edges = array.values().len();
            }
        } else if path == "/program_graph" {
            for colors in chunk.iter_slices::<u32>(colors_of) {
                assert_eq!(colors.len(), 14, "a colour per node");
                recoloured += 1;
            }
        } else if path == "/program_graph/active" {
            let indices = chunk.iter_component_indices(tick(), ids_of);
            for ((t, _), on) in indices.zip(chunk.iter_slices::<String>(ids_of)) {
                highlighted.push((t.as_i64(), on.iter().map(|s| s.to_string()).collect()));
            }
        }
    }
    assert_eq!(ids.len(), 14, "figure 1's network has 14 nodes: {ids:?}");
    assert_eq!(edges, 13, "and 13 edges");
    assert_eq!(recoloured, highlighted.len(), "recoloured at every change");
    highlighted.sort_by_key(|(t, _)| *t);
    // What the trace says: each `C_t` makes its servo box the highlighted node.
    let servo = |task: &str| match task {
        "P" => "T/t1/a0/e0",
        "Q" => "T/t2/a0/e0",
        "R" => "T/t3/a0/e0",
        other => panic!("no task {other} in figure 1"),
    };
    let starts: Vec<(&str, u64)> = events
        .iter()
        .filter_map(|(e, t)| e.strip_prefix("C_").map(|task| (servo(task), *t)))
        .collect();
    let changes: Vec<&(i64, Vec<String>)> = highlighted
        .iter()
        .filter(|(_, on)| !on.is_empty())
        .collect();
    assert_eq!(changes.len(), starts.len(), "{highlighted:?}");
    for ((tick, on), (node, start)) in changes.into_iter().zip(starts) {
        assert_eq!(on, &[node.to_string()], "at tick {tick}");
        // Logged every 10th tick: the change shows at the first logged tick after it.
        assert!(
            (start as i64..start as i64 + 10).contains(tick),
            "{node} highlighted at tick {tick}, started at {start}"
        );
    }
}

/// Everything the executor told a recorder.
#[derive(Default)]
struct Capture {
    header: Option<taskgram_record::RunHeader>,
    events: Vec<taskgram_record::EventRecord>,
    ticks: Vec<taskgram_record::TickSample>,
}

impl taskgram_record::Recorder for Capture {
    fn begin(
        &mut self,
        header: &taskgram_record::RunHeader,
    ) -> Result<(), taskgram_record::RecordError> {
        self.header = Some(header.clone());
        Ok(())
    }
    fn event(
        &mut self,
        event: &taskgram_record::EventRecord,
    ) -> Result<(), taskgram_record::RecordError> {
        self.events.push(event.clone());
        Ok(())
    }
    fn tick(
        &mut self,
        sample: &taskgram_record::TickSample,
    ) -> Result<(), taskgram_record::RecordError> {
        self.ticks.push(sample.clone());
        Ok(())
    }
    fn finish(
        &mut self,
        _: &taskgram_record::RunSummary,
    ) -> Result<(), taskgram_record::RecordError> {
        Ok(())
    }
}

/// One message of a recording, decoded through the schema stored with its channel.
struct Decoded {
    topic: String,
    log_time_ns: u64,
    message: prost_reflect::DynamicMessage,
}

/// Every message of an MCAP file, each decoded with `prost-reflect` from the
/// descriptor set in its channel's schema record: nothing of taskgram's own
/// message types is used, as in a viewer.
fn decode_all(bytes: &[u8]) -> Vec<Decoded> {
    let mut pools = std::collections::HashMap::new();
    let mut out = Vec::new();
    for message in mcap::MessageStream::new(bytes).unwrap() {
        let message = message.unwrap();
        let channel = &message.channel;
        assert_eq!(channel.message_encoding, "protobuf", "{}", channel.topic);
        let schema = channel.schema.as_ref().expect("every channel has a schema");
        assert_eq!(schema.encoding, "protobuf", "{}", schema.name);
        let pool = pools.entry(schema.id).or_insert_with(|| {
            prost_reflect::DescriptorPool::decode(schema.data.as_ref())
                .unwrap_or_else(|e| panic!("schema {}: {e}", schema.name))
        });
        let descriptor = pool
            .get_message_by_name(&schema.name)
            .unwrap_or_else(|| panic!("schema {} describes no message {0}", schema.name));
        let decoded = prost_reflect::DynamicMessage::decode(descriptor, message.data.as_ref())
            .unwrap_or_else(|e| panic!("{}: {e}", channel.topic));
        out.push(Decoded {
            topic: channel.topic.clone(),
            log_time_ns: message.log_time,
            message: decoded,
        });
    }
    out
}

/// Field access by name, panicking with the field's name.
trait Fields {
    fn field(&self, name: &str) -> prost_reflect::Value;
    fn u64(&self, name: &str) -> u64 {
        self.field(name)
            .as_u64()
            .unwrap_or_else(|| panic!("{name}: not a uint64"))
    }
    fn f64(&self, name: &str) -> f64 {
        self.field(name)
            .as_f64()
            .unwrap_or_else(|| panic!("{name}: not a double"))
    }
    fn str(&self, name: &str) -> String {
        let v = self.field(name);
        v.as_str()
            .unwrap_or_else(|| panic!("{name}: not a string"))
            .to_string()
    }
    fn vec3(&self, name: &str) -> [f64; 3] {
        let v = self.field(name);
        let m = v
            .as_message()
            .unwrap_or_else(|| panic!("{name}: not a message"));
        [m.f64("x"), m.f64("y"), m.f64("z")]
    }
    fn list(&self, name: &str) -> Vec<prost_reflect::Value> {
        let v = self.field(name);
        v.as_list()
            .unwrap_or_else(|| panic!("{name}: not repeated"))
            .to_vec()
    }
    fn strings(&self, name: &str) -> Vec<String> {
        self.list(name)
            .iter()
            .map(|v| v.as_str().expect("a string").to_string())
            .collect()
    }
    fn doubles(&self, name: &str) -> Vec<f64> {
        self.list(name)
            .iter()
            .map(|v| v.as_f64().expect("a double"))
            .collect()
    }
}

impl Fields for prost_reflect::DynamicMessage {
    fn field(&self, name: &str) -> prost_reflect::Value {
        self.get_field_by_name(name)
            .unwrap_or_else(|| {
                panic!(
                    "no field `{name}` in {}",
                    prost_reflect::ReflectMessage::descriptor(self).full_name()
                )
            })
            .into_owned()
    }
}

fn ns(time_secs: f64) -> u64 {
    (time_secs.max(0.0) * 1e9).round() as u64
}

/// Regression guard for the schema files: a field renamed, renumbered or
/// swapped in `record.proto` (or in Foxglove's schemas as we fill them) makes
/// some value below land under the wrong name.
#[test]
fn every_channel_decodes_through_the_files_own_descriptors_to_the_runs_values() {
    let dir = tempfile::tempdir().unwrap();
    let mcap_path = dir.path().join("run.mcap");
    let scenario =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-fig1/q-push.toml");
    let (code, stdout, stderr) = taskgram(&[
        "run",
        scenario.to_str().unwrap(),
        "--mcap",
        mcap_path.to_str().unwrap(),
        "--log-every",
        "10",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let printed: serde_json::Value = serde_json::from_str(&stdout).unwrap();

    // The same run in this process, with a recorder that keeps every call: the
    // simulation is deterministic, so these are the values the recording holds.
    let sc = taskgram_exec::Scenario::load(&scenario).unwrap();
    let sim = sc.build_sim().unwrap();
    let mut capture = Capture::default();
    let opts = taskgram_exec::RunOptions {
        log_every: 10,
        stop: None,
        keep_samples: false,
    };
    let report = taskgram_exec::run_with_sim(&sc, sim, &mut capture, &opts);
    assert_eq!(printed["ticks"].as_u64(), Some(report.ticks));
    let header = capture.header.expect("begun");

    let decoded = decode_all(&std::fs::read(&mcap_path).unwrap());
    let on =
        |topic: &str| -> Vec<&Decoded> { decoded.iter().filter(|d| d.topic == topic).collect() };
    let mut topics: BTreeSet<&str> = decoded.iter().map(|d| d.topic.as_str()).collect();

    // The trace: what the run printed and what it told the recorder.
    let events = on("/taskgram/events");
    let printed_events = printed["events"].as_array().unwrap();
    assert_eq!(events.len(), printed_events.len());
    assert_eq!(events.len(), capture.events.len());
    for ((d, p), e) in events.iter().zip(printed_events).zip(&capture.events) {
        let m = &d.message;
        assert_eq!(m.str("label"), p["event"].as_str().unwrap());
        assert_eq!(m.u64("tick"), p["tick"].as_u64().unwrap());
        assert_eq!(m.f64("time_secs"), p["t"].as_f64().unwrap());
        assert_eq!(m.str("detail"), p["detail"].as_str().unwrap());
        assert_eq!(m.str("kind"), e.kind.as_str());
        assert_eq!(m.str("subject"), e.subject);
        assert_eq!(d.log_time_ns, ns(e.time_secs));
    }
    let log = on("/log");
    assert_eq!(log.len(), capture.events.len());
    for (d, e) in log.iter().zip(&capture.events) {
        let text = if e.detail.is_empty() {
            e.label.clone()
        } else {
            format!("{}: {}", e.label, e.detail)
        };
        assert_eq!(d.message.str("message"), text);
        assert_eq!(d.message.str("name"), e.subject);
    }

    // Per logged tick.
    let n = capture.ticks.len();
    assert!(n > 10, "{n} logged ticks");
    let (wrench, joints, active, tf) = (
        on("/taskgram/wrench"),
        on("/taskgram/joint_states"),
        on("/taskgram/active_tasks"),
        on("/tf"),
    );
    assert_eq!([wrench.len(), joints.len(), active.len(), tf.len()], [n; 4]);
    for (i, s) in capture.ticks.iter().enumerate() {
        for d in [wrench[i], joints[i], active[i]] {
            assert_eq!(d.message.u64("tick"), s.tick, "{}", d.topic);
            assert_eq!(d.message.f64("time_secs"), s.time_secs, "{}", d.topic);
            assert_eq!(d.log_time_ns, ns(s.time_secs), "{}", d.topic);
        }
        let w = &wrench[i].message;
        assert_eq!(w.str("sensor_frame"), header.sensor_frame);
        assert_eq!(w.vec3("force_sensor_n"), s.force_sensor_n);
        assert_eq!(w.vec3("torque_sensor_nm"), s.torque_sensor_nm);
        assert_eq!(w.vec3("force_world_n"), s.force_world_n);
        assert_eq!(w.vec3("torque_world_nm"), s.torque_world_nm);
        let j = &joints[i].message;
        assert_eq!(j.strings("name"), header.joint_names);
        assert_eq!(j.doubles("position_rad"), s.joint_positions_rad);
        assert_eq!(j.doubles("velocity_radps"), s.joint_velocities_radps);
        assert_eq!(active[i].message.strings("tasks"), s.active_tasks);

        let transforms = tf[i].message.list("transforms");
        let frames: Vec<(&str, &taskgram_record::Pose)> = header
            .bodies
            .iter()
            .zip(&s.body_poses)
            .map(|(b, p)| (b.name.as_str(), p.as_ref().expect("nothing removed")))
            .chain([(header.tool_frame.as_str(), &s.tool_pose)])
            .collect();
        assert_eq!(transforms.len(), frames.len());
        for (t, (frame, pose)) in transforms.iter().zip(frames) {
            let t = t.as_message().unwrap();
            assert_eq!(t.str("parent_frame_id"), "world");
            assert_eq!(t.str("child_frame_id"), frame);
            assert_eq!(t.vec3("translation"), pose.translation);
            let q = t.field("rotation");
            let q = q.as_message().unwrap();
            let [x, y, z, w] = pose.rotation_xyzw;
            assert_eq!(
                [q.f64("x"), q.f64("y"), q.f64("z"), q.f64("w")],
                [x, y, z, w]
            );
        }
    }

    // One channel per servo and per predicate, each message in tick order.
    let mut commands = 0;
    let mut predicates = 0;
    let mut seen = std::collections::HashMap::<String, usize>::new();
    for s in &capture.ticks {
        for c in &s.commands {
            let topic = format!("/taskgram/command/{}", c.task);
            let k = seen.entry(topic.clone()).or_default();
            let d = on(&topic)[*k];
            *k += 1;
            commands += 1;
            assert_eq!(d.message.u64("tick"), s.tick);
            assert_eq!(d.message.str("task"), c.task);
            assert_eq!(d.message.vec3("linear_mps"), c.linear_mps);
            assert_eq!(d.message.vec3("angular_radps"), c.angular_radps);
        }
        for p in &s.predicates {
            let topic = format!("/taskgram/predicate/{}", p.name);
            let k = seen.entry(topic.clone()).or_default();
            let d = on(&topic)[*k];
            *k += 1;
            predicates += 1;
            assert_eq!(d.message.u64("tick"), s.tick);
            assert_eq!(d.message.str("name"), p.name);
            assert_eq!(d.message.str("role"), p.role.as_str());
            assert_eq!(d.message.field("value").as_bool(), Some(p.value));
            assert_eq!(d.message.f64("margin"), p.margin);
        }
    }
    assert!(commands > 0 && predicates > 0);
    for (topic, k) in &seen {
        assert_eq!(on(topic).len(), *k, "{topic}: every message matched");
        topics.remove(topic.as_str());
    }

    // The scene, once: every body of the header, in the frame of its name.
    let scene = on("/scene");
    assert_eq!(scene.len(), 1);
    let entities = scene[0].message.list("entities");
    let ids: Vec<String> = entities
        .iter()
        .map(|e| e.as_message().unwrap().str("id"))
        .collect();
    let names: Vec<String> = header.bodies.iter().map(|b| b.name.clone()).collect();
    assert_eq!(ids, names);

    for t in [
        "/taskgram/events",
        "/log",
        "/taskgram/wrench",
        "/taskgram/joint_states",
        "/taskgram/active_tasks",
        "/tf",
        "/scene",
    ] {
        topics.remove(t);
    }
    assert!(topics.is_empty(), "channels not checked: {topics:?}");
}
