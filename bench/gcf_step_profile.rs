//! Where one GCF flow step spends its time (assembly, numeric factorisation, solve) on a mesh.
//! cargo run --release --example gcf_step_profile -- FILE
#[path = "../tests/support/mod.rs"]
mod support;
use gcfseg::geometry::surface_operators::SurfaceOperators;
use gcfseg::numerics::sparse_cholesky::CholeskyPattern;
use std::time::Instant;

fn main() {
    let path = std::env::args().nth(1).expect("mesh file");
    let raw = support::read_mesh(std::path::Path::new(&path));
    let mesh = raw.to_mesh();
    let vertices: Vec<u32> = (0..mesh.n_vertices() as u32).collect();
    let ops = SurfaceOperators::new(&mesh, &vertices).unwrap();
    let t = Instant::now();
    let pattern = CholeskyPattern::new(ops.n, &ops.edges, usize::MAX).unwrap();
    println!(
        "n {} symbolic {:?} factor MB {}",
        ops.n,
        t.elapsed(),
        pattern.factor_bytes() >> 20
    );
    let mut f = pattern.new_factor().unwrap();
    let mut ws = pattern.new_workspace().unwrap();
    let reps = 20;
    let (mut ta, mut tf, mut ts) = (0.0, 0.0, 0.0);
    for _ in 0..reps {
        let t = Instant::now();
        let vals = f.values_mut();
        vals.iter_mut().for_each(|x| *x = 0.0);
        for v in 0..ops.n {
            vals[pattern.diagonal_slot(v)] = ops.mass[v];
        }
        ops.add_weighted_laplacian(|_| 1.0, 0.01 * ops.total_area, &pattern, vals);
        ta += t.elapsed().as_secs_f64();
        let t = Instant::now();
        f.factorize().unwrap();
        tf += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let mut x = ops.mass.clone();
        f.solve_in_place(&mut x, &mut ws);
        ts += t.elapsed().as_secs_f64();
    }
    let r = reps as f64 * 1e-3;
    println!(
        "assemble {:.3} ms factor {:.3} ms solve {:.3} ms",
        ta / r,
        tf / r,
        ts / r
    );
}
