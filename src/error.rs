//! The crate's error type.
//!
//! Every fallible public function returns [`Result<T>`](Result). Errors carry structured
//! fields so that callers can react to them programmatically; states, actions and
//! objectives are reported through their `Debug` form.
//!
//! # Example
//! ```
//! use cirl::{Error, human::Boltzmann};
//! let err = Boltzmann::new(-1.0).unwrap_err();
//! assert!(matches!(err, Error::InvalidParameter { name: "beta", .. }));
//! assert_eq!(err.to_string(), "parameter beta = -1 is out of range: expected a finite rationality coefficient β > 0 (the rational human is `Rational`)");
//! ```

use thiserror::Error;

/// Everything that can go wrong when building, compiling or solving a CIRL game.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// A set that must be non-empty is empty (objectives, an action set of a
    /// non-terminal state, a transition's support, a policy's action list, …).
    #[error("empty set: {what}{}", context.as_deref().map(|c| format!(" ({c})")).unwrap_or_default())]
    EmptySet {
        /// Which set is empty.
        what: &'static str,
        /// Where (for example the state), if it applies.
        context: Option<String>,
    },
    /// A probability vector does not sum to 1 within [`crate::tol::DISTRIBUTION_SUM`].
    #[error("{what} is not a distribution: it sums to {sum} (tolerance {tolerance:e}){}", context.as_deref().map(|c| format!(" at {c}")).unwrap_or_default())]
    NotADistribution {
        /// Which distribution.
        what: &'static str,
        /// Where, if it applies.
        context: Option<String>,
        /// The sum found.
        sum: f64,
        /// The tolerance used.
        tolerance: f64,
    },
    /// A probability is negative, NaN or infinite.
    #[error("{what} has an invalid probability {value} at index {index}{}", context.as_deref().map(|c| format!(" ({c})")).unwrap_or_default())]
    InvalidProbability {
        /// Which distribution.
        what: &'static str,
        /// Where, if it applies.
        context: Option<String>,
        /// Position of the entry.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A vector has the wrong number of entries.
    #[error("{what} has length {found}, expected {expected}")]
    LengthMismatch {
        /// Which vector.
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// An axis of a table of action pairs has the wrong length. Such tables are laid out
    /// human action first, then robot action (`[a_H][a_R]`, as `r(s, a_H, a_R; θ)`), and
    /// the message says which axis is which; `swapped_with` names the other action axis
    /// when `found` is its length, the sign of a table given in the other order.
    #[error(
        "{table}{}: axis {axis} ({axis_name}) has length {found}, expected {expected}; the layout is {layout}{}",
        context.as_deref().map(|c| format!(" of {c}")).unwrap_or_default(),
        swapped_with.map(|o| format!(", and {found} is the number of {o}: are the action axes swapped?")).unwrap_or_default()
    )]
    AxisMismatch {
        /// Which table (`"transitions"`, `"rewards"`).
        table: &'static str,
        /// Where (for example the state), if it applies.
        context: Option<String>,
        /// The table's layout, for example `rewards[a_H][a_R][θ]`.
        layout: &'static str,
        /// The axis, from 0.
        axis: usize,
        /// What the axis indexes (`"human actions"`).
        axis_name: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        found: usize,
        /// The other action axis, when `found` is its length.
        swapped_with: Option<&'static str>,
    },
    /// A reward is NaN or infinite.
    #[error(
        "reward {value} is not finite at state {state}, human action {human_action}, robot action {robot_action}, objective {objective}"
    )]
    NonFiniteReward {
        /// The state (`Debug`).
        state: String,
        /// The human action (`Debug`).
        human_action: String,
        /// The robot action (`Debug`).
        robot_action: String,
        /// The objective (`Debug`).
        objective: String,
        /// The value returned.
        value: f64,
    },
    /// The run's observer asked the solve to stop ([`Observer::cancelled`](crate::solver::Observer::cancelled)).
    #[error("the {solver} solve was cancelled by its observer after {done} {unit}")]
    Cancelled {
        /// The solver.
        solver: &'static str,
        /// Units done when it stopped.
        done: u64,
        /// What `done` counts.
        unit: &'static str,
    },
    /// A reward of the game's own type that does not convert to `f64`
    /// ([`ToPrimitive::to_f64`](num_traits::ToPrimitive::to_f64) gave `None`).
    #[error(
        "reward {value} does not convert to a number (f64) at state {state}, human action {human_action}, robot action {robot_action}, objective {objective}"
    )]
    RewardNotConvertible {
        /// The state (`Debug`).
        state: String,
        /// The human action (`Debug`).
        human_action: String,
        /// The robot action (`Debug`).
        robot_action: String,
        /// The objective (`Debug`).
        objective: String,
        /// The value returned (`Debug`).
        value: String,
    },
    /// A Q-value or other input number is NaN or infinite.
    #[error("{what} has a non-finite value {value} at index {index}")]
    NonFiniteValue {
        /// Which input.
        what: &'static str,
        /// Position of the entry.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A scalar parameter is outside its range (γ ∉ [0, 1], β ≤ 0 or NaN, horizon 0, …).
    #[error("parameter {name} = {value} is out of range: expected {expected}")]
    InvalidParameter {
        /// The parameter's name (`"discount"`, `"beta"`, `"horizon"`, …).
        name: &'static str,
        /// The value given.
        value: f64,
        /// The valid range, in words.
        expected: &'static str,
    },
    /// γ = 1 (or an exact finite-horizon solve) needs a horizon and the game has none.
    #[error("a horizon is required (discount {discount}) but the game has none")]
    MissingHorizon {
        /// The game's discount.
        discount: f64,
    },
    /// The same label appears twice in a set that must have distinct members.
    #[error("duplicate {what}: {label}")]
    DuplicateLabel {
        /// Which set.
        what: &'static str,
        /// The repeated label (`Debug`).
        label: String,
    },
    /// Compilation reached more states than the configured limit.
    #[error("more than {limit} reachable states")]
    TooManyStates {
        /// The limit.
        limit: usize,
    },
    /// A domain configuration names something outside the game's state space (for
    /// example a recipe with a count above the cap).
    #[error("{what} {label} is outside the state space: {detail}")]
    OutsideStateSpace {
        /// What was given (`"recipe"`, …).
        what: &'static str,
        /// The value given.
        label: String,
        /// Why it is outside.
        detail: String,
    },
    /// A typed id (state, objective, action, node) outside its range, for example an id of
    /// another game or a robot that returns an action its state does not have.
    #[error("{what} {index} is out of range (there are {len})")]
    IdOutOfRange {
        /// What kind of id (`"state"`, `"objective"`, `"robot action"`, …).
        what: &'static str,
        /// The index given.
        index: usize,
        /// The number of valid ids; valid indices are `0..len`.
        len: usize,
    },
    /// A lazily read model asked for what it has not read yet: the actions of a state
    /// before [`Model::expand`](crate::game::Model::expand), or a pair's reward or
    /// transition before [`Model::read`](crate::game::Model::read).
    #[error("{what} of state {state} has not been read yet (expand or read it first)")]
    NotRead {
        /// What was asked for (`"actions"`, `"reward and transition"`).
        what: &'static str,
        /// The state's index.
        state: usize,
    },
    /// A solution, policy or robot used with a game other than the one it was computed
    /// for: the fingerprints of the two games' dynamics differ
    /// ([`crate::game::Tables::fingerprint`]).
    #[error("{what} belongs to another game (its fingerprint is {found:016x}, this game's is {expected:016x})")]
    WrongGame {
        /// What was used with the wrong game.
        what: &'static str,
        /// This game's fingerprint.
        expected: u64,
        /// The fingerprint of the game the object belongs to.
        found: u64,
    },
    /// A label or index that is not part of the compiled game.
    #[error("unknown {what}: {label}")]
    Unknown {
        /// What kind of thing.
        what: &'static str,
        /// The label or index (`Debug`).
        label: String,
    },
    /// Bayes' rule with zero evidence: no objective in the belief's support could have
    /// taken the observed action (eq. 2 is undefined).
    #[error("zero evidence: the observed action has probability 0 under every objective in the belief's support")]
    ZeroEvidence,
    /// A computation would need more memory or work than its budget allows: the
    /// [`Limits`](crate::limits::Limits) of the game (bytes of tables, tree nodes, grid
    /// points, …; steps of work), or a solver's own budget (for example the coordinator
    /// POMDP's |A_H|^|Θ|·|A_R| candidate plans). It is raised before the memory is
    /// allocated, or as soon as the count passes the limit.
    #[error("{what}: {needed:e} needed, limit {limit} (raise it with {setting})")]
    BudgetExceeded {
        /// What was counted (`"bytes of the belief tree"`, …).
        what: &'static str,
        /// How many would be needed (at least; may be a lower bound).
        needed: f64,
        /// The limit.
        limit: u64,
        /// The setting that raises the limit (`"Limits::with_memory"`,
        /// `"Limits::with_work"`, `"PlanSolver::with_budget"`, …).
        setting: &'static str,
    },
    /// A computed value is NaN or infinite: finite inputs whose sums overflow (rewards of
    /// 1e308 over several turns), or a user's rollout or choice rule that returned one.
    /// No solver returns such a value as a result, and no writer writes one.
    #[error("{what} is not finite ({value}){}", context.as_deref().map(|c| format!(" at {c}")).unwrap_or_default())]
    NonFinite {
        /// Which quantity (`"node value"`, `"grid value"`, …).
        what: &'static str,
        /// Where, if it applies.
        context: Option<String>,
        /// The value found.
        value: f64,
    },
    /// A step of an environment whose episode has ended
    /// ([`Env::step`](crate::env::Env::step)): reset it first.
    #[error("the episode ended after {turns} turns: reset the environment before the next step")]
    EpisodeOver {
        /// The turns the episode lasted.
        turns: usize,
    },
    /// A valid request that this solver or format does not support, such as the
    /// coordinator baseline with a Boltzmann human.
    #[error("unsupported: {what}: {reason}")]
    Unsupported {
        /// What was asked for.
        what: &'static str,
        /// Why it is not supported, and what to use instead.
        reason: String,
    },
    /// An iteration that must converge did not within its limit.
    #[error("{what} did not converge after {iterations} iterations (residual {residual:e}){}", context.as_deref().map(|c| format!(" at {c}")).unwrap_or_default())]
    NotConverged {
        /// What was iterated.
        what: &'static str,
        /// Where (for example the turn, state and robot action of a fixed point), if it
        /// applies.
        context: Option<String>,
        /// Iterations run.
        iterations: usize,
        /// The last residual.
        residual: f64,
    },
    /// A `.pomdp` file that does not follow Cassandra's grammar.
    #[error("line {line} of the .pomdp input: {message}")]
    Parse {
        /// The 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

/// [`Error::NonFinite`] for the first of `values` that is NaN or infinite, naming `what`
/// and where (`context` is only formatted on error).
pub(crate) fn check_finite(
    what: &'static str,
    values: impl IntoIterator<Item = f64>,
    context: impl FnOnce() -> String,
) -> Result<()> {
    match values.into_iter().find(|v| !v.is_finite()) {
        Some(value) => Err(Error::NonFinite { what, context: Some(context()), value }),
        None => Ok(()),
    }
}

/// [`Error::Unsupported`]: `what` is not supported, for `reason`.
pub(crate) fn unsupported(what: &'static str, reason: impl Into<String>) -> Error {
    Error::Unsupported { what, reason: reason.into() }
}

/// `Ok` if `ok`, else [`Error::InvalidParameter`]: the parameter `name` is `value`, which
/// is not `expected`.
pub(crate) fn check_param(ok: bool, name: &'static str, value: f64, expected: &'static str) -> Result<()> {
    if ok { Ok(()) } else { Err(Error::InvalidParameter { name, value, expected }) }
}

/// `Ok` if the fingerprints are the same, else [`Error::WrongGame`] naming `what`.
pub(crate) fn check_fingerprint(what: &'static str, expected: u64, found: u64) -> Result<()> {
    if found == expected { Ok(()) } else { Err(Error::WrongGame { what, expected, found }) }
}

/// `Ok` if `found == expected`, else [`Error::LengthMismatch`] naming `what`.
pub(crate) fn check_len(what: &'static str, expected: usize, found: usize) -> Result<()> {
    if found == expected { Ok(()) } else { Err(Error::LengthMismatch { what, expected, found }) }
}

/// `index` if it is below `len`, else [`Error::IdOutOfRange`] naming `what`.
pub(crate) fn check_id(what: &'static str, index: usize, len: usize) -> Result<usize> {
    if index < len { Ok(index) } else { Err(Error::IdOutOfRange { what, index, len }) }
}

/// `Result` with the crate's [`Error`](enum@Error).
pub type Result<T> = std::result::Result<T, Error>;
