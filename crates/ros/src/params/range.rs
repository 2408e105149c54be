//! The values a parameter may take: checked at start-up, with the error
//! message naming the range, and written into the parameter reference.

/// A range of an integer parameter: `[lo, hi]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntRange {
    /// Smallest value allowed.
    pub lo: u32,
    /// Largest value allowed.
    pub hi: u32,
}

/// A range of a real parameter: a finite number in `[lo, hi]` or
/// `(lo, hi]`, in `unit`, optionally also 0 for "none".
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NumRange {
    /// Lower bound.
    pub lo: f64,
    /// Whether `lo` itself is excluded.
    pub lo_open: bool,
    /// Upper bound (included).
    pub hi: f64,
    /// Unit written after the interval, e.g. `s`; "" for none.
    pub unit: &'static str,
    /// Whether 0 (none) is allowed besides the interval.
    pub or_zero: bool,
    /// Written after the unit, e.g. ` (0 = none)`.
    pub note: &'static str,
    /// Whether an error message starts with the value given.
    pub echo: bool,
}

/// The range of any parameter, for the documentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// An integer range.
    Int(IntRange),
    /// A real range.
    Num(NumRange),
}

impl IntRange {
    /// `[lo, hi]`.
    pub const fn new(lo: u32, hi: u32) -> Self {
        IntRange { lo, hi }
    }

    /// The range as the docs and error messages write it.
    pub fn describe(&self) -> String {
        format!("[{}, {}]", self.lo, self.hi)
    }

    /// `Err(message)` unless `v` is in the range.
    pub fn check(&self, v: u32) -> Result<(), String> {
        if (self.lo..=self.hi).contains(&v) {
            Ok(())
        } else {
            Err(format!(
                "{v} is out of range: must be in {}",
                self.describe()
            ))
        }
    }
}

impl NumRange {
    /// `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64) -> Self {
        NumRange {
            lo,
            lo_open: false,
            hi,
            unit: "",
            or_zero: false,
            note: "",
            echo: true,
        }
    }

    /// `(lo, hi]`.
    pub const fn above(lo: f64, hi: f64) -> Self {
        NumRange {
            lo_open: true,
            ..NumRange::closed(lo, hi)
        }
    }

    /// In `unit`.
    pub const fn unit(self, unit: &'static str) -> Self {
        NumRange { unit, ..self }
    }

    /// Or 0, meaning none.
    pub const fn or_zero(self) -> Self {
        NumRange {
            or_zero: true,
            ..self
        }
    }

    /// With `note` after the range.
    pub const fn note(self, note: &'static str) -> Self {
        NumRange { note, ..self }
    }

    /// An error message without the value given (kept as the node has
    /// always written it).
    pub const fn without_value(self) -> Self {
        NumRange {
            echo: false,
            ..self
        }
    }

    /// Whether `v` is allowed.
    pub fn contains(&self, v: f64) -> bool {
        let above_lo = if self.lo_open {
            v > self.lo
        } else {
            v >= self.lo
        };
        (self.or_zero && v == 0.0) || (v.is_finite() && above_lo && v <= self.hi)
    }

    /// The range as the docs and error messages write it, e.g.
    /// `(0, 100] m, or 0 for none`.
    pub fn describe(&self) -> String {
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        format!(
            "{}{}, {}]{unit}{}{}",
            if self.lo_open { '(' } else { '[' },
            number(self.lo),
            number(self.hi),
            if self.or_zero { ", or 0 for none" } else { "" },
            self.note
        )
    }

    /// `Err(message)` unless `v` is allowed.
    pub fn check(&self, v: f64) -> Result<(), String> {
        if self.contains(v) {
            return Ok(());
        }
        let range = self.describe();
        Err(if self.echo {
            format!("{v} is not allowed: must be a finite number in {range}")
        } else {
            format!("must be a finite number in {range}")
        })
    }
}

/// A bound as written in docs and messages: `86400`, `0.5`, and `1e6` from
/// a million up.
fn number(x: f64) -> String {
    if x.abs() >= 1e6 {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

impl Range {
    /// The range as the docs write it.
    pub fn describe(&self) -> String {
        match self {
            Range::Int(r) => r.describe(),
            Range::Num(r) => r.describe(),
        }
    }
}

impl From<IntRange> for Range {
    fn from(r: IntRange) -> Self {
        Range::Int(r)
    }
}

impl From<NumRange> for Range {
    fn from(r: NumRange) -> Self {
        Range::Num(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_written_as_the_messages_always_were() {
        assert_eq!(
            IntRange::new(1, 64).check(0).unwrap_err(),
            "0 is out of range: must be in [1, 64]"
        );
        let t = NumRange::closed(0.0, 86_400.0)
            .unit("s")
            .note(" (0 = none)");
        assert!(t.contains(0.0) && t.contains(86_400.0) && !t.contains(-1.0));
        assert!(!t.contains(f64::NAN) && !t.contains(f64::INFINITY));
        assert_eq!(
            t.check(-1.0).unwrap_err(),
            "-1 is not allowed: must be a finite number in [0, 86400] s (0 = none)"
        );
        let l = NumRange::above(0.0, 1e5).unit("kg").or_zero();
        assert!(l.contains(0.0) && l.contains(-0.0) && !l.contains(-1.0));
        assert_eq!(
            l.check(-1.0).unwrap_err(),
            "-1 is not allowed: must be a finite number in (0, 100000] kg, or 0 for none"
        );
        let s = NumRange::above(0.0, 1e6).without_value();
        assert!(!s.contains(0.0));
        assert_eq!(
            s.check(0.0).unwrap_err(),
            "must be a finite number in (0, 1e6]"
        );
        let g = NumRange::above(0.0, 100.0)
            .unit("m/s²")
            .note(" (9.81 on Earth)");
        assert_eq!(
            g.check(f64::NAN).unwrap_err(),
            "NaN is not allowed: must be a finite number in (0, 100] m/s² (9.81 on Earth)"
        );
    }
}
