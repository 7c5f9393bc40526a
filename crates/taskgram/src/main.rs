//! `taskgram`: argument parsing only; the work is in the library.

use clap::{Parser, Subcommand};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use taskgram::bench;
use taskgram::commands::{
    analyse, check, explain, export, graph, run as run_cmd, test, trace as trace_cmd, traces,
    verify,
};
use taskgram::{Format, InputError, exit, load_program};

#[derive(Parser, Debug)]
#[command(
    name = "taskgram",
    version,
    about = "Task grammars for robot programs: predict every way a program can end, run it on a simulated arm, check the trace.",
    long_about = "Task grammars for robot programs (after Vijaykumar et al., 1987).\n\n\
A task program (.task) names tasks (a goal, a control strategy, an invariant) and grammars that \
compose them with sequence, alternation, parallel strings (a, b) and conditionals (σ <> β), \
(σ <> β else γ). taskgram predicts every trace the program can produce, tells whether a given \
trace is one of them, lists the outcome points (each distinct way the program can end), and \
verifies properties in temporal logic over every trace at once.",
    after_help = "Examples:\n  \
taskgram traces scenarios/paper-fig1/fig1.task\n  \
taskgram traces scenarios/examples/search.task --max-len 8 --format json\n  \
taskgram check scenarios/paper-fig1/fig1.task --trace \"C_P G_P C_Q ¬I_Q\"\n  \
taskgram run scenarios/paper-fig1/nominal.toml\n  \
taskgram analyse scenarios/paper-fig1/fig1.task\n  \
taskgram verify scenarios/paper-fig1/fig1.task --property \"eventually success\"\n  \
taskgram graph scenarios/paper-fig1/fig1.task --format svg -o fig1.svg\n\n\
Exit status: 0 ok / member / holds; 1 not a member / does not hold; 2 bad input (with file, line and column)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Colour diagnostics: auto (when stderr is a terminal), always, never.
    #[arg(long, global = true, default_value = "auto", value_parser = ["auto", "always", "never"])]
    color: String,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// List the predicted language: every trace the program can produce,
    /// grouped by outcome, then its outcome points with a shortest example.
    #[command(
        after_help = "Without --max-len a finite language is listed whole, and an infinite one up to 10 events.\n\
The listing streams: memory does not grow with the number of traces printed.\n\n\
Example:\n  taskgram traces scenarios/paper-fig1/fig1.task"
    )]
    Traces {
        /// The .task file.
        file: PathBuf,
        /// List exactly the members of at most N events.
        #[arg(long, value_name = "N")]
        max_len: Option<usize>,
        /// Stop after this many traces (the output then says it is truncated).
        #[arg(long, value_name = "N", default_value_t = traces::DEFAULT_LIMIT)]
        limit: usize,
        /// Stop after this much work (a unit is one derivation step, about a
        /// microsecond): a program can have exponentially many traces, or derivations in
        /// flight, in the bound; the output then says it stopped.
        #[arg(long, value_name = "UNITS", default_value_t = traces::DEFAULT_WORK_LIMIT)]
        work_limit: u64,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Decide whether a trace is in the predicted language, without
    /// enumerating it. A non-member gets the longest matching prefix, the
    /// events allowed next and the event that broke it.
    #[command(
        after_help = "Events are separated by spaces; negation may be written ¬, ! or `not `.\n\n\
Examples:\n  taskgram check fig1.task --trace \"C_P G_P C_Q\"\n  taskgram check fig1.task --trace-file run.json\n\n\
Exit status: 0 member, 1 not a member, 2 bad input."
    )]
    Check {
        /// The .task file (not with --recording, which holds its program).
        #[arg(required_unless_present = "recording")]
        file: Option<PathBuf>,
        /// The trace, e.g. "C_P G_P C_Q ¬I_Q".
        #[arg(
            long,
            conflicts_with_all = ["trace_file", "recording"],
            required_unless_present_any = ["trace_file", "recording"]
        )]
        trace: Option<String>,
        /// Check the trace recorded in an MCAP file against the program stored in it.
        #[arg(long, value_name = "RECORDING.mcap", conflicts_with_all = ["trace_file", "file"])]
        recording: Option<PathBuf>,
        /// A file holding the trace: events separated by whitespace, or JSON
        /// with an `events` array (as `taskgram run --format json` prints).
        #[arg(long, value_name = "FILE")]
        trace_file: Option<PathBuf>,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Run a scenario headless on the simulated arm: prints the realized
    /// trace with times, the outcome, whether it is a member of the
    /// predicted language and matches the scenario's expectation.
    #[command(
        after_help = "Examples:\n  taskgram run scenarios/paper-fig1/nominal.toml\n  \
taskgram run scenarios/paper-fig1/nominal.toml --mcap run.mcap --rrd run.rrd\n  \
taskgram run scenarios/paper-fig1/nominal.toml --mcap run.mcap --log-every 1   # every 1 ms tick\n\n\
Open run.rrd with the rerun viewer (pip install rerun-sdk==0.36.3; `rerun run.rrd`), run.mcap with Foxglove.\n\
Ctrl-C stops the run cleanly: the recordings are closed and the partial result printed.\n\
A run still going after 2 s shows its simulated time and real-time factor on stderr (on a terminal).\n\n\
Exit status: 0 when the trace is a member, matches the expectation and every recording was written in full; 1 otherwise; 2 bad input."
    )]
    Run {
        /// The scenario file (.toml).
        scenario: PathBuf,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
        /// Record the run to an MCAP file (Foxglove schemas; opens in Foxglove and rerun).
        #[arg(long, value_name = "FILE")]
        mcap: Option<PathBuf>,
        /// Record the run to a rerun .rrd file.
        #[arg(long, value_name = "FILE")]
        rrd: Option<PathBuf>,
        /// Start the rerun viewer on the .rrd file when the run ends.
        #[arg(long, requires = "rrd")]
        spawn: bool,
        /// Record every N-th control tick: the default 10 is 100 Hz at the default 1 ms step,
        /// enough to follow the motion and the forces in a viewer, at a tenth of the size;
        /// 1 records every tick. Trace events are always recorded, at the tick they happen.
        #[arg(long, value_name = "N", default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..))]
        log_every: u64,
        /// Evaluate goals, invariants and conditions only from what a real robot senses (the
        /// wrist F/T sensor as biased, noisy and filtered as the scenario says, the joints,
        /// the gripper, the cell's nominal model), whatever the scenario's `[monitors] mode`:
        /// oracle predicates are refused with their sensed alternative.
        #[arg(long)]
        sensed: bool,
    },
    /// The realized trace recovered from an MCAP recording alone.
    #[command(
        after_help = "Example:\n  taskgram run scenarios/paper-fig1/nominal.toml --mcap run.mcap\n  taskgram trace run.mcap\n  taskgram check --recording run.mcap"
    )]
    Trace {
        /// The MCAP file written by `taskgram run --mcap`.
        recording: PathBuf,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Verify properties over every trace of the program: each holds, or a shortest
    /// trace that breaks it, with its outcome.
    #[command(after_help = verify::VERIFY_HELP)]
    Verify {
        /// The .task file; its `property NAME = FORMULA;` items are checked.
        file: PathBuf,
        /// Check this formula too (repeatable), e.g. "always (C_R -> once G_Q)".
        #[arg(long = "property", value_name = "FORMULA")]
        properties: Vec<String>,
        /// Where the answer cannot be exact (a parallel string around recursion): check the
        /// traces of at most N events.
        #[arg(long, value_name = "N", default_value_t = traces::DEFAULT_INFINITE_MAX_LEN)]
        max_len: usize,
        /// Stop exploring after this much work (a unit is one derivation step, a fraction of
        /// a microsecond); the output then says up to which length it checked.
        #[arg(long, value_name = "UNITS", default_value_t = traces::DEFAULT_WORK_LIMIT)]
        work_limit: u64,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// A recording's signals as CSV files, one per signal group (wrench, joints, tool pose,
    /// servo commands, predicate margins, events, active tasks), for pandas or a spreadsheet.
    #[command(after_help = export::EXPORT_HELP)]
    Export {
        /// The MCAP file written by `taskgram run --mcap`.
        recording: PathBuf,
        /// Write the CSV files into DIR (created if needed).
        #[arg(long, value_name = "DIR")]
        csv: PathBuf,
    },
    /// Static analysis: warnings, whether the language is finite, and the
    /// outcome points with a shortest example trace for each.
    #[command(
        after_help = "Examples:\n  taskgram analyse scenarios/paper-fig1/fig1.task\n  \
taskgram analyse scenarios/paper-fig1/fig1.task --scenario scenarios/paper-fig1/nominal.toml\n\n\
Every command that reads a .task file checks its vocabulary (strategies, laws, axes,\n\
parameters, predicates, signals); object names, which only a world decides, are\n\
checked with --scenario.\n\n\
Exit status: 0; 2 for bad input (a program or scenario with errors)."
    )]
    Analyse {
        file: PathBuf,
        /// Also check the program's object names against this scenario's world (and, if it
        /// asks for sensed monitors, refuse what only the simulator knows), as `run` does.
        #[arg(long, value_name = "SCENARIO")]
        scenario: Option<PathBuf>,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Draw the program as a Recursive Transition Network: one network per nonterminal
    /// and composite task, servos with their goal and invariant exits, outcome points
    /// marked. DOT (for Graphviz), Mermaid (GitHub draws it in Markdown) or SVG.
    #[command(after_help = graph::GRAPH_HELP)]
    Graph {
        /// The .task file.
        file: PathBuf,
        #[arg(long, value_enum, default_value_t = graph::GraphFormat::Dot)]
        format: graph::GraphFormat,
        /// Write the picture to OUT instead of standard output.
        #[arg(short = 'o', long = "output", value_name = "OUT")]
        output: Option<PathBuf>,
    },
    /// What a diagnostic code means, with a minimal example and the fix (as
    /// `rustc --explain`); without a code, every code with its title.
    #[command(
        after_help = "Examples:\n  taskgram explain E0350\n  taskgram explain\n\n\
Every code is explained in docs/errors.md.\n\n\
Exit status: 0; 2 for a code taskgram does not have (with the closest codes)."
    )]
    Explain {
        /// The code as diagnostics print it, `error[E0350]`: E0350 (or e0350, 0350).
        code: Option<String>,
    },
    /// Run a suite of scenarios in parallel (sweeps expanded): each run's
    /// trace, membership, expectation and outcome point, and the trace
    /// coverage of each program.
    #[command(after_help = test::TEST_HELP)]
    Test(test::TestArgs),
    /// Merge the JSON reports of shards (`taskgram test --shard i/n
    /// --output FILE`) into the report of the whole suite.
    #[command(after_help = test::MERGE_HELP)]
    Merge(test::MergeArgs),
    /// Measure, side by side in one run: the executor's tick against the bare physics step,
    /// recording on against off (and its cost a run and a logged tick), the vendor arms (the
    /// Panda against its setting before issue 19), the real-time factor by solver iterations,
    /// analysis scaling and peak memory (the figures of BENCHMARKS.md), then the figures with
    /// targets in one table. Build with --release.
    #[command(
        after_help = "Run from the repository root:\n  cargo run --release -p taskgram -- bench\n  \
taskgram bench --only tick --only analysis\n\n\
Sections: tick, record, arms, solver, analysis, memory. Tables go to stdout, progress to \
stderr; the last table, `## targets`, lists each figure with its goal and whether it was met."
    )]
    Bench {
        /// The figure-1 scenario: its world, its program and its compliant slide `R`.
        #[arg(long, default_value = "scenarios/paper-fig1/nominal.toml")]
        scenario: PathBuf,
        /// Where to look for the bundled programs (`.task`, searched recursively).
        #[arg(long, default_value = "scenarios")]
        programs: PathBuf,
        /// Run only this section (repeatable): tick, record, arms, solver, analysis, memory.
        #[arg(long, value_name = "SECTION")]
        only: Vec<String>,
        /// Small sizes and single runs: checks the suite works; the figures mean little.
        #[arg(long)]
        quick: bool,
        /// Internal: run the memory section's child in this scratch directory.
        #[arg(long, hide = true, value_name = "DIR")]
        memory_child: Option<PathBuf>,
        #[arg(long, hide = true, default_value_t = 60.0)]
        memory_secs: f64,
        #[arg(long, hide = true)]
        memory_log_every: Option<u64>,
    },
}

fn main() -> ExitCode {
    // Deeply nested programs are refused by the parser, but analysis of
    // large generated grammars recurses; give it a generous stack.
    let worker = std::thread::Builder::new()
        .stack_size(256 << 20)
        .spawn(real_main)
        .map(|h| h.join());
    match worker {
        Ok(Ok(code)) => ExitCode::from(code as u8),
        _ => ExitCode::from(70),
    }
}

fn real_main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                exit::BAD_INPUT
            } else {
                exit::OK
            };
        }
    };
    let color = match cli.color.as_str() {
        "always" => true,
        "never" => false,
        _ => std::io::stderr().is_terminal(),
    };
    match run(cli.command, color) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("{e}");
            exit::BAD_INPUT
        }
    }
}

fn run(command: Command, color: bool) -> Result<i32, InputError> {
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut err = std::io::stderr();
    let io = |e: std::io::Error| InputError::Other(format!("writing output: {e}"));
    let code = match command {
        Command::Traces {
            file,
            max_len,
            limit,
            work_limit,
            format,
        } => {
            let loaded = load_program(&file, color)?;
            let _ = write!(err, "{}", loaded.warnings(color));
            traces::run(
                &loaded,
                &traces::TracesConfig {
                    max_len,
                    limit,
                    work_limit,
                    format,
                },
                &mut out,
                &mut err,
            )
            .map_err(io)?;
            exit::OK
        }
        Command::Check {
            recording: Some(rec),
            format,
            ..
        } => {
            let run = trace_cmd::read(&rec)?;
            let loaded = trace_cmd::program(&rec, &run, color)?;
            let trace = trace_cmd::events(&run)
                .iter()
                .map(|e| e.label.clone())
                .collect();
            let member =
                check::run(&loaded, &check::CheckConfig { trace, format }, &mut out).map_err(io)?;
            if member { exit::OK } else { exit::FAIL }
        }
        Command::Export { recording, csv } => {
            export::run(&recording, &csv, &mut out)?;
            exit::OK
        }
        Command::Trace { recording, format } => {
            let run = trace_cmd::read(&recording)?;
            trace_cmd::print(&recording, &run, format, &mut out).map_err(io)?;
            exit::OK
        }
        Command::Check {
            file,
            trace,
            trace_file,
            format,
            ..
        } => {
            let Some(file) = file else {
                return Err(InputError::Other("give the program's .task file".into()));
            };
            let loaded = load_program(&file, color)?;
            let _ = write!(err, "{}", loaded.warnings(color));
            let trace = match (trace, trace_file) {
                (Some(t), _) => taskgram_traces::split_events(&t),
                (None, Some(path)) => {
                    let text = taskgram::input::read(&path)?;
                    check::parse_trace_text(&text)
                        .map_err(|e| InputError::Other(format!("{}: {e}", path.display())))?
                }
                (None, None) => {
                    return Err(InputError::Other("give --trace or --trace-file".into()));
                }
            };
            let member =
                check::run(&loaded, &check::CheckConfig { trace, format }, &mut out).map_err(io)?;
            if member { exit::OK } else { exit::FAIL }
        }
        Command::Run {
            scenario,
            format,
            mcap,
            rrd,
            spawn,
            log_every,
            sensed,
        } => {
            let options = taskgram_exec::LoadOptions {
                monitors: sensed.then_some(taskgram_exec::vocab::MonitorMode::Sensed),
            };
            let sc = taskgram::input::load_scenario_with(&scenario, options, color)?;
            let _ = write!(
                err,
                "{}",
                taskgram_language::render_all(&sc.warnings, &sc.program_source, color)
            );
            let cfg = run_cmd::RunConfig {
                scenario,
                format,
                mcap,
                rrd,
                spawn,
                log_every,
            };
            // The world first: a URDF that does not load must leave no recording behind.
            let sim = taskgram::input::build_sim(&sc, color)?;
            // Ctrl-C from here on stops the run cleanly and closes the recordings.
            let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
            let flag = stop.clone();
            let _ =
                ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::Relaxed));
            let mut recorder = run_cmd::recorders(&cfg)?;
            // Without a sink, no tick is logged: the per-tick samples are not even built.
            let log_every = if recorder.is_empty() {
                0
            } else {
                cfg.log_every
            };
            // No per-tick samples: nothing here reads them, and a long run's memory stays flat.
            let opts = taskgram_exec::RunOptions {
                log_every,
                stop: Some(stop),
                keep_samples: false,
            };
            let progress = std::io::stderr().is_terminal();
            let finished =
                run_cmd::execute_showing_progress(&sc, sim, &mut recorder, &opts, progress);
            run_cmd::print(&sc, &finished, format, &mut out).map_err(io)?;
            out.flush().map_err(io)?;
            if let Some(e) = &finished.report.recording_error {
                // Said once, here; the MCAP summary also records it.
                let _ = writeln!(err, "warning: the recording is incomplete: {e}");
            }
            if cfg.spawn
                && let Some(rrd) = &cfg.rrd
                && let Err(e) = taskgram_record::spawn_viewer(rrd)
            {
                let _ = writeln!(err, "{e}");
            }
            // A recording that lost data is a failed run: the user asked for the evidence.
            if finished.report.passed() && finished.report.recording_error.is_none() {
                exit::OK
            } else {
                exit::FAIL
            }
        }
        Command::Verify {
            file,
            properties,
            max_len,
            work_limit,
            format,
        } => {
            let loaded = load_program(&file, color)?;
            let _ = write!(err, "{}", loaded.warnings(color));
            let cfg = verify::VerifyConfig {
                properties,
                max_len,
                work_limit,
                format,
            };
            if verify::run(&loaded, &cfg, color, &mut out, &mut err)? {
                exit::OK
            } else {
                exit::FAIL
            }
        }
        Command::Analyse {
            file,
            scenario,
            format,
        } => {
            let loaded = match &scenario {
                Some(s) => taskgram::input::load_program_in_world(&file, s, color)?,
                None => load_program(&file, color)?,
            };
            let _ = write!(err, "{}", loaded.warnings(color));
            let levels = analyse::level_warnings(&loaded);
            let _ = write!(
                err,
                "{}",
                taskgram_language::render_all(&levels, &loaded.source, color)
            );
            analyse::run(&loaded, format, &mut out).map_err(io)?;
            exit::OK
        }
        Command::Graph {
            file,
            format,
            output,
        } => {
            let loaded = load_program(&file, color)?;
            let _ = write!(err, "{}", loaded.warnings(color));
            graph::run(&loaded, &graph::GraphConfig { format, output }, &mut out)?;
            exit::OK
        }
        Command::Explain { code } => {
            explain::run(code.as_deref(), &mut out)?;
            exit::OK
        }
        Command::Test(args) => test::main(&args, &mut out)?,
        Command::Merge(args) => test::merge_main(&args, &mut out)?,
        Command::Bench {
            scenario,
            programs,
            only,
            quick,
            memory_child,
            memory_secs,
            memory_log_every,
        } => {
            if let Some(dir) = memory_child {
                bench::memory_child(&scenario, &dir, memory_secs, memory_log_every, &mut out)?;
            } else {
                let cfg = bench::BenchConfig {
                    scenario,
                    programs_dir: programs,
                    only,
                    quick,
                };
                bench::run(&cfg, &mut out, &mut err)?;
            }
            exit::OK
        }
    };
    out.flush().map_err(io)?;
    Ok(code)
}
