//! Bounded, streaming enumeration of the predicted language: a depth-first
//! walk of the trie of member prefixes, stepping *sets* of configurations so
//! that each distinct (trace, outcome) is produced once even when the
//! grammar is ambiguous. Memory grows with the bound, not with the number of
//! traces produced.

use crate::lang::{Label, Language, Outcome};
use crate::machine::{Conf, Machine};

struct Node {
    confs: Vec<Conf>,
    next: Vec<Label>,
    i: usize,
}

/// An iterator over every member of length at most `max_len`, in
/// depth-first order (failure events before goals before starts).
pub struct Enumerator<'l> {
    machine: Machine<'l>,
    stack: Vec<Node>,
    word: Vec<Label>,
    max_len: usize,
    queued: Vec<Outcome>,
    longer_exists: bool,
    started: bool,
}

impl std::fmt::Debug for Enumerator<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Enumerator")
            .field("max_len", &self.max_len)
            .finish()
    }
}

impl<'l> Enumerator<'l> {
    pub fn new(lang: &'l Language, max_len: usize) -> Enumerator<'l> {
        Enumerator {
            machine: Machine::new(lang),
            stack: Vec::new(),
            word: Vec::new(),
            max_len,
            queued: Vec::new(),
            longer_exists: false,
            started: false,
        }
    }

    /// After the iterator is exhausted: whether members longer than the
    /// bound exist (so the list is not the whole language).
    pub fn longer_exists(&self) -> bool {
        self.longer_exists
    }

    fn enter(&mut self, confs: Vec<Conf>) {
        let mut outcomes: Vec<Outcome> = confs
            .iter()
            .filter_map(|c| self.machine.accepts(*c))
            .collect();
        outcomes.sort();
        outcomes.dedup();
        // Reverse so that `pop` yields them in order.
        outcomes.reverse();
        self.queued = outcomes;
        let mut next = Vec::new();
        for c in &confs {
            self.machine.expected(*c, &mut next);
        }
        let lang = self.machine.language();
        next.sort_by_key(|l| (rank(lang, *l), *l));
        next.dedup();
        if self.word.len() >= self.max_len {
            if !next.is_empty() {
                self.longer_exists = true;
            }
            next.clear();
        }
        self.stack.push(Node { confs, next, i: 0 });
    }
}

/// Order of children in the walk: endings first, so that a trace's failure
/// is listed before its continuation.
fn rank(lang: &Language, l: Label) -> u8 {
    use crate::lang::LabelKind::*;
    if lang.is_cond_false(l) {
        return 2;
    }
    match lang.kind(l) {
        InvariantBroken => 0,
        GoalFailed => 1,
        CondFalse => 2,
        CondTrue => 3,
        Goal => 4,
        Start => 5,
    }
}

impl Iterator for Enumerator<'_> {
    type Item = (Vec<Label>, Outcome);

    fn next(&mut self) -> Option<Self::Item> {
        if !self.started {
            self.started = true;
            let init = self.machine.initial();
            self.enter(init);
        }
        loop {
            if let Some(o) = self.queued.pop() {
                return Some((self.word.clone(), o));
            }
            let top = self.stack.last_mut()?;
            if top.i < top.next.len() {
                let label = top.next[top.i];
                top.i += 1;
                let mut succ = Vec::new();
                for &c in &top.confs {
                    self.machine.step(c, label, &mut succ);
                }
                succ.sort_unstable();
                succ.dedup();
                if succ.is_empty() {
                    continue;
                }
                self.word.push(label);
                self.enter(succ);
            } else {
                self.stack.pop();
                self.word.pop();
            }
        }
    }
}
