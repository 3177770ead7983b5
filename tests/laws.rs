//! End-to-end: `crosswind laws` lists every registered law with its keys and
//! defaults, as text and as JSON, and the defaults are core's constants.

mod common;

use common::*;
use crosswind_campaign::laws::LAW_NAMES;
use crosswind_core::guidance::{aogl, carrot, lqr, nlgl, npfg, plos, vector_field};

/// (law, key, core's default): read from core's constants here, not from the
/// catalogue, so a catalogue that printed another number fails.
fn core_defaults() -> Vec<(&'static str, &'static str, f64)> {
    vec![
        ("aogl", "q2", aogl::DEFAULT_Q2),
        ("aogl", "q11_max", aogl::DEFAULT_Q11_MAX),
        ("nlgl", "l1_m", nlgl::DEFAULT_L1_M),
        ("lqr", "q11", lqr::DEFAULT_Q11),
        ("lqr", "q22", lqr::DEFAULT_Q22),
        ("lqr", "r", lqr::DEFAULT_R),
        ("carrot", "delta_m", carrot::DEFAULT_DELTA_M),
        ("carrot", "lambda_rad", carrot::DEFAULT_LAMBDA_RAD),
        ("carrot", "kappa_per_s", carrot::DEFAULT_KAPPA_PER_S),
        ("plos", "line_k1_per_s", plos::DEFAULT_LINE_K1_PER_S),
        ("plos", "line_k2_per_m_s", plos::DEFAULT_LINE_K2_PER_M_S),
        ("plos", "orbit_k1_per_s", plos::DEFAULT_ORBIT_K1_PER_S),
        ("plos", "orbit_k2_per_m_s", plos::DEFAULT_ORBIT_K2_PER_M_S),
        ("plos", "pursuit_m", plos::DEFAULT_PURSUIT_M),
        ("vector_field", "chi_inf_rad", vector_field::DEFAULT_CHI_INF_RAD),
        ("vector_field", "k_path_per_m", vector_field::DEFAULT_K_PATH_PER_M),
        ("vector_field", "k_orbit", vector_field::DEFAULT_K_ORBIT),
        ("vector_field", "k_chi_per_s", vector_field::DEFAULT_K_CHI_PER_S),
        ("npfg", "period_s", npfg::DEFAULT_PERIOD_S),
        ("npfg", "damping", npfg::DEFAULT_DAMPING),
        ("npfg", "roll_time_constant_s", npfg::DEFAULT_ROLL_TIME_CONSTANT_S),
        ("npfg", "period_safety_factor", npfg::DEFAULT_PERIOD_SAFETY_FACTOR),
        ("npfg", "min_ground_speed_mps", npfg::DEFAULT_MIN_GROUND_SPEED_MPS),
        ("npfg", "track_keeping_max_ground_speed_mps", npfg::DEFAULT_TRACK_KEEPING_MAX_GROUND_SPEED_MPS),
    ]
}

#[test]
fn json_lists_every_law_with_cores_defaults() {
    let o = crosswind(&["laws", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("crosswind laws --json is JSON");
    let laws = v.as_array().expect("an array of laws");
    let names: Vec<&str> = laws.iter().map(|l| l["law"].as_str().unwrap()).collect();
    assert_eq!(names, LAW_NAMES, "every registered law, once, in registry order");
    for l in laws {
        let name = l["law"].as_str().unwrap();
        for field in ["title", "source", "law_equation"] {
            assert!(!l[field].as_str().unwrap_or_default().is_empty(), "{name}: empty {field}");
        }
        let params = l["parameters"].as_array().unwrap();
        assert_eq!(params[0]["key"], "label", "{name}: label first");
        for p in params {
            for field in ["key", "unit", "default", "meaning"] {
                assert!(p[field].is_string(), "{name}: parameter {p} lacks {field}");
            }
        }
    }
    let default_of = |law: &str, key: &str| -> String {
        let l = laws.iter().find(|l| l["law"] == law).unwrap();
        let p = l["parameters"].as_array().unwrap().iter().find(|p| p["key"] == key);
        p.unwrap_or_else(|| panic!("{law}: no key {key}"))["default"].as_str().unwrap().to_string()
    };
    for (law, key, value) in core_defaults() {
        let shown: f64 = default_of(law, key).parse().unwrap_or_else(|e| panic!("{law}.{key}: {e}"));
        assert_eq!(shown, value, "{law}.{key}: listed {shown}, core's default {value}");
    }
    assert_eq!(default_of("nlgl", "speed_reference"), "ground");
    assert_eq!(default_of("l1", "label"), "l1_px4");
}

#[test]
fn text_has_a_block_per_law_with_every_key() {
    let o = crosswind(&["laws"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    let json: serde_json::Value = serde_json::from_str(&stdout(&crosswind(&["laws", "--json"]))).unwrap();
    let blocks: Vec<&str> = text.split("\n\n").filter(|b| !b.trim().is_empty()).collect();
    assert_eq!(blocks.len(), LAW_NAMES.len(), "{text}");
    for (block, (name, l)) in blocks.iter().zip(LAW_NAMES.iter().zip(json.as_array().unwrap())) {
        assert!(block.starts_with(&format!("{name} — ")), "block for {name}: {block}");
        for p in l["parameters"].as_array().unwrap() {
            let (key, default) = (p["key"].as_str().unwrap(), p["default"].as_str().unwrap());
            let line = block.lines().find(|line| line.trim_start().starts_with(&format!("{key} ")));
            let line = line.unwrap_or_else(|| panic!("{name}: no line for {key}"));
            assert!(line.contains(&format!("default {default}")), "{name}.{key}: {line}");
        }
    }
    for (law, key, value) in core_defaults() {
        let block = blocks.iter().find(|b| b.starts_with(&format!("{law} — "))).unwrap();
        let line = block.lines().find(|line| line.trim_start().starts_with(&format!("{key} "))).unwrap();
        assert!(line.contains(&format!("default {value} ")), "{law}.{key}: {line}");
    }
}
