//! Scenario files (`scenarios/**/*.toml`): the program, the world (robot,
//! objects, sensor), run limits, faults at given times, and the expected
//! outcome. See `docs/scenarios.md` for the format.

use serde::Deserialize;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use taskgram_language::{Diagnostic, Program, Source, Span};
use taskgram_sim::{Bounds, ObjectSpec, SensorSpec, Sim, WorldSpec};
use taskgram_traces::Analysis;

use crate::vocab::{self, Cell, MonitorMode, Plans};

mod world_errors;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Shown in reports; default: the file's stem.
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub description: Option<String>,
    /// The `.task` program, relative to the scenario file.
    pub program: String,
    pub world: WorldSpec,
    #[serde(default)]
    pub run: RunSpec,
    #[serde(default)]
    pub faults: Vec<Fault>,
    #[serde(default)]
    pub expect: Expect,
    /// How the program's goals, invariants and conditions read the world.
    #[serde(default)]
    pub monitors: MonitorsSpec,
    /// Parameters to vary, expanded into runs by `taskgram test` (see
    /// `docs/testing.md`). A single run (`taskgram run`) uses the values
    /// written in the rest of the file and ignores this table.
    #[serde(default)]
    pub sweep: Option<toml::Table>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// The run ends (nonterminating) after this much simulated time.
    #[serde(default = "default_max_sim_secs")]
    pub max_sim_secs: f64,
}

fn default_max_sim_secs() -> f64 {
    30.0
}

/// The longest run a scenario may ask for: an hour of simulated time (3.6 million ticks at
/// 1 ms). Past this a typo (`max_sim_secs = 36000`) would tie up the machine for hours.
pub const MAX_SIM_SECS_LIMIT: f64 = 3600.0;

impl RunSpec {
    /// [`RunSpec::max_sim_secs`], s.
    pub const MAX_SIM_SECS: Bounds = Bounds::above(
        0.0,
        MAX_SIM_SECS_LIMIT,
        "an hour of simulated time; past it a typo would tie up the machine for hours",
    );
}

impl Default for RunSpec {
    fn default() -> Self {
        RunSpec {
            max_sim_secs: default_max_sim_secs(),
        }
    }
}

/// `[monitors]`: how the program's predicates read the world.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonitorsSpec {
    /// `oracle` (the default): the simulator's truth is allowed (per-object contact forces,
    /// objects' poses); `sensed`: only what a real robot senses, so that sensor bias, noise
    /// and filtering reach every monitor.
    #[serde(default)]
    pub mode: MonitorMode,
}

/// How to load a scenario beyond what its file says.
#[derive(Debug, Clone, Copy, Default)]
pub struct LoadOptions {
    /// Evaluate the monitors so whatever the file's `[monitors] mode` says
    /// (`taskgram run --sensed`).
    pub monitors: Option<MonitorMode>,
}

/// Something that happens to the world at a given simulated time
/// (`at_secs`), written `[[faults]]` with a `kind`.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Fault {
    /// The object disappears.
    Remove { at_secs: f64, object: String },
    /// The object is teleported.
    Move {
        at_secs: f64,
        object: String,
        position: [f64; 3],
        #[serde(default)]
        rpy: [f64; 3],
    },
    /// A new object appears.
    Add { at_secs: f64, object: ObjectSpec },
    /// The gripper lets go of what it holds: it opens, whatever the servos command.
    Detach { at_secs: f64 },
    /// A force pushes on the tool, world frame, for `duration_secs`.
    Force {
        at_secs: f64,
        force_n: [f64; 3],
        duration_secs: f64,
    },
    /// The F/T sensor's offset becomes `bias` (sensor frame, N and N·m).
    Bias { at_secs: f64, bias: [f64; 6] },
}

impl Fault {
    /// When a fault happens, s: within the longest run.
    pub const AT_SECS: Bounds = Bounds::closed(0.0, MAX_SIM_SECS_LIMIT, "");
    /// How long a force fault pushes, s.
    pub const DURATION_SECS: Bounds = Bounds::above(0.0, MAX_SIM_SECS_LIMIT, "");
    /// Each component of a force fault's push, N.
    pub const FORCE_N: Bounds = Bounds::symmetric(
        1000.0,
        "a kilonewton at the tool is beyond what any arm's joints resist",
    );

    pub fn at_secs(&self) -> f64 {
        match self {
            Fault::Remove { at_secs, .. }
            | Fault::Move { at_secs, .. }
            | Fault::Add { at_secs, .. }
            | Fault::Detach { at_secs }
            | Fault::Force { at_secs, .. }
            | Fault::Bias { at_secs, .. } => *at_secs,
        }
    }
}

/// What the scenario expects: a whole trace, an outcome point, or an outcome.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Expect {
    /// The exact realized trace, e.g. `"C_P G_P C_Q ¬I_Q"`.
    #[serde(default)]
    pub trace: Option<String>,
    /// The outcome point, e.g. `"¬I_Q"`, `"C_R"` or `"success"`.
    #[serde(default)]
    pub point: Option<String>,
    /// `success`, `failure` or `nonterminating`.
    #[serde(default)]
    pub outcome: Option<String>,
}

/// A scenario ready to run.
#[derive(Debug)]
pub struct Scenario {
    pub path: PathBuf,
    pub name: String,
    pub file: ScenarioFile,
    pub text: String,
    pub program_path: PathBuf,
    pub program_source: Source,
    pub program: Program,
    pub analysis: Analysis,
    pub plans: Plans,
    /// Warnings about the program.
    pub warnings: Vec<Diagnostic>,
}

/// Why a scenario cannot run. `Diagnostics` are rendered by the caller
/// against `source` (the file they point into).
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("cannot read `{}`: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{} has errors", file.name)]
    Diagnostics {
        file: Source,
        diagnostics: Vec<Diagnostic>,
    },
}

impl LoadError {
    /// `Ok` when nothing was found, else the errors found in `source`.
    fn unless_empty(source: &Source, diagnostics: Vec<Diagnostic>) -> Result<(), LoadError> {
        if diagnostics.is_empty() {
            Ok(())
        } else {
            Err(LoadError::Diagnostics {
                file: source.clone(),
                diagnostics,
            })
        }
    }

    fn at(source: &Source, span: Span, code: &'static str, msg: String) -> LoadError {
        LoadError::Diagnostics {
            file: source.clone(),
            diagnostics: vec![Diagnostic::error(code, span, msg)],
        }
    }
}

/// The byte range of the value at `path` (table keys, array indices as
/// numbers) in a TOML text, for errors that point into the scenario.
pub fn span_of(text: &str, path: &[&str]) -> Option<Span> {
    use toml::de::{DeTable, DeValue};
    let root = DeTable::parse(text).ok()?;
    let mut span = root.span();
    let mut cur: Option<&DeValue<'_>> = None;
    let mut table = Some(root.get_ref());
    for key in path {
        let next = if let Some(t) = table {
            t.iter()
                .find(|(k, _)| k.get_ref().as_ref() == *key)
                .map(|(_, v)| v)
        } else if let Some(DeValue::Array(a)) = cur {
            key.parse::<usize>().ok().and_then(|i| a.get(i))
        } else {
            None
        }?;
        span = next.span();
        cur = Some(next.get_ref());
        table = match next.get_ref() {
            DeValue::Table(t) => Some(t),
            _ => None,
        };
    }
    Some(Span::new(span.start, span.end))
}

/// Parse and validate a scenario file, without its program.
fn parse(path: &Path, text: &str) -> Result<(ScenarioFile, Source), LoadError> {
    let source = Source::new(path.display().to_string(), text.to_string());
    let mut file: ScenarioFile = toml::from_str(text).map_err(|e| {
        let span = e
            .span()
            .map(|r| Span::new(r.start, r.end))
            .unwrap_or_default();
        LoadError::at(&source, span, "E0400", e.message().trim().to_string())
    })?;
    load_fixtures(&mut file, path, &source)?;
    validate(&file, &source)?;
    load_meshes(&mut file, path, &source)?;
    Ok((file, source))
}

/// Reads the mesh file of every object of the world and of every `add` fault, once, relative
/// to the scenario's directory: the simulator and the cell's model share what is read. A file
/// that is missing or not a solid's surface is an error at the object's `file`.
fn load_meshes(file: &mut ScenarioFile, path: &Path, source: &Source) -> Result<(), LoadError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut diagnostics = Vec::new();
    let mut load = |object: &mut ObjectSpec, place: Vec<String>| {
        if let Err(e) = object.load_mesh(dir) {
            let mut keys: Vec<&str> = place.iter().map(String::as_str).collect();
            keys.extend(["shape", "mesh", "file"]);
            let span = span_of(&source.text, &keys).unwrap_or_default();
            diagnostics.push(Diagnostic::error("E0423", span, e.to_string()));
        }
    };
    for (i, o) in file.world.objects.iter_mut().enumerate() {
        load(o, vec!["world".into(), "objects".into(), i.to_string()]);
    }
    for (i, f) in file.faults.iter_mut().enumerate() {
        if let Fault::Add { object, .. } = f {
            load(
                object,
                vec!["faults".into(), i.to_string(), "object".into()],
            );
        }
    }
    LoadError::unless_empty(source, diagnostics)
}

/// Reads the URDF of every fixture, and its meshes, once, relative to the scenario's
/// directory: the objects it describes join the cell before the program is compiled. A URDF
/// that cannot be read, or describes no fixture, is an error at the entry's `urdf`; an entry
/// whose own numbers are out of range is left to [`validate`].
fn load_fixtures(file: &mut ScenarioFile, path: &Path, source: &Source) -> Result<(), LoadError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut diagnostics = Vec::new();
    for (i, f) in file.world.fixtures.iter_mut().enumerate() {
        if !f.check().is_empty() {
            continue;
        }
        if let Err(e) = f.load(dir) {
            let span = span_of(&source.text, &["world", "fixtures", &i.to_string(), "urdf"])
                .unwrap_or_default();
            let message = format!("cannot load the fixture: {e}");
            diagnostics.push(Diagnostic::error("E0424", span, message));
        }
    }
    LoadError::unless_empty(source, diagnostics)
}

/// The cell a scenario's program runs in: the world's objects, those its faults add, and
/// the monitors' mode (the file's, unless `options` override it).
fn cell(file: &ScenarioFile, options: LoadOptions) -> Cell {
    let added = file.faults.iter().filter_map(|f| match f {
        Fault::Add { object, .. } => Some(object),
        _ => None,
    });
    let mode = options.monitors.unwrap_or(file.monitors.mode);
    Cell::of_world(&file.world, added, mode)
}

/// Says where sensed mode came from, under each refusal of an oracle predicate (E0360).
fn sensed_origin(diagnostics: &mut [Diagnostic], path: &Path, options: LoadOptions) {
    let origin = match options.monitors {
        Some(_) => "`--sensed` asks for sensed monitors".to_string(),
        None => format!(
            "the scenario asks for sensed monitors: `[monitors] mode = \"sensed\"` in {}",
            path.display()
        ),
    };
    for d in diagnostics.iter_mut().filter(|d| d.code == "E0360") {
        *d = d.clone().with_note(origin.clone());
    }
}

/// Check `program` (any program, not necessarily the scenario's own) against the world of
/// the scenario at `path`: [`vocab::check`] in that scenario's cell, so object names are
/// checked, and in sensed mode what only the simulator knows is refused. A scenario that
/// does not load is the error; the program's problems are the diagnostics returned.
pub fn check_in_world(
    path: &Path,
    options: LoadOptions,
    program: &Program,
) -> Result<Vec<Diagnostic>, LoadError> {
    let text = std::fs::read_to_string(path).map_err(|source| LoadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let (file, _) = parse(path, &text)?;
    let mut diagnostics = vocab::check(program, &cell(&file, options));
    sensed_origin(&mut diagnostics, path, options);
    Ok(diagnostics)
}

impl Scenario {
    pub fn load(path: &Path) -> Result<Scenario, LoadError> {
        Scenario::load_with(path, LoadOptions::default())
    }

    pub fn load_with(path: &Path, options: LoadOptions) -> Result<Scenario, LoadError> {
        let text = std::fs::read_to_string(path).map_err(|source| LoadError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Scenario::from_text_with(path, text, options)
    }

    pub fn from_text(path: &Path, text: String) -> Result<Scenario, LoadError> {
        Scenario::from_text_with(path, text, LoadOptions::default())
    }

    pub fn from_text_with(
        path: &Path,
        text: String,
        options: LoadOptions,
    ) -> Result<Scenario, LoadError> {
        let (file, source) = parse(path, &text)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let program_path = dir.join(&file.program);
        let program_text = std::fs::read_to_string(&program_path).map_err(|e| {
            let span = span_of(&text, &["program"]).unwrap_or_default();
            LoadError::at(
                &source,
                span,
                "E0401",
                format!("cannot read program `{}`: {e}", program_path.display()),
            )
        })?;
        let program_source = Source::new(program_path.display().to_string(), program_text);
        let (program, analysis) =
            taskgram_traces::analyse_source(&program_source.text).map_err(|diagnostics| {
                LoadError::Diagnostics {
                    file: program_source.clone(),
                    diagnostics,
                }
            })?;
        let cell = cell(&file, options);
        let plans = vocab::compile(&program, &cell).map_err(|mut diagnostics| {
            sensed_origin(&mut diagnostics, path, options);
            LoadError::Diagnostics {
                file: program_source.clone(),
                diagnostics,
            }
        })?;
        if let Some(p) = &file.expect.point
            && taskgram_traces::OutcomePoint::parse(&analysis.language, p).is_none()
        {
            let span = span_of(&text, &["expect", "point"]).unwrap_or_default();
            return Err(LoadError::at(
                &source,
                span,
                "E0414",
                format!(
                    "`{p}` is not an outcome point of the program (`taskgram analyse {}` lists them)",
                    file.program
                ),
            ));
        }
        if let Some(t) = &file.expect.trace {
            for e in taskgram_traces::split_events(t) {
                if analysis.language.label(&e).is_none() {
                    let span = span_of(&text, &["expect", "trace"]).unwrap_or_default();
                    return Err(LoadError::at(
                        &source,
                        span,
                        "E0415",
                        format!("`{e}` is not an event of the program"),
                    ));
                }
            }
        }
        let conflicts = crate::conflicts::check(&program, &plans);
        if !conflicts.is_empty() {
            return Err(LoadError::Diagnostics {
                file: program_source,
                diagnostics: conflicts,
            });
        }
        let name = file.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
        });
        let warnings = analysis.diagnostics.clone();
        Ok(Scenario {
            path: path.to_path_buf(),
            name,
            file,
            text,
            program_path,
            program_source,
            program,
            analysis,
            plans,
            warnings,
        })
    }

    pub fn dir(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new("."))
    }

    /// Build the simulated world. A URDF or world the simulator refuses is reported like any
    /// other scenario error: pointing into the scenario at the setting that brought it in,
    /// with the simulator's message naming the URDF file and element.
    /// A program's `gripper(width = …)` the robot's fingers or jaw cannot reach is refused
    /// here too (E0421, at the width), before the run would end on it.
    pub fn build_sim(&self) -> Result<Sim, LoadError> {
        let sim = Sim::new(&self.file.world, self.dir()).map_err(|e| self.sim_error(&e))?;
        self.check_gripper_widths(&sim)?;
        Ok(sim)
    }
}

/// Values serde cannot check: every number of the world within its bounds (the simulator's
/// [`WorldSpec::check`]) and of the run and its faults within theirs, names of objects, the
/// expected outcome. Each problem points at its value.
fn validate(file: &ScenarioFile, source: &Source) -> Result<(), LoadError> {
    let text = &source.text;
    let mut diags = Vec::new();
    let mut push = |path: &[&str], code, msg: String| {
        let span = span_of(text, path).unwrap_or_default();
        diags.push(Diagnostic::error(code, span, msg));
    };
    let w = &file.world;
    for p in w.check() {
        let mut path = vec!["world"];
        path.extend(p.path.iter().map(String::as_str));
        push(&path, "E0410", p.message);
    }
    if let Err(m) = RunSpec::MAX_SIM_SECS.check("max_sim_secs", file.run.max_sim_secs, "s") {
        push(&["run", "max_sim_secs"], "E0410", m);
    }
    let mut names: BTreeSet<&str> = BTreeSet::new();
    for (i, o) in w.objects.iter().enumerate() {
        let idx = i.to_string();
        if !names.insert(&o.name) {
            push(
                &["world", "objects", &idx, "name"],
                "E0411",
                format!("object `{}` is defined more than once", o.name),
            );
        }
    }
    for (i, f) in w.fixtures.iter().enumerate() {
        for o in f.objects() {
            if !names.insert(&o.name) {
                let key = if f.name.is_some() { "name" } else { "urdf" };
                push(
                    &["world", "fixtures", &i.to_string(), key],
                    "E0411",
                    format!(
                        "object `{}` is defined more than once: fixture {} `{}` has a link of \
                         that name{}",
                        o.name,
                        i + 1,
                        f.urdf.display(),
                        if f.name.is_some() {
                            ""
                        } else {
                            " (give the fixture a `name`: its objects are then `NAME_link`)"
                        }
                    ),
                );
            }
        }
    }
    let mut known: BTreeSet<String> = names.iter().map(|s| s.to_string()).collect();
    for (i, f) in file.faults.iter().enumerate() {
        let idx = i.to_string();
        let mut check = |key: &str, bounds: &Bounds, x: f64, unit: &str| {
            if let Err(m) = bounds.check(key, x, unit) {
                push(&["faults", &idx, key], "E0410", m);
            }
        };
        check("at_secs", &Fault::AT_SECS, f.at_secs(), "s");
        let object = match f {
            Fault::Remove { object, .. } => Some(object),
            Fault::Move {
                object,
                position,
                rpy,
                ..
            } => {
                let place = [
                    ("position", position, ObjectSpec::POSITION_M, "m"),
                    ("rpy", rpy, ObjectSpec::ANGLE_RAD, "rad"),
                ];
                for (key, xs, bounds, unit) in place {
                    for (j, x) in xs.iter().enumerate() {
                        if let Err(m) = bounds.check(key, *x, unit) {
                            push(&["faults", &idx, key, &j.to_string()], "E0410", m);
                        }
                    }
                }
                Some(object)
            }
            Fault::Bias { bias, .. } => {
                for (j, b) in bias.iter().enumerate() {
                    let (bounds, unit) = SensorSpec::bias_bounds(j);
                    if let Err(m) = bounds.check("bias", *b, unit) {
                        push(&["faults", &idx, "bias", &j.to_string()], "E0410", m);
                    }
                }
                None
            }
            Fault::Add { object, .. } => {
                for p in object.check() {
                    let mut path = vec!["faults", &idx, "object"];
                    path.extend(p.path.iter().map(String::as_str));
                    push(&path, "E0410", p.message);
                }
                known.insert(object.name.clone());
                None
            }
            Fault::Force {
                duration_secs,
                force_n,
                ..
            } => {
                check("duration_secs", &Fault::DURATION_SECS, *duration_secs, "s");
                for (j, x) in force_n.iter().enumerate() {
                    if let Err(m) = Fault::FORCE_N.check("force_n", *x, "N") {
                        push(&["faults", &idx, "force_n", &j.to_string()], "E0410", m);
                    }
                }
                None
            }
            _ => None,
        };
        if let Some(o) = object
            && !known.contains(o)
        {
            let names: Vec<&str> = known.iter().map(String::as_str).collect();
            push(
                &["faults", &idx, "object"],
                "E0412",
                format!("unknown object `{o}`; the world has: {}", names.join(", ")),
            );
        }
    }
    for (key, value) in [
        ("point", &file.expect.point),
        ("outcome", &file.expect.outcome),
    ] {
        if key == "outcome"
            && let Some(v) = value
            && taskgram_traces::Outcome::parse(v).is_none()
        {
            push(
                &["expect", "outcome"],
                "E0413",
                format!("`outcome` must be success, failure or nonterminating, not `{v}`"),
            );
        }
    }
    if diags.is_empty() {
        Ok(())
    } else {
        Err(LoadError::Diagnostics {
            file: source.clone(),
            diagnostics: diags,
        })
    }
}
