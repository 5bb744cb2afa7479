//! Shared by the Rust tests and the benchmark: tiny readers for the OFF/OBJ/PLY files of
//! tests/data and ../shared/meshes, and generators of meshes with known answers.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

pub struct RawMesh {
    pub positions: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

impl RawMesh {
    pub fn to_mesh(&self) -> gcfseg::Mesh {
        gcfseg::Mesh::new(
            self.positions
                .iter()
                .map(|p| glam::DVec3::from_array(*p))
                .collect(),
            self.triangles.clone(),
        )
        .expect("valid mesh")
    }
    pub fn flat_positions(&self) -> Vec<f64> {
        self.positions.iter().flatten().copied().collect()
    }
    pub fn flat_triangles(&self) -> Vec<u32> {
        self.triangles.iter().flatten().copied().collect()
    }
}

pub fn project_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A mesh from tests/data (checked in) or, failing that, ../shared/meshes.
pub fn data_mesh(name: &str) -> RawMesh {
    let local = project_root().join("tests/data").join(name);
    let shared = project_root().join("../shared/meshes").join(name);
    let path = if local.exists() { local } else { shared };
    read_mesh(&path)
}

pub fn read_mesh(path: &Path) -> RawMesh {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    match path.extension().and_then(|e| e.to_str()) {
        Some("off") => read_off(std::str::from_utf8(&bytes).unwrap()),
        Some("obj") => read_obj(std::str::from_utf8(&bytes).unwrap()),
        Some("ply") => read_binary_ply(&bytes),
        other => panic!("unsupported test mesh format {other:?}"),
    }
}

/// Fan-triangulates a polygon.
fn push_polygon(tris: &mut Vec<[u32; 3]>, poly: &[u32]) {
    for i in 1..poly.len().saturating_sub(1) {
        tris.push([poly[0], poly[i], poly[i + 1]]);
    }
}

pub fn read_off(text: &str) -> RawMesh {
    let mut tokens = text
        .lines()
        .map(|l| l.split('#').next().unwrap())
        .flat_map(|l| l.split_whitespace())
        .filter(|t| !t.is_empty());
    assert_eq!(tokens.next(), Some("OFF"));
    let nv: usize = tokens.next().unwrap().parse().unwrap();
    let nf: usize = tokens.next().unwrap().parse().unwrap();
    let _ne = tokens.next();
    let mut positions = Vec::with_capacity(nv);
    for _ in 0..nv {
        let mut p = [0.0; 3];
        for c in &mut p {
            *c = tokens.next().unwrap().parse().unwrap();
        }
        positions.push(p);
    }
    let mut triangles = Vec::with_capacity(nf);
    for _ in 0..nf {
        let k: usize = tokens.next().unwrap().parse().unwrap();
        let poly: Vec<u32> = (0..k)
            .map(|_| tokens.next().unwrap().parse().unwrap())
            .collect();
        push_polygon(&mut triangles, &poly);
    }
    RawMesh {
        positions,
        triangles,
    }
}

pub fn read_obj(text: &str) -> RawMesh {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let p: Vec<f64> = it.take(3).map(|t| t.parse().unwrap()).collect();
                positions.push([p[0], p[1], p[2]]);
            }
            Some("f") => {
                let poly: Vec<u32> = it
                    .map(|t| {
                        let i: i64 = t.split('/').next().unwrap().parse().unwrap();
                        if i < 0 {
                            (positions.len() as i64 + i) as u32
                        } else {
                            (i - 1) as u32
                        }
                    })
                    .collect();
                push_polygon(&mut triangles, &poly);
            }
            _ => {}
        }
    }
    RawMesh {
        positions,
        triangles,
    }
}

/// Binary little-endian PLY with float vertex properties (x, y, z first) and a
/// `list uchar int` face property, as VCG writes it.
pub fn read_binary_ply(bytes: &[u8]) -> RawMesh {
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .expect("PLY header")
        + 11;
    let header = std::str::from_utf8(&bytes[..end]).unwrap();
    assert!(
        header.contains("binary_little_endian"),
        "only binary little-endian PLY"
    );
    let (mut nv, mut nf, mut vprops) = (0usize, 0usize, 0usize);
    let mut in_vertex = false;
    for line in header.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.as_slice() {
            ["element", "vertex", n] => {
                nv = n.parse().unwrap();
                in_vertex = true;
            }
            ["element", "face", n] => {
                nf = n.parse().unwrap();
                in_vertex = false;
            }
            ["property", "float", _] if in_vertex => vprops += 1,
            ["property", t, _] if in_vertex => panic!("unsupported vertex property type {t}"),
            _ => {}
        }
    }
    let f32_at = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let mut o = end;
    let mut positions = Vec::with_capacity(nv);
    for _ in 0..nv {
        positions.push([f32_at(o) as f64, f32_at(o + 4) as f64, f32_at(o + 8) as f64]);
        o += 4 * vprops;
    }
    let mut triangles = Vec::with_capacity(nf);
    for _ in 0..nf {
        let k = bytes[o] as usize;
        o += 1;
        let poly: Vec<u32> = (0..k)
            .map(|i| i32::from_le_bytes(bytes[o + 4 * i..o + 4 * i + 4].try_into().unwrap()) as u32)
            .collect();
        o += 4 * k;
        push_polygon(&mut triangles, &poly);
    }
    RawMesh {
        positions,
        triangles,
    }
}

/// A regular nx × ny grid on [0, 1]², each square split along the same diagonal.
pub fn grid(nx: usize, ny: usize) -> RawMesh {
    let mut positions = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            positions.push([i as f64 / nx as f64, j as f64 / ny as f64, 0.0]);
        }
    }
    let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut triangles = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    RawMesh {
        positions,
        triangles,
    }
}

/// A closed surface of revolution around z through rings (z, r), with a pole vertex at each
/// end; `segments` vertices per ring.
pub fn revolution(rings: &[(f64, f64)], z_bottom: f64, z_top: f64, segments: usize) -> RawMesh {
    let mut positions = vec![[0.0, 0.0, z_bottom]];
    for &(z, r) in rings {
        for s in 0..segments {
            let a = 2.0 * std::f64::consts::PI * s as f64 / segments as f64;
            positions.push([r * a.cos(), r * a.sin(), z]);
        }
    }
    positions.push([0.0, 0.0, z_top]);
    let top = (positions.len() - 1) as u32;
    let ring = |k: usize, s: usize| (1 + k * segments + s % segments) as u32;
    let mut triangles = Vec::new();
    for s in 0..segments {
        triangles.push([0, ring(0, s + 1), ring(0, s)]);
        triangles.push([top, ring(rings.len() - 1, s), ring(rings.len() - 1, s + 1)]);
    }
    for k in 0..rings.len() - 1 {
        for s in 0..segments {
            triangles.push([ring(k, s), ring(k, s + 1), ring(k + 1, s + 1)]);
            triangles.push([ring(k, s), ring(k + 1, s + 1), ring(k + 1, s)]);
        }
    }
    RawMesh {
        positions,
        triangles,
    }
}

/// `eval::surfaces_of_revolution::revolution_homogeneous` as a `RawMesh`.
pub fn revolution_homogeneous(
    rings: &[(f64, f64)],
    z_bottom: f64,
    z_top: f64,
    step: f64,
) -> RawMesh {
    let (positions, triangles) =
        gcfseg::eval::surfaces_of_revolution::revolution_homogeneous(rings, z_bottom, z_top, step);
    RawMesh {
        positions,
        triangles,
    }
}

/// Two unit spheres centred at z = ±2 joined by a tube of radius `neck` along z; a
/// homogeneous mesh with edges about `step` long (`segments` is ignored, kept for callers).
pub fn dumbbell(neck: f64, step: f64, segments: usize) -> RawMesh {
    let phi_max = std::f64::consts::PI - neck.asin();
    let n_sphere = (phi_max / step).ceil() as usize;
    let mut rings = Vec::new();
    // Lower sphere, from its pole upwards, then the tube, then the upper sphere downwards.
    for i in 1..=n_sphere {
        let phi = phi_max * i as f64 / n_sphere as f64;
        rings.push((-2.0 - phi.cos(), phi.sin()));
    }
    let z0 = rings.last().unwrap().0;
    let n_tube = ((-2.0 * z0) / step).ceil() as usize;
    for i in 1..n_tube {
        rings.push((z0 + (-2.0 * z0) * i as f64 / n_tube as f64, neck));
    }
    for i in (1..=n_sphere).rev() {
        let phi = phi_max * i as f64 / n_sphere as f64;
        rings.push((2.0 + phi.cos(), phi.sin()));
    }
    let _ = segments;
    revolution_homogeneous(&rings, -3.0, 3.0, step)
}

/// Closed cylinder-like capsule: radius 1, rings along z in [-h, h].
pub fn uv_sphere(rings: usize, segments: usize) -> RawMesh {
    let r: Vec<(f64, f64)> = (1..rings)
        .map(|i| {
            let phi = std::f64::consts::PI * i as f64 / rings as f64;
            (-phi.cos(), phi.sin())
        })
        .collect();
    revolution(&r, -1.0, 1.0, segments)
}

/// One step of midpoint subdivision: every triangle into four, new vertices at edge midpoints
/// (same shape, 4× the faces, homogeneous if the input was).
pub fn subdivide(m: &RawMesh) -> RawMesh {
    let mut positions = m.positions.clone();
    let mut midpoint = std::collections::HashMap::new();
    let mut mid = |a: u32, b: u32, positions: &mut Vec<[f64; 3]>| -> u32 {
        let key = (a.min(b), a.max(b));
        *midpoint.entry(key).or_insert_with(|| {
            let (p, q) = (positions[a as usize], positions[b as usize]);
            positions.push([
                (p[0] + q[0]) / 2.0,
                (p[1] + q[1]) / 2.0,
                (p[2] + q[2]) / 2.0,
            ]);
            (positions.len() - 1) as u32
        })
    };
    let mut triangles = Vec::with_capacity(m.triangles.len() * 4);
    for &[a, b, c] in &m.triangles {
        let (ab, bc, ca) = (
            mid(a, b, &mut positions),
            mid(b, c, &mut positions),
            mid(c, a, &mut positions),
        );
        triangles.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
    }
    RawMesh {
        positions,
        triangles,
    }
}

/// Spheres of the given radii in a row along z, `gap` apart, joined by tubes of radius `neck`
/// (`eval::surfaces_of_revolution::beads`; `segments` is ignored, kept for callers).
pub fn beads(radii: &[f64], gap: f64, neck: f64, step: f64, segments: usize) -> RawMesh {
    let _ = segments;
    let (positions, triangles) =
        gcfseg::eval::surfaces_of_revolution::beads(radii, gap, neck, step);
    RawMesh {
        positions,
        triangles,
    }
}

/// Ground truth of `beads(radii, gap, ..)`: per face, the bead its centroid belongs to, the
/// parts meeting in the middle of each neck (z of the centroid against the gaps' midpoints).
pub fn beads_ground_truth(raw: &RawMesh, radii: &[f64], gap: f64) -> Vec<u32> {
    let mut cuts = Vec::new();
    let mut top = radii[0];
    for r in &radii[1..] {
        cuts.push(top + 0.5 * gap);
        top += gap + 2.0 * r;
    }
    raw.triangles
        .iter()
        .map(|t| {
            let z = t.iter().map(|&v| raw.positions[v as usize][2]).sum::<f64>() / 3.0;
            cuts.iter().filter(|&&c| z > c).count() as u32
        })
        .collect()
}
