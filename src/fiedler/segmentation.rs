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

use crate::error::{Error, Result};
use crate::fiedler::profile::{self, ProfileFilter, band};
use crate::geometry::laplacian::{Laplacian, LocalLaplacian, Weights, laplacian};
use crate::geometry::mesh::{Mesh, NO_LABEL, sub_mesh};
use crate::numerics::eigen::{Eigenpairs, smallest_nonzero_eigenpairs};
use crate::progress::Progress;
use crate::segmentation::boundary_refinement::{RefineParams, refine_boundaries};
use crate::segmentation::labels::{face_values, follow_face_labels, split_connected};
use glam::{DMat3, DVec3};
use std::collections::HashMap;
use std::sync::Arc;

pub use crate::fiedler::spectrum::{ComponentRun, ComponentSpectrum};
pub use crate::segmentation::Segmentation;

/// Eigenpairs computed per component: λ2 and the next two, enough to see a repeated λ2.
pub const EIGENPAIRS: usize = 3;
/// Relative gap (λ3 − λ2)/λ2 under which λ2 counts as repeated: the eigenvector is then not
/// determined by the matrix to the solver's accuracy, so one is chosen by a fixed rule.
pub const REPEATED_GAP: f64 = 1e-6;

#[derive(Clone, Debug, PartialEq)]
pub struct FiedlerParams {
    /// Bands per component (the paper's k); ignored when `thresholds` is given. 0: chosen per
    /// component from the gap in the prominences of the filtered profile's peaks
    /// (`profile::automatic_cut_count`); `ComponentRun::peaks` holds the evidence.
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
            None if params.k == 0 => {
                let count = profile::automatic_cut_count(&peaks, peak_level);
                let mut at: Vec<usize> = peaks[..count].iter().map(|p| p.position).collect();
                at.sort_unstable();
                profile::cuts_at_peaks(&profile, &at)
            }
            None => profile::automatic_cuts(&profile, params.k - 1),
        };
        components.push(ComponentRun {
            spectrum: s.clone(),
            profile,
            cuts,
            peaks,
            peak_level,
            first_label: 0,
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
    if params.refine_boundaries {
        progress.report(0.97, "boundaries")?;
        let count = next as usize;
        refine_boundaries(mesh, &mut face_labels, count, &RefineParams::default())?;
        follow_face_labels(mesh, &mut vertex_labels, &face_labels);
    }
    let mut seg = Segmentation {
        vertex_labels,
        face_labels,
        count: next as usize,
        components,
        fiedler,
        gcf_components: vec![],
        merged_boundaries: vec![],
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
