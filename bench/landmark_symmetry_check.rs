//! Diagnostic (not a test): landmark GCF labels against exact ones on a mesh small enough for
//! both, and what the reverse values R(x, l) do. The exact metric is symmetrised,
//! R = (R + Rᵀ)/2; landmark mode computes the fields r(l, ·) of its landmarks only, and the
//! flow is far from symmetric (r(p, x) ≠ r(x, p)), so it estimates R(x, l) for x off the
//! landmarks (`gcf_metric`'s reverse estimate).
//!
//! Prints: the exact labels' stability (another k-means seed, σ × 1.2); the relative
//! asymmetry Σ|R − Rᵀ| / Σ R of the relative and of the raw evolved distances; exact labels
//! from the unsymmetrised R; and for 32/64/128 farthest-point landmarks the agreement with the
//! exact labels of landmark rows ½(R(l, x) + R̂(x, l)) with R̂ from
//! * nothing (the rows R(l, ·) alone, landmark mode before the estimate),
//! * the nearest landmark's value R(l(x), l) (l(x) by graph distance: geodesic Voronoi),
//! * the nearest landmark's field taken relative to x, |r_{l(x)}(l) − r_{l(x)}(x)|,
//! * the library's estimate (landmark mode as it is),
//! * the exact R(x, l) (the symmetrised exact rows: the best the Nyström step can do).
//!
//! ```text
//! cargo run --release --example landmark_symmetry_check -- tests/data/decimated-knight.off 6
//! cargo run --release --example landmark_symmetry_check -- beads 3
//! ```
//!
//! A third argument sets the threads (default 0: all cores; the results do not depend on it).
#[path = "../tests/support/mod.rs"]
mod support;
use gcfseg::Progress;
use gcfseg::eval::quality::matched_agreement;
use gcfseg::gcf::metric::{
    ComponentMetric, GcfMetric, MetricMode, compute_gcf_metric,
    farthest_point_sampling_with_distances, gcf_distance,
};
use gcfseg::gcf::segmentation::{GcfParams, component_sigma, gcf_segment};
use gcfseg::geometry::geodesic_distance::EdgeGraph;
use gcfseg::geometry::surface_operators::SurfaceOperators;

fn relative_asymmetry(r: &[f64], n: usize) -> f64 {
    let (mut asym, mut total) = (0.0, 0.0);
    for a in 0..n {
        for b in 0..n {
            asym += (r[a * n + b] - r[b * n + a]).abs();
            total += r[a * n + b];
        }
    }
    asym / total
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let raw_mesh = if args[1] == "beads" {
        support::beads(&[1.0, 0.8, 1.0], 0.6, 0.2, 0.2, 0)
    } else {
        support::read_mesh(std::path::Path::new(&args[1]))
    };
    let k: usize = args[2].parse().unwrap();
    let mesh = raw_mesh.to_mesh();
    let n = mesh.n_vertices();
    let all: Vec<u32> = (0..n as u32).collect();
    let mut p = GcfParams {
        k,
        refine_boundaries: false, // the clustering's labels, as stored exact ones are
        ..GcfParams::default()
    };
    p.metric.mode = MetricMode::Exact;
    p.metric.threads = args.get(3).map_or(0, |t| t.parse().unwrap());
    let exact = compute_gcf_metric(&mesh, &p.metric, usize::MAX, &mut Progress::none()).unwrap();
    let seg = |m: &GcfMetric, p: &GcfParams| {
        gcf_segment(&mesh, m, p, usize::MAX, &mut Progress::none())
            .unwrap()
            .vertex_labels
    };
    let whole =
        |rows: Vec<f64>, sources: Vec<u32>, source_weights: Vec<f64>, exact: bool| GcfMetric {
            params: p.metric,
            n_vertices: n,
            warnings: vec![],
            components: vec![ComponentMetric {
                vertices: all.clone(),
                exact,
                sources,
                rows,
                source_weights,
                steps: 0,
                flow_vertices: n,
            }],
        };
    let labels = seg(&exact, &p);
    let other_seed = GcfParams { seed: 12345, ..p };
    let wider = GcfParams {
        sigma: 1.2 * component_sigma(&exact.components[0], 0.0),
        ..p
    };
    println!(
        "exact: another seed {:.4}, sigma x 1.2 {:.4}",
        matched_agreement(&labels, &seg(&exact, &other_seed)),
        matched_agreement(&labels, &seg(&exact, &wider))
    );
    let mut raw = vec![0.0; n * n];
    let mut relative = vec![0.0; n * n];
    for s in 0..n {
        let r = gcf_distance(&mesh, s, &p.metric, usize::MAX, &mut Progress::none()).unwrap();
        for x in 0..n {
            raw[s * n + x] = r[x];
            relative[s * n + x] = (r[x] - r[s]).abs();
        }
    }
    println!(
        "asymmetry: relative R {:.4}, raw r {:.4}; exact labels from unsymmetrised R {:.4}",
        relative_asymmetry(&relative, n),
        relative_asymmetry(&raw, n),
        matched_agreement(
            &labels,
            &seg(
                &whole(relative.clone(), all.clone(), vec![1.0; n], true),
                &p
            )
        )
    );
    let graph = EdgeGraph::new(&SurfaceOperators::new(&mesh, &all).unwrap());
    for m in [32usize, 64, 128] {
        let mut pl = p;
        pl.metric.mode = MetricMode::Landmark;
        pl.metric.landmarks = m;
        let land =
            compute_gcf_metric(&mesh, &pl.metric, usize::MAX, &mut Progress::none()).unwrap();
        let (src, distances) = farthest_point_sampling_with_distances(&graph, n, m).unwrap();
        assert_eq!(src, land.components[0].sources);
        let m = src.len();
        let mut landmark_of = vec![usize::MAX; n];
        for (a, &l) in src.iter().enumerate() {
            landmark_of[l as usize] = a;
        }
        let nearest: Vec<usize> = (0..n)
            .map(|x| {
                (0..m)
                    .min_by(|&a, &b| distances[a * n + x].total_cmp(&distances[b * n + x]))
                    .unwrap()
            })
            .collect();
        let mut cells = vec![0.0; m];
        nearest.iter().for_each(|&a| cells[a] += 1.0);
        let rel = |s: u32, x: usize| relative[s as usize * n + x];
        let field = |s: u32, x: usize| raw[s as usize * n + x];
        // Rows ½(R(l, x) + R̂(x, l)) off the landmark block, (R + Rᵀ)/2 on it.
        let rows_with = |reverse: &dyn Fn(usize, usize) -> f64| -> Vec<f64> {
            let mut rows = vec![0.0; m * n];
            for b in 0..m {
                for x in 0..n {
                    let back = match landmark_of[x] {
                        usize::MAX => reverse(x, b),
                        c => rel(src[c], src[b] as usize),
                    };
                    rows[b * n + x] = 0.5 * (rel(src[b], x) + back);
                }
            }
            rows
        };
        let agreement = |rows: Vec<f64>| {
            matched_agreement(
                &labels,
                &seg(&whole(rows, src.clone(), cells.clone(), false), &pl),
            )
        };
        let alone = agreement(rows_with(&|x, b| rel(src[b], x)));
        let voronoi = agreement(rows_with(&|x, b| rel(src[nearest[x]], src[b] as usize)));
        let nearest_field = agreement(rows_with(&|x, b| {
            let l = src[nearest[x]];
            (field(l, src[b] as usize) - field(l, x)).abs()
        }));
        let exact_rows = agreement(rows_with(&|x, b| rel(x as u32, src[b] as usize)));
        println!(
            "{m:>4} landmarks: rows R(l, .) alone {alone:.4}, Voronoi R(l(x), l) {voronoi:.4}, \
             nearest field relative to x {nearest_field:.4}, library's estimate {:.4}, \
             exact R(x, l) {exact_rows:.4}",
            matched_agreement(&labels, &seg(&land, &pl)),
        );
    }
}
