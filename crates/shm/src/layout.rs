//! The fixed-layout shared-memory payload [`GaitMessage`] and its code tables.
//!
//! The layout is part of gaitopt's interface: `docs/shm.md` lists every field
//! with offset, size and type, `docs/gaitopt_shm.h` is the C mirror and
//! `tools/shm_consumer.py` the ctypes mirror. The unit tests below pin the
//! size and every offset, so a change here that forgets the documents fails.

use super::ShmPublishError;
use gaitopt::search::Solution;
use gaitopt::solution::Samples;
use iceoryx2::prelude::*;
use std::mem::MaybeUninit;

/// The iceoryx2 type name of [`GaitMessage`]; every consumer (C, Python, Rust)
/// must register its payload under exactly this name. The `v2` is
/// [`LAYOUT_VERSION`]: a layout change gets a new name, so an old consumer
/// fails to open the service (`IncompatibleTypes`) instead of misreading it.
pub const TYPE_NAME: &str = "gaitopt::GaitMessage::v2";

/// Value of [`GaitHeader::layout_version`].
pub const LAYOUT_VERSION: u32 = 2;

/// Capacity of every sample array of [`GaitMessage`].
///
/// gaitopt samples every collocation node (intervals + 1 per stance phase) and
/// 17 points per flight arc. The default 240 intervals per single stance give
/// 2·241 + 2·61 = 604 samples for walking (`s1 d s2 d`) and 2·241 + 2·17 = 516
/// for running; 4096 covers walking up to 1600 intervals (2·1601 + 2·401 =
/// 4004). Above it (e.g. 2000 intervals: 5004 samples) publishing is refused
/// with [`ShmPublishError::PayloadTooLarge`]:
/// the payload is never decimated or truncated, so a consumer always sees
/// exactly the samples of `gait.json`.
pub const MAX_SAMPLES: usize = 4096;

/// Capacity of the phase table. Primary structures have at most 4 phases.
pub const MAX_PHASES: usize = 8;

/// Capacity (bytes, including the terminating NUL) of each name field.
pub const NAME_CAPACITY: usize = 32;

/// [`GaitHeader::flags`] bit: the knee arrays hold data (a kneed model);
/// otherwise they are all zero.
pub const FLAG_KNEE_DATA: u32 = 1 << 0;
/// [`GaitHeader::flags`] bit: the gait is left–right symmetric (`symmetric` of the JSON).
pub const FLAG_SYMMETRIC: u32 = 1 << 1;

/// Phase kind codes of [`GaitPhase::kind`]. 0 marks an unused table slot.
pub mod phase_kind {
    /// Unused slot (index ≥ `phase_count`).
    pub const NONE: u32 = 0;
    /// `s1`: single stance on leg 1.
    pub const STANCE_1: u32 = 1;
    /// `s2`: single stance on leg 2.
    pub const STANCE_2: u32 = 2;
    /// `d`: double stance.
    pub const DOUBLE: u32 = 3;
    /// `f`: flight.
    pub const FLIGHT: u32 = 4;

    /// The paper's letter of a code (`s1`, `s2`, `d`, `f`), or `?`.
    pub fn symbol(code: u32) -> &'static str {
        match code {
            STANCE_1 => "s1",
            STANCE_2 => "s2",
            DOUBLE => "d",
            FLIGHT => "f",
            _ => "?",
        }
    }
}

/// Leg model codes of [`GaitHeader::model_code`]; the name is also in
/// [`GaitHeader::model_name`].
pub mod model_code {
    /// A model this table does not know yet: read `model_name`.
    pub const OTHER: u32 = 0;
    /// `telescoping`: springless telescoping actuator (fig. 1a).
    pub const TELESCOPING: u32 = 1;
    /// `kneed`: kneed leg (knee arrays filled, [`super::FLAG_KNEE_DATA`] set).
    pub const KNEED: u32 = 2;
    /// `springy-telescoping`: telescoping actuator with a series spring.
    pub const SPRINGY_TELESCOPING: u32 = 3;
    /// `springy-kneed`: kneed leg with a torsional knee spring (knee arrays filled).
    pub const SPRINGY_KNEED: u32 = 4;
}

/// Cost model codes of [`GaitHeader::cost_code`]; the name is also in
/// [`GaitHeader::cost_name`].
pub mod cost_code {
    /// A cost this table does not know yet: read `cost_name`.
    pub const OTHER: u32 = 0;
    /// `work`: C_w = ∫ (b1 [P]⁺ + b2 [P]⁻) dt.
    pub const WORK: u32 = 1;
    /// `generalized`: C_g = ∫ F_m g(v_m) dt.
    pub const GENERALIZED: u32 = 2;
    /// `minetti-alexander`: C_AM.
    pub const MINETTI_ALEXANDER: u32 = 3;
    /// `force-power`: ∫ F_m^β dt.
    pub const FORCE_POWER: u32 = 4;
}

/// Structure codes of [`GaitHeader::structure_code`]: the six primary
/// structures; the phase table and [`GaitHeader::structure_name`] always hold
/// the structure too.
pub mod structure_code {
    /// Another structure: read the phase table.
    pub const OTHER: u32 = 0;
    /// `s1 f s2 f`: running.
    pub const RUN: u32 = 1;
    /// `s1 d s2 d`: walking.
    pub const WALK: u32 = 2;
    /// `f s1 d s2`: skipping.
    pub const SKIP: u32 = 3;
    /// `s1 d s1 f`.
    pub const S1_D_S1_F: u32 = 4;
    /// `s2 d s1 f`.
    pub const S2_D_S1_F: u32 = 5;
    /// `s2 d s2 f`.
    pub const S2_D_S2_F: u32 = 6;

    /// The code of a structure string such as `"s1 d s2 d"`.
    pub fn of(structure: &str) -> u32 {
        match structure {
            "s1 f s2 f" => RUN,
            "s1 d s2 d" => WALK,
            "f s1 d s2" => SKIP,
            "s1 d s1 f" => S1_D_S1_F,
            "s2 d s1 f" => S2_D_S1_F,
            "s2 d s2 f" => S2_D_S2_F,
            _ => OTHER,
        }
    }
}

/// Solver status codes of [`GaitHeader::status_code`].
pub mod status_code {
    /// Other (never published: only successful gaits are).
    pub const OTHER: u32 = 0;
    /// `converged`.
    pub const CONVERGED: u32 = 1;
    /// `acceptable` (Ipopt's acceptable level).
    pub const ACCEPTABLE: u32 = 2;
}

/// One phase of the stride (24 bytes).
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct GaitPhase {
    /// A [`phase_kind`] code.
    pub kind: u32,
    /// Always 0.
    pub reserved: u32,
    /// Start time within the stride.
    pub start: f64,
    /// Duration.
    pub duration: f64,
}

/// The fixed-size header of a [`GaitMessage`] (456 bytes).
///
/// Version 2 appended `metabolic_cost` and `objective`; `cost_of_transport`
/// is now the exact cost per distance.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct GaitHeader {
    /// [`LAYOUT_VERSION`].
    pub layout_version: u32,
    /// [`FLAG_KNEE_DATA`] | [`FLAG_SYMMETRIC`].
    pub flags: u32,
    /// Sequence number of this publisher: 1, 2, 3, … (restarts at 1 with a new publisher).
    pub sequence: u64,
    /// Publication time, nanoseconds since the UNIX epoch (wall clock).
    pub stamp_ns: u64,
    /// A [`model_code`].
    pub model_code: u32,
    /// A [`cost_code`].
    pub cost_code: u32,
    /// A [`structure_code`].
    pub structure_code: u32,
    /// A [`status_code`].
    pub status_code: u32,
    /// V.
    pub speed: f64,
    /// D.
    pub stride_length: f64,
    /// T = D/V.
    pub period: f64,
    /// Smoothed cost per stride (what the solver sees, without the regularization).
    pub cost: f64,
    /// W⁺ per stride (unsmoothed).
    pub positive_work: f64,
    /// W⁻ per stride (unsmoothed, positive).
    pub negative_work: f64,
    /// `metabolic_cost` / D.
    pub cost_of_transport: f64,
    /// Horizontal foot positions x_c1, x_c2.
    pub foot_positions: [f64; 2],
    /// Largest leg force.
    pub peak_leg_force: f64,
    /// Share of T in double stance.
    pub double_support_fraction: f64,
    /// Share of T in flight.
    pub flight_fraction: f64,
    /// Left–right asymmetry measure.
    pub symmetry_error: f64,
    /// Valid entries of every sample array, ≤ [`MAX_SAMPLES`].
    pub sample_count: u32,
    /// Valid entries of `phases`, ≤ [`MAX_PHASES`].
    pub phase_count: u32,
    /// Phases in stride order; slots ≥ `phase_count` are zero.
    pub phases: [GaitPhase; MAX_PHASES],
    /// Structure, e.g. `s1 d s2 d`: ASCII, NUL-padded.
    pub structure_name: [u8; NAME_CAPACITY],
    /// Leg model name, e.g. `telescoping`: ASCII, NUL-padded.
    pub model_name: [u8; NAME_CAPACITY],
    /// Cost model name, e.g. `work`: ASCII, NUL-padded.
    pub cost_name: [u8; NAME_CAPACITY],
    /// Exact, unsmoothed cost per stride of the cost model (b1 W⁺ + b2 W⁻ for
    /// the work cost). New in version 2.
    pub metabolic_cost: f64,
    /// The solver's objective per stride: `cost` + regularization. New in version 2.
    pub objective: f64,
}

/// One optimal gait in shared memory (426 440 bytes, alignment 8).
///
/// Every array holds `header.sample_count` valid samples (the `samples` of
/// `gait.json`, in the same order, bit for bit); entries beyond are 0. The
/// knee arrays are all 0 unless [`FLAG_KNEE_DATA`] is set.
#[derive(Debug, ZeroCopySend)]
#[repr(C)]
#[type_name("gaitopt::GaitMessage::v2")]
pub struct GaitMessage {
    /// Scalars, codes and the phase table.
    pub header: GaitHeader,
    /// Time since stride start.
    pub t: [f64; MAX_SAMPLES],
    /// Body horizontal position.
    pub x: [f64; MAX_SAMPLES],
    /// Body height.
    pub y: [f64; MAX_SAMPLES],
    /// Horizontal velocity.
    pub vx: [f64; MAX_SAMPLES],
    /// Vertical velocity.
    pub vy: [f64; MAX_SAMPLES],
    /// Compressive force of leg 1.
    pub leg_force_1: [f64; MAX_SAMPLES],
    /// Compressive force of leg 2.
    pub leg_force_2: [f64; MAX_SAMPLES],
    /// Length of leg 1 on the ground, else 0.
    pub leg_length_1: [f64; MAX_SAMPLES],
    /// Length of leg 2 on the ground, else 0.
    pub leg_length_2: [f64; MAX_SAMPLES],
    /// Knee angle of leg 1 (kneed models), else 0.
    pub knee_angle_1: [f64; MAX_SAMPLES],
    /// Knee angle of leg 2 (kneed models), else 0.
    pub knee_angle_2: [f64; MAX_SAMPLES],
    /// Knee moment of leg 1 (kneed models), else 0.
    pub knee_moment_1: [f64; MAX_SAMPLES],
    /// Knee moment of leg 2 (kneed models), else 0.
    pub knee_moment_2: [f64; MAX_SAMPLES],
}

/// The sample arrays of a [`GaitMessage`], in layout order.
pub const SAMPLE_FIELDS: [&str; 13] = [
    "t",
    "x",
    "y",
    "vx",
    "vy",
    "leg_force_1",
    "leg_force_2",
    "leg_length_1",
    "leg_length_2",
    "knee_angle_1",
    "knee_angle_2",
    "knee_moment_1",
    "knee_moment_2",
];

fn arrays(s: &Samples) -> [&Vec<f64>; 13] {
    s.columns().map(|(_, v)| v)
}

fn name(field: &'static str, value: &str) -> Result<[u8; NAME_CAPACITY], ShmPublishError> {
    let b = value.as_bytes();
    if b.len() >= NAME_CAPACITY {
        return Err(ShmPublishError::NameTooLong {
            field,
            value: value.to_string(),
        });
    }
    let mut out = [0u8; NAME_CAPACITY];
    out[..b.len()].copy_from_slice(b);
    Ok(out)
}

fn phase_code(kind: gaitopt::gait::structure::PhaseKind) -> u32 {
    use gaitopt::gait::structure::PhaseKind;
    match kind {
        PhaseKind::Stance1 => phase_kind::STANCE_1,
        PhaseKind::Stance2 => phase_kind::STANCE_2,
        PhaseKind::Double => phase_kind::DOUBLE,
        PhaseKind::Flight => phase_kind::FLIGHT,
    }
}

/// Check that `sol` fits into a [`GaitMessage`]: the checks
/// [`GaitMessage::write_uninit`] makes before touching memory.
pub fn check(sol: &Solution) -> Result<(), ShmPublishError> {
    header(sol, 0, 0).map(|_| ())
}

/// The header of `sol` (all checks included).
pub fn header(sol: &Solution, sequence: u64, stamp_ns: u64) -> Result<GaitHeader, ShmPublishError> {
    let g = &sol.gait;
    let s = &g.samples;
    let n = s.t.len();
    if n > MAX_SAMPLES {
        return Err(ShmPublishError::PayloadTooLarge {
            samples: n,
            max: MAX_SAMPLES,
        });
    }
    if g.phases.len() > MAX_PHASES {
        return Err(ShmPublishError::TooManyPhases {
            phases: g.phases.len(),
            max: MAX_PHASES,
        });
    }
    let knee = !s.knee_angle_1.is_empty()
        || !s.knee_angle_2.is_empty()
        || !s.knee_moment_1.is_empty()
        || !s.knee_moment_2.is_empty();
    for (i, a) in arrays(s).iter().enumerate() {
        let optional = i >= 9 && !knee;
        if a.len() != n && !(optional && a.is_empty()) {
            return Err(ShmPublishError::InconsistentSamples {
                field: SAMPLE_FIELDS[i],
                len: a.len(),
                expected: n,
            });
        }
    }
    let mut phases = [GaitPhase::default(); MAX_PHASES];
    for (slot, p) in phases.iter_mut().zip(&g.phases) {
        *slot = GaitPhase {
            kind: phase_code(p.kind),
            reserved: 0,
            start: p.start,
            duration: p.duration,
        };
    }
    let mut flags = 0;
    if knee {
        flags |= FLAG_KNEE_DATA;
    }
    if g.symmetric {
        flags |= FLAG_SYMMETRIC;
    }
    Ok(GaitHeader {
        layout_version: LAYOUT_VERSION,
        flags,
        sequence,
        stamp_ns,
        model_code: match sol.model.as_str() {
            "telescoping" => model_code::TELESCOPING,
            "kneed" => model_code::KNEED,
            "springy-telescoping" => model_code::SPRINGY_TELESCOPING,
            "springy-kneed" => model_code::SPRINGY_KNEED,
            _ => model_code::OTHER,
        },
        cost_code: match sol.cost_model.as_str() {
            "work" => cost_code::WORK,
            "generalized" => cost_code::GENERALIZED,
            "minetti-alexander" => cost_code::MINETTI_ALEXANDER,
            "force-power" => cost_code::FORCE_POWER,
            _ => cost_code::OTHER,
        },
        structure_code: structure_code::of(&g.structure),
        status_code: match sol.status {
            gaitopt::nlp::Status::Converged => status_code::CONVERGED,
            gaitopt::nlp::Status::Acceptable => status_code::ACCEPTABLE,
            _ => status_code::OTHER,
        },
        speed: sol.speed,
        stride_length: sol.stride_length,
        period: sol.period,
        cost: g.cost,
        positive_work: g.positive_work,
        negative_work: g.negative_work,
        cost_of_transport: g.cost_of_transport,
        foot_positions: g.foot_positions,
        peak_leg_force: g.peak_leg_force,
        double_support_fraction: g.double_support_fraction,
        flight_fraction: g.flight_fraction,
        symmetry_error: g.symmetry_error,
        sample_count: n as u32,
        phase_count: g.phases.len() as u32,
        phases,
        structure_name: name("structure", &g.structure)?,
        model_name: name("model", &sol.model)?,
        cost_name: name("cost model", &sol.cost_model)?,
        metabolic_cost: g.metabolic_cost,
        objective: g.objective,
    })
}

impl GaitMessage {
    /// Size in bytes (426 440).
    pub const SIZE: usize = std::mem::size_of::<GaitMessage>();

    /// Write `sol` into uninitialised memory (a loaned shared-memory sample):
    /// the whole message is zeroed first, so entries beyond `sample_count`
    /// and the knee arrays of a model without knees are 0. On error nothing
    /// is written.
    pub fn write_uninit<'a>(
        slot: &'a mut MaybeUninit<GaitMessage>,
        sol: &Solution,
        sequence: u64,
        stamp_ns: u64,
    ) -> Result<&'a mut GaitMessage, ShmPublishError> {
        let h = header(sol, sequence, stamp_ns)?;
        // SAFETY: GaitMessage consists of integers, floats and byte arrays
        // only (no padding-sensitive invariants, no references), so the
        // all-zero bit pattern is a valid value.
        let m = unsafe {
            slot.as_mut_ptr().write_bytes(0, 1);
            slot.assume_init_mut()
        };
        m.header = h;
        let n = h.sample_count as usize;
        for (dst, src) in m.arrays_mut().into_iter().zip(arrays(&sol.gait.samples)) {
            if !src.is_empty() {
                dst[..n].copy_from_slice(src);
            }
        }
        Ok(m)
    }

    /// Overwrite `self` with `sol` (as [`GaitMessage::write_uninit`]).
    pub fn fill(
        &mut self,
        sol: &Solution,
        sequence: u64,
        stamp_ns: u64,
    ) -> Result<(), ShmPublishError> {
        // SAFETY: MaybeUninit<T> has the layout of T, and write_uninit either
        // leaves the memory untouched (error) or a valid GaitMessage.
        let slot = unsafe { &mut *std::ptr::from_mut(self).cast::<MaybeUninit<GaitMessage>>() };
        Self::write_uninit(slot, sol, sequence, stamp_ns).map(|_| ())
    }

    /// A zeroed message on the heap (for tests and tools).
    pub fn boxed_zeroed() -> Box<GaitMessage> {
        let b = Box::<GaitMessage>::new_uninit();
        // SAFETY: see `write_uninit`: all-zero is a valid GaitMessage.
        unsafe {
            let p = Box::into_raw(b);
            (*p).as_mut_ptr().write_bytes(0, 1);
            Box::from_raw(p.cast::<GaitMessage>())
        }
    }

    /// The sample arrays in [`SAMPLE_FIELDS`] order, full capacity.
    pub fn arrays(&self) -> [&[f64; MAX_SAMPLES]; 13] {
        [
            &self.t,
            &self.x,
            &self.y,
            &self.vx,
            &self.vy,
            &self.leg_force_1,
            &self.leg_force_2,
            &self.leg_length_1,
            &self.leg_length_2,
            &self.knee_angle_1,
            &self.knee_angle_2,
            &self.knee_moment_1,
            &self.knee_moment_2,
        ]
    }

    fn arrays_mut(&mut self) -> [&mut [f64; MAX_SAMPLES]; 13] {
        [
            &mut self.t,
            &mut self.x,
            &mut self.y,
            &mut self.vx,
            &mut self.vy,
            &mut self.leg_force_1,
            &mut self.leg_force_2,
            &mut self.leg_length_1,
            &mut self.leg_length_2,
            &mut self.knee_angle_1,
            &mut self.knee_angle_2,
            &mut self.knee_moment_1,
            &mut self.knee_moment_2,
        ]
    }

    /// Valid samples, `min(sample_count, MAX_SAMPLES)`.
    pub fn len(&self) -> usize {
        (self.header.sample_count as usize).min(MAX_SAMPLES)
    }

    /// Whether the message holds no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The valid part of the sample array `field` (a [`SAMPLE_FIELDS`] name).
    pub fn samples(&self, field: &str) -> Option<&[f64]> {
        let i = SAMPLE_FIELDS.iter().position(|f| *f == field)?;
        Some(&self.arrays()[i][..self.len()])
    }

    /// The valid phases.
    pub fn phases(&self) -> &[GaitPhase] {
        let n = (self.header.phase_count as usize).min(MAX_PHASES);
        &self.header.phases[..n]
    }

    /// Whether the knee arrays hold data.
    pub fn has_knee_data(&self) -> bool {
        self.header.flags & FLAG_KNEE_DATA != 0
    }
}

impl GaitHeader {
    /// `structure_name` as text.
    pub fn structure(&self) -> &str {
        text(&self.structure_name)
    }
    /// `model_name` as text.
    pub fn model(&self) -> &str {
        text(&self.model_name)
    }
    /// `cost_name` as text.
    pub fn cost_model(&self) -> &str {
        text(&self.cost_name)
    }
}

fn text(b: &[u8; NAME_CAPACITY]) -> &str {
    let end = b.iter().position(|&c| c == 0).unwrap_or(NAME_CAPACITY);
    std::str::from_utf8(&b[..end]).unwrap_or("")
}

#[cfg(test)]
mod tests {

    #[test]
    fn layout_order_is_the_samples_column_order() {
        let names: Vec<&str> = Samples::default().columns().map(|(n, _)| n).to_vec();
        assert_eq!(names, SAMPLE_FIELDS);
    }

    use super::*;
    use std::mem::{align_of, offset_of, size_of};

    /// The table of docs/shm.md (and docs/gaitopt_shm.h): (field, offset, size).
    #[test]
    fn layout_matches_the_documented_one() {
        assert_eq!(size_of::<GaitPhase>(), 24);
        assert_eq!(offset_of!(GaitPhase, kind), 0);
        assert_eq!(offset_of!(GaitPhase, reserved), 4);
        assert_eq!(offset_of!(GaitPhase, start), 8);
        assert_eq!(offset_of!(GaitPhase, duration), 16);

        let header: &[(&str, usize, usize)] = &[
            ("layout_version", offset_of!(GaitHeader, layout_version), 0),
            ("flags", offset_of!(GaitHeader, flags), 4),
            ("sequence", offset_of!(GaitHeader, sequence), 8),
            ("stamp_ns", offset_of!(GaitHeader, stamp_ns), 16),
            ("model_code", offset_of!(GaitHeader, model_code), 24),
            ("cost_code", offset_of!(GaitHeader, cost_code), 28),
            ("structure_code", offset_of!(GaitHeader, structure_code), 32),
            ("status_code", offset_of!(GaitHeader, status_code), 36),
            ("speed", offset_of!(GaitHeader, speed), 40),
            ("stride_length", offset_of!(GaitHeader, stride_length), 48),
            ("period", offset_of!(GaitHeader, period), 56),
            ("cost", offset_of!(GaitHeader, cost), 64),
            ("positive_work", offset_of!(GaitHeader, positive_work), 72),
            ("negative_work", offset_of!(GaitHeader, negative_work), 80),
            (
                "cost_of_transport",
                offset_of!(GaitHeader, cost_of_transport),
                88,
            ),
            ("foot_positions", offset_of!(GaitHeader, foot_positions), 96),
            (
                "peak_leg_force",
                offset_of!(GaitHeader, peak_leg_force),
                112,
            ),
            (
                "double_support_fraction",
                offset_of!(GaitHeader, double_support_fraction),
                120,
            ),
            (
                "flight_fraction",
                offset_of!(GaitHeader, flight_fraction),
                128,
            ),
            (
                "symmetry_error",
                offset_of!(GaitHeader, symmetry_error),
                136,
            ),
            ("sample_count", offset_of!(GaitHeader, sample_count), 144),
            ("phase_count", offset_of!(GaitHeader, phase_count), 148),
            ("phases", offset_of!(GaitHeader, phases), 152),
            (
                "structure_name",
                offset_of!(GaitHeader, structure_name),
                344,
            ),
            ("model_name", offset_of!(GaitHeader, model_name), 376),
            ("cost_name", offset_of!(GaitHeader, cost_name), 408),
            (
                "metabolic_cost",
                offset_of!(GaitHeader, metabolic_cost),
                440,
            ),
            ("objective", offset_of!(GaitHeader, objective), 448),
        ];
        for (f, got, want) in header {
            assert_eq!(got, want, "offset of header field {f}");
        }
        assert_eq!(size_of::<GaitHeader>(), 456);
        assert_eq!(align_of::<GaitHeader>(), 8);

        let arrays = [
            offset_of!(GaitMessage, t),
            offset_of!(GaitMessage, x),
            offset_of!(GaitMessage, y),
            offset_of!(GaitMessage, vx),
            offset_of!(GaitMessage, vy),
            offset_of!(GaitMessage, leg_force_1),
            offset_of!(GaitMessage, leg_force_2),
            offset_of!(GaitMessage, leg_length_1),
            offset_of!(GaitMessage, leg_length_2),
            offset_of!(GaitMessage, knee_angle_1),
            offset_of!(GaitMessage, knee_angle_2),
            offset_of!(GaitMessage, knee_moment_1),
            offset_of!(GaitMessage, knee_moment_2),
        ];
        assert_eq!(offset_of!(GaitMessage, header), 0);
        for (i, off) in arrays.iter().enumerate() {
            // docs/shm.md: array i starts at 456 + i · 32768
            assert_eq!(*off, 456 + i * 32768, "offset of {}", SAMPLE_FIELDS[i]);
        }
        assert_eq!(size_of::<GaitMessage>(), 426_440);
        assert_eq!(GaitMessage::SIZE, 426_440);
        assert_eq!(align_of::<GaitMessage>(), 8);
        assert_eq!(
            unsafe { <GaitMessage as ZeroCopySend>::type_name() },
            TYPE_NAME
        );
    }

    #[test]
    fn the_c_header_states_the_same_constants() {
        let h = include_str!("../../../docs/gaitopt_shm.h");
        for needle in [
            format!("#define GAITOPT_SHM_TYPE_NAME \"{TYPE_NAME}\""),
            format!("#define GAITOPT_SHM_MAX_SAMPLES {MAX_SAMPLES}"),
            format!("#define GAITOPT_SHM_MAX_PHASES {MAX_PHASES}"),
            format!(
                "#define GAITOPT_SHM_HISTORY_SIZE {}",
                super::super::HISTORY_SIZE
            ),
            format!(
                "#define GAITOPT_SHM_SUBSCRIBER_MAX_BUFFER_SIZE {}",
                super::super::SUBSCRIBER_MAX_BUFFER_SIZE
            ),
            format!(
                "#define GAITOPT_SHM_MAX_PUBLISHERS {}",
                super::super::MAX_PUBLISHERS
            ),
            format!(
                "#define GAITOPT_SHM_MAX_SUBSCRIBERS {}",
                super::super::MAX_SUBSCRIBERS
            ),
            format!("#define GAITOPT_SHM_MAX_NODES {}", super::super::MAX_NODES),
            "_Static_assert(sizeof(gaitopt_gait_message) == 426440".to_string(),
        ] {
            assert!(h.contains(&needle), "docs/gaitopt_shm.h lacks `{needle}`");
        }
    }

    #[test]
    fn names_are_nul_padded_and_bounded() {
        assert_eq!(text(&name("s", "s1 d s2 d").unwrap()), "s1 d s2 d");
        assert!(matches!(
            name("s", &"x".repeat(32)),
            Err(ShmPublishError::NameTooLong { .. })
        ));
        assert!(name("s", &"x".repeat(31)).is_ok());
    }

    #[test]
    fn structure_codes() {
        assert_eq!(structure_code::of("s1 f s2 f"), structure_code::RUN);
        assert_eq!(structure_code::of("s1 d s2 d"), structure_code::WALK);
        assert_eq!(structure_code::of("f s1 d s2"), structure_code::SKIP);
        assert_eq!(structure_code::of("s1 s2"), structure_code::OTHER);
    }
}
