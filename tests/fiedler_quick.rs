mod support;
use gcfseg::*;

#[test]
fn quick_big() {
    for (name, sub) in [("horse.ply", 0), ("cheburashka.off", 2)] {
        let mut raw = support::data_mesh(name);
        for _ in 0..sub {
            raw = support::subdivide(&raw);
        }
        let t = std::time::Instant::now();
        let mesh = raw.to_mesh();
        let tm = t.elapsed();
        let t = std::time::Instant::now();
        let seg = fiedler_segment(
            &mesh,
            &FiedlerParams::default(),
            &mut SpectrumCache::default(),
            1 << 32,
            &mut Progress::none(),
        )
        .unwrap();
        eprintln!(
            "{name} n={} mesh {:?} seg {:?} count {} eig {:?}",
            mesh.n_vertices(),
            tm,
            t.elapsed(),
            seg.count,
            seg.components[0].spectrum.eigenvalues
        );
    }
}
