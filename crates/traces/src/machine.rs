//! An operational form of the trace semantics of spec Section 3: a
//! configuration is the continuation of a derivation (a stack of frames,
//! parallel strings holding, packed, the set of configurations each branch may be in),
//! interned so that equal configurations share one id. Stepping a set of configurations
//! by an event decides membership without enumerating the language.
//!
//! The correspondence with the S/F/R sets: a word is in S(main) when some
//! configuration reached by it is `EMPTY`; in F with outcome failure when one
//! is `FAILED`; in F with outcome nonterminating (equivalently in R) when one
//! is *running* (a primitive servo runs and every parallel branch is either
//! running or has ended).

use crate::distance::{Distances, Remaining};
use crate::lang::{Elem, Label, Language, Outcome};
use std::collections::{HashMap, HashSet};
use std::sync::Arc;

mod branches;
mod checker;

use branches::{BranchInfo, SINGLE};
pub use checker::{CHECKER_ARENA_LIMIT, Checker, Membership, check};
/// The arena's keys are small integers and frames, hashed millions of times by an
/// enumeration; SipHash's protection against adversarial keys buys nothing here, and a
/// fixed hash keeps runs reproducible (lookups only: no iteration order reaches a result).
/// rustc-hash 2, not the classic multiply-rotate FxHash this crate once wrote itself: the
/// classic one's low bits, which pick the bucket, barely depend on the frame, and the
/// arena of a program with nested parallel strings degenerated into long probe chains
/// (two thirds of the time in key comparisons, quadratic in the arena's size).
type ArenaHash = rustc_hash::FxBuildHasher;

/// The configurations a closure has visited: a short list (the usual case: a few
/// alternatives), a hash set once it grows.
#[derive(Debug, Default)]
struct Seen {
    few: Vec<Conf>,
    many: HashSet<Conf, ArenaHash>,
}

impl Seen {
    const FEW: usize = 32;

    /// Empties it for reuse. A hash set that grew is dropped, not cleared: clearing costs
    /// its capacity, which one large closure would then charge to every later small one.
    fn clear(&mut self) {
        self.few.clear();
        if self.many.capacity() > 0 {
            self.many = HashSet::default();
        }
    }

    /// Whether `c` is new (and now seen).
    fn insert(&mut self, c: Conf) -> bool {
        if self.few.len() < Self::FEW {
            if self.few.contains(&c) {
                return false;
            }
            self.few.push(c);
            return true;
        }
        if self.few.contains(&c) {
            return false;
        }
        self.many.insert(c)
    }
}

pub type Conf = u32;
/// An interned set of configurations: the states one branch of a parallel string may be
/// in (see [`Frame::Par`]).
type BranchSet = u32;
/// Nothing left to do: success.
pub const EMPTY: Conf = 0;
/// Ended by a failure: no further event is allowed.
pub const FAILED: Conf = 1;

#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum Frame {
    /// Elements `pos..` of an alternative remain.
    Rest { alt: u32, pos: u32 },
    /// A nonterminal to expand.
    Sym(u32),
    /// Waiting for `C_t`.
    Start(u32),
    /// Primitive servo `t` running: waiting for `G_t` or `¬I_t`.
    Run(u32),
    /// Waiting for `σ` (then `body`) or `¬σ` (then `else_body`, if any).
    Cond {
        yes: Label,
        no: Label,
        body: u32,
        else_body: Option<u32>,
    },
    /// A parallel string, packed: for each branch, the *set* of configurations it may be
    /// in, standing for every combination of one configuration per branch. The branches of
    /// a parallel string are independent (the spec's shuffle), so the combinations reached
    /// by a prefix are always such a product, and keeping the factors instead of the
    /// product is what keeps recursion inside parallel strings inside parallel strings from
    /// multiplying the configurations at every level. Sorted: the shuffle does not depend
    /// on the branches' order. A branch that can only have succeeded is left out.
    Par(Box<[BranchSet]>),
    /// Composite task `T`'s grammar has succeeded: waiting for `G_T` or `¬G_T`.
    /// While it is on the stack, everything above runs inside `T`.
    CompEnd(u32),
}

#[derive(Debug, Clone, PartialEq, Eq, Hash)]
struct Node {
    frame: Frame,
    tail: Conf,
}

/// The interning arena of configurations for one language.
#[derive(Debug)]
pub struct Machine<'l> {
    lang: &'l Language,
    nodes: Vec<Option<Node>>,
    /// Whether each configuration is running ([`Machine::running`]), computed once when
    /// it is interned.
    runs: Vec<bool>,
    index: HashMap<Node, Conf, ArenaHash>,
    /// The branch sets of parallel strings, sorted, each interned once, with what
    /// `running` needs to know of them.
    sets: Vec<BranchInfo>,
    set_index: HashMap<Arc<[Conf]>, BranchSet, ArenaHash>,
    /// With [`Machine::tracking_distances`]: the grammar's shortest words, and for each
    /// configuration the fewest events it needs to end as a member.
    distances: Option<Distances>,
    remaining: Vec<Remaining>,
    /// What [`Machine::step`] gave for a configuration and an event: configurations are
    /// immutable, and the members of a packed parallel string are shared by many
    /// configurations (and prefixes), so each is stepped by an event once.
    stepped: HashMap<(Conf, Label), Box<[Conf]>, ArenaHash>,
    /// Whether to fill `stepped`: not for a [`Checker`], which steps most configurations
    /// of a long trace once, so that remembering them costs more than it saves.
    remember_steps: bool,
    /// Emptied buffers for `step` and `close`, which recurse: reused instead of allocated
    /// on every event.
    spare_confs: Vec<Vec<Conf>>,
    spare_seen: Vec<Seen>,
    /// Expansions and steps done so far, and how many are allowed: see [`Machine::with_budget`].
    work: u64,
    budget: u64,
}

impl<'l> Machine<'l> {
    /// A machine that never gives up: membership must be decided, however long it takes.
    pub fn new(lang: &'l Language) -> Machine<'l> {
        Machine::with_budget(lang, u64::MAX)
    }

    /// A machine that stops working after `budget` units of work (a unit is one
    /// configuration expanded, stepped or combined into a parallel string). Parallel
    /// strings around recursion can make the configuration sets of even a small program
    /// grow exponentially with the trace (membership in shuffles of context-free languages
    /// is NP-hard); the enumeration and the search for examples, which explore such sets,
    /// use a budget so that they end and say so instead of running for hours. Once
    /// [`exhausted`](Machine::exhausted), results are incomplete and the caller must stop.
    pub fn with_budget(lang: &'l Language, budget: u64) -> Machine<'l> {
        Machine {
            lang,
            nodes: vec![None, None],
            runs: vec![false, false],
            index: HashMap::default(),
            sets: Vec::new(),
            set_index: HashMap::default(),
            distances: None,
            remaining: vec![Remaining::DONE, Remaining::FAILED],
            stepped: HashMap::default(),
            remember_steps: true,
            spare_confs: Vec::new(),
            spare_seen: Vec::new(),
            work: 0,
            budget,
        }
    }

    /// The same machine, also keeping for each configuration the fewest events it needs to
    /// end as a member ([`Machine::remaining`]): for bounded enumeration, which can then
    /// drop a configuration that cannot end within the bound. Computing it costs a fixpoint
    /// over the grammar and a little per configuration; membership does not need it.
    pub fn tracking_distances(mut self) -> Machine<'l> {
        assert_eq!(self.nodes.len(), 2, "before any configuration is interned");
        self.distances = Some(Distances::new(self.lang));
        self
    }

    /// The fewest events after which `c` can end as a member (0 when it is one now), or
    /// [`crate::distance::NEVER`]; always 0 unless the machine tracks distances (a bound
    /// that never rules anything out).
    pub fn remaining(&self, c: Conf) -> u32 {
        self.remaining.get(c as usize).map_or(0, |r| r.any())
    }

    /// [`Remaining`] of a configuration being interned.
    fn remaining_of(&self, node: &Node) -> Remaining {
        let Some(d) = &self.distances else {
            return Remaining::DONE;
        };
        let lang = self.lang;
        let frame = match &node.frame {
            Frame::Rest { alt, pos } => d.suffix(*alt, *pos),
            Frame::Sym(n) => d.nonterminal(*n),
            Frame::Start(t) => d.start(lang, *t),
            Frame::Run(_) => Remaining::RUNNING,
            Frame::Cond {
                body, else_body, ..
            } => d.condition(*body, *else_body),
            Frame::Par(bs) => Remaining::parallel(bs.iter().map(|b| self.flags(*b).remaining)),
            Frame::CompEnd(_) => Remaining {
                succeed: 1,
                stop: 1,
            },
        };
        frame.then(self.remaining[node.tail as usize])
    }

    /// Whether the budget is spent: what was computed since may be missing results.
    pub fn exhausted(&self) -> bool {
        self.work > self.budget
    }

    /// Work done so far, in the units of [`Machine::with_budget`].
    pub fn work(&self) -> u64 {
        self.work
    }

    /// Charge `units` of work; `false` when the budget is (now) spent.
    fn charge(&mut self, units: u64) -> bool {
        self.work = self.work.saturating_add(units);
        !self.exhausted()
    }

    pub fn language(&self) -> &'l Language {
        self.lang
    }

    /// Number of interned configurations (for memory limits).
    pub fn size(&self) -> usize {
        self.nodes.len()
    }

    fn cons(&mut self, frame: Frame, tail: Conf) -> Conf {
        if tail == FAILED {
            return FAILED;
        }
        let node = Node { frame, tail };
        if let Some(c) = self.index.get(&node) {
            return *c;
        }
        let c = self.nodes.len() as Conf;
        assert!(c < SINGLE, "more configurations than branch sets can name");
        let runs = match &node.frame {
            Frame::Run(_) => true,
            Frame::Par(bs) => {
                // Some combination has a running branch and every other branch running or
                // ended: every branch has a member running or ended, one has one running.
                bs.iter().all(|b| {
                    let f = self.flags(*b);
                    f.running || f.succeeded || f.failed
                }) && bs.iter().any(|b| self.flags(*b).running)
            }
            _ => false,
        };
        if self.distances.is_some() {
            let r = self.remaining_of(&node);
            self.remaining.push(r);
        }
        self.nodes.push(Some(node.clone()));
        self.runs.push(runs);
        self.index.insert(node, c);
        c
    }

    fn node(&self, c: Conf) -> Option<&Node> {
        self.nodes[c as usize].as_ref()
    }

    fn push_alt(&mut self, alt: u32, tail: Conf) -> Conf {
        if self.lang.alts[alt as usize].is_empty() {
            tail
        } else {
            self.cons(Frame::Rest { alt, pos: 0 }, tail)
        }
    }

    /// The head-normal configurations of the main symbol before any event.
    pub fn initial(&mut self) -> Vec<Conf> {
        let c = self.push_alt(self.lang.main_alt, EMPTY);
        let mut out = Vec::new();
        self.close(c, &mut out);
        out
    }

    /// Expand `c` by leftmost derivation until each result waits for an
    /// event (or is `EMPTY` / `FAILED`); append the results to `out`.
    /// `out` ends sorted and without duplicates.
    pub fn close(&mut self, c: Conf, out: &mut Vec<Conf>) {
        let mut seen = self.spare_seen.pop().unwrap_or_default();
        self.close_into(c, out, &mut seen);
        seen.clear();
        self.spare_seen.push(seen);
        // Results are collected with duplicates and deduplicated once: a closure can
        // have thousands of results, and checking each push against them was quadratic.
        out.sort_unstable();
        out.dedup();
    }

    fn spare(&mut self) -> Vec<Conf> {
        self.spare_confs.pop().unwrap_or_default()
    }

    fn give_back(&mut self, mut v: Vec<Conf>) {
        v.clear();
        self.spare_confs.push(v);
    }

    fn close_into(&mut self, c: Conf, out: &mut Vec<Conf>, seen: &mut Seen) {
        // Derivation loops that reach no servo are rejected by the analyser;
        // `seen` only keeps a bad grammar from hanging this function.
        if !self.charge(1) || !seen.insert(c) {
            return;
        }
        let Some(node) = self.node(c).cloned() else {
            out.push(c);
            return;
        };
        match node.frame {
            Frame::Rest { alt, pos } => {
                let elems = &self.lang.alts[alt as usize];
                let elem = elems[pos as usize].clone();
                let rest = if (pos as usize) + 1 < elems.len() {
                    self.cons(Frame::Rest { alt, pos: pos + 1 }, node.tail)
                } else {
                    node.tail
                };
                match elem {
                    Elem::Nt(n) => {
                        let s = self.cons(Frame::Sym(n), rest);
                        self.close_into(s, out, seen);
                    }
                    Elem::Servo(t) => {
                        let s = self.cons(Frame::Start(t), rest);
                        out.push(s);
                    }
                    Elem::Cond {
                        yes,
                        no,
                        body,
                        else_body,
                    } => {
                        let s = self.cons(
                            Frame::Cond {
                                yes,
                                no,
                                body,
                                else_body,
                            },
                            rest,
                        );
                        out.push(s);
                    }
                    Elem::Par(branches) => {
                        let mut results = Vec::new();
                        self.start_par(&branches, rest, &mut results);
                        for r in results {
                            self.close_into(r, out, seen);
                        }
                    }
                }
            }
            Frame::Sym(n) => {
                let alts = self.lang.nts[n as usize].clone();
                for a in alts {
                    let s = self.push_alt(a, node.tail);
                    self.close_into(s, out, seen);
                }
            }
            _ => out.push(c),
        }
    }

    /// Every head-normal configuration reached from `c` by the event `e`, appended to
    /// `out`, which may then hold duplicates: callers stepping a set deduplicate once.
    pub fn step(&mut self, c: Conf, e: Label, out: &mut Vec<Conf>) {
        if !self.charge(1) {
            return;
        }
        if !self.remember_steps {
            self.step_uncached(c, e, out);
            return;
        }
        if let Some(done) = self.stepped.get(&(c, e)) {
            out.extend_from_slice(done);
            return;
        }
        let from = out.len();
        self.step_uncached(c, e, out);
        if !self.exhausted() {
            let mut done = out[from..].to_vec();
            done.sort_unstable();
            done.dedup();
            self.stepped.insert((c, e), done.into_boxed_slice());
        }
    }

    fn step_uncached(&mut self, c: Conf, e: Label, out: &mut Vec<Conf>) {
        let Some(node) = self.node(c).cloned() else {
            return;
        };
        let lang = self.lang;
        // An enclosing composite's invariant may break whenever something runs.
        if let Some(t) = lang.label_task(e)
            && lang.tasks[t as usize].broken == e
            && lang.tasks[t as usize].composite.is_some()
            && self.encloses(c, t)
            && self.running(c)
        {
            out.push(FAILED);
        }
        let mut next = self.spare();
        match node.frame {
            Frame::Start(t) if lang.tasks[t as usize].start == e => {
                match lang.tasks[t as usize].composite {
                    Some(start) => {
                        let end = self.cons(Frame::CompEnd(t), node.tail);
                        next.push(self.cons(Frame::Sym(start), end));
                    }
                    None => next.push(self.cons(Frame::Run(t), node.tail)),
                }
            }
            Frame::Run(t) => {
                let tl = &lang.tasks[t as usize];
                if tl.goal == e {
                    next.push(node.tail);
                }
                if tl.broken == e {
                    next.push(FAILED);
                }
            }
            Frame::Cond {
                yes,
                no,
                body,
                else_body,
            } => {
                if yes == e {
                    next.push(self.push_alt(body, node.tail));
                }
                if no == e {
                    next.push(match else_body {
                        Some(b) => self.push_alt(b, node.tail),
                        None => node.tail,
                    });
                }
            }
            Frame::CompEnd(t) => {
                let tl = &lang.tasks[t as usize];
                if tl.goal == e {
                    next.push(node.tail);
                }
                if tl.goal_failed == e {
                    next.push(FAILED);
                }
            }
            Frame::Par(branches) => {
                // The event moves one branch: each branch in turn, every member of its set.
                for (i, b) in branches.iter().enumerate() {
                    if i > 0 && branches[i - 1] == *b {
                        // The same set as the branch before: the same results.
                        continue;
                    }
                    let mut moved = self.spare();
                    for k in 0..self.member_count(*b) {
                        let m = self.member(*b, k);
                        if m != EMPTY && m != FAILED {
                            self.step(m, e, &mut moved);
                        }
                    }
                    if !moved.is_empty() {
                        moved.sort_unstable();
                        moved.dedup();
                        let mut nb = branches.to_vec();
                        nb[i] = self.branch_set(&moved);
                        self.finish_par(nb, node.tail, &mut next);
                    }
                    self.give_back(moved);
                }
            }
            _ => {}
        }
        next.sort_unstable();
        next.dedup();
        let mut closed = self.spare();
        for &n in &next {
            closed.clear();
            self.close(n, &mut closed);
            out.extend_from_slice(&closed);
        }
        self.give_back(closed);
        self.give_back(next);
    }

    /// Whether composite task `t` encloses the running part of `c`.
    fn encloses(&self, mut c: Conf, t: u32) -> bool {
        while let Some(node) = self.node(c) {
            if node.frame == Frame::CompEnd(t) {
                return true;
            }
            c = node.tail;
        }
        false
    }

    /// Whether time can pass in `c`: a primitive servo runs, and every
    /// parallel branch is running or has ended (spec: R(α)).
    pub fn running(&self, c: Conf) -> bool {
        self.runs[c as usize]
    }

    /// The outcome if the word ends in configuration `c`.
    pub fn accepts(&self, c: Conf) -> Option<Outcome> {
        match c {
            EMPTY => Some(Outcome::Success),
            FAILED => Some(Outcome::Failure),
            _ if self.running(c) => Some(Outcome::Nonterminating),
            _ => None,
        }
    }

    /// A configuration written out, for measuring and debugging: frames from the top of
    /// the stack down, `|` between branches of a parallel string.
    pub fn describe(&self, c: Conf) -> String {
        let lang = self.lang;
        let mut out = Vec::new();
        let mut cur = c;
        loop {
            match cur {
                EMPTY => break,
                FAILED => {
                    out.push("FAILED".to_string());
                    break;
                }
                _ => {}
            }
            let Some(node) = self.node(cur) else { break };
            out.push(match &node.frame {
                Frame::Rest { alt, pos } => format!("rest{alt}.{pos}"),
                Frame::Sym(n) => format!("n{n}"),
                Frame::Start(t) => format!("start {}", lang.name(lang.tasks[*t as usize].start)),
                Frame::Run(t) => format!("run {}", lang.name(lang.tasks[*t as usize].start)),
                Frame::Cond { yes, .. } => format!("cond {}", lang.name(*yes)),
                Frame::CompEnd(t) => format!("end {}", lang.name(lang.tasks[*t as usize].start)),
                Frame::Par(bs) => format!(
                    "({})",
                    bs.iter()
                        .map(|b| {
                            let members = self.members(*b);
                            let members: Vec<_> =
                                members.iter().map(|m| self.describe(*m)).collect();
                            format!("{{{}}}", members.join(", "))
                        })
                        .collect::<Vec<_>>()
                        .join(" | ")
                ),
            });
            cur = node.tail;
        }
        if out.is_empty() {
            "EMPTY".into()
        } else {
            out.join("; ")
        }
    }

    /// The events `c` can take next.
    pub fn expected(&self, c: Conf, out: &mut Vec<Label>) {
        let Some(node) = self.node(c) else {
            return;
        };
        let lang = self.lang;
        match &node.frame {
            Frame::Start(t) => push_unique(out, lang.tasks[*t as usize].start),
            Frame::Run(t) => {
                push_unique(out, lang.tasks[*t as usize].broken);
                push_unique(out, lang.tasks[*t as usize].goal);
            }
            Frame::Cond { yes, no, .. } => {
                push_unique(out, *no);
                push_unique(out, *yes);
            }
            Frame::CompEnd(t) => {
                push_unique(out, lang.tasks[*t as usize].goal_failed);
                push_unique(out, lang.tasks[*t as usize].goal);
            }
            Frame::Par(bs) => {
                for b in bs.iter() {
                    if b & SINGLE != 0 {
                        self.expected(b & !SINGLE, out);
                        continue;
                    }
                    for l in self.branch_expected(*b).iter() {
                        push_unique(out, *l);
                    }
                }
            }
            Frame::Rest { .. } | Frame::Sym(_) => {}
        }
        if self.running(c) {
            let mut cur = node.tail;
            while let Some(n) = self.node(cur) {
                if let Frame::CompEnd(t) = n.frame {
                    push_unique(out, lang.tasks[t as usize].broken);
                }
                cur = n.tail;
            }
        }
    }
}

fn push_unique<T: PartialEq>(v: &mut Vec<T>, x: T) {
    if !v.contains(&x) {
        v.push(x);
    }
}
