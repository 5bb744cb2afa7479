//! Diagnostic (not a test): landmark mode's reverse estimate R̂(x, l) against the exact R(x, l)
//! on a mesh whose exact symmetrised R is stored (`exact_reference`), and the labels each
//! estimate gives.
//!
//!     cargo run --release --example reverse_estimate_check -- MESH K PREFIX [M]
//!
//! PREFIX.rows is the symmetrised exact R (n × n), PREFIX.labels its labels. The raw fields
//! r(l, ·) of the M (default 64) farthest-point landmarks are flowed on the mesh itself (and
//! cached in PREFIX.fieldsM); the exact reverse value is R(x, l) = 2 R̄(l, x) − R(l, x).
//! Prints, for each estimate, its relative RMS error against the exact R(x, l), the relative
//! RMS error of the affinity W of the rows it gives (overall and by exact label), and the
//! agreement of its labels with the stored ones at the default σ and at exact mode's σ; and
//! where the library's estimate errs (by how far x lies from its landmark in R, and the mean
//! offsets between directions).
//!
//! Measured on camelhead (k = 6, 64 landmarks, flows on the mesh itself; 2026-12-17): the exact
//! R(x, l) gives 99.1 %, the rows R(l, ·) alone 77.7 % (error 0.68), the library's estimate
//! 87.0 % (error 0.197, of W 0.095, a third of that on exact label 2); the gaussian width
//! 0.01 / 0.2 / 0.6 / 1 of the covering radius instead of 1/3 gave errors 0.206 / 0.196 /
//! 0.226 / 0.275 and 83–87 %; interpolating the antisymmetric part 0.185, 87.9 %; the mean of
//! both 0.185, 87.1 %; weights damped by exp(−R(l_a, x)²/2(τσ)²), τ = 0.25 / 0.5 / 1: 0.29 /
//! 0.28 / 0.26, 75–81 %; the best linear map of the estimate and the forward value fitted to
//! the truth (an oracle) 0.187, 86.9 %. Rows from landmarks are smaller than rows towards them
//! (mean R(l, x) 2.64 σ, mean R(x, l) 3.01 σ); most of the error is on vertices in their
//! landmark's plateau. With 128 landmarks the estimate's error halves (0.112) and the labels
//! still fall on the other near-tied partition (83.1 %).

// Index loops walk several arrays (landmarks, vertices, their sources) in step.
#![allow(clippy::needless_range_loop)]

#[path = "../tests/support/mod.rs"]
mod support;
use gcfseg::Progress;
use gcfseg::eval::quality::matched_agreement;
use gcfseg::gcf::metric::{
    ComponentMetric, GcfMetric, MetricMode, farthest_point_sampling_with_distances, gcf_distance,
};
use gcfseg::gcf::segmentation::{GcfParams, component_sigma, gcf_segment};
use gcfseg::geometry::geodesic_distance::EdgeGraph;
use gcfseg::geometry::surface_operators::SurfaceOperators;

fn read_f64(path: &str) -> Option<Vec<f64>> {
    let bytes = std::fs::read(path).ok()?;
    Some(
        bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect(),
    )
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mesh = support::read_mesh(std::path::Path::new(&args[1])).to_mesh();
    let k: usize = args[2].parse().unwrap();
    let prefix = &args[3];
    let m: usize = args.get(4).map_or(64, |a| a.parse().unwrap());
    let n = mesh.n_vertices();
    let all: Vec<u32> = (0..n as u32).collect();
    let stored: Vec<u32> = std::fs::read_to_string(format!("{prefix}.labels"))
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    let sym = read_f64(&format!("{prefix}.rows")).unwrap();
    assert_eq!(sym.len(), n * n);
    let mut p = GcfParams {
        k,
        ..GcfParams::default()
    };
    p.metric.landmarks = m;
    let exact_sigma = component_sigma(
        &ComponentMetric {
            vertices: all.clone(),
            sources: all.clone(),
            exact: true,
            rows: sym.clone(),
            source_weights: vec![1.0; n],
            steps: 0,
            flow_vertices: n,
        },
        0.0,
    );
    let graph = EdgeGraph::new(&SurfaceOperators::new(&mesh, &all).unwrap());
    let (src, distances) = farthest_point_sampling_with_distances(&graph, n, m).unwrap();
    let mut cells = vec![0.0; m];
    for x in 0..n {
        let a = (0..m)
            .min_by(|&a, &b| distances[a * n + x].total_cmp(&distances[b * n + x]))
            .unwrap();
        cells[a] += 1.0;
    }
    let cache = format!("{prefix}.fields{m}");
    let fields = read_f64(&cache).unwrap_or_else(|| {
        let threads = 2;
        let chunks: Vec<Vec<f64>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..threads)
                .map(|t| {
                    let (mesh, src, params) = (&mesh, &src, &p.metric);
                    s.spawn(move || {
                        let mut out = vec![0.0; m * n];
                        for a in (t..m).step_by(threads) {
                            let r = gcf_distance(
                                mesh,
                                src[a] as usize,
                                params,
                                usize::MAX,
                                &mut Progress::none(),
                            )
                            .unwrap();
                            out[a * n..(a + 1) * n].copy_from_slice(&r);
                        }
                        out
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        let mut f = vec![0.0; m * n];
        for (t, c) in chunks.iter().enumerate() {
            for a in (t..m).step_by(threads) {
                f[a * n..(a + 1) * n].copy_from_slice(&c[a * n..(a + 1) * n]);
            }
        }
        let bytes: Vec<u8> = f.iter().flat_map(|x| x.to_le_bytes()).collect();
        std::fs::write(&cache, bytes).unwrap();
        f
    });
    let forward = |a: usize, x: usize| (fields[a * n + x] - fields[a * n + src[a] as usize]).abs();
    let truth = |x: usize, a: usize| 2.0 * sym[src[a] as usize * n + x] - forward(a, x);
    let mut landmark_of = vec![usize::MAX; n];
    for (a, &l) in src.iter().enumerate() {
        landmark_of[l as usize] = a;
    }
    // Agreement and error of rows ½(R(l, x) + R̂(x, l)).
    let evaluate = |name: &str, reverse: &dyn Fn(usize, usize) -> f64| {
        let mut rows = vec![0.0; m * n];
        let (mut err, mut total) = (0.0, 0.0);
        let (mut werr, mut wtotal) = (0.0, 0.0);
        let inv = 1.0 / (2.0 * exact_sigma * exact_sigma);
        let mut by_label = [(0.0f64, 0.0f64); 8];
        for a in 0..m {
            for x in 0..n {
                let back = match landmark_of[x] {
                    usize::MAX => {
                        let r = reverse(x, a);
                        err += (r - truth(x, a)).powi(2);
                        total += truth(x, a).powi(2);
                        let rb = 0.5 * (forward(a, x) + r);
                        let tb = sym[src[a] as usize * n + x];
                        let (we, wt) = ((-rb * rb * inv).exp(), (-tb * tb * inv).exp());
                        werr += (we - wt).powi(2);
                        wtotal += wt * wt;
                        by_label[stored[x] as usize].0 += (we - wt).powi(2);
                        by_label[stored[x] as usize].1 += wt * wt;
                        r
                    }
                    b => forward(b, src[a] as usize),
                };
                rows[a * n + x] = 0.5 * (forward(a, x) + back);
            }
        }
        let metric = |rows: Vec<f64>| GcfMetric {
            params: p.metric,
            components: vec![ComponentMetric {
                vertices: all.clone(),
                sources: src.clone(),
                exact: false,
                rows,
                source_weights: cells.clone(),
                steps: 0,
                flow_vertices: n,
            }],
            n_vertices: n,
            warnings: vec![],
        };
        let mut q = p;
        q.metric.mode = MetricMode::Landmark;
        let lab = |q: &GcfParams, rows: &[f64]| {
            gcf_segment(
                &mesh,
                &metric(rows.to_vec()),
                q,
                usize::MAX,
                &mut Progress::none(),
            )
            .unwrap()
            .vertex_labels
        };
        let own = lab(&q, &rows);
        q.sigma = exact_sigma;
        let at_exact_sigma = lab(&q, &rows);
        println!(
            "{name:<28} rel. RMS error {:.4}, of W {:.4} (by exact label {:?}); agreement {:.4}, at the exact sigma {:.4}",
            (err / total).sqrt(),
            (werr / wtotal).sqrt(),
            by_label
                .iter()
                .map(|e| format!("{:.3}", (e.0 / e.1.max(1e-300)).sqrt()))
                .collect::<Vec<_>>(),
            matched_agreement(&stored, &own),
            matched_agreement(&stored, &at_exact_sigma)
        );
    };
    evaluate("exact", &|x, a| truth(x, a));
    evaluate("rows alone", &|x, a| forward(a, x));
    // The library's estimate (`gcf_metric::reverse_estimate`), written out again.
    let nearest: Vec<f64> = (0..n)
        .map(|x| {
            (0..m)
                .map(|a| distances[a * n + x])
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let radius = nearest.iter().copied().fold(0.0, f64::max);
    let gaussian = |width: f64| {
        let h = width * radius;
        let nearest = &nearest;
        let distances = &distances;
        move |x: usize| -> Vec<(usize, f64)> {
            let mut w: Vec<(usize, f64)> = (0..m)
                .filter_map(|a| {
                    let g = distances[a * n + x] - nearest[x];
                    (g <= 5.0 * h).then(|| (a, (-(g * g) / (2.0 * h * h)).exp()))
                })
                .collect();
            let t: f64 = w.iter().map(|e| e.1).sum();
            w.iter_mut().for_each(|e| e.1 /= t);
            w
        }
    };
    let field = |a: usize, x: usize| fields[a * n + x];
    {
        let weights: Vec<Vec<(usize, f64)>> = (0..n).map(gaussian(1.0 / 3.0)).collect();
        // Error by how far x lies from its nearest landmark in R (same plateau or not).
        let mut buckets = [(0.0f64, 0.0f64, 0.0f64, 0usize); 6];
        for x in 0..n {
            if landmark_of[x] != usize::MAX {
                continue;
            }
            let near = weights[x]
                .iter()
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap()
                .0;
            let d = sym[src[near] as usize * n + x] / exact_sigma;
            let bucket = ((d / 0.25) as usize).min(5);
            let w = &weights[x];
            let at_x: f64 = w.iter().map(|&(a, w)| w * field(a, x)).sum();
            for b in 0..m {
                let at_l: f64 = w.iter().map(|&(a, w)| w * field(a, src[b] as usize)).sum();
                let e = (at_l - at_x).abs();
                let t = truth(x, b);
                buckets[bucket].0 += (e - t).powi(2);
                buckets[bucket].1 += t * t;
                buckets[bucket].2 += e - t;
            }
            buckets[bucket].3 += 1;
        }
        for (i, b) in buckets.iter().enumerate() {
            println!(
                "R(l(x), x)/sigma in [{:.2}, ..): {} vertices, squared error share {:.3}, rel RMS {:.3}, bias {:.4}",
                i as f64 * 0.25,
                b.3,
                b.0,
                (b.0 / b.1).sqrt(),
                b.2 / (b.3 as f64 * m as f64) / exact_sigma
            );
        }
    }
    {
        // Bias of the nearest landmark's value R(l(x), l) against R(x, l), by g_min(x)/radius,
        // over x on their landmark's plateau.
        let mut b = [(0.0f64, 0.0f64, 0usize); 5];
        for x in 0..n {
            if landmark_of[x] != usize::MAX {
                continue;
            }
            let near = (0..m)
                .min_by(|&a, &c| distances[a * n + x].total_cmp(&distances[c * n + x]))
                .unwrap();
            if sym[src[near] as usize * n + x] > 0.25 * exact_sigma {
                continue;
            }
            let i = ((nearest[x] / radius * 5.0) as usize).min(4);
            for c in 0..m {
                if c == near {
                    continue;
                }
                b[i].0 += truth(x, c) - forward(near, src[c] as usize);
                b[i].1 += truth(x, c) - forward(c, x);
                b[i].2 += 1;
            }
        }
        for (i, e) in b.iter().enumerate() {
            println!(
                "g_min/radius {:.1}..: pairs {}, mean R(x,l) - R(l(x),l) = {:.4} sigma, mean R(x,l) - R(l,x) = {:.4} sigma",
                i as f64 / 5.0,
                e.2,
                e.0 / e.2 as f64 / exact_sigma,
                e.1 / e.2 as f64 / exact_sigma
            );
        }
        let mut lm = 0.0;
        let mut all = 0.0;
        for c in 0..m {
            for a in 0..m {
                if a != c {
                    lm += forward(a, src[c] as usize);
                }
            }
            for x in 0..n {
                all += truth(x, c);
            }
        }
        println!(
            "mean R(l_a, l) {:.4} sigma, mean R(x, l) {:.4} sigma, mean R(l, x) {:.4} sigma",
            lm / (m * (m - 1)) as f64 / exact_sigma,
            all / (n * m) as f64 / exact_sigma,
            (0..m)
                .map(|c| (0..n).map(|x| forward(c, x)).sum::<f64>())
                .sum::<f64>()
                / (n * m) as f64
                / exact_sigma
        );
    }
    for width in [1.0 / 3.0] {
        let weights: Vec<Vec<(usize, f64)>> = (0..n).map(gaussian(width)).collect();
        evaluate(&format!("library, width {width:.3}"), &|x, b| {
            let w = &weights[x];
            let at_x: f64 = w.iter().map(|&(a, w)| w * field(a, x)).sum();
            let at_l: f64 = w.iter().map(|&(a, w)| w * field(a, src[b] as usize)).sum();
            (at_l - at_x).abs()
        });
        let est = |x: usize, b: usize| {
            let w = &weights[x];
            let at_x: f64 = w.iter().map(|&(a, w)| w * field(a, x)).sum();
            let at_l: f64 = w.iter().map(|&(a, w)| w * field(a, src[b] as usize)).sum();
            (at_l - at_x).abs()
        };
        let asym = |x: usize, b: usize| {
            let w = &weights[x];
            let d: f64 = w
                .iter()
                .map(|&(a, w)| w * (forward(a, src[b] as usize) - forward(b, src[a] as usize)))
                .sum();
            (forward(b, x) + d).max(0.0)
        };
        evaluate("asymmetry interpolated", &asym);
        evaluate("mean of both", &|x, b| 0.5 * (asym(x, b) + est(x, b)));
        for tau in [0.25, 0.5, 1.0] {
            let damped: Vec<Vec<(usize, f64)>> = (0..n)
                .map(|x| {
                    let mut w: Vec<(usize, f64)> = weights[x]
                        .iter()
                        .map(|&(a, w)| {
                            let r = forward(a, x) / (tau * exact_sigma);
                            (a, w * (-0.5 * r * r).exp())
                        })
                        .collect();
                    let t: f64 = w.iter().map(|e| e.1).sum();
                    if t > 1e-200 {
                        w.iter_mut().for_each(|e| e.1 /= t);
                    } else {
                        w = weights[x].clone();
                    }
                    w
                })
                .collect();
            evaluate(&format!("metric-damped tau {tau}"), &|x, b| {
                let w = &damped[x];
                let at_x: f64 = w.iter().map(|&(a, w)| w * field(a, x)).sum();
                let at_l: f64 = w.iter().map(|&(a, w)| w * field(a, src[b] as usize)).sum();
                (at_l - at_x).abs()
            });
        }
        // Oracle least squares of the truth on [estimate, forward, 1].
        let mut ata = [[0.0f64; 3]; 3];
        let mut atb = [0.0f64; 3];
        for x in 0..n {
            if landmark_of[x] != usize::MAX {
                continue;
            }
            for b in 0..m {
                let f = [est(x, b), forward(b, x), exact_sigma];
                for i in 0..3 {
                    atb[i] += f[i] * truth(x, b);
                    for j in 0..3 {
                        ata[i][j] += f[i] * f[j];
                    }
                }
            }
        }
        let det = |m: [[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let d = det(ata);
        let c: Vec<f64> = (0..3)
            .map(|k| {
                let mut mk = ata;
                for i in 0..3 {
                    mk[i][k] = atb[i];
                }
                det(mk) / d
            })
            .collect();
        println!(
            "oracle fit: {:.3} est + {:.3} forward + {:.3} sigma",
            c[0], c[1], c[2]
        );
        evaluate("oracle linear fit", &|x, b| {
            (c[0] * est(x, b) + c[1] * forward(b, x) + c[2] * exact_sigma).max(0.0)
        });
        let scale = atb[0] / ata[0][0];
        println!("oracle scale {scale:.4}");
        evaluate("oracle scaled estimate", &|x, b| scale * est(x, b));
    }
}
