//! Mesh files in and out: OFF, OBJ, PLY (ASCII and binary) and STL (ASCII and binary).
//!
//! Readers keep the file's vertex order (unreferenced vertices included) and face order;
//! polygons are fan-triangulated in place (a polygon's triangles follow each other, in the
//! position of the polygon), so "input face order" is the order of the triangles MeshLab
//! makes of the file. STL corners are merged by value (−0 equals +0), as MeshLab and
//! OpenMesh do, numbered in order of first appearance.
//!
//! Crates: `ply-rs-bw` (PLY, read and write), `obj-rs` (OBJ, its raw parser: every vertex in
//! file order), `stl_io` (STL parsing, binary writing). OFF has no well-kept crate that takes
//! COFF/NOFF headers or counts on the header line, so it is read here (it is a list of numbers).

use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{
    Addable, DefaultElement, ElementDef, Encoding, Ply, PropertyAccess, PropertyAccessResult,
    PropertyDef, PropertyType, ScalarType,
};
use std::collections::HashMap;
use std::fmt;
use std::io::{BufReader, Cursor, Write};
use std::path::Path;

/// A failure to read or write a mesh file; the message names the file and the problem.
#[derive(Debug, Clone, PartialEq)]
pub struct IoError(pub String);

impl fmt::Display for IoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for IoError {}

pub type Result<T> = std::result::Result<T, IoError>;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Off,
    Obj,
    Ply,
    Stl,
}

impl Format {
    pub const EXTENSIONS: &'static str = ".off, .obj, .ply, .stl";

    /// The format of a file name, by its extension (any case).
    pub fn from_path(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("off") => Ok(Format::Off),
            Some("obj") => Ok(Format::Obj),
            Some("ply") => Ok(Format::Ply),
            Some("stl") => Ok(Format::Stl),
            Some(e) => Err(IoError(format!(
                "{}: unsupported format '.{e}' (supported: {})",
                path.display(),
                Format::EXTENSIONS
            ))),
            None => Err(IoError(format!(
                "{}: no file extension, cannot tell the format (supported: {})",
                path.display(),
                Format::EXTENSIONS
            ))),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Format::Off => "OFF",
            Format::Obj => "OBJ",
            Format::Ply => "PLY",
            Format::Stl => "STL",
        }
    }
}

/// A triangle mesh as read from a file, with what the reader did to it.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedMesh {
    pub positions: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
    pub format: Format,
    /// PLY and STL: binary encoding (false: ASCII). OFF and OBJ: false.
    pub binary: bool,
    /// Faces as stored in the file (polygons, or STL facets).
    pub file_faces: usize,
    /// Faces with more than three corners, fan-triangulated.
    pub polygons_triangulated: usize,
    /// Faces with fewer than three corners, dropped.
    pub faces_skipped: usize,
    /// STL: corners before merging (3 per facet); other formats: the vertex count.
    pub file_vertices: usize,
}

impl LoadedMesh {
    fn new(format: Format, binary: bool) -> Self {
        LoadedMesh {
            positions: Vec::new(),
            triangles: Vec::new(),
            format,
            binary,
            file_faces: 0,
            polygons_triangulated: 0,
            faces_skipped: 0,
            file_vertices: 0,
        }
    }

    /// Appends one face of the file, fan-triangulated; checks its indices.
    fn push_face(&mut self, corners: &[u32], what: impl Fn() -> String) -> Result<()> {
        self.file_faces += 1;
        let n = self.positions.len();
        if let Some(&v) = corners.iter().find(|&&v| v as usize >= n) {
            return Err(IoError(format!(
                "{} references vertex {v} but the file has {n} vertices",
                what()
            )));
        }
        match corners.len() {
            0..=2 => self.faces_skipped += 1,
            3 => self.triangles.push([corners[0], corners[1], corners[2]]),
            _ => {
                self.polygons_triangulated += 1;
                for i in 1..corners.len() - 1 {
                    self.triangles
                        .push([corners[0], corners[i], corners[i + 1]]);
                }
            }
        }
        Ok(())
    }

    /// "OFF", "PLY (binary)", …
    pub fn format_label(&self) -> String {
        match self.format {
            Format::Ply | Format::Stl => format!(
                "{} ({})",
                self.format.name(),
                if self.binary { "binary" } else { "ASCII" }
            ),
            f => f.name().to_string(),
        }
    }
}

/// Reads a mesh file; the format comes from the extension.
pub fn read_mesh(path: &Path) -> Result<LoadedMesh> {
    let format = Format::from_path(path)?;
    let bytes = std::fs::read(path)
        .map_err(|e| IoError(format!("cannot read {}: {}", path.display(), io_reason(&e))))?;
    read_mesh_bytes(&bytes, format).map_err(|e| IoError(format!("{}: {}", path.display(), e.0)))
}

fn io_reason(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".to_string(),
        std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
        std::io::ErrorKind::IsADirectory => "it is a directory".to_string(),
        _ => {
            let s = e.to_string();
            // "Is a directory (os error 21)" → "Is a directory"
            s.split(" (os error").next().unwrap_or(&s).to_string()
        }
    }
}

/// Reads a mesh from the bytes of a file of the given format.
pub fn read_mesh_bytes(bytes: &[u8], format: Format) -> Result<LoadedMesh> {
    if bytes.is_empty() {
        return Err(IoError("the file is empty".to_string()));
    }
    let mesh = match format {
        Format::Off => read_off(bytes)?,
        Format::Obj => read_obj(bytes)?,
        Format::Ply => read_ply(bytes)?,
        Format::Stl => read_stl(bytes)?,
    };
    if mesh.positions.is_empty() {
        return Err(IoError(format!(
            "no vertices in this {} file",
            format.name()
        )));
    }
    Ok(mesh)
}

// ---------------------------------------------------------------------------------------------
// OFF

fn read_off(bytes: &[u8]) -> Result<LoadedMesh> {
    let text = std::str::from_utf8(bytes)
        .map_err(|_| IoError("not a text OFF file (binary OFF is not supported)".to_string()))?;
    // Non-empty lines without comments, with their line numbers.
    let mut lines = text.lines().enumerate().filter_map(|(i, l)| {
        let l = l.split('#').next().unwrap_or("").trim();
        (!l.is_empty()).then_some((i + 1, l))
    });
    let (line_no, first) = lines
        .next()
        .ok_or_else(|| IoError("no OFF header".to_string()))?;
    let mut tokens = first.split_whitespace();
    let header = tokens.next().unwrap_or("");
    // [ST][C][N][4][n]OFF: texture coordinates, colours and normals follow the coordinates and
    // are ignored; 4D and n-dimensional files are not meshes in 3D.
    let valid_header = header.ends_with("OFF")
        && header[..header.len() - 3]
            .trim_start_matches("ST")
            .trim_start_matches('C')
            .trim_start_matches('N')
            .is_empty();
    if !valid_header {
        return Err(IoError(format!(
            "line {line_no}: expected an OFF header (OFF, COFF, NOFF, …), found '{header}'"
        )));
    }
    let mut counts: Vec<&str> = tokens.collect();
    if counts.first() == Some(&"BINARY") {
        return Err(IoError("binary OFF is not supported".to_string()));
    }
    let mut counts_line = line_no;
    if counts.is_empty() {
        let (n, l) = lines
            .next()
            .ok_or_else(|| IoError("the file ends before the vertex and face counts".into()))?;
        counts = l.split_whitespace().collect();
        counts_line = n;
    }
    let parse_count = |i: usize, what: &str| -> Result<usize> {
        counts
            .get(i)
            .and_then(|t| t.parse::<usize>().ok())
            .ok_or_else(|| {
                IoError(format!(
                    "line {counts_line}: expected the {what} count, found '{}'",
                    counts.get(i).unwrap_or(&"")
                ))
            })
    };
    let nv = parse_count(0, "vertex")?;
    let nf = parse_count(1, "face")?;
    let mut mesh = LoadedMesh::new(Format::Off, false);
    mesh.positions
        .try_reserve_exact(nv.min(bytes.len()))
        .map_err(|_| IoError(format!("{nv} vertices do not fit in memory")))?;
    for i in 0..nv {
        let (n, l) = lines.next().ok_or_else(|| {
            IoError(format!(
                "the file ends after {i} of the {nv} vertices its header announces"
            ))
        })?;
        let mut p = [0.0; 3];
        let mut t = l.split_whitespace();
        for c in &mut p {
            let token = t.next().ok_or_else(|| {
                IoError(format!("line {n}: vertex {i} has fewer than 3 coordinates"))
            })?;
            *c = token
                .parse()
                .map_err(|_| IoError(format!("line {n}: vertex {i}: '{token}' is not a number")))?;
        }
        mesh.positions.push(p);
    }
    let mut corners = Vec::new();
    for f in 0..nf {
        let (n, l) = lines.next().ok_or_else(|| {
            IoError(format!(
                "the file ends after {f} of the {nf} faces its header announces"
            ))
        })?;
        let mut t = l.split_whitespace();
        let k: usize = t
            .next()
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| IoError(format!("line {n}: face {f} does not start with a count")))?;
        corners.clear();
        for _ in 0..k {
            let token = t.next().ok_or_else(|| {
                IoError(format!(
                    "line {n}: face {f} has fewer than the {k} indices it announces"
                ))
            })?;
            corners.push(token.parse::<u32>().map_err(|_| {
                IoError(format!(
                    "line {n}: face {f}: '{token}' is not a vertex index"
                ))
            })?);
        }
        mesh.push_face(&corners, || format!("line {n}: face {f}"))?;
    }
    mesh.file_vertices = mesh.positions.len();
    Ok(mesh)
}

/// OFF with one triangle per face; coordinates in shortest round-trip form (exact).
pub fn write_off(
    out: &mut impl Write,
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
) -> std::io::Result<()> {
    writeln!(out, "OFF\n{} {} 0", positions.len(), triangles.len())?;
    for p in positions {
        writeln!(out, "{} {} {}", p[0], p[1], p[2])?;
    }
    for t in triangles {
        writeln!(out, "3 {} {} {}", t[0], t[1], t[2])?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// OBJ

fn read_obj(bytes: &[u8]) -> Result<LoadedMesh> {
    // obj-rs panics (unimplemented!) on free-form geometry statements; a mesh file with them
    // is not a triangle mesh we can read, so the panic becomes an error.
    let parsed = std::panic::catch_unwind(|| obj::raw::parse_obj(BufReader::new(bytes)));
    let raw = match parsed {
        Ok(Ok(raw)) => raw,
        Ok(Err(e)) => return Err(IoError(format!("not a valid OBJ file: {e}"))),
        Err(_) => {
            return Err(IoError(
                "free-form curves and surfaces (cstype, curv, surf, …) are not supported"
                    .to_string(),
            ));
        }
    };
    let mut mesh = LoadedMesh::new(Format::Obj, false);
    mesh.positions = raw
        .positions
        .iter()
        .map(|&(x, y, z, _)| [x as f64, y as f64, z as f64])
        .collect();
    let mut corners: Vec<u32> = Vec::new();
    for (f, polygon) in raw.polygons.iter().enumerate() {
        use obj::raw::object::Polygon;
        corners.clear();
        match polygon {
            Polygon::P(v) => corners.extend(v.iter().map(|&i| i as u32)),
            Polygon::PT(v) | Polygon::PN(v) => corners.extend(v.iter().map(|&(i, _)| i as u32)),
            Polygon::PTN(v) => corners.extend(v.iter().map(|&(i, _, _)| i as u32)),
        }
        mesh.push_face(&corners, || format!("face {f}"))?;
    }
    mesh.file_vertices = mesh.positions.len();
    Ok(mesh)
}

/// OBJ with one triangle per face. OBJ is read at single precision (as MeshLab does), so
/// only coordinates that are exact `f32` values come back unchanged.
pub fn write_obj(
    out: &mut impl Write,
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
) -> std::io::Result<()> {
    writeln!(out, "# gcfseg")?;
    for p in positions {
        writeln!(out, "v {} {} {}", p[0], p[1], p[2])?;
    }
    for t in triangles {
        writeln!(out, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// PLY

/// One row of a PLY element, for reading vertices and faces and for writing both.
#[derive(Default, Clone, Debug)]
struct PlyRow {
    xyz: [f64; 3],
    xyz_set: [bool; 3],
    indices: Vec<u32>,
    negative_index: Option<i64>,
    has_indices: bool,
    // Written only.
    write_indices: Vec<i32>,
    rgb: [u8; 3],
    quality: f32,
    segment: i32,
}

impl PlyRow {
    fn set_scalar(&mut self, name: &str, value: f64) -> PropertyAccessResult {
        let k = match name {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return PropertyAccessResult::Ignored,
        };
        self.xyz[k] = value;
        self.xyz_set[k] = true;
        PropertyAccessResult::Set
    }

    fn set_list<T: Copy + Into<i64>>(&mut self, name: &str, values: &[T]) -> PropertyAccessResult {
        if name != "vertex_indices" && name != "vertex_index" {
            return PropertyAccessResult::Ignored;
        }
        self.has_indices = true;
        self.indices.clear();
        for &v in values {
            let v: i64 = v.into();
            if v < 0 || v > u32::MAX as i64 {
                self.negative_index.get_or_insert(v);
            }
            self.indices.push(v as u32);
        }
        PropertyAccessResult::Set
    }
}

impl PropertyAccess for PlyRow {
    fn new() -> Self {
        PlyRow::default()
    }
    fn set_char(&mut self, n: &str, v: i8) -> PropertyAccessResult {
        self.set_scalar(n, v as f64)
    }
    fn set_uchar(&mut self, n: &str, v: u8) -> PropertyAccessResult {
        self.set_scalar(n, v as f64)
    }
    fn set_short(&mut self, n: &str, v: i16) -> PropertyAccessResult {
        self.set_scalar(n, v as f64)
    }
    fn set_ushort(&mut self, n: &str, v: u16) -> PropertyAccessResult {
        self.set_scalar(n, v as f64)
    }
    fn set_int(&mut self, n: &str, v: i32) -> PropertyAccessResult {
        self.set_scalar(n, v as f64)
    }
    fn set_uint(&mut self, n: &str, v: u32) -> PropertyAccessResult {
        self.set_scalar(n, v as f64)
    }
    fn set_float(&mut self, n: &str, v: f32) -> PropertyAccessResult {
        self.set_scalar(n, v as f64)
    }
    fn set_double(&mut self, n: &str, v: f64) -> PropertyAccessResult {
        self.set_scalar(n, v)
    }
    fn set_list_char(&mut self, n: &str, v: Vec<i8>) -> PropertyAccessResult {
        self.set_list(n, &v)
    }
    fn set_list_uchar(&mut self, n: &str, v: Vec<u8>) -> PropertyAccessResult {
        self.set_list(n, &v)
    }
    fn set_list_short(&mut self, n: &str, v: Vec<i16>) -> PropertyAccessResult {
        self.set_list(n, &v)
    }
    fn set_list_ushort(&mut self, n: &str, v: Vec<u16>) -> PropertyAccessResult {
        self.set_list(n, &v)
    }
    fn set_list_int(&mut self, n: &str, v: Vec<i32>) -> PropertyAccessResult {
        self.set_list(n, &v)
    }
    fn set_list_uint(&mut self, n: &str, v: Vec<u32>) -> PropertyAccessResult {
        self.set_list(n, &v)
    }
    fn get_float(&self, n: &str) -> Option<f32> {
        match n {
            "x" => Some(self.xyz[0] as f32),
            "y" => Some(self.xyz[1] as f32),
            "z" => Some(self.xyz[2] as f32),
            "quality" => Some(self.quality),
            _ => None,
        }
    }
    fn get_double(&self, n: &str) -> Option<f64> {
        match n {
            "x" => Some(self.xyz[0]),
            "y" => Some(self.xyz[1]),
            "z" => Some(self.xyz[2]),
            _ => None,
        }
    }
    fn get_uchar(&self, n: &str) -> Option<u8> {
        match n {
            "red" => Some(self.rgb[0]),
            "green" => Some(self.rgb[1]),
            "blue" => Some(self.rgb[2]),
            _ => None,
        }
    }
    fn get_int(&self, n: &str) -> Option<i32> {
        (n == "segment").then_some(self.segment)
    }
    fn get_list_int(&self, n: &str) -> Option<&[i32]> {
        (n == "vertex_indices").then_some(&self.write_indices[..])
    }
}

fn ply_error(e: impl fmt::Display) -> IoError {
    IoError(format!("not a valid PLY file: {e}"))
}

fn read_ply(bytes: &[u8]) -> Result<LoadedMesh> {
    if !bytes.starts_with(b"ply") {
        return Err(IoError(
            "not a PLY file (it does not start with 'ply')".into(),
        ));
    }
    let mut reader = Reader::new(BufReader::new(Cursor::new(bytes)));
    let parser = Parser::<PlyRow>::new();
    let header = parser.read_header(&mut reader).map_err(ply_error)?;
    let binary = header.encoding != Encoding::Ascii;
    let mut mesh = LoadedMesh::new(Format::Ply, binary);
    let (mut seen_vertex, mut seen_face) = (false, false);
    for (_, element) in &header.elements {
        match element.name.as_str() {
            "vertex" => {
                for axis in ["x", "y", "z"] {
                    if !element.properties.contains_key(axis) {
                        return Err(IoError(format!(
                            "the vertex element has no '{axis}' property"
                        )));
                    }
                }
                let rows = parser
                    .read_payload_for_element(&mut reader, element, &header)
                    .map_err(ply_error)?;
                mesh.positions = rows.iter().map(|r| r.xyz).collect();
                seen_vertex = true;
            }
            "face" => {
                if !element.properties.contains_key("vertex_indices")
                    && !element.properties.contains_key("vertex_index")
                {
                    return Err(IoError(
                        "the face element has no 'vertex_indices' list".to_string(),
                    ));
                }
                let rows = parser
                    .read_payload_for_element(&mut reader, element, &header)
                    .map_err(ply_error)?;
                if !seen_vertex {
                    return Err(IoError("faces come before vertices".to_string()));
                }
                for (f, r) in rows.iter().enumerate() {
                    if let Some(v) = r.negative_index {
                        return Err(IoError(format!("face {f} has vertex index {v}")));
                    }
                    mesh.push_face(&r.indices, || format!("face {f}"))?;
                }
                seen_face = true;
            }
            _ => {
                // Edges, materials, …: read past them.
                Parser::<DefaultElement>::new()
                    .read_payload_for_element(&mut reader, element, &header)
                    .map_err(ply_error)?;
            }
        }
    }
    if !seen_vertex {
        return Err(IoError("no vertex element".to_string()));
    }
    if !seen_face {
        return Err(IoError(
            "no face element: a point cloud, not a mesh".to_string(),
        ));
    }
    mesh.file_vertices = mesh.positions.len();
    Ok(mesh)
}

/// Per-element colours and segment ids written with a PLY (the segmented output).
pub struct PlyLabels<'a> {
    pub vertex_rgb: &'a [[u8; 3]],
    pub vertex_segment: &'a [i32],
    pub face_rgb: &'a [[u8; 3]],
    pub face_segment: &'a [i32],
}

/// PLY with float coordinates and `list uchar int vertex_indices` faces (as VCG writes), ASCII or binary
/// little-endian. With `labels`, each vertex and face also gets `red green blue` (uchar),
/// `quality` (float: MeshLab's per-vertex/per-face quality, read by pymeshlab as
/// `vertex_scalar_array()` / `face_scalar_array()`) and `segment` (int), both the segment id
/// (−1 for a vertex no face references).
pub fn write_ply(
    out: &mut impl Write,
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    binary: bool,
    labels: Option<&PlyLabels>,
    comment: &str,
) -> Result<()> {
    let mut ply = Ply::<PlyRow>::new();
    ply.header.encoding = if binary {
        Encoding::BinaryLittleEndian
    } else {
        Encoding::Ascii
    };
    if !comment.is_empty() {
        ply.header.comments.push(comment.to_string());
    }
    let scalar =
        |name: &str, t: ScalarType| PropertyDef::new(name.to_string(), PropertyType::Scalar(t));
    let mut vertex = ElementDef::new("vertex".to_string());
    for axis in ["x", "y", "z"] {
        vertex.properties.add(scalar(axis, ScalarType::Float));
    }
    let mut face = ElementDef::new("face".to_string());
    face.properties.add(PropertyDef::new(
        "vertex_indices".to_string(),
        PropertyType::List(ScalarType::UChar, ScalarType::Int),
    ));
    if labels.is_some() {
        for e in [&mut vertex, &mut face] {
            for c in ["red", "green", "blue"] {
                e.properties.add(scalar(c, ScalarType::UChar));
            }
            e.properties.add(scalar("quality", ScalarType::Float));
            e.properties.add(scalar("segment", ScalarType::Int));
        }
    }
    ply.header.elements.add(vertex);
    ply.header.elements.add(face);
    let vertices: Vec<PlyRow> = positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut r = PlyRow {
                xyz: *p,
                ..PlyRow::default()
            };
            if let Some(l) = labels {
                r.rgb = l.vertex_rgb[i];
                r.segment = l.vertex_segment[i];
                r.quality = r.segment as f32;
            }
            r
        })
        .collect();
    let faces: Vec<PlyRow> = triangles
        .iter()
        .enumerate()
        .map(|(f, t)| {
            let mut r = PlyRow {
                write_indices: t.map(|v| v as i32).to_vec(),
                ..PlyRow::default()
            };
            if let Some(l) = labels {
                r.rgb = l.face_rgb[f];
                r.segment = l.face_segment[f];
                r.quality = r.segment as f32;
            }
            r
        })
        .collect();
    ply.payload.insert("vertex".to_string(), vertices);
    ply.payload.insert("face".to_string(), faces);
    ply_rs_bw::writer::Writer::new()
        .write_ply(out, &mut ply)
        .map_err(|e| IoError(format!("cannot write PLY: {e}")))?;
    Ok(())
}

/// PLY of a scalar field on the vertices (e.g. a GCF distance field r(p, ·)): each vertex gets
/// `red green blue` (uchar) and `quality` (float, the value: MeshLab's per-vertex quality,
/// pymeshlab's `vertex_scalar_array()`); faces carry only their indices.
pub fn write_ply_field(
    out: &mut impl Write,
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    vertex_rgb: &[[u8; 3]],
    vertex_quality: &[f32],
    comment: &str,
) -> Result<()> {
    let mut ply = Ply::<PlyRow>::new();
    ply.header.encoding = Encoding::BinaryLittleEndian;
    if !comment.is_empty() {
        ply.header.comments.push(comment.to_string());
    }
    let scalar =
        |name: &str, t: ScalarType| PropertyDef::new(name.to_string(), PropertyType::Scalar(t));
    let mut vertex = ElementDef::new("vertex".to_string());
    for axis in ["x", "y", "z"] {
        vertex.properties.add(scalar(axis, ScalarType::Float));
    }
    for c in ["red", "green", "blue"] {
        vertex.properties.add(scalar(c, ScalarType::UChar));
    }
    vertex.properties.add(scalar("quality", ScalarType::Float));
    let mut face = ElementDef::new("face".to_string());
    face.properties.add(PropertyDef::new(
        "vertex_indices".to_string(),
        PropertyType::List(ScalarType::UChar, ScalarType::Int),
    ));
    ply.header.elements.add(vertex);
    ply.header.elements.add(face);
    let vertices: Vec<PlyRow> = positions
        .iter()
        .enumerate()
        .map(|(i, p)| PlyRow {
            xyz: *p,
            rgb: vertex_rgb[i],
            quality: vertex_quality[i],
            ..PlyRow::default()
        })
        .collect();
    let faces: Vec<PlyRow> = triangles
        .iter()
        .map(|t| PlyRow {
            write_indices: t.map(|v| v as i32).to_vec(),
            ..PlyRow::default()
        })
        .collect();
    ply.payload.insert("vertex".to_string(), vertices);
    ply.payload.insert("face".to_string(), faces);
    ply_rs_bw::writer::Writer::new()
        .write_ply(out, &mut ply)
        .map_err(|e| IoError(format!("cannot write PLY: {e}")))?;
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// STL

/// Binary STL: an 80-byte header, a facet count, 50 bytes per facet. A file whose size fits
/// that is binary even when its header starts with "solid" (some exporters write that).
fn stl_is_binary(bytes: &[u8]) -> bool {
    if bytes.len() < 84 {
        return false;
    }
    let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as u64;
    84 + 50 * n == bytes.len() as u64 || !bytes.trim_ascii_start().starts_with(b"solid")
}

fn read_stl(bytes: &[u8]) -> Result<LoadedMesh> {
    let binary = stl_is_binary(bytes);
    let mut cursor = Cursor::new(bytes);
    let reader = stl_io::create_stl_reader(&mut cursor)
        .map_err(|e| IoError(format!("not a valid STL file: {e}")))?;
    let mut mesh = LoadedMesh::new(Format::Stl, binary);
    let mut index: HashMap<[u32; 3], u32> = HashMap::new();
    for (f, t) in reader.enumerate() {
        let t = t.map_err(|e| IoError(format!("not a valid STL file: facet {f}: {e}")))?;
        let mut tri = [0u32; 3];
        for (k, v) in t.vertices.iter().enumerate() {
            // By value: +0.0 turns −0 into +0, so the two zeros are one corner.
            let key = v.0.map(|c| (c + 0.0).to_bits());
            let next = mesh.positions.len() as u32;
            tri[k] = *index.entry(key).or_insert_with(|| {
                mesh.positions.push(v.0.map(|c| (c + 0.0) as f64));
                next
            });
        }
        mesh.triangles.push(tri);
        mesh.file_faces += 1;
    }
    mesh.file_vertices = 3 * mesh.file_faces;
    Ok(mesh)
}

fn facet_normal(p: [[f32; 3]; 3]) -> [f32; 3] {
    let a = glam::Vec3::from_array(p[0]);
    let n = (glam::Vec3::from_array(p[1]) - a)
        .cross(glam::Vec3::from_array(p[2]) - a)
        .normalize_or_zero();
    n.to_array()
}

fn stl_corners(positions: &[[f64; 3]], t: &[u32; 3]) -> [[f32; 3]; 3] {
    t.map(|v| positions[v as usize].map(|c| c as f32))
}

/// STL (binary through stl_io, or ASCII); coordinates at single precision, as STL stores them.
pub fn write_stl(
    out: &mut impl Write,
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    binary: bool,
) -> std::io::Result<()> {
    if binary {
        let tris: Vec<stl_io::Triangle> = triangles
            .iter()
            .map(|t| {
                let p = stl_corners(positions, t);
                stl_io::Triangle {
                    normal: stl_io::Normal::new(facet_normal(p)),
                    vertices: p.map(stl_io::Vertex::new),
                }
            })
            .collect();
        return stl_io::write_stl(out, tris.iter());
    }
    writeln!(out, "solid gcfseg")?;
    for t in triangles {
        let p = stl_corners(positions, t);
        let n = facet_normal(p);
        writeln!(
            out,
            "  facet normal {} {} {}\n    outer loop",
            n[0], n[1], n[2]
        )?;
        for c in p {
            writeln!(out, "      vertex {} {} {}", c[0], c[1], c[2])?;
        }
        writeln!(out, "    endloop\n  endfacet")?;
    }
    writeln!(out, "endsolid gcfseg")
}
