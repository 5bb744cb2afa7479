//! The bounded fuzz run of the C API (not a test): `bench/run_fuzz.sh --seconds N` runs
//!
//!     cargo run --release --example fuzz_ffi -- [--seconds N] [--seed S] [--first I]
//!                                               [--iterations M] [--only I] [--state FILE]
//!
//! Iterations `first, first + 1, …` of seed `S` (default: from the clock, printed) run until
//! `N` seconds (default 10) or `M` iterations. Before each iteration its number is written to
//! `--state FILE`, so that after a crash (a signal: no status can be returned from a
//! segfault) the script can name the iteration; `--only I` re-runs one iteration alone.
//! Findings (panics turned into GCFSEG_INTERNAL_ERROR, broken invariants) are printed and
//! make the exit status 1. See tests/fuzz_core/mod.rs for what is generated and checked.

#[path = "../tests/fuzz_core/mod.rs"]
mod fuzz_core;

use std::io::{Seek, SeekFrom, Write};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let get = |name: &str| -> Option<String> {
        args.iter().position(|a| a == name).map(|i| {
            args.get(i + 1)
                .cloned()
                .unwrap_or_else(|| panic!("{name} needs a value"))
        })
    };
    let seconds: f64 = get("--seconds").map_or(10.0, |s| s.parse().expect("--seconds N"));
    let seed: u64 = get("--seed").map_or_else(
        || {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap()
                .as_nanos() as u64
        },
        |s| s.parse().expect("--seed S"),
    );
    let (first, iterations) = match get("--only") {
        Some(i) => (i.parse().expect("--only I"), 1),
        None => (
            get("--first").map_or(0, |s| s.parse().expect("--first I")),
            get("--iterations").map_or(u64::MAX, |s| s.parse().expect("--iterations M")),
        ),
    };
    let mut state = get("--state").map(|p| std::fs::File::create(p).expect("--state FILE"));
    // Panics inside the library are caught and reported as findings: keep stderr readable.
    std::panic::set_hook(Box::new(|info| eprintln!("panic inside gcfseg: {info}")));

    println!("fuzz_ffi: seed {seed}, iterations from {first}, for up to {seconds} s");
    let mut stats = fuzz_core::Stats::default();
    let start = Instant::now();
    let mut i = first;
    while i - first < iterations && start.elapsed().as_secs_f64() < seconds {
        if let Some(f) = state.as_mut() {
            f.seek(SeekFrom::Start(0)).unwrap();
            write!(f, "{seed} {i:<20}").unwrap();
        }
        fuzz_core::run_one(seed, i, &mut stats);
        i += 1;
    }
    let secs = start.elapsed().as_secs_f64();
    println!(
        "fuzz_ffi: {} iterations in {secs:.1} s ({:.0}/s), {} segmentations succeeded",
        stats.iterations,
        stats.iterations as f64 / secs,
        stats.segmented
    );
    let names = [
        "OK",
        "NULL_POINTER",
        "INVALID_MESH",
        "INVALID_ARGUMENT",
        "NOT_READY",
        "BUFFER_TOO_SMALL",
        "TOO_LARGE",
        "NUMERICAL_FAILURE",
        "CANCELLED",
        "BUSY",
        "INTERNAL_ERROR",
    ];
    let line: Vec<String> = names
        .iter()
        .zip(stats.by_status)
        .map(|(n, c)| format!("{n} {c}"))
        .collect();
    println!("fuzz_ffi: statuses seen: {}", line.join(", "));
    if stats.findings.is_empty() {
        println!("fuzz_ffi: no finding");
    } else {
        println!("fuzz_ffi: {} finding(s):", stats.findings.len());
        for f in &stats.findings {
            println!("  {f}");
        }
        std::process::exit(1);
    }
}
