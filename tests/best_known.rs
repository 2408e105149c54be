//! The default search keeps finding the best optimum: every figure preset,
//! in its own (smoothed) formulation and exactly, reaches within 0.1 % the
//! best optimum that `solve --thorough` (12 starts per structure, none
//! pruned, cross-structure polish) found, kept in `tests/data/best_known.json`
//! (regenerate with `tools/best_known.py` when the problem itself changes).

use gaitopt::search::{optimize, SearchOptions, TIE_ABSOLUTE};
use gaitopt::spec::ProblemSpec;
use serde_json::Value;
use std::path::Path;

#[test]
fn the_default_search_reaches_every_best_known_optimum() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc: Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("tests/data/best_known.json")).expect("best_known.json"),
    )
    .expect("valid JSON");
    let cases = doc["cases"].as_object().expect("cases");
    assert!(cases.len() >= 20, "{} cases", cases.len());
    let mut worst = (0.0_f64, String::new());
    for (name, forms) in cases {
        let preset = root.join(format!("config/cases/{name}.toml"));
        let spec = ProblemSpec::from_toml_file(&preset).unwrap_or_else(|e| panic!("{name}: {e}"));
        for (form, best) in forms.as_object().expect("formulations") {
            let mut s = spec.clone();
            if form == "exact" {
                s.cost.smoothing = 0.0;
            }
            let sol = optimize(&s, &SearchOptions::default(), &|_| {})
                .unwrap_or_else(|e| panic!("{name} {form}: {e}"));
            let g = &sol.gait;
            assert_eq!(
                g.cost_formulation.as_str(),
                best["cost_formulation"].as_str().unwrap(),
                "{name} {form}"
            );
            let b = best["cost"].as_f64().unwrap();
            // 0.1 % (the search's same-optimum window), or the tie floor
            // for the work-free gaits whose exact cost is ~1e-5
            let allowed = (1e-3 * b).max(TIE_ABSOLUTE);
            let over = g.cost - b;
            assert!(
                over <= allowed,
                "{name} {form}: default search {} above the best known {b} ({} {})",
                g.cost,
                best["gait_class"],
                best["structure"]
            );
            // the thorough search runs every default start, unpruned: a
            // default optimum far below it means the file is stale
            assert!(
                over >= -allowed,
                "{name} {form}: {} below the best known {b}: regenerate tests/data/best_known.json",
                g.cost
            );
            if over / b > worst.0 {
                worst = (over / b, format!("{name} {form}"));
            }
        }
    }
    println!("worst: {:.4} % ({})", 100.0 * worst.0, worst.1);
}
