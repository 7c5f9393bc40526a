//! Name resolution: from the syntax tree to a [`Program`], with every error
//! about names reported at its place.

use crate::ast::{self, Control, FieldKind, Item, Level};
use crate::diagnostic::Diagnostic;
use crate::program::*;
use crate::span::Span;
use std::collections::HashMap;

/// Resolve a parsed file. Returns the program (whenever its structure could
/// be built, even with errors: references that did not resolve are left
/// out, so that later passes can still report what they find) and every
/// diagnostic found.
pub fn resolve(file: &ast::File) -> (Option<Program>, Vec<Diagnostic>) {
    let mut r = Resolver::default();
    r.declare(file);
    let program = r.build(file);
    (program, r.diags)
}

#[derive(Default)]
struct Resolver {
    diags: Vec<Diagnostic>,
    /// Inside a grammar whose productions did not all parse: an unknown
    /// nonterminal may just be one whose production was lost.
    quiet_unknown: bool,
    tasks: HashMap<String, TaskId>,
    conditions: HashMap<String, ConditionId>,
    grammars: HashMap<String, GrammarId>,
}

fn first_def(kind: &str, name: &str, first: Span, again: Span) -> Diagnostic {
    Diagnostic::error(
        "E0101",
        again,
        format!("{kind} `{name}` is defined more than once"),
    )
    .with_label("defined again here")
    .with_secondary(first, "first defined here")
}

impl Resolver {
    fn declare(&mut self, file: &ast::File) {
        let mut spans: HashMap<(&str, String), Span> = HashMap::new();
        for item in &file.items {
            let (kind, name) = match item {
                Item::Task(t) => ("task", &t.name),
                Item::Condition(c) => ("condition", &c.name),
                Item::Grammar(g) => ("grammar", &g.name),
                Item::Property(p) => ("property", &p.name),
                Item::Main(_) => continue,
            };
            if let Some(first) = spans.get(&(kind, name.text.clone())) {
                self.diags
                    .push(first_def(kind, &name.text, *first, name.span));
                continue;
            }
            spans.insert((kind, name.text.clone()), name.span);
            match item {
                Item::Task(_) => {
                    let id = TaskId(self.tasks.len() as u32);
                    self.tasks.insert(name.text.clone(), id);
                }
                Item::Condition(_) => {
                    let id = ConditionId(self.conditions.len() as u32);
                    self.conditions.insert(name.text.clone(), id);
                }
                Item::Grammar(_) => {
                    let id = GrammarId(self.grammars.len() as u32);
                    self.grammars.insert(name.text.clone(), id);
                }
                Item::Main(_) | Item::Property(_) => {}
            }
        }
        // A condition named like a task's goal or invariant would make `G_t` ambiguous.
        for item in &file.items {
            if let Item::Condition(c) = item
                && let Some(t) = task_of_predicate_name(&c.name.text)
                && self.tasks.contains_key(t)
            {
                self.diags.push(
                    Diagnostic::error(
                        "E0101",
                        c.name.span,
                        format!(
                            "condition `{}` has the name of task `{t}`'s predicate",
                            c.name.text
                        ),
                    )
                    .with_note("`G_t` and `I_t` already name the goal and invariant of task `t`"),
                );
            }
        }
    }

    fn build(&mut self, file: &ast::File) -> Option<Program> {
        let mut tasks = Vec::new();
        let mut conditions = Vec::new();
        let mut grammars = Vec::new();
        let mut nonterminals: Vec<Nonterminal> = Vec::new();
        let mut mains = Vec::new();
        let mut seen_task = std::collections::HashSet::new();
        let mut seen_cond = std::collections::HashSet::new();
        let mut seen_grammar = std::collections::HashSet::new();

        // Grammars first, so tasks can refer to them and nonterminal ids are known.
        let mut grammar_decls = Vec::new();
        for item in &file.items {
            if let Item::Grammar(g) = item
                && seen_grammar.insert(g.name.text.clone())
            {
                let gid = GrammarId(grammar_decls.len() as u32);
                let mut local: HashMap<String, NtId> = HashMap::new();
                let mut order = Vec::new();
                for p in &g.productions {
                    if !local.contains_key(&p.lhs.text) {
                        let id = NtId(nonterminals.len() as u32);
                        nonterminals.push(Nonterminal {
                            name: p.lhs.text.clone(),
                            grammar: gid,
                            span: p.lhs.span,
                            alts: Vec::new(),
                        });
                        local.insert(p.lhs.text.clone(), id);
                        order.push(id);
                    }
                }
                grammar_decls.push((g, local, order));
            }
        }

        for item in &file.items {
            match item {
                Item::Task(t) if seen_task.insert(t.name.text.clone()) => {
                    tasks.push(self.task(t));
                }
                Item::Condition(c) if seen_cond.insert(c.name.text.clone()) => {
                    conditions.push(Condition {
                        name: c.name.text.clone(),
                        span: c.name.span,
                        pred: c.pred.clone(),
                    });
                }
                Item::Main(m) => mains.push(m),
                _ => {}
            }
        }

        for (gid, (g, local, order)) in grammar_decls.iter().enumerate() {
            let start = match &g.start {
                Some(s) => match local.get(&s.text) {
                    Some(id) => Some(*id),
                    None if g.recovered => None,
                    None => {
                        self.diags.push(
                            Diagnostic::error(
                                "E0114",
                                s.span,
                                format!("start nonterminal `{}` has no production", s.text),
                            )
                            .with_label(format!(
                                "no `{} -> ...` in grammar `{}`",
                                s.text, g.name.text
                            )),
                        );
                        None
                    }
                },
                None => None,
            };
            for p in &g.productions {
                let id = local[&p.lhs.text];
                let alts: Vec<Alt> = p
                    .alts
                    .iter()
                    .map(|a| self.alt(a, local, &g.name.text))
                    .collect();
                nonterminals[id.0 as usize].alts.extend(alts);
            }
            grammars.push(Grammar {
                name: g.name.text.clone(),
                span: g.name.span,
                start: start.unwrap_or(NtId(u32::MAX)),
                nonterminals: order.clone(),
            });
            let _ = gid;
        }

        // With a bad `main` (already reported), analyse the first grammar so
        // that its errors are found in the same run.
        let main = self
            .main(file, &mains, &grammars)
            .or_else(|| (!grammars.is_empty()).then_some(Main::Grammar(GrammarId(0))));
        let mut program = Program {
            tasks,
            conditions,
            grammars,
            nonterminals,
            main: main?,
            properties: Vec::new(),
        };
        if program.grammars.iter().any(|g| g.start.0 == u32::MAX) {
            return None;
        }
        let labels = program.event_labels();
        let mut seen_property = std::collections::HashSet::new();
        for item in &file.items {
            if let Item::Property(p) = item
                && seen_property.insert(p.name.text.clone())
            {
                self.diags.extend(check_labels(&p.formula, &labels));
                program.properties.push(Property {
                    name: p.name.text.clone(),
                    span: p.name.span,
                    formula: p.formula.clone(),
                });
            }
        }
        Some(program)
    }

    fn main(
        &mut self,
        file: &ast::File,
        mains: &[&ast::MainDecl],
        grammars: &[Grammar],
    ) -> Option<Main> {
        if let Some(second) = mains.get(1) {
            self.diags.push(
                Diagnostic::error("E0103", second.span, "`main` is given more than once")
                    .with_secondary(mains[0].span, "first given here"),
            );
        }
        match mains.first() {
            Some(m) => {
                if let Some(g) = self.grammars.get(&m.name.text) {
                    Some(Main::Grammar(*g))
                } else if let Some(t) = self.tasks.get(&m.name.text) {
                    Some(Main::Task(*t))
                } else {
                    let mut d = Diagnostic::error(
                        "E0130",
                        m.name.span,
                        format!("`main {}` names no grammar or task", m.name.text),
                    );
                    let names = self
                        .grammars
                        .keys()
                        .chain(self.tasks.keys())
                        .map(String::as_str);
                    if let Some(s) = suggest(&m.name.text, names) {
                        d = d.with_note(format!("did you mean `{s}`?"));
                    }
                    self.diags.push(d);
                    None
                }
            }
            None if grammars.len() == 1 => Some(Main::Grammar(GrammarId(0))),
            None => {
                let span = file
                    .items
                    .first()
                    .map(|_| Span::new(0, 0))
                    .unwrap_or_default();
                let msg = if grammars.is_empty() {
                    "the program has no grammar and no `main`"
                } else {
                    "the program has several grammars and no `main`"
                };
                self.diags.push(
                    Diagnostic::error("E0131", span, msg)
                        .with_note("add `main NAME`, naming the grammar or task to run"),
                );
                None
            }
        }
    }

    fn task(&mut self, t: &ast::TaskDecl) -> Task {
        let mut control: Option<(&Control, Span)> = None;
        let mut goal = None;
        let mut invariant = None;
        let mut level = None;
        let mut timeout = None;
        let mut firsts: HashMap<&'static str, Span> = HashMap::new();
        for f in &t.fields {
            let key = match &f.kind {
                FieldKind::Control(_) => "control",
                FieldKind::Goal(_) => "goal",
                FieldKind::Invariant(_) => "invariant",
                FieldKind::Level(_) => "level",
                FieldKind::Timeout(_) => "timeout",
            };
            if let Some(first) = firsts.get(key) {
                self.diags.push(
                    Diagnostic::error(
                        "E0102",
                        f.keyword,
                        format!("task `{}` has more than one `{key}` field", t.name.text),
                    )
                    .with_secondary(*first, "first given here"),
                );
                continue;
            }
            firsts.insert(key, f.keyword);
            match &f.kind {
                FieldKind::Control(c) => control = Some((c, f.span)),
                FieldKind::Goal(p) => goal = Some(p.clone()),
                FieldKind::Invariant(p) => invariant = Some(p.clone()),
                FieldKind::Level(l) => level = Some(*l),
                FieldKind::Timeout(secs) => {
                    if !(secs.is_finite() && *secs > 0.0) {
                        self.diags.push(
                            Diagnostic::error(
                                "E0140",
                                f.span,
                                format!("timeout must be a positive number of seconds, not {secs}"),
                            )
                            .with_label("not a positive duration"),
                        );
                    }
                    timeout = Some(*secs);
                }
            }
        }
        let kind = match control {
            None => TaskKind::Abstract,
            Some((Control::Strategy(call), _)) => TaskKind::Primitive(call.clone()),
            Some((Control::Grammar(name), _)) => match self.grammars.get(&name.text) {
                Some(g) => TaskKind::Composite(*g),
                None => {
                    let mut d = Diagnostic::error(
                        "E0110",
                        name.span,
                        format!("unknown grammar `{}`", name.text),
                    )
                    .with_label("no grammar of this name");
                    if let Some(s) = suggest(&name.text, self.grammars.keys().map(String::as_str)) {
                        d = d.with_note(format!("did you mean `{s}`?"));
                    }
                    self.diags.push(d);
                    TaskKind::Abstract
                }
            },
        };
        let default_level = if matches!(kind, TaskKind::Composite(_)) {
            Level::Tactical
        } else {
            Level::Immediate
        };
        Task {
            name: t.name.text.clone(),
            span: t.name.span,
            kind,
            goal,
            invariant,
            level: level.unwrap_or(default_level),
            level_explicit: level.is_some(),
            timeout_secs: timeout,
        }
    }

    fn alt(&mut self, a: &ast::Alt, local: &HashMap<String, NtId>, grammar: &str) -> Alt {
        let elements = a
            .elements
            .iter()
            .filter_map(|e| self.element(e, local, grammar))
            .collect();
        Alt {
            elements,
            span: a.span,
        }
    }

    fn element(
        &mut self,
        e: &ast::Element,
        local: &HashMap<String, NtId>,
        grammar: &str,
    ) -> Option<Element> {
        match e {
            ast::Element::Name(n) => {
                if let Some(id) = local.get(&n.text) {
                    return Some(Element::Nonterminal(*id, n.span));
                }
                if let Some(task) = n.text.strip_prefix("C_") {
                    if let Some(t) = self.tasks.get(task) {
                        return Some(Element::Servo(*t, n.span));
                    }
                    let mut d = Diagnostic::error(
                        "E0112",
                        n.span,
                        format!("unknown task `{task}` in `{}`", n.text),
                    )
                    .with_label("no task of this name");
                    if let Some(s) = suggest(task, self.tasks.keys().map(String::as_str)) {
                        d = d.with_note(format!("did you mean `C_{s}`?"));
                    }
                    self.diags.push(d);
                    return None;
                }
                if self.predicate(&n.text).is_some() {
                    self.diags.push(misplaced_predicate(&n.text, n.span));
                    return None;
                }
                if self.quiet_unknown {
                    return None;
                }
                let mut d = Diagnostic::error(
                    "E0111",
                    n.span,
                    format!(
                        "unknown nonterminal `{}`: no production of grammar `{grammar}` defines it",
                        n.text
                    ),
                )
                .with_label("not defined in this grammar");
                if let Some(s) = suggest(&n.text, local.keys().map(String::as_str)) {
                    d = d.with_note(format!("did you mean `{s}`?"));
                }
                self.diags.push(d);
                None
            }
            ast::Element::Negated(n, span) => {
                self.diags
                    .push(misplaced_predicate(&format!("¬{}", n.text), *span));
                None
            }
            ast::Element::Parallel(branches, span) => Some(Element::Parallel(
                branches
                    .iter()
                    .map(|b| self.alt(b, local, grammar))
                    .collect(),
                *span,
            )),
            ast::Element::Conditional {
                cond,
                body,
                else_body,
                span,
            } => {
                let body = self.alt(body, local, grammar);
                let else_body = else_body.as_ref().map(|b| self.alt(b, local, grammar));
                match self.predicate(&cond.text) {
                    Some(c) => Some(Element::Conditional {
                        cond: c,
                        body,
                        else_body,
                        span: *span,
                    }),
                    None => {
                        let mut d = Diagnostic::error(
                            "E0113",
                            cond.span,
                            format!("unknown condition `{}`", cond.text),
                        )
                        .with_label("not a declared condition, nor `G_t` / `I_t` of a task")
                        .with_note(format!(
                            "declare it with `condition {};` or `condition {} = PREDICATE;`",
                            cond.text, cond.text
                        ));
                        if let Some(s) =
                            suggest(&cond.text, self.conditions.keys().map(String::as_str))
                        {
                            d = d.with_note(format!("did you mean `{s}`?"));
                        }
                        self.diags.push(d);
                        None
                    }
                }
            }
        }
    }

    /// A sensory predicate by name: a declared condition, `G_t` or `I_t`.
    fn predicate(&self, name: &str) -> Option<CondRef> {
        if let Some(c) = self.conditions.get(name) {
            return Some(CondRef::Named(*c));
        }
        if let Some(t) = name.strip_prefix("G_").and_then(|t| self.tasks.get(t)) {
            return Some(CondRef::Goal(*t));
        }
        if let Some(t) = name.strip_prefix("I_").and_then(|t| self.tasks.get(t)) {
            return Some(CondRef::Invariant(*t));
        }
        None
    }
}

/// Every label of a formula must be one the program can emit (`labels`, from
/// [`Program::event_labels`]): the errors, one per unknown label, with a hint.
pub fn check_labels(
    formula: &ast::Formula,
    labels: &std::collections::BTreeSet<String>,
) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for name in formula.labels() {
        if labels.contains(&name.text) {
            continue;
        }
        let mut d = Diagnostic::error(
            "E0150",
            name.span,
            format!("unknown event `{}` in a property", name.text),
        )
        .with_label("the program never emits this event");
        let bare = name.text.trim_start_matches('¬');
        let task_events = |t: &str| {
            format!("the events of task `{t}` are `C_{t}`, `G_{t}`, `¬I_{t}` and `¬G_{t}`")
        };
        if labels.contains(&format!("C_{bare}")) {
            d = d.with_note(task_events(bare));
        } else if let Some(t) = bare.strip_prefix("I_")
            && labels.contains(&format!("C_{t}"))
            && !name.text.starts_with('¬')
        {
            d = d.with_note(format!(
                "`I_{t}` is an event only where a conditional `(I_{t} <> β)` tests it; the invariant breaking is `¬I_{t}`"
            ));
        } else if let Some(s) = suggest(&name.text, labels.iter().map(String::as_str)) {
            d = d.with_note(format!("did you mean `{s}`?"));
        } else if ast::FORMULA_KEYWORDS
            .iter()
            .any(|k| name.text.eq_ignore_ascii_case(k))
        {
            d = d.with_note("formula keywords are written in lower case");
        }
        out.push(d);
    }
    out
}

fn task_of_predicate_name(name: &str) -> Option<&str> {
    name.strip_prefix("G_").or_else(|| name.strip_prefix("I_"))
}

fn misplaced_predicate(name: &str, span: Span) -> Diagnostic {
    Diagnostic::error(
        "E0120",
        span,
        format!("sensory predicate `{name}` stands alone in a production"),
    )
    .with_label("a predicate is not a control strategy")
    .with_note(format!(
        "in this version a predicate may appear only as the condition of `(σ <> β)`, e.g. `({} <> C_t)`",
        name.trim_start_matches('¬')
    ))
}

/// The closest name within a small edit distance, for "did you mean".
pub fn suggest<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Option<String> {
    let mut best: Option<(usize, &str)> = None;
    if name.chars().count() < 3 {
        return None;
    }
    for c in candidates {
        let d = edit_distance(name, c);
        let limit = (name.len().max(c.len()) / 3).max(1);
        if d <= limit && best.is_none_or(|(bd, bc)| (d, c) < (bd, bc)) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c.to_string())
}

fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut cur = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            cur[j] = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
        }
        prev = cur;
    }
    prev[b.len()]
}
