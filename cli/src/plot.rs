//! The Fiedler profile of one component as in the Fiedler paper's Fig. 8: (a) the sorted
//! Fiedler vector, coloured by segment, with the thresholds; (b) its absolute second differences;
//! (c) the filtered second differences, whose chosen peaks are the cuts. Drawn with plotters'
//! bitmap backend (text in the bundled DejaVu font), encoded by `png`.

use crate::palette;
use crate::render::{Rgb, register_fonts};
use gcfseg::fiedler::segmentation::ComponentRun;
use plotters::prelude::*;

const CUT: RGBColor = RGBColor(200, 0, 0);

/// The band of each sorted index, and the segment label shown for each band (the label of the
/// band's first vertex in `vertex_labels`), so band colours match the mesh picture.
fn bands(run: &ComponentRun, vertex_labels: &[u32]) -> Vec<(usize, usize, u32)> {
    let n = run.profile.sorted.len();
    let mut bounds = vec![0];
    bounds.extend(run.cuts.positions.iter().copied());
    bounds.push(n);
    bounds
        .windows(2)
        .filter(|w| w[0] < w[1])
        .map(|w| {
            let v = run.spectrum.vertices[run.profile.order[w[0]] as usize];
            (w[0], w[1], vertex_labels[v as usize])
        })
        .collect()
}

fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

fn range_of(values: &[f64]) -> (f64, f64) {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
    (lo - pad, hi + pad)
}

/// Tick label: scientific with two digits; values that are round-off next to the axis's
/// range (a tick at "0" computed as 1.7e-18) print as 0.
fn tick_label(v: f64, range: f64) -> String {
    if v == 0.0 || v.abs() < 1e-9 * range {
        "0".to_string()
    } else {
        format!("{v:.1e}")
    }
}

/// Draws the profile of `run` (one component). `title` heads the figure.
pub fn profile_plot(run: &ComponentRun, vertex_labels: &[u32], title: &str) -> Result<Rgb, String> {
    register_fonts();
    let (w, h) = (1100u32, 1000u32);
    let mut image = Rgb::new(w, h, [255, 255, 255]);
    let p = &run.profile;
    let n = p.sorted.len();
    let err = |e: DrawingAreaErrorKind<_>| format!("cannot draw the profile plot: {e:?}");
    {
        let root = BitMapBackend::with_buffer(&mut image.data, (w, h)).into_drawing_area();
        let root = root
            .titled(title, ("sans-serif", 22).into_font().style(FontStyle::Bold))
            .map_err(err)?;
        let areas = root.split_evenly((3, 1));
        let x_range = 0f64..(n.max(2) - 1) as f64;
        let label_style = ("sans-serif", 15).into_font();
        let caption_style = ("sans-serif", 18).into_font();
        let cuts: Vec<f64> = run.cuts.positions.iter().map(|&i| i as f64 - 0.5).collect();

        let panels: [(&str, &[f64]); 3] = [
            (
                "(a) sorted Fiedler vector u'₂, coloured by segment; dashed: thresholds",
                &p.sorted,
            ),
            (
                "(b) |second differences| of the sorted vector",
                &p.second_diff,
            ),
            ("(c) filtered second differences; red: cuts", &p.filtered),
        ];
        for (k, ((caption, values), area)) in panels.iter().zip(areas.iter()).enumerate() {
            let (lo, hi) = if k == 0 {
                range_of(values)
            } else {
                (0.0, range_of(values).1)
            };
            let caption = if k == 2 {
                format!("{caption} (moving average over {} vertices)", p.window)
            } else {
                caption.to_string()
            };
            let mut chart = ChartBuilder::on(area)
                .caption(caption, caption_style.clone())
                .margin(8)
                .margin_right(24)
                .x_label_area_size(if k == 2 { 42 } else { 24 })
                .y_label_area_size(80)
                .build_cartesian_2d(x_range.clone(), lo..hi)
                .map_err(err)?;
            let mut mesh = chart.configure_mesh();
            let span = hi - lo;
            let y_label = move |v: &f64| tick_label(*v, span);
            mesh.light_line_style(RGBColor(235, 235, 235))
                .y_label_formatter(&y_label)
                .x_label_formatter(&|x| format!("{}", *x as i64))
                .label_style(label_style.clone())
                .y_labels(6)
                .x_labels(10);
            if k == 2 {
                mesh.x_desc("vertex rank in increasing Fiedler value");
            }
            mesh.draw().map_err(err)?;
            // Cut positions across every panel.
            for &c in &cuts {
                chart
                    .draw_series(LineSeries::new([(c, lo), (c, hi)], CUT.stroke_width(1)))
                    .map_err(err)?;
            }
            match k {
                0 => {
                    for (a, b, label) in bands(run, vertex_labels) {
                        let colour = rgb(palette::colour(label));
                        chart
                            .draw_series(LineSeries::new(
                                (a..b).map(|i| (i as f64, p.sorted[i])),
                                colour.stroke_width(2),
                            ))
                            .map_err(err)?;
                    }
                    for &t in &run.cuts.thresholds {
                        chart
                            .draw_series(DashedLineSeries::new(
                                [(x_range.start, t), (x_range.end, t)],
                                8,
                                6,
                                RGBColor(90, 90, 90).stroke_width(1),
                            ))
                            .map_err(err)?;
                    }
                }
                1 => {
                    chart
                        .draw_series(LineSeries::new(
                            values.iter().enumerate().map(|(i, v)| (i as f64, *v)),
                            RGBColor(70, 110, 170).stroke_width(1),
                        ))
                        .map_err(err)?;
                }
                _ => {
                    chart
                        .draw_series(LineSeries::new(
                            values.iter().enumerate().map(|(i, v)| (i as f64, *v)),
                            BLACK.stroke_width(2),
                        ))
                        .map_err(err)?;
                    chart
                        .draw_series(run.cuts.positions.iter().map(|&i| {
                            let i = i.min(n - 1);
                            Circle::new((i as f64, p.filtered[i]), 6, CUT.filled())
                        }))
                        .map_err(err)?;
                }
            }
        }
        root.present().map_err(err)?;
    }
    Ok(image)
}
