//! A study folder's `points.csv` on disk; its format (and the writer) is the library's
//! (`steerfeel::scaling::points_csv`), shared with the Python bindings.

use std::path::Path;

use anyhow::Result;
use steerfeel::scaling::{check_points, read_points, Design, PointRow};

use crate::BadInput;

/// Reads `points.csv` of a study over `factors` (symbols), checking its header and fields.
pub fn read(path: &Path, factors: &[String]) -> Result<Vec<PointRow>> {
    let text = std::fs::read(path).map_err(|e| {
        BadInput(format!(
            "{}: cannot read ({e}); is its folder the --out of a scaling run?",
            path.display()
        ))
    })?;
    Ok(read_points(&text, &path.display().to_string(), factors)?)
}

/// Checks that `rows` read from `path` are points of `design`, bit for bit.
pub fn check_against(rows: &[PointRow], design: &Design, path: &Path) -> Result<()> {
    Ok(check_points(rows, design, &path.display().to_string())?)
}
