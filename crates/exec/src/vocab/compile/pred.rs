//! Compiling predicates: comparisons, contact and force conditions, references to other
//! predicates and the table's named predicates, in oracle or sensed form.

use super::{Compiler, Need, bare_call};
use crate::vocab::bind::{Binder, did_you_mean};
use crate::vocab::ir::{Body, CPred, Leaf, Measure, MonitorMode};
use crate::vocab::table::{self, Knowledge, PredicateDef, PredicateId, SENSED_CONTACT_FLOOR_N};
use taskgram_language::ast::{Call, Name, Pred, Value};
use taskgram_language::lexer::ArithOp;
use taskgram_language::{Diagnostic, Span};

impl Compiler<'_> {
    pub(super) fn pred(&mut self, p: &Pred) -> CPred {
        self.depth += 1;
        if self.depth > 64 {
            self.err(
                "E0340",
                p.span(),
                "predicates refer to each other too deeply (a cycle?)".into(),
            );
            self.depth -= 1;
            return CPred::Const(false);
        }
        let out = match p {
            Pred::Const(b, _) => CPred::Const(*b),
            Pred::Not(a, _) => CPred::Not(Box::new(self.pred(a))),
            Pred::And(a, b, _) => CPred::And(Box::new(self.pred(a)), Box::new(self.pred(b))),
            Pred::Or(a, b, _) => CPred::Or(Box::new(self.pred(a)), Box::new(self.pred(b))),
            Pred::Compare { lhs, op, rhs, .. } => {
                // The side that is not a number is what the comparison reads.
                let read = if matches!(lhs, Value::Number(..)) {
                    rhs
                } else {
                    lhs
                };
                CPred::Cmp {
                    lhs: self.expr(lhs),
                    op: *op,
                    rhs: self.expr(rhs),
                    leaf: Leaf {
                        text: p.to_string(),
                        reads: Some((read.to_string(), unit_of(read))),
                    },
                }
            }
            // `E against OBJ(force, dwell)`: the object after the name, the rest in parentheses.
            Pred::Against {
                subject,
                object,
                args,
                span,
            } => {
                let def = table::predicate("against").expect("`against` is in the table");
                let subject_body = if matches!(subject.text.as_str(), "E" | "tool") {
                    Some(Body::Tool)
                } else if self.cell.objects.admits(&subject.text) {
                    Some(Body::Object(subject.text.clone()))
                } else {
                    let known = self.cell.names();
                    let d = Diagnostic::error(
                        "E0321",
                        subject.span,
                        format!(
                            "`{}` cannot be against anything: it is neither the end effector nor an object",
                            subject.text
                        ),
                    )
                    .with_note("the subject is the end effector, `E`, or an object of the world (a held peg: `peg against hole_base`)");
                    self.diags.push(did_you_mean(d, &subject.text, known));
                    None
                };
                let call = Call {
                    name: subject.clone(),
                    args: args.clone(),
                    span: *span,
                };
                let what = format!("`{}`", def.name);
                let mut a = Binder::new(&call, &what, &def.params[1..], &mut self.diags);
                let target = self.object(&object.text, object.span);
                let leaf = Leaf {
                    text: p.to_string(),
                    reads: Some(("force".into(), "N")),
                };
                let p = match subject_body {
                    Some(Body::Object(s)) => {
                        self.object_pair(&s, &target, subject.span.to(object.span));
                        self.oracle_allowed(
                            *span,
                            &format!("`{s} against {target}`"),
                            &oracle_alternative(table::OBJECT_CONTACTS, &target),
                        );
                        self.force(&mut a, Body::Object(s), Some(target), Some(1.0), leaf)
                    }
                    _ => self.force(&mut a, Body::Tool, Some(target), Some(1.0), leaf),
                };
                a.finish(&mut self.diags);
                p
            }
            Pred::Call(c) => self.pred_call(c, p),
            Pred::Ref(n) => self.reference(&n.text, n.span),
        };
        self.depth -= 1;
        out
    }

    /// `OBJ against OBJ2`, `contact(OBJ, OBJ2)`: two different objects.
    pub(super) fn object_pair(&mut self, a: &str, b: &str, place: Span) {
        if a == b {
            self.diags.push(
                Diagnostic::error(
                    "E0322",
                    place,
                    format!("`{a}` cannot touch itself"),
                )
                .with_label("the same object on both sides")
                .with_note(format!(
                    "name what `{a}` touches, as in `{a} against hole_base`, or the tool: `E against {a}`"
                )),
            );
        }
    }

    /// A force predicate (`against`, `contact`) on a channel between `subject` and `object`:
    /// its threshold (`force`, or `default_n` when not given), dwell, filter and `raw`, as the
    /// mode measures them.
    pub(super) fn force(
        &mut self,
        a: &mut Binder<'_>,
        subject: Body,
        object: Option<String>,
        default_n: Option<f64>,
        leaf: Leaf,
    ) -> CPred {
        let given = a.number_if_given("force", &mut self.diags);
        let (filter, raw, dwell) = self.force_options(a, true);
        let (measure, floor) = match (self.cell.mode, &subject) {
            (MonitorMode::Sensed, Body::Tool) => (
                Measure::Wrist {
                    object: object.as_deref().and_then(|o| self.nominal(o)),
                },
                SENSED_CONTACT_FLOOR_N,
            ),
            _ => (Measure::Contact { subject, object }, 0.0),
        };
        CPred::Force {
            channel: self.channel(measure, filter),
            min_force_n: given.or(default_n).unwrap_or(floor),
            dwell_secs: dwell,
            raw,
            slot: self.slot(),
            leaf,
        }
    }

    pub(super) fn reference(&mut self, name: &str, span: Span) -> CPred {
        let program = self.program;
        if let Some(c) = program.conditions.iter().find(|c| c.name == name) {
            return match &c.pred {
                Some(p) => self.pred(p),
                None if self.need == Need::Check => CPred::Const(false),
                None => {
                    self.err(
                        "E0301",
                        span,
                        format!("condition `{name}` has no predicate"),
                    );
                    CPred::Const(false)
                }
            };
        }
        for (prefix, goal) in [("G_", true), ("I_", false)] {
            if let Some(t) = name
                .strip_prefix(prefix)
                .and_then(|t| program.task_by_name(t))
            {
                let task = program.task(t);
                let p = if goal { &task.goal } else { &task.invariant };
                return match p {
                    Some(p) => self.pred(p),
                    None => CPred::Const(!goal || task.is_composite()),
                };
            }
        }
        if let Some(def) = table::predicate(name).filter(|d| d.bare) {
            let call = bare_call(&Name {
                text: name.to_string(),
                span,
            });
            return self.predicate(&call, def, name.to_string());
        }
        let mut d = Diagnostic::error("E0332", span, format!("unknown predicate `{name}`"))
            .with_label("not a condition, `G_t`/`I_t`, or a predicate of the vocabulary");
        if table::signal(name).is_some() {
            d = d.with_note(format!(
                "`{name}` is a signal: compare it, as in `{name} > 5`"
            ));
        }
        self.diags.push(d);
        CPred::Const(false)
    }

    pub(super) fn pred_call(&mut self, c: &Call, p: &Pred) -> CPred {
        match table::predicate(&c.name.text) {
            Some(def) => self.predicate(c, def, p.to_string()),
            None => {
                let names = || table::PREDICATES.iter().map(|d| d.name);
                let d = Diagnostic::error(
                    "E0333",
                    c.name.span,
                    format!("unknown predicate `{}`", c.name.text),
                )
                .with_note(format!(
                    "predicates: {}, comparisons such as `abs(fx) < 5`, `E against OBJ`",
                    names().collect::<Vec<_>>().join(", ")
                ));
                self.diags.push(did_you_mean(d, &c.name.text, names()));
                CPred::Const(false)
            }
        }
    }

    /// `at(target, rpy, tol, angle_tol)`: a position, an orientation or both, and no
    /// tolerance for a part not given.
    pub(super) fn at(&mut self, a: &mut Binder<'_>, c: &Call, text: String) -> CPred {
        let part = |a: &mut Binder<'_>, key: &str, diags: &mut Vec<Diagnostic>| {
            a.arg(key).is_some().then(|| {
                let v = a.numbers(key, diags);
                [v[0], v[1], v[2]]
            })
        };
        let target = part(a, "target", &mut self.diags);
        let rpy = part(a, "rpy", &mut self.diags);
        if target.is_none() && rpy.is_none() {
            self.diags.push(
                Diagnostic::error("E0315", c.span, "`at` needs `target`, `rpy` or both")
                    .with_note("e.g. `at(target = [0.5, 0.1, 0.05])`, `at(rpy = [3.1416, 0, 0], angle_tol = 0.005)`"),
            );
        }
        for (tol, of) in [("tol", "target"), ("angle_tol", "rpy")] {
            if let Some(arg) = a.arg(tol)
                && a.arg(of).is_none()
            {
                self.diags.push(
                    Diagnostic::error(
                        "E0318",
                        arg.span,
                        format!("`{tol}` of `at` without `{of}`: there is nothing for it to bound"),
                    )
                    .with_note(format!("give `{of}` too, or leave `{tol}` out")),
                );
            }
        }
        // What the leaf reads: the distance or the angle, whichever part is given; with both
        // the two are in different units, and the leaf reports only its truth and margin.
        let reads = match (target, rpy) {
            (Some(_), None) => Some(("distance".to_string(), "m")),
            (None, Some(_)) => Some(("angle".to_string(), "rad")),
            _ => None,
        };
        CPred::At {
            target,
            tol_m: a.number("tol", &mut self.diags),
            rpy,
            angle_tol_rad: a.number("angle_tol", &mut self.diags),
            leaf: Leaf { text, reads },
        }
    }

    /// A predicate of the table, called by its name or an alias; `text` is how the program
    /// wrote it.
    pub(super) fn predicate(
        &mut self,
        c: &Call,
        def: &'static PredicateDef,
        text: String,
    ) -> CPred {
        let what = format!("`{}`", c.name.text);
        let mut a = Binder::new(c, &what, def.params, &mut self.diags);
        let leaf = |reads: Option<(&str, &'static str)>| Leaf {
            text: text.clone(),
            reads: reads.map(|(q, u)| (q.to_string(), u)),
        };
        let p = match def.id {
            PredicateId::At => self.at(&mut a, c, text.clone()),
            PredicateId::Contact => {
                let object = self.object_arg(&mut a, "object").filter(|o| o != "any");
                let other = self.object_arg(&mut a, "other");
                let leaf = leaf(Some(("force", "N")));
                match (object, other) {
                    (Some(o), Some(other)) => {
                        self.object_pair(&o, &other, c.span);
                        self.oracle_allowed(
                            c.span,
                            &format!("`contact({o}, {other})`"),
                            &oracle_alternative(table::OBJECT_CONTACTS, &other),
                        );
                        let other = (other != "any").then_some(other);
                        self.force(&mut a, Body::Object(o), other, None, leaf)
                    }
                    (None, Some(_)) => {
                        self.err(
                            "E0322",
                            c.span,
                            "`contact(any, OBJ)`: name the object that touches, as in `contact(peg, hole_base)`".into(),
                        );
                        CPred::Const(false)
                    }
                    (object, None) => self.force(&mut a, Body::Tool, object, None, leaf),
                }
            }
            PredicateId::PathClear => {
                let object = self.object_arg(&mut a, "object").unwrap_or_default();
                if let Knowledge::Oracle { alternative } = def.knowledge {
                    self.oracle_allowed(c.span, &format!("`{}`", def.name), alternative);
                }
                CPred::PathClear {
                    object,
                    leaf: leaf(None),
                }
            }
            PredicateId::Holding => {
                let object = self.object_arg(&mut a, "object").unwrap_or_default();
                let min_force_n = a.number("force", &mut self.diags);
                let max_slip_m = a.number("slip", &mut self.diags);
                let width_tol_m = a.number("width_tol", &mut self.diags);
                match (self.cell.mode, self.nominal(&object)) {
                    (MonitorMode::Sensed, Some(spec)) => CPred::GripSensed {
                        object: spec,
                        width_tol_m,
                        min_force_n,
                        leaf: leaf(Some(("gripper_force", "N"))),
                    },
                    _ => CPred::Holding {
                        object,
                        min_force_n,
                        max_slip_m,
                        slot: self.slot(),
                        leaf: leaf(Some(("weakest finger force", "N"))),
                    },
                }
            }
            PredicateId::Against => {
                let object = self.object_arg(&mut a, "object").unwrap_or_default();
                self.force(
                    &mut a,
                    Body::Tool,
                    Some(object),
                    Some(1.0),
                    leaf(Some(("force", "N"))),
                )
            }
        };
        a.finish(&mut self.diags);
        p
    }
}

/// A row's sensed alternative, with `OBJ` replaced by the object the program named.
fn oracle_alternative(k: Knowledge, object: &str) -> String {
    match k {
        Knowledge::Oracle { alternative } => alternative.replace("OBJ", object),
        Knowledge::SensedForm(s) => s.replace("OBJ", object),
        Knowledge::Sensed => String::new(),
    }
}

/// The unit of a value as far as the table says it: a signal's, a function's (or its
/// argument's), kept by `abs`, negation, sums and products with a number.
fn unit_of(v: &Value) -> &'static str {
    match v {
        Value::Name(n) => table::signal(&n.text).map_or("", |s| s.unit),
        Value::Field { field, .. } => table::object_signal(&field.text).map_or("", |s| s.unit),
        Value::Call(c) => match table::function(&c.name.text) {
            Some(f) if !f.unit.is_empty() => f.unit,
            Some(_) => c.args.first().map_or("", |a| unit_of(&a.value)),
            None => "",
        },
        Value::Neg(a, _) => unit_of(a),
        Value::Binary { op, lhs, rhs, .. } => {
            let (l, r) = (unit_of(lhs), unit_of(rhs));
            match op {
                ArithOp::Add | ArithOp::Sub => {
                    if l.is_empty() {
                        r
                    } else {
                        l
                    }
                }
                ArithOp::Mul | ArithOp::Div => match (&**lhs, &**rhs) {
                    (_, Value::Number(..)) => l,
                    (Value::Number(..), _) if *op == ArithOp::Mul => r,
                    _ => "",
                },
            }
        }
        _ => "",
    }
}
