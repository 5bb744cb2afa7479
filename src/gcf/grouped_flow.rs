//! The curvature flow (eqs. 3.5–3.11, as in `curvature_flow`) of a group of up to
//! `GROUP_SIZE` nearby sources at once: exact mode's way of running a flow from every vertex.
//!
//! Why: a flow step is one solve of (S⁻¹A + τ L_w) Φ' = S⁻¹A Φ whose weights 1/|∇φ| depend
//! on the source, and the single-source flow spends most of its time in numeric
//! factorisations (a stale factor preconditions a few steps) and in single-vector
//! triangular solves, both bound by the short loops of a mesh's small supernodes rather than
//! by arithmetic. The fields of neighbouring sources are nearly the same function (they
//! differ near the sources), so one factor of the group's *mean* matrix (weighted towards
//! the members that needed the most iterations, `refactorize_mean`), scaled for each member
//! by its own diagonal (`scale_preconditioner`), preconditions every member's PCG, and the
//! members' vectors are interleaved (x[v · B + c]) so that each
//! triangular solve, product and assembly reads the shared structure once for all B and
//! vectorises across them. The members still solve their own systems to the same
//! `PCG_TOLERANCE`: a member's field differs from its single-source flow by the solver
//! tolerance only (measured in the tests), not by a model change.
//!
//! The members advance in lock step (one PCG iteration of the group is one block solve);
//! a member stops iterating when its own residual is small enough, and stops flowing at its
//! own early stop. Results depend on the group (the preconditioner is the group's), and the
//! groups depend on the mesh only (`source_groups`), never on the thread count.
//!
//! Memory: a group workspace holds 14 vertex vectors, one in f32, and the face norms (about 2
//! more) of 8 members each, and the members' matrix values (about 4 more), besides one
//! member's vectors and values alone: about 1.5 kB per vertex and thread besides its factor
//! and the factor's f32 copy (17 MB at 11k vertices), against R's 8 n² bytes; like the
//! single-source workspace it is not counted against the memory limit.
//!
//! Why one long file: the group's workspace, its mean preconditioner, the block PCG and the
//! interleaved products and assembly share the interleaved vector layout; about a seventh is
//! tests.

use crate::error::{Error, Result};
use crate::gcf::curvature_flow::{Flow, GRADIENT_FLOOR, REFACTOR_AFTER};
use crate::numerics::conjugate_gradients::{self, End, PCG_MAX_ITERATIONS, PCG_TOLERANCE, Vectors};
use crate::numerics::sparse_cholesky::{
    CholeskyFactor, CholeskyPattern, GraphAdjacency, SolveWorkspace, breadth_first_order,
    power_of_two_at_most,
};

/// Sources per group. Measured on camelhead (11k vertices, one thread, 8 groups each the
/// first vertex and its nearest neighbours): groups of 2 / 3 / 5 / 8 needed 4.0 / 4.7 / 5.8 /
/// 7.6 PCG iterations (block solves) per step and took 7.4 / 6.2 / 4.1 / 3.0 ms per source and
/// step, against 5.1 for single-source flows (2.8 iterations on their own stale factor). Even
/// two neighbouring sources' weights 1/|∇φ| differ enough to cost iterations, so larger
/// groups gain only from sharing more; 8 is one AVX-512 register per row, and with 16 a fresh
/// mean factor no longer converged for every member (measured with the members solved one
/// after the other).
pub(crate) const GROUP_SIZE: usize = 8;
const B: usize = GROUP_SIZE;

/// Groups of at most `GROUP_SIZE` vertices, each as compact as the mesh allows: the vertices
/// are visited in breadth-first order (so the grouped region grows as one front), and each
/// vertex not yet grouped takes the ungrouped vertices nearest to it in the graph, within
/// `GROUP_RADIUS` edges. Depends on the mesh only.
pub fn source_groups(n: usize, edges: &[[u32; 2]]) -> Result<Vec<Vec<u32>>> {
    let graph = GraphAdjacency::new(n, edges)?;
    let order = breadth_first_order(&graph.xadj, &graph.adjncy);
    let mut grouped = vec![false; n];
    let mut seen = vec![usize::MAX; n];
    let mut groups = Vec::with_capacity(n / B + 1);
    let mut front = Vec::new();
    for &root in &order {
        if grouped[root] {
            continue;
        }
        let mut group = Vec::with_capacity(B);
        front.clear();
        front.push((root as u32, 0usize));
        seen[root] = root;
        let mut head = 0;
        while head < front.len() && group.len() < B {
            let (v, depth) = front[head];
            head += 1;
            if !grouped[v as usize] {
                grouped[v as usize] = true;
                group.push(v);
            }
            if depth == GROUP_RADIUS {
                continue;
            }
            for &u in graph.neighbours(v as usize) {
                if seen[u as usize] != root {
                    seen[u as usize] = root;
                    front.push((u, depth + 1));
                }
            }
        }
        groups.push(group);
    }
    Ok(groups)
}

/// How far (in edges) a group reaches from its first vertex. Measured on camelhead (11 381
/// vertices; one thread, 48 groups spread over the mesh): radius 2 / 3 / 4 left 1060 / 1382
/// / 1407 of the 1565 / 1452 / 1434 groups full and took 3.60 / 2.82 / 3.32 ms per source and
/// step (a fuller group shares more; a wider one needs more PCG iterations: 8.6 / 7.4 / 8.9).
const GROUP_RADIUS: usize = 3;

/// Per-thread buffers of the group flow: B-interleaved vectors and matrices, one factor.
pub struct GroupWorkspace<'p> {
    factor: CholeskyFactor<'p>,
    pub solve: SolveWorkspace,
    /// The members' matrix values (slot · B + c), face |∇φ| (f · B + c) and vertex S (v · B + c).
    values: Vec<f64>,
    grad_norm: Vec<f64>,
    vertex_grad: Vec<f64>,
    /// Σ of the face areas at each vertex (S_i's weights; constant).
    vertex_area: Vec<f64>,
    phi: Vec<f64>,
    /// S⁻¹A Φ of every member (in vertex and in block order), and the solutions of the step.
    rhs: Vec<f64>,
    rhs_block: Vec<f64>,
    next: Vec<f64>,
    previous: Vec<f64>,
    older: Vec<f64>,
    guess: Vec<f64>,
    x: Vec<f64>,
    r: Vec<f64>,
    z: Vec<f64>,
    /// D r in f32 and block order, the block solve's right-hand sides (`precondition`).
    z32: Vec<f32>,
    p: Vec<f64>,
    q: Vec<f64>,
    floor: [f64; B],
    /// Each member's diagonal scaling of the group's factor, per row in block order
    /// (`scale_preconditioner`).
    scale: Vec<f64>,
    /// One member's matrix and PCG vectors, contiguous in block order (`pcg_alone`).
    alone: Alone,
    /// Members still flowing (not padding, not constant, not stopped early).
    live: [bool; B],
    refactor: bool,
    /// PCG iterations each member needed in its last solve (`PCG_MAX_ITERATIONS` if it did
    /// not converge): its weight in the next mean factor.
    member_iterations: [usize; B],
    /// Numeric factorisations, PCG iterations of the group (block solves) and stale-factor
    /// PCG runs given up, so far (for benchmarks).
    pub factorizations: u64,
    pub pcg_iterations: u64,
    pub gave_up: u64,
    /// PCG solves whose last active member went on alone (`pcg_alone`).
    pub finished_alone: u64,
}

/// A member's own matrix values (slot order), its scaling of the group's factor and its PCG
/// vectors (block order).
struct Alone {
    values: Vec<f64>,
    scale: Vec<f64>,
    cg: Vectors,
}

/// The system of the member `pcg_alone` continues: its own matrix, and the group's factor
/// with the member's scaling, all in block order.
struct AloneSystem<'w, 'p> {
    pattern: &'w CholeskyPattern,
    values: &'w [f64],
    factor: &'w CholeskyFactor<'p>,
    solve: &'w mut SolveWorkspace,
    scale: &'w [f64],
}

impl conjugate_gradients::System for AloneSystem<'_, '_> {
    #[inline(always)]
    fn apply(&mut self, p: &[f64], q: &mut [f64]) {
        self.pattern
            .apply_block_in_block_order::<1>(self.values, p, q);
    }

    #[inline(always)]
    fn precondition(&mut self, r: &[f64], z: &mut [f64]) {
        let (factor, solve) = (self.factor, &mut *self.solve);
        conjugate_gradients::scaled_solve(r, z, Some(self.scale), |z| {
            factor.solve_in_block_order(z, solve)
        });
    }
}

/// How a group's PCG ended.
enum Pcg {
    Converged(usize),
    /// A stale factor's rate predicted too many iterations (`guess` holds the iterate).
    GaveUp,
    /// These members did not converge in `PCG_MAX_ITERATIONS`.
    Failed([bool; B]),
}

impl<'a> Flow<'a> {
    pub fn group_workspace(&self) -> Result<GroupWorkspace<'a>> {
        let (n, ops) = (self.ops.n, self.ops);
        let mut vertex_area = vec![0.0; n];
        for (t, &a) in ops.faces.iter().zip(&ops.face_area) {
            for &v in t {
                vertex_area[v as usize] += a;
            }
        }
        let z = || vec![0.0; n * B];
        Ok(GroupWorkspace {
            factor: self.pattern.new_block_factor()?,
            solve: self.pattern.new_workspace()?,
            values: vec![0.0; self.pattern.value_len() * B],
            grad_norm: vec![0.0; ops.faces.len() * B],
            vertex_grad: z(),
            vertex_area,
            phi: z(),
            rhs: z(),
            rhs_block: z(),
            next: z(),
            previous: z(),
            older: z(),
            guess: z(),
            x: z(),
            r: z(),
            z: z(),
            z32: vec![0.0; n * B],
            p: z(),
            q: z(),
            floor: [1.0; B],
            scale: vec![1.0; n * B],
            alone: Alone {
                values: vec![0.0; self.pattern.value_len()],
                scale: vec![0.0; n],
                cg: Vectors::new(n),
            },
            live: [false; B],
            refactor: true,
            member_iterations: [1; B],
            factorizations: 0,
            pcg_iterations: 0,
            gave_up: 0,
            finished_alone: 0,
        })
    }

    /// Evolves the fields φ_c of up to `GROUP_SIZE` sources in place, as `evolve` does each
    /// (same parameters, early stop per member); `keep_going` is asked before every step.
    /// Returns the flow steps taken, summed over the members.
    pub fn evolve_group(
        &self,
        phis: &mut [&mut [f64]],
        ws: &mut GroupWorkspace<'a>,
        keep_going: &dyn Fn() -> bool,
    ) -> Result<u64> {
        // The same code compiled for 8-wide (AVX-512) or 4-wide (AVX2) vectors where the CPU
        // has them: every loop over a group's 8 members is one or two vector operations. No
        // fused multiply-add, so all paths give the same bits.
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                // SAFETY: the CPU has AVX-512F (checked just above).
                return unsafe { self.evolve_group_avx512(phis, ws, keep_going) };
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2 (checked just above).
                return unsafe { self.evolve_group_avx2(phis, ws, keep_going) };
            }
        }
        self.evolve_group_portable(phis, ws, keep_going)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn evolve_group_avx512(
        &self,
        phis: &mut [&mut [f64]],
        ws: &mut GroupWorkspace<'a>,
        keep_going: &dyn Fn() -> bool,
    ) -> Result<u64> {
        self.evolve_group_portable(phis, ws, keep_going)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn evolve_group_avx2(
        &self,
        phis: &mut [&mut [f64]],
        ws: &mut GroupWorkspace<'a>,
        keep_going: &dyn Fn() -> bool,
    ) -> Result<u64> {
        self.evolve_group_portable(phis, ws, keep_going)
    }

    #[inline(always)]
    fn evolve_group_portable(
        &self,
        phis: &mut [&mut [f64]],
        ws: &mut GroupWorkspace<'a>,
        keep_going: &dyn Fn() -> bool,
    ) -> Result<u64> {
        let (n, ops) = (self.ops.n, self.ops);
        let b = phis.len();
        assert!(b <= B, "a group has at most {B} members");
        let mut range = [0.0; B];
        for c in 0..B {
            let column = phis.get(c);
            for v in 0..n {
                ws.phi[v * B + c] = column.map_or(0.0, |phi| phi[v]);
            }
            if let Some(phi) = column {
                let (lo, hi) = phi
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                        (a.min(x), b.max(x))
                    });
                range[c] = hi - lo;
            }
            // A constant field does not move; padding is constant.
            ws.live[c] = range[c] > 0.0;
        }
        self.face_gradient_norms_block(ws);
        for c in 0..B {
            let mean_grad = (0..ops.faces.len())
                .map(|f| ws.grad_norm[f * B + c] * ops.face_area[f])
                .sum::<f64>()
                / ops.total_area.max(f64::MIN_POSITIVE);
            // Members that do not flow get a harmless floor (their columns stay finite).
            ws.floor[c] = if ws.live[c] {
                GRADIENT_FLOOR * mean_grad.max(f64::MIN_POSITIVE)
            } else {
                1.0
            };
        }
        ws.refactor = true;
        ws.member_iterations = [1; B];
        let mut steps = 0u64;
        for step in 0..self.params.iterations {
            if !ws.live.iter().any(|&l| l) {
                break;
            }
            if !keep_going() {
                return Err(Error::cancelled("gcf-flow"));
            }
            if step > 0 {
                self.face_gradient_norms_block(ws);
            }
            self.vertex_gradient_norms_block(ws);
            self.assemble_block(ws);
            Self::first_guess_block(ws, step);
            let mut fresh = ws.refactor;
            if fresh {
                Self::refactorize_mean(ws, step)?;
            }
            let mut outcome = self.pcg_block(ws, !fresh);
            if matches!(outcome, Pcg::GaveUp) {
                Self::refactorize_mean(ws, step)?;
                fresh = true;
                outcome = self.pcg_block(ws, false);
            }
            match outcome {
                Pcg::Converged(its) => ws.refactor = its > REFACTOR_AFTER,
                Pcg::GaveUp => unreachable!("a fresh factor is never given up"),
                Pcg::Failed(failed) => {
                    // Not even the fresh mean factor converges for these members (which the
                    // mean of very different matrices may fail to do): solve each directly.
                    debug_assert!(fresh);
                    self.solve_directly(ws, &failed, step)?;
                    ws.refactor = true;
                }
            }
            std::mem::swap(&mut ws.older, &mut ws.previous);
            ws.previous.copy_from_slice(&ws.phi);
            let mut change = [0.0f64; B];
            let live = ws.live;
            for (phi, next) in ws.phi.chunks_exact_mut(B).zip(ws.next.chunks_exact(B)) {
                for c in 0..B {
                    // max that keeps a NaN (f64::max would drop it).
                    let d = (next[c] - phi[c]).abs();
                    change[c] = if d > change[c] || d.is_nan() {
                        d
                    } else {
                        change[c]
                    };
                    phi[c] = if live[c] { next[c] } else { phi[c] };
                }
            }
            for c in 0..B {
                if !ws.live[c] {
                    continue;
                }
                let change = change[c];
                if !change.is_finite() {
                    return Err(Error::numerical(format!(
                        "GCF step {step} produced a non-finite value"
                    )));
                }
                steps += 1;
                if change < self.params.tolerance * range[c] {
                    ws.live[c] = false;
                }
            }
        }
        for (c, phi) in phis.iter_mut().enumerate() {
            for (v, x) in phi.iter_mut().enumerate() {
                *x = ws.phi[v * B + c];
            }
        }
        Ok(steps)
    }

    /// |∇φ_c| per face (eq. 3.10) of every column.
    #[inline(always)]
    fn face_gradient_norms_block(&self, ws: &mut GroupWorkspace) {
        let ops = self.ops;
        for (f, (t, &g)) in ops.faces.iter().zip(&ops.grad).enumerate() {
            // The gradient's coefficients are copied, as `scale_preconditioner` copies its
            // diagonal: read through a reference they may overlap `out` for the compiler.
            let corner = t.map(|v| *row(&ws.phi, v as usize));
            let out = row_mut(&mut ws.grad_norm, f);
            // DVec3 arithmetic per member, written out so that it vectorises across members.
            for c in 0..B {
                let x = g[0].x * corner[0][c] + g[1].x * corner[1][c] + g[2].x * corner[2][c];
                let y = g[0].y * corner[0][c] + g[1].y * corner[1][c] + g[2].y * corner[2][c];
                let z = g[0].z * corner[0][c] + g[1].z * corner[1][c] + g[2].z * corner[2][c];
                out[c] = (x * x + y * y + z * z).sqrt();
            }
        }
    }

    /// S_i of every column: the area-weighted mean of |∇φ| over the faces at i, floored.
    #[inline(always)]
    fn vertex_gradient_norms_block(&self, ws: &mut GroupWorkspace) {
        let ops = self.ops;
        ws.vertex_grad.iter_mut().for_each(|x| *x = 0.0);
        for (f, t) in ops.faces.iter().enumerate() {
            let a = ops.face_area[f];
            let g = *row(&ws.grad_norm, f);
            for &v in t {
                let out = row_mut(&mut ws.vertex_grad, v as usize);
                for c in 0..B {
                    out[c] += a * g[c];
                }
            }
        }
        for (v, &w) in ws.vertex_area.iter().enumerate() {
            let out = row_mut(&mut ws.vertex_grad, v);
            for c in 0..B {
                out[c] = if w > 0.0 {
                    (out[c] / w).max(ws.floor[c])
                } else {
                    ws.floor[c]
                };
            }
        }
    }

    /// Every member's (S⁻¹A + τ L_w) into `values`, S⁻¹A Φ into `rhs`.
    #[inline(always)]
    fn assemble_block(&self, ws: &mut GroupWorkspace) {
        let (ops, pattern) = (self.ops, self.pattern);
        ws.values.iter_mut().for_each(|x| *x = 0.0);
        for v in 0..ops.n {
            let (s, phi) = (*row(&ws.vertex_grad, v), *row(&ws.phi, v));
            let mut d = [0.0; B];
            for c in 0..B {
                d[c] = ops.mass[v] / s[c];
            }
            *row_mut(&mut ws.values, pattern.diagonal_slot(v)) = d;
            let rhs = row_mut(&mut ws.rhs, v);
            for c in 0..B {
                rhs[c] = d[c] * phi[c];
            }
        }
        let beta = self.beta.as_deref();
        for (f, t) in ops.faces.iter().enumerate() {
            let scale = self.tau * beta.map_or(1.0, |b| b[f]);
            let (g, mut w) = (*row(&ws.grad_norm, f), [0.0; B]);
            for c in 0..B {
                w[c] = scale / g[c].max(ws.floor[c]);
            }
            let hc = &ops.half_cot[f];
            for k in 0..3 {
                let (i, j) = (t[(k + 1) % 3] as usize, t[(k + 2) % 3] as usize);
                let mut x = [0.0; B];
                for c in 0..B {
                    x[c] = w[c] * hc[k];
                }
                let e = row_mut(
                    &mut ws.values,
                    pattern.edge_slot(ops.face_edge[f][k] as usize),
                );
                for c in 0..B {
                    e[c] -= x[c];
                }
                for slot in [pattern.diagonal_slot(i), pattern.diagonal_slot(j)] {
                    let d = row_mut(&mut ws.values, slot);
                    for c in 0..B {
                        d[c] += x[c];
                    }
                }
            }
        }
    }

    /// The quadratic extrapolation in time of `Flow::first_guess`, per column.
    #[inline(always)]
    fn first_guess_block(ws: &mut GroupWorkspace, step: u32) {
        match step {
            0 => ws.guess.copy_from_slice(&ws.phi),
            1 => {
                for ((x, &p), &q) in ws.guess.iter_mut().zip(&ws.phi).zip(&ws.previous) {
                    *x = p + (p - q);
                }
            }
            _ => {
                let past = ws.previous.iter().zip(&ws.older);
                for ((x, &p), (&q, &o)) in ws.guess.iter_mut().zip(&ws.phi).zip(past) {
                    *x = 3.0 * (p - q) + o;
                }
            }
        }
    }

    /// Factors a weighted mean of the live members' matrices (SPD, as the matrices are),
    /// each weighted by the PCG iterations it needed in the last solve: the group iterates
    /// until its slowest member converges, so the factor leans towards the slow ones. Measured
    /// with `GROUPED=1 cargo run --release --example gcf_flow_timing` (24 groups), against the plain mean: block
    /// iterations per group step camelhead 6.29 → 6.00, horse10k 7.05 → 6.62, factorisations
    /// per source step 0.078 → 0.075 and 0.088 → 0.081; the iterations squared as weights gave
    /// 6.44 on camelhead (8 groups, 6.38 for the plain mean there), 1 + iterations 6.06.
    #[inline(always)]
    fn refactorize_mean(ws: &mut GroupWorkspace, step: u32) -> Result<()> {
        let live = ws.live;
        let mut weight = [0.0; B];
        for c in 0..B {
            if live[c] {
                weight[c] = ws.member_iterations[c].max(1) as f64;
            }
        }
        let total: f64 = weight.iter().sum();
        for w in &mut weight {
            *w /= total.max(f64::MIN_POSITIVE);
        }
        let members = ws.values.chunks_exact(B);
        for (mean, member) in ws.factor.values_mut().iter_mut().zip(members) {
            let mut sum = 0.0;
            for c in 0..B {
                if live[c] {
                    sum += member[c] * weight[c];
                }
            }
            *mean = sum;
        }
        ws.factor
            .factorize()
            .map_err(|e| Error::numerical(format!("GCF step {step}: {}", e.message)))?;
        ws.factorizations += 1;
        ws.refactor = false;
        Ok(())
    }

    /// Each failed member's own system, factored and solved directly into `next`.
    fn solve_directly(&self, ws: &mut GroupWorkspace, failed: &[bool; B], step: u32) -> Result<()> {
        let n = self.ops.n;
        let mut column = vec![0.0; n];
        for c in (0..B).filter(|&c| failed[c]) {
            let values = &ws.values;
            for (s, v) in ws.factor.values_mut().iter_mut().enumerate() {
                *v = values[s * B + c];
            }
            ws.factor
                .factorize()
                .map_err(|e| Error::numerical(format!("GCF step {step}: {}", e.message)))?;
            ws.factorizations += 1;
            for (v, y) in column.iter_mut().enumerate() {
                *y = ws.rhs[v * B + c];
            }
            ws.factor.solve_in_place(&mut column, &mut ws.solve);
            for (v, &y) in column.iter().enumerate() {
                ws.next[v * B + c] = y;
            }
        }
        Ok(())
    }

    /// Every live member's system solved for `next` (right-hand sides in `rhs`) by
    /// conjugate gradients from `guess`, all preconditioned by the group's factor (scaled
    /// for each member, `scale_preconditioner`) in one block solve per iteration; a member
    /// stops at its own `PCG_TOLERANCE`. The rules of `Flow::pcg` otherwise (give-up of a
    /// stale factor, no solve after the last iteration).
    /// The iterates x, r, z, p, q are kept in the pattern's `block_order` (the factor's), so
    /// that only the start and the end permute (measured on camelhead: a gather and a scatter
    /// around every block solve took 4 % of the flow).
    #[inline(always)]
    fn pcg_block(&self, ws: &mut GroupWorkspace, may_give_up: bool) -> Pcg {
        let b_norm = column_dots(&ws.rhs, &ws.rhs).map(f64::sqrt);
        let mut active = [false; B];
        for c in 0..B {
            active[c] = ws.live[c] && b_norm[c] > 0.0;
            if ws.live[c] && b_norm[c] == 0.0 {
                set_column(&mut ws.next, c, 0.0);
            }
        }
        let order = self.pattern.block_order();
        self.scale_preconditioner(ws);
        gather(&ws.guess, &mut ws.x, order);
        gather(&ws.rhs, &mut ws.rhs_block, order);
        self.pattern
            .apply_block_in_block_order::<B>(&ws.values, &ws.x, &mut ws.q);
        for i in 0..ws.x.len() {
            ws.r[i] = ws.rhs_block[i] - ws.q[i];
        }
        let mut rr = column_dots(&ws.r, &ws.r);
        let converged =
            |active: &mut [bool; B], rr: &[f64; B], ws: &mut GroupWorkspace, it: usize| {
                for c in 0..B {
                    if active[c] && rr[c].sqrt() <= PCG_TOLERANCE * b_norm[c] {
                        ws.member_iterations[c] = it;
                        active[c] = false;
                        scatter_column(&ws.x, &mut ws.next, c, order);
                    }
                }
            };
        converged(&mut active, &rr, ws, 0);
        if !active.iter().any(|&a| a) {
            return Pcg::Converged(0);
        }
        let mut rz = Self::precondition(ws, &active, &rr);
        ws.p.copy_from_slice(&ws.z);
        let rr0 = rr;
        for it in 0..PCG_MAX_ITERATIONS {
            if may_give_up
                && (0..B).any(|c| {
                    active[c]
                        && conjugate_gradients::not_worth_going_on(rr0[c], rr[c], it, b_norm[c])
                })
            {
                ws.pcg_iterations += it as u64;
                ws.gave_up += 1;
                Self::count_unconverged(ws, &active);
                // The converged members' solutions stay in `x`, so the restart finds them
                // converged at once.
                scatter(&ws.x, &mut ws.guess, order);
                return Pcg::GaveUp;
            }
            self.pattern
                .apply_block_in_block_order::<B>(&ws.values, &ws.p, &mut ws.q);
            let pq = column_dots(&ws.p, &ws.q);
            let mut alpha = [0.0; B];
            for c in 0..B {
                if active[c] {
                    if !(pq[c] > 0.0) {
                        // Breakdown: this member's PCG cannot go on.
                        ws.pcg_iterations += it as u64;
                        scatter(&ws.x, &mut ws.guess, order);
                        Self::count_unconverged(ws, &active);
                        return self.failed(active, may_give_up);
                    }
                    alpha[c] = rz[c] / pq[c];
                }
            }
            // The update and r·r in one pass (the same sums as `column_dots`, row by row).
            rr = [0.0; B];
            let rows = ws.x.chunks_exact_mut(B).zip(ws.r.chunks_exact_mut(B));
            for ((x, r), (p, q)) in rows.zip(ws.p.chunks_exact(B).zip(ws.q.chunks_exact(B))) {
                for c in 0..B {
                    x[c] += alpha[c] * p[c];
                    r[c] -= alpha[c] * q[c];
                    rr[c] += r[c] * r[c];
                }
            }
            converged(&mut active, &rr, ws, it + 1);
            if !active.iter().any(|&a| a) {
                ws.pcg_iterations += it as u64 + 1;
                return Pcg::Converged(it + 1);
            }
            if it + 1 == PCG_MAX_ITERATIONS {
                break;
            }
            let mut left = (0..B).filter(|&c| active[c]);
            if let (Some(c), None) = (left.next(), left.next()) {
                ws.pcg_iterations += it as u64 + 1;
                let state = conjugate_gradients::State {
                    done: it + 1,
                    rr0: rr0[c],
                    rr: rr[c],
                    rz: rz[c],
                    b_norm: b_norm[c],
                };
                return self.pcg_alone(ws, c, state, may_give_up);
            }
            let rz_next = Self::precondition(ws, &active, &rr);
            let mut beta = [0.0; B];
            for c in 0..B {
                if active[c] {
                    beta[c] = rz_next[c] / rz[c];
                    rz[c] = rz_next[c];
                }
            }
            for (p, z) in ws.p.chunks_exact_mut(B).zip(ws.z.chunks_exact(B)) {
                for c in 0..B {
                    p[c] = z[c] + beta[c] * p[c];
                }
            }
        }
        ws.pcg_iterations += PCG_MAX_ITERATIONS as u64;
        scatter(&ws.x, &mut ws.guess, order);
        Self::count_unconverged(ws, &active);
        self.failed(active, may_give_up)
    }

    /// The rest of `pcg_block` for its last active member c, on single vectors: a block
    /// solve costs as much for one member as for eight. Entered after an update of x and r
    /// (iteration `state.done`), with the CG state of c, into the single-vector loop that the
    /// single-source flow runs too (`conjugate_gradients`): the same iterations as
    /// `pcg_block` (with the preconditioner's solve in f64 instead of `precondition`'s f32),
    /// so the result differs from staying in the block by rounding only. Measured
    /// on camelhead: half of the group solves end alone (214 of 400 on 4 groups), and 8 groups
    /// on one thread in 4 interleaved pairs took 2.27 / 2.14 / 2.09 / 2.05 → 2.21 / 2.06 /
    /// 2.02 / 1.97 ms per source and step.
    fn pcg_alone(
        &self,
        ws: &mut GroupWorkspace,
        c: usize,
        mut state: conjugate_gradients::State,
        may_give_up: bool,
    ) -> Pcg {
        let order = self.pattern.block_order();
        let a = &mut ws.alone;
        for (v, m) in a.values.iter_mut().zip(ws.values.chunks_exact(B)) {
            *v = m[c];
        }
        for k in 0..order.len() {
            a.scale[k] = ws.scale[k * B + c];
            a.cg.x[k] = ws.x[k * B + c];
            a.cg.r[k] = ws.r[k * B + c];
            a.cg.p[k] = ws.p[k * B + c];
        }
        ws.finished_alone += 1;
        let mut system = AloneSystem {
            pattern: self.pattern,
            values: &a.values,
            factor: &ws.factor,
            solve: &mut ws.solve,
            scale: &a.scale,
        };
        let done = state.done;
        // The block PCG stopped after an update: the next direction first.
        conjugate_gradients::next_direction(&mut system, &mut a.cg, &mut state);
        let end = conjugate_gradients::iterate(&mut system, &mut a.cg, state, may_give_up);
        ws.pcg_iterations += (end.iterations() - done) as u64;
        match end {
            End::Converged(its) => {
                ws.member_iterations[c] = its;
                for (k, &v) in order.iter().enumerate() {
                    ws.next[v as usize * B + c] = a.cg.x[k];
                }
                Pcg::Converged(its)
            }
            End::GaveUp(_) | End::Failed(_) => {
                ws.gave_up += matches!(end, End::GaveUp(_)) as u64;
                // As `pcg_block` ends unconverged: every member's iterate into `guess`.
                for k in 0..order.len() {
                    ws.x[k * B + c] = a.cg.x[k];
                }
                scatter(&ws.x, &mut ws.guess, order);
                let mut active = [false; B];
                active[c] = true;
                Self::count_unconverged(ws, &active);
                self.failed(active, may_give_up)
            }
        }
    }

    /// The members still iterating when a PCG stops unconverged count as the dearest.
    #[inline(always)]
    fn count_unconverged(ws: &mut GroupWorkspace, active: &[bool; B]) {
        for c in 0..B {
            if active[c] {
                ws.member_iterations[c] = PCG_MAX_ITERATIONS;
            }
        }
    }

    /// A stale factor's failure is a give-up (the caller refactorises); a fresh one's names
    /// the members left.
    fn failed(&self, active: [bool; B], stale: bool) -> Pcg {
        if stale {
            Pcg::GaveUp
        } else {
            Pcg::Failed(active)
        }
    }

    /// Member c's diagonal scaling of the group's factor: d = (M_kk / A_c,kk)^¼ per row, so
    /// that c is preconditioned by D⁻¹ M D⁻¹ (applied as D M⁻¹ D, symmetric positive definite
    /// as M⁻¹ is), a factor that leans towards c's own matrix. Every member's weights 1/|∇φ|
    /// differ from the mean's mostly by a factor that varies over the surface, which a
    /// diagonal scaling absorbs; it also follows each member's matrix from step to step while
    /// the factor goes stale. The exponent ½ would match the diagonals exactly, but the
    /// off-diagonal entries do not scale like them where that factor varies fast: block PCG
    /// iterations per group step with the exponent 0 / 0.1 / 0.2 / ¼ / 0.3 / 0.35 / ½,
    /// camelhead 8 groups (`GROUPED=1 cargo run --release --example gcf_flow_timing`): 6.05 / 5.51 / 5.18 / 5.14 /
    /// 5.29 / 5.53 / 6.73; at ¼ on 24 groups: camelhead 5.99 → 5.04, horse10k 6.61 → 4.89,
    /// spot 8.47 → 4.37, and factorisations per source step 0.075 → 0.064, 0.082 → 0.062 and
    /// 0.094 → 0.064. Time, one thread, each group flowed unscaled and scaled in turn in one
    /// process (the shared machine's speed drifts by ±20 % between runs), ms per source and
    /// step: camelhead (16 groups) 3.73 → 3.27, horse10k (16) 2.79 → 2.55, spot (24) 0.83 →
    /// 0.57. Fourth roots cost two f32 square roots per row and member, once per PCG run
    /// (`conjugate_gradients::diagonal_scale`).
    #[inline(always)]
    fn scale_preconditioner(&self, ws: &mut GroupWorkspace) {
        let mean = ws.factor.values_mut();
        let order = self.pattern.block_order();
        for (&v, d) in order.iter().zip(ws.scale.chunks_exact_mut(B)) {
            let slot = self.pattern.diagonal_slot(v as usize);
            // The members' diagonal is copied out of `values`: read through a reference, the
            // compiler could not rule out that `d` overlaps it, and the row ran as scalar
            // divisions and roots (with `diagonal_scale`'s f32 roots, the flow took ~11 % less
            // time: perf, sampled against the block solve's fixed work).
            let (m, a) = (mean[slot], *row(&ws.values, slot));
            for c in 0..B {
                d[c] = conjugate_gradients::diagonal_scale(m, a[c]);
            }
        }
    }

    /// z = D M⁻¹ D r on the active columns (the others zero, so that their p stays put), the
    /// member's scaled preconditioner (`scale_preconditioner`); returns r·z per column. M⁻¹ is
    /// applied in f32 (`solve_block8_rounded_in_block_order`): it only preconditions, while
    /// r, x and the products stay in f64, so the members still converge to `PCG_TOLERANCE`
    /// of their own systems. Each column enters in units of a power of two near its ‖r‖ (from
    /// `rr`, its r·r), which keeps the scaling exact and the solve in f32's range as r
    /// shrinks. Measured on camelhead (8 groups, one thread, AVX2-only machine, alternating
    /// runs, ms per source and step): 2.46 / 2.53 / 2.56 / 2.37 → 2.14 / 2.31 / 2.09 / 2.40;
    /// block iterations per group step 5.14 → 5.19, factorisations per source step 0.066
    /// (the same), largest difference to single-source flows 5.39e-5 of the range (the same).
    #[inline(always)]
    fn precondition(ws: &mut GroupWorkspace, active: &[bool; B], rr: &[f64; B]) -> [f64; B] {
        let mut to_unit = [0.0; B];
        for c in 0..B {
            if active[c] {
                to_unit[c] = 1.0 / power_of_two_at_most(rr[c].sqrt());
            }
        }
        let rows = ws.z32.chunks_exact_mut(B).zip(ws.r.chunks_exact(B));
        for ((z, r), d) in rows.zip(ws.scale.chunks_exact(B)) {
            for c in 0..B {
                z[c] = if active[c] {
                    (r[c] * d[c] * to_unit[c]) as f32
                } else {
                    0.0
                };
            }
        }
        let units = ws
            .factor
            .solve_block8_rounded_in_block_order(&mut ws.z32, &mut ws.solve);
        let mut from_unit = [0.0; B];
        for c in 0..B {
            if active[c] {
                from_unit[c] = units / to_unit[c];
            }
        }
        let mut rz = [0.0; B];
        let rows = ws.z.chunks_exact_mut(B).zip(ws.r.chunks_exact(B));
        let solved = ws.scale.chunks_exact(B).zip(ws.z32.chunks_exact(B));
        for ((z, r), (d, y)) in rows.zip(solved) {
            for c in 0..B {
                z[c] = y[c] as f64 * from_unit[c] * d[c];
                rz[c] += r[c] * z[c];
            }
        }
        rz
    }
}

/// Row i of a B-interleaved array: the B members' values at vertex, face or slot i.
#[inline(always)]
fn row(a: &[f64], i: usize) -> &[f64; B] {
    a[i * B..i * B + B].try_into().unwrap()
}

#[inline(always)]
fn row_mut(a: &mut [f64], i: usize) -> &mut [f64; B] {
    (&mut a[i * B..i * B + B]).try_into().unwrap()
}

/// Σ_v a[v·B + c] b[v·B + c] per column, in a fixed order.
#[inline(always)]
fn column_dots(a: &[f64], b: &[f64]) -> [f64; B] {
    let mut acc = [0.0; B];
    for (x, y) in a.chunks_exact(B).zip(b.chunks_exact(B)) {
        for c in 0..B {
            acc[c] += x[c] * y[c];
        }
    }
    acc
}

#[inline(always)]
fn set_column(a: &mut [f64], c: usize, value: f64) {
    a.chunks_exact_mut(B).for_each(|x| x[c] = value);
}

/// B-interleaved rows from vertex order into block order (`order[k]`: vertex of row k).
#[inline(always)]
fn gather(from: &[f64], to: &mut [f64], order: &[u32]) {
    for (t, &v) in to.chunks_exact_mut(B).zip(order) {
        t.copy_from_slice(row(from, v as usize));
    }
}

/// B-interleaved rows from block order back into vertex order.
#[inline(always)]
fn scatter(from: &[f64], to: &mut [f64], order: &[u32]) {
    for (f, &v) in from.chunks_exact(B).zip(order) {
        row_mut(to, v as usize).copy_from_slice(f);
    }
}

/// Column c of `scatter`.
#[inline(always)]
fn scatter_column(from: &[f64], to: &mut [f64], c: usize, order: &[u32]) {
    for (f, &v) in from.chunks_exact(B).zip(order) {
        to[v as usize * B + c] = f[c];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gcf::curvature_flow::FlowParams;
    use crate::gcf::curvature_flow::tests::torus_setup;

    /// Graph distances from `root` (edge counts).
    fn hops(n: usize, edges: &[[u32; 2]], root: u32) -> Vec<usize> {
        let mut d = vec![usize::MAX; n];
        d[root as usize] = 0;
        let mut queue = std::collections::VecDeque::from([root]);
        while let Some(v) = queue.pop_front() {
            for &[a, b] in edges {
                let u = if a == v {
                    b
                } else if b == v {
                    a
                } else {
                    continue;
                };
                if d[u as usize] == usize::MAX {
                    d[u as usize] = d[v as usize] + 1;
                    queue.push_back(u);
                }
            }
        }
        d
    }

    #[test]
    fn source_groups_partition_the_vertices_into_compact_groups() {
        let (_, ops, _) = torus_setup(30, 12);
        let groups = source_groups(ops.n, &ops.edges).unwrap();
        let mut seen = vec![0; ops.n];
        for g in &groups {
            assert!(!g.is_empty() && g.len() <= GROUP_SIZE);
            let d = hops(ops.n, &ops.edges, g[0]);
            for &v in g {
                seen[v as usize] += 1;
                assert!(d[v as usize] <= GROUP_RADIUS, "{g:?}");
            }
        }
        assert!(seen.iter().all(|&s| s == 1), "not a partition");
        let full: usize = groups
            .iter()
            .filter(|g| g.len() == GROUP_SIZE)
            .map(|g| g.len())
            .sum();
        assert!(
            full * 10 >= ops.n * 6,
            "only {full} of {} in full groups",
            ops.n
        );
        assert_eq!(groups, source_groups(ops.n, &ops.edges).unwrap());
    }

    /// A full group, a group of three (padded) and a constant field, each member against its
    /// own single-source flow: the fields agree to the solvers' tolerance, and the group took
    /// far fewer factorisations than its members would alone.
    #[test]
    fn grouped_flows_match_single_source_flows() {
        let (mesh, ops, pattern) = torus_setup(60, 16);
        let params = FlowParams {
            iterations: 60,
            ..FlowParams::default()
        };
        let flow = Flow::new(&ops, &pattern, params);
        let groups = source_groups(ops.n, &ops.edges).unwrap();
        let full = groups
            .iter()
            .find(|g| g.len() == GROUP_SIZE)
            .unwrap()
            .clone();
        let initial = |s: u32| -> Vec<f64> {
            let p = mesh.positions[s as usize];
            mesh.positions.iter().map(|q| (*q - p).length()).collect()
        };
        let mut gws = flow.group_workspace().unwrap();
        let mut ws = flow.workspace().unwrap();
        for members in [full.clone(), full[..3].to_vec()] {
            let mut fields: Vec<Vec<f64>> = members.iter().map(|&s| initial(s)).collect();
            let padded = members.len() < GROUP_SIZE;
            if padded {
                fields.push(vec![0.5; ops.n]);
            }
            let mut refs: Vec<&mut [f64]> = fields.iter_mut().map(|f| f.as_mut_slice()).collect();
            let before = gws.factorizations;
            let steps = flow.evolve_group(&mut refs, &mut gws, &|| true).unwrap();
            assert_eq!(steps, members.len() as u64 * params.iterations as u64);
            if padded {
                assert!(
                    fields.last().unwrap().iter().all(|&x| x == 0.5),
                    "a constant moved"
                );
            }
            let mut single_factorizations = 0;
            for (&s, grouped) in members.iter().zip(&fields) {
                let mut single = initial(s);
                let start = ws.factorizations;
                flow.evolve(&mut single, &mut ws, &|| true).unwrap();
                single_factorizations += ws.factorizations - start;
                let range = single.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                    - single.iter().cloned().fold(f64::INFINITY, f64::min);
                let moved = single
                    .iter()
                    .zip(initial(s))
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                let diff = single
                    .iter()
                    .zip(grouped)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                assert!(moved > 0.05 * range, "the flow hardly moved: {moved}");
                assert!(diff < 1e-4 * range, "source {s}: {diff} of range {range}");
            }
            if members.len() == GROUP_SIZE {
                assert!(gws.finished_alone > 0, "no solve was finished alone");
                let grouped = gws.factorizations - before;
                assert!(
                    2 * grouped < single_factorizations,
                    "{grouped} factorisations grouped, {single_factorizations} alone"
                );
            }
        }
    }

    /// An early stop ends each member on its own, and a cancel is noticed between steps.
    #[test]
    fn members_stop_on_their_own_and_a_cancel_stops_the_group() {
        let (mesh, ops, pattern) = torus_setup(30, 12);
        let params = FlowParams {
            iterations: 400,
            tolerance: 1e-4,
            ..FlowParams::default()
        };
        let flow = Flow::new(&ops, &pattern, params);
        let groups = source_groups(ops.n, &ops.edges).unwrap();
        let mut gws = flow.group_workspace().unwrap();
        let mut fields: Vec<Vec<f64>> = groups[0]
            .iter()
            .map(|&s| {
                let p = mesh.positions[s as usize];
                mesh.positions.iter().map(|q| (*q - p).length()).collect()
            })
            .collect();
        let mut refs: Vec<&mut [f64]> = fields.iter_mut().map(|f| f.as_mut_slice()).collect();
        let steps = flow.evolve_group(&mut refs, &mut gws, &|| true).unwrap();
        assert!(
            steps < groups[0].len() as u64 * 400,
            "no member stopped early: {steps}"
        );
        let calls = std::cell::Cell::new(0);
        let err = flow
            .evolve_group(&mut refs, &mut gws, &|| {
                calls.set(calls.get() + 1);
                calls.get() < 3
            })
            .unwrap_err();
        assert_eq!(err.kind, crate::ErrorKind::Cancelled);
        assert_eq!(calls.get(), 3);
    }
}
