//! Black-box mutation of the bundled programs and scenarios (issue 20): a seeded generator
//! breaks them the way a user's typing does (a token replaced, a number made extreme, a span
//! deleted, a line duplicated, junk inserted; all outside comments, where a change is
//! mostly a wasted case) and the binary must answer every mutant with
//! exit 0, 1 or 2 and no panic.
//!
//! A mutated scenario is run (`taskgram run`); a mutated program is analysed (`taskgram
//! analyse`) and run through a scenario of its directory that loads it. Each worker mutates a
//! copy of `scenarios/` (the robots linked in), so relative paths resolve as in the
//! repository. A process still running after [`CASE_TIMEOUT`] is killed and listed on stderr:
//! a run can be legitimately long (a mutant's `max_sim_secs`), so that alone does not fail the
//! test. Set `TASKGRAM_MUTATION_CASES` to run more cases (the seed stays fixed; change
//! `TASKGRAM_MUTATION_SEED` to explore); a failure prints the mutant whole, to go in
//! `tests/data/bad/` as a regression case.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use rand::rngs::StdRng;
use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};

const DEFAULT_CASES: usize = 240;
const DEFAULT_SEED: u64 = 20;
/// Past this a process is killed (a safety net, not a measurement: nothing is judged by it).
const CASE_TIMEOUT: Duration = Duration::from_secs(30);

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// A bundled file, by its path under `scenarios/`.
struct Original {
    rel: PathBuf,
    text: String,
    /// For a program: the scenarios of its directory that load it.
    runs_with: Vec<PathBuf>,
}

fn originals() -> Vec<Original> {
    let root = repo().join("scenarios");
    let mut files = Vec::new();
    let mut dirs = vec![root.clone()];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|x| x == "toml" || x == "task") {
                files.push(path);
            }
        }
    }
    files.sort();
    let mut out: Vec<Original> = files
        .iter()
        .map(|p| Original {
            rel: p.strip_prefix(&root).unwrap().to_path_buf(),
            text: std::fs::read_to_string(p).unwrap(),
            runs_with: Vec::new(),
        })
        .collect();
    let scenarios: Vec<(PathBuf, String)> = out
        .iter()
        .filter(|o| o.rel.extension().is_some_and(|x| x == "toml"))
        .map(|o| (o.rel.clone(), o.text.clone()))
        .collect();
    for o in out
        .iter_mut()
        .filter(|o| o.rel.extension().is_some_and(|x| x == "task"))
    {
        let name = o.rel.file_name().unwrap().to_string_lossy().to_string();
        let line = format!("program = \"{name}\"");
        o.runs_with = scenarios
            .iter()
            .filter(|(rel, text)| rel.parent() == o.rel.parent() && text.contains(&line))
            .map(|(rel, _)| rel.clone())
            .collect();
    }
    out
}

#[derive(Clone, Copy, Debug)]
enum Mutation {
    ReplaceToken,
    ExtremeNumber,
    DeleteSpan,
    DuplicateLine,
    InsertJunk,
}

const MUTATIONS: [Mutation; 5] = [
    Mutation::ReplaceToken,
    Mutation::ExtremeNumber,
    Mutation::DeleteSpan,
    Mutation::DuplicateLine,
    Mutation::InsertJunk,
];

const EXTREMES: [&str; 14] = [
    "1e308",
    "-1e308",
    "1e-308",
    "0",
    "-0.0",
    "nan",
    "inf",
    "-inf",
    "1e12",
    "-1e12",
    "1e-12",
    "99999999999999999999",
    "-1",
    "4294967296",
];

const TOKENS: [&str; 20] = [
    "¬",
    "ε",
    "◇",
    "°",
    "中",
    "=",
    "[",
    "]",
    "{",
    "}",
    "\"",
    "(",
    ")",
    "->",
    "|",
    "∥",
    ",",
    "true",
    "nan",
    "[[world.objects]]",
];

const JUNK: [char; 24] = [
    '¬', 'ε', '◇', '°', '中', '\u{200b}', '\t', '\n', '"', '\'', '#', '/', '\\', '[', ']', '{',
    '}', '(', ')', '=', ',', '.', '-', 'x',
];

/// `text` as (byte range) tokens: runs of word characters (letters, digits, `_`, `.`, and a
/// sign or exponent inside a number), or single other non-space characters.
fn tokens(text: &str) -> Vec<(usize, usize)> {
    let word = |c: char| c.is_alphanumeric() || c == '_' || c == '.';
    let mut out = Vec::new();
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        if c.is_whitespace() {
            continue;
        }
        let mut end = i + c.len_utf8();
        if word(c) || (c == '-' && chars.peek().is_some_and(|(_, d)| d.is_ascii_digit())) {
            while let Some(&(j, d)) = chars.peek() {
                let exponent_sign =
                    (d == '-' || d == '+') && text[..j].ends_with(['e', 'E']) && end > i;
                if word(d) || exponent_sign {
                    end = j + d.len_utf8();
                    chars.next();
                } else {
                    break;
                }
            }
        }
        out.push((i, end));
    }
    out
}

/// Whether the line around byte `at` is a comment (`#` in TOML, `//` in a program): a
/// mutation there is mostly a wasted case.
fn in_comment(text: &str, at: usize) -> bool {
    let start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let line = text[start..].trim_start();
    line.starts_with('#') || line.starts_with("//")
}

/// The tokens outside comments (all of them if that leaves none).
fn code_tokens(text: &str) -> Vec<(usize, usize)> {
    let all = tokens(text);
    let code: Vec<_> = all
        .iter()
        .copied()
        .filter(|&(s, _)| !in_comment(text, s))
        .collect();
    if code.is_empty() { all } else { code }
}

fn is_number(s: &str) -> bool {
    s.starts_with(|c: char| c.is_ascii_digit() || c == '-') && s.parse::<f64>().is_ok()
}

/// A char boundary of `text` at random, at or inside a token outside comments.
fn boundary(rng: &mut StdRng, text: &str) -> usize {
    let &(s, e) = code_tokens(text).choose(rng).unwrap();
    let bounds: Vec<usize> = text[s..e].char_indices().map(|(i, _)| s + i).collect();
    *bounds.choose(rng).unwrap()
}

/// The mutant and a one-line description of what was done.
fn mutate(rng: &mut StdRng, text: &str, m: Mutation) -> (String, String) {
    let toks = code_tokens(text);
    let splice = |s: usize, e: usize, with: &str| format!("{}{with}{}", &text[..s], &text[e..]);
    match m {
        Mutation::ReplaceToken => {
            let &(s, e) = toks.choose(rng).unwrap();
            let with = if rng.random_bool(0.5) {
                let &(a, b) = toks.choose(rng).unwrap();
                text[a..b].to_string()
            } else {
                (*TOKENS.choose(rng).unwrap()).to_string()
            };
            (
                splice(s, e, &with),
                format!("token `{}` at byte {s} replaced by `{with}`", &text[s..e]),
            )
        }
        Mutation::ExtremeNumber => {
            let numbers: Vec<_> = toks
                .iter()
                .filter(|(s, e)| is_number(&text[*s..*e]))
                .collect();
            let Some(&&(s, e)) = numbers.choose(rng) else {
                return mutate(rng, text, Mutation::ReplaceToken);
            };
            let with = *EXTREMES.choose(rng).unwrap();
            (
                splice(s, e, with),
                format!("number `{}` at byte {s} made `{with}`", &text[s..e]),
            )
        }
        Mutation::DeleteSpan => {
            let s = boundary(rng, text);
            let len = rng.random_range(1..=40);
            let e = text[s..]
                .char_indices()
                .nth(len)
                .map_or(text.len(), |(i, _)| s + i);
            (
                splice(s, e, ""),
                format!("bytes {s}..{e} `{}` deleted", text[s..e].escape_debug()),
            )
        }
        Mutation::DuplicateLine => {
            let lines: Vec<&str> = text.split_inclusive('\n').collect();
            let code: Vec<usize> = (0..lines.len())
                .filter(|&i| {
                    let l = lines[i].trim();
                    !(l.is_empty() || l.starts_with('#') || l.starts_with("//"))
                })
                .collect();
            let k = code
                .choose(rng)
                .copied()
                .unwrap_or_else(|| rng.random_range(0..lines.len()));
            let mut out = String::new();
            for (i, l) in lines.iter().enumerate() {
                out.push_str(l);
                if i == k {
                    if !l.ends_with('\n') {
                        out.push('\n');
                    }
                    out.push_str(l);
                }
            }
            (out, format!("line {} duplicated", k + 1))
        }
        Mutation::InsertJunk => {
            let s = boundary(rng, text);
            let n = rng.random_range(1..=8);
            let junk: String = (0..n).map(|_| *JUNK.choose(rng).unwrap()).collect();
            (
                splice(s, s, &junk),
                format!("`{}` inserted at byte {s}", junk.escape_debug()),
            )
        }
    }
}

struct Case {
    number: usize,
    original: usize,
    mutant: String,
    what: String,
}

/// A worker's copy of `scenarios/`, with `robots/` linked beside it.
fn mirror(originals: &[Original]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for o in originals {
        let path = dir.path().join("scenarios").join(&o.rel);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, &o.text).unwrap();
    }
    link_dir(&repo().join("robots"), &dir.path().join("robots"));
    dir
}

#[cfg(unix)]
fn link_dir(from: &Path, to: &Path) {
    std::os::unix::fs::symlink(from.canonicalize().unwrap(), to).unwrap();
}

#[cfg(not(unix))]
fn link_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        if entry.path().is_dir() {
            link_dir(&entry.path(), &to.join(entry.file_name()));
        } else {
            std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
        }
    }
}

enum Verdict {
    Fine,
    Killed,
    Bad(String),
}

/// Runs `taskgram ARGS` in `cwd`; exit 0, 1 or 2 without "panicked" on stderr is fine.
fn judge(args: &[&str], file: &Path, scratch: &Path) -> Verdict {
    let stderr_path = scratch.join("stderr");
    let stderr = std::fs::File::create(&stderr_path).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_taskgram"))
        .args(args)
        .arg(file)
        .env("NO_COLOR", "1")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(stderr)
        .spawn()
        .unwrap();
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > CASE_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            return Verdict::Killed;
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let stderr = std::fs::read_to_string(&stderr_path).unwrap_or_default();
    let panicked = stderr.contains("panicked") || stderr.contains("RUST_BACKTRACE");
    match status.code() {
        Some(0..=2) if !panicked => Verdict::Fine,
        code => {
            let head: String = stderr.lines().take(12).collect::<Vec<_>>().join("\n");
            Verdict::Bad(format!(
                "`taskgram {}` exited with {code:?}{}:\n{head}",
                args.join(" "),
                if panicked { " and panicked" } else { "" }
            ))
        }
    }
}

#[test]
fn mutated_bundled_files_end_in_exit_0_1_or_2_and_never_panic() {
    let originals = originals();
    assert!(
        originals.iter().any(|o| !o.runs_with.is_empty()),
        "no program with a scenario found under scenarios/"
    );
    let count = env_or("TASKGRAM_MUTATION_CASES", DEFAULT_CASES);
    let seed = env_or("TASKGRAM_MUTATION_SEED", DEFAULT_SEED);
    let mut rng = StdRng::seed_from_u64(seed);
    let cases: Vec<Case> = (0..count)
        .map(|number| {
            let original = rng.random_range(0..originals.len());
            let m = MUTATIONS[number % MUTATIONS.len()];
            let (mutant, what) = mutate(&mut rng, &originals[original].text, m);
            Case {
                number,
                original,
                mutant,
                what,
            }
        })
        .collect();

    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    let killed = Mutex::new(Vec::new());
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get().min(4));
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                let dir = mirror(&originals);
                let scenarios = dir.path().join("scenarios");
                while let Some(case) = cases.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let o = &originals[case.original];
                    let is_program = o.rel.extension().is_some_and(|x| x == "task");
                    let target = if is_program {
                        scenarios.join(&o.rel)
                    } else {
                        scenarios.join(o.rel.with_file_name("mutant.toml"))
                    };
                    std::fs::write(&target, &case.mutant).unwrap();
                    let mut runs: Vec<(&[&str], PathBuf)> = Vec::new();
                    if is_program {
                        runs.push((&["analyse"][..], target.clone()));
                        if let Some(s) = o.runs_with.first() {
                            runs.push((&["run"][..], scenarios.join(s)));
                        }
                    } else {
                        runs.push((&["run"][..], target.clone()));
                    }
                    for (args, file) in runs {
                        let label = format!(
                            "case {} (scenarios/{}: {})",
                            case.number,
                            o.rel.display(),
                            case.what
                        );
                        match judge(args, &file, dir.path()) {
                            Verdict::Fine => {}
                            Verdict::Killed => killed.lock().unwrap().push(label),
                            Verdict::Bad(why) => {
                                let mut text = format!("{label}\n{why}\n--- the mutant:\n");
                                let _ = write!(text, "{}\n---", case.mutant);
                                failures.lock().unwrap().push(text);
                            }
                        }
                    }
                    // Put the program back for the next case.
                    if is_program {
                        std::fs::write(&target, &o.text).unwrap();
                    }
                }
            });
        }
    });
    let killed = killed.into_inner().unwrap();
    for k in &killed {
        eprintln!("killed after {CASE_TIMEOUT:?}: {k}");
    }
    let failures = failures.into_inner().unwrap();
    assert!(
        failures.is_empty(),
        "{} of {count} mutants (seed {seed}) did not end cleanly:\n\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}

#[test]
fn the_tokenizer_keeps_numbers_whole() {
    let text = "x = [-1.5e-3, 2] # ¬ε";
    let toks: Vec<&str> = tokens(text).iter().map(|&(s, e)| &text[s..e]).collect();
    assert_eq!(
        toks,
        ["x", "=", "[", "-1.5e-3", ",", "2", "]", "#", "¬", "ε"]
    );
    assert!(is_number("-1.5e-3") && is_number("2") && !is_number("ε") && !is_number("nan"));
}

#[test]
fn every_mutation_changes_the_text_on_a_char_boundary() {
    let text = "description = \"ε ¬ ◇\"\nmax_sim_secs = 25\n";
    let mut rng = StdRng::seed_from_u64(1);
    for m in MUTATIONS.iter().cycle().take(200) {
        // A mutant is a String: splicing off a char boundary would have panicked here.
        let (mutant, what) = mutate(&mut rng, text, *m);
        assert!(
            mutant != text || what.contains("replaced by"),
            "{m:?}: {what}"
        );
    }
}
