//! The whole Fiedler method on generated shapes with known answers and on real meshes.
mod support;

use gcfseg::fiedler::profile::band;
use gcfseg::segmentation::labels::face_values;
use gcfseg::{
    ErrorKind, FiedlerParams, Mesh, NO_LABEL, Progress, Segmentation, SpectrumCache, Weights,
    fiedler_segment, refine_segment,
};

fn segment(mesh: &Mesh, params: &FiedlerParams) -> gcfseg::Result<Segmentation> {
    fiedler_segment(
        mesh,
        params,
        &mut SpectrumCache::default(),
        usize::MAX,
        &mut Progress::none(),
    )
}

fn params(k: usize) -> FiedlerParams {
    FiedlerParams {
        k,
        ..FiedlerParams::default()
    }
}

/// Labels of the vertices with z in (lo, hi), deduplicated.
fn labels_where(
    raw: &support::RawMesh,
    seg: &Segmentation,
    pred: impl Fn(f64) -> bool,
) -> Vec<u32> {
    let mut l: Vec<u32> = raw
        .positions
        .iter()
        .zip(&seg.vertex_labels)
        .filter(|(p, _)| pred(p[2]))
        .map(|(_, &l)| l)
        .collect();
    l.sort_unstable();
    l.dedup();
    l
}

#[test]
fn dumbbell_is_cut_at_the_neck() {
    let raw = support::dumbbell(0.15, 0.08, 32);
    let mesh = raw.to_mesh();
    for weights in [Weights::Unit, Weights::Cotangent] {
        for k in [2, 3] {
            let seg = segment(
                &mesh,
                &FiedlerParams {
                    k,
                    weights,
                    ..FiedlerParams::default()
                },
            )
            .unwrap();
            assert_eq!(seg.count, k);
            let lower = labels_where(&raw, &seg, |z| z < -1.3);
            let upper = labels_where(&raw, &seg, |z| z > 1.3);
            assert_eq!(
                lower.len(),
                1,
                "{weights:?} k={k}: lower sphere split {lower:?}"
            );
            assert_eq!(
                upper.len(),
                1,
                "{weights:?} k={k}: upper sphere split {upper:?}"
            );
            assert_ne!(
                lower, upper,
                "{weights:?} k={k}: both spheres in one segment"
            );
            if k == 3 {
                // The middle band lies in the tube.
                let middle = 3 - lower[0] - upper[0];
                let zs: Vec<f64> = raw
                    .positions
                    .iter()
                    .zip(&seg.vertex_labels)
                    .filter(|(_, l)| **l == middle)
                    .map(|(p, _)| p[2])
                    .collect();
                assert!(
                    zs.iter().all(|z| z.abs() < 1.3),
                    "{weights:?}: middle band leaves the tube"
                );
            }
            // Cuts fall between rings: every ring (equal z) has one label.
            let mut by_ring = std::collections::HashMap::new();
            for (p, &l) in raw.positions.iter().zip(&seg.vertex_labels) {
                let key = (p[2] * 1e6).round() as i64;
                let e = by_ring.entry(key).or_insert(l);
                assert_eq!(
                    *e, l,
                    "{weights:?} k={k}: ring at z={} straddles a cut",
                    p[2]
                );
            }
        }
    }
}

#[test]
fn labels_follow_the_thresholds_on_vertices_and_face_centroids() {
    // The paper's bands as they are: the cuts not moved onto creases.
    let mesh = support::data_mesh("bunny.off").to_mesh();
    let bands = FiedlerParams {
        refine_boundaries: false,
        ..params(4)
    };
    let seg = segment(&mesh, &bands).unwrap();
    assert_eq!(seg.count, 4);
    let c = &seg.components[0];
    assert_eq!(c.cuts.thresholds.len(), 3);
    for (v, &l) in seg.vertex_labels.iter().enumerate() {
        assert_eq!(l, band(&c.cuts.thresholds, seg.fiedler[v]));
    }
    let fv = face_values(&mesh, &seg.fiedler);
    for (f, &l) in seg.face_labels.iter().enumerate() {
        assert_eq!(l, band(&c.cuts.thresholds, fv[f]));
    }
    // Labels grow with the Fiedler value, and every band holds at least half a window.
    let sizes = gcfseg::segmentation::labels::label_sizes(&seg.vertex_labels, 4);
    assert!(
        sizes.iter().all(|&s| s >= c.profile.window / 2),
        "{sizes:?} window {}",
        c.profile.window
    );
    let sorted = &c.profile.sorted;
    assert!(sorted.windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(c.profile.second_diff.len(), sorted.len());
    // Step 5 of the paper, recomputed here.
    for i in 1..sorted.len() - 1 {
        let d = (2.0 * sorted[i] - sorted[i - 1] - sorted[i + 1]).abs();
        assert!((c.profile.second_diff[i] - d).abs() <= 1e-15);
    }
}

#[test]
fn given_thresholds_reproduce_the_automatic_cut_and_are_validated() {
    let mesh = support::data_mesh("bunny.off").to_mesh();
    // The bands themselves, both runs with their cuts as drawn.
    let bands = FiedlerParams {
        refine_boundaries: false,
        ..params(3)
    };
    let auto = segment(&mesh, &bands).unwrap();
    let t = auto.components[0].cuts.thresholds.clone();
    let given = segment(
        &mesh,
        &FiedlerParams {
            thresholds: Some(t.clone()),
            ..bands.clone()
        },
    )
    .unwrap();
    assert_eq!(given.vertex_labels, auto.vertex_labels);
    assert_eq!(given.face_labels, auto.face_labels);
    for bad in [vec![t[1], t[0]], vec![f64::NAN], vec![1e9]] {
        let err = segment(
            &mesh,
            &FiedlerParams {
                thresholds: Some(bad.clone()),
                ..params(3)
            },
        )
        .unwrap_err();
        assert_eq!(
            err.kind,
            ErrorKind::InvalidArgument,
            "{bad:?}: {}",
            err.message
        );
    }
}

#[test]
fn invalid_parameters_are_rejected_with_their_reason() {
    let mesh = support::data_mesh("decimated-knight.off").to_mesh();
    for (p, needle) in [
        (
            FiedlerParams {
                window: 0.0,
                ..params(3)
            },
            "window",
        ),
        (
            FiedlerParams {
                window: 1.0,
                ..params(3)
            },
            "window",
        ),
        (
            FiedlerParams {
                window: f64::NAN,
                ..params(3)
            },
            "window",
        ),
    ] {
        let err = segment(&mesh, &p).unwrap_err();
        assert_eq!(err.kind, ErrorKind::InvalidArgument);
        assert!(err.message.contains(needle), "{:?} → {}", p, err.message);
    }
}

/// A k more than the mesh allows is not refused: every component gets the most
/// bands it allows, and the segmentation says so in its warnings.
#[test]
fn k_more_than_the_mesh_allows_gives_the_most_it_allows_and_a_warning() {
    let mesh = support::data_mesh("decimated-knight.off").to_mesh();
    assert!(segment(&mesh, &params(2)).unwrap().warnings.is_empty());
    let mut reached = None;
    for k in [400, 10_000, u32::MAX as usize] {
        let seg = segment(&mesh, &params(k)).unwrap();
        assert!(seg.count >= 2 && seg.count < 400, "k = {k}: {}", seg.count);
        assert_eq!(*reached.get_or_insert(seg.count), seg.count, "k = {k}");
        assert!(seg.face_labels.iter().all(|&l| (l as usize) < seg.count));
        assert_eq!(seg.warnings.len(), 1, "k = {k}: {:?}", seg.warnings);
        let w = &seg.warnings[0];
        assert!(
            w.starts_with(&format!("k = {k} is more than the mesh allows: ")),
            "{w}"
        );
        assert!(
            w.ends_with(&format!(
                "so at most k = {0}; segmented with k = {0}",
                seg.count
            )),
            "{w}"
        );
    }
    // The default k = 3 on a mesh of one triangle, and on a tetrahedron.
    let one = Mesh::new(
        vec![glam::DVec3::ZERO, glam::DVec3::X, glam::DVec3::Y],
        vec![[0, 1, 2]],
    )
    .unwrap();
    let tet = Mesh::new(
        vec![
            glam::DVec3::ZERO,
            glam::DVec3::X,
            glam::DVec3::Y,
            glam::DVec3::Z,
        ],
        vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
    )
    .unwrap();
    for m in [&one, &tet] {
        let seg = segment(m, &FiedlerParams::default()).unwrap();
        assert_eq!(seg.count, 1);
        assert_eq!(seg.warnings.len(), 1);
        assert!(
            seg.warnings[0].contains("k = 3 is more than the mesh allows"),
            "{}",
            seg.warnings[0]
        );
        assert!(seg.warnings[0].contains("so at most k = 1"));
    }
    // Refining a segment into more pieces than it takes: the most it takes, and the warning
    // of the refinement only (not that of the segmentation refined).
    let seg = segment(&mesh, &params(400)).unwrap();
    let refined = refine_segment(
        &mesh,
        &seg,
        0,
        &params(200),
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap();
    assert!(refined.count >= seg.count);
    assert_eq!(refined.warnings.len(), 1, "{:?}", refined.warnings);
    assert!(
        refined.warnings[0]
            .starts_with("refining segment 0: k = 200 is more than the mesh allows: "),
        "{}",
        refined.warnings[0]
    );
    let refined = refine_segment(
        &mesh,
        &segment(&mesh, &params(2)).unwrap(),
        0,
        &params(1),
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap();
    assert!(refined.warnings.is_empty());
}

#[test]
fn same_input_same_labels() {
    let mesh = support::data_mesh("camelhead.off").to_mesh();
    let a = segment(&mesh, &params(4)).unwrap();
    let b = std::thread::spawn(move || segment(&mesh, &params(4)).unwrap())
        .join()
        .unwrap();
    assert_eq!(a.vertex_labels, b.vertex_labels);
    assert_eq!(a.face_labels, b.face_labels);
}

#[test]
fn a_mesh_with_a_boundary_segments_like_a_closed_one() {
    let mesh = support::data_mesh("camelhead.off").to_mesh();
    assert_eq!(mesh.topology.info.n_boundary_edges, 56);
    let seg = segment(
        &mesh,
        &FiedlerParams {
            weights: Weights::Cotangent,
            ..params(3)
        },
    )
    .unwrap();
    assert_eq!(seg.count, 3);
    assert!(seg.vertex_labels.iter().all(|&l| l < 3));
}

fn assert_segments_connected(mesh: &Mesh, labels: &[u32], count: usize) {
    let mut sets = gcfseg::geometry::mesh::DisjointSets::new(labels.len()).unwrap();
    let mut by_edge = std::collections::HashMap::new();
    for (f, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let key = (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]));
            by_edge.entry(key).or_insert_with(Vec::new).push(f as u32);
        }
    }
    for faces in by_edge.values() {
        for &a in faces {
            for &b in faces {
                if labels[a as usize] == labels[b as usize] {
                    sets.union(a, b);
                }
            }
        }
    }
    let mut root_of = vec![None; count];
    for f in 0..labels.len() as u32 {
        let r = sets.find(f);
        let e = root_of[labels[f as usize] as usize].get_or_insert(r);
        assert_eq!(*e, r, "segment {} is not connected", labels[f as usize]);
    }
    assert!(
        root_of.iter().all(|r| r.is_some()),
        "a segment id is unused"
    );
}

#[test]
fn split_connected_gives_connected_segments() {
    // The genus-3 "3holes" has bands that wrap around handles; with many bands some split.
    let raw = support::data_mesh("bunny.off");
    let mesh = raw.to_mesh();
    let plain = segment(&mesh, &params(6)).unwrap();
    let split = segment(
        &mesh,
        &FiedlerParams {
            split_connected: true,
            ..params(6)
        },
    )
    .unwrap();
    assert!(split.count >= plain.count);
    assert_segments_connected(&mesh, &split.face_labels, split.count);
    // Splitting only refines: each piece lies inside one original segment.
    let mut parent = vec![None; split.count];
    for (f, &l) in split.face_labels.iter().enumerate() {
        let p = parent[l as usize].get_or_insert(plain.face_labels[f]);
        assert_eq!(*p, plain.face_labels[f]);
    }
}

#[test]
fn refining_one_segment_keeps_the_others() {
    let raw = support::dumbbell(0.15, 0.08, 32);
    let mesh = raw.to_mesh();
    let seg = segment(&mesh, &params(2)).unwrap();
    let target = seg.vertex_labels[0] as usize; // the segment holding the lower pole
    let refined = refine_segment(
        &mesh,
        &seg,
        target,
        &params(2),
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap();
    assert_eq!(refined.count, 3);
    for f in 0..mesh.triangles.len() {
        if seg.face_labels[f] as usize != target {
            assert_eq!(
                refined.face_labels[f], seg.face_labels[f],
                "face {f} outside the target changed"
            );
        } else {
            assert!(refined.face_labels[f] as usize == target || refined.face_labels[f] == 2);
        }
    }
    let pieces: std::collections::BTreeSet<u32> = (0..mesh.triangles.len())
        .filter(|&f| seg.face_labels[f] as usize == target)
        .map(|f| refined.face_labels[f])
        .collect();
    assert_eq!(pieces.len(), 2, "the target segment was not cut in two");
    let err = refine_segment(
        &mesh,
        &seg,
        7,
        &params(2),
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap_err();
    assert_eq!(err.kind, ErrorKind::InvalidArgument);
}

#[test]
fn several_components_are_segmented_separately() {
    // The hourglass: two open icosphere halves touching at one vertex — one component through
    // that non-manifold vertex (components are vertex-connected), boundary edges, accepted.
    let mesh = support::data_mesh("hourglass_ico.obj").to_mesh();
    let info = mesh.topology.info;
    assert_eq!(info.n_components, 1);
    assert!(info.n_nonmanifold_vertices >= 1, "{info:?}");
    let seg = segment(&mesh, &params(2)).unwrap();
    assert_eq!(seg.count, 2);
    // Two disjoint copies of the dumbbell: each is cut at its own neck.
    let one = support::dumbbell(0.15, 0.1, 24);
    let n = one.positions.len() as u32;
    let mut two = support::RawMesh {
        positions: one.positions.clone(),
        triangles: one.triangles.clone(),
    };
    two.positions
        .extend(one.positions.iter().map(|p| [p[0] + 10.0, p[1], p[2]]));
    two.triangles
        .extend(one.triangles.iter().map(|t| t.map(|v| v + n)));
    two.positions.push([100.0, 0.0, 0.0]); // unreferenced
    let mesh = two.to_mesh();
    let seg = segment(&mesh, &params(2)).unwrap();
    assert_eq!(seg.count, 4);
    assert_eq!(seg.components.len(), 2);
    assert_eq!(*seg.vertex_labels.last().unwrap(), NO_LABEL);
    // Each component has its own labels.
    let (ca, cb) = (&seg.components[0], &seg.components[1]);
    let la: std::collections::BTreeSet<u32> = ca
        .spectrum
        .vertices
        .iter()
        .map(|&v| seg.vertex_labels[v as usize])
        .collect();
    assert!(
        cb.spectrum
            .vertices
            .iter()
            .all(|&v| !la.contains(&seg.vertex_labels[v as usize]))
    );
    assert!(seg.fiedler.last().unwrap().is_nan());
    for copy in 0..2u32 {
        let range = copy * n..(copy + 1) * n;
        let lo: std::collections::BTreeSet<u32> = range
            .clone()
            .filter(|&v| two.positions[v as usize][2] < -1.1)
            .map(|v| seg.vertex_labels[v as usize])
            .collect();
        let hi: std::collections::BTreeSet<u32> = range
            .filter(|&v| two.positions[v as usize][2] > 1.1)
            .map(|v| seg.vertex_labels[v as usize])
            .collect();
        assert_eq!(lo.len(), 1);
        assert_eq!(hi.len(), 1);
        assert_ne!(lo, hi);
    }
}

#[test]
fn mesh_info_counts_odd_elements() {
    // fan3: three triangles on one edge (non-manifold), 6 boundary edges.
    let mesh = support::data_mesh("fan3.obj").to_mesh();
    let i = mesh.topology.info;
    assert_eq!((i.n_vertices, i.n_faces, i.n_components), (5, 3, 1));
    assert_eq!(i.n_nonmanifold_edges, 1);
    assert_eq!(i.n_boundary_edges, 6);
    // Two tetrahedra sharing one vertex; a duplicate face, a repeated-index face, a zero-area
    // face and an unreferenced vertex.
    let p = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [-1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, -1.0],
        [2.0, 0.0, 0.0],
        [9.0, 9.0, 9.0],
    ];
    let mut t: Vec<[u32; 3]> = vec![
        [0, 2, 1],
        [0, 1, 3],
        [0, 3, 2],
        [1, 2, 3],
        [0, 4, 5],
        [0, 6, 4],
        [0, 5, 6],
        [4, 6, 5],
    ];
    t.push([0, 1, 3]); // duplicate
    t.push([1, 1, 2]); // repeated index
    t.push([0, 1, 7]); // collinear: zero area
    let mesh = Mesh::new(p.into_iter().map(glam::DVec3::from_array).collect(), t).unwrap();
    let i = mesh.topology.info;
    assert_eq!(i.n_duplicate_faces, 1);
    assert_eq!(i.n_degenerate_faces, 2);
    assert_eq!(i.n_unreferenced_vertices, 1);
    assert_eq!(i.n_components, 1);
    assert!(i.n_nonmanifold_vertices >= 1);
    // Accepted: segmentation works with these faces in.
    let seg = segment(&mesh, &params(2)).unwrap();
    assert_eq!(seg.vertex_labels[8], NO_LABEL);
}

#[test]
fn rejected_meshes_name_the_offending_element() {
    let p = |n: usize| {
        (0..n)
            .map(|i| glam::DVec3::new(i as f64, (i * i) as f64, 0.0))
            .collect::<Vec<_>>()
    };
    let e = Mesh::new(p(3), vec![[0, 1, 5]]).unwrap_err();
    assert_eq!(e.kind, ErrorKind::InvalidMesh);
    assert_eq!(
        e.message,
        "triangle 0 references vertex 5 but there are 3 vertices"
    );
    let mut bad = p(3);
    bad[1].y = f64::NAN;
    let e = Mesh::new(bad, vec![[0, 1, 2]]).unwrap_err();
    assert!(
        e.message
            .starts_with("vertex 1 has a non-finite coordinate"),
        "{}",
        e.message
    );
    assert_eq!(
        Mesh::new(vec![], vec![]).unwrap_err().kind,
        ErrorKind::InvalidMesh
    );
    assert_eq!(
        Mesh::new(p(3), vec![]).unwrap_err().kind,
        ErrorKind::InvalidMesh
    );
}

#[test]
fn repeated_fiedler_value_is_resolved_deterministically() {
    // A surface of revolution with few rings and long ones: the graph is a short wide band, its
    // lowest modes are the rotation pair cos θ, sin θ — λ2 = λ3 by the 64-fold symmetry.
    let raw = support::uv_sphere(6, 64);
    let stretched = support::RawMesh {
        // Stretch along x: the principal axis is x, so the chosen vector is the cos θ mode.
        positions: raw
            .positions
            .iter()
            .map(|p| [3.0 * p[0], p[1], p[2]])
            .collect(),
        triangles: raw.triangles.clone(),
    };
    let mesh = stretched.to_mesh();
    let seg = segment(&mesh, &params(2)).unwrap();
    let c = &seg.components[0];
    assert_eq!(
        c.spectrum.multiplicity, 2,
        "eigenvalues {:?}",
        c.spectrum.eigenvalues
    );
    // The cut is across x: the two halves are x < 0 and x > 0.
    let side = |l: u32| -> Vec<f64> {
        stretched
            .positions
            .iter()
            .zip(&seg.vertex_labels)
            .filter(|(_, x)| **x == l)
            .map(|(p, _)| p[0])
            .collect()
    };
    let (a, b) = (side(0), side(1));
    let (ma, mb) = (
        a.iter().sum::<f64>() / a.len() as f64,
        b.iter().sum::<f64>() / b.len() as f64,
    );
    assert!(
        ma < -1.0 && mb > 1.0,
        "halves not split across x: mean x {ma} and {mb}"
    );
    let again = segment(&mesh, &params(2)).unwrap();
    assert_eq!(seg.vertex_labels, again.vertex_labels);
}
