//! The self-contained HTML gait viewer: one page per gait, with
//! the gait JSON inlined, the animation and linked plots drawn by plain JS
//! (`crates/cli/assets/viewer.{html,js,css}`, embedded at compile time), and a gallery
//! page of the figure cases (`crates/cli/assets/gallery.{html,js}`), and the map of a
//! sweep directory ([`sweep`]).
//!
//! The page needs no network and works from `file://`. The data goes into a
//! `<script type="application/json">` element with `<`, `>` and `&` written
//! as JSON escapes, so no string in the data can close the element.

pub mod sweep;
mod thumbnail;

pub use thumbnail::ForceThumbnail;

use gaitopt::search::Solution;
use serde::Serialize;
use serde_json::Value;
use std::fmt;
use std::path::{Path, PathBuf};

const PAGE: &str = include_str!("../../assets/viewer.html");
const PAGE_JS: &str = include_str!("../../assets/viewer.js");
/// Keeps SVG text at least 10.5 screen pixels on narrow screens (every page).
pub(crate) const LEGIBLE_JS: &str = include_str!("../../assets/legible.js");
pub(crate) const PAGE_CSS: &str = include_str!("../../assets/viewer.css");
const GALLERY: &str = include_str!("../../assets/gallery.html");
const GALLERY_JS: &str = include_str!("../../assets/gallery.js");

/// File of a sweep directory's manifest (the sweep issue's `DIR/sweep.json`).
pub const SWEEP_MANIFEST: &str = "sweep.json";

/// Sample arrays every gait has, each as long as `t`.
const REQUIRED_SAMPLES: [&str; 9] = [
    "t",
    "x",
    "y",
    "vx",
    "vy",
    "leg_force_1",
    "leg_force_2",
    "leg_length_1",
    "leg_length_2",
];
/// Knee arrays: all four or none.
const KNEE_SAMPLES: [&str; 4] = [
    "knee_angle_1",
    "knee_angle_2",
    "knee_moment_1",
    "knee_moment_2",
];

/// Why a file cannot be viewed. Every variant is bad input (exit code 2).
#[derive(Debug)]
pub enum ViewError {
    /// The path does not exist or cannot be read.
    Read(PathBuf, std::io::Error),
    /// The file is not JSON (or is cut short).
    Json(PathBuf, serde_json::Error),
    /// JSON, but not a gait result; the message names the missing or bad field.
    NotAGait(PathBuf, String),
    /// The JSON records a search that found no gait.
    NoGait(PathBuf, String),
    /// A directory that is not a sweep.
    NotASweep(PathBuf, String),
    /// A sweep directory whose manifest `sweep.json` cannot be read.
    BadManifest(PathBuf, String),
    /// A sweep directory whose `points.csv` is missing or corrupt; the
    /// message names the line and column.
    BadTable(PathBuf, String),
}

impl fmt::Display for ViewError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ViewError::Read(p, e) => write!(f, "cannot read {}: {e}", p.display()),
            ViewError::Json(p, e) => {
                let hint = if e.is_eof() {
                    " (the file ends early: truncated?)"
                } else {
                    ""
                };
                write!(
                    f,
                    "{} is not valid JSON: {e}{hint}; `gaitopt view` takes a gait JSON written by `gaitopt solve --json` or `--out`",
                    p.display()
                )
            }
            ViewError::NotAGait(p, why) => write!(
                f,
                "{} is not a gait result: {why}; `gaitopt view` takes a gait JSON written by `gaitopt solve --json` or `--out`",
                p.display()
            ),
            ViewError::NoGait(p, why) => {
                write!(f, "{} holds no gait: {why}", p.display())
            }
            ViewError::NotASweep(p, why) => write!(
                f,
                "{} is a directory but not a sweep ({why}); pass a gait JSON file instead",
                p.display()
            ),
            ViewError::BadManifest(p, why) => write!(
                f,
                "{} is a sweep directory but its manifest cannot be read: {why}",
                p.display()
            ),
            ViewError::BadTable(p, why) => write!(
                f,
                "{}: {why}; the sweep map needs the table `gaitopt sweep` writes (rebuild it with `gaitopt sweep --resume` from journal.jsonl)",
                p.display()
            ),
        }
    }
}

impl std::error::Error for ViewError {}

/// What `gaitopt view` was pointed at.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Input {
    /// One gait JSON file.
    Gait(PathBuf),
    /// A sweep directory (its manifest exists).
    Sweep(PathBuf),
}

/// Classify `path`: a file is a gait JSON candidate; a directory must be a
/// sweep (holding [`SWEEP_MANIFEST`]).
pub fn classify(path: &Path) -> Result<Input, ViewError> {
    let md = std::fs::metadata(path).map_err(|e| ViewError::Read(path.to_path_buf(), e))?;
    if !md.is_dir() {
        return Ok(Input::Gait(path.to_path_buf()));
    }
    if path.join(SWEEP_MANIFEST).is_file() {
        return Ok(Input::Sweep(path.to_path_buf()));
    }
    let entries: Vec<PathBuf> = std::fs::read_dir(path)
        .map_err(|e| ViewError::Read(path.to_path_buf(), e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    let why = if entries.is_empty() {
        format!("it is empty: no {SWEEP_MANIFEST}")
    } else if path.join("gait.json").is_file() {
        format!(
            "no {SWEEP_MANIFEST}; it holds a single gait: view {}",
            path.join("gait.json").display()
        )
    } else {
        format!("no {SWEEP_MANIFEST}")
    };
    Err(ViewError::NotASweep(path.to_path_buf(), why))
}

fn finite_number(v: &Value) -> bool {
    v.as_f64().is_some_and(f64::is_finite)
}

/// Check that `v` is a gait result the page can draw; `Err` names what is
/// missing or wrong.
pub fn check_gait(v: &Value) -> Result<(), String> {
    let obj = v
        .as_object()
        .ok_or_else(|| format!("the top level is {} rather than an object", kind_of(v)))?;
    let samples = obj
        .get("samples")
        .ok_or("no `samples` key (the sampled trajectories)")?;
    let samples = samples
        .as_object()
        .ok_or("`samples` is not an object of arrays")?;
    let mut n = None;
    let mut check_array = |name: &str| -> Result<(), String> {
        let a = samples
            .get(name)
            .ok_or_else(|| format!("`samples.{name}` is missing"))?
            .as_array()
            .ok_or_else(|| format!("`samples.{name}` is not an array"))?;
        if let Some(i) = a.iter().position(|x| !finite_number(x)) {
            return Err(format!(
                "`samples.{name}[{i}]` is {} rather than a finite number",
                a[i]
            ));
        }
        match n {
            None => n = Some(a.len()),
            Some(m) if m != a.len() => {
                return Err(format!(
                    "`samples.{name}` has {} entries but `samples.t` has {m}",
                    a.len()
                ))
            }
            _ => {}
        }
        Ok(())
    };
    for name in REQUIRED_SAMPLES {
        check_array(name)?;
    }
    let knees = KNEE_SAMPLES
        .iter()
        .filter(|k| {
            samples
                .get(**k)
                .and_then(Value::as_array)
                .is_some_and(|a| !a.is_empty())
        })
        .count();
    if knees > 0 {
        for name in KNEE_SAMPLES {
            check_array(name)?;
        }
    }
    if n.unwrap_or(0) < 2 {
        return Err("`samples.t` has fewer than 2 samples".into());
    }
    let t: Vec<f64> = samples["t"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(Value::as_f64)
        .collect();
    // rounding may put a boundary's right limit an ulp before its left one
    let tol = 1e-9 * t.last().copied().unwrap_or(1.0).abs().max(1.0);
    if let Some(i) = t.windows(2).position(|w| w[1] < w[0] - tol) {
        return Err(format!("`samples.t` decreases at index {}", i + 1));
    }
    for key in ["speed", "stride_length", "period"] {
        match obj.get(key) {
            Some(x) if x.as_f64().is_some_and(|x| x.is_finite() && x > 0.0) => {}
            Some(x) => return Err(format!("`{key}` is {x} rather than a positive number")),
            None => return Err(format!("`{key}` is missing")),
        }
    }
    let phases = obj
        .get("phases")
        .ok_or("`phases` is missing")?
        .as_array()
        .ok_or("`phases` is not an array")?;
    if phases.is_empty() {
        return Err("`phases` is empty".into());
    }
    for (i, p) in phases.iter().enumerate() {
        let kind = p.get("kind").and_then(Value::as_str).unwrap_or("");
        if !matches!(kind, "s1" | "s2" | "d" | "f") {
            return Err(format!(
                "`phases[{i}].kind` is {} rather than one of s1, s2, d, f",
                p.get("kind").map_or("missing".into(), |k| k.to_string())
            ));
        }
        for key in ["start", "duration"] {
            if !p.get(key).is_some_and(finite_number) {
                return Err(format!("`phases[{i}].{key}` is not a finite number"));
            }
        }
    }
    let feet = obj
        .get("foot_positions")
        .and_then(Value::as_array)
        .ok_or("`foot_positions` is missing or not an array")?;
    if feet.len() != 2 || !feet.iter().all(finite_number) {
        return Err("`foot_positions` is not a pair of finite numbers".into());
    }
    Ok(())
}

fn kind_of(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// JSON text with the whitespace outside strings removed (numbers and
/// strings are kept byte for byte, so the page parses the same doubles).
pub fn minify_json(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut in_str = false;
    let mut escaped = false;
    for c in text.chars() {
        if in_str {
            out.push(c);
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == '"' {
                in_str = false;
            }
        } else if c == '"' {
            in_str = true;
            out.push(c);
        } else if !c.is_whitespace() {
            out.push(c);
        }
    }
    out
}

/// JSON made safe inside a `<script>` element: `<`, `>` and `&` (which occur
/// only inside strings) become `\u003c`, `\u003e`, `\u0026`, so no `</script`
/// or `<!--` can appear.
pub fn script_safe_json(json: &str) -> String {
    let mut out = String::with_capacity(json.len() + 16);
    for c in json.chars() {
        match c {
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            '\u{2028}' => out.push_str("\\u2028"),
            '\u{2029}' => out.push_str("\\u2029"),
            _ => out.push(c),
        }
    }
    out
}

/// Text escaped for HTML element content and attribute values.
pub fn html_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// Fill `{{NAME}}` markers of `template` in one pass (inserted text is never
/// scanned again). An unknown marker is a bug in the template.
pub(crate) fn fill(template: &str, subs: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(template.len() + subs.iter().map(|s| s.1.len()).sum::<usize>());
    let mut rest = template;
    while let Some(i) = rest.find("{{") {
        out.push_str(&rest[..i]);
        let after = &rest[i + 2..];
        match after.find("}}") {
            Some(j) if subs.iter().any(|(k, _)| *k == &after[..j]) => {
                let key = &after[..j];
                let val = subs.iter().find(|(k, _)| *k == key).map_or("", |s| s.1);
                out.push_str(val);
                rest = &after[j + 2..];
            }
            _ => {
                out.push_str("{{");
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

/// The page title of a gait: the preset's name and figure, else V and D.
fn title_of(v: &Value) -> String {
    let meta = v.get("spec").and_then(|s| s.get("meta"));
    let name = meta
        .and_then(|m| m.get("name"))
        .and_then(Value::as_str)
        .filter(|s| !s.is_empty());
    let fig = meta
        .and_then(|m| m.get("figure"))
        .and_then(Value::as_str)
        .filter(|s| !s.is_empty());
    match (name, fig) {
        (Some(n), Some(f)) => format!("{n} (fig. {f}) — gaitopt"),
        (Some(n), None) => format!("{n} — gaitopt"),
        _ => {
            // three decimals: V = 0.337, not 0.33654585156410144
            let num = |k: &str| {
                v.get(k)
                    .and_then(Value::as_f64)
                    .map_or("?".into(), |x| format!("{x:.3}"))
            };
            format!(
                "gait V = {}, D = {} — gaitopt",
                num("speed"),
                num("stride_length")
            )
        }
    }
}

/// The page for a checked gait, from its (minified) JSON text.
fn page(v: &Value, json: &str) -> String {
    fill(
        PAGE,
        &[
            ("TITLE", &html_escape(&title_of(v))),
            ("VERSION", env!("CARGO_PKG_VERSION")),
            ("CSS", PAGE_CSS),
            ("JS", &format!("{LEGIBLE_JS}\n{PAGE_JS}")),
            ("DATA", &script_safe_json(json)),
        ],
    )
}

/// The viewer page of a gait JSON document (`path` is only for messages).
/// The numbers are inlined as written, so the page reads the same doubles.
pub fn page_from_json_text(text: &str, path: &Path) -> Result<String, ViewError> {
    let v: Value =
        serde_json::from_str(text).map_err(|e| ViewError::Json(path.to_path_buf(), e))?;
    if let Err(why) = check_gait(&v) {
        // a failure record of `solve` or `reproduce`: say so
        if v.get("samples").is_none() {
            if let (Some(status), Some(msg)) = (
                v.get("status").and_then(Value::as_str),
                v.get("message").and_then(Value::as_str),
            ) {
                return Err(ViewError::NoGait(
                    path.to_path_buf(),
                    format!("the search ended `{status}`: {msg}"),
                ));
            }
        }
        return Err(ViewError::NotAGait(path.to_path_buf(), why));
    }
    Ok(page(&v, &minify_json(text)))
}

/// The viewer page of a gait JSON file.
pub fn page_from_file(path: &Path) -> Result<String, ViewError> {
    let text = std::fs::read_to_string(path).map_err(|e| ViewError::Read(path.to_path_buf(), e))?;
    page_from_json_text(&text, path)
}

/// The viewer page of a solution.
pub fn page_from_solution(sol: &Solution) -> anyhow::Result<String> {
    let v = serde_json::to_value(sol)?;
    check_gait(&v).map_err(|why| anyhow::anyhow!("the solution cannot be drawn: {why}"))?;
    Ok(page(&v, &serde_json::to_string(&v)?))
}

/// One case of the gallery.
#[derive(Debug, Clone, Serialize)]
pub struct GalleryEntry {
    /// Preset name, e.g. `fig04a_walk`.
    pub name: String,
    /// Paper figure, e.g. `4a-c`.
    pub figure: String,
    /// The paper's claim.
    pub claim: String,
    /// The case's viewer page, relative to the gallery (None when it failed).
    pub page: Option<String>,
    /// Its JSON result, relative to the gallery.
    pub json: String,
    /// `converged`, `acceptable`, or the failure message.
    pub status: String,
    /// Solve time, seconds.
    pub time_s: f64,
    /// The measured numbers (None when the case failed).
    pub measured: Option<Measured>,
}

/// The numbers the gallery shows beside each animation.
#[derive(Debug, Clone, Serialize)]
pub struct Measured {
    /// Leg model.
    pub model: String,
    /// Cost model.
    pub cost_model: String,
    /// V.
    pub speed: f64,
    /// D.
    pub stride_length: f64,
    /// Winning structure.
    pub structure: String,
    /// Gait class by the optimum's phases ([`gaitopt::gait::GaitClass`]);
    /// none only in records written before it was kept.
    pub gait_class: Option<String>,
    /// Exact metabolic cost per stride.
    pub metabolic_cost: f64,
    /// Cost per stride as minimised (the objective less regularisation).
    pub cost: f64,
    /// `exact` or `smoothed`.
    pub cost_formulation: String,
    /// ε of a smoothed cost, 0 when exact.
    pub cost_smoothing: f64,
    /// Cost of transport.
    pub cost_of_transport: f64,
    /// Muscle W⁺.
    pub positive_work: f64,
    /// Muscle W⁻.
    pub negative_work: f64,
    /// The legs' W⁺.
    pub leg_positive_work: f64,
    /// Share of T in double support.
    pub double_support_fraction: f64,
    /// Share of T in flight.
    pub flight_fraction: f64,
    /// Peak leg force.
    pub peak_leg_force: f64,
    /// Left–right symmetric.
    pub symmetric: bool,
    /// Work-free (spring-mass) gait.
    pub work_free: bool,
    /// Constraints binding on more than 5 % of stance nodes.
    pub active: Vec<String>,
    /// `claim holds`, or `claim differs: …` with the failing checks
    /// ([`crate::reproduce::claims`]); none for a case without a claim.
    pub claim_verdict: Option<String>,
    /// Both legs' forces over one stride, for the card's thumbnail.
    pub leg_forces: ForceThumbnail,
}

impl Measured {
    /// The gallery's numbers of a solution.
    pub fn of(sol: &Solution) -> Self {
        let g = &sol.gait;
        Measured {
            model: sol.model.clone(),
            cost_model: sol.cost_model.clone(),
            speed: sol.speed,
            stride_length: sol.stride_length,
            structure: g.structure.clone(),
            gait_class: Some(g.gait_class.name().to_string()),
            metabolic_cost: g.metabolic_cost,
            cost: g.cost,
            cost_formulation: g.cost_formulation.to_string(),
            cost_smoothing: g.cost_smoothing,
            cost_of_transport: g.cost_of_transport,
            positive_work: g.positive_work,
            negative_work: g.negative_work,
            leg_positive_work: g.leg_positive_work,
            double_support_fraction: g.double_support_fraction,
            flight_fraction: g.flight_fraction,
            peak_leg_force: g.peak_leg_force,
            symmetric: g.symmetric,
            work_free: g.work_free,
            active: g
                .active_constraints
                .iter()
                .filter(|a| a.active_fraction > 0.05)
                .map(|a| format!("{} {:.0} %", a.name, 100.0 * a.active_fraction))
                .collect(),
            claim_verdict: None,
            leg_forces: ForceThumbnail::of(&g.samples),
        }
    }
}

/// The gallery page: a card per case with its animation (the case's own
/// page, embedded) and its claim beside the measured numbers.
pub fn gallery_page(heading: &str, entries: &[GalleryEntry]) -> anyhow::Result<String> {
    let json = serde_json::to_string(&serde_json::json!({
        "heading": heading,
        "version": env!("CARGO_PKG_VERSION"),
        "cases": entries,
    }))?;
    Ok(fill(
        GALLERY,
        &[
            ("TITLE", &html_escape(heading)),
            ("CSS", PAGE_CSS),
            ("JS", &format!("{LEGIBLE_JS}\n{GALLERY_JS}")),
            ("DATA", &script_safe_json(&json)),
        ],
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn script_safe_json_cannot_close_the_element_and_parses_back() {
        let v = serde_json::json!({"claim": "a </script><!-- & > b", "x": 1.5});
        let s = script_safe_json(&serde_json::to_string(&v).unwrap());
        assert!(!s.contains('<') && !s.contains('>') && !s.contains('&'));
        let back: Value = serde_json::from_str(&s).unwrap();
        assert_eq!(back, v);
    }

    #[test]
    fn minify_keeps_strings_and_numbers() {
        let text = "{\n  \"a b\": [1.25e-3, 2],\n  \"s\": \"x \\\" y\"\n}";
        let m = minify_json(text);
        assert_eq!(m, "{\"a b\":[1.25e-3,2],\"s\":\"x \\\" y\"}");
        let a: Value = serde_json::from_str(text).unwrap();
        let b: Value = serde_json::from_str(&m).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn fill_replaces_known_markers_once() {
        let out = fill("a {{X}} b {{Y}} {{Z}}", &[("X", "{{Y}}"), ("Y", "2")]);
        assert_eq!(out, "a {{Y}} b 2 {{Z}}");
    }

    #[test]
    fn check_gait_names_what_is_wrong() {
        let good = serde_json::json!({
            "speed": 1.0, "stride_length": 2.0, "period": 2.0,
            "phases": [{"kind": "s1", "start": 0.0, "duration": 2.0}],
            "foot_positions": [0.0, 1.0],
            "samples": {"t": [0.0, 1.0], "x": [0.0, 1.0], "y": [1.0, 1.0], "vx": [1.0, 1.0],
                "vy": [0.0, 0.0], "leg_force_1": [1.0, 1.0], "leg_force_2": [0.0, 0.0],
                "leg_length_1": [1.0, 1.0], "leg_length_2": [0.0, 0.0]}
        });
        assert_eq!(check_gait(&good), Ok(()));
        let mut v = good.clone();
        v["samples"].as_object_mut().unwrap().remove("vy");
        assert!(check_gait(&v).unwrap_err().contains("samples.vy"));
        let mut v = good.clone();
        v["samples"]["x"] = serde_json::json!([0.0]);
        assert!(check_gait(&v).unwrap_err().contains("samples.x"));
        let mut v = good.clone();
        v["samples"]["y"] = serde_json::json!([1.0, null]);
        assert!(check_gait(&v).unwrap_err().contains("samples.y[1]"));
        let mut v = good.clone();
        v["phases"][0]["kind"] = serde_json::json!("q");
        assert!(check_gait(&v).unwrap_err().contains("phases[0].kind"));
        let mut v = good.clone();
        v["samples"]["knee_angle_1"] = serde_json::json!([0.1, 0.2]);
        assert!(check_gait(&v).unwrap_err().contains("knee_angle_2"));
        assert!(check_gait(&serde_json::json!([1, 2]))
            .unwrap_err()
            .contains("array"));
    }
}
