//! The setting in a URL hash: `#case=II&inertia=4,1.5,1&x0=0.2,-0.1,0.15&m0=0.25&gain=1&integrator=gauss4&dt=0.05`.
//!
//! Keys are the command line's flag names. [`parse`] applies each part that is
//! well formed over the defaults and names every part that is not (that part
//! keeps its default, the rest still applies); [`format()`] writes a setting back,
//! so a copied link reproduces the run.

use crate::params::{self, RawSetting};

/// Parses a hash (with or without the leading `#`). Returns the setting and one
/// message per malformed or unknown part.
#[must_use]
pub fn parse(hash: &str) -> (RawSetting, Vec<String>) {
    let mut raw = RawSetting::default();
    let mut messages = Vec::new();
    let text = hash.trim_start_matches('#');
    for part in text.split('&').filter(|p| !p.is_empty()) {
        let Some((key, value)) = part.split_once('=') else {
            messages.push(format!("'{part}' is not key=value; ignored"));
            continue;
        };
        let value = percent_decode(value);
        let result: Result<(), String> = match key {
            "case" => params::case_name(&value).map(|v| raw.case = v),
            "inertia" => params::inertia(&value).map(|v| raw.inertia = v),
            "x0" => params::vec3(&value).map(|v| raw.x0 = v),
            "m0" => params::number(&value).map(|v| raw.m0 = Some(v)),
            "gain" => params::positive(&value).map(|v| raw.gain = v),
            "integrator" => params::integrator_name(&value).map(|v| raw.integrator = v),
            "dt" => params::positive(&value).map(|v| raw.dt = v),
            "rtol" => params::positive(&value).map(|v| raw.rtol = v),
            "atol" => params::positive(&value).map(|v| raw.atol = v),
            other => Err(format!("unknown key '{other}'")),
        };
        if let Err(e) = result {
            messages.push(format!("URL part '{key}': {e}; using the default"));
        }
    }
    // Parts that parse alone may still not combine (e.g. III without m0).
    if let Err(e) = raw.build() {
        messages.push(format!(
            "URL part '{}': {}; using the default",
            e.key, e.message
        ));
        let defaults = RawSetting::default();
        match e.key {
            "m0" => raw.m0 = Some(if raw.case == "III" { 0.6 } else { 0.25 }),
            "inertia" => raw.inertia = defaults.inertia,
            "x0" => raw.x0 = defaults.x0,
            "gain" => raw.gain = defaults.gain,
            "dt" => raw.dt = defaults.dt,
            "rtol" => raw.rtol = defaults.rtol,
            "atol" => raw.atol = defaults.atol,
            _ => raw = defaults,
        }
        if raw.build().is_err() {
            raw = RawSetting::default();
        }
    }
    (raw, messages)
}

/// Writes a setting as a hash (with the leading `#`).
#[must_use]
pub fn format(raw: &RawSetting) -> String {
    let v3 = |v: [f64; 3]| format!("{},{},{}", v[0], v[1], v[2]);
    let mut s = format!(
        "#case={}&inertia={}&x0={}&gain={}&integrator={}",
        raw.case,
        v3(raw.inertia),
        v3(raw.x0),
        raw.gain,
        raw.integrator
    );
    if let Some(m0) = raw.m0 {
        s.push_str(&format!("&m0={m0}"));
    }
    if raw.integrator == "dp54" {
        s.push_str(&format!("&rtol={}&atol={}", raw.rtol, raw.atol));
    } else {
        s.push_str(&format!("&dt={}", raw.dt));
    }
    s
}

fn percent_decode(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%'
            && i + 2 < bytes.len()
            && let Ok(v) = u8::from_str_radix(&text[i + 1..(i + 3).min(text.len())], 16)
        {
            out.push(v);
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
    fn round_trip() {
        let (raw, messages) = parse(
            "#case=II&inertia=4,1.5,1&x0=0.2,-0.1,0.15&m0=0.25&gain=1&integrator=gauss4&dt=0.05",
        );
        assert!(messages.is_empty(), "{messages:?}");
        assert_eq!(raw.case, "II");
        assert_eq!(raw.x0, [0.2, -0.1, 0.15]);
        assert_eq!(raw.integrator, "gauss4");
        assert_eq!(raw.dt, 0.05);
        let (again, messages) = parse(&format(&raw));
        assert!(messages.is_empty());
        assert_eq!(again.build(), raw.build());
    }

    #[test]
    fn malformed_parts_are_named_and_fall_back() {
        let (raw, messages) = parse("#case=II&inertia=4,oops,1&x0=0.5,0.1,-0.08&gain=-3&bogus=1");
        assert_eq!(raw.case, "II");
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
    fn percent_encoding_is_decoded() {
        let (raw, messages) = parse("x0=0.1%2C0.2%2C0.3");
        assert!(messages.is_empty(), "{messages:?}");
        assert_eq!(raw.x0, [0.1, 0.2, 0.3]);
    }
}
