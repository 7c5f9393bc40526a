//! The compiled form of a program's grammar that the trace machinery works
//! on: nonterminals and alternatives as indices, events as interned labels.

use std::collections::HashMap;
use std::fmt;
use taskgram_language::{self as tl, CondRef, Program, TaskKind};

/// An event label: `C_P`, `G_P`, `¬I_P`, `¬G_T`, `σ`, `¬σ`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Label(pub u32);

/// How a trace ends (spec Section 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Outcome {
    Success,
    Failure,
    Nonterminating,
}

impl Outcome {
    pub const ALL: [Outcome; 3] = [Outcome::Success, Outcome::Failure, Outcome::Nonterminating];

    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Success => "success",
            Outcome::Failure => "failure",
            Outcome::Nonterminating => "nonterminating",
        }
    }

    pub fn parse(s: &str) -> Option<Outcome> {
        Outcome::ALL.into_iter().find(|o| o.as_str() == s)
    }
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LabelKind {
    Start,
    Goal,
    InvariantBroken,
    GoalFailed,
    CondTrue,
    CondFalse,
}

#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Elem {
    Nt(u32),
    Servo(u32),
    /// `(σ <> β)`, or `(σ <> β else γ)` when `else_body` is the alternative γ.
    Cond {
        yes: Label,
        no: Label,
        body: u32,
        else_body: Option<u32>,
    },
    Par(Box<[u32]>),
}

#[derive(Debug, Clone)]
pub struct TaskLabels {
    pub start: Label,
    pub goal: Label,
    pub broken: Label,
    pub goal_failed: Label,
    /// The start nonterminal of a composite task's grammar.
    pub composite: Option<u32>,
}

/// A program's grammar, compiled.
#[derive(Debug, Clone)]
pub struct Language {
    pub alts: Vec<Vec<Elem>>,
    /// For each nonterminal (by `NtId`), its alternatives.
    pub nts: Vec<Vec<u32>>,
    pub tasks: Vec<TaskLabels>,
    names: Vec<String>,
    kinds: Vec<LabelKind>,
    /// For each label, the task it belongs to (start, goal, ¬I, ¬G labels).
    label_task: Vec<Option<u32>>,
    index: HashMap<String, Label>,
    /// Whether a label is `¬σ` of some conditional.
    cond_false: Vec<bool>,
    /// The main symbol as a one-element alternative.
    pub main_alt: u32,
    pub main_name: String,
}

impl Language {
    pub fn new(program: &Program) -> Language {
        let mut lang = Language {
            alts: Vec::new(),
            nts: vec![Vec::new(); program.nonterminals.len()],
            tasks: Vec::new(),
            names: Vec::new(),
            kinds: Vec::new(),
            label_task: Vec::new(),
            index: HashMap::new(),
            cond_false: Vec::new(),
            main_alt: 0,
            main_name: program.main_name().to_string(),
        };
        for (i, t) in program.tasks.iter().enumerate() {
            let i = Some(i as u32);
            let start = lang.intern(&format!("C_{}", t.name), LabelKind::Start, i);
            let goal = lang.intern(&format!("G_{}", t.name), LabelKind::Goal, i);
            let broken = lang.intern(&format!("¬I_{}", t.name), LabelKind::InvariantBroken, i);
            let goal_failed = lang.intern(&format!("¬G_{}", t.name), LabelKind::GoalFailed, i);
            let composite = match t.kind {
                TaskKind::Composite(g) => Some(program.grammar(g).start.0),
                _ => None,
            };
            lang.tasks.push(TaskLabels {
                start,
                goal,
                broken,
                goal_failed,
                composite,
            });
        }
        for (i, nt) in program.nonterminals.iter().enumerate() {
            let alts = nt.alts.iter().map(|a| lang.alt(program, a)).collect();
            lang.nts[i] = alts;
        }
        let main = match program.main {
            tl::Main::Grammar(g) => Elem::Nt(program.grammar(g).start.0),
            tl::Main::Task(t) => Elem::Servo(t.0),
        };
        lang.main_alt = lang.alts.len() as u32;
        lang.alts.push(vec![main]);
        lang
    }

    fn intern(&mut self, name: &str, kind: LabelKind, task: Option<u32>) -> Label {
        if let Some(l) = self.index.get(name) {
            return *l;
        }
        let l = Label(self.names.len() as u32);
        self.names.push(name.to_string());
        self.kinds.push(kind);
        self.label_task.push(task);
        self.cond_false.push(false);
        self.index.insert(name.to_string(), l);
        l
    }

    fn alt(&mut self, program: &Program, a: &tl::Alt) -> u32 {
        let elems = a
            .elements
            .iter()
            .map(|e| match e {
                tl::Element::Nonterminal(n, _) => Elem::Nt(n.0),
                tl::Element::Servo(t, _) => Elem::Servo(t.0),
                tl::Element::Conditional {
                    cond,
                    body,
                    else_body,
                    ..
                } => {
                    let name = program.cond_name(*cond);
                    let task = match cond {
                        CondRef::Named(_) => None,
                        CondRef::Goal(t) | CondRef::Invariant(t) => Some(t.0),
                    };
                    let yes = self.intern(&name, LabelKind::CondTrue, task);
                    let no = self.intern(&format!("¬{name}"), LabelKind::CondFalse, task);
                    self.cond_false[no.0 as usize] = true;
                    let body = self.alt(program, body);
                    let else_body = else_body.as_ref().map(|b| self.alt(program, b));
                    Elem::Cond {
                        yes,
                        no,
                        body,
                        else_body,
                    }
                }
                tl::Element::Parallel(branches, _) => {
                    Elem::Par(branches.iter().map(|b| self.alt(program, b)).collect())
                }
            })
            .collect();
        let id = self.alts.len() as u32;
        self.alts.push(elems);
        id
    }

    pub fn name(&self, l: Label) -> &str {
        &self.names[l.0 as usize]
    }

    /// The first kind a label was interned with. A condition on `G_t`
    /// shares its label with the goal event of `t`: the trace is a word and
    /// cannot tell them apart.
    pub fn kind(&self, l: Label) -> LabelKind {
        self.kinds[l.0 as usize]
    }

    pub fn label_task(&self, l: Label) -> Option<u32> {
        self.label_task[l.0 as usize]
    }

    pub fn label_count(&self) -> usize {
        self.names.len()
    }

    /// Look up an event as written by a user: `¬I_P`, `!I_P`, `not I_P`,
    /// `~I_P` all name the same event.
    pub fn label(&self, text: &str) -> Option<Label> {
        self.index.get(&normalize_event(text)).copied()
    }

    /// Whether a label is `¬σ` of some conditional of the program.
    pub fn is_cond_false(&self, l: Label) -> bool {
        self.cond_false.get(l.0 as usize).copied().unwrap_or(false)
    }
}

/// Canonical spelling of an event: negation always as `¬`.
pub fn normalize_event(text: &str) -> String {
    let t = text.trim();
    for prefix in ["¬", "!", "~", "not "] {
        if let Some(rest) = t.strip_prefix(prefix) {
            return format!("¬{}", rest.trim());
        }
    }
    t.to_string()
}
