//! The README shows what taskgram prints: every "`taskgram ARGS` prints:" in it is followed by a
//! fenced block, and running `taskgram ARGS` from the repository's root prints that block. In
//! the block, `…` stands for text that depends on the machine (the wall time, the real-time
//! factor), and a line `...` for the rest of the output, left out. The figure-1 output the
//! README showed was once from an older solver (its `G_R` 5 ms off); this keeps it true.

use std::path::Path;
use std::process::Command;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// A shown output: the arguments after `taskgram`, and the block's lines.
struct Shown {
    args: Vec<String>,
    lines: Vec<String>,
    /// The README's line of the "prints:" sentence, for the failure's message.
    at_line: usize,
}

fn shown_outputs(readme: &str) -> Vec<Shown> {
    let lines: Vec<&str> = readme.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let Some(command) = line
            .strip_prefix("`taskgram ")
            .and_then(|l| l.strip_suffix("` prints:"))
        else {
            continue;
        };
        let fence = lines[i + 1..]
            .iter()
            .position(|l| l.trim().starts_with("```"))
            .map(|p| i + 1 + p)
            .unwrap_or_else(|| panic!("README.md:{}: no block after it", i + 1));
        let end = lines[fence + 1..]
            .iter()
            .position(|l| l.trim() == "```")
            .map(|p| fence + 1 + p)
            .unwrap_or_else(|| panic!("README.md:{}: the block does not end", fence + 1));
        out.push(Shown {
            args: command.split_whitespace().map(str::to_owned).collect(),
            lines: lines[fence + 1..end]
                .iter()
                .map(|l| (*l).to_owned())
                .collect(),
            at_line: i + 1,
        });
    }
    out
}

/// Whether `actual` is `pattern` with each `…` standing for any text.
fn line_matches(pattern: &str, actual: &str) -> bool {
    let mut pieces = pattern.split('…');
    let first = pieces.next().unwrap_or("");
    let Some(mut rest) = actual.strip_prefix(first) else {
        return false;
    };
    let pieces: Vec<&str> = pieces.collect();
    for (k, piece) in pieces.iter().enumerate() {
        if k + 1 == pieces.len() {
            return rest.ends_with(piece);
        }
        match rest.find(piece) {
            Some(at) => rest = &rest[at + piece.len()..],
            None => return false,
        }
    }
    rest.is_empty()
}

/// The first difference between the block and the output, if any.
fn difference(shown: &[String], printed: &str) -> Option<String> {
    let printed: Vec<&str> = printed.lines().collect();
    for (k, pattern) in shown.iter().enumerate() {
        if pattern == "..." {
            return None;
        }
        match printed.get(k) {
            Some(actual) if line_matches(pattern, actual) => {}
            Some(actual) => {
                return Some(format!(
                    "line {}: the README shows\n  {pattern}\nbut taskgram prints\n  {actual}",
                    k + 1
                ));
            }
            None => return Some(format!("line {}: taskgram's output ends before it", k + 1)),
        }
    }
    (printed.len() > shown.len()).then(|| {
        format!(
            "taskgram prints more after the README's last line:\n  {}",
            printed[shown.len()]
        )
    })
}

#[test]
fn every_output_the_readme_shows_is_what_taskgram_prints() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let shown = shown_outputs(&readme);
    // The figure-1 run and the paper program's traces, at least.
    assert!(shown.len() >= 2, "{} shown outputs", shown.len());
    for s in &shown {
        let out = Command::new(env!("CARGO_BIN_EXE_taskgram"))
            .args(&s.args)
            .current_dir(root())
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "taskgram {}: {:?}",
            s.args.join(" "),
            out
        );
        let printed = String::from_utf8_lossy(&out.stdout);
        if let Some(d) = difference(&s.lines, &printed) {
            panic!(
                "README.md:{}: `taskgram {}`, {d}",
                s.at_line,
                s.args.join(" ")
            );
        }
    }
}

#[test]
fn the_comparison_takes_ellipses_for_what_depends_on_the_machine() {
    assert!(line_matches(
        "simulated 8.683 s in 8683 ticks, … s wall, …× real time",
        "simulated 8.683 s in 8683 ticks, 0.112 s wall, 77.5× real time"
    ));
    assert!(!line_matches(
        "simulated 8.683 s in 8683 ticks, … s wall, …× real time",
        "simulated 8.678 s in 8678 ticks, 0.112 s wall, 77.5× real time"
    ));
    assert!(line_matches("no ellipsis", "no ellipsis"));
    assert!(!line_matches("no ellipsis", "no ellipsis, and more"));
    let shown = |ls: &[&str]| ls.iter().map(|l| (*l).to_owned()).collect::<Vec<_>>();
    // `...` leaves the rest out; without it, a longer output differs.
    assert_eq!(difference(&shown(&["a", "..."]), "a\nb\nc\n"), None);
    assert!(difference(&shown(&["a"]), "a\nb\n").is_some());
    assert!(difference(&shown(&["a", "b"]), "a\n").is_some());
    assert!(difference(&shown(&["a", "x"]), "a\nb\n").is_some());
}
