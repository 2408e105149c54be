//! Property-based fuzzing of the shared-memory decoder: whatever
//! bytes a (buggy, hostile or newer) publisher leaves in a `GaitMessage`,
//! gaitopt's read API (`len`, `samples`, `phases`, the name accessors and the
//! code tables) never panics, never reads past the fixed capacities and
//! returns only what the header's counts allow.

use gaitopt_shm::{
    phase_kind, structure_code, GaitHeader, GaitMessage, MAX_PHASES, MAX_SAMPLES, NAME_CAPACITY,
    SAMPLE_FIELDS,
};
use proptest::prelude::*;

/// Overwrite the header with `bytes` (cycled), and poke `pokes` into the
/// sample arrays. Every bit pattern is a valid header: it holds only
/// integers, floats and byte arrays.
fn message(bytes: &[u8], counts: Option<(u32, u32)>, pokes: &[(usize, u64)]) -> Box<GaitMessage> {
    let mut m = GaitMessage::boxed_zeroed();
    let n = std::mem::size_of::<GaitHeader>();
    // SAFETY: GaitHeader is repr(C) plain data (u32/u64/f64/u8 arrays), for
    // which every byte pattern is a valid value.
    let h = unsafe {
        std::slice::from_raw_parts_mut((&mut m.header as *mut GaitHeader).cast::<u8>(), n)
    };
    if !bytes.is_empty() {
        for (i, b) in h.iter_mut().enumerate() {
            *b = bytes[i % bytes.len()];
        }
    }
    if let Some((samples, phases)) = counts {
        m.header.sample_count = samples;
        m.header.phase_count = phases;
    }
    for &(i, bits) in pokes {
        m.t[i % MAX_SAMPLES] = f64::from_bits(bits);
        m.knee_moment_2[(i * 7) % MAX_SAMPLES] = f64::from_bits(bits.rotate_left(3));
    }
    m
}

fn decode(m: &GaitMessage) {
    let n = m.len();
    assert!(n <= MAX_SAMPLES);
    assert_eq!(m.is_empty(), n == 0);
    assert_eq!(n, (m.header.sample_count as usize).min(MAX_SAMPLES));
    for f in SAMPLE_FIELDS {
        let s = m.samples(f).expect("a layout field");
        assert_eq!(s.len(), n, "{f}");
        // every value is readable (NaN and infinities included)
        let _ = s.iter().map(|v| v.to_bits()).fold(0u64, |a, b| a ^ b);
    }
    for bad in ["", "T", "t ", "knee_moment_3", "header", "\u{0}"] {
        assert!(m.samples(bad).is_none());
    }
    let p = m.phases();
    assert!(p.len() <= MAX_PHASES);
    assert_eq!(p.len(), (m.header.phase_count as usize).min(MAX_PHASES));
    for ph in p {
        let sym = phase_kind::symbol(ph.kind);
        assert!(["s1", "s2", "d", "f", "?"].contains(&sym));
    }
    let _ = m.has_knee_data();
    for name in [
        m.header.structure(),
        m.header.model(),
        m.header.cost_model(),
    ] {
        assert!(name.len() < NAME_CAPACITY + 1);
        assert!(!name.contains('\0'));
    }
    let code = structure_code::of(m.header.structure());
    assert!(code <= 6);
    let _ = m.arrays().len();
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 5000, failure_persistence: Some(Box::new(
        proptest::test_runner::FileFailurePersistence::WithSource("proptest-regressions"))),
        // deterministic unless PROPTEST_RNG_SEED asks for another seed
        rng_seed: match ProptestConfig::default().rng_seed {
            proptest::test_runner::RngSeed::Random => proptest::test_runner::RngSeed::Fixed(0x6a17_0b7e),
            chosen => chosen,
        },
        ..ProptestConfig::default() })]

    #[test]
    fn random_headers_decode_without_panic(
        bytes in prop::collection::vec(any::<u8>(), 0..600),
        counts in prop::option::of((prop_oneof![0u32..5000, Just(u32::MAX), Just(4096), Just(4097)],
                                    prop_oneof![0u32..12, Just(u32::MAX)])),
        pokes in prop::collection::vec((any::<usize>(), any::<u64>()), 0..8),
    ) {
        let m = message(&bytes, counts, &pokes);
        decode(&m);
    }

    #[test]
    fn names_of_any_bytes_decode_to_text_or_empty(
        name in prop::collection::vec(any::<u8>(), NAME_CAPACITY..=NAME_CAPACITY),
    ) {
        let mut m = GaitMessage::boxed_zeroed();
        m.header.structure_name.copy_from_slice(&name);
        m.header.model_name.copy_from_slice(&name);
        m.header.cost_name.copy_from_slice(&name);
        let s = m.header.structure();
        // the text up to the first NUL if that is UTF-8, else empty
        let end = name.iter().position(|&c| c == 0).unwrap_or(NAME_CAPACITY);
        match std::str::from_utf8(&name[..end]) {
            Ok(t) => prop_assert_eq!(s, t),
            Err(_) => prop_assert_eq!(s, ""),
        }
        decode(&m);
    }
}

#[test]
fn regression_extreme_counts_are_clamped() {
    for (s, p) in [(u32::MAX, u32::MAX), (4097, 9), (0, 0), (4096, 8)] {
        let m = message(&[0xff], Some((s, p)), &[(usize::MAX, u64::MAX)]);
        decode(&m);
        assert!(m.len() <= MAX_SAMPLES && m.phases().len() <= MAX_PHASES);
    }
}
