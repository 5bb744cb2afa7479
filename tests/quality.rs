//! The automatic count of both methods (and the Fiedler paper's peak rule) and the Princeton
//! benchmark's measures on generated shapes whose parts are known.
mod support;

use gcfseg::eval::quality::compare;
use gcfseg::{FiedlerParams, Progress, Segmentation, SpectrumCache, Weights, fiedler_segment};

fn automatic(raw: &support::RawMesh, weights: Weights) -> Segmentation {
    let params = FiedlerParams {
        k: 0,
        weights,
        ..FiedlerParams::default()
    };
    fiedler_segment(
        &raw.to_mesh(),
        &params,
        &mut SpectrumCache::default(),
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap()
}

#[test]
fn automatic_k_counts_the_beads() {
    for (radii, step) in [
        (&[1.0, 1.0][..], 0.2),
        (&[1.0, 0.8, 1.0][..], 0.25),
        (&[1.0, 0.8, 1.0][..], 0.12),
        (&[1.0, 0.8, 1.0, 0.9][..], 0.2),
        (&[0.9, 1.1, 0.7, 1.0, 0.8][..], 0.25),
        (&[0.9, 1.1, 0.7, 1.0, 0.8][..], 0.15),
    ] {
        let raw = support::beads(radii, 0.6, 0.2, step, 0);
        let mesh = raw.to_mesh();
        let truth = support::beads_ground_truth(&raw, radii, 0.6);
        let total = mesh.triangles.len() as f64;
        for weights in [Weights::Unit, Weights::Cotangent] {
            let seg = automatic(&raw, weights);
            let case = format!("{radii:?} step {step} {weights:?}");
            // The minima rule: every bead a part, and a neck between two concave creases may
            // be one too (a tube of length 3 radii protrudes); nothing else.
            let n = radii.len();
            assert!(
                (n..2 * n).contains(&seg.count),
                "{case}: {} segments",
                seg.count
            );
            let c = &seg.components[0];
            assert_eq!(c.automatic_k, seg.count, "{case}");
            let mut faces = vec![0usize; seg.count];
            for &l in &seg.face_labels {
                faces[l as usize] += 1;
            }
            let small = faces.iter().filter(|&&f| (f as f64) < 0.03 * total).count();
            assert_eq!(faces.len() - small, n, "{case}: {faces:?}");
            // The cuts are at the necks' ends: against the beads (necks split between their
            // beads), only the neck faces differ.
            let q = compare(&mesh, &seg.face_labels, &truth).unwrap();
            assert!(
                q.hamming_distance < 0.05 && q.rand_index_error < 0.05,
                "{case}: {q:?}"
            );
            // The paper's peak rule counts the beads, its evidence as it states: the last neck
            // stands above the floor, and far above the next peak.
            assert_eq!(c.peak_rule_k(), n, "{case}");
            let (last, next) = (&c.peaks[n - 2], &c.peaks[n - 1]);
            assert!(last.prominence >= gcfseg::fiedler::profile::PEAK_FLOOR * c.peak_level);
            assert!(last.prominence > 1.5 * gcfseg::fiedler::profile::NECK_GAP * next.prominence);
            // The evidence of the merge: every boundary of the bands, those kept at least the
            // rule's strength or bounding a part that protrudes.
            assert!(!seg.merged_boundaries.is_empty(), "{case}");
            let kept = seg.merged_boundaries.iter().filter(|b| !b.merged).count();
            assert_eq!(kept, seg.count - 1, "{case}");
        }
    }
}

/// The dumbbell: its two spheres, and perhaps the neck between their creases; the peak rule
/// sees the neck as one long steep stretch of the sorted Fiedler vector, one peak: k = 2. A
/// sphere has no part: the peak rule gives 1, the automatic count the least it leaves, 2.
#[test]
fn automatic_k_of_a_dumbbell_is_two_and_of_a_sphere_one() {
    let raw = support::dumbbell(0.15, 0.08, 32);
    for weights in [Weights::Unit, Weights::Cotangent] {
        let seg = automatic(&raw, weights);
        assert!((2..=3).contains(&seg.count), "{weights:?}: {}", seg.count);
        assert_eq!(seg.components[0].peak_rule_k(), 2, "{weights:?}");
    }
    let sphere = support::uv_sphere(30, 60);
    for weights in [Weights::Unit, Weights::Cotangent] {
        let seg = automatic(&sphere, weights);
        assert_eq!(seg.count, 2, "{weights:?}");
        assert_eq!(seg.components[0].peak_rule_k(), 1, "{weights:?}");
        assert!(!seg.components[0].peaks.is_empty());
    }
}

#[test]
fn a_given_k_keeps_the_same_evidence() {
    let raw = support::beads(&[1.0, 0.8, 1.0], 0.6, 0.2, 0.25, 0);
    let mesh = raw.to_mesh();
    let run = |k| {
        let params = FiedlerParams {
            k,
            ..FiedlerParams::default()
        };
        let mut cache = SpectrumCache::default();
        fiedler_segment(
            &mesh,
            &params,
            &mut cache,
            usize::MAX,
            &mut Progress::none(),
        )
        .unwrap()
    };
    let (auto, three) = (run(0), run(3));
    // The automatic count (the beads, the necks as parts) and k = 3 see the same peaks.
    assert!((3..=5).contains(&auto.count), "{}", auto.count);
    assert_eq!(auto.components[0].peaks, three.components[0].peaks);
    // The ranked peaks are the automatic cuts' order: the first two are the cuts of k = 3.
    let mut first: Vec<usize> = three.components[0].peaks[..2]
        .iter()
        .map(|p| p.position)
        .collect();
    first.sort_unstable();
    let snapped = gcfseg::fiedler::profile::cuts_at_peaks(&three.components[0].profile, &first);
    assert_eq!(snapped, three.components[0].cuts);
}

// ---- the GCF method's automatic k: the eigengap of its spectral embedding -----------------

use gcfseg::gcf::automatic_k::{AUTO_K_MAX, AUTO_OVERSEGMENT, automatic_k, eigengaps};
use gcfseg::gcf::metric::{MetricMode, compute_gcf_metric};
use gcfseg::gcf::segmentation::{GcfParams, gcf_segment};
use gcfseg::segmentation::concave_merge::AUTOMATIC_MERGE;

/// logit λ = ln(λ / (1 − λ)), by hand.
fn logit(l: f64) -> f64 {
    (l / (1.0 - l)).ln()
}

#[test]
fn gcf_eigengaps_and_automatic_k_by_hand() {
    // logit 0.9 = ln 9, logit 0.5 = 0, logit 0.1 = −ln 9; past the last eigenvalue λ = 0,
    // clamped to 0.01: logit = −ln 99.
    let g = eigengaps(&[0.9, 0.5, 0.1]);
    let expected = [9f64.ln(), 9f64.ln(), 99f64.ln() - 9f64.ln()];
    for (a, b) in g.iter().zip(expected) {
        assert!((a - b).abs() < 1e-12, "{g:?}");
    }
    // The gap after λ3 (to 0) is the largest: 3.
    assert_eq!(automatic_k(&[0.9, 0.5, 0.1], 100), 3);
    // Eigenvalues at 1 (the cut exact affinity's parts) are clamped to 0.99: no gap between
    // them, the step after them wins; ties go to the smaller k.
    let g = eigengaps(&[1.0, 1.0, 1.0, 0.5]);
    assert_eq!(&g[..2], &[0.0, 0.0]);
    assert!((g[2] - logit(0.99)).abs() < 1e-12);
    assert_eq!(automatic_k(&[1.0, 1.0, 1.0, 0.3], 100), 3);
    // Equal gaps (the same pair of values twice, g2 = g4 = ln 9; the others 0 or negative):
    // the smaller k.
    let ev = [0.9, 0.9, 0.5, 0.9, 0.5, 0.9, 0.9, 0.9, 0.9, 0.9, 0.9];
    assert_eq!(automatic_k(&ev, 100), 2);
    // Capped at the vertex count, and never 1 on a component of two or more vertices.
    assert_eq!(automatic_k(&[1.0, 1.0, 1.0, 0.01], 2), 2);
    assert_eq!(automatic_k(&[1.0, 0.02, 0.01], 100), 2);
    assert_eq!(automatic_k(&[1.0], 1), 1);
    assert_eq!(automatic_k(&[1.0], 5), 2);
    // Only k ≤ AUTO_K_MAX is a candidate: a larger gap after λ11 does not count.
    let mut ev = vec![0.99; 10];
    ev.extend([0.98, 0.01]);
    assert_eq!(AUTO_K_MAX, 10);
    assert_eq!(automatic_k(&ev, 100), 10);
}

fn gcf_run(raw: &support::RawMesh, k: usize, mode: MetricMode, threads: usize) -> Segmentation {
    let mesh = raw.to_mesh();
    let mut p = GcfParams {
        k,
        ..GcfParams::default()
    };
    p.metric.mode = mode;
    p.metric.threads = threads;
    let m = compute_gcf_metric(&mesh, &p.metric, usize::MAX, &mut Progress::none()).unwrap();
    gcf_segment(&mesh, &m, &p, usize::MAX, &mut Progress::none()).unwrap()
}

#[test]
fn gcf_automatic_k_counts_the_beads() {
    for (radii, step, mode) in [
        (&[1.0, 1.0][..], 0.25, MetricMode::Landmark),
        (&[1.0, 0.8, 1.0][..], 0.25, MetricMode::Landmark),
        (&[0.9, 1.1, 0.7, 1.0, 0.8][..], 0.25, MetricMode::Landmark),
        (&[1.0, 0.8, 1.0][..], 0.35, MetricMode::Exact),
    ] {
        let raw = support::beads(radii, 0.6, 0.2, step, 0);
        let truth = support::beads_ground_truth(&raw, radii, 0.6);
        let seg = gcf_run(&raw, 0, mode, 0);
        let spectrum = &seg.gcf_components[0];
        // The minima rule: every bead a part, and a neck between two concave creases may be
        // one too (a tube of length 3 radii protrudes); nothing else.
        let n = radii.len();
        let case = format!("{radii:?} {mode:?}: {spectrum:?}");
        assert!((n..2 * n).contains(&seg.count), "{case}: {}", seg.count);
        // The n largest segments are the beads: every other one (a neck) is a small fraction
        // of the smallest of them.
        let mut faces = vec![0usize; seg.count];
        seg.face_labels.iter().for_each(|&l| faces[l as usize] += 1);
        faces.sort_unstable_by(|a, b| b.cmp(a));
        assert!(
            faces[n - 1] > 4 * faces.get(n).unwrap_or(&0),
            "{case}: {faces:?}"
        );
        assert_eq!(spectrum.automatic_k, seg.count);
        assert_eq!(spectrum.eigengap_k, n);
        assert_eq!(spectrum.k, AUTO_OVERSEGMENT);
        // The evidence of the merge: every boundary of the over-segmentation, the merged ones
        // first, each kept one at least the bound.
        let b = &seg.merged_boundaries;
        let merged = b.iter().filter(|x| x.merged).count();
        assert_eq!(merged, AUTO_OVERSEGMENT - seg.count, "{b:?}");
        assert!(b[..merged].iter().all(|x| x.merged));
        assert!(
            b[merged..]
                .iter()
                .all(|x| !x.merged && x.strength >= AUTOMATIC_MERGE.min_strength)
        );
        assert_eq!(spectrum.n_vertices, raw.positions.len());
        // The evidence: AUTO_K_MAX + 1 eigenvalues of N, non-increasing, the first about 1,
        // and the chosen gap the largest among the candidates.
        let ev = &spectrum.eigenvalues;
        assert_eq!(ev.len(), AUTO_K_MAX + 1);
        assert!(ev.windows(2).all(|w| w[1] <= w[0] + 1e-12), "{ev:?}");
        assert!((ev[0] - 1.0).abs() < 0.05, "{ev:?}");
        let g = eigengaps(ev);
        let chosen = g[radii.len() - 1];
        assert!(g[1..AUTO_K_MAX].iter().all(|&x| x <= chosen), "{g:?}");
        // Against the beads (necks split between their beads): only the neck faces differ.
        let q = compare(&raw.to_mesh(), &seg.face_labels, &truth).unwrap();
        assert!(
            q.hamming_distance < 0.05 && q.rand_index_error < 0.08,
            "{radii:?} {mode:?}: {q:?}"
        );
    }
}

#[test]
fn gcf_given_k_keeps_the_spectrum_and_automatic_k_is_thread_independent() {
    let raw = support::beads(&[1.0, 0.8, 1.0], 0.6, 0.2, 0.3, 0);
    let auto = gcf_run(&raw, 0, MetricMode::Landmark, 1);
    let two_threads = gcf_run(&raw, 0, MetricMode::Landmark, 2);
    assert_eq!(auto.face_labels, two_threads.face_labels);
    assert_eq!(auto.gcf_components, two_threads.gcf_components);
    // A given k: the same eigenvalues and eigengap k, its own k, no automatic count (the merge
    // of the over-segmentation does not run) and no merge evidence.
    let five = gcf_run(&raw, 5, MetricMode::Landmark, 0);
    let (a, b) = (&auto.gcf_components[0], &five.gcf_components[0]);
    assert_eq!(a.eigenvalues, b.eigenvalues);
    assert_eq!(a.eigengap_k, b.eigengap_k);
    assert!(
        (3..=5).contains(&auto.count),
        "beads and necks: {}",
        auto.count
    );
    assert_eq!(
        (a.automatic_k, a.k, b.automatic_k, b.k),
        (auto.count, AUTO_OVERSEGMENT, 0, 5)
    );
    assert!(five.merged_boundaries.is_empty() && !auto.merged_boundaries.is_empty());
    // A Fiedler segmentation carries no GCF evidence.
    assert!(automatic(&raw, Weights::Unit).gcf_components.is_empty());
}
