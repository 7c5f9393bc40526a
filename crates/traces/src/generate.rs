//! Generated programs for benchmarks: one family, so that `cargo bench` and
//! `taskgram bench` measure the same programs.

/// A chain of `n` productions with alternation, conditionals and parallel strings:
/// `n_i -> C_Ti n_{i+1} | (C_Ui, C_Ti) n_{i+1} | (c <> C_Ui) n_{i+1}`.
pub fn chain_program(n: usize) -> String {
    let mut src = String::from("condition c;\n");
    for i in 0..n {
        src.push_str(&format!("task T{i}; task U{i};\n"));
    }
    src.push_str("grammar g {\n  start n0\n");
    for i in 0..n {
        let next = if i + 1 < n {
            format!(" n{}", i + 1)
        } else {
            String::new()
        };
        src.push_str(&format!(
            "  n{i} -> C_T{i}{next} | (C_U{i}, C_T{i}){next} | (c <> C_U{i}){next}\n"
        ));
    }
    src.push_str("}\n");
    src
}

/// A property of [`chain_program`]`(n)` that holds and needs the whole product to
/// decide: the last production starts only after the one before it ended (its `T`'s goal,
/// its `U`'s, or its condition false).
pub fn chain_property(n: usize) -> String {
    format!(
        "always (C_T{} -> once (G_T{p} or G_U{p} or ¬c))",
        n.saturating_sub(1),
        p = n.saturating_sub(2)
    )
}

/// Eight properties of the paper's figure-1 program (`scenarios/paper-fig1/fig1.task`),
/// given beside its own two so that `verify` checks ten. Each one holds or has a
/// counterexample; none is trivial.
pub const PAPER_PROPERTIES: [&str; 8] = [
    "eventually (success or failure or nonterminating)",
    "always (G_R -> historically (not ¬I_P and not ¬I_Q))",
    "always (C_R -> once G_P and once G_Q)",
    "eventually success",
    "always not ¬I_R",
    "always (C_Q -> eventually G_Q)",
    "always (C_Q -> (not C_R) until G_Q)",
    "always (¬I_P -> next false)",
];
