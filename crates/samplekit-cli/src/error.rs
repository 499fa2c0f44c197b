//! The CLI's error: a core error (its message as the core words it), or a message of the
//! CLI's own (a file that cannot be read, a flag combination). `main` prints it as one line
//! on stderr and exits 2.

/// An error of a `samplekit` command.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// An error from the core (bad parameters, memory limit, interrupted).
    #[error(transparent)]
    Core(#[from] samplekit::Error),
    /// A message of the CLI (files, flags, formats).
    #[error("{0}")]
    Message(String),
}

impl From<String> for CliError {
    fn from(m: String) -> Self {
        CliError::Message(m)
    }
}

impl From<&str> for CliError {
    fn from(m: &str) -> Self {
        CliError::Message(m.to_string())
    }
}
