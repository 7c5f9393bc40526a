//! `taskgram check FILE --trace "..."`: membership of one trace.

use crate::Format;
use crate::input::Loaded;
use serde_json::json;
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
            writeln!(
                out,
                "{}",
                json!({"member": true, "outcome": outcomes[0].as_str()})
            )?;
        }
        (
            Membership::NotMember {
                matched,
                expected,
                got,
            },
            Format::Json,
        ) => {
            let expected: Vec<&str> = expected.iter().map(|l| lang.name(*l)).collect();
            let got = got.map(|i| events[i].clone());
            writeln!(
                out,
                "{}",
                json!({"member": false, "matched": matched, "expected": expected, "got": got})
            )?;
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
