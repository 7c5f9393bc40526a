//! The one table writer of the benchmarks: Markdown rows, streamed as they are measured.

use std::io::Write;

use super::write_error;
use crate::InputError;

/// A Markdown table being written: the header and its `| --- |` rule go out when it is
/// started, each row when it is given, so a long section shows its rows as they come.
pub(super) struct Table<'w> {
    out: &'w mut dyn Write,
    columns: usize,
}

impl<'w> Table<'w> {
    /// Writes the header row and the rule under it.
    pub(super) fn start(out: &'w mut dyn Write, header: &[&str]) -> Result<Table<'w>, InputError> {
        let mut table = Table {
            out,
            columns: header.len(),
        };
        table.write_row(header.iter().copied())?;
        table.write_row(header.iter().map(|_| "---"))?;
        Ok(table)
    }

    /// Writes one row; it must have a cell per column. An empty cell is written `| |`.
    pub(super) fn row<S: AsRef<str>>(
        &mut self,
        cells: impl IntoIterator<Item = S>,
    ) -> Result<(), InputError> {
        let cells: Vec<S> = cells.into_iter().collect();
        debug_assert_eq!(cells.len(), self.columns, "a row of the wrong width");
        self.write_row(cells.iter().map(AsRef::as_ref))
    }

    fn write_row<'c>(&mut self, cells: impl Iterator<Item = &'c str>) -> Result<(), InputError> {
        let mut line = String::from("|");
        for cell in cells {
            if !cell.is_empty() {
                line.push(' ');
                line.push_str(cell);
            }
            line.push_str(" |");
        }
        writeln!(self.out, "{line}").map_err(write_error)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_header_rule_and_rows_with_empty_cells_closed_up() {
        let mut out = Vec::new();
        let mut t = Table::start(&mut out, &["a", "b c", "d"]).unwrap();
        t.row(["1", "", "3"]).unwrap();
        t.row([String::from("x"), "y".into(), "z".into()]).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "| a | b c | d |\n| --- | --- | --- |\n| 1 | | 3 |\n| x | y | z |\n"
        );
    }
}
