//! Closed surfaces of revolution about the z axis, sampled homogeneously (triangles about one
//! step wide): beads joined by necks, whose parts are known. The CLI's built-in default mesh
//! and the tests' generated shapes both come from here.

/// Spheres of the given radii in a row along z, `gap` apart, joined by tubes of radius `neck`:
/// a closed surface of revolution sampled about `step` apart along its profile.
pub fn beads(radii: &[f64], gap: f64, neck: f64, step: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut centres = Vec::new();
    let mut z = 0.0;
    for (i, r) in radii.iter().enumerate() {
        if i > 0 {
            z += radii[i - 1] + gap + r;
        }
        centres.push(z);
    }
    let (z0, z1) = (-radii[0], z + radii[radii.len() - 1]);
    let profile = |z: f64| -> f64 {
        let sphere = radii
            .iter()
            .zip(&centres)
            .map(|(r, c)| (r * r - (z - c) * (z - c)).max(0.0).sqrt())
            .fold(0.0, f64::max);
        if z > centres[0] && z < centres[centres.len() - 1] {
            sphere.max(neck)
        } else {
            sphere
        }
    };
    let samples = 40_000;
    let pts: Vec<(f64, f64)> = (0..=samples)
        .map(|i| {
            let z = z0 + (z1 - z0) * i as f64 / samples as f64;
            (z, profile(z))
        })
        .collect();
    let mut length = vec![0.0];
    for w in pts.windows(2) {
        let d = ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt();
        length.push(length.last().unwrap() + d);
    }
    let total = *length.last().unwrap();
    let n_rings = (total / step).round() as usize;
    let mut rings = Vec::new();
    let mut j = 0;
    for k in 1..n_rings {
        let s = total * k as f64 / n_rings as f64;
        while length[j + 1] < s {
            j += 1;
        }
        let t = (s - length[j]) / (length[j + 1] - length[j]);
        rings.push((
            pts[j].0 + t * (pts[j + 1].0 - pts[j].0),
            pts[j].1 + t * (pts[j + 1].1 - pts[j].1),
        ));
    }
    revolution_homogeneous(&rings, z0, z1, step)
}

/// A closed surface of revolution whose rings have about `2πr/step` vertices each, so that
/// edges are about `step` long everywhere (a homogeneous mesh, as the Fiedler paper needs for
/// unit weights); neighbouring rings of different sizes are zipped by angle.
pub fn revolution_homogeneous(
    rings: &[(f64, f64)],
    z_bottom: f64,
    z_top: f64,
    step: f64,
) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    use std::f64::consts::PI;
    let mut positions = vec![[0.0, 0.0, z_bottom]];
    let mut ring_start = Vec::new();
    let mut ring_len = Vec::new();
    for (k, &(z, r)) in rings.iter().enumerate() {
        let m = ((2.0 * PI * r / step).round() as usize).max(6);
        ring_start.push(positions.len() as u32);
        ring_len.push(m);
        // Alternate rings are rotated by half a segment, for better-shaped triangles.
        let offset = if k.is_multiple_of(2) { 0.0 } else { 0.5 };
        for s in 0..m {
            let a = 2.0 * PI * (s as f64 + offset) / m as f64;
            positions.push([r * a.cos(), r * a.sin(), z]);
        }
    }
    positions.push([0.0, 0.0, z_top]);
    let top = (positions.len() - 1) as u32;
    let angle = |k: usize, s: usize| -> f64 {
        let offset = if k.is_multiple_of(2) { 0.0 } else { 0.5 };
        (s as f64 + offset) / ring_len[k] as f64
    };
    let id = |k: usize, s: usize| ring_start[k] + (s % ring_len[k]) as u32;
    let mut triangles = Vec::new();
    let last = rings.len() - 1;
    for s in 0..ring_len[0] {
        triangles.push([0, id(0, s + 1), id(0, s)]);
    }
    for s in 0..ring_len[last] {
        triangles.push([top, id(last, s), id(last, s + 1)]);
    }
    for k in 0..last {
        // Walk both rings once around, always advancing the one whose next vertex comes first.
        let (na, nb) = (ring_len[k], ring_len[k + 1]);
        let (mut i, mut j) = (0usize, 0usize);
        // Start ring b at the vertex nearest in angle to ring a's first vertex.
        let b0 = (0..nb)
            .min_by(|&x, &y| {
                let dx = (angle(k + 1, x) - angle(k, 0))
                    .rem_euclid(1.0)
                    .min((angle(k, 0) - angle(k + 1, x)).rem_euclid(1.0));
                let dy = (angle(k + 1, y) - angle(k, 0))
                    .rem_euclid(1.0)
                    .min((angle(k, 0) - angle(k + 1, y)).rem_euclid(1.0));
                dx.total_cmp(&dy)
            })
            .unwrap();
        let unwrap_b = |j: usize| angle(k + 1, b0 + j) - angle(k + 1, b0) + angle(k, 0);
        while i < na || j < nb {
            let next_a = angle(k, 0) + (i + 1) as f64 / na as f64;
            let next_b = unwrap_b(j + 1);
            if j >= nb || (i < na && next_a <= next_b) {
                triangles.push([id(k, i), id(k, i + 1), id(k + 1, b0 + j)]);
                i += 1;
            } else {
                triangles.push([id(k, i), id(k + 1, b0 + j + 1), id(k + 1, b0 + j)]);
                j += 1;
            }
        }
    }
    (positions, triangles)
}
