//! Verify a property against a program's whole predicted language (spec Section 7): does
//! every trace, with its outcome, satisfy the formula? If not, a shortest trace that does
//! not.
//!
//! Two methods, chosen by the grammar's shape:
//!
//! - **The product** of the grammar with the formula's automaton, exact for any language
//!   (finite or not) whose parallel strings have no recursion inside: context-free ∩
//!   regular. For every grammar node X (nonterminal, alternative, element) and automaton
//!   state q it computes a *summary*: each state q' that a word of S(X) (success), F(X)
//!   (failure) or R(X) (running; these are also the nonterminating words of F) leads from
//!   q to, with the length of a shortest such word. The summaries are the least fixpoint of
//!   the S/F/R equations of spec Section 3 read over automaton states, computed on demand
//!   from the main symbol with a worklist; a summary only ever improves (a new end state,
//!   or a strictly shorter word), so the fixpoint ends, and with nonnegative lengths the
//!   back-pointers kept with each improvement form no cycle (Knuth's generalization of
//!   shortest paths to grammars), so a shortest counterexample is read back from them. A
//!   parallel string, whose branches interleave, is summarized by exploring its branches'
//!   configurations (finite, with no recursion inside) jointly with the automaton.
//! - **Exploration**, breadth-first over (configuration of the trace machine, automaton
//!   state) pairs, when a parallel string has recursion inside: it covers the traces of at
//!   most `max_len` events, unless the pairs run out first (then it too covers the whole
//!   language), and stops at a work budget as enumeration does.

mod explore;
mod product;

use crate::automaton::{Automaton, TooLarge};
use crate::lang::{Elem, Label, Language, Outcome};
use crate::ltl::Formula;
use explore::explore;
use product::{Product, Stop};

/// Lookups only: no iteration order reaches a result.
type FxHashMap<K, V> = std::collections::HashMap<K, V, rustc_hash::FxBuildHasher>;
type FxHashSet<K> = std::collections::HashSet<K, rustc_hash::FxBuildHasher>;

/// How far [`verify`] may go when it cannot decide exactly.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VerifyOptions {
    /// Exploration covers the traces of at most this many events.
    pub max_len: usize,
    /// Work (units of [`Machine::with_budget`]) the trace machine may do: in exploration,
    /// and in the product to summarize parallel strings.
    pub work_budget: u64,
}

/// The answer for one property.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Verdict {
    pub holds: bool,
    /// A shortest member of the language that violates the formula, with its outcome.
    pub counterexample: Option<(Vec<Label>, Outcome)>,
    /// `None` when the answer covers the whole language (always so for a counterexample,
    /// which is shortest among all traces); else the length up to which every trace was
    /// checked.
    pub bound: Option<usize>,
    pub method: Method,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The product of the grammar with the formula's automaton: exact.
    Product,
    /// Breadth-first exploration of the trace machine with the automaton (a parallel
    /// string has recursion inside).
    Exploration {
        /// Every reachable (configuration, state) pair was explored: exact.
        closed: bool,
        /// The work budget ran out (the bound is then shorter than asked).
        stopped: bool,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum VerifyError {
    #[error(transparent)]
    TooLarge(#[from] TooLarge),
}

/// Check `formula` against every trace of `lang`.
pub fn verify(
    lang: &Language,
    formula: &Formula,
    opts: &VerifyOptions,
) -> Result<Verdict, VerifyError> {
    let mut aut = Automaton::new(formula);
    if !parallel_around_recursion(lang) {
        match Product::new(lang, &mut aut, opts.work_budget).run() {
            Ok(v) => return Ok(v),
            Err(Stop::TooLarge(e)) => return Err(e.into()),
            // A parallel string too large to summarize within the budget: explore instead,
            // which says how far it got.
            Err(Stop::Budget) => {}
        }
    }
    explore(lang, &mut aut, opts)
}

/// Whether some parallel string has a branch that reaches a recursive nonterminal (one on
/// a cycle of references, through nested elements and composite tasks' grammars): then
/// its branches interleave words of unbounded length, which no finite summary captures.
pub fn parallel_around_recursion(lang: &Language) -> bool {
    let n = lang.nts.len();
    let succ: Vec<Vec<u32>> = (0..n)
        .map(|nt| {
            let mut out = Vec::new();
            for &a in &lang.nts[nt] {
                refs(lang, a, &mut out);
            }
            out
        })
        .collect();
    let reaches = reaches_cycle(&succ);
    // The alternatives a derivation of main can use.
    let mut seen_nt = vec![false; n];
    let mut seen_alt = vec![false; lang.alts.len()];
    let mut stack = vec![lang.main_alt];
    while let Some(a) = stack.pop() {
        if std::mem::replace(&mut seen_alt[a as usize], true) {
            continue;
        }
        for e in &lang.alts[a as usize] {
            let mut nts = Vec::new();
            match e {
                Elem::Nt(x) => nts.push(*x),
                Elem::Servo(t) => nts.extend(lang.tasks[*t as usize].composite),
                Elem::Cond {
                    body, else_body, ..
                } => {
                    stack.push(*body);
                    stack.extend(*else_body);
                }
                Elem::Par(branches) => {
                    let mut r = Vec::new();
                    for b in branches.iter() {
                        refs(lang, *b, &mut r);
                    }
                    if r.iter().any(|x| reaches[*x as usize]) {
                        return true;
                    }
                    stack.extend(branches.iter().copied());
                }
            }
            for x in nts {
                if !std::mem::replace(&mut seen_nt[x as usize], true) {
                    stack.extend(lang.nts[x as usize].iter().copied());
                }
            }
        }
    }
    false
}

/// Nonterminals an alternative refers to, directly or inside its elements.
fn refs(lang: &Language, alt: u32, out: &mut Vec<u32>) {
    let mut stack = vec![alt];
    while let Some(a) = stack.pop() {
        for e in &lang.alts[a as usize] {
            match e {
                Elem::Nt(x) => out.push(*x),
                Elem::Servo(t) => out.extend(lang.tasks[*t as usize].composite),
                Elem::Cond {
                    body, else_body, ..
                } => {
                    stack.push(*body);
                    stack.extend(*else_body);
                }
                Elem::Par(bs) => stack.extend(bs.iter().copied()),
            }
        }
    }
}

/// For each node of the graph, whether it lies on a cycle or reaches one (Tarjan's
/// strongly connected components, iteratively: a deep chain must not overflow the stack).
fn reaches_cycle(succ: &[Vec<u32>]) -> Vec<bool> {
    let n = succ.len();
    let mut index = vec![u32::MAX; n];
    let mut low = vec![0u32; n];
    let mut on_stack = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    let mut reaches = vec![false; n];
    let mut next = 0u32;
    for root in 0..n {
        if index[root] != u32::MAX {
            continue;
        }
        let mut work: Vec<(u32, usize)> = vec![(root as u32, 0)];
        index[root] = next;
        low[root] = next;
        next += 1;
        stack.push(root as u32);
        on_stack[root] = true;
        while let Some(&mut (v, ref mut i)) = work.last_mut() {
            let vs = v as usize;
            if let Some(&w) = succ[vs].get(*i) {
                *i += 1;
                let ws = w as usize;
                if index[ws] == u32::MAX {
                    index[ws] = next;
                    low[ws] = next;
                    next += 1;
                    stack.push(w);
                    on_stack[ws] = true;
                    work.push((w, 0));
                } else if on_stack[ws] {
                    low[vs] = low[vs].min(index[ws]);
                }
                continue;
            }
            work.pop();
            if let Some(&(u, _)) = work.last() {
                low[u as usize] = low[u as usize].min(low[vs]);
            }
            if low[vs] == index[vs] {
                // An SCC, emitted after every SCC it reaches.
                let mut members = Vec::new();
                loop {
                    let w = stack
                        .pop()
                        .expect("the component's members are on the stack");
                    on_stack[w as usize] = false;
                    members.push(w);
                    if w == v {
                        break;
                    }
                }
                let cyclic = members.len() > 1 || succ[vs].contains(&v);
                let r = cyclic
                    || members
                        .iter()
                        .any(|m| succ[*m as usize].iter().any(|x| reaches[*x as usize]));
                for m in members {
                    reaches[m as usize] = r;
                }
            }
        }
    }
    reaches
}
