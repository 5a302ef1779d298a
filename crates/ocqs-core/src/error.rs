//! Errors of the engine. Every failure is a value: invalid input is [`Error::Task`], a task no
//! trajectory can meet is [`Error::Infeasible`], a stopped computation [`Error::Interrupted`], a
//! request for more memory than the budget allows [`Error::Memory`]. Nothing in `ocqs-core` panics on user input.

use std::fmt;

/// Where in a task a problem sits: the field, and (0-based, as in the arrays) the joint and via point.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Location {
    /// Name of the field as the user wrote it (`via_points`, `velocity`, `intervals`, ...).
    pub field: String,
    /// Joint index (0-based), when the problem belongs to one joint.
    pub joint: Option<usize>,
    /// Via point index (0-based), when the problem belongs to one via point (or one interval).
    pub via_point: Option<usize>,
}

impl Location {
    /// A location naming only the field.
    pub fn field(field: impl Into<String>) -> Self {
        Location {
            field: field.into(),
            joint: None,
            via_point: None,
        }
    }
    /// The same location, at joint `j` (0-based).
    pub fn joint(mut self, j: usize) -> Self {
        self.joint = Some(j);
        self
    }
    /// The same location, at via point (or interval) `i` (0-based).
    pub fn via_point(mut self, i: usize) -> Self {
        self.via_point = Some(i);
        self
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.field)?;
        match (self.via_point, self.joint) {
            (Some(i), Some(j)) => write!(f, " (via point {i}, joint {j})"),
            (None, Some(j)) => write!(f, " (joint {j})"),
            (Some(i), None) => write!(f, " (via point {i})"),
            (None, None) => Ok(()),
        }
    }
}

/// The engine's error type.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// The input is invalid; `at` names the field, joint and via point (indices are 0-based).
    #[error("{at}: {message}")]
    Task {
        /// Where.
        at: Location,
        /// What is wrong, in words.
        message: String,
    },
    /// No trajectory can meet the limits; `at` says which limit and where.
    #[error("infeasible: {at}: {message}")]
    Infeasible {
        /// Which limit, and where.
        at: Location,
        /// Why it cannot be met, in words.
        message: String,
    },
    /// The computation was stopped by [`crate::interrupt::request`] (Ctrl-C in the Python layer).
    #[error("interrupted")]
    Interrupted,
    /// The computation would need more memory than [`crate::budget`] allows.
    #[error("{at}: {message}")]
    Memory {
        /// The option or size that asks for it.
        at: Location,
        /// How much it would take, against the budget.
        message: String,
    },
}

/// The location of an error that has none (an interruption).
static NOWHERE: Location = Location {
    field: String::new(),
    joint: None,
    via_point: None,
};

impl Error {
    /// An [`Error::Task`] (invalid input) at `at`.
    pub fn task(at: Location, message: impl Into<String>) -> Self {
        Error::Task {
            at,
            message: message.into(),
        }
    }
    /// An [`Error::Infeasible`] (no trajectory can meet the limits) at `at`.
    pub fn infeasible(at: Location, message: impl Into<String>) -> Self {
        Error::Infeasible {
            at,
            message: message.into(),
        }
    }
    /// The location the error names.
    pub fn location(&self) -> &Location {
        match self {
            Error::Task { at, .. } | Error::Infeasible { at, .. } | Error::Memory { at, .. } => at,
            Error::Interrupted => &NOWHERE,
        }
    }
}

/// The engine's result type.
pub type Result<T> = std::result::Result<T, Error>;
