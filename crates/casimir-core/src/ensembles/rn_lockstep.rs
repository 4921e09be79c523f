//! DOP853 in lock step over a block of starts of a system on ℝⁿ: what
//! [`crate::poisson_fate::poisson_fates`] asks of each start (runs of
//! [`WINDOW`] time units sampled every unit, each a fresh DOP853 run with the
//! energy watch, until the start is at rest), done for [`LANES`] starts at
//! once so that the field is evaluated a block at a time
//! ([`PoissonSystem::field_block`]) instead of one point at a time on dual
//! numbers.
//!
//! Every lane is one start's own run, as the DP5(4) lock step on ℝ³
//! (`lockstep.rs`) keeps them: its own window, `t`, controller ([`Dop853`]
//! with its step size, rejection memory, FSAL stage and dense output), guard,
//! next sample and settle test. A lane is a small state machine that stops
//! wherever it needs the field at a point: the window's first stage, the
//! initial-step probe, stages 2–12, the accepted step's new point, the dense
//! output's three extra stages, and each sample (the settle test is the
//! speed `|ẋ|` there). One round evaluates every live lane's point in one
//! block and hands each lane its value; the lane then runs on until it needs
//! the field again. A lane that finishes takes the next start from the
//! queue.
//!
//! The arithmetic is `Dop853::step`'s and [`crate::trajectory::sample_guarded`]'s
//! own, through the same pieces. The block is always evaluated whole, even
//! when few lanes are live, and its lanes are computed apart, so a start's
//! run does not depend on which starts share its block, on their number or
//! on the threads: the same start gives the same fate, settle time and end
//! to the bit wherever it is run (tested below against a start run alone and
//! against the windowed driver on the block field). The block field is the
//! scalar field to rounding (`systems/poisson/block.rs`), so these runs
//! round differently from a run of the scalar field; the fates are the same
//! (tested on every preset in `poisson_fate`).

use crate::base::expr::{LANES, Lanes};
use crate::base::vector::{Vector, is_finite};
use crate::integrators::trajectory::{ENERGY_DRIFT_BOUND, Guard};
use crate::integrators::{Dop853, Judged, stage_point853};
use crate::systems::poisson::{FieldScratch, MAX_VARS, PoissonSystem};

/// The time units of one run of a start (a fresh DOP853 run each).
pub const WINDOW: usize = 20;

/// The step budget of one window.
const MAX_STEPS: u64 = 50_000_000;

/// The settle test: at rest where `|ẋ|` is below this fraction of the
/// start's speed.
pub const AT_REST: f64 = 1e-6;

/// DOP853's tolerances for the fates, before their padding to ℝ⁹.
pub const RTOL: f64 = 1e-10;
/// The absolute tolerance, likewise.
pub const ATOL: f64 = 1e-12;

type V = Vector<MAX_VARS>;

/// Where one start's run ended: at rest (the point and its time), and the
/// last state it reached (the point at rest; else the end of its last
/// window, or the start of the window it failed in).
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Where and when it came to rest.
    pub rest: Option<(Vec<f64>, f64)>,
    /// Its last state.
    pub last: Vec<f64>,
}

/// The field a lane waits for.
#[derive(Clone, Copy, Debug)]
enum Phase {
    /// `k1` at the lane's `x` (a window's start).
    First,
    /// The initial-step probe's, with its trial size.
    Probe(f64),
    /// Stage `k[s]` of an attempt.
    Stage(usize),
    /// `f(y)` of an accepted attempt.
    New,
    /// The dense output's extra stage.
    Dense(usize),
    /// The speed at the sample `next`.
    Look,
}

/// An accepted step waiting for its samples.
#[derive(Clone, Copy, Debug)]
struct Taken {
    h: f64,
    t_new: f64,
    x_new: V,
}

/// One start's run (module docs).
struct Lane {
    job: usize,
    dop: Dop853<MAX_VARS>,
    guard: Guard<'static, MAX_VARS>,
    /// `H` at the window's start, for the energy watch.
    h0: f64,
    /// The window's start time (whole windows) and state.
    t0: f64,
    window_x: V,
    t: f64,
    x: V,
    /// The next sample, in `1..=WINDOW` of the window.
    next: usize,
    speed0: f64,
    phase: Phase,
    point: V,
    k: [V; 13],
    extra: [V; 3],
    h: f64,
    h_max: f64,
    rejects: u32,
    y: V,
    h_new: f64,
    taken: Option<Taken>,
    /// The last sample's state.
    last_row: V,
}

/// What a lane does after it took a value.
enum Flow {
    Wants,
    Done(Option<(V, f64)>),
}

/// What the lanes share: the system and the run's settings.
struct Shared<'a> {
    system: &'a PoissonSystem,
    rtol: f64,
    atol: f64,
    t_max: f64,
}

impl Shared<'_> {
    fn energy(&self, x: &V) -> f64 {
        self.system.energy(&x[..self.system.dim()])
    }
}

impl Lane {
    fn new(job: usize, x0: V, shared: &Shared<'_>) -> Self {
        let mut lane = Self {
            job,
            dop: Dop853::new(shared.rtol, shared.atol),
            guard: Guard::new(MAX_STEPS),
            h0: 0.0,
            t0: 0.0,
            window_x: x0,
            t: 0.0,
            x: x0,
            next: 1,
            speed0: f64::NAN,
            phase: Phase::First,
            point: x0,
            k: [[0.0; MAX_VARS]; 13],
            extra: [[0.0; MAX_VARS]; 3],
            h: 0.0,
            h_max: 0.0,
            rejects: 0,
            y: x0,
            h_new: 0.0,
            taken: None,
            last_row: x0,
        };
        lane.window(x0, shared);
        lane
    }

    /// A fresh DOP853 run of [`WINDOW`] units from `x` (its `t = 0` sample
    /// is the last window's final one, tested there).
    fn window(&mut self, x: V, shared: &Shared<'_>) {
        self.dop = Dop853::new(shared.rtol, shared.atol);
        self.guard = Guard::new(MAX_STEPS);
        self.h0 = shared.energy(&x);
        (self.window_x, self.t, self.x, self.next) = (x, 0.0, x, 1);
        self.phase = Phase::First;
        self.point = x;
    }

    fn take(&mut self, f: V, shared: &Shared<'_>) -> Flow {
        match self.phase {
            Phase::First => {
                if self.speed0.is_nan() {
                    // The start's own `t = 0` sample.
                    self.speed0 = norm(&f).max(1e-300);
                    if norm(&f) <= AT_REST * self.speed0 {
                        return Flow::Done(Some((self.x, 0.0)));
                    }
                }
                if !is_finite(&f) {
                    return Flow::Done(None);
                }
                self.k[0] = f;
                self.h_max = WINDOW as f64 - self.t;
                if self.dop.needs_initial_step() {
                    let (h0, y1) = self.dop.initial_probe(&self.x, &f, self.h_max);
                    self.phase = Phase::Probe(h0);
                    self.point = y1;
                    return Flow::Wants;
                }
                self.begin()
            }
            Phase::Probe(h0) => {
                let k1 = self.k[0];
                self.dop.initial_finish(&self.x, &k1, (h0, &f), self.h_max);
                self.begin()
            }
            Phase::Stage(s) => {
                self.k[s] = f;
                if s < 11 {
                    self.phase = Phase::Stage(s + 1);
                    self.point = stage_point853(s + 1, &self.x, self.h, &self.k);
                    return Flow::Wants;
                }
                let (y, err) = self.dop.finish_stages(&self.x, self.h, &self.k);
                match self.dop.judge(self.t, self.h, (&y, err), &mut self.rejects) {
                    Judged::Accepted(h_new) => {
                        (self.y, self.h_new) = (y, h_new);
                        self.phase = Phase::New;
                        self.point = y;
                        Flow::Wants
                    }
                    Judged::Retry => self.attempt(),
                    Judged::Failed(_) => self.failed(),
                }
            }
            Phase::New => {
                let (x, y) = (self.x, self.y);
                let step = self
                    .dop
                    .accept(&x, (&y, &f), &mut self.k, (self.h, self.h_new));
                // `sample_guarded`'s loop body after a step.
                let t_new = if step.h >= self.h_max {
                    self.t + self.h_max
                } else {
                    self.t + step.h
                };
                if self
                    .guard
                    .check(self.t, step.h, t_new, &step.x, WINDOW as f64)
                    .is_err()
                    || self.drifted(shared.energy(&step.x))
                {
                    return self.failed();
                }
                self.taken = Some(Taken {
                    h: step.h,
                    t_new,
                    x_new: step.x,
                });
                self.samples(shared)
            }
            Phase::Dense(i) => {
                self.extra[i] = f;
                if i < 2 {
                    return match self.dop.dense_stage_point(i + 1, &self.extra) {
                        Some(p) => {
                            self.phase = Phase::Dense(i + 1);
                            self.point = p;
                            Flow::Wants
                        }
                        None => self.failed(),
                    };
                }
                self.dop.dense_build(&self.extra);
                self.samples(shared)
            }
            Phase::Look => {
                if norm(&f) <= AT_REST * self.speed0 {
                    return Flow::Done(Some((self.point, self.t0 + self.next as f64)));
                }
                self.last_row = self.point;
                self.next += 1;
                self.samples(shared)
            }
        }
    }

    /// The energy watch of a [`Guard`] (`sample_poisson`'s): `H` not finite
    /// or drifted past [`ENERGY_DRIFT_BOUND`] since the window's start. (The
    /// guard here has no watch, so that a lane borrows nothing; the outcome
    /// of a refused step is the same whichever check refuses it.)
    fn drifted(&self, e: f64) -> bool {
        drifted(self.h0, e)
    }

    /// A new step from `(t, x)` with `k1` in hand.
    fn begin(&mut self) -> Flow {
        self.rejects = 0;
        self.attempt()
    }

    fn attempt(&mut self) -> Flow {
        match self.dop.attempt_size(self.t, self.h_max) {
            Ok(h) => {
                self.h = h;
                self.phase = Phase::Stage(1);
                self.point = stage_point853(1, &self.x, h, &self.k);
                Flow::Wants
            }
            Err(_) => self.failed(),
        }
    }

    /// A window that failed: no rest, and the run's last state is where
    /// the window began.
    fn failed(&mut self) -> Flow {
        self.last_row = self.window_x;
        Flow::Done(None)
    }

    /// The samples that fall in the step just taken, then the next step (or
    /// window).
    fn samples(&mut self, shared: &Shared<'_>) -> Flow {
        let Some(taken) = self.taken else {
            return self.failed();
        };
        while self.next <= WINDOW && self.next as f64 <= taken.t_new {
            let ts = self.next as f64;
            let value = if ts < taken.t_new {
                match self.dop.dense_ready() {
                    Some(true) => self
                        .dop
                        .dense_value((ts - self.t) / taken.h)
                        .unwrap_or(taken.x_new),
                    Some(false) => {
                        return match self.dop.dense_stage_point(0, &self.extra) {
                            Some(p) => {
                                self.phase = Phase::Dense(0);
                                self.point = p;
                                Flow::Wants
                            }
                            None => self.failed(),
                        };
                    }
                    None => taken.x_new,
                }
            } else {
                taken.x_new
            };
            if self.t0 + ts <= shared.t_max {
                self.phase = Phase::Look;
                self.point = value;
                return Flow::Wants;
            }
            self.last_row = value;
            self.next += 1;
        }
        self.taken = None;
        (self.t, self.x) = (taken.t_new, taken.x_new);
        if self.next > WINDOW {
            self.t0 += WINDOW as f64;
            if self.t0 >= shared.t_max {
                return Flow::Done(None);
            }
            let x = self.last_row;
            self.window(x, shared);
            return Flow::Wants;
        }
        match self.dop.cached_first_stage(&self.x) {
            Some(k1) if is_finite(&k1) => {
                self.k[0] = k1;
                self.h_max = WINDOW as f64 - self.t;
                self.begin()
            }
            Some(_) => self.failed(),
            None => {
                self.phase = Phase::First;
                self.point = self.x;
                Flow::Wants
            }
        }
    }
}

/// Whether `H = e` is past the energy watch of a run that began at `H = h0`
/// (a [`Guard`]'s `EnergyWatch` at [`ENERGY_DRIFT_BOUND`]: not finite, or
/// drifted too far).
fn drifted(h0: f64, e: f64) -> bool {
    let drift = if h0 == 0.0 {
        e.abs()
    } else {
        ((e - h0) / h0).abs()
    };
    !e.is_finite() || drift > ENERGY_DRIFT_BOUND
}

fn norm(v: &V) -> f64 {
    v.iter().map(|c| c * c).sum::<f64>().sqrt()
}

/// What became of a start handed to [`Flock::add`].
#[derive(Clone, Debug, PartialEq)]
pub enum Added {
    /// It runs in a lane.
    Running,
    /// It has no run; its outcome.
    Finished(Outcome),
    /// Every lane is taken; it was not added.
    Full,
}

/// Up to [`LANES`] runs in lock step (module docs), each with a job number.
/// Fill it with [`Flock::add`] while [`Flock::has_room`], run
/// [`Flock::round`]s; finished runs come out of a round with their job
/// numbers, and their lanes are free again. It can be kept between calls
/// (the viewer runs it a few milliseconds a frame).
pub struct Flock {
    lanes: Vec<Option<Lane>>,
    n: usize,
    rtol: f64,
    atol: f64,
    t_max: f64,
    scratch: FieldScratch,
    xb: Vec<Lanes>,
    fb: Vec<Lanes>,
}

impl Flock {
    /// An empty flock for runs of a system of `n` variables to `t_max`.
    #[must_use]
    pub fn new(n: usize, t_max: f64) -> Self {
        // `poisson_run::padded`'s scaling for a run of `n` variables in ℝ⁹.
        let c = (n as f64 / MAX_VARS as f64).sqrt();
        let (rtol, atol) = (RTOL * c, ATOL * c);
        Self {
            lanes: (0..LANES).map(|_| None).collect(),
            n,
            rtol,
            atol,
            t_max,
            scratch: FieldScratch::default(),
            xb: vec![[0.0; LANES]; n],
            fb: vec![[0.0; LANES]; n],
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

    fn shared<'a>(&self, system: &'a PoissonSystem) -> Shared<'a> {
        Shared {
            system,
            rtol: self.rtol,
            atol: self.atol,
            t_max: self.t_max,
        }
    }

    /// Starts job `job` from `x0` in a free lane. A start that has no run
    /// (another length than `n`, or no time to run: `poisson_fates`'s
    /// `while t0 < t_max` is false, for a NaN `t_max` too) is finished at
    /// once, with no rest and the start as its last state.
    pub fn add(&mut self, system: &PoissonSystem, job: usize, x0: &[f64]) -> Added {
        let runs = self.t_max > 0.0;
        if x0.len() != self.n || system.dim() != self.n || !runs {
            return Added::Finished(Outcome {
                rest: None,
                last: x0.to_vec(),
            });
        }
        let shared = self.shared(system);
        let x: V = std::array::from_fn(|i| x0.get(i).copied().unwrap_or(0.0));
        match self.lanes.iter_mut().find(|l| l.is_none()) {
            Some(slot) => {
                *slot = Some(Lane::new(job, x, &shared));
                Added::Running
            }
            None => Added::Full,
        }
    }

    /// One block of the field for every run: each goes on to the next point
    /// it needs, and those that finish are handed to `done`.
    pub fn round(&mut self, system: &PoissonSystem, done: &mut dyn FnMut(usize, Outcome)) {
        if self.is_empty() || system.dim() != self.n {
            return;
        }
        let n = self.n;
        pack(&self.lanes, n, &mut self.xb);
        system.field_block(&self.xb, &mut self.scratch, &mut self.fb);
        let shared = self.shared(system);
        for (l, slot) in self.lanes.iter_mut().enumerate() {
            let Some(lane) = slot else { continue };
            let f: V = std::array::from_fn(|i| if i < n { self.fb[i][l] } else { 0.0 });
            if let Flow::Done(rest) = lane.take(f, &shared) {
                let last = rest.map_or(lane.last_row, |(x, _)| x);
                done(
                    lane.job,
                    Outcome {
                        rest: rest.map(|(x, t)| (x[..n].to_vec(), t)),
                        last: last[..n].to_vec(),
                    },
                );
                *slot = None;
            }
        }
    }
}

/// Every start's run (module docs), in lock step over blocks of [`LANES`],
/// to `t_max`: where each came to rest, and its last state.
#[must_use]
pub fn follow_all(system: &PoissonSystem, starts: &[Vec<f64>], t_max: f64) -> Vec<Outcome> {
    let mut out: Vec<Option<Outcome>> = vec![None; starts.len()];
    let mut flock = Flock::new(system.dim(), t_max);
    let mut queue = 0..starts.len();
    loop {
        while flock.has_room() {
            let Some(job) = queue.next() else { break };
            match flock.add(system, job, &starts[job]) {
                Added::Running => {}
                Added::Finished(o) => out[job] = Some(o),
                Added::Full => break,
            }
        }
        if flock.is_empty() {
            return out
                .into_iter()
                .zip(starts)
                .map(|(o, s)| {
                    o.unwrap_or_else(|| Outcome {
                        rest: None,
                        last: s.clone(),
                    })
                })
                .collect();
        }
        flock.round(system, &mut |job, o| out[job] = Some(o));
    }
}

/// The live lanes' points into a block (an empty lane repeats a live one).
fn pack(lanes: &[Option<Lane>], n: usize, xb: &mut [Lanes]) {
    let fill = lanes
        .iter()
        .flatten()
        .next()
        .map_or([0.0; MAX_VARS], |l| l.point);
    for (l, slot) in lanes.iter().enumerate() {
        let p = slot.as_ref().map_or(fill, |lane| lane.point);
        for i in 0..n {
            xb[i][l] = p[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use std::cell::RefCell;

    use super::*;
    use crate::dissipation::system::VectorField;
    use crate::ensembles::poisson_fate::poisson_starts;
    use crate::integrators::trajectory::{EnergyWatch, sample_guarded};
    use crate::systems::poisson::presets::{POISSON_PRESETS, PoissonPreset};

    /// The block field at one point (every lane the same), as a field on ℝ⁹.
    struct BlockField<'a> {
        system: &'a PoissonSystem,
        scratch: RefCell<FieldScratch>,
    }

    impl VectorField<MAX_VARS> for BlockField<'_> {
        fn eval(&self, x: &V) -> V {
            let n = self.system.dim();
            let xb: Vec<Lanes> = (0..n).map(|i| [x[i]; LANES]).collect();
            let mut fb = vec![[0.0; LANES]; n];
            self.system
                .field_block(&xb, &mut self.scratch.borrow_mut(), &mut fb);
            std::array::from_fn(|i| if i < n { fb[i][0] } else { 0.0 })
        }
    }

    /// `poisson_fates_one_by_one`'s loop for one start on the block field:
    /// windows of `sample_guarded` over a fresh `Dop853::step` each.
    fn windowed(system: &PoissonSystem, start: &[f64], t_max: f64) -> Outcome {
        let n = system.dim();
        let field = BlockField {
            system,
            scratch: RefCell::default(),
        };
        let c = (n as f64 / MAX_VARS as f64).sqrt();
        let pad = |x: &[f64]| -> V { std::array::from_fn(|i| x.get(i).copied().unwrap_or(0.0)) };
        let energy = |x: &V| system.energy(&x[..n]);
        let speed0 = norm(&field.eval(&pad(start))).max(1e-300);
        let times: Vec<f64> = (0..=WINDOW).map(|i| i as f64).collect();
        let (mut x, mut t0, mut rest) = (pad(start), 0.0, None);
        while rest.is_none() && t0 < t_max {
            let mut dop = Dop853::new(RTOL * c, ATOL * c);
            let mut guard = Guard::new(MAX_STEPS).with_energy(EnergyWatch {
                energy: &energy,
                h0: energy(&x),
                bound: ENERGY_DRIFT_BOUND,
            });
            let mut rows = Vec::new();
            let run = sample_guarded(&field, &mut dop, &x, &times, &mut guard, |t, v| {
                rows.push((t, *v));
            });
            rest = rows
                .iter()
                .filter(|(t, _)| t0 + t <= t_max)
                .find(|(_, v)| norm(&field.eval(v)) <= AT_REST * speed0)
                .map(|(t, v)| (v[..n].to_vec(), t0 + t));
            match (run, rows.last()) {
                (Ok(()), Some(last)) => x = last.1,
                _ => break,
            }
            t0 += WINDOW as f64;
        }
        Outcome {
            last: rest.as_ref().map_or(x[..n].to_vec(), |(x, _)| x.clone()),
            rest,
        }
    }

    #[test]
    fn the_lock_step_is_dop853_s_windowed_run_on_the_block_field_to_the_bit() {
        // t_max = 60: three windows; the tops settle in the first two, the
        // rotor and so(4) are still moving at the end.
        for p in &POISSON_PRESETS {
            let system = p.spec().compile(1.0).expect("compiles");
            let starts = poisson_starts(&system, p.x0, 6, 0.5);
            let got = follow_all(&system, &starts, 60.0);
            for (start, got) in starts.iter().zip(&got) {
                assert_eq!(*got, windowed(&system, start, 60.0), "{}", p.key);
            }
            let settled = got.iter().filter(|o| o.rest.is_some()).count();
            match p.key {
                "heavy-top" | "lagrange-top" => assert_eq!(settled, 6, "{}", p.key),
                _ => assert_eq!(settled, 0, "{}", p.key),
            }
        }
    }

    #[test]
    fn a_start_s_run_is_the_same_alone_and_in_any_company() {
        for key in ["heavy-top", "so4"] {
            let p = PoissonPreset::named(key).expect("preset");
            let system = p.spec().compile(1.0).expect("compiles");
            // More starts than a block has lanes, so lanes are refilled.
            let starts = poisson_starts(&system, p.x0, LANES + 5, 0.5);
            let together = follow_all(&system, &starts, 50.0);
            let reversed: Vec<Vec<f64>> = starts.iter().rev().cloned().collect();
            let back = follow_all(&system, &reversed, 50.0);
            for (i, start) in starts.iter().enumerate() {
                let alone = follow_all(&system, std::slice::from_ref(start), 50.0);
                assert_eq!(alone[0], together[i], "{key}: start {i} alone");
                assert_eq!(back[starts.len() - 1 - i], together[i], "{key}: reversed");
            }
        }
    }

    #[test]
    fn the_energy_watch_refuses_what_a_guard_s_refuses() {
        let b = ENERGY_DRIFT_BOUND;
        let cases = [
            (1.0, 1.0),
            (1.0, 1.0 + 0.9 * b),
            (1.0, 1.0 + 1.1 * b),
            (1.0, 1.0 - 1.1 * b),
            (-2.0, -2.0 * (1.0 + 1.1 * b)),
            (0.0, 0.5 * b),
            (0.0, 2.0 * b),
            (1.0, f64::NAN),
            (1.0, f64::INFINITY),
            (0.0, f64::NEG_INFINITY),
        ];
        for (h0, e) in cases {
            let energy = |_: &V| e;
            let mut guard = Guard::new(MAX_STEPS).with_energy(EnergyWatch {
                energy: &energy,
                h0,
                bound: b,
            });
            let refused = guard.check(0.0, 1.0, 1.0, &[0.0; MAX_VARS], 10.0).is_err();
            assert_eq!(drifted(h0, e), refused, "H0 = {h0}, H = {e}");
        }
        let refusals = cases.iter().filter(|(h0, e)| drifted(*h0, *e)).count();
        assert_eq!(refusals, 7);
    }

    #[test]
    fn a_start_at_rest_a_wrong_length_and_no_time_end_where_they_began() {
        let p = PoissonPreset::named("rotor").expect("preset");
        let system = p.spec().compile(1.0).expect("compiles");
        // The origin, where `∇H = 0`: no speed at all, so at rest at once.
        let origin = vec![0.0; system.dim()];
        assert!(system.field(&origin).iter().all(|v| *v == 0.0));
        let got = follow_all(&system, std::slice::from_ref(&origin), 100.0);
        assert_eq!(got[0].rest, Some((origin.clone(), 0.0)));
        let short = vec![p.x0[..2].to_vec()];
        let start = vec![p.x0.to_vec()];
        for (starts, t_max) in [(&short, 100.0), (&start, 0.0), (&start, f64::NAN)] {
            let got = follow_all(&system, starts, t_max);
            assert_eq!(
                got,
                vec![Outcome {
                    rest: None,
                    last: starts[0].clone()
                }],
                "{t_max}"
            );
        }
    }
}
