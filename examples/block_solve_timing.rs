//! One triangular solve pair against a block of 8 interleaved right-hand sides on a mesh's
//! flow matrix (same process, medians of 5 runs of 200).
//! cargo run --release --example block_solve_timing -- FILE
#[path = "../tests/support/mod.rs"]
#[allow(dead_code)]
mod support;
use gcfseg::sparse_cholesky::CholeskyPattern;
use gcfseg::surface_operators::SurfaceOperators;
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
    let mut f = pattern.new_factor().unwrap();
    let vals = f.values_mut();
    for v in 0..ops.n {
        vals[pattern.diagonal_slot(v)] = ops.mass[v];
    }
    ops.add_weighted_laplacian(|_| 1.0, 0.01 * ops.total_area, &pattern, vals);
    f.factorize().unwrap();
    let mut ws = pattern.new_workspace().unwrap();
    const B: usize = 8;
    let rhs: Vec<f64> = (0..ops.n * B)
        .map(|i| ops.mass[i / B] * (1.0 + (i % B) as f64))
        .collect();
    let (mut single, mut block) = (vec![], vec![]);
    let mut x = vec![0.0; ops.n];
    let mut y = rhs.clone();
    let mut permuted = Vec::new();
    let reps = 200;
    for _ in 0..5 {
        let t = Instant::now();
        for _ in 0..reps {
            x.iter_mut().zip(&ops.mass).for_each(|(a, &m)| *a = m);
            f.solve_in_place(&mut x, &mut ws);
        }
        single.push(t.elapsed().as_secs_f64() * 1e3 / reps as f64);
        let t = Instant::now();
        for _ in 0..reps {
            y.copy_from_slice(&rhs);
            f.solve_block8_in_place(&mut y, &mut permuted, &mut ws);
        }
        block.push(t.elapsed().as_secs_f64() * 1e3 / reps as f64);
    }
    let err = (0..ops.n)
        .map(|v| (y[v * B] - x[v]).abs() / x[v].abs().max(1e-300))
        .fold(0.0, f64::max);
    let (s, b) = (median(single), median(block));
    println!(
        "n {}: single solve {s:.3} ms, block of {B} {b:.3} ms ({:.2}× a single, {:.3} ms per right-hand side); column 0 vs single: relative {err:.1e}",
        ops.n,
        b / s,
        b / B as f64
    );
}
