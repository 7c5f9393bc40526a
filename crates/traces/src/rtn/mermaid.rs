//! The network as a Mermaid flowchart, which GitHub draws inside a Markdown
//! ` ```mermaid ` block: a subgraph per network (inside one per grammar), calls as
//! dotted arrows, the outcome points in a note.
//!
//! Mermaid ids must be plain words (and not its keywords: `call`, `end`, `class`…;
//! our classes are `rtnServo` and so on), so nodes are `n0`, `n1`… in the model's order
//! and networks `net0`…; the model's own ids ([`super::Node::id`]) are the stable
//! ones.

use super::{EdgeKind, NodeKind, Rtn};
use crate::points::OutcomePoint;
use std::fmt::Write;

/// The Mermaid text of a network; `title` heads the note (the file's name, say).
pub fn write(rtn: &Rtn, title: &str) -> String {
    let mut out = String::new();
    // Writing to a String cannot fail.
    let _ = write_to(rtn, title, &mut out);
    out
}

fn write_to(rtn: &Rtn, title: &str, out: &mut String) -> std::fmt::Result {
    writeln!(out, "flowchart LR")?;
    writeln!(out, "  classDef rtnEntry fill:#444,stroke:#444,color:#fff")?;
    writeln!(out, "  classDef rtnExit fill:#fff,stroke:#555")?;
    writeln!(
        out,
        "  classDef rtnSuccess fill:#d9f2d0,stroke:#2e7d32,color:#1b5e20"
    )?;
    writeln!(out, "  classDef rtnServo fill:#dbe9f6,stroke:#2f5d8a")?;
    writeln!(out, "  classDef rtnTask fill:#e8f3dc,stroke:#4d7c2a")?;
    writeln!(
        out,
        "  classDef rtnCall fill:#fff,stroke:#555,stroke-dasharray:4 3"
    )?;
    writeln!(out, "  classDef rtnCond fill:#fff4cc,stroke:#a07800")?;
    writeln!(out, "  classDef rtnBar fill:#000,stroke:#000")?;
    writeln!(
        out,
        "  classDef rtnFailure fill:#f8d7da,stroke:#b03a2e,color:#7b1f16"
    )?;
    writeln!(
        out,
        "  classDef rtnImpossible fill:#fff,stroke:#aaa,color:#888,stroke-dasharray:2 2"
    )?;
    writeln!(out, "  classDef rtnNote fill:#fff,stroke:#bbb,color:#333")?;
    writeln!(
        out,
        "  legend[\"{}\"]:::rtnNote",
        text(&caption(rtn, title))
    )?;
    let mut done_grammar: Vec<&str> = Vec::new();
    for (ix, net) in rtn.networks.iter().enumerate() {
        match net.grammar() {
            None => network(rtn, ix, "  ", out)?,
            Some(g) if !done_grammar.contains(&g) => {
                let gix = done_grammar.len();
                done_grammar.push(g);
                writeln!(
                    out,
                    "  subgraph gram{gix}[\"{}\"]",
                    text(&format!("grammar {g}"))
                )?;
                for (j, other) in rtn.networks.iter().enumerate() {
                    if other.grammar() == Some(g) {
                        network(rtn, j, "    ", out)?;
                    }
                }
                writeln!(out, "  end")?;
            }
            Some(_) => {}
        }
    }
    for e in &rtn.edges {
        let mut label = e.label.clone();
        if let Some(p) = e.point
            && e.possible
        {
            label.push_str(&format!("<br>(can end: {})", p.outcome()));
        }
        if !e.possible {
            label.push_str("<br>(cannot happen)");
        }
        let arrow = match e.kind {
            EdgeKind::Flow if e.possible => "-->",
            EdgeKind::Flow | EdgeKind::Call | EdgeKind::Interrupt => "-.->",
        };
        let label = if e.kind == EdgeKind::Call {
            "call".to_string()
        } else {
            label
        };
        if label.is_empty() {
            writeln!(out, "  n{} {arrow} n{}", e.from.0, e.to.0)?;
        } else {
            writeln!(
                out,
                "  n{} {arrow}|\"{}\"| n{}",
                e.from.0,
                text(&label),
                e.to.0
            )?;
        }
    }
    Ok(())
}

fn network(rtn: &Rtn, ix: usize, indent: &str, out: &mut String) -> std::fmt::Result {
    let net = &rtn.networks[ix];
    writeln!(out, "{indent}subgraph net{ix}[\"{}\"]", text(&net.title()))?;
    for (nix, n) in rtn.nodes_of(super::NetworkIx(ix)) {
        let mut label = n.label.clone();
        if let Some(d) = &n.detail {
            label.push_str("<br>");
            label.push_str(d);
        }
        let id = nix.0;
        let shape = match n.kind {
            NodeKind::Entry => format!("n{id}((\" \")):::rtnEntry"),
            NodeKind::Exit if n.point == Some(OutcomePoint::Success) && !n.possible => {
                format!("n{id}(((\"success<br>(cannot happen)\"))):::rtnImpossible")
            }
            NodeKind::Exit if n.point == Some(OutcomePoint::Success) => {
                format!("n{id}(((\"success\"))):::rtnSuccess")
            }
            NodeKind::Exit => format!("n{id}(((\" \"))):::rtnExit"),
            NodeKind::Servo { .. } => format!("n{id}[\"{}\"]:::rtnServo", text(&label)),
            NodeKind::CallTask { .. } => format!("n{id}[[\"{}\"]]:::rtnTask", text(&label)),
            NodeKind::CallNonterminal { .. } => format!("n{id}([\"{}\"]):::rtnCall", text(&label)),
            NodeKind::Condition { .. } => format!("n{id}{{\"{}?\"}}:::rtnCond", text(&label)),
            NodeKind::Fork | NodeKind::Join => format!("n{id}[\" \"]:::rtnBar"),
            NodeKind::Failure { .. } if n.possible => {
                format!("n{id}{{{{\"failure\"}}}}:::rtnFailure")
            }
            NodeKind::Failure { .. } => format!("n{id}{{{{\"cannot happen\"}}}}:::rtnImpossible"),
        };
        writeln!(out, "{indent}  {shape}")?;
    }
    writeln!(out, "{indent}end")
}

/// The note's text: the program and its outcome points, one group a line.
fn caption(rtn: &Rtn, title: &str) -> String {
    let mut lines = vec![format!("{title}: main {}", rtn.main_name)];
    let name = |p: &super::PointMark| {
        if p.possible {
            p.name.clone()
        } else {
            format!("{} (cannot happen)", p.name)
        }
    };
    for outcome in crate::Outcome::ALL {
        let list: Vec<String> = rtn
            .points
            .iter()
            .filter(|p| p.point.outcome() == outcome)
            .map(|p| match p.point {
                OutcomePoint::Success if p.possible => "at the end".to_string(),
                OutcomePoint::Success => "at the end (cannot happen)".to_string(),
                _ => name(p),
            })
            .collect();
        if !list.is_empty() {
            lines.push(format!("{outcome}: {}", list.join(", ")));
        }
    }
    lines.join("\n")
}

/// Text inside a quoted Mermaid label: quotes as the entity `#quot;`, line breaks as
/// `<br>`, and `<`, `>` that are not our own `<br>` as entities.
fn text(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(c) = rest.chars().next() {
        if let Some(after) = rest.strip_prefix("<br>") {
            out.push_str("<br>");
            rest = after;
            continue;
        }
        match c {
            '"' => out.push_str("#quot;"),
            '<' => out.push_str("#lt;"),
            '>' => out.push_str("#gt;"),
            '\n' => out.push_str("<br>"),
            c => out.push(c),
        }
        rest = &rest[c.len_utf8()..];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::text;

    #[test]
    fn label_text_escapes_quotes_and_angles_and_keeps_line_breaks() {
        assert_eq!(text("a\"b<c>\nd<br>e"), "a#quot;b#lt;c#gt;<br>d<br>e");
    }
}
