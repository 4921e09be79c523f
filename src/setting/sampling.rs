//! How a trajectory export is sampled: `N` rows per time unit of the model
//! (t = 0, 1/N, 2/N, … and the run's last time), or every accepted step of
//! the integrator (the trail as drawn). The same words in the link
//! (`samples=20`, `samples=steps`), in the page's `exportFile("csv", 20)`, in
//! `casimir simulate --rate 20|steps` and in the file's first line.

/// The most rows per time unit an export may ask for.
pub const MAX_RATE: u32 = 1000;

/// How an export samples the run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    /// `N` rows per time unit: at t = i/N, and at the run's last time.
    PerUnit(u32),
    /// Every step the integrator took and kept, from t = 0 (the trail as
    /// drawn; a fixed-step method's grid, an adaptive one's accepted steps).
    Steps,
}

impl Default for Sampling {
    /// One row per time unit (what `casimir simulate` prints by default).
    fn default() -> Self {
        Self::PerUnit(1)
    }
}

impl Sampling {
    /// Parses `N` (a whole number of rows per time unit, 1 to [`MAX_RATE`])
    /// or `steps`.
    ///
    /// # Errors
    /// Anything else, with what is accepted.
    pub fn parse(text: &str) -> Result<Self, String> {
        let t = text.trim();
        if t == "steps" {
            return Ok(Self::Steps);
        }
        match t.parse::<u32>() {
            Ok(n) if (1..=MAX_RATE).contains(&n) => Ok(Self::PerUnit(n)),
            _ => Err(format!(
                "'{}' is not a sampling: give the rows per time unit (a whole number from 1 to {MAX_RATE}) or 'steps' (every accepted step, as drawn)",
                crate::setting::values::shown(t)
            )),
        }
    }

    /// The value in links and on the command line: `20` or `steps`.
    #[must_use]
    pub fn name(self) -> String {
        match self {
            Self::PerUnit(n) => n.to_string(),
            Self::Steps => "steps".to_owned(),
        }
    }

    /// Said in words, for the file's first line and the panel.
    #[must_use]
    pub fn describe(self) -> String {
        match self {
            Self::PerUnit(1) => "1 row per time unit".to_owned(),
            Self::PerUnit(n) => format!("{n} rows per time unit"),
            Self::Steps => "every accepted step of the integrator (as drawn)".to_owned(),
        }
    }

    /// How many rows [`Sampling::times`] would give up to `t_end`, counted
    /// without building them (`None` for [`Sampling::Steps`]), so that a
    /// limit is checked before any memory is taken.
    #[must_use]
    pub fn rows(self, t_end: f64) -> Option<f64> {
        let Self::PerUnit(n) = self else { return None };
        let rate = f64::from(n);
        let count = (t_end.max(0.0) * rate + 1e-9).floor();
        let end_extra = if count / rate < t_end { 1.0 } else { 0.0 };
        Some(count + 1.0 + end_extra)
    }

    /// The sample times from 0 to `t_end` (with `t_end` itself last), or
    /// `None` for [`Sampling::Steps`], whose times are the integrator's.
    /// Callers check [`Sampling::rows`] against their limit first.
    #[must_use]
    pub fn times(self, t_end: f64) -> Option<Vec<f64>> {
        let Self::PerUnit(n) = self else { return None };
        let rate = f64::from(n);
        let count = (t_end.max(0.0) * rate + 1e-9).floor() as u64;
        let mut times: Vec<f64> = (0..=count).map(|i| i as f64 / rate).collect();
        if times.last().is_some_and(|&t| t < t_end) {
            times.push(t_end);
        }
        Some(times)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_and_steps_parse_and_round_trip() {
        for text in ["1", "20", "1000", "steps"] {
            let s = Sampling::parse(text).expect(text);
            assert_eq!(s.name(), text);
        }
        for bad in ["0", "1001", "-3", "2.5", "", "all", "NaN"] {
            let e = Sampling::parse(bad).expect_err(bad);
            assert!(e.contains("rows per time unit"), "{bad}: {e}");
        }
    }

    #[test]
    fn times_are_every_one_over_n_and_the_end() {
        assert_eq!(
            Sampling::PerUnit(1).times(3.0),
            Some(vec![0.0, 1.0, 2.0, 3.0])
        );
        let t = Sampling::PerUnit(10).times(3.05).expect("times");
        assert_eq!(t.len(), 32, "0, 0.1, …, 3.0 and 3.05");
        assert!((t[30] - 3.0).abs() < 1e-12);
        assert_eq!(t[31], 3.05);
        // 0.3 · 10 is 2.9999…: the row at t = 0.3 is still there.
        assert_eq!(Sampling::PerUnit(10).times(0.3).expect("times").len(), 4);
        assert_eq!(Sampling::PerUnit(4).times(0.0), Some(vec![0.0]));
        assert_eq!(Sampling::Steps.times(3.0), None);
        for (n, t) in [(1, 3.0), (10, 3.05), (10, 0.3), (4, 0.0), (7, 1.0 / 3.0)] {
            let s = Sampling::PerUnit(n);
            assert_eq!(
                s.rows(t),
                s.times(t).map(|v| v.len() as f64),
                "{n} per unit to {t}"
            );
        }
        assert_eq!(Sampling::PerUnit(1000).rows(1e6), Some(1e9 + 1.0));
    }
}
