//! What the parameters mean to the rest of the node: the robot, the
//! library grid, the durations and the problem defaults of requests.

use super::NodeParams;

impl NodeParams {
    /// Whether a robot is configured (`leg_length_m` and `body_mass_kg`).
    pub fn has_robot(&self) -> bool {
        self.leg_length_m > 0.0 && self.body_mass_kg > 0.0
    }

    /// Whether the parameters ask for the setpoint stream (a library source
    /// or shared-memory setpoints).
    pub fn setpoints_requested(&self) -> bool {
        !self.library.is_empty() || !self.library_speeds.is_empty() || self.publish_setpoint_shm
    }

    /// The robot of `leg_length_m`, `body_mass_kg` and `gravity_mps2`;
    /// `None` without one. Checked at start-up, so an error is unexpected.
    pub fn robot(
        &self,
    ) -> Option<
        Result<gaitopt_sweep::reference::units::Robot, gaitopt_sweep::reference::units::UnitsError>,
    > {
        self.has_robot().then(|| {
            gaitopt_sweep::reference::units::Robot::new(
                self.leg_length_m,
                self.body_mass_kg,
                self.gravity_mps2,
            )
        })
    }

    /// `library_speeds` as the speeds to build at, m/s (empty: none).
    pub fn library_speed_grid(&self) -> Vec<f64> {
        let [from, to, steps] = self.library_speeds[..] else {
            return Vec::new();
        };
        let n = steps as usize;
        (0..n)
            .map(|i| from + (to - from) * i as f64 / (n - 1).max(1) as f64)
            .collect()
    }

    /// `time_limit_s` as a duration; `None` when 0 (no limit). Checked: the
    /// value is validated at start-up, and an impossible one gives `None`
    /// rather than a panic.
    pub fn time_limit(&self) -> Option<std::time::Duration> {
        (self.time_limit_s > 0.0)
            .then(|| std::time::Duration::try_from_secs_f64(self.time_limit_s).ok())
            .flatten()
    }

    /// `reply_match_timeout_s` as a duration (checked, as [`Self::time_limit`];
    /// an impossible value gives the default 2 s).
    pub fn reply_match_timeout(&self) -> std::time::Duration {
        std::time::Duration::try_from_secs_f64(self.reply_match_timeout_s)
            .unwrap_or(std::time::Duration::from_secs(2))
    }

    /// The problem defaults as a TOML table, the base that requests overlay:
    /// the typed defaults, then `options`. Speed and stride length are left
    /// out when 0 (no default).
    pub fn default_problem_table(&self) -> toml::Table {
        let mut t = toml::Table::new();
        t.insert("model".into(), self.model.clone().into());
        t.insert("cost".into(), self.cost.clone().into());
        t.insert("structure".into(), self.structure.clone().into());
        if self.speed != 0.0 {
            t.insert("speed".into(), self.speed.into());
        }
        if self.stride_length != 0.0 {
            t.insert("stride_length".into(), self.stride_length.into());
        }
        t.insert("max_leg_force".into(), self.max_leg_force.into());
        t.insert("intervals".into(), i64::from(self.intervals).into());
        t.insert("starts".into(), i64::from(self.starts).into());
        t.insert(
            "seed".into(),
            i64::try_from(self.seed).unwrap_or(i64::MAX).into(),
        );
        if let Ok(opts) = self.options.parse::<toml::Table>() {
            for (k, v) in opts {
                t.insert(k, v);
            }
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_table_skips_unset_speed_and_merges_options() {
        let p = NodeParams {
            options: "smoothing = 0.001".into(),
            speed: 0.5,
            ..NodeParams::default()
        };
        let t = p.default_problem_table();
        assert_eq!(t["speed"].as_float(), Some(0.5));
        assert!(!t.contains_key("stride_length"));
        assert_eq!(t["smoothing"].as_float(), Some(0.001));
    }
}
