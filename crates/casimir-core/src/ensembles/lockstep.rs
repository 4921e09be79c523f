//! DP5(4) in lock step over a block of starts of a typed system: what
//! [`crate::fate::follow`] does for one start, done for [`FIELD_LANES`]
//! starts at once so that the field is evaluated a block at a time
//! ([`CustomSystem::eval_block`]) instead of one point at a time through the
//! formula interpreter.
//!
//! Every lane is one start's own run: its own `t`, its own controller
//! ([`Dp54`], with its step size, PI memory, FSAL stage and dense output),
//! its own next sample time and its own settle test. A lane is a small state
//! machine that stops wherever it needs the field at a point (the first
//! stage, the initial-step probe, stages 2–7). One round gathers each live
//! lane's point, evaluates all of them in one block, and hands every lane
//! its value; the lane then runs until it needs the field again: it may
//! finish a stage, accept or reject a step, look at its samples through the
//! dense output, or settle. A lane that settles (or gives up) takes the next
//! start from the queue in its place, so lanes stay full until the queue
//! runs dry. When only a few lanes are left, they are evaluated one point
//! at a time, which costs less than a mostly empty block.
//!
//! The arithmetic is [`Dp54::step`]'s own: both call the same pieces
//! (`stage_point`, `Dp54::conclude`, the initial-step halves), and a block
//! lane rounds as the scalar field does, so every start's trajectory, and so
//! its fate and settle time, is bit for bit what [`crate::fate::follow`]
//! gives (tested in `custom_fate`).

use crate::base::expr::BlockScratch;
use crate::base::vector::{Vector, is_finite};
use crate::dissipation::system::VectorField;
use crate::ensembles::fate::SAMPLE_DT;
use crate::integrators::trajectory::Guard;
use crate::integrators::{Attempt, Dp54, Integrator, Step, Tries, stage_point};
use crate::systems::custom::{CustomSystem, FIELD_LANES, FieldLanes};

/// Below this many live lanes a round evaluates them point by point.
const SCALAR_BELOW: usize = 4;

/// Where a lane's run stands: the field it waits for.
#[derive(Clone, Copy, Debug)]
enum Phase {
    /// `k1` at the lane's `x` (a start, or a step whose FSAL stage did not
    /// match).
    First,
    /// The initial-step heuristic's probe at `x + h·k1`.
    Probe(f64),
    /// Stage `s + 1` of an attempt (`s = 6`: the new point `y`).
    Stage(usize),
}

/// What a lane does after it took a value.
enum Flow<T> {
    /// It needs the field at its `point`.
    Wants,
    /// It is done: the settle verdict and its sample time, or `None`.
    Done(Option<(T, f64)>),
}

/// One start's run (module docs).
struct Lane<S> {
    job: usize,
    dp: Dp54<3>,
    guard: Guard<'static, 3>,
    t: f64,
    x: Vector<3>,
    next: f64,
    /// The settle test's own memory (a cycle's run of samples, say).
    state: S,
    phase: Phase,
    /// Where the field is wanted next (stage 7's: the step's new point).
    point: Vector<3>,
    k: [Vector<3>; 7],
    h: f64,
    tries: Tries,
}

impl<S> Lane<S> {
    fn new(job: usize, x0: Vector<3>, rtol: f64, state: S) -> Self {
        Self {
            job,
            dp: Dp54::new(rtol, rtol * 1e-3),
            guard: Guard::unlimited(),
            t: 0.0,
            x: x0,
            next: SAMPLE_DT,
            state,
            phase: Phase::First,
            point: x0,
            k: [[0.0; 3]; 7],
            h: 0.0,
            tries: Tries::default(),
        }
    }

    /// Takes the field at `self.point`, runs to the next point it needs.
    fn take<T>(&mut self, f: Vector<3>, t_max: f64, look: &mut Look<'_, S, T>) -> Flow<T> {
        match self.phase {
            Phase::First => {
                // `follow`'s `while t < t_max` (false for a NaN t_max too).
                let runs = self.t < t_max;
                if !runs || !is_finite(&f) {
                    return Flow::Done(None);
                }
                self.k[0] = f;
                if self.dp.needs_initial_step() {
                    let (h, x1) = self.dp.initial_probe(&self.x, &self.k[0]);
                    self.phase = Phase::Probe(h);
                    self.point = x1;
                    return Flow::Wants;
                }
                self.begin(t_max)
            }
            Phase::Probe(h) => {
                let h = self.dp.initial_finish(&self.x, &self.k[0], h, &f);
                self.dp.set_initial_step(h);
                self.begin(t_max)
            }
            Phase::Stage(s) => {
                self.k[s] = f;
                if s < 6 {
                    self.phase = Phase::Stage(s + 1);
                    self.point = stage_point(s + 1, &self.x, self.h, &self.k);
                    return Flow::Wants;
                }
                let y = self.point;
                match self
                    .dp
                    .conclude(self.t, &self.x, &y, &self.k, self.h, &mut self.tries)
                {
                    Attempt::Accepted(step) => self.accepted(step, t_max, look),
                    Attempt::Retry => self.attempt(t_max),
                    Attempt::Failed(_) => Flow::Done(None),
                }
            }
        }
    }

    /// A new step from `(t, x)` with `k1` in hand.
    fn begin<T>(&mut self, t_max: f64) -> Flow<T> {
        self.tries = Tries::default();
        self.attempt(t_max)
    }

    /// One attempt at the controller's step size.
    fn attempt<T>(&mut self, t_max: f64) -> Flow<T> {
        match self.dp.attempt(self.t) {
            Ok(h) => {
                self.h = h.min(t_max - self.t);
                self.phase = Phase::Stage(1);
                self.point = stage_point(1, &self.x, self.h, &self.k);
                Flow::Wants
            }
            Err(_) => Flow::Done(None),
        }
    }

    /// `follow`'s loop body after an accepted step: the guard, the samples
    /// through the dense output, then the next step's first stage.
    fn accepted<T>(&mut self, step: Step<3>, t_max: f64, look: &mut Look<'_, S, T>) -> Flow<T> {
        let t = self.t;
        let t_new = if step.h >= t_max - t {
            t_max
        } else {
            t + step.h
        };
        if self.guard.check(t, step.h, t_new, &step.x, t_max).is_err() {
            return Flow::Done(None);
        }
        while self.next <= t_new {
            let at = self.dp.dense((self.next - t) / step.h).unwrap_or(step.x);
            if let Some(v) = look(&mut self.state, &at) {
                return Flow::Done(Some((v, self.next)));
            }
            self.next += SAMPLE_DT;
        }
        (self.t, self.x) = (t_new, step.x);
        if self.t >= t_max {
            return Flow::Done(None);
        }
        match self.dp.cached_first_stage(&self.x) {
            Some(k1) if is_finite(&k1) => {
                self.k[0] = k1;
                self.begin(t_max)
            }
            Some(_) => Flow::Done(None),
            None => {
                self.phase = Phase::First;
                self.point = self.x;
                Flow::Wants
            }
        }
    }
}

/// The settle test: a start's memory and a sample, to a verdict or `None`.
pub type Look<'a, S, T> = dyn FnMut(&mut S, &Vector<3>) -> Option<T> + 'a;

/// Up to [`FIELD_LANES`] runs in lock step (module docs), each with a job
/// number and its settle test's state `S`. Fill it with [`Flock::add`] while
/// [`Flock::has_room`], run [`Flock::round`]s; finished runs come out of a
/// round with their job numbers, and their lanes are free again. It can be
/// kept between calls (the viewer runs it a few milliseconds a frame).
pub struct Flock<S> {
    lanes: Vec<Option<Lane<S>>>,
    rtol: f64,
    t_max: f64,
    scratch: BlockScratch,
    xb: [FieldLanes; 3],
    fb: [FieldLanes; 3],
}

impl<S> Flock<S> {
    /// An empty flock whose runs go to `t_max` at `rtol`.
    #[must_use]
    pub fn new(rtol: f64, t_max: f64) -> Self {
        Self {
            lanes: (0..FIELD_LANES).map(|_| None).collect(),
            rtol,
            t_max,
            scratch: BlockScratch::default(),
            xb: [[0.0; FIELD_LANES]; 3],
            fb: [[0.0; FIELD_LANES]; 3],
        }
    }

    /// Whether a lane is free.
    #[must_use]
    pub fn has_room(&self) -> bool {
        self.lanes.iter().any(Option::is_none)
    }

    /// Whether no run is under way.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.lanes.iter().all(Option::is_none)
    }

    /// Starts job `job` from `x0` in a free lane (none free: it is handed
    /// back).
    ///
    /// # Errors
    /// The job's state when every lane is taken.
    pub fn add(&mut self, job: usize, x0: Vector<3>, state: S) -> Result<(), S> {
        match self.lanes.iter_mut().find(|l| l.is_none()) {
            Some(slot) => {
                *slot = Some(Lane::new(job, x0, self.rtol, state));
                Ok(())
            }
            None => Err(state),
        }
    }

    /// One field evaluation for every run: each run goes on to the next
    /// point it needs, and those that finish are handed to `done` with the
    /// settle verdict and its sample time (`None`: no verdict by `t_max`, or
    /// the run failed).
    pub fn round<T>(
        &mut self,
        system: &CustomSystem,
        look: &mut Look<'_, S, T>,
        done: &mut dyn FnMut(usize, Option<(T, f64)>),
    ) {
        let live = self.lanes.iter().flatten().count();
        let blocked = live >= SCALAR_BELOW;
        if blocked {
            pack(&self.lanes, &mut self.xb);
            system.eval_block(&self.xb, &mut self.scratch, &mut self.fb);
        }
        for (l, slot) in self.lanes.iter_mut().enumerate() {
            let Some(lane) = slot else { continue };
            let f = if blocked {
                [self.fb[0][l], self.fb[1][l], self.fb[2][l]]
            } else {
                system.eval(&lane.point)
            };
            if let Flow::Done(verdict) = lane.take(f, self.t_max, look) {
                done(lane.job, verdict);
                *slot = None;
            }
        }
    }
}

/// [`crate::fate::follow`] of every start under `system` (DP5(4) at `rtol`,
/// `atol = rtol/1000`, a look every [`SAMPLE_DT`]), in lock step over blocks
/// (module docs): for each start, `look`'s verdict and its sample time, or
/// `None`. Start `i`'s settle test begins from `state(i)`.
pub fn follow_all<S, T>(
    system: &CustomSystem,
    starts: &[Vector<3>],
    t_max: f64,
    rtol: f64,
    state: impl Fn(usize) -> S,
    look: &mut Look<'_, S, T>,
) -> Vec<Option<(T, f64)>> {
    let mut verdicts: Vec<Option<(T, f64)>> = starts.iter().map(|_| None).collect();
    let mut flock = Flock::new(rtol, t_max);
    let mut queue = 0..starts.len();
    loop {
        while flock.has_room() {
            let Some(job) = queue.next() else { break };
            if flock.add(job, starts[job], state(job)).is_err() {
                queue = job..starts.len();
                break;
            }
        }
        if flock.is_empty() {
            return verdicts;
        }
        flock.round(system, look, &mut |job, v| verdicts[job] = v);
    }
}

/// The live lanes' points into a block (an empty lane repeats a live one).
fn pack<S>(lanes: &[Option<Lane<S>>], xb: &mut [FieldLanes; 3]) {
    let fill = lanes.iter().flatten().next().map_or([0.0; 3], |l| l.point);
    for (l, slot) in lanes.iter().enumerate() {
        let p = slot.as_ref().map_or(fill, |lane| lane.point);
        for i in 0..3 {
            xb[i][l] = p[i];
        }
    }
}
