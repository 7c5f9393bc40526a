//! The static check, before a run, that parallel branches never command the
//! same actuator axes (spec Section 4).

use crate::vocab::{AXIS_NAMES, Actuator, Plans};
use std::collections::BTreeSet;
use taskgram_language::{Alt, Diagnostic, Element, Program, TaskKind};

/// What a piece of program may command, with one task responsible for each actuator.
type Claims = Vec<(Actuator, String)>;

pub fn check(program: &Program, plans: &Plans) -> Vec<Diagnostic> {
    let mut c = Checker {
        program,
        plans,
        visiting: vec![false; program.nonterminals.len()],
    };
    let mut diags = Vec::new();
    for nt in 0..program.nonterminals.len() {
        for alt in &program.nonterminals[nt].alts {
            c.parallels(alt, &mut diags);
        }
    }
    diags
}

struct Checker<'a> {
    program: &'a Program,
    plans: &'a Plans,
    visiting: Vec<bool>,
}

fn name(a: Actuator) -> String {
    match a {
        Actuator::Axis(i) => format!("axis {}", AXIS_NAMES[i as usize]),
        Actuator::Joints => "the arm's joints".into(),
        Actuator::Gripper => "the gripper".into(),
    }
}

impl Checker<'_> {
    fn parallels(&mut self, alt: &Alt, diags: &mut Vec<Diagnostic>) {
        for e in &alt.elements {
            match e {
                Element::Parallel(branches, span) => {
                    let claims: Vec<Claims> = branches.iter().map(|b| self.alt(b)).collect();
                    for i in 0..claims.len() {
                        for j in i + 1..claims.len() {
                            if let Some((a, ta, tb)) = claims[i].iter().find_map(|(a, ta)| {
                                claims[j]
                                    .iter()
                                    .find(|(b, _)| b == a)
                                    .map(|(_, tb)| (*a, ta.clone(), tb.clone()))
                            }) {
                                diags.push(
                                    Diagnostic::error(
                                        "E0350",
                                        *span,
                                        format!("parallel branches {} and {} both command {}", i + 1, j + 1, name(a)),
                                    )
                                    .with_label(format!("`{ta}` and `{tb}` could run at the same time"))
                                    .with_secondary(branches[i].span, format!("`{ta}` is in this branch"))
                                    .with_secondary(branches[j].span, format!("`{tb}` is in this branch"))
                                    .with_note("each actuator axis may be commanded by one branch only; split the axes between the strategies"),
                                );
                            }
                        }
                    }
                    for b in branches {
                        self.parallels(b, diags);
                    }
                }
                Element::Conditional {
                    body, else_body, ..
                } => {
                    self.parallels(body, diags);
                    if let Some(b) = else_body {
                        self.parallels(b, diags);
                    }
                }
                _ => {}
            }
        }
    }

    fn alt(&mut self, alt: &Alt) -> Claims {
        let mut out = Claims::new();
        for e in &alt.elements {
            let more = match e {
                Element::Nonterminal(n, _) => self.nonterminal(n.0 as usize),
                Element::Servo(t, _) => self.task(t.0 as usize),
                Element::Conditional {
                    body, else_body, ..
                } => {
                    let mut claims = self.alt(body);
                    if let Some(b) = else_body {
                        merge(&mut claims, self.alt(b));
                    }
                    claims
                }
                Element::Parallel(bs, _) => bs.iter().flat_map(|b| self.alt(b)).collect(),
            };
            merge(&mut out, more);
        }
        out
    }

    fn task(&mut self, t: usize) -> Claims {
        let task = &self.program.tasks[t];
        match &task.kind {
            TaskKind::Composite(g) => {
                let start = self.program.grammar(*g).start.0 as usize;
                self.nonterminal(start)
            }
            _ => match &self.plans.tasks[t].strategy {
                Some(s) => s
                    .actuators()
                    .into_iter()
                    .map(|a| (a, task.name.clone()))
                    .collect(),
                None => Claims::new(),
            },
        }
    }

    fn nonterminal(&mut self, n: usize) -> Claims {
        // Recursion adds nothing new to what a nonterminal may command.
        // (No memo: a result computed inside a cycle would be partial.)
        if std::mem::replace(&mut self.visiting[n], true) {
            return Claims::new();
        }
        let mut out = Claims::new();
        let alts = self.program.nonterminals[n].alts.clone();
        for a in &alts {
            let more = self.alt(a);
            merge(&mut out, more);
        }
        self.visiting[n] = false;
        out
    }
}

fn merge(out: &mut Claims, more: Claims) {
    let have: BTreeSet<Actuator> = out.iter().map(|(a, _)| *a).collect();
    out.extend(more.into_iter().filter(|(a, _)| !have.contains(a)));
}
