//! A distinct colour per segment: twelve hand-picked colours that stay apart under flat
//! shading (no grey, which is kept for "no segment"), then golden-angle hues.

/// Colour of vertices that belong to no segment (unreferenced).
pub const NO_SEGMENT: [u8; 3] = [160, 160, 160];

const BASE: [[u8; 3]; 12] = [
    [31, 119, 180],  // blue
    [255, 127, 14],  // orange
    [44, 160, 44],   // green
    [214, 39, 40],   // red
    [148, 103, 189], // purple
    [23, 190, 207],  // cyan
    [227, 119, 194], // pink
    [188, 189, 34],  // olive
    [140, 86, 75],   // brown
    [255, 215, 0],   // yellow
    [0, 0, 139],     // navy
    [127, 255, 127], // light green
];

/// The colour of segment `label` (`gcfseg::NO_LABEL`: [`NO_SEGMENT`]).
pub fn colour(label: u32) -> [u8; 3] {
    if label == gcfseg::NO_LABEL {
        return NO_SEGMENT;
    }
    if let Some(c) = BASE.get(label as usize) {
        return *c;
    }
    // Golden-angle hues, alternating saturation and value so that neighbours differ.
    let i = label as usize - BASE.len();
    let hue = (i as f64 * 137.507_764) % 360.0;
    let (s, v) = [(0.75, 0.95), (0.55, 0.75), (0.9, 0.6)][i % 3];
    hsv(hue, s, v)
}

fn hsv(h: f64, s: f64, v: f64) -> [u8; 3] {
    let c = v * s;
    let x = c * (1.0 - ((h / 60.0) % 2.0 - 1.0).abs());
    let m = v - c;
    let (r, g, b) = match (h / 60.0) as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    [r, g, b].map(|u| ((u + m) * 255.0).round() as u8)
}

#[cfg(test)]
mod tests {
    #[test]
    fn first_hundred_colours_are_distinct() {
        let mut seen = std::collections::HashSet::new();
        for l in 0..100 {
            assert!(seen.insert(super::colour(l)), "colour {l} repeats");
            assert_ne!(super::colour(l), super::NO_SEGMENT);
        }
    }
}
