//! Time of the GCF flow per source per iteration on a mesh (one thread), with the number of
//! numeric factorisations and PCG iterations it took.
//! cargo run --release --example gcf_flow_timing -- FILE [SOURCES]
//! With DUMP=TAG in the environment, each source's final field is written to
//! $TMPDIR/field_TAG_S.bin (f64, little endian) for comparing solver settings.
#[path = "../tests/support/mod.rs"]
#[allow(dead_code)]
mod support;
use gcfseg::Progress;
use gcfseg::curvature_flow::{Flow, FlowParams};
use gcfseg::geodesic_distance::{DistanceSolver, InitialMetric};
use gcfseg::sparse_cholesky::CholeskyPattern;
use gcfseg::surface_operators::SurfaceOperators;
use std::time::Instant;

fn main() {
    let path = std::env::args().nth(1).expect("mesh file");
    let sources: usize = std::env::args().nth(2).map_or(4, |s| s.parse().unwrap());
    let raw = support::read_mesh(std::path::Path::new(&path));
    let mesh = raw.to_mesh();
    let vertices: Vec<u32> = (0..mesh.n_vertices() as u32).collect();
    let ops = SurfaceOperators::new(&mesh, &vertices).unwrap();
    let pattern = CholeskyPattern::new(ops.n, &ops.edges, usize::MAX).unwrap();
    let solver = DistanceSolver::new(
        InitialMetric::Heat,
        &ops,
        &pattern,
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap();
    let params = FlowParams::default();
    let flow = Flow::new(&ops, &pattern, params);
    let mut ws = flow.workspace().unwrap();
    let mut row = vec![0.0; ops.n];
    let t = Instant::now();
    for s in 0..sources {
        solver
            .distances(&ops, s * ops.n / sources, &mut row, &mut ws.solve)
            .unwrap();
        flow.evolve(&mut row, &mut ws, &|| true).unwrap();
        if let Ok(tag) = std::env::var("DUMP") {
            let bytes: Vec<u8> = row.iter().flat_map(|x| x.to_le_bytes()).collect();
            std::fs::write(
                std::env::temp_dir().join(format!("field_{tag}_{s}.bin")),
                bytes,
            )
            .unwrap();
        }
    }
    let el = t.elapsed().as_secs_f64();
    println!(
        "n {} sources {sources}: {:.3} ms per source per iteration; factorisations {} PCG iterations {} (per step {:.2}), given up {}",
        ops.n,
        el * 1e3 / (sources as f64 * params.iterations as f64),
        ws.factorizations,
        ws.pcg_iterations,
        ws.pcg_iterations as f64 / (sources as f64 * params.iterations as f64),
        ws.gave_up
    );
}
