//! The short deterministic part of the fuzz loop over the C API (tests/fuzz_core): fixed
//! seeds and iteration counts, a few seconds in release mode. The bounded random-seed run is
//! `bench/run_fuzz.sh --seconds N`. Any iteration that ever failed is kept below by number.

#[path = "fuzz_core/mod.rs"]
mod fuzz_core;

fn assert_clean(stats: &fuzz_core::Stats) {
    assert!(
        stats.findings.is_empty(),
        "{} finding(s):\n{}",
        stats.findings.len(),
        stats.findings.join("\n")
    );
}

#[test]
fn fuzz_fixed_seeds() {
    let mut stats = fuzz_core::Stats::default();
    for seed in [1u64, 2, 3] {
        fuzz_core::run(seed, 0, 400, 60.0, &mut stats);
    }
    eprintln!(
        "{} iterations, {} segmentations, statuses {:?}",
        stats.iterations, stats.segmented, stats.by_status
    );
    assert_clean(&stats);
    // Iterations that once failed (fixed; see tests/c/test_hostile.c for their C cases).
    let mut again = fuzz_core::Stats::default();
    // (3, 98): the cut discrepancy of a mesh at 1e300 was NaN (in the compare calls).
    for (seed, iteration) in [(1u64, 5754u64), (1, 6343), (1, 12725), (1, 13245), (3, 98)] {
        fuzz_core::run_one(seed, iteration, &mut again);
    }
    assert_clean(&again);
    // The generator reaches the interesting outcomes, not only early rejections.
    assert!(
        stats.segmented > stats.iterations / 10,
        "too few successful segmentations"
    );
    for code in [0, 1, 2, 3, 5, 6, 8] {
        assert!(stats.by_status[code] > 0, "status {code} never returned");
    }
}
