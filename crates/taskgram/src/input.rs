//! Reading user files and turning problems with them into messages with a
//! place (exit code 2).

use std::path::{Path, PathBuf};
use taskgram_exec::vocab::Cell;
use taskgram_language::{Diagnostic, Program, Source, render_all};
use taskgram_traces::Analysis;

/// Bad input: the message is ready to print (it already names the file,
/// line and column where there is one).
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("error: cannot read `{}`: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{rendered}error: `{}` has {count} error{}", path.display(), if *count == 1 { "" } else { "s" })]
    Program {
        path: PathBuf,
        rendered: String,
        count: usize,
    },
    #[error("error: {0}")]
    Other(String),
}

impl From<taskgram_suite::SuiteError> for InputError {
    fn from(e: taskgram_suite::SuiteError) -> InputError {
        use taskgram_suite::SuiteError;
        match e {
            SuiteError::Read { path, source } => InputError::Read { path, source },
            SuiteError::Diagnostics {
                path,
                rendered,
                count,
            } => InputError::Program {
                path,
                rendered,
                count,
            },
            other => InputError::Other(other.to_string()),
        }
    }
}

/// A program loaded from a file, with its analysis and source.
#[derive(Debug)]
pub struct Loaded {
    pub source: Source,
    pub program: Program,
    pub analysis: Analysis,
}

impl Loaded {
    /// Warnings, rendered.
    pub fn warnings(&self, color: bool) -> String {
        render_all(&self.analysis.diagnostics, &self.source, color)
    }
}

pub fn read(path: &Path) -> Result<String, InputError> {
    std::fs::read_to_string(path).map_err(|source| InputError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// Read, parse, resolve and analyse a `.task` file, and check it against the executor's
/// vocabulary without a world ([`check_vocabulary`] with [`Cell::any`]).
pub fn load_program(path: &Path, color: bool) -> Result<Loaded, InputError> {
    let text = read(path)?;
    load_program_text(path, text, color)
}

/// [`load_program`] of a text; `path` names it in messages.
pub fn load_program_text(path: &Path, text: String, color: bool) -> Result<Loaded, InputError> {
    let loaded = analyse_program_text(path, text, color)?;
    let diags = taskgram_exec::vocab::check(&loaded.program, &Cell::any());
    check_vocabulary(path, loaded, diags, color)
}

/// Read, parse, resolve and analyse a `.task` file, without the vocabulary check (for a
/// caller that checks it in a world).
pub fn analyse_program(path: &Path, color: bool) -> Result<Loaded, InputError> {
    let text = read(path)?;
    analyse_program_text(path, text, color)
}

fn analyse_program_text(path: &Path, text: String, color: bool) -> Result<Loaded, InputError> {
    let source = Source::new(path.display().to_string(), text);
    match taskgram_traces::analyse_source(&source.text) {
        Ok((program, analysis)) => Ok(Loaded {
            source,
            program,
            analysis,
        }),
        Err(diags) => Err(program_error(path, &source, &diags, color)),
    }
}

/// The program, unless the vocabulary check gave an error: then bad input, with the
/// analysis's warnings before the check's diagnostics.
pub fn check_vocabulary(
    path: &Path,
    loaded: Loaded,
    diags: Vec<Diagnostic>,
    color: bool,
) -> Result<Loaded, InputError> {
    if !diags.iter().any(Diagnostic::is_error) {
        return Ok(loaded);
    }
    let all: Vec<Diagnostic> = loaded
        .analysis
        .diagnostics
        .iter()
        .cloned()
        .chain(diags)
        .collect();
    Err(program_error(path, &loaded.source, &all, color))
}

/// A program checked against the world of the scenario at `scenario` (its objects, and
/// its monitors' mode): `taskgram analyse --scenario`.
pub fn load_program_in_world(
    path: &Path,
    scenario: &Path,
    color: bool,
) -> Result<Loaded, InputError> {
    let loaded = analyse_program(path, color)?;
    let diags = taskgram_exec::scenario::check_in_world(
        scenario,
        taskgram_exec::LoadOptions::default(),
        &loaded.program,
    )
    .map_err(|e| scenario_error(e, color))?;
    check_vocabulary(path, loaded, diags, color)
}

pub fn program_error(
    path: &Path,
    source: &Source,
    diags: &[Diagnostic],
    color: bool,
) -> InputError {
    InputError::Program {
        path: path.to_path_buf(),
        rendered: render_all(diags, source, color),
        count: diags.iter().filter(|d| d.is_error()).count(),
    }
}

/// Load a scenario, turning every problem into a message with its place.
pub fn load_scenario(path: &Path, color: bool) -> Result<taskgram_exec::Scenario, InputError> {
    load_scenario_with(path, taskgram_exec::LoadOptions::default(), color)
}

/// [`load_scenario`] with options beyond the file's (`--sensed`).
pub fn load_scenario_with(
    path: &Path,
    options: taskgram_exec::LoadOptions,
    color: bool,
) -> Result<taskgram_exec::Scenario, InputError> {
    taskgram_exec::Scenario::load_with(path, options).map_err(|e| scenario_error(e, color))
}

/// Load a scenario from its text (a point of a sweep); `path` places it,
/// for the files it names and for messages.
pub fn load_scenario_text(
    path: &Path,
    text: String,
    color: bool,
) -> Result<taskgram_exec::Scenario, InputError> {
    taskgram_exec::Scenario::from_text(path, text).map_err(|e| scenario_error(e, color))
}

/// Build a loaded scenario's world (URDF, meshes, objects); a refusal is bad input that
/// points into the scenario.
pub fn build_sim(
    scenario: &taskgram_exec::Scenario,
    color: bool,
) -> Result<taskgram_exec::Sim, InputError> {
    scenario.build_sim().map_err(|e| scenario_error(e, color))
}

fn scenario_error(e: taskgram_exec::LoadError, color: bool) -> InputError {
    use taskgram_exec::LoadError;
    match e {
        LoadError::Io { path, source } => InputError::Read { path, source },
        LoadError::Diagnostics { file, diagnostics } => InputError::Program {
            path: PathBuf::from(&file.name),
            rendered: render_all(&diagnostics, &file, color),
            count: diagnostics.iter().filter(|d| d.is_error()).count(),
        },
    }
}
