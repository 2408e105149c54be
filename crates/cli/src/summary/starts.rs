//! The starts of a search, counted the way a user asked for them: the cold
//! starts of `--starts` per structure, and the starts the search added
//! (polish, probe, warm), by outcome, with "pruned" apart from failures.

use gaitopt::nlp::Status;
use gaitopt::search::{Solution, StartOutcome};
use gaitopt::transcription::GuessKind;

/// Where a start came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    /// One of the cold starts asked for (`--starts` per structure).
    Cold,
    /// The extra cold start that the first polish round adds to every other
    /// structure ([`gaitopt::search::probe_start`]).
    Probe,
    /// A cross-structure polish start: another structure's optimum mapped
    /// onto this one.
    Polish,
    /// A warm start, seeded from a neighbouring solution (a sweep point).
    Warm,
}

impl Origin {
    /// Where `s` came from, in a search that asked for `cold_asked` cold
    /// starts per structure.
    pub fn of(s: &StartOutcome, cold_asked: usize) -> Self {
        if s.warm {
            Origin::Warm
        } else if s.polished_from.is_some() {
            Origin::Polish
        } else if s.start >= cold_asked {
            Origin::Probe
        } else {
            Origin::Cold
        }
    }

    fn name(self) -> &'static str {
        match self {
            Origin::Cold => "cold",
            Origin::Probe => "probe",
            Origin::Polish => "polish",
            Origin::Warm => "warm",
        }
    }
}

/// Every status, in the order the summary lists them: successes, pruned,
/// then the failures.
const STATUS_ORDER: [Status; 8] = [
    Status::Converged,
    Status::Acceptable,
    Status::Pruned,
    Status::IterationLimit,
    Status::TimeLimit,
    Status::LocallyInfeasible,
    Status::NumericalFailure,
    Status::Interrupted,
];

/// How the summary words a status.
fn status_words(s: Status) -> &'static str {
    match s {
        Status::Converged => "converged",
        Status::Acceptable => "acceptable (looser tolerance)",
        Status::Pruned => "pruned",
        Status::IterationLimit => "at the iteration limit",
        Status::TimeLimit => "at the time limit",
        Status::LocallyInfeasible => "locally infeasible",
        Status::NumericalFailure => "numerical failure",
        Status::Interrupted => "interrupted",
    }
}

/// Starts counted by origin and by outcome.
#[derive(Debug, Default, Clone)]
pub struct Tally {
    /// Starts run, by origin ([`Origin`] order: cold, probe, polish, warm).
    by_origin: [usize; 4],
    /// Starts run, by status ([`STATUS_ORDER`]).
    by_status: [usize; 8],
}

impl Tally {
    /// Count `starts`, in a search that asked for `cold_asked` cold starts
    /// per structure.
    pub fn of<'a>(starts: impl IntoIterator<Item = &'a StartOutcome>, cold_asked: usize) -> Self {
        let mut t = Tally::default();
        for s in starts {
            let o = Origin::of(s, cold_asked);
            t.by_origin[o as usize] += 1;
            if let Some(i) = STATUS_ORDER.iter().position(|x| *x == s.status) {
                t.by_status[i] += 1;
            }
        }
        t
    }

    /// Starts run.
    pub fn total(&self) -> usize {
        self.by_origin.iter().sum()
    }

    /// Starts of `origin`.
    pub fn count(&self, origin: Origin) -> usize {
        self.by_origin[origin as usize]
    }

    /// Starts that ended with `status`.
    pub fn with_status(&self, status: Status) -> usize {
        STATUS_ORDER
            .iter()
            .position(|x| *x == status)
            .map_or(0, |i| self.by_status[i])
    }

    /// `3 cold + 1 polish + 1 probe`.
    pub fn origins(&self) -> String {
        let parts: Vec<String> = [Origin::Cold, Origin::Polish, Origin::Probe, Origin::Warm]
            .iter()
            .filter(|o| self.count(**o) > 0)
            .map(|o| format!("{} {}", self.count(*o), o.name()))
            .collect();
        if parts.is_empty() {
            "no start".into()
        } else {
            parts.join(" + ")
        }
    }

    /// `3 converged, 2 pruned, 1 at the iteration limit`.
    pub fn outcomes(&self) -> String {
        let parts: Vec<String> = STATUS_ORDER
            .iter()
            .zip(self.by_status)
            .filter(|(_, n)| *n > 0)
            .map(|(s, n)| format!("{n} {}", status_words(*s)))
            .collect();
        if parts.is_empty() {
            "none ran".into()
        } else {
            parts.join(", ")
        }
    }
}

/// The start that produced the optimum: a successful start of the winning
/// structure and origin with the winner's iteration and factorisation
/// counts, the one nearest the optimum's cost if several match (the gait's
/// objective is rebuilt from the evaluated cost when exact, so it does not
/// match the start's bit for bit).
pub fn winner(sol: &Solution) -> Option<&StartOutcome> {
    let g = &sol.gait;
    // the starts' costs are per distance with a free stride
    let cost = g
        .free_stride
        .as_ref()
        .map_or(g.cost, |fs| g.cost / fs.stride_length);
    sol.starts
        .iter()
        .filter(|s| {
            s.status.is_success()
                && s.structure == g.structure
                && s.warm == sol.warm
                && s.polished_from == sol.polished_from
                && s.iterations == sol.solver.iterations
                && s.factorizations == sol.solver.factorizations
        })
        .min_by(|a, b| (a.cost - cost).abs().total_cmp(&(b.cost - cost).abs()))
}

/// A start family as the summary names it.
fn family(k: GuessKind) -> &'static str {
    match k {
        GuessKind::Pendular => "pendular",
        GuessKind::Bouncing => "bouncing",
        GuessKind::Level => "level",
        GuessKind::SpringMass => "spring-mass",
    }
}

/// Where the winning start came from, in words: `cold start #1 of s1 d s2 d
/// (bouncing family)`, `polish start of s1 d s2 d, mapped from the optimum
/// of s1 f s2 f`, ….
pub fn winner_origin(sol: &Solution) -> String {
    let structure = &sol.gait.structure;
    let cold_asked = sol.spec.solver.starts;
    let Some(w) = winner(sol) else {
        // not expected: the winner is always among the starts; say what is known
        return match (&sol.polished_from, sol.warm) {
            (Some(f), _) => {
                format!("a polish start of {structure}, mapped from the optimum of {f}")
            }
            (None, true) => format!("a warm start of {structure}"),
            (None, false) => format!("a cold start of {structure}"),
        };
    };
    let kind = |w: &StartOutcome| {
        let f = w.guess.map_or("unknown", family);
        if w.perturbed {
            format!("{f} family, randomly perturbed")
        } else {
            format!("{f} family")
        }
    };
    match Origin::of(w, cold_asked) {
        Origin::Cold => format!("cold start #{} of {structure} ({})", w.start, kind(w)),
        Origin::Probe => format!(
            "probe start #{} of {structure} ({}): the extra cold start the polish adds",
            w.start,
            kind(w)
        ),
        Origin::Polish => format!(
            "polish start of {structure}, mapped from the optimum of {}",
            w.polished_from.as_deref().unwrap_or("another structure")
        ),
        Origin::Warm => format!("warm start of {structure}, seeded from a neighbouring solution"),
    }
}

/// The structures whose optima polish starts were mapped from, in order of
/// first appearance.
pub fn polish_sources(sol: &Solution) -> Vec<&str> {
    let mut v: Vec<&str> = Vec::new();
    for f in sol.starts.iter().filter_map(|s| s.polished_from.as_deref()) {
        if !v.contains(&f) {
            v.push(f);
        }
    }
    v
}
