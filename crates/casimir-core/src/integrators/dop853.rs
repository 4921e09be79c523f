//! Hairer's DOP853: the explicit Runge–Kutta pair of Dormand & Prince of
//! order 8 with a 5th- and 3rd-order error estimate and a 7th-order dense
//! output (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.10; `dop853.f`).
//!
//! A step takes 12 stages, the last of which is the first of the next step
//! (first-same-as-last), so an accepted step costs 12 evaluations. The error is
//! Hairer's combination `err = |h|·err₅/√(n·(err₅ + 0.01·err₃))`, normalised by
//! `atol + rtol·max(|y|, |y_new|)`, and the controller is DOP853's:
//! `fac = err^(1/8)/0.9`, clamped to `[1/6, 3]`, no PI term, and no growth
//! right after a rejection. The initial step uses `hinit` of order 8. The dense
//! output needs three more stages; they are computed only when a sample falls
//! inside the step ([`Integrator::dense_with`]), so a run sampled only at its end
//! costs exactly what the method costs.

use super::{Integrator, Step, Work};
use crate::base::error::StepError;
use crate::base::vector::{Vector, is_finite};
use crate::dissipation::system::VectorField;

mod tableau {
    // Hairer's DOP853 tableau (as in dop853.f and the ode_solvers crate,
    // Apache-2.0): a[i][j] = a_{i+2, j+1}, b, bhh, the dense-output d and e
    // (no c: the fields are autonomous).
    pub(super) const A: [&[f64]; 15] = [
        &[0.05260015195876773],
        &[0.0197250569845379, 0.0591751709536137],
        &[0.02958758547680685, 0.0, 0.08876275643042054],
        &[
            0.2413651341592667,
            0.0,
            -0.8845494793282861,
            0.924834003261792,
        ],
        &[
            0.037037037037037035,
            0.0,
            0.0,
            0.17082860872947386,
            0.12546768756682242,
        ],
        &[
            0.037109375,
            0.0,
            0.0,
            0.17025221101954405,
            0.06021653898045596,
            -0.017578125,
        ],
        &[
            0.03709200011850479,
            0.0,
            0.0,
            0.17038392571223998,
            0.10726203044637328,
            -0.015319437748624402,
            0.008273789163814023,
        ],
        &[
            0.6241109587160757,
            0.0,
            0.0,
            -3.3608926294469414,
            -0.868219346841726,
            27.59209969944671,
            20.154067550477894,
            -43.48988418106996,
        ],
        &[
            0.47766253643826434,
            0.0,
            0.0,
            -2.4881146199716677,
            -0.590290826836843,
            21.230051448181193,
            15.279233632882423,
            -33.28821096898486,
            -0.020331201708508627,
        ],
        &[
            -0.9371424300859873,
            0.0,
            0.0,
            5.186372428844064,
            1.0914373489967295,
            -8.149787010746927,
            -18.52006565999696,
            22.739487099350505,
            2.4936055526796523,
            -3.0467644718982196,
        ],
        &[
            2.273310147516538,
            0.0,
            0.0,
            -10.53449546673725,
            -2.0008720582248625,
            -17.9589318631188,
            27.94888452941996,
            -2.8589982771350235,
            -8.87285693353063,
            12.360567175794303,
            0.6433927460157636,
        ],
        &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        &[
            0.056167502283047954,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.25350021021662483,
            -0.2462390374708025,
            -0.12419142326381637,
            0.15329179827876568,
            0.00820105229563469,
            0.007567897660545699,
            -0.008298,
        ],
        &[
            0.03183464816350214,
            0.0,
            0.0,
            0.0,
            0.0,
            0.028300909672366776,
            0.053541988307438566,
            -0.05492374857139099,
            0.0,
            0.0,
            -0.00010834732869724932,
            0.0003825710908356584,
            -0.00034046500868740456,
            0.1413124436746325,
        ],
        &[
            -0.42889630158379194,
            0.0,
            0.0,
            0.0,
            0.0,
            -4.697621415361164,
            7.683421196062599,
            4.06898981839711,
            0.3567271874552811,
            0.0,
            0.0,
            0.0,
            -0.0013990241651590145,
            2.9475147891527724,
            -9.15095847217987,
        ],
    ];
    pub(super) const B: [f64; 12] = [
        0.054293734116568765,
        0.0,
        0.0,
        0.0,
        0.0,
        4.450312892752409,
        1.8915178993145003,
        -5.801203960010585,
        0.3111643669578199,
        -0.1521609496625161,
        0.20136540080403034,
        0.04471061572777259,
    ];
    pub(super) const BHH: [f64; 3] = [0.2440944881889764, 0.7338466882816118, 0.022058823529411766];
    pub(super) const E: [f64; 16] = [
        0.01312004499419488,
        0.0,
        0.0,
        0.0,
        0.0,
        -1.2251564463762044,
        -0.4957589496572502,
        1.6643771824549864,
        -0.35032884874997366,
        0.3341791187130175,
        0.08192320648511571,
        -0.022355307863886294,
        0.0,
        0.0,
        0.0,
        0.0,
    ];
    pub(super) const D: [[f64; 16]; 4] = [
        [
            -8.428938276109013,
            0.0,
            0.0,
            0.0,
            0.0,
            0.5667149535193777,
            -3.0689499459498917,
            2.38466765651207,
            2.117034582445028,
            -0.871391583777973,
            2.2404374302607883,
            0.6315787787694688,
            -0.08899033645133331,
            18.148505520854727,
            -9.194632392478356,
            -4.436036387594894,
        ],
        [
            10.427508642579134,
            0.0,
            0.0,
            0.0,
            0.0,
            242.28349177525817,
            165.20045171727028,
            -374.5467547226902,
            -22.113666853125306,
            7.733432668472264,
            -30.674084731089398,
            -9.332130526430229,
            15.697238121770845,
            -31.139403219565178,
            -9.35292435884448,
            35.81684148639408,
        ],
        [
            19.985053242002433,
            0.0,
            0.0,
            0.0,
            0.0,
            -387.0373087493518,
            -189.17813819516758,
            527.8081592054236,
            -11.57390253995963,
            6.8812326946963,
            -1.0006050966910838,
            0.7777137798053443,
            -2.778205752353508,
            -60.19669523126412,
            84.32040550667716,
            11.99229113618279,
        ],
        [
            -25.69393346270375,
            0.0,
            0.0,
            0.0,
            0.0,
            -154.18974869023643,
            -231.5293791760455,
            357.6391179106141,
            93.40532418362432,
            -37.45832313645163,
            104.0996495089623,
            29.8402934266605,
            -43.53345659001114,
            96.32455395918828,
            -39.17726167561544,
            -149.72683625798564,
        ],
    ];
}

use tableau::{A, B, BHH, D, E};

const SAFETY: f64 = 0.9;
/// `1/fac_min` with DOP853's `fac_min = 0.333`.
const FAC_GROW: f64 = 1.0 / 0.333;
/// `1/fac_max` with `fac_max = 6`.
const FAC_SHRINK: f64 = 1.0 / 6.0;
const MAX_REJECTS: u32 = 100;

/// What a step keeps for its dense output.
#[derive(Clone, Debug)]
struct LastStep<const N: usize> {
    h: f64,
    x: Vector<N>,
    /// The 12 stages, plus `f(y_new)` in slot 12.
    k: [Vector<N>; 13],
    y: Vector<N>,
    /// The eight interpolation vectors, once computed.
    cont: Option<[Vector<N>; 8]>,
}

/// DOP853 with step-size control and a lazily built 7th-order dense output.
#[derive(Clone, Debug)]
pub struct Dop853<const N: usize> {
    rtol: f64,
    atol: f64,
    h: f64,
    reject: bool,
    fsal: Option<(Vector<N>, Vector<N>)>,
    last: Option<Box<LastStep<N>>>,
    work: Work,
}

/// What [`Dop853::judge`] makes of an attempt.
#[derive(Clone, Debug)]
pub(crate) enum Judged {
    /// Accepted; the next step's size.
    Accepted(f64),
    /// Rejected; try again at the size the controller set.
    Retry,
    /// Given up.
    Failed(StepError),
}

/// The point where stage `k[s]` (`s` in 1..12) of a step of size `h` from
/// `x` is evaluated, given the stages before it.
pub(crate) fn stage_point853<const N: usize>(
    s: usize,
    x: &Vector<N>,
    h: f64,
    k: &[Vector<N>; 13],
) -> Vector<N> {
    let row = A[s - 1];
    let mut y = *x;
    for (j, a) in row.iter().enumerate() {
        if *a != 0.0 {
            for i in 0..N {
                y[i] += h * a * k[j][i];
            }
        }
    }
    y
}

fn combine<const N: usize>(x: &Vector<N>, h: f64, terms: &[(f64, &Vector<N>)]) -> Vector<N> {
    std::array::from_fn(|i| x[i] + h * terms.iter().map(|(a, k)| a * k[i]).sum::<f64>())
}

impl<const N: usize> Dop853<N> {
    /// DOP853 with relative and absolute tolerances.
    #[must_use]
    pub fn new(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol,
            h: 0.0,
            reject: false,
            fsal: None,
            last: None,
            work: Work::default(),
        }
    }

    fn scale(&self, x: f64, y: f64) -> f64 {
        self.atol + self.rtol * x.abs().max(y.abs())
    }

    /// Whether the next step must first estimate its size (the initial-step
    /// heuristic: [`Self::initial_probe`], one evaluation, then
    /// [`Self::initial_finish`]).
    pub(crate) fn needs_initial_step(&self) -> bool {
        self.h <= 0.0
    }

    /// Hairer's `hinit` for order 8, its first half: the trial size `h0`
    /// and the point `x + h0·k1` whose field the second half needs.
    pub(crate) fn initial_probe(
        &self,
        x: &Vector<N>,
        k1: &Vector<N>,
        h_max: f64,
    ) -> (f64, Vector<N>) {
        let (mut d0, mut d1) = (0.0, 0.0);
        for i in 0..N {
            let sc = self.atol + self.rtol * x[i].abs();
            d0 += (x[i] / sc).powi(2);
            d1 += (k1[i] / sc).powi(2);
        }
        let mut h0 = if d0 < 1e-10 || d1 < 1e-10 {
            1e-6
        } else {
            0.01 * (d0 / d1).sqrt()
        };
        h0 = h0.min(h_max);
        let y1: Vector<N> = std::array::from_fn(|i| x[i] + h0 * k1[i]);
        (h0, y1)
    }

    /// `hinit`'s second half, with `k2 = f(x + h0·k1)`: the first step's
    /// size, which it also sets.
    pub(crate) fn initial_finish(
        &mut self,
        x: &Vector<N>,
        k1: &Vector<N>,
        (h0, k2): (f64, &Vector<N>),
        h_max: f64,
    ) -> f64 {
        self.work.rhs_evals += 1;
        let mut d1 = 0.0;
        let mut d2 = 0.0;
        for i in 0..N {
            let sc = self.atol + self.rtol * x[i].abs();
            d1 += (k1[i] / sc).powi(2);
            d2 += ((k2[i] - k1[i]) / sc).powi(2);
        }
        let d2 = d2.sqrt() / h0;
        let h1 = if d1.sqrt().max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.sqrt().max(d2)).powf(1.0 / 8.0)
        };
        let h = (100.0 * h0).min(h1).min(h_max);
        self.h = if h.is_finite() && h > 0.0 { h } else { 1e-6 };
        self.h
    }

    /// The twelve stages of a step of size `h` from `x` with `k[0] = f(x)`;
    /// returns the 8th-order solution and the error estimate.
    fn stages<F: VectorField<N>>(
        &mut self,
        f: &F,
        x: &Vector<N>,
        h: f64,
        k: &mut [Vector<N>; 13],
    ) -> (Vector<N>, f64) {
        for s in 1..12 {
            k[s] = f.eval(&stage_point853(s, x, h, k));
        }
        self.finish_stages(x, h, k)
    }

    /// The step's solution and error estimate once its twelve stages are in
    /// `k[0..12]`.
    pub(crate) fn finish_stages(
        &mut self,
        x: &Vector<N>,
        h: f64,
        k: &[Vector<N>; 13],
    ) -> (Vector<N>, f64) {
        self.work.rhs_evals += 11;
        let increment: Vector<N> =
            std::array::from_fn(|i| (0..12).map(|j| B[j] * k[j][i]).sum::<f64>());
        let y: Vector<N> = std::array::from_fn(|i| x[i] + h * increment[i]);
        let (mut err5, mut err3) = (0.0, 0.0);
        for i in 0..N {
            let sc = self.scale(x[i], y[i]);
            let e5: f64 = (0..12).map(|j| E[j] * k[j][i]).sum();
            let e3 = increment[i] - BHH[0] * k[0][i] - BHH[1] * k[8][i] - BHH[2] * k[11][i];
            err5 += (e5 / sc).powi(2);
            err3 += (e3 / sc).powi(2);
        }
        let deno = if err5 + 0.01 * err3 > 0.0 {
            err5 + 0.01 * err3
        } else {
            1.0
        };
        (y, h.abs() * err5 * (1.0 / (deno * N as f64)).sqrt())
    }

    /// The size of the next attempt from `t` (at most `h_max`).
    ///
    /// # Errors
    /// [`StepError::StepUnderflow`] when the controller's step no longer
    /// moves `t`.
    pub(crate) fn attempt_size(&self, t: f64, h_max: f64) -> Result<f64, StepError> {
        // Only the controller's own step can underflow (see Dp54).
        if 0.1 * self.h <= f64::EPSILON * t.abs() || self.h <= f64::MIN_POSITIVE {
            return Err(StepError::StepUnderflow { t, h: self.h });
        }
        Ok(self.h.min(h_max))
    }

    /// The controller's verdict on an attempt of size `h` that gave `y` with
    /// error `err`, the `rejects`-th so far for this step: accepted (with the
    /// next size, for [`Self::accept`] once `f(y)` is known), retried at the
    /// size it set, or failed.
    pub(crate) fn judge(
        &mut self,
        t: f64,
        h: f64,
        (y, err): (&Vector<N>, f64),
        rejects: &mut u32,
    ) -> Judged {
        if !err.is_finite() || !is_finite(y) {
            *rejects += 1;
            self.work.rejected += 1;
            self.h = h / 3.0;
            self.reject = true;
            if *rejects > MAX_REJECTS {
                return Judged::Failed(StepError::NonFinite { t });
            }
            return Judged::Retry;
        }
        let fac11 = err.powf(1.0 / 8.0);
        let fac = (fac11 / SAFETY).clamp(FAC_SHRINK, FAC_GROW);
        if err <= 1.0 {
            return Judged::Accepted(h / fac);
        }
        *rejects += 1;
        self.work.rejected += 1;
        if *rejects > MAX_REJECTS {
            return Judged::Failed(StepError::StepUnderflow { t, h });
        }
        self.h = h / (fac11 / SAFETY).min(FAC_GROW);
        self.reject = true;
        Judged::Retry
    }

    /// Takes an accepted attempt from `x` (stages `k`, size `h`, next size
    /// `h_new` from [`Self::judge`]) with `k_new = f(y)`.
    pub(crate) fn accept(
        &mut self,
        x: &Vector<N>,
        (y, k_new): (&Vector<N>, &Vector<N>),
        k: &mut [Vector<N>; 13],
        (h, mut h_new): (f64, f64),
    ) -> Step<N> {
        self.work.rhs_evals += 1;
        self.work.steps += 1;
        if self.reject {
            h_new = h_new.min(h);
        }
        self.reject = false;
        let clipped = h < self.h;
        if !clipped {
            self.h = h_new;
        }
        k[12] = *k_new;
        self.fsal = Some((*y, *k_new));
        self.last = Some(Box::new(LastStep {
            h,
            x: *x,
            k: *k,
            y: *y,
            cont: None,
        }));
        Step { h, x: *y }
    }

    /// The field at the end of the last step, where the next starts at `x`
    /// (first same as last).
    pub(crate) fn cached_first_stage(&self, x: &Vector<N>) -> Option<Vector<N>> {
        match &self.fsal {
            Some((xs, ks)) if xs == x => Some(*ks),
            _ => None,
        }
    }
}

impl<const N: usize> Integrator<N> for Dop853<N> {
    fn step<F: VectorField<N>>(
        &mut self,
        f: &F,
        t: f64,
        x: &Vector<N>,
        h_max: f64,
    ) -> Result<Step<N>, StepError> {
        let k1 = super::first_stage(&self.fsal, f, t, x, &mut self.work)?;
        if self.needs_initial_step() {
            let (h0, y1) = self.initial_probe(x, &k1, h_max);
            let k2 = f.eval(&y1);
            self.initial_finish(x, &k1, (h0, &k2), h_max);
        }
        let mut k = [[0.0; N]; 13];
        k[0] = k1;
        let mut rejects = 0;
        loop {
            let h = self.attempt_size(t, h_max)?;
            let (y, err) = self.stages(f, x, h, &mut k);
            match self.judge(t, h, (&y, err), &mut rejects) {
                Judged::Accepted(h_new) => {
                    let k_new = f.eval(&y);
                    return Ok(self.accept(x, (&y, &k_new), &mut k, (h, h_new)));
                }
                Judged::Retry => {}
                Judged::Failed(e) => return Err(e),
            }
        }
    }

    fn dense_with<F: VectorField<N>>(&mut self, f: &F, theta: f64) -> Option<Vector<N>> {
        if !self.dense_ready()? {
            let mut extra = [[0.0; N]; 3];
            for i in 0..3 {
                extra[i] = f.eval(&self.dense_stage_point(i, &extra)?);
            }
            self.dense_build(&extra);
        }
        self.dense_value(theta)
    }

    fn has_dense_output(&self) -> bool {
        true
    }

    fn work(&self) -> Work {
        self.work
    }
}

impl<const N: usize> Dop853<N> {
    /// Whether the last step's interpolant is built (`None`: no step yet).
    pub(crate) fn dense_ready(&self) -> Option<bool> {
        self.last.as_ref().map(|l| l.cont.is_some())
    }

    /// The point of the dense output's extra stage `i` (0, 1, 2: stages
    /// 14–16 of dop853.f), given the extra stages before it in `extra`.
    pub(crate) fn dense_stage_point(&self, i: usize, extra: &[Vector<N>; 3]) -> Option<Vector<N>> {
        let last = self.last.as_ref()?;
        let (h, x, k) = (last.h, &last.x, &last.k);
        // Stage slots as in dop853.f after the step: k4 = f(y_new) (our
        // k[12]), k10 and k11..k12 reused for the three extra stages.
        Some(match i {
            0 => combine(
                x,
                h,
                &[
                    (A[12][0], &k[0]),
                    (A[12][6], &k[6]),
                    (A[12][7], &k[7]),
                    (A[12][8], &k[8]),
                    (A[12][9], &k[9]),
                    (A[12][10], &k[10]),
                    (A[12][11], &k[11]),
                    (A[12][12], &k[12]),
                ],
            ),
            1 => combine(
                x,
                h,
                &[
                    (A[13][0], &k[0]),
                    (A[13][5], &k[5]),
                    (A[13][6], &k[6]),
                    (A[13][7], &k[7]),
                    (A[13][10], &k[10]),
                    (A[13][11], &k[11]),
                    (A[13][12], &k[12]),
                    (A[13][13], &extra[0]),
                ],
            ),
            _ => combine(
                x,
                h,
                &[
                    (A[14][0], &k[0]),
                    (A[14][5], &k[5]),
                    (A[14][6], &k[6]),
                    (A[14][7], &k[7]),
                    (A[14][8], &k[8]),
                    (A[14][12], &k[12]),
                    (A[14][13], &extra[0]),
                    (A[14][14], &extra[1]),
                ],
            ),
        })
    }

    /// Builds the last step's interpolant from its three extra stages.
    pub(crate) fn dense_build(&mut self, extra: &[Vector<N>; 3]) {
        let Some(last) = self.last.as_mut() else {
            return;
        };
        self.work.rhs_evals += 3;
        let (h, x, y, k) = (last.h, last.x, last.y, &last.k);
        let y_diff: Vector<N> = std::array::from_fn(|i| y[i] - x[i]);
        let bspl: Vector<N> = std::array::from_fn(|i| h * k[0][i] - y_diff[i]);
        let mut cont = [[0.0; N]; 8];
        cont[0] = x;
        cont[1] = y_diff;
        cont[2] = bspl;
        cont[3] = std::array::from_fn(|i| y_diff[i] - h * k[12][i] - bspl[i]);
        for (row, d) in D.iter().enumerate() {
            cont[4 + row] = std::array::from_fn(|i| {
                let mut sum: f64 = (0..12).map(|j| d[j] * k[j][i]).sum();
                sum += d[12] * k[12][i];
                for (e, ke) in extra.iter().enumerate() {
                    sum += d[13 + e] * ke[i];
                }
                h * sum
            });
        }
        last.cont = Some(cont);
    }

    /// The interpolant at `theta` of the last step (once built).
    pub(crate) fn dense_value(&self, theta: f64) -> Option<Vector<N>> {
        let last = self.last.as_ref()?;
        let cont = last.cont.as_ref()?;
        let t1 = 1.0 - theta;
        Some(std::array::from_fn(|i| {
            cont[0][i]
                + theta
                    * (cont[1][i]
                        + t1 * (cont[2][i]
                            + theta
                                * (cont[3][i]
                                    + t1 * (cont[4][i]
                                        + theta
                                            * (cont[5][i]
                                                + t1 * (cont[6][i] + theta * cont[7][i]))))))
        }))
    }
}
