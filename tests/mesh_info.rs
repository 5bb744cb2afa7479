//! `MeshInfo` (what `gcfseg_mesh_info` reports) by the header's definitions: the same counts,
//! and lengths proportional to the scale, at the two ends of the double range; faces with a
//! repeated index left out of the edge and manifoldness counts.
mod support;

use gcfseg::{Mesh, MeshInfo};
use glam::DVec3;

fn scaled(raw: &support::RawMesh, s: f64) -> Mesh {
    let positions: Vec<DVec3> = raw.positions.iter().map(|p| DVec3::from(*p) * s).collect();
    Mesh::new(positions, raw.triangles.clone()).unwrap()
}

fn counts(i: &MeshInfo) -> [usize; 10] {
    [
        i.n_vertices,
        i.n_faces,
        i.n_edges,
        i.n_components,
        i.n_boundary_edges,
        i.n_nonmanifold_edges,
        i.n_nonmanifold_vertices,
        i.n_degenerate_faces,
        i.n_duplicate_faces,
        i.n_unreferenced_vertices,
    ]
}

fn assert_relative(got: f64, want: f64, what: &str) {
    assert!(
        got.is_finite() && want.is_finite() && (got - want).abs() <= 1e-12 * want.abs(),
        "{what}: {got:e}, expected {want:e}"
    );
}

#[test]
fn statistics_at_the_ends_of_the_double_range_equal_those_at_scale_one() {
    for name in ["decimated-knight.off"] {
        let raw = support::data_mesh(name);
        let one = scaled(&raw, 1.0).topology.info;
        assert!(one.bbox_diagonal > 0.0 && one.surface_area > 0.0);
        for s in [1e300, 1e-300, 1e150, 1e-150] {
            let info = scaled(&raw, s).topology.info;
            assert_eq!(counts(&info), counts(&one), "{name} at scale {s:e}");
            assert_relative(
                info.bbox_diagonal,
                one.bbox_diagonal * s,
                &format!("{name}: bbox diagonal at {s:e}"),
            );
            let area = one.surface_area * s * s;
            if area.is_finite() && area > f64::MIN_POSITIVE {
                assert_relative(info.surface_area, area, &format!("{name}: area at {s:e}"));
            }
        }
    }
}

#[test]
fn a_grid_at_1e300_has_no_degenerate_face_and_at_1e_300_a_nonzero_diagonal() {
    let raw = support::grid(4, 3);
    let huge = scaled(&raw, 1e300).topology.info;
    assert_eq!(huge.n_degenerate_faces, 0);
    let tiny = scaled(&raw, 1e-300).topology.info;
    assert_eq!(tiny.n_degenerate_faces, 0);
    let one = scaled(&raw, 1.0).topology.info;
    assert_relative(tiny.bbox_diagonal, one.bbox_diagonal * 1e-300, "diagonal");
    assert_relative(huge.bbox_diagonal, one.bbox_diagonal * 1e300, "diagonal");
}

#[test]
fn a_face_at_f64_max_is_not_degenerate() {
    let m = f64::MAX;
    let mesh = Mesh::new(
        vec![
            DVec3::new(-m, -m, 0.0),
            DVec3::new(m, -m, 0.0),
            DVec3::new(0.0, m, 0.0),
        ],
        vec![[0, 1, 2]],
    )
    .unwrap();
    let info = mesh.topology.info;
    assert_eq!(info.n_degenerate_faces, 0);
    assert_eq!(info.bbox_diagonal, f64::INFINITY); // 2√2 × MAX is not representable
    assert_eq!(info.surface_area, f64::INFINITY);
}

/// Two triangles sharing the edge 1–2; vertices 0 1 2 3.
fn square() -> (Vec<DVec3>, Vec<[u32; 3]>) {
    (
        vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2], [1, 3, 2]],
    )
}

#[test]
fn repeated_index_faces_have_no_edges_and_make_nothing_non_manifold() {
    let (p, t) = square();
    let clean = Mesh::new(p.clone(), t.clone()).unwrap().topology.info;
    assert_eq!(
        (
            clean.n_edges,
            clean.n_boundary_edges,
            clean.n_nonmanifold_edges
        ),
        (5, 4, 0)
    );
    // (0, 0, 1) lies on the boundary edge 0–1, (1, 2, 2) on the inner edge 1–2, (3, 3, 3)
    // is a point; (0, 3, 0) would add the diagonal 0–3 if its edges counted.
    for extra in [
        vec![[0, 0, 1]],
        vec![[1, 2, 2]],
        vec![[3, 3, 3]],
        vec![[0, 3, 0]],
        vec![[0, 0, 1], [1, 0, 1], [2, 1, 2], [0, 3, 0]],
    ] {
        let mut tri = t.clone();
        tri.extend(extra.iter().copied());
        let info = Mesh::new(p.clone(), tri).unwrap().topology.info;
        assert_eq!(info.n_edges, clean.n_edges, "{extra:?}: edges");
        assert_eq!(
            info.n_boundary_edges, clean.n_boundary_edges,
            "{extra:?}: boundary edges"
        );
        assert_eq!(info.n_nonmanifold_edges, 0, "{extra:?}: non-manifold edges");
        assert_eq!(
            info.n_nonmanifold_vertices, 0,
            "{extra:?}: non-manifold vertices"
        );
        assert_eq!(
            info.n_degenerate_faces,
            extra.len(),
            "{extra:?}: degenerate"
        );
        assert_eq!(info.n_faces, 2 + extra.len());
    }
}

#[test]
fn a_third_proper_face_on_an_edge_still_makes_it_non_manifold() {
    let (mut p, mut t) = square();
    p.push(DVec3::new(0.5, 0.5, 1.0));
    t.push([1, 2, 4]);
    let info = Mesh::new(p, t).unwrap().topology.info;
    assert_eq!(info.n_nonmanifold_edges, 1);
    assert_eq!(info.n_edges, 7);
}
