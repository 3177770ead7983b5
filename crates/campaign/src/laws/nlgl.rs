//! `law = "nlgl"`: Park, Deyst & How's nonlinear guidance law.

use super::{LawConfig, ParamError};
use crate::law_catalog::{LawDoc, ParamDoc};
use crosswind_core::guidance::{Nlgl, SpeedReference, nlgl};
use serde::{Deserialize, Serialize};

/// Parameters of NLGL (Park, Deyst & How 2007, eq. 1).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NlglSpec {
    pub label: Option<String>,
    pub l1_m: Option<f64>,
    pub speed_reference: Option<SpeedReference>,
}

impl LawConfig for NlglSpec {
    type Law = Nlgl;

    fn label(&self) -> Option<&str> {
        self.label.as_deref()
    }

    fn build(&self, _band_m: f64) -> Result<Nlgl, ParamError> {
        Ok(Nlgl::new(self.l1_m.unwrap_or(nlgl::DEFAULT_L1_M), self.speed_reference.unwrap_or_default())?)
    }

    fn doc() -> LawDoc {
        LawDoc {
            law: "",
            title: "Nonlinear guidance law",
            source: "Park, Deyst & How, JGCD 30(6) 2007, eq. (1)",
            law_equation: "u = 2*V^2/L1 * sin(eta), reference point = forward L1-circle intersection",
            parameters: vec![
                ParamDoc::number("l1_m", "m", nlgl::DEFAULT_L1_M, "look-ahead distance L1"),
                ParamDoc::choice(
                    "speed_reference",
                    SpeedReference::default(),
                    "ground (V_g, course; Park) or air (V_a, heading)",
                ),
            ],
        }
    }
}
