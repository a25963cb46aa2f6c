//! Reading and writing description and parameter files (`std` only): the
//! format by extension, the text, and errors that name the file.

use std::path::Path;

use crate::error::{Error, Result};

/// A file's format, by its extension.
pub(crate) enum Format {
    Toml,
    Json,
}

impl Format {
    /// `.toml` or `.json` (any case); another extension is an error.
    pub(crate) fn of(path: &Path) -> Result<Self> {
        match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
            Some("toml") => Ok(Format::Toml),
            Some("json") => Ok(Format::Json),
            _ => Err(Error::ParameterFile(format!("{}: unknown file type; use a .toml or .json extension", path.display()))),
        }
    }
}

/// A file's text, or an error that names the file.
pub(crate) fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::ParameterFile(format!("cannot read {}: {e}", path.display())))
}

/// Writes `text` to the file, or an error that names the file.
pub(crate) fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::ParameterFile(format!("cannot write {}: {e}", path.display())))
}

/// A file error with the file's name in front.
pub(crate) fn in_file(e: Error, path: &Path) -> Error {
    match e {
        Error::ParameterFile(m) => Error::ParameterFile(format!("{}: {m}", path.display())),
        other => other,
    }
}
