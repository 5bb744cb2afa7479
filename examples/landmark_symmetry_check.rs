//! Diagnostic (not a test): why landmark GCF labels differ from exact ones on a mesh small
//! enough for both. The exact metric is symmetrised, R = (R + Rᵀ)/2; landmark mode only has
//! the rows R(s, ·) of its sources, and the flow is far from symmetric (r(p, x) ≠ r(x, p)).
//! Prints: the exact labels' stability (another k-means seed, σ × 1.2); the relative
//! asymmetry Σ|R − Rᵀ| / Σ R of the relative and of the raw evolved distances; exact labels
//! from the unsymmetrised R; and for 32/64/128 farthest-point landmarks: landmark mode as it
//! is, the Nyström embedding of the *symmetrised* exact rows at the same landmarks, and a
//! reverse estimate R(x, s) ≈ R(l(x), s) with l(x) the landmark nearest x (geodesic Voronoi).
//!
//!     cargo run --release --example landmark_symmetry_check -- tests/data/decimated-knight.off 6
#[path = "../tests/support/mod.rs"]
#[allow(dead_code)]
mod support;
use gcfseg::Progress;
use gcfseg::gcf_metric::{
    ComponentMetric, GcfMetric, MetricMode, compute_gcf_metric, gcf_distance,
};
use gcfseg::gcf_segmentation::{GcfParams, component_sigma, gcf_segment};
use gcfseg::segmentation_quality::matched_agreement;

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
    let raw_mesh = support::read_mesh(std::path::Path::new(&args[1]));
    let k: usize = args[2].parse().unwrap();
    let mesh = raw_mesh.to_mesh();
    let n = mesh.n_vertices();
    let mut p = GcfParams {
        k,
        ..GcfParams::default()
    };
    p.metric.mode = MetricMode::Exact;
    let exact = compute_gcf_metric(&mesh, &p.metric, usize::MAX, &mut Progress::none()).unwrap();
    let seg = |m: &GcfMetric, p: &GcfParams| {
        gcf_segment(&mesh, m, p, usize::MAX, &mut Progress::none())
            .unwrap()
            .vertex_labels
    };
    let whole = |rows: Vec<f64>, sources: Vec<u32>, exact: bool| GcfMetric {
        params: p.metric,
        n_vertices: n,
        components: vec![ComponentMetric {
            vertices: (0..n as u32).collect(),
            sources,
            exact,
            rows,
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
            &seg(&whole(relative.clone(), (0..n as u32).collect(), true), &p)
        )
    );
    for m in [32usize, 64, 128] {
        let mut pl = p;
        pl.metric.mode = MetricMode::Landmark;
        pl.metric.landmarks = m;
        let land =
            compute_gcf_metric(&mesh, &pl.metric, usize::MAX, &mut Progress::none()).unwrap();
        let src = land.components[0].sources.clone();
        let rows = &land.components[0].rows;
        let symmetric_rows: Vec<f64> = src
            .iter()
            .flat_map(|&s| exact.components[0].rows[s as usize * n..(s as usize + 1) * n].to_vec())
            .collect();
        let mut initial = pl.metric;
        initial.flow.iterations = 0;
        let geodesic: Vec<Vec<f64>> = src
            .iter()
            .map(|&s| {
                gcf_distance(
                    &mesh,
                    s as usize,
                    &initial,
                    usize::MAX,
                    &mut Progress::none(),
                )
                .unwrap()
            })
            .collect();
        let mut reverse = rows.clone();
        for x in 0..n {
            let l = (0..m)
                .min_by(|&a, &b| geodesic[a][x].total_cmp(&geodesic[b][x]))
                .unwrap();
            for a in 0..m {
                reverse[a * n + x] = 0.5 * (rows[a * n + x] + rows[l * n + src[a] as usize]);
            }
        }
        println!(
            "{m:>4} landmarks: as computed {:.4}, symmetrised exact rows {:.4}, Voronoi reverse estimate {:.4}",
            matched_agreement(&labels, &seg(&land, &pl)),
            matched_agreement(
                &labels,
                &seg(&whole(symmetric_rows, src.clone(), false), &pl)
            ),
            matched_agreement(&labels, &seg(&whole(reverse, src.clone(), false), &pl)),
        );
    }
}
