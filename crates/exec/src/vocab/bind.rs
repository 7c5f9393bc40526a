//! Binding a call's arguments to the parameters of its row in the table
//! ([`super::table`]): by name or by position, with the table's defaults, and
//! every unknown, duplicate, surplus, missing or ill-typed argument a
//! diagnostic with its place. The one "did you mean" hint lives here too.

use super::table::{self, ParamDef, ParamDefault, ParamKind};
use std::collections::HashMap;
use taskgram_language::ast::{Arg, Call, Value};
use taskgram_language::{Diagnostic, Span};

/// Adds "did you mean `…`?" to `d` when `name` is close to one of `candidates`.
pub(crate) fn did_you_mean<'a>(
    d: Diagnostic,
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Diagnostic {
    match taskgram_language::resolve::suggest(name, candidates.into_iter()) {
        Some(s) => d.with_note(format!("did you mean `{s}`?")),
        None => d,
    }
}

/// `a, b or c`.
pub(crate) fn or_list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

/// The label under a number out of its bounds: `allowed: (0, 100] 1/s`.
fn allowed(range: &table::Bounds, unit: &str) -> String {
    format!("allowed: {} {unit}", range.interval())
        .trim_end()
        .to_string()
}

pub(crate) fn value_kind(v: &Value) -> &'static str {
    match v {
        Value::Number(..) => "a number",
        Value::Str(..) => "a string",
        Value::Name(_) => "a name",
        Value::List(..) => "a list",
        Value::Call(_) => "a call",
        Value::Binary { .. } | Value::Neg(..) => "an expression",
        Value::Field { .. } => "a signal of an object",
    }
}

/// A call's arguments, bound to a row's parameters. The accessors take the diagnostics
/// rather than the binder holding them, so that a nested call (an axis law inside
/// `comply`) can be bound while its parent's binder is alive.
pub(crate) struct Binder<'c> {
    call: &'c Call,
    /// How messages name the call: "`move_to`", "the `z` law".
    what: String,
    params: &'static [ParamDef],
    /// Checks that report at the call once every argument has been read.
    after: Vec<Diagnostic>,
}

impl<'c> Binder<'c> {
    /// Checks the argument list's shape: unknown and duplicate names, too many positions.
    pub(crate) fn new(
        call: &'c Call,
        what: &str,
        params: &'static [ParamDef],
        diags: &mut Vec<Diagnostic>,
    ) -> Binder<'c> {
        let names = || params.iter().map(|p| p.name);
        let mut seen = HashMap::new();
        for (i, a) in call.args.iter().enumerate() {
            if params.is_empty() {
                diags.push(Diagnostic::error(
                    "E0312",
                    a.span,
                    format!("{what} takes no arguments"),
                ));
            } else if let Some(k) = &a.key {
                if !names().any(|n| n == k.text) {
                    let d = Diagnostic::error(
                        "E0310",
                        k.span,
                        format!("unknown parameter `{}` of {what}", k.text),
                    )
                    .with_label("not a parameter of this strategy or predicate")
                    .with_note(format!(
                        "parameters: {}",
                        names().collect::<Vec<_>>().join(", ")
                    ));
                    diags.push(did_you_mean(d, &k.text, names()));
                } else if let Some(first) = seen.insert(k.text.clone(), a.span) {
                    diags.push(
                        Diagnostic::error(
                            "E0311",
                            a.span,
                            format!("parameter `{}` given twice", k.text),
                        )
                        .with_secondary(first, "first given here"),
                    );
                }
            } else if i >= params.len() {
                diags.push(Diagnostic::error(
                    "E0312",
                    a.span,
                    format!("{what} takes at most {} arguments", params.len()),
                ));
            }
        }
        Binder {
            call,
            what: what.to_string(),
            params,
            after: Vec::new(),
        }
    }

    /// Reports the checks that wait for the whole call.
    pub(crate) fn finish(self, diags: &mut Vec<Diagnostic>) {
        diags.extend(self.after);
    }

    fn param(&self, key: &str) -> &'static ParamDef {
        self.params
            .iter()
            .find(|p| p.name == key)
            .unwrap_or_else(|| {
                panic!(
                    "the vocabulary table gives {} no parameter `{key}`",
                    self.what
                )
            })
    }

    /// The argument for parameter `key`: by name, or by its position when unnamed.
    pub(crate) fn arg(&self, key: &str) -> Option<&'c Arg> {
        let pos = self.params.iter().position(|p| p.name == key)?;
        self.call
            .args
            .iter()
            .enumerate()
            .find(|(i, a)| match &a.key {
                Some(k) => k.text == key,
                None => *i == pos,
            })
            .map(|(_, a)| a)
    }

    fn missing(&self, key: &str, diags: &mut Vec<Diagnostic>) {
        diags.push(Diagnostic::error(
            "E0315",
            self.call.span,
            format!("{} needs `{key}`", self.what),
        ));
    }

    /// A number parameter, within its range; its default when absent.
    pub(crate) fn number(&mut self, key: &str, diags: &mut Vec<Diagnostic>) -> f64 {
        match self.number_if_given(key, diags) {
            Some(n) => n,
            None => match self.param(key).default {
                ParamDefault::Number(d) => d,
                _ => {
                    self.missing(key, diags);
                    0.0
                }
            },
        }
    }

    /// A number parameter whose absence the compiler interprets (its default is
    /// [`ParamDefault::Absent`]): `None` when it is not given.
    pub(crate) fn number_if_given(
        &mut self,
        key: &str,
        diags: &mut Vec<Diagnostic>,
    ) -> Option<f64> {
        let p = self.param(key);
        let ParamKind::Number(range) = p.kind else {
            panic!(
                "`{key}` of {} is not a number in the vocabulary table",
                self.what
            )
        };
        let a = self.arg(key)?;
        Some(match &a.value {
            Value::Number(n, span) => {
                let subject = format!("`{key}` of {}", self.what);
                if let Err(m) = range.check_subject(&subject, *n, p.unit) {
                    let d =
                        Diagnostic::error("E0313", *span, m).with_label(allowed(&range, p.unit));
                    diags.push(degrees_note(d, &range, p, *n));
                }
                *n
            }
            v => {
                diags.push(Diagnostic::error(
                    "E0314",
                    v.span(),
                    format!(
                        "`{key}` of {} must be a number, not {}",
                        self.what,
                        value_kind(v)
                    ),
                ));
                0.0
            }
        })
    }

    /// A `true`/`false` parameter, with the place of the argument when it was given.
    pub(crate) fn flag(&mut self, key: &str, diags: &mut Vec<Diagnostic>) -> (bool, Option<Span>) {
        let p = self.param(key);
        debug_assert_eq!(p.kind, ParamKind::Bool);
        let default = matches!(p.default, ParamDefault::Bool(true));
        let Some(a) = self.arg(key) else {
            return (default, None);
        };
        match &a.value {
            Value::Name(n) if n.text == "true" || n.text == "false" => {
                (n.text == "true", Some(a.span))
            }
            v => {
                diags.push(Diagnostic::error(
                    "E0314",
                    v.span(),
                    format!(
                        "`{key}` of {} must be `true` or `false`, not {}",
                        self.what,
                        value_kind(v)
                    ),
                ));
                (default, Some(a.span))
            }
        }
    }

    /// A list of numbers, of the table's length when it fixes one (padded or cut to it after
    /// an error, so the compiler can go on).
    pub(crate) fn numbers(&mut self, key: &str, diags: &mut Vec<Diagnostic>) -> Vec<f64> {
        let p = self.param(key);
        let ParamKind::Numbers(len, range) = p.kind else {
            panic!(
                "`{key}` of {} is not a list in the vocabulary table",
                self.what
            )
        };
        let Some(a) = self.arg(key) else {
            self.missing(key, diags);
            return vec![0.0; len.unwrap_or(0)];
        };
        match &a.value {
            Value::List(items, span) => {
                let mut out = Vec::new();
                let subject = format!("each of `{key}` of {}", self.what);
                for it in items {
                    match it {
                        Value::Number(n, span) => {
                            if let Err(m) = range.check_subject(&subject, *n, p.unit) {
                                let d = Diagnostic::error("E0313", *span, m);
                                diags.push(d.with_label(allowed(&range, p.unit)));
                            }
                            out.push(*n);
                        }
                        other => diags.push(Diagnostic::error(
                            "E0314",
                            other.span(),
                            format!("`{key}` must be a list of finite numbers"),
                        )),
                    }
                }
                if let Some(l) = len
                    && items.len() != l
                {
                    diags.push(Diagnostic::error(
                        "E0316",
                        *span,
                        format!(
                            "`{key}` of {} needs {l} numbers, not {}",
                            self.what,
                            items.len()
                        ),
                    ));
                }
                if let Some(l) = len {
                    out.resize(l, 0.0);
                }
                out
            }
            v => {
                diags.push(Diagnostic::error(
                    "E0314",
                    v.span(),
                    format!(
                        "`{key}` of {} must be a list like [0.4, 0.0, 0.1], not {}",
                        self.what,
                        value_kind(v)
                    ),
                ));
                vec![0.0; len.unwrap_or(0)]
            }
        }
    }

    /// The name of the object an object parameter gives, with its place, for the compiler
    /// to look up in the world; `None` when absent (reported when required) or ill-typed.
    pub(crate) fn object(
        &mut self,
        key: &str,
        diags: &mut Vec<Diagnostic>,
    ) -> Option<(&'c str, Span)> {
        let p = self.param(key);
        debug_assert_eq!(p.kind, ParamKind::Object);
        let Some(a) = self.arg(key) else {
            if p.default == ParamDefault::Required {
                self.missing(key, diags);
            }
            return None;
        };
        match &a.value {
            Value::Name(n) => Some((n.text.as_str(), n.span)),
            Value::Str(s, span) => Some((s.as_str(), *span)),
            v => {
                diags.push(Diagnostic::error(
                    "E0314",
                    v.span(),
                    format!(
                        "`{key}` of {} must name an object, not {}",
                        self.what,
                        value_kind(v)
                    ),
                ));
                None
            }
        }
    }

    /// The name the `frame` parameter gives, with its place, for the compiler to resolve (a
    /// row of [`table::FRAMES`] or an object of the world); `None` when absent (the default,
    /// `world`) or not a name (reported).
    pub(crate) fn frame(&mut self, diags: &mut Vec<Diagnostic>) -> Option<(&'c str, Span)> {
        debug_assert_eq!(self.param("frame").kind, ParamKind::Frame);
        match &self.arg("frame")?.value {
            Value::Name(n) => Some((n.text.as_str(), n.span)),
            Value::Str(s, span) => Some((s.as_str(), *span)),
            v => {
                diags.push(Diagnostic::error(
                    "E0317",
                    v.span(),
                    format!("`frame` must be {}, not {}", frame_list(), value_kind(v)),
                ));
                None
            }
        }
    }
}

/// "`world`, `tool`, `start` or the name of an object", for messages.
pub(crate) fn frame_list() -> String {
    let names: Vec<String> = table::FRAMES
        .iter()
        .map(|f| match f.id {
            table::FrameId::Object => "the name of an object".to_string(),
            _ => format!("`{}`", f.name),
        })
        .collect();
    or_list(&names)
}

/// A number of a rotation law beyond what a rotation can mean is most likely in degrees:
/// the diagnostic says what it is in radians.
fn degrees_note(d: Diagnostic, range: &table::Bounds, p: &ParamDef, n: f64) -> Diagnostic {
    let unit = p.unit;
    if !n.is_finite() || !unit.starts_with("rad") || n.abs() <= range.max {
        return d;
    }
    let per_s = unit.strip_prefix("rad").unwrap_or("");
    d.with_note(format!(
        "rotation laws take radians ({unit}): {n}°{per_s} is {:.4} {unit}",
        n.to_radians()
    ))
}
