//! `crosswind laws`: every law with its parameters, units, defaults and source.
//!
//! Defaults are read from the core crate's constants, so this listing cannot
//! drift from what a campaign actually runs.

use crosswind_core::guidance::{aogl, carrot, l1, nlgl, npfg, plos, vector_field};
use serde::Serialize;
use std::fmt::Write as _;

#[derive(Debug, Clone, Serialize)]
pub struct ParamDoc {
    pub key: &'static str,
    pub unit: &'static str,
    pub default: String,
    pub meaning: &'static str,
}

#[derive(Debug, Clone, Serialize)]
pub struct LawDoc {
    /// Value of `law = "..."` in a campaign file.
    pub law: &'static str,
    pub title: &'static str,
    pub source: &'static str,
    pub law_equation: &'static str,
    pub parameters: Vec<ParamDoc>,
}

fn p(key: &'static str, unit: &'static str, default: impl ToString, meaning: &'static str) -> ParamDoc {
    ParamDoc { key, unit, default: default.to_string(), meaning }
}

const LABEL: &str = "name of the law in tables (default: the law's name)";

/// The catalogue, in the order `crosswind laws` prints it.
pub fn catalog() -> Vec<LawDoc> {
    let np = npfg::NpfgParams::default();
    vec![
        LawDoc {
            law: "aogl",
            title: "Adaptive optimal guidance law (adaptive LQR)",
            source: "Ratnoo, Sujit & Kothari, IFAC WC 2011, eqs. (27)-(29), (36)",
            law_equation: "u = -[q1*d + sqrt(2*q1 + q2^2)*d_dot], q1^2 = |d_b/(d_b - d)|",
            parameters: vec![
                p("label", "", "aogl", LABEL),
                p("band_m", "m", "campaign band_m", "error band d_b"),
                p("q2", "", aogl::DEFAULT_Q2, "weight q2 (Q22 = q2^2)"),
                p("q11_form", "", "ratnoo2011", "ratnoo2011 (paper), symmetric or symmetric_squared (deviations)"),
                p("q11_max", "", aogl::DEFAULT_Q11_MAX, "cap on q1^2 at the singular d = d_b"),
            ],
        },
        LawDoc {
            law: "nlgl",
            title: "Nonlinear guidance law",
            source: "Park, Deyst & How, JGCD 30(6) 2007, eq. (1)",
            law_equation: "u = 2*V^2/L1 * sin(eta), reference point = forward L1-circle intersection",
            parameters: vec![
                p("label", "", "nlgl", LABEL),
                p("l1_m", "m", nlgl::DEFAULT_L1_M, "look-ahead distance L1"),
                p("speed_reference", "", "ground", "ground (V_g, course; Park) or air (V_a, heading)"),
            ],
        },
        LawDoc {
            law: "lqr",
            title: "Fixed-gain LQR on the double-integrator error model",
            source: "Ratnoo et al. 2011 eqs. (12), (19)-(21); gains from the CARE solver",
            law_equation: "u = -(k_d*d + k_v*d_dot), K = R^-1 B^T P",
            parameters: vec![
                p("label", "", "lqr", LABEL),
                p("q11", "", 1.0, "weight on d^2"),
                p("q22", "", 1.0, "weight on d_dot^2 (survey: 5 on lines, 10 on orbits)"),
                p("r", "", 1.0, "weight on u^2"),
            ],
        },
        LawDoc {
            law: "carrot",
            title: "Carrot chasing",
            source: "Sujit, Saripalli & Sousa, ECC 2013, Algorithm 1 (misprints fixed, paper.md §7 item 15)",
            law_equation: "u = V*kappa*wrap(psi_d - chi), psi_d towards the virtual target",
            parameters: vec![
                p("label", "", "carrot", LABEL),
                p("delta_m", "m", carrot::DEFAULT_DELTA_M, "line look-ahead of the target"),
                p("lambda_rad", "rad", carrot::DEFAULT_LAMBDA_RAD, "orbit lead angle"),
                p("kappa_per_s", "1/s", carrot::DEFAULT_KAPPA_PER_S, "heading-error gain"),
                p("speed_reference", "", "ground", "ground (V_g, course) or air (V_a, heading)"),
            ],
        },
        LawDoc {
            law: "plos",
            title: "Pure pursuit + line of sight (reconstruction)",
            source: "ECC 2013 after Kothari et al.; reconstructed per paper.md §7 item 14",
            law_equation: "u = V*(k1*wrap(theta_d - chi) - k2*d)",
            parameters: vec![
                p("label", "", "plos", LABEL),
                p("line_k1_per_s", "1/s", plos::DEFAULT_LINE_K1_PER_S, "pursuit gain on lines"),
                p("line_k2_per_m_s", "rad/(s*m)", plos::DEFAULT_LINE_K2_PER_M_S, "LOS gain on lines"),
                p("orbit_k1_per_s", "1/s", plos::DEFAULT_ORBIT_K1_PER_S, "pursuit gain on orbits"),
                p("orbit_k2_per_m_s", "rad/(s*m)", plos::DEFAULT_ORBIT_K2_PER_M_S, "LOS gain on orbits"),
                p("pursuit_m", "m", plos::DEFAULT_PURSUIT_M, "pursuit point ahead on a line"),
                p("speed_reference", "", "ground", "ground or air"),
            ],
        },
        LawDoc {
            law: "vector_field",
            title: "Vector field with course hold",
            source: "Beard & McLain, Small Unmanned Aircraft, ch. 10 (laws.md §5)",
            law_equation: "chi_c = chi_q - chi_inf*(2/pi)*atan(k_path*d); u = V_g*k_chi*wrap(chi_c - chi) + u_ff",
            parameters: vec![
                p("label", "", "vector_field", LABEL),
                p(
                    "chi_inf_deg",
                    "deg",
                    vector_field::DEFAULT_CHI_INF_RAD.to_degrees(),
                    "approach course at large error",
                ),
                p("k_path_per_m", "1/m", vector_field::DEFAULT_K_PATH_PER_M, "line transition gain"),
                p("k_orbit", "", vector_field::DEFAULT_K_ORBIT, "orbit transition gain"),
                p("k_chi_per_s", "1/s", vector_field::DEFAULT_K_CHI_PER_S, "course-loop gain"),
            ],
        },
        LawDoc {
            law: "l1",
            title: "L1 controller (PX4 ECL / ArduPilot)",
            source: "PX4-Autopilot src/lib/l1/ECL_L1_Pos_Controller.cpp; ardupilot libraries/AP_L1_Control/AP_L1_Control.cpp",
            law_equation: "L1 = zeta*T*V_g/pi, u = (4*pi*zeta/T)*V_g*sin(eta); loiter: PD + centripetal",
            parameters: vec![
                p("label", "", "l1_px4 / l1_ardupilot", LABEL),
                p("preset", "", "px4", "px4 or ardupilot"),
                p(
                    "period_s",
                    "s",
                    format!("{} (px4), {} (ardupilot)", l1::PX4_PERIOD_S, l1::ARDUPILOT_PERIOD_S),
                    "L1 period T",
                ),
                p(
                    "damping",
                    "",
                    format!("{} (px4), {} (ardupilot)", l1::PX4_DAMPING, l1::ARDUPILOT_DAMPING),
                    "L1 damping zeta",
                ),
                p(
                    "xtrack_i_gain",
                    "1/s",
                    format!("0 (px4), {} (ardupilot)", l1::ARDUPILOT_XTRACK_I_GAIN),
                    "cross-track integrator gain",
                ),
                p("air_velocity_fallback", "", false, "PX4 get_nav_speed_2d fallback"),
                p("moving_forwards_fallback", "", false, "ArduPilot moving-forwards fallback (lines)"),
            ],
        },
        LawDoc {
            law: "npfg",
            title: "Nonlinear path following guidance (PX4)",
            source: "PX4-Autopilot src/lib/npfg/npfg.cpp, npfg.hpp (T. Stastny)",
            law_equation: "bearing = look-ahead blend of normal and tangent; wind-aware air-velocity reference; u = feedback + curvature feed-forward",
            parameters: vec![
                p("label", "", "npfg", LABEL),
                p("period_s", "s", np.period_s, "NPFG_PERIOD"),
                p("damping", "", np.damping, "NPFG_DAMPING"),
                p("roll_time_constant_s", "s", np.roll_time_constant_s, "NPFG_ROLL_TC (period bounds)"),
                p("period_safety_factor", "", np.period_safety_factor, "NPFG_PERIOD_SF"),
                p("enable_period_lower_bound", "", np.enable_period_lower_bound, "NPFG_LB_PERIOD"),
                p("enable_period_upper_bound", "", np.enable_period_upper_bound, "NPFG_UB_PERIOD"),
                p("enable_min_ground_speed", "", np.enable_min_ground_speed, "NPFG_EN_MIN_GSP"),
                p("enable_track_keeping", "", np.enable_track_keeping, "NPFG_TRACK_KEEP"),
                p("enable_wind_excess_regulation", "", np.enable_wind_excess_regulation, "NPFG_WIND_REG"),
                p("min_ground_speed_mps", "m/s", np.min_ground_speed_mps, "FW_GND_SPD_MIN"),
                p(
                    "track_keeping_max_ground_speed_mps",
                    "m/s",
                    np.track_keeping_max_ground_speed_mps,
                    "NPFG_GSP_MAX_TK",
                ),
                p("nominal_airspeed_mps", "m/s", "vehicle airspeed", "V_nom"),
                p("max_airspeed_mps", "m/s", "V_nom*20/15", "V_max"),
                p(
                    "heading_reference",
                    "",
                    "measured_airspeed",
                    "measured_airspeed or airspeed_reference (PX4 literal)",
                ),
                p("regulation_reference", "", "into_wind", "into_wind or px4_literal"),
            ],
        },
    ]
}

/// One block per law, for people.
pub fn format_text(docs: &[LawDoc]) -> String {
    let mut out = String::new();
    for d in docs {
        let _ = writeln!(out, "{} — {}", d.law, d.title);
        let _ = writeln!(out, "  source:   {}", d.source);
        let _ = writeln!(out, "  law:      {}", d.law_equation);
        let _ = writeln!(out, "  parameters:");
        for p in &d.parameters {
            let unit = if p.unit.is_empty() { String::new() } else { format!(" [{}]", p.unit) };
            let _ = writeln!(out, "    {:<36} default {:<24} {}", format!("{}{unit}", p.key), p.default, p.meaning);
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laws::LawSpec;

    #[test]
    fn every_registered_law_is_documented_and_builds_from_its_name() {
        let docs = catalog();
        for d in &docs {
            // A table with only `law = NAME` must parse and build with defaults.
            let spec: LawSpec = toml::from_str(&format!("law = \"{}\"", d.law)).unwrap();
            assert_eq!(spec.kind(), d.law);
            spec.build(4.0).unwrap();
            // Every documented key is a key the parser accepts: with some value
            // of a fitting type the table is not rejected as an unknown field.
            for p in &d.parameters {
                let candidates = [
                    "1.0",
                    "true",
                    "\"x\"",
                    "\"px4\"",
                    "\"ground\"",
                    "\"ratnoo2011\"",
                    "\"measured_airspeed\"",
                    "\"into_wind\"",
                ];
                let accepted = candidates
                    .iter()
                    .any(|v| toml::from_str::<LawSpec>(&format!("law = \"{}\"\n{} = {}", d.law, p.key, v)).is_ok());
                assert!(accepted, "{}: documented key {} is not accepted", d.law, p.key);
            }
            // And an undocumented one is refused.
            assert!(toml::from_str::<LawSpec>(&format!("law = \"{}\"\nnot_a_key = 1.0", d.law)).is_err());
        }
        assert_eq!(docs.len(), 8);
    }
}
