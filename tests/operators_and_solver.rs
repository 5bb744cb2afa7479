//! Operators against analytic values, and the sparse eigen solver against exact spectra and
//! the dense reference.
mod support;

use gcfseg::geometry::laplacian::{LocalLaplacian, Weights, laplacian};
use gcfseg::numerics::eigen::{dense_eigenpairs, smallest_nonzero_eigenpairs};
use gcfseg::{Mesh, Progress};
use std::f64::consts::PI;

fn whole(mesh: &Mesh, weights: Weights) -> LocalLaplacian {
    let lap = laplacian(mesh, weights).unwrap();
    let all: Vec<u32> = (0..mesh.n_vertices() as u32).collect();
    LocalLaplacian::restrict(mesh, &lap, &all).unwrap()
}

fn graph(n: usize, edges: impl Iterator<Item = (u32, u32)>) -> LocalLaplacian {
    let mut e: Vec<(u32, u32, f64)> = edges.map(|(a, b)| (a.min(b), a.max(b), 1.0)).collect();
    e.sort_by_key(|x| (x.0, x.1));
    LocalLaplacian {
        n,
        edges: e,
        mass: vec![1.0; n],
    }
}

/// On a regular grid split along one diagonal, the cotangent weights are 1 on axis edges and 0
/// on diagonals, and the lumped mass is h²: M⁻¹L u = −Δu exactly for quadratics.
#[test]
fn cotangent_laplacian_of_a_regular_grid_is_minus_the_laplacian() {
    let (nx, ny) = (12, 9);
    let raw = support::grid(nx, ny);
    let mesh = raw.to_mesh();
    let lap = whole(&mesh, Weights::Cotangent);
    let h2 = 1.0 / (nx * nx) as f64; // square cells need nx == ny for h²; check mass per cell
    let hx = 1.0 / nx as f64;
    let hy = 1.0 / ny as f64;
    for &(i, j, w) in &lap.edges {
        let (p, q) = (raw.positions[i as usize], raw.positions[j as usize]);
        let diagonal = (p[0] - q[0]).abs() > 1e-12 && (p[1] - q[1]).abs() > 1e-12;
        let boundary_edge = (p[0] == q[0] && (p[0] == 0.0 || p[0] == 1.0))
            || (p[1] == q[1] && (p[1] == 0.0 || p[1] == 1.0));
        let expected_axis = if (p[1] - q[1]).abs() < 1e-12 {
            0.5 * (hy / hx + hy / hx)
        } else {
            0.5 * (hx / hy + hx / hy)
        };
        let expected = if diagonal {
            0.0
        } else if boundary_edge {
            expected_axis / 2.0
        } else {
            expected_axis
        };
        assert!(
            (w - expected).abs() < 1e-6,
            "edge {p:?}-{q:?}: weight {w}, expected {expected}"
        );
    }
    let _ = h2;
    // u = x² + y²: Δu = 4 everywhere; M⁻¹ L u = −Δu... with the sign of L = D − W: L u ≈ −M Δu.
    let u: Vec<f64> = raw
        .positions
        .iter()
        .map(|p| p[0] * p[0] + p[1] * p[1])
        .collect();
    let mut lu = vec![0.0; u.len()];
    lap.apply(&u, &mut lu);
    let mut interior = 0;
    for (v, p) in raw.positions.iter().enumerate() {
        if p[0] > 0.0 && p[0] < 1.0 && p[1] > 0.0 && p[1] < 1.0 {
            assert!(
                (lap.mass[v] - hx * hy).abs() < 1e-9 * hx * hy + 1e-8 * 1e-8,
                "mass {}",
                lap.mass[v]
            );
            assert!(
                (lu[v] / lap.mass[v] + 4.0).abs() < 1e-6,
                "vertex {v}: {}",
                lu[v] / lap.mass[v]
            );
            interior += 1;
        }
    }
    assert_eq!(interior, (nx - 1) * (ny - 1));
    // Linear functions are harmonic: L u = 0 at interior vertices.
    let lin: Vec<f64> = raw
        .positions
        .iter()
        .map(|p| 2.0 * p[0] - 3.0 * p[1])
        .collect();
    lap.apply(&lin, &mut lu);
    for (v, p) in raw.positions.iter().enumerate() {
        if p[0] > 0.0 && p[0] < 1.0 && p[1] > 0.0 && p[1] < 1.0 {
            assert!(
                lu[v].abs() < 1e-9,
                "linear function not harmonic at {v}: {}",
                lu[v]
            );
        }
    }
}

#[test]
fn unit_laplacian_counts_each_mesh_edge_once() {
    let mesh = support::data_mesh("bunny.off").to_mesh();
    let lap = whole(&mesh, Weights::Unit);
    assert_eq!(lap.edges.len(), mesh.topology.edges.len());
    // Closed genus-0 triangle mesh: E = 3F/2 and V − E + F = 2.
    let (v, e, f) = (
        mesh.n_vertices() as i64,
        lap.edges.len() as i64,
        mesh.triangles.len() as i64,
    );
    assert_eq!(2 * e, 3 * f);
    assert_eq!(v - e + f, 2);
    let d = lap.degrees();
    assert_eq!(d.iter().sum::<f64>() as i64, 2 * e);
}

/// λ_k of the path P_n is 2 − 2cos(kπ/n), with eigenvector cos(kπ(i + ½)/n).
#[test]
fn path_graph_spectrum_dense_and_sparse() {
    for n in [40usize, 3000] {
        let lap = graph(n, (0..n as u32 - 1).map(|i| (i, i + 1)));
        let pairs =
            smallest_nonzero_eigenpairs(&lap, 3, usize::MAX, &mut Progress::none()).unwrap();
        for k in 1..=3 {
            let exact = 2.0 - 2.0 * (k as f64 * PI / n as f64).cos();
            let got = pairs.values[k - 1];
            assert!(
                (got - exact).abs() <= 1e-8 * exact,
                "n={n} λ{}: {got} vs {exact}",
                k + 1
            );
        }
        let mut exact: Vec<f64> = (0..n)
            .map(|i| (PI * (i as f64 + 0.5) / n as f64).cos())
            .collect();
        let norm = exact.iter().map(|x| x * x).sum::<f64>().sqrt();
        exact.iter_mut().for_each(|x| *x /= norm);
        let dot: f64 = exact
            .iter()
            .zip(&pairs.vectors[0])
            .map(|(a, b)| a * b)
            .sum();
        assert!(
            dot.abs() > 1.0 - 1e-8,
            "n={n}: Fiedler vector off the exact one, |dot| = {dot}"
        );
    }
}

/// The cycle C_n has λ2 = λ3 = 2 − 2cos(2π/n): a repeated Fiedler value.
#[test]
fn cycle_graph_has_a_double_fiedler_value() {
    for n in [30usize, 2000] {
        let lap = graph(n, (0..n as u32).map(|i| (i, (i + 1) % n as u32)));
        let pairs =
            smallest_nonzero_eigenpairs(&lap, 3, usize::MAX, &mut Progress::none()).unwrap();
        let exact = 2.0 - 2.0 * (2.0 * PI / n as f64).cos();
        assert!((pairs.values[0] - exact).abs() <= 1e-8 * exact);
        assert!((pairs.values[1] - exact).abs() <= 1e-8 * exact);
        let exact3 = 2.0 - 2.0 * (4.0 * PI / n as f64).cos();
        assert!((pairs.values[2] - exact3).abs() <= 1e-8 * exact3);
    }
}

fn m_dot(a: &[f64], b: &[f64], m: &[f64]) -> f64 {
    a.iter().zip(b).zip(m).map(|((x, y), w)| x * y * w).sum()
}

/// Krylov–Schur on the grounded Cholesky against a dense eigendecomposition, on real meshes
/// with both weightings (the knight has 502 vertices, above the dense cut-over of 400).
#[test]
fn sparse_solver_matches_dense_reference_on_real_meshes() {
    let knight = support::data_mesh("decimated-knight.off").to_mesh();
    let camel = support::data_mesh("camelhead.off");
    // A slab of the camel head (it crosses the boundary loop) keeps the dense solve affordable.
    let camel_part = {
        let xs: Vec<f64> = camel.positions.iter().map(|p| p[0]).collect();
        let (lo, hi) = xs
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        let faces: Vec<u32> = (0..camel.triangles.len() as u32)
            .filter(|&f| {
                camel.triangles[f as usize]
                    .iter()
                    .all(|&v| xs[v as usize] < lo + 0.2 * (hi - lo))
            })
            .collect();
        gcfseg::geometry::mesh::sub_mesh(&camel.to_mesh(), &faces)
            .unwrap()
            .mesh
    };
    for (name, mesh) in [("knight", &knight), ("camel part", &camel_part)] {
        let comps = gcfseg::fiedler::segmentation::component_vertex_lists(mesh);
        let biggest = comps.iter().max_by_key(|c| c.len()).unwrap();
        for weights in [Weights::Unit, Weights::Cotangent] {
            let lap = laplacian(mesh, weights).unwrap();
            let local = LocalLaplacian::restrict(mesh, &lap, biggest).unwrap();
            assert!(
                local.n > gcfseg::numerics::eigen::DENSE_MAX_VERTICES,
                "{name}: {} vertices",
                local.n
            );
            let sparse =
                smallest_nonzero_eigenpairs(&local, 3, usize::MAX, &mut Progress::none()).unwrap();
            let dense = dense_eigenpairs(&local, 3).unwrap();
            for k in 0..3 {
                let (a, b) = (sparse.values[k], dense.values[k]);
                assert!(
                    (a - b).abs() <= 1e-8 * b,
                    "{name} {weights:?} λ{}: sparse {a} dense {b}",
                    k + 2
                );
            }
            let dot = m_dot(&sparse.vectors[0], &dense.vectors[0], &local.mass);
            assert!(
                dot > 1.0 - 1e-7,
                "{name} {weights:?}: Fiedler vectors differ (M-dot {dot})"
            );
            // Residual of the eigen equation with the true operator.
            let mut lu = vec![0.0; local.n];
            local.apply(&sparse.vectors[0], &mut lu);
            let res: f64 = lu
                .iter()
                .zip(&sparse.vectors[0])
                .zip(&local.mass)
                .map(|((l, u), m)| (l - sparse.values[0] * m * u).powi(2) / m)
                .sum::<f64>()
                .sqrt();
            assert!(
                res <= 1e-6 * sparse.values[0],
                "{name} {weights:?}: residual {res}"
            );
        }
    }
}

#[test]
fn solver_is_bitwise_deterministic_across_threads() {
    let mesh = support::data_mesh("bunny.off").to_mesh();
    let local = whole(&mesh, Weights::Unit);
    let reference =
        smallest_nonzero_eigenpairs(&local, 3, usize::MAX, &mut Progress::none()).unwrap();
    let handles: Vec<_> = (0..2)
        .map(|_| {
            let local = local.clone();
            std::thread::spawn(move || {
                smallest_nonzero_eigenpairs(&local, 3, usize::MAX, &mut Progress::none()).unwrap()
            })
        })
        .collect();
    for h in handles {
        let other = h.join().unwrap();
        assert_eq!(other.values, reference.values);
        assert_eq!(other.vectors, reference.vectors);
    }
}

#[test]
fn memory_limit_is_enforced_before_allocating() {
    let mesh = support::data_mesh("bunny.off").to_mesh();
    let local = whole(&mesh, Weights::Unit);
    let err = smallest_nonzero_eigenpairs(&local, 3, 1 << 20, &mut Progress::none()).unwrap_err();
    assert_eq!(err.kind, gcfseg::ErrorKind::TooLarge, "{}", err.message);
    assert!(err.message.contains("memory limit"), "{}", err.message);
}

#[test]
fn cancel_from_progress_stops_the_solver() {
    let mesh = support::data_mesh("bunny.off").to_mesh();
    let local = whole(&mesh, Weights::Unit);
    let mut calls = 0;
    let mut cb = |_f: f32, _s: &str| {
        calls += 1;
        calls < 3
    };
    let err = smallest_nonzero_eigenpairs(&local, 3, usize::MAX, &mut Progress::new(&mut cb))
        .unwrap_err();
    assert_eq!(err.kind, gcfseg::ErrorKind::Cancelled);
    assert_eq!(
        calls, 3,
        "the cancel takes effect at the report that returned false"
    );
}
