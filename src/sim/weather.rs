//! Weather: rain, fog and wind, each an integer 0..=10 (the paper's x1, x2, x3), and three
//! classes for the experiments.

use crate::error::{Error, Result};
use rand::Rng;
use serde::{Deserialize, Serialize};

/// A weather; each component is in `0..=10`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Weather {
    /// Rain, 0..10.
    pub rain: u8,
    /// Fog, 0..10.
    pub fog: u8,
    /// Wind, 0..10.
    pub wind: u8,
}

impl Weather {
    /// Each component uniform in `0..=10`, independently.
    pub fn random(rng: &mut impl Rng) -> Self {
        Self {
            rain: rng.random_range(0..=10),
            fog: rng.random_range(0..=10),
            wind: rng.random_range(0..=10),
        }
    }

    /// Checks the range of each component.
    pub fn new(rain: i64, fog: i64, wind: i64) -> Result<Self> {
        let check = |name: &str, v: i64| {
            if (0..=10).contains(&v) {
                Ok(v as u8)
            } else {
                Err(Error::setting(
                    "weather",
                    format!("{name} must be an integer in 0..=10, got {v}"),
                ))
            }
        };
        Ok(Self {
            rain: check("rain", rain)?,
            fog: check("fog", fog)?,
            wind: check("wind", wind)?,
        })
    }

    /// Parses `R,F,W`.
    pub fn parse(text: &str) -> Result<Self> {
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        let bad = || {
            Error::setting(
                "weather",
                format!("must be RAIN,FOG,WIND integers in 0..=10, got '{text}'"),
            )
        };
        if parts.len() != 3 {
            return Err(bad());
        }
        let num = |s: &str| s.parse::<i64>().map_err(|_| bad());
        Self::new(num(parts[0])?, num(parts[1])?, num(parts[2])?)
    }
}

/// The experiments' weather classes. Each component is drawn uniformly from the class's range:
/// `fine` 0..=3, `moderate` 4..=6, `difficult` 7..=10. Any weather belongs to the class of its
/// worst component ([`WeatherClass::of`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WeatherClass {
    /// Every component 0-3.
    Fine,
    /// Every component 4-6.
    Moderate,
    /// Every component 7-10.
    Difficult,
}

impl WeatherClass {
    /// The three classes, mildest first.
    pub const ALL: [WeatherClass; 3] = [
        WeatherClass::Fine,
        WeatherClass::Moderate,
        WeatherClass::Difficult,
    ];

    /// The inclusive range of each component.
    pub fn range(self) -> (u8, u8) {
        match self {
            WeatherClass::Fine => (0, 3),
            WeatherClass::Moderate => (4, 6),
            WeatherClass::Difficult => (7, 10),
        }
    }

    /// `fine`, `moderate` or `difficult`.
    pub fn name(self) -> &'static str {
        match self {
            WeatherClass::Fine => "fine",
            WeatherClass::Moderate => "moderate",
            WeatherClass::Difficult => "difficult",
        }
    }

    /// The class named `text`, if any.
    pub fn parse(text: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == text)
    }

    /// The class of a weather: that of its worst component.
    pub fn of(w: Weather) -> Self {
        let worst = w.rain.max(w.fog).max(w.wind);
        Self::ALL
            .into_iter()
            .find(|c| worst <= c.range().1)
            .expect("components are at most 10")
    }

    /// A weather drawn uniformly within the class.
    pub fn sample(self, rng: &mut impl Rng) -> Weather {
        let (lo, hi) = self.range();
        Weather {
            rain: rng.random_range(lo..=hi),
            fog: rng.random_range(lo..=hi),
            wind: rng.random_range(lo..=hi),
        }
    }
}
