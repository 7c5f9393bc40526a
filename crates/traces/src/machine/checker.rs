//! Membership of one trace: a [`Checker`] steps the set of configurations a trace has
//! reached, event by event, compacting the arena when it grows.

use super::{BranchSet, Conf, EMPTY, FAILED, Frame, Machine};
use crate::lang::{Label, Language, Outcome};
use std::collections::HashMap;

/// Where a membership check stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum Membership {
    /// The trace is a member, with every outcome it can have (usually one).
    Member(Vec<Outcome>),
    NotMember {
        /// Events matched before the trace left the language.
        matched: usize,
        /// Events that would have kept it a member at that point.
        expected: Vec<Label>,
        /// The event that broke it; `None` when the trace ended too early.
        got: Option<usize>,
    },
}

impl<'l> Machine<'l> {
    /// A fresh arena holding only the configurations reachable from `roots` (and the
    /// roots' new ids, in order). Iterative: a configuration of a deep recursion is a
    /// chain as long as the trace, which a recursive copy would overflow the stack on.
    fn compacted(&self, roots: &[Conf]) -> (Machine<'l>, Vec<Conf>) {
        let mut fresh = Machine::with_budget(self.lang, self.budget);
        fresh.work = self.work;
        fresh.remember_steps = self.remember_steps;
        let mut map: HashMap<Conf, Conf> = HashMap::from([(EMPTY, EMPTY), (FAILED, FAILED)]);
        for &root in roots {
            let mut stack = vec![root];
            while let Some(&c) = stack.last() {
                if map.contains_key(&c) {
                    stack.pop();
                    continue;
                }
                let Some(node) = self.node(c) else {
                    map.insert(c, c);
                    stack.pop();
                    continue;
                };
                // Children first: the tail, and the branches of a parallel string.
                let mut missing = Vec::new();
                if !map.contains_key(&node.tail) {
                    missing.push(node.tail);
                }
                if let Frame::Par(bs) = &node.frame {
                    for b in bs.iter() {
                        let members = self.members(*b).into_iter();
                        missing.extend(members.filter(|m| !map.contains_key(m)));
                    }
                }
                if !missing.is_empty() {
                    stack.extend(missing);
                    continue;
                }
                let frame = match &node.frame {
                    Frame::Par(bs) => {
                        let mut sets: Vec<BranchSet> = bs
                            .iter()
                            .map(|b| {
                                let mut members: Vec<Conf> =
                                    self.members(*b).iter().map(|m| map[m]).collect();
                                members.sort_unstable();
                                fresh.branch_set(&members)
                            })
                            .collect();
                        sets.sort_unstable();
                        Frame::Par(sets.into_boxed_slice())
                    }
                    f => f.clone(),
                };
                let new = fresh.cons(frame, map[&node.tail]);
                map.insert(c, new);
                stack.pop();
            }
        }
        let roots = roots.iter().map(|r| map[r]).collect();
        (fresh, roots)
    }
}

/// The arena of a [`Checker`] is rebuilt with only its live configurations when it grows
/// past this many, or past twice what was live at the last rebuild, whichever is more:
/// checking a long trace (an executor running for hours) then needs memory for what the
/// trace can still become, not for everything it ever was.
pub const CHECKER_ARENA_LIMIT: usize = 1 << 16;

/// Incremental membership: feed events one at a time, as an executor does.
#[derive(Debug)]
pub struct Checker<'l> {
    machine: Machine<'l>,
    current: Vec<Conf>,
    matched: usize,
    compact_at: usize,
    compactions: usize,
}

impl<'l> Checker<'l> {
    pub fn new(lang: &'l Language) -> Checker<'l> {
        Checker::with_budget(lang, u64::MAX)
    }

    /// A checker that gives up after `budget` units of work (see [`Machine::with_budget`]):
    /// once [`exhausted`](Checker::exhausted), `feed` refuses every event and its answers
    /// say nothing about membership. For exploring arbitrary programs (fuzzing); an
    /// executor's checker has no budget.
    pub fn with_budget(lang: &'l Language, budget: u64) -> Checker<'l> {
        let mut machine = Machine::with_budget(lang, budget);
        machine.remember_steps = false;
        let current = machine.initial();
        Checker {
            machine,
            current,
            matched: 0,
            compact_at: CHECKER_ARENA_LIMIT,
            compactions: 0,
        }
    }

    /// Configurations interned now (what the checker's memory grows with).
    pub fn arena_size(&self) -> usize {
        self.machine.size()
    }

    /// How many times the arena was rebuilt.
    pub fn compactions(&self) -> usize {
        self.compactions
    }

    fn compact_if_large(&mut self) {
        if self.machine.size() <= self.compact_at {
            return;
        }
        let (machine, current) = self.machine.compacted(&self.current);
        self.machine = machine;
        self.current = current;
        self.current.sort_unstable();
        self.compact_at = CHECKER_ARENA_LIMIT.max(2 * self.machine.size());
        self.compactions += 1;
    }

    /// Whether the work budget is spent (never, for [`Checker::new`]).
    pub fn exhausted(&self) -> bool {
        self.machine.exhausted()
    }

    /// Take one event; `false` (and no change) when it is not allowed here, or when the
    /// budget is spent.
    pub fn feed(&mut self, e: Label) -> bool {
        if self.machine.exhausted() {
            return false;
        }
        let mut next = Vec::new();
        for c in self.current.clone() {
            self.machine.step(c, e, &mut next);
        }
        if next.is_empty() || self.machine.exhausted() {
            return false;
        }
        next.sort_unstable();
        next.dedup();
        self.current = next;
        self.matched += 1;
        self.compact_if_large();
        true
    }

    pub fn matched(&self) -> usize {
        self.matched
    }

    /// The outcomes the trace fed so far would have if it ended now.
    pub fn outcomes(&self) -> Vec<Outcome> {
        let mut o: Vec<Outcome> = self
            .current
            .iter()
            .filter_map(|c| self.machine.accepts(*c))
            .collect();
        o.sort();
        o.dedup();
        o
    }

    /// The events allowed next.
    pub fn expected(&self) -> Vec<Label> {
        let mut out = Vec::new();
        for c in &self.current {
            self.machine.expected(*c, &mut out);
        }
        out.sort();
        out
    }
}

/// Decide whether `trace` is in the predicted language. `None` in the trace
/// stands for an event the program does not know.
pub fn check(lang: &Language, trace: &[Option<Label>]) -> Membership {
    let mut checker = Checker::new(lang);
    for (i, e) in trace.iter().enumerate() {
        let ok = match e {
            Some(l) => checker.feed(*l),
            None => false,
        };
        if !ok {
            return Membership::NotMember {
                matched: i,
                expected: checker.expected(),
                got: Some(i),
            };
        }
    }
    let outcomes = checker.outcomes();
    if outcomes.is_empty() {
        Membership::NotMember {
            matched: trace.len(),
            expected: checker.expected(),
            got: None,
        }
    } else {
        Membership::Member(outcomes)
    }
}
