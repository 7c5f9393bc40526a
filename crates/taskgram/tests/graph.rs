//! `taskgram graph` as a user runs it: DOT and Mermaid on stdout, SVG through
//! Graphviz (skipped with a message when `dot` is not installed), `-o`, the
//! refusal of a file that does not parse (exit 2 with its place), and the message
//! when `--format svg` finds no `dot`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn taskgram_with(args: &[&str], path_env: Option<&str>) -> (i32, String, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_taskgram"));
    cmd.args(args).current_dir(root());
    if let Some(p) = path_env {
        cmd.env("PATH", p);
    }
    let out = cmd.output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn taskgram(args: &[&str]) -> (i32, String, String) {
    taskgram_with(args, None)
}

fn has_dot() -> bool {
    Command::new("dot").arg("-V").output().is_ok()
}

const FIG1: &str = "scenarios/paper-fig1/fig1.task";

#[test]
fn dot_is_the_default_and_names_every_network() {
    let (code, out, err) = taskgram(&["graph", FIG1]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("digraph rtn {"), "{out}");
    for cluster in ["cluster_T/t1", "cluster_T/t2", "cluster_T/t3"] {
        assert!(out.contains(cluster), "no {cluster} in {out}");
    }
    assert!(out.contains("fig1.task: main T"), "{out}");
}

#[test]
fn mermaid_is_a_flowchart() {
    let (code, out, err) = taskgram(&["graph", FIG1, "--format", "mermaid"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("flowchart LR\n"), "{out}");
    assert!(out.contains("\"C_P<br>move_to\""), "{out}");
}

#[test]
fn svg_is_drawn_by_graphviz_into_the_output_file() {
    if !has_dot() {
        println!("skipped: Graphviz's `dot` is not installed (apt-get install graphviz)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("fig1.svg");
    let (code, out, err) = taskgram(&[
        "graph",
        FIG1,
        "--format",
        "svg",
        "-o",
        out_path.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.is_empty(), "stdout should be empty with -o: {out}");
    let svg = std::fs::read_to_string(&out_path).unwrap();
    assert!(svg.contains("<svg") && svg.contains("C_P"), "{svg}");
}

#[test]
fn svg_without_graphviz_exits_2_saying_how_to_install_it() {
    let empty = tempfile::tempdir().unwrap();
    let (code, out, err) = taskgram_with(
        &["graph", FIG1, "--format", "svg"],
        Some(empty.path().to_str().unwrap()),
    );
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty(), "{out}");
    assert!(err.contains("apt-get install graphviz"), "{err}");
    assert!(err.contains("--format dot"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn a_file_that_does_not_parse_exits_2_with_its_place() {
    let (code, out, err) = taskgram(&["graph", "tests/data/bad/task/missing_arrow.task"]);
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty(), "{out}");
    assert!(
        err.contains("tests/data/bad/task/missing_arrow.task:4:5"),
        "no file:line:column in {err}"
    );
    let (code, _, err) = taskgram(&["graph", "no/such/file.task"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cannot read"), "{err}");
}

#[test]
fn help_teaches_each_format() {
    let (code, out, _) = taskgram(&["graph", "--help"]);
    assert_eq!(code, 0);
    for needle in [
        "--format svg",
        "--format mermaid",
        "| dot -Tpng",
        "```mermaid",
        "apt-get install graphviz",
    ] {
        assert!(out.contains(needle), "no {needle:?} in {out}");
    }
}
