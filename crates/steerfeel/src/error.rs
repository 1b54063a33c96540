//! The library's typed errors: each carries the numbers that explain it.

use std::path::PathBuf;

use steerfeel_core::{CoreError, Num};

/// Everything that can go wrong in steerfeel's library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read. The operating system's reason is the error's source (printed
    /// once, after this message, by whoever prints the chain).
    #[error("{path}: cannot read")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// A parameter file is not valid TOML.
    #[error("{file}: not valid TOML: {message}")]
    ParamsSyntax {
        /// The file (or `<embedded …>`).
        file: String,
        /// The TOML parser's message, with line and column.
        message: String,
    },
    /// A parameter file has a key the schema does not know.
    #[error("{file}: unknown key `{key}`{}", Hint(hint))]
    UnknownKey {
        /// The file.
        file: String,
        /// The full dotted key, e.g. `eps.rack.dampin`.
        key: String,
        /// The known key closest to it, if one is close.
        hint: Option<Suggestion>,
    },
    /// A required parameter is missing.
    #[error("{file}: missing key `{key}` ({expected})")]
    MissingKey {
        /// The file.
        file: String,
        /// The full dotted key.
        key: String,
        /// What the key means and its unit.
        expected: String,
    },
    /// A parameter has a value outside what the physics allows.
    #[error("{file}: key `{key}` = {value}: expected {expected}")]
    InvalidValue {
        /// Where the value came from: a file, or set by its path.
        file: ValueOrigin,
        /// The full dotted key.
        key: String,
        /// The value as written.
        value: String,
        /// What was expected, e.g. "a finite number > 0 (kg m^2)".
        expected: String,
    },
    /// A parameter path (as used by `set`) does not exist.
    #[error("unknown parameter path `{path}`{}", Hint(hint))]
    UnknownParameter {
        /// The dotted path asked for.
        path: String,
        /// The known path closest to it, if one is close.
        hint: Option<Suggestion>,
    },
    /// An input signal is ill-formed (bad table, bad numbers).
    #[error("{source_name}: {message}")]
    Signal {
        /// Where the signal came from (a file, or a description).
        source_name: String,
        /// What is wrong.
        message: String,
    },
    /// A run would be larger than its limits ([`crate::RunLimits`]); refused before it starts.
    #[error(
        "{what} needs {} {unit}, more than the limit of {} (`{setting}`)",
        Num(*needed),
        Num(*limit)
    )]
    TooLarge {
        /// The run, e.g. `5 s at a fixed step of 1e-12 s`.
        what: String,
        /// What it would need.
        needed: f64,
        /// `samples` or `steps`.
        unit: &'static str,
        /// The limit.
        limit: f64,
        /// The limit's name (a CLI flag `--max-samples` / `--max-steps`).
        setting: &'static str,
    },
    /// A data file (a study's `points.csv`, say) does not have the form expected.
    #[error("{file}: {message}")]
    Malformed {
        /// The file, or a description of the data.
        file: String,
        /// What is wrong, with the row and column.
        message: String,
    },
    /// A run or an experiment was configured with values that cannot work.
    #[error("invalid setting `{name}` = {value}: expected {expected}")]
    InvalidSetting {
        /// The setting, as the user knows it (e.g. `dt`).
        name: String,
        /// The value given.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// The integration produced a non-finite state.
    #[error(
        "simulation diverged at t = {} s: state `{variable}` became {value} (step {} s)",
        Num(*time),
        Num(*step)
    )]
    Diverged {
        /// Time of the step that produced the non-finite value [s].
        time: f64,
        /// The state variable's name, e.g. `omega_wg`.
        variable: &'static str,
        /// The value (NaN or ±inf).
        value: f64,
        /// The step in use [s].
        step: f64,
    },
    /// An input for a port the system does not have, a slice of the wrong length, or a step
    /// backwards in time (the core's stepping errors).
    #[error(transparent)]
    Stepping(CoreError),
    /// The time constant of a trajectory could not be found.
    #[error("time constant not found: {reason}")]
    TimeConstant {
        /// Why (e.g. the trajectory never moves).
        reason: String,
    },
    /// Sampled time histories could not be analysed (the weave figures, a tracking error): series
    /// of different lengths, a non-finite value, a window of less than a cycle, a signal that does
    /// not cross zero.
    #[error("{what}: {reason}")]
    Analysis {
        /// The analysis, e.g. `weave analysis` or `tracking`.
        what: String,
        /// What is wrong, with the values and what was expected.
        reason: String,
    },
    /// A matching strategy's real-time model failed on a set (its torque became non-finite).
    #[error("the {strategy} strategy failed at t = {} s: its HWA torque became {value}; {reason}", Num(*time))]
    StrategyFailed {
        /// The strategy, e.g. `emulation`.
        strategy: &'static str,
        /// The period where it happened [s].
        time: f64,
        /// The value (NaN or +-inf).
        value: f64,
        /// Why, and what to try.
        reason: &'static str,
    },
    /// A search failed: the amplitude refinement's optimiser, a calibration fit, the optimal
    /// matching torque.
    #[error("the search failed: {0}")]
    Optimizer(String),
    /// A run of one of `feel`'s closed-loop cars failed: which car, and its error.
    #[error("the {car} car: {source}")]
    InCar {
        /// `EPS` or `SBW`.
        car: &'static str,
        /// The car's error.
        source: Box<Error>,
    },
    /// A bench log of `identify` that cannot be fitted: no `t` column, times that do not
    /// increase, a column the model does not have, too few rows.
    #[error("{file}: {}{reason}", Where(*line, column))]
    BenchLog {
        /// The data file.
        file: String,
        /// The line of the file (1-based), where one row is at fault.
        line: Option<u64>,
        /// The column at fault, by its header name.
        column: Option<String>,
        /// What is wrong and what was expected.
        reason: String,
    },
    /// A free parameter of `identify` that cannot be fitted: given twice, not a parameter of the
    /// model identified, or a start the log-parameter fit cannot take.
    #[error("free parameter `{path}`: {reason}")]
    FreeParameter {
        /// The dotted path, e.g. `hwa.motor.damping`.
        path: String,
        /// Why it cannot be fitted, and what would do.
        reason: String,
    },
    /// An identification with fewer measured values than free parameters.
    #[error("{values} measured values for {free} free parameters: expected more values than parameters")]
    TooFewSamples {
        /// Measured values (rows times measured columns, over every log).
        values: usize,
        /// Free parameters.
        free: usize,
    },
    /// An identification whose fit cannot go on: every trial step failed, or the data do not
    /// determine the parameters at all (a singular normal matrix).
    #[error("identification failed: {reason}")]
    Identification {
        /// What happened, with the parameters concerned.
        reason: String,
    },
}

/// The row and column of a [`Error::BenchLog`], as the head of its message.
struct Where<'a>(Option<u64>, &'a Option<String>);

impl std::fmt::Display for Where<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some(line) = self.0 {
            write!(f, "line {line}: ")?;
        }
        if let Some(column) = self.1 {
            write!(f, "column `{column}`: ")?;
        }
        Ok(())
    }
}

/// Where a parameter's value came from, as an error names it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ValueOrigin {
    /// Read from this file (or a description such as `<embedded params/paper.toml>`).
    File(String),
    /// Set by its dotted path in code ([`crate::Parameters::set`]: a `--set`, Python, a study's
    /// base set), not read from a file.
    SetByPath,
}

impl std::fmt::Display for ValueOrigin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ValueOrigin::File(file) => f.write_str(file),
            ValueOrigin::SetByPath => f.write_str("set by path"),
        }
    }
}

impl From<&str> for ValueOrigin {
    fn from(file: &str) -> Self {
        ValueOrigin::File(file.into())
    }
}

impl From<String> for ValueOrigin {
    fn from(file: String) -> Self {
        ValueOrigin::File(file)
    }
}

/// What kind of failure an error is: the one classification that the command line's exit codes
/// and Python's exceptions follow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorClass {
    /// What was given cannot work: a file that cannot be read, a key, a value, a setting, a
    /// signal, a run larger than its limits (exit code 2; Python's `SteerfeelError`).
    BadInput,
    /// A run on valid input failed: it diverged, ran out of steps, found no time constant, a
    /// strategy's model failed, an analysis of its histories or a search failed (exit code 1;
    /// Python's `SimulationError`).
    RunFailed,
    /// The run went well but its output could not be written (exit code 3; Python's `OSError`).
    /// No library error is of this class: the front ends write the files.
    OutputFailed,
    /// The run was asked to stop ([`CoreError::Stopped`]: exit code 130; Python's
    /// `KeyboardInterrupt`).
    Interrupted,
}

impl Error {
    /// The error's class ([`ErrorClass`]).
    pub fn class(&self) -> ErrorClass {
        match self {
            Error::Io { .. }
            | Error::ParamsSyntax { .. }
            | Error::UnknownKey { .. }
            | Error::MissingKey { .. }
            | Error::InvalidValue { .. }
            | Error::UnknownParameter { .. }
            | Error::Signal { .. }
            | Error::TooLarge { .. }
            | Error::Malformed { .. }
            | Error::InvalidSetting { .. }
            | Error::BenchLog { .. }
            | Error::FreeParameter { .. }
            | Error::TooFewSamples { .. } => ErrorClass::BadInput,
            Error::Diverged { .. }
            | Error::Identification { .. }
            | Error::TimeConstant { .. }
            | Error::Analysis { .. }
            | Error::StrategyFailed { .. }
            | Error::Optimizer(_) => ErrorClass::RunFailed,
            Error::Stepping(core) => core_class(core),
            Error::InCar { source, .. } => source.class(),
        }
    }

    /// The error itself, under any [`Error::InCar`] naming where it happened.
    pub fn root(&self) -> &Error {
        match self {
            Error::InCar { source, .. } => source.root(),
            other => other,
        }
    }
}

/// The class of a core error: a divergence or a used-up step budget is a run that failed; a bad
/// setting, port, length or a step backwards is bad input; a stop on request is an interrupt.
pub fn core_class(e: &CoreError) -> ErrorClass {
    match e {
        CoreError::Diverged { .. } | CoreError::StepBudget { .. } => ErrorClass::RunFailed,
        CoreError::Stopped { .. } => ErrorClass::Interrupted,
        CoreError::InvalidSetting { .. }
        | CoreError::NoSuchPort { .. }
        | CoreError::Length { .. }
        | CoreError::Backwards { .. } => ErrorClass::BadInput,
    }
}

/// The known name closest to one that is not known, printed as ", did you mean `name`?".
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Suggestion(pub String);

impl std::fmt::Display for Suggestion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, ", did you mean `{}`?", self.0)
    }
}

/// An optional [`Suggestion`] in a message: nothing when there is none.
struct Hint<'a>(&'a Option<Suggestion>);

impl std::fmt::Display for Hint<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            Some(s) => s.fmt(f),
            None => Ok(()),
        }
    }
}

impl From<CoreError> for Error {
    fn from(e: CoreError) -> Self {
        match e {
            CoreError::Diverged {
                time,
                variable,
                value,
                step,
            } => Error::Diverged {
                time,
                variable,
                value,
                step,
            },
            CoreError::InvalidSetting { name, value, expected } => Error::InvalidSetting {
                name: name.into(),
                value: crate::number_text(value),
                expected: expected.into(),
            },
            other => Error::Stepping(other),
        }
    }
}

/// Short for `std::result::Result<T, steerfeel::Error>`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// The closest candidate to `word` by edit distance, if one is close (at most 3 edits, or a
/// third of the word's length).
pub(crate) fn closest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<Suggestion> {
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        let d = levenshtein(word, c);
        if best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.filter(|&(d, _)| d <= 3.max(word.len() / 3))
        .map(|(_, c)| Suggestion(c.to_string()))
}

/// [`closest`] as the tail of a message: ", did you mean `x`?", or nothing.
pub(crate) fn did_you_mean<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    Hint(&closest(word, candidates)).to_string()
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}
