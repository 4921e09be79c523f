//! A live run of a system on ℝⁿ: the samples computed so far, the time
//! shown, and the critical points of `C` on the start's level.
//!
//! The integrators are generic over the dimension, which a typed system
//! fixes only at run time, so [`RnRun`] does not step one integrator per
//! frame as the rigid body's [`crate::live::run::Run`] does: it integrates
//! chunks of [`CHUNK_T`] of simulated time with the core's
//! [`sample_poisson`] (the same guarded driver as `casimir simulate`),
//! each from the last sample, one more whenever the time shown passes the
//! last sample, at most [`MAX_CHUNKS_PER_ADVANCE`] a frame. Samples are
//! [`SAMPLE_DT`] apart; when [`MAX_SAMPLES`] are held every other one is
//! dropped and the spacing doubles, so a run goes on in constant memory. A
//! failed step ends the run where it failed, with its message. A top (the
//! se(3) structure) also gets its attitude at each sample, reconstructed
//! chunk by chunk from the last one.

use std::sync::Arc;

use casimir_core::linalg::distance;
use casimir_core::poisson::PoissonSystem;
use casimir_core::poisson::equilibria::Critical;
use casimir_core::poisson_run::{PoissonSample, sample_poisson};
use casimir_core::{Method, MethodKind};

use crate::setting::params::{Field, RawSetting, SettingError};
use crate::setting::rn::RnSetting;

/// Simulated time between two samples at the start.
pub const SAMPLE_DT: f64 = 0.05;
/// Simulated time a chunk covers.
pub const CHUNK_T: f64 = 2.0;
/// The most chunks integrated in one call to [`RnRun::advance`].
pub const MAX_CHUNKS_PER_ADVANCE: usize = 4;
/// The most steps one chunk may take (a blown-up step ends the run sooner).
pub const MAX_STEPS_PER_CHUNK: u64 = 200_000;
/// The most samples held; then every other one goes.
pub const MAX_SAMPLES: usize = 8192;

/// A live run on ℝⁿ.
#[derive(Clone, Debug)]
pub struct RnRun {
    /// What was typed.
    pub setting: RnSetting,
    /// The compiled system (with the gain).
    pub system: Arc<PoissonSystem>,
    /// The integrator.
    pub method: Method,
    /// The samples computed, in time order (the first at `t = 0`).
    pub samples: Vec<PoissonSample>,
    /// The critical points of `C` on the start's level, sorted by `C`.
    pub critical: Vec<Critical>,
    /// The paper's §2 checks on this system (Lemma 2.1, 2.2 at sample
    /// states, Prop. 2.3 at the critical points at rest), as `check` prints.
    pub checks: Vec<casimir_core::checks::Check>,
    /// The time shown.
    pub time: f64,
    /// Why the run ended early, if it did.
    pub error: Option<String>,
    /// A top's attitude at each sample (body to space; se(3) only, else
    /// empty), reconstructed from `Ω = ∂H/∂Π` and `Γ`
    /// ([`casimir_core::top_attitude`]).
    pub attitudes: Vec<glam::DQuat>,
    spacing: f64,
}

impl RnRun {
    /// The run of `raw.rn` with `raw`'s gain and integrator.
    ///
    /// # Errors
    /// The part that is wrong, by its field (`None` when `raw` holds no
    /// system on ℝⁿ is a programming error and says so).
    pub fn new(raw: &RawSetting) -> Result<Self, SettingError> {
        let Some(setting) = raw.rn.clone() else {
            return Err(SettingError {
                key: Field::Vars,
                message: "no system on R^n is chosen".to_owned(),
            });
        };
        if raw.integrator == MethodKind::Exact {
            return Err(SettingError {
                key: Field::Integrator,
                message: "the closed form is the rigid body's; pick dp54, dop853, rk4 or gauss4"
                    .to_owned(),
            });
        }
        let method = raw.integrator.with(raw.dt, raw.rtol, raw.atol);
        method.validate().map_err(|e| SettingError {
            key: Field::of(&e),
            message: e.to_string(),
        })?;
        let system = setting.compile(raw.gain).map_err(|e| SettingError {
            key: Field::of_rn(e.part),
            message: e.message,
        })?;
        let first = sample_poisson(&system, &setting.x0, method, &[0.0], 1);
        let Some(first_sample) = first.rows.into_iter().next() else {
            return Err(SettingError {
                key: Field::X0,
                message: "the field is not finite at the start".to_owned(),
            });
        };
        // The list `casimir check` prints, numbered alike.
        let critical = casimir_core::poisson_run::scan_level(&system, &setting.x0).critical;
        let at_rest: Vec<Vec<f64>> = critical
            .iter()
            .filter(|c| c.at_rest())
            .map(|c| c.x.clone())
            .collect();
        let checks = casimir_core::poisson_checks::poisson_checks(&system, &at_rest);
        let mut run = Self {
            setting,
            system: Arc::new(system),
            method,
            samples: vec![first_sample],
            critical,
            checks,
            time: 0.0,
            error: None,
            attitudes: Vec::new(),
            spacing: SAMPLE_DT,
        };
        run.extend_attitudes();
        Ok(run)
    }

    /// The same run from `t = 0` (the critical points kept).
    #[must_use]
    pub fn restarted(&self) -> Self {
        Self {
            samples: self.samples[..1].to_vec(),
            attitudes: self.attitudes.iter().take(1).copied().collect(),
            time: 0.0,
            error: None,
            spacing: SAMPLE_DT,
            ..self.clone()
        }
    }

    /// Whether the system is a top (the se(3) structure: `Π` then `Γ`).
    #[must_use]
    pub fn is_top(&self) -> bool {
        self.setting.structure == "se3" && self.system.dim() == 6
    }

    /// Reconstructs the attitude of the samples that have none yet.
    fn extend_attitudes(&mut self) {
        if !self.is_top() {
            return;
        }
        let from = self.attitudes.len().saturating_sub(1);
        let start = self.attitudes.last().copied();
        let found =
            casimir_core::top_attitude::of_samples(&self.system, &self.samples[from..], start);
        self.attitudes.truncate(from);
        self.attitudes.extend(found.rotations);
    }

    /// The time of the last sample computed.
    #[must_use]
    pub fn computed_until(&self) -> f64 {
        self.samples.last().map_or(0.0, |s| s.t)
    }

    /// Shows `dt` more simulated time, integrating the chunks it needs (at
    /// most [`MAX_CHUNKS_PER_ADVANCE`]; the time shown waits for them).
    pub fn advance(&mut self, dt: f64) {
        if self.error.is_some() || !dt.is_finite() || dt <= 0.0 {
            return;
        }
        let target = self.time + dt;
        for _ in 0..MAX_CHUNKS_PER_ADVANCE {
            if self.computed_until() >= target || self.error.is_some() {
                break;
            }
            self.chunk();
        }
        self.time = target.min(self.computed_until());
    }

    fn chunk(&mut self) {
        let Some(last) = self.samples.last().cloned() else {
            return;
        };
        let count = (CHUNK_T / self.spacing).round().max(1.0) as usize;
        let times: Vec<f64> = (0..=count).map(|i| i as f64 * self.spacing).collect();
        let run = sample_poisson(
            &self.system,
            &last.x,
            self.method,
            &times,
            MAX_STEPS_PER_CHUNK,
        );
        for mut s in run.rows.into_iter().skip(1) {
            s.t += last.t;
            self.samples.push(s);
        }
        if let Some(e) = run.error {
            self.error = Some(format!(
                "{e} (the run stops at t = {:.3})",
                self.computed_until()
            ));
        }
        self.extend_attitudes();
        if self.samples.len() > MAX_SAMPLES {
            let kept: Vec<PoissonSample> = self.samples.iter().step_by(2).cloned().collect();
            self.samples = kept;
            self.attitudes = self.attitudes.iter().step_by(2).copied().collect();
            self.spacing *= 2.0;
        }
    }

    /// The samples up to the time shown.
    #[must_use]
    pub fn shown(&self) -> &[PoissonSample] {
        let end = self.samples.partition_point(|s| s.t <= self.time + 1e-12);
        &self.samples[..end.max(1)]
    }

    /// The top's attitudes up to the time shown (empty for another system).
    #[must_use]
    pub fn shown_attitudes(&self) -> &[glam::DQuat] {
        let n = self.shown().len().min(self.attitudes.len());
        &self.attitudes[..n]
    }

    /// The state shown.
    #[must_use]
    pub fn current(&self) -> &PoissonSample {
        let shown = self.shown();
        &shown[shown.len() - 1]
    }

    /// The asymptotically stable critical point nearest to the state shown,
    /// with its index in [`RnRun::critical`].
    #[must_use]
    pub fn nearest_stable(&self) -> Option<(usize, &Critical)> {
        let x = &self.current().x;
        self.critical
            .iter()
            .enumerate()
            .filter(|(_, c)| c.is_attractor())
            .min_by(|(_, a), (_, b)| distance(&a.x, x).total_cmp(&distance(&b.x, x)))
    }

    /// The Lyapunov function `L = C − C(x_e)` of the nearest asymptotically
    /// stable point at the state `s`, or `None` without one.
    #[must_use]
    pub fn lyapunov(&self, s: &PoissonSample) -> Option<f64> {
        self.nearest_stable().map(|(_, e)| s.c - e.casimir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use casimir_core::poisson::presets::POISSON_PRESETS;

    fn raw(key: &str) -> RawSetting {
        let p = casimir_core::poisson::presets::PoissonPreset::named(key).unwrap();
        RawSetting {
            rn: Some(RnSetting::preset(p)),
            rtol: 1e-10,
            atol: 1e-12,
            ..RawSetting::default()
        }
    }

    #[test]
    fn a_run_keeps_h_and_every_kept_casimir_and_lowers_c() {
        for p in &POISSON_PRESETS {
            let mut run = RnRun::new(&raw(p.key)).unwrap();
            for _ in 0..20 {
                run.advance(1.0);
            }
            assert!((run.time - 20.0).abs() < 1e-9, "{}: {}", p.key, run.time);
            let (a, b) = (&run.samples[0], run.current());
            assert!((b.h - a.h).abs() <= 1e-7 * a.h.abs().max(1.0), "{}", p.key);
            for (k0, k1) in a.k.iter().zip(&b.k) {
                assert!((k1 - k0).abs() <= 1e-7 * k0.abs().max(1.0), "{}", p.key);
            }
            assert!(b.c < a.c, "{}: C {} → {}", p.key, a.c, b.c);
        }
    }

    #[test]
    fn the_heavy_top_approaches_a_stable_point_and_memory_stays_bounded() {
        let mut run = RnRun::new(&raw("heavy-top")).unwrap();
        assert!(run.critical.len() >= 2);
        for _ in 0..200 {
            run.advance(4.0);
        }
        assert!(run.samples.len() <= MAX_SAMPLES + (CHUNK_T / SAMPLE_DT) as usize * 2);
        // L ≥ 0 on the level, to rounding: since the list holds the very
        // rotation the run reaches (`scan_level`), the run ends at it and L
        // is a rounding error of either sign (−3.2e-13 seen).
        let l = run.lyapunov(run.current()).unwrap();
        assert!((-1e-9..1e-3).contains(&l), "L = {l}");
        assert_eq!(
            run.attitudes.len(),
            run.samples.len(),
            "one attitude a sample"
        );
        let up = run.shown_attitudes().last().unwrap().inverse() * glam::DVec3::Z;
        let g = &run.current().x[3..6];
        assert!(
            (up - glam::DVec3::new(g[0], g[1], g[2])).length() < 1e-9,
            "Γ is the vertical"
        );
        let restarted = run.restarted();
        assert_eq!(restarted.samples.len(), 1);
        assert_eq!(restarted.time, 0.0);
    }

    /// Every preset passes the paper's §2 checks, each of them run.
    #[test]
    fn every_preset_passes_the_section_2_checks() {
        for p in &POISSON_PRESETS {
            let run = RnRun::new(&raw(p.key)).unwrap();
            assert!(
                run.checks.len() >= 4,
                "{}: {} checks",
                p.key,
                run.checks.len()
            );
            for c in &run.checks {
                assert_eq!(
                    c.status,
                    casimir_core::checks::Status::Pass,
                    "{}: {}",
                    p.key,
                    c.claim
                );
            }
        }
    }

    #[test]
    fn bad_settings_are_named() {
        let mut r = raw("so4");
        r.integrator = MethodKind::Exact;
        assert_eq!(RnRun::new(&r).unwrap_err().key, Field::Integrator);
        let mut r = raw("so4");
        r.rn.as_mut().unwrap().x0.push(1.0);
        assert_eq!(RnRun::new(&r).unwrap_err().key, Field::X0);
        let mut r = raw("rotor");
        r.rn.as_mut().unwrap().spec.hamiltonian = "x^2 +".to_owned();
        assert_eq!(RnRun::new(&r).unwrap_err().key, Field::Hamiltonian);
    }
}
