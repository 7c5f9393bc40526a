//! The product of the grammar with the formula's automaton: summaries per (grammar node,
//! automaton state), a least fixpoint on a worklist, a shortest counterexample read back
//! from the back-pointers (see the parent module).

use super::{FxHashMap, FxHashSet, Method, Verdict};
use crate::automaton::{Automaton, StateId, TooLarge};
use crate::lang::{Elem, Label, Language, Outcome};
use crate::machine::{Conf, EMPTY, FAILED, Machine};
use std::collections::hash_map::Entry as MapEntry;
use std::collections::{BTreeMap, BinaryHeap};

/// How a word of an element, alternative or nonterminal ends: the three sets of spec
/// Section 3 (R(α) is also the nonterminating part of F(α)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Kind {
    /// S(α): succeeded, the derivation continues.
    Success,
    /// F(α) with outcome failure: the trace ends.
    Failure,
    /// R(α): a servo is running; the trace may end here (nonterminating) or, inside a
    /// composite task, with its invariant breaking.
    Running,
}

impl Kind {
    fn outcome(self) -> Outcome {
        match self {
            Kind::Success => Outcome::Success,
            Kind::Failure => Outcome::Failure,
            Kind::Running => Outcome::Nonterminating,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Node {
    Nt(u32),
    Alt(u32),
    /// Element `pos` of alternative `alt` (not a nonterminal: that is `Nt`).
    Elem {
        alt: u32,
        pos: u32,
    },
}

/// One element's part of an alternative's word: its kind and the states around it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Piece {
    pos: u32,
    kind: Kind,
    from: StateId,
    to: StateId,
}

/// How a summary's shortest word is made (a back-pointer).
#[derive(Debug, Clone, PartialEq, Eq)]
enum How {
    /// A nonterminal's word: one of its alternative's (by index).
    Alt(u32),
    /// An alternative's word: its elements' words, up to the one that ended it.
    Seq(Box<[Piece]>),
    /// A primitive servo: `C_t`, then `G_t` / `¬I_t` by the kind.
    Servo,
    /// A composite task: `C_T`, a word of its grammar (kind, end state), then `end`.
    Composite {
        inner: Kind,
        inner_to: StateId,
        end: Option<Label>,
    },
    /// A conditional: `σ` (`yes`) or `¬σ`, then a word of the branch taken, if any.
    Cond {
        yes: bool,
        branch: Option<(Kind, StateId)>,
    },
    /// A parallel string: its events.
    Word(Box<[Label]>),
}

#[derive(Debug)]
struct Best {
    len: u32,
    how: How,
}

#[derive(Debug)]
struct Entry {
    node: Node,
    q: StateId,
    results: BTreeMap<(Kind, StateId), Best>,
    dependents: Vec<u32>,
    queued: bool,
}

pub(super) enum Stop {
    TooLarge(TooLarge),
    Budget,
}

impl From<TooLarge> for Stop {
    fn from(e: TooLarge) -> Stop {
        Stop::TooLarge(e)
    }
}

type Candidate = ((Kind, StateId), u32, How);

pub(super) struct Product<'a, 'l> {
    lang: &'l Language,
    aut: &'a mut Automaton,
    machine: Machine<'l>,
    entries: Vec<Entry>,
    index: FxHashMap<(Node, StateId), u32>,
    edges: FxHashSet<(u32, u32)>,
    /// Entries to (re-)evaluate, newest first: an entry is created when something needs
    /// it, so the newest are the deepest, and evaluating them first settles most entries
    /// before what reads them is evaluated (once, for a part of the grammar without
    /// recursion).
    work: BinaryHeap<u32>,
}

impl<'a, 'l> Product<'a, 'l> {
    pub(super) fn new(lang: &'l Language, aut: &'a mut Automaton, budget: u64) -> Product<'a, 'l> {
        Product {
            lang,
            aut,
            machine: Machine::with_budget(lang, budget),
            entries: Vec::new(),
            index: FxHashMap::default(),
            edges: FxHashSet::default(),
            work: BinaryHeap::new(),
        }
    }

    pub(super) fn run(mut self) -> Result<Verdict, Stop> {
        let q0 = self.aut.initial();
        let root = self.entry(Node::Alt(self.lang.main_alt), q0);
        while let Some(id) = self.work.pop() {
            self.entries[id as usize].queued = false;
            let candidates = self.evaluate(id)?;
            let mut changed = false;
            let results = &mut self.entries[id as usize].results;
            for (key, len, how) in candidates {
                match results.get_mut(&key) {
                    Some(b) if b.len <= len => {}
                    Some(b) => {
                        *b = Best { len, how };
                        changed = true;
                    }
                    None => {
                        results.insert(key, Best { len, how });
                        changed = true;
                    }
                }
            }
            if changed {
                for d in self.entries[id as usize].dependents.clone() {
                    let e = &mut self.entries[d as usize];
                    if !e.queued {
                        e.queued = true;
                        self.work.push(d);
                    }
                }
            }
        }
        let mut worst: Option<(u32, Kind, StateId)> = None;
        for (&(kind, q), best) in &self.entries[root as usize].results {
            if !self.aut.accepts(q, kind.outcome()) && worst.is_none_or(|(l, ..)| best.len < l) {
                worst = Some((best.len, kind, q));
            }
        }
        let counterexample = match worst {
            Some((_, kind, q)) => Some((
                self.word(Node::Alt(self.lang.main_alt), q0, kind, q)?,
                kind.outcome(),
            )),
            None => None,
        };
        Ok(Verdict {
            holds: counterexample.is_none(),
            counterexample,
            bound: None,
            method: Method::Product,
        })
    }

    /// The entry of `(node, q)`, created (and queued) on first use.
    fn entry(&mut self, node: Node, q: StateId) -> u32 {
        match self.index.entry((node, q)) {
            MapEntry::Occupied(o) => *o.get(),
            MapEntry::Vacant(v) => {
                let id = self.entries.len() as u32;
                v.insert(id);
                self.entries.push(Entry {
                    node,
                    q,
                    results: BTreeMap::new(),
                    dependents: Vec::new(),
                    queued: true,
                });
                self.work.push(id);
                id
            }
        }
    }

    /// The current summary of `(node, q)`, read by entry `reader`, which is re-evaluated
    /// whenever it improves.
    fn read(&mut self, reader: u32, node: Node, q: StateId) -> Vec<(Kind, StateId, u32)> {
        let id = self.entry(node, q);
        if self.edges.insert((id, reader)) {
            self.entries[id as usize].dependents.push(reader);
        }
        self.entries[id as usize]
            .results
            .iter()
            .map(|(&(k, to), b)| (k, to, b.len))
            .collect()
    }

    fn node_of(&self, alt: u32, pos: u32) -> Node {
        match self.lang.alts[alt as usize][pos as usize] {
            Elem::Nt(n) => Node::Nt(n),
            _ => Node::Elem { alt, pos },
        }
    }

    fn evaluate(&mut self, id: u32) -> Result<Vec<Candidate>, Stop> {
        let (node, q) = (self.entries[id as usize].node, self.entries[id as usize].q);
        let lang = self.lang;
        let mut out: Vec<Candidate> = Vec::new();
        match node {
            Node::Nt(n) => {
                for (i, &a) in lang.nts[n as usize].iter().enumerate() {
                    for (k, to, len) in self.read(id, Node::Alt(a), q) {
                        out.push(((k, to), len, How::Alt(i as u32)));
                    }
                }
            }
            Node::Alt(a) => {
                // The shortest successful prefix reaching each state, element by element.
                let mut frontier: BTreeMap<StateId, (u32, Vec<Piece>)> = BTreeMap::new();
                frontier.insert(q, (0, Vec::new()));
                for pos in 0..lang.alts[a as usize].len() as u32 {
                    let node = self.node_of(a, pos);
                    let mut next: BTreeMap<StateId, (u32, Vec<Piece>)> = BTreeMap::new();
                    for (from, (l0, pieces)) in &frontier {
                        for (kind, to, l1) in self.read(id, node, *from) {
                            let mut p = pieces.clone();
                            p.push(Piece {
                                pos,
                                kind,
                                from: *from,
                                to,
                            });
                            let len = l0 + l1;
                            if kind == Kind::Success {
                                if next.get(&to).is_none_or(|(l, _)| len < *l) {
                                    next.insert(to, (len, p));
                                }
                            } else {
                                out.push(((kind, to), len, How::Seq(p.into_boxed_slice())));
                            }
                        }
                    }
                    frontier = next;
                }
                for (to, (len, p)) in frontier {
                    out.push(((Kind::Success, to), len, How::Seq(p.into_boxed_slice())));
                }
            }
            Node::Elem { alt, pos } => match lang.alts[alt as usize][pos as usize].clone() {
                Elem::Servo(t) => {
                    let info = &lang.tasks[t as usize];
                    let q1 = self.aut.step(q, info.start)?;
                    match info.composite {
                        None => {
                            out.push(((Kind::Running, q1), 1, How::Servo));
                            let g = self.aut.step(q1, info.goal)?;
                            out.push(((Kind::Success, g), 2, How::Servo));
                            let b = self.aut.step(q1, info.broken)?;
                            out.push(((Kind::Failure, b), 2, How::Servo));
                        }
                        Some(start) => {
                            let (goal, goal_failed, broken) =
                                (info.goal, info.goal_failed, info.broken);
                            for (kind, to, len) in self.read(id, Node::Nt(start), q1) {
                                let how = |end| How::Composite {
                                    inner: kind,
                                    inner_to: to,
                                    end,
                                };
                                match kind {
                                    Kind::Success => {
                                        let g = self.aut.step(to, goal)?;
                                        out.push(((Kind::Success, g), len + 2, how(Some(goal))));
                                        let f = self.aut.step(to, goal_failed)?;
                                        out.push((
                                            (Kind::Failure, f),
                                            len + 2,
                                            how(Some(goal_failed)),
                                        ));
                                    }
                                    Kind::Failure => {
                                        out.push(((Kind::Failure, to), len + 1, how(None)));
                                    }
                                    Kind::Running => {
                                        out.push(((Kind::Running, to), len + 1, how(None)));
                                        // The inherited invariant may break while anything
                                        // inside runs.
                                        let b = self.aut.step(to, broken)?;
                                        out.push(((Kind::Failure, b), len + 2, how(Some(broken))));
                                    }
                                }
                            }
                        }
                    }
                }
                Elem::Cond {
                    yes,
                    no,
                    body,
                    else_body,
                } => {
                    let qy = self.aut.step(q, yes)?;
                    for (kind, to, len) in self.read(id, Node::Alt(body), qy) {
                        let how = How::Cond {
                            yes: true,
                            branch: Some((kind, to)),
                        };
                        out.push(((kind, to), len + 1, how));
                    }
                    let qn = self.aut.step(q, no)?;
                    match else_body {
                        None => out.push((
                            (Kind::Success, qn),
                            1,
                            How::Cond {
                                yes: false,
                                branch: None,
                            },
                        )),
                        Some(b) => {
                            for (kind, to, len) in self.read(id, Node::Alt(b), qn) {
                                let how = How::Cond {
                                    yes: false,
                                    branch: Some((kind, to)),
                                };
                                out.push(((kind, to), len + 1, how));
                            }
                        }
                    }
                }
                Elem::Par(branches) => out = self.parallel(&branches, q)?,
                Elem::Nt(_) => unreachable!("nonterminal elements are `Node::Nt`"),
            },
        }
        Ok(out)
    }

    /// A parallel string's summary from state `q`: breadth-first over (configuration of
    /// the parallel string alone, automaton state), each pair once, so the first word to
    /// reach a (kind, state) is a shortest.
    fn parallel(&mut self, branches: &[u32], q: StateId) -> Result<Vec<Candidate>, Stop> {
        let init = self.machine.parallel_initial(branches);
        // (configuration, state, parent, event)
        let mut nodes: Vec<(Conf, StateId, u32, Label)> = Vec::new();
        let mut seen: FxHashSet<(Conf, StateId)> = FxHashSet::default();
        let mut found: BTreeMap<(Kind, StateId), u32> = BTreeMap::new();
        for c in init {
            if seen.insert((c, q)) {
                nodes.push((c, q, u32::MAX, Label(0)));
            }
        }
        let mut i = 0;
        let mut labels = Vec::new();
        let mut succ = Vec::new();
        while i < nodes.len() {
            let (c, s, ..) = nodes[i];
            if self.machine.accepts(c).is_some() {
                let kind = match c {
                    EMPTY => Kind::Success,
                    FAILED => Kind::Failure,
                    _ => Kind::Running,
                };
                found.entry((kind, s)).or_insert(i as u32);
            }
            labels.clear();
            self.machine.expected(c, &mut labels);
            labels.sort_unstable();
            labels.dedup();
            for &l in &labels {
                succ.clear();
                self.machine.step(c, l, &mut succ);
                succ.sort_unstable();
                succ.dedup();
                let s2 = self.aut.step(s, l)?;
                for &c2 in &succ {
                    if seen.insert((c2, s2)) {
                        nodes.push((c2, s2, i as u32, l));
                    }
                }
            }
            if self.machine.exhausted() {
                return Err(Stop::Budget);
            }
            i += 1;
        }
        Ok(found
            .into_iter()
            .map(|(key, at)| {
                let mut w = Vec::new();
                let mut j = at;
                while nodes[j as usize].2 != u32::MAX {
                    w.push(nodes[j as usize].3);
                    j = nodes[j as usize].2;
                }
                w.reverse();
                (key, w.len() as u32, How::Word(w.into_boxed_slice()))
            })
            .collect())
    }

    /// The shortest word of `(node, q)` of this kind ending in `to`, read back from the
    /// back-pointers (iteratively: a derivation may be as deep as the word is long).
    fn word(
        &mut self,
        node: Node,
        q: StateId,
        kind: Kind,
        to: StateId,
    ) -> Result<Vec<Label>, Stop> {
        enum Job {
            Entry(Node, StateId, Kind, StateId),
            Emit(Label),
        }
        let mut out = Vec::new();
        let mut jobs = vec![Job::Entry(node, q, kind, to)];
        while let Some(job) = jobs.pop() {
            let (node, q, kind, to) = match job {
                Job::Emit(l) => {
                    out.push(l);
                    continue;
                }
                Job::Entry(n, q, k, t) => (n, q, k, t),
            };
            let id = self.index[&(node, q)];
            let how = self.entries[id as usize].results[&(kind, to)].how.clone();
            match how {
                How::Alt(i) => {
                    let Node::Nt(n) = node else {
                        unreachable!("only nonterminals choose alternatives")
                    };
                    let a = self.lang.nts[n as usize][i as usize];
                    jobs.push(Job::Entry(Node::Alt(a), q, kind, to));
                }
                How::Seq(pieces) => {
                    let Node::Alt(a) = node else {
                        unreachable!("only alternatives are sequences")
                    };
                    for p in pieces.iter().rev() {
                        jobs.push(Job::Entry(self.node_of(a, p.pos), p.from, p.kind, p.to));
                    }
                }
                How::Servo => {
                    let info = &self.lang.tasks[self.task_of(node) as usize];
                    match kind {
                        Kind::Success => jobs.push(Job::Emit(info.goal)),
                        Kind::Failure => jobs.push(Job::Emit(info.broken)),
                        Kind::Running => {}
                    }
                    jobs.push(Job::Emit(info.start));
                }
                How::Composite {
                    inner,
                    inner_to,
                    end,
                } => {
                    let info = &self.lang.tasks[self.task_of(node) as usize];
                    let (start_label, start) = (
                        info.start,
                        info.composite.expect("a composite task has a grammar"),
                    );
                    jobs.extend(end.map(Job::Emit));
                    let q1 = self.aut.step(q, start_label)?;
                    jobs.push(Job::Entry(Node::Nt(start), q1, inner, inner_to));
                    jobs.push(Job::Emit(start_label));
                }
                How::Cond { yes, branch } => {
                    let Node::Elem { alt, pos } = node else {
                        unreachable!("conditionals are elements")
                    };
                    let Elem::Cond {
                        yes: l_yes,
                        no: l_no,
                        body,
                        else_body,
                    } = self.lang.alts[alt as usize][pos as usize]
                    else {
                        unreachable!("a conditional's back-pointer is on a conditional")
                    };
                    let (label, taken) = if yes {
                        (l_yes, Some(body))
                    } else {
                        (l_no, else_body)
                    };
                    if let (Some((k, t)), Some(b)) = (branch, taken) {
                        let q1 = self.aut.step(q, label)?;
                        jobs.push(Job::Entry(Node::Alt(b), q1, k, t));
                    }
                    jobs.push(Job::Emit(label));
                }
                How::Word(w) => {
                    for l in w.iter().rev() {
                        jobs.push(Job::Emit(*l));
                    }
                }
            }
        }
        Ok(out)
    }

    fn task_of(&self, node: Node) -> u32 {
        match node {
            Node::Elem { alt, pos } => match self.lang.alts[alt as usize][pos as usize] {
                Elem::Servo(t) => t,
                _ => unreachable!("a servo's back-pointer is on a servo"),
            },
            _ => unreachable!("servos are elements"),
        }
    }
}
