//! `law = "lqr"`: fixed-gain LQR on the seed paper's error model.

use super::{LawConfig, ParamError};
use crate::law_catalog::{LawDoc, ParamDoc};
use crosswind_core::guidance::Lqr;
use crosswind_core::guidance::lqr::{self, LqrError};
use serde::{Deserialize, Serialize};

/// Parameters of the fixed-gain LQR (weights of Ratnoo et al. 2011 eqs. 12-14).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LqrSpec {
    pub label: Option<String>,
    pub q11: Option<f64>,
    pub q22: Option<f64>,
    pub r: Option<f64>,
}

impl LawConfig for LqrSpec {
    type Law = Lqr;

    fn label(&self) -> Option<&str> {
        self.label.as_deref()
    }

    fn build(&self, _band_m: f64) -> Result<Lqr, ParamError> {
        Lqr::new(
            self.q11.unwrap_or(lqr::DEFAULT_Q11),
            self.q22.unwrap_or(lqr::DEFAULT_Q22),
            self.r.unwrap_or(lqr::DEFAULT_R),
        )
        .map_err(|e| match e {
            LqrError::Parameter(p) => p.into(),
            // Valid weights always have a stabilising solution; should the
            // solver still fail, the state weight is what to change.
            LqrError::Riccati(r) => ParamError { key: "q11", message: r.to_string() },
        })
    }

    fn doc() -> LawDoc {
        LawDoc {
            law: "",
            title: "Fixed-gain LQR on the double-integrator error model",
            source: "Ratnoo et al. 2011 eqs. (12), (19)-(21); gains from the CARE solver",
            law_equation: "u = -(k_d*d + k_v*d_dot), K = R^-1 B^T P",
            parameters: vec![
                ParamDoc::number("q11", "", lqr::DEFAULT_Q11, "weight on d^2"),
                ParamDoc::number(
                    "q22",
                    "",
                    lqr::DEFAULT_Q22,
                    "weight on d_dot^2 (ECC 2013 Table I: 5 on lines, 10 on orbits)",
                ),
                ParamDoc::number("r", "", lqr::DEFAULT_R, "weight on u^2"),
            ],
        }
    }
}
