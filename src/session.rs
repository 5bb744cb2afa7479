//! A mesh together with what has been computed on it: the spectra per weight kind, the GCF
//! metric and the last segmentation. The C API's handle holds one, and so does the CLI, so
//! the rule for when a computed metric may be reused instead of recomputed lives here once.
//!
//! The reuse rule: a stored metric serves any request whose metric parameters give the same
//! metric ([`MetricParams::same_metric`]: the initial metric, the flow, the mode, the
//! landmarks and the flow's mesh; not the thread count, which changes no value). Changing k,
//! σ, the embedding's dimension, the restarts or the seed reuses it; anything else recomputes
//! it, and installs the new metric's affinity as the `Weights::Gcf` Laplacian of the Fiedler
//! method.

use crate::error::{Error, Result};
use crate::fiedler::segmentation::{FiedlerParams, SpectrumCache, fiedler_segment, refine_segment};
use crate::gcf::metric::{GcfMetric, MetricParams, compute_gcf_metric};
use crate::gcf::segmentation::{GcfParams, gcf_laplacian, gcf_segment};
use crate::geometry::mesh::Mesh;
use crate::progress::Progress;
use crate::segmentation::Segmentation;

/// Which method made the stored segmentation: the Fiedler getters (profile, Fiedler vector)
/// need a Fiedler one, the GCF spectrum getters a GCF one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    Fiedler,
    Gcf,
}

pub struct Session {
    mesh: Mesh,
    /// Bytes one computation may allocate for its factors, bases and dense matrices.
    pub memory_limit: usize,
    cache: SpectrumCache,
    metric: Option<GcfMetric>,
    segmentation: Option<(Segmentation, Method)>,
}

impl Session {
    pub fn new(mesh: Mesh, memory_limit: usize) -> Self {
        Session {
            mesh,
            memory_limit,
            cache: SpectrumCache::default(),
            metric: None,
            segmentation: None,
        }
    }

    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// The stored GCF metric, if one was computed.
    pub fn metric(&self) -> Option<&GcfMetric> {
        self.metric.as_ref()
    }

    /// Forgets every result (the handle's recovery after a panic inside a call, when the
    /// results may be half-written); the mesh and the memory limit stay.
    pub fn clear_results(&mut self) {
        self.cache = SpectrumCache::default();
        self.metric = None;
        self.segmentation = None;
    }

    /// The last segmentation and the method that made it.
    pub fn segmentation(&self) -> Result<(&Segmentation, Method)> {
        self.segmentation
            .as_ref()
            .map(|(s, m)| (s, *m))
            .ok_or_else(|| {
                Error::not_ready(
                    "no segmentation yet: call gcfseg_fiedler_segment or gcfseg_gcf_segment first",
                )
            })
    }

    /// The last segmentation, when the Fiedler getters apply to it.
    pub fn fiedler_segmentation(&self) -> Result<&Segmentation> {
        match self.segmentation()? {
            (s, Method::Fiedler) => Ok(s),
            (_, Method::Gcf) => Err(Error::not_ready(
                "the last segmentation was made by gcfseg_gcf_segment, which has no Fiedler vector or profile: call gcfseg_fiedler_segment",
            )),
        }
    }

    /// The last segmentation, when it was made by the GCF method.
    pub fn gcf_segmentation(&self) -> Result<&Segmentation> {
        match self.segmentation()? {
            (s, Method::Gcf) => Ok(s),
            (_, Method::Fiedler) => Err(Error::not_ready(
                "the last segmentation was not made by gcfseg_gcf_segment (a Fiedler segmentation or a refinement replaced it): call gcfseg_gcf_segment",
            )),
        }
    }

    /// Stores a segmentation made elsewhere (the homogenised paths, which segment another
    /// mesh and carry the labels back).
    pub fn set_segmentation(&mut self, seg: Segmentation, method: Method) {
        self.segmentation = Some((seg, method));
    }

    /// Makes sure the session holds the metric of `params`, by the reuse rule of the module
    /// comment, and returns it. On failure the earlier metric is kept.
    pub fn ensure_metric(
        &mut self,
        params: &MetricParams,
        progress: &mut Progress,
    ) -> Result<&GcfMetric> {
        let reusable = self
            .metric
            .as_ref()
            .is_some_and(|m| m.params.same_metric(params));
        if !reusable {
            let metric = compute_gcf_metric(&self.mesh, params, self.memory_limit, progress)?;
            self.cache
                .set_gcf_laplacian(gcf_laplacian(&self.mesh, &metric)?);
            self.metric = Some(metric);
        }
        Ok(self.metric.as_ref().expect("metric stored"))
    }

    /// The Fiedler segmentation of the mesh; replaces the stored segmentation on success.
    /// `Weights::Gcf` needs a metric ([`Session::ensure_metric`]) first.
    pub fn fiedler_segment(
        &mut self,
        params: &FiedlerParams,
        progress: &mut Progress,
    ) -> Result<&Segmentation> {
        let seg = fiedler_segment(
            &self.mesh,
            params,
            &mut self.cache,
            self.memory_limit,
            progress,
        )?;
        Ok(&self.segmentation.insert((seg, Method::Fiedler)).0)
    }

    /// The GCF segmentation: the metric of `params` (reused or computed, 90 % of the
    /// progress), then embedding and k-means. Replaces the stored segmentation on success.
    pub fn gcf_segment(
        &mut self,
        params: &GcfParams,
        progress: &mut Progress,
    ) -> Result<&Segmentation> {
        progress.within(0.0, 0.9, |p| {
            self.ensure_metric(&params.metric, p).map(|_| ())
        })?;
        let metric = self.metric.as_ref().expect("metric computed");
        let seg = progress.within(0.9, 1.0, |p| {
            gcf_segment(&self.mesh, metric, params, self.memory_limit, p)
        })?;
        Ok(&self.segmentation.insert((seg, Method::Gcf)).0)
    }

    /// Divide and conquer on the stored segmentation (either method's): cuts `segment` with
    /// the Fiedler vector of its faces alone and stores the result, a Fiedler segmentation.
    pub fn refine(
        &mut self,
        segment: usize,
        params: &FiedlerParams,
        progress: &mut Progress,
    ) -> Result<&Segmentation> {
        let (current, _) = self.segmentation.as_ref().ok_or_else(|| {
            Error::not_ready(
                "refining needs a segmentation: call gcfseg_fiedler_segment or gcfseg_gcf_segment first",
            )
        })?;
        let seg = refine_segment(
            &self.mesh,
            current,
            segment,
            params,
            self.memory_limit,
            progress,
        )?;
        Ok(&self.segmentation.insert((seg, Method::Fiedler)).0)
    }
}
