//! Bounded, streaming enumeration of the predicted language: a depth-first
//! walk of the trie of the prefixes of members within the bound (a configuration
//! that cannot end within the events left is dropped, [`Machine::remaining`]),
//! stepping *sets* of configurations so that each distinct (trace, outcome) is
//! produced once even when the grammar is ambiguous. The walk's stack grows with
//! the bound, not with the number of traces produced; the machine's arena grows
//! with the configurations visited.

use crate::distance::NEVER;
use crate::lang::{Label, Language, Outcome};
use crate::machine::{Conf, Machine};

/// The work an enumeration may do unless told otherwise (units of
/// [`Machine::with_budget`]): 10 to 20 seconds on the project's 2-core machine while
/// others build (0.5 to 1 µs a unit on programs that need that many), about 1,000 times what listing the traces of up to 10 events of a generated
/// program of 1,000 productions takes (18,985 units for 7,646 traces), and 6.6 times what
/// listing `tests/data/slow/parallel_recursion.task` to 10 events does (3.0 million).
pub const DEFAULT_WORK_BUDGET: u64 = 20_000_000;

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
    exhausted: bool,
}

impl std::fmt::Debug for Enumerator<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Enumerator")
            .field("max_len", &self.max_len)
            .finish()
    }
}

impl<'l> Enumerator<'l> {
    /// The members of at most `max_len` events, within [`DEFAULT_WORK_BUDGET`].
    pub fn new(lang: &'l Language, max_len: usize) -> Enumerator<'l> {
        Enumerator::with_budget(lang, max_len, DEFAULT_WORK_BUDGET)
    }

    /// The members of at most `max_len` events, stopping early (see
    /// [`Enumerator::exhausted`]) after `budget` units of work.
    pub fn with_budget(lang: &'l Language, max_len: usize, budget: u64) -> Enumerator<'l> {
        Enumerator {
            machine: Machine::with_budget(lang, budget).tracking_distances(),
            stack: Vec::new(),
            word: Vec::new(),
            max_len,
            queued: Vec::new(),
            longer_exists: false,
            started: false,
            exhausted: false,
        }
    }

    /// After the iterator has ended: whether it ended because its work budget was spent,
    /// so that members of at most `max_len` events may be missing from what it produced.
    /// Everything it did produce is a member with that outcome.
    pub fn exhausted(&self) -> bool {
        self.exhausted
    }

    /// Work done so far, in the units of [`Machine::with_budget`].
    pub fn work(&self) -> u64 {
        self.machine.work()
    }

    /// After the iterator is exhausted: whether members longer than the
    /// bound exist (so the list is not the whole language).
    pub fn longer_exists(&self) -> bool {
        self.longer_exists
    }

    /// Drop the configurations that cannot end as a member within the events the bound
    /// leaves after the current word and `ahead` more: nothing they lead to is listed.
    /// Without this the walk visits every prefix of every longer member, and a program
    /// with parallel strings around recursion has millions of them within ten events.
    fn prune(&mut self, confs: &mut Vec<Conf>, ahead: usize) {
        let left = self.max_len.saturating_sub(self.word.len() + ahead);
        let machine = &self.machine;
        let mut longer = false;
        confs.retain(|c| {
            let r = machine.remaining(*c);
            longer |= r < NEVER && r as usize > left;
            r as usize <= left
        });
        self.longer_exists |= longer;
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

/// The largest bound `k ≤ max_len` whose listing completes within `budget` units of work in
/// all, trying k = 0, 1, 2, …: where a listing at a longer bound ran out of work, what can
/// be listed whole. `None` when not even k = 0 fits. Each try costs about as much as all
/// before it together when the derivations grow with the prefix, so the search costs about
/// what the last complete listing does.
pub fn complete_bound(lang: &Language, max_len: usize, budget: u64) -> Option<usize> {
    let mut left = budget;
    let mut best = None;
    for k in 0..=max_len {
        let mut e = Enumerator::with_budget(lang, k, left);
        e.by_ref().for_each(drop);
        if e.exhausted() {
            break;
        }
        best = Some(k);
        left = left.saturating_sub(e.work());
        if !e.longer_exists() {
            // The whole language is no longer than k.
            break;
        }
    }
    best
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
            let mut init = self.machine.initial();
            if self.machine.exhausted() {
                self.exhausted = true;
                return None;
            }
            self.prune(&mut init, 0);
            self.enter(init);
        }
        if self.exhausted {
            return None;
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
                if self.machine.exhausted() {
                    // `succ` may lack configurations: nothing from here on is listed.
                    self.exhausted = true;
                    self.queued.clear();
                    return None;
                }
                succ.sort_unstable();
                succ.dedup();
                self.prune(&mut succ, 1);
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
