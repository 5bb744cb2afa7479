//! The picture of a segmented mesh: four fixed orthographic views (three-quarter, front, side,
//! top), flat-shaded, a colour per segment, dark lines along segment borders and silhouettes,
//! a title and a legend. A small software rasteriser with a z-buffer, 2×2 supersampled; text
//! through plotters (bundled font).

use crate::palette;
use glam::DVec3;
use plotters::prelude::*;

/// An RGB picture, 8 bits per channel, rows top to bottom.
pub struct Rgb {
    pub width: u32,
    pub height: u32,
    pub data: Vec<u8>,
}

impl Rgb {
    pub fn new(width: u32, height: u32, fill: [u8; 3]) -> Rgb {
        let mut data = Vec::with_capacity((width * height * 3) as usize);
        for _ in 0..width * height {
            data.extend_from_slice(&fill);
        }
        Rgb {
            width,
            height,
            data,
        }
    }

    /// PNG bytes (8-bit RGB).
    pub fn encode_png(&self) -> Result<Vec<u8>, String> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header().map_err(|e| e.to_string())?;
            w.write_image_data(&self.data).map_err(|e| e.to_string())?;
        }
        Ok(out)
    }
}

/// Registers the bundled DejaVu Sans as plotters' "sans-serif" (once).
pub fn register_fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

struct View {
    name: String,
    /// Towards the viewer; `right` is the screen's x; up = back × right.
    back: DVec3,
    right: DVec3,
}

/// Which world axis points up in the picture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Up {
    X,
    Y,
    Z,
    NegX,
    NegY,
    NegZ,
}

impl Up {
    fn vector(self) -> DVec3 {
        match self {
            Up::X => DVec3::X,
            Up::Y => DVec3::Y,
            Up::Z => DVec3::Z,
            Up::NegX => -DVec3::X,
            Up::NegY => -DVec3::Y,
            Up::NegZ => -DVec3::Z,
        }
    }
}

fn axis_name(v: DVec3) -> String {
    let names = [(DVec3::X, "x"), (DVec3::Y, "y"), (DVec3::Z, "z")];
    for (a, n) in names {
        if v.dot(a) > 0.999 {
            return format!("+{n}");
        }
        if v.dot(a) < -0.999 {
            return format!("−{n}");
        }
    }
    String::new()
}

/// Four fixed orthographic views for the given up axis: three-quarter, front, right side, top.
/// Front looks at the mesh from +z when y is up (from −y when z is up, from +z when x is up).
fn views(up: Up) -> [View; 4] {
    let u = up.vector();
    let front = if u.z.abs() > 0.5 { -DVec3::Y } else { DVec3::Z };
    let right = u.cross(front);
    let (az, el) = (35f64.to_radians(), 25f64.to_radians());
    let quarter = (az.sin() * el.cos()) * right + el.sin() * u + (az.cos() * el.cos()) * front;
    let quarter_right = az.cos() * right - az.sin() * front;
    let named = |what: &str, back: DVec3| format!("{what} (from {})", axis_name(back));
    [
        View {
            name: "three-quarter".to_string(),
            back: quarter,
            right: quarter_right,
        },
        View {
            name: named("front", front),
            back: front,
            right,
        },
        View {
            name: named("right side", right),
            back: right,
            right: -front,
        },
        View {
            name: named("top", u),
            back: u,
            right,
        },
    ]
}

const BACKGROUND: [u8; 3] = [255, 255, 255];
const BORDER: [u8; 3] = [40, 40, 40];
const SUPERSAMPLE: usize = 2;

/// One view into a `size`×`size` square of `image` at (`x0`, `y0`).
#[allow(clippy::too_many_arguments)]
fn render_view(
    image: &mut Rgb,
    x0: u32,
    y0: u32,
    size: u32,
    view: &View,
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    face_labels: &[u32],
) {
    let up = view.back.cross(view.right);
    let n = size as usize * SUPERSAMPLE;
    let referenced: Vec<bool> = {
        let mut r = vec![false; positions.len()];
        triangles
            .iter()
            .flatten()
            .for_each(|&v| r[v as usize] = true);
        r
    };
    // Fit the projected bounding box into the square, with a margin.
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for (p, _) in positions.iter().zip(&referenced).filter(|(_, r)| **r) {
        let s = [p.dot(view.right), p.dot(up)];
        for k in 0..2 {
            lo[k] = lo[k].min(s[k]);
            hi[k] = hi[k].max(s[k]);
        }
    }
    let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-300);
    let scale = 0.9 * n as f64 / extent;
    let centre = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
    let screen: Vec<[f64; 3]> = positions
        .iter()
        .map(|p| {
            [
                n as f64 / 2.0 + scale * (p.dot(view.right) - centre[0]),
                n as f64 / 2.0 - scale * (p.dot(up) - centre[1]),
                p.dot(view.back),
            ]
        })
        .collect();
    let light = DVec3::new(-0.35, 0.45, 1.0).normalize();
    let mut depth = vec![f64::NEG_INFINITY; n * n];
    let mut face = vec![u32::MAX; n * n];
    let mut shade = vec![0f32; triangles.len()];
    for (f, t) in triangles.iter().enumerate() {
        let [a, b, c] = t.map(|v| positions[v as usize]);
        let normal = (b - a).cross(c - a).normalize_or_zero();
        let cam = DVec3::new(
            normal.dot(view.right),
            normal.dot(up),
            normal.dot(view.back),
        );
        shade[f] = (0.28 + 0.72 * cam.dot(light).abs()) as f32;
        let [p, q, r] = t.map(|v| screen[v as usize]);
        let area = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
        if area == 0.0 || !area.is_finite() {
            continue;
        }
        let xmin = p[0].min(q[0]).min(r[0]).floor().max(0.0) as usize;
        let xmax = (p[0].max(q[0]).max(r[0]).ceil() as usize).min(n - 1);
        let ymin = p[1].min(q[1]).min(r[1]).floor().max(0.0) as usize;
        let ymax = (p[1].max(q[1]).max(r[1]).ceil() as usize).min(n - 1);
        for y in ymin..=ymax {
            let py = y as f64 + 0.5;
            for x in xmin..=xmax {
                let px = x as f64 + 0.5;
                let w0 = ((q[0] - px) * (r[1] - py) - (q[1] - py) * (r[0] - px)) / area;
                let w1 = ((r[0] - px) * (p[1] - py) - (r[1] - py) * (p[0] - px)) / area;
                let w2 = 1.0 - w0 - w1;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                let z = w0 * p[2] + w1 * q[2] + w2 * r[2];
                let i = y * n + x;
                if z > depth[i] {
                    depth[i] = z;
                    face[i] = f as u32;
                }
            }
        }
    }
    let label_at = |i: usize| {
        let f = face[i];
        if f == u32::MAX {
            u32::MAX - 1
        } else {
            face_labels[f as usize]
        }
    };
    // Supersampled colours, with borders where the segment (or background) changes.
    let mut fine = vec![[0f32; 3]; n * n];
    for y in 0..n {
        for x in 0..n {
            let i = y * n + x;
            let l = label_at(i);
            let border = (x + 1 < n && label_at(i + 1) != l)
                || (y + 1 < n && label_at(i + n) != l)
                || (x > 0 && label_at(i - 1) != l)
                || (y > 0 && label_at(i - n) != l);
            fine[i] = if face[i] == u32::MAX && !border {
                BACKGROUND.map(|c| c as f32)
            } else if border {
                BORDER.map(|c| c as f32)
            } else {
                let s = shade[face[i] as usize];
                palette::colour(l).map(|c| c as f32 * s)
            };
        }
    }
    let ss = SUPERSAMPLE;
    for y in 0..size as usize {
        for x in 0..size as usize {
            let mut acc = [0f32; 3];
            for dy in 0..ss {
                for dx in 0..ss {
                    let c = fine[(y * ss + dy) * n + x * ss + dx];
                    (0..3).for_each(|k| acc[k] += c[k]);
                }
            }
            let o = (((y0 as usize + y) * image.width as usize) + x0 as usize + x) * 3;
            for (out, a) in image.data[o..o + 3].iter_mut().zip(acc) {
                *out = (a / (ss * ss) as f32).round().clamp(0.0, 255.0) as u8;
            }
        }
    }
}

/// The whole picture: a title, four views in a 2×2 grid, a legend of segment sizes.
pub fn render_segmentation(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    face_labels: &[u32],
    segment_count: usize,
    title: &str,
    up: Up,
) -> Result<Rgb, String> {
    register_fonts();
    let panel = 480u32;
    let title_h = 44u32;
    let per_row = 4usize;
    let cells = 4 * per_row;
    // Past four rows the last cell says how many more there are.
    let shown = if segment_count > cells {
        cells - 1
    } else {
        segment_count
    };
    let legend_rows = segment_count.min(cells).div_ceil(per_row).max(1) as u32;
    let legend_h = 16 + 26 * legend_rows;
    let (w, h) = (2 * panel, title_h + 2 * panel + legend_h);
    let mut image = Rgb::new(w, h, BACKGROUND);
    let points: Vec<DVec3> = positions.iter().map(|p| DVec3::from_array(*p)).collect();
    let vs = views(up);
    for (k, v) in vs.iter().enumerate() {
        let (x0, y0) = ((k as u32 % 2) * panel, title_h + (k as u32 / 2) * panel);
        render_view(
            &mut image,
            x0,
            y0,
            panel,
            v,
            &points,
            triangles,
            face_labels,
        );
    }
    let mut faces_per_segment = vec![0usize; segment_count];
    for &l in face_labels {
        if let Some(c) = faces_per_segment.get_mut(l as usize) {
            *c += 1;
        }
    }
    let total = triangles.len().max(1);
    {
        let root = BitMapBackend::with_buffer(&mut image.data, (w, h)).into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| format!("cannot draw the picture: {e:?}");
        let title_style = ("sans-serif", 22)
            .into_font()
            .style(FontStyle::Bold)
            .color(&BLACK);
        root.draw(&Text::new(title.to_string(), (12, 11), title_style))
            .map_err(err)?;
        let grey = RGBColor(90, 90, 90);
        for (k, v) in vs.iter().enumerate() {
            let (x0, y0) = ((k as u32 % 2) * panel, title_h + (k as u32 / 2) * panel);
            root.draw(&Text::new(
                v.name.clone(),
                (x0 as i32 + 10, y0 as i32 + 6),
                ("sans-serif", 16).into_font().color(&grey),
            ))
            .map_err(err)?;
        }
        // Thin separators between the panels.
        let line = RGBColor(220, 220, 220);
        root.draw(&PathElement::new(
            vec![
                (panel as i32, title_h as i32),
                (panel as i32, (title_h + 2 * panel) as i32),
            ],
            line,
        ))
        .map_err(err)?;
        root.draw(&PathElement::new(
            vec![
                (0, (title_h + panel) as i32),
                (w as i32, (title_h + panel) as i32),
            ],
            line,
        ))
        .map_err(err)?;
        let ly = (title_h + 2 * panel + 10) as i32;
        let cell = (w as i32 - 20) / per_row as i32;
        for (s, &count) in faces_per_segment.iter().enumerate().take(shown) {
            let (col, row) = ((s % per_row) as i32, (s / per_row) as i32);
            let (x, y) = (10 + col * cell, ly + row * 26);
            let [r, g, b] = palette::colour(s as u32);
            root.draw(&Rectangle::new(
                [(x, y), (x + 18, y + 18)],
                RGBColor(r, g, b).filled(),
            ))
            .map_err(err)?;
            root.draw(&Rectangle::new(
                [(x, y), (x + 18, y + 18)],
                BLACK.stroke_width(1),
            ))
            .map_err(err)?;
            let text = format!(
                "{s}: {count} face{} ({:.1} %)",
                if count == 1 { "" } else { "s" },
                100.0 * count as f64 / total as f64
            );
            root.draw(&Text::new(
                text,
                (x + 24, y + 1),
                ("sans-serif", 15).into_font().color(&BLACK),
            ))
            .map_err(err)?;
        }
        if shown < segment_count {
            let (x, y) = (10 + (per_row as i32 - 1) * cell, ly + 3 * 26);
            let text = format!("… {} more", segment_count - shown);
            root.draw(&Text::new(
                text,
                (x + 24, y + 1),
                ("sans-serif", 15).into_font().color(&grey),
            ))
            .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(image)
}
