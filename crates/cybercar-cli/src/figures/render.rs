//! Drawing a [`Figure`] into a PNG with plotters: one chart per panel, stacked vertically, with
//! axis titles carrying units and a legend. Text uses the embedded DejaVu Sans (no system fonts).

use std::io::BufWriter;
use std::path::Path;
use std::sync::Once;

use image::ImageEncoder;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::{Figure, FigureError, Panel, SeriesKind};
use crate::output::AtomicFile;

/// The family name the embedded font is registered under.
const FONT: &str = "sans-serif";

static FONT_ONCE: Once = Once::new();

fn register_font() -> Result<(), FigureError> {
    use std::sync::atomic::{AtomicBool, Ordering};
    static OK: AtomicBool = AtomicBool::new(false);
    FONT_ONCE.call_once(|| {
        let ok = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .is_ok()
            && plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).is_ok();
        OK.store(ok, Ordering::SeqCst);
    });
    if OK.load(Ordering::SeqCst) {
        Ok(())
    } else {
        Err(FigureError::Font)
    }
}

fn draw_err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Draw(e.to_string())
}

/// Colours of the series: desired in blue (dashed), real in red, others from a palette.
fn colour(kind: SeriesKind) -> RGBColor {
    const OTHERS: [RGBColor; 5] = [
        RGBColor(0, 140, 70),
        RGBColor(150, 60, 200),
        RGBColor(230, 130, 0),
        RGBColor(0, 150, 170),
        RGBColor(120, 120, 120),
    ];
    match kind {
        SeriesKind::Desired => RGBColor(20, 70, 200),
        SeriesKind::Real => RGBColor(210, 30, 30),
        SeriesKind::Other(i) => OTHERS[i % OTHERS.len()],
    }
}

/// (min, max) of the panel's data with 5 % padding; a flat signal gets a unit-wide range.
fn ranges(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let mut xr = (f64::INFINITY, f64::NEG_INFINITY);
    let mut yr = (f64::INFINITY, f64::NEG_INFINITY);
    let points = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .chain(panel.markers.iter().map(|m| (m.0, m.1)));
    for (x, y) in points {
        xr = (xr.0.min(x), xr.1.max(x));
        yr = (yr.0.min(y), yr.1.max(y));
    }
    let pad = |(lo, hi): (f64, f64)| {
        if !lo.is_finite() || !hi.is_finite() {
            (0.0, 1.0)
        } else if hi - lo < 1e-12 {
            (lo - 0.5, hi + 0.5)
        } else {
            let m = 0.05 * (hi - lo);
            (lo - m, hi + m)
        }
    };
    (pad(xr), pad(yr))
}

/// Widens one range so that one metre takes the same pixels on both axes.
fn equalise(
    (xr, yr): ((f64, f64), (f64, f64)),
    (w_px, h_px): (f64, f64),
) -> ((f64, f64), (f64, f64)) {
    let (dx, dy) = (xr.1 - xr.0, yr.1 - yr.0);
    let (sx, sy) = (dx / w_px, dy / h_px);
    if sx > sy {
        let extra = 0.5 * (sx * h_px - dy);
        (xr, (yr.0 - extra, yr.1 + extra))
    } else {
        let extra = 0.5 * (sy * w_px - dx);
        ((xr.0 - extra, xr.1 + extra), yr)
    }
}

const X_LABEL_AREA: u32 = 50;
const Y_LABEL_AREA: u32 = 80;
const MARGIN: u32 = 15;
const CAPTION: u32 = 30;

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
) -> Result<(), FigureError> {
    let (w, h) = area.dim_in_pixel();
    let mut r = ranges(panel);
    if panel.equal_axes {
        let plot_w = w.saturating_sub(Y_LABEL_AREA + 2 * MARGIN).max(1) as f64;
        let plot_h = h.saturating_sub(X_LABEL_AREA + CAPTION + 2 * MARGIN).max(1) as f64;
        r = equalise(r, (plot_w, plot_h));
    }
    let ((x0, x1), (y0, y1)) = r;
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT, 20))
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(&panel.x_desc)
        .y_desc(&panel.y_desc)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(draw_err)?;
    // Commands and other signals first, then real, then desired (dashed) on top, so the
    // reference stays visible where the lines coincide.
    let mut order: Vec<&super::Series> = panel.series.iter().collect();
    order.sort_by_key(|s| match s.kind {
        SeriesKind::Other(_) => 0,
        SeriesKind::Real => 1,
        SeriesKind::Desired => 2,
    });
    for s in order {
        let c = colour(s.kind);
        // Time series are drawn 1 px wide: plotters joins wider polylines with mitres, which
        // turn every reversal of a chattering signal into a long spike. Smooth x-y paths get 2 px.
        // The reference (desired) is smooth: 2 px dashes keep it visible over the real line.
        let wide = panel.equal_axes || s.kind == SeriesKind::Desired;
        let style = c.stroke_width(if wide { 2 } else { 1 });
        if s.kind == SeriesKind::Desired {
            chart
                .draw_series(DashedLineSeries::new(
                    s.points.iter().copied(),
                    10,
                    6,
                    style,
                ))
                .map_err(draw_err)?
                .label(&s.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
        } else {
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), style))
                .map_err(draw_err)?
                .label(&s.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
        }
    }
    if !panel.markers.is_empty() {
        let marker = RGBColor(0, 0, 0);
        chart
            .draw_series(
                panel
                    .markers
                    .iter()
                    .map(|(x, y, _)| Circle::new((*x, *y), 5, marker.filled())),
            )
            .map_err(draw_err)?
            .label("waypoints")
            .legend(move |(x, y)| Circle::new((x + 12, y), 5, marker.filled()));
        chart
            .draw_series(panel.markers.iter().map(|(x, y, name)| {
                // A pixel offset beside the marker, so the label never covers it.
                EmptyElement::at((*x, *y))
                    + Text::new(
                        name.clone(),
                        (7, -20),
                        (FONT, 16).into_font().color(&marker),
                    )
            }))
            .map_err(draw_err)?;
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(draw_err)?;
    Ok(())
}

/// Renders `figure` at `size` (width, height in px) into an RGB buffer.
pub fn render_rgb(figure: &Figure, size: (u32, u32)) -> Result<Vec<u8>, FigureError> {
    register_font()?;
    let mut buf = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let body = root
            .titled(&figure.title, (FONT, 26).into_font().style(FontStyle::Bold))
            .map_err(draw_err)?;
        let areas = body.split_evenly((figure.panels.len().max(1), 1));
        for (area, panel) in areas.iter().zip(&figure.panels) {
            draw_panel(area, panel)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(buf)
}

/// Renders `figure` into a temporary file beside `path`, not yet committed: dropping it removes it.
pub fn render_png_file(
    figure: &Figure,
    path: &Path,
    size: (u32, u32),
) -> Result<AtomicFile, FigureError> {
    let rgb = render_rgb(figure, size)?;
    let file = AtomicFile::create(path)?;
    {
        let mut w = BufWriter::new(file.file());
        image::codecs::png::PngEncoder::new(&mut w)
            .write_image(&rgb, size.0, size.1, image::ColorType::Rgb8)
            .map_err(|e| FigureError::Encode(e.to_string()))?;
        std::io::Write::flush(&mut w).map_err(|e| FigureError::Encode(e.to_string()))?;
    }
    Ok(file)
}
