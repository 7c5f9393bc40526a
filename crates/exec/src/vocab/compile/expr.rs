//! Compiling expressions: numbers, signals, objects' fields and the table's functions.

use super::Compiler;
use crate::vocab::bind::{Binder, did_you_mean, or_list};
use crate::vocab::ir::{Body, Expr, Measure, MonitorMode, Signal};
use crate::vocab::table::{self, FunctionId, Knowledge};
use taskgram_language::ast::{Call, Name, Value};
use taskgram_language::{Diagnostic, Span};

impl Compiler<'_> {
    pub(super) fn expr(&mut self, v: &Value) -> Expr {
        match v {
            Value::Number(n, _) => Expr::Const(*n),
            Value::Neg(a, _) => Expr::Neg(Box::new(self.expr(a))),
            Value::Binary { op, lhs, rhs, .. } => {
                Expr::Arith(*op, Box::new(self.expr(lhs)), Box::new(self.expr(rhs)))
            }
            Value::Name(n) => match table::signal(&n.text) {
                Some(s) => Expr::Signal(s.signal),
                None => {
                    let names = || table::SIGNALS.iter().map(|s| s.name);
                    let mut d =
                        Diagnostic::error("E0330", n.span, format!("unknown signal `{}`", n.text))
                            .with_note(format!(
                                "signals: {}",
                                names().collect::<Vec<_>>().join(", ")
                            ));
                    if self.cell.objects.get(&n.text).is_some() {
                        d = d.with_note(format!(
                            "`{0}` is an object: name one of its signals, as in `{0}.z`",
                            n.text
                        ));
                    }
                    self.diags.push(did_you_mean(d, &n.text, names()));
                    Expr::Const(0.0)
                }
            },
            Value::Field {
                object,
                field,
                span,
            } => self.object_signal(object, field, *span),
            Value::Call(c) => self.function(c),
            other => {
                let s = other.span();
                self.err(
                    "E0331",
                    s,
                    "expected a number, a signal or a function".into(),
                );
                Expr::Const(0.0)
            }
        }
    }

    /// `OBJ.FIELD`: a signal of a named object.
    pub(super) fn object_signal(&mut self, object: &Name, field: &Name, span: Span) -> Expr {
        let obj = self.object(&object.text, object.span);
        let Some(def) = table::object_signal(&field.text) else {
            let fields = || {
                table::SIGNALS
                    .iter()
                    .filter_map(|d| d.name.strip_prefix("OBJ."))
            };
            let d = Diagnostic::error(
                "E0323",
                field.span,
                format!("`{}` is not a signal of an object", field.text),
            )
            .with_note(format!(
                "an object's signals: {}",
                fields()
                    .map(|f| format!("`{}.{f}`", object.text))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
            self.diags.push(did_you_mean(d, &field.text, fields()));
            return Expr::Const(0.0);
        };
        if let Knowledge::Oracle { alternative } = def.knowledge {
            self.oracle_allowed(
                span,
                &format!("`{}.{}`", object.text, field.text),
                alternative,
            );
        }
        match def.signal {
            Signal::Object(signal) => Expr::Object {
                object: obj,
                signal,
            },
            // The table's `OBJ.` rows are all object signals (a test of the table checks it).
            _ => Expr::Const(0.0),
        }
    }

    pub(super) fn function(&mut self, c: &Call) -> Expr {
        let Some(def) = table::function(&c.name.text) else {
            let usage: Vec<String> = table::FUNCTIONS
                .iter()
                .map(|f| {
                    let params: Vec<&str> = f
                        .params
                        .iter()
                        .filter(|p| p.default == table::ParamDefault::Required)
                        .map(|p| match p.kind {
                            table::ParamKind::Object => "OBJ",
                            _ => "...",
                        })
                        .collect();
                    format!("{}({})", f.name, params.join(", "))
                })
                .collect();
            self.err(
                "E0331",
                c.name.span,
                format!(
                    "unknown function `{}`; use {}",
                    c.name.text,
                    or_list(&usage)
                ),
            );
            return Expr::Const(0.0);
        };
        match def.id {
            // One value, by position: `abs(fx)`, `start(z)`.
            FunctionId::Abs | FunctionId::Start => match c.args.as_slice() {
                [a] if a.key.is_none() => {
                    let inner = Box::new(self.expr(&a.value));
                    if def.id == FunctionId::Abs {
                        Expr::Abs(inner)
                    } else {
                        Expr::Start {
                            expr: inner,
                            slot: self.slot(),
                        }
                    }
                }
                _ => {
                    self.err(
                        "E0312",
                        c.span,
                        format!("`{}` takes one argument", def.name),
                    );
                    Expr::Const(0.0)
                }
            },
            FunctionId::Distance => {
                let what = format!("`{}`", def.name);
                let mut a = Binder::new(c, &what, def.params, &mut self.diags);
                let obj = self.object_arg(&mut a, "object").unwrap_or_default();
                a.finish(&mut self.diags);
                if let Knowledge::Oracle { alternative } = def.knowledge {
                    self.oracle_allowed(c.span, &format!("`{}`", def.name), alternative);
                }
                Expr::Distance(obj)
            }
            FunctionId::ContactForce => {
                let what = format!("`{}`", def.name);
                let mut a = Binder::new(c, &what, def.params, &mut self.diags);
                let obj = self.object_arg(&mut a, "object").unwrap_or_default();
                let (filter, raw, _) = self.force_options(&mut a, false);
                a.finish(&mut self.diags);
                let measure = match self.cell.mode {
                    MonitorMode::Oracle => Measure::Contact {
                        subject: Body::Tool,
                        object: Some(obj.clone()),
                    },
                    MonitorMode::Sensed => Measure::Wrist {
                        object: self.nominal(&obj),
                    },
                };
                Expr::ContactForce {
                    channel: self.channel(measure, filter),
                    raw,
                }
            }
        }
    }
}
