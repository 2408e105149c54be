//! The watchdog (W&B 2006 §3.2, Chamberlain et al. 1982;
//! [`crate::Options::watchdog_shortened_iter_trigger`]): after a run of
//! shortened steps the point and direction are stored and the next steps
//! are taken in full, tested against the stored point; if they make no
//! progress the iterate reverts to it.

use super::direction::Direction;
use super::iterate::Iterate;
use super::line_search::{acceptance, Reference};
use super::Solver;

/// The stored point and search direction.
struct Stored {
    it: Iterate,
    dir: Direction,
    reference: Reference,
    /// Tentative full steps taken so far.
    trials: usize,
}

/// The watchdog's trigger count and, while it is active, its stored point.
pub(super) struct WatchdogState {
    /// Shortened steps in a row that start it; 0: never.
    trigger: usize,
    /// Tentative steps before it reverts.
    trial_max: usize,
    /// Accepted steps in a row that were shorter than `α_max`.
    pub shortened_in_a_row: usize,
    stored: Option<Stored>,
}

/// What the watchdog did in a line search.
pub(super) enum WatchdogTrial {
    /// Not active: the usual backtracking line search.
    Inactive,
    /// The full step was taken, accepted (the filter growing if `augment`)
    /// or tentatively.
    Taken { augment: bool },
    /// Back at the stored point with its direction.
    Reverted,
}

impl WatchdogState {
    pub fn new(trigger: usize, trial_max: usize) -> WatchdogState {
        WatchdogState {
            trigger,
            trial_max,
            shortened_in_a_row: 0,
            stored: None,
        }
    }

    /// End the watchdog and its count: the stored φ belongs to another
    /// barrier problem (μ changed), or the restoration phase moves the point.
    pub fn drop_stored(&mut self) {
        self.stored = None;
        self.shortened_in_a_row = 0;
    }
}

impl Solver<'_, '_> {
    /// Start the watchdog if the trigger is reached, and while it is active
    /// take the full step `α_max`, tested against the stored point (then
    /// `reference` becomes the stored point's); after
    /// `watchdog_trial_iter_max` failures revert the iterate and the
    /// direction to the stored ones (`reference` too).
    pub(super) fn watchdog_trial(
        &mut self,
        reference: &mut Reference,
        by_filter: &mut bool,
    ) -> WatchdogTrial {
        let wd = &mut self.watchdog;
        if wd.stored.is_none() && wd.trigger > 0 && wd.shortened_in_a_row >= wd.trigger {
            wd.stored = Some(Stored {
                it: self.it.clone(),
                dir: self.dir.clone(),
                reference: *reference,
                trials: 0,
            });
            self.stats.watchdog_activations += 1;
        }
        let Some(w) = wd.stored.as_mut() else {
            return WatchdogTrial::Inactive;
        };
        let alpha_max = self.dir.alpha_max;
        let trial = &mut self.line_search.trial;
        let finite = trial.at(&self.prob, &self.it.v, &self.dir.dv, alpha_max);
        let verdict = if finite {
            let theta_phi = trial.theta_phi(&self.prob, self.it.mu);
            acceptance(
                &self.filter,
                &w.reference,
                self.theta_min,
                theta_phi,
                alpha_max,
                by_filter,
            )
        } else {
            None
        };
        if let Some(augment) = verdict {
            // sufficient progress from the stored point: the filter is
            // augmented with that point if needed
            *reference = w.reference;
            wd.drop_stored();
            return WatchdogTrial::Taken { augment };
        }
        w.trials += 1;
        if finite && w.trials <= wd.trial_max {
            return WatchdogTrial::Taken { augment: false };
        }
        let w = wd.stored.take().expect("watchdog active");
        self.it.revert_to(w.it);
        self.dir = w.dir;
        *reference = w.reference;
        wd.shortened_in_a_row = 0;
        self.stats.watchdog_reverts += 1;
        WatchdogTrial::Reverted
    }
}
