//! Static analysis of a program's grammar: derivation loops that reach no
//! control strategy (errors), nonterminals that can never finish, unreachable
//! nonterminals and tasks, servos that can never start, level inversions
//! (warnings), whether the language is finite, and the outcome points.

use crate::lang::{Elem, Label, Language};
use std::collections::BTreeSet;
use taskgram_language::{Diagnostic, Element, Main, NtId, Program, Span, TaskKind};

/// Facts about the grammar that hold for every trace.
#[derive(Debug, Clone)]
pub struct Facts {
    /// ε ∈ S(A), per nonterminal.
    pub nullable: Vec<bool>,
    /// S(A) ≠ ∅, per nonterminal.
    pub productive: Vec<bool>,
    /// Nonterminals reachable from main by the grammar's references.
    pub referenced: Vec<bool>,
    /// Nonterminals that can be expanded in some member trace.
    pub live: Vec<bool>,
    /// Tasks whose `C_t` occurs in some member trace.
    pub startable: Vec<bool>,
    pub finite: bool,
    /// Labels that can be last in a successful trace of main.
    pub main_last: BTreeSet<Label>,
    pub main_nullable: bool,
    pub main_productive: bool,
}

/// The facts of the language in which the events marked in `dead` (by label) never
/// happen: what can still be reached when, say, a task whose goal is `false` never
/// succeeds. With no event marked, the facts of [`analyse`].
pub fn facts_avoiding(lang: &Language, dead: &[bool]) -> Facts {
    compute(lang, dead).1
}

fn compute<'l>(lang: &'l Language, dead: &'l [bool]) -> (Analyser<'l>, Facts, Vec<bool>) {
    let n = lang.nts.len();
    let mut a = Analyser {
        lang,
        dead,
        nullable: vec![false; n],
        productive: vec![false; n],
        last: vec![BTreeSet::new(); n],
    };
    a.fixpoints();
    // Reachability: syntactic (referenced) and semantic (live).
    let mut referenced = vec![false; n];
    let mut live = vec![false; n];
    let mut startable = vec![false; lang.tasks.len()];
    let mut used_task = vec![false; lang.tasks.len()];
    a.walk(lang.main_alt, false, &mut referenced, &mut used_task);
    a.walk(lang.main_alt, true, &mut live, &mut startable);
    let finite = !a.has_live_cycle(&live);
    let main_elem = &lang.alts[lang.main_alt as usize][0];
    let facts = Facts {
        main_last: a.elem_last(main_elem),
        main_nullable: a.elem_nullable(main_elem),
        main_productive: a.elem_productive(main_elem),
        nullable: a.nullable.clone(),
        productive: a.productive.clone(),
        referenced,
        live,
        startable,
        finite,
    };
    (a, facts, used_task)
}

/// Analyse a program; returns the facts and the diagnostics (errors for
/// derivation loops, warnings for the rest).
pub fn analyse(program: &Program, lang: &Language) -> (Facts, Vec<Diagnostic>) {
    let (a, facts, used_task) = compute(lang, &[]);
    let mut diags = Vec::new();
    loops(program, lang, &a, &mut diags);
    let Facts {
        referenced,
        live,
        startable,
        ..
    } = &facts;

    for (i, nt) in program.nonterminals.iter().enumerate() {
        if !referenced[i] {
            diags.push(
                Diagnostic::warning(
                    "W0203",
                    nt.span,
                    format!("nonterminal `{}` is unreachable", nt.name),
                )
                .with_label("not reachable from main"),
            );
        } else if !a.productive[i] && live[i] {
            diags.push(
                Diagnostic::warning(
                    "W0202",
                    nt.span,
                    format!("nonterminal `{}` can never finish", nt.name),
                )
                .with_label("no derivation of it succeeds")
                .with_note("every trace through it ends in failure or does not terminate"),
            );
        }
    }
    for (i, t) in program.tasks.iter().enumerate() {
        let is_main = program.main == Main::Task(taskgram_language::TaskId(i as u32));
        if !used_task[i] && !is_main {
            diags.push(
                Diagnostic::warning("W0204", t.span, format!("task `{}` is never used", t.name))
                    .with_label("no reachable production mentions `C_".to_string() + &t.name + "`"),
            );
        } else if used_task[i] && !startable[i] {
            diags.push(
                Diagnostic::warning("W0207", t.span, format!("`C_{}` can never start", t.name))
                    .with_label("what comes before it never succeeds"),
            );
        }
    }
    for (gi, g) in program.grammars.iter().enumerate() {
        let used = referenced.get(g.start.0 as usize).copied().unwrap_or(false);
        let by_task = program
            .tasks
            .iter()
            .any(|t| matches!(t.kind, TaskKind::Composite(x) if x.0 as usize == gi));
        if !used && !by_task {
            diags.push(
                Diagnostic::warning(
                    "W0206",
                    g.span,
                    format!("grammar `{}` is never used", g.name),
                )
                .with_label("neither main nor the grammar of a composite task"),
            );
        }
    }
    for (ci, c) in program.conditions.iter().enumerate() {
        let used = lang.label(&c.name).is_some_and(|_| {
            program.nonterminals.iter().any(|nt| {
                nt.alts
                    .iter()
                    .any(|al| alt_uses_condition(&al.elements, ci as u32))
            })
        });
        if !used {
            diags.push(
                Diagnostic::warning(
                    "W0205",
                    c.span,
                    format!("condition `{}` is never used", c.name),
                )
                .with_label("no conditional `(σ <> β)` tests it"),
            );
        }
    }
    levels(program, &mut diags);
    (facts, diags)
}

fn alt_uses_condition(elems: &[Element], cond: u32) -> bool {
    elems.iter().any(|e| match e {
        Element::Conditional {
            cond: c,
            body,
            else_body,
            ..
        } => {
            *c == taskgram_language::CondRef::Named(taskgram_language::ConditionId(cond))
                || alt_uses_condition(&body.elements, cond)
                || else_body
                    .as_ref()
                    .is_some_and(|b| alt_uses_condition(&b.elements, cond))
        }
        Element::Parallel(bs, _) => bs.iter().any(|b| alt_uses_condition(&b.elements, cond)),
        _ => false,
    })
}

struct Analyser<'l> {
    lang: &'l Language,
    /// Events (by label) that never happen; empty for the spec's language.
    dead: &'l [bool],
    nullable: Vec<bool>,
    productive: Vec<bool>,
    last: Vec<BTreeSet<Label>>,
}

impl Analyser<'_> {
    fn is_dead(&self, l: Label) -> bool {
        self.dead.get(l.0 as usize).copied().unwrap_or(false)
    }

    fn fixpoints(&mut self) {
        loop {
            let mut changed = false;
            // Later nonterminals are usually used by earlier ones: going
            // backwards converges in a few rounds instead of one per level.
            for nt in (0..self.lang.nts.len()).rev() {
                let alts = &self.lang.nts[nt];
                let nullable = alts.iter().any(|a| self.alt_nullable(*a));
                let productive = alts.iter().any(|a| self.alt_productive(*a));
                let mut last = BTreeSet::new();
                for a in alts {
                    last.extend(self.alt_last(*a));
                }
                if nullable != self.nullable[nt]
                    || productive != self.productive[nt]
                    || last != self.last[nt]
                {
                    changed = true;
                    self.nullable[nt] = nullable;
                    self.productive[nt] = productive;
                    self.last[nt] = last;
                }
            }
            if !changed {
                return;
            }
        }
    }

    fn alt_nullable(&self, a: u32) -> bool {
        self.lang.alts[a as usize]
            .iter()
            .all(|e| self.elem_nullable(e))
    }

    fn alt_productive(&self, a: u32) -> bool {
        self.lang.alts[a as usize]
            .iter()
            .all(|e| self.elem_productive(e))
    }

    fn elem_nullable(&self, e: &Elem) -> bool {
        match e {
            Elem::Nt(n) => self.nullable[*n as usize],
            Elem::Servo(_) | Elem::Cond { .. } => false,
            Elem::Par(bs) => bs.iter().all(|b| self.alt_nullable(*b)),
        }
    }

    fn elem_productive(&self, e: &Elem) -> bool {
        match e {
            Elem::Nt(n) => self.productive[*n as usize],
            Elem::Servo(t) => {
                let task = &self.lang.tasks[*t as usize];
                !self.is_dead(task.goal)
                    && match task.composite {
                        Some(start) => self.productive[start as usize],
                        None => true,
                    }
            }
            // Without an else branch `¬σ` alone succeeds.
            Elem::Cond {
                yes,
                no,
                body,
                else_body,
            } => {
                (!self.is_dead(*yes) && self.alt_productive(*body))
                    || (!self.is_dead(*no) && else_body.is_none_or(|b| self.alt_productive(b)))
            }
            Elem::Par(bs) => bs.iter().all(|b| self.alt_productive(*b)),
        }
    }

    /// Labels that can end a successful word of the alternative.
    fn alt_last(&self, a: u32) -> BTreeSet<Label> {
        let elems = &self.lang.alts[a as usize];
        let mut out = BTreeSet::new();
        if !elems.iter().all(|e| self.elem_productive(e)) {
            return out;
        }
        for e in elems.iter().rev() {
            out.extend(self.elem_last(e));
            if !self.elem_nullable(e) {
                break;
            }
        }
        out
    }

    fn elem_last(&self, e: &Elem) -> BTreeSet<Label> {
        let mut out = BTreeSet::new();
        match e {
            Elem::Nt(n) => out.extend(self.last[*n as usize].iter().copied()),
            Elem::Servo(t) => {
                if self.elem_productive(e) {
                    out.insert(self.lang.tasks[*t as usize].goal);
                }
            }
            Elem::Cond {
                yes,
                no,
                body,
                else_body,
            } => {
                if !self.is_dead(*no) {
                    match else_body {
                        None => {
                            out.insert(*no);
                        }
                        Some(b) if self.alt_productive(*b) => {
                            out.extend(self.alt_last(*b));
                            if self.alt_nullable(*b) {
                                out.insert(*no);
                            }
                        }
                        Some(_) => {}
                    }
                }
                if !self.is_dead(*yes) && self.alt_productive(*body) {
                    out.extend(self.alt_last(*body));
                    if self.alt_nullable(*body) {
                        out.insert(*yes);
                    }
                }
            }
            Elem::Par(bs) => {
                if bs.iter().all(|b| self.alt_productive(*b)) {
                    for b in bs.iter() {
                        out.extend(self.alt_last(*b));
                    }
                }
            }
        }
        out
    }

    /// Mark nonterminals (and tasks) reached from alternative `a`. With
    /// `semantic`, an element counts only when everything before it in its
    /// alternative can succeed, so that it occurs in some member trace.
    fn walk(&self, a: u32, semantic: bool, nts: &mut [bool], tasks: &mut [bool]) {
        let mut stack = vec![a];
        let mut seen_alt = vec![false; self.lang.alts.len()];
        while let Some(a) = stack.pop() {
            if std::mem::replace(&mut seen_alt[a as usize], true) {
                continue;
            }
            for e in &self.lang.alts[a as usize] {
                match e {
                    Elem::Nt(n) => {
                        if !nts[*n as usize] {
                            nts[*n as usize] = true;
                            stack.extend(self.lang.nts[*n as usize].iter().copied());
                        }
                    }
                    Elem::Servo(t) => {
                        tasks[*t as usize] = true;
                        if let Some(start) = self.lang.tasks[*t as usize].composite
                            && !nts[start as usize]
                        {
                            nts[start as usize] = true;
                            stack.extend(self.lang.nts[start as usize].iter().copied());
                        }
                    }
                    Elem::Cond {
                        yes,
                        no,
                        body,
                        else_body,
                    } => {
                        if !semantic || !self.is_dead(*yes) {
                            stack.push(*body);
                        }
                        if let Some(b) = else_body
                            && (!semantic || !self.is_dead(*no))
                        {
                            stack.push(*b);
                        }
                    }
                    Elem::Par(bs) => stack.extend(bs.iter().copied()),
                }
                if semantic && !self.elem_productive(e) {
                    break;
                }
            }
        }
    }

    /// Successors of a nonterminal in the live reference graph.
    fn successors(&self, nt: u32, out: &mut Vec<u32>) {
        let mut stack: Vec<u32> = self.lang.nts[nt as usize].clone();
        let mut seen = BTreeSet::new();
        while let Some(a) = stack.pop() {
            if !seen.insert(a) {
                continue;
            }
            for e in &self.lang.alts[a as usize] {
                match e {
                    Elem::Nt(n) => out.push(*n),
                    Elem::Servo(t) => {
                        if let Some(s) = self.lang.tasks[*t as usize].composite {
                            out.push(s);
                        }
                    }
                    Elem::Cond {
                        yes,
                        no,
                        body,
                        else_body,
                    } => {
                        if !self.is_dead(*yes) {
                            stack.push(*body);
                        }
                        if let Some(b) = else_body
                            && !self.is_dead(*no)
                        {
                            stack.push(*b);
                        }
                    }
                    Elem::Par(bs) => stack.extend(bs.iter().copied()),
                }
                if !self.elem_productive(e) {
                    break;
                }
            }
        }
    }

    /// A cycle among live nonterminals makes the language infinite: each
    /// round emits at least one event, since derivation loops without one
    /// are errors.
    fn has_live_cycle(&self, live: &[bool]) -> bool {
        let n = self.lang.nts.len();
        // 0 = unvisited, 1 = on stack, 2 = done
        let mut state = vec![0u8; n];
        for root in 0..n {
            if !live[root] || state[root] != 0 {
                continue;
            }
            let mut stack: Vec<(u32, Vec<u32>, usize)> = Vec::new();
            let mut succ = Vec::new();
            self.successors(root as u32, &mut succ);
            state[root] = 1;
            stack.push((root as u32, succ, 0));
            while let Some((node, succ, i)) = stack.last_mut() {
                if *i < succ.len() {
                    let next = succ[*i];
                    *i += 1;
                    match state[next as usize] {
                        1 => return true,
                        0 => {
                            state[next as usize] = 1;
                            let mut s = Vec::new();
                            self.successors(next, &mut s);
                            stack.push((next, s, 0));
                        }
                        _ => {}
                    }
                } else {
                    state[*node as usize] = 2;
                    stack.pop();
                }
            }
        }
        false
    }
}

/// Derivation loops that reach no control strategy: `A` can derive a string
/// starting with `A` (through nullable prefixes and the first positions of
/// parallel branches), so leftmost derivation would expand forever without
/// moving the robot.
fn loops(program: &Program, lang: &Language, a: &Analyser<'_>, diags: &mut Vec<Diagnostic>) {
    let n = lang.nts.len();
    // first[x] = nonterminals in a leftmost position of x's alternatives,
    // with the span of the reference.
    let mut first: Vec<Vec<(u32, Span)>> = vec![Vec::new(); n];
    for (i, nt) in program.nonterminals.iter().enumerate() {
        for alt in &nt.alts {
            first_positions(&alt.elements, a, &mut first[i]);
        }
    }
    // Find cycles with a DFS; report each cycle once, at its smallest member.
    let mut reported = BTreeSet::new();
    for root in 0..n {
        let mut path: Vec<(u32, Span)> = Vec::new();
        let mut on_path = vec![false; n];
        find_cycle(
            root as u32,
            &first,
            &mut path,
            &mut on_path,
            &mut vec![false; n],
            &mut |cycle| {
                let min = cycle.iter().map(|(x, _)| *x).min().unwrap_or(0);
                if reported.insert(min) {
                    let name = |x: u32| program.nonterminal(NtId(x)).name.clone();
                    let names: Vec<String> = cycle.iter().map(|(x, _)| name(*x)).collect();
                    let chain = format!("{} → {}", names.join(" → "), names[0]);
                    let next = |k: usize| names[(k + 1) % names.len()].clone();
                    let mut d = Diagnostic::error(
                    "E0201",
                    cycle[0].1,
                    format!("derivation loop reaches no control strategy: {chain}"),
                )
                .with_label(format!("`{}` starts with `{}` here", names[0], next(0)))
                .with_note("leftmost derivation would expand forever without starting a servo; the interpreter would hang without moving the robot");
                    for (k, (_, s)) in cycle.iter().enumerate().skip(1) {
                        d = d.with_secondary(
                            *s,
                            format!("`{}` starts with `{}` here", names[k], next(k)),
                        );
                    }
                    diags.push(d);
                }
            },
        );
    }
}

/// A nonterminal with the span of its reference to the next one in a cycle.
type Link = (u32, Span);

fn find_cycle(
    node: u32,
    first: &[Vec<(u32, Span)>],
    path: &mut Vec<(u32, Span)>,
    on_path: &mut [bool],
    done: &mut [bool],
    report: &mut dyn FnMut(&[Link]),
) {
    // Iterative DFS to keep deep grammars off the call stack.
    let mut stack: Vec<(u32, usize)> = vec![(node, 0)];
    on_path[node as usize] = true;
    path.push((node, Span::default()));
    while let Some((x, i)) = stack.last_mut() {
        let x = *x;
        if let Some((y, span)) = first[x as usize].get(*i).copied() {
            *i += 1;
            if on_path[y as usize] {
                // The cycle is the path from y on, with the reference spans
                // shifted so that each names where the next is referenced.
                let at = path.iter().position(|(p, _)| *p == y).unwrap_or(0);
                let mut cycle: Vec<(u32, Span)> = Vec::new();
                let nodes: Vec<u32> = path[at..].iter().map(|(p, _)| *p).collect();
                for (k, p) in nodes.iter().enumerate() {
                    let s = if k + 1 < nodes.len() {
                        path[at + k + 1].1
                    } else {
                        span
                    };
                    cycle.push((*p, s));
                }
                report(&cycle);
            } else if !done[y as usize] {
                on_path[y as usize] = true;
                path.push((y, span));
                stack.push((y, 0));
            }
        } else {
            on_path[x as usize] = false;
            done[x as usize] = true;
            path.pop();
            stack.pop();
        }
    }
}

fn first_positions(elems: &[Element], a: &Analyser<'_>, out: &mut Vec<(u32, Span)>) {
    for e in elems {
        let nullable = match e {
            Element::Nonterminal(n, span) => {
                out.push((n.0, *span));
                a.nullable[n.0 as usize]
            }
            Element::Servo(..) | Element::Conditional { .. } => false,
            Element::Parallel(branches, _) => {
                let mut all = true;
                for b in branches {
                    first_positions(&b.elements, a, out);
                    all &= b.elements.iter().all(|e| ast_nullable(e, a));
                }
                all
            }
        };
        if !nullable {
            return;
        }
    }
}

fn ast_nullable(e: &Element, a: &Analyser<'_>) -> bool {
    match e {
        Element::Nonterminal(n, _) => a.nullable[n.0 as usize],
        Element::Servo(..) | Element::Conditional { .. } => false,
        Element::Parallel(bs, _) => bs
            .iter()
            .all(|b| b.elements.iter().all(|e| ast_nullable(e, a))),
    }
}

/// A composite task that uses, inside its grammar, a task of a higher level.
fn levels(program: &Program, diags: &mut Vec<Diagnostic>) {
    for t in &program.tasks {
        let TaskKind::Composite(g) = t.kind else {
            continue;
        };
        let start = program.grammar(g).start;
        let mut seen = vec![false; program.nonterminals.len()];
        let mut stack = vec![start];
        let mut uses: Vec<(taskgram_language::TaskId, Span)> = Vec::new();
        while let Some(nt) = stack.pop() {
            if std::mem::replace(&mut seen[nt.0 as usize], true) {
                continue;
            }
            for alt in &program.nonterminal(nt).alts {
                collect_uses(&alt.elements, &mut stack, &mut uses);
            }
        }
        let mut warned = BTreeSet::new();
        for (u, span) in uses {
            let inner = program.task(u);
            if inner.level > t.level && warned.insert(u) {
                diags.push(
                    Diagnostic::warning(
                        "W0210",
                        span,
                        format!(
                            "task `{}` ({}) uses task `{}` of a higher level ({})",
                            t.name,
                            t.level.as_str(),
                            inner.name,
                            inner.level.as_str()
                        ),
                    )
                    .with_label(format!("`{}` is {}", inner.name, inner.level.as_str()))
                    .with_secondary(t.span, format!("`{}` is {}", t.name, t.level.as_str()))
                    .with_note("a task should be built from tasks of its own level or lower (paper, Section 3.5)"),
                );
            }
        }
    }
}

fn collect_uses(
    elems: &[Element],
    stack: &mut Vec<NtId>,
    uses: &mut Vec<(taskgram_language::TaskId, Span)>,
) {
    for e in elems {
        match e {
            Element::Nonterminal(n, _) => stack.push(*n),
            Element::Servo(t, s) => uses.push((*t, *s)),
            Element::Conditional {
                body, else_body, ..
            } => {
                collect_uses(&body.elements, stack, uses);
                if let Some(b) = else_body {
                    collect_uses(&b.elements, stack, uses);
                }
            }
            Element::Parallel(bs, _) => {
                for b in bs {
                    collect_uses(&b.elements, stack, uses);
                }
            }
        }
    }
}
