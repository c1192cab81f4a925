//! Standard output as a fallible writer: every result goes through [`StdoutWriter`], so that a closed
//! pipe (`esg … | head -1`) or a full disk (`esg … > /dev/full`) is an error value and never a panic.

use std::io::{self, BufWriter, ErrorKind, StdoutLock, Write};

use anyhow::{anyhow, Context, Result};

/// Locked, buffered standard output that remembers the first write error, whichever layer (a
/// `write!`, serde_json, the csv crate) saw it and however that layer wrapped it.
pub struct StdoutWriter {
    inner: BufWriter<StdoutLock<'static>>,
    failure: Option<ErrorKind>,
}

impl StdoutWriter {
    /// Locks standard output for the rest of the run.
    pub fn new() -> Self {
        StdoutWriter { inner: BufWriter::new(io::stdout().lock()), failure: None }
    }

    /// Flushes, then turns the outcome of a subcommand into the program's outcome: a broken pipe (the
    /// reader is gone, e.g. `head` has all it wants) is a quiet success, any other write error a failure
    /// "writing to standard output".
    pub fn finish(mut self, result: Result<()>) -> Result<()> {
        let result = result.and_then(|()| self.flush().map_err(anyhow::Error::from));
        match self.failure {
            None => result,
            Some(ErrorKind::BrokenPipe) => Ok(()),
            Some(kind) => Err(result.err().unwrap_or_else(|| anyhow!(io::Error::from(kind)))).context("writing to standard output"),
        }
    }

    fn record<T>(&mut self, result: io::Result<T>) -> io::Result<T> {
        match &result {
            // Retried by `write_all`; not a failure.
            Err(error) if error.kind() == ErrorKind::Interrupted => {}
            Err(error) => {
                self.failure.get_or_insert(error.kind());
            }
            Ok(_) => {}
        }
        result
    }
}

impl Write for StdoutWriter {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let result = self.inner.write(buf);
        self.record(result)
    }

    fn flush(&mut self) -> io::Result<()> {
        let result = self.inner.flush();
        self.record(result)
    }
}
