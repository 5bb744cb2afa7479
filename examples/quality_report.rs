//! The quality report (issue 9): segments a set of generated shapes whose parts are known —
//! chains of beads (spheres joined by thin necks, one label per bead, the parts meeting in the
//! middle of each neck) at two resolutions, and the dumbbell (two halves) — with the Fiedler
//! method (unit and cotangent weights, the given k and the automatic k), the GCF method (the
//! flow's 100 steps) and the same pipeline with 0 flow steps (plain heat-method geodesic
//! distance), and prints the Princeton benchmark's measures against the ground truth.
//!
//!     cargo run --release --example quality_report            # landmark metric (fast)
//!     cargo run --release --example quality_report -- exact   # exact metric (minutes)
//!
//! Lower is better everywhere; "k" is the number of segments found.
#[path = "../tests/support/mod.rs"]
#[allow(dead_code)]
mod support;

use gcfseg::gcf_metric::{MetricMode, compute_gcf_metric};
use gcfseg::gcf_segmentation::{GcfParams, gcf_segment};
use gcfseg::segmentation_quality::{Quality, compare};
use gcfseg::{FiedlerParams, Progress, SpectrumCache, Weights, fiedler_segment};
use std::time::Instant;

struct Shape {
    name: String,
    raw: support::RawMesh,
    truth: Vec<u32>,
    parts: usize,
}

fn shapes() -> Vec<Shape> {
    let mut out = Vec::new();
    for (radii, name) in [
        (&[1.0, 1.0][..], "beads-2"),
        (&[1.0, 0.8, 1.0][..], "beads-3"),
        (&[1.0, 0.8, 1.0, 0.9][..], "beads-4"),
        (&[0.9, 1.1, 0.7, 1.0, 0.8][..], "beads-5"),
    ] {
        for step in [0.25, 0.15] {
            let raw = support::beads(radii, 0.6, 0.2, step, 0);
            let truth = support::beads_ground_truth(&raw, radii, 0.6);
            out.push(Shape {
                name: format!("{name} h={step}"),
                raw,
                truth,
                parts: radii.len(),
            });
        }
    }
    let raw = support::dumbbell(0.3, 0.12, 0);
    let truth = raw
        .triangles
        .iter()
        .map(|t| {
            let z: f64 = t.iter().map(|&v| raw.positions[v as usize][2]).sum();
            (z > 0.0) as u32
        })
        .collect();
    out.push(Shape {
        name: "dumbbell".into(),
        raw,
        truth,
        parts: 2,
    });
    out
}

fn fiedler(mesh: &gcfseg::Mesh, k: usize, weights: Weights) -> gcfseg::Result<Vec<u32>> {
    let p = FiedlerParams {
        k,
        weights,
        ..FiedlerParams::default()
    };
    let s = fiedler_segment(
        mesh,
        &p,
        &mut SpectrumCache::default(),
        usize::MAX,
        &mut Progress::none(),
    )?;
    Ok(s.face_labels)
}

fn gcf(
    mesh: &gcfseg::Mesh,
    k: usize,
    iterations: u32,
    mode: MetricMode,
) -> gcfseg::Result<Vec<u32>> {
    let mut p = GcfParams {
        k,
        ..GcfParams::default()
    };
    p.metric.mode = mode;
    p.metric.flow.iterations = iterations;
    let m = compute_gcf_metric(mesh, &p.metric, usize::MAX, &mut Progress::none())?;
    Ok(gcf_segment(mesh, &m, &p, usize::MAX, &mut Progress::none())?.face_labels)
}

fn main() {
    let mode = match std::env::args().nth(1).as_deref() {
        Some("exact") => MetricMode::Exact,
        _ => MetricMode::Landmark,
    };
    println!("GCF metric mode: {mode:?}");
    println!(
        "{:<16} {:>6} {:>2}  {:<22} {:>2} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}",
        "shape", "verts", "GT", "method", "k", "RI err", "HD", "GCE", "LCE", "CD", "time s"
    );
    let methods = [
        "fiedler unit",
        "fiedler cotangent",
        "fiedler unit auto-k",
        "gcf (100 steps)",
        "gcf 0 steps (geodesic)",
    ];
    let mut sums = vec![[0.0f64; 5]; methods.len()];
    let mut runs = vec![0usize; methods.len()];
    for s in shapes() {
        let mesh = s.raw.to_mesh();
        for (i, method) in methods.iter().enumerate() {
            let t = Instant::now();
            let labels = match i {
                0 => fiedler(&mesh, s.parts, Weights::Unit),
                1 => fiedler(&mesh, s.parts, Weights::Cotangent),
                2 => fiedler(&mesh, 0, Weights::Unit),
                3 => gcf(&mesh, s.parts, 100, mode),
                _ => gcf(&mesh, s.parts, 0, mode),
            };
            let secs = t.elapsed().as_secs_f64();
            let labels = match labels {
                Ok(l) => l,
                Err(e) => {
                    println!(
                        "{:<16} {:>6} {:>2}  {method:<22} failed: {e}",
                        s.name,
                        s.raw.positions.len(),
                        s.parts
                    );
                    continue;
                }
            };
            let q: Quality = compare(&mesh, &labels, &s.truth).expect("labels per face");
            println!(
                "{:<16} {:>6} {:>2}  {method:<22} {:>2} {:>7.4} {:>7.4} {:>7.4} {:>7.4} {:>7.4} {:>7.2}",
                s.name,
                s.raw.positions.len(),
                s.parts,
                q.n_segments_a,
                q.rand_index_error,
                q.hamming_distance,
                q.gce,
                q.lce,
                q.cut_discrepancy,
                secs
            );
            for (acc, v) in sums[i].iter_mut().zip([
                q.rand_index_error,
                q.hamming_distance,
                q.gce,
                q.lce,
                q.cut_discrepancy,
            ]) {
                *acc += v;
            }
            runs[i] += 1;
        }
    }
    println!("\nmean over the shapes:");
    for (i, method) in methods.iter().enumerate() {
        let n = runs[i].max(1) as f64;
        let m = sums[i].map(|x| x / n);
        println!(
            "  {method:<22} RI err {:.4}  HD {:.4}  GCE {:.4}  LCE {:.4}  CD {:.4}  ({} shapes)",
            m[0], m[1], m[2], m[3], m[4], runs[i]
        );
    }
}
