//! Breadth-first exploration of (machine configuration, automaton state) pairs, for a
//! parallel string with recursion inside (see the parent module).

use super::{FxHashSet, Method, Verdict, VerifyError, VerifyOptions};
use crate::automaton::{Automaton, StateId};
use crate::lang::{Label, Language};
use crate::machine::{Conf, Machine};

pub(super) fn explore(
    lang: &Language,
    aut: &mut Automaton,
    opts: &VerifyOptions,
) -> Result<Verdict, VerifyError> {
    let mut machine = Machine::with_budget(lang, opts.work_budget);
    let q0 = aut.initial();
    // (configuration, state, parent, event), level by level.
    let mut nodes: Vec<(Conf, StateId, u32, Label)> = Vec::new();
    let mut seen: FxHashSet<(Conf, StateId)> = FxHashSet::default();
    for c in machine.initial() {
        if seen.insert((c, q0)) {
            nodes.push((c, q0, u32::MAX, Label(0)));
        }
    }
    let stopped = |bound| Verdict {
        holds: true,
        counterexample: None,
        bound: Some(bound),
        method: Method::Exploration {
            closed: false,
            stopped: true,
        },
    };
    if machine.exhausted() {
        return Ok(stopped(0));
    }
    let mut level_start = 0;
    let mut level = 0;
    let mut labels = Vec::new();
    let mut succ = Vec::new();
    loop {
        let level_end = nodes.len();
        for i in level_start..level_end {
            let (c, s, ..) = nodes[i];
            if let Some(o) = machine.accepts(c)
                && !aut.accepts(s, o)
            {
                let mut w = Vec::new();
                let mut j = i as u32;
                while nodes[j as usize].2 != u32::MAX {
                    w.push(nodes[j as usize].3);
                    j = nodes[j as usize].2;
                }
                w.reverse();
                return Ok(Verdict {
                    holds: false,
                    counterexample: Some((w, o)),
                    bound: None,
                    method: Method::Exploration {
                        closed: false,
                        stopped: false,
                    },
                });
            }
        }
        // Expand this level (also the last: whether anything follows decides whether the
        // exploration covered the whole language).
        for i in level_start..level_end {
            let (c, s, ..) = nodes[i];
            labels.clear();
            machine.expected(c, &mut labels);
            labels.sort_unstable();
            labels.dedup();
            for &l in &labels {
                succ.clear();
                machine.step(c, l, &mut succ);
                succ.sort_unstable();
                succ.dedup();
                let s2 = aut.step(s, l)?;
                for &c2 in &succ {
                    if seen.insert((c2, s2)) {
                        nodes.push((c2, s2, i as u32, l));
                    }
                }
            }
            if machine.exhausted() {
                return Ok(stopped(level));
            }
        }
        if nodes.len() == level_end {
            return Ok(Verdict {
                holds: true,
                counterexample: None,
                bound: None,
                method: Method::Exploration {
                    closed: true,
                    stopped: false,
                },
            });
        }
        if level == opts.max_len {
            return Ok(Verdict {
                holds: true,
                counterexample: None,
                bound: Some(opts.max_len),
                method: Method::Exploration {
                    closed: false,
                    stopped: false,
                },
            });
        }
        level_start = level_end;
        level += 1;
    }
}
