//! The tables of `docs/vocabulary.md`, generated from the vocabulary's table
//! ([`super::table`]) so that the reference users read cannot disagree with
//! what the binder accepts. The document marks each generated table:
//!
//! ```text
//! <!-- generated: signals -->
//! | signal | unit | meaning |
//! …
//! <!-- end generated -->
//! ```
//!
//! and [`regenerate`] rewrites what lies between the marks, leaving the prose
//! around them alone; a test (`tests/vocabulary_doc.rs`) fails when the file
//! differs from its regenerated self.

use super::table::{
    FRAMES, FUNCTIONS, FrameId, Knowledge, LAWS, OBJECT_CONTACTS, PREDICATES, ParamDef,
    ParamDefault, ParamKind, SIGNALS, STRATEGIES,
};
use std::fmt::Write;

/// The names of the generated tables, in the order the document has them.
pub const TABLES: &[&str] = &[
    "strategies",
    "strategy parameters",
    "frames",
    "laws",
    "law parameters",
    "predicates",
    "predicate parameters",
    "functions",
    "signals",
    "sensed forms",
];

const BEGIN: &str = "<!-- generated: ";
const END: &str = "<!-- end generated -->";

/// A problem with the document's marks.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DocError {
    #[error("line {line}: `{name}` is not a generated table (tables: {})", TABLES.join(", "))]
    UnknownTable { line: usize, name: String },
    #[error("line {line}: the table `{name}` has no `{}` after it", END)]
    Unterminated { line: usize, name: String },
    #[error("the document must hold the generated tables {}, in that order, each once; it holds {found:?}", TABLES.join(", "))]
    Tables { found: Vec<String> },
}

/// The markdown of one generated table, `None` for an unknown name.
pub fn table(name: &str) -> Option<String> {
    let mut out = String::new();
    match name {
        "strategies" => {
            out.push_str("| strategy | owns | what it does |\n|---|---|---|\n");
            for d in STRATEGIES {
                row(
                    &mut out,
                    &[&code(&signature(d.name, d.params)), d.owns, d.doc],
                );
            }
        }
        "strategy parameters" => params_table(
            &mut out,
            "strategy",
            STRATEGIES.iter().map(|d| (d.name, d.params)),
        ),
        "frames" => {
            out.push_str("| frame | axes |\n|---|---|\n");
            for f in FRAMES {
                row(&mut out, &[&code(f.name), f.doc]);
            }
        }
        "laws" => {
            out.push_str("| law | on x y z | on rx ry rz | constraint |\n|---|---|---|---|\n");
            for d in LAWS {
                row(
                    &mut out,
                    &[
                        &code(d.name),
                        &code(&signature(d.name, d.params)),
                        &code(&signature(d.name, d.rotation)),
                        d.doc,
                    ],
                );
            }
        }
        "law parameters" => {
            let _ = writeln!(
                out,
                "| law | axes | parameter | takes | default | unit | meaning |\n|---|---|---|---|---|---|---|"
            );
            for d in LAWS {
                for (axes, params) in [("x y z", d.params), ("rx ry rz", d.rotation)] {
                    for p in params {
                        row(
                            &mut out,
                            &[
                                &code(d.name),
                                axes,
                                &code(p.name),
                                &takes(p.kind),
                                &default(p.default),
                                p.unit,
                                p.doc,
                            ],
                        );
                    }
                }
            }
        }
        "predicates" => {
            out.push_str("| predicate | true when | margin | reads |\n|---|---|---|---|\n");
            for d in PREDICATES {
                let mut forms = Vec::new();
                if d.infix {
                    forms.push(code(&format!(
                        "E {} OBJ{}",
                        d.name,
                        arguments(&d.params[1..])
                    )));
                }
                forms.push(code(&signature(d.name, d.params)));
                if d.bare {
                    forms.push(code(d.name));
                }
                let mut written = forms.join(", ");
                if !d.aliases.is_empty() {
                    let aliases: Vec<String> = d.aliases.iter().map(|a| code(a)).collect();
                    let _ = write!(written, " (also {})", aliases.join(", "));
                }
                row(&mut out, &[&written, d.doc, d.margin, kind(d.knowledge)]);
            }
        }
        "predicate parameters" => params_table(
            &mut out,
            "predicate",
            PREDICATES.iter().map(|d| (d.name, d.params)),
        ),
        "functions" => {
            out.push_str("| value | unit | meaning | reads |\n|---|---|---|---|\n");
            for f in FUNCTIONS {
                let unit = if f.unit.is_empty() {
                    "that of `v`"
                } else {
                    f.unit
                };
                row(
                    &mut out,
                    &[
                        &code(&signature(f.name, f.params)),
                        unit,
                        f.doc,
                        kind(f.knowledge),
                    ],
                );
            }
        }
        "signals" => {
            out.push_str("| signal | unit | meaning | reads |\n|---|---|---|---|\n");
            for s in SIGNALS {
                row(&mut out, &[&code(s.name), s.unit, s.doc, kind(s.knowledge)]);
            }
        }
        "sensed forms" => {
            out.push_str("| oracle | in sensed mode |\n|---|---|\n");
            let mut push = |name: String, k: Knowledge| match k {
                Knowledge::Sensed => {}
                Knowledge::SensedForm(s) => row(&mut out, &[&name, s]),
                Knowledge::Oracle { alternative } => row(
                    &mut out,
                    &[&name, &format!("refused; instead: {alternative}")],
                ),
            };
            for d in PREDICATES {
                let name = if d.infix {
                    code(&format!("E {} OBJ", d.name))
                } else {
                    code(d.name)
                };
                push(name, d.knowledge);
            }
            push(
                format!(
                    "{}, {}",
                    code("OBJ2 against OBJ"),
                    code("contact(OBJ, OBJ2)")
                ),
                OBJECT_CONTACTS,
            );
            for f in FUNCTIONS {
                push(code(f.name), f.knowledge);
            }
            for s in SIGNALS {
                push(code(s.name), s.knowledge);
            }
        }
        _ => return None,
    }
    Some(out)
}

/// The document with every generated table rewritten from the vocabulary's table.
pub fn regenerate(doc: &str) -> Result<String, DocError> {
    let mut out = String::with_capacity(doc.len());
    let mut found = Vec::new();
    let mut lines = doc.split_inclusive('\n').enumerate();
    while let Some((i, line)) = lines.next() {
        out.push_str(line);
        let Some(name) = line
            .trim()
            .strip_prefix(BEGIN)
            .and_then(|r| r.strip_suffix("-->"))
        else {
            continue;
        };
        let name = name.trim().to_string();
        let Some(generated) = table(&name) else {
            return Err(DocError::UnknownTable { line: i + 1, name });
        };
        // Skip the old table up to its end mark.
        let end = lines.by_ref().find(|(_, l)| l.trim() == END);
        let Some((_, end_line)) = end else {
            return Err(DocError::Unterminated { line: i + 1, name });
        };
        out.push_str(&generated);
        out.push_str(end_line);
        found.push(name);
    }
    if found != TABLES {
        return Err(DocError::Tables { found });
    }
    Ok(out)
}

/// `sensed`, or `oracle` with a link to its sensed form.
fn kind(k: Knowledge) -> &'static str {
    match k {
        Knowledge::Sensed => "sensed",
        Knowledge::SensedForm(_) => "oracle; sensed form",
        Knowledge::Oracle { .. } => "oracle",
    }
}

fn code(s: &str) -> String {
    format!("`{s}`")
}

fn row(out: &mut String, cells: &[&str]) {
    let cells: Vec<String> = cells.iter().map(|c| c.replace('|', "\\|")).collect();
    let _ = writeln!(out, "| {} |", cells.join(" | "));
}

/// A default as the user writes it: `2`, `0.005`, `2e-4`.
fn number(x: f64) -> String {
    if x != 0.0 && x.abs() < 1e-3 {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// `name(target, gain = 2, frame = world)`.
fn signature(name: &str, params: &[ParamDef]) -> String {
    format!("{name}{}", arguments(params))
}

/// `(target, gain = 2)`; `()` for a row without parameters.
fn arguments(params: &[ParamDef]) -> String {
    let args: Vec<String> = params
        .iter()
        .map(|p| {
            let name = if p.kind == ParamKind::Object {
                "OBJ"
            } else {
                p.name
            };
            match p.default {
                ParamDefault::Required | ParamDefault::Absent => name.to_string(),
                ParamDefault::Number(x) => format!("{name} = {}", number(x)),
                ParamDefault::Bool(b) => format!("{name} = {b}"),
                ParamDefault::Name(n) => format!("{name} = {n}"),
            }
        })
        .collect();
    format!("({})", args.join(", "))
}

fn takes(kind: ParamKind) -> String {
    match kind {
        ParamKind::Number(b) => format!("a number in {}", b.interval()),
        ParamKind::Numbers(Some(n), b) => format!("{n} numbers in {}", b.interval()),
        ParamKind::Numbers(None, b) => format!("a list of numbers in {}", b.interval()),
        ParamKind::Object => "an object".into(),
        ParamKind::Frame => {
            let names: Vec<String> = FRAMES
                .iter()
                .map(|f| match f.id {
                    FrameId::Object => "an object's name".to_string(),
                    _ => code(f.name),
                })
                .collect();
            super::bind::or_list(&names)
        }
        ParamKind::Law => "an axis law".into(),
        ParamKind::Value => "a value".into(),
        ParamKind::Bool => "`true` or `false`".into(),
    }
}

fn params_table<'a>(
    out: &mut String,
    of: &str,
    rows: impl Iterator<Item = (&'a str, &'static [ParamDef])>,
) {
    let _ = writeln!(
        out,
        "| {of} | parameter | takes | default | unit | meaning |\n|---|---|---|---|---|---|"
    );
    for (name, params) in rows {
        for p in params {
            row(
                out,
                &[
                    &code(name),
                    &code(p.name),
                    &takes(p.kind),
                    &default(p.default),
                    p.unit,
                    p.doc,
                ],
            );
        }
    }
}

fn default(d: ParamDefault) -> String {
    match d {
        ParamDefault::Required => "required".to_string(),
        ParamDefault::Absent => "none".to_string(),
        ParamDefault::Number(x) => number(x),
        ParamDefault::Bool(b) => code(&b.to_string()),
        ParamDefault::Name(n) => code(n),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_named_table_is_generated() {
        for name in TABLES {
            assert!(table(name).is_some_and(|t| t.lines().count() > 2), "{name}");
        }
        assert_eq!(table("nonsense"), None);
    }

    #[test]
    fn defaults_are_written_as_users_write_them() {
        assert_eq!(number(2.0), "2");
        assert_eq!(number(0.005), "0.005");
        assert_eq!(number(2e-4), "2e-4");
        assert_eq!(number(0.0), "0");
    }

    #[test]
    fn regenerating_replaces_only_what_lies_between_the_marks() {
        let mut doc = String::from("# Title\n\nprose\n");
        for name in TABLES {
            doc.push_str(&format!(
                "{BEGIN}{name} -->\n| stale |\n{END}\nmore prose\n"
            ));
        }
        let new = regenerate(&doc).unwrap();
        assert!(!new.contains("| stale |"));
        assert!(new.starts_with("# Title\n\nprose\n"));
        assert_eq!(new.matches("more prose").count(), TABLES.len());
        assert_eq!(regenerate(&new).unwrap(), new, "regenerating is idempotent");
        assert!(new.contains(&table("signals").unwrap()));
    }

    #[test]
    fn a_missing_or_unknown_table_is_an_error() {
        assert!(matches!(
            regenerate("no tables\n"),
            Err(DocError::Tables { found }) if found.is_empty()
        ));
        assert!(matches!(
            regenerate(&format!("{BEGIN}colours -->\n{END}\n")),
            Err(DocError::UnknownTable { line: 1, .. })
        ));
        assert!(matches!(
            regenerate(&format!("{BEGIN}signals -->\n| x |\n")),
            Err(DocError::Unterminated { line: 1, .. })
        ));
    }
}
