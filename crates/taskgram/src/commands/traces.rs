//! `taskgram traces FILE`: the predicted language of a program.

use crate::Format;
use crate::input::Loaded;
use serde::ser::{Serialize, SerializeSeq, SerializeStruct, Serializer};
use std::cell::Cell;
use std::io::{self, Write};
use taskgram_traces::{Enumerator, Label, Language, Outcome, OutcomePoint};

pub use taskgram_traces::enumerate::DEFAULT_WORK_BUDGET as DEFAULT_WORK_LIMIT;

/// Length bound used for an infinite language when none is given.
pub const DEFAULT_INFINITE_MAX_LEN: usize = 10;
/// Enumeration stops after this many traces unless told otherwise.
pub const DEFAULT_LIMIT: usize = 100_000;

#[derive(Debug, Clone)]
pub struct TracesConfig {
    pub max_len: Option<usize>,
    pub limit: usize,
    /// Work the listing may do, in the units of `taskgram_traces::machine::Machine::with_budget`.
    pub work_limit: u64,
    pub format: Format,
}

/// What the listing covered.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Summary {
    pub count: usize,
    pub max_len: usize,
    pub truncated: bool,
    pub limit_hit: bool,
    /// The listing stopped because its work limit was reached.
    pub exhausted: bool,
    /// Then: the largest length up to which a listing completes within the work limit.
    pub complete_max_len: Option<usize>,
}

/// The events' names, borrowed: the listing writes millions of them.
fn words<'l>(lang: &'l Language, w: &[Label]) -> Vec<&'l str> {
    w.iter().map(|l| lang.name(*l)).collect()
}

/// Write the listing to `out` (streamed) and notices to `err`.
pub fn run(
    loaded: &Loaded,
    cfg: &TracesConfig,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> io::Result<Summary> {
    let a = &loaded.analysis;
    let lang = &a.language;
    let finite = a.facts.finite;
    let bound = cfg.max_len.unwrap_or(if finite {
        usize::MAX
    } else {
        DEFAULT_INFINITE_MAX_LEN
    });
    let summary = match cfg.format {
        Format::Json => {
            let listing = JsonListing {
                lang,
                finite,
                bound,
                cfg,
                summary: Cell::new(None),
            };
            serde_json::to_writer(&mut *out, &listing)?;
            writeln!(out)?;
            listing.summary.get().expect("written with the listing")
        }
        Format::Text => {
            let name = &loaded.source.name;
            writeln!(
                out,
                "{name}: main `{}`, {} language",
                lang.main_name,
                if finite { "finite" } else { "infinite" }
            )?;
            let mut count = 0;
            let mut longest = 0;
            let mut limit_hit = false;
            let mut longer = false;
            let mut exhausted = false;
            // One listing per outcome, sharing one work limit.
            let mut work_left = cfg.work_limit;
            for outcome in Outcome::ALL {
                let mut e = Enumerator::with_budget(lang, bound, work_left);
                let mut first = true;
                for (w, o) in e.by_ref() {
                    if o != outcome {
                        continue;
                    }
                    if count == cfg.limit {
                        limit_hit = true;
                        break;
                    }
                    if first {
                        writeln!(out, "\n{outcome}:")?;
                        first = false;
                    }
                    if w.is_empty() {
                        writeln!(out, "  ε")?;
                    } else {
                        out.write_all(b" ")?;
                        for l in &w {
                            out.write_all(b" ")?;
                            out.write_all(lang.name(*l).as_bytes())?;
                        }
                        out.write_all(b"\n")?;
                    }
                    count += 1;
                    longest = longest.max(w.len());
                }
                longer |= e.longer_exists();
                exhausted = e.exhausted();
                work_left = work_left.saturating_sub(e.work());
                if limit_hit || exhausted {
                    break;
                }
            }
            let complete_max_len = exhausted
                .then(|| complete_bound(lang, bound, cfg))
                .flatten();
            let max_len = if bound == usize::MAX { longest } else { bound };
            let truncated = limit_hit || exhausted || longer || !finite;
            writeln!(out)?;
            if exhausted {
                writeln!(
                    out,
                    "{count} traces listed: stopped at the work limit ({}), so members of at most {} events may be missing",
                    cfg.work_limit,
                    if bound == usize::MAX {
                        "any number of".to_string()
                    } else {
                        bound.to_string()
                    },
                )?;
                match complete_max_len {
                    Some(k) => writeln!(
                        out,
                        "the traces of at most {k} events can be listed whole within the limit: --max-len {k}"
                    )?,
                    None => writeln!(
                        out,
                        "not even the shortest traces can be listed within the limit"
                    )?,
                }
            } else if !truncated {
                writeln!(out, "{count} traces: the complete language")?;
            } else if limit_hit {
                writeln!(
                    out,
                    "{count} traces listed: truncated at the limit of {} (raise it with --limit)",
                    cfg.limit
                )?;
            } else {
                writeln!(
                    out,
                    "{count} traces of at most {max_len} events: the language has longer ones (raise --max-len)"
                )?;
            }
            write_points(loaded, out)?;
            Summary {
                count,
                max_len,
                truncated,
                limit_hit,
                exhausted,
                complete_max_len,
            }
        }
    };
    if summary.limit_hit {
        writeln!(
            err,
            "note: truncated: stopped after {} traces (--limit)",
            cfg.limit
        )?;
    }
    if summary.exhausted {
        writeln!(
            err,
            "note: truncated: the listing reached its work limit of {} after {} traces. \
             The number of traces, or the derivations in flight (recursion that keeps two \
             stacks apart, say), grow exponentially with the bound; lower --max-len, or raise \
             --work-limit (a unit is about a microsecond).",
            cfg.work_limit, summary.count
        )?;
        if let Some(k) = summary.complete_max_len {
            writeln!(
                err,
                "note: `--max-len {k}` lists every trace of at most {k} events within the limit"
            )?;
        }
    }
    Ok(summary)
}

/// `taskgram traces --format json` (`docs/schemas/traces.schema.json`):
/// `{"main", "finite", "traces": [{"events", "outcome"}, ...], "max_len",
/// "truncated", "exhausted", "complete_max_len"?}`. The traces are streamed
/// from the enumerator while they are written, so memory does not grow with
/// their number; the fields after them are what the listing found out, so
/// serializing `traces` leaves its [`Summary`] in `summary` for them.
struct JsonListing<'a> {
    lang: &'a Language,
    finite: bool,
    bound: usize,
    cfg: &'a TracesConfig,
    summary: Cell<Option<Summary>>,
}

/// One listed trace.
#[derive(serde::Serialize)]
struct TraceJson<'a> {
    events: Vec<&'a str>,
    outcome: &'static str,
}

/// The `traces` array of a [`JsonListing`].
struct Listed<'l, 'a>(&'l JsonListing<'a>);

impl Serialize for JsonListing<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut json = s.serialize_struct("Traces", 7)?;
        json.serialize_field("main", &self.lang.main_name)?;
        json.serialize_field("finite", &self.finite)?;
        json.serialize_field("traces", &Listed(self))?;
        let summary = self.summary.get().expect("set by serializing `traces`");
        json.serialize_field("max_len", &summary.max_len)?;
        json.serialize_field("truncated", &summary.truncated)?;
        json.serialize_field("exhausted", &summary.exhausted)?;
        // Present only when the work limit stopped the listing: then `null`
        // says that not even the shortest traces list whole.
        if summary.exhausted {
            json.serialize_field("complete_max_len", &summary.complete_max_len)?;
        } else {
            json.skip_field("complete_max_len")?;
        }
        json.end()
    }
}

impl Serialize for Listed<'_, '_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let JsonListing {
            lang, bound, cfg, ..
        } = *self.0;
        let mut seq = s.serialize_seq(None)?;
        let mut e = Enumerator::with_budget(lang, bound, cfg.work_limit);
        let mut count = 0;
        let mut longest = 0;
        let mut limit_hit = false;
        for (w, o) in e.by_ref() {
            if count == cfg.limit {
                limit_hit = true;
                break;
            }
            seq.serialize_element(&TraceJson {
                events: words(lang, &w),
                outcome: o.as_str(),
            })?;
            count += 1;
            longest = longest.max(w.len());
        }
        let exhausted = e.exhausted();
        let complete_max_len = exhausted
            .then(|| complete_bound(lang, bound, cfg))
            .flatten();
        self.0.summary.set(Some(Summary {
            count,
            max_len: if bound == usize::MAX { longest } else { bound },
            truncated: limit_hit || exhausted || e.longer_exists() || !self.0.finite,
            limit_hit,
            exhausted,
            complete_max_len,
        }));
        seq.end()
    }
}

/// After a listing at `bound` ran out of work: the longest shorter bound that lists whole.
fn complete_bound(lang: &Language, bound: usize, cfg: &TracesConfig) -> Option<usize> {
    taskgram_traces::enumerate::complete_bound(lang, bound.saturating_sub(1), cfg.work_limit)
}

/// The outcome points with a shortest example each, searched within the
/// bounds the suite's coverage uses too (`traces::points::EXAMPLE_MAX_*`).
pub fn point_examples(loaded: &Loaded) -> Vec<(OutcomePoint, Option<Vec<Label>>)> {
    let a = &loaded.analysis;
    taskgram_traces::points::shortest_examples(
        &a.language,
        &a.points,
        taskgram_traces::points::EXAMPLE_MAX_LEN,
        taskgram_traces::points::EXAMPLE_MAX_NODES,
    )
}

fn write_points(loaded: &Loaded, out: &mut dyn Write) -> io::Result<()> {
    let examples = point_examples(loaded);
    writeln!(
        out,
        "\noutcome points ({}): each way the program can end, with a shortest example",
        examples.len()
    )?;
    write_point_table(&loaded.analysis, &examples, out)?;
    Ok(())
}

/// One line per outcome point: its name, its outcome, a shortest example; then, for a
/// point that cannot happen when the program runs, why.
pub fn write_point_table(
    analysis: &taskgram_traces::Analysis,
    examples: &[(OutcomePoint, Option<Vec<Label>>)],
    out: &mut dyn Write,
) -> io::Result<()> {
    let lang = &analysis.language;
    let width = examples
        .iter()
        .map(|(p, _)| p.name(lang).chars().count())
        .max()
        .unwrap_or(0);
    for (p, ex) in examples {
        let name = p.name(lang);
        let pad = " ".repeat(width - name.chars().count());
        let ex = match ex {
            Some(w) if w.is_empty() => "ε".to_string(),
            Some(w) => words(lang, w).join(" "),
            None => "(no example found within the search bound)".to_string(),
        };
        writeln!(out, "  {name}{pad}  {:<14}  {ex}", p.outcome().as_str())?;
        if let Some(ip) = analysis.impossible.iter().find(|ip| ip.point == *p) {
            writeln!(out, "  {}  cannot happen: {}", " ".repeat(width), ip.reason)?;
        }
    }
    Ok(())
}
