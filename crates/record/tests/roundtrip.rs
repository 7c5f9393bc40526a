//! Both sinks write a synthetic run; the files are read back with their
//! formats' own readers (the mcap crate, rerun's `re_log_encoding`).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use foxglove::Decode;
use taskgram_record::mcap_sink::{TOPIC_EVENTS, TOPIC_LOG, TOPIC_SCENE, TOPIC_TF};
use taskgram_record::{McapRecorder, Recorder, RerunRecorder, read_trace, synthetic};

const DT_SECS: f64 = 0.001;
const TICKS: u64 = 300;

fn write_mcap(path: &Path, log_every: u64) -> Vec<taskgram_record::EventRecord> {
    let mut recorder = McapRecorder::create(path).expect("create");
    let events = synthetic::drive(&mut recorder, TICKS, DT_SECS, log_every).expect("drive");
    recorder
        .finish(&synthetic::summary(TICKS, DT_SECS))
        .expect("finish");
    events
}

/// The synthetic run recorded into an `.rrd` at `path`, every `log_every`th tick.
fn write_rrd(path: &Path, log_every: u64) {
    let mut recorder = RerunRecorder::create(path, "taskgram_test").expect("create");
    synthetic::drive(&mut recorder, TICKS, DT_SECS, log_every).expect("drive");
    recorder
        .finish(&synthetic::summary(TICKS, DT_SECS))
        .expect("finish");
}

/// Messages per topic, read with the mcap crate's message stream.
fn messages_by_topic(bytes: &[u8]) -> BTreeMap<String, Vec<Vec<u8>>> {
    let mut by_topic: BTreeMap<String, Vec<Vec<u8>>> = BTreeMap::new();
    for message in mcap::MessageStream::new(bytes).expect("stream") {
        let message = message.expect("message");
        by_topic
            .entry(message.channel.topic.clone())
            .or_default()
            .push(message.data.into_owned());
    }
    by_topic
}

#[test]
fn mcap_has_every_channel_one_transform_per_tick_and_the_trace() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    let written = write_mcap(&path, 1);
    let bytes = std::fs::read(&path).expect("read");

    // The summary section, with indexes and statistics, is there.
    let summary = mcap::Summary::read(&bytes)
        .expect("summary")
        .expect("has a summary");
    let stats = summary.stats.as_ref().expect("statistics");
    assert!(!summary.chunk_indexes.is_empty(), "chunked");
    assert_eq!(stats.attachment_count, 3);
    for (id, channel) in &summary.channels {
        let count = stats.channel_message_counts.get(id).copied().unwrap_or(0);
        assert!(count > 0, "channel `{}` has no messages", channel.topic);
        let schema = channel.schema.as_ref().expect("every channel has a schema");
        assert_eq!(schema.encoding, "protobuf");
        assert_eq!(channel.message_encoding, "protobuf");
    }
    let topics: BTreeSet<_> = summary
        .channels
        .values()
        .map(|c| c.topic.as_str())
        .collect();
    for topic in [
        TOPIC_SCENE,
        TOPIC_TF,
        TOPIC_LOG,
        TOPIC_EVENTS,
        "/taskgram/wrench",
        "/taskgram/joint_states",
        "/taskgram/active_tasks",
        "/taskgram/command/Approach",
        "/taskgram/predicate/G_Approach",
        "/taskgram/predicate/I_Approach",
        "/taskgram/predicate/contact",
    ] {
        assert!(topics.contains(topic), "missing `{topic}` in {topics:?}");
    }

    let by_topic = messages_by_topic(&bytes);
    let tf = &by_topic[TOPIC_TF];
    assert_eq!(
        tf.len() as u64,
        TICKS,
        "one FrameTransforms per logged tick"
    );
    let first = foxglove::messages::FrameTransforms::decode(tf[0].as_slice()).expect("decode tf");
    assert_eq!(
        first.transforms.len(),
        synthetic::BODIES + 1,
        "every body and the tool"
    );
    assert_eq!(first.transforms[0].parent_frame_id, "world");
    let scene = foxglove::messages::SceneUpdate::decode(by_topic[TOPIC_SCENE][0].as_slice())
        .expect("scene");
    assert_eq!(scene.entities.len(), synthetic::BODIES);
    let log = foxglove::messages::Log::decode(by_topic[TOPIC_LOG][3].as_slice()).expect("log");
    assert_eq!(
        log.level,
        foxglove::messages::log::Level::Error as i32,
        "a broken invariant is an error"
    );

    let run = read_trace(&path).expect("read_trace");
    assert_eq!(
        run.events, written,
        "the trace read back equals the trace written"
    );
    assert_eq!(run.summary, Some(synthetic::summary(TICKS, DT_SECS)));
    assert_eq!(run.program_text, synthetic::header(DT_SECS).program_text);
    assert_eq!(run.scenario_name, "synthetic");
    assert_eq!(run.attachments, synthetic::header(DT_SECS).attachments);
    assert!(run.complete);
}

#[test]
fn mcap_logging_every_tenth_tick_has_a_tenth_of_the_transforms() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    let written = write_mcap(&path, 10);
    let by_topic = messages_by_topic(&std::fs::read(&path).expect("read"));
    assert_eq!(by_topic[TOPIC_TF].len() as u64, TICKS / 10);
    assert_eq!(
        read_trace(&path).expect("read").events,
        written,
        "events are never decimated"
    );
}

#[test]
fn truncated_mcap_yields_the_trace_up_to_its_last_complete_chunk() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    let written = write_mcap(&path, 1);
    let bytes = std::fs::read(&path).expect("read");
    let mut previous = usize::MAX;
    // Cut at many places; the events recovered must always be a prefix of
    // the trace, and grow with the length kept.
    for fraction in [0.99, 0.9, 0.7, 0.5, 0.3, 0.1] {
        let cut = dir.path().join("cut.mcap");
        std::fs::write(&cut, &bytes[..(bytes.len() as f64 * fraction) as usize]).expect("write");
        let run = read_trace(&cut).expect("a cut-short file still reads");
        if run.complete {
            // Cut in the summary section: the data section is whole.
            assert_eq!(run.events, written);
            assert!(run.summary.is_some());
        } else {
            assert_eq!(run.summary, None);
        }
        assert_eq!(
            run.events[..],
            written[..run.events.len()],
            "a prefix of the trace"
        );
        assert!(run.events.len() <= previous);
        previous = run.events.len();
        assert_eq!(run.program_text, synthetic::header(DT_SECS).program_text);
    }
    assert!(
        previous < written.len(),
        "the shortest cut lost part of the trace"
    );
}

#[test]
fn killed_process_leaves_every_event_readable() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    let mut recorder = McapRecorder::create(&path).expect("create");
    let written = synthetic::drive(&mut recorder, TICKS, DT_SECS, 1).expect("drive");
    // No finish, no drop: as if the process was killed here.
    std::mem::forget(recorder);
    let run = read_trace(&path).expect("read");
    assert!(!run.complete);
    assert_eq!(
        run.events, written,
        "each event closes a chunk, so none is lost"
    );
}

#[test]
fn dropped_recorders_finish_their_files() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mcap_path = dir.path().join("run.mcap");
    let rrd_path = dir.path().join("run.rrd");
    {
        let mut mcap = McapRecorder::create(&mcap_path).expect("create");
        let mut rerun = RerunRecorder::create(&rrd_path, "taskgram_test").expect("create");
        synthetic::drive(&mut mcap, 50, DT_SECS, 1).expect("drive");
        synthetic::drive(&mut rerun, 50, DT_SECS, 1).expect("drive");
        // Dropped here without `finish`, as on an early return.
    }
    let run = read_trace(&mcap_path).expect("read");
    assert!(run.complete);
    let summary = run.summary.expect("the drop wrote a summary");
    assert_eq!(summary.outcome, "aborted");
    assert_eq!(summary.ticks, 49);
    let (entities, _) = rrd_entities(&rrd_path);
    assert!(entities.contains_key("/run/summary"));
    // The rerun sink buffers per-tick data between batches: dropping it sends them.
    assert_eq!(
        entities["/world/tool"].1, 50,
        "every buffered tick is in the file"
    );
    assert_eq!(entities["/plots/force"].1, 50);
}

#[test]
fn finish_is_idempotent() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.mcap");
    let mut recorder = McapRecorder::create(&path).expect("create");
    synthetic::drive(&mut recorder, 20, DT_SECS, 1).expect("drive");
    let summary = synthetic::summary(20, DT_SECS);
    recorder.finish(&summary).expect("first finish");
    recorder.finish(&summary).expect("second finish is a no-op");
    assert!(
        recorder.tick(&synthetic::sample(21, DT_SECS)).is_err(),
        "no writing after finish"
    );
    drop(recorder);
    assert_eq!(read_trace(&path).expect("read").summary, Some(summary));
}

/// Entity path → (archetype names, rows on the `tick` timeline) of the
/// recording store; and whether a blueprint store was found.
fn rrd_entities(path: &Path) -> (BTreeMap<String, (BTreeSet<String>, usize)>, bool) {
    use re_log_encoding::DecoderApp;
    use rerun::log::LogMsg;
    let file = std::io::BufReader::new(std::fs::File::open(path).expect("open"));
    let mut entities: BTreeMap<String, (BTreeSet<String>, usize)> = BTreeMap::new();
    let mut blueprint = false;
    for msg in DecoderApp::decode_eager(file).expect("an rrd file") {
        match msg.expect("decodes") {
            LogMsg::SetStoreInfo(info) => {
                blueprint |= info.info.store_id.kind() == rerun::StoreKind::Blueprint;
            }
            LogMsg::ArrowMsg(store_id, arrow) => {
                if store_id.kind() != rerun::StoreKind::Recording {
                    continue;
                }
                let chunk = re_chunk::Chunk::from_arrow_msg(&arrow).expect("chunk");
                let entry = entities.entry(chunk.entity_path().to_string()).or_default();
                for descriptor in chunk.component_descriptors() {
                    if let Some(archetype) = descriptor.archetype {
                        entry.0.insert(archetype.short_name().to_owned());
                    }
                }
                if chunk.timelines().keys().any(|t| t.as_str() == "tick") {
                    entry.1 += chunk.num_rows();
                }
            }
            LogMsg::BlueprintActivationCommand(_) => {}
        }
    }
    (entities, blueprint)
}

/// The timelines that index the recording store's chunks (static chunks have none).
fn rrd_timelines(path: &Path) -> BTreeSet<String> {
    use re_log_encoding::DecoderApp;
    use rerun::log::LogMsg;
    let file = std::io::BufReader::new(std::fs::File::open(path).expect("open"));
    let mut timelines = BTreeSet::new();
    for msg in DecoderApp::decode_eager(file).expect("an rrd file") {
        if let LogMsg::ArrowMsg(store_id, arrow) = msg.expect("decodes")
            && store_id.kind() == rerun::StoreKind::Recording
        {
            let chunk = re_chunk::Chunk::from_arrow_msg(&arrow).expect("chunk");
            timelines.extend(chunk.timelines().keys().map(|t| t.as_str().to_owned()));
        }
    }
    timelines
}

#[test]
fn rrd_times_are_the_simulated_ones_only() {
    // rerun stamps `log` calls with the wall clock (`log_time`) unless told not to: the
    // events, the task changes and the tool's path would then carry a time of day.
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.rrd");
    write_rrd(&path, 10);
    let timelines = rrd_timelines(&path);
    assert_eq!(
        timelines,
        BTreeSet::from(["sim_time".to_owned(), "tick".to_owned()]),
        "the recording's chunks are indexed by simulated time and tick only"
    );
}

/// Entity path → the most points any logged version of its first line strip had.
fn rrd_strip_points(path: &Path, prefix: &str) -> BTreeMap<String, usize> {
    use re_log_encoding::DecoderApp;
    use rerun::log::LogMsg;
    let file = std::io::BufReader::new(std::fs::File::open(path).expect("open"));
    let component = rerun::LineStrips3D::descriptor_strips().component;
    let mut points = BTreeMap::new();
    for msg in DecoderApp::decode_eager(file).expect("an rrd file") {
        if let LogMsg::ArrowMsg(store_id, arrow) = msg.expect("decodes")
            && store_id.kind() == rerun::StoreKind::Recording
        {
            let chunk = re_chunk::Chunk::from_arrow_msg(&arrow).expect("chunk");
            let entity = chunk.entity_path().to_string();
            if !entity.starts_with(prefix) {
                continue;
            }
            for strips in chunk.iter_component::<rerun::components::LineStrip3D>(component) {
                let n = strips.first().map_or(0, |strip| strip.0.len());
                let most = points.entry(entity.clone()).or_insert(0);
                *most = n.max(*most);
            }
        }
    }
    points
}

/// The tool's path is logged as strips of at most `TOOL_PATH_STRIP_POINTS`
/// points, each starting at the point where the previous one ended, so
/// re-logging the open strip never costs the whole path. Together they hold
/// every logged position.
#[test]
fn rrd_tool_path_is_strips_that_join() {
    use taskgram_record::rerun_sink::TOOL_PATH_STRIP_POINTS;
    const LONG_TICKS: u64 = 2500;
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.rrd");
    let mut recorder = RerunRecorder::create(&path, "taskgram_test").expect("create");
    synthetic::drive(&mut recorder, LONG_TICKS, DT_SECS, 1).expect("drive");
    recorder
        .finish(&synthetic::summary(LONG_TICKS, DT_SECS))
        .expect("finish");
    drop(recorder);

    let strips = rrd_strip_points(&path, "/world/tool_path/");
    let full = TOOL_PATH_STRIP_POINTS;
    // 1000 points, then 999 new ones after the shared first point, then the rest.
    let last = LONG_TICKS as usize - (2 * full - 1) + 1;
    assert_eq!(
        strips,
        BTreeMap::from([
            ("/world/tool_path/0".to_owned(), full),
            ("/world/tool_path/1".to_owned(), full),
            ("/world/tool_path/2".to_owned(), last),
        ])
    );
    let distinct: usize = strips.values().sum::<usize>() - (strips.len() - 1);
    assert_eq!(distinct as u64, LONG_TICKS, "every logged position, once");
}

#[test]
fn rrd_decodes_and_holds_the_entities() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.rrd");
    write_rrd(&path, 1);

    let (entities, blueprint) = rrd_entities(&path);
    assert!(blueprint, "the blueprint is in the file");
    let has = |path: &str, archetype: &str| {
        let (archetypes, _) = entities
            .get(path)
            .unwrap_or_else(|| panic!("no `{path}` in {:?}", entities.keys()));
        assert!(
            archetypes.contains(archetype),
            "`{path}` has {archetypes:?}, not {archetype}"
        );
    };
    has("/world", "ViewCoordinates");
    has("/world/links/base_link", "Transform3D");
    has("/world/links/base_link/shape_0", "Cylinders3D");
    has("/world/links/base_link/shape_0", "Transform3D");
    has("/world/links/upper_arm/shape_0", "Capsules3D");
    has("/world/links/wrist/shape_0", "Ellipsoids3D");
    has("/world/links/tool_link/shape_0", "Mesh3D");
    has("/world/objects/table/shape_0", "Boxes3D");
    has("/world/objects/ground/shape_0", "Boxes3D");
    has("/world/tool", "Transform3D");
    has("/world/tool/label", "Points3D");
    has("/world/tool_path/0", "LineStrips3D");
    has("/world/wrist_force", "Arrows3D");
    has("/plots/force", "Scalars");
    has("/plots/force", "SeriesLines");
    has("/plots/margin/G_Approach", "Scalars");
    has("/plots/joints", "Scalars");
    has("/plots/joints", "SeriesLines");
    has("/events", "TextLog");
    has("/active_task", "StateChange");
    has("/run/program", "TextDocument");
    has("/run/files/arm.urdf", "TextDocument");
    has("/run/summary", "TextDocument");
    assert_eq!(
        entities["/world/links/base_link"].1 as u64, TICKS,
        "one transform per logged tick"
    );
    assert_eq!(entities["/world/tool"].1 as u64, TICKS);
    assert_eq!(entities["/events"].1, 4, "every trace event");
}

#[test]
fn spawn_viewer_explains_how_to_install_rerun() {
    let error =
        taskgram_record::rerun_sink::spawn_viewer_with_search_path(Path::new("run.rrd"), None)
            .expect_err("no viewer on an empty search path");
    let message = error.to_string();
    assert!(
        message.contains("pip install rerun-sdk==0.36.3"),
        "{message}"
    );
}

#[test]
fn both_sinks_fit_in_a_fanout() {
    // `Fanout` holds `Box<dyn Recorder + Send>`: both sinks must be `Send`.
    let dir = tempfile::tempdir().expect("tempdir");
    let mut fanout = taskgram_record::Fanout::default();
    fanout.sinks.push(Box::new(
        McapRecorder::create(&dir.path().join("f.mcap")).expect("mcap"),
    ));
    fanout.sinks.push(Box::new(
        RerunRecorder::create(&dir.path().join("f.rrd"), "taskgram_test").expect("rrd"),
    ));
    let written = synthetic::drive(&mut fanout, 40, DT_SECS, 1).expect("drive");
    fanout
        .finish(&synthetic::summary(40, DT_SECS))
        .expect("finish");
    assert_eq!(
        read_trace(&dir.path().join("f.mcap")).expect("read").events,
        written
    );
}

/// A `remove` fault takes a body out of the world mid-run: its pose is then
/// `None`. Regression test: the rerun sink put the tool's pose into the
/// removed body's column and then failed every batch ("All timelines in a
/// chunk must have the same number of timestamps"); the MCAP sink sent the
/// removed body's stale frame.
#[test]
fn a_body_removed_mid_run_leaves_both_files_consistent() {
    const REMOVED_AT: u64 = 150;
    let dir = tempfile::tempdir().expect("tempdir");
    let header = synthetic::header(DT_SECS);
    let removed = header.bodies.len() - 1;
    let removed_name = header.bodies[removed].name.clone();
    let mcap_path = dir.path().join("run.mcap");
    let rrd_path = dir.path().join("run.rrd");
    let mut fan = taskgram_record::Fanout::default();
    fan.sinks
        .push(Box::new(McapRecorder::create(&mcap_path).expect("mcap")));
    fan.sinks.push(Box::new(
        RerunRecorder::create(&rrd_path, "taskgram_test").expect("rerun"),
    ));
    fan.begin(&header).expect("begin");
    for tick in 0..TICKS {
        let mut sample = synthetic::sample(tick, DT_SECS);
        if tick >= REMOVED_AT {
            sample.body_poses[removed] = None;
        }
        fan.tick(&sample).expect("every tick records");
    }
    fan.finish(&synthetic::summary(TICKS, DT_SECS))
        .expect("finish");
    drop(fan);

    let bytes = std::fs::read(&mcap_path).expect("read");
    let by_topic = messages_by_topic(&bytes);
    let frames: Vec<Vec<String>> = by_topic[TOPIC_TF]
        .iter()
        .map(|data| {
            let tf = foxglove::messages::FrameTransforms::decode(data.as_slice()).expect("tf");
            tf.transforms
                .into_iter()
                .map(|t| t.child_frame_id)
                .collect()
        })
        .collect();
    assert_eq!(frames.len() as u64, TICKS);
    let before = &frames[REMOVED_AT as usize - 1];
    let after = &frames[REMOVED_AT as usize];
    assert!(before.contains(&removed_name));
    assert_eq!(after.len(), before.len() - 1, "{after:?}");
    assert!(
        !after.contains(&removed_name),
        "no frame for a removed body"
    );
    let deletions: Vec<String> = by_topic[TOPIC_SCENE]
        .iter()
        .flat_map(|data| {
            let update = foxglove::messages::SceneUpdate::decode(data.as_slice()).expect("scene");
            update.deletions.into_iter().map(|d| d.id)
        })
        .collect();
    assert_eq!(
        deletions,
        std::slice::from_ref(&removed_name),
        "its geometry leaves the scene"
    );

    let (entities, _) = rrd_entities(&rrd_path);
    let object = |name: &str| format!("/world/objects/{name}");
    assert_eq!(
        entities[&object(&removed_name)].1 as u64,
        REMOVED_AT + 1,
        "its transforms, then a Clear"
    );
    assert_eq!(
        entities["/world/tool"].1 as u64, TICKS,
        "the tool keeps its own column"
    );
    assert_eq!(entities["/plots/force"].1 as u64, TICKS);
}

/// The scalars of `entity`'s `Scalars` rows, in tick order, and its series' names.
fn rrd_series(path: &Path, entity: &str) -> (Vec<(i64, Vec<f64>)>, Vec<String>) {
    use re_log_encoding::DecoderApp;
    use rerun::log::LogMsg;
    let scalars = rerun::Scalars::descriptor_scalars().component;
    let names = rerun::SeriesLines::descriptor_names().component;
    let file = std::io::BufReader::new(std::fs::File::open(path).expect("open"));
    let (mut rows, mut series) = (Vec::new(), Vec::new());
    for msg in DecoderApp::decode_eager(file).expect("an rrd file") {
        let LogMsg::ArrowMsg(store_id, arrow) = msg.expect("decodes") else {
            continue;
        };
        let chunk = re_chunk::Chunk::from_arrow_msg(&arrow).expect("chunk");
        if store_id.kind() != rerun::StoreKind::Recording || chunk.entity_path() != &entity.into() {
            continue;
        }
        for row in chunk.iter_slices::<String>(names) {
            series = row.iter().map(ToString::to_string).collect();
        }
        let ticks = chunk.iter_component_indices(re_chunk::TimelineName::from("tick"), scalars);
        for ((t, _), values) in ticks.zip(chunk.iter_slices::<f64>(scalars)) {
            rows.push((t.as_i64(), values.to_vec()));
        }
    }
    rows.sort_by_key(|(t, _)| *t);
    (rows, series)
}

#[test]
fn rrd_plots_hold_a_series_per_force_axis_and_per_joint() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.rrd");
    write_rrd(&path, 1);
    let header = synthetic::header(DT_SECS);
    let (force, axes) = rrd_series(&path, "/plots/force");
    assert_eq!(axes, ["x", "y", "z"]);
    assert_eq!(force.len() as u64, TICKS);
    let (joints, names) = rrd_series(&path, "/plots/joints");
    assert_eq!(names, header.joint_names);
    assert_eq!(joints.len() as u64, TICKS);
    for tick in [0, 1, 137, TICKS - 1] {
        let sample = synthetic::sample(tick, DT_SECS);
        let (t, f) = &force[tick as usize];
        assert_eq!(*t as u64, tick);
        assert_eq!(f.as_slice(), sample.force_world_n.as_slice(), "tick {tick}");
        let (t, q) = &joints[tick as usize];
        assert_eq!(*t as u64, tick);
        assert_eq!(q, &sample.joint_positions_rad, "tick {tick}");
    }
}

#[test]
fn rrd_has_a_transform_row_only_when_a_body_moved() {
    const MOVED_AT: u64 = 200;
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("run.rrd");
    let header = synthetic::header(DT_SECS);
    let still = header.bodies.len() - 1;
    let still_path = format!("/world/objects/{}", header.bodies[still].name);
    let mut recorder = RerunRecorder::create(&path, "taskgram_test").expect("create");
    recorder.begin(&header).expect("begin");
    let parked = synthetic::sample(0, DT_SECS).body_poses[still];
    for tick in 0..TICKS {
        let mut sample = synthetic::sample(tick, DT_SECS);
        // It stands still, then is moved once (a `move` fault) and stands there.
        if tick < MOVED_AT {
            sample.body_poses[still] = parked;
        } else {
            sample.body_poses[still] = synthetic::sample(MOVED_AT, DT_SECS).body_poses[still];
        }
        recorder.tick(&sample).expect("tick");
    }
    recorder
        .finish(&synthetic::summary(TICKS, DT_SECS))
        .expect("finish");
    let (entities, _) = rrd_entities(&path);
    assert_eq!(
        entities[&still_path].1, 2,
        "its first pose and where it was moved to"
    );
    assert_eq!(
        entities["/world/tool"].1 as u64, TICKS,
        "the tool moves every tick"
    );
}
