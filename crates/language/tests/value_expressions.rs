//! Values that can be computed (issue 15): `+ - * /` with the usual precedence and
//! left associativity, unary minus, parentheses around values beside parentheses around
//! predicates, `OBJ.FIELD`, and numbers written with a sign where no value ends.

use taskgram_language::ast::{FieldKind, Item, Pred, Value};
use taskgram_language::lexer::{ArithOp, Tok, lex};
use taskgram_language::parser::parse;

/// The goal of a one-task program, parsed.
fn goal(pred: &str) -> Pred {
    let text = format!("task a {{ control hold() goal {pred} }}");
    let (file, diags) = parse(&text);
    assert!(diags.is_empty(), "`{pred}`: {diags:?}");
    let Some(Item::Task(t)) = file.items.first() else {
        panic!("`{pred}`: no task")
    };
    t.fields
        .iter()
        .find_map(|f| match &f.kind {
            FieldKind::Goal(p) => Some(p.clone()),
            _ => None,
        })
        .expect("a goal")
}

/// The tree of a value, fully parenthesized: `(a - (2 * b))`.
fn tree(v: &Value) -> String {
    match v {
        Value::Binary { op, lhs, rhs, .. } => {
            format!("({} {} {})", tree(lhs), op.as_str(), tree(rhs))
        }
        Value::Neg(a, _) => format!("(-{})", tree(a)),
        other => other.to_string(),
    }
}

/// Both sides of the comparison a goal is, as trees.
fn sides(pred: &str) -> (String, String) {
    match goal(pred) {
        Pred::Compare { lhs, rhs, .. } => (tree(&lhs), tree(&rhs)),
        other => panic!("`{pred}` is not a comparison: {other:?}"),
    }
}

#[test]
fn multiplication_binds_tighter_than_addition() {
    assert_eq!(sides("fz > 2 * 5 + 1").1, "((2 * 5) + 1)");
    assert_eq!(sides("fz > 1 + 2 * 5").1, "(1 + (2 * 5))");
    assert_eq!(sides("fz > 8 / 2 - 1").1, "((8 / 2) - 1)");
}

#[test]
fn operators_of_one_precedence_associate_to_the_left() {
    assert_eq!(sides("z < 1 - 2 - 3").1, "((1 - 2) - 3)");
    assert_eq!(sides("z < 8 / 4 / 2").1, "((8 / 4) / 2)");
}

#[test]
fn parentheses_group_values() {
    assert_eq!(sides("z < (1 - 2) * 3").1, "((1 - 2) * 3)");
    assert_eq!(
        sides("abs(x - 0.3994) < 0.003").0,
        "abs(x - 0.3994)",
        "arithmetic inside a call's argument"
    );
    // A parenthesized value on the left of a comparison is a value, not a predicate.
    assert_eq!(sides("(x - 0.3) * 2 < 1").0, "((x - 0.3) * 2)");
}

#[test]
fn parentheses_still_group_predicates() {
    let p = goal("(fz > 2 or z < 0.1) and elapsed > 1");
    assert!(matches!(p, Pred::And(..)), "{p:?}");
    assert_eq!(p.to_string(), "(fz > 2 or z < 0.1) and elapsed > 1");
}

#[test]
fn unary_minus_negates_a_value_and_is_part_of_a_number() {
    assert_eq!(sides("z < -x").1, "(-x)");
    assert_eq!(sides("z < -(x + 1)").1, "(-(x + 1))");
    // `- 0.05` after a comparison is the number, so that arguments stay numbers.
    assert!(matches!(
        goal("z < - 0.05"),
        Pred::Compare { rhs: Value::Number(n, _), .. } if n == -0.05
    ));
}

#[test]
fn a_minus_after_a_value_is_a_subtraction_even_without_spaces() {
    assert_eq!(sides("z < start(z)-0.05").1, "(start(z) - 0.05)");
    let toks: Vec<Tok> = lex("z-0.05").into_iter().map(|t| t.tok).collect();
    assert_eq!(
        toks,
        vec![
            Tok::Ident("z".into()),
            Tok::Arith(ArithOp::Sub),
            Tok::Number(0.05),
            Tok::Eof
        ]
    );
    // After `=`, `,`, `(` or a comparison a sign starts a number, as before.
    let toks: Vec<Tok> = lex("force(-10, q = -1e-4)")
        .into_iter()
        .map(|t| t.tok)
        .collect();
    assert!(toks.contains(&Tok::Number(-10.0)) && toks.contains(&Tok::Number(-1e-4)));
}

#[test]
fn start_of_a_signal_minus_a_number() {
    let (lhs, rhs) = sides("z < start(z) - 0.05");
    assert_eq!((lhs.as_str(), rhs.as_str()), ("z", "(start(z) - 0.05)"));
}

#[test]
fn an_objects_signal_is_a_field() {
    let Pred::Compare { lhs, .. } = goal("peg.z < 0.03") else {
        panic!("a comparison")
    };
    let Value::Field { object, field, .. } = &lhs else {
        panic!("`peg.z` is a field: {lhs:?}")
    };
    assert_eq!((object.text.as_str(), field.text.as_str()), ("peg", "z"));
}

#[test]
fn printing_a_predicate_gives_what_parses_to_it() {
    for p in [
        "abs(fx) < 6",
        "z < start(z) - 0.05",
        "x - (y - z) > 2 * (a + b) / c",
        "not contact() and E against table(force = 5)",
        "peg against hole_base(force = 8) or peg.tilt > 0.1",
        "-(x + 1) < -y",
    ] {
        assert_eq!(goal(p).to_string(), p, "prints as written");
        let again = goal(&goal(p).to_string());
        assert_eq!(again.to_string(), p);
    }
}

#[test]
fn an_operator_without_an_operand_is_a_syntax_error_with_its_place() {
    let text = "task a { control hold() goal z < 1 + }";
    let (_, diags) = parse(text);
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert_eq!(diags[0].code, "E0001");
    assert_eq!(&text[diags[0].span.start..diags[0].span.end], "}");
}
