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
            "../../robots/ur5e_probe/ur5e_probe.urdf"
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
    assert_eq!(out.trim(), r#"{"member":true,"outcome":"failure"}"#);

    // rrd, with rerun's own decoder: the arm, the world and the plots are there.
    use re_log_encoding::DecoderApp;
    use rerun::log::LogMsg;
    let file = std::io::BufReader::new(std::fs::File::open(&rrd_path).unwrap());
    let mut entities = BTreeSet::new();
    for msg in DecoderApp::decode_eager(file).unwrap() {
        if let LogMsg::ArrowMsg(store, arrow) = msg.unwrap()
            && store.kind() == rerun::StoreKind::Recording
        {
            let chunk = re_chunk::Chunk::from_arrow_msg(&arrow).unwrap();
            entities.insert(chunk.entity_path().to_string());
        }
    }
    for e in [
        "/world/tool",
        "/world/objects/table",
        "/world/wrist_force",
        "/events",
        "/plots/force/z",
    ] {
        assert!(entities.contains(e), "no entity `{e}` in {entities:?}");
    }
    assert!(entities.iter().any(|e| e.starts_with("/world/links/")));
    assert!(entities.iter().any(|e| e.starts_with("/plots/margin/")));
}
