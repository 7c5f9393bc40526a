//! The registry of diagnostic codes: what each `E0350` or `W0204` means,
//! with a minimal example and how to fix it.
//!
//! The registry is data, `docs/errors.md` at the root of the repository,
//! one `## CODE: title` section per code, embedded here at compile time so
//! that every crate that emits codes (they all depend on this one) and
//! `taskgram explain` read the same text users read in the docs. A test of
//! the binary checks that the codes emitted in the source and the sections
//! of the file are the same set.

use std::sync::OnceLock;

/// The registry's source text.
pub const ERRORS_MD: &str =
    include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/errors.md"));

/// One code of the registry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CodeDoc {
    /// `E0350`, `W0204`.
    pub code: &'static str,
    /// One line: what went wrong.
    pub title: &'static str,
    /// The explanation, in Markdown: what it means, an example, the fix.
    pub text: &'static str,
}

/// Every code of the registry, in the file's order.
pub fn all() -> &'static [CodeDoc] {
    static ALL: OnceLock<Vec<CodeDoc>> = OnceLock::new();
    ALL.get_or_init(|| parse(ERRORS_MD))
}

/// The explanation of `code` (as printed, `E0350`), if it is registered.
pub fn explain(code: &str) -> Option<&'static CodeDoc> {
    all().iter().find(|d| d.code == code)
}

/// Whether `s` has the shape of a code: `E` or `W` and four digits.
pub fn is_code(s: &str) -> bool {
    let b = s.as_bytes();
    b.len() == 5 && matches!(b[0], b'E' | b'W') && b[1..].iter().all(u8::is_ascii_digit)
}

/// The `## CODE: title` sections of `md`; other headings and the text
/// before the first section are not codes.
fn parse(md: &'static str) -> Vec<CodeDoc> {
    let mut docs: Vec<CodeDoc> = Vec::new();
    let mut rest = md;
    let mut open: Option<(&'static str, &'static str, usize)> = None;
    let mut offset = 0;
    let close =
        |docs: &mut Vec<CodeDoc>, open: Option<(&'static str, &'static str, usize)>, end| {
            if let Some((code, title, start)) = open {
                docs.push(CodeDoc {
                    code,
                    title,
                    text: md[start..end].trim(),
                });
            }
        };
    while !rest.is_empty() {
        let line_len = rest.find('\n').map_or(rest.len(), |i| i + 1);
        let line = rest[..line_len].trim_end();
        if let Some(heading) = line.strip_prefix("## ") {
            close(&mut docs, open.take(), offset);
            if let Some((code, title)) = heading.split_once(": ")
                && is_code(code)
            {
                open = Some((code, title.trim(), offset + line_len));
            }
        }
        offset += line_len;
        rest = &rest[line_len..];
    }
    close(&mut docs, open, md.len());
    docs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_section_is_a_code_once_with_a_title_and_an_explanation() {
        let docs = all();
        assert!(docs.len() > 40, "the registry lists {} codes", docs.len());
        let mut seen = std::collections::BTreeSet::new();
        for d in docs {
            assert!(seen.insert(d.code), "{} is registered twice", d.code);
            assert!(!d.title.is_empty(), "{} has no title", d.code);
            assert!(
                d.text.len() > 80,
                "{}: the explanation is too short",
                d.code
            );
            assert!(!d.text.contains("\n## "), "{}: swallowed a heading", d.code);
        }
    }

    #[test]
    fn explain_finds_a_code_and_nothing_else() {
        let d = explain("E0350").expect("E0350 is registered");
        assert_eq!(d.title, "parallel branches command the same axis");
        assert!(d.text.contains("(C_A, C_B)"));
        assert_eq!(explain("E9999"), None);
        assert_eq!(explain("Error and warning codes"), None);
    }

    #[test]
    fn sections_end_at_the_next_heading() {
        let md = "intro\n## E0001: first\n\nbody one\n\n## Notes\nnot a code\n## W0002: second\nbody two\n";
        let docs = parse(md);
        assert_eq!(
            docs,
            [
                CodeDoc {
                    code: "E0001",
                    title: "first",
                    text: "body one"
                },
                CodeDoc {
                    code: "W0002",
                    title: "second",
                    text: "body two"
                },
            ]
        );
    }
}
