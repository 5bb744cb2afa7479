//! The Fiedler-vector segmentation of the Fiedler paper, whole: per connected component build
//! the Laplacian (step 1), compute the Fiedler vector (step 2), its profile and cuts
//! (steps 3–8), then label vertices and faces; and the divide-and-conquer refinement of one
//! segment that the paper's conclusion proposes (Fig. 1: the remaining mesh is the source of
//! the next iteration).
//!
//! Several components: λ2 = 0 on a disconnected graph, so each component is segmented on its
//! own; `k` is the number of bands per component, a component too small for `k` bands gets as
//! many as its profile allows. When no component can take `k` (k above the vertex count, or
//! above the maxima of every profile) the call still succeeds, with the most bands any
//! component allows, and says so in `Segmentation::warnings` (best effort, never a refusal).
//! Labels are numbered by component (in order of their smallest vertex index), then by
//! increasing Fiedler value. Unreferenced vertices get `NO_LABEL`.
//!
//! Why one file: the bands, their automatic count, the refinement and the divide-and-conquer
//! step share the per-component run and its labelling.

use crate::error::{Error, Result};
use crate::fiedler::profile::{self, ProfileFilter, band};
use crate::geometry::laplacian::{Laplacian, LocalLaplacian, Weights, laplacian};
use crate::geometry::mesh::{Mesh, NO_LABEL, sub_mesh};
use crate::numerics::eigen::{Eigenpairs, smallest_nonzero_eigenpairs};
use crate::progress::Progress;
use crate::segmentation::boundary_refinement::{RefineParams, refine_boundaries};
use crate::segmentation::concave_merge::{AUTOMATIC_MERGE, MergeParams, MergePlan, merge_plan};
use crate::segmentation::labels::{face_values, follow_face_labels, split_connected};
use glam::{DMat3, DVec3};
use std::collections::HashMap;
use std::sync::Arc;

pub use crate::fiedler::spectrum::{ComponentRun, ComponentSpectrum};
pub use crate::segmentation::Segmentation;

/// Eigenpairs computed per component: λ2 and the next two, enough to see a repeated λ2.
pub const EIGENPAIRS: usize = 3;
/// Bands per component of the automatic count's over-segmentation (k = 0), as many as GCF's
/// clusters (`gcf::automatic_k::AUTO_OVERSEGMENT`); a profile with fewer maxima gives fewer.
pub const AUTO_BANDS: usize = 15;
/// The automatic count's merge: GCF's (`AUTOMATIC_MERGE`) between neighbouring bands only, so
/// that every cut kept is still a threshold on the Fiedler value.
pub const FIEDLER_AUTOMATIC_MERGE: MergeParams = MergeParams {
    neighbours_only: true,
    ..AUTOMATIC_MERGE
};
/// Relative gap (λ3 − λ2)/λ2 under which λ2 counts as repeated: the eigenvector is then not
/// determined by the matrix to the solver's accuracy, so one is chosen by a fixed rule.
pub const REPEATED_GAP: f64 = 1e-6;

#[derive(Clone, Debug, PartialEq)]
pub struct FiedlerParams {
    /// Bands per component (the paper's k); ignored when `thresholds` is given. 0: chosen per
    /// component by the minima rule: the profile cut into `AUTO_BANDS` bands, the cuts moved
    /// onto concave creases, then neighbouring bands merged across boundaries that are not
    /// creases and bands that do not protrude (`AUTOMATIC_MERGE`, neighbours only);
    /// `ComponentRun::automatic_k` is the count left, `ComponentRun::peak_rule_k` the count
    /// the prominences of the profile's peaks suggest, and `Segmentation::merged_boundaries`
    /// the evidence.
    pub k: usize,
    /// Moving-average window as a fraction of the component's vertex count (paper: 1–10 %).
    pub window: f64,
    pub weights: Weights,
    /// The interactive mode: thresholds on the Fiedler value instead of automatic cuts.
    pub thresholds: Option<Vec<f64>>,
    /// Split every segment into edge-connected pieces.
    pub split_connected: bool,
    /// How the second differences are low-passed (step 6).
    pub filter: ProfileFilter,
    /// Move the bands' cuts onto the nearby concave creases
    /// (`segmentation::boundary_refinement`), given thresholds' cuts too, so that a run's
    /// thresholds given back reproduce it. Default on.
    pub refine_boundaries: bool,
}

impl Default for FiedlerParams {
    fn default() -> Self {
        FiedlerParams {
            k: 3,
            window: 0.05,
            weights: Weights::Unit,
            thresholds: None,
            split_connected: false,
            filter: ProfileFilter::AbsoluteThenAverage,
            refine_boundaries: true,
        }
    }
}

impl FiedlerParams {
    pub fn validate(&self, _mesh: &Mesh) -> Result<()> {
        if !(self.window > 0.0 && self.window < 1.0) {
            return Err(Error::invalid_argument(format!(
                "window must be a fraction of the vertex count in (0, 1), got {}",
                self.window
            )));
        }
        // A k larger than the mesh allows (than its vertex count, or its profile's maxima) is
        // not an error: the segmentation takes the most bands it can and says so in
        // `Segmentation::warnings`.
        match &self.thresholds {
            Some(t) => profile::validate_thresholds(t),
            None => Ok(()),
        }
    }
}

/// Spectra already computed on a handle, per weight kind, so that a change of k, window or
/// thresholds (the interactive loop) does not recompute eigenvectors.
#[derive(Default)]
pub struct SpectrumCache {
    entries: HashMap<Weights, Vec<Arc<ComponentSpectrum>>>,
    /// The Laplacian of the GCF affinity, set when a GCF metric is computed.
    gcf_laplacian: Option<Laplacian>,
}

impl SpectrumCache {
    /// Installs the GCF affinity's Laplacian (a new metric): spectra of the old one go.
    pub fn set_gcf_laplacian(&mut self, lap: Laplacian) {
        self.entries.remove(&Weights::Gcf);
        self.gcf_laplacian = Some(lap);
    }
}

pub fn component_vertex_lists(mesh: &Mesh) -> Vec<Vec<u32>> {
    let mut lists = vec![Vec::new(); mesh.topology.n_components];
    for (v, &c) in mesh.topology.vertex_component.iter().enumerate() {
        if c != NO_LABEL {
            lists[c as usize].push(v as u32);
        }
    }
    lists
}

/// Step 2: the Fiedler vector of one component, with a fixed choice when λ2 is repeated.
pub fn component_spectrum(
    mesh: &Mesh,
    lap: &Laplacian,
    vertices: Vec<u32>,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<ComponentSpectrum> {
    let local = LocalLaplacian::restrict(mesh, lap, &vertices)?;
    let pairs = smallest_nonzero_eigenpairs(&local, EIGENPAIRS, memory_limit, progress)?;
    let (fiedler, multiplicity) = choose_fiedler_vector(mesh, &vertices, &local, &pairs);
    if let Some(i) = fiedler.iter().position(|u| !u.is_finite()) {
        return Err(Error::numerical(format!(
            "the Fiedler vector of the component of vertex {} is not finite at vertex {}",
            vertices[0], vertices[i]
        )));
    }
    Ok(ComponentSpectrum {
        vertices,
        eigenvalues: pairs.values,
        fiedler,
        multiplicity,
    })
}

/// When λ2 is repeated (symmetric shapes), any vector of its eigenspace is a Fiedler vector.
/// We take the one most aligned with the component's principal axis (the direction of largest
/// spread), so the first cut goes across the longest dimension, deterministically.
fn choose_fiedler_vector(
    mesh: &Mesh,
    vertices: &[u32],
    local: &LocalLaplacian,
    pairs: &Eigenpairs,
) -> (Vec<f64>, usize) {
    let n = vertices.len();
    if pairs.values.is_empty() {
        return (vec![0.0; n], 1);
    }
    let l2 = pairs.values[0];
    let multiplicity = pairs
        .values
        .iter()
        .take_while(|&&l| l - l2 <= REPEATED_GAP * l2.abs())
        .count();
    if multiplicity == 1 {
        return (pairs.vectors[0].clone(), 1);
    }
    // Scaled into [-1, 1]: the axis does not depend on the scale, and coordinates near the
    // f64 limits (1e300) would overflow the covariance into NaN.
    let scale = vertices
        .iter()
        .map(|&v| mesh.positions[v as usize].abs().max_element())
        .fold(0.0, f64::max);
    let scale = if scale > 0.0 { scale } else { 1.0 };
    let points: Vec<DVec3> = vertices
        .iter()
        .map(|&v| mesh.positions[v as usize] / scale)
        .collect();
    let axis_coordinate: Vec<f64> = {
        let axis = principal_axis(&points);
        points.iter().map(|p| p.dot(axis)).collect()
    };
    let coefficients: Vec<f64> = pairs.vectors[..multiplicity]
        .iter()
        .map(|u| {
            u.iter()
                .zip(&axis_coordinate)
                .zip(&local.mass)
                .map(|((a, b), m)| a * b * m)
                .sum()
        })
        .collect();
    let norm = coefficients.iter().map(|c| c * c).sum::<f64>().sqrt();
    if !(norm > 0.0 && norm.is_finite()) {
        return (pairs.vectors[0].clone(), multiplicity);
    }
    let mut u = vec![0.0; n];
    for (c, v) in coefficients.iter().zip(&pairs.vectors) {
        u.iter_mut().zip(v).for_each(|(x, y)| *x += c / norm * y);
    }
    // The projection makes the Fiedler value grow along the principal axis.
    (u, multiplicity)
}

/// Dominant eigenvector of the covariance of the points, by power iteration (deterministic).
fn principal_axis(points: &[DVec3]) -> DVec3 {
    let centre = points.iter().copied().sum::<DVec3>() / points.len().max(1) as f64;
    let mut cov = DMat3::ZERO;
    for p in points {
        let d = *p - centre;
        cov += DMat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    let mut v = DVec3::new(1.0, 0.7, 0.3).normalize();
    for _ in 0..200 {
        let w = cov * v;
        if w.length() == 0.0 {
            return DVec3::X;
        }
        v = w.normalize();
    }
    v
}

fn spectra(
    mesh: &Mesh,
    weights: Weights,
    cache: &mut SpectrumCache,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<Vec<Arc<ComponentSpectrum>>> {
    if let Some(s) = cache.entries.get(&weights) {
        return Ok(s.clone());
    }
    progress.report(0.0, "laplacian")?;
    let computed;
    let lap = match (&cache.gcf_laplacian, weights) {
        (Some(gcf), Weights::Gcf) => gcf,
        _ => {
            computed = laplacian(mesh, weights)?;
            &computed
        }
    };
    let lists = component_vertex_lists(mesh);
    let total: usize = lists.iter().map(|l| l.len()).sum();
    let mut done = 0usize;
    let mut out = Vec::with_capacity(lists.len());
    for vertices in lists {
        let size = vertices.len();
        let (a, b) = (
            done as f32 / total as f32,
            (done + size) as f32 / total as f32,
        );
        let s = progress.within(a, b, |p| {
            component_spectrum(mesh, lap, vertices, memory_limit, p)
        })?;
        out.push(Arc::new(s));
        done += size;
    }
    cache.entries.insert(weights, out.clone());
    Ok(out)
}

/// Segments the whole mesh.
pub fn fiedler_segment(
    mesh: &Mesh,
    params: &FiedlerParams,
    cache: &mut SpectrumCache,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<Segmentation> {
    params.validate(mesh)?;
    let spectra = progress.within(0.0, 0.95, |p| {
        spectra(mesh, params.weights, cache, memory_limit, p)
    })?;
    progress.report(0.95, "profile")?;
    let seg = label_components(mesh, params, &spectra, progress)?;
    progress.report(1.0, "labels")?;
    Ok(seg)
}

fn label_components(
    mesh: &Mesh,
    params: &FiedlerParams,
    spectra: &[Arc<ComponentSpectrum>],
    progress: &mut Progress,
) -> Result<Segmentation> {
    let n = mesh.n_vertices();
    let mut fiedler = vec![f64::NAN; n];
    let mut components = Vec::with_capacity(spectra.len());
    for (c, s) in spectra.iter().enumerate() {
        for (&v, &u) in s.vertices.iter().zip(&s.fiedler) {
            fiedler[v as usize] = u;
        }
        let window = profile::window_vertices(s.vertices.len(), params.window);
        let profile = profile::profile(&s.fiedler, window, params.filter);
        let peaks = profile::ranked_peaks(&profile.filtered, profile.window);
        let peak_level = profile::peak_level(&profile.filtered, profile.window);
        let cuts = match &params.thresholds {
            Some(t) => profile::given_cuts(&profile, t, c)?,
            None if params.k == 0 => profile::automatic_cuts(&profile, AUTO_BANDS - 1),
            None => profile::automatic_cuts(&profile, params.k - 1),
        };
        components.push(ComponentRun {
            spectrum: s.clone(),
            profile,
            cuts,
            peaks,
            peak_level,
            first_label: 0,
            automatic_k: 0,
        });
    }
    if params.thresholds.is_none() {
        drop_faceless_bands(mesh, &fiedler, &mut components);
    }
    let mut warnings = Vec::new();
    if params.thresholds.is_none() && params.k > 1 {
        let best = components
            .iter()
            .map(|c| c.cuts.positions.len())
            .max()
            .unwrap_or(0);
        if best + 1 < params.k {
            let largest = components
                .iter()
                .max_by_key(|c| c.profile.sorted.len())
                .expect("a mesh has a component");
            warnings.push(k_clamped_warning(
                params.k,
                best + 1,
                largest.profile.sorted.len(),
                largest.profile.window,
                largest.cuts.positions.len(),
            ));
        }
    }
    let mut next = 0u32;
    for c in &mut components {
        c.first_label = next;
        next += c.cuts.thresholds.len() as u32 + 1;
    }
    let automatic = params.thresholds.is_none() && params.k == 0;
    // `components[c]` is the mesh's component c (spectra follow `component_vertex_lists`).
    let mut vertex_labels = vec![NO_LABEL; n];
    for c in &components {
        for &v in &c.spectrum.vertices {
            let u = fiedler[v as usize];
            vertex_labels[v as usize] = c.first_label + band(&c.cuts.thresholds, u);
        }
    }
    let values = face_values(mesh, &fiedler);
    let mut face_labels: Vec<u32> = mesh
        .triangles
        .iter()
        .zip(&values)
        .map(|(t, &u)| {
            let c = &components[mesh.topology.vertex_component[t[0] as usize] as usize];
            c.first_label + band(&c.cuts.thresholds, u)
        })
        .collect();
    let mut count = next as usize;
    let mut merge = None;
    if automatic || params.refine_boundaries {
        progress.report(0.97, "boundaries")?;
        let mut refined = face_labels.clone();
        refine_boundaries(mesh, &mut refined, count, &RefineParams::default())?;
        if automatic {
            // The automatic count: the bands merged across boundaries that are not concave
            // creases, judged on the refined cuts whether or not those are returned.
            let plan = merge_bands(mesh, &refined, count, &mut components)?;
            plan.apply(&mut vertex_labels);
            plan.apply(&mut refined);
            plan.apply(&mut face_labels);
            count = plan.count;
            merge = Some(plan);
        }
        if params.refine_boundaries {
            face_labels = refined;
            follow_face_labels(mesh, &mut vertex_labels, &face_labels);
            count =
                drop_emptied_bands(&mut components, &mut vertex_labels, &mut face_labels, count);
        }
    }
    let mut seg = Segmentation {
        vertex_labels,
        face_labels,
        count,
        components,
        fiedler,
        gcf_components: vec![],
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
    Ok(seg)
}

/// The automatic count's merge of the bands (`FIEDLER_AUTOMATIC_MERGE`, per component), with
/// each component's cuts reduced to those between bands that stayed apart, its first label
/// and `automatic_k` set.
fn merge_bands(
    mesh: &Mesh,
    face_labels: &[u32],
    count: usize,
    components: &mut [ComponentRun],
) -> Result<MergePlan> {
    let mut group = Vec::with_capacity(count);
    for (ci, c) in components.iter().enumerate() {
        group.extend(std::iter::repeat_n(ci as u32, c.cuts.thresholds.len() + 1));
    }
    let plan = merge_plan(mesh, face_labels, count, &group, &FIEDLER_AUTOMATIC_MERGE)?;
    for c in components.iter_mut() {
        // Neighbours only: band i and i + 1 became one exactly when cut i went.
        let first = c.first_label as usize;
        let kept: Vec<bool> = (0..c.cuts.thresholds.len())
            .map(|i| plan.target[first + i] != plan.target[first + i + 1])
            .collect();
        let mut keep = kept.iter();
        c.cuts
            .thresholds
            .retain(|_| *keep.next().expect("one flag per cut"));
        let mut keep = kept.iter();
        c.cuts
            .positions
            .retain(|_| *keep.next().expect("one flag per cut"));
        c.first_label = plan.target[first];
        c.automatic_k = c.cuts.thresholds.len() + 1;
    }
    Ok(plan)
}

/// A band whose faces the refinement moved to its neighbours is dropped with one of its cuts
/// (its upper one, the lower one for the last band, as `drop_faceless_bands`), and the labels
/// after it renumbered; a component's only band stays. Returns the new count.
fn drop_emptied_bands(
    components: &mut [ComponentRun],
    vertex_labels: &mut [u32],
    face_labels: &mut [u32],
    count: usize,
) -> usize {
    let mut has_face = vec![false; count];
    for &l in face_labels.iter().filter(|&&l| (l as usize) < count) {
        has_face[l as usize] = true;
    }
    for c in components.iter() {
        if c.cuts.thresholds.is_empty() {
            has_face[c.first_label as usize] = true;
        }
    }
    if has_face.iter().all(|&h| h) {
        return count;
    }
    let mut renumber = vec![NO_LABEL; count];
    let mut next = 0u32;
    for (l, _) in has_face.iter().enumerate().filter(|(_, h)| **h) {
        renumber[l] = next;
        next += 1;
    }
    for c in components.iter_mut() {
        let first = c.first_label as usize;
        // Backwards, so that dropping a cut leaves the indices of the bands before it.
        for i in (0..=c.cuts.thresholds.len()).rev() {
            if !has_face[first + i] && !c.cuts.thresholds.is_empty() {
                let drop = i.min(c.cuts.thresholds.len() - 1);
                c.cuts.thresholds.remove(drop);
                c.cuts.positions.remove(drop);
            }
        }
        c.first_label = renumber[first..]
            .iter()
            .copied()
            .find(|&r| r != NO_LABEL)
            .unwrap_or(next);
        if c.automatic_k > 0 {
            c.automatic_k = c.cuts.thresholds.len() + 1;
        }
    }
    for l in vertex_labels.iter_mut().chain(face_labels.iter_mut()) {
        if (*l as usize) < count {
            *l = renumber[*l as usize];
        }
    }
    next as usize
}

/// The warning of a k that no component can take: each component got as many bands as its
/// profile allows, `reached` at most.
fn k_clamped_warning(
    k: usize,
    reached: usize,
    vertices: usize,
    window: usize,
    maxima: usize,
) -> String {
    format!(
        "k = {k} is more than the mesh allows: its largest component ({vertices} vertices, window {window} vertices) has only {maxima} separated maxima in its filtered Fiedler profile, so at most k = {reached}; segmented with k = {reached}"
    )
}

/// A band can hold vertices but no face centroid (in a component of a few faces); a segment
/// without faces means nothing to a B-Rep or to a face colouring, so in automatic mode such a
/// band is merged into its neighbour by dropping one of its thresholds (its upper one, or the
/// lower one for the last band).
fn drop_faceless_bands(mesh: &Mesh, fiedler: &[f64], components: &mut [ComponentRun]) {
    let values = face_values(mesh, fiedler);
    let mut faces_of: Vec<Vec<f64>> = vec![Vec::new(); components.len()];
    for (t, &u) in mesh.triangles.iter().zip(&values) {
        let c = mesh.topology.vertex_component[t[0] as usize];
        faces_of[c as usize].push(u);
    }
    for (c, run) in components.iter_mut().enumerate() {
        loop {
            let bands = run.cuts.thresholds.len() + 1;
            let mut count = vec![0usize; bands];
            for &u in &faces_of[c] {
                count[band(&run.cuts.thresholds, u) as usize] += 1;
            }
            let Some(empty) = count.iter().position(|&n| n == 0) else {
                break;
            };
            let drop = if empty + 1 == bands { empty - 1 } else { empty };
            run.cuts.thresholds.remove(drop);
            run.cuts.positions.remove(drop);
        }
    }
}

/// Divide and conquer: cuts segment `target` of `current` (by its faces) into pieces with the
/// Fiedler vector of that sub-mesh alone. Piece 0 keeps the id `target`, the others get ids
/// `current.count`, `current.count + 1`, …; every other label stays. The result's components
/// and Fiedler vector are those of the sub-mesh (NaN elsewhere), in global vertex ids.
pub fn refine_segment(
    mesh: &Mesh,
    current: &Segmentation,
    target: usize,
    params: &FiedlerParams,
    memory_limit: usize,
    progress: &mut Progress,
) -> Result<Segmentation> {
    if target >= current.count {
        return Err(Error::invalid_argument(format!(
            "segment {target} does not exist: the current segmentation has {} segments",
            current.count
        )));
    }
    let faces: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&f| current.face_labels[f as usize] == target as u32)
        .collect();
    if faces.is_empty() {
        return Err(Error::invalid_argument(format!(
            "segment {target} has no faces to refine"
        )));
    }
    let sub = sub_mesh(mesh, &faces)?;
    let mut cache = SpectrumCache::default();
    let local = fiedler_segment(&sub.mesh, params, &mut cache, memory_limit, progress)?;
    let map_label = |l: u32| {
        if l == 0 {
            target as u32
        } else {
            current.count as u32 + l - 1
        }
    };

    let mut out = current.clone();
    for (lf, &gf) in sub.face_map.iter().enumerate() {
        out.face_labels[gf as usize] = map_label(local.face_labels[lf]);
    }
    out.fiedler = vec![f64::NAN; mesh.n_vertices()];
    for (lv, &gv) in sub.vertex_map.iter().enumerate() {
        if current.vertex_labels[gv as usize] == target as u32 {
            out.vertex_labels[gv as usize] = map_label(local.vertex_labels[lv]);
        }
        out.fiedler[gv as usize] = local.fiedler[lv];
    }
    out.count = current.count + local.count - 1;
    // The warnings of this call: the refinement's, not those of the segmentation refined.
    out.warnings = local
        .warnings
        .iter()
        .map(|w| format!("refining segment {target}: {w}"))
        .collect();
    out.components = local
        .components
        .into_iter()
        .map(|mut c| {
            let mut s = (*c.spectrum).clone();
            s.vertices
                .iter_mut()
                .for_each(|v| *v = sub.vertex_map[*v as usize]);
            c.spectrum = Arc::new(s);
            c.first_label = map_label(c.first_label);
            c
        })
        .collect();
    Ok(out)
}
