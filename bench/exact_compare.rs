//! How firmly exact mode itself decides a segmentation, from `exact_reference`'s stored R (no
//! flows are run: a minute instead of an hour at 11k vertices), and the labels at the current
//! defaults for the benchmark's 10k agreement line.
//!
//!     cargo run --release --example exact_compare -- MESH K PREFIX [OUT.labels]
//!
//! Reads PREFIX.rows (the symmetrised exact R, n × n f64), segments it at the current defaults,
//! prints the agreement with PREFIX.labels (the labels `exact_reference` stored), with other
//! k-means seeds and with other embedding dimensions, and writes the default labels to
//! OUT.labels when given (`tests/data/camelhead_exact_k6.labels` was written so). Measured on
//! camelhead, k = 6 (2026-12-16): with 10 k-means restarts seeds 1–3 gave 94 / 80 / 94 % of
//! the default seed's labels, with 50 (the default) the same labels for every seed; embedding
//! dimension 8 / 12 instead of 6: 96.3 / 97.3 % of the default labels.
//!
//! Also prints the Nyström ceiling: the labels of landmark mode's embedding fed the exact rows
//! at 64 / 128 / 256 farthest-point landmarks (no flows, no reverse estimate), at the default
//! σ (the median weighted by the landmarks' cells) and at the plain median of the rows.
//! Camelhead (2026-12-17): 99.1 / 99.2 / 99.1 % weighted, 82.9 / 83.0 / 83.0 % plain; horse10k
//! 99.4 % either way. With CEILING_ONLY in the environment it stops there. With OTHER=FILE
//! (labels, one per line) it first prints the k-means objective of the stored labels and of
//! FILE's in the embedding exact mode clusters: how near a tie two labellings are (camelhead:
//! 703.8 exact, 705.2 the Nyström alternative, 806 landmark mode's 64-landmark labels;
//! horse10k: 78 exact, 391 the labels of landmark flows on the mesh itself). It prints exact
//! mode's spectrum (eigenvalues and automatic k) first. With SIGMA_SWEEP it prints exact mode's
//! labels' agreement and spectrum at 0.8 … 1.5 × its σ and stops (horse10k: the labels hold up
//! to 1.25 σ and merge two hooves at 1.5 σ). With LABELS_ONLY it writes the default labels to
//! OUT.labels and stops (the stored `*_exact_k4.labels` were written so).
#[path = "../tests/support/mod.rs"]
mod support;
use gcfseg::Progress;
use gcfseg::eval::quality::matched_agreement;
use gcfseg::gcf::metric::{
    ComponentMetric, GcfMetric, MetricMode, farthest_point_sampling_with_distances,
};
use gcfseg::gcf::segmentation::{GcfParams, component_sigma, gcf_segment};
use gcfseg::gcf::spectral_embedding::embed_exact;
use gcfseg::geometry::geodesic_distance::EdgeGraph;
use gcfseg::geometry::surface_operators::SurfaceOperators;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mesh = support::read_mesh(std::path::Path::new(&args[1])).to_mesh();
    let k: usize = args[2].parse().unwrap();
    let prefix = &args[3];
    let n = mesh.n_vertices();
    let stored: Vec<u32> = std::fs::read_to_string(format!("{prefix}.labels"))
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    let rows: Vec<f64> = std::fs::read(format!("{prefix}.rows"))
        .unwrap()
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(rows.len(), n * n, "{prefix}.rows is not n × n");
    let mut p = GcfParams {
        k,
        refine_boundaries: false, // the clustering's labels, as stored exact ones are
        ..GcfParams::default()
    };
    p.metric.mode = MetricMode::Exact;
    let exact = GcfMetric {
        params: p.metric,
        components: vec![ComponentMetric {
            vertices: (0..n as u32).collect(),
            sources: (0..n as u32).collect(),
            exact: true,
            rows,
            source_weights: vec![1.0; n],
            steps: 0,
            flow_vertices: n,
        }],
        n_vertices: n,
        warnings: vec![],
    };
    let labels = |q: &GcfParams| {
        gcf_segment(&mesh, &exact, q, usize::MAX, &mut Progress::none())
            .unwrap()
            .vertex_labels
    };
    let segmentation = gcf_segment(&mesh, &exact, &p, usize::MAX, &mut Progress::none()).unwrap();
    let spectrum = &segmentation.gcf_components[0];
    println!(
        "exact spectrum: automatic k {}, eigenvalues {:.3?}",
        spectrum.automatic_k, spectrum.eigenvalues
    );
    let default = segmentation.vertex_labels;
    println!(
        "defaults ({} restarts): agreement with the stored labels {:.4}",
        p.restarts,
        matched_agreement(&stored, &default)
    );
    if std::env::var_os("SIGMA_SWEEP").is_some() {
        let sigma = component_sigma(&exact.components[0], 0.0);
        for f in [0.8, 0.9, 1.1, 1.25, 1.5] {
            let q = GcfParams {
                sigma: f * sigma,
                ..p
            };
            let s = gcf_segment(&mesh, &exact, &q, usize::MAX, &mut Progress::none()).unwrap();
            println!(
                "exact at sigma x{f}: agreement with the stored labels {:.4}, eigenvalues {:.3?}",
                matched_agreement(&stored, &s.vertex_labels),
                &s.gcf_components[0].eigenvalues[..8]
            );
        }
        return;
    }
    if let (Some(out), Some(_)) = (args.get(4), std::env::var_os("LABELS_ONLY")) {
        let text: String = default.iter().map(|l| format!("{l}\n")).collect();
        std::fs::write(out, text).unwrap();
        return;
    }
    if let Some(other) = std::env::var_os("OTHER") {
        near_tie(&exact, &p, &stored, std::path::Path::new(&other));
    }
    nystrom_ceiling(&mesh, &exact, &p, &stored);
    if std::env::var_os("CEILING_ONLY").is_some() {
        return;
    }
    for restarts in [10, p.restarts] {
        // The default seed's labels at these restarts, once.
        let reference = if restarts == p.restarts {
            default.clone()
        } else {
            labels(&GcfParams { restarts, ..p })
        };
        for seed in 1..4u64 {
            let q = GcfParams {
                restarts,
                seed,
                ..p
            };
            println!(
                "{restarts} restarts, seed {seed}: agreement with seed {} {:.4}",
                p.seed,
                matched_agreement(&reference, &labels(&q))
            );
        }
    }
    for dims in [k + 2, 2 * k] {
        let q = GcfParams { dims, ..p };
        println!(
            "embedding dimension {dims}: agreement with the defaults {:.4}",
            matched_agreement(&default, &labels(&q))
        );
    }
    if let Some(out) = args.get(4) {
        let text: String = default.iter().map(|l| format!("{l}\n")).collect();
        std::fs::write(out, text).unwrap();
    }
}

/// The best the one-shot Nyström step can do: landmark rows taken from the exact (symmetrised)
/// R at m farthest-point landmarks of the mesh itself (no flows, no reverse estimate), at the
/// default σ (the median weighted by the landmarks' cells) and at the plain median of the rows.
fn nystrom_ceiling(mesh: &gcfseg::Mesh, exact: &GcfMetric, p: &GcfParams, stored: &[u32]) {
    let n = mesh.n_vertices();
    let all: Vec<u32> = (0..n as u32).collect();
    let graph = EdgeGraph::new(&SurfaceOperators::new(mesh, &all).unwrap());
    let full = &exact.components[0].rows;
    println!(
        "exact sigma {:.5}",
        component_sigma(&exact.components[0], p.sigma)
    );
    for m in [64usize, 128, 256] {
        let (src, distances) = farthest_point_sampling_with_distances(&graph, n, m).unwrap();
        let mut cells = vec![0.0; src.len()];
        for x in 0..n {
            let a = (0..src.len())
                .min_by(|&a, &b| distances[a * n + x].total_cmp(&distances[b * n + x]))
                .unwrap();
            cells[a] += 1.0;
        }
        let rows: Vec<f64> = src
            .iter()
            .flat_map(|&l| full[l as usize * n..(l as usize + 1) * n].iter().copied())
            .collect();
        let mut q = *p;
        q.metric.mode = MetricMode::Landmark;
        q.metric.landmarks = m;
        for (name, source_weights) in [("cells", cells.clone()), ("plain", vec![1.0; src.len()])] {
            let metric = GcfMetric {
                params: q.metric,
                components: vec![ComponentMetric {
                    vertices: all.clone(),
                    sources: src.clone(),
                    exact: false,
                    rows: rows.clone(),
                    source_weights,
                    steps: 0,
                    flow_vertices: n,
                }],
                n_vertices: n,
                warnings: vec![],
            };
            let labels = gcf_segment(mesh, &metric, &q, usize::MAX, &mut Progress::none())
                .unwrap()
                .vertex_labels;
            println!(
                "Nystrom of the exact rows at {m} landmarks, median weighted by {name}: sigma {:.5}, agreement with the stored labels {:.4}",
                component_sigma(&metric.components[0], q.sigma),
                matched_agreement(stored, &labels)
            );
        }
    }
}

/// How near a tie two labellings are in exact mode's own clustering: the k-means objective
/// (the inertia of each labelling's cluster means) in the embedding exact mode clusters (the
/// leading `dims` coordinates of its embedding, rows scaled to unit length).
fn near_tie(exact: &GcfMetric, p: &GcfParams, stored: &[u32], other: &std::path::Path) {
    let c = &exact.components[0];
    let n = c.vertices.len();
    let other: Vec<u32> = std::fs::read_to_string(other)
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    let sigma = component_sigma(c, p.sigma);
    let dims = if p.dims > 0 { p.dims } else { p.k };
    let e = embed_exact(&c.rows, n, sigma, dims, usize::MAX, &mut Progress::none()).unwrap();
    let mut y = e.coords.clone();
    for row in y.chunks_mut(dims) {
        let norm = row.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 0.0 {
            row.iter_mut().for_each(|x| *x /= norm);
        }
    }
    let inertia = |labels: &[u32]| {
        let k = *labels.iter().max().unwrap() as usize + 1;
        let mut mean = vec![0.0; k * dims];
        let mut count = vec![0.0; k];
        for (i, &l) in labels.iter().enumerate() {
            count[l as usize] += 1.0;
            for d in 0..dims {
                mean[l as usize * dims + d] += y[i * dims + d];
            }
        }
        for l in 0..k {
            for d in 0..dims {
                mean[l * dims + d] /= f64::max(count[l], 1.0);
            }
        }
        (0..n)
            .map(|i| {
                (0..dims)
                    .map(|d| (y[i * dims + d] - mean[labels[i] as usize * dims + d]).powi(2))
                    .sum::<f64>()
            })
            .sum::<f64>()
    };
    println!(
        "near tie: in exact mode's embedding, k-means objective of the stored labels {:.3}, of the other labels {:.3} (agreement {:.4})",
        inertia(stored),
        inertia(&other),
        matched_agreement(stored, &other)
    );
}
