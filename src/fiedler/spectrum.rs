//! What the Fiedler segmentation computes per connected component and keeps: its spectrum
//! (steps 1–2 of the Fiedler paper) and the profile, cuts and peaks made from it (steps 3–8).

use crate::fiedler::profile::{Cuts, Peak, Profile};
use std::sync::Arc;

/// The spectrum of one connected component.
#[derive(Clone, Debug)]
pub struct ComponentSpectrum {
    /// Global vertex ids, ascending.
    pub vertices: Vec<u32>,
    /// λ2, λ3, … (as many as computed).
    pub eigenvalues: Vec<f64>,
    /// The Fiedler vector, M-normalised, in the order of `vertices`.
    pub fiedler: Vec<f64>,
    /// How many computed eigenvalues coincide with λ2 (1 = simple).
    pub multiplicity: usize,
}

/// One component's part of a segmentation: what `gcfseg_get_fiedler_profile` reports.
#[derive(Clone, Debug)]
pub struct ComponentRun {
    pub spectrum: Arc<ComponentSpectrum>,
    pub profile: Profile,
    pub cuts: Cuts,
    /// Every candidate cut of the profile, ranked as the automatic cuts take them (the first
    /// k − 1 are the cuts for k), with its prominence: the evidence behind an automatic k.
    pub peaks: Vec<Peak>,
    /// The scale of the prominences (`profile::peak_level`).
    pub peak_level: f64,
    /// Label of this component's first band.
    pub first_label: u32,
    /// With k = 0, the bands the automatic count left this component; 0 when the segmentation
    /// was given a k or thresholds (the count comes from merging an over-segmentation).
    pub automatic_k: usize,
}

impl ComponentRun {
    /// The paper's own suggestion, whatever k was given: 1 + the necks the peaks' prominence
    /// gap picks (`profile::automatic_cut_count`).
    pub fn peak_rule_k(&self) -> usize {
        1 + crate::fiedler::profile::automatic_cut_count(&self.peaks, self.peak_level)
    }
}
