//! The library's error type: one enum with structured variants, and its `Result` alias.

use std::path::PathBuf;

/// Everything that can go wrong inside the library, each naming what was wrong, on one line
/// (control characters in what it quotes are escaped).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A configuration or scenario value is missing, malformed or out of range.
    #[error("{}: field `{}`: {}", printable(path), printable(field), printable(reason))]
    Config {
        /// The file (or `<defaults>`, `<arguments>`) the value came from.
        path: String,
        /// The dotted field name, e.g. `vehicle.v_max_mps`.
        field: String,
        /// What was wrong and what was expected.
        reason: String,
    },
    /// A file could not be parsed (syntax, unknown field, wrong type).
    #[error("{}: {}", printable(path), printable(message))]
    Parse {
        /// The file.
        path: String,
        /// What the parser said, on one line.
        message: String,
    },
    /// A value handed to the library at run time is not usable (NaN, negative, unknown id).
    #[error("invalid {}: {}", printable(what), printable(reason))]
    Invalid {
        /// What the value is (e.g. `vehicle state of car 3`, `radius`).
        what: String,
        /// What was wrong and what was expected.
        reason: String,
    },
    /// A libsumo call raised an exception.
    #[error("libsumo {call}: {message}")]
    Sumo {
        /// The libsumo call, e.g. `vehicle.moveToXY("ego", ...)`.
        call: String,
        /// SUMO's own message.
        message: String,
    },
    /// The embedded Python interpreter or libsumo could not be set up.
    #[error("{0}")]
    Python(String),
    /// A file could not be read or written.
    #[error("{}: {cause}", printable(&path.display().to_string()))]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error (shown in the message, so not chained again).
        cause: std::io::Error,
    },
}

/// `text` with control characters (newlines, tabs) written as escapes, so that a message
/// quoting it stays on one line.
#[must_use]
pub fn printable(text: &str) -> String {
    text.chars().map(|c| if c.is_control() { c.escape_default().to_string() } else { c.to_string() }).collect()
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// A configuration error for `field` in `path`.
    pub fn config(path: impl Into<String>, field: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Config { path: path.into(), field: field.into(), reason: reason.into() }
    }

    /// An invalid run-time value.
    pub fn invalid(what: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Invalid { what: what.into(), reason: reason.into() }
    }

    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, cause: std::io::Error) -> Self {
        Error::Io { path: path.into(), cause }
    }
}
