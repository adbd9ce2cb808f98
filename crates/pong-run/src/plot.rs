//! Line charts as SVG and PNG (plotters). The PNG needs no system library: its text is drawn
//! with DejaVu Sans, embedded in the binary (`assets/`, with its licence).

use crate::files::write_atomic;
use crate::Error;
use plotters::coord::combinators::BindKeyPoints;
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
    /// Optional error bars `(x, lo, hi)` (confidence intervals, standard errors) drawn at
    /// their points.
    pub errors: Vec<(f64, f64, f64)>,
    /// The marker shape; `None`: the series' place in the chart picks one, cycled
    /// independently of the colour.
    pub marker: Option<Marker>,
}

/// The shape of a series' markers (drawn on series of at most 25 points, and in the legend).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    /// A filled circle.
    Circle,
    /// A filled triangle, point up.
    Triangle,
    /// A filled square.
    Square,
    /// A diagonal cross (×).
    Cross,
    /// A filled diamond.
    Diamond,
    /// A filled triangle, point down.
    TriangleDown,
    /// An upright cross (+).
    Plus,
}

impl Marker {
    /// Every shape, in the order series take them.
    pub const ALL: [Marker; 7] = [
        Marker::Circle,
        Marker::Triangle,
        Marker::Square,
        Marker::Cross,
        Marker::Diamond,
        Marker::TriangleDown,
        Marker::Plus,
    ];

    /// The shape of the `i`-th series of a chart.
    pub fn nth(i: usize) -> Marker {
        Marker::ALL[i % Marker::ALL.len()]
    }

    /// The shape as pixel offsets around its point, radius `r`: a filled polygon, or (crosses)
    /// strokes.
    fn outline(self, r: i32) -> (bool, Vec<Vec<(i32, i32)>>) {
        let poly = |pts: &[(i32, i32)]| (true, vec![pts.to_vec()]);
        match self {
            Marker::Circle => {
                let pts: Vec<(i32, i32)> = (0..12)
                    .map(|k| {
                        let a = k as f64 * std::f64::consts::TAU / 12.0;
                        (
                            (r as f64 * a.cos()).round() as i32,
                            (r as f64 * a.sin()).round() as i32,
                        )
                    })
                    .collect();
                poly(&pts)
            }
            Marker::Triangle => poly(&[(0, -r - 1), (r + 1, r), (-r - 1, r)]),
            Marker::TriangleDown => poly(&[(0, r + 1), (r + 1, -r), (-r - 1, -r)]),
            Marker::Square => poly(&[(-r, -r), (r, -r), (r, r), (-r, r)]),
            Marker::Diamond => poly(&[(0, -r - 1), (r + 1, 0), (0, r + 1), (-r - 1, 0)]),
            Marker::Cross => (false, vec![vec![(-r, -r), (r, r)], vec![(-r, r), (r, -r)]]),
            Marker::Plus => (
                false,
                vec![vec![(-r - 1, 0), (r + 1, 0)], vec![(0, -r - 1), (0, r + 1)]],
            ),
        }
    }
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
            errors: Vec::new(),
            marker: None,
        }
    }

    /// The same line, dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }

    /// The same line, with error bars `(x, lo, hi)`.
    pub fn with_errors(mut self, errors: Vec<(f64, f64, f64)>) -> Self {
        self.errors = errors;
        self
    }

    /// The same line, with markers of shape `marker`.
    pub fn with_marker(mut self, marker: Marker) -> Self {
        self.marker = Some(marker);
        self
    }

    /// Whether its points get markers.
    fn marked(&self) -> bool {
        self.points.len() <= MARKERS_UP_TO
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
/// Width of the legend panel to the right of the plot (so that no legend covers data), widened
/// up to [`LEGEND_MAX_W`] when its wrapped lines would not fit the height.
const LEGEND_W: u32 = 250;
const LEGEND_MAX_W: u32 = 410;
/// Where legend text starts in the panel (after the swatch), and the margin it keeps on the
/// right.
const LEGEND_TEXT_X: u32 = 46;
const LEGEND_RIGHT: u32 = 10;
/// The legend's first row, the height of a wrapped line and the gap between entries.
const LEGEND_TOP: u32 = 56;
const LEGEND_LINE: u32 = 16;
const LEGEND_GAP: u32 = 5;
/// Legend text size.
const LEGEND_FONT: f64 = 14.0;
/// Series with at most this many points get a marker at each.
const MARKERS_UP_TO: usize = 25;

fn bounds(chart: &Chart) -> (f64, f64, f64, f64) {
    let pts = chart.series.iter().flat_map(|s| {
        s.points
            .iter()
            .copied()
            .chain(s.band.iter().flat_map(|&(x, lo, hi)| [(x, lo), (x, hi)]))
            .chain(s.errors.iter().flat_map(|&(x, lo, hi)| [(x, lo), (x, hi)]))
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

/// `text` in lines of at most `width` pixels as `measure` gives them, broken between words; a
/// word wider than `width` is broken after its commas, colons and semicolons, and a piece still
/// too wide between characters.
pub fn wrap(text: &str, width: u32, measure: &dyn Fn(&str) -> u32) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    // `piece` appended to the line (after `sep`), or starting the next one.
    let put = |lines: &mut Vec<String>, line: &mut String, piece: &str, sep: &str| {
        let joined = if line.is_empty() {
            piece.to_string()
        } else {
            format!("{line}{sep}{piece}")
        };
        if measure(&joined) <= width {
            *line = joined;
            return;
        }
        if !line.is_empty() {
            lines.push(std::mem::take(line));
        }
        for c in piece.chars() {
            let longer = format!("{line}{c}");
            if measure(&longer) > width && !line.is_empty() {
                lines.push(std::mem::replace(line, c.to_string()));
            } else {
                *line = longer;
            }
        }
    };
    for word in text.split_whitespace() {
        let sep = " ";
        let joined = if line.is_empty() {
            word.to_string()
        } else {
            format!("{line}{sep}{word}")
        };
        if measure(&joined) <= width {
            line = joined;
        } else if measure(word) <= width {
            put(&mut lines, &mut line, word, sep);
        } else {
            // Pieces ending at punctuation, the first after a space, the rest glued on.
            let mut first = true;
            for piece in word.split_inclusive([',', ':', ';']) {
                put(&mut lines, &mut line, piece, if first { sep } else { "" });
                first = false;
            }
        }
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    lines
}

/// The legend's layout: the panel's width and each entry's lines, every line fitting the
/// panel (text from [`LEGEND_TEXT_X`] to [`LEGEND_RIGHT`] before its edge). The panel is
/// [`LEGEND_W`] wide unless the wrapped entries would run below `height`; then it widens, up
/// to [`LEGEND_MAX_W`].
pub fn legend_layout(
    names: &[String],
    height: u32,
    measure: &dyn Fn(&str) -> u32,
) -> (u32, Vec<Vec<String>>) {
    let layout = |w: u32| -> Vec<Vec<String>> {
        names
            .iter()
            .map(|n| wrap(n, w - LEGEND_TEXT_X - LEGEND_RIGHT, measure))
            .collect()
    };
    let tall = |entries: &[Vec<String>]| -> u32 {
        LEGEND_TOP
            + entries
                .iter()
                .map(|e| e.len() as u32 * LEGEND_LINE + LEGEND_GAP)
                .sum::<u32>()
    };
    let mut w = LEGEND_W;
    loop {
        let entries = layout(w);
        if tall(&entries) <= height || w >= LEGEND_MAX_W {
            return (w, entries);
        }
        w = (w + 40).min(LEGEND_MAX_W);
    }
}

/// Pixel width of `text` in the legend's font (a conservative estimate if the font cannot
/// measure it).
fn legend_text_width(text: &str) -> u32 {
    ("sans-serif", LEGEND_FONT)
        .into_font()
        .box_size(text)
        .map(|(w, _)| w)
        .unwrap_or_else(|_| 9 * text.chars().count() as u32)
}

/// Tick labels of a logarithmic axis from `x0` to `x1` drawn over `px` pixels: the powers of
/// ten in range with their 2· and 5· multiples (or all of 1·…9·) where those labels fit
/// without touching, else the powers of ten alone, else every other or every third of them.
pub fn log_ticks(x0: f64, x1: f64, px: u32) -> Vec<f64> {
    if !(x0 > 0.0 && x1 > x0) {
        return Vec::new();
    }
    let (lo, hi) = (x0.log10(), x1.log10());
    let per_decade = px as f64 / (hi - lo).max(1e-9);
    let candidates = |mantissas: &[f64], every: i32| -> Vec<f64> {
        let mut out = Vec::new();
        for e in (lo.floor() as i32 - 1)..=(hi.ceil() as i32) {
            if e.rem_euclid(every) != 0 {
                continue;
            }
            for m in mantissas {
                let v = m * 10f64.powi(e);
                if v >= x0 * (1.0 - 1e-9) && v <= x1 * (1.0 + 1e-9) {
                    out.push(v);
                }
            }
        }
        out
    };
    // A label is about 9 px a character at the axis's size, and wants 12 px of room.
    let width = |v: f64| 9.0 * tick(&v).chars().count() as f64 + 12.0;
    let fits = |ts: &[f64]| {
        ts.windows(2).all(|w| {
            (w[1].log10() - w[0].log10()) * per_decade >= (width(w[0]) + width(w[1])) / 2.0
        })
    };
    let all: Vec<f64> = (1..=9).map(f64::from).collect();
    let choices: [(&[f64], i32); 5] = [
        (&all, 1),
        (&[1.0, 2.0, 5.0], 1),
        (&[1.0], 1),
        (&[1.0], 2),
        (&[1.0], 3),
    ];
    let mut last = Vec::new();
    for (mantissas, every) in choices {
        let ts = candidates(mantissas, every);
        if fits(&ts) && ts.len() >= 2 {
            return ts;
        }
        if ts.len() >= 2 {
            last = ts;
        }
    }
    if last.is_empty() {
        // Too narrow for two round values: its ends, to 3 significant digits, inside it.
        let round = |v: f64, up: bool| {
            let unit = 10f64.powi(v.log10().floor() as i32 - 2);
            let k = v / unit;
            unit * if up {
                (k - 1e-9).ceil()
            } else {
                (k + 1e-9).floor()
            }
        };
        return vec![round(x0, true), round(x1, false)];
    }
    last
}

/// The light grid lines of a logarithmic axis: every 1·…9· multiple of a power of ten in range
/// that is not a labelled tick.
fn log_light(x0: f64, x1: f64, ticks: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    if !(x0 > 0.0 && x1 > x0) {
        return out;
    }
    for e in (x0.log10().floor() as i32)..=(x1.log10().ceil() as i32) {
        for m in 1..=9 {
            let v = f64::from(m) * 10f64.powi(e);
            let labelled = ticks.iter().any(|t| (t - v).abs() <= 1e-9 * v);
            if v >= x0 && v <= x1 && !labelled {
                out.push(v);
            }
        }
    }
    out
}

/// The largest caption size, from 22 down to 12, at which `title` fits `width` pixels.
fn caption_size(title: &str, width: u32) -> f64 {
    let mut size = 22.0;
    while size > 12.0 {
        let w = ("sans-serif", size)
            .into_font()
            .box_size(title)
            .map_or(0, |(w, _)| w);
        if w <= width {
            break;
        }
        size -= 1.0;
    }
    size
}

/// Draws the marker `shape` of radius `r` (pixels) at the point `at` of `area`, in `color`.
fn draw_marker<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(
    area: &DrawingArea<DB, CT>,
    at: CT::From,
    shape: Marker,
    r: i32,
    color: RGBAColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    CT::From: Clone,
{
    let (filled, parts) = shape.outline(r);
    for part in parts {
        if filled {
            area.draw(&(EmptyElement::at(at.clone()) + Polygon::new(part, color.filled())))?;
        } else {
            area.draw(
                &(EmptyElement::at(at.clone()) + PathElement::new(part, color.stroke_width(2))),
            )?;
        }
    }
    Ok(())
}

/// The marker shape of the `i`-th series.
fn marker_of(s: &Series, i: usize) -> Marker {
    s.marker.unwrap_or_else(|| Marker::nth(i))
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
    let mut names: Vec<String> = chart.series.iter().map(|s| s.name.clone()).collect();
    names.extend(chart.marks.iter().map(|(_, l)| l.clone()));
    let (legend_w, entries) = legend_layout(&names, SIZE.1, &legend_text_width);
    let (plot, legend) = root.split_horizontally(SIZE.0 - legend_w);
    draw_legend(&legend, chart, &entries).map_err(e)?;
    let (x0, x1, y0, y1) = bounds(chart);
    let mut builder = ChartBuilder::on(&plot);
    builder
        .caption(
            &chart.title,
            (
                "sans-serif",
                caption_size(&chart.title, SIZE.0 - legend_w - 16),
            ),
        )
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(60);
    // The plot's width in pixels: the panel less its margins and the y labels.
    let plot_px = (SIZE.0 - legend_w).saturating_sub(2 * 16 + 60);
    macro_rules! body {
        ($ctx:expr, $x_format:expr) => {{
            let mut ctx = $ctx;
            ctx.configure_mesh()
                .x_desc(chart.x_label.as_str())
                .y_desc(chart.y_label.as_str())
                .label_style(("sans-serif", 15))
                .x_label_formatter($x_format)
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
            }
            for (i, s) in chart.series.iter().enumerate() {
                let color = PALETTE[s.color % PALETTE.len()];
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
                let bar = color.mix(0.75).stroke_width(1);
                for &(x, lo, hi) in &s.errors {
                    ctx.draw_series(std::iter::once(PathElement::new(
                        vec![(x, lo), (x, hi)],
                        bar,
                    )))
                    .map_err(e)?;
                    for y in [lo, hi] {
                        ctx.plotting_area()
                            .draw(
                                &(EmptyElement::at((x, y))
                                    + PathElement::new(vec![(-4, 0), (4, 0)], bar)),
                            )
                            .map_err(e)?;
                    }
                }
                if s.marked() {
                    let (r, alpha) = if s.thick { (4, 1.0) } else { (3, 0.85) };
                    for &p in &s.points {
                        draw_marker(ctx.plotting_area(), p, marker_of(s, i), r, color.mix(alpha))
                            .map_err(e)?;
                    }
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
        // Labels where they fit (plotters' own log ticks crowd, and miss ranges between
        // powers of ten).
        let ticks = log_ticks(x0, x1, plot_px);
        let light = log_light(x0, x1, &ticks);
        let x_axis = (x0..x1)
            .log_scale()
            .with_key_points(ticks)
            .with_light_points(light);
        body!(
            builder.build_cartesian_2d(x_axis, y0..y1).map_err(e)?,
            &tick
        );
    } else {
        body!(
            builder.build_cartesian_2d(x0..x1, y0..y1).map_err(e)?,
            &tick
        );
    }
    root.present().map_err(e)?;
    Ok(())
}

/// The legend, in its own panel: one swatch per series drawn as its line is (colour, width,
/// dashes, marker, error bar), its name in `entries`' lines, then the vertical marks.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    chart: &Chart,
    entries: &[Vec<String>],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let font = ("sans-serif", LEGEND_FONT).into_font().color(&BLACK);
    let x = 8i32;
    let mut y = LEGEND_TOP as i32;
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
    let text = |area: &DrawingArea<DB, _>, y: &mut i32, lines: &[String]| {
        for line in lines {
            area.draw(&Text::new(
                line.clone(),
                (LEGEND_TEXT_X as i32, *y - 8),
                font.clone(),
            ))?;
            *y += LEGEND_LINE as i32;
        }
        *y += LEGEND_GAP as i32;
        Ok(())
    };
    let mut lines = entries.iter();
    for (i, s) in chart.series.iter().enumerate() {
        let color = PALETTE[s.color % PALETTE.len()];
        swatch(area, y, color, s.thick, s.dashed)?;
        if !s.errors.is_empty() {
            let bar = color.mix(0.75).stroke_width(1);
            area.draw(&PathElement::new(
                vec![(x + 15, y - 6), (x + 15, y + 6)],
                bar,
            ))?;
            for dy in [-6, 6] {
                area.draw(&PathElement::new(
                    vec![(x + 12, y + dy), (x + 18, y + dy)],
                    bar,
                ))?;
            }
        }
        if s.marked() {
            draw_marker(area, (x + 15, y), marker_of(s, i), 3, color.to_rgba())?;
        }
        text(area, &mut y, lines.next().map_or(&[][..], |l| l))?;
    }
    for _ in &chart.marks {
        swatch(area, y, RGBColor(90, 90, 90), false, true)?;
        text(area, &mut y, lines.next().map_or(&[][..], |l| l))?;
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

    /// 7 pixels a character: the measure the layout tests use.
    fn chars(s: &str) -> u32 {
        7 * s.chars().count() as u32
    }

    #[test]
    fn legend_names_wrap_into_lines_that_fit_the_panel() {
        let names: Vec<String> = [
            "moving average (50), mean of 5 seeds, bootstrap 95% band",
            "RR + DVN, CRN, D = 20, 50 µs a frame",
            "short",
            "a_single_word_longer_than_the_whole_legend_panel_can_hold",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let (w, entries) = legend_layout(&names, SIZE.1, &chars);
        assert_eq!(w, LEGEND_W);
        let room = w - LEGEND_TEXT_X - LEGEND_RIGHT;
        for (name, lines) in names.iter().zip(&entries) {
            for l in lines {
                assert!(chars(l) <= room, "{l:?} is wider than {room} px");
            }
            // Nothing lost: the lines are the name again.
            let bare = |s: &str| s.split_whitespace().collect::<String>();
            assert_eq!(bare(&lines.concat()), bare(name));
        }
        assert_eq!(entries[2], vec!["short".to_string()]);
        assert!(entries[0].len() >= 2 && entries[3].len() >= 2);
        // Breaks between words where it can, after punctuation in a long word.
        assert_eq!(
            wrap("moving average (50), mean of 5 seeds", 140, &chars),
            vec!["moving average (50),", "mean of 5 seeds"]
        );
        assert_eq!(
            wrap("mcts-dvn:reuse=true,norm=true", 140, &chars),
            vec!["mcts-dvn:reuse=true,", "norm=true"]
        );
    }

    #[test]
    fn a_legend_too_tall_for_the_image_widens_its_panel() {
        let names: Vec<String> = (0..14)
            .map(|k| format!("series {k}, with a name long enough to wrap twice or more"))
            .collect();
        let (w, entries) = legend_layout(&names, SIZE.1, &chars);
        assert!(w > LEGEND_W && w <= LEGEND_MAX_W);
        for l in entries.iter().flatten() {
            assert!(chars(l) <= w - LEGEND_TEXT_X - LEGEND_RIGHT);
        }
    }

    #[test]
    fn the_real_font_measures_legend_text() {
        register_font();
        let (short, long) = (legend_text_width("ab"), legend_text_width("abcdefghij"));
        assert!(short > 0 && long > 3 * short, "{short} {long}");
    }

    #[test]
    fn log_ticks_do_not_collide() {
        // fnet-pruning's frames: 1·…9· would crowd 600…1000; 1·, 2·, 5· fit.
        assert_eq!(
            log_ticks(55.0, 3200.0, 700),
            vec![100.0, 200.0, 500.0, 1000.0, 2000.0]
        );
        // One decade: 0.6…0.9 would touch, so 1·, 2·, 5·; on a range of integers, all of them.
        assert_eq!(log_ticks(0.5, 5.0, 700), vec![0.5, 1.0, 2.0, 5.0]);
        assert_eq!(
            log_ticks(2.0, 9.0, 700),
            (2..=9).map(f64::from).collect::<Vec<_>>()
        );
        // Many decades: powers of ten only, or fewer.
        let wide = log_ticks(1.0, 1e9, 700);
        assert!(wide
            .iter()
            .all(|v| (v.log10() - v.log10().round()).abs() < 1e-9));
        let narrow = log_ticks(1.0, 1e9, 120);
        assert!(narrow.len() < wide.len() && narrow.len() >= 2, "{narrow:?}");
        assert!(log_ticks(0.0, 10.0, 700).is_empty());
        // Between powers of ten (planners' smoke-scale work, 30…90 frames): its multiples.
        let between = log_ticks(30.0, 90.0, 700);
        assert!(between.len() >= 3 && between[0] == 30.0, "{between:?}");
        // Too narrow for two round values: the ends, rounded inwards.
        assert_eq!(log_ticks(55.0, 58.0, 700), vec![55.0, 58.0]);
        assert_eq!(log_ticks(180.398, 198.2, 700), vec![181.0, 198.0]);
        // The light grid: the other multiples.
        assert_eq!(
            log_light(50.0, 300.0, &[100.0, 200.0]),
            vec![50.0, 60.0, 70.0, 80.0, 90.0, 300.0]
        );
    }

    #[test]
    fn long_titles_shrink_to_fit() {
        register_font();
        assert_eq!(caption_size("short", 800), 22.0);
        let long = "fig4.5: rollout-dvn:horizon=5,budget=200frames,explore=thesis on small, 0 s a run (thesis 8800 s)";
        let size = caption_size(long, 800);
        assert!(size < 22.0);
        let (w, _) = ("sans-serif", size).into_font().box_size(long).unwrap();
        assert!(w <= 800, "{w}");
    }

    #[test]
    fn series_take_distinct_markers() {
        let shapes: Vec<Marker> = (0..Marker::ALL.len()).map(Marker::nth).collect();
        for (i, a) in shapes.iter().enumerate() {
            assert!(!shapes[i + 1..].contains(a));
        }
        let s = Series::line("a", vec![(0.0, 1.0)], 0, true).with_marker(Marker::Plus);
        assert_eq!(marker_of(&s, 0), Marker::Plus);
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
