//! Line charts as SVG and PNG (plotters). The PNG needs no system library: its text is drawn
//! with DejaVu Sans, embedded in the binary (`assets/`, with its licence).

use crate::files::write_atomic;
use crate::Error;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded font is valid; if registering ever failed, text would be missing from
        // the PNG only.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// One line of a chart.
pub struct Series {
    /// Legend text.
    pub name: String,
    /// `(x, y)` points in order.
    pub points: Vec<(f64, f64)>,
    /// Colour index into the palette.
    pub color: usize,
    /// Draw thick (a summary) or thin (raw data).
    pub thick: bool,
    /// Optional band `(x, lo, hi)` drawn shaded behind the line (confidence intervals).
    pub band: Vec<(f64, f64, f64)>,
    /// Draw dashed.
    pub dashed: bool,
}

impl Series {
    /// A plain line.
    pub fn line(name: &str, points: Vec<(f64, f64)>, color: usize, thick: bool) -> Self {
        Series {
            name: name.to_string(),
            points,
            color,
            thick,
            band: Vec::new(),
            dashed: false,
        }
    }

    /// The same line, dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
}

/// A chart: title, axis labels, lines, vertical marks `(x, label)`.
pub struct Chart {
    /// Title on top.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Vertical marks.
    pub marks: Vec<(f64, String)>,
    /// Logarithmic x axis.
    pub log_x: bool,
}

/// Matplotlib's `tab10`: blue, orange, green, red, purple, brown, pink, grey, olive, cyan.
const PALETTE: [RGBColor; 10] = [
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

/// Tick labels: integers without a decimal point, others with up to 3 decimals.
fn tick(v: &f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{:.0}", v)
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

const SIZE: (u32, u32) = (1120, 540);
/// Width of the legend panel to the right of the plot (so that no legend covers data).
const LEGEND_W: u32 = 250;
/// Series with at most this many points get a marker at each.
const MARKERS_UP_TO: usize = 25;

fn bounds(chart: &Chart) -> (f64, f64, f64, f64) {
    let pts = chart.series.iter().flat_map(|s| {
        s.points
            .iter()
            .copied()
            .chain(s.band.iter().flat_map(|&(x, lo, hi)| [(x, lo), (x, hi)]))
    });
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in pts.filter(|(x, y)| x.is_finite() && y.is_finite()) {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !x0.is_finite() {
        return (0.0, 1.0, 0.0, 1.0);
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    y0 = y0.min(0.0);
    if y1 <= y0 {
        y1 = y0 + 1.0;
    }
    (x0, x1, y0, y1 + 0.05 * (y1 - y0))
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    chart: &Chart,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (plot, legend) = root.split_horizontally(SIZE.0 - LEGEND_W);
    draw_legend(&legend, chart).map_err(e)?;
    let (x0, x1, y0, y1) = bounds(chart);
    let mut builder = ChartBuilder::on(&plot);
    builder
        .caption(&chart.title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(60);
    macro_rules! body {
        ($ctx:expr) => {{
            let mut ctx = $ctx;
            ctx.configure_mesh()
                .x_desc(chart.x_label.as_str())
                .y_desc(chart.y_label.as_str())
                .label_style(("sans-serif", 15))
                .x_label_formatter(&tick)
                .y_label_formatter(&tick)
                .draw()
                .map_err(e)?;
            for s in &chart.series {
                let color = PALETTE[s.color % PALETTE.len()];
                if !s.band.is_empty() {
                    let mut poly: Vec<(f64, f64)> =
                        s.band.iter().map(|&(x, lo, _)| (x, lo)).collect();
                    poly.extend(s.band.iter().rev().map(|&(x, _, hi)| (x, hi)));
                    ctx.draw_series(std::iter::once(Polygon::new(poly, color.mix(0.2).filled())))
                        .map_err(e)?;
                }
                let style = if s.thick {
                    color.stroke_width(3)
                } else {
                    color.mix(0.55).stroke_width(1)
                };
                let drawn = if s.dashed {
                    ctx.draw_series(DashedLineSeries::new(s.points.iter().copied(), 8, 5, style))
                } else {
                    ctx.draw_series(LineSeries::new(s.points.iter().copied(), style))
                };
                drawn.map_err(e)?;
                if s.points.len() <= MARKERS_UP_TO {
                    let marker = if s.thick {
                        color.filled()
                    } else {
                        color.mix(0.8).filled()
                    };
                    ctx.draw_series(
                        s.points
                            .iter()
                            .map(|&p| Circle::new(p, if s.thick { 4 } else { 3 }, marker)),
                    )
                    .map_err(e)?;
                }
            }
            for (x, _) in &chart.marks {
                ctx.draw_series(DashedLineSeries::new(
                    vec![(*x, y0), (*x, y1)],
                    6,
                    4,
                    BLACK.mix(0.6).stroke_width(1),
                ))
                .map_err(e)?;
            }
        }};
    }
    if chart.log_x && x0 > 0.0 {
        body!(builder
            .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
            .map_err(e)?);
    } else {
        body!(builder.build_cartesian_2d(x0..x1, y0..y1).map_err(e)?);
    }
    root.present().map_err(e)?;
    Ok(())
}

/// The legend, in its own panel: one swatch per series drawn as its line is (colour, width,
/// dashes, markers), then the vertical marks.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    chart: &Chart,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let font = ("sans-serif", 14).into_font().color(&BLACK);
    let (x, mut y) = (8i32, 56i32);
    let row = 20i32;
    let swatch = |area: &DrawingArea<DB, _>, y: i32, color: RGBColor, thick: bool, dashed: bool| {
        let style = if thick {
            color.stroke_width(3)
        } else {
            color.mix(0.55).stroke_width(1)
        };
        let segments: Vec<(i32, i32)> = if dashed {
            vec![(x, x + 8), (x + 13, x + 21), (x + 26, x + 30)]
        } else {
            vec![(x, x + 30)]
        };
        for (a, b) in segments {
            area.draw(&PathElement::new(vec![(a, y), (b, y)], style))?;
        }
        Ok(())
    };
    for s in &chart.series {
        let color = PALETTE[s.color % PALETTE.len()];
        swatch(area, y, color, s.thick, s.dashed)?;
        if s.points.len() <= MARKERS_UP_TO {
            area.draw(&Circle::new((x + 15, y), 3, color.filled()))?;
        }
        area.draw(&Text::new(s.name.clone(), (x + 38, y - 8), font.clone()))?;
        y += row;
    }
    for (_, label) in &chart.marks {
        swatch(area, y, RGBColor(90, 90, 90), false, true)?;
        area.draw(&Text::new(label.clone(), (x + 38, y - 8), font.clone()))?;
        y += row;
    }
    Ok(())
}

/// `<stem><ext>`: the extension appended, not replacing a dot in the stem (`fig4.1` → `fig4.1.svg`).
fn with_suffix(stem: &Path, ext: &str) -> std::path::PathBuf {
    let mut s = stem.as_os_str().to_owned();
    s.push(ext);
    s.into()
}

/// Writes `<stem>.svg` and `<stem>.png` atomically.
pub fn write_chart(stem: &Path, chart: &Chart) -> Result<(), Error> {
    register_font();
    let mut svg = String::new();
    draw(
        SVGBackend::with_string(&mut svg, SIZE).into_drawing_area(),
        chart,
    )
    .map_err(|e| Error::Draw(format!("drawing {}.svg: {e}", stem.display())))?;
    write_atomic(&with_suffix(stem, ".svg"), svg.as_bytes())?;
    let mut rgb = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    draw(
        BitMapBackend::with_buffer(&mut rgb, SIZE).into_drawing_area(),
        chart,
    )
    .map_err(|e| Error::Draw(format!("drawing {}.png: {e}", stem.display())))?;
    write_atomic(
        &with_suffix(stem, ".png"),
        &encode_png(&rgb, SIZE.0, SIZE.1)?,
    )?;
    Ok(())
}

/// RGB8 pixels as PNG bytes.
pub fn encode_png(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>, Error> {
    let draw = |e: png::EncodingError| Error::Draw(format!("encoding a PNG: {e}"));
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(draw)?;
        w.write_image_data(rgb).map_err(draw)?;
    }
    Ok(out)
}

/// The two lines of a training curve at `xs`: hits per episode, thin, and their moving
/// average `ma` (named `ma_name`), thick.
pub fn hits_lines(xs: &[f64], hits: &[f64], ma: &[f64], ma_name: &str) -> Vec<Series> {
    let at = |ys: &[f64]| xs.iter().copied().zip(ys.iter().copied()).collect();
    vec![
        Series::line("hits per episode", at(hits), 0, false),
        Series::line(ma_name, at(ma), 1, true),
    ]
}

/// Moving average over the last `window` points (fewer at the start).
pub fn moving_average(ys: &[f64], window: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(ys.len());
    let mut sum = 0.0;
    for (i, y) in ys.iter().enumerate() {
        sum += y;
        if i >= window {
            sum -= ys[i - window];
        }
        out.push(sum / (i + 1).min(window) as f64);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moving_average_of_a_ramp() {
        assert_eq!(
            moving_average(&[1.0, 2.0, 3.0, 4.0], 2),
            vec![1.0, 1.5, 2.5, 3.5]
        );
    }

    #[test]
    fn writes_svg_and_png() {
        let dir = std::env::temp_dir().join(format!("pongsearch-plot-{}", std::process::id()));
        let chart = Chart {
            title: "test".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![Series::line("a", vec![(0.0, 1.0), (1.0, 3.0)], 0, true)],
            marks: vec![(0.5, "mark".into())],
            log_x: false,
        };
        write_chart(&dir.join("c.1"), &chart).unwrap();
        let svg = std::fs::read_to_string(dir.join("c.1.svg")).unwrap();
        assert!(svg.contains("<svg") && svg.contains("test"));
        let png = std::fs::read(dir.join("c.1.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let _ = std::fs::remove_dir_all(dir);
    }
}
