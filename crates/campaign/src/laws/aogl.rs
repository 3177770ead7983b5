//! `law = "aogl"`: the seed paper's adaptive optimal guidance law.

use super::{LawConfig, ParamError};
use crate::law_catalog::{LawDoc, ParamDoc};
use crosswind_core::guidance::{Aogl, Q11Form, aogl};
use serde::{Deserialize, Serialize};

/// Parameters of AOGL (Ratnoo, Sujit & Kothari 2011, eq. 29). Omitted values take the paper's.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AoglSpec {
    pub label: Option<String>,
    /// Error band d_b, m; defaults to the campaign's `band_m`.
    pub band_m: Option<f64>,
    pub q2: Option<f64>,
    pub q11_form: Option<Q11Form>,
    pub q11_max: Option<f64>,
}

impl LawConfig for AoglSpec {
    type Law = Aogl;

    fn label(&self) -> Option<&str> {
        self.label.as_deref()
    }

    fn build(&self, band_m: f64) -> Result<Aogl, ParamError> {
        let a = Aogl::new(
            self.band_m.unwrap_or(band_m),
            self.q2.unwrap_or(aogl::DEFAULT_Q2),
            self.q11_form.unwrap_or_default(),
        )?;
        Ok(a.with_q11_max(self.q11_max.unwrap_or(aogl::DEFAULT_Q11_MAX))?)
    }

    fn doc() -> LawDoc {
        LawDoc {
            law: "",
            title: "Adaptive optimal guidance law (adaptive LQR)",
            source: "Ratnoo, Sujit & Kothari, IFAC WC 2011, eqs. (27)-(29), (36)",
            law_equation: "u = -[q1*d + sqrt(2*q1 + q2^2)*d_dot], q1^2 = |d_b/(d_b - d)|",
            parameters: vec![
                ParamDoc::derived("band_m", "m", "campaign band_m", "error band d_b"),
                ParamDoc::number("q2", "", aogl::DEFAULT_Q2, "weight q2 (Q22 = q2^2)"),
                ParamDoc::choice(
                    "q11_form",
                    Q11Form::default(),
                    "ratnoo2011 (paper), symmetric or symmetric_squared (deviations)",
                ),
                ParamDoc::number("q11_max", "", aogl::DEFAULT_Q11_MAX, "cap on q1^2 at the singular d = d_b"),
            ],
        }
    }
}
