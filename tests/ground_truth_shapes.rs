//! The generated ground-truth shapes (`gcfseg::eval::ground_truth_shapes`): one closed, manifold,
//! connected, outward-facing surface each, of the genus the shape has, with every part present
//! and labelled where it must be, in the triangle sizes each sampling promises.

use gcfseg::Mesh;
use gcfseg::eval::ground_truth_shapes::{
    LabelledShape, Sampling, bracket_l, bracket_u, ground_truth_set, mug, table, torso,
};
use glam::DVec3;

fn centroid(m: &Mesh, f: usize) -> DVec3 {
    m.corners(f).iter().sum::<DVec3>() / 3.0
}

fn face_area(m: &Mesh, f: usize) -> f64 {
    let [a, b, c] = m.corners(f);
    0.5 * (b - a).cross(c - a).length()
}

/// Enclosed volume by the divergence theorem: positive when the faces point outwards.
fn signed_volume(m: &Mesh) -> f64 {
    (0..m.triangles.len())
        .map(|f| {
            let [a, b, c] = m.corners(f);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

/// Closed (no border edge), manifold (no edge with 3+ faces, no pinched vertex), one
/// component, no degenerate face, every vertex used, consistently oriented outwards, with
/// Euler characteristic 2 − 2 genus; every part holds at least `min_faces` faces.
fn assert_clean_surface(s: &LabelledShape, genus: i64, min_faces: usize) {
    let i = s.mesh.topology.info;
    let name = &s.name;
    assert_eq!(i.n_boundary_edges, 0, "{name}: border edges");
    assert_eq!(i.n_nonmanifold_edges, 0, "{name}: non-manifold edges");
    assert_eq!(i.n_nonmanifold_vertices, 0, "{name}: non-manifold vertices");
    assert_eq!(i.n_components, 1, "{name}: components");
    assert_eq!(i.n_degenerate_faces, 0, "{name}: degenerate faces");
    assert_eq!(i.n_duplicate_faces, 0, "{name}: duplicate faces");
    assert_eq!(
        i.n_unreferenced_vertices, 0,
        "{name}: unreferenced vertices"
    );
    let chi = i.n_vertices as i64 - i.n_edges as i64 + i.n_faces as i64;
    assert_eq!(chi, 2 - 2 * genus, "{name}: Euler characteristic");
    // Consistent orientation: every edge is used once in each direction.
    let mut directed = std::collections::HashSet::new();
    for t in &s.mesh.triangles {
        for k in 0..3 {
            assert!(
                directed.insert((t[k], t[(k + 1) % 3])),
                "{name}: edge {}-{} used twice in one direction",
                t[k],
                t[(k + 1) % 3]
            );
        }
    }
    assert!(signed_volume(&s.mesh) > 0.0, "{name}: faces point inwards");
    assert_eq!(s.face_parts.len(), s.mesh.triangles.len());
    let mut count = vec![0usize; s.n_parts()];
    for &p in &s.face_parts {
        count[p as usize] += 1;
    }
    for (part, &c) in s.part_names.iter().zip(&count) {
        assert!(c >= min_faces, "{name}: part {part} has {c} faces");
    }
}

/// The part of the face whose centroid satisfies `region`, which must be the same for all
/// such faces (and there must be some).
fn part_in(s: &LabelledShape, region: impl Fn(DVec3) -> bool) -> &'static str {
    let parts: std::collections::BTreeSet<u32> = (0..s.mesh.triangles.len())
        .filter(|&f| region(centroid(&s.mesh, f)))
        .map(|f| s.face_parts[f])
        .collect();
    assert_eq!(
        parts.len(),
        1,
        "{}: the region holds parts {parts:?}",
        s.name
    );
    s.part_names[*parts.first().unwrap() as usize]
}

fn area_and_volume(s: &LabelledShape) -> (f64, f64) {
    (s.mesh.topology.info.surface_area, signed_volume(&s.mesh))
}

fn mean_edge_length(m: &Mesh, keep: impl Fn(DVec3) -> bool) -> f64 {
    let lengths: Vec<f64> = m
        .topology
        .edges
        .iter()
        .map(|e| (m.positions[e[0] as usize], m.positions[e[1] as usize]))
        .filter(|(a, b)| keep(0.5 * (*a + *b)))
        .map(|(a, b)| a.distance(b))
        .collect();
    lengths.iter().sum::<f64>() / lengths.len() as f64
}

/// Mean length of the edges parallel to `axis`.
fn mean_axis_edge(m: &Mesh, axis: usize) -> f64 {
    let lengths: Vec<f64> = m
        .topology
        .edges
        .iter()
        .map(|e| m.positions[e[1] as usize] - m.positions[e[0] as usize])
        .filter(|d| (0..3).all(|a| a == axis || d[a].abs() < 1e-12))
        .map(|d| d.length())
        .collect();
    lengths.iter().sum::<f64>() / lengths.len() as f64
}

/// Area of the faces labelled `part`.
fn part_area(s: &LabelledShape, part: u32) -> f64 {
    (0..s.mesh.triangles.len())
        .filter(|&f| s.face_parts[f] == part)
        .map(|f| face_area(&s.mesh, f))
        .sum()
}

/// The area of a bracket's wall part: outer face 0.9 × 0.7, inner face 0.78 × 0.7, top
/// 0.12 × 0.7, two end faces of 0.12 × 0.78 plus half the corner square.
const WALL_AREA: f64 =
    0.9 * 0.7 + 0.78 * 0.7 + 0.12 * 0.7 + 2.0 * (0.12 * 0.78 + 0.12 * 0.12 / 2.0);

/// Mean |Δ| of the edges along `axis` over their mean length across it.
fn anisotropy(m: &Mesh, axis: usize) -> f64 {
    let (mut along, mut across) = (0.0, 0.0);
    for e in &m.topology.edges {
        let d = m.positions[e[1] as usize] - m.positions[e[0] as usize];
        let a = d[axis].abs();
        along += a;
        across += (d.length_squared() - a * a).sqrt();
    }
    along / across
}

#[test]
fn torso_is_one_genus_0_surface_with_its_six_parts_where_they_belong() {
    let shapes = [
        torso(0.08, Sampling::Uniform).unwrap(),
        torso(0.06, Sampling::Anisotropic).unwrap(),
        torso(0.07, Sampling::Adaptive).unwrap(),
    ];
    for s in &shapes {
        assert_clean_surface(s, 0, 50);
        // Near the body's axis, between shoulders and hips: the torso.
        assert_eq!(part_in(s, |p| p.x.abs() < 0.15 && p.z.abs() < 0.3), "torso");
        assert_eq!(part_in(s, |p| p.z > 1.1), "head");
        assert_eq!(part_in(s, |p| p.x < -0.6 && p.z > -0.4), "left arm");
        assert_eq!(part_in(s, |p| p.x > 0.6 && p.z > -0.4), "right arm");
        assert_eq!(part_in(s, |p| p.z < -0.9 && p.x < 0.0), "left leg");
        assert_eq!(part_in(s, |p| p.z < -0.9 && p.x > 0.0), "right leg");
    }
    // The same solid whatever the triangulation: area and volume within 3 %.
    let (a0, v0) = area_and_volume(&shapes[0]);
    for s in &shapes[1..] {
        let (a, v) = area_and_volume(s);
        assert!((a / a0 - 1.0).abs() < 0.03, "{}: area {a} vs {a0}", s.name);
        assert!(
            (v / v0 - 1.0).abs() < 0.03,
            "{}: volume {v} vs {v0}",
            s.name
        );
    }
    // The torso ellipsoid alone has volume 4/3 π abc = 0.172; with the limbs and head more,
    // but less than the bounding boxes of the primitives.
    assert!(v0 > 0.25 && v0 < 0.5, "volume {v0}");
    // Samplings: anisotropic edges 3× shorter along z (the stretch axis) than an isotropic
    // mesh's; adaptive edges 2× shorter where x > 0 than where x < 0.
    let iso = anisotropy(&shapes[0].mesh, 2);
    let aniso = anisotropy(&shapes[1].mesh, 2);
    assert!(
        (aniso / iso - 1.0 / 3.0).abs() < 0.1,
        "anisotropy {aniso} vs isotropic {iso}"
    );
    let fine = mean_edge_length(&shapes[2].mesh, |p| p.x > 0.1);
    let coarse = mean_edge_length(&shapes[2].mesh, |p| p.x < -0.1);
    assert!(
        (fine / coarse - 0.5).abs() < 0.1,
        "adaptive: {fine} vs {coarse}"
    );
}

#[test]
fn table_top_and_legs() {
    for s in [
        table(0.07, Sampling::Uniform).unwrap(),
        table(0.06, Sampling::Anisotropic).unwrap(),
        table(0.05, Sampling::Adaptive).unwrap(),
    ] {
        assert_clean_surface(&s, 0, 40);
        assert_eq!(part_in(&s, |p| p.z > 0.78), "top");
        assert_eq!(part_in(&s, |p| p.x.abs() < 0.5 && p.y.abs() < 0.3), "top");
        for (sx, sy, leg) in [
            (-1.0, -1.0, "leg 1"),
            (1.0, -1.0, "leg 2"),
            (-1.0, 1.0, "leg 3"),
            (1.0, 1.0, "leg 4"),
        ] {
            assert_eq!(
                part_in(&s, |p| p.z < 0.5 && p.x * sx > 0.0 && p.y * sy > 0.0),
                leg
            );
        }
        // The top's area is at least its two faces, 2 × 1.6 × 1.0.
        let top: f64 = (0..s.mesh.triangles.len())
            .filter(|&f| s.face_parts[f] == 0)
            .map(|f| face_area(&s.mesh, f))
            .sum();
        assert!(top > 3.1 && top < 3.6, "{}: top area {top}", s.name);
    }
}

#[test]
fn mug_has_genus_1_and_its_handle_apart_from_the_body() {
    for s in [
        mug(0.07, Sampling::Uniform).unwrap(),
        mug(0.06, Sampling::Adaptive).unwrap(),
    ] {
        assert_clean_surface(&s, 1, 100);
        // The handle reaches out to x = 0.56 + 0.3 + 0.065; the body's radius is 0.5.
        assert_eq!(part_in(&s, |p| p.x > 0.6), "handle");
        assert_eq!(part_in(&s, |p| p.x < 0.3), "body");
        // Inside the cup (radius < 0.42, above the bottom): the body, and no handle there.
        assert_eq!(
            part_in(&s, |p| (p.x * p.x + p.y * p.y).sqrt() < 0.4 && p.z > 0.1),
            "body"
        );
    }
}

#[test]
fn brackets_are_exact_polyhedra_split_at_the_mitre() {
    // The L's cross-section: 1.2 × 0.12 plus 0.12 × 0.78, perimeter 2 × (1.2 + 0.9), depth 0.7.
    let (section, perimeter, depth) = (1.2 * 0.12 + 0.12 * 0.78, 2.0 * (1.2 + 0.9), 0.7);
    for s in [
        bracket_l(0.06, Sampling::Uniform).unwrap(),
        bracket_l(0.05, Sampling::Anisotropic).unwrap(),
        bracket_l(0.08, Sampling::Adaptive).unwrap(),
    ] {
        assert_clean_surface(&s, 0, 100);
        let (area, volume) = area_and_volume(&s);
        assert!(
            (area - (2.0 * section + perimeter * depth)).abs() < 1e-9,
            "{area}"
        );
        assert!((volume - section * depth).abs() < 1e-9, "{volume}");
        // Sharp creases survive: every vertex lies on one of the bracket's planes (x, z in
        // {0, 0.12, 1.2 or 0.9}, y in {0, 0.7}) — the faces are flat, not rounded.
        for p in &s.mesh.positions {
            let on = |v: f64, planes: &[f64]| planes.iter().any(|q| (v - q).abs() < 1e-9);
            assert!(
                on(p.x, &[0.0, 0.12, 1.2]) || on(p.y, &[0.0, 0.7]) || on(p.z, &[0.0, 0.12, 0.9]),
                "{}: vertex {p:?} off the faces",
                s.name
            );
        }
        assert_eq!(part_in(&s, |p| p.x > 0.3), "base");
        assert_eq!(part_in(&s, |p| p.z > 0.3), "wall");
        // The mitre plane runs from the outer corner edge to the inner one: the outer faces
        // are the wall's (x = 0) and the base's (z = 0) right up to the corner, the end faces
        // (y = 0, 0.7) are split along their diagonal z = x in the corner square.
        assert_eq!(part_in(&s, |p| p.x < 1e-9 && p.z < 0.12), "wall");
        assert_eq!(part_in(&s, |p| p.z < 1e-9 && p.x < 0.12), "base");
        let corner_end = |p: DVec3| p.y < 1e-9 && p.x < 0.12 && p.z < 0.12;
        assert_eq!(part_in(&s, |p| corner_end(p) && p.z > p.x), "wall");
        assert_eq!(part_in(&s, |p| corner_end(p) && p.z < p.x), "base");
        // Part areas: exact but for the faces the mitre diagonal crosses on the two end
        // faces (at most 2 × 0.12 × the largest triangle size there).
        let wall = part_area(&s, 1);
        assert!(
            (wall - WALL_AREA).abs() < 2.0 * 0.12 * 0.06,
            "{}: wall {wall}",
            s.name
        );
    }
    // The raw grids are CAD-like: long thin triangles along y (anisotropic), and sizes graded
    // away from the corner (adaptive).
    let cad = bracket_l(0.05, Sampling::Anisotropic).unwrap();
    assert!(mean_axis_edge(&cad.mesh, 1) > 4.0 * mean_axis_edge(&cad.mesh, 0));
    let graded = bracket_l(0.08, Sampling::Adaptive).unwrap();
    // The grid lines along the base's bottom edge: 0.02 apart at the corner, growing by 1.3
    // (rescaled to fit) towards the far end.
    let mut xs: Vec<f64> = graded
        .mesh
        .positions
        .iter()
        .filter(|p| p.y == 0.0 && p.z == 0.0)
        .map(|p| p.x)
        .collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let gaps: Vec<f64> = xs.windows(2).map(|w| w[1] - w[0]).collect();
    assert!(gaps[0] <= 0.02 + 1e-12, "{gaps:?}");
    assert!(*gaps.last().unwrap() > 5.0 * gaps[0], "{gaps:?}");
    let from_plate = xs.iter().position(|&x| (x - 0.12).abs() < 1e-12).unwrap();
    for w in gaps[from_plate..].windows(2) {
        assert!((w[1] / w[0] - 1.3).abs() < 1e-9, "{gaps:?}");
    }
}

#[test]
fn u_bracket_walls_have_the_l_brackets_wall_area() {
    for s in [
        bracket_u(0.06, Sampling::Uniform).unwrap(),
        bracket_u(0.05, Sampling::Anisotropic).unwrap(),
    ] {
        assert_clean_surface(&s, 0, 100);
        assert_eq!(part_in(&s, |p| p.z > 0.3 && p.x < 0.6), "left wall");
        assert_eq!(part_in(&s, |p| p.z > 0.3 && p.x > 0.6), "right wall");
        assert_eq!(
            part_in(&s, |p| p.z < 0.12 && (p.x - 0.6).abs() < 0.4),
            "base"
        );
        // Each wall is the L bracket's wall (up to the faces the mitre diagonal crosses).
        for wall in [0, 2] {
            let a = part_area(&s, wall);
            assert!(
                (a - WALL_AREA).abs() < 2.0 * 0.12 * 0.06,
                "{}: wall {a}",
                s.name
            );
        }
    }
}

#[test]
fn generation_is_deterministic_and_rejects_bad_edges() {
    let a = mug(0.08, Sampling::Uniform).unwrap();
    let b = mug(0.08, Sampling::Uniform).unwrap();
    assert_eq!(a.mesh.positions, b.mesh.positions);
    assert_eq!(a.mesh.triangles, b.mesh.triangles);
    assert_eq!(a.face_parts, b.face_parts);
    for edge in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(torso(edge, Sampling::Uniform).is_err());
        assert!(bracket_l(edge, Sampling::Uniform).is_err());
    }
}

#[test]
fn the_report_set_holds_every_shape_and_sampling() {
    let set = ground_truth_set().unwrap();
    for name in ["torso", "table", "mug", "bracket-L", "bracket-U"] {
        assert!(set.iter().any(|s| s.name.starts_with(name)), "{name}");
    }
    for sampling in ["uniform", "anisotropic", "adaptive"] {
        assert!(set.iter().filter(|s| s.name.contains(sampling)).count() >= 4);
    }
    for s in &set {
        let genus = if s.name.starts_with("mug") { 1 } else { 0 };
        assert_clean_surface(s, genus, 40);
        // Sizes the GCF method segments in seconds.
        assert!(
            s.mesh.n_vertices() < 3000,
            "{}: {}",
            s.name,
            s.mesh.n_vertices()
        );
    }
}
