//! Parsing of the setting's values, shared by the command line and the URL hash.
//!
//! Every front door names the same things the same way (`case`, `inertia`,
//! `x0`, `m0`, `gain`, `integrator`, `dt`, `rtol`, `atol`), and every value is
//! parsed here, so a malformed value gets the same message wherever it was typed.

use std::sync::Arc;

use casimir_core::custom::{CustomSystem, Part, SystemSpec};
use casimir_core::{Case, CaseKind, Method, MethodKind, ParameterError, Setting, Simulation};

pub use super::values::{Coordinates, coordinates, count, cut, number, positive, shown, vec3};

/// Parses three positive finite inertias.
///
/// # Errors
/// Malformed, or a moment that is not positive.
pub fn inertia(text: &str) -> Result<[f64; 3], String> {
    let values = vec3(text)?;
    casimir_core::rigid_body::check_positive_inertia(&values)?;
    Ok(values)
}

/// Checks a case name (the parameter `M₀` is attached later).
///
/// # Errors
/// Not one of the case names.
pub fn case_name(text: &str) -> Result<CaseKind, String> {
    CaseKind::parse(text.trim()).map_err(|_| ParameterError::Case(shown(text)).to_string())
}

/// Checks an integrator name.
///
/// # Errors
/// Not one of the integrator names.
pub fn integrator_name(text: &str) -> Result<MethodKind, String> {
    MethodKind::parse(text.trim()).map_err(|_| ParameterError::Integrator(shown(text)).to_string())
}

/// The default `M₀` offered when a case that needs one is chosen: the
/// paper's Remark uses 0.25 (with `C₁`), Case III 0.6.
#[must_use]
pub fn default_m0(case: CaseKind) -> f64 {
    if case == CaseKind::III { 0.6 } else { 0.25 }
}

/// A part of the setting, by the name it has as a flag and a URL key.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    /// `case`.
    Case,
    /// `inertia`.
    Inertia,
    /// `x0`.
    X0,
    /// `m0`.
    M0,
    /// `gain`.
    Gain,
    /// `integrator`.
    Integrator,
    /// `dt`.
    Dt,
    /// `rtol`.
    Rtol,
    /// `atol`.
    Atol,
    /// `H`: a custom system's Hamiltonian.
    Hamiltonian,
    /// `K`: a custom system's Casimir.
    Casimir,
    /// `phi`: `φ` of `C = φ(K)`.
    Phi,
    /// `param`: a custom system's parameters.
    Param,
    /// `vars`: the variables of a system on ℝⁿ.
    Vars,
    /// `poisson`: the Poisson matrix of a system on ℝⁿ.
    Poisson,
    /// `keep`: a Casimir a system on ℝⁿ keeps.
    Keep,
    /// `view`: the coordinates a view of a system on ℝⁿ shows.
    View,
}

impl Field {
    /// Every field.
    pub const ALL: [Self; 17] = [
        Self::Case,
        Self::Inertia,
        Self::X0,
        Self::M0,
        Self::Gain,
        Self::Integrator,
        Self::Dt,
        Self::Rtol,
        Self::Atol,
        Self::Hamiltonian,
        Self::Casimir,
        Self::Phi,
        Self::Param,
        Self::Vars,
        Self::Poisson,
        Self::Keep,
        Self::View,
    ];

    /// The flag / URL key name (`inertia`, `x0`, …).
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::Case => "case",
            Self::Inertia => "inertia",
            Self::X0 => "x0",
            Self::M0 => "m0",
            Self::Gain => "gain",
            Self::Integrator => "integrator",
            Self::Dt => "dt",
            Self::Rtol => "rtol",
            Self::Atol => "atol",
            Self::Hamiltonian => "H",
            Self::Casimir => "K",
            Self::Phi => "phi",
            Self::Param => "param",
            Self::Vars => "vars",
            Self::Poisson => "poisson",
            Self::Keep => "keep",
            Self::View => "view",
        }
    }

    /// The field holding a part of a custom system.
    #[must_use]
    pub fn of_part(part: Part) -> Self {
        match part {
            Part::Hamiltonian => Self::Hamiltonian,
            Part::Casimir => Self::Casimir,
            Part::Phi => Self::Phi,
            Part::Parameter => Self::Param,
        }
    }

    /// The field a refusal of a system on ℝⁿ is about.
    #[must_use]
    pub fn of_rn(part: super::rn::RnPart) -> Self {
        use casimir_core::poisson::Where;
        match part {
            super::rn::RnPart::System(Where::Variables) => Self::Vars,
            super::rn::RnPart::System(Where::Poisson) => Self::Poisson,
            super::rn::RnPart::System(Where::Hamiltonian) => Self::Hamiltonian,
            super::rn::RnPart::System(Where::Casimir) => Self::Casimir,
            super::rn::RnPart::System(Where::Keep(_)) => Self::Keep,
            super::rn::RnPart::System(Where::Parameter) => Self::Param,
            super::rn::RnPart::X0 => Self::X0,
            super::rn::RnPart::View => Self::View,
        }
    }

    /// The field a core error is about ([`ParameterError::key`]).
    #[must_use]
    pub fn of(error: &ParameterError) -> Self {
        let key = error.key();
        Self::ALL
            .into_iter()
            .find(|f| f.key() == key)
            .unwrap_or(Self::Case)
    }
}

/// The default fixed step of the fixed-step methods.
pub const DEFAULT_DT: f64 = 0.01;
/// The default `rtol` of DP5(4).
pub const DEFAULT_RTOL: f64 = 1e-12;
/// The default `atol` of DP5(4).
pub const DEFAULT_ATOL: f64 = 1e-14;

/// The parts of a setting as typed, before they are combined and checked.
#[derive(Clone, Debug, PartialEq)]
pub struct RawSetting {
    /// The case, without its parameter.
    pub case: CaseKind,
    /// Inertias.
    pub inertia: [f64; 3],
    /// Initial state.
    pub x0: [f64; 3],
    /// `M₀`, if given.
    pub m0: Option<f64>,
    /// Gain `k`.
    pub gain: f64,
    /// The integrator, without its settings.
    pub integrator: MethodKind,
    /// Fixed step.
    pub dt: f64,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// The particle cloud (not part of the core setting: a run has one
    /// whatever the cloud).
    pub cloud: super::cloud_request::CloudRequest,
    /// A custom Hamilton–Poisson system in place of the rigid body (then
    /// `case`, `inertia` and `m0` are not used).
    pub system: Option<SystemSpec>,
    /// A system on ℝⁿ in place of both (then only the gain and the
    /// integrator's fields are used with it).
    pub rn: Option<super::rn::RnSetting>,
    /// The colour theme asked for (`None`: follow the system's preference).
    pub theme: Option<Theme>,
    /// A window to open with the setting (`window=` in the URL).
    pub window: Option<WindowKind>,
    /// How the trajectory exports are sampled (`samples=` in the URL).
    pub sampling: super::sampling::Sampling,
    /// Whether the fate map is drawn on the ellipsoid (`fates=on` in the URL).
    pub fate_map: bool,
}

/// The windows a link can open.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WindowKind {
    /// The Case III Hessian, as printed beside as measured.
    Hessian,
    /// The integrators' work–precision diagram.
    Precision,
}

impl WindowKind {
    /// The name in URLs.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Hessian => "hessian",
            Self::Precision => "precision",
        }
    }

    /// Parses a URL value.
    ///
    /// # Errors
    /// Neither name.
    pub fn parse(text: &str) -> Result<Self, String> {
        match text.trim() {
            "hessian" => Ok(Self::Hessian),
            "precision" => Ok(Self::Precision),
            other => Err(format!(
                "unknown window '{}' (hessian or precision)",
                shown(other)
            )),
        }
    }
}

/// The light or dark colour theme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Theme {
    /// Dark text on a light background.
    Light,
    /// Light text on a dark background.
    Dark,
}

impl Theme {
    /// The name in URLs and in the page's `state().theme`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Light => "light",
            Self::Dark => "dark",
        }
    }

    /// Parses `light` or `dark`.
    ///
    /// # Errors
    /// Any other text.
    pub fn parse(text: &str) -> Result<Self, String> {
        match text.trim() {
            "light" => Ok(Self::Light),
            "dark" => Ok(Self::Dark),
            other => Err(format!("unknown theme '{}' (light or dark)", shown(other))),
        }
    }
}

impl Default for RawSetting {
    fn default() -> Self {
        let paper = Setting::paper();
        Self {
            case: paper.case.kind(),
            inertia: paper.inertia,
            x0: paper.x0,
            m0: None,
            gain: paper.gain,
            integrator: paper.method.kind(),
            dt: DEFAULT_DT,
            rtol: DEFAULT_RTOL,
            atol: DEFAULT_ATOL,
            cloud: super::cloud_request::CloudRequest::default(),
            system: None,
            rn: None,
            theme: None,
            window: None,
            sampling: super::sampling::Sampling::default(),
            fate_map: false,
        }
    }
}

/// A setting that cannot be built, naming the part that is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct SettingError {
    /// The part that is wrong.
    pub key: Field,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for SettingError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.key.key(), self.message)
    }
}

impl RawSetting {
    /// Combines the parts into a validated core setting.
    ///
    /// # Errors
    /// The first part that is wrong, by its key.
    pub fn build(&self) -> Result<Setting, SettingError> {
        let err = |key: Field, message: String| SettingError { key, message };
        if let Some(system) = self.custom_system()? {
            let method = self.integrator.with(self.dt, self.rtol, self.atol);
            let setting = Setting {
                gain: self.gain,
                x0: self.x0,
                method,
                ..Setting::paper()
            };
            Simulation::custom(setting, system).map_err(|e| err(Field::of(&e), e.to_string()))?;
            return Ok(setting);
        }
        let m0 = match (self.case.needs_m0(), self.m0) {
            (true, None) => {
                return Err(err(
                    Field::M0,
                    format!(
                        "case {} needs the Casimir parameter M0 (e.g. m0 = {})",
                        self.case.name(),
                        default_m0(self.case)
                    ),
                ));
            }
            (_, m0) => m0.unwrap_or(0.0),
        };
        let case =
            Case::parse(self.case.name(), m0).map_err(|e| err(Field::of(&e), e.to_string()))?;
        let method = self.integrator.with(self.dt, self.rtol, self.atol);
        method
            .validate()
            .map_err(|e| err(Field::of(&e), e.to_string()))?;
        let setting = Setting {
            inertia: self.inertia,
            case,
            gain: self.gain,
            x0: self.x0,
            method,
        };
        setting
            .body()
            .map_err(|e| err(Field::of(&e), e.to_string()))?;
        Ok(setting)
    }

    /// The custom system, compiled with the gain, or `None` for the rigid body.
    ///
    /// # Errors
    /// The formula or parameter that does not compile, by its field.
    pub fn custom_system(&self) -> Result<Option<Arc<CustomSystem>>, SettingError> {
        let Some(spec) = &self.system else {
            return Ok(None);
        };
        spec.compile(self.gain)
            .map(|s| Some(Arc::new(s)))
            .map_err(|e| SettingError {
                key: Field::of_part(e.part),
                message: e.error.to_string(),
            })
    }

    /// The parts of a core setting.
    #[must_use]
    pub fn from_setting(setting: &Setting) -> Self {
        let (dt, rtol, atol) = match setting.method {
            Method::Rk4 { dt }
            | Method::Midpoint { dt }
            | Method::Gauss4 { dt }
            | Method::DiscreteGradient { dt } => (dt, DEFAULT_RTOL, DEFAULT_ATOL),
            Method::Dp54 { rtol, atol } | Method::Dop853 { rtol, atol } => (DEFAULT_DT, rtol, atol),
            Method::Exact => (DEFAULT_DT, DEFAULT_RTOL, DEFAULT_ATOL),
        };
        Self {
            case: setting.case.kind(),
            inertia: setting.inertia,
            x0: setting.x0,
            m0: setting.case.m0(),
            gain: setting.gain,
            integrator: setting.method.kind(),
            dt,
            rtol,
            atol,
            cloud: super::cloud_request::CloudRequest::default(),
            system: None,
            rn: None,
            theme: None,
            window: None,
            sampling: super::sampling::Sampling::default(),
            fate_map: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vectors_parse_and_fail_clearly() {
        assert_eq!(vec3("-0.1, 0.2,0.175"), Ok([-0.1, 0.2, 0.175]));
        assert!(vec3("1,2").unwrap_err().contains("three"));
        assert!(vec3("1,x,2").unwrap_err().contains("not a number"));
        assert!(vec3("1,inf,2").is_err());
        assert!(inertia("4,0,1").unwrap_err().contains("I2"));
    }

    #[test]
    fn m0_is_required_where_the_casimir_uses_it() {
        let raw = RawSetting {
            case: CaseKind::III,
            ..RawSetting::default()
        };
        assert_eq!(raw.build().unwrap_err().key, Field::M0);
        let raw = RawSetting {
            m0: Some(0.6),
            ..raw
        };
        assert!(raw.build().is_ok());
    }

    #[test]
    fn round_trip_through_raw() {
        let setting = Setting::paper();
        assert_eq!(RawSetting::from_setting(&setting).build(), Ok(setting));
    }
}
