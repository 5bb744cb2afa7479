//! The quality report: segments shapes whose parts are known and prints the Princeton
//! benchmark's measures against the ground truth, so that a change that makes segmentations
//! worse shows.
//!
//! Shapes: chains of 2–5 beads (spheres on thin necks, one part per bead, parts meeting in the
//! middle of each neck) at two resolutions and the dumbbell (two halves), generated as surfaces
//! of revolution (`tests/support`); and `gcfseg::eval::ground_truth_shapes::ground_truth_set()`: a
//! torso with head and four limbs (6 parts), a table (top and 4 legs), a mug with a handle
//! (genus 1), an L and a U bracket (exact polyhedra with sharp creases), each isotropic at two
//! resolutions, anisotropic and adaptively refined.
//!
//! Methods: the Fiedler method (unit and cotangent weights, the given k and the automatic k),
//! the GCF method (the flow's 100 steps; given k and automatic k) and the same pipeline with 0
//! flow steps (plain heat-method geodesic distance; given and automatic k) — the comparison of
//! paper 1's claim that the flow beats the plain geodesic distance.
//!
//!     cargo run --release --example quality_report            # landmark metric (minutes)
//!     cargo run --release --example quality_report -- exact   # exact metric (much longer)
//!
//! Lower is better everywhere; "k" is the number of segments found. Times include the GCF
//! metric once per shape and flow length (the automatic-k run reuses it).
#[path = "../tests/support/mod.rs"]
mod support;

use gcfseg::eval::ground_truth_shapes::ground_truth_set;
use gcfseg::eval::quality::{Quality, compare};
use gcfseg::gcf::metric::{GcfMetric, MetricMode, compute_gcf_metric};
use gcfseg::gcf::segmentation::{GcfParams, gcf_segment};
use gcfseg::{FiedlerParams, Mesh, Progress, SpectrumCache, Weights, fiedler_segment};
use std::time::Instant;

struct Shape {
    name: String,
    family: &'static str,
    mesh: Mesh,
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
                family: "beads, dumbbell",
                mesh: raw.to_mesh(),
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
        family: "beads, dumbbell",
        mesh: raw.to_mesh(),
        truth,
        parts: 2,
    });
    for s in ground_truth_set().expect("the ground-truth shapes") {
        let family = match s.name.split(' ').next().unwrap_or("") {
            "torso" => "torso",
            "table" => "table",
            "mug" => "mug",
            _ => "brackets",
        };
        out.push(Shape {
            parts: s.n_parts(),
            name: s.name,
            family,
            mesh: s.mesh,
            truth: s.face_parts,
        });
    }
    out
}

const FAMILIES: [&str; 5] = ["beads, dumbbell", "torso", "table", "mug", "brackets"];

#[derive(Clone, Copy, PartialEq)]
enum Method {
    Fiedler { weights: Weights, automatic: bool },
    Gcf { steps: u32, automatic: bool },
}

const METHODS: [(&str, Method); 8] = [
    (
        "Fiedler unit",
        Method::Fiedler {
            weights: Weights::Unit,
            automatic: false,
        },
    ),
    (
        "Fiedler cotangent",
        Method::Fiedler {
            weights: Weights::Cotangent,
            automatic: false,
        },
    ),
    (
        "Fiedler unit, auto k",
        Method::Fiedler {
            weights: Weights::Unit,
            automatic: true,
        },
    ),
    (
        "Fiedler cotan, auto k",
        Method::Fiedler {
            weights: Weights::Cotangent,
            automatic: true,
        },
    ),
    (
        "GCF 100 steps",
        Method::Gcf {
            steps: 100,
            automatic: false,
        },
    ),
    (
        "GCF 100 steps, auto k",
        Method::Gcf {
            steps: 100,
            automatic: true,
        },
    ),
    (
        "geodesic (0 steps)",
        Method::Gcf {
            steps: 0,
            automatic: false,
        },
    ),
    (
        "geodesic, auto k",
        Method::Gcf {
            steps: 0,
            automatic: true,
        },
    ),
];

fn fiedler(mesh: &Mesh, k: usize, weights: Weights) -> gcfseg::Result<Vec<u32>> {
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

fn gcf_params(k: usize, steps: u32, mode: MetricMode) -> GcfParams {
    let mut p = GcfParams {
        k,
        ..GcfParams::default()
    };
    p.metric.mode = mode;
    p.metric.flow.iterations = steps;
    p
}

/// The measures of one run, with the segments found and the seconds taken.
struct Run {
    q: Quality,
    secs: f64,
}

fn main() {
    let mode = match std::env::args().nth(1).as_deref() {
        Some("exact") => MetricMode::Exact,
        _ => MetricMode::Landmark,
    };
    let total = Instant::now();
    let shapes = shapes();
    println!(
        "GCF metric mode: {mode:?}; {} shapes generated in {:.1} s",
        shapes.len(),
        total.elapsed().as_secs_f64()
    );
    println!(
        "{:<28} {:>5} {:>2}  {:<22} {:>2} {:>7} {:>7} {:>7} {:>7} {:>7} {:>6}",
        "shape", "verts", "GT", "method", "k", "RI err", "HD", "GCE", "LCE", "CD", "time s"
    );
    // runs[shape][method]
    let mut runs: Vec<Vec<Option<Run>>> = Vec::new();
    for s in &shapes {
        let mut row: Vec<Option<Run>> = Vec::new();
        let mut metrics: Vec<(u32, GcfMetric)> = Vec::new();
        for (name, method) in METHODS {
            let t = Instant::now();
            let labels = match method {
                Method::Fiedler { weights, automatic } => {
                    fiedler(&s.mesh, if automatic { 0 } else { s.parts }, weights)
                }
                Method::Gcf { steps, automatic } => {
                    // One metric per flow length, shared by the given-k and automatic-k runs.
                    if !metrics.iter().any(|m| m.0 == steps) {
                        let p = gcf_params(0, steps, mode);
                        let m = compute_gcf_metric(
                            &s.mesh,
                            &p.metric,
                            usize::MAX,
                            &mut Progress::none(),
                        )
                        .expect("GCF metric");
                        metrics.push((steps, m));
                    }
                    let m = &metrics.iter().find(|m| m.0 == steps).unwrap().1;
                    let k = if automatic { 0 } else { s.parts };
                    let p = gcf_params(k, steps, mode);
                    gcf_segment(&s.mesh, m, &p, usize::MAX, &mut Progress::none())
                        .map(|seg| seg.face_labels)
                }
            };
            let secs = t.elapsed().as_secs_f64();
            let labels = match labels {
                Ok(l) => l,
                Err(e) => {
                    println!(
                        "{:<28} {:>5} {:>2}  {name:<22} failed: {e}",
                        s.name,
                        s.mesh.n_vertices(),
                        s.parts
                    );
                    row.push(None);
                    continue;
                }
            };
            let q = compare(&s.mesh, &labels, &s.truth).expect("labels per face");
            println!(
                "{:<28} {:>5} {:>2}  {name:<22} {:>2} {:>7.4} {:>7.4} {:>7.4} {:>7.4} {:>7.4} {:>6.2}",
                s.name,
                s.mesh.n_vertices(),
                s.parts,
                q.n_segments_a,
                q.rand_index_error,
                q.hamming_distance,
                q.gce,
                q.lce,
                q.cut_discrepancy,
                secs
            );
            row.push(Some(Run { q, secs }));
        }
        runs.push(row);
    }

    let measures = |q: &Quality| {
        [
            q.rand_index_error,
            q.hamming_distance,
            q.gce,
            q.lce,
            q.cut_discrepancy,
        ]
    };
    println!("\n## Means over all {} shapes\n", shapes.len());
    println!("| method | RI error | Hamming | GCE | LCE | cut discrepancy | right k | time s |");
    println!("|---|---|---|---|---|---|---|---|");
    for (i, (name, method)) in METHODS.iter().enumerate() {
        let done: Vec<(&Shape, &Run)> = shapes
            .iter()
            .zip(&runs)
            .filter_map(|(s, r)| r[i].as_ref().map(|r| (s, r)))
            .collect();
        let n = done.len().max(1) as f64;
        let mut m = [0.0; 5];
        for (_, r) in &done {
            for (a, v) in m.iter_mut().zip(measures(&r.q)) {
                *a += v / n;
            }
        }
        let automatic = matches!(
            method,
            Method::Fiedler {
                automatic: true,
                ..
            } | Method::Gcf {
                automatic: true,
                ..
            }
        );
        let right = if automatic {
            let n = done
                .iter()
                .filter(|(s, r)| r.q.n_segments_a == s.parts)
                .count();
            format!("{n}/{}", done.len())
        } else {
            "given".into()
        };
        let secs: f64 = done.iter().map(|(_, r)| r.secs).sum();
        println!(
            "| {name} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {right} | {secs:.1} |",
            m[0], m[1], m[2], m[3], m[4]
        );
    }

    println!("\n## Rand Index error / Hamming distance, means per family\n");
    print!("| method |");
    for f in FAMILIES {
        let n = shapes.iter().filter(|s| s.family == f).count();
        print!(" {f} ({n}) |");
    }
    println!();
    println!("|---|{}", "---|".repeat(FAMILIES.len()));
    for (i, (name, _)) in METHODS.iter().enumerate() {
        print!("| {name} |");
        for f in FAMILIES {
            let rs: Vec<&Run> = shapes
                .iter()
                .zip(&runs)
                .filter(|(s, _)| s.family == f)
                .filter_map(|(_, r)| r[i].as_ref())
                .collect();
            let n = rs.len().max(1) as f64;
            let ri: f64 = rs.iter().map(|r| r.q.rand_index_error).sum::<f64>() / n;
            let hd: f64 = rs.iter().map(|r| r.q.hamming_distance).sum::<f64>() / n;
            print!(" {ri:.3} / {hd:.3} |");
        }
        println!();
    }

    // Paper 1's claim: the flow's metric against plain geodesic distance, shape by shape.
    let index = |name: &str| METHODS.iter().position(|(n, _)| *n == name).unwrap();
    for (flow, plain) in [
        ("GCF 100 steps", "geodesic (0 steps)"),
        ("GCF 100 steps, auto k", "geodesic, auto k"),
    ] {
        let (a, b) = (index(flow), index(plain));
        println!("\n## {flow} against {plain}, per family (RI error: better / equal / worse)\n");
        for f in FAMILIES {
            let (mut better, mut equal, mut worse) = (0, 0, 0);
            for (s, r) in shapes.iter().zip(&runs) {
                if s.family != f {
                    continue;
                }
                if let (Some(x), Some(y)) = (&r[a], &r[b]) {
                    let (u, v) = (x.q.rand_index_error, y.q.rand_index_error);
                    if (u - v).abs() < 1e-4 {
                        equal += 1;
                    } else if u < v {
                        better += 1;
                    } else {
                        worse += 1;
                    }
                }
            }
            println!("- {f}: {better} / {equal} / {worse}");
        }
    }
    println!("\ntotal {:.1} s", total.elapsed().as_secs_f64());
}
