//! Writing a report folder: `index.html`, `results.h5` and `summary.json` go into the
//! folder (created if missing), each written whole by [`phsv_io::atomic::write`]. Nothing
//! else in the folder is touched: a user's files and earlier outputs of other commands
//! stay (docs/files.md, "Output files").

use crate::{ReportError, Study, h5, html, json};
use std::path::{Path, PathBuf};

/// The files of a report folder.
pub const FILES: [&str; 3] = ["index.html", "results.h5", "summary.json"];

/// Render `study` and write its three files into `dir`; returns their paths and the
/// summary.
pub fn report_folder(
    study: &Study,
    dir: &Path,
) -> Result<([PathBuf; 3], serde_json::Value), ReportError> {
    if dir.exists() && !dir.is_dir() {
        return Err(ReportError::Io(phsv_io::IoError::File {
            path: dir.display().to_string(),
            cause: std::io::Error::other("exists and is not a folder; the report needs a folder"),
        }));
    }
    // Render everything before writing anything.
    let (page, figures) = html::render(study)?;
    let results = h5::render(study)?;
    let summary = json::summary(study, figures)?;
    let text = serde_json::to_string_pretty(&summary)?;
    let paths = FILES.map(|f| dir.join(f));
    phsv_io::atomic::write(&paths[0], page.as_bytes())?;
    phsv_io::atomic::write(&paths[1], &results)?;
    phsv_io::atomic::write(&paths[2], text.as_bytes())?;
    Ok((paths, summary))
}
