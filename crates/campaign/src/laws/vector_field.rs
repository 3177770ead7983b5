//! `law = "vector_field"`: Beard & McLain's vector field with a course loop.

use super::{LawConfig, ParamError};
use crate::law_catalog::{LawDoc, ParamDoc};
use crosswind_core::guidance::{VectorField, vector_field};
use serde::{Deserialize, Serialize};

/// Parameters of the vector field (Beard & McLain, *Small Unmanned Aircraft*, ch. 10).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VectorFieldSpec {
    pub label: Option<String>,
    pub chi_inf_rad: Option<f64>,
    /// The key's name before it agreed with core's parameter; refused with
    /// a message naming the new key.
    #[serde(default, skip_serializing)]
    pub chi_inf_deg: Option<f64>,
    pub k_path_per_m: Option<f64>,
    pub k_orbit: Option<f64>,
    pub k_chi_per_s: Option<f64>,
}

impl LawConfig for VectorFieldSpec {
    type Law = VectorField;

    fn label(&self) -> Option<&str> {
        self.label.as_deref()
    }

    const RENAMED: &'static [(&'static str, &'static str)] = &[("chi_inf_deg", "chi_inf_rad")];

    fn build(&self, _band_m: f64) -> Result<VectorField, ParamError> {
        if let Some(deg) = self.chi_inf_deg {
            return Err(ParamError {
                key: "chi_inf_deg",
                message: format!(
                    "renamed to `chi_inf_rad` (radians, the name of the law's parameter): write chi_inf_rad = {}",
                    deg.to_radians()
                ),
            });
        }
        Ok(VectorField::new(
            self.chi_inf_rad.unwrap_or(vector_field::DEFAULT_CHI_INF_RAD),
            self.k_path_per_m.unwrap_or(vector_field::DEFAULT_K_PATH_PER_M),
            self.k_orbit.unwrap_or(vector_field::DEFAULT_K_ORBIT),
            self.k_chi_per_s.unwrap_or(vector_field::DEFAULT_K_CHI_PER_S),
        )?)
    }

    fn doc() -> LawDoc {
        LawDoc {
            law: "",
            title: "Vector field with course hold",
            source: "Beard & McLain, Small Unmanned Aircraft: Theory and Practice (Princeton UP 2012), ch. 10 \
                     (straight-line and orbit fields) and ch. 6 (course hold)",
            law_equation: "chi_c = chi_q - chi_inf*(2/pi)*atan(k_path*d); u = V_g*k_chi*wrap(chi_c - chi) + u_ff",
            parameters: vec![
                ParamDoc::number(
                    "chi_inf_rad",
                    "rad",
                    vector_field::DEFAULT_CHI_INF_RAD,
                    "approach course at large error (pi/3 = 60 deg)",
                ),
                ParamDoc::number("k_path_per_m", "1/m", vector_field::DEFAULT_K_PATH_PER_M, "line transition gain"),
                ParamDoc::number("k_orbit", "", vector_field::DEFAULT_K_ORBIT, "orbit transition gain"),
                ParamDoc::number("k_chi_per_s", "1/s", vector_field::DEFAULT_K_CHI_PER_S, "course-loop gain"),
            ],
        }
    }
}
