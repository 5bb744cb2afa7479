//! GCF segmentation (the GCF paper's Sect. 3.3.3): per connected component, the spectral
//! embedding of the GCF metric, then k-means into k segments; and the GCF affinity as edge
//! weights for the Fiedler segmentation.
//!
//! Several components: each is embedded and clustered on its own into min(k, its vertex count)
//! segments (components do not see each other through R; k-means gives fewer when the
//! embedding has fewer distinct points); when no component reaches k the call still succeeds
//! and `Segmentation::warnings` says so. k = 0 chooses k per component: k-means
//! into `AUTO_OVERSEGMENT` clusters, then merged across the boundaries that are not concave
//! creases (`concave_merge::AUTOMATIC_MERGE`; `automatic_k`'s eigengap is kept as evidence).
//! Labels are numbered by component
//! (in order of their smallest vertex), then by the smallest vertex of each cluster. A face
//! takes its corners' label when they agree, otherwise the cluster whose centroid is nearest
//! to the mean of its corners' embedding coordinates (the embedding at the face's centre).

use crate::error::{Error, Result, try_vec};
use crate::gcf::automatic_k::{AUTO_K_MAX, AUTO_OVERSEGMENT, GcfComponentSpectrum, automatic_k};
use crate::gcf::metric::{ComponentMetric, GcfMetric, MetricParams, check_metric};
use crate::gcf::spectral_embedding::{
    Embedding, default_sigma, embed_exact, embed_landmarks, landmark_kernel_width,
};
use crate::geometry::laplacian::{Laplacian, Weights};
use crate::geometry::mesh::{Mesh, NO_LABEL};
use crate::progress::Progress;
use crate::segmentation::Segmentation;
use crate::segmentation::boundary_refinement::{RefineParams, refine_boundaries};
use crate::segmentation::concave_merge::{AUTOMATIC_MERGE, merge_plan};
use crate::segmentation::kmeans::{Clustering, kmeans_on_threads};
use crate::segmentation::labels::follow_face_labels;
use crate::segmentation::labels::split_connected;

/// Least GCF edge weight: keeps the graph connected (λ2 > 0) and the solver well conditioned.
pub const GCF_WEIGHT_FLOOR: f64 = 1e-6;
/// k-means restarts when the caller gives 0. On camelhead (11k vertices, k = 6, exact metric)
/// 10 runs ended in seed-dependent local minima (labels 80–94 % the same for seeds 0–3), 50 and
/// 200 gave the same labels for every seed; k-means is a small part of the segmentation's time.
pub const DEFAULT_RESTARTS: usize = 50;
/// k-means seed of the defaults.
pub const DEFAULT_SEED: u64 = 0x6763_6673_6567; // "gcfseg"

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GcfParams {
    pub metric: MetricParams,
    /// Segments per connected component; 0 (the default): chosen per component (the module
    /// doc).
    pub k: usize,
    /// σ of the Gaussian affinity (eq. 3.12) in the mesh's length unit; 0: per component,
    /// `spectral_embedding::DEFAULT_SIGMA_FRACTION` × the median of R.
    pub sigma: f64,
    /// K, the embedding's dimension; 0: k.
    pub dims: usize,
    pub split_connected: bool,
    /// Move the clustering's cuts onto the nearby concave creases
    /// (`segmentation::boundary_refinement`). Default on.
    pub refine_boundaries: bool,
    /// k-means runs (the lowest inertia wins); 0: `DEFAULT_RESTARTS`.
    pub restarts: usize,
    pub seed: u64,
}

impl Default for GcfParams {
    fn default() -> Self {
        GcfParams {
            metric: MetricParams::default(),
            k: 0,
            sigma: 0.0,
            dims: 0,
            split_connected: false,
            refine_boundaries: true,
            restarts: DEFAULT_RESTARTS,
            seed: DEFAULT_SEED,
        }
    }
}

impl GcfParams {
    pub fn validate(&self, _mesh: &Mesh) -> Result<()> {
        // A k larger than the mesh allows is not an error: each component gets the most
        // segments it can and `Segmentation::warnings` says so (see `gcf_segment`).
        self.metric.validate()?;
        if !(self.sigma >= 0.0 && self.sigma.is_finite()) {
            return Err(Error::invalid_argument(format!(
                "sigma must be finite and >= 0 (0: the default), got {}",
                self.sigma
            )));
        }
        if self.dims > 1000 {
            return Err(Error::invalid_argument(format!(
                "dims = {}: at most 1000",
                self.dims
            )));
        }
        if self.restarts > 10_000 {
            return Err(Error::invalid_argument(format!(
                "restarts = {}: at most 10000",
                self.restarts
            )));
        }
        Ok(())
    }
}

/// σ used for one component: the caller's, or the default from its R.
pub fn component_sigma(c: &ComponentMetric, sigma: f64) -> f64 {
    if sigma > 0.0 {
        sigma
    } else {
        default_sigma(&c.rows, &c.sources, &c.source_weights, c.vertices.len())
    }
}

/// Segments the mesh from its metric (computed with `params.metric`).
pub fn gcf_segment(
    mesh: &Mesh,
    metric: &GcfMetric,
    params: &GcfParams,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<Segmentation> {
    params.validate(mesh)?;
    let n = mesh.n_vertices();
    let mut vertex_labels = try_vec(n, NO_LABEL, "vertex labels")?;
    let mut embedding_of = try_vec(n, (0u32, 0u32), "embedding index")?; // (component, local)
    let mut clusterings: Vec<(Embedding, Clustering, u32)> =
        Vec::with_capacity(metric.components.len());
    let mut spectra = Vec::with_capacity(metric.components.len());
    let total: usize = metric
        .components
        .iter()
        .map(|c| c.vertices.len())
        .sum::<usize>()
        .max(1);
    let mut done = 0;
    let mut next_label = 0u32;
    for (ci, c) in metric.components.iter().enumerate() {
        let size = c.vertices.len();
        // The components' share of the progress; the rest is the boundaries' stage.
        let (a, b) = (
            0.98 * done as f32 / total as f32,
            0.98 * (done + size) as f32 / total as f32,
        );
        done += size;
        let (emb, clustering, spectrum) =
            progress.within(a, b, |p| cluster_component(c, params, memory_limit, p))?;
        spectra.push(spectrum);
        let first = next_label;
        for (l, &v) in c.vertices.iter().enumerate() {
            vertex_labels[v as usize] = first + clustering.labels[l];
            embedding_of[v as usize] = (ci as u32, l as u32);
        }
        next_label += (clustering.centroids.len() / emb.dims.max(1)).max(1) as u32;
        clusterings.push((emb, clustering, first));
    }
    let mut face_labels = face_labels(mesh, &vertex_labels, &embedding_of, &clusterings);
    let mut count = next_label as usize;
    let mut merge = None;
    if params.k == 0 || params.refine_boundaries {
        progress.report(0.98, "boundaries")?;
        let mut refined = face_labels.clone();
        refine_boundaries(mesh, &mut refined, count, &RefineParams::default())?;
        if params.k == 0 {
            // The automatic count: the over-segmentation merged across boundaries that are not
            // concave creases, judged on the refined cuts (which run along the creases the
            // clustering's cuts only touch) whether or not those are returned.
            let group = label_components(&clusterings, &metric.components, count);
            let plan = merge_plan(mesh, &refined, count, &group, &AUTOMATIC_MERGE)?;
            plan.apply(&mut vertex_labels);
            plan.apply(&mut refined);
            plan.apply(&mut face_labels);
            count = plan.count;
            merge = Some(plan);
        }
        if params.refine_boundaries {
            face_labels = refined;
            follow_face_labels(mesh, &mut vertex_labels, &face_labels);
        }
    }
    let count = drop_faceless_clusters(mesh, &mut vertex_labels, &mut face_labels, count);
    if params.k == 0 {
        count_segments(mesh, &mut spectra, &face_labels, count);
    }
    let mut warnings = metric.warnings.clone();
    warnings.extend(k_clamped_warning(
        mesh,
        metric,
        params,
        &clusterings,
        &face_labels,
    ));
    let mut seg = Segmentation {
        vertex_labels,
        face_labels,
        count,
        components: vec![],
        fiedler: try_vec(n, f64::NAN, "fiedler vector")?,
        gcf_components: spectra,
        merged_boundaries: merge.map_or_else(Vec::new, |m| m.boundaries),
        warnings,
    };
    if params.split_connected {
        seg.count = split_connected(
            mesh,
            &mut seg.vertex_labels,
            &mut seg.face_labels,
            seg.count,
        )?;
    }
    progress.report(1.0, "labels")?;
    Ok(seg)
}

/// The component (index into `metric.components`) of each label `0..count`.
fn label_components(
    clusterings: &[(Embedding, Clustering, u32)],
    components: &[ComponentMetric],
    count: usize,
) -> Vec<u32> {
    let mut group = vec![0u32; count];
    for (ci, (_, _, first)) in clusterings.iter().enumerate() {
        let end = clusterings.get(ci + 1).map_or(count, |c| c.2 as usize);
        group[*first as usize..end].fill(ci as u32);
    }
    debug_assert_eq!(clusterings.len(), components.len());
    group
}

/// Each component's automatic k: the segments its faces carry after the merge (and after
/// clusters that label no face are dropped).
fn count_segments(
    mesh: &Mesh,
    spectra: &mut [GcfComponentSpectrum],
    face_labels: &[u32],
    count: usize,
) {
    let mut seen = vec![false; count];
    for (t, &l) in mesh.triangles.iter().zip(face_labels) {
        if (l as usize) < count && !seen[l as usize] {
            seen[l as usize] = true;
            let c = mesh.topology.vertex_component[t[0] as usize];
            if let Some(s) = spectra.get_mut(c as usize) {
                s.automatic_k += 1;
            }
        }
    }
}

/// The affinity stage's check of its width: finite and ≥ 0 (0 only for a metric that is 0).
fn check_width(what: &str, width: f64, c: &ComponentMetric) -> Result<()> {
    if width.is_finite() && width >= 0.0 {
        return Ok(());
    }
    Err(Error::numerical(format!(
        "affinity: {what} is {width} on the {}-vertex component of vertex {}",
        c.vertices.len(),
        c.vertices[0]
    )))
}

fn cluster_component(
    c: &ComponentMetric,
    params: &GcfParams,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<(Embedding, Clustering, GcfComponentSpectrum)> {
    let n = c.vertices.len();
    // The eigenpairs the evidence reports and the embedding needs, and always those of an
    // over-segmentation, so that the spectrum reported is the same whatever k is given.
    let evidence = (AUTO_K_MAX + 1).max(params.dims).max(params.k);
    let wanted = evidence.max(AUTO_OVERSEGMENT);
    // Each stage's output is checked finite before the next (metric, affinity, embedding: the
    // embedding's own checks), so that a numerical failure names its stage.
    check_metric(c)?;
    let sigma = component_sigma(c, params.sigma);
    check_width("σ", sigma, c)?;
    let full = progress.within(0.0, 0.7, |p| {
        if c.exact {
            embed_exact(&c.rows, n, sigma, wanted, memory_limit, p)
        } else {
            // Exact mode's σ, turned into the width of the uncut kernel that matches it.
            let width = landmark_kernel_width(&c.rows, &c.sources, &c.source_weights, n, sigma)?;
            check_width("the landmark kernel width", width, c)?;
            embed_landmarks(&c.rows, &c.sources, n, width, wanted, p)
        }
    })?;
    let eigengap_k = automatic_k(&full.eigenvalues, n);
    // k = 0: over-segment; `gcf_segment` merges the segments across weak boundaries.
    let k = if params.k > 0 {
        params.k
    } else {
        AUTO_OVERSEGMENT
    }
    .min(n);
    let dims = if params.dims > 0 { params.dims } else { k };
    let mut emb = full.leading(dims);
    normalize_rows(&mut emb);
    let restarts = if params.restarts > 0 {
        params.restarts
    } else {
        DEFAULT_RESTARTS
    };
    let clustering = progress.within(0.7, 1.0, |p| {
        let threads = params.metric.thread_count();
        kmeans_on_threads(
            &emb.coords,
            n,
            emb.dims,
            k,
            restarts,
            params.seed,
            threads,
            p,
        )
    })?;
    let spectrum = GcfComponentSpectrum {
        n_vertices: n,
        // The evidence: the AUTO_K_MAX + 1 largest (more were computed for an over-segmentation).
        eigenvalues: full.eigenvalues.into_iter().take(evidence).collect(),
        eigengap_k,
        // Filled by `gcf_segment` after the merge when k = 0.
        automatic_k: 0,
        k,
    };
    Ok((emb, clustering, spectrum))
}

/// The warning of a k that no component can take (best effort: each component got the most
/// segments it could): `None` when k is automatic or some component has k segments.
fn k_clamped_warning(
    mesh: &Mesh,
    metric: &GcfMetric,
    params: &GcfParams,
    clusterings: &[(Embedding, Clustering, u32)],
    face_labels: &[u32],
) -> Option<String> {
    if params.k <= 1 {
        return None;
    }
    // Segments per component: the distinct labels of its faces (labels are numbered by
    // component, so a component's labels are contiguous and counted by their range).
    let n_components = metric.components.len();
    let mut lo = vec![u32::MAX; n_components];
    let mut hi = vec![0u32; n_components];
    for (t, &l) in mesh.triangles.iter().zip(face_labels) {
        let c = mesh.topology.vertex_component[t[0] as usize] as usize;
        lo[c] = lo[c].min(l);
        hi[c] = hi[c].max(l);
    }
    let segments = |c: usize| {
        if lo[c] > hi[c] {
            0
        } else {
            (hi[c] - lo[c] + 1) as usize
        }
    };
    // The component that got the most (ties: the larger one, then the first).
    let best = (0..n_components).max_by(|&a, &b| {
        segments(a)
            .cmp(&segments(b))
            .then(
                metric.components[a]
                    .vertices
                    .len()
                    .cmp(&metric.components[b].vertices.len()),
            )
            .then(b.cmp(&a))
    })?;
    let reached = segments(best);
    if reached >= params.k {
        return None;
    }
    let n = metric.components[best].vertices.len();
    let (emb, cl, _) = &clusterings[best];
    let clusters = cl.centroids.len() / emb.dims.max(1);
    let which = if n_components == 1 {
        "the mesh".to_string()
    } else {
        format!("its best component ({n} vertices)")
    };
    let reason = if params.k > n {
        if n_components == 1 {
            format!("the mesh has only {n} vertices")
        } else {
            format!("its best component (the one with the most segments) has only {n} vertices")
        }
    } else if clusters < params.k {
        let hint = if emb.dims < params.k {
            " (dims >= k gives k-means more room)"
        } else {
            ""
        };
        format!(
            "the {}-dimensional embedding of {which} has only {clusters} distinct points{hint}",
            emb.dims
        )
    } else {
        format!("only {reached} of the {clusters} k-means clusters of {which} label a face")
    };
    Some(format!(
        "k = {} is more than the mesh allows: {reason}, so at most k = {reached}; segmented with k = {reached}",
        params.k
    ))
}

/// A cluster that labels no face (a few vertices between faces of other clusters, or k larger
/// than a tiny component allows) is not a segment: its vertices take the label of their
/// lowest-index incident face, and labels are renumbered without gaps, keeping their order
/// (as the Fiedler segmentation merges a band without faces). Returns the new count.
fn drop_faceless_clusters(
    mesh: &Mesh,
    vertex_labels: &mut [u32],
    face_labels: &mut [u32],
    count: usize,
) -> usize {
    let mut has_face = vec![false; count];
    for &l in face_labels.iter() {
        has_face[l as usize] = true;
    }
    if has_face.iter().all(|&h| h) {
        return count;
    }
    let mut first_face = vec![NO_LABEL; vertex_labels.len()];
    for (f, t) in mesh.triangles.iter().enumerate() {
        for &v in t {
            if first_face[v as usize] == NO_LABEL {
                first_face[v as usize] = f as u32;
            }
        }
    }
    let mut renumber = vec![NO_LABEL; count];
    let mut next = 0u32;
    for (l, &h) in has_face.iter().enumerate() {
        if h {
            renumber[l] = next;
            next += 1;
        }
    }
    for (v, l) in vertex_labels.iter_mut().enumerate() {
        if *l != NO_LABEL && !has_face[*l as usize] {
            *l = face_labels[first_face[v] as usize];
        }
    }
    vertex_labels
        .iter_mut()
        .filter(|l| **l != NO_LABEL)
        .for_each(|l| *l = renumber[*l as usize]);
    face_labels
        .iter_mut()
        .for_each(|l| *l = renumber[*l as usize]);
    next as usize
}

/// Scales every point of the embedding to unit length (Ng, Jordan and Weiss 2001) before
/// k-means. Y = Λ^½ E puts a vertex at a distance from the origin that grows with 1/√degree;
/// vertices on a neck, whose affinity the flow has made small to everything, then lie far out
/// and k-means spends clusters on them (measured: 6–18 neck vertices as a "segment" while two
/// beads merged). On the unit sphere only the direction — which parts a vertex is similar
/// to — counts. Points at the origin stay there.
fn normalize_rows(emb: &mut Embedding) {
    let dims = emb.dims;
    if dims == 0 {
        return;
    }
    for row in emb.coords.chunks_mut(dims) {
        let norm = row.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 0.0 {
            row.iter_mut().for_each(|x| *x /= norm);
        }
    }
}

fn face_labels(
    mesh: &Mesh,
    vertex_labels: &[u32],
    embedding_of: &[(u32, u32)],
    clusterings: &[(Embedding, Clustering, u32)],
) -> Vec<u32> {
    mesh.triangles
        .iter()
        .map(|t| {
            let l = t.map(|v| vertex_labels[v as usize]);
            if l[0] == l[1] && l[1] == l[2] {
                return l[0];
            }
            let (ci, _) = embedding_of[t[0] as usize];
            let (emb, cl, first) = &clusterings[ci as usize];
            let dims = emb.dims;
            let mut centre = vec![0.0; dims];
            for &v in t {
                for (c, x) in centre
                    .iter_mut()
                    .zip(emb.row(embedding_of[v as usize].1 as usize))
                {
                    *c += x / 3.0;
                }
            }
            // Nearest centroid among the corners' own clusters (ties: the lowest label).
            let mut best = (f64::INFINITY, u32::MAX);
            for &label in &l {
                let local = (label - first) as usize;
                let d: f64 = centre
                    .iter()
                    .zip(&cl.centroids[local * dims..(local + 1) * dims])
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum();
                if d < best.0 || (d == best.0 && label < best.1) {
                    best = (d, label);
                }
            }
            best.1
        })
        .collect()
}

/// The GCF affinity as edge weights for the Fiedler segmentation, unit mass. An edge (a, b)
/// gets d = R(a, b) (exact mode) or max over the landmarks s of |R(s, a) − R(s, b)| (landmark
/// mode: the largest lower bound the triangle inequality gives), then w = exp(−d²/2σ_e²)
/// (eq. 3.12) with σ_e the median of d over the component's edges, so that a neck edge, whose
/// d the flow has stretched, weighs far less than an edge inside a flattened part.
pub fn gcf_laplacian(mesh: &Mesh, metric: &GcfMetric) -> Result<Laplacian> {
    let edges = &mesh.topology.edges;
    let mut d = try_vec(edges.len(), 0.0f64, "edge weights")?;
    let mut local = try_vec(mesh.n_vertices(), u32::MAX, "local ids")?;
    for c in &metric.components {
        for (l, &v) in c.vertices.iter().enumerate() {
            local[v as usize] = l as u32;
        }
    }
    let component_of = &mesh.topology.vertex_component;
    for (e, &[a, b]) in edges.iter().enumerate() {
        let c = &metric.components[component_of[a as usize] as usize];
        let n = c.vertices.len();
        let (la, lb) = (local[a as usize] as usize, local[b as usize] as usize);
        d[e] = if c.exact {
            c.rows[la * n + lb]
        } else {
            (0..c.sources.len())
                .map(|s| (c.rows[s * n + la] - c.rows[s * n + lb]).abs())
                .fold(0.0, f64::max)
        };
    }
    // σ_e per component.
    let mut per_component: Vec<Vec<f64>> = vec![vec![]; metric.components.len()];
    for (e, &[a, _]) in edges.iter().enumerate() {
        per_component[component_of[a as usize] as usize].push(d[e]);
    }
    let sigma: Vec<f64> = per_component
        .iter_mut()
        .map(|ds| {
            if ds.is_empty() {
                return 0.0;
            }
            let mid = ds.len() / 2;
            *ds.select_nth_unstable_by(mid, |x, y| x.total_cmp(y)).1
        })
        .collect();
    let weights = edges
        .iter()
        .zip(&d)
        .map(|(&[a, _], &d)| {
            let s = sigma[component_of[a as usize] as usize];
            if s > 0.0 {
                (-d * d / (2.0 * s * s)).exp().max(GCF_WEIGHT_FLOOR)
            } else {
                1.0
            }
        })
        .collect();
    Ok(Laplacian {
        weights: Weights::Gcf,
        edge_weights: weights,
        mass: try_vec(mesh.n_vertices(), 1.0, "vertex masses")?,
    })
}
