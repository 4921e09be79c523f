//! A system on ℝⁿ as the app holds it ([`RnSetting`]: the core's
//! [`PoissonSpec`], the structure's name, the start, the coordinates the
//! views show), its checks, and its parts of the URL hash ([`RnParts`]).
//!
//! The hash keys are the command line's: `rn=` names a preset
//! (`heavy-top`, …), an algebra (`so3`, `se3`, `so4`) or `typed` (then
//! `vars=` and `poisson=` give the variables and the matrix, rows split by
//! `;`, entries by `,`); `H=` and `K=` are the Hamiltonian and the
//! dissipated Casimir (as `--hamiltonian` and `--casimir`), `keep=` a kept
//! Casimir (repeated), `param=` the parameters, `x0=` the start (n
//! numbers), `view=` three 1-based coordinates. [`RnParts::apply`] builds
//! the setting once every part is read, so their order does not matter. A
//! preset's key brings its formulas, kept Casimirs, parameters and start
//! (each part given overrides its own); an algebra's name brings only its
//! variables and matrix, so nothing is kept that the link does not name.

use casimir_core::poisson::presets::{POISSON_PRESETS, PoissonPreset};
use casimir_core::poisson::{Algebra, PoissonSpec, PoissonSystem, Where};

use crate::setting::values::{coordinates, percent_encode, shown};

/// The structure name of a matrix typed by hand.
pub const TYPED: &str = "typed";

/// The part of an [`RnSetting`] a refusal is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RnPart {
    /// A part of the system (its formulas, variables or structure).
    System(Where),
    /// The start.
    X0,
    /// The view's coordinates.
    View,
}

/// Why an [`RnSetting`] was refused: the part, and a sentence.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RnError {
    /// Which part.
    pub part: RnPart,
    /// What is wrong.
    pub message: String,
}

/// A system on ℝⁿ, as typed.
#[derive(Clone, Debug, PartialEq)]
pub struct RnSetting {
    /// The formulas and the matrix.
    pub spec: PoissonSpec,
    /// `so3`, `se3`, `so4` (the matrix is the algebra's) or [`TYPED`].
    pub structure: String,
    /// The start, one number per variable.
    pub x0: Vec<f64>,
    /// The coordinates a single view shows (0-based), or `None` for the
    /// structure's own views.
    pub coords: Option<[usize; 3]>,
    /// The preset it was loaded from (its key), kept while nothing but the
    /// start and the parameters changed.
    pub preset: Option<&'static str>,
}

impl RnSetting {
    /// A preset, as loaded.
    #[must_use]
    pub fn preset(p: &'static PoissonPreset) -> Self {
        Self {
            spec: p.spec(),
            structure: p.algebra.name().to_owned(),
            x0: p.x0.to_vec(),
            coords: None,
            preset: Some(p.key),
        }
    }

    /// An algebra's first preset (its matrix and variables, with formulas
    /// and a start that fit them).
    #[must_use]
    pub fn algebra(algebra: Algebra) -> Self {
        let p = POISSON_PRESETS
            .iter()
            .find(|p| p.algebra == algebra)
            .unwrap_or(&POISSON_PRESETS[0]);
        Self::preset(p)
    }

    /// Compiles the system with gain `k` and checks the start against it.
    ///
    /// # Errors
    /// The part that is wrong (a formula, the structure, a start of the
    /// wrong length or where `H` or `C` is not finite), by its field.
    pub fn compile(&self, gain: f64) -> Result<PoissonSystem, RnError> {
        let system = self.spec.compile(gain).map_err(|e| RnError {
            part: RnPart::System(e.part),
            message: e.message,
        })?;
        let n = system.dim();
        let x0_error = |message: String| RnError {
            part: RnPart::X0,
            message,
        };
        if self.x0.len() != n {
            return Err(x0_error(format!(
                "{} numbers, but the system has {n} variables ({})",
                self.x0.len(),
                system.names().join(", ")
            )));
        }
        let (h, c) = (system.energy(&self.x0), system.casimir(&self.x0));
        if !h.is_finite() || !c.is_finite() {
            return Err(x0_error(format!(
                "H = {h} and C = {c} at the start: both must be finite"
            )));
        }
        if let Some(c) = self.coords
            && c.iter().any(|&i| i >= n)
        {
            return Err(RnError {
                part: RnPart::View,
                message: format!("the view's coordinates must be 1 to {n}"),
            });
        }
        Ok(system)
    }

    /// The hash parts of this system (with the leading `#`), before the
    /// integrator's.
    #[must_use]
    pub fn hash(&self) -> String {
        let enc = percent_encode;
        let same_as_preset = self.preset.and_then(PoissonPreset::named).is_some_and(|p| {
            let spec = p.spec();
            spec.hamiltonian == self.spec.hamiltonian
                && spec.casimir == self.spec.casimir
                && spec.keep == self.spec.keep
                && spec.rows == self.spec.rows
        });
        let mut s = match self.preset {
            Some(key) if same_as_preset => format!("#rn={key}"),
            _ => {
                let mut s = format!("#rn={}", self.structure);
                if self.structure == TYPED {
                    let rows: Vec<String> = self.spec.rows.iter().map(|r| r.join(",")).collect();
                    s.push_str(&format!(
                        "&vars={}&poisson={}",
                        enc(&self.spec.variables.join(",")),
                        enc(&rows.join(";"))
                    ));
                }
                s.push_str(&format!(
                    "&H={}&K={}",
                    enc(&self.spec.hamiltonian),
                    enc(&self.spec.casimir)
                ));
                for k in &self.spec.keep {
                    s.push_str(&format!("&keep={}", enc(k)));
                }
                s
            }
        };
        if !self.spec.parameters.is_empty() {
            let list: Vec<String> = self
                .spec
                .parameters
                .iter()
                .map(|(n, v)| format!("{n}:{v}"))
                .collect();
            s.push_str(&format!("&param={}", enc(&list.join(","))));
        }
        let x0: Vec<String> = self.x0.iter().map(f64::to_string).collect();
        s.push_str(&format!("&x0={}", x0.join(",")));
        if let Some(c) = self.coords {
            s.push_str(&format!("&view={},{},{}", c[0] + 1, c[1] + 1, c[2] + 1));
        }
        s
    }
}

/// The ℝⁿ parts of a hash, combined once all are read.
#[derive(Clone, Debug, Default)]
pub struct RnParts {
    /// `rn=`.
    pub rn: Option<String>,
    /// `vars=`.
    pub vars: Option<String>,
    /// `poisson=`.
    pub poisson: Option<String>,
    /// `keep=`, in order.
    pub keep: Vec<String>,
    /// `view=`.
    pub view: Option<String>,
}

impl RnParts {
    /// Keeps the value of one of the keys `rn`, `vars`, `poisson`, `keep`
    /// (repeated) and `view`; another key is ignored.
    pub fn take(&mut self, key: &str, value: &str) {
        let value = value.to_owned();
        match key {
            "rn" => self.rn = Some(value),
            "vars" => self.vars = Some(value),
            "poisson" => self.poisson = Some(value),
            "keep" => self.keep.push(value),
            "view" => self.view = Some(value),
            _ => {}
        }
    }

    /// Whether the hash chose a system on ℝⁿ.
    #[must_use]
    pub fn is_set(&self) -> bool {
        self.rn.is_some()
    }

    /// The system these parts and the shared ones (`H`, `K`, `param`, `x0`)
    /// describe, or `None` when `rn=` is absent.
    ///
    /// # Errors
    /// One sentence on the part that is wrong.
    pub fn apply(
        &self,
        hamiltonian: Option<&str>,
        casimir: Option<&str>,
        parameters: Option<&[(String, f64)]>,
        x0: Option<&str>,
    ) -> Result<Option<RnSetting>, String> {
        let Some(rn) = self.rn.as_deref().map(str::trim) else {
            if self.vars.is_some() || self.poisson.is_some() || !self.keep.is_empty() {
                return Err("vars=, poisson= and keep= need rn=typed (or rn=se3, …)".to_owned());
            }
            return Ok(None);
        };
        let mut setting = if let Some(p) = PoissonPreset::named(rn) {
            RnSetting::preset(p)
        } else if let Some(a) = Algebra::named(rn) {
            // The algebra's matrix and variables only: what is kept and
            // the parameters are the link's (none unless it names them).
            let mut s = RnSetting::algebra(a);
            s.preset = None;
            s.spec.keep.clear();
            s.spec.parameters.clear();
            s
        } else if rn == TYPED {
            let (Some(vars), Some(rows)) = (&self.vars, &self.poisson) else {
                return Err("rn=typed needs vars= and poisson= (the matrix Π)".to_owned());
            };
            let variables: Vec<String> = vars.split(',').map(|v| v.trim().to_owned()).collect();
            RnSetting {
                x0: vec![0.0; variables.len()],
                spec: PoissonSpec {
                    variables,
                    rows: casimir_core::poisson::parse_rows(rows),
                    hamiltonian: String::new(),
                    casimir: String::new(),
                    keep: Vec::new(),
                    parameters: Vec::new(),
                },
                structure: TYPED.to_owned(),
                coords: None,
                preset: None,
            }
        } else {
            let presets: Vec<&str> = POISSON_PRESETS.iter().map(|p| p.key).collect();
            return Err(format!(
                "rn='{}' is neither a preset ({}) nor so3, se3, so4 or typed",
                shown(rn),
                presets.join(", ")
            ));
        };
        let named = setting.preset.is_some();
        match (hamiltonian, casimir) {
            (Some(h), Some(c)) => {
                setting.spec.hamiltonian = h.to_owned();
                setting.spec.casimir = c.to_owned();
            }
            (None, None) if named => {}
            _ => {
                return Err(format!(
                    "rn={rn} needs both H= and K= (the Casimir to dissipate)"
                ));
            }
        }
        if !self.keep.is_empty() {
            setting.spec.keep.clone_from(&self.keep);
        }
        if let Some(list) = parameters {
            for (name, value) in list {
                match setting.spec.parameters.iter_mut().find(|(n, _)| n == name) {
                    Some(slot) => slot.1 = *value,
                    None => setting.spec.parameters.push((name.clone(), *value)),
                }
            }
        }
        match x0 {
            Some(text) => setting.x0 = coordinates(text).map_err(|e| format!("x0: {e}"))?.0,
            None if named => {}
            None => {
                return Err(format!(
                    "rn={rn} needs a start x0= of one number per variable"
                ));
            }
        }
        if let Some(view) = &self.view {
            let c = coordinates(view).map_err(|e| format!("view: {e}"))?;
            let picked: Vec<usize> =
                c.0.iter()
                    .filter(|v| v.fract() == 0.0 && **v >= 1.0 && **v <= 9.0)
                    .map(|v| *v as usize - 1)
                    .collect();
            let &[a, b, c] = picked.as_slice() else {
                return Err("view: three coordinates, 1-based (view=1,4,6)".to_owned());
            };
            setting.coords = Some([a, b, c]);
        }
        Ok(Some(setting))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parts(rn: &str) -> RnParts {
        RnParts {
            rn: Some(rn.to_owned()),
            ..RnParts::default()
        }
    }

    #[test]
    fn every_preset_compiles_and_its_hash_is_its_key() {
        for p in &POISSON_PRESETS {
            let s = RnSetting::preset(p);
            assert!(s.compile(1.0).is_ok(), "{}", p.key);
            assert!(
                s.hash().starts_with(&format!("#rn={}&", p.key)),
                "{}",
                s.hash()
            );
            assert!(!s.hash().contains("&H="), "{}", s.hash());
        }
    }

    #[test]
    fn an_edited_preset_writes_its_formulas() {
        let mut s = RnSetting::preset(&POISSON_PRESETS[0]);
        s.spec.casimir = "-(m1*g1+m2*g2+m3*g3)/2".to_owned();
        let hash = s.hash();
        assert!(hash.starts_with("#rn=se3&H="), "{hash}");
        assert!(hash.contains("&keep="), "{hash}");
    }

    #[test]
    fn a_wrong_start_or_view_is_named() {
        let mut s = RnSetting::preset(&POISSON_PRESETS[0]);
        s.x0.pop();
        assert_eq!(s.compile(1.0).unwrap_err().part, RnPart::X0);
        let mut s = RnSetting::preset(&POISSON_PRESETS[0]);
        s.coords = Some([0, 1, 6]);
        assert_eq!(s.compile(1.0).unwrap_err().part, RnPart::View);
        let mut s = RnSetting::preset(&POISSON_PRESETS[0]);
        s.spec.rows[0][1] = "m3".to_owned();
        let e = s.compile(1.0).unwrap_err();
        assert_eq!(e.part, RnPart::System(Where::Poisson));
        assert!(e.message.contains("antisymmetric"), "{}", e.message);
    }

    #[test]
    fn parts_build_presets_algebras_and_typed_matrices() {
        assert_eq!(
            parts("heavy-top")
                .apply(None, None, None, None)
                .unwrap()
                .unwrap()
                .preset,
            Some("heavy-top")
        );
        let so3 = RnParts {
            vars: Some("p,q,r".to_owned()),
            poisson: Some("0,-r,q; r,0,-p; -q,p,0".to_owned()),
            ..parts("typed")
        };
        let s = so3
            .apply(
                Some("p^2+q^2/2+r^2/3"),
                Some("p^2+q^2+r^2"),
                None,
                Some("0.1,0.2,0.9"),
            )
            .unwrap()
            .unwrap();
        assert_eq!(s.spec.variables, ["p", "q", "r"]);
        assert!(s.compile(1.0).is_ok());
        assert!(
            parts("typed")
                .apply(Some("1"), Some("1"), None, Some("1,2"))
                .unwrap_err()
                .contains("vars=")
        );
        assert!(
            parts("se3")
                .apply(Some("m1"), None, None, None)
                .unwrap_err()
                .contains("K=")
        );
        assert!(
            parts("so5")
                .apply(None, None, None, None)
                .unwrap_err()
                .contains("so5")
        );
        let view = RnParts {
            view: Some("1,4,7".to_owned()),
            ..parts("so4")
        };
        assert_eq!(
            view.apply(None, None, None, None).unwrap().unwrap().coords,
            Some([0, 3, 6])
        );
        let bad = RnParts {
            view: Some("1,4".to_owned()),
            ..parts("so4")
        };
        assert!(bad.apply(None, None, None, None).is_err());
    }
}
