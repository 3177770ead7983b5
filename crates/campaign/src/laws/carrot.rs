//! `law = "carrot"`: carrot chasing (virtual target point pursuit).

use super::{LawConfig, ParamError};
use crate::law_catalog::{LawDoc, ParamDoc};
use crosswind_core::guidance::{Carrot, SpeedReference, carrot};
use serde::{Deserialize, Serialize};

/// Parameters of carrot chasing (Sujit, Saripalli & Sousa, ECC 2013, Algorithm 1).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CarrotSpec {
    pub label: Option<String>,
    pub delta_m: Option<f64>,
    pub lambda_rad: Option<f64>,
    pub kappa_per_s: Option<f64>,
    pub speed_reference: Option<SpeedReference>,
}

impl LawConfig for CarrotSpec {
    type Law = Carrot;

    fn label(&self) -> Option<&str> {
        self.label.as_deref()
    }

    fn build(&self, _band_m: f64) -> Result<Carrot, ParamError> {
        Ok(Carrot::new(
            self.delta_m.unwrap_or(carrot::DEFAULT_DELTA_M),
            self.lambda_rad.unwrap_or(carrot::DEFAULT_LAMBDA_RAD),
            self.kappa_per_s.unwrap_or(carrot::DEFAULT_KAPPA_PER_S),
            self.speed_reference.unwrap_or_default(),
        )?)
    }

    fn doc() -> LawDoc {
        LawDoc {
            law: "",
            title: "Carrot chasing",
            source: "Sujit, Saripalli & Sousa, ECC 2013, Algorithm 1 and its loiter variant (misprints corrected: \
                     see crosswind-core guidance/carrot.rs)",
            law_equation: "u = V*kappa*wrap(psi_d - chi), psi_d towards the virtual target",
            parameters: vec![
                ParamDoc::number("delta_m", "m", carrot::DEFAULT_DELTA_M, "line look-ahead of the target"),
                ParamDoc::number("lambda_rad", "rad", carrot::DEFAULT_LAMBDA_RAD, "orbit lead angle"),
                ParamDoc::number("kappa_per_s", "1/s", carrot::DEFAULT_KAPPA_PER_S, "heading-error gain"),
                ParamDoc::choice(
                    "speed_reference",
                    SpeedReference::default(),
                    "ground (V_g, course) or air (V_a, heading)",
                ),
            ],
        }
    }
}
