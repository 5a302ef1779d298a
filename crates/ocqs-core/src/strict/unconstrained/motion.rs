//! Step 2 of the unconstrained planner: one joint's motion, and its construction from the task.
//!
//! A [`JointMotion`] is the joint's stops (its via turns, plus the stops its boundary states add),
//! a time-optimal run between each two, a turn acceleration at each inner stop, and optional
//! brakes at the ends. [`JointMotion::new`] cuts the joint's via values at its turns, resolves both
//! boundary states (`boundary_lead`), places the stops they add (`turns`: `settle`) and solves
//! every run with zero turn accelerations elsewhere; the later steps only change turn
//! accelerations, stop positions, and add time.

use super::boundary_lead::{brake_in_range, lead, reversed, Lead, END, START};
use crate::bounds::JointRuns;
use crate::error::{Error, Location, Result};
use crate::profile::{min_time_run, KinLimits, Profile, Run, Side, State};
use crate::strict::joint_limits;
use crate::task::Task;

/// The start's brake to rest stops beyond the first turn and the first layout
/// ([`JointMotion::new`]) does not consume that turn: a limitation of that layout (one brake,
/// then the via runs), not a proof that no unconstrained motion exists ([`is_brake_past_turn`];
/// [`JointMotion::passing_turns`] lays such a brake out).
const BRAKE_PAST_NEXT_TURN: &str = "braking the boundary velocity to rest carries the joint past \
     its next turn (planner limitation: the acceleration opposes the velocity)";

/// [`BRAKE_PAST_NEXT_TURN`] at the end (the brake of the time-reversed end state).
const BRAKE_PAST_PREVIOUS_TURN: &str = "braking the boundary velocity (time reversed) carries the \
     joint past its previous turn (planner limitation: the acceleration opposes the velocity)";

/// Whether `e` is one of the brake refusals above, which another layout or planner may still get
/// past (`strict::plan_strict` then tries [`JointMotion::passing_turns`] and the constrained
/// planner); every other error stands as it is.
pub(crate) fn is_brake_past_turn(e: &Error) -> bool {
    matches!(e, Error::Infeasible { message, .. }
        if message == BRAKE_PAST_NEXT_TURN || message == BRAKE_PAST_PREVIOUS_TURN)
}

/// One joint's motion: an optional brake at the start, runs between stops, an optional brake
/// (played backward) at the end.
#[derive(Debug, Clone)]
pub(crate) struct JointMotion {
    pub j: usize,
    pub lim: KinLimits,
    pub cut: JointRuns,
    pub pre: Option<Profile>,
    pub post: Option<Profile>,
    /// Positions of the stops (run r goes from pos[r] to pos[r+1]).
    pub pos: Vec<f64>,
    pub first: Side,
    pub last: Side,
    /// Turn acceleration magnitudes, x[r] at the start of run r (x[0] unused).
    pub x: Vec<f64>,
    pub runs: Vec<Run>,
    /// A dwell at rest inserted after the pre-brake (synchronisation).
    pub dwell_after_pre: f64,
    /// A dwell at stop k (at rest there, zero acceleration), before run k (synchronisation).
    pub dwell_at: Option<(usize, f64)>,
    /// Direction (±1) of run 0; the runs alternate.
    pub dir0: f64,
    /// The joint's position range, if any.
    pub range: Option<[f64; 2]>,
    pub constant: f64,
}

/// The stops of a joint while its boundary states are being resolved ([`JointMotion::build`]).
struct Layout {
    /// Stop positions so far (the start first).
    pos: Vec<f64>,
    /// Direction of run 0, once known (a joint without via turns has none until a boundary
    /// gives it one).
    dir0: Option<f64>,
    /// Stops added for a boundary moving away from its first run: their position is only a
    /// starting point, `settle` pushes them out as far as that boundary needs.
    placeholders: Vec<usize>,
    /// Whether a boundary's brake may pass any stop it carries the joint past
    /// ([`JointMotion::passing_turns`]); otherwise only a via turn, and only a forced brake.
    pass_turns: bool,
}

impl JointMotion {
    pub(crate) fn n(&self) -> usize {
        self.pos.len().saturating_sub(1)
    }
    pub(crate) fn sign(&self, r: usize) -> f64 {
        (self.pos[r + 1] - self.pos[r]).signum()
    }
    pub(crate) fn dist(&self, r: usize) -> f64 {
        (self.pos[r + 1] - self.pos[r]).abs()
    }
    pub(crate) fn sides(&self, r: usize, x: &[f64]) -> (Side, Side) {
        let n = self.n();
        let s = if r == 0 { self.first } else { Side::turn(x[r]) };
        let e = if r + 1 == n {
            self.last
        } else {
            Side::turn(x[r + 1])
        };
        (s, e)
    }
    pub(crate) fn run(&self, r: usize, x: &[f64]) -> Option<Run> {
        let (s, e) = self.sides(r, x);
        min_time_run(s, e, self.dist(r), &self.lim)
    }
    pub(crate) fn edges(&self) -> f64 {
        self.pre.as_ref().map_or(0.0, |p| p.duration())
            + self.post.as_ref().map_or(0.0, |p| p.duration())
            + self.dwell_after_pre
            + self.dwell_at.map_or(0.0, |d| d.1)
    }
    pub fn duration(&self) -> f64 {
        self.edges() + self.runs.iter().map(|r| r.duration()).sum::<f64>()
    }

    /// The largest turn acceleration worth trying: the acceleration limit, or the one from
    /// which the jerk limit reaches the velocity limit on the way out of the turn.
    pub(super) fn x_max(&self) -> f64 {
        self.lim
            .acceleration
            .min((2.0 * self.lim.jerk * self.lim.velocity).sqrt())
    }

    /// Direction of run r (±1): the runs alternate, every stop between them being a turn.
    pub(super) fn dir(&self, r: usize) -> f64 {
        if r.is_multiple_of(2) {
            self.dir0
        } else {
            -self.dir0
        }
    }

    /// Run r at its signed length (`None` when the length is not positive or too short for the
    /// sides).
    pub(super) fn run_signed(&self, r: usize, x: &[f64]) -> Option<Run> {
        let d = self.dir(r) * (self.pos[r + 1] - self.pos[r]);
        if d <= 0.0 {
            return None;
        }
        let (s, e) = self.sides(r, x);
        min_time_run(s, e, d, &self.lim)
    }

    /// Set up joint j: cut at turns, resolve the boundary states (see [`Lead`]), place the stops
    /// that the boundary states move ([`JointMotion::settle`]), turn accelerations 0 elsewhere.
    pub fn new(task: &Task, j: usize) -> Result<JointMotion> {
        Self::with_layout(task, j, false)
    }

    /// [`JointMotion::new`] where a boundary's brake to rest passes whatever stop it carries the
    /// joint past: the via value there is passed while braking (or, for the start itself, the
    /// joint runs on to the brake's stop and comes back). [`JointMotion::new`] refuses those
    /// brakes ([`is_brake_past_turn`]); this is the second try, kept apart so that every task
    /// the first layout plans keeps its plan.
    pub fn passing_turns(task: &Task, j: usize) -> Result<JointMotion> {
        Self::with_layout(task, j, true)
    }

    /// [`JointMotion::new`] or, with `pass_turns`, [`JointMotion::passing_turns`].
    fn with_layout(task: &Task, j: usize, pass_turns: bool) -> Result<JointMotion> {
        match Self::build(task, j, [false, false], pass_turns) {
            Err(e) => {
                // a boundary acceleration opposing the velocity: the runs first bring it to 0;
                // the brake to rest keeps decelerating and stops sooner — try it on that side
                let field = e.location().field.clone();
                let opp_start = task.start_velocity()[j] * task.start_acceleration()[j] < 0.0;
                let opp_end = -task.end_velocity()[j] * task.end_acceleration()[j] < 0.0;
                let force = [
                    opp_start && field.starts_with("start"),
                    opp_end && field.starts_with("end"),
                ];
                if force.iter().any(|&f| f) {
                    if let Ok(m) = Self::build(task, j, force, pass_turns) {
                        return Ok(m);
                    }
                }
                Err(e)
            }
            ok => ok,
        }
    }

    /// [`JointMotion::new`] with the brake to rest forced at the start and/or the end (when the
    /// boundary acceleration opposes the velocity): the stops from the start's lead through the
    /// via turns to the end's, then the stops the boundaries moved, then the runs.
    fn build(
        task: &Task,
        j: usize,
        force_brake: [bool; 2],
        pass_turns: bool,
    ) -> Result<JointMotion> {
        let q = task.joint_via(j);
        let (q0, qe) = (q[0], q[q.len() - 1]);
        let range = task.limits().position.as_ref().map(|p| p[j]);
        let mut m = JointMotion {
            j,
            lim: joint_limits(task, j),
            cut: JointRuns::new(&q),
            pre: None,
            post: None,
            pos: vec![],
            first: Side::rest(),
            last: Side::rest(),
            x: vec![],
            runs: vec![],
            dwell_after_pre: 0.0,
            dwell_at: None,
            dir0: 1.0,
            range: None,
            constant: q0,
        };
        let start = State {
            p: q0,
            v: task.start_velocity()[j],
            a: task.start_acceleration()[j],
        };
        let mut layout = m.lead_in(start, qe, range, force_brake[0], pass_turns)?;
        // the end, as the start of the time-reversed motion
        let end = State {
            p: qe,
            v: -task.end_velocity()[j],
            a: task.end_acceleration()[j],
        };
        m.lead_out(end, &mut layout, range, force_brake[1])?;
        m.pos = layout.pos;
        m.dir0 = layout.dir0.unwrap_or(1.0);
        m.x = vec![0.0; m.pos.len()];
        m.range = range;
        m.place_boundary_stops(&layout.placeholders)?;
        m.runs = m.boundary_checked_runs()?;
        Ok(m)
    }

    /// The start's [`Lead`] (`first` or `pre` set) and the stops from the start through the via
    /// turns: a placeholder stop when the start moves away from run 0, the brake's stop (which
    /// may carry the joint past the first turn, consuming it) when it brakes, and a way back to
    /// `qe` when the via values never move but the start does.
    fn lead_in(
        &mut self,
        start: State,
        qe: f64,
        range: Option<[f64; 2]>,
        force: bool,
        pass_turns: bool,
    ) -> Result<Layout> {
        let stops: Vec<f64> = self.cut.stops.iter().map(|&k| self.cut.values[k]).collect();
        let n0 = self.cut.n_runs();
        let q0 = start.p;
        // run 0's direction (when known)
        let s0 = (n0 > 0).then(|| (stops[1] - stops[0]).signum());
        let mut layout = Layout {
            pos: vec![q0],
            dir0: s0,
            placeholders: Vec::new(),
            pass_turns,
        };
        let mut consumed_first = false;
        match lead(start, s0, &self.lim, self.j, START, force)? {
            Lead::Rest => {}
            Lead::Direct(side) => self.first = side,
            Lead::Away { side, dir } => {
                self.first = side;
                layout.pos.push(q0);
                layout.placeholders.push(1);
                layout.dir0 = Some(dir);
            }
            Lead::Brake(p) => {
                brake_in_range(&p, range, START.0, self.j)?;
                layout.pos[0] = p.end().p;
                let pos0 = layout.pos[0];
                if n0 > 0 && (stops[1] - pos0) * s0.unwrap_or(0.0) <= 0.0 {
                    // the brake passes the first turn (or the end) and stops at or beyond it:
                    // the joint passes that via value while braking, so the turn is consumed
                    // and the next run starts from the brake's stop, back the other way
                    if !pass_turns && (!force || stops[1] == pos0) {
                        return Err(Error::infeasible(
                            Location::field(START.0).joint(self.j),
                            BRAKE_PAST_NEXT_TURN,
                        ));
                    }
                    consumed_first = true;
                    layout.dir0 = s0.map(|d| -d);
                }
                self.pre = Some(p);
            }
        }
        // a brake stopping exactly at the end of the only run leaves no run
        let reached_end = consumed_first && n0 == 1 && stops[1] == layout.pos[0];
        let from = if consumed_first && n0 >= 2 { 2 } else { 1 };
        if !reached_end {
            layout.pos.extend_from_slice(&stops[from..]);
        }
        if n0 == 0 && layout.pos.len() > 1 {
            // moved away from a joint that never moves between via values: come back
            layout.pos.push(qe);
        }
        Ok(layout)
    }

    /// The end's [`Lead`] (`end` the time-reversed end state; `last` or `post` set) and the stops
    /// it adds or moves: the end itself when a joint without runs must still get there, a
    /// placeholder stop before the end when it arrives moving away from the last run, the
    /// brake's stop in place of the end when it brakes.
    fn lead_out(
        &mut self,
        end: State,
        layout: &mut Layout,
        range: Option<[f64; 2]>,
        force: bool,
    ) -> Result<()> {
        let qe = end.p;
        let n = layout.pos.len() - 1;
        let last_dir = layout.dir0.map(|d| if n % 2 == 1 { d } else { -d });
        let back = (n > 0).then(|| -last_dir.unwrap_or(0.0));
        match lead(end, back, &self.lim, self.j, END, force)? {
            Lead::Rest => {
                if n == 0 && layout.pos[0] != qe {
                    layout.dir0 = Some((qe - layout.pos[0]).signum());
                    layout.pos.push(qe);
                }
            }
            Lead::Direct(side) => self.last = side,
            Lead::Away { side, dir } => {
                self.last = side;
                if n == 0 {
                    // the placeholder stop sits at qe: pos = [start, qe, qe]
                    layout.pos.extend([qe, qe]);
                    layout.dir0 = Some(dir);
                } else {
                    layout.pos.insert(n, qe);
                }
                layout.placeholders.push(layout.pos.len() - 2);
            }
            Lead::Brake(p) => {
                brake_in_range(&p, range, END.0, self.j)?;
                let post = reversed(&p);
                let at_rest = self.first == Side::rest();
                layout.end_at_brake_stop(p.end().p, last_dir, [force, at_rest], self.j)?;
                self.post = Some(post);
            }
        }
        Ok(())
    }

    /// Once the boundary states are resolved: give the stops they moved room enough. A single
    /// run that its two moving boundaries cannot share goes past its end and comes back
    /// (`insert_turns`); each placeholder stop is settled; a boundary run still too short to meet
    /// its boundary state overshoots the turn it ends at.
    fn place_boundary_stops(&mut self, placeholders: &[usize]) -> Result<()> {
        if self.n() == 1 && self.run_signed(0, &self.x).is_none() {
            self.insert_turns(false)?;
        }
        for &k in placeholders {
            self.settle(k, false)?;
        }
        let n = self.n();
        if n >= 2 {
            if self.run_signed(0, &self.x).is_none() {
                self.settle(1, false)?;
            }
            if self.run_signed(n - 1, &self.x).is_none() {
                self.settle(n - 1, false)?;
            }
        }
        Ok(())
    }

    /// Every run at the placed stops; a run that still cannot meet its sides is an internal
    /// error (`settle` places the stops so that they do), reported on the start or end field.
    fn boundary_checked_runs(&self) -> Result<Vec<Run>> {
        (0..self.n())
            .map(|r| {
                self.run_signed(r, &self.x).ok_or_else(|| {
                    let field = if r == 0 { START.0 } else { END.0 };
                    Error::infeasible(
                        Location::field(field).joint(self.j),
                        format!(
                            "internal: run {r} from {} to {} cannot meet its sides",
                            self.pos[r],
                            self.pos[r + 1]
                        ),
                    )
                })
            })
            .collect()
    }
}

impl Layout {
    /// The end brakes to rest at `pe` (time reversed: it starts there): that stop replaces the
    /// end. When the brake passes the stop before the end (`last_dir`: the last run's direction),
    /// the joint passes that value moving (the brake, played forward, sweeps from `pe` through it
    /// to the end), so the stop is no longer needed as a turn; see [`Layout::drop_passed_stop`].
    /// Without `pass_turns` that is refused unless the stop is a via turn and the brake forced
    /// (`force`); `start_at_rest`: the joint is at rest at the start's stop.
    fn end_at_brake_stop(
        &mut self,
        pe: f64,
        last_dir: Option<f64>,
        [force, start_at_rest]: [bool; 2],
        j: usize,
    ) -> Result<()> {
        let n = self.pos.len() - 1;
        if n == 0 {
            if self.pos[0] != pe {
                self.dir0 = Some((pe - self.pos[0]).signum());
                self.pos.push(pe);
            }
            return Ok(());
        }
        if (pe - self.pos[n - 1]) * last_dir.unwrap_or(0.0) > 0.0 {
            self.pos[n] = pe;
            return Ok(());
        }
        let via_turn = n >= 2 && !self.placeholders.contains(&(n - 1));
        let may_pass = self.pass_turns || (force && via_turn);
        if !may_pass {
            return Err(Error::infeasible(
                Location::field(END.0).joint(j),
                BRAKE_PAST_PREVIOUS_TURN,
            ));
        }
        self.drop_passed_stop(pe, start_at_rest);
        Ok(())
    }

    /// The end's brake passes stop n−1: a via turn or a placeholder for the start is dropped, the
    /// run before it going on to `pe` (a start moving away reaches `pe` on its way out, or
    /// overshoots it and comes back: `insert_turns`); the start itself stays, and when it is at
    /// rest the only run heads for `pe` instead (a moving start that cannot is turned around by
    /// `insert_turns`).
    fn drop_passed_stop(&mut self, pe: f64, start_at_rest: bool) {
        let n = self.pos.len() - 1;
        if n >= 2 {
            self.pos.remove(n - 1);
            self.placeholders.retain(|&k| k != n - 1);
            self.pos[n - 1] = pe;
        } else if start_at_rest && self.pos[0] == pe {
            self.pos.truncate(1);
        } else {
            if start_at_rest {
                self.dir0 = Some((pe - self.pos[0]).signum());
            }
            self.pos[1] = pe;
        }
    }
}
