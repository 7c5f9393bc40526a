//! `--shard auto`: the shard of this node, from the variables a scheduler
//! sets in each task's environment.
//!
//! | scheduler | index | count |
//! | --- | --- | --- |
//! | Bazel (`shard_count`) | `TEST_SHARD_INDEX` | `TEST_TOTAL_SHARDS` |
//! | Kubernetes Indexed Job | `JOB_COMPLETION_INDEX` | `--shard-count N` or `TASKGRAM_SHARD_COUNT` |
//! | Slurm job array | `SLURM_ARRAY_TASK_ID` | `SLURM_ARRAY_TASK_COUNT` |
//!
//! A Slurm array need not start at 0 nor step by 1 (`--array=1-8`,
//! `--array=0-30:10`): the index is `(ID - SLURM_ARRAY_TASK_MIN) /
//! SLURM_ARRAY_TASK_STEP`, and an array whose indices are not evenly spaced
//! (`--array=1,2,7`) is refused. When several schedulers' variables are
//! set, the innermost wins: Bazel (a test run inside a job), then
//! Kubernetes, then Slurm. Bazel also asks a test runner that shards to
//! touch `TEST_SHARD_STATUS_FILE`; [`FromScheduler::status_file`] names it.
//!
//! This reads a map of variables, not the process environment, so it can
//! be tested without setting the environment; the binary passes its own.

use crate::error::SuiteError;
use crate::plan::Shard;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Every variable [`shard_from`] reads.
pub const VARIABLES: &[&str] = &[
    "TEST_SHARD_INDEX",
    "TEST_TOTAL_SHARDS",
    "TEST_SHARD_STATUS_FILE",
    "JOB_COMPLETION_INDEX",
    COUNT_VARIABLE,
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_MAX",
    "SLURM_ARRAY_TASK_STEP",
];

/// The number of shards where the scheduler does not say it (Kubernetes):
/// set it in the Job's pod template to the Job's `completions`.
pub const COUNT_VARIABLE: &str = "TASKGRAM_SHARD_COUNT";

/// What `--shard auto` found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FromScheduler {
    pub shard: Shard,
    /// `Slurm`, `Kubernetes` or `Bazel`.
    pub scheduler: &'static str,
    /// The variables it came from, as `NAME=value` separated by spaces.
    pub variables: String,
    /// Bazel's `TEST_SHARD_STATUS_FILE`: touch it to say the runner shards.
    pub status_file: Option<PathBuf>,
}

/// The shard this task runs, from the scheduler's variables `vars`;
/// `shard_count` is `--shard-count`, the count when the scheduler does not
/// give one (and checked against it when it does).
pub fn shard_from(
    vars: &BTreeMap<String, String>,
    shard_count: Option<usize>,
) -> Result<FromScheduler, SuiteError> {
    let reader = Vars { vars };
    if vars.contains_key("TEST_SHARD_INDEX") {
        return reader.bazel(shard_count);
    }
    if vars.contains_key("JOB_COMPLETION_INDEX") {
        return reader.kubernetes(shard_count);
    }
    if vars.contains_key("SLURM_ARRAY_TASK_ID") {
        return reader.slurm(shard_count);
    }
    Err(SuiteError::NoScheduler)
}

struct Vars<'a> {
    vars: &'a BTreeMap<String, String>,
}

impl Vars<'_> {
    fn get(&self, name: &str) -> Option<&str> {
        self.vars.get(name).map(|v| v.trim())
    }

    /// A whole number, or an error naming the variable.
    fn number(&self, scheduler: &'static str, name: &str) -> Result<Option<usize>, SuiteError> {
        self.get(name)
            .map(|v| {
                v.parse::<usize>().map_err(|_| SuiteError::SchedulerShard {
                    scheduler,
                    problem: format!("{name}=`{v}` is not a whole number"),
                })
            })
            .transpose()
    }

    fn shown(&self, names: &[&str]) -> String {
        names
            .iter()
            .filter_map(|n| Some(format!("{n}={}", self.get(n)?)))
            .collect::<Vec<_>>()
            .join(" ")
    }

    fn bazel(&self, shard_count: Option<usize>) -> Result<FromScheduler, SuiteError> {
        const S: &str = "Bazel";
        let index = self.number(S, "TEST_SHARD_INDEX")?.unwrap_or_default();
        let count = self.number(S, "TEST_TOTAL_SHARDS")?;
        let Some(count) = count else {
            return Err(problem(
                S,
                "TEST_SHARD_INDEX is set but TEST_TOTAL_SHARDS is not".into(),
            ));
        };
        Ok(FromScheduler {
            shard: shard(S, index, count, shard_count)?,
            scheduler: S,
            variables: self.shown(&["TEST_SHARD_INDEX", "TEST_TOTAL_SHARDS"]),
            status_file: self
                .get("TEST_SHARD_STATUS_FILE")
                .filter(|f| !f.is_empty())
                .map(PathBuf::from),
        })
    }

    fn kubernetes(&self, shard_count: Option<usize>) -> Result<FromScheduler, SuiteError> {
        const S: &str = "Kubernetes";
        let index = self.number(S, "JOB_COMPLETION_INDEX")?.unwrap_or_default();
        let from_env = self.number(S, COUNT_VARIABLE)?;
        let count = match (shard_count, from_env) {
            (Some(a), Some(b)) if a != b => {
                return Err(problem(
                    S,
                    format!("--shard-count {a} disagrees with {COUNT_VARIABLE}={b}"),
                ));
            }
            (Some(n), _) | (None, Some(n)) => n,
            (None, None) => {
                return Err(problem(
                    S,
                    format!(
                        "JOB_COMPLETION_INDEX={index} is set, but not the number of shards: \
                         give --shard-count N (the Job's completions) or set {COUNT_VARIABLE}"
                    ),
                ));
            }
        };
        Ok(FromScheduler {
            shard: shard(S, index, count, None)?,
            scheduler: S,
            variables: self.shown(&["JOB_COMPLETION_INDEX", COUNT_VARIABLE]),
            status_file: None,
        })
    }

    fn slurm(&self, shard_count: Option<usize>) -> Result<FromScheduler, SuiteError> {
        const S: &str = "Slurm";
        let id = self.number(S, "SLURM_ARRAY_TASK_ID")?.unwrap_or_default();
        let min = self.number(S, "SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let max = self.number(S, "SLURM_ARRAY_TASK_MAX")?;
        let step = self.number(S, "SLURM_ARRAY_TASK_STEP")?.unwrap_or(1);
        let given = self.number(S, "SLURM_ARRAY_TASK_COUNT")?;
        if step == 0 {
            return Err(problem(S, "SLURM_ARRAY_TASK_STEP=0".into()));
        }
        let explicit = "run it with an explicit --shard i/n";
        if id < min || (id - min) % step != 0 {
            return Err(problem(
                S,
                format!(
                    "task {id} is not SLURM_ARRAY_TASK_MIN ({min}) plus a multiple of \
                     SLURM_ARRAY_TASK_STEP ({step}): {explicit}"
                ),
            ));
        }
        // The count the bounds imply, where they are known.
        let spanned = max.filter(|&m| m >= min).map(|m| (m - min) / step + 1);
        let count = match (given, spanned) {
            (Some(c), Some(s)) if c != s => {
                return Err(problem(
                    S,
                    format!(
                        "the array's indices are not evenly spaced ({c} tasks from {min} to {} \
                         in steps of {step}): {explicit}",
                        max.unwrap_or_default()
                    ),
                ));
            }
            (Some(c), _) | (None, Some(c)) => c,
            (None, None) => match shard_count {
                Some(n) => n,
                None => {
                    return Err(problem(
                        S,
                        "SLURM_ARRAY_TASK_ID is set but not SLURM_ARRAY_TASK_COUNT (nor \
                         SLURM_ARRAY_TASK_MAX): give --shard-count N"
                            .into(),
                    ));
                }
            },
        };
        Ok(FromScheduler {
            shard: shard(S, (id - min) / step, count, shard_count)?,
            scheduler: S,
            variables: self.shown(&[
                "SLURM_ARRAY_TASK_ID",
                "SLURM_ARRAY_TASK_COUNT",
                "SLURM_ARRAY_TASK_MIN",
                "SLURM_ARRAY_TASK_MAX",
                "SLURM_ARRAY_TASK_STEP",
            ]),
            status_file: None,
        })
    }
}

fn problem(scheduler: &'static str, problem: String) -> SuiteError {
    SuiteError::SchedulerShard { scheduler, problem }
}

/// The shard, checked: `index < count`, and `count` equal to `--shard-count`
/// when both are given.
fn shard(
    scheduler: &'static str,
    index: usize,
    count: usize,
    shard_count: Option<usize>,
) -> Result<Shard, SuiteError> {
    if let Some(n) = shard_count
        && n != count
    {
        return Err(problem(
            scheduler,
            format!("--shard-count {n} disagrees with the scheduler's {count} shards"),
        ));
    }
    if index >= count {
        return Err(problem(
            scheduler,
            format!("shard index {index} is not below the count {count}"),
        ));
    }
    Ok(Shard { index, count })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vars(pairs: &[(&str, &str)]) -> BTreeMap<String, String> {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    }

    fn shard_of(pairs: &[(&str, &str)], count: Option<usize>) -> Result<Shard, String> {
        shard_from(&vars(pairs), count)
            .map(|f| f.shard)
            .map_err(|e| e.to_string())
    }

    fn s(index: usize, count: usize) -> Result<Shard, String> {
        Ok(Shard { index, count })
    }

    #[test]
    fn slurm_arrays_from_zero_from_one_and_with_a_step() {
        let id = |i: &'static str| [("SLURM_ARRAY_TASK_ID", i), ("SLURM_ARRAY_TASK_COUNT", "4")];
        assert_eq!(shard_of(&id("0"), None), s(0, 4));
        assert_eq!(shard_of(&id("3"), None), s(3, 4));
        // --array=1-4
        let one_based = |i: &'static str| {
            [
                ("SLURM_ARRAY_TASK_ID", i),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
                ("SLURM_ARRAY_TASK_MIN", "1"),
                ("SLURM_ARRAY_TASK_MAX", "4"),
            ]
        };
        assert_eq!(shard_of(&one_based("1"), None), s(0, 4));
        assert_eq!(shard_of(&one_based("4"), None), s(3, 4));
        // --array=0-30:10
        let stepped = [
            ("SLURM_ARRAY_TASK_ID", "20"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "30"),
            ("SLURM_ARRAY_TASK_STEP", "10"),
        ];
        assert_eq!(shard_of(&stepped, None), s(2, 4));
        // Without a count, the bounds give it.
        let bounds = [
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_MIN", "2"),
            ("SLURM_ARRAY_TASK_MAX", "9"),
        ];
        assert_eq!(shard_of(&bounds, None), s(3, 8));
    }

    #[test]
    fn slurm_arrays_that_are_not_evenly_spaced_are_refused() {
        // --array=1,2,7
        let e = shard_of(
            &[
                ("SLURM_ARRAY_TASK_ID", "2"),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
                ("SLURM_ARRAY_TASK_MIN", "1"),
                ("SLURM_ARRAY_TASK_MAX", "7"),
            ],
            None,
        )
        .unwrap_err();
        assert!(e.contains("not evenly spaced"), "{e}");
        assert!(e.contains("--shard i/n"), "{e}");
        let e = shard_of(&[("SLURM_ARRAY_TASK_ID", "2")], None).unwrap_err();
        assert!(e.contains("give --shard-count N"), "{e}");
        assert_eq!(shard_of(&[("SLURM_ARRAY_TASK_ID", "2")], Some(3)), s(2, 3));
        let e = shard_of(&[("SLURM_ARRAY_TASK_ID", "x1")], None).unwrap_err();
        assert!(
            e.contains("SLURM_ARRAY_TASK_ID=`x1` is not a whole number"),
            "{e}"
        );
    }

    #[test]
    fn kubernetes_takes_its_count_from_the_option_or_the_variable() {
        let idx = [("JOB_COMPLETION_INDEX", "2")];
        assert_eq!(shard_of(&idx, Some(3)), s(2, 3));
        let with_env = [("JOB_COMPLETION_INDEX", "2"), (COUNT_VARIABLE, "5")];
        assert_eq!(shard_of(&with_env, None), s(2, 5));
        let e = shard_of(&with_env, Some(4)).unwrap_err();
        assert!(e.contains("--shard-count 4 disagrees"), "{e}");
        let e = shard_of(&idx, None).unwrap_err();
        assert!(
            e.contains("--shard-count N") && e.contains(COUNT_VARIABLE),
            "{e}"
        );
        let e = shard_of(&idx, Some(2)).unwrap_err();
        assert!(e.contains("index 2 is not below the count 2"), "{e}");
    }

    #[test]
    fn bazel_names_its_status_file_and_wins_over_an_outer_slurm_job() {
        let v = vars(&[
            ("TEST_SHARD_INDEX", "1"),
            ("TEST_TOTAL_SHARDS", "3"),
            ("TEST_SHARD_STATUS_FILE", "/tmp/status"),
            ("SLURM_ARRAY_TASK_ID", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
        ]);
        let f = shard_from(&v, None).unwrap();
        assert_eq!(f.shard, Shard { index: 1, count: 3 });
        assert_eq!(f.scheduler, "Bazel");
        assert_eq!(f.status_file, Some(PathBuf::from("/tmp/status")));
        assert_eq!(f.variables, "TEST_SHARD_INDEX=1 TEST_TOTAL_SHARDS=3");
        let e = shard_of(&[("TEST_SHARD_INDEX", "1")], None).unwrap_err();
        assert!(e.contains("TEST_TOTAL_SHARDS is not"), "{e}");
    }

    #[test]
    fn without_variables_the_error_names_every_variable_looked_for() {
        let e = shard_of(&[("PATH", "/bin")], None).unwrap_err();
        for v in [
            "SLURM_ARRAY_TASK_ID",
            "SLURM_ARRAY_TASK_COUNT",
            "JOB_COMPLETION_INDEX",
            COUNT_VARIABLE,
            "TEST_SHARD_INDEX",
            "TEST_TOTAL_SHARDS",
        ] {
            assert!(e.contains(v), "{v} not named: {e}");
        }
    }
}
