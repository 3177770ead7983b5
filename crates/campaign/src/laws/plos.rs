//! `law = "plos"`: pure pursuit + line of sight.

use super::{LawConfig, ParamError};
use crate::law_catalog::{LawDoc, ParamDoc};
use crosswind_core::guidance::{Plos, PlosGains, SpeedReference, plos};
use serde::{Deserialize, Serialize};

/// Parameters of PLOS (ECC 2013 Table I gains; a reconstruction of the law).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlosSpec {
    pub label: Option<String>,
    pub line_k1_per_s: Option<f64>,
    pub line_k2_per_m_s: Option<f64>,
    pub orbit_k1_per_s: Option<f64>,
    pub orbit_k2_per_m_s: Option<f64>,
    pub pursuit_m: Option<f64>,
    pub speed_reference: Option<SpeedReference>,
}

impl LawConfig for PlosSpec {
    type Law = Plos;

    fn label(&self) -> Option<&str> {
        self.label.as_deref()
    }

    fn build(&self, _band_m: f64) -> Result<Plos, ParamError> {
        Ok(Plos::new(
            PlosGains {
                k1_per_s: self.line_k1_per_s.unwrap_or(plos::DEFAULT_LINE_K1_PER_S),
                k2_per_m_s: self.line_k2_per_m_s.unwrap_or(plos::DEFAULT_LINE_K2_PER_M_S),
            },
            PlosGains {
                k1_per_s: self.orbit_k1_per_s.unwrap_or(plos::DEFAULT_ORBIT_K1_PER_S),
                k2_per_m_s: self.orbit_k2_per_m_s.unwrap_or(plos::DEFAULT_ORBIT_K2_PER_M_S),
            },
            self.pursuit_m.unwrap_or(plos::DEFAULT_PURSUIT_M),
            self.speed_reference.unwrap_or_default(),
        )?)
    }

    fn doc() -> LawDoc {
        LawDoc {
            law: "",
            title: "Pure pursuit + line of sight (reconstruction)",
            source: "Sujit, Saripalli & Sousa, ECC 2013, after Kothari et al.; the printed law read as a turn rate \
                     (see crosswind-core guidance/plos.rs)",
            law_equation: "u = V*(k1*wrap(theta_d - chi) - k2*d)",
            parameters: vec![
                ParamDoc::number("line_k1_per_s", "1/s", plos::DEFAULT_LINE_K1_PER_S, "pursuit gain on lines"),
                ParamDoc::number("line_k2_per_m_s", "rad/(s*m)", plos::DEFAULT_LINE_K2_PER_M_S, "LOS gain on lines"),
                ParamDoc::number("orbit_k1_per_s", "1/s", plos::DEFAULT_ORBIT_K1_PER_S, "pursuit gain on orbits"),
                ParamDoc::number(
                    "orbit_k2_per_m_s",
                    "rad/(s*m)",
                    plos::DEFAULT_ORBIT_K2_PER_M_S,
                    "LOS gain on orbits",
                ),
                ParamDoc::number("pursuit_m", "m", plos::DEFAULT_PURSUIT_M, "pursuit point ahead on a line"),
                ParamDoc::choice("speed_reference", SpeedReference::default(), "ground or air"),
            ],
        }
    }
}
