//! The geodesic curvature flow of a distance function (the GCF paper's Sect. 3): eq. (3.5)
//! ∂φ/∂t = |∇φ| ∇·(∇φ/|∇φ|), backward Euler (3.8–3.9) with the DEC gradient (3.10) and the
//! cotangent divergence (3.11).
//!
//! The paper's system (I − h S D M G) Φ' = Φ is not symmetric. With D M G = −L_w, the
//! cotangent Laplacian whose face f is weighted by m_f = 1/|∇φ|_f, and a lumped area A that
//! turns the integrated divergence into a pointwise one, the step reads
//! (I + τ A⁻¹ S L_w) Φ' = Φ; multiplied by S⁻¹A it becomes the SPD system
//! (S⁻¹A + τ L_w) Φ' = S⁻¹A Φ, solved by Cholesky on the mesh pattern (one symbolic analysis
//! for every step of every source).
//!
//! Time step: τ = `time_step` × (area of the component), so that the same parameter gives the
//! same flow on a mesh scaled by 10 (τ scales with length², like the flow's time) or refined
//! 4× (A⁻¹L_w converges to the continuous operator). The paper's h multiplies the integrated
//! divergence without A⁻¹, i.e. τ_paper = h·A_i ≈ h·area/n: its h corresponds to
//! `time_step` = h / n (h = 100 on its 10k-vertex bunny ≈ 0.01).
//!
//! Where |∇φ| vanishes (the flow flattens whole parts into plateaus) 1/|∇φ| is taken at a
//! floor of `GRADIENT_FLOOR` times the initial mean gradient: finite weights, and a plateau
//! stays flat because its faces couple strongly. The optional stopping weight β (the paper's
//! future work, Sect. 5) multiplies m_f: the energy becomes ∫ β δ(φ)|∇φ| and the flow slows
//! at creases and ridges.

use crate::error::{Error, Result};
use crate::geometry::surface_operators::SurfaceOperators;
use crate::numerics::conjugate_gradients::{self, End, Vectors};
use crate::numerics::sparse_cholesky::{CholeskyFactor, CholeskyPattern, SolveWorkspace, dot4};

/// 1/|∇φ| is evaluated at max(|∇φ|, floor), floor = this × the initial mean |∇φ0|.
pub const GRADIENT_FLOOR: f64 = 1e-3;

/// Every step is solved by conjugate gradients preconditioned with the factor of an earlier
/// step (the weights 1/|∇φ| change little from one step to the next, so a stale factor is a
/// good preconditioner and a numeric factorisation, ~10× a solve, is saved), scaled by the
/// change of the diagonal since it was factored (`scale_stale_factor`). The first guess
/// extrapolates the last steps in time (`first_guess`).
/// A step that needs more PCG iterations than this refactorises for the next step. A fresh
/// factor takes ~2–3 iterations, a stale one up to `PCG_MAX_ITERATIONS`; measured on
/// camelhead (4 sources, ms per source and step, one thread): refactorising after 1 / 2 / 3 /
/// 4 / 6 / 8 / 10 iterations took 7.0 / 6.3 / 6.1–6.3 / 6.3 / 6.6 / 7.1 / 7.6 ms.
pub const REFACTOR_AFTER: usize = 3;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowParams {
    /// τ as a fraction of the component's area (see the module comment). Default 0.01.
    pub time_step: f64,
    /// Backward Euler steps. Default 100 (the paper's).
    pub iterations: u32,
    /// Early stop when max |Φ' − Φ| < tolerance × (max Φ0 − min Φ0); 0 runs every step.
    pub tolerance: f64,
    /// Strength of the curvature stopping weight β = 1/(1 + (s κ/κ0)²), κ the largest
    /// principal curvature, κ0 that of a sphere of the same area; 0 = off (the paper).
    pub feature_weight: f64,
}

impl Default for FlowParams {
    fn default() -> Self {
        FlowParams {
            time_step: 0.01,
            iterations: 100,
            tolerance: 0.0,
            feature_weight: 0.0,
        }
    }
}

impl FlowParams {
    pub fn validate(&self) -> Result<()> {
        if !(self.time_step.is_finite() && self.time_step > 0.0) {
            return Err(Error::invalid_argument(format!(
                "time_step is {}; it must be a positive fraction of the surface area",
                self.time_step
            )));
        }
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(Error::invalid_argument(format!(
                "tolerance is {}; it must be >= 0 (0 runs every iteration)",
                self.tolerance
            )));
        }
        if !(self.feature_weight.is_finite() && self.feature_weight >= 0.0) {
            return Err(Error::invalid_argument(format!(
                "feature_weight is {}; it must be >= 0 (0 = off)",
                self.feature_weight
            )));
        }
        if self.iterations > 100_000 {
            return Err(Error::invalid_argument(format!(
                "iterations is {}; at most 100000",
                self.iterations
            )));
        }
        Ok(())
    }
}

/// What every source of a component shares: operators, pattern, τ and the face weights β.
pub struct Flow<'a> {
    pub ops: &'a SurfaceOperators,
    pub pattern: &'a CholeskyPattern,
    pub params: FlowParams,
    pub(crate) tau: f64,
    pub(crate) beta: Option<Vec<f64>>,
}

/// The single-source flow's system: the matrix assembled in the factor's values, and its
/// factor, scaled while it is stale.
struct SingleSystem<'w, 'p> {
    factor: &'w CholeskyFactor<'p>,
    solve: &'w mut SolveWorkspace,
    scale: Option<&'w [f64]>,
}

impl conjugate_gradients::System for SingleSystem<'_, '_> {
    #[inline(always)]
    fn apply(&mut self, p: &[f64], q: &mut [f64]) {
        self.factor.apply(p, q);
    }

    #[inline(always)]
    fn precondition(&mut self, r: &[f64], z: &mut [f64]) {
        let (factor, solve) = (self.factor, &mut *self.solve);
        conjugate_gradients::scaled_solve(r, z, self.scale, |z| factor.solve_in_place(z, solve));
    }
}

/// Per-thread buffers of the flow.
pub struct FlowWorkspace<'p> {
    factor: CholeskyFactor<'p>,
    pub solve: SolveWorkspace,
    grad_norm: Vec<f64>,
    vertex_grad: Vec<f64>,
    vertex_weight: Vec<f64>,
    next: Vec<f64>,
    /// φ of the previous step, the step's first guess (extrapolated) and the PCG iterate.
    previous: Vec<f64>,
    older: Vec<f64>,
    guess: Vec<f64>,
    /// PCG's vectors (x, r, z, p, q).
    cg: Vectors,
    /// The diagonal of the matrix last factored, and the stale factor's diagonal scaling
    /// for the current matrix (`scale_stale_factor`).
    factored_diagonal: Vec<f64>,
    scale: Vec<f64>,
    /// The factor is of an older matrix whose PCG became slow: refactorise at the next step.
    refactor: bool,
    /// Numeric factorisations and PCG iterations so far (for benchmarks).
    pub factorizations: u64,
    pub pcg_iterations: u64,
    /// Stale-factor PCG runs given up early (`GIVE_UP_REMAINING`).
    pub gave_up: u64,
}

impl<'a> Flow<'a> {
    pub fn new(
        ops: &'a SurfaceOperators,
        pattern: &'a CholeskyPattern,
        params: FlowParams,
    ) -> Self {
        let beta = (params.feature_weight > 0.0).then(|| {
            let kappa = ops.max_principal_curvature();
            let kappa0 =
                (4.0 * std::f64::consts::PI / ops.total_area.max(f64::MIN_POSITIVE)).sqrt();
            let vertex_beta: Vec<f64> = kappa
                .iter()
                .map(|k| 1.0 / (1.0 + (params.feature_weight * k / kappa0).powi(2)))
                .collect();
            ops.faces
                .iter()
                .map(|t| {
                    t.iter()
                        .map(|&v| vertex_beta[v as usize])
                        .fold(1.0, f64::min)
                })
                .collect()
        });
        Flow {
            ops,
            pattern,
            params,
            tau: params.time_step * ops.total_area,
            beta,
        }
    }

    pub fn workspace(&self) -> Result<FlowWorkspace<'a>> {
        Ok(FlowWorkspace {
            factor: self.pattern.new_factor()?,
            solve: self.pattern.new_workspace()?,
            grad_norm: vec![0.0; self.ops.faces.len()],
            vertex_grad: vec![0.0; self.ops.n],
            vertex_weight: vec![0.0; self.ops.n],
            next: vec![0.0; self.ops.n],
            previous: vec![0.0; self.ops.n],
            older: vec![0.0; self.ops.n],
            guess: vec![0.0; self.ops.n],
            cg: Vectors::new(self.ops.n),
            factored_diagonal: vec![0.0; self.ops.n],
            scale: vec![1.0; self.ops.n],
            refactor: true,
            factorizations: 0,
            pcg_iterations: 0,
            gave_up: 0,
        })
    }

    /// Evolves φ in place; `keep_going` is asked before every step (false cancels). Returns
    /// the number of steps taken.
    pub fn evolve(
        &self,
        phi: &mut [f64],
        ws: &mut FlowWorkspace<'a>,
        keep_going: &dyn Fn() -> bool,
    ) -> Result<u32> {
        let ops = self.ops;
        let (lo, hi) = phi
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let range = hi - lo;
        if !(range > 0.0) {
            return Ok(0); // a constant function does not move
        }
        self.face_gradient_norms(phi, &mut ws.grad_norm);
        let mean_grad = ws
            .grad_norm
            .iter()
            .zip(&ops.face_area)
            .map(|(g, a)| g * a)
            .sum::<f64>()
            / ops.total_area.max(f64::MIN_POSITIVE);
        let floor = GRADIENT_FLOOR * mean_grad.max(f64::MIN_POSITIVE);
        for step in 0..self.params.iterations {
            if !keep_going() {
                return Err(Error::cancelled("gcf-flow"));
            }
            if step > 0 {
                self.face_gradient_norms(phi, &mut ws.grad_norm);
            }
            self.vertex_gradient_norms(ws, floor);
            self.assemble(phi, ws, floor);
            self.first_guess(phi, ws, step);
            let fresh = step == 0 || ws.refactor;
            if fresh {
                self.refactorize(ws, step)?;
            } else {
                self.scale_stale_factor(ws);
            }
            let mut solved = Self::pcg(ws, !fresh);
            if !solved && !fresh {
                self.refactorize(ws, step)?;
                solved = Self::pcg(ws, false);
            }
            if !solved {
                // Not even the fresh factor converges in PCG_MAX_ITERATIONS (which in exact
                // arithmetic takes one iteration): take its direct solution.
                ws.factor.solve_in_place(&mut ws.next, &mut ws.solve);
            }
            std::mem::swap(&mut ws.older, &mut ws.previous);
            ws.previous.copy_from_slice(phi);
            let mut change = 0.0f64;
            for (p, &q) in phi.iter_mut().zip(&ws.next) {
                change = change.max((q - *p).abs());
                *p = q;
            }
            if !change.is_finite() {
                return Err(Error::numerical(format!(
                    "GCF step {step} produced a non-finite value"
                )));
            }
            if change < self.params.tolerance * range {
                return Ok(step + 1);
            }
        }
        Ok(self.params.iterations)
    }

    /// x0 for the step: the quadratic extrapolation in time of the last three steps,
    /// 3φ − 3φ_previous + φ_older (linear at the second step, φ itself at the first). On
    /// camelhead (4 sources, refactorising after 8 iterations) 5.62 PCG iterations a step
    /// against 5.80 for the linear extrapolation.
    fn first_guess(&self, phi: &[f64], ws: &mut FlowWorkspace, step: u32) {
        match step {
            0 => ws.guess.copy_from_slice(phi),
            1 => {
                for ((x, &p), &q) in ws.guess.iter_mut().zip(phi).zip(&ws.previous) {
                    *x = p + (p - q);
                }
            }
            _ => {
                let past = ws.previous.iter().zip(&ws.older);
                for ((x, &p), (&q, &o)) in ws.guess.iter_mut().zip(phi).zip(past) {
                    *x = 3.0 * (p - q) + o;
                }
            }
        }
    }

    fn refactorize(&self, ws: &mut FlowWorkspace, step: u32) -> Result<()> {
        ws.factor
            .factorize()
            .map_err(|e| Error::numerical(format!("GCF step {step}: {}", e.message)))?;
        let values = ws.factor.values_mut();
        for (v, d) in ws.factored_diagonal.iter_mut().enumerate() {
            *d = values[self.pattern.diagonal_slot(v)];
        }
        ws.factorizations += 1;
        ws.refactor = false;
        Ok(())
    }

    /// The stale factor M of an earlier step's matrix, scaled for the current matrix A:
    /// z = D M⁻¹ D r with d = (M_ii / A_ii)^¼, the diagonal scaling that exact mode's groups
    /// apply to their mean factor (`grouped_curvature_flow`'s `scale_preconditioner`, where
    /// the exponent was measured). From step to step the weights 1/|∇φ| change mostly by a
    /// factor that varies over the surface, which the scaling absorbs. It gains less here
    /// than in the groups, where the factor is not any member's own matrix: one thread, each
    /// source flowed unscaled and scaled in turn in one process, PCG iterations per step,
    /// factorisations per step and ms per source and step: camelhead (8 sources) 2.81 → 2.76,
    /// 0.338 → 0.328, 10.60 → 10.27; horse10k (8) 2.65 → 2.60, 0.256 → 0.251, 6.54 → 6.36;
    /// spot (16) 2.54 → 2.36, 0.225 → 0.206, 1.38 → 1.31. The exponent ½ was worse again
    /// (camelhead 2.87 iterations, 0.403 factorisations).
    fn scale_stale_factor(&self, ws: &mut FlowWorkspace) {
        let values = ws.factor.values_mut();
        for (v, (d, &m)) in ws.scale.iter_mut().zip(&ws.factored_diagonal).enumerate() {
            *d = conjugate_gradients::diagonal_scale(m, values[self.pattern.diagonal_slot(v)]);
        }
    }

    /// Solves the assembled system for `ws.next` (right-hand side in, solution out) by
    /// conjugate gradients from `ws.guess`, preconditioned by the factor, scaled while it is
    /// stale (`scale_stale_factor`). False when it does not converge in `PCG_MAX_ITERATIONS`,
    /// or, with `stale`, as soon as its rate predicts more than `GIVE_UP_REMAINING` further
    /// iterations; `next` is then untouched and `guess` holds the last iterate, from which
    /// the caller goes on with a fresh factor.
    fn pcg(ws: &mut FlowWorkspace, stale: bool) -> bool {
        let b_norm = dot4(&ws.next, &ws.next).sqrt();
        if b_norm == 0.0 {
            ws.next.iter_mut().for_each(|v| *v = 0.0);
            return true;
        }
        let mut system = SingleSystem {
            factor: &ws.factor,
            solve: &mut ws.solve,
            scale: stale.then_some(&ws.scale[..]),
        };
        ws.cg.x.copy_from_slice(&ws.guess);
        let end = conjugate_gradients::solve(&mut system, &mut ws.cg, &ws.next, b_norm, stale);
        ws.pcg_iterations += end.iterations() as u64;
        match end {
            End::Converged(its) => {
                ws.refactor = its > REFACTOR_AFTER;
                ws.next.copy_from_slice(&ws.cg.x);
                true
            }
            End::GaveUp(_) | End::Failed(_) => {
                ws.gave_up += matches!(end, End::GaveUp(_)) as u64;
                ws.guess.copy_from_slice(&ws.cg.x);
                false
            }
        }
    }

    fn face_gradient_norms(&self, phi: &[f64], out: &mut [f64]) {
        for (f, g) in out.iter_mut().enumerate() {
            *g = self.ops.face_gradient(f, phi).length();
        }
    }

    /// S_i: the area-weighted mean of |∇φ| over the faces at vertex i, floored.
    fn vertex_gradient_norms(&self, ws: &mut FlowWorkspace, floor: f64) {
        ws.vertex_grad.iter_mut().for_each(|x| *x = 0.0);
        ws.vertex_weight.iter_mut().for_each(|x| *x = 0.0);
        for (f, t) in self.ops.faces.iter().enumerate() {
            let a = self.ops.face_area[f];
            for &v in t {
                ws.vertex_grad[v as usize] += a * ws.grad_norm[f];
                ws.vertex_weight[v as usize] += a;
            }
        }
        for (g, &w) in ws.vertex_grad.iter_mut().zip(&ws.vertex_weight) {
            *g = if w > 0.0 { (*g / w).max(floor) } else { floor };
        }
    }

    /// (S⁻¹A + τ L_w) into the factor's values, S⁻¹A Φ into `next`.
    fn assemble(&self, phi: &[f64], ws: &mut FlowWorkspace, floor: f64) {
        let ops = self.ops;
        let values = ws.factor.values_mut();
        values.iter_mut().for_each(|x| *x = 0.0);
        for v in 0..ops.n {
            let d = ops.mass[v] / ws.vertex_grad[v];
            values[self.pattern.diagonal_slot(v)] = d;
            ws.next[v] = d * phi[v];
        }
        let grad_norm = &ws.grad_norm;
        let beta = self.beta.as_deref();
        ops.add_weighted_laplacian(
            |f| beta.map_or(1.0, |b| b[f]) / grad_norm[f].max(floor),
            self.tau,
            self.pattern,
            values,
        );
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::geometry::mesh::Mesh;
    use glam::DVec3;

    /// The bumpy torus with its operators and symbolic factorisation, as a flow needs them.
    pub(crate) fn torus_setup(nu: usize, nv: usize) -> (Mesh, SurfaceOperators, CholeskyPattern) {
        let mesh = bumpy_torus(nu, nv);
        let vertices: Vec<u32> = (0..mesh.n_vertices() as u32).collect();
        let ops = SurfaceOperators::new(&mesh, &vertices).unwrap();
        let pattern = CholeskyPattern::new(ops.n, &ops.edges, usize::MAX).unwrap();
        (mesh, ops, pattern)
    }

    /// A closed, bumpy surface: a torus of `nu` × `nv` vertices whose tube radius varies, so
    /// that the flow has a neck to gather at.
    pub(crate) fn bumpy_torus(nu: usize, nv: usize) -> Mesh {
        let mut positions = Vec::new();
        for i in 0..nu {
            let u = i as f64 / nu as f64 * std::f64::consts::TAU;
            let r = 0.25 + 0.15 * (2.0 * u).cos();
            for j in 0..nv {
                let v = j as f64 / nv as f64 * std::f64::consts::TAU;
                positions.push(DVec3::new(
                    (1.0 + r * v.cos()) * u.cos(),
                    (1.0 + r * v.cos()) * u.sin(),
                    r * v.sin(),
                ));
            }
        }
        let id = |i: usize, j: usize| ((i % nu) * nv + j % nv) as u32;
        let mut triangles = Vec::new();
        for i in 0..nu {
            for j in 0..nv {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        Mesh::new(positions, triangles).unwrap()
    }

    /// The stale-factor PCG with the extrapolated guess against the same backward Euler steps
    /// each solved by a fresh factorisation: the fields agree to far below the discretisation
    /// error, and the shortcut did save factorisations.
    #[test]
    fn preconditioned_steps_match_direct_solves() {
        let (mesh, ops, pattern) = torus_setup(60, 16);
        let params = FlowParams {
            iterations: 60,
            // Three times the default step, so that the stale factor's PCG is given up at
            // times (4 runs here; none at the default since its diagonal scaling).
            time_step: 0.03,
            ..FlowParams::default()
        };
        let flow = Flow::new(&ops, &pattern, params);
        let initial: Vec<f64> = mesh
            .positions
            .iter()
            .map(|p| (p.truncate() - glam::DVec2::new(1.0, 0.0)).length())
            .collect();
        let mut fast = initial.clone();
        let mut ws = flow.workspace().unwrap();
        flow.evolve(&mut fast, &mut ws, &|| true).unwrap();
        assert!(
            ws.factorizations < params.iterations as u64 / 2,
            "{}",
            ws.factorizations
        );
        // The early steps change φ fast: some stale-factor solves are given up and finished
        // from their iterate with a fresh factor, a path this comparison covers.
        assert!(ws.gave_up > 0, "no PCG run was given up");

        let mut direct = initial.clone();
        let mut wd = flow.workspace().unwrap();
        flow.face_gradient_norms(&direct, &mut wd.grad_norm);
        let mean_grad = wd
            .grad_norm
            .iter()
            .zip(&ops.face_area)
            .map(|(g, a)| g * a)
            .sum::<f64>()
            / ops.total_area;
        let floor = GRADIENT_FLOOR * mean_grad;
        for _ in 0..params.iterations {
            flow.face_gradient_norms(&direct, &mut wd.grad_norm);
            flow.vertex_gradient_norms(&mut wd, floor);
            flow.assemble(&direct, &mut wd, floor);
            wd.factor.factorize().unwrap();
            wd.factor.solve_in_place(&mut wd.next, &mut wd.solve);
            direct.copy_from_slice(&wd.next);
        }
        let range = initial.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let moved = initial
            .iter()
            .zip(&direct)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let diff = fast
            .iter()
            .zip(&direct)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(moved > 0.05 * range, "the flow hardly moved: {moved}");
        assert!(diff < 1e-4 * range, "PCG vs direct: {diff} (range {range})");
    }
}
