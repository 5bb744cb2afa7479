//! Preconditioned conjugate gradients on one vector, the loop shared by the single-source
//! flow (`curvature_flow`'s `Flow::pcg`) and the last member of a group's block PCG
//! (`grouped_curvature_flow`'s `pcg_alone`). Each brings its own matrix and preconditioner
//! (`System`); the preconditioner is a Cholesky factor of an earlier or of a mean matrix,
//! scaled by a diagonal where it is not the current matrix's own (`scaled_solve`).
//!
//! The rules of the flows' PCG live here once: converged when ‖r‖ ≤ `PCG_TOLERANCE` ‖b‖,
//! unconverged after `PCG_MAX_ITERATIONS`, a stale factor's run given up as soon as its rate
//! predicts too many more (`not_worth_going_on`), and no preconditioner solve after the
//! last update (the convergence check needs none: it saved one of the ~4.6 solves a step
//! took on camelhead, 6.4 → 5.55 ms per source and step).

use crate::numerics::sparse_cholesky::dot4;

/// Converged when ‖r‖ ≤ this × ‖b‖. Measured on camelhead (11k vertices, 4 sources, 100
/// steps): against fields solved to 1e-11 the largest difference is 1.3e-5 of the field's
/// range on three sources and 8.5e-4 on the fourth, a sensitive one (means ≤ 6e-5; the heat
/// method's own error is ~1e-3). Looser is not safe: the flow amplifies a step's error, and on
/// that source 1e-5 gave 5.9e-3 of the range, 1e-4 gave 0.4.
pub const PCG_TOLERANCE: f64 = 1e-6;
/// PCG gives up after this many iterations and the step is solved by a fresh factorisation.
pub const PCG_MAX_ITERATIONS: usize = 25;
/// A stale factor's PCG is given up earlier, after at least `GIVE_UP_CHECK` iterations, when
/// its mean rate predicts more than `GIVE_UP_REMAINING` to go: a factorisation costs ~10
/// solves, and in the first steps (where φ changes fastest) a factor one step old needed up
/// to 25. Measured on camelhead (4 sources, one thread, same process): 2.78 PCG iterations a
/// step instead of 3.64, 5.2 instead of 5.55 ms per source and step; fields as far from the
/// 1e-11 solutions as before (largest 8.4e-4 of the range on the sensitive source, 8.5e-4
/// before; ≤ 1.3e-5 on the others).
pub const GIVE_UP_CHECK: usize = 3;
pub const GIVE_UP_REMAINING: f64 = 8.0;

/// The give-up rule of a stale factor's PCG (every PCG of the flows): after at least
/// `GIVE_UP_CHECK` iterations, more than `GIVE_UP_REMAINING` still to go.
pub fn not_worth_going_on(rr0: f64, rr: f64, it: usize, b_norm: f64) -> bool {
    it >= GIVE_UP_CHECK && iterations_to_go(rr0, rr, it, b_norm) > GIVE_UP_REMAINING
}

/// Iterations still needed to reach the tolerance at the mean rate so far (infinite when
/// the residual has not decreased).
fn iterations_to_go(rr0: f64, rr: f64, it: usize, b_norm: f64) -> f64 {
    let rate = (rr / rr0).powf(0.5 / it as f64);
    if !(rate < 1.0) {
        return f64::INFINITY;
    }
    (PCG_TOLERANCE * b_norm / rr.sqrt()).ln() / rate.ln()
}

/// A symmetric positive definite system and its preconditioner.
pub(crate) trait System {
    /// q = A p.
    fn apply(&mut self, p: &[f64], q: &mut [f64]);
    /// z = M⁻¹ r.
    fn precondition(&mut self, r: &[f64], z: &mut [f64]);
}

/// z = D M⁻¹ D r with `solve` applying M⁻¹ in place: the factor M of another matrix scaled
/// towards the current one by d (the flows' `scale_stale_factor` and `scale_preconditioner`
/// say how d is chosen), or plain M⁻¹ r without a scale.
#[inline(always)]
pub(crate) fn scaled_solve(
    r: &[f64],
    z: &mut [f64],
    scale: Option<&[f64]>,
    solve: impl FnOnce(&mut [f64]),
) {
    match scale {
        Some(d) => {
            for ((z, &r), &d) in z.iter_mut().zip(r).zip(d) {
                *z = r * d;
            }
            solve(z);
            z.iter_mut().zip(d).for_each(|(z, &d)| *z *= d);
        }
        None => {
            z.copy_from_slice(r);
            solve(z);
        }
    }
}

/// One row's scale d = (m / a)^¼ of a factor whose diagonal entry is m, for a matrix whose
/// diagonal entry is a (the flows' `scale_stale_factor` and `scale_preconditioner`). Both are
/// positive where the matrices are SPD; anything else (a padded or stopped group member), or a
/// ratio beyond f32's range, is left unscaled (1). The roots are taken in f32: an f32 square
/// root is exactly rounded like an f64 one, so every path gives the same bits, and a scale
/// needs no more digits. Measured (perf, camelhead groups, AVX2): the group's scale loop took
/// 6.5 % of the flow with scalar f64 roots, 7 % vectorised in f64, 1.9 % in f32.
#[inline(always)]
pub(crate) fn diagonal_scale(m: f64, a: f64) -> f64 {
    let ratio = (m / a) as f32;
    if ratio > 0.0 && ratio.is_finite() {
        f64::from(ratio.sqrt().sqrt())
    } else {
        1.0
    }
}

/// The iterate x, residual r, preconditioned residual z, direction p and q = A p.
pub(crate) struct Vectors {
    pub x: Vec<f64>,
    pub r: Vec<f64>,
    pub z: Vec<f64>,
    pub p: Vec<f64>,
    pub q: Vec<f64>,
}

impl Vectors {
    pub fn new(n: usize) -> Vectors {
        let zero = || vec![0.0; n];
        Vectors {
            x: zero(),
            r: zero(),
            z: zero(),
            p: zero(),
            q: zero(),
        }
    }
}

/// The scalars of a run: iterations done, r·r at the start and now, r·z and ‖b‖.
#[derive(Clone, Copy, Debug)]
pub(crate) struct State {
    pub done: usize,
    pub rr0: f64,
    pub rr: f64,
    pub rz: f64,
    pub b_norm: f64,
}

impl State {
    fn converged(&self) -> bool {
        self.rr.sqrt() <= PCG_TOLERANCE * self.b_norm
    }
}

/// How a run ended; every variant carries the iterations done.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum End {
    Converged(usize),
    /// A stale preconditioner's rate predicted too many iterations to go.
    GaveUp(usize),
    /// `PCG_MAX_ITERATIONS` reached, or a breakdown (p·Ap ≤ 0).
    Failed(usize),
}

impl End {
    pub fn iterations(self) -> usize {
        match self {
            End::Converged(its) | End::GaveUp(its) | End::Failed(its) => its,
        }
    }
}

/// PCG for A x = b from the first guess in `v.x` (b with ‖b‖ = `b_norm` > 0). The solution,
/// or the last iterate, is left in `v.x`.
#[inline(always)]
pub(crate) fn solve(
    system: &mut impl System,
    v: &mut Vectors,
    b: &[f64],
    b_norm: f64,
    may_give_up: bool,
) -> End {
    system.apply(&v.x, &mut v.q);
    for ((r, &b), &q) in v.r.iter_mut().zip(b).zip(&v.q) {
        *r = b - q;
    }
    let rr = dot4(&v.r, &v.r);
    let mut s = State {
        done: 0,
        rr0: rr,
        rr,
        rz: 0.0,
        b_norm,
    };
    if s.converged() {
        return End::Converged(0);
    }
    system.precondition(&v.r, &mut v.z);
    v.p.copy_from_slice(&v.z);
    s.rz = dot4(&v.r, &v.z);
    iterate(system, v, s, may_give_up)
}

/// The next direction after an update of x and r: z = M⁻¹ r, p = z + (r·z / r·z_old) p.
#[inline(always)]
pub(crate) fn next_direction(system: &mut impl System, v: &mut Vectors, s: &mut State) {
    system.precondition(&v.r, &mut v.z);
    let rz = dot4(&v.r, &v.z);
    let beta = rz / s.rz;
    s.rz = rz;
    for (p, &z) in v.p.iter_mut().zip(&v.z) {
        *p = z + beta * *p;
    }
}

/// CG iterations from the direction `v.p` and the state `s` (a run that `solve` began, or
/// that a block PCG hands over for one of its columns), until it ends.
#[inline(always)]
pub(crate) fn iterate(
    system: &mut impl System,
    v: &mut Vectors,
    mut s: State,
    may_give_up: bool,
) -> End {
    loop {
        if may_give_up && not_worth_going_on(s.rr0, s.rr, s.done, s.b_norm) {
            return End::GaveUp(s.done);
        }
        system.apply(&v.p, &mut v.q);
        let pq = dot4(&v.p, &v.q);
        if !(pq > 0.0) {
            return End::Failed(s.done);
        }
        s.rr = update(v, s.rz / pq);
        s.done += 1;
        if s.converged() {
            return End::Converged(s.done);
        }
        if s.done == PCG_MAX_ITERATIONS {
            return End::Failed(s.done);
        }
        next_direction(system, v, &mut s);
    }
}

/// x += α p and r −= α q, returning the new r·r summed as `dot4` sums it (one pass instead of
/// two over r).
#[inline(always)]
fn update(v: &mut Vectors, alpha: f64) -> f64 {
    let mut acc = [0.0f64; 4];
    let (x, r) = (v.x.chunks_exact_mut(4), v.r.chunks_exact_mut(4));
    let (p, q) = (v.p.chunks_exact(4), v.q.chunks_exact(4));
    let tail = (p.remainder(), q.remainder());
    for ((x, r), (p, q)) in x.zip(r).zip(p.zip(q)) {
        for k in 0..4 {
            x[k] += alpha * p[k];
            r[k] -= alpha * q[k];
            acc[k] += r[k] * r[k];
        }
    }
    let start = v.x.len() - tail.0.len();
    let mut rest = 0.0;
    for ((x, r), (&p, &q)) in v.x[start..]
        .iter_mut()
        .zip(&mut v.r[start..])
        .zip(tail.0.iter().zip(tail.1))
    {
        *x += alpha * p;
        *r -= alpha * q;
        rest += *r * *r;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + rest
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dense SPD matrix with a Jacobi preconditioner, optionally scaled.
    struct Dense {
        a: Vec<Vec<f64>>,
        scale: Option<Vec<f64>>,
    }

    impl System for Dense {
        fn apply(&mut self, p: &[f64], q: &mut [f64]) {
            for (q, row) in q.iter_mut().zip(&self.a) {
                *q = row.iter().zip(p).map(|(a, p)| a * p).sum();
            }
        }
        fn precondition(&mut self, r: &[f64], z: &mut [f64]) {
            let a = &self.a;
            scaled_solve(r, z, self.scale.as_deref(), |z| {
                z.iter_mut().enumerate().for_each(|(i, z)| *z /= a[i][i]);
            });
        }
    }

    /// A 1-D Laplacian plus a varying diagonal, of size n (n not a multiple of 4, so that
    /// `update`'s tail runs).
    fn laplacian_system(n: usize) -> Dense {
        let mut a = vec![vec![0.0; n]; n];
        for i in 0..n {
            a[i][i] = 2.0 + 0.5 * (i as f64).sin().abs();
            if i + 1 < n {
                a[i][i + 1] = -1.0;
                a[i + 1][i] = -1.0;
            }
        }
        Dense { a, scale: None }
    }

    #[test]
    fn solves_to_the_tolerance_with_and_without_a_scale() {
        for scale in [None, Some((0..23).map(|i| 1.0 + 0.01 * i as f64).collect())] {
            let mut system = laplacian_system(23);
            system.scale = scale;
            let exact: Vec<f64> = (0..23).map(|i| (i as f64 * 0.3).cos()).collect();
            let mut b = vec![0.0; 23];
            system.apply(&exact, &mut b);
            let b_norm = dot4(&b, &b).sqrt();
            let mut v = Vectors::new(23);
            let end = solve(&mut system, &mut v, &b, b_norm, false);
            let End::Converged(its) = end else {
                panic!("not converged: {end:?}")
            };
            assert!(its > 1 && its <= 23, "{its} iterations");
            let mut ax = vec![0.0; 23];
            system.apply(&v.x, &mut ax);
            let res = ax.iter().zip(&b).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
            // The loop's r is updated, not recomputed: allow rounding beyond the tolerance.
            assert!(
                res.sqrt() <= 1.01 * PCG_TOLERANCE * b_norm,
                "residual {}",
                res.sqrt()
            );
            let err = v.x.iter().zip(&exact).map(|(x, e)| (x - e).abs());
            assert!(err.fold(0.0, f64::max) < 1e-4);
        }
    }

    #[test]
    fn an_exact_guess_takes_no_iteration_and_a_bad_preconditioner_gives_up() {
        let mut system = laplacian_system(50);
        let exact: Vec<f64> = (0..50).map(|i| 1.0 + i as f64).collect();
        let mut b = vec![0.0; 50];
        system.apply(&exact, &mut b);
        let b_norm = dot4(&b, &b).sqrt();
        let mut v = Vectors::new(50);
        v.x.copy_from_slice(&exact);
        assert_eq!(
            solve(&mut system, &mut v, &b, b_norm, true),
            End::Converged(0)
        );
        // A scale far from the matrix's: the rate is slow, and a stale run gives up, while
        // the same run that may not give up goes on to the end.
        system.scale = Some(
            (0..50)
                .map(|i| if i % 2 == 0 { 30.0 } else { 0.03 })
                .collect(),
        );
        let mut v = Vectors::new(50);
        let given_up = solve(&mut system, &mut v, &b, b_norm, true);
        assert!(
            matches!(given_up, End::GaveUp(its) if its >= 3),
            "{given_up:?}"
        );
        let mut v = Vectors::new(50);
        let end = solve(&mut system, &mut v, &b, b_norm, false);
        assert!(
            matches!(end, End::Converged(its) | End::Failed(its) if its > 8),
            "{end:?}"
        );
    }

    #[test]
    fn update_sums_like_dot4() {
        for n in [0, 3, 4, 17] {
            let f = |k: f64| (0..n).map(|i| (i as f64 * k).sin()).collect::<Vec<f64>>();
            let mut v = Vectors::new(n);
            (v.x, v.r, v.p, v.q) = (f(0.1), f(0.7), f(1.3), f(2.9));
            let (mut x, mut r) = (v.x.clone(), v.r.clone());
            for i in 0..n {
                x[i] += 0.37 * v.p[i];
                r[i] -= 0.37 * v.q[i];
            }
            let rr = update(&mut v, 0.37);
            assert_eq!((v.x, v.r.clone()), (x, r.clone()));
            assert_eq!(rr.to_bits(), dot4(&r, &r).to_bits());
        }
    }
}
