//! `taskgram explain CODE`: what a diagnostic code means, with an example
//! and the fix (as `rustc --explain`), from the registry in `docs/errors.md`.

use crate::input::InputError;
use std::io::{self, Write};
use taskgram_language::codes;

/// Print the explanation of `code`, or without one the list of every code.
/// An unknown code is bad input, with the closest code when there is one.
pub fn run(code: Option<&str>, out: &mut dyn Write) -> Result<(), InputError> {
    let io = |e: io::Error| InputError::Other(format!("writing output: {e}"));
    let Some(asked) = code else {
        for d in codes::all() {
            writeln!(out, "{}  {}", d.code, d.title).map_err(io)?;
        }
        return writeln!(out, "\n`taskgram explain CODE` explains one.").map_err(io);
    };
    let code = normalize(asked);
    match codes::explain(&code) {
        Some(d) => writeln!(out, "{}: {}\n\n{}", d.code, d.title, d.text).map_err(io),
        None => Err(InputError::Other(unknown(asked, &code))),
    }
}

/// `e0350` and `0350` mean `E0350`.
fn normalize(code: &str) -> String {
    let code = code.trim().to_ascii_uppercase();
    if code.len() == 4 && code.bytes().all(|b| b.is_ascii_digit()) {
        format!("E{code}")
    } else {
        code
    }
}

fn unknown(asked: &str, code: &str) -> String {
    let mut msg = if codes::is_code(code) {
        format!("`{asked}` is not a code of taskgram")
    } else {
        format!("`{asked}` is not a code: codes look like E0350 or W0204")
    };
    let close = close_codes(code);
    if let Some((last, first)) = close.split_last() {
        if first.is_empty() {
            msg.push_str(&format!("; did you mean `{last}`?"));
        } else {
            let first: Vec<String> = first.iter().map(|c| format!("`{c}`")).collect();
            msg.push_str(&format!("; did you mean {} or `{last}`?", first.join(", ")));
        }
    }
    msg.push_str("\n`taskgram explain` lists every code.");
    msg
}

/// Registered codes one typo away from `code`: two neighbouring characters
/// swapped (`E0305` for `E0350`), else one character different; at most three.
fn close_codes(code: &str) -> Vec<&'static str> {
    let asked = code.as_bytes();
    let differing = |c: &str| -> Vec<usize> {
        let c = c.as_bytes();
        if c.len() != asked.len() {
            return vec![0; 3];
        }
        (0..c.len()).filter(|&i| c[i] != asked[i]).collect()
    };
    let all = codes::all().iter().map(|d| d.code);
    let swapped: Vec<&str> = all
        .clone()
        .filter(|c| {
            let d = differing(c);
            let b = c.as_bytes();
            d.len() == 2 && d[1] == d[0] + 1 && b[d[0]] == asked[d[1]] && b[d[1]] == asked[d[0]]
        })
        .collect();
    if !swapped.is_empty() {
        return swapped;
    }
    all.filter(|c| differing(c).len() == 1).take(3).collect()
}
