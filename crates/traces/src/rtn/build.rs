//! Building an [`Rtn`] from a program and its analysis: one network per nonterminal and per
//! composite task, a piece per grammar symbol (see the parent module for the shapes).

use super::{
    Edge, EdgeKind, Network, NetworkIx, NetworkKind, Node, NodeIx, NodeKind, PointMark, Rtn,
};
use crate::lang::Label;
use crate::points::OutcomePoint;
use crate::{Analysis, Language};
use taskgram_language::{Alt, CondRef, Element, Main, NtId, Program, Span, TaskId, TaskKind};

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

pub(super) struct Builder<'a> {
    program: &'a Program,
    analysis: &'a Analysis,
    rtn: Rtn,
    /// The network of each nonterminal and of each composite task.
    nt_network: Vec<Option<NetworkIx>>,
    task_network: Vec<Option<NetworkIx>>,
}

impl<'a> Builder<'a> {
    pub(super) fn new(program: &'a Program, analysis: &'a Analysis) -> Builder<'a> {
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

    pub(super) fn build(mut self) -> Rtn {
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
