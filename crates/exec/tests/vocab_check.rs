//! The vocabulary check without a world ([`vocab::check`] with [`vocab::Cell::any`]), the
//! one `analyse`, `traces`, `check` and `verify` make: the diagnostics `run` gives for
//! everything a world does not decide, with their codes, places, wordings and hints, and
//! nothing about object names, which only a world decides.

use std::path::{Path, PathBuf};
use taskgram_exec::vocab::{self, Cell};
use taskgram_language::Diagnostic;

fn parse(text: &str) -> taskgram_language::Program {
    taskgram_language::compile(text)
        .unwrap_or_else(|d| panic!("the program must parse and resolve: {d:?}\n{text}"))
        .0
}

/// A program whose one task has the given fields, run by a one-production grammar.
fn program(fields: &str) -> String {
    format!("task a {{\n    {fields}\n}}\ngrammar g {{\n    start s\n    s -> C_a\n}}\n")
}

/// The world-less check's errors of a program.
fn check(text: &str) -> Vec<Diagnostic> {
    vocab::check(&parse(text), &Cell::any())
}

/// The one error of `text`, with its code, the text at its place and its notes.
fn one_error(text: &str) -> Diagnostic {
    let diags = check(text);
    assert_eq!(diags.len(), 1, "one diagnostic for\n{text}\ngot {diags:#?}");
    assert!(diags[0].is_error(), "{:?}", diags[0]);
    diags[0].clone()
}

fn at<'a>(text: &'a str, d: &Diagnostic) -> &'a str {
    &text[d.span.start..d.span.end]
}

fn hint(d: &Diagnostic) -> Option<&str> {
    d.notes
        .iter()
        .find_map(|n| n.strip_prefix("did you mean `")?.strip_suffix("`?"))
}

#[test]
fn each_misspelt_name_of_the_vocabulary_has_its_code_place_and_hint() {
    // (what, fields of the task, code, the text the error points at, the hint)
    let cases = [
        (
            "strategy",
            "control mvoe_to(target = [0.5, 0, 0.1])",
            "E0302",
            "mvoe_to",
            Some("move_to"),
        ),
        (
            "law",
            "control comply(x = forse(0), z = force(-10))",
            "E0303",
            "forse",
            Some("force"),
        ),
        (
            "axis",
            "control comply(x = force(0), rzz = hold)",
            "E0310",
            "rzz",
            Some("rz"),
        ),
        // The issue's `zz = …`: the same error, and no hint, as `run` gives for any name
        // under three characters (`resolve::suggest`).
        (
            "two-letter axis",
            "control comply(x = force(0), zz = force(-10))",
            "E0310",
            "zz",
            None,
        ),
        (
            "parameter",
            "control move_to(target = [0.5, 0, 0.1], gainn = 3)",
            "E0310",
            "gainn",
            Some("gain"),
        ),
        (
            "predicate",
            "control hold()\n    goal contcat()",
            "E0333",
            "contcat",
            Some("contact"),
        ),
        (
            "signal",
            "control hold()\n    invariant abs(fyy) < 3",
            "E0330",
            "fyy",
            Some("fy"),
        ),
        (
            "law parameter",
            "control comply(z = force(-10, max_sped = 0.01))",
            "E0310",
            "max_sped",
            Some("max_speed"),
        ),
    ];
    for (what, fields, code, place, suggestion) in cases {
        let text = program(fields);
        let d = one_error(&text);
        assert_eq!(d.code, code, "a misspelt {what}");
        assert_eq!(at(&text, &d), place, "the place of a misspelt {what}");
        assert_eq!(hint(&d), suggestion, "the hint for a misspelt {what}");
    }
}

#[test]
fn the_check_without_a_world_says_what_run_says_except_about_objects() {
    // Every name of the program is the vocabulary's but one object, `walll`, in several
    // places an object can be named.
    let uses = [
        "goal E against walll(force = 3)",
        "goal walll.z > 0.1",
        "goal distance(walll) < 1",
        "goal contact(walll)",
        "goal walll against table",
        "goal holding(walll)",
    ];
    let world = Cell::of_names(["table", "wall"]);
    for u in uses {
        let text = program(&format!("control hold()\n    {u}"));
        let p = parse(&text);
        assert_eq!(vocab::check(&p, &Cell::any()), vec![], "no world: `{u}`");
        let with_world = vocab::check(&p, &world);
        assert!(
            with_world
                .iter()
                .any(|d| matches!(d.code, "E0320" | "E0321")
                    && at(&text, d) == "walll"
                    && hint(d) == Some("wall")),
            "with a world, `{u}` names an unknown object: {with_world:#?}"
        );
    }
    // A frame that is not one of the table's is taken for an object without a world.
    let text = program("control move_by(delta = [0, 0, 0.1], frame = walll)");
    assert_eq!(check(&text), vec![]);
    let d = &vocab::check(&parse(&text), &world)[0];
    assert_eq!((d.code, at(&text, d)), ("E0317", "walll"));
}

#[test]
fn an_abstract_task_or_condition_is_no_error_of_the_check() {
    let text = "task a;\ntask b { control hold() goal c }\ncondition c;\n\
grammar g {\n    start s\n    s -> C_a (c <> C_b)\n}\n";
    let p = parse(text);
    assert_eq!(vocab::check(&p, &Cell::any()), vec![]);
    let mut run: Vec<&str> = vocab::compile(&p, &Cell::any())
        .expect_err("a run refuses them")
        .iter()
        .map(|d| d.code)
        .collect();
    run.dedup();
    // The abstract task; the condition where the goal refers to it, and where it is declared.
    assert_eq!(run, ["E0300", "E0301"]);
}

#[test]
fn parallel_branches_on_one_axis_are_refused_without_a_world() {
    let text = "task a { control comply(z = force(-5)) }\ntask b { control comply(z = velocity(0.01)) }\n\
grammar g {\n    start s\n    s -> (C_a, C_b)\n}\n";
    let diags = check(text);
    assert_eq!(diags.iter().map(|d| d.code).collect::<Vec<_>>(), ["E0350"]);
}

/// The codes whose check needs a world (object names, frames that are objects), and those a
/// run alone raises (an abstract task or condition cannot run).
fn world_or_run_only(d: &Diagnostic) -> bool {
    matches!(d.code, "E0320" | "E0321" | "E0300" | "E0301")
        || (d.code == "E0317" && d.message.starts_with("unknown frame"))
}

/// Every case of `vocab_diagnostics.rs`'s corpus: the check without a world gives exactly
/// the run's diagnostics (code, place, message, notes) less those only a world or a run
/// decides. One compiler, so they cannot drift; this guards the `Objects::Any` paths.
#[test]
fn on_the_corpus_of_vocabulary_errors_the_check_is_the_run_less_the_world() {
    let corpus = include_str!("vocab_diagnostics.rs");
    let world = Cell::of_names(["table", "wall", "peg"]);
    let mut compared = 0;
    let mut silent = 0;
    for text in corpus_programs(corpus) {
        let Ok((p, _)) = taskgram_language::compile(&text) else {
            continue;
        };
        let Err(run) = vocab::compile(&p, &world) else {
            continue;
        };
        let expected: Vec<Diagnostic> = run.into_iter().filter(|d| !world_or_run_only(d)).collect();
        let got = vocab::check(&p, &Cell::any());
        assert_eq!(got, expected, "the world-less check of\n{text}");
        compared += 1;
        silent += usize::from(expected.is_empty());
    }
    assert!(compared >= 60, "only {compared} cases read from the corpus");
    assert!(silent >= 5, "only {silent} cases that only a world decides");
}

/// The programs of the corpus's `control(...)` and `goal(...)` cases, rebuilt from the
/// source of the test (the one list, not a copy of it).
fn corpus_programs(source: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in source.lines() {
        let line = line.trim();
        for (prefix, fields) in [
            ("control(\"", "control "),
            ("goal(\"", "control hold()\n    goal "),
        ] {
            let Some(i) = line.find(&format!(", {prefix}")) else {
                continue;
            };
            let rest = &line[i + 2 + prefix.len()..];
            let Some(end) = rest.rfind("\")),") else {
                continue;
            };
            let arg = rest[..end].replace("\\\"", "\"");
            out.push(program(&format!("{fields}{arg}")));
        }
    }
    out
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn task_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let p = e.unwrap().path();
        if p.is_dir() {
            task_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "task") {
            out.push(p);
        }
    }
}

/// Every bundled program meant to be valid (all of `scenarios/`, `tests/data/` but the
/// bad-input corpus) passes the check `analyse`, `traces`, `check` and `verify` make.
#[test]
fn every_bundled_program_passes_the_check_without_a_world() {
    let mut files = Vec::new();
    task_files(&repo().join("scenarios"), &mut files);
    task_files(&repo().join("tests/data"), &mut files);
    files.retain(|p| !p.starts_with(repo().join("tests/data/bad")));
    files.sort();
    assert!(files.len() >= 20, "only {} programs", files.len());
    let mut failures = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let (p, _) =
            taskgram_language::compile(&text).unwrap_or_else(|d| panic!("{}: {d:?}", f.display()));
        let diags = vocab::check(&p, &Cell::any());
        if !diags.is_empty() {
            failures.push(format!("{}: {diags:#?}", f.display()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
