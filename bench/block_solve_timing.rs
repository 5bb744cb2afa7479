//! One f64 triangular solve pair against the f32 block solve of 8 interleaved right-hand
//! sides (the group flow's preconditioner) on a mesh's flow matrix (same process, medians of
//! 5 runs of 200).
//! cargo run --release --example block_solve_timing -- FILE
#[path = "../tests/support/mod.rs"]
mod support;
use gcfseg::geometry::surface_operators::SurfaceOperators;
use gcfseg::numerics::sparse_cholesky::CholeskyPattern;
use std::time::Instant;

fn median(mut t: Vec<f64>) -> f64 {
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn main() {
    let path = std::env::args().nth(1).expect("mesh file");
    let mesh = support::read_mesh(std::path::Path::new(&path)).to_mesh();
    let vertices: Vec<u32> = (0..mesh.n_vertices() as u32).collect();
    let ops = SurfaceOperators::new(&mesh, &vertices).unwrap();
    let pattern = CholeskyPattern::new(ops.n, &ops.edges, usize::MAX).unwrap();
    let mut f = pattern.new_block_factor().unwrap();
    let vals = f.values_mut();
    for v in 0..ops.n {
        vals[pattern.diagonal_slot(v)] = ops.mass[v];
    }
    ops.add_weighted_laplacian(|_| 1.0, 0.01 * ops.total_area, &pattern, vals);
    f.factorize().unwrap();
    let mut ws = pattern.new_workspace().unwrap();
    const B: usize = 8;
    let order = pattern.block_order();
    // Right-hand sides of about unit size, as the group flow passes them.
    let rhs: Vec<f32> = (0..ops.n * B)
        .map(|i| (ops.mass[order[i / B] as usize] / ops.mass[0] * (1.0 + (i % B) as f64)) as f32)
        .collect();
    let (mut single, mut block) = (vec![], vec![]);
    let mut x = vec![0.0; ops.n];
    let mut y = rhs.clone();
    let mut units = 1.0;
    let reps = 200;
    for _ in 0..5 {
        let t = Instant::now();
        for _ in 0..reps {
            for (k, &v) in order.iter().enumerate() {
                x[v as usize] = rhs[k * B] as f64;
            }
            f.solve_in_place(&mut x, &mut ws);
        }
        single.push(t.elapsed().as_secs_f64() * 1e3 / reps as f64);
        let t = Instant::now();
        for _ in 0..reps {
            y.copy_from_slice(&rhs);
            units = f.solve_block8_rounded_in_block_order(&mut y, &mut ws);
        }
        block.push(t.elapsed().as_secs_f64() * 1e3 / reps as f64);
    }
    let largest = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = order
        .iter()
        .enumerate()
        .map(|(k, &v)| (y[k * B] as f64 * units - x[v as usize]).abs() / largest)
        .fold(0.0, f64::max);
    let (s, b) = (median(single), median(block));
    println!(
        "n {}: single f64 solve {s:.3} ms, f32 block of {B} {b:.3} ms ({:.2}× a single, {:.3} ms per right-hand side); column 0 vs single: {err:.1e} of its largest entry",
        ops.n,
        b / s,
        b / B as f64
    );
}
