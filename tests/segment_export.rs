//! Segment export: per-segment meshes that reassemble the input, and the cut curves.
mod support;

use gcfseg::segmentation::export::{segment_boundaries, segment_mesh};
use gcfseg::{FiedlerParams, Mesh, NO_LABEL, Progress, SpectrumCache, fiedler_segment};

fn segment(mesh: &Mesh, k: usize) -> gcfseg::Segmentation {
    fiedler_segment(
        mesh,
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

/// Every face of the mesh comes back exactly once, with its own corners in its own order.
fn assert_reassembles(mesh: &Mesh, labels: &[u32], count: usize) {
    let mut seen = vec![0u32; mesh.triangles.len()];
    for s in 0..count as u32 {
        let part = segment_mesh(mesh, labels, s).unwrap();
        assert!(part.vertices.windows(2).all(|w| w[0] < w[1]));
        assert!(part.faces.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(part.faces.len(), part.triangles.len());
        let mut used = vec![false; part.vertices.len()];
        for (&f, tri) in part.faces.iter().zip(&part.triangles) {
            assert_eq!(labels[f as usize], s);
            let back = tri.map(|v| part.vertices[v as usize]);
            assert_eq!(back, mesh.triangles[f as usize]);
            seen[f as usize] += 1;
            for &v in tri {
                used[v as usize] = true;
            }
        }
        assert!(
            used.iter().all(|&u| u),
            "segment {s} lists an unused vertex"
        );
    }
    for (f, &n) in seen.iter().enumerate() {
        let expected = u32::from(labels[f] != NO_LABEL);
        assert_eq!(n, expected, "face {f}");
    }
}

#[test]
fn dumbbell_in_two_has_one_closed_loop_around_the_neck() {
    let raw = support::dumbbell(0.15, 0.08, 32);
    let mesh = raw.to_mesh();
    let seg = segment(&mesh, 2);
    assert_eq!(seg.count, 2);
    assert_reassembles(&mesh, &seg.face_labels, 2);
    let curves = segment_boundaries(&mesh, &seg.face_labels).unwrap();
    assert_eq!(curves.len(), 1, "{curves:?}");
    let c = &curves[0];
    assert!(c.closed);
    assert_eq!(c.labels, [0, 1]);
    // Around the neck: every point at the neck's radius, |z| < 2 - sqrt(1 - r²).
    for &v in &c.vertices {
        let p = raw.positions[v as usize];
        let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
        assert!((r - 0.15).abs() < 1e-6 && p[2].abs() < 1.1, "{p:?}");
    }
    // Winds once around the z axis, consecutive points joined by mesh edges, no repeats.
    let mut angle = 0.0;
    let n = c.vertices.len();
    let edges: std::collections::HashSet<[u32; 2]> = mesh.topology.edges.iter().copied().collect();
    for i in 0..n {
        let (a, b) = (c.vertices[i], c.vertices[(i + 1) % n]);
        assert!(edges.contains(&[a.min(b), a.max(b)]));
        let (p, q) = (raw.positions[a as usize], raw.positions[b as usize]);
        let d = q[1].atan2(q[0]) - p[1].atan2(p[0]);
        angle += (d + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
    }
    let mut sorted = c.vertices.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(sorted.len(), n);
    assert!((angle.abs() - 2.0 * std::f64::consts::PI).abs() < 1e-9);
    assert_eq!(c.vertices[0], *sorted.first().unwrap());
    // Orientation: the first edge follows the winding of its face in segment labels[0].
    let (a, b) = (c.vertices[0], c.vertices[1]);
    let owner = mesh
        .triangles
        .iter()
        .enumerate()
        .find(|(_, t)| (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b))
        .map(|(f, _)| f)
        .unwrap();
    assert_eq!(seg.face_labels[owner], c.labels[0]);
}

#[test]
fn beads_in_three_have_two_loops_in_label_order() {
    let raw = support::beads(&[1.0, 1.0, 1.0], 0.6, 0.2, 0.1, 0);
    let mesh = raw.to_mesh();
    let seg = segment(&mesh, 3);
    assert_eq!(seg.count, 3);
    assert_reassembles(&mesh, &seg.face_labels, 3);
    let curves = segment_boundaries(&mesh, &seg.face_labels).unwrap();
    let pairs: Vec<_> = curves.iter().map(|c| (c.labels, c.closed)).collect();
    assert_eq!(pairs, vec![([0, 1], true), ([1, 2], true)]);
}

#[test]
fn grid_quadrants_meet_at_a_junction_and_reach_the_border() {
    // A 4 × 4 grid cut into quadrants: four open polylines from the centre to the border.
    let raw = support::grid(4, 4);
    let mesh = raw.to_mesh();
    let labels: Vec<u32> = mesh
        .triangles
        .iter()
        .map(|t| {
            let c = t.iter().fold([0.0; 2], |acc, &v| {
                let p = raw.positions[v as usize];
                [acc[0] + p[0] / 3.0, acc[1] + p[1] / 3.0]
            });
            u32::from(c[0] > 0.5) + 2 * u32::from(c[1] > 0.5)
        })
        .collect();
    assert_reassembles(&mesh, &labels, 4);
    let curves = segment_boundaries(&mesh, &labels).unwrap();
    let centre = 2 * 5 + 2;
    let pairs: Vec<_> = curves.iter().map(|c| c.labels).collect();
    assert_eq!(pairs, vec![[0, 1], [0, 2], [1, 3], [2, 3]]);
    for c in &curves {
        assert!(!c.closed);
        assert_eq!(c.vertices.len(), 3, "{c:?}");
        let ends = [c.vertices[0], *c.vertices.last().unwrap()];
        assert!(ends.contains(&centre), "{c:?}");
        // The other end is on the border of the square.
        let other = if ends[0] == centre { ends[1] } else { ends[0] };
        let p = raw.positions[other as usize];
        assert!(p[0] == 0.0 || p[0] == 1.0 || p[1] == 0.0 || p[1] == 1.0);
    }
    // Segment labels[0] is on the left of each curve (the grid is wound counterclockwise
    // seen from +z): the left normal of the first edge points into segment labels[0].
    for c in &curves {
        let (p, q) = (
            raw.positions[c.vertices[0] as usize],
            raw.positions[c.vertices[1] as usize],
        );
        let mid = [(p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0];
        let left = [mid[0] - (q[1] - p[1]) * 0.1, mid[1] + (q[0] - p[0]) * 0.1];
        let l = u32::from(left[0] > 0.5) + 2 * u32::from(left[1] > 0.5);
        assert_eq!(l, c.labels[0], "{c:?}");
    }
}

#[test]
fn one_segment_has_no_boundary_and_odd_meshes_have_a_defined_result() {
    let raw = support::grid(3, 3);
    let mesh = raw.to_mesh();
    let zeros = vec![0u32; mesh.triangles.len()];
    assert!(segment_boundaries(&mesh, &zeros).unwrap().is_empty());
    let whole = segment_mesh(&mesh, &zeros, 0).unwrap();
    assert_eq!(whole.vertices, (0..16).collect::<Vec<u32>>());
    // A segment id with no face: an empty mesh, not an error (the C API checks the range).
    assert_eq!(segment_mesh(&mesh, &zeros, 5).unwrap(), Default::default());
    // NO_LABEL faces belong to no segment and make no cut.
    let mut some = zeros.clone();
    some[0] = NO_LABEL;
    assert!(segment_boundaries(&mesh, &some).unwrap().is_empty());
    assert_eq!(segment_mesh(&mesh, &some, 0).unwrap().faces.len(), 17);

    // A degenerate face with a repeated index, an unreferenced vertex and a second
    // component: the degenerate face exports as it is, the unreferenced vertex nowhere.
    let mut positions: Vec<glam::DVec3> = raw
        .positions
        .iter()
        .map(|p| glam::DVec3::from_array(*p))
        .collect();
    let mut triangles = raw.triangles.clone();
    triangles.push([0, 0, 5]);
    positions.push(glam::DVec3::new(9.0, 9.0, 9.0)); // unreferenced
    let base = positions.len() as u32;
    positions.extend([
        glam::DVec3::new(5.0, 0.0, 0.0),
        glam::DVec3::new(6.0, 0.0, 0.0),
        glam::DVec3::new(5.0, 1.0, 0.0),
    ]);
    triangles.push([base, base + 1, base + 2]);
    let odd = Mesh::new(positions, triangles).unwrap();
    let mut labels = vec![0u32; odd.triangles.len()];
    *labels.last_mut().unwrap() = 1;
    assert_reassembles(&odd, &labels, 2);
    assert!(segment_boundaries(&odd, &labels).unwrap().is_empty());
    let lone = segment_mesh(&odd, &labels, 1).unwrap();
    assert_eq!(lone.vertices, vec![base, base + 1, base + 2]);
    assert_eq!(lone.triangles, vec![[0, 1, 2]]);
}

#[test]
fn a_nonmanifold_edge_lies_on_the_curve_of_every_label_pair() {
    // Three triangles around the edge (0, 1), each its own segment.
    let positions = vec![
        glam::DVec3::new(0.0, 0.0, 0.0),
        glam::DVec3::new(1.0, 0.0, 0.0),
        glam::DVec3::new(0.5, 1.0, 0.0),
        glam::DVec3::new(0.5, -1.0, 0.0),
        glam::DVec3::new(0.5, 0.0, 1.0),
    ];
    let mesh = Mesh::new(positions, vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]]).unwrap();
    let curves = segment_boundaries(&mesh, &[0, 1, 2]).unwrap();
    let pairs: Vec<_> = curves.iter().map(|c| c.labels).collect();
    assert_eq!(pairs, vec![[0, 1], [0, 2], [1, 2]]);
    for c in &curves {
        assert!(!c.closed);
        assert_eq!(c.vertices.len(), 2);
    }
    // Segment 0's face winds 0 -> 1.
    assert_eq!(curves[0].vertices, vec![0, 1]);
    // Segment 1's face winds 1 -> 0.
    assert_eq!(curves[2].vertices, vec![1, 0]);
}
