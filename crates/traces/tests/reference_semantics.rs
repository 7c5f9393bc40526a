//! Property tests: the machine agrees with a direct, independent
//! implementation of the set equations of spec Section 3 (with the `else` form of
//! the conditional) on random programs, and membership agrees with bounded
//! enumeration.

mod common;

use common::{E, program_strategy, render};
use proptest::prelude::*;
use std::collections::BTreeSet;
use taskgram_traces::{Enumerator, Membership, Outcome, analyse_source, check};

type Word = Vec<String>;
type Lang = BTreeSet<(Word, Outcome)>;

/// S, F and R of a symbol string, restricted to words of at most `n` events.
#[derive(Clone, Default, PartialEq, Debug)]
struct Sets {
    s: BTreeSet<Word>,
    f: BTreeSet<(Word, Outcome)>,
    r: BTreeSet<Word>,
}

fn cat(a: &Word, b: &Word) -> Word {
    a.iter().chain(b).cloned().collect()
}

fn w(items: &[&str]) -> Word {
    items.iter().map(|s| s.to_string()).collect()
}

fn shuffles(words: &[Word], n: usize) -> BTreeSet<Word> {
    let total: usize = words.iter().map(Vec::len).sum();
    let mut out = BTreeSet::new();
    if total > n {
        return out;
    }
    fn go(words: &[Word], idx: &mut Vec<usize>, cur: &mut Word, out: &mut BTreeSet<Word>) {
        let mut done = true;
        for i in 0..words.len() {
            if idx[i] < words[i].len() {
                done = false;
                cur.push(words[i][idx[i]].clone());
                idx[i] += 1;
                go(words, idx, cur, out);
                idx[i] -= 1;
                cur.pop();
            }
        }
        if done {
            out.insert(cur.clone());
        }
    }
    go(words, &mut vec![0; words.len()], &mut Vec::new(), &mut out);
    out
}

struct Ref<'a> {
    nts: &'a [Vec<Vec<E>>],
    cur: Vec<Sets>,
    n: usize,
}

impl Ref<'_> {
    fn seq(&self, elems: &[E]) -> Sets {
        let mut acc = Sets::default();
        acc.s.insert(Vec::new());
        for e in elems {
            let b = self.elem(e);
            let mut next = Sets {
                s: BTreeSet::new(),
                f: acc.f.clone(),
                r: acc.r.clone(),
            };
            for x in &acc.s {
                for y in &b.s {
                    let z = cat(x, y);
                    if z.len() <= self.n {
                        next.s.insert(z);
                    }
                }
                for (y, o) in &b.f {
                    let z = cat(x, y);
                    if z.len() <= self.n {
                        next.f.insert((z, *o));
                    }
                }
                for y in &b.r {
                    let z = cat(x, y);
                    if z.len() <= self.n {
                        next.r.insert(z);
                    }
                }
            }
            acc = next;
        }
        acc
    }

    fn bound(&self, mut s: Sets) -> Sets {
        let n = self.n;
        s.s.retain(|x| x.len() <= n);
        s.f.retain(|(x, _)| x.len() <= n);
        s.r.retain(|x| x.len() <= n);
        s
    }

    fn elem(&self, e: &E) -> Sets {
        let mut out = Sets::default();
        match e {
            E::Servo(t) => {
                out.s.insert(w(&[&format!("C_{t}"), &format!("G_{t}")]));
                out.f
                    .insert((w(&[&format!("C_{t}")]), Outcome::Nonterminating));
                out.f.insert((
                    w(&[&format!("C_{t}"), &format!("¬I_{t}")]),
                    Outcome::Failure,
                ));
                out.r.insert(w(&[&format!("C_{t}")]));
            }
            E::Composite(t, nt) => {
                let g = &self.cur[*nt];
                let c = w(&[&format!("C_{t}")]);
                for x in &g.s {
                    out.s.insert(cat(&cat(&c, x), &w(&[&format!("G_{t}")])));
                    out.f.insert((
                        cat(&cat(&c, x), &w(&[&format!("¬G_{t}")])),
                        Outcome::Failure,
                    ));
                }
                for (x, o) in &g.f {
                    out.f.insert((cat(&c, x), *o));
                }
                for x in &g.r {
                    out.f.insert((
                        cat(&cat(&c, x), &w(&[&format!("¬I_{t}")])),
                        Outcome::Failure,
                    ));
                    out.r.insert(cat(&c, x));
                }
            }
            E::Nt(i) => return self.cur[*i].clone(),
            E::Cond(sigma, body, other) => {
                let no = w(&[&format!("¬{sigma}")]);
                // Without an else branch, `¬σ` alone: the else branch `eps`.
                let branches = [
                    (w(&[sigma]), self.seq(body)),
                    (no, self.seq(other.as_deref().unwrap_or(&[]))),
                ];
                for (first, b) in branches {
                    for x in &b.s {
                        out.s.insert(cat(&first, x));
                    }
                    for (x, o) in &b.f {
                        out.f.insert((cat(&first, x), *o));
                    }
                    for x in &b.r {
                        out.r.insert(cat(&first, x));
                    }
                }
            }
            E::Par(branches) => {
                let bs: Vec<Sets> = branches.iter().map(|b| self.seq(b)).collect();
                // Each branch contributes a word tagged S, F(outcome) or R.
                #[derive(Clone, Copy, PartialEq)]
                enum Tag {
                    S,
                    F(Outcome),
                    R,
                }
                let options: Vec<Vec<(Word, Tag)>> = bs
                    .iter()
                    .map(|b| {
                        let mut v: Vec<(Word, Tag)> =
                            b.s.iter().map(|x| (x.clone(), Tag::S)).collect();
                        v.extend(b.f.iter().map(|(x, o)| (x.clone(), Tag::F(*o))));
                        v.extend(b.r.iter().map(|x| (x.clone(), Tag::R)));
                        v
                    })
                    .collect();
                let mut combos: Vec<Vec<(Word, Tag)>> = vec![Vec::new()];
                for opt in &options {
                    let mut next = Vec::new();
                    for c in &combos {
                        let len: usize = c.iter().map(|(x, _)| x.len()).sum();
                        for o in opt {
                            if len + o.0.len() <= self.n {
                                let mut c2 = c.clone();
                                c2.push(o.clone());
                                next.push(c2);
                            }
                        }
                    }
                    combos = next;
                }
                for c in combos {
                    let words: Vec<Word> = c.iter().map(|(x, _)| x.clone()).collect();
                    let tags: Vec<Tag> = c.iter().map(|(_, t)| *t).collect();
                    let sh = shuffles(&words, self.n);
                    if tags.iter().all(|t| *t == Tag::S) {
                        out.s.extend(sh.iter().cloned());
                    }
                    let no_r = tags.iter().all(|t| *t != Tag::R);
                    if no_r && tags.iter().any(|t| matches!(t, Tag::F(_))) {
                        let o = if tags.contains(&Tag::F(Outcome::Nonterminating)) {
                            Outcome::Nonterminating
                        } else {
                            Outcome::Failure
                        };
                        out.f.extend(sh.iter().map(|x| (x.clone(), o)));
                    }
                    if tags.contains(&Tag::R) {
                        out.r.extend(sh.iter().cloned());
                    }
                }
            }
        }
        self.bound(out)
    }

    fn fixpoint(&mut self) {
        loop {
            let next: Vec<Sets> = (0..self.nts.len())
                .map(|i| {
                    let mut u = Sets::default();
                    for alt in &self.nts[i] {
                        let s = self.seq(alt);
                        u.s.extend(s.s);
                        u.f.extend(s.f);
                        u.r.extend(s.r);
                    }
                    u
                })
                .collect();
            if next == self.cur {
                return;
            }
            self.cur = next;
        }
    }
}

const N: usize = 6;

/// The tests' configuration: `cases` programs from a fixed seed, so that every run checks
/// the same programs in the same time. Some random programs (recursion inside parallel
/// strings inside parallel strings) make bounded enumeration exponential in the bound (a
/// seed that finds one runs for many minutes), so a random seed would make CI's duration a
/// lottery. `PROPTEST_RNG_SEED=N` explores other seeds by hand.
fn config(cases: u32) -> ProptestConfig {
    let mut config = ProptestConfig {
        cases,
        ..ProptestConfig::default()
    };
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        config.rng_seed = proptest::test_runner::RngSeed::Fixed(1);
    }
    config
}

fn machine_language(src: &str) -> Option<(Lang, taskgram_traces::Analysis)> {
    let (_, a) = analyse_source(src).ok()?;
    let mut out = Lang::new();
    for (word, o) in Enumerator::new(&a.language, N) {
        let text: Word = word
            .iter()
            .map(|l| a.language.name(*l).to_string())
            .collect();
        assert!(out.insert((text, o)), "enumeration produced a duplicate");
    }
    Some((out, a))
}

proptest! {
    #![proptest_config(config(250))]

    #[test]
    fn enumeration_equals_the_set_equations(nts in program_strategy()) {
        let src = render(&nts);
        // Programs with derivation loops are rejected; skip them.
        let Some((machine, a)) = machine_language(&src) else { return Ok(()) };
        let mut r = Ref { nts: &nts, cur: vec![Sets::default(); nts.len()], n: N };
        r.fixpoint();
        let main = r.cur[0].clone();
        let mut reference: Lang = main.s.iter().map(|x| (x.clone(), Outcome::Success)).collect();
        reference.extend(main.f.iter().cloned());
        prop_assert_eq!(&machine, &reference, "program:\n{}", src);

        // Every enumerated trace is a member with that outcome.
        for (word, o) in &machine {
            let labels: Vec<_> = word.iter().map(|e| a.language.label(e)).collect();
            match check(&a.language, &labels) {
                Membership::Member(os) => prop_assert!(os.contains(o), "{:?} {:?} {:?}", word, o, os),
                m => prop_assert!(false, "{:?} enumerated but {:?}", word, m),
            }
        }
    }

}

proptest! {
    #![proptest_config(config(80))]
    #[test]
    fn random_words_are_members_exactly_when_enumerated(
        nts in program_strategy(),
        words in prop::collection::vec(prop::collection::vec(0usize..12, 0..=N), 40),
    ) {
        let src = render(&nts);
        let Some((machine, a)) = machine_language(&src) else { return Ok(()) };
        let alphabet = ["C_A", "G_A", "¬I_A", "C_B", "G_B", "¬I_B", "C_T", "G_T", "¬I_T", "¬G_T", "x", "¬y"];
        for idx in words {
            let word: Word = idx.iter().map(|i| alphabet[*i].to_string()).collect();
            let labels: Vec<_> = word.iter().map(|e| a.language.label(e)).collect();
            let enumerated: BTreeSet<Outcome> = machine.iter().filter(|(x, _)| *x == word).map(|(_, o)| *o).collect();
            match check(&a.language, &labels) {
                Membership::Member(os) => {
                    let os: BTreeSet<Outcome> = os.into_iter().collect();
                    prop_assert_eq!(os, enumerated, "{:?}\n{}", word, src);
                }
                Membership::NotMember { .. } => prop_assert!(enumerated.is_empty(), "{:?} enumerated but rejected\n{}", word, src),
            }
        }
    }
}

#[test]
fn reference_reproduces_the_paper_example() {
    let nts = vec![
        vec![vec![E::Servo("P".into()), E::Nt(1)]],
        vec![vec![E::Servo("Q".into()), E::Nt(2)]],
        vec![vec![E::Servo("R".into())]],
    ];
    let mut r = Ref {
        nts: &nts,
        cur: vec![Sets::default(); 3],
        n: 10,
    };
    r.fixpoint();
    assert_eq!(r.cur[0].s.len() + r.cur[0].f.len(), 7);
}

/// The random programs are mostly valid, so the properties above test
/// something: run the generator alone and count.
#[test]
fn generator_yields_mostly_valid_programs() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let mut ok = 0;
    for _ in 0..200 {
        let nts = program_strategy().new_tree(&mut runner).unwrap().current();
        if analyse_source(&render(&nts)).is_ok() {
            ok += 1;
        }
    }
    assert!(ok >= 60, "only {ok} of 200 random programs are valid");
}

/// `tests/data/slow/parallel_recursion.task` (recursion inside parallel strings inside
/// parallel strings, whose unpacked derivation sets grew tenfold per event): the machine's
/// listing of at most 6 events is the set equations' language.
#[test]
fn parallel_recursion_lists_the_language_of_the_set_equations() {
    use E::{Composite, Cond, Nt, Par};
    let a = || E::Servo("A".into());
    let b = || E::Servo("B".into());
    let x = |body: Vec<E>| Cond("x".into(), body, None);
    let nts = vec![
        // n0 -> (C_A n0, (x <> C_A C_A) (n0, n1)) | (x <> C_A C_A) (C_A, C_T) C_B
        vec![
            vec![Par(vec![
                vec![a(), Nt(0)],
                vec![x(vec![a(), a()]), Par(vec![vec![Nt(0)], vec![Nt(1)]])],
            ])],
            vec![
                x(vec![a(), a()]),
                Par(vec![vec![a()], vec![Composite("T".into(), 3)]]),
                b(),
            ],
        ],
        // n1 -> (y <> eps) ((x <> C_A) n1, n1) (eps, (C_A, C_A C_A)) | (n0 C_A, n2)
        vec![
            vec![
                Cond("y".into(), vec![], None),
                Par(vec![vec![x(vec![a()]), Nt(1)], vec![Nt(1)]]),
                Par(vec![vec![], vec![Par(vec![vec![a()], vec![a(), a()]])]]),
            ],
            vec![Par(vec![vec![Nt(0), a()], vec![Nt(2)]])],
        ],
        // n2 -> eps | (x <> C_B)
        vec![vec![], vec![x(vec![b()])]],
        // inner: s -> C_A | C_A C_A
        vec![vec![a()], vec![a(), a()]],
    ];
    let n = 6;
    let mut r = Ref {
        nts: &nts,
        cur: vec![Sets::default(); nts.len()],
        n,
    };
    r.fixpoint();
    let main = r.cur[0].clone();
    let mut reference: Lang = main
        .s
        .iter()
        .map(|x| (x.clone(), Outcome::Success))
        .collect();
    reference.extend(main.f.iter().cloned());

    let src = include_str!("../../../tests/data/slow/parallel_recursion.task");
    let (_, an) = analyse_source(src).unwrap_or_else(|d| panic!("{d:#?}"));
    let mut listing = Enumerator::new(&an.language, n);
    let machine: Lang = listing
        .by_ref()
        .map(|(word, o)| {
            let text = word.iter().map(|l| an.language.name(*l).to_string());
            (text.collect(), o)
        })
        .collect();
    assert!(!listing.exhausted());
    assert_eq!(machine.len(), 100);
    assert_eq!(machine, reference);
}
