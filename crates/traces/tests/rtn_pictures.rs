//! The Recursive Transition Networks of bundled programs as DOT and Mermaid
//! (snapshots, reviewed in the diff), and every bundled program's DOT rendered by
//! Graphviz when `dot` is installed.

use std::path::{Path, PathBuf};
use taskgram_traces::rtn::{self, Rtn};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn network(rel: &str) -> Rtn {
    let text = std::fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
    let (program, analysis) =
        taskgram_traces::analyse_source(&text).unwrap_or_else(|d| panic!("{rel}: {d:#?}"));
    Rtn::new(&program, &analysis)
}

/// The file's name, as `taskgram graph` heads the picture.
fn title(rel: &str) -> &str {
    rel.rsplit('/').next().unwrap_or(rel)
}

macro_rules! pictures {
    ($($name:ident: $path:literal,)*) => {$(
        mod $name {
            #[test]
            fn dot() {
                let g = super::network($path);
                insta::assert_snapshot!(taskgram_traces::rtn::dot::write(&g, super::title($path)));
            }

            #[test]
            fn mermaid() {
                let g = super::network($path);
                insta::assert_snapshot!(taskgram_traces::rtn::mermaid::write(&g, super::title($path)));
            }
        }
    )*};
}

pictures! {
    fig1: "scenarios/paper-fig1/fig1.task",
    alternation: "scenarios/examples/alternation.task",
    preshape: "scenarios/preshape/preshape.task",
    search_else: "scenarios/examples/search-else.task",
    peg_in_hole: "scenarios/peg-in-hole/insert.task",
}

/// Every `.task` file under `dir`, sorted.
fn task_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            task_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "task") {
            out.push(p);
        }
    }
}

#[test]
fn every_bundled_programs_dot_renders_with_graphviz() {
    use std::io::Write;
    use std::process::{Command, Stdio};
    if Command::new("dot").arg("-V").output().is_err() {
        println!("skipped: Graphviz's `dot` is not installed (apt-get install graphviz)");
        return;
    }
    let mut files = Vec::new();
    task_files(&root().join("scenarios"), &mut files);
    task_files(&root().join("tests/data/programs"), &mut files);
    assert!(files.len() >= 10, "found only {files:?}");
    for path in files {
        let text = std::fs::read_to_string(&path).expect("readable");
        // tests/data/programs holds programs with warnings too; all of them compile.
        let (program, analysis) = taskgram_traces::analyse_source(&text)
            .unwrap_or_else(|d| panic!("{}: {d:#?}", path.display()));
        let dot = rtn::dot::write(&Rtn::new(&program, &analysis), &path.display().to_string());
        let mut child = Command::new("dot")
            .arg("-Tsvg")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("dot starts");
        child
            .stdin
            .take()
            .expect("stdin")
            .write_all(dot.as_bytes())
            .expect("write");
        let out = child.wait_with_output().expect("dot ends");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success() && stderr.trim().is_empty(),
            "{}: dot -Tsvg failed: {stderr}",
            path.display()
        );
        let svg = String::from_utf8_lossy(&out.stdout);
        assert!(svg.contains("<svg"), "{}: no SVG", path.display());
    }
}
