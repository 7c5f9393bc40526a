//! The corpus of bad inputs under `tests/data/bad/`: each file names, in
//! `// expect: CODE LINE:COL MESSAGE` (or `# expect:` in TOML and XML
//! comments), the diagnostic it must produce. Every one must exit with code
//! 2, name its place, print no backtrace and write nothing to stdout.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

struct Expect {
    code: String,
    line_col: String,
    message: String,
}

fn expectations(text: &str) -> Vec<Expect> {
    text.lines()
        .filter_map(|l| {
            let l = l.trim_start_matches(['/', '#', '<', '!', '-', ' ']);
            let rest = l.strip_prefix("expect: ")?;
            let mut parts = rest.splitn(3, ' ');
            Some(Expect {
                code: parts.next()?.to_string(),
                line_col: parts.next()?.to_string(),
                message: parts.next().unwrap_or("").trim().to_string(),
            })
        })
        .collect()
}

fn run_corpus(dir: &str, args: &[&str]) -> usize {
    let dir = repo().join("tests/data/bad").join(dir);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    let mut failures = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let exp = expectations(&text);
        assert!(!exp.is_empty(), "{} has no `expect:` line", f.display());
        let out = Command::new(env!("CARGO_BIN_EXE_taskgram"))
            .args(args)
            .arg(f)
            .env("NO_COLOR", "1")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        let mut problems = Vec::new();
        if out.status.code() != Some(2) {
            problems.push(format!("exit code {:?}, not 2", out.status.code()));
        }
        if stderr.contains("panicked") || stderr.contains("RUST_BACKTRACE") {
            problems.push("a panic".to_string());
        }
        if !out.stdout.is_empty() {
            problems.push("output on stdout".to_string());
        }
        for e in &exp {
            // The rendered report: `[CODE] Error: MESSAGE` then `╭─[ FILE:LINE:COL ]`.
            let head = format!("[{}] Error: {}", e.code, e.message);
            let place = format!("{name}:{} ]", e.line_col);
            let found = stderr
                .split(&format!("[{}] Error:", e.code))
                .skip(1)
                .any(|report| {
                    let report = format!("[{}] Error:{report}", e.code);
                    report.starts_with(&head) && report.lines().take(3).any(|l| l.contains(&place))
                });
            if !found {
                problems.push(format!("no `{head}` at {place}"));
            }
        }
        if !problems.is_empty() {
            failures.push(format!("{name}: {}\n{stderr}", problems.join("; ")));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    files.len()
}

#[test]
fn bad_task_files_are_reported_with_their_place() {
    let n = run_corpus("task", &["traces"]);
    assert!(n >= 30, "only {n} bad .task files");
}
