//! `casimir check`: the paper's claims, each checked and printed with its
//! figure; exit 1 when one fails.

use casimir_core::checks::{Status, paper_checks};

use crate::native::output::{CliError, write_checks, write_stdout};

pub(crate) fn check() -> Result<(), CliError> {
    let checks = paper_checks();
    let failed = checks.iter().filter(|c| c.status == Status::Fail).count();
    let errata = checks
        .iter()
        .filter(|c| c.status == Status::Erratum)
        .count();
    write_stdout(|out| {
        write_checks(out, &checks)?;
        writeln!(
            out,
            "{} checks: {} passed, {failed} failed, {errata} erratum in the paper",
            checks.len(),
            checks.len() - failed - errata
        )
    })?;
    if failed == 0 {
        Ok(())
    } else {
        Err(CliError::ChecksFailed)
    }
}
