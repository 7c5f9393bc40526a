//! A formula compiled into a deterministic automaton over a program's events, built
//! lazily by formula progression (spec Section 7's semantics, one event at a time).
//!
//! The formula is first put in negation normal form (negation only on labels and
//! outcomes; the duals `release`, weak next and `trigger` take the place of negated
//! `until`, `next` and `since`) and hash-consed. Reading event `e_i` *progresses* a
//! future formula into an *obligation* on the rest of the trace: a monotone Boolean
//! combination of atoms "φ holds at the next position", strong (`next`, `eventually`,
//! `until`: a next position must exist) or weak (`always`, `release`, weak next), kept as
//! a minimal DNF, a canonical form, so that equal obligations share one id and the
//! states are finite.
//!
//! A past subformula P (`once`, `historically`, `since`, `trigger`) at position i is
//! carried forward as a valuation: the memory holds, for each P, the obligation on the
//! events after `e_i` under which P holds at i, computed from the memory at i−1 by the
//! operators' recurrences (`once φ` at i is φ at i or `once φ` at i−1, ...). For a
//! pure-past P it is just `true` or `false`; past operators over future ones (`once
//! eventually C_R`) give real obligations, and stay exact.
//!
//! The outcome is known only at the last event, so a state also holds, for each
//! outcome, the verdict on the trace read so far if it ended there with that outcome:
//! [`Automaton::accepts`] needs no look-ahead, and the empty trace is the initial state.

use crate::lang::{Label, Outcome};
use crate::ltl::Formula;
/// Lookups only: no iteration order reaches a result.
type FxHashMap<K, V> = std::collections::HashMap<K, V, rustc_hash::FxBuildHasher>;

type NodeId = u32;

/// A formula in negation normal form.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum Node {
    True,
    False,
    /// The event at this position is (`true`) / is not (`false`) this label.
    Label(Label, bool),
    /// This is (not) the last position of a trace with this outcome.
    Outcome(Outcome, bool),
    And(Box<[NodeId]>),
    Or(Box<[NodeId]>),
    Next(NodeId),
    WeakNext(NodeId),
    Always(NodeId),
    Eventually(NodeId),
    Until(NodeId, NodeId),
    /// `a release b`: b holds up to and including the first a, or forever.
    Release(NodeId, NodeId),
    Once(NodeId),
    Historically(NodeId),
    Since(NodeId, NodeId),
    /// `a trigger b`, the dual of `since`: b held at every earlier-or-equal position
    /// since the last a.
    Trigger(NodeId, NodeId),
}

/// An atom of an obligation: node `id` must hold at the next position; `strong` when a
/// next position must exist. Packed as `id * 2 + strong`.
type Atom = u32;
type ObId = u32;

/// The id of a state of the automaton.
pub type StateId = u32;

/// The automaton grew past [`MAX_STATES`] states or [`MAX_CLAUSES`] clauses in an
/// obligation: the formula's obligations do not stay small (formulas with many nested
/// temporal operators can need exponentially many).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error(
    "the property's automaton grew too large (past {MAX_STATES} states or {MAX_CLAUSES} clauses in one obligation); split it into smaller properties"
)]
pub struct TooLarge;

/// The automaton refuses to grow past this many states.
pub const MAX_STATES: usize = 1 << 20;

/// Nor past obligations of this many clauses: a conjunction multiplies its operands'
/// clauses (and keeping a DNF minimal is quadratic in them), so a formula made to blow up
/// could otherwise take all memory and time within one step.
pub const MAX_CLAUSES: usize = 1 << 12;

#[derive(Debug, Clone, PartialEq, Eq, Hash)]
struct Core {
    obligation: ObId,
    /// For each past node (in `past` order), the obligation under which it holds at the
    /// position just read.
    memory: Box<[ObId]>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct State {
    core: u32,
    /// Bit `o`: the trace read so far, ended here with outcome `o`, satisfies the
    /// formula.
    verdicts: u8,
}

/// A formula's deterministic automaton over one language's labels, built as far as it
/// is explored (each (state, event) pair is computed once).
#[derive(Debug)]
pub struct Automaton {
    nodes: Vec<Node>,
    node_index: FxHashMap<Node, NodeId>,
    root: NodeId,
    /// Past nodes in creation order (children before parents), and each one's index.
    past: Vec<NodeId>,
    past_index: FxHashMap<NodeId, usize>,
    obligations: Vec<Box<[Box<[Atom]>]>>,
    ob_index: FxHashMap<Box<[Box<[Atom]>]>, ObId>,
    cores: Vec<Core>,
    core_index: FxHashMap<Core, u32>,
    states: Vec<State>,
    state_index: FxHashMap<State, StateId>,
    transitions: FxHashMap<(StateId, Label), StateId>,
    initial: StateId,
    /// An obligation grew past [`MAX_CLAUSES`]: what was computed since is not to be used.
    overflow: bool,
}

const OB_FALSE: ObId = 0;
const OB_TRUE: ObId = 1;

fn bit(o: Outcome) -> u8 {
    match o {
        Outcome::Success => 1,
        Outcome::Failure => 2,
        Outcome::Nonterminating => 4,
    }
}

/// What the event being read looks like to a formula.
struct Event<'m> {
    label: Label,
    /// `Some(o)` when it is the last event of a trace with outcome `o`.
    last: Option<Outcome>,
    memory: &'m [ObId],
}

impl Automaton {
    pub fn new(formula: &Formula) -> Automaton {
        let mut a = Automaton {
            nodes: Vec::new(),
            node_index: FxHashMap::default(),
            root: 0,
            past: Vec::new(),
            past_index: FxHashMap::default(),
            obligations: Vec::new(),
            ob_index: FxHashMap::default(),
            cores: Vec::new(),
            core_index: FxHashMap::default(),
            states: Vec::new(),
            state_index: FxHashMap::default(),
            transitions: FxHashMap::default(),
            initial: 0,
            overflow: false,
        };
        let f = a.intern_ob(Vec::new());
        let t = a.intern_ob(vec![Box::new([])]);
        debug_assert_eq!((f, t), (OB_FALSE, OB_TRUE));
        a.root = a.nnf(formula, true);
        for (id, node) in a.nodes.iter().enumerate() {
            if matches!(
                node,
                Node::Once(_) | Node::Historically(_) | Node::Since(..) | Node::Trigger(..)
            ) {
                a.past_index.insert(id as NodeId, a.past.len());
                a.past.push(id as NodeId);
            }
        }
        // Before the first event: the root is to hold at the next position, and the
        // memory is each past operator's value before the trace (`once`, `since` false;
        // `historically`, `trigger` true).
        let memory: Box<[ObId]> = a
            .past
            .iter()
            .map(|&p| match a.nodes[p as usize] {
                Node::Historically(_) | Node::Trigger(..) => OB_TRUE,
                _ => OB_FALSE,
            })
            .collect();
        let obligation = a.intern_ob(vec![Box::new([a.root * 2 + 1])]);
        let core = a.intern_core(Core { obligation, memory });
        let empty = a.on_empty(a.root);
        let verdicts = if empty { 7 } else { 0 };
        a.initial = a.intern_state(State { core, verdicts });
        a
    }

    /// The state before any event: the empty trace.
    pub fn initial(&self) -> StateId {
        self.initial
    }

    /// Whether the trace that led to `s`, ended there with outcome `o`, satisfies the
    /// formula.
    pub fn accepts(&self, s: StateId, o: Outcome) -> bool {
        self.states[s as usize].verdicts & bit(o) != 0
    }

    /// States built so far.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// The state after one more event.
    pub fn step(&mut self, s: StateId, e: Label) -> Result<StateId, TooLarge> {
        if let Some(t) = self.transitions.get(&(s, e)) {
            return Ok(*t);
        }
        let core = self.states[s as usize].core;
        let next_core = {
            let (ob, memory) = self.advance(core, e, None);
            self.intern_core(Core {
                obligation: ob,
                memory,
            })
        };
        let mut verdicts = 0;
        for o in Outcome::ALL {
            let (ob, _) = self.advance(core, e, Some(o));
            if self.holds_at_end(ob) {
                verdicts |= bit(o);
            }
        }
        if self.overflow {
            return Err(TooLarge);
        }
        let t = self.intern_state(State {
            core: next_core,
            verdicts,
        });
        if self.states.len() > MAX_STATES {
            return Err(TooLarge);
        }
        self.transitions.insert((s, e), t);
        Ok(t)
    }

    /// Step through a whole trace from the initial state and give the verdict.
    pub fn run(&mut self, events: &[Label], outcome: Outcome) -> Result<bool, TooLarge> {
        let mut s = self.initial;
        for e in events {
            s = self.step(s, *e)?;
        }
        Ok(self.accepts(s, outcome))
    }

    /// Read `e` in core `core`: the obligation on what follows, and the new memory.
    fn advance(&mut self, core: u32, e: Label, last: Option<Outcome>) -> (ObId, Box<[ObId]>) {
        let Core { obligation, memory } = self.cores[core as usize].clone();
        // The memory at this position, past node by past node: each one's children are
        // earlier in `past` (or not past at all), so already known when it is computed.
        let mut now: Vec<ObId> = memory.to_vec();
        let mut cache = FxHashMap::default();
        for (i, &p) in self.past.clone().iter().enumerate() {
            let ev = Event {
                label: e,
                last,
                memory: &now,
            };
            // What the operator's value at the previous position requires of the events
            // from this one on, read through this event.
            let before = self.substitute(memory[i], &ev, &mut cache);
            let value = match self.nodes[p as usize].clone() {
                Node::Once(x) => {
                    let x = self.prog(x, &ev, &mut cache);
                    self.or(x, before)
                }
                Node::Historically(x) => {
                    let x = self.prog(x, &ev, &mut cache);
                    self.and(x, before)
                }
                Node::Since(a, b) => {
                    let b = self.prog(b, &ev, &mut cache);
                    let a = self.prog(a, &ev, &mut cache);
                    let ab = self.and(a, before);
                    self.or(b, ab)
                }
                Node::Trigger(a, b) => {
                    let b = self.prog(b, &ev, &mut cache);
                    let a = self.prog(a, &ev, &mut cache);
                    let ab = self.or(a, before);
                    self.and(b, ab)
                }
                _ => unreachable!("`past` holds past operators only"),
            };
            now[i] = value;
        }
        let ev = Event {
            label: e,
            last,
            memory: &now,
        };
        let ob = self.substitute(obligation, &ev, &mut cache);
        (ob, now.into_boxed_slice())
    }

    /// An obligation on the events from this one on, read through this event: every atom
    /// replaced by its node's progression.
    fn substitute(
        &mut self,
        ob: ObId,
        ev: &Event<'_>,
        cache: &mut FxHashMap<NodeId, ObId>,
    ) -> ObId {
        let clauses = self.obligations[ob as usize].clone();
        let mut acc = OB_FALSE;
        for clause in clauses.iter() {
            let mut c = OB_TRUE;
            for &atom in clause.iter() {
                let p = self.prog(atom / 2, ev, cache);
                c = self.and(c, p);
                if c == OB_FALSE {
                    break;
                }
            }
            acc = self.or(acc, c);
            if acc == OB_TRUE {
                break;
            }
        }
        acc
    }

    /// Progression: node `n` at the position of `ev`, as an obligation on the events after
    /// it. Cached per event (the memory differs between events).
    fn prog(&mut self, n: NodeId, ev: &Event<'_>, cache: &mut FxHashMap<NodeId, ObId>) -> ObId {
        if let Some(r) = cache.get(&n) {
            return *r;
        }
        let constant = |b: bool| if b { OB_TRUE } else { OB_FALSE };
        let r = match self.nodes[n as usize].clone() {
            Node::True => OB_TRUE,
            Node::False => OB_FALSE,
            Node::Label(l, positive) => constant((l == ev.label) == positive),
            Node::Outcome(o, positive) => constant((ev.last == Some(o)) == positive),
            Node::And(xs) => {
                let mut acc = OB_TRUE;
                for x in xs.iter() {
                    let p = self.prog(*x, ev, cache);
                    acc = self.and(acc, p);
                }
                acc
            }
            Node::Or(xs) => {
                let mut acc = OB_FALSE;
                for x in xs.iter() {
                    let p = self.prog(*x, ev, cache);
                    acc = self.or(acc, p);
                }
                acc
            }
            Node::Next(x) => self.atom(x, true),
            Node::WeakNext(x) => self.atom(x, false),
            Node::Always(x) => {
                let now = self.prog(x, ev, cache);
                let later = self.atom(n, false);
                self.and(now, later)
            }
            Node::Eventually(x) => {
                let now = self.prog(x, ev, cache);
                let later = self.atom(n, true);
                self.or(now, later)
            }
            Node::Until(a, b) => {
                let b = self.prog(b, ev, cache);
                let a = self.prog(a, ev, cache);
                let later = self.atom(n, true);
                let a_later = self.and(a, later);
                self.or(b, a_later)
            }
            Node::Release(a, b) => {
                let b = self.prog(b, ev, cache);
                let a = self.prog(a, ev, cache);
                let later = self.atom(n, false);
                let a_later = self.or(a, later);
                self.and(b, a_later)
            }
            Node::Once(_) | Node::Historically(_) | Node::Since(..) | Node::Trigger(..) => {
                ev.memory[self.past_index[&n]]
            }
        };
        cache.insert(n, r);
        r
    }

    /// Whether an obligation holds when no event follows: some clause has weak atoms only.
    fn holds_at_end(&self, ob: ObId) -> bool {
        self.obligations[ob as usize]
            .iter()
            .any(|c| c.iter().all(|a| a % 2 == 0))
    }

    /// A node on the empty trace (spec Section 7).
    fn on_empty(&self, n: NodeId) -> bool {
        match &self.nodes[n as usize] {
            Node::True => true,
            Node::False => false,
            Node::Label(_, positive) | Node::Outcome(_, positive) => !positive,
            Node::And(xs) => xs.iter().all(|x| self.on_empty(*x)),
            Node::Or(xs) => xs.iter().any(|x| self.on_empty(*x)),
            Node::Next(_) | Node::Eventually(_) | Node::Until(..) => false,
            Node::Once(_) | Node::Since(..) => false,
            Node::WeakNext(_) | Node::Always(_) | Node::Release(..) => true,
            Node::Historically(_) | Node::Trigger(..) => true,
        }
    }

    // ---- negation normal form ----

    fn node(&mut self, n: Node) -> NodeId {
        if let Some(id) = self.node_index.get(&n) {
            return *id;
        }
        let id = self.nodes.len() as NodeId;
        self.nodes.push(n.clone());
        self.node_index.insert(n, id);
        id
    }

    /// `f` (when `positive`) or `not f`, in negation normal form.
    fn nnf(&mut self, f: &Formula, positive: bool) -> NodeId {
        use Formula as F;
        match f {
            F::Const(b) => self.node(if *b == positive {
                Node::True
            } else {
                Node::False
            }),
            F::Outcome(o) => self.node(Node::Outcome(*o, positive)),
            F::Label(Some(l)) => self.node(Node::Label(*l, positive)),
            // A label never emitted holds nowhere.
            F::Label(None) => self.node(if positive { Node::False } else { Node::True }),
            F::Not(x) => self.nnf(x, !positive),
            F::And(a, b) | F::Or(a, b) => {
                let (a, b) = (self.nnf(a, positive), self.nnf(b, positive));
                let conj = matches!(f, F::And(..)) == positive;
                self.junction(conj, &[a, b])
            }
            F::Implies(a, b) => {
                // a -> b is (not a) or b; its negation a and not b.
                let (a, b) = (self.nnf(a, !positive), self.nnf(b, positive));
                self.junction(!positive, &[a, b])
            }
            F::Next(x) => {
                let x = self.nnf(x, positive);
                self.node(if positive {
                    Node::Next(x)
                } else {
                    Node::WeakNext(x)
                })
            }
            F::Always(x) | F::Eventually(x) => {
                let x = self.nnf(x, positive);
                let always = matches!(f, F::Always(_)) == positive;
                self.node(if always {
                    Node::Always(x)
                } else {
                    Node::Eventually(x)
                })
            }
            F::Once(x) | F::Historically(x) => {
                let x = self.nnf(x, positive);
                let once = matches!(f, F::Once(_)) == positive;
                self.node(if once {
                    Node::Once(x)
                } else {
                    Node::Historically(x)
                })
            }
            F::Until(a, b) => {
                let (a, b) = (self.nnf(a, positive), self.nnf(b, positive));
                self.node(if positive {
                    Node::Until(a, b)
                } else {
                    Node::Release(a, b)
                })
            }
            F::Since(a, b) => {
                let (a, b) = (self.nnf(a, positive), self.nnf(b, positive));
                self.node(if positive {
                    Node::Since(a, b)
                } else {
                    Node::Trigger(a, b)
                })
            }
        }
    }

    /// A conjunction (`conj`) or disjunction, flattened, sorted, without duplicates and
    /// with constants folded.
    fn junction(&mut self, conj: bool, parts: &[NodeId]) -> NodeId {
        let mut xs = Vec::new();
        for &p in parts {
            match &self.nodes[p as usize] {
                Node::And(ys) if conj => xs.extend(ys.iter().copied()),
                Node::Or(ys) if !conj => xs.extend(ys.iter().copied()),
                Node::True if conj => {}
                Node::False if !conj => {}
                Node::True => return p,
                Node::False => return p,
                _ => xs.push(p),
            }
        }
        xs.sort_unstable();
        xs.dedup();
        match xs.len() {
            0 => self.node(if conj { Node::True } else { Node::False }),
            1 => xs[0],
            _ => self.node(if conj {
                Node::And(xs.into_boxed_slice())
            } else {
                Node::Or(xs.into_boxed_slice())
            }),
        }
    }

    // ---- obligations: monotone DNF over atoms, minimal, interned ----

    fn intern_ob(&mut self, mut clauses: Vec<Box<[Atom]>>) -> ObId {
        clauses.sort_unstable();
        clauses.dedup();
        // Absorption: a clause that contains another is implied by it.
        let mut keep = vec![true; clauses.len()];
        for i in 0..clauses.len() {
            for j in 0..clauses.len() {
                if i != j && keep[j] && subset(&clauses[j], &clauses[i]) {
                    keep[i] = false;
                    break;
                }
            }
        }
        let clauses: Box<[Box<[Atom]>]> = clauses
            .into_iter()
            .zip(keep)
            .filter_map(|(c, k)| k.then_some(c))
            .collect();
        if let Some(id) = self.ob_index.get(&clauses) {
            return *id;
        }
        let id = self.obligations.len() as ObId;
        self.obligations.push(clauses.clone());
        self.ob_index.insert(clauses, id);
        id
    }

    /// "Node `n` holds at the next position" (`strong`: and there is one).
    fn atom(&mut self, n: NodeId, strong: bool) -> ObId {
        match (&self.nodes[n as usize], strong) {
            (Node::True, false) => OB_TRUE,
            (Node::False, true) => OB_FALSE,
            _ => self.intern_ob(vec![Box::new([n * 2 + u32::from(strong)])]),
        }
    }

    fn or(&mut self, a: ObId, b: ObId) -> ObId {
        if a == OB_TRUE || b == OB_TRUE {
            return OB_TRUE;
        }
        if a == OB_FALSE || a == b {
            return b;
        }
        if b == OB_FALSE {
            return a;
        }
        let (na, nb) = (
            self.obligations[a as usize].len(),
            self.obligations[b as usize].len(),
        );
        if self.overflow || na + nb > MAX_CLAUSES {
            self.overflow = true;
            return OB_TRUE;
        }
        let mut clauses = self.obligations[a as usize].to_vec();
        clauses.extend(self.obligations[b as usize].iter().cloned());
        self.intern_ob(clauses)
    }

    fn and(&mut self, a: ObId, b: ObId) -> ObId {
        if a == OB_FALSE || b == OB_FALSE {
            return OB_FALSE;
        }
        if a == OB_TRUE || a == b {
            return b;
        }
        if b == OB_TRUE {
            return a;
        }
        let (ca, cb) = (
            self.obligations[a as usize].clone(),
            self.obligations[b as usize].clone(),
        );
        if self.overflow || ca.len() * cb.len() > MAX_CLAUSES {
            self.overflow = true;
            return OB_FALSE;
        }
        let mut clauses = Vec::with_capacity(ca.len() * cb.len());
        for x in ca.iter() {
            for y in cb.iter() {
                let mut c: Vec<Atom> = x.iter().chain(y.iter()).copied().collect();
                c.sort_unstable();
                c.dedup();
                clauses.push(c.into_boxed_slice());
            }
        }
        self.intern_ob(clauses)
    }

    fn intern_core(&mut self, c: Core) -> u32 {
        if let Some(id) = self.core_index.get(&c) {
            return *id;
        }
        let id = self.cores.len() as u32;
        self.cores.push(c.clone());
        self.core_index.insert(c, id);
        id
    }

    fn intern_state(&mut self, s: State) -> StateId {
        if let Some(id) = self.state_index.get(&s) {
            return *id;
        }
        let id = self.states.len() as StateId;
        self.states.push(s);
        self.state_index.insert(s, id);
        id
    }
}

/// Whether sorted `a` is a subset of sorted `b`.
fn subset(a: &[Atom], b: &[Atom]) -> bool {
    let mut j = 0;
    for x in a {
        while j < b.len() && b[j] < *x {
            j += 1;
        }
        if j == b.len() || b[j] != *x {
            return false;
        }
        j += 1;
    }
    true
}
