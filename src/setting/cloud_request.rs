//! The cloud a user asks for — how many particles, where they start, how
//! they are coloured, which path runs them — and its parsers, shared by the
//! command line and the URL hash. [`crate::cloud`] runs it.

use casimir_core::cloud::Seeding;

/// The most particles a cloud may have.
pub const MAX_CLOUD: usize = 1 << 20;
/// The cloud the panel's switch turns on.
pub const DEFAULT_CLOUD: usize = 20_000;
/// How the particles are coloured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CloudColoring {
    /// By fate (grey until settled).
    Fate,
    /// By `C₀ = |x|²/2`, through viridis over the level's range.
    Casimir,
    /// By the start point's direction (shows the mixing).
    Start,
}

impl CloudColoring {
    /// Every colouring, in menu order.
    pub const ALL: [Self; 3] = [Self::Fate, Self::Casimir, Self::Start];

    /// The name in URLs and on the command line.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Fate => "fate",
            Self::Casimir => "c0",
            Self::Start => "start",
        }
    }

    /// Parses a [`CloudColoring::name`].
    ///
    /// # Errors
    /// An unknown name, listing the known ones.
    pub fn parse(text: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|c| c.name() == text.trim())
            .ok_or_else(|| {
                format!(
                    "unknown colouring '{}' (use fate, c0 or start)",
                    super::values::shown(text)
                )
            })
    }
}

/// Which path the user wants.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeviceChoice {
    /// The GPU where the adapter computes, else the CPU.
    Auto,
    /// The CPU.
    Cpu,
}

impl DeviceChoice {
    /// The name in URLs.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Cpu => "cpu",
        }
    }

    /// Parses `auto`, `gpu` (the same as auto: the GPU where it can) or `cpu`.
    ///
    /// # Errors
    /// An unknown name.
    pub fn parse(text: &str) -> Result<Self, String> {
        match text.trim() {
            "auto" | "gpu" => Ok(Self::Auto),
            "cpu" => Ok(Self::Cpu),
            other => Err(format!(
                "unknown device '{}' (use auto, gpu or cpu)",
                super::values::shown(other)
            )),
        }
    }
}

/// Which path runs a cloud.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CloudPath {
    /// WGSL compute, f32.
    Gpu,
    /// The core's ensemble, f64.
    Cpu,
}

impl CloudPath {
    /// `"gpu"` or `"cpu"`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Gpu => "gpu",
            Self::Cpu => "cpu",
        }
    }
}

/// What the user asked for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CloudRequest {
    /// Particles (0: no cloud).
    pub n: usize,
    /// Where they start.
    pub seeding: Seeding,
    /// How they are coloured.
    pub coloring: CloudColoring,
    /// Which path.
    pub device: DeviceChoice,
}

impl Default for CloudRequest {
    fn default() -> Self {
        Self {
            n: 0,
            seeding: Seeding::Level,
            coloring: CloudColoring::Fate,
            device: DeviceChoice::Auto,
        }
    }
}

/// Parses a particle count: a whole number from 0 (no cloud) to [`MAX_CLOUD`].
///
/// # Errors
/// Not a whole number, or out of range.
pub fn parse_count(text: &str) -> Result<usize, String> {
    let value = super::values::number(text)?;
    if value.fract() != 0.0 || !(0.0..=MAX_CLOUD as f64).contains(&value) {
        return Err(format!(
            "'{}' must be a whole number of particles from 0 to {MAX_CLOUD}",
            super::values::shown(text)
        ));
    }
    Ok(value as usize)
}

/// Parses a seeding: `level` or `ball:R` (R the radius relative to |x₀|, in (0, 1]).
///
/// # Errors
/// Anything else.
pub fn parse_seeding(text: &str) -> Result<Seeding, String> {
    let text = text.trim();
    if text == "level" {
        return Ok(Seeding::Level);
    }
    if let Some(r) = text.strip_prefix("ball:") {
        let radius = super::values::positive(r)?;
        if radius <= 1.0 {
            return Ok(Seeding::Ball { radius });
        }
        return Err(format!(
            "ball radius {radius} is above 1 (it is relative to |x0|)"
        ));
    }
    Err(format!(
        "'{}' is not a seeding (use level or ball:R, e.g. ball:0.1)",
        super::values::shown(text)
    ))
}

/// Writes a seeding as [`parse_seeding`] reads it.
#[must_use]
pub fn seeding_name(seeding: Seeding) -> String {
    match seeding {
        Seeding::Level => "level".to_owned(),
        Seeding::Ball { radius } => format!("ball:{radius}"),
    }
}
