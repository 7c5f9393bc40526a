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

pub mod dot;
pub mod layout;
pub mod mermaid;

use crate::lang::Label;
use crate::points::OutcomePoint;
use crate::{Analysis, Language};
use taskgram_language::{Alt, CondRef, Element, Main, NtId, Program, Span, TaskId, TaskKind};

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
        Builder::new(program, analysis).build()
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

/// Where the edges of a piece still go: on to whatever comes next.
#[derive(Debug, Clone)]
struct Dangling {
    from: NodeIx,
    label: String,
    event: Option<Label>,
    point: Option<OutcomePoint>,
    possible: bool,
}

impl Dangling {
    fn plain(from: NodeIx, label: impl Into<String>) -> Dangling {
        Dangling {
            from,
            label: label.into(),
            event: None,
            point: None,
            possible: true,
        }
    }
}

struct Builder<'a> {
    program: &'a Program,
    analysis: &'a Analysis,
    rtn: Rtn,
    /// The network of each nonterminal and of each composite task.
    nt_network: Vec<Option<NetworkIx>>,
    task_network: Vec<Option<NetworkIx>>,
}

impl<'a> Builder<'a> {
    fn new(program: &'a Program, analysis: &'a Analysis) -> Builder<'a> {
        let lang = &analysis.language;
        Builder {
            program,
            analysis,
            rtn: Rtn {
                main_name: lang.main_name.clone(),
                networks: Vec::new(),
                nodes: Vec::new(),
                edges: Vec::new(),
                points: analysis
                    .points
                    .iter()
                    .map(|p| PointMark {
                        point: *p,
                        name: p.name(lang),
                        possible: analysis.is_possible(*p),
                    })
                    .collect(),
            },
            nt_network: vec![None; program.nonterminals.len()],
            task_network: vec![None; program.tasks.len()],
        }
    }

    fn lang(&self) -> &'a Language {
        &self.analysis.language
    }

    fn build(mut self) -> Rtn {
        // Every network's entry and exit first, in their final order, so that calls
        // can point at networks not yet filled in (recursion, forward references).
        let main_task = match self.program.main {
            Main::Task(t) => Some(t),
            Main::Grammar(_) => None,
        };
        let main_nt = match self.program.main {
            Main::Grammar(g) => Some(self.program.grammar(g).start),
            Main::Task(_) => None,
        };
        if let Some(t) = main_task
            && !self.program.task(t).is_composite()
        {
            let name = self.program.task(t).name.clone();
            self.network(
                "main".into(),
                NetworkKind::MainServo { task: t, name },
                true,
            );
        }
        let composites: Vec<(TaskId, String, String)> = self
            .program
            .tasks
            .iter()
            .enumerate()
            .filter_map(|(i, t)| match t.kind {
                TaskKind::Composite(g) => Some((
                    TaskId(i as u32),
                    t.name.clone(),
                    self.program.grammar(g).name.clone(),
                )),
                _ => None,
            })
            .collect();
        let mut nts: Vec<(NtId, String, String)> = Vec::new();
        for g in &self.program.grammars {
            for nt in &g.nonterminals {
                nts.push((
                    *nt,
                    self.program.nonterminal(*nt).name.clone(),
                    g.name.clone(),
                ));
            }
        }
        let mut order: Vec<(bool, NetworkKind, String)> = Vec::new();
        for (task, name, grammar) in composites {
            let id = format!("task/{name}");
            let kind = NetworkKind::CompositeTask {
                task,
                name,
                grammar,
            };
            order.push((main_task == Some(task), kind, id));
        }
        for (nt, name, grammar) in nts {
            let id = format!("{grammar}/{name}");
            let kind = NetworkKind::Nonterminal { nt, name, grammar };
            order.push((main_nt == Some(nt), kind, id));
        }
        // The main network first; the rest keep program order.
        order.sort_by_key(|(main, _, _)| !*main);
        for (main, kind, id) in order {
            let ix = self.network(id, kind.clone(), main);
            match kind {
                NetworkKind::Nonterminal { nt, .. } => self.nt_network[nt.0 as usize] = Some(ix),
                NetworkKind::CompositeTask { task, .. } => {
                    self.task_network[task.0 as usize] = Some(ix)
                }
                NetworkKind::MainServo { .. } => {}
            }
        }
        for ix in 0..self.rtn.networks.len() {
            self.fill(NetworkIx(ix));
        }
        self.rtn
    }

    fn network(&mut self, id: String, kind: NetworkKind, main: bool) -> NetworkIx {
        let ix = NetworkIx(self.rtn.networks.len());
        let entry = self.node(ix, format!("{id}/entry"), NodeKind::Entry, String::new());
        let exit = self.node(ix, format!("{id}/exit"), NodeKind::Exit, String::new());
        if main && self.analysis.points.contains(&OutcomePoint::Success) {
            let n = &mut self.rtn.nodes[exit.0];
            n.point = Some(OutcomePoint::Success);
            n.label = "success".into();
            n.possible = self.analysis.is_possible(OutcomePoint::Success);
        }
        self.rtn.networks.push(Network {
            id,
            kind,
            main,
            entry,
            exit,
        });
        ix
    }

    fn node(&mut self, network: NetworkIx, id: String, kind: NodeKind, label: String) -> NodeIx {
        let ix = NodeIx(self.rtn.nodes.len());
        self.rtn.nodes.push(Node {
            id,
            network,
            kind,
            label,
            detail: None,
            span: None,
            point: None,
            possible: true,
        });
        ix
    }

    fn edge(&mut self, from: NodeIx, to: NodeIx, kind: EdgeKind, label: impl Into<String>) {
        self.rtn.edges.push(Edge {
            from,
            to,
            kind,
            label: label.into(),
            event: None,
            point: None,
            possible: true,
        });
    }

    fn connect(&mut self, pending: Vec<Dangling>, to: NodeIx) {
        for d in pending {
            self.rtn.edges.push(Edge {
                from: d.from,
                to,
                kind: EdgeKind::Flow,
                label: d.label,
                event: d.event,
                point: d.point,
                possible: d.possible,
            });
        }
    }

    fn is_dead(&self, l: Label) -> bool {
        self.analysis.dead.iter().any(|d| d.label == l)
    }

    /// The point, when the program has it.
    fn point(&self, p: OutcomePoint) -> Option<OutcomePoint> {
        self.analysis.points.contains(&p).then_some(p)
    }

    fn fill(&mut self, net: NetworkIx) {
        let Network {
            id,
            kind,
            entry,
            exit,
            ..
        } = self.rtn.networks[net.0].clone();
        match kind {
            NetworkKind::Nonterminal { nt, .. } => {
                let alts = &self.program.nonterminal(nt).alts;
                let many = alts.len() > 1;
                for (i, alt) in alts.iter().enumerate() {
                    let label = if many {
                        format!("{}", i + 1)
                    } else {
                        String::new()
                    };
                    let start = vec![Dangling::plain(entry, label)];
                    let end = self.alt(net, alt, &format!("{id}/a{i}"), start);
                    self.connect(end, exit);
                }
            }
            NetworkKind::MainServo { task, .. } => {
                let start = vec![Dangling::plain(entry, "")];
                let end = self.servo(net, task, None, &format!("{id}/servo"), start);
                self.connect(end, exit);
            }
            NetworkKind::CompositeTask { task, .. } => self.composite(net, task, &id, entry, exit),
        }
    }

    /// The network of composite `T`: a call of its grammar's start symbol, then
    /// `G_T`, `¬G_T`, and `¬I_T` at any time inside.
    fn composite(&mut self, net: NetworkIx, task: TaskId, id: &str, entry: NodeIx, exit: NodeIx) {
        let lang = self.lang();
        let labels = &lang.tasks[task.0 as usize];
        let t = self.program.task(task);
        let TaskKind::Composite(g) = t.kind else {
            return;
        };
        let grammar = self.program.grammar(g);
        let start = grammar.start;
        let body = self.node(
            net,
            format!("{id}/grammar"),
            NodeKind::CallNonterminal { nt: start },
            self.program.nonterminal(start).name.clone(),
        );
        self.rtn.nodes[body.0].detail = Some(format!("grammar {}", grammar.name));
        self.rtn.nodes[body.0].span = Some(grammar.span);
        self.edge(entry, body, EdgeKind::Flow, "");
        if let Some(callee) = self.nt_network[start.0 as usize] {
            let to = self.rtn.networks[callee.0].entry;
            self.edge(body, to, EdgeKind::Call, "");
        }
        let goal = Dangling {
            from: body,
            label: lang.name(labels.goal).to_string(),
            event: Some(labels.goal),
            point: None,
            possible: !self.is_dead(labels.goal),
        };
        self.connect(vec![goal], exit);
        for (goal, event) in [(true, labels.goal_failed), (false, labels.broken)] {
            let suffix = if goal { "not_G" } else { "not_I" };
            let fail = self.failure(net, task, goal, format!("{id}/{suffix}"));
            let kind = if goal {
                EdgeKind::Flow
            } else {
                EdgeKind::Interrupt
            };
            let label = if goal {
                lang.name(event).to_string()
            } else {
                format!("{} (while inside)", lang.name(event))
            };
            self.rtn.edges.push(Edge {
                from: body,
                to: fail,
                kind,
                label,
                event: Some(event),
                point: None,
                possible: !self.is_dead(event),
            });
        }
    }

    fn failure(&mut self, net: NetworkIx, task: TaskId, goal: bool, id: String) -> NodeIx {
        let point = if goal {
            OutcomePoint::GoalFailed(task.0)
        } else {
            OutcomePoint::InvariantBroken(task.0)
        };
        let ix = self.node(net, id, NodeKind::Failure { task, goal }, "failure".into());
        let labels = &self.lang().tasks[task.0 as usize];
        let event = if goal {
            labels.goal_failed
        } else {
            labels.broken
        };
        let n = &mut self.rtn.nodes[ix.0];
        n.point = self.analysis.points.contains(&point).then_some(point);
        // Impossible when its event is ruled out, or every trace to it is (`¬I_t`
        // after a goal that is `false`).
        n.possible = !self.analysis.dead.iter().any(|d| d.label == event)
            && self.analysis.is_possible(point);
        ix
    }

    fn alt(&mut self, net: NetworkIx, alt: &Alt, path: &str, from: Vec<Dangling>) -> Vec<Dangling> {
        if alt.elements.is_empty() {
            return from
                .into_iter()
                .map(|mut d| {
                    d.label = if d.label.is_empty() {
                        "ε".into()
                    } else {
                        format!("{}: ε", d.label)
                    };
                    d
                })
                .collect();
        }
        let mut pending = from;
        for (i, e) in alt.elements.iter().enumerate() {
            pending = self.element(net, e, &format!("{path}/e{i}"), pending);
        }
        pending
    }

    fn element(
        &mut self,
        net: NetworkIx,
        e: &Element,
        id: &str,
        from: Vec<Dangling>,
    ) -> Vec<Dangling> {
        match e {
            Element::Servo(t, span) if self.program.task(*t).is_composite() => {
                let task = self.program.task(*t);
                let label = self.lang().name(self.lang().tasks[t.0 as usize].start);
                let node = self.node(
                    net,
                    id.into(),
                    NodeKind::CallTask { task: *t },
                    label.into(),
                );
                if let TaskKind::Composite(g) = task.kind {
                    self.rtn.nodes[node.0].detail =
                        Some(format!("grammar {}", self.program.grammar(g).name));
                }
                self.rtn.nodes[node.0].span = Some(*span);
                self.connect(from, node);
                if let Some(callee) = self.task_network[t.0 as usize] {
                    let to = self.rtn.networks[callee.0].entry;
                    self.edge(node, to, EdgeKind::Call, "");
                }
                vec![Dangling::plain(node, "")]
            }
            Element::Servo(t, span) => self.servo(net, *t, Some(*span), id, from),
            Element::Nonterminal(nt, span) => {
                let name = self.program.nonterminal(*nt).name.clone();
                let node = self.node(net, id.into(), NodeKind::CallNonterminal { nt: *nt }, name);
                self.rtn.nodes[node.0].span = Some(*span);
                self.connect(from, node);
                if let Some(callee) = self.nt_network[nt.0 as usize] {
                    let to = self.rtn.networks[callee.0].entry;
                    self.edge(node, to, EdgeKind::Call, "");
                }
                vec![Dangling::plain(node, "")]
            }
            Element::Conditional {
                cond,
                body,
                else_body,
                span,
            } => {
                let lang = self.lang();
                let name = self.program.cond_name(*cond);
                let (Some(yes), Some(no)) = (lang.label(&name), lang.label(&format!("¬{name}")))
                else {
                    return from;
                };
                let node = self.node(
                    net,
                    id.into(),
                    NodeKind::Condition { yes, no },
                    name.clone(),
                );
                self.rtn.nodes[node.0].span = Some(*span);
                if let CondRef::Goal(_) | CondRef::Invariant(_) = cond {
                    self.rtn.nodes[node.0].detail = Some("condition".into());
                }
                self.connect(from, node);
                let then = vec![Dangling {
                    from: node,
                    label: name.clone(),
                    event: Some(yes),
                    point: None,
                    possible: !self.is_dead(yes),
                }];
                let mut out = self.alt(net, body, &format!("{id}/then"), then);
                let otherwise = vec![Dangling {
                    from: node,
                    label: lang.name(no).to_string(),
                    event: Some(no),
                    point: self.point(OutcomePoint::CondFalse(no)),
                    possible: !self.is_dead(no),
                }];
                match else_body {
                    Some(b) => out.extend(self.alt(net, b, &format!("{id}/else"), otherwise)),
                    None => out.extend(otherwise),
                }
                out
            }
            Element::Parallel(branches, span) => {
                let fork = self.node(net, id.into(), NodeKind::Fork, String::new());
                self.rtn.nodes[fork.0].span = Some(*span);
                self.connect(from, fork);
                let join = self.node(net, format!("{id}/join"), NodeKind::Join, String::new());
                for (i, b) in branches.iter().enumerate() {
                    let start = vec![Dangling::plain(fork, "")];
                    let end = self.alt(net, b, &format!("{id}/b{i}"), start);
                    self.connect(end, join);
                }
                vec![Dangling::plain(join, "")]
            }
        }
    }

    /// `C_t` of a primitive task: the box, its `¬I_t` exit to a failure node, and its
    /// `G_t` exit left dangling for what comes next.
    fn servo(
        &mut self,
        net: NetworkIx,
        t: TaskId,
        span: Option<Span>,
        id: &str,
        from: Vec<Dangling>,
    ) -> Vec<Dangling> {
        let lang = self.lang();
        let labels = &lang.tasks[t.0 as usize];
        let task = self.program.task(t);
        let node = self.node(
            net,
            id.into(),
            NodeKind::Servo { task: t },
            lang.name(labels.start).to_string(),
        );
        {
            let point = self.point(OutcomePoint::Nonterminating(t.0));
            let n = &mut self.rtn.nodes[node.0];
            n.span = span;
            n.point = point;
            if let TaskKind::Primitive(call) = &task.kind {
                n.detail = Some(call.name.text.clone());
            }
        }
        self.connect(from, node);
        let fail = self.failure(net, t, false, format!("{id}/not_I"));
        let broken = labels.broken;
        self.rtn.edges.push(Edge {
            from: node,
            to: fail,
            kind: EdgeKind::Flow,
            label: lang.name(broken).to_string(),
            event: Some(broken),
            point: None,
            possible: !self.is_dead(broken),
        });
        vec![Dangling {
            from: node,
            label: lang.name(labels.goal).to_string(),
            event: Some(labels.goal),
            point: None,
            possible: !self.is_dead(labels.goal),
        }]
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
