//! Sweeps: a scenario's `[sweep]` table names parameters to vary, each by a
//! path into the scenario's TOML, and `taskgram test` expands it into one
//! concrete scenario per point of the cartesian product.
//!
//! ```toml
//! [sweep]
//! "world.objects.wall.position.0" = { from = 0.60, to = 0.80, steps = 5 }
//! "world.sensor.seed" = [1, 2, 3]
//! "faults.0.at_secs" = { values = [1.0, 2.5] }
//! ```
//!
//! A path's components are table keys, array indices, or — in an array of
//! tables that have a `name` — that name (`world.objects.wall`). Missing
//! table keys are created (so a default such as `world.sensor.seed` can be
//! swept); array elements must exist. The product is taken in the order the
//! parameters are written, the last one varying fastest, so the expansion
//! and the numbering of its runs depend only on the file.

use taskgram_exec::scenario::span_of;
use taskgram_language::{Diagnostic, Span};
use toml::{Table, Value};

/// More runs than this from one file is almost certainly a mistake.
pub const MAX_RUNS_PER_FILE: usize = 1_000_000;

/// One parameter of a sweep and the values it takes, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// The path as written, e.g. `world.objects.wall.position.0`.
    pub key: String,
    pub values: Vec<Value>,
}

/// A parsed `[sweep]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    pub params: Vec<Param>,
}

impl Sweep {
    /// The number of runs: the size of the product.
    pub fn len(&self) -> usize {
        self.params.iter().map(|p| p.values.len()).product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values of run `i` (`0 <= i < len()`), one per parameter.
    pub fn point(&self, mut i: usize) -> Vec<(String, Value)> {
        let mut out = vec![(String::new(), Value::Boolean(false)); self.params.len()];
        for (k, p) in self.params.iter().enumerate().rev() {
            let n = p.values.len();
            out[k] = (p.key.clone(), p.values[i % n].clone());
            i /= n;
        }
        out
    }

    /// The scenario text of run `i`: the base with the run's values set and
    /// the `[sweep]` table removed.
    pub fn text(&self, base: &Table, i: usize) -> String {
        let mut t = base.clone();
        t.remove("sweep");
        for (key, value) in self.point(i) {
            // Every key was resolved against the base when parsing, and
            // every run has the same shape, so this cannot fail here.
            let _ = set(&mut t, &key, value);
        }
        toml::to_string(&t).unwrap_or_default()
    }
}

/// Read the `[sweep]` table of a scenario, if it has one. `text` is the
/// scenario's source, for the places of errors; `table` the same text parsed.
pub fn parse(text: &str, table: &Table) -> Result<Option<Sweep>, Vec<Diagnostic>> {
    let Some(sweep) = table.get("sweep") else {
        return Ok(None);
    };
    let place = |keys: &[String]| -> Span {
        let mut path = vec!["sweep"];
        path.extend(keys.iter().map(String::as_str));
        span_of(text, &path).unwrap_or_default()
    };
    let Value::Table(sweep) = sweep else {
        return Err(vec![Diagnostic::error(
            "E0430",
            place(&[]),
            "`sweep` must be a table of parameters: `\"path.into.scenario\" = { values = [...] }`",
        )]);
    };
    let mut leaves = Vec::new();
    flatten(Vec::new(), sweep, &mut leaves);
    // The written order, which TOML's map does not keep.
    let mut leaves: Vec<(Span, Vec<String>, &Value)> = leaves
        .into_iter()
        .map(|(keys, v)| (place(&keys), keys, v))
        .collect();
    leaves.sort_by_key(|(span, _, _)| span.start);

    let mut diags = Vec::new();
    let mut params: Vec<Param> = Vec::new();
    for (span, keys, spec) in leaves {
        let key = keys.join(".");
        let values = match values_of(spec) {
            Ok(v) => v,
            Err(msg) => {
                diags.push(Diagnostic::error("E0431", span, format!("`{key}`: {msg}")));
                continue;
            }
        };
        if let Some(other) = params.iter().find(|p| {
            p.key == key
                || p.key.starts_with(&format!("{key}."))
                || key.starts_with(&format!("{}.", p.key))
        }) {
            diags.push(Diagnostic::error(
                "E0432",
                span,
                format!(
                    "`{key}` overlaps `{}`: a sweep may set each value only once",
                    other.key
                ),
            ));
            continue;
        }
        let mut probe = table.clone();
        probe.remove("sweep");
        if let Err(msg) = set(&mut probe, &key, values[0].clone()) {
            diags.push(Diagnostic::error("E0433", span, msg));
            continue;
        }
        params.push(Param { key, values });
    }
    if params.is_empty() && diags.is_empty() {
        diags.push(Diagnostic::error(
            "E0430",
            place(&[]),
            "`sweep` names no parameter",
        ));
    }
    let runs = params
        .iter()
        .try_fold(1usize, |n, p| n.checked_mul(p.values.len()));
    if runs.is_none_or(|n| n > MAX_RUNS_PER_FILE) {
        diags.push(Diagnostic::error(
            "E0434",
            place(&[]),
            format!("the sweep expands to more than {MAX_RUNS_PER_FILE} runs"),
        ));
    }
    if diags.is_empty() {
        Ok(Some(Sweep { params }))
    } else {
        Err(diags)
    }
}

const SPEC_KEYS: [&str; 5] = ["values", "from", "to", "steps", "step"];

/// Collect the parameters: a quoted key (`"a.b.c" = ...`) and a dotted or
/// nested one (`a.b.c = ...`) mean the same.
fn flatten<'t>(prefix: Vec<String>, t: &'t Table, out: &mut Vec<(Vec<String>, &'t Value)>) {
    for (k, v) in t {
        let mut keys = prefix.clone();
        keys.push(k.clone());
        match v {
            Value::Table(inner) if !inner.keys().any(|k| SPEC_KEYS.contains(&k.as_str())) => {
                flatten(keys, inner, out)
            }
            _ => out.push((keys, v)),
        }
    }
}

/// The values a parameter takes: `[a, b]`, `{ values = [a, b] }`,
/// `{ from, to, steps }` (both ends included), `{ from, to, step }`, or
/// `{ from, to }` with integers (every integer between).
fn values_of(spec: &Value) -> Result<Vec<Value>, String> {
    let list = |a: &Vec<Value>| {
        if a.is_empty() {
            Err("the list of values is empty".to_string())
        } else {
            Ok(a.clone())
        }
    };
    let t = match spec {
        Value::Array(a) => return list(a),
        Value::Table(t) => t,
        _ => {
            return Err(
                "give a list of values, `{ values = [...] }` or `{ from, to, steps }`".into(),
            );
        }
    };
    if let Some(k) = t.keys().find(|k| !SPEC_KEYS.contains(&k.as_str())) {
        return Err(format!(
            "unknown key `{k}`; a parameter has `values`, or `from`, `to` and `steps` or `step`"
        ));
    }
    if let Some(v) = t.get("values") {
        if t.len() > 1 {
            return Err("give either `values` or a range, not both".into());
        }
        return match v {
            Value::Array(a) => list(a),
            _ => Err("`values` must be a list".into()),
        };
    }
    let (Some(from), Some(to)) = (t.get("from"), t.get("to")) else {
        return Err("a range needs `from` and `to`".into());
    };
    let steps = t.get("steps");
    let step = t.get("step");
    if steps.is_some() && step.is_some() {
        return Err("give `steps` (how many values) or `step` (their spacing), not both".into());
    }
    if let (Value::Integer(a), Value::Integer(b)) = (from, to)
        && steps.is_none()
        && step.is_none_or(|s| s.is_integer())
    {
        let s = step.and_then(Value::as_integer).unwrap_or(1);
        if s <= 0 {
            return Err("`step` must be positive".into());
        }
        let (a, b) = (*a, *b);
        if b < a {
            return Err("`to` must not be less than `from`".into());
        }
        let n = (b - a) / s + 1;
        if n as u128 > MAX_RUNS_PER_FILE as u128 {
            return Err(format!(
                "the range has more than {MAX_RUNS_PER_FILE} values"
            ));
        }
        return Ok((0..n).map(|i| Value::Integer(a + i * s)).collect());
    }
    let num = |v: &Value, name: &str| match v {
        Value::Float(x) if x.is_finite() => Ok(*x),
        Value::Integer(i) => Ok(*i as f64),
        _ => Err(format!("`{name}` must be a finite number")),
    };
    let (a, b) = (num(from, "from")?, num(to, "to")?);
    let n = match (steps, step) {
        (Some(Value::Integer(n)), _) if *n >= 1 => *n as usize,
        (Some(_), _) => return Err("`steps` must be an integer of at least 1".into()),
        (None, Some(s)) => {
            let s = num(s, "step")?;
            if s <= 0.0 {
                return Err("`step` must be positive".into());
            }
            if b < a {
                return Err("`to` must not be less than `from`".into());
            }
            // Tolerate the rounding of a decimal step: 0.6 to 0.8 by 0.05 is 5 values.
            ((b - a) / s + 1e-9).floor() as usize + 1
        }
        (None, None) => return Err("a range of decimals needs `steps` or `step`".into()),
    };
    if n > MAX_RUNS_PER_FILE {
        return Err(format!(
            "the range has more than {MAX_RUNS_PER_FILE} values"
        ));
    }
    let at = |i: usize| match (steps, n) {
        (_, 1) => a,
        (Some(_), _) => a + (b - a) * i as f64 / (n - 1) as f64,
        (None, _) => a + i as f64 * num(step.unwrap_or(&Value::Float(0.0)), "step").unwrap_or(0.0),
    };
    Ok((0..n).map(|i| Value::Float(tidy(at(i)))).collect())
}

/// Round to 12 significant digits, so that `0.6 + 0.05` is written `0.65`
/// in reports and in the expanded scenario.
fn tidy(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

/// Set the value at `key` (dot-separated) in a scenario table.
pub fn set(root: &mut Table, key: &str, value: Value) -> Result<(), String> {
    let comps: Vec<&str> = key.split('.').collect();
    if comps.iter().any(|c| c.is_empty()) {
        return Err(format!("`{key}` is not a path: it has an empty component"));
    }
    set_in_table(root, &comps, value, "")
}

fn join(walked: &str, c: &str) -> String {
    if walked.is_empty() {
        c.to_string()
    } else {
        format!("{walked}.{c}")
    }
}

fn set_in_table(t: &mut Table, comps: &[&str], value: Value, walked: &str) -> Result<(), String> {
    let (first, rest) = comps.split_first().expect("a path has a component");
    if rest.is_empty() {
        t.insert(first.to_string(), value);
        return Ok(());
    }
    let entry = t
        .entry(first.to_string())
        .or_insert_with(|| Value::Table(Table::new()));
    set_in_value(entry, rest, value, &join(walked, first))
}

fn set_in_value(cur: &mut Value, comps: &[&str], value: Value, walked: &str) -> Result<(), String> {
    match cur {
        Value::Table(t) => set_in_table(t, comps, value, walked),
        Value::Array(a) => {
            let (first, rest) = comps.split_first().expect("a path has a component");
            let i = match first.parse::<usize>() {
                Ok(i) if i < a.len() => i,
                Ok(i) => {
                    return Err(format!(
                        "`{walked}` has {} element{}; there is no element {i} (indices start at 0)",
                        a.len(),
                        if a.len() == 1 { "" } else { "s" }
                    ));
                }
                Err(_) => {
                    let name = |v: &Value| v.get("name").and_then(Value::as_str).map(str::to_owned);
                    match a.iter().position(|v| name(v).as_deref() == Some(first)) {
                        Some(i) => i,
                        None => {
                            let names: Vec<String> = a.iter().filter_map(name).collect();
                            return Err(if names.is_empty() {
                                format!(
                                    "`{walked}` is a list: index it with a number, not `{first}`"
                                )
                            } else {
                                format!(
                                    "`{walked}` has no element named `{first}`; it has: {}",
                                    names.join(", ")
                                )
                            });
                        }
                    }
                }
            };
            if rest.is_empty() {
                a[i] = value;
                Ok(())
            } else {
                set_in_value(&mut a[i], rest, value, &join(walked, first))
            }
        }
        other => Err(format!(
            "`{walked}` is a {}, so `{}` cannot be set inside it",
            other.type_str(),
            comps.join(".")
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#"
program = "p.task"
[world.sensor]
lowpass_hz = 20
[[world.objects]]
name = "table"
position = [0.3, 0.0, -0.025]
[[world.objects]]
name = "wall"
position = [0.625, 0.133, 0.03]
[[faults]]
at_secs = 1.0
kind = "detach"
"#;

    fn parsed(sweep: &str) -> Result<Option<Sweep>, Vec<Diagnostic>> {
        let text = format!("{BASE}\n[sweep]\n{sweep}");
        let table: Table = toml::from_str(&text).unwrap();
        parse(&text, &table)
    }

    fn messages(r: Result<Option<Sweep>, Vec<Diagnostic>>) -> Vec<String> {
        r.unwrap_err().into_iter().map(|d| d.message).collect()
    }

    #[test]
    fn no_sweep_table_is_no_sweep() {
        let table: Table = toml::from_str(BASE).unwrap();
        assert_eq!(parse(BASE, &table).unwrap(), None);
    }

    #[test]
    fn product_in_written_order_last_fastest() {
        let s = parsed(
            "\"world.sensor.seed\" = [1, 2, 3]\n\"world.objects.wall.position.0\" = { values = [0.6, 0.7] }",
        )
        .unwrap()
        .unwrap();
        assert_eq!(s.len(), 6);
        let keys: Vec<&str> = s.params.iter().map(|p| p.key.as_str()).collect();
        assert_eq!(keys, ["world.sensor.seed", "world.objects.wall.position.0"]);
        let runs: Vec<(i64, f64)> = (0..6)
            .map(|i| {
                let p = s.point(i);
                (p[0].1.as_integer().unwrap(), p[1].1.as_float().unwrap())
            })
            .collect();
        assert_eq!(
            runs,
            [(1, 0.6), (1, 0.7), (2, 0.6), (2, 0.7), (3, 0.6), (3, 0.7)]
        );
    }

    #[test]
    fn written_order_wins_over_alphabetical() {
        let s = parsed("\"world.sensor.seed\" = [1]\n\"faults.0.at_secs\" = [2.0]")
            .unwrap()
            .unwrap();
        assert_eq!(s.params[0].key, "world.sensor.seed");
    }

    #[test]
    fn dotted_and_quoted_keys_mean_the_same() {
        let a = parsed("\"world.sensor.seed\" = [1, 2]").unwrap().unwrap();
        let b = parsed("world.sensor.seed = [1, 2]").unwrap().unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn ranges() {
        let v = |spec: &str| -> Vec<Value> {
            parsed(&format!("\"world.sensor.seed\" = {spec}"))
                .unwrap()
                .unwrap()
                .params[0]
                .values
                .clone()
        };
        let floats = |xs: &[f64]| xs.iter().map(|x| Value::Float(*x)).collect::<Vec<_>>();
        assert_eq!(
            v("{ from = 0.6, to = 0.8, steps = 5 }"),
            floats(&[0.6, 0.65, 0.7, 0.75, 0.8])
        );
        assert_eq!(
            v("{ from = 0.6, to = 0.8, step = 0.05 }"),
            floats(&[0.6, 0.65, 0.7, 0.75, 0.8])
        );
        assert_eq!(v("{ from = 0.5, to = 0.9, steps = 1 }"), floats(&[0.5]));
        assert_eq!(
            v("{ from = 1, to = 4 }"),
            (1..=4).map(Value::Integer).collect::<Vec<_>>()
        );
        assert_eq!(
            v("{ from = 0, to = 10, step = 5 }"),
            [0, 5, 10].map(Value::Integer).to_vec()
        );
    }

    #[test]
    fn expanded_text_sets_values_by_name_and_index_and_creates_defaults() {
        let text = format!(
            "{BASE}\n[sweep]\n\"world.objects.wall.position.0\" = [0.7]\n\"world.sensor.seed\" = [9]\n\"faults.0.at_secs\" = [2.5]"
        );
        let table: Table = toml::from_str(&text).unwrap();
        let s = parse(&text, &table).unwrap().unwrap();
        let out: Table = toml::from_str(&s.text(&table, 0)).unwrap();
        assert!(out.get("sweep").is_none());
        assert_eq!(
            out["world"]["objects"][1]["position"][0].as_float(),
            Some(0.7)
        );
        assert_eq!(
            out["world"]["objects"][0]["position"][0].as_float(),
            Some(0.3)
        );
        assert_eq!(out["world"]["sensor"]["seed"].as_integer(), Some(9));
        assert_eq!(out["world"]["sensor"]["lowpass_hz"].as_integer(), Some(20));
        assert_eq!(out["faults"][0]["at_secs"].as_float(), Some(2.5));
    }

    #[test]
    fn errors_name_the_parameter_and_point_at_it() {
        let text = format!("{BASE}\n[sweep]\n\"world.objects.door.position.0\" = [0.7]");
        let table: Table = toml::from_str(&text).unwrap();
        let d = parse(&text, &table).unwrap_err();
        assert_eq!(d.len(), 1);
        assert!(
            d[0].message.contains("no element named `door`")
                && d[0].message.contains("table, wall"),
            "{}",
            d[0].message
        );
        assert_eq!(&text[d[0].span.start..d[0].span.end], "[0.7]");

        let m = messages(parsed("\"world.objects.5.position\" = [[0.0, 0.0, 0.0]]"));
        assert!(m[0].contains("2 elements; there is no element 5"), "{m:?}");
        let m = messages(parsed("\"program.x\" = [1]"));
        assert!(m[0].contains("`program` is a string"), "{m:?}");
        let m = messages(parsed("\"world.sensor.seed\" = []"));
        assert!(m[0].contains("empty"), "{m:?}");
        let m = messages(parsed("\"world.sensor.seed\" = { from = 0.1, to = 0.2 }"));
        assert!(m[0].contains("needs `steps` or `step`"), "{m:?}");
        let m = messages(parsed(
            "\"world.sensor.seed\" = { values = [1], steps = 2 }",
        ));
        assert!(m[0].contains("not both"), "{m:?}");
        let m = messages(parsed(
            "\"world.objects.wall.position\" = [[0.6, 0.1, 0.03]]\n\"world.objects.wall.position.0\" = [0.7]",
        ));
        assert!(m[0].contains("overlaps"), "{m:?}");
        let m = messages(parsed("x = { from = 0, to = 2000000 }"));
        assert!(m[0].contains("more than"), "{m:?}");
    }
}
