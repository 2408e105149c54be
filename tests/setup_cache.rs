//! The per-start setup caches give exactly what a fresh build gives: the
//! transcription's process-wide pattern cache ([`gaitopt::transcription::pattern`])
//! serves the traversal's own pattern, a different NLP is never served
//! another's, and a solve on warm caches (patterns, the KKT system's
//! symbolic analysis) is bit-identical to a cold one.

use gaitopt::gait::structure::Structure;
use gaitopt::nlp::{self, Nlp};
use gaitopt::spec::ProblemSpec;
use gaitopt::transcription::pattern::{thread_stats, MAX_ENTRIES};
use gaitopt::transcription::{start_spec, transcribe, GaitNlp};

fn spec(file: &str, intervals: usize) -> ProblemSpec {
    let mut s = ProblemSpec::from_toml_file(std::path::Path::new(file)).unwrap();
    s.solver.intervals = intervals;
    s.validate().unwrap();
    s
}

fn structure(name: &str) -> Structure {
    name.parse().unwrap()
}

/// A sparsity pattern.
type Pattern = Vec<(usize, usize)>;

/// Patterns via the cache, checked against the traversal; returns whether
/// both requests were hits.
fn patterns(nlp: &GaitNlp) -> (Pattern, Pattern, bool) {
    let before = thread_stats();
    let (j, h) = (nlp.jacobian_structure(), nlp.hessian_structure());
    let after = thread_stats();
    assert_eq!(after.hits + after.misses, before.hits + before.misses + 2);
    assert_eq!(j, nlp.jacobian_structure_uncached());
    assert_eq!(h, nlp.hessian_structure_uncached());
    (j, h, after.hits == before.hits + 2)
}

#[test]
fn cached_patterns_are_the_traversals_and_never_another_nlps() {
    // 22 intervals: no other test of this binary builds these NLPs (the
    // cache is the process's, shared with the test running beside this one)
    let run = spec("config/cases/fig04d_run.toml", 22);
    let walk = structure("s1 d s2 d");
    let a = transcribe(&run, &walk, start_spec(0, 3)).unwrap();
    let (ja, ha, hit) = patterns(&a);
    assert!(!hit, "nothing has built this NLP yet");
    // another start of the same NLP: same pattern, served from the cache
    let a2 = transcribe(&run, &walk, start_spec(2, 3)).unwrap();
    assert_ne!(a.x0, a2.x0, "the starts must differ for this check");
    let (ja2, ha2, hit) = patterns(&a2);
    assert!(hit, "the second start of one NLP must hit");
    assert_eq!((ja2, ha2), (ja.clone(), ha.clone()));
    // NLPs that differ in intervals, structure, leg model or an option
    // (pattern-changing or not) must miss and get their own pattern
    let mut lmin = run.clone();
    lmin.constraints.min_leg_length = Some(0.5);
    let springy = spec("config/cases/fig15_springy_walk.toml", 24);
    // (NLP, whether its pattern differs from the first's): l_min bounds the
    // existing leg-length rows, the pattern stays, but the key differs
    let others = [
        (
            transcribe(
                &spec("config/cases/fig04d_run.toml", 26),
                &walk,
                start_spec(0, 3),
            )
            .unwrap(),
            true,
        ),
        (
            transcribe(&run, &structure("s1 f s2 f"), start_spec(0, 3)).unwrap(),
            true,
        ),
        (transcribe(&lmin, &walk, start_spec(0, 3)).unwrap(), false),
        (transcribe(&springy, &walk, start_spec(0, 3)).unwrap(), true),
    ];
    for (i, (b, differs)) in others.iter().enumerate() {
        let (jb, hb, hit) = patterns(b);
        assert!(!hit, "NLP {i} differs from the cached ones");
        assert_eq!(jb != ja || hb != ha, *differs, "NLP {i}");
    }
    // fill the cache with MAX_ENTRIES / 2 NLPs (two patterns each) built
    // after the first: the least recently used (the first NLP's) are
    // evicted, rebuilt now, then cached again
    let fill = (MAX_ENTRIES / 2).saturating_sub(others.len());
    for k in 0..fill {
        let b = transcribe(
            &spec("config/cases/fig04d_run.toml", 30 + 2 * k),
            &walk,
            start_spec(0, 3),
        )
        .unwrap();
        let (_, _, hit) = patterns(&b);
        assert!(!hit, "filler NLP {k} is new");
    }
    let (ja3, ha3, hit) = patterns(&a);
    assert!(!hit, "the bound must evict");
    assert_eq!((&ja3, &ha3), (&ja, &ha));
    let (ja4, ha4, hit) = patterns(&a);
    assert!(hit);
    assert_eq!((ja4, ha4), (ja, ha));
}

/// Everything the solve reports, bit for bit.
fn fingerprint(r: &nlp::Report) -> (String, u64, Vec<u64>, Vec<u64>, usize) {
    (
        format!("{:?}", r.status),
        r.objective.to_bits(),
        r.x.iter().map(|v| v.to_bits()).collect(),
        r.lambda.iter().map(|v| v.to_bits()).collect(),
        r.stats.iterations,
    )
}

#[test]
fn a_solve_on_warm_caches_is_bit_identical_to_a_cold_one() {
    let run = spec("config/cases/fig04d_run.toml", 24);
    let opts = nlp::Options::default();
    let problem = |name: &str| transcribe(&run, &structure(name), start_spec(0, 3)).unwrap();
    let cold = nlp::solve(&problem("s1 f s2 f"), &opts).unwrap();
    assert!(cold.status.is_success(), "{:?}", cold.status);
    let warm = nlp::solve(&problem("s1 f s2 f"), &opts).unwrap();
    assert_eq!(fingerprint(&warm), fingerprint(&cold));
    // another NLP in between (its own patterns and KKT analysis), then again
    let other = nlp::solve(&problem("s1 d s2 d"), &opts).unwrap();
    assert_ne!(other.x.len(), cold.x.len());
    let again = nlp::solve(&problem("s1 f s2 f"), &opts).unwrap();
    assert_eq!(fingerprint(&again), fingerprint(&cold));
}

/// `crates/nlp/src/scaling.rs::row_scales` sums a row's duplicate Jacobian
/// entries in pattern order, where the old code summed them sorted; the two
/// agree to the bit only because the gait transcription emits each
/// (row, col) at most twice (a + b = b + a; a third term would make the
/// order matter). Checked on every preset and every structure it searches.
#[test]
fn every_preset_emits_each_jacobian_entry_at_most_twice() {
    let mut checked = 0;
    let mut presets: Vec<_> = std::fs::read_dir("config/cases")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    presets.sort();
    for path in presets {
        let spec = spec(path.to_str().unwrap(), 12);
        for s in spec.structures() {
            let nlp = transcribe(&spec, &s, start_spec(0, 3)).unwrap();
            let mut p = nlp.jacobian_structure_uncached();
            p.sort_unstable();
            let most = p
                .chunk_by(|a, b| a == b)
                .map(|run| run.len())
                .max()
                .unwrap_or(0);
            assert!(
                most <= 2,
                "{} {s}: a Jacobian entry emitted {most} times",
                path.display()
            );
            checked += 1;
        }
    }
    assert!(checked >= 23, "only {checked} NLPs checked");
}
