//! How a command ends: its exit code, chosen by the kind of outcome (a
//! type), never by an error's text.

use std::fmt;
use std::process::ExitCode;

/// The exit codes of every command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exit {
    /// Everything asked for was done.
    Ok = 0,
    /// An input is invalid (a file, a frame, a value in it), or an output
    /// could not be written; what could be done was done.
    Invalid = 1,
    /// The command line asks for something impossible (clap's own errors
    /// exit 2 too).
    Usage = 2,
    /// `detect`: the frame was processed, but cannot be trusted to decide
    /// anything (decision `unknown`; the report says why).
    Unknown = 3,
}

impl From<Exit> for ExitCode {
    fn from(e: Exit) -> ExitCode {
        ExitCode::from(e as u8)
    }
}

/// A command line that asks for something impossible: [`Exit::Usage`].
#[derive(Debug)]
pub struct UsageError {
    code: &'static str,
    message: String,
    help: Option<String>,
}

impl UsageError {
    pub fn new(code: &'static str, message: impl Into<String>) -> UsageError {
        UsageError {
            code,
            message: message.into(),
            help: None,
        }
    }

    pub fn help(mut self, help: impl Into<String>) -> UsageError {
        self.help = Some(help.into());
        self
    }
}

impl fmt::Display for UsageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for UsageError {}

impl miette::Diagnostic for UsageError {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new(self.code))
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.help
            .as_ref()
            .map(|h| Box::new(h) as Box<dyn fmt::Display>)
    }
}

/// A usage error as a report (what commands return).
pub fn usage(code: &'static str, message: impl Into<String>) -> miette::Report {
    miette::Report::new(UsageError::new(code, message))
}

/// [`usage`] with a help line.
pub fn usage_with_help(
    code: &'static str,
    help: impl Into<String>,
    message: impl Into<String>,
) -> miette::Report {
    miette::Report::new(UsageError::new(code, message).help(help))
}

/// The exit code of a failed command: usage errors (ours, and outputs that
/// would overwrite inputs) are [`Exit::Usage`], everything else
/// [`Exit::Invalid`].
pub fn exit_of(report: &miette::Report) -> Exit {
    use modelsight::run::RunError;
    if report.downcast_ref::<UsageError>().is_some()
        || report
            .downcast_ref::<modelsight::output::OutputClash>()
            .is_some()
        || matches!(
            report.downcast_ref::<RunError>(),
            Some(RunError::Topic { .. } | RunError::Settings(_))
        )
    {
        Exit::Usage
    } else {
        Exit::Invalid
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_exit_code_follows_the_error_type_not_its_text() {
        assert_eq!(exit_of(&usage("usage::pose", "bad pose")), Exit::Usage);
        // A code that merely looks like a usage code is not one.
        let lookalike = miette::miette!(code = "usage::pose", "not a usage error");
        assert_eq!(exit_of(&lookalike), Exit::Invalid);
        let clash = miette::Report::new(modelsight::output::OutputClash::Twice {
            output: "a.png".into(),
        });
        assert_eq!(exit_of(&clash), Exit::Usage);
        assert_eq!(ExitCode::from(Exit::Unknown), ExitCode::from(3));
    }
}
