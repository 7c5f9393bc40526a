//! ARCHITECTURE.md stays true: every crate under `crates/` has its
//! paragraph, every dependency between taskgram's crates is one the layers
//! allow, and the crates below the binary keep the simulation and the
//! recording SDKs out.

use std::collections::BTreeSet;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// The crate graph the layers allow: each crate, and the taskgram crates it
/// may depend on (normal, build or dev dependency). A new crate gets its row
/// here and its paragraph in ARCHITECTURE.md; an edge that is not here fails.
const ALLOWED: &[(&str, &[&str])] = &[
    ("taskgram-language", &[]),
    ("taskgram-traces", &["taskgram-language"]),
    ("taskgram-sim", &[]),
    ("taskgram-record", &[]),
    (
        "taskgram-exec",
        &[
            "taskgram-language",
            "taskgram-traces",
            "taskgram-sim",
            "taskgram-record",
        ],
    ),
    (
        "taskgram-suite",
        &[
            "taskgram-language",
            "taskgram-traces",
            "taskgram-exec",
            "taskgram-record",
        ],
    ),
    (
        "taskgram",
        &[
            "taskgram-language",
            "taskgram-traces",
            "taskgram-exec",
            "taskgram-record",
            "taskgram-suite",
        ],
    ),
];

/// Crates that must build without the rerun SDK: they may use
/// `taskgram-record` only without its default features (the model and the
/// `Recorder` trait), and never rerun itself.
const WITHOUT_RERUN: &[&str] = &[
    "taskgram-language",
    "taskgram-traces",
    "taskgram-sim",
    "taskgram-exec",
    "taskgram-suite",
];

/// A crate's manifest, parsed.
struct Manifest {
    dir: String,
    name: String,
    toml: toml::Table,
}

fn manifests() -> Vec<Manifest> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(root().join("crates")).unwrap() {
        let dir = entry.unwrap().path();
        let Ok(text) = std::fs::read_to_string(dir.join("Cargo.toml")) else {
            continue;
        };
        let toml: toml::Table = text.parse().unwrap();
        let name = toml["package"]["name"].as_str().unwrap().to_string();
        let dir = dir.file_name().unwrap().to_string_lossy().to_string();
        out.push(Manifest { dir, name, toml });
    }
    out.sort_by(|a, b| a.dir.cmp(&b.dir));
    out
}

/// The dependency tables of a manifest: (section, name, spec).
fn dependencies(m: &Manifest) -> Vec<(&'static str, String, toml::Value)> {
    let mut out = Vec::new();
    for section in ["dependencies", "build-dependencies", "dev-dependencies"] {
        if let Some(table) = m.toml.get(section).and_then(|t| t.as_table()) {
            for (name, spec) in table {
                out.push((section, name.clone(), spec.clone()));
            }
        }
    }
    out
}

/// The workspace's declaration of a dependency inherited with `workspace = true`.
fn workspace_spec(name: &str) -> Option<toml::Value> {
    let text = std::fs::read_to_string(root().join("Cargo.toml")).unwrap();
    let toml: toml::Table = text.parse().unwrap();
    toml["workspace"]["dependencies"].get(name).cloned()
}

#[test]
fn every_crate_is_in_the_code_map() {
    let arch = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    for m in manifests() {
        assert!(
            arch.contains(&format!("### `crates/{}`", m.dir)),
            "ARCHITECTURE.md has no section for crates/{}",
            m.dir
        );
    }
}

#[test]
fn every_edge_between_crates_is_allowed() {
    let manifests = manifests();
    assert!(manifests.len() >= 6, "found {} crates", manifests.len());
    for m in &manifests {
        let Some((_, allowed)) = ALLOWED.iter().find(|(name, _)| *name == m.name) else {
            panic!(
                "crates/{} (`{}`) has no row in ALLOWED: say which crates it may use",
                m.dir, m.name
            );
        };
        for (section, dep, _) in dependencies(m) {
            if dep.starts_with("taskgram") {
                assert!(
                    allowed.contains(&dep.as_str()),
                    "{} may not depend on {dep} ([{section}]); allowed: {allowed:?}",
                    m.name
                );
            }
        }
    }
}

#[test]
fn the_allowed_edges_point_down_the_layers() {
    // Every allowed edge goes to a crate listed before it: no cycle can be allowed.
    for (i, (name, deps)) in ALLOWED.iter().enumerate() {
        let below: BTreeSet<&str> = ALLOWED[..i].iter().map(|(n, _)| *n).collect();
        for d in *deps {
            assert!(below.contains(d), "{name} -> {d} points up");
        }
    }
}

#[test]
fn crates_below_the_binary_build_without_rerun() {
    for m in manifests() {
        if !WITHOUT_RERUN.contains(&m.name.as_str()) {
            continue;
        }
        for (section, dep, spec) in dependencies(&m) {
            if section == "dev-dependencies" {
                continue;
            }
            assert!(
                !dep.starts_with("rerun") && !dep.starts_with("re_"),
                "{} depends on {dep}",
                m.name
            );
            if dep == "taskgram-record" {
                let inherited = spec.get("workspace").and_then(|w| w.as_bool()) == Some(true);
                let declared = if inherited {
                    workspace_spec(&dep).expect("declared in the workspace")
                } else {
                    spec.clone()
                };
                assert_eq!(
                    declared.get("default-features").and_then(|d| d.as_bool()),
                    Some(false),
                    "{} must use taskgram-record without default features",
                    m.name
                );
                let features: Vec<&str> = spec
                    .get("features")
                    .and_then(|f| f.as_array())
                    .map(|f| f.iter().filter_map(|x| x.as_str()).collect())
                    .unwrap_or_default();
                assert!(
                    !features.contains(&"rerun"),
                    "{} turns on the rerun sink",
                    m.name
                );
            }
        }
    }
}

#[test]
fn language_crates_depend_on_no_simulation_or_recording() {
    for m in manifests() {
        if !["taskgram-language", "taskgram-traces"].contains(&m.name.as_str()) {
            continue;
        }
        for (section, dep, _) in dependencies(&m) {
            if section == "dev-dependencies" {
                continue;
            }
            for banned in ["rapier", "parry", "nalgebra", "rerun", "mcap", "foxglove"] {
                assert!(!dep.contains(banned), "{} depends on {dep}", m.name);
            }
        }
    }
}

#[test]
fn the_suite_depends_on_neither_the_binary_nor_a_recording_sink() {
    let manifest = std::fs::read_to_string(root().join("crates/suite/Cargo.toml")).unwrap();
    let deps = manifest.split("[dev-dependencies]").next().unwrap();
    for line in deps.lines().map(str::trim) {
        let name = line.split(['=', '.', ' ']).next().unwrap_or_default();
        assert!(
            !["taskgram", "rerun", "mcap", "clap", "indicatif", "ctrlc"].contains(&name),
            "crates/suite depends on {name}: `{line}`"
        );
        if name == "taskgram-record" {
            // The workspace declares it without default features: the model and the trait.
            assert!(
                !line.contains("features"),
                "crates/suite turns on recording sinks: `{line}`"
            );
        }
    }
    assert!(
        deps.contains("taskgram-record.workspace = true"),
        "the suite records through `taskgram-record` without its sinks"
    );
}
