//! Planning a suite: find the scenario files and programs under the paths
//! given, expand each file's sweep into its runs, number every run in a
//! fixed order, and select a shard of them.

use crate::digest::Fingerprint;
use crate::error::SuiteError;
use crate::sweep::{self, Sweep};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};
use std::sync::Arc;
use toml::Table;

/// One part of a suite split for an array job: the runs whose index is
/// `index` modulo `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;

    /// `i/n` with `0 <= i < n`.
    fn from_str(s: &str) -> Result<Shard, String> {
        let bad = || format!("`{s}` is not a shard: write i/n with 0 <= i < n, e.g. 0/4");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// One run of the expansion: a scenario file, or one point of its sweep.
#[derive(Debug, Clone)]
pub struct Job {
    /// Position in the whole expansion (all files, all sweep points).
    pub index: usize,
    pub path: PathBuf,
    /// The point of the file's sweep, if it has one.
    pub variant: Option<usize>,
    pub params: Vec<(String, toml::Value)>,
    source: JobSource,
}

#[derive(Debug, Clone)]
enum JobSource {
    Text(String),
    Sweep {
        base: Arc<Table>,
        sweep: Arc<Sweep>,
    },
    /// The file cannot be expanded; the message says why.
    Bad(String),
}

impl Job {
    /// How reports name the run: the path, and for a sweep the point's
    /// number within the file, `wall_sweep.toml[3]`.
    pub fn label(&self) -> String {
        label(&self.path.display().to_string(), self.variant)
    }

    /// The scenario text of the run, or why there is none (rendered).
    pub fn text(&self) -> Result<String, String> {
        match &self.source {
            JobSource::Text(t) => Ok(t.clone()),
            JobSource::Sweep { base, sweep } => Ok(sweep.text(base, self.variant.unwrap_or(0))),
            JobSource::Bad(m) => Err(m.clone()),
        }
    }
}

fn label(path: &str, variant: Option<usize>) -> String {
    match variant {
        Some(v) => format!("{path}[{v}]"),
        None => path.to_string(),
    }
}

/// A swept scenario file in the expansion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepInfo {
    pub path: String,
    /// The parameters, in the order of the product (the last varies fastest).
    pub parameters: Vec<String>,
    /// Runs in the whole sweep (all shards).
    pub runs: usize,
}

/// The expansion of a suite: every run, in order, before sharding.
#[derive(Debug, Clone)]
pub struct Plan {
    pub jobs: Vec<Job>,
    pub sweeps: Vec<SweepInfo>,
    /// Programs found among the paths (`*.task`), whether or not a scenario
    /// runs them: coverage lists them all.
    pub programs: Vec<String>,
    /// Identifies the expansion, so that `merge` refuses shards of
    /// different suites.
    pub fingerprint: String,
}

/// The files found under a suite's paths.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Found {
    pub scenarios: Vec<PathBuf>,
    pub programs: Vec<PathBuf>,
}

/// Find the scenario files and programs under `paths`. A file named
/// explicitly is always a scenario (or a program, for `.task`); in a
/// directory (searched recursively, in name order, skipping hidden
/// directories and `target`), a `.toml` file is one unless it parses and
/// has neither `program` nor `world` (so `Cargo.toml` and other
/// configuration is left alone).
pub fn discover(paths: &[PathBuf]) -> Result<Found, SuiteError> {
    let mut found = Found::default();
    for p in paths {
        let meta = std::fs::metadata(p).map_err(|source| SuiteError::Read {
            path: p.clone(),
            source,
        })?;
        if meta.is_dir() {
            walk(p, &mut found)?;
        } else if p.extension().is_some_and(|e| e == "task") {
            found.programs.push(p.clone());
        } else {
            found.scenarios.push(p.clone());
        }
    }
    let dedup = |v: &mut Vec<PathBuf>| {
        let mut seen = BTreeSet::new();
        v.retain(|p| seen.insert(normalize(p)));
    };
    dedup(&mut found.scenarios);
    dedup(&mut found.programs);
    Ok(found)
}

fn walk(dir: &Path, found: &mut Found) -> Result<(), SuiteError> {
    let read_err = |source| SuiteError::Read {
        path: dir.to_path_buf(),
        source,
    };
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(read_err)?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()
        .map_err(read_err)?;
    entries.sort();
    for p in entries {
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if p.is_dir() {
            if !name.starts_with('.') && name != "target" {
                walk(&p, found)?;
            }
        } else if name.ends_with(".task") {
            found.programs.push(p);
        } else if name.ends_with(".toml") && looks_like_scenario(&p) {
            found.scenarios.push(p);
        }
    }
    Ok(())
}

fn looks_like_scenario(p: &Path) -> bool {
    let Ok(text) = std::fs::read_to_string(p) else {
        return true;
    };
    match toml::from_str::<Table>(&text) {
        Ok(t) => t.contains_key("program") || t.contains_key("world"),
        Err(_) => true,
    }
}

/// A path with `.` and `a/..` removed, without touching the file system:
/// the key under which coverage groups the runs of one program.
pub fn normalize(p: &Path) -> String {
    let mut out: Vec<Component> = Vec::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir if matches!(out.last(), Some(Component::Normal(_))) => {
                out.pop();
            }
            c => out.push(c),
        }
    }
    let p: PathBuf = out.iter().collect();
    if p.as_os_str().is_empty() {
        ".".into()
    } else {
        p.display().to_string()
    }
}

/// Expand the suite under `paths` into its runs. A file that cannot be read
/// or expanded is still a run, one that fails with the reason.
pub fn plan(paths: &[PathBuf]) -> Result<Plan, SuiteError> {
    let found = discover(paths)?;
    let mut jobs = Vec::new();
    let mut sweeps = Vec::new();
    let mut fp = Fingerprint::new();
    for path in found.scenarios {
        let mut push = |variant, params: Vec<(String, toml::Value)>, source| {
            let index = jobs.len();
            fp.add(&label(&path.display().to_string(), variant));
            for (k, v) in &params {
                fp.add(&format!("{k}={v}"));
            }
            jobs.push(Job {
                index,
                path: path.clone(),
                variant,
                params,
                source,
            });
        };
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(source) => {
                let e = SuiteError::Read {
                    path: path.clone(),
                    source,
                };
                push(None, Vec::new(), JobSource::Bad(e.rendered()));
                continue;
            }
        };
        // A file that is not TOML is reported by the scenario loader, with its place.
        let Ok(table) = toml::from_str::<Table>(&text) else {
            push(None, Vec::new(), JobSource::Text(text));
            continue;
        };
        match sweep::parse(&text, &table) {
            Ok(None) => push(None, Vec::new(), JobSource::Text(text)),
            Ok(Some(s)) => {
                sweeps.push(SweepInfo {
                    path: path.display().to_string(),
                    parameters: s.params.iter().map(|p| p.key.clone()).collect(),
                    runs: s.len(),
                });
                let base = Arc::new(table);
                let s = Arc::new(s);
                for i in 0..s.len() {
                    let source = JobSource::Sweep {
                        base: base.clone(),
                        sweep: s.clone(),
                    };
                    push(Some(i), s.point(i), source);
                }
            }
            Err(diags) => {
                let source = taskgram_language::Source::new(path.display().to_string(), text);
                let rendered = taskgram_language::render_all(&diags, &source, false);
                push(
                    None,
                    Vec::new(),
                    JobSource::Bad(rendered.trim_end().to_string()),
                );
            }
        }
    }
    Ok(Plan {
        jobs,
        sweeps,
        programs: found.programs.iter().map(|p| normalize(p)).collect(),
        fingerprint: fp.finish(),
    })
}

impl Plan {
    /// The runs of one shard (all of them without one).
    pub fn select(&self, shard: Option<Shard>) -> Vec<&Job> {
        self.jobs
            .iter()
            .filter(|j| shard.is_none_or(|s| j.index % s.count == s.index))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_are_i_of_n_with_i_below_n() {
        assert_eq!("1/4".parse(), Ok(Shard { index: 1, count: 4 }));
        assert_eq!(" 0 / 1 ".parse(), Ok(Shard { index: 0, count: 1 }));
        for bad in ["2/2", "0/0", "1", "a/b", "-1/2"] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(e.contains("0 <= i < n"), "{bad}: {e}");
        }
        assert_eq!(Shard { index: 3, count: 8 }.to_string(), "3/8");
    }

    #[test]
    fn normalize_removes_dots_but_keeps_leading_parents() {
        assert_eq!(normalize(Path::new("./a/b/../c.task")), "a/c.task");
        assert_eq!(normalize(Path::new("../a/./b")), "../a/b");
        assert_eq!(normalize(Path::new("a/..")), ".");
    }
}
