//! The setting in a URL hash: `#case=II&inertia=4,1.5,1&x0=0.2,-0.1,0.15&m0=0.25&gain=1&integrator=gauss4&dt=0.05`,
//! and the cloud: `&cloud=20000&seed=ball:0.1&color=c0&device=cpu`.
//!
//! Keys are the command line's flag names. [`parse`] applies each part that is
//! well formed over the defaults and names every part that is not (that part
//! keeps its default, the rest still applies); [`format()`] writes a setting back,
//! so a copied link reproduces the run.

use crate::setting::params::{self, Field, RawSetting};
use crate::setting::values::percent_encode;

/// Parses a hash (with or without the leading `#`). Returns the setting and one
/// message per malformed or unknown part.
#[must_use]
pub fn parse(hash: &str) -> (RawSetting, Vec<String>) {
    let mut raw = RawSetting::default();
    let mut messages = Vec::new();
    let text = hash.trim().trim_start_matches('#');
    let mut custom = CustomParts::default();
    let mut rn = crate::setting::rn::RnParts::default();
    let mut x0_text: Option<String> = None;
    let on_rn = text.split('&').any(|p| p.trim_start().starts_with("rn="));
    for part in text.split('&').filter(|p| !p.trim().is_empty()) {
        let Some((key, value)) = part.split_once('=') else {
            messages.push(format!(
                "'{}' is not key=value; ignored",
                params::shown(part)
            ));
            continue;
        };
        let key = percent_decode(key);
        let key = key.trim();
        let value = percent_decode(value);
        let result: Result<(), String> = match key {
            "case" => params::case_name(&value).map(|v| raw.case = v),
            "inertia" => params::inertia(&value).map(|v| raw.inertia = v),
            "x0" => {
                x0_text = Some(value.clone());
                // A start on ℝⁿ has n numbers: the ℝⁿ parts check it.
                params::vec3(&value)
                    .map(|v| raw.x0 = v)
                    .or_else(|e| if on_rn { Ok(()) } else { Err(e) })
            }
            "rn" | "vars" | "poisson" | "keep" | "view" => {
                rn.take(key, &value);
                Ok(())
            }
            "m0" => params::number(&value).map(|v| raw.m0 = Some(v)),
            "gain" => params::positive(&value).map(|v| raw.gain = v),
            "integrator" => params::integrator_name(&value).map(|v| raw.integrator = v),
            "dt" => params::positive(&value).map(|v| raw.dt = v),
            "rtol" => params::positive(&value).map(|v| raw.rtol = v),
            "atol" => params::positive(&value).map(|v| raw.atol = v),
            "cloud" => crate::setting::cloud_request::parse_count(&value).map(|n| raw.cloud.n = n),
            "seed" => {
                crate::setting::cloud_request::parse_seeding(&value).map(|v| raw.cloud.seeding = v)
            }
            "color" => crate::setting::cloud_request::CloudColoring::parse(&value)
                .map(|v| raw.cloud.coloring = v),
            "device" => crate::setting::cloud_request::DeviceChoice::parse(&value)
                .map(|v| raw.cloud.device = v),
            "system" => preset(&value).map(|p| custom.preset = Some(p)),
            "theme" => params::Theme::parse(&value).map(|t| raw.theme = Some(t)),
            "window" => params::WindowKind::parse(&value).map(|w| raw.window = Some(w)),
            "samples" => {
                crate::setting::sampling::Sampling::parse(&value).map(|v| raw.sampling = v)
            }
            "fates" => crate::setting::values::on_off(&value).map(|on| raw.fate_map = on),
            "H" => {
                custom.hamiltonian = Some(value.clone());
                Ok(())
            }
            "K" => {
                custom.casimir = Some(value.clone());
                Ok(())
            }
            "phi" => {
                custom.phi = Some(value.clone());
                Ok(())
            }
            "param" => parse_parameters(&value).map(|p| custom.parameters = Some(p)),
            other => Err(format!("unknown key '{}'", params::shown(other))),
        };
        if let Err(e) = result {
            messages.push(format!(
                "URL part '{}': {e}; using the default",
                params::shown(key)
            ));
        }
    }
    if rn.is_set() || rn.vars.is_some() || rn.poisson.is_some() || !rn.keep.is_empty() {
        apply_rn(&mut raw, &rn, &custom, x0_text.as_deref(), &mut messages);
    } else if let Err(e) = custom.apply(&mut raw, text.contains("x0=")) {
        messages.push(format!("URL: {e}; using the rigid body"));
    }
    fall_back(&mut raw, &mut messages);
    (raw, cap_notices(messages))
}

/// Parts that parse alone may still not combine (III without m0, an x₀ whose
/// energy overflows for these inertias): falls back one part at a time, each
/// named, and to the defaults if that is not enough.
fn fall_back(raw: &mut RawSetting, messages: &mut Vec<String>) {
    for _ in 0..4 {
        let Err(e) = raw.build() else { break };
        messages.push(format!(
            "URL part '{}': {}; using the default",
            e.key.key(),
            e.message
        ));
        let defaults = RawSetting::default();
        match e.key {
            Field::M0 => raw.m0 = Some(params::default_m0(raw.case)),
            Field::Inertia => raw.inertia = defaults.inertia,
            Field::X0 => raw.x0 = defaults.x0,
            Field::Gain => raw.gain = defaults.gain,
            Field::Dt => raw.dt = defaults.dt,
            Field::Rtol => raw.rtol = defaults.rtol,
            Field::Atol => raw.atol = defaults.atol,
            Field::Case | Field::Integrator => *raw = defaults,
            Field::Hamiltonian | Field::Casimir | Field::Phi | Field::Param => raw.system = None,
            // Checked above; the rigid body's build never names them.
            Field::Vars | Field::Poisson | Field::Keep | Field::View => raw.rn = None,
        }
    }
    if raw.build().is_err() {
        *raw = RawSetting::default();
    }
}

/// Sets `raw.rn` from the ℝⁿ parts and the shared ones, or names why not.
fn apply_rn(
    raw: &mut RawSetting,
    rn: &crate::setting::rn::RnParts,
    custom: &CustomParts,
    x0: Option<&str>,
    messages: &mut Vec<String>,
) {
    match rn.apply(
        custom.hamiltonian.as_deref(),
        custom.casimir.as_deref(),
        custom.parameters.as_deref(),
        x0,
    ) {
        Ok(setting) => raw.rn = setting,
        Err(e) => messages.push(format!("URL: {e}; using the rigid body")),
    }
    if let Some(setting) = &raw.rn
        && let Err(e) = setting.compile(raw.gain)
    {
        messages.push(format!(
            "URL part '{}': {}; using the rigid body",
            Field::of_rn(e.part).key(),
            e.message
        ));
        raw.rn = None;
    }
}

/// The most notices a hash produces; the rest are counted in one more line.
pub const MAX_NOTICES: usize = 8;

fn cap_notices(mut messages: Vec<String>) -> Vec<String> {
    if messages.len() > MAX_NOTICES {
        let more = messages.len() - (MAX_NOTICES - 1);
        messages.truncate(MAX_NOTICES - 1);
        messages.push(format!("… and {more} more"));
    }
    messages
}

/// The custom-system parts of a hash, combined once all are read.
#[derive(Default)]
struct CustomParts {
    preset: Option<&'static casimir_core::custom::Preset>,
    hamiltonian: Option<String>,
    casimir: Option<String>,
    phi: Option<String>,
    parameters: Option<Vec<(String, f64)>>,
}

impl CustomParts {
    /// Sets `raw.system` (and a preset's `x0` unless the hash has one).
    fn apply(self, raw: &mut RawSetting, has_x0: bool) -> Result<(), String> {
        let mut spec = match (self.preset, &self.hamiltonian, &self.casimir) {
            (Some(p), _, _) => {
                if !has_x0 {
                    raw.x0 = p.x0;
                }
                p.spec()
            }
            (None, Some(_), Some(_)) => casimir_core::custom::SystemSpec {
                hamiltonian: String::new(),
                casimir: String::new(),
                phi: "c".to_owned(),
                parameters: Vec::new(),
            },
            (None, None, None) if self.phi.is_none() && self.parameters.is_none() => return Ok(()),
            _ => return Err("a custom system needs both H and K (or system=PRESET)".to_owned()),
        };
        if let Some(h) = self.hamiltonian {
            spec.hamiltonian = h;
        }
        if let Some(k) = self.casimir {
            spec.casimir = k;
        }
        if let Some(phi) = self.phi {
            spec.phi = phi;
        }
        if let Some(p) = self.parameters {
            spec.parameters = p;
        }
        raw.system = Some(spec);
        Ok(())
    }
}

fn preset(key: &str) -> Result<&'static casimir_core::custom::Preset, String> {
    casimir_core::custom::Preset::named(key.trim()).ok_or_else(|| {
        let keys: Vec<&str> = casimir_core::custom::PRESETS
            .iter()
            .map(|p| p.key)
            .collect();
        format!(
            "unknown system '{}' (presets: {})",
            params::shown(key),
            keys.join(", ")
        )
    })
}

/// `a:1.5,b:2` (or with `=`).
fn parse_parameters(text: &str) -> Result<Vec<(String, f64)>, String> {
    text.split(',')
        .filter(|p| !p.trim().is_empty())
        .map(|part| {
            let (name, value) = part
                .split_once([':', '='])
                .ok_or_else(|| format!("expected NAME:VALUE, got '{}'", params::shown(part)))?;
            Ok((name.trim().to_owned(), params::number(value)?))
        })
        .collect()
}

/// Writes a setting as a hash (with the leading `#`).
#[must_use]
pub fn format(raw: &RawSetting) -> String {
    let v3 = |v: [f64; 3]| format!("{},{},{}", v[0], v[1], v[2]);
    let mut s = match (&raw.rn, &raw.system) {
        (Some(rn), _) => rn.hash(),
        (None, Some(spec)) => {
            let mut s = format!(
                "#H={}&K={}",
                percent_encode(&spec.hamiltonian),
                percent_encode(&spec.casimir)
            );
            if spec.phi.trim() != "c" {
                s.push_str(&format!("&phi={}", percent_encode(&spec.phi)));
            }
            if !spec.parameters.is_empty() {
                let list: Vec<String> = spec
                    .parameters
                    .iter()
                    .map(|(n, v)| format!("{n}:{v}"))
                    .collect();
                s.push_str(&format!("&param={}", percent_encode(&list.join(","))));
            }
            s
        }
        (None, None) => {
            let mut s = format!("#case={}&inertia={}", raw.case.name(), v3(raw.inertia));
            if let Some(m0) = raw.m0 {
                s.push_str(&format!("&m0={m0}"));
            }
            s
        }
    };
    if raw.rn.is_none() {
        s.push_str(&format!("&x0={}", v3(raw.x0)));
    }
    s.push_str(&format!(
        "&gain={}&integrator={}",
        raw.gain,
        raw.integrator.name()
    ));
    // The closed form has no step and no tolerance.
    if raw.integrator.is_adaptive() {
        s.push_str(&format!("&rtol={}&atol={}", raw.rtol, raw.atol));
    } else if raw.integrator.has_fixed_step() {
        s.push_str(&format!("&dt={}", raw.dt));
    }
    if let Some(theme) = raw.theme {
        s.push_str(&format!("&theme={}", theme.name()));
    }
    if let Some(window) = raw.window {
        s.push_str(&format!("&window={}", window.name()));
    }
    if raw.fate_map {
        s.push_str("&fates=on");
    }
    if raw.sampling != crate::setting::sampling::Sampling::default() {
        s.push_str(&format!("&samples={}", raw.sampling.name()));
    }
    let cloud = &raw.cloud;
    if cloud.n > 0 {
        s.push_str(&format!("&cloud={}", cloud.n));
        let defaults = crate::setting::cloud_request::CloudRequest::default();
        if cloud.seeding != defaults.seeding {
            s.push_str(&format!(
                "&seed={}",
                crate::setting::cloud_request::seeding_name(cloud.seeding)
            ));
        }
        if cloud.coloring != defaults.coloring {
            s.push_str(&format!("&color={}", cloud.coloring.name()));
        }
        if cloud.device != defaults.device {
            s.push_str(&format!("&device={}", cloud.device.name()));
        }
    }
    s
}

/// Decodes `%XX` escapes (two hex digits, nothing else) on bytes, so a `%`
/// before a multi-byte character is kept as text; invalid UTF-8 that results
/// becomes U+FFFD.
fn percent_decode(text: &str) -> String {
    let bytes = text.as_bytes();
    let hex = |b: u8| char::from(b).to_digit(16);
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let escape = match (bytes.get(i + 1), bytes.get(i + 2)) {
            (Some(&a), Some(&b)) if bytes[i] == b'%' => hex(a).zip(hex(b)),
            _ => None,
        };
        if let Some((hi, lo)) = escape {
            out.push((hi * 16 + lo) as u8);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cloud_round_trips_and_bad_parts_are_named() {
        let text = "#cloud=5000&seed=ball:0.2&color=start&device=cpu";
        let (raw, notices) = parse(text);
        assert!(notices.is_empty(), "{notices:?}");
        assert_eq!(raw.cloud.n, 5000);
        assert_eq!(
            raw.cloud.seeding,
            casimir_core::cloud::Seeding::Ball { radius: 0.2 }
        );
        assert_eq!(
            raw.cloud.coloring,
            crate::setting::cloud_request::CloudColoring::Start
        );
        assert_eq!(
            raw.cloud.device,
            crate::setting::cloud_request::DeviceChoice::Cpu
        );
        assert_eq!(parse(&format(&raw)).0, raw);
        for bad in [
            "cloud=-1",
            "cloud=2e9",
            "cloud=1.5",
            "seed=ball:7",
            "seed=cube",
            "color=red",
            "device=tpu",
        ] {
            let (raw, notices) = parse(bad);
            assert_eq!(notices.len(), 1, "{bad}: {notices:?}");
            assert_eq!(
                raw.cloud,
                crate::setting::cloud_request::CloudRequest::default(),
                "{bad}"
            );
        }
        assert_eq!(parse("cloud=0").0.cloud.n, 0);
    }

    #[test]
    fn a_window_and_the_theme_round_trip_and_a_bad_window_is_named() {
        let (raw, notices) = parse("#case=III&m0=0.6&window=hessian&theme=dark");
        assert!(notices.is_empty(), "{notices:?}");
        assert_eq!(raw.window, Some(params::WindowKind::Hessian));
        let text = format(&raw);
        assert!(
            text.contains("window=hessian") && text.contains("theme=dark"),
            "{text}"
        );
        assert_eq!(parse(&text).0, raw);
        let (raw, notices) = parse("#window=precision");
        assert_eq!(raw.window, Some(params::WindowKind::Precision));
        assert!(notices.is_empty());
        let (raw, notices) = parse("#window=erratum");
        assert_eq!(raw.window, None);
        assert!(
            notices
                .iter()
                .any(|n| n.contains("unknown window 'erratum'")),
            "{notices:?}"
        );
    }

    #[test]
    fn the_export_sampling_round_trips_and_a_bad_one_is_named() {
        use crate::setting::sampling::Sampling;
        for (text, sampling) in [("20", Sampling::PerUnit(20)), ("steps", Sampling::Steps)] {
            let (raw, notices) = parse(&format!("#case=I&samples={text}"));
            assert!(notices.is_empty(), "{notices:?}");
            assert_eq!(raw.sampling, sampling);
            let link = format(&raw);
            assert!(link.contains(&format!("&samples={text}")), "{link}");
            assert_eq!(parse(&link).0, raw);
        }
        // The default is not written.
        assert!(!format(&parse("#case=I&samples=1").0).contains("samples"));
        // The fate map, on and off.
        let (raw, notices) = parse("#case=I&fates=on");
        assert!(raw.fate_map && notices.is_empty(), "{notices:?}");
        assert!(format(&raw).contains("&fates=on"));
        assert!(!format(&parse("#case=I&fates=off").0).contains("fates"));
        let (raw, notices) = parse("#case=I&fates=maybe");
        assert!(!raw.fate_map);
        assert!(notices.iter().any(|n| n.contains("fates")), "{notices:?}");
        let (raw, notices) = parse("#case=I&samples=0");
        assert_eq!(raw.sampling, Sampling::default());
        assert!(
            notices
                .iter()
                .any(|n| n.contains("samples") && n.contains("rows per time unit")),
            "{notices:?}"
        );
    }

    #[test]
    fn the_discrete_gradient_method_loads_as_dg_and_by_its_name() {
        for name in ["dg", "discrete-gradient"] {
            let (raw, messages) = parse(&format!("#case=I&integrator={name}&dt=5"));
            assert!(messages.is_empty(), "{messages:?}");
            assert_eq!(raw.integrator, casimir_core::MethodKind::DiscreteGradient);
            assert_eq!(
                raw.build().map(|s| s.method),
                Ok(casimir_core::Method::DiscreteGradient { dt: 5.0 })
            );
            let (again, _) = parse(&format(&raw));
            assert_eq!(again.build(), raw.build());
        }
    }

    #[test]
    fn round_trip() {
        let (raw, messages) = parse(
            "#case=II&inertia=4,1.5,1&x0=0.2,-0.1,0.15&m0=0.25&gain=1&integrator=gauss4&dt=0.05",
        );
        assert!(messages.is_empty(), "{messages:?}");
        assert_eq!(raw.case, casimir_core::CaseKind::II);
        assert_eq!(raw.x0, [0.2, -0.1, 0.15]);
        assert_eq!(raw.integrator, casimir_core::MethodKind::Gauss4);
        assert_eq!(raw.dt, 0.05);
        let (again, messages) = parse(&format(&raw));
        assert!(messages.is_empty());
        assert_eq!(again.build(), raw.build());
    }

    #[test]
    fn malformed_parts_are_named_and_fall_back() {
        let (raw, messages) = parse("#case=II&inertia=4,oops,1&x0=0.5,0.1,-0.08&gain=-3&bogus=1");
        assert_eq!(raw.case, casimir_core::CaseKind::II);
        assert_eq!(raw.x0, [0.5, 0.1, -0.08]);
        assert_eq!(raw.inertia, RawSetting::default().inertia);
        assert_eq!(raw.gain, 1.0);
        assert_eq!(messages.len(), 3, "{messages:?}");
        assert!(messages[0].contains("inertia"));
        assert!(messages[1].contains("gain"));
        assert!(messages[2].contains("bogus"));
        assert!(raw.build().is_ok());
    }

    #[test]
    fn missing_m0_is_named_and_defaulted() {
        let (raw, messages) = parse("case=III");
        assert_eq!(messages.len(), 1);
        assert!(messages[0].contains("m0"));
        assert!(raw.build().is_ok());
    }

    #[test]
    fn broken_escapes_and_unicode_never_panic() {
        for hash in [
            "x0=%a\u{e9}",
            "case=%🙂",
            "x0=%中,1,1",
            "x0=%",
            "x0=%%%",
            "%=1",
            "x0=1,2,%e9%",
        ] {
            let (raw, messages) = parse(hash);
            assert!(raw.build().is_ok(), "{hash}");
            assert!(!messages.is_empty(), "{hash}: a malformed part is named");
        }
        assert_eq!(percent_decode("%+4"), "%+4", "'+4' is not two hex digits");
        assert_eq!(percent_decode("%41%4a%4A"), "AJJ");
        assert_eq!(percent_decode("%e4%b8%ad"), "中");
    }

    #[test]
    fn keys_are_trimmed_and_decoded() {
        let (raw, messages) = parse(" case =II& %67ain=2");
        assert!(messages.is_empty(), "{messages:?}");
        assert_eq!(raw.case, casimir_core::CaseKind::II);
        assert_eq!(raw.gain, 2.0);
    }

    #[test]
    fn derived_overflow_falls_back_with_a_notice() {
        let (raw, messages) = parse("x0=1e308,1e308,1e308");
        assert_eq!(raw.x0, RawSetting::default().x0);
        assert!(messages.iter().any(|m| m.contains("x0")), "{messages:?}");
        let (raw, messages) = parse("case=III&m0=1e200");
        assert!(raw.build().is_ok());
        assert_eq!(raw.m0, Some(0.6));
        assert!(messages.iter().any(|m| m.contains("m0")), "{messages:?}");
        let (raw, messages) = parse("inertia=4,1.5,1e-310");
        assert_eq!(raw.inertia, RawSetting::default().inertia);
        assert_eq!(messages.len(), 1, "{messages:?}");
    }

    #[test]
    fn notices_are_capped_and_values_cut() {
        let hash: String = (0..1500).map(|i| format!("k{i}=1&")).collect();
        let (_, messages) = parse(&hash);
        assert_eq!(messages.len(), MAX_NOTICES);
        assert!(
            messages[MAX_NOTICES - 1].contains("1493 more"),
            "{messages:?}"
        );
        let long = format!("x0={}", "9".repeat(100_000));
        let (_, messages) = parse(&long);
        assert_eq!(messages.len(), 1);
        assert!(messages[0].len() < 300, "{}", messages[0].len());
    }

    /// A system on ℝⁿ survives the link: a preset as `rn=KEY`, an edited
    /// algebra with its formulas and kept Casimirs, a typed matrix with its
    /// variables and view; a bad one falls back to the rigid body, named.
    #[test]
    fn systems_on_rn_round_trip_and_bad_ones_are_named() {
        use crate::setting::rn::{RnSetting, TYPED};
        use casimir_core::poisson::presets::POISSON_PRESETS;
        let mut edited = RnSetting::preset(&POISSON_PRESETS[0]);
        edited.spec.casimir = "-(m1*g1 + m2*g2 + m3*g3)/2".to_owned();
        edited.preset = None;
        edited.coords = Some([0, 3, 5]);
        let mut typed = RnSetting::preset(&POISSON_PRESETS[3]);
        typed.structure = TYPED.to_owned();
        typed.preset = None;
        typed.spec.parameters.push(("q".to_owned(), 0.5));
        typed.spec.hamiltonian.push_str(" + q*x*y");
        for rn in [RnSetting::preset(&POISSON_PRESETS[1]), edited, typed] {
            let raw = RawSetting {
                rn: Some(rn.clone()),
                gain: 0.5,
                ..RawSetting::default()
            };
            let text = format(&raw);
            let (back, notices) = parse(&text);
            assert!(notices.is_empty(), "{text}: {notices:?}");
            assert_eq!(back.rn.as_ref(), Some(&rn), "{text}");
            assert_eq!(back.gain, 0.5);
        }
        for (bad, says) in [
            ("#rn=heavy-top&x0=1,2,3", "x0"),
            ("#rn=so5", "so5"),
            (
                "#rn=typed&vars=p,q&poisson=0,1;1,0&H=p&K=q&x0=1,1",
                "antisymmetric",
            ),
            ("#keep=x", "rn=typed"),
        ] {
            let (raw, notices) = parse(bad);
            assert!(raw.rn.is_none(), "{bad}");
            assert!(
                notices.iter().any(|n| n.contains(says)),
                "{bad}: {notices:?}"
            );
        }
    }

    #[test]
    fn custom_systems_round_trip_percent_encoded() {
        let spec = casimir_core::custom::SystemSpec {
            hamiltonian: "x^2/(2*a) + y*z - 3e-2 & #=".to_owned(),
            casimir: "(y^2 + z^2)/2 + sin(x)".to_owned(),
            phi: "c + c^2/2".to_owned(),
            parameters: vec![("a".to_owned(), 1.5), ("b_2".to_owned(), -0.25)],
        };
        let raw = RawSetting {
            system: Some(spec.clone()),
            x0: [0.5, 0.6, -0.4],
            ..RawSetting::default()
        };
        let text = format(&raw);
        assert!(
            !text.contains('^') && !text.contains('+') && !text.contains(' '),
            "{text}"
        );
        let (back, notices) = parse(&text);
        // The formula with '&', '#' and '=' does not compile: it is named, and
        // the rigid body runs; but every part arrived intact.
        assert_eq!(notices.len(), 1, "{notices:?}");
        assert!(notices[0].contains("H"), "{notices:?}");
        let valid = RawSetting {
            system: Some(casimir_core::custom::SystemSpec {
                hamiltonian: "x^2/(2*a) + b_2*y*z - 3e-2".to_owned(),
                ..spec
            }),
            ..raw
        };
        let (back_valid, notices) = parse(&format(&valid));
        assert!(notices.is_empty(), "{notices:?}");
        assert_eq!(back_valid, valid);
        assert!(back.system.is_none());
        // Presets load with their start unless the hash gives one.
        let (p, notices) = parse("#system=maxwell-bloch");
        assert!(notices.is_empty(), "{notices:?}");
        let preset = casimir_core::custom::Preset::named("maxwell-bloch").expect("preset");
        assert_eq!(p.system, Some(preset.spec()));
        assert_eq!(p.x0, preset.x0);
        assert_eq!(
            parse("#system=maxwell-bloch&x0=1,2,3").0.x0,
            [1.0, 2.0, 3.0]
        );
        for bad in [
            "system=nope",
            "H=x^2",
            "K=y",
            "param=a",
            "H=x+&K=y",
            "param=a:1&H=b*x&K=y",
        ] {
            let (r, notices) = parse(bad);
            assert_eq!(notices.len(), 1, "{bad}: {notices:?}");
            assert!(r.system.is_none() && r.build().is_ok(), "{bad}");
        }
    }

    #[test]
    fn percent_encoding_is_decoded() {
        let (raw, messages) = parse("x0=0.1%2C0.2%2C0.3");
        assert!(messages.is_empty(), "{messages:?}");
        assert_eq!(raw.x0, [0.1, 0.2, 0.3]);
    }
}
