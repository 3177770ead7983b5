//! `law = "npfg"`: PX4's nonlinear path following guidance.

use super::{LawConfig, ParamError};
use crate::law_catalog::{LawDoc, ParamDoc};
use crosswind_core::guidance::npfg::DEFAULT_MAX_TO_NOMINAL_AIRSPEED;
use crosswind_core::guidance::{HeadingReference, Npfg, NpfgParams, RegulationReference};
use serde::{Deserialize, Serialize};

/// Parameters of NPFG: the fields of core's [`NpfgParams`], each optional;
/// omitted values are PX4's defaults (`NpfgParams::default()`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NpfgSpec {
    pub label: Option<String>,
    pub period_s: Option<f64>,
    pub damping: Option<f64>,
    pub roll_time_constant_s: Option<f64>,
    pub period_safety_factor: Option<f64>,
    pub enable_period_lower_bound: Option<bool>,
    pub enable_period_upper_bound: Option<bool>,
    pub enable_min_ground_speed: Option<bool>,
    pub enable_track_keeping: Option<bool>,
    pub enable_wind_excess_regulation: Option<bool>,
    pub min_ground_speed_mps: Option<f64>,
    pub track_keeping_max_ground_speed_mps: Option<f64>,
    pub nominal_airspeed_mps: Option<f64>,
    pub max_airspeed_mps: Option<f64>,
    pub heading_reference: Option<HeadingReference>,
    pub regulation_reference: Option<RegulationReference>,
}

impl LawConfig for NpfgSpec {
    type Law = Npfg;

    fn label(&self) -> Option<&str> {
        self.label.as_deref()
    }

    fn build(&self, _band_m: f64) -> Result<Npfg, ParamError> {
        let d = NpfgParams::default();
        let p = NpfgParams {
            period_s: self.period_s.unwrap_or(d.period_s),
            damping: self.damping.unwrap_or(d.damping),
            roll_time_constant_s: self.roll_time_constant_s.unwrap_or(d.roll_time_constant_s),
            period_safety_factor: self.period_safety_factor.unwrap_or(d.period_safety_factor),
            enable_period_lower_bound: self.enable_period_lower_bound.unwrap_or(d.enable_period_lower_bound),
            enable_period_upper_bound: self.enable_period_upper_bound.unwrap_or(d.enable_period_upper_bound),
            enable_min_ground_speed: self.enable_min_ground_speed.unwrap_or(d.enable_min_ground_speed),
            enable_track_keeping: self.enable_track_keeping.unwrap_or(d.enable_track_keeping),
            enable_wind_excess_regulation: self.enable_wind_excess_regulation.unwrap_or(d.enable_wind_excess_regulation),
            min_ground_speed_mps: self.min_ground_speed_mps.unwrap_or(d.min_ground_speed_mps),
            track_keeping_max_ground_speed_mps: self
                .track_keeping_max_ground_speed_mps
                .unwrap_or(d.track_keeping_max_ground_speed_mps),
            nominal_airspeed_mps: self.nominal_airspeed_mps.or(d.nominal_airspeed_mps),
            max_airspeed_mps: self.max_airspeed_mps.or(d.max_airspeed_mps),
            heading_reference: self.heading_reference.unwrap_or(d.heading_reference),
            regulation_reference: self.regulation_reference.unwrap_or(d.regulation_reference),
        };
        Ok(Npfg::new(p)?)
    }

    fn doc() -> LawDoc {
        let np = NpfgParams::default();
        LawDoc {
            law: "",
            title: "Nonlinear path following guidance (PX4)",
            source: "PX4-Autopilot src/lib/npfg/npfg.cpp, npfg.hpp (T. Stastny)",
            law_equation: "bearing = look-ahead blend of normal and tangent; wind-aware air-velocity reference; u = feedback + curvature feed-forward",
            parameters: vec![
                ParamDoc::number("period_s", "s", np.period_s, "NPFG_PERIOD"),
                ParamDoc::number("damping", "", np.damping, "NPFG_DAMPING"),
                ParamDoc::number("roll_time_constant_s", "s", np.roll_time_constant_s, "NPFG_ROLL_TC (period bounds)"),
                ParamDoc::number("period_safety_factor", "", np.period_safety_factor, "NPFG_PERIOD_SF"),
                ParamDoc::flag("enable_period_lower_bound", np.enable_period_lower_bound, "NPFG_LB_PERIOD"),
                ParamDoc::flag("enable_period_upper_bound", np.enable_period_upper_bound, "NPFG_UB_PERIOD"),
                ParamDoc::flag("enable_min_ground_speed", np.enable_min_ground_speed, "NPFG_EN_MIN_GSP"),
                ParamDoc::flag("enable_track_keeping", np.enable_track_keeping, "NPFG_TRACK_KEEP"),
                ParamDoc::flag("enable_wind_excess_regulation", np.enable_wind_excess_regulation, "NPFG_WIND_REG"),
                ParamDoc::number("min_ground_speed_mps", "m/s", np.min_ground_speed_mps, "FW_GND_SPD_MIN"),
                ParamDoc::number(
                    "track_keeping_max_ground_speed_mps",
                    "m/s",
                    np.track_keeping_max_ground_speed_mps,
                    "NPFG_GSP_MAX_TK",
                ),
                ParamDoc::derived("nominal_airspeed_mps", "m/s", "vehicle airspeed", "V_nom"),
                ParamDoc::derived(
                    "max_airspeed_mps",
                    "m/s",
                    format!("V_nom*{DEFAULT_MAX_TO_NOMINAL_AIRSPEED:.4}"),
                    "V_max",
                ),
                ParamDoc::choice(
                    "heading_reference",
                    np.heading_reference,
                    "measured_airspeed or airspeed_reference (PX4 literal)",
                ),
                ParamDoc::choice("regulation_reference", np.regulation_reference, "into_wind or px4_literal"),
            ],
        }
    }
}
