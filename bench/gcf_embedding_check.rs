//! Exploration: exact (cut) vs uncut vs Nyström embeddings from one exact metric.
#[path = "../tests/support/mod.rs"]
mod support;
use gcfseg::Progress;
use gcfseg::eval::quality::matched_agreement;
use gcfseg::gcf::metric::{MetricMode, MetricParams, compute_gcf_metric};
use gcfseg::gcf::spectral_embedding::{Embedding, default_sigma, embed_exact, embed_landmarks};
use gcfseg::segmentation::kmeans::kmeans;

fn cluster(e: &Embedding, k: usize, seed: u64) -> Vec<u32> {
    let mut c = e.coords.clone();
    for row in c.chunks_mut(e.dims) {
        let n = row.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n > 0.0 {
            row.iter_mut().for_each(|x| *x /= n);
        }
    }
    kmeans(&c, e.n, e.dims, k, 10, seed, &mut Progress::none())
        .unwrap()
        .labels
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let raw = support::read_mesh(std::path::Path::new(&args[1]));
    let k: usize = args[2].parse().unwrap();
    let its: u32 = args.get(3).map_or(100, |s| s.parse().unwrap());
    let mesh = raw.to_mesh();
    let mut p = MetricParams {
        mode: MetricMode::Exact,
        ..MetricParams::default()
    };
    p.flow.iterations = its;
    let m = compute_gcf_metric(&mesh, &p, usize::MAX, &mut Progress::none()).unwrap();
    let c = &m.components[0];
    let n = c.vertices.len();
    let sigma = default_sigma(&c.rows, &c.sources, &c.source_weights, n);
    let none = &mut Progress::none();
    let cut = embed_exact(&c.rows, n, sigma, k, usize::MAX, none).unwrap();
    let uncut = embed_landmarks(&c.rows, &c.sources, n, sigma, k, none).unwrap();
    println!(
        "n {n} sigma {sigma:.4}\ncut eigenvalues {:?}\nuncut eigenvalues {:?}",
        cut.eigenvalues, uncut.eigenvalues
    );
    let lc = cluster(&cut, k, 1);
    let lc2 = cluster(&cut, k, 2);
    let lu = cluster(&uncut, k, 1);
    println!(
        "cut seed1 vs seed2 {:.4}; cut vs uncut {:.4}",
        matched_agreement(&lc, &lc2),
        matched_agreement(&lc, &lu)
    );
    for m_l in [32usize, 64, 128] {
        let step = n / m_l;
        let src: Vec<u32> = (0..m_l).map(|i| (i * step) as u32).collect();
        let rows: Vec<f64> = src
            .iter()
            .flat_map(|&s| c.rows[s as usize * n..(s as usize + 1) * n].to_vec())
            .collect();
        let e = embed_landmarks(&rows, &src, n, sigma, k, none).unwrap();
        let l = cluster(&e, k, 1);
        println!(
            "nystrom {m_l}: eig {:?} vs uncut {:.4} vs cut {:.4}",
            e.eigenvalues
                .iter()
                .map(|x| (x * 1e4).round() / 1e4)
                .collect::<Vec<_>>(),
            matched_agreement(&lu, &l),
            matched_agreement(&lc, &l)
        );
    }
    for f in [0.1, 0.5, 1.0] {
        let cut = embed_exact(&c.rows, n, sigma * f / 0.5, k, usize::MAX, none).unwrap();
        let uncut = embed_landmarks(&c.rows, &c.sources, n, sigma * f / 0.5, k, none).unwrap();
        println!(
            "sigma fraction {f}: cut vs uncut {:.4}, eig cut {:?}",
            matched_agreement(&cluster(&cut, k, 1), &cluster(&uncut, k, 1)),
            cut.eigenvalues
                .iter()
                .map(|x| (x * 1e4).round() / 1e4)
                .collect::<Vec<_>>()
        );
    }
}
