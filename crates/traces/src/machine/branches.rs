//! Parallel strings, packed: each branch's configurations kept as an interned set
//! ([`BranchSet`]), never their product, with what a parallel string needs to know of a set
//! (its flags) computed once when it is interned.

use super::{BranchSet, Conf, EMPTY, FAILED, Frame, Machine};
use crate::distance::Remaining;
use crate::lang::Label;
use std::sync::{Arc, OnceLock};

/// A branch set of one configuration is that configuration with this bit set, not
/// interned: in ordinary programs a branch is in one state at a time, and interning each
/// state as a set would cost an allocation and a hash entry whenever a branch moves.
pub(super) const SINGLE: BranchSet = 1 << 31;

/// What a parallel string needs to know of a branch set without looking at every member
/// again.
#[derive(Debug, Clone, Copy)]
pub(super) struct BranchFlags {
    /// Some member has succeeded (`EMPTY`).
    pub(super) succeeded: bool,
    /// Some member has failed (`FAILED`).
    pub(super) failed: bool,
    /// Some member is running.
    pub(super) running: bool,
    /// Some member can take an event.
    pub(super) live: bool,
    /// The fewest events its members need (when the machine tracks distances).
    pub(super) remaining: Remaining,
}

/// One interned branch set of several configurations.
#[derive(Debug)]
pub(super) struct BranchInfo {
    /// Shared with the key of `Machine::set_index`: one allocation.
    pub(super) confs: Arc<[Conf]>,
    pub(super) flags: BranchFlags,
    /// The events its members can take next: the members of packed parallel strings are
    /// shared, and collecting their events anew for every configuration would unfold the
    /// sharing. Filled when first asked for: a checker asks only where a trace fails.
    pub(super) expected: OnceLock<Box<[Label]>>,
}

impl Machine<'_> {
    /// Intern a branch set (sorted, without duplicates, not empty).
    pub(super) fn branch_set(&mut self, confs: &[Conf]) -> BranchSet {
        if let [c] = confs {
            return *c | SINGLE;
        }
        if let Some(b) = self.set_index.get(confs) {
            return *b;
        }
        let b = self.sets.len() as BranchSet;
        assert!(b < SINGLE, "more branch sets than can be named");
        let shared: Arc<[Conf]> = confs.into();
        let flags = confs
            .iter()
            .map(|c| self.conf_flags(*c))
            .reduce(|a, b| BranchFlags {
                succeeded: a.succeeded || b.succeeded,
                failed: a.failed || b.failed,
                running: a.running || b.running,
                live: a.live || b.live,
                remaining: a.remaining.or(b.remaining),
            })
            .expect("a branch set is not empty");
        let info = BranchInfo {
            expected: OnceLock::new(),
            confs: shared.clone(),
            flags,
        };
        self.sets.push(info);
        self.set_index.insert(shared, b);
        b
    }

    /// The flags of the branch set that is `c` alone.
    pub(super) fn conf_flags(&self, c: Conf) -> BranchFlags {
        BranchFlags {
            succeeded: c == EMPTY,
            failed: c == FAILED,
            running: self.runs[c as usize],
            live: c != EMPTY && c != FAILED,
            remaining: match self.distances {
                Some(_) => self.remaining[c as usize],
                None => Remaining::DONE,
            },
        }
    }

    pub(super) fn flags(&self, b: BranchSet) -> BranchFlags {
        if b & SINGLE != 0 {
            self.conf_flags(b & !SINGLE)
        } else {
            self.sets[b as usize].flags
        }
    }

    pub(super) fn member_count(&self, b: BranchSet) -> usize {
        if b & SINGLE != 0 {
            1
        } else {
            self.sets[b as usize].confs.len()
        }
    }

    /// Member `k` of branch set `b`.
    pub(super) fn member(&self, b: BranchSet, k: usize) -> Conf {
        if b & SINGLE != 0 {
            b & !SINGLE
        } else {
            self.sets[b as usize].confs[k]
        }
    }

    pub(super) fn members(&self, b: BranchSet) -> Vec<Conf> {
        (0..self.member_count(b))
            .map(|k| self.member(b, k))
            .collect()
    }

    /// The configurations of a parallel string of `branches` just started, continuing
    /// with `tail` (before closing them: one may be `tail` itself, when every branch is
    /// empty).
    pub(super) fn start_par(&mut self, branches: &[u32], tail: Conf, results: &mut Vec<Conf>) {
        let mut sets = Vec::with_capacity(branches.len());
        let mut set = self.spare();
        for b in branches.iter() {
            let start = self.push_alt(*b, EMPTY);
            set.clear();
            self.close(start, &mut set);
            if !self.charge(set.len() as u64) {
                self.give_back(set);
                return;
            }
            sets.push(self.branch_set(&set));
        }
        self.give_back(set);
        self.finish_par(sets, tail, results);
    }

    /// The head-normal configurations of the parallel string `branches` alone (nothing
    /// after it): what the product of [`crate::verify`] explores to summarize one.
    pub fn parallel_initial(&mut self, branches: &[u32]) -> Vec<Conf> {
        let mut started = Vec::new();
        self.start_par(branches, EMPTY, &mut started);
        let mut out = Vec::new();
        for c in started {
            self.close(c, &mut out);
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The configurations of a parallel string whose branches may be in these sets,
    /// continuing with `tail`: `tail` when every branch may have succeeded, `FAILED` when
    /// every branch may have ended and one may have failed, and the parallel string itself
    /// for the combinations where some branch still has to move.
    pub(super) fn finish_par(
        &mut self,
        mut branches: Vec<BranchSet>,
        tail: Conf,
        out: &mut Vec<Conf>,
    ) {
        let info = |b: &BranchSet| self.flags(*b);
        if branches.iter().all(|b| info(b).succeeded) {
            out.push(tail);
        } else if branches.iter().all(|b| info(b).succeeded || info(b).failed)
            && branches.iter().any(|b| info(b).failed)
        {
            out.push(FAILED);
        }
        if branches.iter().any(|b| info(b).live) {
            // A branch that can only have succeeded changes nothing: every combination
            // has it ended.
            branches.retain(|b| info(b).live || info(b).failed);
            branches.sort_unstable();
            let c = self.cons(Frame::Par(branches.into_boxed_slice()), tail);
            out.push(c);
        }
    }

    /// The events the members of branch set `b`, of several configurations, can take
    /// next, collected once.
    pub(super) fn branch_expected(&self, b: BranchSet) -> &[Label] {
        let info = &self.sets[b as usize];
        info.expected.get_or_init(|| {
            let mut out = Vec::new();
            for m in info.confs.iter() {
                self.expected(*m, &mut out);
            }
            out.sort_unstable();
            out.into_boxed_slice()
        })
    }
}
