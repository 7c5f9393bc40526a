//! Properties and the `else` form in the syntax: the formula grammar of spec Section 7
//! (precedence and associativity), printing that parses back, and the errors with their
//! places.

use taskgram_language::ast::{BinaryOp, Formula};
use taskgram_language::parser::parse_formula;
use taskgram_language::{Diagnostic, Element, compile, compile_formula};

fn parse(text: &str) -> Formula {
    let (f, d) = parse_formula(text);
    assert!(d.is_empty(), "{text}: {d:#?}");
    f.unwrap()
}

/// The formula fully parenthesized, to read its tree.
fn tree(f: &Formula) -> String {
    match f {
        Formula::Unary { op, arg, .. } => format!("({} {})", op.as_str(), tree(arg)),
        Formula::Binary { op, lhs, rhs, .. } => {
            format!("({} {} {})", tree(lhs), op.as_str(), tree(rhs))
        }
        other => other.to_string(),
    }
}

#[test]
fn precedence_and_associativity_follow_the_grammar() {
    for (text, expected) in [
        ("a -> b -> c", "(a -> (b -> c))"),
        ("a or b and c", "(a or (b and c))"),
        ("a and b or c", "((a and b) or c)"),
        ("a or b or c", "((a or b) or c)"),
        ("a and b until c", "(a and (b until c))"),
        ("a until b until c", "(a until (b until c))"),
        ("a since b until c", "(a since (b until c))"),
        ("not a until b", "((not a) until b)"),
        ("always a -> eventually b", "((always a) -> (eventually b))"),
        ("always (C_R -> once G_Q)", "(always (C_R -> (once G_Q)))"),
        ("next not ¬I_Q", "(next (not ¬I_Q))"),
        ("a -> b or c -> d", "(a -> ((b or c) -> d))"),
        ("historically once x", "(historically (once x))"),
        (
            "success or failure and nonterminating",
            "(success or (failure and nonterminating))",
        ),
    ] {
        assert_eq!(tree(&parse(text)), expected, "{text}");
    }
}

#[test]
fn printing_parses_back_to_the_same_tree() {
    for text in [
        "(a -> b) -> c",
        "a or (b or c)",
        "(a until b) until c",
        "not (a and b)",
        "always (C_R -> once G_Q)",
        "eventually (success or failure)",
        "(a since b) and not (c -> d)",
        "!I_Q until ¬G_T",
        "next (next true) or false",
    ] {
        let f = parse(text);
        let printed = f.to_string();
        assert_eq!(
            tree(&parse(&printed)),
            tree(&f),
            "{text} printed as {printed}"
        );
    }
    assert_eq!(parse("!I_Q").to_string(), "¬I_Q", "output writes ¬");
    assert_eq!(parse("(a -> b) -> c").to_string(), "(a -> b) -> c");
    assert_eq!(parse("a -> (b -> c)").to_string(), "a -> b -> c");
}

#[test]
fn newlines_and_a_trailing_semicolon_are_allowed() {
    assert_eq!(tree(&parse("always\n  (a -> b);")), "(always (a -> b))");
}

fn errors(text: &str) -> Vec<(&'static str, usize, String)> {
    let (_, d) = parse_formula(text);
    d.into_iter()
        .map(|d| (d.code, d.span.start, d.message))
        .collect()
}

#[test]
fn unbalanced_parentheses_are_errors_at_the_parenthesis() {
    let e = errors("always (C_R -> once G_Q");
    assert_eq!(e.len(), 1, "{e:?}");
    assert_eq!((e[0].0, e[0].1), ("E0007", 7));
    assert!(e[0].2.contains("not closed"), "{e:?}");
    let e = errors("always C_R)");
    assert_eq!((e[0].0, e[0].1), ("E0007", 10));
    assert!(e[0].2.contains("closes nothing"), "{e:?}");
}

#[test]
fn negation_must_touch_its_label() {
    let e = errors("¬ I_Q");
    assert_eq!((e[0].0, e[0].1), ("E0008", 0));
    let e = errors("¬(a or b)");
    assert_eq!(e[0].0, "E0008");
}

#[test]
fn two_formulas_side_by_side_are_an_error_with_a_hint() {
    let (_, d) = parse_formula("always a b");
    assert_eq!(d.len(), 1);
    assert_eq!(d[0].code, "E0001");
    assert!(d[0].notes.iter().any(|n| n.contains("`and`")), "{d:#?}");
}

const PROGRAM: &str = "task P; task Q; condition c;
grammar g { start s  s -> C_P (c <> C_Q) }";

fn codes(diags: &[Diagnostic]) -> Vec<&'static str> {
    diags.iter().map(|d| d.code).collect()
}

#[test]
fn labels_must_be_events_of_the_program() {
    let (p, _) = compile(PROGRAM).unwrap();
    for ok in ["C_P", "¬I_Q", "!I_Q", "¬G_P", "c", "¬c", "G_Q"] {
        assert!(compile_formula(&p, ok).is_ok(), "{ok}");
    }
    let d = compile_formula(&p, "always (C_R -> once G_P)").unwrap_err();
    assert_eq!(codes(&d), ["E0150"]);
    assert_eq!(d[0].span.start, 8);
    assert!(
        d[0].notes.iter().any(|n| n.contains("did you mean `C_P`")),
        "{d:#?}"
    );
    let d = compile_formula(&p, "eventually P").unwrap_err();
    assert!(
        d[0].notes
            .iter()
            .any(|n| n.contains("the events of task `P`")),
        "{d:#?}"
    );
    let d = compile_formula(&p, "eventually I_Q").unwrap_err();
    assert!(d[0].notes.iter().any(|n| n.contains("`¬I_Q`")), "{d:#?}");
}

#[test]
fn properties_in_a_file_are_resolved_and_checked() {
    let src = format!(
        "{PROGRAM}\nproperty a = always (C_Q -> once G_P);\nproperty b = eventually C_Z;\nproperty a = true;"
    );
    let d = compile(&src).unwrap_err();
    assert_eq!(codes(&d), ["E0101", "E0150"], "{d:#?}");
    let ok = format!("{PROGRAM}\nproperty touch = always (C_Q -> once G_P);");
    let (p, _) = compile(&ok).unwrap();
    assert_eq!(p.properties.len(), 1);
    assert_eq!(p.properties[0].name, "touch");
    assert_eq!(
        p.properties[0].formula.to_string(),
        "always (C_Q -> once G_P)"
    );
    assert!(matches!(
        &p.properties[0].formula,
        Formula::Unary { arg, .. } if matches!(**arg, Formula::Binary { op: BinaryOp::Implies, .. })
    ));
}

#[test]
fn else_parses_into_the_conditional() {
    let (p, _) =
        compile("task A; task B; condition c; grammar g { start s  s -> (c <> C_A else C_B) }")
            .unwrap();
    match &p.nonterminals[0].alts[0].elements[0] {
        Element::Conditional {
            else_body: Some(b), ..
        } => assert_eq!(b.elements.len(), 1),
        e => panic!("{e:?}"),
    }
}

#[test]
fn else_and_property_are_keywords() {
    for (src, code) in [
        ("task else; grammar g { start s  s -> C_else }", "E0005"),
        ("task A; grammar property { start s  s -> C_A }", "E0005"),
        (
            "task A; grammar g { start s  s -> C_A  else -> C_A }",
            "E0005",
        ),
        (
            "task A; condition else; grammar g { start s  s -> C_A }",
            "E0005",
        ),
        ("task A; grammar g { start s  s -> C_A else C_A }", "E0006"),
        (
            "task A; grammar g { start s  s -> (C_A, C_A else C_A) }",
            "E0006",
        ),
        (
            "task A; condition c; grammar g { start s  s -> (c <> C_A else C_A else C_A) }",
            "E0006",
        ),
    ] {
        let d = compile(src).unwrap_err();
        assert_eq!(d[0].code, code, "{src}: {d:#?}");
    }
}
