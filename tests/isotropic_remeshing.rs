//! Isotropic remeshing and segmentation of the homogenised mesh, on generated meshes.
mod support;

use gcfseg::homogenised_segmentation::fiedler_segment_homogenised;
use gcfseg::isotropic_remeshing::{RemeshParams, SurfaceLocator, isotropic_remesh};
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

fn segment(m: &Mesh, k: usize) -> gcfseg::Segmentation {
    fiedler_segment(
        m,
        &FiedlerParams {
            k,
            ..FiedlerParams::default()
        },
        &mut SpectrumCache::default(),
        usize::MAX,
        &mut Progress::none(),
    )
    .unwrap()
}

/// Area fraction of `m`'s faces whose label equals the label the reference mesh has at the
/// face's centroid, under the best matching of label ids (k ≤ 3).
fn agreement(m: &Mesh, labels: &[u32], reference: &Mesh, ref_labels: &[u32], k: u32) -> f64 {
    let loc = SurfaceLocator::new(&reference.positions, &reference.triangles, 0.0);
    let perms: Vec<Vec<u32>> = match k {
        2 => vec![vec![0, 1], vec![1, 0]],
        _ => vec![
            vec![0, 1, 2],
            vec![0, 2, 1],
            vec![1, 0, 2],
            vec![1, 2, 0],
            vec![2, 0, 1],
            vec![2, 1, 0],
        ],
    };
    let mut total = 0.0;
    let mut same = vec![0.0; perms.len()];
    for (f, t) in m.triangles.iter().enumerate() {
        let p = t.map(|v| m.positions[v as usize]);
        let area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
        let c = (p[0] + p[1] + p[2]) / 3.0;
        let r = ref_labels[loc.closest(c).unwrap().face as usize];
        total += area;
        for (i, perm) in perms.iter().enumerate() {
            if perm.get(labels[f] as usize) == Some(&r) {
                same[i] += area;
            }
        }
    }
    same.iter().cloned().fold(0.0, f64::max) / total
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

#[test]
fn homogenising_makes_the_uneven_segmentation_agree_with_the_even_one() {
    let even_dumbbell = support::dumbbell(0.3, 0.1, 0).to_mesh();
    let even_beads = support::beads(&[1.0, 1.0, 1.0], 1.2, 0.3, 0.1, 0).to_mesh();
    // beads(): centres at 0, 3.2, 6.4 (radius 1, gap 1.2); dense on the first bead only.
    let uneven_3 = uneven_beads(&[0.0, 3.2, 6.4], 1.6, 0.01, 0.3, 48);
    let cases = [
        (2u32, &even_dumbbell, uneven_dumbbell(0.01, 0.3, 48)),
        (3u32, &even_beads, uneven_3),
    ];
    for (k, even, uneven) in cases {
        let even: &Mesh = even;
        let reference = segment(&even, k as usize);
        let plain = segment(&uneven, k as usize);
        let homog = fiedler_segment_homogenised(
            &uneven,
            &FiedlerParams {
                k: k as usize,
                ..FiedlerParams::default()
            },
            &RemeshParams {
                target_edge_length: 0.1,
                ..RemeshParams::default()
            },
            usize::MAX,
            &mut Progress::none(),
        )
        .unwrap();
        let a_plain = agreement(&uneven, &plain.face_labels, even, &reference.face_labels, k);
        let a_homog = agreement(
            &uneven,
            &homog.segmentation.face_labels,
            even,
            &reference.face_labels,
            k,
        );
        eprintln!(
            "k = {k}: agreement with the even mesh's segmentation: plain {a_plain:.3}, homogenised {a_homog:.3}"
        );
        assert_eq!(homog.segmentation.count, k as usize);
        assert!(a_homog > 0.95, "homogenised {a_homog}");
        assert!(
            a_homog > a_plain + 0.1,
            "plain {a_plain}, homogenised {a_homog}"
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
    // A mesh of only repeated-index faces has nothing left to remesh.
    let only = Mesh::new(vec![DVec3::ZERO, DVec3::X], vec![[0, 0, 1]]).unwrap();
    let e = isotropic_remesh(&only, &RemeshParams::default())
        .err()
        .unwrap();
    assert_eq!(e.kind, gcfseg::ErrorKind::InvalidMesh);
}

/// A triangle with two coincident (or three collinear) corners is a segment: the closest point
/// must be the nearest point of that segment, never NaN (the edge formulas divide by the
/// squared edge length, 0 there). Found when remeshing marching-tetrahedra output, whose
/// corners can coincide: the NaN spread through the relaxation and the remesher then searched
/// the whole grid for every NaN vertex.
#[test]
fn closest_point_on_a_triangle_with_coincident_corners_is_finite() {
    use gcfseg::isotropic_remeshing::closest_point_on_triangle;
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
