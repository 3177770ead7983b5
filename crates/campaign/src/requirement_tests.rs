//! Requirements on the campaign side: the `[[requirement]]` tables, the
//! monitors fed by every law's flight, the `req_` columns and their replay.

use crate::output::trials::TableBuilder;
use crate::spec::Campaign;
use crate::trial::{LANES, run_trial, run_trial_group};
use crosswind_sim::TrialStatus;
use crosswind_sim::requirement::satisfied;
use polars::prelude::*;
use std::path::Path;

fn smoke_text() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../campaigns/ci-smoke.toml")).unwrap()
}

const THREE: &str = r#"
[[requirement]]
name = "hold"
spec = "always[10, end] (abs(d) <= 4)"

[[requirement]]
name = "recover"
spec = "always (gust > 0.5 -> eventually[0, 15] always[0, 5] (abs(d) <= band))"

[[requirement]]
name = "saturation"
spec = "always (eventually[0, 2] (abs(u_applied) < u_max))"
"#;

fn three() -> Campaign {
    Campaign::from_text(&format!("{}{THREE}", smoke_text()), Path::new("three.toml")).unwrap()
}

fn err(extra: &str) -> crate::error::InputError {
    Campaign::from_text(&format!("{}{extra}", smoke_text()), Path::new("bad.toml")).unwrap_err()
}

/// The band requirement on 2 000 trials of ci-smoke (gusts, wind, offsets;
/// three laws; 30 s), evaluated by its MONITOR (the file names it
/// explicitly, so the runner cannot take the metrics' shortcut): its margin
/// is band − peak |d| to the bit on every row, and its verdict is today's
/// "no violation" on every row. The implicit requirement (no
/// `[[requirement]]`) is computed as band − peak; it gives the same rows.
#[test]
fn implicit_band_requirement_reproduces_the_band_metrics_on_2000_trials() {
    let explicit = Campaign::from_text(
        &format!("{}\n[[requirement]]\nname = \"band\"\nspec = \"always (abs(d) <= band)\"\n", smoke_text()),
        Path::new("explicit.toml"),
    )
    .unwrap()
    .with_trials(2000);
    assert!(!explicit.implicit_band_only());
    let c = Campaign::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../campaigns/ci-smoke.toml"))
        .unwrap()
        .with_trials(2000);
    assert!(c.implicit_band_only());
    assert_eq!(c.requirements.len(), 1);
    assert_eq!((c.requirements[0].name.as_str(), c.requirements[0].spec.as_str()), ("band", "always (abs(d) <= band)"));
    let band = c.sim.band_m();
    let (mut rows, mut violated, mut verdicts_differ) = (0, 0, 0);
    for first in (0..2000).step_by(LANES) {
        let implicit = run_trial_group(&c, first, LANES as u64).unwrap();
        let monitored = run_trial_group(&explicit, first, LANES as u64).unwrap();
        for (r, i) in monitored.iter().zip(&implicit) {
            assert_eq!(r.metrics, i.metrics, "monitors change no metric");
            assert_eq!(r.margins, i.margins, "trial {}: implicit shortcut = monitor", r.inputs.trial);
            for (m, margins) in r.metrics.iter().zip(&r.margins) {
                rows += 1;
                let rho = margins[0];
                assert_eq!(rho.to_bits(), (band - m.peak_abs_error_m).to_bits(), "trial {}", r.inputs.trial);
                let today_ok = m.time_outside_band_s == 0.0 && m.status != TrialStatus::Diverged;
                violated += usize::from(!today_ok);
                verdicts_differ += usize::from(satisfied(rho) != today_ok);
            }
        }
    }
    assert_eq!(rows, 6000);
    // Both outcomes occur, so the verdict comparison is not vacuous.
    assert!(violated > 0 && violated < rows, "{violated} of {rows} violated");
    assert_eq!(verdicts_differ, 0, "{verdicts_differ} of {rows} rows: req_band_ok differs from today's verdict");
}

#[test]
fn three_requirements_write_six_typed_columns_after_the_metrics() {
    let c = three();
    let mut t = TableBuilder::new(&c);
    for k in 0..6 {
        t.push(&c, &run_trial(&c, k).unwrap());
    }
    let f = t.take_frame().unwrap();
    let names: Vec<String> = f.get_column_names().iter().map(|n| n.to_string()).collect();
    let want = [
        "req_hold_margin_m",
        "req_hold_ok",
        // `gust > 0.5` (m/s) meets `abs(d) <= band` (m): no unit.
        "req_recover_margin",
        "req_recover_ok",
        "req_saturation_margin_mps2",
        "req_saturation_ok",
    ];
    assert_eq!(&names[names.len() - 6..], want.as_slice());
    for (i, n) in want.iter().enumerate() {
        let ty = if i % 2 == 0 { DataType::Float64 } else { DataType::Boolean };
        assert_eq!(f.column(n).unwrap().dtype(), &ty, "{n}");
    }
    // The verdict column is satisfied(margin), row by row.
    for k in 0..3 {
        let m = f.column(want[2 * k]).unwrap().f64().unwrap().clone();
        let ok = f.column(want[2 * k + 1]).unwrap().bool().unwrap().clone();
        for (m, ok) in m.iter().zip(ok.iter()) {
            assert_eq!(satisfied(m.unwrap()), ok.unwrap());
        }
    }
    // Not taken for inputs by the analysis.
    let schema: Vec<(String, DataType)> = f.schema().iter().map(|(n, t)| (n.to_string(), t.clone())).collect();
    let inputs = crate::analysis::input_columns(&schema);
    assert!(want.iter().all(|n| crate::analysis::is_metric(n) && !inputs.contains(&n.to_string())));
    // Margins differ between requirements (each monitor reads its own formula).
    let r = run_trial(&c, 0).unwrap();
    assert_ne!(r.margins[0][0], r.margins[0][1]);
}

#[test]
fn lanes_and_single_trials_give_the_same_margins() {
    let c = three();
    let group = run_trial_group(&c, 12, LANES as u64).unwrap();
    for (i, r) in group.iter().enumerate() {
        let single = run_trial(&c, 12 + i as u64).unwrap();
        let bits = |r: &crate::trial::TrialResult| -> Vec<Vec<u64>> {
            r.margins.iter().map(|m| m.iter().map(|x| x.to_bits()).collect()).collect()
        };
        assert_eq!(bits(r), bits(&single), "trial {}", 12 + i);
        assert_eq!(r.margins.len(), c.laws.len());
        assert!(r.margins.iter().all(|m| m.len() == 3));
    }
}

/// The online margins equal the offline evaluation of the recorded K + 1
/// samples, to the bit (what `replay` checks against the table).
#[test]
fn offline_replay_margins_equal_the_online_ones() {
    let c = three();
    for trial in [0, 5, 17] {
        let r = run_trial(&c, trial).unwrap();
        for law in 0..c.laws.len() {
            let mut series = crosswind_sim::TimeSeries::new(1);
            crate::trial::replay_law(&c, trial, law, &mut series).unwrap();
            let offline = crate::analysis::replay::offline_margins(&c, &series).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&offline), bits(&r.margins[law]), "trial {trial} law {law}");
        }
    }
}

#[test]
fn bad_requirements_are_refused_with_their_key_path() {
    let e = err("[[requirement]]\nname = \"hold\"\nspec = \"always (abs(x) <= 4)\"\n");
    assert_eq!(e.key(), Some("requirement[0].spec"));
    let msg = e.to_string();
    assert!(msg.contains("always (abs(x) <= 4)\n            ^ ") && msg.contains("unknown signal"), "{msg}");
    // A window holding no sample at dt = 0.01 s: caret under its operator.
    let e = err("[[requirement]]\nname = \"w\"\nspec = \"always[0.001, 0.002] (abs(d) <= 4)\"\n");
    assert_eq!(e.key(), Some("requirement[0].spec"));
    assert!(e.to_string().contains("\n^ ") && e.to_string().contains("holds no sample"), "{e}");
    for name in ["Hold", "", "a-b", "ok space"] {
        let e = err(&format!("[[requirement]]\nname = {name:?}\nspec = \"always (abs(d) <= 4)\"\n"));
        assert_eq!(e.key(), Some("requirement[0].name"), "{name}: {e}");
    }
    let twice = "[[requirement]]\nname = \"a\"\nspec = \"always (abs(d) <= 4)\"\n";
    let e = err(&format!("{twice}{twice}"));
    assert_eq!(e.key(), Some("requirement[1].name"));
    assert!(e.to_string().contains("used twice"), "{e}");
    let e = err("[[requirement]]\nname = \"a\"\nspec = \"always (abs(d) <= 4)\"\nspecs = \"x\"\n");
    assert!(e.to_string().contains("specs"), "{e}");
}
