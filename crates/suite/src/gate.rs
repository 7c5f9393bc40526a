//! The coverage gate: `--require-coverage points=100%,traces=80%` measures
//! each program's coverage against a required level, so CI can fail a
//! suite that leaves ways of ending untested.
//!
//! Per program (every program of the report must meet the level):
//!
//! - **points**: realized outcome points over predicted ones, not counting
//!   the points its coverage file explains as impossible
//!   ([`crate::impossible`]) and no run realized;
//! - **traces**: realized traces over predicted ones, not counting the
//!   traces that end at such a point; a program whose language is infinite
//!   (or too large to list) has no trace measure and is gated on points only.
//!
//! A program that cannot run (it has abstract tasks or conditions) is not
//! gated: no scenario could cover it. A runnable program that no scenario
//! runs has 0 % and fails any level above 0. With nothing left to count
//! (every point explained), a measure is 100 %.

use crate::coverage::Coverage;
use serde::{Deserialize, Serialize};

/// What `--require-coverage` asks: percentages of outcome points and of
/// traces, each optional.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Requirement {
    pub points_percent: Option<f64>,
    pub traces_percent: Option<f64>,
}

impl std::str::FromStr for Requirement {
    type Err = String;

    /// `points=N%`, `traces=N%` or both, separated by a comma, 0 <= N <= 100.
    fn from_str(s: &str) -> Result<Requirement, String> {
        let how =
            "write points=N% and/or traces=N% with 0 <= N <= 100, e.g. points=100%,traces=80%";
        let mut r = Requirement::default();
        for part in s.split(',').map(str::trim) {
            let Some((key, value)) = part.split_once('=') else {
                return Err(format!("`{part}` is not a requirement: {how}"));
            };
            let slot = match key.trim() {
                "points" => &mut r.points_percent,
                "traces" => &mut r.traces_percent,
                other => return Err(format!("unknown measure `{other}`: {how}")),
            };
            if slot.is_some() {
                return Err(format!("`{}` is required twice: {how}", key.trim()));
            }
            let value = value.trim();
            let percent = value
                .strip_suffix('%')
                .and_then(|n| n.trim().parse::<f64>().ok())
                .filter(|n| n.is_finite())
                .ok_or_else(|| format!("`{value}` is not a percentage: {how}"))?;
            if !(0.0..=100.0).contains(&percent) {
                return Err(format!("{value} is not between 0% and 100%: {how}"));
            }
            *slot = Some(percent);
        }
        Ok(r)
    }
}

impl std::fmt::Display for Requirement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let parts: Vec<String> = [
            ("points", self.points_percent),
            ("traces", self.traces_percent),
        ]
        .into_iter()
        .filter_map(|(k, v)| Some(format!("{k}={}%", v?)))
        .collect();
        f.write_str(&parts.join(","))
    }
}

/// The gate's verdict on a report: part of the report itself, so `merge`
/// of shards gates exactly as the unsharded suite does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoverageGate {
    /// The requirement, as `--require-coverage` writes it.
    pub required: String,
    pub passed: bool,
    /// One per program of the report's coverage, in its order.
    pub programs: Vec<ProgramGate>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProgramGate {
    pub program: String,
    /// `None` when points are not required, or the program is not gated.
    pub points: Option<Measure>,
    /// `None` when traces are not required, the program is not gated, or
    /// its language is not listed whole (`traces_not_gated` says why).
    pub traces: Option<Measure>,
    /// Why the program is not gated at all (it cannot run).
    pub not_gated: Option<String>,
    /// Why its traces are not gated although they were required.
    pub traces_not_gated: Option<String>,
}

/// One measure of one program against its required level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measure {
    pub realized: usize,
    /// What counts: the predicted, less what cannot happen.
    pub counted: usize,
    pub percent: f64,
    pub required_percent: f64,
    pub passed: bool,
    /// What was never realized and counts: outcome points by name, traces
    /// as their events separated by spaces (`ε` for the empty trace).
    pub missing: Vec<String>,
}

impl Measure {
    fn new(realized: usize, counted: usize, required_percent: f64, missing: Vec<String>) -> Self {
        Measure {
            realized,
            counted,
            percent: if counted == 0 {
                100.0
            } else {
                100.0 * realized as f64 / counted as f64
            },
            required_percent,
            // Compared without dividing: 2 of 3 does not meet 66.67 %.
            passed: realized as f64 * 100.0 >= required_percent * counted as f64,
            missing,
        }
    }
}

impl Requirement {
    /// Measure every program's coverage against this requirement.
    pub fn gate(&self, coverage: &[Coverage]) -> CoverageGate {
        let programs: Vec<ProgramGate> = coverage.iter().map(|c| self.of_program(c)).collect();
        let passed = programs.iter().all(|p| {
            p.points.as_ref().is_none_or(|m| m.passed) && p.traces.as_ref().is_none_or(|m| m.passed)
        });
        CoverageGate {
            required: self.to_string(),
            passed,
            programs,
        }
    }

    fn of_program(&self, c: &Coverage) -> ProgramGate {
        let mut gate = ProgramGate {
            program: c.program.clone(),
            points: None,
            traces: None,
            not_gated: None,
            traces_not_gated: None,
        };
        if !c.abstract_names.is_empty() {
            gate.not_gated = Some(format!(
                "it cannot run (abstract: {})",
                c.abstract_names.join(", ")
            ));
            return gate;
        }
        let p = &c.outcome_points;
        let cannot: Vec<&str> = p
            .missing
            .iter()
            .filter(|m| m.impossible.is_some())
            .map(|m| m.point.as_str())
            .collect();
        gate.points = self.points_percent.map(|level| {
            let missing = p
                .missing
                .iter()
                .filter(|m| m.impossible.is_none())
                .map(|m| m.point.clone())
                .collect();
            Measure::new(p.realized, p.predicted - cannot.len(), level, missing)
        });
        if let Some(level) = self.traces_percent {
            match &c.traces {
                Some(t) => {
                    let missing = t
                        .missing
                        .iter()
                        .filter(|m| !cannot.contains(&m.point.as_str()))
                        .map(|m| {
                            if m.events.is_empty() {
                                "ε".to_string()
                            } else {
                                m.events.join(" ")
                            }
                        })
                        .collect();
                    gate.traces = Some(Measure::new(
                        t.realized,
                        t.predicted - t.impossible,
                        level,
                        missing,
                    ));
                }
                None => {
                    gate.traces_not_gated = Some(if c.finite {
                        format!("more than {} predicted traces", crate::coverage::MAX_TRACES)
                    } else {
                        "the language is infinite".into()
                    });
                }
            }
        }
        gate
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn requirements_parse_and_print_back() {
        let r: Requirement = "points=100%,traces=80%".parse().unwrap();
        assert_eq!(
            r,
            Requirement {
                points_percent: Some(100.0),
                traces_percent: Some(80.0)
            }
        );
        assert_eq!(r.to_string(), "points=100%,traces=80%");
        let r: Requirement = " traces = 12.5 % ".parse().unwrap();
        assert_eq!(r.to_string(), "traces=12.5%");
        assert_eq!(r.points_percent, None);
    }

    #[test]
    fn malformed_requirements_say_what_is_wrong() {
        for (bad, says) in [
            ("points=abc", "`abc` is not a percentage"),
            ("points=120%", "120% is not between 0% and 100%"),
            ("points=-1%", "-1% is not between"),
            ("points=80", "`80` is not a percentage"),
            ("points=NaN%", "`NaN%` is not a percentage"),
            ("foo=1%", "unknown measure `foo`"),
            ("points", "`points` is not a requirement"),
            ("", "`` is not a requirement"),
            ("points=1%,points=2%", "`points` is required twice"),
        ] {
            let e = bad.parse::<Requirement>().unwrap_err();
            assert!(e.starts_with(says), "{bad}: {e}");
            assert!(e.contains("e.g. points=100%,traces=80%"), "{bad}: {e}");
        }
    }

    #[test]
    fn a_level_is_met_without_rounding() {
        assert!(!Measure::new(2, 3, 66.67, vec![]).passed);
        assert!(Measure::new(2, 3, 66.66, vec![]).passed);
        assert!(Measure::new(9, 9, 100.0, vec![]).passed);
        let nothing_counts = Measure::new(0, 0, 100.0, vec![]);
        assert!(nothing_counts.passed);
        assert_eq!(nothing_counts.percent, 100.0);
    }
}
