//! The automatic k of the Fiedler method and the Princeton benchmark's measures on generated
//! shapes whose parts are known.
mod support;

use gcfseg::segmentation_quality::compare;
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
        let truth = support::beads_ground_truth(&raw, radii, 0.6);
        for weights in [Weights::Unit, Weights::Cotangent] {
            let seg = automatic(&raw, weights);
            assert_eq!(seg.count, radii.len(), "{radii:?} step {step} {weights:?}");
            // The evidence: the last neck stands above the floor, and far above the next
            // peak (a gap well beyond the rule's).
            let c = &seg.components[0];
            let (last, next) = (&c.peaks[radii.len() - 2], &c.peaks[radii.len() - 1]);
            assert!(last.prominence >= gcfseg::fiedler_profile::PEAK_FLOOR * c.peak_level);
            assert!(last.prominence > 1.5 * gcfseg::fiedler_profile::NECK_GAP * next.prominence);
            // And the cuts are in the necks: the parts are the beads.
            let q = compare(&raw.to_mesh(), &seg.face_labels, &truth).unwrap();
            assert!(
                q.hamming_distance < 0.05 && q.rand_index_error < 0.05,
                "{radii:?} {weights:?}: {q:?}"
            );
        }
    }
}

/// The dumbbell's neck is one long steep stretch of the sorted Fiedler vector, so the paper's
/// filter gives it one peak: k = 2 (the average-then-absolute filter would see its two ends).
#[test]
fn automatic_k_of_a_dumbbell_is_two_and_of_a_sphere_one() {
    let raw = support::dumbbell(0.15, 0.08, 32);
    for weights in [Weights::Unit, Weights::Cotangent] {
        assert_eq!(automatic(&raw, weights).count, 2, "{weights:?}");
    }
    let sphere = support::uv_sphere(30, 60);
    for weights in [Weights::Unit, Weights::Cotangent] {
        let seg = automatic(&sphere, weights);
        assert_eq!(seg.count, 1, "{weights:?}");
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
    assert_eq!(auto.face_labels, three.face_labels);
    assert_eq!(auto.components[0].peaks, three.components[0].peaks);
    // The ranked peaks are the automatic cuts' order: the first two are the cuts of k = 3.
    let mut first: Vec<usize> = three.components[0].peaks[..2]
        .iter()
        .map(|p| p.position)
        .collect();
    first.sort_unstable();
    let snapped = gcfseg::fiedler_profile::cuts_at_peaks(&three.components[0].profile, &first);
    assert_eq!(snapped, three.components[0].cuts);
}
