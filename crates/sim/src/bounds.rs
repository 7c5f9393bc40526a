//! The values a physical number may take, and why: every number a scenario gives the physics
//! is checked against its [`Bounds`] before the world is built, so that a typo (`-1e308` for a
//! joint, `1e-12` for the step) is an error with the allowed range rather than a panic inside
//! rapier or a run that never ends. Each field's bounds are defined beside it (`spec.rs`, and
//! the vocabulary table of `taskgram-exec` for a program's parameters).

/// A closed or half-open interval of finite numbers, with the reason for its ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// The smallest value (see [`Bounds::min_included`]).
    pub min: f64,
    /// Whether `min` itself is allowed: a friction may be 0, a time step may not.
    pub min_included: bool,
    /// The largest value allowed.
    pub max: f64,
    /// Why the ends are where they are, said in the message (`""`: they are obvious).
    pub why: &'static str,
}

impl Bounds {
    /// `min ≤ x ≤ max`.
    pub const fn closed(min: f64, max: f64, why: &'static str) -> Bounds {
        Bounds {
            min,
            min_included: true,
            max,
            why,
        }
    }

    /// `min < x ≤ max`: `Bounds::above(0.0, …)` for a positive number.
    pub const fn above(min: f64, max: f64, why: &'static str) -> Bounds {
        Bounds {
            min,
            min_included: false,
            max,
            why,
        }
    }

    /// `-limit ≤ x ≤ limit`.
    pub const fn symmetric(limit: f64, why: &'static str) -> Bounds {
        Bounds::closed(-limit, limit, why)
    }

    /// Whether `x` is finite and within the bounds.
    pub fn contains(&self, x: f64) -> bool {
        x.is_finite() && (x > self.min || (self.min_included && x == self.min)) && x <= self.max
    }

    /// The range for people, with its unit: `from 1e-5 to 0.01 s`, `above 0 and at most 5 m/s`.
    pub fn describe(&self, unit: &str) -> String {
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        let (min, max) = (number(self.min), number(self.max));
        if self.min_included && self.min == -self.max {
            format!("from -{max} to {max}{unit}")
        } else if self.min_included {
            format!("from {min} to {max}{unit}")
        } else {
            format!("above {min} and at most {max}{unit}")
        }
    }

    /// The range in interval notation, for tables: `[1e-5, 0.01]`, `(0, 5]`.
    pub fn interval(&self) -> String {
        format!(
            "{}{}, {}]",
            if self.min_included { "[" } else { "(" },
            number(self.min),
            number(self.max)
        )
    }

    /// `Ok` when `x` is within the bounds; otherwise the message: "`dt_secs` must be from 1e-5
    /// to 0.01 s, not 1e-12 (below, …; above, …)".
    pub fn check(&self, name: &str, x: f64, unit: &str) -> Result<(), String> {
        self.check_subject(&format!("`{name}`"), x, unit)
    }

    /// [`Bounds::check`] with the subject as the message says it: "`gain` of `move_to`".
    pub fn check_subject(&self, subject: &str, x: f64, unit: &str) -> Result<(), String> {
        if self.contains(x) {
            return Ok(());
        }
        let why = if self.why.is_empty() {
            String::new()
        } else {
            format!(" ({})", self.why)
        };
        Err(format!(
            "{subject} must be {}, not {}{why}",
            self.describe(unit),
            number(x)
        ))
    }
}

/// A number as people write it: `0.001`, `1e-12`, `-1e308`, `NaN`, `inf`: plain decimals between
/// 1e-4 and 1e6, scientific notation outside (Rust's `{}` writes 1e308 with 309 digits); π
/// (a bound of rotations) as `π`.
pub fn number(x: f64) -> String {
    let a = x.abs();
    if a == std::f64::consts::PI {
        return if x < 0.0 { "-π" } else { "π" }.into();
    }
    if x == 0.0 || !x.is_finite() || (1e-4..1e6).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_half_open_range_excludes_its_minimum_and_every_range_refuses_nan_and_infinities() {
        let b = Bounds::above(0.0, 5.0, "");
        assert!(!b.contains(0.0));
        assert!(b.contains(1e-300));
        assert!(b.contains(5.0));
        assert!(!b.contains(5.000_001));
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(!b.contains(x));
            assert!(!Bounds::symmetric(f64::MAX, "").contains(x));
        }
        assert!(Bounds::closed(0.0, 1.0, "").contains(0.0));
    }

    #[test]
    fn the_message_names_the_range_the_unit_the_value_and_the_reason() {
        let b = Bounds::closed(1e-5, 0.01, "a reason");
        assert_eq!(
            b.check("dt_secs", 1e-12, "s").unwrap_err(),
            "`dt_secs` must be from 1e-5 to 0.01 s, not 1e-12 (a reason)"
        );
        assert_eq!(
            Bounds::symmetric(100.0, "")
                .check("x", -1e308, "m")
                .unwrap_err(),
            "`x` must be from -100 to 100 m, not -1e308"
        );
        assert_eq!(
            Bounds::above(0.0, 5.0, "")
                .check("v", f64::NAN, "")
                .unwrap_err(),
            "`v` must be above 0 and at most 5, not NaN"
        );
        assert_eq!(Bounds::above(0.0, 5.0, "").interval(), "(0, 5]");
        assert_eq!(Bounds::closed(1e-5, 0.01, "").interval(), "[1e-5, 0.01]");
    }
}
