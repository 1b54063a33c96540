//! Output helpers: whole-or-nothing file writes, CSV building and number formatting.

use std::io::Write as _;
use std::path::Path;

use anyhow::{Context, Result};

/// Writes `bytes` to `path` whole or not at all: a temporary file beside it, then a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .with_context(|| format!("{}: not a file path", path.display()))?;
    let tmp = dir.join(format!(".{}.{}.tmp", name.to_string_lossy(), std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("{}: cannot write", path.display()))
}

/// A CSV document built in memory (header first), written atomically.
pub struct Csv {
    writer: csv::Writer<Vec<u8>>,
    numbers: steerfeel::NumberText,
}

impl Csv {
    /// A CSV with the given header row.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Result<Self> {
        let mut writer = csv::Writer::from_writer(Vec::new());
        writer.write_record(header.iter().map(|s| s.as_ref()))?;
        Ok(Self {
            writer,
            numbers: steerfeel::NumberText::new(),
        })
    }

    /// Appends a row of numbers (shortest round-trip form, [`steerfeel::NumberText`]; `None` is
    /// an empty field), with no allocation per field.
    pub fn row(&mut self, values: impl IntoIterator<Item = Option<f64>>) -> Result<()> {
        for v in values {
            match v {
                Some(x) => self.writer.write_field(self.numbers.format(x))?,
                None => self.writer.write_field("")?,
            }
        }
        self.writer.write_record(None::<&[u8]>)?;
        Ok(())
    }

    /// Appends a row of text fields (quoted where CSV needs it).
    pub fn record<S: AsRef<str>>(&mut self, fields: impl IntoIterator<Item = S>) -> Result<()> {
        let fields: Vec<S> = fields.into_iter().collect();
        self.writer.write_record(fields.iter().map(|f| f.as_ref()))?;
        Ok(())
    }

    /// The document's bytes.
    pub fn into_bytes(self) -> Result<Vec<u8>> {
        self.writer.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))
    }

    /// Writes the document to `path` atomically.
    pub fn write_to(self, path: &Path) -> Result<()> {
        write_atomic(path, &self.into_bytes()?)
    }
}
