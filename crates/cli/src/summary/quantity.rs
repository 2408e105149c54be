//! Numbers as a reader wants them: rounded, and with their units, either
//! non-dimensional (l = m = g = 1) or SI for a robot. Files (JSON, CSV)
//! keep full precision; only what a human reads is rounded here.

use gaitopt_sweep::reference::units::{Robot, Scales};

/// Significant digits of an SI value in the summary: a reading, not a
/// record (the JSON keeps every digit).
pub const SI_DIGITS: usize = 3;

/// Significant digits of an SI cost: costs are compared between runs, so
/// one digit more than [`SI_DIGITS`].
pub const SI_COST_DIGITS: usize = 4;

/// `x` to `n` significant digits: fixed notation for magnitudes in
/// [1e-4, 1e6), scientific outside; `0` and non-finite values as Rust
/// prints them.
pub fn sig(x: f64, n: usize) -> String {
    let n = n.max(1);
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-4..6).contains(&mag) {
        return format!("{:.*e}", n - 1, x);
    }
    let decimals = |mag: i32| usize::try_from(n as i32 - 1 - mag).unwrap_or(0);
    let s = format!("{:.*}", decimals(mag), x);
    // rounding may carry into the next power of ten (9.996 → 10.00): one
    // digit fewer then keeps `n` significant digits
    match s.parse::<f64>() {
        Ok(r) if r.abs() >= 10f64.powi(mag + 1) => format!("{:.*}", decimals(mag + 1), x),
        _ => s,
    }
}

/// `x` to 4 significant digits without trailing zeros: for the values a
/// user gave or a preset holds (V = 0.39, not 0.3900; a D of
/// 1.2999999999999998 from an SI conversion reads 1.3).
pub fn short(x: f64) -> String {
    let s = sig(x, 4);
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The units the summary is printed in.
#[derive(Debug, Clone, Copy)]
pub enum Units {
    /// Non-dimensional: leg length l, body mass m and gravity g are 1.
    Nondim,
    /// SI for a robot.
    Si(Scales),
}

impl Units {
    /// SI for `robot`, else non-dimensional.
    pub fn of(robot: Option<&Robot>) -> Self {
        robot.map_or(Units::Nondim, |r| Units::Si(r.scales()))
    }

    /// Whether the values are SI.
    pub fn is_si(self) -> bool {
        matches!(self, Units::Si(_))
    }

    /// A value of the kind `kind`: non-dimensional with `decimals` decimals
    /// and the kind's non-dimensional unit, or SI to [`SI_DIGITS`]
    /// significant digits and its SI unit.
    fn value(self, x: f64, kind: Kind, decimals: usize) -> String {
        match self {
            Units::Nondim => format!("{x:.decimals$} {}", kind.nondim_unit()),
            Units::Si(sc) => format!("{} {}", sig(x * kind.scale(&sc), SI_DIGITS), kind.si_unit()),
        }
    }

    /// A time without its unit ([`Units::time_unit`]), for a list of times.
    pub fn time_number(self, x: f64, decimals: usize) -> String {
        match self {
            Units::Nondim => format!("{x:.decimals$}"),
            Units::Si(sc) => sig(x * sc.time_s, SI_DIGITS),
        }
    }

    /// The unit of [`Units::time_number`].
    pub fn time_unit(self) -> &'static str {
        match self {
            Units::Nondim => Kind::Time.nondim_unit(),
            Units::Si(_) => Kind::Time.si_unit(),
        }
    }

    /// A length (non-dimensional: leg lengths l).
    pub fn length(self, x: f64, decimals: usize) -> String {
        self.value(x, Kind::Length, decimals)
    }

    /// A time (non-dimensional: √(l/g)).
    pub fn time(self, x: f64, decimals: usize) -> String {
        self.value(x, Kind::Time, decimals)
    }

    /// A speed (non-dimensional: √(g l)).
    pub fn speed(self, x: f64, decimals: usize) -> String {
        self.value(x, Kind::Speed, decimals)
    }

    /// A force (non-dimensional: body weights m g).
    pub fn force(self, x: f64, decimals: usize) -> String {
        self.value(x, Kind::Force, decimals)
    }

    /// A moment (non-dimensional: m g l).
    pub fn moment(self, x: f64, decimals: usize) -> String {
        self.value(x, Kind::Moment, decimals)
    }

    /// A work (non-dimensional: m g l).
    pub fn work(self, x: f64, decimals: usize) -> String {
        self.value(x, Kind::Work, decimals)
    }

    /// A power (non-dimensional: m g √(g l)).
    pub fn power(self, x: f64, decimals: usize) -> String {
        self.value(x, Kind::Power, decimals)
    }

    /// A cost per stride of a cost model: a work (m g l, or J to
    /// [`SI_COST_DIGITS`] digits) when `is_work`; else the cost model's own
    /// non-dimensional units, in SI too (such a cost has no SI unit).
    pub fn cost(self, x: f64, is_work: bool) -> String {
        match (self, is_work) {
            (Units::Nondim, true) => format!("{x:.6} m g l"),
            (Units::Si(sc), true) => format!("{} J", sig(x * sc.work_j, SI_COST_DIGITS)),
            (_, false) => format!("{x:.6}"),
        }
    }
}

/// What a value measures, for its unit and scale.
#[derive(Debug, Clone, Copy)]
enum Kind {
    Length,
    Time,
    Speed,
    Force,
    Moment,
    Work,
    Power,
}

impl Kind {
    fn nondim_unit(self) -> &'static str {
        match self {
            Kind::Length => "l",
            Kind::Time => "√(l/g)",
            Kind::Speed => "√(g l)",
            Kind::Force => "m g",
            Kind::Moment | Kind::Work => "m g l",
            Kind::Power => "m g √(g l)",
        }
    }

    fn si_unit(self) -> &'static str {
        match self {
            Kind::Length => "m",
            Kind::Time => "s",
            Kind::Speed => "m/s",
            Kind::Force => "N",
            Kind::Moment => "N·m",
            Kind::Work => "J",
            Kind::Power => "W",
        }
    }

    fn scale(self, sc: &Scales) -> f64 {
        match self {
            Kind::Length => sc.length_m,
            Kind::Time => sc.time_s,
            Kind::Speed => sc.velocity_mps,
            Kind::Force => sc.force_n,
            Kind::Moment => sc.moment_nm,
            Kind::Work => sc.work_j,
            Kind::Power => sc.power_w,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits_round_for_reading() {
        assert_eq!(sig(1.2, 3), "1.20");
        assert_eq!(sig(0.8396, 3), "0.840");
        assert_eq!(sig(37.44, 3), "37.4");
        assert_eq!(sig(882.9, 3), "883");
        assert_eq!(sig(9.996, 3), "10.0");
        assert_eq!(sig(-0.0123456, 2), "-0.012");
        assert_eq!(sig(1.5e-5, 2), "1.5e-5");
        assert_eq!(sig(0.0, 3), "0");
        assert_eq!(short(0.33654585156410144), "0.3365");
        assert_eq!(short(1.2999999999999998), "1.3");
        assert_eq!(short(0.39), "0.39");
        assert_eq!(short(30.0), "30");
        assert_eq!(short(9.81), "9.81");
    }

    #[test]
    fn values_carry_their_units() {
        let r = Robot::new(0.9, 30.0, 9.81).unwrap();
        let si = Units::of(Some(&r));
        assert_eq!(si.length(1.3, 4), "1.17 m");
        assert_eq!(si.force(3.0, 4), "883 N");
        assert_eq!(si.cost(0.061943, true), "16.41 J");
        assert_eq!(si.cost(0.5, false), "0.500000");
        let nd = Units::of(None);
        assert_eq!(nd.length(1.3, 4), "1.3000 l");
        assert_eq!(nd.cost(0.061943, true), "0.061943 m g l");
    }
}
