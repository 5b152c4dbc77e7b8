//! A game given as explicit tables, for games whose sizes are known only at run time.

use std::collections::HashMap;

use super::{CirlGame, HumanActionId, ObjectiveId, RobotActionId, StateId, Views};
use crate::error::{Error, Result};
use crate::prob;

/// One state of a [`TabularGame`]: its name, action sets, and per (human action, robot
/// action) pair the transition and the reward for every objective. The tables are indexed
/// human action first, `[a_H][a_R]`, as `T(· | s, a_H, a_R)` and `r(s, a_H, a_R; θ)` are
/// written (and as [`CirlGame`] takes them); [`TabularGame::new`] names the axis whose
/// length is wrong.
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TabularState {
    /// The state's name, unique in the game.
    pub name: String,
    /// Terminal: absorbing, with no actions (the action lists and tables must be empty).
    pub terminal: bool,
    /// `A_H(s)`, in order.
    pub human_actions: Vec<String>,
    /// `A_R(s)`, in order.
    pub robot_actions: Vec<String>,
    /// `transitions[a_H][a_R]`: `T(· | s, a_H, a_R)` as `(index of the next state in the
    /// game's state list, probability)` pairs.
    pub transitions: Vec<Vec<Vec<(usize, f64)>>>,
    /// `rewards[a_H][a_R][θ]`: `r(s, a_H, a_R; θ)`.
    pub rewards: Vec<Vec<Vec<f64>>>,
}

impl TabularState {
    /// A terminal state named `name`.
    pub fn terminal(name: impl Into<String>) -> Self {
        Self { name: name.into(), terminal: true, ..Self::default() }
    }
}

/// What [`TabularGame::from_compiled`] asks a name for, with its compiled index (and,
/// for an action, its state's), so that a name can be made from the index alone.
#[derive(Debug)]
pub enum Label<'a, G: CirlGame> {
    /// A state.
    State(StateId, &'a G::State),
    /// A human action of a state.
    Human(StateId, HumanActionId, &'a G::HumanAction),
    /// A robot action of a state.
    Robot(StateId, RobotActionId, &'a G::RobotAction),
    /// An objective.
    Objective(ObjectiveId, &'a G::Objective),
}

/// A finite CIRL game given as explicit tables: states, action sets and objectives named
/// by strings, transitions and rewards as nested vectors. It implements [`CirlGame`] with
/// `String` labels, so typed episodes show the names.
///
/// [`TabularGame::new`] checks the shapes (every index in range, one table entry per
/// action pair and objective, distinct names); [`CompiledGame::new`](super::CompiledGame::new)
/// then checks the numbers (distributions, finite rewards, γ, horizon, prior) like for any
/// game. States that cannot be reached from the start state are dropped when compiling.
///
/// # Example
/// The §4 button game: the human presses blue or red, then the robot fetches.
/// ```
/// use cirl::game::{CompiledGame, TabularGame, TabularState, Views};
/// let press = TabularState {
///     name: "press".into(),
///     terminal: false,
///     human_actions: vec!["blue".into(), "red".into()],
///     robot_actions: vec!["wait".into()],
///     transitions: vec![vec![vec![(1, 1.0)]], vec![vec![(1, 1.0)]]], // [a_H][a_R]
///     rewards: vec![vec![vec![0.0, 0.0]], vec![vec![0.0, 0.0]]],     // [a_H][a_R][θ]
/// };
/// let fetch = TabularState {
///     name: "fetch".into(),
///     terminal: false,
///     human_actions: vec!["wait".into()],
///     robot_actions: vec!["blue".into(), "red".into()],
///     transitions: vec![vec![vec![(2, 1.0)], vec![(2, 1.0)]]],
///     rewards: vec![vec![vec![1.0, 0.0], vec![0.0, 1.0]]],
/// };
/// let game = TabularGame::new(
///     vec!["wants blue".into(), "wants red".into()],
///     vec![press, fetch, TabularState::terminal("done")],
///     0,
///     vec![0.5, 0.5],
///     1.0,
///     Some(2),
/// )?;
/// let compiled = CompiledGame::new(&game)?;
/// assert_eq!(compiled.tables().num_states(), 3);
/// assert_eq!(compiled.state(compiled.tables().initial_state())?, "press");
/// # Ok::<(), cirl::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(try_from = "TabularGameData"))]
pub struct TabularGame {
    objectives: Vec<String>,
    states: Vec<TabularState>,
    initial: usize,
    prior: Vec<f64>,
    discount: f64,
    horizon: Option<usize>,
    /// The indices of each state, each objective and each state's human and robot actions
    /// (rebuilt when deserialized, not written): the compile asks for every pair and
    /// objective by name, in time linear in the game.
    #[cfg_attr(feature = "serde", serde(skip_serializing))]
    index: HashMap<String, usize>,
    #[cfg_attr(feature = "serde", serde(skip_serializing))]
    objective_index: HashMap<String, usize>,
    #[cfg_attr(feature = "serde", serde(skip_serializing))]
    action_index: Vec<[Lookup; 2]>,
}

/// Action lists up to this long are searched by a scan of their names: no map to allocate,
/// and the names lie together in memory, where a map per state would scatter them.
const SCAN: usize = 8;

/// A name's position in a list: a scan for a short list, a hash map for a long one (so
/// that the compile stays linear in the game).
#[derive(Debug, Clone, PartialEq)]
struct Lookup(Option<HashMap<String, usize>>);

impl Lookup {
    fn new(names: &[String]) -> Self {
        Self((names.len() > SCAN).then(|| index_of(names)))
    }

    fn find(&self, names: &[String], name: &str) -> Option<usize> {
        if let Some(map) = &self.0 { map.get(name).copied() } else { names.iter().position(|n| n == name) }
    }
}

/// The serialized form of a [`TabularGame`]; deserializing runs [`TabularGame::new`].
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct TabularGameData {
    objectives: Vec<String>,
    states: Vec<TabularState>,
    initial: usize,
    prior: Vec<f64>,
    discount: f64,
    horizon: Option<usize>,
}

#[cfg(feature = "serde")]
impl TryFrom<TabularGameData> for TabularGame {
    type Error = Error;
    fn try_from(d: TabularGameData) -> Result<Self> {
        Self::new(d.objectives, d.states, d.initial, d.prior, d.discount, d.horizon)
    }
}

impl TabularGame {
    /// A game with the given objectives and states, start state `states[initial]`, prior,
    /// discount γ and horizon.
    ///
    /// # Errors
    /// - [`Error::EmptySet`]: no objectives, no states, or a non-terminal state without
    ///   human or robot actions.
    /// - [`Error::DuplicateLabel`]: two objectives, two states or two actions of a state
    ///   with the same name.
    /// - [`Error::IdOutOfRange`]: `initial` or a transition's next state is not a state
    ///   index.
    /// - [`Error::AxisMismatch`]: a transition or reward table whose shape is not
    ///   `|A_H(s)| × |A_R(s)|` (× |Θ| for rewards), naming the axis and, when its length
    ///   is the other action set's, that the two action axes look swapped.
    /// - [`Error::LengthMismatch`]: a terminal state with actions.
    /// - [`Error::InvalidParameter`] or [`Error::MissingHorizon`]: γ ∉ [0, 1], a horizon of
    ///   0, or γ = 1 without a horizon.
    /// - The prior's distribution errors.
    pub fn new(
        objectives: Vec<String>,
        states: Vec<TabularState>,
        initial: usize,
        prior: Vec<f64>,
        discount: f64,
        horizon: Option<usize>,
    ) -> Result<Self> {
        if objectives.is_empty() {
            return Err(Error::EmptySet { what: "objectives", context: None });
        }
        if states.is_empty() {
            return Err(Error::EmptySet { what: "states", context: None });
        }
        distinct("objective", &objectives)?;
        prob::check_prior(&prior, objectives.len())?;
        prob::check_discount_horizon(discount, horizon)?;
        let ns = states.len();
        crate::error::check_id("initial state", initial, ns)?;
        let mut index = HashMap::with_capacity(ns);
        for (i, s) in states.iter().enumerate() {
            if index.insert(s.name.clone(), i).is_some() {
                return Err(Error::DuplicateLabel { what: "state", label: s.name.clone() });
            }
            check_state(s, objectives.len(), ns)?;
        }
        let objective_index = index_of(&objectives);
        let action_index =
            states.iter().map(|s| [Lookup::new(&s.human_actions), Lookup::new(&s.robot_actions)]).collect();
        Ok(Self { objectives, states, initial, prior, discount, horizon, index, objective_index, action_index })
    }

    /// The tabular form of any compiled game: its reachable states in the compiled order,
    /// their actions, transitions and rewards, the prior, γ and the horizon, with every
    /// state, action and objective named by `label`. Compiling the result gives the same
    /// tables (so the same values from every solver).
    ///
    /// # Errors
    /// [`Error::DuplicateLabel`] if `label` gives two states, two actions of one state or
    /// two objectives the same name; the checks of [`TabularGame::new`].
    ///
    /// # Example
    /// ```
    /// use cirl::prelude::*;
    /// use cirl::game::{Label, TabularGame};
    /// let game = CompiledGame::new(&CountChefWorld::table1())?;
    /// let named = |l: Label<'_, CountChefWorld>| match l {
    ///     Label::State(_, s) => s.to_string(),
    ///     Label::Human(_, _, a) | Label::Robot(_, _, a) => a.to_string(),
    ///     Label::Objective(_, o) => CountChefWorld::recipe_name(o),
    /// };
    /// let table = TabularGame::from_compiled(&game, named)?;
    /// assert_eq!(table.states()[0].name, "0,0,0");
    /// let again = CompiledGame::new(&table)?;
    /// let solve = |human: HumanModel| ExactSolver::new(human);
    /// let v = solve(HumanModel::pedagogic(Boltzmann::new(5.0)?)).solve(&again, Run::default())?.expected_value();
    /// assert!((v - 0.9727).abs() < 5e-5);
    /// # Ok::<(), cirl::Error>(())
    /// ```
    pub fn from_compiled<G: CirlGame>(
        game: &super::CompiledGame<G>,
        label: impl Fn(Label<'_, G>) -> String,
    ) -> Result<Self> {
        use super::ActionPair;
        let t = game.tables();
        let objectives = by_index(game.objectives(), |i, o| label(Label::Objective(ObjectiveId::new(i), o)));
        let mut states = Vec::with_capacity(t.num_states());
        for s in t.states() {
            let name = label(Label::State(s, game.state(s)?));
            if t.is_terminal(s)? {
                states.push(TabularState::terminal(name));
                continue;
            }
            let human_actions =
                by_index(game.human_actions(s)?, |i, a| label(Label::Human(s, HumanActionId::new(i), a)));
            let robot_actions =
                by_index(game.robot_actions(s)?, |i, a| label(Label::Robot(s, RobotActionId::new(i), a)));
            let (mut transitions, mut rewards) = (Vec::new(), Vec::new());
            for h in 0..human_actions.len() {
                let (mut tr, mut rw) = (Vec::new(), Vec::new());
                for r in 0..robot_actions.len() {
                    let pair = ActionPair::new(RobotActionId::new(r), HumanActionId::new(h));
                    let (next, p) = t.transition(s, pair)?;
                    tr.push(next.iter().map(|n| n.index()).zip(p.iter().copied()).collect());
                    rw.push(t.objectives().map(|o: ObjectiveId| t.reward(s, pair, o)).collect::<Result<Vec<f64>>>()?);
                }
                transitions.push(tr);
                rewards.push(rw);
            }
            states.push(TabularState { name, terminal: false, human_actions, robot_actions, transitions, rewards });
        }
        Self::new(objectives, states, t.initial_state().index(), t.prior().to_vec(), t.discount(), t.horizon())
    }

    /// The objectives' names.
    pub fn objective_names(&self) -> &[String] {
        &self.objectives
    }

    /// The states, in the order given.
    pub fn states(&self) -> &[TabularState] {
        &self.states
    }

    fn state(&self, name: &str) -> Option<&TabularState> {
        self.index.get(name).map(|&i| &self.states[i])
    }

    /// The state and the pair's (human, robot) indices.
    fn pair(&self, s: &str, h: &str, r: &str) -> Option<(&TabularState, usize, usize)> {
        let i = *self.index.get(s)?;
        let [human, robot] = &self.action_index[i];
        let st = &self.states[i];
        Some((st, human.find(&st.human_actions, h)?, robot.find(&st.robot_actions, r)?))
    }
}

#[cfg(any(feature = "spec", feature = "proptest"))]
/// `table[j][i]` of a `table[i][j]` (rectangular): a table of pairs in the other order.
pub(crate) fn transpose<T>(table: Vec<Vec<T>>) -> Vec<Vec<T>> {
    let n = table.first().map_or(0, Vec::len);
    let mut out: Vec<Vec<T>> = (0..n).map(|_| Vec::with_capacity(table.len())).collect();
    for row in table {
        for (j, x) in row.into_iter().enumerate() {
            out[j].push(x);
        }
    }
    out
}

/// `f(i, item)` for every item of `all`, in order.
fn by_index<T>(all: &[T], f: impl Fn(usize, &T) -> String) -> Vec<String> {
    all.iter().enumerate().map(|(i, x)| f(i, x)).collect()
}

/// Each name's index (the names are distinct).
fn index_of(names: &[String]) -> HashMap<String, usize> {
    names.iter().enumerate().map(|(i, n)| (n.clone(), i)).collect()
}

/// [`Error::DuplicateLabel`] for the first name that repeats one before it, in one pass.
fn distinct(what: &'static str, names: &[String]) -> Result<()> {
    let mut seen = std::collections::HashSet::with_capacity(names.len());
    match names.iter().find(|n| !seen.insert(n.as_str())) {
        Some(n) => Err(Error::DuplicateLabel { what, label: n.clone() }),
        None => Ok(()),
    }
}

fn check_state(s: &TabularState, nt: usize, ns: usize) -> Result<()> {
    let ctx = || Some(format!("state {:?}", s.name));
    let (nh, nr) = (s.human_actions.len(), s.robot_actions.len());
    if s.terminal {
        if nh + nr + s.transitions.len() + s.rewards.len() > 0 {
            return Err(Error::LengthMismatch { what: "actions of a terminal state", expected: 0, found: nh + nr });
        }
        return Ok(());
    }
    for (what, n) in [("human actions", nh), ("robot actions", nr)] {
        if n == 0 {
            return Err(Error::EmptySet { what, context: ctx() });
        }
    }
    distinct("human action", &s.human_actions)?;
    distinct("robot action", &s.robot_actions)?;
    let (human, robot, objectives) = (("human actions", nh), ("robot actions", nr), ("objectives", nt));
    let (tl, rl) = ("transitions[a_H][a_R]", "rewards[a_H][a_R][θ]");
    let axis = |table, layout, axis, want, other, found| check_axis((table, layout, &s.name), axis, want, other, found);
    axis("transitions", tl, 0, human, Some(robot), s.transitions.len())?;
    axis("rewards", rl, 0, human, Some(robot), s.rewards.len())?;
    for (tr, rw) in s.transitions.iter().zip(&s.rewards) {
        axis("transitions", tl, 1, robot, Some(human), tr.len())?;
        axis("rewards", rl, 1, robot, Some(human), rw.len())?;
        for (support, per_objective) in tr.iter().zip(rw) {
            axis("rewards", rl, 2, objectives, None, per_objective.len())?;
            if let Some(&(j, _)) = support.iter().find(|(j, _)| *j >= ns) {
                return Err(Error::IdOutOfRange { what: "next state", index: j, len: ns });
            }
        }
    }
    Ok(())
}

/// [`Error::AxisMismatch`] unless axis `axis` of `table` (of state `state`) has the length
/// `want` gives; `other` is the other action axis, named when `found` is its length.
fn check_axis(
    (table, layout, state): (&'static str, &'static str, &str),
    axis: usize,
    (axis_name, expected): (&'static str, usize),
    other: Option<(&'static str, usize)>,
    found: usize,
) -> Result<()> {
    if found == expected {
        return Ok(());
    }
    let context = Some(format!("state {state:?}"));
    let swapped_with = other.filter(|&(_, n)| n == found).map(|(name, _)| name);
    Err(Error::AxisMismatch { table, context, layout, axis, axis_name, expected, found, swapped_with })
}

impl CirlGame for TabularGame {
    type State = String;
    type HumanAction = String;
    type RobotAction = String;
    type Objective = String;
    type Reward = f64;

    fn initial_state(&self) -> String {
        self.states[self.initial].name.clone()
    }
    fn objectives(&self) -> Vec<String> {
        self.objectives.clone()
    }
    fn prior(&self) -> Vec<f64> {
        self.prior.clone()
    }
    fn human_actions(&self, s: &String) -> Vec<String> {
        self.state(s).map(|st| st.human_actions.clone()).unwrap_or_default()
    }
    fn robot_actions(&self, s: &String) -> Vec<String> {
        self.state(s).map(|st| st.robot_actions.clone()).unwrap_or_default()
    }
    fn transition(&self, s: &String, h: &String, r: &String) -> Vec<(String, f64)> {
        let Some((st, hi, ri)) = self.pair(s, h, r) else { return Vec::new() };
        st.transitions[hi][ri].iter().map(|&(j, p)| (self.states[j].name.clone(), p)).collect()
    }
    fn reward(&self, s: &String, h: &String, r: &String, theta: &String) -> f64 {
        let th = self.objective_index.get(theta).copied();
        match (self.pair(s, h, r), th) {
            (Some((st, hi, ri)), Some(th)) => st.rewards[hi][ri][th],
            _ => f64::NAN,
        }
    }
    fn is_terminal(&self, s: &String) -> bool {
        self.state(s).is_none_or(|st| st.terminal)
    }
    fn discount(&self) -> f64 {
        self.discount
    }
    fn horizon(&self) -> Option<usize> {
        self.horizon
    }
    /// [`TabularGame::new`] checked every name list with a hash set, and the lists the
    /// game returns are those.
    fn labels_known_distinct(&self, _: super::sealed::Token) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one(name: &str, next: usize) -> TabularState {
        TabularState {
            name: name.into(),
            terminal: false,
            human_actions: vec!["h".into()],
            robot_actions: vec!["r".into()],
            transitions: vec![vec![vec![(next, 1.0)]]],
            rewards: vec![vec![vec![1.0]]],
        }
    }

    #[test]
    fn shapes_are_checked() {
        let ok = TabularGame::new(vec!["o".into()], vec![one("a", 0)], 0, vec![1.0], 0.5, None);
        assert!(ok.is_ok());
        let e = TabularGame::new(vec!["o".into()], vec![one("a", 3)], 0, vec![1.0], 0.5, None).unwrap_err();
        assert_eq!(e, Error::IdOutOfRange { what: "next state", index: 3, len: 1 });
        let e = TabularGame::new(vec!["o".into()], vec![one("a", 0), one("a", 0)], 0, vec![1.0], 0.5, None);
        assert!(matches!(e, Err(Error::DuplicateLabel { what: "state", .. })));
        let mut bad = one("a", 0);
        bad.rewards[0][0].push(2.0);
        let e = TabularGame::new(vec!["o".into()], vec![bad], 0, vec![1.0], 0.5, None);
        assert!(matches!(e, Err(Error::AxisMismatch { table: "rewards", axis: 2, expected: 1, found: 2, .. })));
        let e = TabularGame::new(vec!["o".into()], vec![one("a", 0)], 1, vec![1.0], 0.5, None);
        assert!(matches!(e, Err(Error::IdOutOfRange { what: "initial state", .. })));
        let e = TabularGame::new(vec![], vec![one("a", 0)], 0, vec![], 0.5, None);
        assert!(matches!(e, Err(Error::EmptySet { what: "objectives", .. })));
        let e = TabularGame::new(vec!["o".into()], vec![one("a", 0)], 0, vec![1.0], 1.0, None);
        assert!(matches!(e, Err(Error::MissingHorizon { .. })));
    }
    #[test]
    fn a_table_in_the_other_order_names_its_axes() {
        // Three human actions and two robot actions, with the tables `[a_R][a_H]`, the
        // order 0.2 took: 0.2 accepted this state, and now its axes are named.
        let names = |p: &str, n: usize| (0..n).map(|i| format!("{p}{i}")).collect::<Vec<String>>();
        let state = |nh: usize, nr: usize| TabularState {
            name: "a".into(),
            terminal: false,
            human_actions: names("h", 3),
            robot_actions: names("r", 2),
            transitions: vec![vec![vec![(0, 1.0)]; nr]; nh],
            rewards: vec![vec![vec![0.0]; nr]; nh],
        };
        let game = |st| TabularGame::new(vec!["o".into()], vec![st], 0, vec![1.0], 0.5, None);
        assert!(game(state(3, 2)).is_ok());
        let e = game(state(2, 3)).unwrap_err();
        assert_eq!(
            e,
            Error::AxisMismatch {
                table: "transitions",
                context: Some("state \"a\"".into()),
                layout: "transitions[a_H][a_R]",
                axis: 0,
                axis_name: "human actions",
                expected: 3,
                found: 2,
                swapped_with: Some("robot actions"),
            }
        );
        assert_eq!(
            e.to_string(),
            "transitions of state \"a\": axis 0 (human actions) has length 2, expected 3; the layout is \
             transitions[a_H][a_R], and 2 is the number of robot actions: are the action axes swapped?"
        );
        let mut ragged = state(3, 2);
        ragged.rewards[1].pop();
        let e = game(ragged).unwrap_err();
        assert!(matches!(
            e,
            Error::AxisMismatch { table: "rewards", axis: 1, expected: 2, found: 1, swapped_with: None, .. }
        ));
    }

    #[test]
    fn repeated_names_are_refused_when_the_game_is_built() {
        // The compile skips its pairwise check of a tabular game's labels
        // (`labels_known_distinct`): this one is what catches a repeat.
        let two = |mut s: TabularState| {
            s.transitions.push(vec![vec![(0, 1.0)]]);
            s.rewards.push(vec![vec![1.0]]);
            s
        };
        let mut h = two(one("a", 0));
        h.human_actions.push("h".into());
        let e = TabularGame::new(vec!["o".into()], vec![h], 0, vec![1.0], 0.5, None);
        assert!(matches!(e, Err(Error::DuplicateLabel { what: "human action", .. })), "{e:?}");
        let mut r = one("a", 0);
        r.robot_actions.push("r".into());
        r.transitions[0].push(vec![(0, 1.0)]);
        r.rewards[0].push(vec![1.0]);
        let e = TabularGame::new(vec!["o".into()], vec![r], 0, vec![1.0], 0.5, None);
        assert!(matches!(e, Err(Error::DuplicateLabel { what: "robot action", .. })), "{e:?}");
        let mut o = one("a", 0);
        o.rewards[0][0].push(1.0);
        let e = TabularGame::new(vec!["o".into(), "o".into()], vec![o], 0, vec![0.5, 0.5], 0.5, None);
        assert!(matches!(e, Err(Error::DuplicateLabel { what: "objective", .. })), "{e:?}");
        let game = TabularGame::new(vec!["o".into()], vec![one("a", 0)], 0, vec![1.0], 0.5, None).unwrap();
        assert!(game.labels_known_distinct(super::super::sealed::Token));
    }

    #[test]
    #[allow(clippy::float_cmp)] // the rewards are small integers, stored as given
    fn every_pair_is_found_in_short_and_long_action_lists() {
        // Lists up to SCAN long are scanned, longer ones mapped: both give each pair's
        // own entries, r = 100·h + r_index and the next state by (h + r) parity.
        for (nh, nr) in [(2, 3), (SCAN + 1, 2), (3, SCAN + 5)] {
            let names = |c: char, n: usize| (0..n).map(|i| format!("{c}{i}")).collect::<Vec<String>>();
            let state = TabularState {
                name: "s".into(),
                terminal: false,
                human_actions: names('h', nh),
                robot_actions: names('r', nr),
                transitions: (0..nh).map(|h| (0..nr).map(|r| vec![((h + r) % 2, 1.0)]).collect()).collect(),
                rewards: (0..nh).map(|h| (0..nr).map(|r| vec![(100 * h + r) as f64]).collect()).collect(),
            };
            let other = TabularState { name: "t".into(), ..state.clone() };
            let game = TabularGame::new(vec!["o".into()], vec![state, other], 0, vec![1.0], 0.5, None).unwrap();
            let (s, o) = ("s".to_string(), "o".to_string());
            for (h, ah) in names('h', nh).iter().enumerate() {
                for (r, ar) in names('r', nr).iter().enumerate() {
                    assert_eq!(game.reward(&s, ah, ar, &o), (100 * h + r) as f64, "{nh}×{nr}: {ah}, {ar}");
                    let next = if (h + r) % 2 == 0 { "s" } else { "t" };
                    assert_eq!(game.transition(&s, ah, ar), vec![(next.to_string(), 1.0)]);
                }
            }
            assert!(game.reward(&s, &"h99".to_string(), &"r0".to_string(), &o).is_nan());
            assert!(game.transition(&s, &"h0".to_string(), &"r99".to_string()).is_empty());
        }
    }
}
