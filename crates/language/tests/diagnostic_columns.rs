//! Diagnostics point where an editor does, whatever characters the line
//! holds: the `LINE:COL` of the headline and of the rendered report count
//! characters (not bytes), and the caret stands under the first character of
//! the span on screen (wide CJK characters take two columns there). Spans are
//! byte ranges and need not fall on character boundaries (toml's point into
//! a character it refuses); rendering one never panics.

use taskgram_language::{Diagnostic, Source, Span, compile_partial, render_all};
use unicode_width::UnicodeWidthStr;

/// Characters with 2-, 3- and 4-byte encodings, one wide.
const LINE_BEFORE: &str = "¬ε ◇ 20° 中文 😀 ";

/// Where the rendered report of `d` puts its primary place: the `LINE:COL` of its header,
/// and the screen column (0-based, from the start of the source text) of the caret of the
/// label on source line `line`.
fn rendered_place(d: &Diagnostic, source: &Source, line: usize) -> (String, usize) {
    let out = d.render(source, false);
    let header = out
        .lines()
        .find_map(|l| l.split_once("╭─[ ").map(|(_, r)| r.trim_end_matches(" ]")))
        .unwrap_or_else(|| panic!("no header in\n{out}"));
    let mut parts = header.rsplitn(3, ':');
    let col = parts.next().unwrap_or("");
    let place = format!("{}:{col}", parts.next().unwrap_or(""));
    let rows: Vec<&str> = out.lines().collect();
    let source_row = rows
        .iter()
        .position(|r| r.trim_start().starts_with(&format!("{line} │")))
        .unwrap_or_else(|| panic!("source line {line} is not shown in\n{out}"));
    let text_start = |row: &str| {
        let bar = row.find('│').expect("a margin");
        row[..bar + '│'.len_utf8() + 1].width()
    };
    let caret_row = rows[source_row + 1];
    let caret = caret_row
        .char_indices()
        .skip_while(|(_, c)| *c != '│')
        .skip(1)
        .find(|(_, c)| matches!(c, '┬' | '─' | '╰' | '│'))
        .map(|(i, _)| caret_row[..i].width())
        .unwrap_or_else(|| panic!("no caret under line {line} in\n{out}"));
    (place, caret - text_start(rows[source_row]))
}

/// The line, column and screen column an editor shows for byte `offset` of `text`.
fn editor_place(text: &str, offset: usize) -> (usize, usize, usize) {
    let before = &text[..offset];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line = before.matches('\n').count() + 1;
    let prefix = &text[line_start..offset];
    (line, prefix.chars().count() + 1, prefix.width())
}

fn assert_points_at(text: &str, span: Span, at: usize) {
    let source = Source::new("t", text);
    let d = Diagnostic::error("E0000", span, "m");
    let (line, col, screen) = editor_place(text, at);
    assert_eq!(
        d.headline(&source),
        format!("t:{line}:{col}: error[E0000]: m"),
        "headline of {span:?} in {text:?}"
    );
    let (place, caret) = rendered_place(&d, &source, line);
    assert_eq!(
        place,
        format!("{line}:{col}"),
        "rendered place of {span:?} in {text:?}"
    );
    assert_eq!(caret, screen, "caret of {span:?} in {text:?}");
}

#[test]
fn the_column_counts_characters_before_inside_and_after_a_span_of_non_ascii_text() {
    let text = format!("first = 1\nkey {LINE_BEFORE}\"ε¬ value ◇\" ° 中 tail\nlast\n");
    let start = text.find("\"ε¬").unwrap();
    let end = start + "\"ε¬ value ◇\"".len();
    // The whole string, non-ASCII before, inside and after it on the line.
    assert_points_at(&text, Span::new(start, end), start);
    // A span that starts at a non-ASCII character.
    let eps = start + 1;
    assert_points_at(&text, Span::new(eps, eps + 'ε'.len_utf8()), eps);
    // A span that starts after every wide character of the line.
    let tail = text.find("tail").unwrap();
    assert_points_at(&text, Span::new(tail, tail + 4), tail);
}

#[test]
fn a_span_inside_a_character_points_at_that_character() {
    // toml reports `description ε "probe"` at the first byte of `ε` only.
    let text = "description ε \"probe\"\n";
    let eps = text.find('ε').unwrap();
    assert_points_at(text, Span::new(eps, eps + 1), eps);
    assert_points_at(text, Span::new(eps + 1, eps + 2), eps);
    // Every byte offset of a line of multi-byte characters, empty spans and spans of one
    // byte alike.
    let text = format!("{LINE_BEFORE}x\n");
    for i in 0..text.len() {
        let at = text.floor_char_boundary(i);
        assert_points_at(&text, Span::new(i, i), at);
        assert_points_at(&text, Span::new(i, i + 1), at);
    }
}

#[test]
fn spans_past_the_end_or_backwards_render_without_a_panic() {
    for text in ["", "ε", "¬\n", "中文\r\n", "a\u{2028}b ε\x0c\n"] {
        let source = Source::new("t", text);
        for (s, e) in [(0, 0), (0, 99), (99, 99), (3, 1), (1, 2), (2, 9)] {
            let d = Diagnostic::error("E0000", Span::new(s, e), "m")
                .with_secondary(Span::new(e, s), "s");
            let out = d.render(&source, false);
            assert!(out.contains("E0000"), "{text:?} {s}..{e}: {out}");
        }
    }
}

#[test]
fn the_end_of_a_file_is_the_end_of_its_last_line() {
    for text in ["task A\n", "task A\r\n", "task A"] {
        let source = Source::new("t", text);
        let d = Diagnostic::error("E0000", Span::new(text.len(), text.len()), "m");
        assert_eq!(d.headline(&source), "t:1:7: error[E0000]: m", "{text:?}");
        assert_eq!(rendered_place(&d, &source, 1).0, "1:7", "{text:?}");
    }
}

#[test]
fn line_separators_other_than_newline_do_not_start_a_line() {
    // A form feed and U+2028 in a comment: rustc, toml and editors count lines at `\n`.
    let text = "// a\x0cb\u{2028}c\ntask A { x }\n";
    let x = text.find('x').unwrap();
    assert_points_at(text, Span::new(x, x + 1), x);
}

#[test]
fn task_file_errors_after_non_ascii_text_point_at_the_editor_column() {
    // Non-ASCII in a string before the error, in the error's token, and after it.
    let text = "task A { control f(\"¬ε◇°中\", ¢, \"中°\") }\ngrammar g { start s  s -> C_A }\n";
    let (_, diags) = compile_partial(text);
    let d = diags
        .iter()
        .find(|d| d.code == "E0001")
        .unwrap_or_else(|| panic!("no lexer error in {diags:?}"));
    let at = text.find('¢').unwrap();
    let source = Source::new("t", text);
    let (line, col, screen) = editor_place(text, at);
    assert_eq!((line, col), (1, 29));
    assert!(d.headline(&source).starts_with("t:1:29: error[E0001]"));
    assert_eq!(rendered_place(d, &source, line), ("1:29".into(), screen));
    assert!(!render_all(&diags, &source, false).is_empty());
}

#[test]
fn toml_errors_after_non_ascii_text_point_at_the_editor_column() {
    // Scenario files are TOML; toml's spans are byte ranges, some inside a character.
    let cases = [
        // The character toml refuses, after ASCII only.
        ("description ε \"probe\"\n", "ε"),
        // A bare word after non-ASCII strings on the same line.
        (
            "expect = { trace = \"C_P ¬I_P\", point = \"◇ 20°\" x }\n",
            "x",
        ),
        // A second key after wide characters in a key and a value.
        ("a = { \"中文\" = \"ε°\", \"中文\" = 1 }\n", "\"中文\" = 1"),
    ];
    for (text, wrong) in cases {
        let e = toml::from_str::<toml::Table>(text).expect_err(text);
        let span = e.span().expect("toml gives a place");
        let at = text.rfind(wrong).unwrap();
        assert_eq!(
            text.floor_char_boundary(span.start),
            at,
            "toml's place in {text:?}"
        );
        assert_points_at(text, Span::new(span.start, span.end), at);
    }
}
