mod support;
use gcfseg::*;

#[test]
fn quick_big() {
    for (name, sub) in [("cheburashka.off", 2)] {
        let mut raw = support::data_mesh(name);
        for _ in 0..sub {
            raw = support::subdivide(&raw);
        }
        let mesh = raw.to_mesh();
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
            "{name} n={} {:?} count {} eig {:?}",
            mesh.n_vertices(),
            t.elapsed(),
            seg.count,
            seg.components[0].spectrum.eigenvalues
        );
    }
}
