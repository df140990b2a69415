//! Reusable plots: figures of one or more panels, each with line and scatter series, rendered
//! in memory to SVG text or PNG bytes (the caller writes them atomically).
//!
//! A [`Figure`] is plain data: panels in a grid, each [`Panel`] with axis labels, optional
//! fixed ranges, a linear or logarithmic y axis, an optional equal aspect (orbits) and its
//! [`Series`]. Campbell diagrams, frequency responses and orbits are built from it; later
//! FFT spectra and Poincare maps are too (a spectrum is a line series on a log axis, a Poincare
//! map a scatter series).
//!
//! Text uses the DejaVu Sans font embedded in the binary (`assets/fonts/DejaVuSans.ttf`) and
//! registered with plotters' `ab_glyph` backend, so no system font is needed.

use plotters::coord::Shift;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::sync::Once;
use whirl_core::{Error, Result};

/// The embedded font.
const FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
/// The family name plotters looks the font up by.
const FAMILY: &str = "sans-serif";

static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // The bytes are a valid TrueType font shipped with the crate; a failure would only
        // leave text out, so it is not fatal.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
        let _ = plotters::style::register_font(FAMILY, FontStyle::Bold, FONT);
    });
}

/// Ten distinguishable colours (matplotlib's "tab10").
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The `i`-th palette colour (cycling).
pub fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// How the points of a series are joined.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Line {
    /// Not joined (a scatter series).
    None,
    Solid,
    Dashed,
    /// Short dashes, for a third series style.
    Dotted,
}

/// The marker drawn at each point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Marker {
    None,
    /// Filled circle.
    Circle,
    /// Open circle.
    Ring,
    /// Diagonal cross.
    Cross,
    /// Filled triangle.
    Triangle,
    /// Filled square.
    Square,
}

/// One data series of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text; `None` keeps the series out of the legend.
    pub label: Option<String>,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub line: Line,
    /// Line width in pixels.
    pub width: u32,
    pub marker: Marker,
    /// Marker size in pixels.
    pub marker_size: u32,
}

impl Series {
    /// A solid line.
    pub fn line(
        label: impl Into<Option<String>>,
        points: Vec<(f64, f64)>,
        color: RGBColor,
    ) -> Self {
        Series {
            label: label.into(),
            points,
            color,
            line: Line::Solid,
            width: 2,
            marker: Marker::None,
            marker_size: 4,
        }
    }

    /// Markers only.
    pub fn scatter(
        label: impl Into<Option<String>>,
        points: Vec<(f64, f64)>,
        color: RGBColor,
        marker: Marker,
    ) -> Self {
        Series {
            label: label.into(),
            points,
            color,
            line: Line::None,
            width: 2,
            marker,
            marker_size: 5,
        }
    }

    /// The same series dashed.
    pub fn dashed(mut self) -> Self {
        self.line = Line::Dashed;
        self
    }

    /// The same series with another line width.
    pub fn width(mut self, width: u32) -> Self {
        self.width = width;
        self
    }

    /// The `i`-th of three line styles (solid, dashed, dotted), so that curves drawn over one
    /// another stay apart.
    pub fn dash_index(mut self, i: usize) -> Self {
        if self.line != Line::None {
            self.line = [Line::Solid, Line::Dashed, Line::Dotted][i % 3];
        }
        self
    }
}

/// A text label at a data point (a peak's frequency, a bifurcation's kind), drawn just above
/// and right of it.
#[derive(Clone, Debug)]
pub struct Annotation {
    pub at: (f64, f64),
    pub text: String,
    pub color: RGBColor,
    /// The text's top-left corner relative to the point, pixels (default `(5, -18)`: above
    /// right).
    pub offset: (i32, i32),
}

impl Annotation {
    pub fn new(at: (f64, f64), text: impl Into<String>, color: RGBColor) -> Self {
        Annotation {
            at,
            text: text.into(),
            color,
            offset: (5, -18),
        }
    }

    /// The same label below right of the point (for a neighbour's label above).
    pub fn below(mut self) -> Self {
        self.offset = (7, 2);
        self
    }
}

/// An arrow from `from` to `to` (data coordinates), its head at `to` (a whirl direction).
#[derive(Clone, Debug)]
pub struct Arrow {
    pub from: (f64, f64),
    pub to: (f64, f64),
    pub color: RGBColor,
}

/// An x range shaded over the panel's height (an unstable range), with an optional legend
/// text.
#[derive(Clone, Debug)]
pub struct Span {
    pub x: (f64, f64),
    pub color: RGBColor,
    pub label: Option<String>,
}

/// Where a panel's legend goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Legend {
    Hidden,
    /// To the right of the plotting area, outside the data (for many series).
    Outside,
    UpperLeft,
    UpperRight,
    LowerLeft,
    LowerRight,
}

/// One chart: axes, labels and series.
#[derive(Clone, Debug)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Fixed x range; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; `None` fits the data.
    pub y_range: Option<(f64, f64)>,
    /// Logarithmic y axis (points with y <= 0 are left out).
    pub log_y: bool,
    /// Logarithmic x axis (points with x <= 0 are left out).
    pub log_x: bool,
    /// Same scale on both axes (orbits): the ranges are widened to match the pixel aspect.
    pub equal_aspect: bool,
    pub legend: Legend,
    pub series: Vec<Series>,
    /// Text labels at data points, drawn over the series.
    pub annotations: Vec<Annotation>,
    /// Arrows, drawn over the series.
    pub arrows: Vec<Arrow>,
    /// Shaded x ranges, drawn under the series.
    pub spans: Vec<Span>,
}

impl Panel {
    /// An empty panel with linear axes and the legend at the upper right.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_range: None,
            y_range: None,
            log_y: false,
            log_x: false,
            equal_aspect: false,
            legend: Legend::UpperRight,
            series: Vec::new(),
            annotations: Vec::new(),
            arrows: Vec::new(),
            spans: Vec::new(),
        }
    }
}

/// Panels in a grid of `rows x cols`, each `panel_size` pixels, with an optional title.
#[derive(Clone, Debug)]
pub struct Figure {
    pub title: Option<String>,
    pub rows: usize,
    pub cols: usize,
    /// Pixels (width, height) per panel.
    pub panel_size: (u32, u32),
    pub panels: Vec<Panel>,
}

impl Figure {
    /// One panel.
    pub fn single(panel: Panel, size: (u32, u32)) -> Self {
        Figure {
            title: None,
            rows: 1,
            cols: 1,
            panel_size: size,
            panels: vec![panel],
        }
    }

    /// Panels stacked in one column.
    pub fn column(title: Option<String>, panels: Vec<Panel>, panel_size: (u32, u32)) -> Self {
        Figure {
            title,
            rows: panels.len().max(1),
            cols: 1,
            panel_size,
            panels,
        }
    }

    fn size(&self) -> (u32, u32) {
        let title_h = if self.title.is_some() {
            TITLE_HEIGHT
        } else {
            0
        };
        (
            self.panel_size.0 * self.cols as u32,
            self.panel_size.1 * self.rows as u32 + title_h,
        )
    }
}

const TITLE_HEIGHT: u32 = 40;
/// Pixels kept right of the plotting area for [`Legend::Outside`].
const OUTSIDE_LEGEND_WIDTH: u32 = 150;

/// The figure as SVG text.
pub fn render_svg(figure: &Figure) -> Result<String> {
    register_font();
    let mut s = String::new();
    let axes;
    {
        let root = SVGBackend::with_string(&mut s, figure.size()).into_drawing_area();
        axes = draw_figure(&root, figure, false)?;
        root.present().map_err(plot_error)?;
    }
    Ok(with_axes(s, &axes))
}

/// Where a panel's data went in the picture: its plotting area in pixels and the data ranges
/// mapped onto it, so that a reader of the SVG (the HTML report's hover readout,
/// src/report.rs) can turn a pixel back into data (`x = x0 + (px - left) / (right - left) *
/// (x1 - x0)`, in log10 on a log axis; y from the bottom).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PanelAxes {
    /// Plotting area, pixels: `[left, top, right, bottom]`.
    pub px: [i32; 4],
    /// Data x range `[x0, x1]` from left to right.
    pub x: [f64; 2],
    /// Data y range `[y0, y1]` from bottom to top.
    pub y: [f64; 2],
    pub log_x: bool,
    pub log_y: bool,
    pub x_label: String,
    pub y_label: String,
}

/// The name of the root `<svg>` attribute that holds the panels' [`PanelAxes`] as JSON.
pub const AXES_ATTRIBUTE: &str = "data-whirl-axes";

/// `svg` with its panels' axes in the root element's [`AXES_ATTRIBUTE`] (JSON, XML-escaped).
fn with_axes(svg: String, axes: &[PanelAxes]) -> String {
    let Some(at) = svg.find("<svg ").map(|i| i + 5) else {
        return svg;
    };
    let json = serde_json::to_string(axes).unwrap_or_else(|_| "[]".into());
    let escaped = json
        .replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    format!(
        "{}{AXES_ATTRIBUTE}=\"{escaped}\" {}",
        &svg[..at],
        &svg[at..]
    )
}

/// The figure as PNG bytes.
pub fn render_png(figure: &Figure) -> Result<Vec<u8>> {
    register_font();
    let (w, h) = figure.size();
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        draw_figure(&root, figure, true)?;
        root.present().map_err(plot_error)?;
    }
    let mut png = Vec::new();
    {
        use image::ImageEncoder;
        image::codecs::png::PngEncoder::new(&mut png)
            .write_image(&rgb, w, h, image::ColorType::Rgb8)
            .map_err(|e| Error::numerical("plot", format!("PNG encoding failed: {e}")))?;
    }
    Ok(png)
}

fn plot_error<E: std::fmt::Debug>(e: E) -> Error {
    Error::numerical("plot", format!("drawing failed: {e:?}"))
}

/// `raster`: the target is a bitmap (thick lines are drawn as offset 1-pixel lines, which the
/// bitmap rasterizer renders without the gaps its thin polygons leave on steep segments).
fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &Figure,
    raster: bool,
) -> Result<Vec<PanelAxes>> {
    root.fill(&WHITE).map_err(plot_error)?;
    let area = match &figure.title {
        Some(t) => root
            .titled(t, (FAMILY, 24).into_font())
            .map_err(plot_error)?,
        None => root.clone(),
    };
    let cells = area.split_evenly((figure.rows.max(1), figure.cols.max(1)));
    let mut axes = Vec::with_capacity(figure.panels.len());
    for (panel, cell) in figure.panels.iter().zip(cells.iter()) {
        axes.push(draw_panel(cell, panel, raster)?);
    }
    Ok(axes)
}

/// Data bounds of a panel's series (finite points; y > 0 for a log axis).
fn bounds(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let mut xr = (f64::INFINITY, f64::NEG_INFINITY);
    let mut yr = (f64::INFINITY, f64::NEG_INFINITY);
    for s in &panel.series {
        for &(x, y) in &s.points {
            if !(x.is_finite() && y.is_finite())
                || (panel.log_y && y <= 0.0)
                || (panel.log_x && x <= 0.0)
            {
                continue;
            }
            xr = (xr.0.min(x), xr.1.max(x));
            yr = (yr.0.min(y), yr.1.max(y));
        }
    }
    let fix = |r: (f64, f64), log: bool| -> (f64, f64) {
        if !(r.0.is_finite() && r.1.is_finite()) {
            return if log { (0.1, 10.0) } else { (0.0, 1.0) };
        }
        if r.1 > r.0 {
            r
        } else if log {
            (r.0 / 2.0, r.0 * 2.0)
        } else {
            let d = if r.0 == 0.0 { 1.0 } else { r.0.abs() * 0.1 };
            (r.0 - d, r.0 + d)
        }
    };
    let mut xr = fix(xr, panel.log_x);
    if panel.log_x {
        xr = (xr.0 / 1.5, xr.1 * 1.5);
    }
    let mut yr = fix(yr, panel.log_y);
    if panel.log_y {
        // A decade of headroom is too much; a factor of 2 keeps the peaks off the frame.
        yr = (yr.0 / 2.0, yr.1 * 2.0);
    } else {
        let pad = 0.05 * (yr.1 - yr.0);
        yr = (yr.0 - pad, yr.1 + pad);
    }
    (xr, yr)
}

/// A tick label: plain for moderate magnitudes, `1e-5` style otherwise.
pub fn tick_label(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        let s = format!("{v:.1e}");
        s.replace(".0e", "e")
    }
}

/// A y tick label on an axis spanning `range`: a tick that is zero up to the round-off of the
/// tick arithmetic (`-2.2e-16` on a symmetric axis) reads `0`.
pub fn axis_tick_label(v: f64, range: (f64, f64)) -> String {
    if v.abs() <= 1e-9 * (range.1 - range.0).abs() {
        return "0".into();
    }
    tick_label(v)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    raster: bool,
) -> Result<PanelAxes> {
    let ((mut x0, mut x1), (mut y0, mut y1)) = bounds(panel);
    if let Some(r) = panel.x_range {
        (x0, x1) = r;
    }
    if let Some(r) = panel.y_range {
        (y0, y1) = r;
    }
    let margin = 12;
    let (xl, yl) = (50, 80);
    if panel.equal_aspect && !panel.log_y && !panel.log_x {
        let (w, h) = area.dim_in_pixel();
        let pw = (w as f64 - yl as f64 - 2.0 * margin as f64).max(1.0);
        let ph = (h as f64 - xl as f64 - 2.0 * margin as f64 - 30.0).max(1.0);
        let (sx, sy) = ((x1 - x0) / pw, (y1 - y0) / ph);
        let s = sx.max(sy);
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        (x0, x1) = (cx - s * pw / 2.0, cx + s * pw / 2.0);
        (y0, y1) = (cy - s * ph / 2.0, cy + s * ph / 2.0);
    }
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(&panel.title, (FAMILY, 20).into_font())
        .margin(margin)
        .x_label_area_size(xl)
        .y_label_area_size(yl);
    if panel.legend == Legend::Outside {
        builder.margin_right(OUTSIDE_LEGEND_WIDTH + margin);
    }
    let yr = (y0, y1);
    let (entries, (pxr, pyr)) = match (panel.log_x, panel.log_y) {
        (false, true) => {
            let chart = builder
                .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                .map_err(plot_error)?;
            fill_chart(chart, panel, raster, yr)?
        }
        (false, false) => {
            let chart = builder
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(plot_error)?;
            fill_chart(chart, panel, raster, yr)?
        }
        (true, true) => {
            let chart = builder
                .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(plot_error)?;
            fill_chart(chart, panel, raster, yr)?
        }
        (true, false) => {
            let chart = builder
                .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                .map_err(plot_error)?;
            fill_chart(chart, panel, raster, yr)?
        }
    };
    if panel.legend == Legend::Outside && !entries.is_empty() {
        draw_outside_legend(area, &entries, margin)?;
    }
    Ok(PanelAxes {
        px: [pxr.start, pyr.start, pxr.end, pyr.end],
        x: [x0, x1],
        y: [y0, y1],
        log_x: panel.log_x,
        log_y: panel.log_y,
        x_label: panel.x_label.clone(),
        y_label: panel.y_label.clone(),
    })
}

/// One legend line: its sample glyph and text.
struct LegendEntry {
    label: String,
    glyph: LegendGlyph,
}

/// A legend box in the right margin kept by [`Legend::Outside`], drawn on the panel's area
/// (the chart's own legend would be clipped to the plotting area).
fn draw_outside_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    margin: u32,
) -> Result<()> {
    let (w, _) = area.dim_in_pixel();
    let x0 = w as i32 - OUTSIDE_LEGEND_WIDTH as i32 + 4 - margin as i32 / 2;
    let y0 = 42;
    let row = 19;
    let h = row * entries.len() as i32 + 10;
    area.draw(&Rectangle::new(
        [(x0, y0), (x0 + OUTSIDE_LEGEND_WIDTH as i32 - 8, y0 + h)],
        ShapeStyle::from(&BLACK.mix(0.5)).stroke_width(1),
    ))
    .map_err(plot_error)?;
    for (i, e) in entries.iter().enumerate() {
        let y = y0 + 14 + row * i as i32;
        let g = LegendGlyph {
            at: (x0 + 8, y),
            ..e.glyph
        };
        area.draw(&g).map_err(plot_error)?;
        area.draw(&Text::new(
            e.label.clone(),
            (x0 + 40, y - 8),
            (FAMILY, 15).into_font(),
        ))
        .map_err(plot_error)?;
    }
    Ok(())
}

fn fill_chart<'a, DB, X, Y>(
    mut chart: ChartContext<'a, DB, Cartesian2d<X, Y>>,
    panel: &Panel,
    raster: bool,
    y_range: (f64, f64),
) -> Result<(Vec<LegendEntry>, PixelRange)>
where
    DB: DrawingBackend + 'a,
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>
        + plotters::coord::ranged1d::ValueFormatter<f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>
        + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let pixels = chart.plotting_area().get_pixel_range();
    chart
        .configure_mesh()
        .x_labels(if panel.log_x { 6 } else { 10 })
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| {
            if panel.log_y {
                tick_label(*v)
            } else {
                axis_tick_label(*v, y_range)
            }
        })
        .label_style((FAMILY, 15).into_font())
        .axis_desc_style((FAMILY, 17).into_font())
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .draw()
        .map_err(plot_error)?;
    let log = panel.log_y;
    let mut any_label = false;
    let mut entries = Vec::new();
    for sp in &panel.spans {
        let style = ShapeStyle::from(&sp.color.mix(0.18)).filled();
        let ann = chart
            .draw_series(std::iter::once(Rectangle::new(
                [(sp.x.0, y_range.0), (sp.x.1, y_range.1)],
                style,
            )))
            .map_err(plot_error)?;
        if let Some(label) = &sp.label {
            let c = sp.color;
            ann.label(label.clone()).legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 24, y + 5)], c.mix(0.3).filled())
            });
            entries.push(LegendEntry {
                label: label.clone(),
                glyph: legend_glyph(0, 0, sp.color, 10, Line::Solid, Marker::None),
            });
            any_label = true;
        }
    }
    for s in &panel.series {
        if let Some(label) = &s.label {
            entries.push(LegendEntry {
                label: label.clone(),
                glyph: legend_glyph(0, 0, s.color, s.width, s.line, s.marker),
            });
        }
    }
    for s in &panel.series {
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(x, y)| {
                x.is_finite() && y.is_finite() && (!log || *y > 0.0) && (!panel.log_x || *x > 0.0)
            })
            .collect();
        let style = ShapeStyle::from(&s.color).stroke_width(s.width);
        let color = s.color;
        let width = s.width;
        // The line (or, for scatter series, nothing) carries the legend entry, unless the
        // series is markers only: then the first marker kind does.
        let mut labelled = false;
        match s.line {
            Line::None => {}
            Line::Solid | Line::Dashed | Line::Dotted => {
                let ann = if s.line == Line::Dotted {
                    chart
                        .draw_series(DashedLineSeries::new(pts.clone(), 2, 4, style))
                        .map_err(plot_error)?
                } else if s.line == Line::Solid {
                    chart
                        .draw_series(std::iter::once(Polyline {
                            points: pts.clone(),
                            color,
                            width,
                            raster,
                        }))
                        .map_err(plot_error)?
                } else {
                    chart
                        .draw_series(DashedLineSeries::new(pts.clone(), 8, 5, style))
                        .map_err(plot_error)?
                };
                if let Some(label) = &s.label {
                    let line = s.line;
                    let marker = s.marker;
                    ann.label(label)
                        .legend(move |(x, y)| legend_glyph(x, y, color, width, line, marker));
                    labelled = true;
                    any_label = true;
                }
            }
        }
        if s.marker != Marker::None {
            let size = s.marker_size;
            let filled = ShapeStyle::from(&color).filled();
            let open = ShapeStyle::from(&color).stroke_width(2);
            let ann = match s.marker {
                Marker::Circle => chart
                    .draw_series(pts.iter().map(|p| Circle::new(*p, size, filled)))
                    .map_err(plot_error)?,
                Marker::Ring => chart
                    .draw_series(pts.iter().map(|p| Circle::new(*p, size, open)))
                    .map_err(plot_error)?,
                Marker::Cross => chart
                    .draw_series(pts.iter().map(|p| Cross::new(*p, size, open)))
                    .map_err(plot_error)?,
                Marker::Triangle => chart
                    .draw_series(
                        pts.iter()
                            .map(|p| TriangleMarker::new(*p, size + 1, filled)),
                    )
                    .map_err(plot_error)?,
                Marker::Square => {
                    let h = size as i32;
                    chart
                        .draw_series(pts.iter().map(|p| {
                            EmptyElement::at(*p) + Rectangle::new([(-h, -h), (h, h)], filled)
                        }))
                        .map_err(plot_error)?
                }
                Marker::None => unreachable!("checked above"),
            };
            if !labelled {
                if let Some(label) = &s.label {
                    let marker = s.marker;
                    ann.label(label)
                        .legend(move |(x, y)| legend_glyph(x, y, color, width, Line::None, marker));
                    any_label = true;
                }
            }
        }
    }
    for a in &panel.arrows {
        let (p0, p1) = (chart.backend_coord(&a.from), chart.backend_coord(&a.to));
        let (dx, dy) = ((p1.0 - p0.0) as f64, (p1.1 - p0.1) as f64);
        let len = dx.hypot(dy);
        let style = ShapeStyle::from(&a.color).stroke_width(2);
        chart
            .draw_series(std::iter::once(PathElement::new(vec![a.from, a.to], style)))
            .map_err(plot_error)?;
        if len > 0.0 {
            // A filled head of 16 px along the arrow, 6 px each side.
            let (ux, uy) = (dx / len, dy / len);
            let back = |s: f64| {
                (
                    (-16.0 * ux + s * uy).round() as i32,
                    (-16.0 * uy - s * ux).round() as i32,
                )
            };
            let head = vec![(0, 0), back(6.5), back(-6.5)];
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(a.to) + Polygon::new(head, a.color.filled()),
                ))
                .map_err(plot_error)?;
        }
    }
    for a in &panel.annotations {
        if !(a.at.0.is_finite() && a.at.1.is_finite())
            || (log && a.at.1 <= 0.0)
            || (panel.log_x && a.at.0 <= 0.0)
        {
            continue;
        }
        let font = (FAMILY, 14).into_font().color(&a.color);
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(a.at) + Text::new(a.text.clone(), a.offset, font),
            ))
            .map_err(plot_error)?;
    }
    if any_label && !matches!(panel.legend, Legend::Hidden | Legend::Outside) {
        let pos = match panel.legend {
            Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
            Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
            Legend::LowerRight => SeriesLabelPosition::LowerRight,
            _ => SeriesLabelPosition::UpperRight,
        };
        chart
            .configure_series_labels()
            .position(pos)
            .margin(10)
            .legend_area_size(32)
            .label_font((FAMILY, 15).into_font())
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .draw()
            .map_err(plot_error)?;
    }
    Ok((entries, pixels))
}

/// A plotting area's pixel columns and rows.
type PixelRange = (std::ops::Range<i32>, std::ops::Range<i32>);

/// A polyline drawn in backend pixels: consecutive points in the same pixel column are
/// reduced to their first, lowest, highest and last (peaks survive, files stay small); on a
/// bitmap a thick line is drawn as offset 1-pixel lines.
struct Polyline {
    points: Vec<(f64, f64)>,
    color: RGBColor,
    width: u32,
    raster: bool,
}

impl<'a> PointCollection<'a, (f64, f64)> for &'a Polyline {
    type Point = &'a (f64, f64);
    type IntoIter = &'a [(f64, f64)];
    fn point_iter(self) -> Self::IntoIter {
        &self.points
    }
}

/// Reduces runs of points in one pixel column to first, min, max, last (in order).
fn decimate(px: impl Iterator<Item = (i32, i32)>) -> Vec<(i32, i32)> {
    fn flush(run: &mut Vec<(i32, i32)>, out: &mut Vec<(i32, i32)>) {
        if run.is_empty() {
            return;
        }
        let (mut imin, mut imax) = (0, 0);
        for (i, p) in run.iter().enumerate() {
            if p.1 < run[imin].1 {
                imin = i;
            }
            if p.1 > run[imax].1 {
                imax = i;
            }
        }
        let mut keep = [0, imin, imax, run.len() - 1];
        keep.sort_unstable();
        for (j, &i) in keep.iter().enumerate() {
            if (j == 0 || keep[j - 1] != i) && out.last() != Some(&run[i]) {
                out.push(run[i]);
            }
        }
        run.clear();
    }
    let mut out = Vec::new();
    let mut run: Vec<(i32, i32)> = Vec::new();
    for p in px {
        if run.first().is_some_and(|q| q.0 != p.0) {
            flush(&mut run, &mut out);
        }
        run.push(p);
    }
    flush(&mut run, &mut out);
    out
}

impl<DB: DrawingBackend> Drawable<DB> for Polyline {
    fn draw<I: Iterator<Item = (i32, i32)>>(
        &self,
        pos: I,
        backend: &mut DB,
        _parent_dim: (u32, u32),
    ) -> std::result::Result<(), plotters_backend::DrawingErrorKind<DB::ErrorType>> {
        let px = decimate(pos);
        if px.len() < 2 {
            return Ok(());
        }
        if self.raster && self.width > 1 {
            let thin = ShapeStyle::from(&self.color).stroke_width(1);
            let w = self.width as i32;
            for dx in 0..w {
                for dy in 0..w {
                    if dx != 0 && dy != 0 && dx != dy {
                        continue;
                    }
                    let shifted: Vec<(i32, i32)> =
                        px.iter().map(|(x, y)| (x + dx, y + dy)).collect();
                    backend.draw_path(shifted, &thin)?;
                }
            }
            Ok(())
        } else {
            let style = ShapeStyle::from(&self.color).stroke_width(self.width);
            backend.draw_path(px, &style)
        }
    }
}

/// The legend's sample: a short line (solid or dashed) with the marker in its middle.
fn legend_glyph(
    x: i32,
    y: i32,
    color: RGBColor,
    width: u32,
    line: Line,
    marker: Marker,
) -> LegendGlyph {
    LegendGlyph {
        at: (x, y),
        color,
        width,
        line,
        marker,
    }
}

/// A legend sample drawn directly in backend pixels (one concrete element for every
/// line/marker combination).
#[derive(Clone, Copy)]
struct LegendGlyph {
    at: (i32, i32),
    color: RGBColor,
    width: u32,
    line: Line,
    marker: Marker,
}

impl<'a> PointCollection<'a, (i32, i32)> for &'a LegendGlyph {
    type Point = &'a (i32, i32);
    type IntoIter = std::iter::Once<&'a (i32, i32)>;
    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.at)
    }
}

impl<DB: DrawingBackend> Drawable<DB> for LegendGlyph {
    fn draw<I: Iterator<Item = (i32, i32)>>(
        &self,
        mut pos: I,
        backend: &mut DB,
        _parent_dim: (u32, u32),
    ) -> std::result::Result<(), plotters_backend::DrawingErrorKind<DB::ErrorType>> {
        let Some((x, y)) = pos.next() else {
            return Ok(());
        };
        let stroke = ShapeStyle::from(&self.color).stroke_width(self.width);
        let filled = ShapeStyle::from(&self.color).filled();
        let open = ShapeStyle::from(&self.color).stroke_width(2);
        match self.line {
            Line::None => {}
            Line::Solid => backend.draw_line((x, y), (x + 24, y), &stroke)?,
            Line::Dashed => {
                backend.draw_line((x, y), (x + 9, y), &stroke)?;
                backend.draw_line((x + 15, y), (x + 24, y), &stroke)?;
            }
            Line::Dotted => {
                for k in 0..5 {
                    backend.draw_line((x + 5 * k, y), (x + 5 * k + 2, y), &stroke)?;
                }
            }
        }
        let (mx, my) = (x + 12, y);
        match self.marker {
            Marker::None => {}
            Marker::Circle => backend.draw_circle((mx, my), 5, &filled, true)?,
            Marker::Ring => backend.draw_circle((mx, my), 5, &open, false)?,
            Marker::Cross => {
                backend.draw_line((mx - 4, my - 4), (mx + 4, my + 4), &open)?;
                backend.draw_line((mx - 4, my + 4), (mx + 4, my - 4), &open)?;
            }
            Marker::Triangle => backend.fill_polygon(
                vec![(mx, my - 6), (mx - 6, my + 4), (mx + 6, my + 4)],
                &filled,
            )?,
            Marker::Square => {
                backend.draw_rect((mx - 5, my - 5), (mx + 5, my + 5), &filled, true)?
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn figure() -> Figure {
        let mut p = Panel::new("test", "x (rpm)", "y (Hz)");
        p.series.push(Series::line(
            Some("a".to_string()),
            vec![(0.0, 1.0), (1.0, 2.0), (2.0, 0.5)],
            color(0),
        ));
        p.series.push(Series::scatter(
            Some("b".to_string()),
            vec![(0.5, 1.5)],
            color(1),
            Marker::Cross,
        ));
        p.series
            .push(Series::line(None, vec![(0.0, 0.0), (2.0, 2.0)], BLACK).dashed());
        Figure::single(p, (400, 300))
    }

    #[test]
    fn svg_has_text_and_paths() {
        let svg = render_svg(&figure()).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..50]);
        assert!(svg.contains("\nx (rpm)\n"), "axis label missing");
        assert!(
            svg.contains("\na\n") && svg.contains("\nb\n"),
            "legend labels missing"
        );
        assert!(svg.contains("<polyline"));
    }

    #[test]
    fn svg_records_where_each_panel_maps_its_data() {
        let mut fig = figure();
        fig.panels[0].x_range = Some((0.0, 2.0));
        fig.panels[0].y_range = Some((-1.0, 3.0));
        let svg = render_svg(&fig).unwrap();
        let at = svg.find(AXES_ATTRIBUTE).expect("axes attribute") + AXES_ATTRIBUTE.len() + 2;
        let json = &svg[at..at + svg[at..].find('"').unwrap()].replace("&quot;", "\"");
        let axes: Vec<PanelAxes> = serde_json::from_str(json).unwrap();
        assert_eq!(axes.len(), 1);
        let a = &axes[0];
        assert_eq!((a.x, a.y), ([0.0, 2.0], [-1.0, 3.0]));
        assert_eq!(
            (a.x_label.as_str(), a.y_label.as_str()),
            ("x (rpm)", "y (Hz)")
        );
        // Inside the 400 x 300 picture, left of right and top above bottom, with room for the
        // tick labels (80 px y label area, 50 px x label area).
        let [l, t, r, b] = a.px;
        assert!(
            l >= 80 && r <= 400 && t >= 12 && b <= 300 - 50 && l < r && t < b,
            "{:?}",
            a.px
        );
        // Series "a", (0, 1), (1, 2), (2, 0.5), is drawn where the axes say it is.
        let to_px = |(x, y): (f64, f64)| {
            (
                l as f64 + (x - a.x[0]) / (a.x[1] - a.x[0]) * (r - l) as f64,
                b as f64 - (y - a.y[0]) / (a.y[1] - a.y[0]) * (b - t) as f64,
            )
        };
        let want: Vec<(f64, f64)> = [(0.0, 1.0), (1.0, 2.0), (2.0, 0.5)].map(to_px).to_vec();
        let found = svg.match_indices("points=\"").any(|(k, _)| {
            let v = &svg[k + 8..];
            let pts: Vec<(f64, f64)> = v[..v.find('"').unwrap()]
                .split_whitespace()
                .filter_map(|p| p.split_once(','))
                .map(|(x, y)| (x.parse().unwrap(), y.parse().unwrap()))
                .collect();
            pts.len() == 3
                && pts
                    .iter()
                    .zip(&want)
                    .all(|(p, w)| (p.0 - w.0).abs() <= 1.0 && (p.1 - w.1).abs() <= 1.0)
        });
        assert!(found, "no polyline at {want:?} in {svg}");
    }

    #[test]
    fn png_is_a_png_with_ink() {
        let fig = figure();
        let png = render_png(&fig).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let img = image::load_from_memory(&png);
        // The decoder may be compiled out; the signature check above is the contract.
        if let Ok(img) = img {
            let rgb = img.to_rgb8();
            assert_eq!(rgb.dimensions(), (400, 300));
            let dark = rgb.pixels().filter(|p| p.0.iter().all(|c| *c < 80)).count();
            assert!(
                dark > 200,
                "text and axes should leave dark pixels, got {dark}"
            );
        }
    }

    #[test]
    fn log_axis_drops_non_positive_points() {
        let mut p = Panel::new("log", "f", "A");
        p.log_y = true;
        p.series.push(Series::line(
            None,
            vec![(0.0, 0.0), (1.0, 1e-3), (2.0, 1e2)],
            BLACK,
        ));
        let ((_, _), (y0, y1)) = bounds(&p);
        assert!(
            (y0 - 5e-4).abs() < 1e-12 && (y1 - 2e2).abs() < 1e-9,
            "{y0} {y1}"
        );
        // The log axis renders: a PNG of the requested size.
        let png = render_png(&Figure::single(p, (300, 200))).unwrap();
        let img = image::load_from_memory_with_format(&png, image::ImageFormat::Png).unwrap();
        assert_eq!((img.width(), img.height()), (300, 200));
    }

    #[test]
    fn decimation_keeps_extremes_in_order() {
        let px = [(0, 5), (0, 1), (0, 9), (0, 4), (1, 3), (2, 2), (2, 2)];
        assert_eq!(
            decimate(px.into_iter()),
            vec![(0, 5), (0, 1), (0, 9), (0, 4), (1, 3), (2, 2)]
        );
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(1300.0), "1300");
        assert_eq!(tick_label(0.25), "0.25");
        assert_eq!(tick_label(1e-5), "1e-5");
        assert_eq!(tick_label(2.5e7), "2.5e7");
        assert_eq!(tick_label(0.0), "0");
        // Round-off at zero on a symmetric axis reads 0; a small tick on a small axis does not.
        assert_eq!(axis_tick_label(-2.2e-16, (-1.1, 1.1)), "0");
        assert_eq!(
            axis_tick_label(2e-6, (0.0, 1e-5)),
            "2.0e-6".replace(".0e", "e")
        );
    }
}
