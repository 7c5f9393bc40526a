//! `taskgram graph FILE [--format dot|mermaid|svg] [-o OUT]`: the program as a
//! Recursive Transition Network ([`taskgram_traces::rtn`]), written as Graphviz DOT,
//! as Mermaid, or as SVG by Graphviz's `dot`.

use crate::input::{InputError, Loaded};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use taskgram_traces::rtn::{self, Rtn};

/// `taskgram graph --help`, after the options.
pub const GRAPH_HELP: &str = "\
One network per nonterminal and per composite task. A servo C_t is a box that leaves by its
goal G_t and fails by its invariant ¬I_t; a conditional forks on σ / ¬σ; a parallel string
forks into its branches and joins after them; a nonterminal or a composite task C_T is a
call (a dashed arrow into its network, which returns at its exit). Outcome points are marked:
success at the main network's exit, failures on the red nodes, and the caption lists them all
(every servo box is also the point where the program can run forever).

Examples:
  taskgram graph scenarios/paper-fig1/fig1.task                       # DOT on stdout
  taskgram graph scenarios/paper-fig1/fig1.task | dot -Tpng -o fig1.png
  taskgram graph scenarios/paper-fig1/fig1.task --format svg -o fig1.svg
  taskgram graph scenarios/examples/search.task --format mermaid > search.mmd

DOT is rendered by Graphviz (`apt-get install graphviz`, `brew install graphviz`): `dot -Tsvg`,
`dot -Tpng`; --format svg runs `dot -Tsvg` for you. GitHub draws Mermaid in Markdown: paste the
output into a README between ```mermaid and ``` lines.

Exit status: 0; 2 for bad input (with file, line and column) or when --format svg finds no `dot`.";

/// What `graph` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum GraphFormat {
    /// Graphviz DOT.
    #[default]
    Dot,
    /// A Mermaid flowchart (GitHub renders it in Markdown).
    Mermaid,
    /// SVG, drawn by Graphviz's `dot -Tsvg` (must be installed).
    Svg,
}

#[derive(Debug, Clone)]
pub struct GraphConfig {
    pub format: GraphFormat,
    /// Write here instead of standard output.
    pub output: Option<PathBuf>,
}

/// The picture's text (or SVG bytes) for a loaded program.
pub fn render(loaded: &Loaded, format: GraphFormat) -> Result<Vec<u8>, InputError> {
    let graph = Rtn::new(&loaded.program, &loaded.analysis);
    let title = Path::new(&loaded.source.name)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| loaded.source.name.clone());
    Ok(match format {
        GraphFormat::Dot => rtn::dot::write(&graph, &title).into_bytes(),
        GraphFormat::Mermaid => rtn::mermaid::write(&graph, &title).into_bytes(),
        GraphFormat::Svg => dot_svg(&rtn::dot::write(&graph, &title))?,
    })
}

/// Write the picture where the configuration says.
pub fn run(loaded: &Loaded, cfg: &GraphConfig, out: &mut dyn Write) -> Result<(), InputError> {
    let bytes = render(loaded, cfg.format)?;
    match &cfg.output {
        Some(path) => std::fs::write(path, &bytes)
            .map_err(|e| InputError::Other(format!("cannot write `{}`: {e}", path.display()))),
        None => out
            .write_all(&bytes)
            .map_err(|e| InputError::Other(format!("writing output: {e}"))),
    }
}

/// Graphviz's `dot -Tsvg` on a DOT text.
fn dot_svg(dot: &str) -> Result<Vec<u8>, InputError> {
    let child = Command::new("dot")
        .arg("-Tsvg")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn();
    let mut child = match child {
        Ok(c) => c,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(InputError::Other(
                "--format svg needs Graphviz's `dot`, which is not installed: install graphviz \
                 (`apt-get install graphviz`, `brew install graphviz`), and meanwhile use \
                 `--format dot` and render it elsewhere"
                    .into(),
            ));
        }
        Err(e) => return Err(InputError::Other(format!("cannot run `dot`: {e}"))),
    };
    // A writer thread: `dot` may fill its stdout before it has read all of stdin.
    let mut stdin = child.stdin.take();
    let text = dot.as_bytes().to_vec();
    let writer = std::thread::spawn(move || {
        if let Some(s) = stdin.as_mut() {
            let _ = s.write_all(&text);
        }
        drop(stdin);
    });
    let output = child
        .wait_with_output()
        .map_err(|e| InputError::Other(format!("running `dot`: {e}")))?;
    let _ = writer.join();
    if !output.status.success() {
        return Err(InputError::Other(format!(
            "`dot -Tsvg` failed ({}): {}",
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        )));
    }
    Ok(output.stdout)
}
