//! The raster canvas: an RGB image with anti-aliased lines and markers, text from the embedded
//! bitmap font, encoded as PNG by the `png` crate.

use super::{Anchor, Canvas, Color, Marker, Rect, TextStyle, font};
use crate::SimError;

pub(crate) struct Raster {
    w: usize,
    h: usize,
    rgb: Vec<u8>,
    /// Coverage mask of the shape being drawn (max-combined, so joints are not drawn twice).
    mask: Vec<f32>,
}

/// Distance from p to the segment a-b.
fn segment_distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (qx, qy) = (a.0 + t * dx - p.0, a.1 + t * dy - p.1);
    (qx * qx + qy * qy).sqrt()
}

/// Split a polyline into dashes of `on` pixels separated by `off` pixels.
fn dashes(pts: &[(f64, f64)], on: f64, off: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur = vec![pts[0]];
    let (mut drawing, mut left) = (true, on);
    for w in pts.windows(2) {
        let (mut a, b) = (w[0], w[1]);
        let mut seg = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        while seg > left {
            let f = left / seg;
            let m = (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1));
            if drawing {
                cur.push(m);
                out.push(std::mem::take(&mut cur));
            } else {
                cur = vec![m];
            }
            drawing = !drawing;
            seg -= left;
            left = if drawing { on } else { off };
            a = m;
        }
        left -= seg;
        if drawing {
            cur.push(b);
        }
    }
    if drawing && cur.len() >= 2 {
        out.push(cur);
    }
    out
}

impl Raster {
    pub(crate) fn new(width: u32, height: u32) -> Self {
        let (w, h) = (width as usize, height as usize);
        Self {
            w,
            h,
            rgb: vec![255; w * h * 3],
            mask: vec![0.0; w * h],
        }
    }

    /// Pixel bounds of a clip rectangle, within the image.
    fn bounds(&self, r: Rect) -> (usize, usize, usize, usize) {
        let x0 = r.x.floor().max(0.0) as usize;
        let y0 = r.y.floor().max(0.0) as usize;
        let x1 = ((r.x + r.w).ceil().max(0.0) as usize).min(self.w);
        let y1 = ((r.y + r.h).ceil().max(0.0) as usize).min(self.h);
        (x0, y0, x1, y1)
    }

    /// Add the coverage of a stroked segment to the mask (within `clip`), returning the touched box.
    fn stroke_segment(
        &mut self,
        a: (f64, f64),
        b: (f64, f64),
        width: f64,
        clip: (usize, usize, usize, usize),
    ) {
        let r = width / 2.0 + 1.0;
        let x0 = ((a.0.min(b.0) - r).floor().max(clip.0 as f64)) as usize;
        let x1 = ((a.0.max(b.0) + r).ceil().min(clip.2 as f64)).max(0.0) as usize;
        let y0 = ((a.1.min(b.1) - r).floor().max(clip.1 as f64)) as usize;
        let y1 = ((a.1.max(b.1) + r).ceil().min(clip.3 as f64)).max(0.0) as usize;
        for y in y0..y1 {
            for x in x0..x1 {
                let d = segment_distance((x as f64 + 0.5, y as f64 + 0.5), a, b);
                let cov = (width / 2.0 + 0.5 - d).clamp(0.0, 1.0) as f32;
                let m = &mut self.mask[y * self.w + x];
                *m = m.max(cov);
            }
        }
    }

    /// Blend the mask into the image with `color` over the box, clearing the mask.
    fn composite(&mut self, color: Color, (x0, y0, x1, y1): (usize, usize, usize, usize)) {
        for y in y0..y1 {
            for x in x0..x1 {
                let i = y * self.w + x;
                let a = self.mask[i];
                if a > 0.0 {
                    for (k, c) in [color.0, color.1, color.2].into_iter().enumerate() {
                        let p = &mut self.rgb[3 * i + k];
                        *p = (f32::from(*p) * (1.0 - a) + f32::from(c) * a).round() as u8;
                    }
                    self.mask[i] = 0.0;
                }
            }
        }
    }

    fn fill_rect(&mut self, r: Rect, color: Color) {
        let (x0, y0, x1, y1) = self.bounds(r);
        for y in y0..y1 {
            for x in x0..x1 {
                let i = 3 * (y * self.w + x);
                self.rgb[i..i + 3].copy_from_slice(&[color.0, color.1, color.2]);
            }
        }
    }

    fn put(&mut self, x: i64, y: i64, color: Color) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            let i = 3 * (y as usize * self.w + x as usize);
            self.rgb[i..i + 3].copy_from_slice(&[color.0, color.1, color.2]);
        }
    }

    pub(crate) fn encode_png(&self) -> Result<Vec<u8>, SimError> {
        let mut out = Vec::new();
        let err = |e: png::EncodingError| SimError::Io {
            path: "PNG image".into(),
            message: e.to_string(),
        };
        {
            let mut enc = png::Encoder::new(&mut out, self.w as u32, self.h as u32);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut writer = enc.write_header().map_err(err)?;
            writer.write_image_data(&self.rgb).map_err(err)?;
        }
        Ok(out)
    }
}

impl Canvas for Raster {
    fn polyline(&mut self, pts: &[(f64, f64)], color: Color, width: f64, dashed: bool, clip: Rect) {
        if pts.len() < 2 {
            return;
        }
        let b = self.bounds(clip);
        let pieces = if dashed {
            dashes(pts, 9.0, 6.0)
        } else {
            vec![pts.to_vec()]
        };
        for piece in &pieces {
            for w in piece.windows(2) {
                self.stroke_segment(w[0], w[1], width, b);
            }
        }
        self.composite(color, b);
    }

    fn marker(&mut self, x: f64, y: f64, marker: Marker, size: f64, color: Color, clip: Rect) {
        let r = size / 2.0;
        let c = self.bounds(clip);
        let b = self.bounds(Rect {
            x: x - r - 2.0,
            y: y - r - 2.0,
            w: size + 4.0,
            h: size + 4.0,
        });
        let b = (b.0.max(c.0), b.1.max(c.1), b.2.min(c.2), b.3.min(c.3));
        match marker {
            Marker::Cross => {
                self.stroke_segment((x - r, y - r), (x + r, y + r), 2.0, b);
                self.stroke_segment((x - r, y + r), (x + r, y - r), 2.0, b);
            }
            Marker::Circle | Marker::Dot => {
                for py in b.1..b.3 {
                    for px in b.0..b.2 {
                        let d =
                            ((px as f64 + 0.5 - x).powi(2) + (py as f64 + 0.5 - y).powi(2)).sqrt();
                        let cov = if marker == Marker::Dot {
                            0.7 * r + 0.5 - d
                        } else {
                            1.5 - (d - r).abs()
                        };
                        self.mask[py * self.w + px] = cov.clamp(0.0, 1.0) as f32;
                    }
                }
            }
        }
        self.composite(color, b);
    }

    fn rect(&mut self, r: Rect, fill: Option<Color>, stroke: Option<Color>) {
        if let Some(f) = fill {
            self.fill_rect(r, f);
        }
        if let Some(s) = stroke {
            let (x0, y0, x1, y1) = (
                r.x.round() - 1.0,
                r.y.round() - 1.0,
                (r.x + r.w).round() - 1.0,
                (r.y + r.h).round() - 1.0,
            );
            let (w, h) = (x1 - x0 + 2.0, y1 - y0 + 2.0);
            for edge in [
                Rect {
                    x: x0,
                    y: y0,
                    w,
                    h: 2.0,
                },
                Rect {
                    x: x0,
                    y: y1,
                    w,
                    h: 2.0,
                },
                Rect {
                    x: x0,
                    y: y0,
                    w: 2.0,
                    h,
                },
                Rect {
                    x: x1,
                    y: y0,
                    w: 2.0,
                    h,
                },
            ] {
                self.fill_rect(edge, s);
            }
        }
    }

    fn text(&mut self, x: f64, y: f64, s: &str, style: TextStyle) {
        let TextStyle {
            size,
            color,
            anchor,
            vertical,
        } = style;
        let scale = size.scale();
        let len = size.width(s) - scale as f64; // no spacing after the last glyph
        let start = match anchor {
            Anchor::Start => 0.0,
            Anchor::Middle => -len / 2.0,
            Anchor::End => -len,
        };
        let half = (font::HEIGHT * scale) as f64 / 2.0;
        for (k, ch) in s.chars().enumerate() {
            for row in 0..font::HEIGHT {
                for col in 0..font::WIDTH {
                    if !font::pixel(ch, col, row) {
                        continue;
                    }
                    for sy in 0..scale {
                        for sx in 0..scale {
                            // Offsets along and across the text direction.
                            let along =
                                start + (k * font::ADVANCE * scale + col * scale + sx) as f64;
                            let across = (row * scale + sy) as f64 - half;
                            let (px, py) = if vertical {
                                (x + across, y - along)
                            } else {
                                (x + along, y + across)
                            };
                            self.put(px.round() as i64, py.round() as i64, color);
                        }
                    }
                }
            }
        }
    }
}
