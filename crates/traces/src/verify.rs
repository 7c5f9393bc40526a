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

use crate::automaton::{Automaton, StateId, TooLarge};
use crate::lang::{Elem, Label, Language, Outcome};
use crate::ltl::Formula;
use crate::machine::{Conf, EMPTY, FAILED, Machine};
use std::collections::hash_map::Entry as MapEntry;
use std::collections::{BTreeMap, BinaryHeap};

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

// ---- the product ----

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

enum Stop {
    TooLarge(TooLarge),
    Budget,
}

impl From<TooLarge> for Stop {
    fn from(e: TooLarge) -> Stop {
        Stop::TooLarge(e)
    }
}

type Candidate = ((Kind, StateId), u32, How);

struct Product<'a, 'l> {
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
    fn new(lang: &'l Language, aut: &'a mut Automaton, budget: u64) -> Product<'a, 'l> {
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

    fn run(mut self) -> Result<Verdict, Stop> {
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

// ---- exploration ----

fn explore(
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
