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
