//! The SVG canvas: plain SVG 1.1 elements, text in the generic `sans-serif` family.

use std::fmt::Write as _;

use super::{Anchor, Canvas, Color, Marker, Rect, TextSize, TextStyle};

pub(crate) struct SvgCanvas {
    out: String,
    clips: Vec<Rect>,
}

fn rgb(c: Color) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

impl SvgCanvas {
    pub(crate) fn new(width: u32, height: u32) -> Self {
        let mut out = String::new();
        let _ = writeln!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="DejaVu Sans, Helvetica, Arial, sans-serif">"#
        );
        Self {
            out,
            clips: Vec::new(),
        }
    }

    /// The id of a clip path for `r`, defining it on first use.
    fn clip_id(&mut self, r: Rect) -> usize {
        if let Some(i) = self.clips.iter().position(|c| *c == r) {
            return i;
        }
        let i = self.clips.len();
        self.clips.push(r);
        let _ = writeln!(
            self.out,
            r#"<clipPath id="c{i}"><rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}"/></clipPath>"#,
            r.x, r.y, r.w, r.h
        );
        i
    }

    pub(crate) fn finish(mut self) -> String {
        self.out.push_str("</svg>\n");
        self.out
    }
}

impl Canvas for SvgCanvas {
    fn polyline(&mut self, pts: &[(f64, f64)], color: Color, width: f64, dashed: bool, clip: Rect) {
        let id = self.clip_id(clip);
        let mut d = String::with_capacity(pts.len() * 14);
        for (k, (x, y)) in pts.iter().enumerate() {
            let _ = write!(d, "{}{x:.2},{y:.2}", if k == 0 { "" } else { " " });
        }
        let dash = if dashed {
            r#" stroke-dasharray="8,5""#
        } else {
            ""
        };
        let _ = writeln!(
            self.out,
            r#"<polyline points="{d}" fill="none" stroke="{}" stroke-width="{width}" stroke-linejoin="round"{dash} clip-path="url(#c{id})"/>"#,
            rgb(color)
        );
    }

    fn marker(&mut self, x: f64, y: f64, marker: Marker, size: f64, color: Color, clip: Rect) {
        let id = self.clip_id(clip);
        let r = size / 2.0;
        let c = rgb(color);
        let _ = match marker {
            Marker::Circle => writeln!(
                self.out,
                r#"<circle cx="{x:.2}" cy="{y:.2}" r="{r:.2}" fill="none" stroke="{c}" stroke-width="2" clip-path="url(#c{id})"/>"#
            ),
            Marker::Dot => writeln!(
                self.out,
                r#"<circle cx="{x:.2}" cy="{y:.2}" r="{:.2}" fill="{c}" clip-path="url(#c{id})"/>"#,
                r * 0.7
            ),
            Marker::Cross => writeln!(
                self.out,
                r#"<path d="M{:.2},{:.2}L{:.2},{:.2}M{:.2},{:.2}L{:.2},{:.2}" stroke="{c}" stroke-width="2" clip-path="url(#c{id})"/>"#,
                x - r,
                y - r,
                x + r,
                y + r,
                x - r,
                y + r,
                x + r,
                y - r
            ),
        };
    }

    fn rect(&mut self, r: Rect, fill: Option<Color>, stroke: Option<Color>) {
        let fill = fill.map_or("none".to_string(), rgb);
        let stroke = stroke.map_or(String::new(), |c| {
            format!(r#" stroke="{}" stroke-width="1.5""#, rgb(c))
        });
        let _ = writeln!(
            self.out,
            r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{fill}"{stroke}/>"#,
            r.x, r.y, r.w, r.h
        );
    }

    fn text(&mut self, x: f64, y: f64, s: &str, style: TextStyle) {
        let TextStyle {
            size,
            color,
            anchor,
            vertical,
        } = style;
        if s.is_empty() {
            return;
        }
        let px = match size {
            TextSize::Small => 17,
            TextSize::Large => 24,
        };
        let anchor = match anchor {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        };
        let rotate = if vertical {
            format!(r#" transform="rotate(-90 {x:.1} {y:.1})""#)
        } else {
            String::new()
        };
        let _ = writeln!(
            self.out,
            r#"<text x="{x:.1}" y="{y:.1}" font-size="{px}" fill="{}" text-anchor="{anchor}" dominant-baseline="central"{rotate}>{}</text>"#,
            rgb(color),
            escape(s)
        );
    }
}
