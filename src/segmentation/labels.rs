//! From per-vertex Fiedler values and thresholds to segment labels on vertices and faces, and
//! the optional split of every segment into connected pieces.
//!
//! A face's value is the mean of its corners' values — the linear interpolant at its centroid —
//! so a face lies in the band its centre falls into: the isoline cut, not a vote of corners.

use crate::error::Result;
use crate::geometry::mesh::{DisjointSets, Mesh, NO_LABEL, edge_incidences};

/// Mean of the three corner values (the value at the centroid).
pub fn face_values(mesh: &Mesh, vertex_values: &[f64]) -> Vec<f64> {
    mesh.triangles
        .iter()
        .map(|t| t.iter().map(|&v| vertex_values[v as usize]).sum::<f64>() / 3.0)
        .collect()
}

/// Splits every face segment into pieces connected through shared edges (vertex contact does
/// not connect). Pieces are numbered by (segment, smallest face index), so piece ids still grow
/// with the Fiedler value. Vertex labels follow the faces: a vertex takes the piece of its
/// lowest-index incident face of its own segment, or of its lowest-index incident face when
/// no incident face shares its segment. Returns the piece count.
pub fn split_connected(
    mesh: &Mesh,
    vertex_labels: &mut [u32],
    face_labels: &mut [u32],
    n_segments: usize,
) -> Result<usize> {
    let mut sets = DisjointSets::new(face_labels.len())?;
    let inc = edge_incidences(&mesh.triangles)?;
    let mut i = 0;
    while i < inc.len() {
        let mut j = i + 1;
        while j < inc.len() && inc[j].0 == inc[i].0 && inc[j].1 == inc[i].1 {
            j += 1;
        }
        for a in i..j {
            for b in a + 1..j {
                let (f, g) = (inc[a].2, inc[b].2);
                if face_labels[f as usize] == face_labels[g as usize] {
                    sets.union(f, g);
                }
            }
        }
        i = j;
    }
    // Roots are the smallest face of each piece; order pieces by (segment, root).
    let mut roots: Vec<(u32, u32)> = (0..face_labels.len() as u32)
        .filter(|&f| sets.find(f) == f)
        .map(|f| (face_labels[f as usize], f))
        .collect();
    roots.sort_unstable();
    debug_assert!(roots.last().is_none_or(|r| (r.0 as usize) < n_segments));
    let mut piece_of_root = vec![NO_LABEL; face_labels.len()];
    for (p, &(_, r)) in roots.iter().enumerate() {
        piece_of_root[r as usize] = p as u32;
    }
    let old_face_labels = face_labels.to_vec();
    for f in 0..face_labels.len() {
        face_labels[f] = piece_of_root[sets.find(f as u32) as usize];
    }
    let mut own = vec![NO_LABEL; vertex_labels.len()];
    let mut any = vec![NO_LABEL; vertex_labels.len()];
    for (f, tri) in mesh.triangles.iter().enumerate() {
        for &v in tri {
            let v = v as usize;
            if any[v] == NO_LABEL {
                any[v] = face_labels[f];
            }
            if own[v] == NO_LABEL && old_face_labels[f] == vertex_labels[v] {
                own[v] = face_labels[f];
            }
        }
    }
    for v in 0..vertex_labels.len() {
        if vertex_labels[v] != NO_LABEL {
            vertex_labels[v] = if own[v] != NO_LABEL { own[v] } else { any[v] };
        }
    }
    Ok(roots.len())
}

/// Number of elements per label (labels `NO_LABEL` ignored).
pub fn label_sizes(labels: &[u32], count: usize) -> Vec<usize> {
    let mut sizes = vec![0; count];
    for &l in labels {
        if (l as usize) < count {
            sizes[l as usize] += 1;
        }
    }
    sizes
}

/// Vertex labels after the faces were relabelled: a vertex keeps its label while one of its
/// faces has it, and takes the smallest of its faces' labels otherwise.
pub fn follow_face_labels(mesh: &Mesh, vertex_labels: &mut [u32], face_labels: &[u32]) {
    let mut kept = vec![false; vertex_labels.len()];
    let mut smallest = vec![NO_LABEL; vertex_labels.len()];
    for (t, &l) in mesh.triangles.iter().zip(face_labels) {
        for &v in t {
            let v = v as usize;
            kept[v] |= vertex_labels[v] == l;
            smallest[v] = smallest[v].min(l);
        }
    }
    for (v, l) in vertex_labels.iter_mut().enumerate() {
        if !kept[v] && smallest[v] != NO_LABEL {
            *l = smallest[v];
        }
    }
}
