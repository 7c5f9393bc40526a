//! Bad scenario files (`tests/data/bad/scenario/*.toml`) are refused before
//! the run with a message naming the file (and line and column where there
//! is one), exit code 2, no panic and nothing on stdout. Each file's first
//! line is `# expect: CODE FILE:LINE:COL MESSAGE`, or `# expect: - FILE
//! MESSAGE` for errors without a line (URDF problems name the file).

use std::path::Path;
use std::process::Command;

#[test]
fn bad_scenarios_are_refused_with_their_place() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/bad/scenario");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 5);
    let mut failures = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let first = text.lines().next().unwrap_or("");
        let rest = first
            .strip_prefix("# expect: ")
            .unwrap_or_else(|| panic!("{}: no expect line", f.display()));
        let mut parts = rest.splitn(3, ' ');
        let (code, place, message) = (
            parts.next().unwrap(),
            parts.next().unwrap(),
            parts.next().unwrap(),
        );
        let out = Command::new(env!("CARGO_BIN_EXE_taskgram"))
            .arg("run")
            .arg(f)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        let ok = out.status.code() == Some(2)
            && out.stdout.is_empty()
            && !stderr.contains("panicked")
            && stderr.contains(message)
            && (code == "-" || stderr.contains(&format!("[{code}] Error: {message}")))
            && (stderr.contains(&format!("{place} ]")) || (code == "-" && stderr.contains(place)));
        if !ok {
            failures.push(format!(
                "{}: exit {:?}\n{stderr}",
                f.display(),
                out.status.code()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
