//! Random task programs for the property tests: a small grammar `g` of three
//! nonterminals (with recursion, conditionals with and without `else`, parallel strings
//! and a composite task `T`) and the grammar of `T`.
// Each test crate that includes this module uses only part of it.
#![allow(dead_code)]

use proptest::prelude::*;

#[derive(Clone, Debug)]
pub enum E {
    Servo(String),
    Composite(String, usize),
    Nt(usize),
    /// `(σ <> β)`, or `(σ <> β else γ)`.
    Cond(String, Vec<E>, Option<Vec<E>>),
    Par(Vec<Vec<E>>),
}

/// Render a random program; nonterminal 0 is main's start, the last one is
/// the grammar of composite task `T`.
pub fn render(nts: &[Vec<Vec<E>>]) -> String {
    fn el(e: &E) -> String {
        match e {
            E::Servo(t) | E::Composite(t, _) => format!("C_{t}"),
            E::Nt(i) => format!("n{i}"),
            E::Cond(s, body, None) => format!("({s} <> {})", alt(body)),
            E::Cond(s, body, Some(other)) => {
                format!("({s} <> {} else {})", alt(body), alt(other))
            }
            E::Par(bs) => format!(
                "({})",
                bs.iter().map(|b| alt(b)).collect::<Vec<_>>().join(", ")
            ),
        }
    }
    fn alt(a: &[E]) -> String {
        if a.is_empty() {
            "eps".into()
        } else {
            a.iter().map(el).collect::<Vec<_>>().join(" ")
        }
    }
    let last = nts.len() - 1;
    let mut src = String::from(
        "task A; task B;\ntask T { control grammar inner }\ncondition x; condition y;\n",
    );
    src.push_str("grammar g {\n  start n0\n");
    for (i, alts) in nts.iter().enumerate().take(last) {
        let a: Vec<String> = alts.iter().map(|x| alt(x)).collect();
        src.push_str(&format!("  n{i} -> {}\n", a.join(" | ")));
    }
    src.push_str("}\n");
    src.push_str(&format!(
        "grammar inner {{\n  start n{last}\n  n{last} -> {}\n}}\nmain g\n",
        {
            let a: Vec<String> = nts[last].iter().map(|x| alt(x)).collect();
            a.join(" | ")
        }
    ));
    src
}

pub fn elem_strategy(n_nts: usize, inner: usize) -> BoxedStrategy<E> {
    let leaf = prop_oneof![
        3 => Just(E::Servo("A".into())),
        2 => Just(E::Servo("B".into())),
        1 => Just(E::Composite("T".into(), inner)),
        2 => (0..n_nts).prop_map(E::Nt),
    ];
    leaf.prop_recursive(2, 8, 3, |inner_s| {
        prop_oneof![
            (
                prop_oneof![Just("x".to_string()), Just("y".to_string())],
                prop::collection::vec(inner_s.clone(), 0..=2),
                prop::option::of(prop::collection::vec(inner_s.clone(), 0..=2)),
            )
                .prop_map(|(s, b, e)| E::Cond(s, b, e)),
            prop::collection::vec(prop::collection::vec(inner_s, 0..=2), 2..=2).prop_map(E::Par),
        ]
    })
    .boxed()
}

pub fn program_strategy() -> impl Strategy<Value = Vec<Vec<Vec<E>>>> {
    // Three nonterminals of g plus the composite's grammar (which uses
    // only servos, so that it cannot loop back through g).
    let n = 3;
    let inner = n;
    let alt = prop::collection::vec(elem_strategy(n, inner), 0..=3);
    let g = prop::collection::vec(prop::collection::vec(alt, 1..=2), n..=n);
    // The composite's grammar: servos, and sometimes a parallel string of them (running
    // inside a composite whose inherited invariant may break).
    let inner_alt = prop::collection::vec(
        prop_oneof![
            3 => Just(E::Servo("A".into())),
            3 => Just(E::Servo("B".into())),
            1 => Just(E::Par(vec![
                vec![E::Servo("A".into())],
                vec![E::Servo("B".into())]
            ])),
        ],
        1..=2,
    );
    (g, prop::collection::vec(inner_alt, 1..=2)).prop_map(|(mut g, i)| {
        g.push(i);
        g
    })
}
