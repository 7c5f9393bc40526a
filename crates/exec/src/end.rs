//! How a run ended, as reports name it: a kind ([`EndKind`], the `end` field of
//! the JSON reports) and a sentence ([`RunEnd::describe`], their `message`).
//! One definition, so `taskgram run` and the suite say the same thing.

use crate::run::RunEnd;

/// The kind of a [`RunEnd`], without its details; [`EndKind::as_str`] is how
/// reports write it: `finished`, `timeout`, `diverged`, `interrupted`, `sim_error`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum EndKind {
    /// The grammar decided: the trace has an outcome.
    Finished,
    /// A servo or the whole run passed its time limit.
    Timeout,
    /// The simulation diverged.
    Diverged,
    /// Stopped from outside (Ctrl-C).
    Interrupted,
    /// The simulator refused a command or a fault.
    SimError,
}

impl EndKind {
    /// The name reports use.
    pub fn as_str(self) -> &'static str {
        match self {
            EndKind::Finished => "finished",
            EndKind::Timeout => "timeout",
            EndKind::Diverged => "diverged",
            EndKind::Interrupted => "interrupted",
            EndKind::SimError => "sim_error",
        }
    }
}

impl std::fmt::Display for EndKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl RunEnd {
    /// Which way the run ended.
    pub fn kind(&self) -> EndKind {
        match self {
            RunEnd::Finished(_) => EndKind::Finished,
            RunEnd::Timeout { .. } => EndKind::Timeout,
            RunEnd::Diverged { .. } => EndKind::Diverged,
            RunEnd::Interrupted => EndKind::Interrupted,
            RunEnd::SimError(_) => EndKind::SimError,
        }
    }

    /// The end in one sentence, for people: "the grammar finished: success".
    pub fn describe(&self) -> String {
        match self {
            RunEnd::Finished(o) => format!("the grammar finished: {o}"),
            RunEnd::Timeout {
                task: Some(t),
                after_secs,
            } => format!("`{t}` ran past its timeout of {after_secs} s"),
            RunEnd::Timeout {
                task: None,
                after_secs,
            } => format!("the run reached its limit of {after_secs} s of simulated time"),
            RunEnd::Diverged { message } => message.clone(),
            RunEnd::Interrupted => "interrupted".into(),
            RunEnd::SimError(m) => format!("simulation error: {m}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use taskgram_traces::Outcome;

    #[test]
    fn kinds_are_named_as_the_reports_name_them() {
        let ends = [
            RunEnd::Finished(Outcome::Success),
            RunEnd::Timeout {
                task: None,
                after_secs: 1.0,
            },
            RunEnd::Diverged {
                message: "m".into(),
            },
            RunEnd::Interrupted,
            RunEnd::SimError("e".into()),
        ];
        let names: Vec<&str> = ends.iter().map(|e| e.kind().as_str()).collect();
        assert_eq!(
            names,
            [
                "finished",
                "timeout",
                "diverged",
                "interrupted",
                "sim_error"
            ]
        );
    }

    #[test]
    fn a_task_timeout_names_the_task() {
        let end = RunEnd::Timeout {
            task: Some("P".into()),
            after_secs: 2.5,
        };
        assert_eq!(end.describe(), "`P` ran past its timeout of 2.5 s");
    }
}
