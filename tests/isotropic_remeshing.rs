//! Isotropic remeshing and segmentation of the homogenised mesh, on generated meshes.
mod support;

use gcfseg::geometry::isotropic_remeshing::{
    RemeshParams, SurfaceLocator, isotropic_remesh, isotropic_remesh_with_progress,
};
use gcfseg::segmentation::homogenised::fiedler_segment_homogenised;
use gcfseg::{FiedlerParams, Mesh, Progress, SpectrumCache, fiedler_segment};
use glam::DVec3;

fn edge_lengths(m: &Mesh) -> Vec<f64> {
    m.topology
        .edges
        .iter()
        .map(|e| m.positions[e[0] as usize].distance(m.positions[e[1] as usize]))
        .collect()
}

fn mean_cv(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt() / mean)
}

/// Largest distance from a vertex of `a` to the surface of `b`.
fn one_sided(a: &Mesh, b: &Mesh) -> f64 {
    let loc = SurfaceLocator::new(&b.positions, &b.triangles, 0.0);
    a.positions
        .iter()
        .map(|&p| loc.closest(p).unwrap().distance)
        .fold(0.0, f64::max)
}

/// Unit spheres centred at `centres` on z joined by tubes of radius 0.3, as a surface of
/// revolution sampled very unevenly: rings `fine` apart below z = `split`, `coarse` apart
/// above, `segments` around: dense there, long thin triangles here.
fn uneven_beads(centres: &[f64], split: f64, fine: f64, coarse: f64, segments: usize) -> Mesh {
    let neck: f64 = 0.3;
    let (lo, hi) = (centres[0], centres[centres.len() - 1]);
    let profile = |z: f64| -> f64 {
        let s = |c: f64| (1.0 - (z - c) * (z - c)).max(0.0).sqrt();
        let sphere = centres.iter().map(|&c| s(c)).fold(0.0, f64::max);
        sphere.max(if z > lo && z < hi { neck } else { 0.0 })
    };
    let mut rings = Vec::new();
    let mut z = lo - 1.0 + fine;
    while z < hi + 1.0 - 1e-9 {
        let r = profile(z);
        if r > 1e-3 {
            rings.push((z, r));
        }
        z += if z < split { fine } else { coarse };
    }
    let raw = support::revolution(&rings, lo - 1.0, hi + 1.0, segments);
    raw.to_mesh()
}

fn uneven_dumbbell(fine: f64, coarse: f64, segments: usize) -> Mesh {
    uneven_beads(&[-2.0, 2.0], 0.0, fine, coarse, segments)
}

/// The Fiedler bands with their cuts as drawn: what these tests compare is the remeshing and
/// the carrying back, which the boundary refinement would blur (on a symmetric shape it may
/// move a cut to either of two equal creases).
fn segment(m: &Mesh, k: usize) -> gcfseg::Segmentation {
    fiedler_segment(
        m,
        &FiedlerParams {
            k,
            refine_boundaries: false,
            ..FiedlerParams::default()
        },
        &mut SpectrumCache::default(),
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap()
}

#[test]
fn remeshing_homogenises_an_uneven_mesh_and_stays_on_its_surface() {
    let input = uneven_dumbbell(0.01, 0.3, 48);
    let (_, cv_in) = mean_cv(&edge_lengths(&input));
    let l = 0.12;
    let out = isotropic_remesh(
        &input,
        &RemeshParams {
            target_edge_length: l,
            ..RemeshParams::default()
        },
    )
    .unwrap();
    let (mean, cv) = mean_cv(&edge_lengths(&out.mesh));
    let info = out.mesh.topology.info;
    let h = one_sided(&out.mesh, &input).max(one_sided(&input, &out.mesh));
    eprintln!(
        "input cv {cv_in:.3}, {} -> {} vertices; mean {mean:.4} (L {l}), cv {cv:.3}, Hausdorff {h:.4}",
        input.n_vertices(),
        out.mesh.n_vertices()
    );
    assert!(cv_in > 0.8, "the input is uneven: cv {cv_in}");
    assert!((mean / l - 1.0).abs() < 0.15, "mean edge {mean} for L {l}");
    assert!(cv < 0.3, "edge length cv {cv}");
    assert!(h < 0.05, "Hausdorff distance {h}");
    assert_eq!(info.n_components, 1);
    assert_eq!(info.n_boundary_edges, 0);
    assert_eq!(info.n_nonmanifold_edges, 0);
    // Closed genus 0: V - E + F = 2.
    assert_eq!(
        info.n_vertices as i64 - info.n_edges as i64 + info.n_faces as i64,
        2
    );
}

#[test]
fn feature_edges_of_a_cad_box_are_kept() {
    // A 10 × 1 × 1 box of 12 long thin triangles, as a CAD tessellation makes it.
    let mut p = Vec::new();
    for i in 0..8 {
        p.push(DVec3::new(
            10.0 * (i & 1) as f64,
            ((i >> 1) & 1) as f64,
            ((i >> 2) & 1) as f64,
        ));
    }
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut t = Vec::new();
    for q in quads {
        t.push([q[0], q[1], q[2]]);
        t.push([q[0], q[2], q[3]]);
    }
    let input = Mesh::new(p.clone(), t).unwrap();
    let out = isotropic_remesh(
        &input,
        &RemeshParams {
            target_edge_length: 0.2,
            ..RemeshParams::default()
        },
    )
    .unwrap();
    assert_eq!(out.n_feature_edges, 12);
    for corner in &p {
        assert!(
            out.mesh.positions.iter().any(|q| q == corner),
            "corner {corner} lost"
        );
    }
    // Every vertex on the box's surface, and the box's edges sampled by mesh edges.
    for q in &out.mesh.positions {
        let d = [q.x, 10.0 - q.x, q.y, 1.0 - q.y, q.z, 1.0 - q.z]
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        assert!(d.abs() < 1e-9, "{q} off the box");
    }
    let on_edge = |q: DVec3| {
        let at = |x: f64, a: f64| x.abs() < 1e-12 || (x - a).abs() < 1e-12;
        [at(q.x, 10.0), at(q.y, 1.0), at(q.z, 1.0)]
            .iter()
            .filter(|&&b| b)
            .count()
            >= 2
    };
    let edge_len: f64 = out
        .mesh
        .topology
        .edges
        .iter()
        .filter(|e| {
            let (a, b) = (
                out.mesh.positions[e[0] as usize],
                out.mesh.positions[e[1] as usize],
            );
            on_edge(a) && on_edge(b) && on_edge((a + b) / 2.0)
        })
        .map(|e| out.mesh.positions[e[0] as usize].distance(out.mesh.positions[e[1] as usize]))
        .sum();
    assert!((edge_len - 48.0).abs() < 1e-9, "box edges {edge_len}");
    let (mean, cv) = mean_cv(&edge_lengths(&out.mesh));
    eprintln!(
        "box: {} vertices, mean edge {mean:.3}, cv {cv:.3}",
        out.mesh.n_vertices()
    );
    assert!(cv < 0.35, "cv {cv}");
}

/// `m` refined where `inside(edge midpoint)`: such edges longer than `max_len` are split at
/// their midpoints, longest first, both faces of an edge at once (conforming bisection), until
/// none is left. Midpoints lie on the faces, so the surface is exactly the input's; the
/// density jumps at the region's border (graded triangles there). Returns the refined mesh
/// and, per face, the input face it lies in.
fn refine_where(m: &Mesh, inside: impl Fn(DVec3) -> bool, max_len: f64) -> (Mesh, Vec<u32>) {
    use std::collections::BTreeMap;
    let mut pos = m.positions.clone();
    let mut tris = m.triangles.clone();
    let mut parent: Vec<u32> = (0..tris.len() as u32).collect();
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let mut edge_faces: BTreeMap<(u32, u32), Vec<u32>> = BTreeMap::new();
    let link = |ef: &mut BTreeMap<(u32, u32), Vec<u32>>, t: [u32; 3], f: u32, add: bool| {
        for k in 0..3 {
            let e = ef.entry(key(t[k], t[(k + 1) % 3])).or_default();
            if add {
                e.push(f);
            } else {
                e.retain(|&g| g != f);
            }
        }
    };
    for (f, t) in tris.iter().enumerate() {
        link(&mut edge_faces, *t, f as u32, true);
    }
    loop {
        let mut long: Vec<(f64, (u32, u32))> = edge_faces
            .iter()
            .filter(|(_, f)| !f.is_empty())
            .map(|(&(a, b), _)| (pos[a as usize].distance(pos[b as usize]), (a, b)))
            .filter(|&(l, (a, b))| l > max_len && inside(0.5 * (pos[a as usize] + pos[b as usize])))
            .collect();
        if long.is_empty() {
            break;
        }
        long.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
        for (_, (a, b)) in long {
            let faces = edge_faces.get(&(a, b)).cloned().unwrap_or_default();
            if faces.is_empty() {
                continue;
            }
            let mid = pos.len() as u32;
            pos.push(0.5 * (pos[a as usize] + pos[b as usize]));
            for f in faces {
                let t = tris[f as usize];
                let k = (0..3)
                    .find(|&k| key(t[k], t[(k + 1) % 3]) == (a, b))
                    .unwrap();
                let (x, y, z) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                link(&mut edge_faces, t, f, false);
                tris[f as usize] = [x, mid, z];
                link(&mut edge_faces, [x, mid, z], f, true);
                let g = tris.len() as u32;
                tris.push([mid, y, z]);
                parent.push(parent[f as usize]);
                link(&mut edge_faces, [mid, y, z], g, true);
            }
        }
    }
    (Mesh::new(pos, tris).unwrap(), parent)
}

/// Labels per face of `m` taken from `reference` at the face's centroid (closest point).
fn labels_from(m: &Mesh, reference: &Mesh, ref_labels: &[u32]) -> Vec<u32> {
    let loc = SurfaceLocator::new(&reference.positions, &reference.triangles, 0.0);
    m.triangles
        .iter()
        .map(|t| {
            let c = t.iter().map(|&v| m.positions[v as usize]).sum::<DVec3>() / 3.0;
            ref_labels[loc.closest(c).unwrap().face as usize]
        })
        .collect()
}

fn homogenised(m: &Mesh, k: usize, l: f64) -> gcfseg::Segmentation {
    fiedler_segment_homogenised(
        m,
        &FiedlerParams {
            k,
            refine_boundaries: false,
            ..FiedlerParams::default()
        },
        &RemeshParams {
            target_edge_length: l,
            ..RemeshParams::default()
        },
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap()
    .segmentation
}

fn mean_edge(m: &Mesh) -> f64 {
    mean_cv(&edge_lengths(m)).0
}

/// The point of homogenising, by the Princeton benchmark's measures: a mesh made deliberately
/// non-homogeneous is segmented (Fiedler, unit weights) with and without homogenising, and
/// both are compared with the segmentation of the homogeneous original, carried onto the
/// uneven mesh's faces. Generated: surfaces of revolution sampled with rings 0.01 apart on one
/// part and 0.3 on the rest, against the same shapes meshed evenly (labels by closest point).
/// Real: the knight and the bunny of tests/data, first remeshed at their own mean edge length
/// (the homogeneous original; the files themselves are not: edge cv 0.37 on the knight), then
/// refined by midpoint bisection on one side of a plane (x above its median) to edges of a
/// quarter (the knight: 16 times the density there) or a half (the bunny: 4 times) of that
/// length, against the original's segmentation (the label of the face each refined face lies
/// in, exactly). Homogenising remeshes at the original's edge length. Two real cases are
/// reported, not asserted: the knight with k = 3 and the bunny with k = 4, where the
/// homogenised segmentation is not the original's either (its third or fourth cut goes to
/// another of several peaks of similar prominence, which remeshing reorders), so homogenising
/// helps there only partly.
#[test]
fn homogenising_brings_back_the_even_segmentation_by_the_quality_measures() {
    use gcfseg::eval::quality::{Quality, compare};
    struct Case {
        name: &'static str,
        k: usize,
        uneven: Mesh,
        reference: Vec<u32>,
        l: f64,
        /// Reported only: on real meshes a larger k is not stable under remeshing (below).
        asserted: bool,
    }
    let mut cases = Vec::new();
    {
        let even = support::dumbbell(0.3, 0.1, 0).to_mesh();
        let uneven = uneven_dumbbell(0.01, 0.3, 48);
        let reference = labels_from(&uneven, &even, &segment(&even, 2).face_labels);
        cases.push(Case {
            name: "dumbbell (revolution)",
            k: 2,
            uneven,
            reference,
            l: 0.1,
            asserted: true,
        });
        let even = support::beads(&[1.0, 1.0, 1.0], 1.2, 0.3, 0.1, 0).to_mesh();
        // beads(): centres at 0, 3.2, 6.4 (radius 1, gap 1.2); dense on the first bead only.
        let uneven = uneven_beads(&[0.0, 3.2, 6.4], 1.6, 0.01, 0.3, 48);
        let reference = labels_from(&uneven, &even, &segment(&even, 3).face_labels);
        cases.push(Case {
            name: "three beads (revolution)",
            k: 3,
            uneven,
            reference,
            l: 0.1,
            asserted: true,
        });
    }
    for (name, file, k, factor, asserted) in [
        (
            "knight, half refined 16x",
            "decimated-knight.off",
            2,
            4.0,
            true,
        ),
        (
            "knight, half refined 16x",
            "decimated-knight.off",
            3,
            4.0,
            false,
        ),
        ("bunny, half refined 4x", "bunny.off", 3, 2.0, true),
        ("bunny, half refined 4x", "bunny.off", 4, 2.0, false),
    ] {
        let file_mesh = support::data_mesh(file).to_mesh();
        // The homogeneous original: the file's mesh remeshed at its own mean edge length
        // (the files are not homogeneous themselves: edge cv 0.37 on the knight).
        let l = mean_edge(&file_mesh);
        let original = isotropic_remesh(
            &file_mesh,
            &RemeshParams {
                target_edge_length: l,
                ..RemeshParams::default()
            },
        )
        .unwrap()
        .mesh;
        let mut xs: Vec<f64> = original.positions.iter().map(|p| p.x).collect();
        xs.sort_by(f64::total_cmp);
        let median = xs[xs.len() / 2];
        let (uneven, parent) = refine_where(&original, |p| p.x > median, l / factor);
        let labels = segment(&original, k).face_labels;
        let reference = parent.iter().map(|&f| labels[f as usize]).collect();
        cases.push(Case {
            name,
            k,
            uneven,
            reference,
            l,
            asserted,
        });
    }
    let row = |q: &Quality| {
        format!(
            "RI {:.4}, Hamming {:.4}, GCE {:.4}, LCE {:.4}, CD {:.4}",
            q.rand_index_error, q.hamming_distance, q.gce, q.lce, q.cut_discrepancy
        )
    };
    for c in &cases {
        let (_, cv) = mean_cv(&edge_lengths(&c.uneven));
        let plain = segment(&c.uneven, c.k);
        let homog = homogenised(&c.uneven, c.k, c.l);
        let qp = compare(&c.uneven, &plain.face_labels, &c.reference).unwrap();
        let qh = compare(&c.uneven, &homog.face_labels, &c.reference).unwrap();
        eprintln!(
            "{} (k = {}, {} vertices, edge cv {cv:.2}):\n  without: {}\n  with:    {}",
            c.name,
            c.k,
            c.uneven.n_vertices(),
            row(&qp),
            row(&qh)
        );
        assert!(cv > 0.5, "{}: the input is uneven: cv {cv}", c.name);
        if !c.asserted {
            continue;
        }
        assert_eq!(homog.count, c.k, "{}", c.name);
        // Margins: homogenising at least halves the disagreement by area (Hamming) and by
        // face pairs (Rand index), brings the cuts closer (cut discrepancy), and agrees with
        // the even mesh on all but 5 % of the area.
        assert!(
            qh.hamming_distance < 0.05,
            "{}: Hamming {}",
            c.name,
            qh.hamming_distance
        );
        assert!(
            qh.hamming_distance < 0.5 * qp.hamming_distance,
            "{}: Hamming {} with, {} without",
            c.name,
            qh.hamming_distance,
            qp.hamming_distance
        );
        assert!(
            qh.rand_index_error < 0.5 * qp.rand_index_error,
            "{}: RI error {} with, {} without",
            c.name,
            qh.rand_index_error,
            qp.rand_index_error
        );
        assert!(
            qh.cut_discrepancy < qp.cut_discrepancy,
            "{}: cut discrepancy {} with, {} without",
            c.name,
            qh.cut_discrepancy,
            qp.cut_discrepancy
        );
    }
}

#[test]
fn odd_meshes_have_a_defined_result() {
    // An open grid (border), a far second component, a zero-area face, a face with a repeated
    // index, an unreferenced vertex and a non-manifold fin on the grid's edge (0, 1).
    let g = support::grid(6, 6);
    let mut p: Vec<DVec3> = g.positions.iter().map(|q| DVec3::from_array(*q)).collect();
    let mut t = g.triangles.clone();
    let b = p.len() as u32;
    p.extend([
        DVec3::new(5.0, 0.0, 0.0),
        DVec3::new(6.0, 0.0, 0.0),
        DVec3::new(5.0, 1.0, 0.0),
        DVec3::new(5.5, 0.0, 0.0), // on the edge (b, b + 1): a zero-area face
        DVec3::new(0.1, 0.0, 0.5), // the fin's apex
        DVec3::new(9.0, 9.0, 9.0), // unreferenced
    ]);
    t.push([b, b + 1, b + 2]);
    t.push([b, b + 3, b + 1]);
    t.push([b, b, b + 2]);
    t.push([0, 1, b + 4]);
    let input = Mesh::new(p, t).unwrap();
    let params = RemeshParams {
        target_edge_length: 0.1,
        ..RemeshParams::default()
    };
    let out = isotropic_remesh(&input, &params).unwrap();
    let info = out.mesh.topology.info;
    assert!(out.mesh.positions.iter().all(|q| q.is_finite()));
    assert_eq!(info.n_components, 2, "{info:?}");
    assert_eq!(info.n_unreferenced_vertices, 0);
    // The grid's border and the fin stay where they were: every input border vertex is kept.
    for (i, q) in g.positions.iter().enumerate().take(7) {
        assert!(
            out.mesh.positions.contains(&DVec3::from_array(*q)),
            "border vertex {i} moved"
        );
    }
    let seg = fiedler_segment_homogenised(
        &input,
        &FiedlerParams::default(),
        &params,
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap();
    let s = &seg.segmentation;
    assert_eq!(s.vertex_labels[input.n_vertices() - 1], gcfseg::NO_LABEL);
    assert!(s.face_labels.iter().all(|&l| (l as usize) < s.count));
    assert!(
        s.vertex_labels[..input.n_vertices() - 1]
            .iter()
            .all(|&l| (l as usize) < s.count)
    );
    // Bad lengths are named as given (NaN used to fall through to the default length).
    for bad in [f64::NAN, -1.0, f64::INFINITY] {
        let e = isotropic_remesh(
            &input,
            &RemeshParams {
                target_edge_length: bad,
                ..RemeshParams::default()
            },
        )
        .err()
        .unwrap();
        assert_eq!(e.kind, gcfseg::ErrorKind::InvalidArgument);
        assert!(
            e.message.contains(&format!("target edge length {bad}:")),
            "{}",
            e.message
        );
    }
    // A mesh of only repeated-index faces has nothing left to remesh.
    let only = Mesh::new(vec![DVec3::ZERO, DVec3::X], vec![[0, 0, 1]]).unwrap();
    let e = isotropic_remesh(&only, &RemeshParams::default())
        .err()
        .unwrap();
    assert_eq!(e.kind, gcfseg::ErrorKind::InvalidMesh);
}

#[test]
fn the_remesher_reports_progress_within_rounds_and_can_be_cancelled() {
    // About 14 000 vertices and 43 000 edges: every step of a round passes several
    // 4096-item report points.
    let input = uneven_dumbbell(0.01, 0.3, 48);
    let params = RemeshParams {
        target_edge_length: 0.05,
        iterations: 3,
        ..RemeshParams::default()
    };
    let mut reports: Vec<(f32, String)> = Vec::new();
    let mut record = |f: f32, s: &str| {
        reports.push((f, s.to_string()));
        true
    };
    let out = isotropic_remesh_with_progress(
        &input,
        &params,
        usize::MAX,
        &mut Progress::new(&mut record),
    )
    .unwrap();
    // Reporting does not change the result.
    let quiet = isotropic_remesh(&input, &params).unwrap();
    assert_eq!(out.mesh.positions, quiet.mesh.positions);
    assert_eq!(out.mesh.triangles, quiet.mesh.triangles);
    assert_eq!(reports.first().unwrap(), &(0.0, "remesh".to_string()));
    assert_eq!(reports.last().unwrap(), &(1.0, "remesh".to_string()));
    for w in reports.windows(2) {
        assert!(
            w[0].0 <= w[1].0,
            "progress went back: {:?} then {:?}",
            w[0],
            w[1]
        );
    }
    let steps = [
        "remesh-split",
        "remesh-collapse",
        "remesh-flip",
        "remesh-relax",
        "remesh-project",
    ];
    for step in steps {
        let n = reports.iter().filter(|r| r.1 == step).count();
        // Its start once per round, and reports within it on this mesh.
        assert!(n > params.iterations, "{step}: {n} reports");
    }
    eprintln!(
        "{} reports over {} rounds",
        reports.len(),
        params.iterations
    );
    // Cancelling at the first report, and at one inside a round's relaxation.
    let inside = reports
        .iter()
        .position(|r| r.1 == "remesh-relax" && r.0 > 0.34)
        .unwrap();
    let inside_stage = &reports[inside].1;
    for (at, stage) in [(0, "remesh"), (inside, inside_stage.as_str())] {
        let mut seen = 0;
        let mut cancel = |_: f32, _: &str| {
            seen += 1;
            seen <= at
        };
        let e = isotropic_remesh_with_progress(
            &input,
            &params,
            usize::MAX,
            &mut Progress::new(&mut cancel),
        )
        .err()
        .unwrap();
        assert_eq!(e.kind, gcfseg::ErrorKind::Cancelled);
        assert!(e.message.contains(&format!("'{stage}'")), "{}", e.message);
        assert_eq!(seen, at + 1, "no report after the cancel");
    }
}

#[test]
fn gcf_homogenised_segments_the_uneven_dumbbell_as_the_even_one() {
    use gcfseg::eval::quality::compare;
    use gcfseg::gcf::metric::{MetricMode, MetricParams, compute_gcf_metric};
    use gcfseg::gcf::segmentation::{GcfParams, gcf_segment};
    use gcfseg::segmentation::homogenised::gcf_segment_homogenised;
    // Landmarks and a short flow keep it quick; the same parameters on both meshes. The cut
    // as the clustering draws it: refined, this dumbbell's cut may go to either end of its
    // neck, two equal creases.
    let mut params = GcfParams {
        k: 2,
        refine_boundaries: false,
        ..GcfParams::default()
    };
    params.metric = MetricParams {
        mode: MetricMode::Landmark,
        landmarks: 16,
        ..params.metric
    };
    params.metric.flow.iterations = 20;
    let gcf = |m: &Mesh| {
        let metric =
            compute_gcf_metric(m, &params.metric, usize::MAX, &mut Progress::none()).unwrap();
        gcf_segment(m, &metric, &params, usize::MAX, &mut Progress::none()).unwrap()
    };
    let even = support::dumbbell(0.3, 0.1, 0).to_mesh();
    let uneven = uneven_dumbbell(0.02, 0.3, 32);
    let reference = labels_from(&uneven, &even, &gcf(&even).face_labels);
    let remesh = RemeshParams {
        target_edge_length: 0.1,
        ..RemeshParams::default()
    };
    let homog =
        gcf_segment_homogenised(&uneven, &params, &remesh, usize::MAX, &mut Progress::none())
            .unwrap();
    let s = &homog.segmentation;
    assert_eq!(s.count, 2);
    assert!(s.vertex_labels.iter().all(|&l| l < 2));
    // The GCF method has no Fiedler vector, on the remeshed mesh or carried back.
    assert!(s.fiedler.iter().all(|x| x.is_nan()));
    let plain = gcf(&uneven);
    let qh = compare(&uneven, &s.face_labels, &reference).unwrap();
    let qp = compare(&uneven, &plain.face_labels, &reference).unwrap();
    eprintln!(
        "GCF dumbbell: Hamming {:.4} with, {:.4} without; RI error {:.4} with, {:.4} without",
        qh.hamming_distance, qp.hamming_distance, qh.rand_index_error, qp.rand_index_error
    );
    // Homogenised: the even dumbbell's segments (Hamming 0.012, RI error 0.021), and no worse
    // than without (landmark mode's reverse estimate keeps the plain result near it too).
    assert!(
        qh.hamming_distance < 0.05 && qh.rand_index_error < 0.05,
        "{qh:?}"
    );
    assert!(qh.hamming_distance <= qp.hamming_distance, "{qh:?} {qp:?}");
    assert!(qp.rand_index_error < 0.1, "{qp:?}");
    // k = 0 counts the remeshed dumbbell's parts; its evidence is the remeshed mesh's.
    let auto = gcf_segment_homogenised(
        &uneven,
        &GcfParams { k: 0, ..params },
        &remesh,
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap();
    let a = &auto.segmentation;
    assert!((2..=15).contains(&a.count), "{}", a.count);
    assert_eq!(a.gcf_components, auto.remeshed_segmentation.gcf_components);
    assert!(a.gcf_components[0].automatic_k >= a.count);
    // A bad flow parameter is refused before any remeshing.
    let bad = GcfParams {
        sigma: f64::NAN,
        ..params
    };
    let e = gcf_segment_homogenised(&uneven, &bad, &remesh, usize::MAX, &mut Progress::none())
        .err()
        .unwrap();
    assert_eq!(e.kind, gcfseg::ErrorKind::InvalidArgument, "{}", e.message);
}

#[test]
fn the_output_size_is_bounded_before_remeshing() {
    // A strip collapsed onto a line: no area, but long edges. A tiny L would split them
    // without end; the estimate's term for needles refuses it.
    let p: Vec<DVec3> = (0..4).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
    let line = Mesh::new(p, vec![[0, 1, 2], [1, 3, 2]]).unwrap();
    assert_eq!(line.topology.info.surface_area, 0.0);
    let tiny = RemeshParams {
        target_edge_length: 1e-9,
        ..RemeshParams::default()
    };
    let e = isotropic_remesh(&line, &tiny).err().unwrap();
    assert_eq!(e.kind, gcfseg::ErrorKind::TooLarge, "{}", e.message);
    assert!(e.message.contains("more than 50000000"), "{}", e.message);
    // At a sensible L it is remeshed (and stays a line).
    let out = isotropic_remesh(
        &line,
        &RemeshParams {
            target_edge_length: 0.5,
            ..RemeshParams::default()
        },
    )
    .unwrap();
    assert!(out.mesh.positions.iter().all(|q| q.y == 0.0 && q.z == 0.0));
    // A needle to a far vertex (a tetrahedron with one corner at x = 1e9): halving its length
    // triples its faces, so the default L (that of its area and 4 vertices, 1.9e4) would make
    // about 2e8 of them; refused before remeshing. A longer L works (found by the fuzz loop,
    // which ran into minutes of splitting).
    let far = Mesh::new(
        vec![DVec3::ZERO, DVec3::X, DVec3::new(1e9, 1.0, 0.0), DVec3::Z],
        vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    )
    .unwrap();
    let e = isotropic_remesh(&far, &RemeshParams::default())
        .err()
        .unwrap();
    assert_eq!(e.kind, gcfseg::ErrorKind::TooLarge, "{}", e.message);
    let at = |l: f64| RemeshParams {
        target_edge_length: l,
        ..RemeshParams::default()
    };
    assert!(
        isotropic_remesh(&far, &at(1e7))
            .unwrap()
            .mesh
            .triangles
            .len()
            < 10_000
    );
    // The memory limit: about 200 bytes per expected face, refused before allocating.
    let sphere = support::uv_sphere(10, 12).to_mesh();
    let l = RemeshParams {
        target_edge_length: 0.05,
        ..RemeshParams::default()
    };
    let e = isotropic_remesh_with_progress(&sphere, &l, 100_000, &mut Progress::none())
        .err()
        .unwrap();
    assert_eq!(e.kind, gcfseg::ErrorKind::TooLarge);
    assert!(
        e.message.contains("over the memory limit of 100000 bytes"),
        "{}",
        e.message
    );
    let out =
        isotropic_remesh_with_progress(&sphere, &l, 100_000_000, &mut Progress::none()).unwrap();
    assert!(
        (out.mesh.triangles.len() as f64)
            * gcfseg::geometry::isotropic_remeshing::REMESH_BYTES_PER_FACE
            < 100_000_000.0
    );
}

/// A triangle with two coincident (or three collinear) corners is a segment: the closest point
/// must be the nearest point of that segment, never NaN (the edge formulas divide by the
/// squared edge length, 0 there). Found when remeshing marching-tetrahedra output, whose
/// corners can coincide: the NaN spread through the relaxation and the remesher then searched
/// the whole grid for every NaN vertex.
#[test]
fn closest_point_on_a_triangle_with_coincident_corners_is_finite() {
    use gcfseg::geometry::isotropic_remeshing::closest_point_on_triangle;
    let (a, c) = (DVec3::ZERO, DVec3::new(2.0, 0.0, 0.0));
    let m = DVec3::new(0.7, 0.0, 0.0); // collinear, not coincident: the fallback
    for tri in [
        [a, a, c],
        [a, c, c],
        [a, c, a],
        [c, a, a],
        [a, m, c],
        [m, c, a],
    ] {
        for p in [
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(-1.0, 0.5, 0.3),
            DVec3::new(3.0, -0.5, 0.0),
            DVec3::new(0.5, 0.0, 2.0),
        ] {
            let (q, bary) = closest_point_on_triangle(p, tri);
            // The closest point of the segment a–c: x clamped to [0, 2] on the x axis.
            let expected = DVec3::new(p.x.clamp(0.0, 2.0), 0.0, 0.0);
            assert!(
                q.distance(expected) < 1e-12,
                "{tri:?} {p:?}: {q:?}, expected {expected:?}"
            );
            assert!(bary.iter().all(|b| b.is_finite()));
            let from_bary = tri[0] * bary[0] + tri[1] * bary[1] + tri[2] * bary[2];
            assert!(from_bary.distance(q) < 1e-12);
        }
    }
}
