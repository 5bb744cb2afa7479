//! Mesh formats: round trips for every format and encoding (write, read back, same arrays),
//! polygon triangulation, STL corner merging, and the real files of the edge-case collection.

use gcfseg_cli::io::{self, Format, LoadedMesh, read_mesh, read_mesh_bytes};
use std::path::PathBuf;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn core_data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data")
        .join(name)
}

/// An octahedron with coordinates exact in f32 (so every format keeps them bit for bit),
/// vertices numbered in order of first use (so STL's merge gives them back in the same order).
fn octahedron() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let positions = vec![
        [0.0, 0.0, 1.5],
        [1.25, 0.0, 0.0],
        [0.0, 2.0, 0.0],
        [-1.0, 0.0, -0.0],
        [0.0, -0.75, 0.0],
        [0.0, 0.0, -3.0625],
    ];
    let triangles = vec![
        [0, 1, 2],
        [0, 2, 3],
        [0, 3, 4],
        [0, 4, 1],
        [5, 2, 1],
        [5, 3, 2],
        [5, 4, 3],
        [5, 1, 4],
    ];
    (positions, triangles)
}

fn assert_same(m: &LoadedMesh, positions: &[[f64; 3]], triangles: &[[u32; 3]]) {
    assert_eq!(m.triangles, triangles, "{:?}", m.format);
    assert_eq!(m.positions.len(), positions.len(), "{:?}", m.format);
    for (a, b) in m.positions.iter().zip(positions) {
        // -0.0 == 0.0: STL merging turns −0 into +0 by design.
        assert_eq!(a, b, "{:?}", m.format);
    }
}

fn write(format: Format, binary: bool, p: &[[f64; 3]], t: &[[u32; 3]]) -> Vec<u8> {
    let mut out = Vec::new();
    match format {
        Format::Off => io::write_off(&mut out, p, t).unwrap(),
        Format::Obj => io::write_obj(&mut out, p, t).unwrap(),
        Format::Ply => io::write_ply(&mut out, p, t, binary, None, "test").unwrap(),
        Format::Stl => io::write_stl(&mut out, p, t, binary).unwrap(),
    }
    out
}

#[test]
fn round_trip_every_format_and_encoding() {
    let (p, t) = octahedron();
    for (format, binary) in [
        (Format::Off, false),
        (Format::Obj, false),
        (Format::Ply, false),
        (Format::Ply, true),
        (Format::Stl, false),
        (Format::Stl, true),
    ] {
        let bytes = write(format, binary, &p, &t);
        let m = read_mesh_bytes(&bytes, format).unwrap();
        assert_eq!((m.format, m.binary), (format, binary));
        assert_same(&m, &p, &t);
        assert_eq!(m.file_faces, t.len());
        assert_eq!(m.polygons_triangulated, 0);
    }
}

#[test]
fn round_trip_keeps_unreferenced_vertices_and_order() {
    // Vertex 2 is referenced by no face; faces use vertices out of order.
    let p = vec![
        [0.5, 0.0, 0.0],
        [0.0, 0.25, 0.0],
        [9.0, 9.0, 9.0],
        [0.0, 0.0, 0.125],
        [1.0, 1.0, 1.0],
    ];
    let t = vec![[4, 3, 1], [0, 1, 3]];
    for (format, binary) in [
        (Format::Off, false),
        (Format::Obj, false),
        (Format::Ply, false),
        (Format::Ply, true),
    ] {
        let m = read_mesh_bytes(&write(format, binary, &p, &t), format).unwrap();
        assert_same(&m, &p, &t);
    }
}

#[test]
fn off_keeps_double_precision() {
    let p = vec![[0.1, 1.0 / 3.0, -2e-300], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let t = vec![[0, 1, 2]];
    let m = read_mesh_bytes(&write(Format::Off, false, &p, &t), Format::Off).unwrap();
    assert_same(&m, &p, &t);
}

#[test]
fn polygons_are_fan_triangulated_in_place() {
    let off = "COFF\n# a quad, a triangle, a pentagon and an edge\n6 4 0\n0 0 0 255 0 0 255\n1 0 0 0 0 0 0\n1 1 0 0 0 0 0\n0 1 0 0 0 0 0\n2 0 0 0 0 0 0\n2 1 0 0 0 0 0\n4 0 1 2 3 255 0 0\n3 1 4 2\n5 0 1 4 5 3\n2 0 1\n";
    let m = read_mesh_bytes(off.as_bytes(), Format::Off).unwrap();
    let fan = vec![
        [0, 1, 2],
        [0, 2, 3],
        [1, 4, 2],
        [0, 1, 4],
        [0, 4, 5],
        [0, 5, 3],
    ];
    assert_eq!(m.triangles, fan);
    assert_eq!(
        (m.file_faces, m.polygons_triangulated, m.faces_skipped),
        (4, 2, 1)
    );
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nvt 0 0\nf 1/1 2/1 3/1 4/1\nf 2 5 3\nf -6 -5 -2 -1 -3\n";
    let m = read_mesh_bytes(obj.as_bytes(), Format::Obj).unwrap();
    assert_eq!(m.triangles, fan);
    let ply = "ply\nformat ascii 1.0\nelement vertex 6\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\nelement face 3\nproperty list uchar uint vertex_index\nend_header\n0 0 0 1\n1 0 0 1\n1 1 0 1\n0 1 0 1\n2 0 0 1\n2 1 0 1\n4 0 1 2 3\n3 1 4 2\n5 0 1 4 5 3\n";
    let m = read_mesh_bytes(ply.as_bytes(), Format::Ply).unwrap();
    assert_eq!(m.triangles, fan);
    assert_eq!(m.positions[5], [2.0, 1.0, 0.0]);
}

#[test]
fn off_header_variants() {
    let a = read_mesh_bytes(b"OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", Format::Off).unwrap();
    let b = read_mesh_bytes(
        b"# comment first\nNOFF\n\n3 1\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2 # end\n",
        Format::Off,
    )
    .unwrap();
    assert_eq!(a.triangles, b.triangles);
    assert_eq!(a.positions, b.positions);
    for bad in [
        &b"4OFF\n1 1 0\n0 0 0 0\n"[..],
        b"OFF BINARY\n",
        b"PLY\n",
        b"OFF\n3 1 0\n0 0\n",
        b"OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    ] {
        assert!(read_mesh_bytes(bad, Format::Off).is_err());
    }
}

#[test]
fn stl_corners_merge_by_value() {
    // Two triangles sharing an edge, one corner written as −0 in one facet and +0 in the other.
    let stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex -0 1 -0\nendloop\nendfacet\nendsolid t\n";
    let m = read_mesh_bytes(stl.as_bytes(), Format::Stl).unwrap();
    assert_eq!(m.positions.len(), 4);
    assert_eq!(m.triangles, vec![[0, 1, 2], [1, 3, 2]]);
    assert_eq!(m.file_vertices, 6);
    assert!(!m.binary);
}

#[test]
fn edge_case_files() {
    for name in ["stl_box_ascii.stl", "stl_box_binary.stl"] {
        let m = read_mesh(&data(name)).unwrap();
        assert_eq!((m.positions.len(), m.triangles.len()), (8, 12), "{name}");
        assert_eq!(m.file_vertices, 36);
        assert_eq!(m.binary, name.contains("binary"));
    }
    let box_a = read_mesh(&data("stl_box_ascii.stl")).unwrap();
    let box_b = read_mesh(&data("stl_box_binary.stl")).unwrap();
    assert_eq!(box_a.positions, box_b.positions);
    assert_eq!(box_a.triangles, box_b.triangles);

    let m = read_mesh(&data("moebius.obj")).unwrap();
    assert_eq!((m.positions.len(), m.triangles.len()), (280, 448));
    assert_eq!((m.file_faces, m.polygons_triangulated), (224, 224));

    let m = read_mesh(&data("mesh-indices.ply")).unwrap();
    assert_eq!((m.positions.len(), m.triangles.len()), (2802, 934));
    assert!(m.binary);

    let m = read_mesh(&data("fan3.obj")).unwrap();
    assert_eq!((m.positions.len(), m.triangles.len()), (5, 3));
    assert_eq!(m.positions[0], [0.0, 0.0, -3.6511f32 as f64]); // OBJ is read as f32

    let m = read_mesh(&data("hourglass_ico.obj")).unwrap();
    assert_eq!((m.positions.len(), m.triangles.len()), (23, 40));

    let m = read_mesh(&core_data("bunny.off")).unwrap();
    assert_eq!((m.positions.len(), m.triangles.len()), (3485, 6966));
}

#[test]
fn real_files_survive_a_round_trip_through_every_format() {
    // bunny (OFF, double precision in the file) and the moebius strip (OBJ, polygons):
    // written in each format and read back, the same triangles and the same positions (to
    // single precision, which PLY, OBJ and STL store).
    for path in [core_data("bunny.off"), data("moebius.obj")] {
        let m = read_mesh(&path).unwrap();
        let p32: Vec<[f64; 3]> = m
            .positions
            .iter()
            .map(|p| p.map(|c| c as f32 as f64))
            .collect();
        for (format, binary) in [
            (Format::Off, false),
            (Format::Obj, false),
            (Format::Ply, false),
            (Format::Ply, true),
        ] {
            let back = read_mesh_bytes(&write(format, binary, &p32, &m.triangles), format).unwrap();
            assert_same(&back, &p32, &m.triangles);
        }
        // STL numbers vertices by first use; compare corner by corner.
        for binary in [false, true] {
            let back =
                read_mesh_bytes(&write(Format::Stl, binary, &p32, &m.triangles), Format::Stl)
                    .unwrap();
            assert_eq!(back.triangles.len(), m.triangles.len());
            assert_eq!(
                back.positions.len(),
                m.positions.len(),
                "{}",
                path.display()
            );
            for (a, b) in back.triangles.iter().zip(&m.triangles) {
                for k in 0..3 {
                    assert_eq!(back.positions[a[k] as usize], p32[b[k] as usize]);
                }
            }
        }
    }
}

#[test]
fn horse_from_the_shared_collection() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/meshes/horse.ply");
    if !path.exists() {
        eprintln!("skipped: {} is not there", path.display());
        return;
    }
    let m = read_mesh(&path).unwrap();
    assert_eq!((m.positions.len(), m.triangles.len()), (48485, 96966));
}

#[test]
fn unreadable_and_unsupported_files_name_the_problem() {
    let e = read_mesh(&data("no-such-file.off")).unwrap_err();
    assert!(
        e.0.contains("no-such-file.off") && e.0.contains("no such file"),
        "{e}"
    );
    let e = read_mesh(&data("CREDITS.md")).unwrap_err();
    assert!(e.0.contains("unsupported format '.md'"), "{e}");
    let e = read_mesh_bytes(
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n",
        Format::Ply,
    )
    .unwrap_err();
    assert!(e.0.contains("'y'"), "{e}");
    let e = read_mesh_bytes(b"v 0 0 0\nf 1 2 3\n", Format::Obj).unwrap_err();
    assert!(e.0.contains("OBJ"), "{e}");
    let e = read_mesh_bytes(b"", Format::Stl).unwrap_err();
    assert!(e.0.contains("empty"), "{e}");
    let e =
        read_mesh_bytes(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", Format::Off).unwrap_err();
    assert!(e.0.contains("line 6") && e.0.contains("vertex 3"), "{e}");
}
