//! Exploration: GCF segmentation of generated and real meshes, exact vs landmark.
#[path = "../tests/support/mod.rs"]
#[allow(dead_code)]
mod support;
use gcfseg::Progress;
use gcfseg::gcf_metric::{MetricMode, compute_gcf_metric};
use gcfseg::gcf_segmentation::{GcfParams, gcf_segment};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let raw = match args.get(1).map(|s| s.as_str()) {
        Some("beads") | None => support::beads(&[1.0, 0.8, 1.0], 0.6, 0.2, 0.15, 0),
        Some("dumbbell") => support::dumbbell(0.3, 0.1, 0),
        Some(p) => support::read_mesh(std::path::Path::new(p)),
    };
    let k: usize = args.get(2).map_or(3, |s| s.parse().unwrap());
    let mesh = raw.to_mesh();
    println!("n = {}", raw.positions.len());
    let mut labels = vec![];
    for mode in [MetricMode::Exact, MetricMode::Landmark] {
        if mode == MetricMode::Exact && raw.positions.len() > 3000 {
            continue;
        }
        let mut p = GcfParams {
            k,
            ..GcfParams::default()
        };
        p.metric.mode = mode;
        let t = std::time::Instant::now();
        let m = compute_gcf_metric(&mesh, &p.metric, usize::MAX, &mut Progress::none()).unwrap();
        let tm = t.elapsed();
        let t = std::time::Instant::now();
        let s = gcf_segment(&mesh, &m, &p, usize::MAX, &mut Progress::none()).unwrap();
        let mut sizes = vec![0; s.count];
        for &l in &s.vertex_labels {
            sizes[l as usize] += 1;
        }
        println!(
            "{mode:?}: metric {tm:?} segment {:?} sizes {sizes:?}",
            t.elapsed()
        );
        labels.push(s.vertex_labels);
    }
    if labels.len() == 2 {
        // agreement after best matching (greedy on the confusion matrix)
        let k = 1 + *labels[0].iter().chain(&labels[1]).max().unwrap() as usize;
        let mut conf = vec![vec![0usize; k]; k];
        for (a, b) in labels[0].iter().zip(&labels[1]) {
            conf[*a as usize][*b as usize] += 1;
        }
        let mut used_a = vec![false; k];
        let mut used_b = vec![false; k];
        let mut agree = 0;
        for _ in 0..k {
            let mut best = (0, 0, 0);
            for a in 0..k {
                for b in 0..k {
                    if !used_a[a] && !used_b[b] && conf[a][b] >= best.0 {
                        best = (conf[a][b], a, b);
                    }
                }
            }
            used_a[best.1] = true;
            used_b[best.2] = true;
            agree += best.0;
        }
        println!("agreement {:.4}", agree as f64 / labels[0].len() as f64);
    }
}
