//! The values every front door parses — numbers, counts, triples — with one
//! set of messages, each quoting the text it refused at most 40 characters
//! long. The bottom of the app: imports nothing from it.

/// `text` cut to at most `max` characters (on a character boundary), with `…`
/// and the full length when it was longer, so a 100 kB value is never echoed.
#[must_use]
pub fn cut(text: &str, max: usize) -> String {
    let count = text.chars().count();
    if count <= max {
        text.to_owned()
    } else {
        let head: String = text.chars().take(max).collect();
        format!("{head}… ({count} characters)")
    }
}

/// A value as quoted in a message: control characters escaped (a `%0a` in
/// a URL key decodes to a line break, which must not break the message's
/// line), then at most 40 characters.
#[must_use]
pub fn shown(text: &str) -> String {
    let escaped: String = text
        .chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect();
    cut(&escaped, 40)
}

/// Parses a count of steps: a whole number from 1 to 10¹², written as an
/// integer or in float syntax (`5e6`).
///
/// # Errors
/// Not a number, not whole, or out of range.
pub fn count(text: &str) -> Result<u64, String> {
    let value = number(text)?;
    if value.fract() != 0.0 || !(1.0..=1e12).contains(&value) {
        return Err(format!(
            "'{}' must be a whole number from 1 to 1e12",
            shown(text)
        ));
    }
    Ok(value as u64)
}

/// Parses `a,b,c` into three finite numbers.
///
/// # Errors
/// A message saying what is wrong with the text.
pub fn vec3(text: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected three comma-separated numbers, got '{}'",
            shown(text)
        ));
    }
    let mut out = [0.0; 3];
    for (slot, part) in out.iter_mut().zip(&parts) {
        *slot = number(part)?;
    }
    Ok(out)
}

/// A start typed as `a,b,…`: as many finite numbers as the system has
/// variables (three for the rigid body and the systems on ℝ³, 2 to 9 on ℝⁿ).
#[derive(Clone, Debug, PartialEq)]
pub struct Coordinates(pub Vec<f64>);

impl Coordinates {
    /// The three numbers of a start in ℝ³.
    ///
    /// # Errors
    /// The message of [`vec3`] for another count.
    pub fn triple(&self) -> Result<[f64; 3], String> {
        match self.0.as_slice() {
            &[a, b, c] => Ok([a, b, c]),
            other => Err(format!(
                "expected three comma-separated numbers, got {}",
                other.len()
            )),
        }
    }
}

/// The most numbers a start may have (the largest ℝⁿ casimir takes).
pub const MAX_COORDINATES: usize = 9;

/// Parses `a,b,…` into 1 to [`MAX_COORDINATES`] finite numbers.
///
/// # Errors
/// A number that does not parse or is not finite, or too many.
pub fn coordinates(text: &str) -> Result<Coordinates, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() > MAX_COORDINATES {
        return Err(format!(
            "{} numbers; a start has at most {MAX_COORDINATES}",
            parts.len()
        ));
    }
    parts
        .iter()
        .map(|p| number(p))
        .collect::<Result<Vec<f64>, String>>()
        .map(Coordinates)
}

/// Parses one finite number.
///
/// # Errors
/// Not a number, or not finite.
pub fn number(text: &str) -> Result<f64, String> {
    let value: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("'{}' is not a number", shown(text)))?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(format!("'{}' is not a finite number", shown(text)))
    }
}

/// Parses a positive finite number.
///
/// # Errors
/// Not a number, or not positive and finite.
pub fn positive(text: &str) -> Result<f64, String> {
    let value = number(text)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(format!("'{}' must be positive", shown(text)))
    }
}

/// Parses `on`/`1` or `off`/`0` (a switch in a link).
///
/// # Errors
/// Anything else.
pub fn on_off(text: &str) -> Result<bool, String> {
    match text.trim() {
        "on" | "1" => Ok(true),
        "off" | "0" => Ok(false),
        other => Err(format!("'{}' is not on or off", shown(other))),
    }
}

/// Percent-encodes everything but letters, digits and `-_.*()`, so a formula
/// survives in a URL (`+`, `^`, `/`, spaces, `&`, `=` and `#` included).
pub fn percent_encode(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for b in text.bytes() {
        if b.is_ascii_alphanumeric() || b"-_.*()".contains(&b) {
            out.push(char::from(b));
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}
