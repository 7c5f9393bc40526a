//! The vocabulary's diagnostics, one case per error path of the binder and the
//! compiler (unknown, duplicate, missing and ill-typed parameters, unknown
//! strategies, laws, predicates, signals, functions and objects), rendered as
//! `taskgram` prints them, and the plans compiled from a program that uses
//! every strategy, law and predicate with its defaults. Guards the codes,
//! places, wordings, hints and defaults users and the bad-input corpus rely on.

use taskgram_exec::vocab;
use taskgram_language::{Source, render_all};

/// The objects the cases' world has.
fn objects() -> vocab::Cell {
    vocab::Cell::of_names(["table", "wall", "peg"])
}

/// A program whose one task has the given fields, run by a one-production grammar.
fn program(fields: &str) -> String {
    format!("task a {{\n    {fields}\n}}\ngrammar g {{\n    start s\n    s -> C_a\n}}\n")
}

fn control(strategy: &str) -> String {
    program(&format!("control {strategy}"))
}

fn goal(pred: &str) -> String {
    program(&format!("control hold()\n    goal {pred}"))
}

/// `(name, source)` of every case; each must parse and resolve, and fail in the vocabulary.
fn cases() -> Vec<(&'static str, String)> {
    vec![
        ("unknown strategy, close to one", control("mvoe_to(target = [0, 0, 0])")),
        ("unknown strategy, close to none", control("fly()")),
        ("unknown parameter", control("move_to(target = [0.5, 0, 0.1], gian = 3)")),
        ("unknown parameter, far from all", control("move_to(target = [0.5, 0, 0.1], zzz = 3)")),
        ("parameter given twice", control("move_to(target = [0.5, 0, 0.1], target = [0, 0, 0])")),
        ("too many positional arguments", control("move_to([0.5, 0, 0.1], 2, 0.1, world, 5)")),
        ("missing required parameter", control("move_to(gain = 2)")),
        ("zero gain", control("move_to(target = [0.5, 0, 0.1], gain = 0)")),
        ("negative speed", control("move_by(delta = [0, 0, -0.1], max_speed = -1)")),
        ("an absurd gain", control("move_to(target = [0.5, 0, 0.1], gain = 3e5)")),
        ("a target beyond the world", control("move_to(target = [0.5, 0, -1e308])")),
        ("an absurd force set-point", control("comply(z = force(-1e308))")),
        ("a joint target of many turns", control("joint_move(target = [0, 100])")),
        ("a name for a number", control("move_to(target = [0.5, 0, 0.1], gain = fast)")),
        ("a string for a number", control("move_to(target = [0.5, 0, 0.1], gain = \"2\")")),
        ("a list for a number", control("move_to(target = [0.5, 0, 0.1], gain = [2])")),
        ("a call for a number", control("move_to(target = [0.5, 0, 0.1], gain = f(2))")),
        ("list of the wrong length", control("move_to(target = [0.5, 0])")),
        ("a number for a list", control("move_to(target = 3)")),
        ("a name in a list", control("move_to(target = [0.5, a, 0.1])")),
        ("unknown frame", control("move_by(delta = [0, 0, 0.1], frame = moon)")),
        ("move_to in the tool frame", control("move_to(target = [0.5, 0, 0.1], frame = tool)")),
        ("comply without axes", control("comply(frame = tool)")),
        ("unknown axis law", control("comply(z = frobnicate(1))")),
        ("unknown axis law, close to one", control("comply(z = forse(-10))")),
        ("a string for a law", control("comply(z = \"force\")")),
        ("a name for a law", control("comply(z = soft)")),
        ("force law without set-point", control("comply(z = force())")),
        ("negative stiffness", control("comply(z = force(-10, k = -1))")),
        ("several errors in one law", control("comply(z = force(-10, q = 0, kk = 1), x = velocity())")),
        ("position law with zero gain", control("comply(x = position(0.1, gain = 0), y = offset(max_speed = 0))")),
        ("hold law with an argument", control("comply(z = hold(1))")),
        ("unknown comply parameter", control("comply(zz = force(-10))")),
        ("hold with an argument", control("hold(1)")),
        ("joint_move without target", control("joint_move(speed = 1)")),
        ("joint_move with a negative speed", control("joint_move(target = [0, 0], speed = -1)")),
        ("gripper with negative width and zero force", control("gripper(width = -0.01, force = 0)")),
        ("gripper without width", control("gripper()")),
        ("at with a short target", goal("at(target = [1, 2])")),
        ("at without target, zero tol", goal("at(tol = 0)")),
        ("unknown predicate call", goal("contcat()")),
        ("unknown predicate call, far from all", goal("wobble(table)")),
        ("against an unknown object", goal("E against tabel(force = 3)")),
        ("against with a subject that is nothing", goal("probe against table")),
        ("an object against itself", goal("table against table(force = 2)")),
        ("an object in contact with itself", goal("contact(peg, peg)")),
        ("contact of any with an object", goal("contact(any, table)")),
        ("a signal of an unknown object", goal("tabel.z > 0.1")),
        ("not a signal of an object", goal("table.height > 0.1")),
        ("against's arguments", goal("E against table(foo = 1, 1, 2, 3)")),
        ("against as a call, bad force", goal("against(table, force = x)")),
        ("against as a call, no object", goal("against(force = 2)")),
        ("against as a call, unknown object", goal("against(wal, 2, 0.1)")),
        ("holding with zero slip", goal("holding(peg, slip = 0)")),
        ("holding a number", goal("holding(3)")),
        ("holding nothing", goal("holding()")),
        ("path_clear without object", goal("path_clear()")),
        ("path to an unknown object", goal("path(wal)")),
        ("contact with an unknown object", goal("contact(tabel)")),
        ("touching a number", goal("touching(object = 1)")),
        ("unknown bare predicate", goal("contcat")),
        ("a signal as a predicate", goal("fz")),
        ("unknown signal", goal("fzz > 3")),
        ("unknown signal, far from all", goal("wobble > 3")),
        ("abs of two", goal("abs(fx, fy) < 3")),
        ("abs by key", goal("abs(v = fx) < 3")),
        ("distance without object", goal("distance() < 1")),
        ("distance to an unknown object", goal("distance(tabel) < 1")),
        ("contact_force of a number", goal("contact_force(3) > 1")),
        ("unknown function", goal("sqrt(fx) > 1")),
        ("a list as a value", goal("fz < [1, 2]")),
        ("a string as a value", goal("fz < \"3\"")),
        ("errors in invariant and goal", program("control hold()\n    goal fzz > 1 and contcat()\n    invariant distance(wal) < 1")),
        ("abstract task", "task a;\ngrammar g {\n    start s\n    s -> C_a\n}\n".into()),
        (
            "abstract condition",
            "task a { control hold() goal c }\ncondition c;\ngrammar g {\n    start s\n    s -> C_a (c <> C_a)\n}\n".into(),
        ),
    ]
}

#[test]
fn every_error_of_the_vocabulary_keeps_its_code_place_and_wording() {
    let mut out = String::new();
    for (name, text) in cases() {
        let (program, _) = taskgram_language::compile(&text)
            .unwrap_or_else(|d| panic!("case `{name}` must parse and resolve: {d:?}"));
        let diags = match vocab::compile(&program, &objects()) {
            Ok(_) => panic!("case `{name}` must fail in the vocabulary"),
            Err(d) => d,
        };
        let source = Source::new("case.task", text.as_str());
        out.push_str(&format!(
            "=== {name}\n{}\n",
            render_all(&diags, &source, false)
        ));
    }
    insta::assert_snapshot!(out);
}

#[test]
fn every_name_compiles_with_its_defaults() {
    let text = "\
task m1 { control move_to(target = [0.5, 0, 0.1]) goal at(target = [0.5, 0, 0.1]) }
task m2 { control move_by(delta = [0, 0, -0.1], frame = tool) goal E against table }
task c1 {
    control comply(x = force(0), y = velocity(0.01), z = position(0.1), rx = offset(0.2), ry = hold, rz = 0.3)
    goal against(wall) and holding(peg) or path_clear(table) or path(wall)
    invariant contact() and contact(table) and touching and contact and touching(any)
}
task h { control hold() goal abs(fx) < 1 }
task j { control joint_move(target = [0, 1, 2]) goal distance(table) < 1 and contact_force(wall) > 2 }
task g { control gripper(width = 0.02) goal gripper_width > 0.01 }
grammar t {
    start s
    s -> C_m1 C_m2 C_c1 C_h C_j C_g
}
";
    let (program, _) = taskgram_language::compile(text).expect("the program parses");
    let plans = vocab::compile(&program, &objects()).expect("every name is in the vocabulary");
    insta::assert_debug_snapshot!(plans);
}

#[test]
fn every_signal_compiles() {
    let signals = [
        "fx",
        "fy",
        "fz",
        "tx",
        "ty",
        "tz",
        "f",
        "t",
        "fx_sensor",
        "fy_sensor",
        "fz_sensor",
        "tx_sensor",
        "ty_sensor",
        "tz_sensor",
        "x",
        "y",
        "z",
        "vx",
        "vy",
        "vz",
        "speed",
        "elapsed",
        "time",
        "gripper_width",
    ];
    let mut out = String::new();
    for s in signals {
        let (program, _) =
            taskgram_language::compile(&goal(&format!("{s} < 1"))).expect("the program parses");
        let plans =
            vocab::compile(&program, &objects()).expect("every signal is in the vocabulary");
        let vocab::CPred::Cmp { lhs, .. } = &plans.tasks[0].goal else {
            panic!("`{s} < 1` compiles to a comparison")
        };
        out.push_str(&format!("{s}: {lhs:?}\n"));
    }
    insta::assert_snapshot!(out);
}
