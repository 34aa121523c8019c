//! Figures as SVG and PNG, drawn by obsblock itself.
//!
//! A [`Figure`] is a stack of [`Panel`]s, each with axes, ticks, labels and a legend to the right
//! of the plotting area. Layout happens once, in pixels, and is drawn on two canvases: SVG text
//! (generic `sans-serif` font, which every SVG viewer has) and an RGB raster encoded as PNG, with
//! anti-aliased lines and an embedded 5 x 7 bitmap font (so no font file is needed at all).

mod font;
mod raster;
mod svg;
mod ticks;

use std::path::Path;

use crate::SimError;

/// An RGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Color(pub u8, pub u8, pub u8);

impl Color {
    /// Black.
    pub const BLACK: Self = Self(0, 0, 0);
    /// Mid grey, for grid lines.
    pub const GRID: Self = Self(225, 225, 225);
    /// White.
    pub const WHITE: Self = Self(255, 255, 255);

    /// The i-th colour of a 12-colour qualitative palette (cycles).
    pub fn palette(i: usize) -> Self {
        const P: [Color; 12] = [
            Color(31, 119, 180),
            Color(255, 127, 14),
            Color(44, 160, 44),
            Color(214, 39, 40),
            Color(148, 103, 189),
            Color(140, 86, 75),
            Color(227, 119, 194),
            Color(127, 127, 127),
            Color(188, 189, 34),
            Color(23, 190, 207),
            Color(57, 59, 121),
            Color(99, 121, 57),
        ];
        P[i % P.len()]
    }
}

/// Marker shapes for scatter series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// An open circle.
    Circle,
    /// A diagonal cross.
    Cross,
    /// A filled dot.
    Dot,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A polyline of the given width (pixels), solid or dashed.
    Line {
        /// Line width in pixels.
        width: f64,
        /// Dashed instead of solid.
        dashed: bool,
    },
    /// A marker at every point, of the given size (pixels).
    Markers {
        /// Shape.
        marker: Marker,
        /// Size in pixels.
        size: f64,
    },
}

/// One data series of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text (empty: not in the legend).
    pub label: String,
    /// Data points `(x, y)`; non-finite points (and non-positive ones on a log axis) break the line.
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: Color,
    /// Line or markers.
    pub style: Style,
}

impl Series {
    /// A solid line.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>, color: Color) -> Self {
        Self {
            label: label.into(),
            points,
            color,
            style: Style::Line {
                width: 2.0,
                dashed: false,
            },
        }
    }

    /// Markers.
    pub fn markers(
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        color: Color,
        marker: Marker,
    ) -> Self {
        Self {
            label: label.into(),
            points,
            color,
            style: Style::Markers { marker, size: 9.0 },
        }
    }

    /// The same series, dashed.
    pub fn dashed(mut self) -> Self {
        if let Style::Line { dashed, .. } = &mut self.style {
            *dashed = true;
        }
        self
    }
}

/// Axis scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    /// Linear.
    #[default]
    Linear,
    /// Base-10 logarithmic (only positive values are drawn).
    Log10,
}

/// One set of axes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Title above the axes.
    pub title: String,
    /// Horizontal axis label.
    pub x_label: String,
    /// Vertical axis label.
    pub y_label: String,
    /// Vertical axis scale.
    pub y_scale: Scale,
    /// The data.
    pub series: Vec<Series>,
    /// Draw the lines x = 0 and y = 0 when they are in range (for the complex plane).
    pub zero_lines: bool,
}

/// A figure: a title and panels stacked vertically.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title at the top.
    pub title: String,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Width in pixels.
    pub width: u32,
    /// Height of each panel in pixels.
    pub panel_height: u32,
}

/// Text sizes: small (ticks, legend, axis labels) and large (titles).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum TextSize {
    Small,
    Large,
}

impl TextSize {
    /// Bitmap font scale (font pixels to image pixels).
    pub(crate) fn scale(self) -> usize {
        match self {
            Self::Small => 2,
            Self::Large => 3,
        }
    }

    /// Approximate width of a string in pixels.
    pub(crate) fn width(self, s: &str) -> f64 {
        (s.chars().count() * font::ADVANCE * self.scale()) as f64
    }
}

/// Horizontal text anchor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Anchor {
    Start,
    Middle,
    End,
}

/// How a piece of text is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct TextStyle {
    pub size: TextSize,
    pub color: Color,
    pub anchor: Anchor,
    /// Rotated to read bottom to top.
    pub vertical: bool,
}

/// A rectangle in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rect {
    pub x: f64,
    pub y: f64,
    pub w: f64,
    pub h: f64,
}

/// What figures are drawn on.
pub(crate) trait Canvas {
    fn polyline(&mut self, pts: &[(f64, f64)], color: Color, width: f64, dashed: bool, clip: Rect);
    fn marker(&mut self, x: f64, y: f64, marker: Marker, size: f64, color: Color, clip: Rect);
    fn rect(&mut self, r: Rect, fill: Option<Color>, stroke: Option<Color>);
    /// Text centred vertically on y.
    fn text(&mut self, x: f64, y: f64, s: &str, style: TextStyle);
}

const TITLE_H: f64 = 44.0;
const MARGIN_LEFT: f64 = 100.0;
const MARGIN_TOP: f64 = 36.0;
const MARGIN_BOTTOM: f64 = 62.0;
const LEGEND_GAP: f64 = 16.0;

impl Figure {
    /// A figure of the given width with panels of the given height.
    pub fn new(title: impl Into<String>, width: u32, panel_height: u32) -> Self {
        Self {
            title: title.into(),
            panels: Vec::new(),
            width,
            panel_height,
        }
    }

    /// Total height in pixels.
    pub fn height(&self) -> u32 {
        TITLE_H as u32 + self.panel_height * self.panels.len().max(1) as u32
    }

    fn draw(&self, c: &mut dyn Canvas) {
        let w = f64::from(self.width);
        c.rect(
            Rect {
                x: 0.0,
                y: 0.0,
                w,
                h: f64::from(self.height()),
            },
            Some(Color::WHITE),
            None,
        );
        c.text(
            w / 2.0,
            TITLE_H / 2.0 + 4.0,
            &self.title,
            TextStyle {
                size: TextSize::Large,
                color: Color::BLACK,
                anchor: Anchor::Middle,
                vertical: false,
            },
        );
        // One legend width for every panel, so the time axes line up.
        let legend_w = self.panels.iter().map(legend_width).fold(0.0, f64::max);
        for (i, p) in self.panels.iter().enumerate() {
            let top = TITLE_H + i as f64 * f64::from(self.panel_height);
            draw_panel(c, p, top, w, f64::from(self.panel_height), legend_w);
        }
    }

    /// The figure as an SVG document.
    pub fn to_svg(&self) -> String {
        let mut s = svg::SvgCanvas::new(self.width, self.height());
        self.draw(&mut s);
        s.finish()
    }

    /// The figure as PNG bytes.
    pub fn to_png(&self) -> Result<Vec<u8>, SimError> {
        let mut r = raster::Raster::new(self.width, self.height());
        self.draw(&mut r);
        r.encode_png()
    }

    /// Write `<dir>/<stem>.svg` and `<dir>/<stem>.png`.
    pub fn write(&self, dir: &Path, stem: &str) -> Result<(), SimError> {
        crate::export::write_file(&dir.join(format!("{stem}.svg")), self.to_svg().as_bytes())?;
        crate::export::write_file(&dir.join(format!("{stem}.png")), &self.to_png()?)
    }
}

/// Maps data to pixels along one axis.
#[derive(Debug, Clone, Copy)]
struct Axis {
    lo: f64,
    hi: f64,
    p0: f64,
    p1: f64,
    log: bool,
}

impl Axis {
    fn map(&self, v: f64) -> Option<f64> {
        let v = if self.log {
            if v > 0.0 { v.log10() } else { return None }
        } else {
            v
        };
        v.is_finite()
            .then(|| self.p0 + (v - self.lo) / (self.hi - self.lo) * (self.p1 - self.p0))
    }
}

/// Width of a panel's legend box (0 without labelled series).
fn legend_width(p: &Panel) -> f64 {
    let labels = p.series.iter().filter(|s| !s.label.is_empty());
    let widest = labels
        .clone()
        .map(|s| TextSize::Small.width(&s.label))
        .fold(0.0, f64::max);
    if labels.count() == 0 {
        0.0
    } else {
        widest + 56.0
    }
}

fn draw_panel(c: &mut dyn Canvas, p: &Panel, top: f64, width: f64, height: f64, legend_w: f64) {
    let legend: Vec<&Series> = p.series.iter().filter(|s| !s.label.is_empty()).collect();
    let plot = Rect {
        x: MARGIN_LEFT,
        y: top + MARGIN_TOP,
        w: (width - MARGIN_LEFT - legend_w - LEGEND_GAP - 20.0).max(50.0),
        h: (height - MARGIN_TOP - MARGIN_BOTTOM).max(50.0),
    };
    let log = p.y_scale == Scale::Log10;
    let (xs, ys) = ticks::ranges(&p.series, log);
    let xt = ticks::linear(xs.0, xs.1);
    let yt = if log {
        ticks::log10(ys.0, ys.1)
    } else {
        ticks::linear(ys.0, ys.1)
    };
    let xa = Axis {
        lo: xt.lo,
        hi: xt.hi,
        p0: plot.x,
        p1: plot.x + plot.w,
        log: false,
    };
    let ya = Axis {
        lo: yt.lo,
        hi: yt.hi,
        p0: plot.y + plot.h,
        p1: plot.y,
        log,
    };
    c.rect(plot, Some(Color::WHITE), None);
    // Grid and ticks.
    for (v, label) in &xt.ticks {
        let x = xa.map(*v).unwrap_or(plot.x);
        c.polyline(
            &[(x, plot.y), (x, plot.y + plot.h)],
            Color::GRID,
            1.0,
            false,
            plot,
        );
        c.polyline(
            &[(x, plot.y + plot.h), (x, plot.y + plot.h + 6.0)],
            Color::BLACK,
            1.5,
            false,
            full(width, top, height),
        );
        c.text(
            x,
            plot.y + plot.h + 18.0,
            label,
            TextStyle {
                size: TextSize::Small,
                color: Color::BLACK,
                anchor: Anchor::Middle,
                vertical: false,
            },
        );
    }
    for (v, label) in &yt.ticks {
        let y = ya.map(*v).unwrap_or(plot.y);
        c.polyline(
            &[(plot.x, y), (plot.x + plot.w, y)],
            Color::GRID,
            1.0,
            false,
            plot,
        );
        c.polyline(
            &[(plot.x - 6.0, y), (plot.x, y)],
            Color::BLACK,
            1.5,
            false,
            full(width, top, height),
        );
        c.text(
            plot.x - 10.0,
            y,
            label,
            TextStyle {
                size: TextSize::Small,
                color: Color::BLACK,
                anchor: Anchor::End,
                vertical: false,
            },
        );
    }
    if p.zero_lines {
        if let Some(x0) = xa
            .map(0.0)
            .filter(|x| (plot.x..=plot.x + plot.w).contains(x))
        {
            c.polyline(
                &[(x0, plot.y), (x0, plot.y + plot.h)],
                Color(120, 120, 120),
                1.0,
                false,
                plot,
            );
        }
        if let Some(y0) = ya
            .map(0.0)
            .filter(|y| (plot.y..=plot.y + plot.h).contains(y))
        {
            c.polyline(
                &[(plot.x, y0), (plot.x + plot.w, y0)],
                Color(120, 120, 120),
                1.0,
                false,
                plot,
            );
        }
    }
    // Data.
    for s in &p.series {
        let mapped: Vec<Option<(f64, f64)>> = s
            .points
            .iter()
            .map(|&(x, y)| Some((xa.map(x)?, ya.map(y)?)))
            .collect();
        match s.style {
            Style::Line { width, dashed } => {
                for run in mapped.split(|q| q.is_none()) {
                    let pts: Vec<(f64, f64)> = run.iter().flatten().copied().collect();
                    if pts.len() >= 2 {
                        c.polyline(&pts, s.color, width, dashed, plot);
                    }
                }
            }
            Style::Markers { marker, size } => {
                for &(x, y) in mapped.iter().flatten() {
                    c.marker(x, y, marker, size, s.color, plot);
                }
            }
        }
    }
    c.rect(plot, None, Some(Color::BLACK));
    // Labels.
    c.text(
        plot.x + plot.w / 2.0,
        top + 14.0,
        &p.title,
        TextStyle {
            size: TextSize::Small,
            color: Color::BLACK,
            anchor: Anchor::Middle,
            vertical: false,
        },
    );
    c.text(
        plot.x + plot.w / 2.0,
        plot.y + plot.h + 44.0,
        &p.x_label,
        TextStyle {
            size: TextSize::Small,
            color: Color::BLACK,
            anchor: Anchor::Middle,
            vertical: false,
        },
    );
    let y_tick_w = yt
        .ticks
        .iter()
        .map(|(_, l)| TextSize::Small.width(l))
        .fold(0.0, f64::max);
    let ylx = (plot.x - 22.0 - y_tick_w).max(14.0);
    c.text(
        ylx,
        plot.y + plot.h / 2.0,
        &p.y_label,
        TextStyle {
            size: TextSize::Small,
            color: Color::BLACK,
            anchor: Anchor::Middle,
            vertical: true,
        },
    );
    // Legend.
    if !legend.is_empty() {
        let lx = plot.x + plot.w + LEGEND_GAP;
        let row = 22.0;
        let box_h = (legend.len() as f64 * row + 10.0).min(plot.h);
        c.rect(
            Rect {
                x: lx,
                y: plot.y,
                w: legend_w,
                h: box_h,
            },
            Some(Color::WHITE),
            Some(Color(160, 160, 160)),
        );
        let clip = Rect {
            x: lx,
            y: plot.y,
            w: legend_w,
            h: box_h,
        };
        for (k, s) in legend.iter().enumerate() {
            let y = plot.y + 16.0 + k as f64 * row;
            if y > plot.y + box_h - 6.0 {
                break;
            }
            match s.style {
                Style::Line { width, dashed } => c.polyline(
                    &[(lx + 8.0, y), (lx + 40.0, y)],
                    s.color,
                    width,
                    dashed,
                    clip,
                ),
                Style::Markers { marker, size } => {
                    c.marker(lx + 24.0, y, marker, size, s.color, clip)
                }
            }
            c.text(
                lx + 48.0,
                y,
                &s.label,
                TextStyle {
                    size: TextSize::Small,
                    color: Color::BLACK,
                    anchor: Anchor::Start,
                    vertical: false,
                },
            );
        }
    }
}

fn full(width: f64, top: f64, height: f64) -> Rect {
    Rect {
        x: 0.0,
        y: top,
        w: width,
        h: height,
    }
}
