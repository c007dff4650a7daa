//! Length units a data file may declare. Everything inside the library is SI.

use serde::{Deserialize, Serialize};

/// The length unit a world or camera file is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Inches (the Spanagel model of the thesis).
    Inch,
    /// Centimetres.
    Cm,
    /// Metres.
    M,
}

impl Units {
    /// Metres per one unit.
    pub fn metres(self) -> f64 {
        match self {
            Units::Inch => 0.0254,
            Units::Cm => 0.01,
            Units::M => 1.0,
        }
    }

    /// The unit's short name as written in files (`inch`, `cm`, `m`).
    pub fn name(self) -> &'static str {
        match self {
            Units::Inch => "inch",
            Units::Cm => "cm",
            Units::M => "m",
        }
    }

    /// Convert `value` from `self` into `to`.
    pub fn convert(self, value: f64, to: Units) -> f64 {
        value * self.metres() / to.metres()
    }
}

impl std::str::FromStr for Units {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "inch" | "in" => Ok(Units::Inch),
            "cm" => Ok(Units::Cm),
            "m" => Ok(Units::M),
            other => Err(format!("unknown unit `{other}` (expected inch, cm or m)")),
        }
    }
}

impl std::fmt::Display for Units {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
