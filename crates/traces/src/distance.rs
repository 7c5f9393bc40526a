//! How few events a derivation still needs before its word is a member: the shortest
//! words of S, and of F ∪ R, of every part of the grammar (spec Section 3, with lengths
//! for sets). Bounded enumeration drops a configuration that cannot end within the events
//! the bound leaves, so that it walks only prefixes of members it will list.

use crate::lang::{Elem, Language};

/// Stands for "never": no word of that kind.
pub const NEVER: u32 = u32::MAX / 4;

/// The fewest events to go, by how the word would end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Remaining {
    /// To success (the shortest word of S).
    pub succeed: u32,
    /// To a failure or a running servo (the shortest word of F ∪ R).
    pub stop: u32,
}

impl Remaining {
    /// No way to a member at all (and what a minimum over nothing starts from).
    pub const NONE: Remaining = Remaining {
        succeed: NEVER,
        stop: NEVER,
    };
    /// Nothing left: succeeded (`EMPTY`).
    pub const DONE: Remaining = Remaining {
        succeed: 0,
        stop: NEVER,
    };
    /// Failed (`FAILED`): a member as it is, and it takes nothing more.
    pub const FAILED: Remaining = Remaining {
        succeed: NEVER,
        stop: 0,
    };
    /// A primitive servo running.
    pub const RUNNING: Remaining = Remaining {
        succeed: 1,
        stop: 0,
    };

    /// The fewest events to a member, however it ends.
    pub fn any(self) -> u32 {
        self.succeed.min(self.stop)
    }

    /// `self` followed by `then`: stop inside `self`, or succeed and go on.
    pub fn then(self, then: Remaining) -> Remaining {
        Remaining {
            succeed: add(self.succeed, then.succeed),
            stop: self.stop.min(add(self.succeed, then.stop)),
        }
    }

    /// `n` events (a condition's `σ` or `¬σ`, a start) before `self`.
    pub fn after(self, n: u32) -> Remaining {
        Remaining {
            succeed: add(n, self.succeed),
            stop: add(n, self.stop),
        }
    }

    /// Either of two.
    pub fn or(self, other: Remaining) -> Remaining {
        Remaining {
            succeed: self.succeed.min(other.succeed),
            stop: self.stop.min(other.stop),
        }
    }

    /// A parallel string of these branches: it succeeds when every branch has, and stops
    /// when every branch has ended or runs, one of them not by succeeding.
    pub fn parallel(branches: impl Iterator<Item = Remaining>) -> Remaining {
        let mut succeed = 0;
        let mut settle = 0;
        let mut extra = NEVER;
        for b in branches {
            succeed = add(succeed, b.succeed);
            let a = b.any();
            settle = add(settle, a);
            extra = extra.min(b.stop.saturating_sub(a));
        }
        Remaining {
            succeed,
            stop: add(settle, extra),
        }
    }
}

fn add(a: u32, b: u32) -> u32 {
    a.saturating_add(b).min(NEVER)
}

/// [`Remaining`] for every nonterminal and every suffix of every alternative.
#[derive(Debug)]
pub struct Distances {
    nts: Vec<Remaining>,
    /// For each alternative, the suffixes from each position (the last is the empty one).
    suffixes: Vec<Vec<Remaining>>,
}

impl Distances {
    /// The least fixpoint, by rounds until nothing shortens.
    pub fn new(lang: &Language) -> Distances {
        let unknown = Remaining::NONE;
        let mut d = Distances {
            nts: vec![unknown; lang.nts.len()],
            suffixes: lang
                .alts
                .iter()
                .map(|a| {
                    let mut v = vec![unknown; a.len()];
                    v.push(Remaining::DONE);
                    v
                })
                .collect(),
        };
        // The alternatives of each nonterminal, nested ones (conditional bodies, parallel
        // branches) first: `Language::new` numbers them in that order, nonterminal after
        // nonterminal. Visiting the nonterminals backwards, each right after its
        // alternatives, makes a chain of nonterminals defined in order converge in a few
        // rounds (as the analysis's fixpoint does); any order gives the same fixpoint.
        let mut groups = Vec::with_capacity(lang.nts.len() + 1);
        let mut first = 0;
        for (n, alts) in lang.nts.iter().enumerate() {
            let end = alts
                .iter()
                .map(|a| *a as usize + 1)
                .max()
                .unwrap_or(first)
                .max(first);
            groups.push((Some(n), first..end));
            first = end;
        }
        // What is left: the main alternative.
        groups.insert(0, (None, first..lang.alts.len()));
        loop {
            let mut changed = false;
            for (n, alts) in groups.iter().rev() {
                for alt in alts.clone() {
                    for pos in (0..lang.alts[alt].len()).rev() {
                        let elem = d.elem(lang, &lang.alts[alt][pos]);
                        let r = elem.then(d.suffixes[alt][pos + 1]);
                        if r != d.suffixes[alt][pos] {
                            d.suffixes[alt][pos] = r;
                            changed = true;
                        }
                    }
                }
                if let Some(n) = *n {
                    let r = lang.nts[n]
                        .iter()
                        .fold(unknown, |r, a| r.or(d.suffixes[*a as usize][0]));
                    if r != d.nts[n] {
                        d.nts[n] = r;
                        changed = true;
                    }
                }
            }
            if !changed {
                return d;
            }
        }
    }

    pub fn nonterminal(&self, n: u32) -> Remaining {
        self.nts[n as usize]
    }

    /// Elements `pos..` of alternative `alt`.
    pub fn suffix(&self, alt: u32, pos: u32) -> Remaining {
        self.suffixes[alt as usize][pos as usize]
    }

    /// Task `t` not yet started.
    pub fn start(&self, lang: &Language, t: u32) -> Remaining {
        match lang.tasks[t as usize].composite {
            // `C_T`, the grammar, then `G_T` or `¬G_T`; or the grammar stops.
            Some(g) => {
                let g = self.nonterminal(g);
                let end = Remaining {
                    succeed: 1,
                    stop: 1,
                };
                g.then(end).after(1)
            }
            None => Remaining::RUNNING.after(1),
        }
    }

    /// A conditional, not yet decided: `σ` then its body, or `¬σ` then the else branch.
    pub fn condition(&self, body: u32, else_body: Option<u32>) -> Remaining {
        let no = else_body.map_or(Remaining::DONE, |b| self.suffix(b, 0));
        self.suffix(body, 0).or(no).after(1)
    }

    fn elem(&self, lang: &Language, e: &Elem) -> Remaining {
        match e {
            Elem::Nt(n) => self.nonterminal(*n),
            Elem::Servo(t) => self.start(lang, *t),
            Elem::Cond {
                body, else_body, ..
            } => self.condition(*body, *else_body),
            Elem::Par(bs) => Remaining::parallel(bs.iter().map(|b| self.suffix(*b, 0))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analyse_source;

    fn main_distance(src: &str) -> Remaining {
        let (_, a) = analyse_source(src).unwrap_or_else(|d| panic!("{d:#?}"));
        let lang = &a.language;
        Distances::new(lang).suffix(lang.main_alt, 0)
    }

    #[test]
    fn a_servo_stops_after_its_start_and_succeeds_after_its_goal() {
        let r = main_distance("task A; grammar g { start s  s -> C_A }");
        assert_eq!((r.succeed, r.stop), (2, 1));
    }

    #[test]
    fn a_parallel_string_stops_when_every_branch_has_settled() {
        // (C_A C_A, C_B): stops after C_A C_B at the earliest, succeeds after 6 events.
        let r = main_distance("task A; task B; grammar g { start s  s -> (C_A C_A, C_B) }");
        assert_eq!((r.succeed, r.stop), (6, 2));
    }

    #[test]
    fn a_composite_ends_by_its_goal_after_its_grammar() {
        let r = main_distance(
            "task A; task T { control grammar inner } grammar inner { start i  i -> C_A }
             grammar g { start s  s -> C_T } main g",
        );
        assert_eq!((r.succeed, r.stop), (4, 2));
    }

    #[test]
    fn recursion_takes_its_shortest_way_out() {
        let r =
            main_distance("task A; condition more; grammar g { start s  s -> C_A (more <> s) }");
        assert_eq!((r.succeed, r.stop), (3, 1));
    }
}
