//! How a command ends: [`CliError`] (usage, status 2; failure, status 1; a
//! closed pipe, quietly), standard output written in one buffered go, and
//! the summary lines the commands share.

use std::io::Write;

use crate::native::flags::UsageError;

/// How a command failed: bad input (status 2) or a failure while running (status 1).
#[derive(Debug)]
pub enum CliError {
    /// A value the user must change.
    Usage(String),
    /// Something failed while running.
    Failed(anyhow::Error),
    /// The reader of standard output went away (`casimir check | head -1`): end
    /// quietly, as other Unix tools do.
    ClosedPipe,
    /// `casimir check` ran and reported a failed check (its output says which).
    ChecksFailed,
}

/// Runs `write` on a buffered, locked standard output and flushes it. A closed
/// pipe becomes [`CliError::ClosedPipe`]; any other failure (a full disk) is a
/// runtime failure naming what was being written.
pub fn write_stdout(
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), CliError> {
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let result = write(&mut out).and_then(|()| out.flush());
    match result {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(CliError::ClosedPipe),
        Err(e) => Err(CliError::Failed(
            anyhow::Error::new(e).context("writing to standard output"),
        )),
    }
}

impl From<anyhow::Error> for CliError {
    /// A [`UsageError`] anywhere in the chain is a usage error (status 2);
    /// anything else is a failure while running (status 1).
    fn from(err: anyhow::Error) -> Self {
        match err.downcast_ref::<UsageError>() {
            Some(usage) => Self::Usage(usage.0.clone()),
            None => Self::Failed(err),
        }
    }
}

/// The summary line `simulate` ends with on stderr.
pub fn print_work(samples: usize, work: casimir_core::Work) {
    eprintln!(
        "casimir: {samples} samples, {} steps ({} rejected), {} RHS evaluations",
        work.steps, work.rejected, work.rhs_evals
    );
}

/// Each check as two lines: its status and claim, then its measured figure.
///
/// # Errors
/// A failed write.
pub fn write_checks(
    out: &mut dyn Write,
    checks: &[casimir_core::checks::Check],
) -> std::io::Result<()> {
    for c in checks {
        writeln!(
            out,
            "{:<7} {}\n        {}",
            c.status.to_string(),
            c.claim,
            c.figure
        )?;
    }
    Ok(())
}
