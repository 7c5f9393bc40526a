//! Every `--format json` output validates against its JSON Schema in
//! `docs/schemas/`: the real commands run on the bundled programs,
//! scenarios and suites, and each output is checked with the `jsonschema`
//! crate. The schemas forbid unknown fields and require every field, so an
//! output that gains, loses or retypes a field without its schema fails.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs taskgram in the repository's root; returns (exit code, stdout, stderr).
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

/// The validator of `docs/schemas/NAME.schema.json`; the schema itself must
/// be valid JSON Schema.
fn schema(name: &str) -> jsonschema::Validator {
    let path = root().join(format!("docs/schemas/{name}.schema.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let schema: serde_json::Value = serde_json::from_str(&text).unwrap();
    jsonschema::meta::validate(&schema)
        .unwrap_or_else(|e| panic!("{name}.schema.json is not a JSON Schema: {e}"));
    jsonschema::validator_for(&schema).unwrap_or_else(|e| panic!("{name}.schema.json: {e}"))
}

/// Parses one output and checks it against the schema; returns it.
#[track_caller]
fn validate(validator: &jsonschema::Validator, what: &str, output: &str) -> serde_json::Value {
    let value: serde_json::Value =
        serde_json::from_str(output).unwrap_or_else(|e| panic!("{what}: not JSON ({e}): {output}"));
    let errors: Vec<String> = validator
        .iter_errors(&value)
        .map(|e| format!("at {}: {e}", e.instance_path()))
        .collect();
    assert!(
        errors.is_empty(),
        "{what} does not match its schema:\n{}",
        errors.join("\n")
    );
    value
}

/// The bundled programs: every `.task` under `scenarios/` and the test programs.
fn programs() -> Vec<String> {
    let mut out = Vec::new();
    for dir in ["scenarios", "tests/data/programs"] {
        let mut stack = vec![root().join(dir)];
        while let Some(d) = stack.pop() {
            for entry in std::fs::read_dir(&d).unwrap() {
                let path = entry.unwrap().path();
                if path.is_dir() {
                    stack.push(path);
                } else if path.extension().is_some_and(|e| e == "task") {
                    let rel = path.strip_prefix(root()).unwrap();
                    out.push(rel.display().to_string());
                }
            }
        }
    }
    out.sort();
    assert!(out.len() >= 10, "found {} programs", out.len());
    out
}

#[test]
fn traces_outputs_match_their_schema() {
    let v = schema("traces");
    for program in programs() {
        let (code, out, err) = taskgram(&["traces", &program, "--format", "json"]);
        assert_eq!(code, 0, "{program}: {err}");
        let json = validate(&v, &format!("traces {program}"), &out);
        assert!(
            json.get("complete_max_len").is_none(),
            "{program} listed whole"
        );
    }
    // Stopped by --limit, and by the work limit (then `complete_max_len` is there).
    let (_, out, _) = taskgram(&[
        "traces",
        "scenarios/examples/search.task",
        "--limit",
        "2",
        "--format",
        "json",
    ]);
    let json = validate(&v, "traces --limit 2", &out);
    assert_eq!(json["traces"].as_array().unwrap().len(), 2);
    assert_eq!(json["truncated"], true);
    let (_, out, _) = taskgram(&[
        "traces",
        "tests/data/slow/parallel_recursion.task",
        "--max-len",
        "12",
        "--work-limit",
        "200000",
        "--format",
        "json",
    ]);
    let json = validate(&v, "traces at the work limit", &out);
    assert_eq!(json["exhausted"], true, "{out}");
    assert!(json.get("complete_max_len").is_some(), "{out}");
}

#[test]
fn check_outputs_match_their_schema() {
    let v = schema("check");
    let fig1 = "scenarios/paper-fig1/fig1.task";
    for (trace, member) in [
        ("C_P G_P C_Q ¬I_Q", true),
        ("C_P G_P C_Q G_Q C_R G_R", true),
        ("C_P C_Q", false),
        ("C_P G_P", false),
        ("C_P G_P C_Q G_Q C_R G_R C_P", false),
    ] {
        let (code, out, err) = taskgram(&["check", fig1, "--trace", trace, "--format", "json"]);
        assert_eq!(code, if member { 0 } else { 1 }, "{trace}: {err}");
        let json = validate(&v, &format!("check {trace}"), &out);
        assert_eq!(json["member"], member, "{trace}");
    }
}

#[test]
fn analyse_outputs_match_their_schema() {
    let v = schema("analyse");
    let mut warned = false;
    for program in programs() {
        let (code, out, err) = taskgram(&["analyse", &program, "--format", "json"]);
        assert_eq!(code, 0, "{program}: {err}");
        let json = validate(&v, &format!("analyse {program}"), &out);
        warned |= !json["diagnostics"].as_array().unwrap().is_empty();
    }
    assert!(warned, "some bundled program has a warning to report");
}

#[test]
fn run_and_trace_outputs_match_their_schemas() {
    let run = schema("run");
    let trace = schema("trace");
    let dir = tempfile::tempdir().unwrap();
    for scenario in [
        "scenarios/paper-fig1/q-push.toml",
        "scenarios/paper-fig1/p-obstacle.toml",
    ] {
        let mcap = dir.path().join("run.mcap");
        let mcap = mcap.to_str().unwrap();
        let (code, out, err) = taskgram(&["run", scenario, "--format", "json", "--mcap", mcap]);
        assert_eq!(code, 0, "{scenario}: {err}");
        let json = validate(&run, &format!("run {scenario}"), &out);
        assert!(!json["events"].as_array().unwrap().is_empty());
        let (code, out, err) = taskgram(&["trace", mcap, "--format", "json"]);
        assert_eq!(code, 0, "{err}");
        let read = validate(&trace, &format!("trace of {scenario}"), &out);
        assert_eq!(
            read["events"], json["events"],
            "the trace read back is the run's"
        );
    }
}

#[test]
fn test_and_merge_reports_match_their_schema() {
    let v = schema("test-report");
    // One run, repeated (the determinism check), and a file that does not load.
    let (code, out, err) = taskgram(&[
        "test",
        "tests/data/suite/pass",
        "--repeat",
        "2",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let json = validate(&v, "test tests/data/suite/pass", &out);
    assert!(json["scenarios"][0]["repeat"].is_object());
    let (code, out, _) = taskgram(&["test", "tests/data/suite/bad", "--format", "json"]);
    assert_eq!(code, 2);
    let json = validate(&v, "test tests/data/suite/bad", &out);
    assert_eq!(json["scenarios"][0]["end"], "error");

    // A sweep in two shards, and their merge.
    let dir = tempfile::tempdir().unwrap();
    let mut shards = Vec::new();
    for shard in ["0/2", "1/2"] {
        let file = dir.path().join(format!("shard{}.json", &shard[..1]));
        let file = file.to_str().unwrap().to_string();
        let (code, out, err) = taskgram(&[
            "test",
            "tests/data/suite/sweep",
            "--shard",
            shard,
            "--format",
            "json",
            "--output",
            &file,
        ]);
        assert!(code == 0 || code == 1, "{err}");
        let json = validate(&v, &format!("test --shard {shard}"), &out);
        assert!(json["shard"].is_object());
        assert!(!json["sweeps"].as_array().unwrap().is_empty());
        shards.push(file);
    }
    let mut args = vec!["merge", "--format", "json"];
    args.extend(shards.iter().map(String::as_str));
    args.extend(["--require-coverage", "points=100%,traces=50%"]);
    let (code, out, err) = taskgram(&args);
    assert!(code == 0 || code == 1, "{err}");
    let json = validate(&v, "merge --require-coverage", &out);
    assert!(json["shard"].is_null());
    assert!(json["coverage_gate"]["programs"][0]["points"].is_object());

    // Programs that cannot run (abstract tasks): not gated; search-else.task, whose two
    // scenarios realize one of its five outcome points, is, and fails the gate.
    let (code, out, err) = taskgram(&[
        "test",
        "scenarios/examples",
        "--format",
        "json",
        "--require-coverage",
        "points=100%",
    ]);
    assert_eq!(code, 1, "{err}");
    let json = validate(&v, "test scenarios/examples --require-coverage", &out);
    let programs = json["coverage_gate"]["programs"].as_array().unwrap();
    assert!(programs[0]["not_gated"].is_string(), "{programs:?}");
    assert!(
        programs
            .iter()
            .any(|p| p["not_gated"].is_null() && p["points"]["passed"] == false),
        "{programs:?}"
    );
}

#[test]
fn verify_outputs_match_their_schema() {
    let v = schema("verify");
    let fig1 = "scenarios/paper-fig1/fig1.task";
    // The file's two properties hold; `eventually success` does not (a
    // failure ends some traces), so it gets a counterexample.
    let (code, out, err) = taskgram(&[
        "verify",
        fig1,
        "--property",
        "eventually success",
        "--format",
        "json",
    ]);
    assert_eq!(code, 1, "{err}");
    let json = validate(&v, "verify fig1", &out);
    let props = json["properties"].as_array().unwrap();
    assert_eq!(props.len(), 3, "{out}");
    assert_eq!(props[0]["holds"], true, "{out}");
    assert_eq!(props[2]["holds"], false, "{out}");
    assert!(props[2]["counterexample"]["events"].is_array(), "{out}");
    // Every bundled program, with its own properties (some of the test
    // programs' properties do not hold, on purpose) and one that always does.
    for program in programs() {
        let (code, out, err) = taskgram(&[
            "verify",
            &program,
            "--property",
            "always (success -> true)",
            "--format",
            "json",
        ]);
        assert!(code == 0 || code == 1, "{program}: {code} {err}");
        validate(&v, &format!("verify {program}"), &out);
    }
}
