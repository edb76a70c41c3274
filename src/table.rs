//! Every CSV table orbitscope writes goes through here: the `csv` crate (quoting, one record
//! per row, the same field count on every row) and one number format — the shortest decimal
//! that reads back to the same f64 (`0.05`, `1.2e-10`; ryu's round-trip form), so a table
//! invents no digit and loses none, whatever the magnitude.

use std::io::{self, Write};

/// A CSV table being written: a header, then rows of any serializable tuple or array
/// (numbers, booleans, strings; `None` for an empty field).
pub struct CsvTable<W: Write> {
    out: csv::Writer<W>,
}

impl<W: Write> CsvTable<W> {
    /// Starts the table with its header.
    pub fn new(out: W, header: &[&str]) -> io::Result<Self> {
        let mut out = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(out);
        out.write_record(header)?;
        Ok(Self { out })
    }

    /// Writes one row.
    pub fn row(&mut self, row: impl serde::Serialize) -> io::Result<()> {
        Ok(self.out.serialize(row)?)
    }

    /// Flushes the table and hands back its writer (an [`OutFile`](crate::output::OutFile)
    /// is then committed).
    pub fn finish(self) -> io::Result<W> {
        self.out.into_inner().map_err(|e| e.into_error())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_exactly_and_empty_fields_stay_empty() {
        let mut buf = Vec::new();
        let mut t = CsvTable::new(&mut buf, &["kind", "x", "y", "ok"]).unwrap();
        let x = 0.1 + 0.2;
        t.row(("a", x, Some(1.5e-10), true)).unwrap();
        t.row(("b, quoted", -0.0, None::<f64>, false)).unwrap();
        t.finish().unwrap();
        let text = String::from_utf8(buf).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "kind,x,y,ok");
        let cells: Vec<&str> = lines[1].split(',').collect();
        assert_eq!(cells[1].parse::<f64>().unwrap(), x, "{text}");
        assert_eq!(cells[2].parse::<f64>().unwrap(), 1.5e-10, "{text}");
        assert_eq!(lines[2], "\"b, quoted\",-0.0,,false");
    }
}
