//! `law = "l1"`: the L1 controller of PX4 ECL and ArduPilot.

use super::{LawConfig, ParamError};
use crate::law_catalog::{LawDoc, ParamDoc};
use crosswind_core::guidance::{L1, L1Preset, l1};
use serde::{Deserialize, Serialize};

/// Parameters of the L1 controller; `preset` picks the autopilot's defaults.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct L1Spec {
    pub label: Option<String>,
    pub preset: Option<L1Preset>,
    pub period_s: Option<f64>,
    pub damping: Option<f64>,
    pub xtrack_i_gain: Option<f64>,
    pub air_velocity_fallback: Option<bool>,
    pub moving_forwards_fallback: Option<bool>,
}

impl LawConfig for L1Spec {
    type Law = L1;

    fn label(&self) -> Option<&str> {
        self.label.as_deref()
    }

    fn build(&self, _band_m: f64) -> Result<L1, ParamError> {
        let mut l = L1::new(self.preset.unwrap_or_default(), self.period_s, self.damping)?;
        if let Some(g) = self.xtrack_i_gain {
            l = l.with_xtrack_i_gain(g)?;
        }
        Ok(l.with_air_velocity_fallback(self.air_velocity_fallback.unwrap_or(false))
            .with_moving_forwards_fallback(self.moving_forwards_fallback.unwrap_or(false)))
    }

    fn doc() -> LawDoc {
        LawDoc {
            law: "",
            title: "L1 controller (PX4 ECL / ArduPilot)",
            source: "PX4-Autopilot src/lib/l1/ECL_L1_Pos_Controller.cpp; ardupilot libraries/AP_L1_Control/AP_L1_Control.cpp",
            law_equation: "L1 = zeta*T*V_g/pi, u = (4*pi*zeta/T)*V_g*sin(eta); loiter: PD + centripetal",
            parameters: vec![
                ParamDoc::choice("preset", L1Preset::default(), "px4 or ardupilot"),
                ParamDoc::derived(
                    "period_s",
                    "s",
                    format!("{} (px4), {} (ardupilot)", l1::PX4_PERIOD_S, l1::ARDUPILOT_PERIOD_S),
                    "L1 period T",
                ),
                ParamDoc::derived(
                    "damping",
                    "",
                    format!("{} (px4), {} (ardupilot)", l1::PX4_DAMPING, l1::ARDUPILOT_DAMPING),
                    "L1 damping zeta",
                ),
                ParamDoc::derived(
                    "xtrack_i_gain",
                    "1/s",
                    format!("0 (px4), {} (ardupilot)", l1::ARDUPILOT_XTRACK_I_GAIN),
                    "cross-track integrator gain",
                ),
                ParamDoc::flag("air_velocity_fallback", false, "PX4 get_nav_speed_2d fallback"),
                ParamDoc::flag("moving_forwards_fallback", false, "ArduPilot moving-forwards fallback (lines)"),
            ],
        }
    }
}
