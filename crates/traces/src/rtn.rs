//! A program as a Recursive Transition Network (the paper's Section 4 names RTNs as
//! the natural picture of task hierarchies): one network per nonterminal and per
//! composite task, plain data for writers to draw (`rtn::dot`, `rtn::mermaid`) and
//! for a recording to show with the active node highlighted (`rtn::layout` places the
//! nodes for it).
//!
//! Each network has an entry state and an exit state (its return); every
//! alternative of a nonterminal is a path from the entry to the exit, one piece per
//! grammar symbol:
//!
//! - `C_t` of a primitive (or abstract) task is a *servo box* with two exits: its
//!   goal `G_t` on to the rest of the alternative, its invariant `¬I_t` to a
//!   failure node (failure ends the trace, spec Section 3, departure 1);
//! - `(σ ◇ β else γ)` is a fork on the condition: `σ` into `β`, `¬σ` into `γ`, or on
//!   to the rest when there is no `else`;
//! - `(β1, …, βn)` is a fork into the branches and a join after them;
//! - a nonterminal `A` and `C_T` of a composite task `T` are *calls* into their
//!   network, which returns at its exit. The network of `T` calls its grammar's start
//!   symbol and leaves by `G_T` (on), `¬G_T` (failure) or, at any time inside, `¬I_T`
//!   (failure).
//!
//! Outcome points ([`crate::points`]) are marked where they happen: `success` on the
//! exit of the main network, `¬I_t` / `¬G_T` on the failure nodes, `C_t` (never ends)
//! on the servo boxes, `¬σ` on the edges of the conditionals that can end a trace.
//! Points and events that a constant predicate rules out are marked impossible.
//!
//! Node ids are paths built from names and positions in the source, such as
//! `T/t1/a0/e1` (grammar `T`, nonterminal `t1`, first alternative, second element),
//! so they are deterministic and stay the same when unrelated productions change.

mod build;
pub mod dot;
pub mod layout;
pub mod mermaid;

use crate::Analysis;
use crate::lang::Label;
use crate::points::OutcomePoint;
use taskgram_language::{NtId, Program, Span, TaskId};

/// Index of a node in [`Rtn::nodes`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeIx(pub usize);

/// Index of a network in [`Rtn::networks`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NetworkIx(pub usize);

/// A program's Recursive Transition Network.
#[derive(Debug, Clone, PartialEq)]
pub struct Rtn {
    /// The main symbol's name (`main`, or the only grammar).
    pub main_name: String,
    /// The main network first, then composite tasks' networks in task order, then
    /// nonterminals' networks by grammar, each grammar's in order of definition.
    pub networks: Vec<Network>,
    pub nodes: Vec<Node>,
    pub edges: Vec<Edge>,
    /// Every outcome point of the program, as the analysis lists them.
    pub points: Vec<PointMark>,
}

/// One network: a nonterminal's alternatives, or a composite task's grammar call.
#[derive(Debug, Clone, PartialEq)]
pub struct Network {
    /// Stable: `GRAMMAR/NONTERMINAL`, `task/TASK`, or `main` (a primitive main task).
    pub id: String,
    pub kind: NetworkKind,
    /// Whether the program starts here.
    pub main: bool,
    pub entry: NodeIx,
    pub exit: NodeIx,
}

#[derive(Debug, Clone, PartialEq)]
pub enum NetworkKind {
    /// A nonterminal of grammar `grammar`.
    Nonterminal {
        nt: NtId,
        name: String,
        grammar: String,
    },
    /// A composite task: `C_T`, its grammar, then `G_T` / `¬G_T` / `¬I_T`.
    CompositeTask {
        task: TaskId,
        name: String,
        grammar: String,
    },
    /// `main T` of a primitive task: the network of the one servo.
    MainServo { task: TaskId, name: String },
}

impl Network {
    /// The grammar it belongs to, for grouping (none for a task's network).
    pub fn grammar(&self) -> Option<&str> {
        match &self.kind {
            NetworkKind::Nonterminal { grammar, .. } => Some(grammar),
            _ => None,
        }
    }

    /// A title to draw it under: `t1`, `task insert`.
    pub fn title(&self) -> String {
        let base = match &self.kind {
            NetworkKind::Nonterminal { name, .. } => name.clone(),
            NetworkKind::CompositeTask { name, grammar, .. } => {
                format!("task {name} (grammar {grammar})")
            }
            NetworkKind::MainServo { name, .. } => format!("task {name}"),
        };
        if self.main {
            format!("{base} · main")
        } else {
            base
        }
    }
}

/// A state of a network, or a symbol's box in it.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Stable and deterministic (see the module docs); unique in the graph.
    pub id: String,
    pub network: NetworkIx,
    pub kind: NodeKind,
    /// The main text to draw: `C_P`, `t2`, `in_hole`.
    pub label: String,
    /// A second line: a servo's control strategy (`move_to`), a call's target grammar.
    pub detail: Option<String>,
    /// The grammar symbol in the source this node stands for.
    pub span: Option<Span>,
    /// The outcome point that happens at this node, when the program has it.
    pub point: Option<OutcomePoint>,
    /// `false` when a constant predicate rules the node out (a `¬I_t` of a task
    /// whose invariant is `true`).
    pub possible: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodeKind {
    /// Where a network starts.
    Entry,
    /// Where a network returns; the end of the program when it is the main network.
    Exit,
    /// `C_t` of a primitive or abstract task: runs until `G_t` or `¬I_t`.
    Servo { task: TaskId },
    /// `C_T` of a composite task: a call into the network of `T`.
    CallTask { task: TaskId },
    /// A nonterminal: a call into its network.
    CallNonterminal { nt: NtId },
    /// `(σ ◇ …)`: a fork on `σ` / `¬σ`.
    Condition { yes: Label, no: Label },
    /// Into the branches of a parallel string.
    Fork,
    /// After every branch of a parallel string.
    Join,
    /// The trace ends in failure here: `¬I_t` of `task`, or `¬G_T` when `goal` is set.
    Failure { task: TaskId, goal: bool },
}

/// A transition.
#[derive(Debug, Clone, PartialEq)]
pub struct Edge {
    pub from: NodeIx,
    pub to: NodeIx,
    pub kind: EdgeKind,
    /// The text: the event (`G_P`, `¬in_hole`), an alternative's number, or empty.
    pub label: String,
    /// The event of the trace this edge emits, if it emits one.
    pub event: Option<Label>,
    /// The outcome point a trace can end at by taking this edge (`¬σ` points).
    pub point: Option<OutcomePoint>,
    /// `false` when a constant predicate rules the event out.
    pub possible: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EdgeKind {
    /// Within a network.
    Flow,
    /// From a call to the entry of the network it calls (it returns at that exit).
    Call,
    /// `¬I_T` of a composite: it can break while anything inside runs.
    Interrupt,
}

/// An outcome point of the program, with whether a run can reach it.
#[derive(Debug, Clone, PartialEq)]
pub struct PointMark {
    pub point: OutcomePoint,
    /// As users write it: `success`, `¬I_P`, `C_P`.
    pub name: String,
    pub possible: bool,
}

impl Rtn {
    /// The network of a program, its outcome points from its analysis.
    pub fn new(program: &Program, analysis: &Analysis) -> Rtn {
        build::Builder::new(program, analysis).build()
    }

    pub fn node(&self, ix: NodeIx) -> &Node {
        &self.nodes[ix.0]
    }

    pub fn network(&self, ix: NetworkIx) -> &Network {
        &self.networks[ix.0]
    }

    /// The node with this id.
    pub fn find(&self, id: &str) -> Option<NodeIx> {
        self.nodes.iter().position(|n| n.id == id).map(NodeIx)
    }

    /// The nodes of a network, in the order they were made (entry and exit first).
    pub fn nodes_of(&self, net: NetworkIx) -> impl Iterator<Item = (NodeIx, &Node)> {
        self.nodes
            .iter()
            .enumerate()
            .filter(move |(_, n)| n.network == net)
            .map(|(i, n)| (NodeIx(i), n))
    }

    /// The servo boxes and task calls that stand for task `t` (where the program can
    /// be while `C_t` runs).
    pub fn nodes_of_task(&self, t: TaskId) -> impl Iterator<Item = NodeIx> + '_ {
        self.nodes.iter().enumerate().filter_map(move |(i, n)| {
            matches!(n.kind, NodeKind::Servo { task } | NodeKind::CallTask { task } if task == t)
                .then_some(NodeIx(i))
        })
    }

    /// The edges leaving a node.
    pub fn out_edges(&self, ix: NodeIx) -> impl Iterator<Item = &Edge> {
        self.edges.iter().filter(move |e| e.from == ix)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rtn(src: &str) -> Rtn {
        let (program, analysis) = crate::analyse_source(src).expect("program compiles");
        Rtn::new(&program, &analysis)
    }

    const FIG1: &str = "task P; task Q; task R;
        grammar T { start t1  t1 -> C_P t2  t2 -> C_Q t3  t3 -> C_R }";

    #[test]
    fn fig1_has_one_network_per_nonterminal_the_first_main() {
        let g = rtn(FIG1);
        let ids: Vec<&str> = g.networks.iter().map(|n| n.id.as_str()).collect();
        assert_eq!(ids, ["T/t1", "T/t2", "T/t3"]);
        assert!(g.networks[0].main);
        assert!(!g.networks[1].main && !g.networks[2].main);
    }

    #[test]
    fn a_servo_box_leaves_by_its_goal_and_fails_by_its_invariant() {
        let g = rtn(FIG1);
        let p = g.find("T/t1/a0/e0").expect("C_P's box");
        assert_eq!(g.node(p).label, "C_P");
        assert_eq!(g.node(p).point, Some(OutcomePoint::Nonterminating(0)));
        let out: Vec<(&str, NodeKind)> = g
            .out_edges(p)
            .map(|e| (e.label.as_str(), g.node(e.to).kind))
            .collect();
        assert_eq!(
            out,
            [
                (
                    "¬I_P",
                    NodeKind::Failure {
                        task: TaskId(0),
                        goal: false
                    }
                ),
                ("G_P", NodeKind::CallNonterminal { nt: NtId(1) }),
            ]
        );
        let fail = g.find("T/t1/a0/e0/not_I").expect("¬I_P's node");
        assert_eq!(g.node(fail).point, Some(OutcomePoint::InvariantBroken(0)));
    }

    #[test]
    fn calls_point_at_the_entry_of_their_network_and_success_is_the_main_exit() {
        let g = rtn(FIG1);
        let call = g.find("T/t1/a0/e1").expect("the call of t2");
        let target: Vec<&str> = g
            .out_edges(call)
            .filter(|e| e.kind == EdgeKind::Call)
            .map(|e| g.node(e.to).id.as_str())
            .collect();
        assert_eq!(target, ["T/t2/entry"]);
        let exits: Vec<Option<OutcomePoint>> =
            g.networks.iter().map(|n| g.node(n.exit).point).collect();
        assert_eq!(exits, [Some(OutcomePoint::Success), None, None]);
    }

    #[test]
    fn an_alternation_forks_at_the_entry_numbered_in_order() {
        let g = rtn("task a; task b; task c;
            grammar g { start s  s -> C_a t  t -> C_b | C_c }");
        let t = &g.networks[1];
        let out: Vec<(&str, &str)> = g
            .out_edges(t.entry)
            .map(|e| (e.label.as_str(), g.node(e.to).label.as_str()))
            .collect();
        assert_eq!(out, [("1", "C_b"), ("2", "C_c")]);
    }

    #[test]
    fn a_conditional_forks_on_sigma_and_not_sigma_and_marks_the_ending_point() {
        let g = rtn("task A; condition holding; grammar g { start s  s -> (holding <> C_A) }");
        let c = g.find("g/s/a0/e0").expect("the condition");
        let out: Vec<(&str, &str, Option<OutcomePoint>)> = g
            .out_edges(c)
            .map(|e| (e.label.as_str(), g.node(e.to).id.as_str(), e.point))
            .collect();
        assert_eq!(out.len(), 2);
        assert_eq!((out[0].0, out[0].1), ("holding", "g/s/a0/e0/then/e0"));
        assert_eq!((out[1].0, out[1].1), ("¬holding", "g/s/exit"));
        assert!(matches!(out[1].2, Some(OutcomePoint::CondFalse(_))));
    }

    #[test]
    fn a_parallel_string_forks_into_its_branches_and_joins() {
        let g = rtn("task A; task B; task C; grammar g { start s  s -> (C_A, C_B) C_C }");
        let fork = g.find("g/s/a0/e0").expect("fork");
        let join = g.find("g/s/a0/e0/join").expect("join");
        let branches: Vec<&str> = g
            .out_edges(fork)
            .map(|e| g.node(e.to).label.as_str())
            .collect();
        assert_eq!(branches, ["C_A", "C_B"]);
        let into_join: Vec<&str> = g
            .edges
            .iter()
            .filter(|e| e.to == join)
            .map(|e| e.label.as_str())
            .collect();
        assert_eq!(into_join, ["G_A", "G_B"]);
        let after: Vec<&str> = g
            .out_edges(join)
            .map(|e| g.node(e.to).label.as_str())
            .collect();
        assert_eq!(after, ["C_C"]);
    }

    #[test]
    fn a_composite_is_a_network_of_its_own_called_by_its_c_t() {
        let g = rtn("task A; task T { control grammar inner }
            grammar inner { start s  s -> C_A }
            grammar outer { start o  o -> C_T }
            main outer");
        let ids: Vec<&str> = g.networks.iter().map(|n| n.id.as_str()).collect();
        assert_eq!(ids, ["outer/o", "task/T", "inner/s"]);
        let call = g.find("outer/o/a0/e0").expect("C_T");
        assert_eq!(g.node(call).kind, NodeKind::CallTask { task: TaskId(1) });
        let into: Vec<&str> = g
            .out_edges(call)
            .map(|e| g.node(e.to).id.as_str())
            .collect();
        assert_eq!(into, ["task/T/entry", "outer/o/exit"]);
        let body = g.find("task/T/grammar").expect("T's grammar call");
        let exits: Vec<(&str, EdgeKind)> = g
            .out_edges(body)
            .map(|e| (e.label.as_str(), e.kind))
            .collect();
        assert_eq!(
            exits,
            [
                ("", EdgeKind::Call),
                ("G_T", EdgeKind::Flow),
                ("¬G_T", EdgeKind::Flow),
                ("¬I_T (while inside)", EdgeKind::Interrupt)
            ]
        );
    }

    #[test]
    fn a_constant_invariant_makes_its_failure_impossible() {
        let g = rtn("task A { invariant true } grammar g { start s  s -> C_A }");
        let fail = g.find("g/s/a0/e0/not_I").expect("¬I_A");
        assert!(!g.node(fail).possible);
        let edge = g.edges.iter().find(|e| e.to == fail).expect("edge");
        assert!(!edge.possible);
    }

    #[test]
    fn success_behind_a_goal_that_is_false_is_marked_impossible() {
        let g = rtn("task A { goal false } grammar g { start s  s -> C_A }");
        let exit = g.node(g.networks[0].exit);
        assert_eq!(exit.point, Some(OutcomePoint::Success));
        assert!(!exit.possible);
    }

    #[test]
    fn node_ids_are_unique_and_the_same_every_time() {
        let src = "task A; task B; condition c;
            grammar g { start s  s -> (C_A, (c <> C_B else s)) s | eps }";
        let a = rtn(src);
        let b = rtn(src);
        assert_eq!(a, b);
        let mut ids: Vec<&str> = a.nodes.iter().map(|n| n.id.as_str()).collect();
        ids.sort();
        ids.dedup();
        assert_eq!(ids.len(), a.nodes.len());
    }
}
