//! The network as Graphviz DOT: one cluster per network (nonterminals grouped in a
//! cluster per grammar), calls as dashed arrows to the cluster they enter, the
//! outcome points in the graph's caption. `dot -Tsvg` renders it.

use super::{EdgeKind, NodeKind, Rtn};
use crate::points::OutcomePoint;
use std::fmt::Write;

/// The DOT text of a network; `title` heads the picture (the file's name, say).
pub fn write(rtn: &Rtn, title: &str) -> String {
    let mut out = String::new();
    // Writing to a String cannot fail.
    let _ = write_to(rtn, title, &mut out);
    out
}

fn write_to(rtn: &Rtn, title: &str, out: &mut String) -> std::fmt::Result {
    writeln!(out, "digraph rtn {{")?;
    writeln!(
        out,
        "  graph [rankdir=LR, compound=true, newrank=true, fontname=\"Helvetica\", fontsize=12, \
         nodesep=0.25, ranksep=0.35, labelloc=t, labeljust=l, label={}];",
        quote_left(&caption(rtn, title))
    )?;
    writeln!(out, "  node [fontname=\"Helvetica\", fontsize=11];")?;
    writeln!(out, "  edge [fontname=\"Helvetica\", fontsize=10];")?;
    // Networks of one grammar share a cluster; the rest stand alone. Program order.
    let mut grammars: Vec<&str> = Vec::new();
    for n in &rtn.networks {
        if let Some(g) = n.grammar()
            && !grammars.contains(&g)
        {
            grammars.push(g);
        }
    }
    let mut done_grammar: Vec<&str> = Vec::new();
    for (ix, net) in rtn.networks.iter().enumerate() {
        match net.grammar() {
            None => network(rtn, ix, "  ", out)?,
            Some(g) if !done_grammar.contains(&g) => {
                done_grammar.push(g);
                writeln!(
                    out,
                    "  subgraph {} {{",
                    quote(&format!("cluster_grammar_{g}"))
                )?;
                writeln!(
                    out,
                    "    label={}; style=\"rounded\"; color=\"#888888\"; fontsize=12;",
                    quote(&format!("grammar {g}"))
                )?;
                for (j, other) in rtn.networks.iter().enumerate() {
                    if other.grammar() == Some(g) {
                        network(rtn, j, "    ", out)?;
                    }
                }
                writeln!(out, "  }}")?;
            }
            Some(_) => {}
        }
    }
    // The way on first and kept straight, then the failures beside it, then calls:
    // Graphviz orders a rank by the order edges come in.
    let to_failure = |e: &super::Edge| matches!(rtn.node(e.to).kind, NodeKind::Failure { .. });
    let mut edges: Vec<&super::Edge> = rtn.edges.iter().collect();
    edges.sort_by_key(|e| match e.kind {
        EdgeKind::Flow if !to_failure(e) => 0,
        EdgeKind::Flow | EdgeKind::Interrupt => 1,
        EdgeKind::Call => 2,
    });
    for e in edges {
        let from = &rtn.node(e.from).id;
        let to = &rtn.node(e.to).id;
        let mut attrs: Vec<String> = Vec::new();
        if !e.label.is_empty() {
            let mut text = e.label.clone();
            if let Some(p) = e.point
                && e.possible
            {
                text.push_str(&format!("\n(can end: {})", p.outcome()));
            }
            if !e.possible {
                text.push_str("\n(cannot happen)");
            }
            attrs.push(format!("label={}", quote(&text)));
        }
        match e.kind {
            EdgeKind::Flow if !to_failure(e) => attrs.push("weight=4".to_string()),
            EdgeKind::Flow => {}
            EdgeKind::Call => {
                // The arrow ends at the callee's frame; a recursive call stays inside
                // its own frame, which Graphviz cannot clip to.
                let net = rtn.node(e.to).network;
                if rtn.node(e.from).network != net {
                    attrs.push(format!(
                        "lhead={}",
                        quote(&format!("cluster_{}", rtn.network(net).id))
                    ));
                }
                attrs.push(
                    "style=dashed, color=\"#7a7a7a\", arrowhead=vee, constraint=false".to_string(),
                );
            }
            EdgeKind::Interrupt => {
                attrs.push("style=dashed, color=\"#b03a2e\", fontcolor=\"#b03a2e\"".to_string())
            }
        }
        if !e.possible {
            attrs.push("style=dotted, color=\"#aaaaaa\", fontcolor=\"#888888\"".to_string());
        }
        if to_failure(e) && e.kind == EdgeKind::Flow && e.possible {
            attrs.push("color=\"#b03a2e\", fontcolor=\"#b03a2e\"".to_string());
        }
        if attrs.is_empty() {
            writeln!(out, "  {} -> {};", quote(from), quote(to))?;
        } else {
            writeln!(
                out,
                "  {} -> {} [{}];",
                quote(from),
                quote(to),
                attrs.join(", ")
            )?;
        }
    }
    writeln!(out, "}}")
}

fn network(rtn: &Rtn, ix: usize, indent: &str, out: &mut String) -> std::fmt::Result {
    let net = &rtn.networks[ix];
    writeln!(
        out,
        "{indent}subgraph {} {{",
        quote(&format!("cluster_{}", net.id))
    )?;
    let style = if net.main {
        "style=\"filled,bold\"; fillcolor=\"#f7fbf2\"; color=\"#4d7c2a\";"
    } else {
        "style=\"filled\"; fillcolor=\"#fafafa\"; color=\"#bbbbbb\";"
    };
    writeln!(out, "{indent}  label={}; {style}", quote(&net.title()))?;
    for (_, n) in rtn.nodes_of(super::NetworkIx(ix)) {
        let mut text = n.label.clone();
        if let Some(d) = &n.detail {
            text.push('\n');
            text.push_str(d);
        }
        let attrs = match n.kind {
            NodeKind::Entry => "shape=circle, width=0.18, fixedsize=true, label=\"\", \
                 style=filled, fillcolor=\"#444444\""
                .to_string(),
            NodeKind::Exit if n.point == Some(OutcomePoint::Success) && !n.possible => {
                "shape=doublecircle, label=\"success\\n(cannot\\nhappen)\", style=dotted, \
                 color=\"#aaaaaa\", fontcolor=\"#888888\", fontsize=9, margin=0.02"
                    .to_string()
            }
            NodeKind::Exit if n.point == Some(OutcomePoint::Success) => format!(
                "shape=doublecircle, label={}, style=filled, fillcolor=\"#d9f2d0\", \
                 color=\"#2e7d32\", fontcolor=\"#1b5e20\", fontsize=10, margin=0.02",
                quote("success")
            ),
            NodeKind::Exit => "shape=doublecircle, width=0.14, fixedsize=true, label=\"\", \
                 tooltip=\"return\""
                .to_string(),
            NodeKind::Servo { .. } => {
                let hang = if n.point.is_some() {
                    ", tooltip=\"may never end: outcome point nonterminating\""
                } else {
                    ""
                };
                format!(
                    "shape=box, style=\"filled\", fillcolor=\"#dbe9f6\", color=\"#2f5d8a\", \
                     label={}{hang}",
                    quote(&text)
                )
            }
            NodeKind::CallTask { .. } => format!(
                "shape=box3d, style=\"filled\", fillcolor=\"#e8f3dc\", color=\"#4d7c2a\", label={}",
                quote(&text)
            ),
            NodeKind::CallNonterminal { .. } => format!(
                "shape=box, style=\"rounded,dashed\", color=\"#555555\", label={}",
                quote(&text)
            ),
            NodeKind::Condition { .. } => format!(
                "shape=diamond, style=\"filled\", fillcolor=\"#fff4cc\", color=\"#a07800\", \
                 margin=0.02, label={}",
                quote(&format!("{text}?"))
            ),
            NodeKind::Fork | NodeKind::Join => {
                "shape=box, width=0.07, height=0.45, fixedsize=true, label=\"\", \
                 style=filled, fillcolor=black"
                    .to_string()
            }
            NodeKind::Failure { .. } if n.possible => "shape=octagon, style=filled, \
                 fillcolor=\"#f8d7da\", color=\"#b03a2e\", fontcolor=\"#7b1f16\", fontsize=10, \
                 margin=0.02, label=\"failure\""
                .to_string(),
            NodeKind::Failure { .. } => "shape=octagon, style=\"dotted\", color=\"#aaaaaa\", \
                 fontcolor=\"#888888\", fontsize=10, margin=0.02, label=\"cannot\\nhappen\""
                .to_string(),
        };
        writeln!(out, "{indent}  {} [{attrs}];", quote(&n.id))?;
    }
    writeln!(out, "{indent}}}")
}

/// `fig1.task: main T` and the outcome points, grouped by outcome.
fn caption(rtn: &Rtn, title: &str) -> String {
    let mut text = format!("{title}: main {}", rtn.main_name);
    let group = |outcome: crate::Outcome| -> Vec<String> {
        rtn.points
            .iter()
            .filter(|p| p.point.outcome() == outcome && p.point != OutcomePoint::Success)
            .map(|p| {
                if p.possible {
                    p.name.clone()
                } else {
                    format!("{} (cannot happen)", p.name)
                }
            })
            .collect()
    };
    text.push_str(&format!("\noutcome points ({}):", rtn.points.len()));
    let mut success = Vec::new();
    if let Some(p) = rtn.points.iter().find(|p| p.point == OutcomePoint::Success) {
        success.push(if p.possible {
            "at the end".to_string()
        } else {
            "at the end (cannot happen)".to_string()
        });
    }
    success.extend(group(crate::Outcome::Success));
    for (name, list) in [
        ("success", success),
        ("failure", group(crate::Outcome::Failure)),
        (
            "nonterminating (the servo never ends)",
            group(crate::Outcome::Nonterminating),
        ),
    ] {
        if !list.is_empty() {
            text.push_str(&format!("\n  {name}: {}", list.join(", ")));
        }
    }
    text
}

/// A DOT double-quoted id or label; `\n` becomes a left-justified line break.
fn quote(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A DOT label whose lines are left-justified (`\l` ends each line).
fn quote_left(s: &str) -> String {
    let lines: Vec<String> = s.split('\n').map(quote).collect();
    let inner: Vec<&str> = lines.iter().map(|q| &q[1..q.len() - 1]).collect();
    format!("\"{}\\l\"", inner.join("\\l"))
}

#[cfg(test)]
mod tests {
    use super::{quote, quote_left};

    #[test]
    fn a_left_justified_label_ends_every_line_with_l() {
        assert_eq!(quote_left("a\nb\\n"), "\"a\\lb\\\\n\\l\"");
    }

    #[test]
    fn quoting_escapes_quotes_backslashes_and_newlines() {
        assert_eq!(quote("a\"b\\c\nd"), "\"a\\\"b\\\\c\\nd\"");
    }
}
