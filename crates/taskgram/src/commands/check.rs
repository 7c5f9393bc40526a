//! `taskgram check FILE --trace "..."`: membership of one trace.

use crate::Format;
use crate::input::Loaded;
use serde::Serialize;
use std::io::{self, Write};
use taskgram_traces::{Membership, OutcomePoint, check};

#[derive(Debug, Clone)]
pub struct CheckConfig {
    pub trace: Vec<String>,
    pub format: Format,
}

/// Parse a trace file: whitespace-separated events, or JSON with an
/// `events` array of strings or of `{"event": ...}` objects (as `taskgram
/// run --format json` prints).
pub fn parse_trace_text(text: &str) -> Result<Vec<String>, String> {
    let trimmed = text.trim_start();
    if trimmed.starts_with('{') || trimmed.starts_with('[') {
        let v: serde_json::Value =
            serde_json::from_str(text).map_err(|e| format!("invalid JSON trace: {e}"))?;
        let events = if v.is_array() { &v } else { &v["events"] };
        let arr = events
            .as_array()
            .ok_or_else(|| "a JSON trace needs an `events` array".to_string())?;
        arr.iter()
            .map(|e| match e {
                serde_json::Value::String(s) => Ok(s.clone()),
                serde_json::Value::Object(o) => o
                    .get("event")
                    .and_then(|x| x.as_str())
                    .map(str::to_string)
                    .ok_or_else(|| "an event object needs an `event` string".to_string()),
                _ => Err("events must be strings or objects".to_string()),
            })
            .collect()
    } else {
        Ok(taskgram_traces::split_events(text))
    }
}

/// `taskgram check --format json` of a member (`docs/schemas/check.schema.json`).
#[derive(Debug, Clone, Serialize)]
pub struct MemberJson {
    /// Always `true`.
    pub member: bool,
    /// `success`, `failure` or `nonterminating`.
    pub outcome: &'static str,
    /// The outcome point the trace ends at, e.g. `¬I_Q`.
    pub point: String,
}

/// `taskgram check --format json` of a non-member.
#[derive(Debug, Clone, Serialize)]
pub struct NonMemberJson<'a> {
    /// Always `false`.
    pub member: bool,
    /// How many events, from the first, are a prefix of some member.
    pub matched: usize,
    /// The events that would have kept it a member prefix.
    pub expected: Vec<&'a str>,
    /// The event that broke it; `None` when the trace ends too early.
    pub got: Option<&'a str>,
}

/// Returns whether the trace is a member.
pub fn run(loaded: &Loaded, cfg: &CheckConfig, out: &mut dyn Write) -> io::Result<bool> {
    let lang = &loaded.analysis.language;
    let events: Vec<String> = cfg
        .trace
        .iter()
        .map(|e| taskgram_traces::normalize_event(e))
        .collect();
    let labels: Vec<_> = events.iter().map(|e| lang.label(e)).collect();
    let result = check(lang, &labels);
    match (&result, cfg.format) {
        (Membership::Member(outcomes), Format::Json) => {
            let ls: Vec<_> = labels.iter().flatten().copied().collect();
            let json = MemberJson {
                member: true,
                outcome: outcomes[0].as_str(),
                point: OutcomePoint::of_trace(lang, &ls, outcomes[0]).name(lang),
            };
            serde_json::to_writer(&mut *out, &json)?;
            writeln!(out)?;
        }
        (
            Membership::NotMember {
                matched,
                expected,
                got,
            },
            Format::Json,
        ) => {
            let json = NonMemberJson {
                member: false,
                matched: *matched,
                expected: expected.iter().map(|l| lang.name(*l)).collect(),
                got: got.map(|i| events[i].as_str()),
            };
            serde_json::to_writer(&mut *out, &json)?;
            writeln!(out)?;
        }
        (Membership::Member(outcomes), Format::Text) => {
            let ls: Vec<_> = labels.iter().flatten().copied().collect();
            let points: Vec<String> = outcomes
                .iter()
                .map(|o| {
                    format!(
                        "{o} (outcome point {})",
                        OutcomePoint::of_trace(lang, &ls, *o).name(lang)
                    )
                })
                .collect();
            writeln!(
                out,
                "member: the trace is in the predicted language; outcome {}",
                points.join(" or ")
            )?;
        }
        (
            Membership::NotMember {
                matched,
                expected,
                got,
            },
            Format::Text,
        ) => {
            let expected: Vec<&str> = expected.iter().map(|l| lang.name(*l)).collect();
            writeln!(out, "not a member: the first {matched} events match")?;
            let shown = events.join(" ");
            writeln!(out, "  {shown}")?;
            let offset: usize = events[..*matched]
                .iter()
                .map(|e| e.chars().count() + 1)
                .sum();
            let width = got.map(|i| events[i].chars().count()).unwrap_or(1).max(1);
            let what = match *got {
                Some(i) if lang.label(&events[i]).is_none() => {
                    format!("`{}` is not an event of this program", events[i])
                }
                Some(i) => format!("`{}` is not allowed here", events[i]),
                None => "the trace ends here, but it cannot end here".to_string(),
            };
            writeln!(out, "  {}{} {what}", " ".repeat(offset), "^".repeat(width))?;
            if expected.is_empty() {
                writeln!(out, "  nothing may follow: the trace had already ended")?;
            } else {
                writeln!(out, "  expected one of: {}", expected.join(", "))?;
            }
        }
    }
    Ok(matches!(result, Membership::Member(_)))
}
