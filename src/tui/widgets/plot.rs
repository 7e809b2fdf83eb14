//! A line plot that draws the same in Braille, half blocks or plain ASCII.
//!
//! ratatui's `Chart` draws its axes with box-drawing characters and its markers with
//! non-ASCII glyphs, mis-places more than three axis labels and has no log axis, so the
//! bench draws its own. Series are layered in order (the last one wins a cell), which lets
//! the settle band go first and the traces last. In ASCII every series has its own glyph
//! (`*`, `o`, `.`), so PI and CLI stay apart without colour.
//!
//! ```text
//!  1.05 |------------------------------    <- y labels, axis
//!     1 |        ****oooooooooooooooooo
//!  0.95 |-----**o----------------------
//!       |   *o
//!     0 +*o--------------------------
//!       0        0.5        1   [ms]      <- x labels
//! ```

use ratatui::{buffer::Buffer, layout::Rect, style::Style, widgets::Widget};

/// How traces are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Markers {
    /// 2 × 4 dots per cell.
    #[default]
    Braille,
    /// 1 × 2 half blocks per cell.
    HalfBlock,
    /// One glyph per cell, a distinct glyph per series.
    Ascii,
}

impl Markers {
    /// The next set, cyclically.
    #[must_use]
    pub fn next(self) -> Self {
        match self {
            Markers::Braille => Markers::HalfBlock,
            Markers::HalfBlock => Markers::Ascii,
            Markers::Ascii => Markers::Braille,
        }
    }

    /// Name for the status line.
    pub fn name(self) -> &'static str {
        match self {
            Markers::Braille => "braille",
            Markers::HalfBlock => "half-block",
            Markers::Ascii => "ASCII",
        }
    }

    /// Dots per cell, across and down.
    pub fn subcells(self) -> (usize, usize) {
        match self {
            Markers::Braille => (2, 4),
            Markers::HalfBlock => (1, 2),
            Markers::Ascii => (1, 1),
        }
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Consecutive points joined by lines.
    Line,
    /// The series' glyph at each point, in every marker set.
    Glyphs,
}

/// One data series.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// `(x, y)` points in data units.
    pub points: Vec<(f64, f64)>,
    /// Colour and modifiers.
    pub style: Style,
    /// ASCII glyph (and the glyph of a `Glyphs` series in every marker set).
    pub glyph: char,
    /// Line or glyphs.
    pub kind: Kind,
}

impl Series {
    /// A line series.
    pub fn line(points: Vec<(f64, f64)>, style: Style, glyph: char) -> Self {
        Self {
            points,
            style,
            glyph,
            kind: Kind::Line,
        }
    }

    /// A series of glyphs.
    pub fn glyphs(points: Vec<(f64, f64)>, style: Style, glyph: char) -> Self {
        Self {
            points,
            style,
            glyph,
            kind: Kind::Glyphs,
        }
    }
}

/// One axis: its range and its labels `(value, text)`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Axis {
    /// Lowest value shown.
    pub min: f64,
    /// Highest value shown.
    pub max: f64,
    /// Tick labels.
    pub labels: Vec<(f64, String)>,
}

impl Axis {
    /// An axis over `[min, max]` with `n` evenly spaced labels formatted by `fmt`.
    pub fn linear(min: f64, max: f64, n: usize, fmt: impl Fn(f64) -> String) -> Self {
        let n = n.max(2);
        let labels = (0..n)
            .map(|i| {
                let v = min + (max - min) * i as f64 / (n - 1) as f64;
                (v, fmt(v))
            })
            .collect();
        Self { min, max, labels }
    }
}

impl Axis {
    /// An axis over `[min, max]` labelled at round values (steps of 1, 2 or 5 times a
    /// power of ten), at most `n` of them, always including 0 when it is in range.
    pub fn nice(min: f64, max: f64, n: usize, fmt: impl Fn(f64) -> String) -> Self {
        let span = max - min;
        if !(span.is_finite() && span > 0.0) {
            return Self::linear(min, max, 2, fmt);
        }
        let n = n.max(2) as f64;
        let raw = span / (n - 1.0);
        let mag = 10f64.powf(raw.log10().floor());
        let step = [1.0, 2.0, 5.0, 10.0]
            .iter()
            .map(|m| m * mag)
            .find(|&s| span / s <= n - 1.0 + 1e-9)
            .unwrap_or(10.0 * mag);
        let first = (min / step).ceil() as i64;
        let last = (max / step).floor() as i64;
        let labels = (first..=last)
            .map(|i| {
                // An integer multiple of the step, printed without round-off noise.
                let v = i as f64 * step;
                let v = if v.abs() < step * 1e-9 { 0.0 } else { v };
                (v, fmt(v))
            })
            .collect();
        Self { min, max, labels }
    }
}

/// The plot widget.
#[derive(Debug, Clone, PartialEq)]
pub struct Plot {
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// Series, drawn in order (the last wins a cell).
    pub series: Vec<Series>,
    /// Marker set.
    pub markers: Markers,
    /// Draw the axes with ASCII characters.
    pub ascii: bool,
    /// Style of axes and labels.
    pub axis_style: Style,
}

const BRAILLE_BITS: [[u8; 2]; 4] = [[0x01, 0x08], [0x02, 0x10], [0x04, 0x20], [0x40, 0x80]];

struct Layer {
    bits: Vec<u8>,
    style: Style,
}

impl Plot {
    fn plot_area(&self, area: Rect) -> Option<(Rect, u16)> {
        let label_w = self
            .y
            .labels
            .iter()
            .map(|(_, s)| s.chars().count())
            .max()
            .unwrap_or(0) as u16;
        if area.width < label_w + 4 || area.height < 4 {
            return None;
        }
        let inner = Rect {
            x: area.x + label_w + 1,
            y: area.y,
            width: area.width - label_w - 1,
            height: area.height - 2,
        };
        Some((inner, label_w))
    }

    fn draw_axes(&self, area: Rect, inner: Rect, label_w: u16, buf: &mut Buffer) {
        let (v, h, corner) = if self.ascii {
            ("|", "-", "+")
        } else {
            ("│", "─", "└")
        };
        let axis_x = inner.x - 1;
        let axis_y = inner.y + inner.height;
        for row in inner.y..axis_y {
            buf[(axis_x, row)].set_symbol(v).set_style(self.axis_style);
        }
        for col in inner.x..inner.x + inner.width {
            buf[(col, axis_y)].set_symbol(h).set_style(self.axis_style);
        }
        buf[(axis_x, axis_y)]
            .set_symbol(corner)
            .set_style(self.axis_style);
        // y labels, right-aligned, skipping rows already used.
        let mut used_rows: Vec<u16> = Vec::new();
        for (val, text) in &self.y.labels {
            let Some(row) = self.row_of(*val, inner) else {
                continue;
            };
            if used_rows.contains(&row) {
                continue;
            }
            used_rows.push(row);
            let w = text.chars().count() as u16;
            let x0 = area.x + label_w.saturating_sub(w);
            buf.set_stringn(x0, row, text, label_w as usize, self.axis_style);
        }
        // x labels, centred on their column, never overlapping.
        let label_row = axis_y + 1;
        let mut next_free = area.x;
        for (val, text) in &self.x.labels {
            let Some(col) = self.col_of(*val, inner) else {
                continue;
            };
            let w = text.chars().count() as u16;
            let start = col
                .saturating_sub(w / 2)
                .max(area.x)
                .min((area.x + area.width).saturating_sub(w));
            if start < next_free {
                continue;
            }
            buf.set_stringn(start, label_row, text, w as usize, self.axis_style);
            next_free = start + w + 1;
        }
    }

    /// The column a point at `x` is drawn in: the cell holding its sub-cell, so a label
    /// and the line it names share the column in every marker set.
    pub fn col_of(&self, x: f64, inner: Rect) -> Option<u16> {
        let span = self.x.max - self.x.min;
        if !(x.is_finite() && span > 0.0) || x < self.x.min || x > self.x.max {
            return None;
        }
        let (sx, _) = self.markers.subcells();
        let gw = usize::from(inner.width) * sx;
        let f = (x - self.x.min) / span;
        let g = (f * (gw as f64 - 1.0)).round() as usize;
        Some(inner.x + (g / sx) as u16)
    }

    /// The row a point at `y` is drawn in (see [`Plot::col_of`]).
    pub fn row_of(&self, y: f64, inner: Rect) -> Option<u16> {
        let span = self.y.max - self.y.min;
        if !(y.is_finite() && span > 0.0) || y < self.y.min || y > self.y.max {
            return None;
        }
        let (_, sy) = self.markers.subcells();
        let gh = usize::from(inner.height) * sy;
        let f = (self.y.max - y) / span;
        let g = (f * (gh as f64 - 1.0)).round() as usize;
        Some(inner.y + (g / sy) as u16)
    }

    /// The area inside the axes where `area` draws the series.
    pub fn inner(&self, area: Rect) -> Option<Rect> {
        self.plot_area(area).map(|(inner, _)| inner)
    }

    /// Data → sub-cell grid coordinates (may lie outside the grid).
    fn to_grid(&self, p: (f64, f64), gw: usize, gh: usize) -> (f64, f64) {
        let fx = (p.0 - self.x.min) / (self.x.max - self.x.min);
        let fy = (self.y.max - p.1) / (self.y.max - self.y.min);
        (fx * (gw as f64 - 1.0), fy * (gh as f64 - 1.0))
    }
}

/// Clip the segment `a–b` to `[0, w] × [0, h]` (Liang–Barsky).
fn clip(a: (f64, f64), b: (f64, f64), w: f64, h: f64) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [(-dx, a.0), (dx, w - a.0), (-dy, a.1), (dy, h - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
            if t0 > t1 {
                return None;
            }
        }
    }
    Some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

impl Plot {
    /// Every series on its own layer of sub-cell dots; glyph series as cell glyphs.
    fn rasterize(&self, inner: Rect) -> (Vec<Layer>, Vec<(usize, char, Style)>) {
        let (sx, sy) = self.markers.subcells();
        let (cw, ch) = (inner.width as usize, inner.height as usize);
        let (gw, gh) = (cw * sx, ch * sy);
        let mut layers: Vec<Layer> = Vec::with_capacity(self.series.len());
        let mut glyph_cells: Vec<(usize, char, Style)> = Vec::new();
        for s in &self.series {
            let mut bits = vec![0u8; cw * ch];
            let mut set = |gx: i64, gy: i64| {
                if gx < 0 || gy < 0 || gx as usize >= gw || gy as usize >= gh {
                    return;
                }
                let (gx, gy) = (gx as usize, gy as usize);
                let cell = (gy / sy) * cw + gx / sx;
                bits[cell] |= match self.markers {
                    Markers::Braille => BRAILLE_BITS[gy % 4][gx % 2],
                    Markers::HalfBlock => 1 << (gy % 2),
                    Markers::Ascii => 1,
                };
            };
            match s.kind {
                Kind::Line => {
                    for w in s.points.windows(2) {
                        let (a, b) = (self.to_grid(w[0], gw, gh), self.to_grid(w[1], gw, gh));
                        if !(a.0.is_finite()
                            && a.1.is_finite()
                            && b.0.is_finite()
                            && b.1.is_finite())
                        {
                            continue;
                        }
                        let Some((a, b)) = clip(a, b, gw as f64 - 1.0, gh as f64 - 1.0) else {
                            continue;
                        };
                        let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil().max(1.0) as i64;
                        for i in 0..=steps {
                            let t = i as f64 / steps as f64;
                            set(
                                (a.0 + t * (b.0 - a.0)).round() as i64,
                                (a.1 + t * (b.1 - a.1)).round() as i64,
                            );
                        }
                    }
                    if s.points.len() == 1 {
                        let a = self.to_grid(s.points[0], gw, gh);
                        set(a.0.round() as i64, a.1.round() as i64);
                    }
                }
                Kind::Glyphs => {
                    for &p in &s.points {
                        if let (Some(c), Some(r)) =
                            (self.col_of(p.0, inner), self.row_of(p.1, inner))
                        {
                            glyph_cells.push((
                                usize::from(r - inner.y) * cw + usize::from(c - inner.x),
                                s.glyph,
                                s.style,
                            ));
                        }
                    }
                }
            }
            layers.push(Layer {
                bits,
                style: s.style,
            });
        }
        (layers, glyph_cells)
    }

    /// Per cell, the last layer with anything in it wins; glyphs go on top.
    fn compose(
        &self,
        inner: Rect,
        layers: &[Layer],
        glyphs: Vec<(usize, char, Style)>,
        buf: &mut Buffer,
    ) {
        let cw = inner.width as usize;
        for cell in 0..cw * inner.height as usize {
            let Some((li, layer)) = layers
                .iter()
                .enumerate()
                .rev()
                .find(|(_, l)| l.bits[cell] != 0)
            else {
                continue;
            };
            let b = layer.bits[cell];
            let sym: String = match self.markers {
                Markers::Braille => char::from_u32(0x2800 + u32::from(b))
                    .unwrap_or(' ')
                    .to_string(),
                Markers::HalfBlock => match b {
                    1 => "▀".into(),
                    2 => "▄".into(),
                    _ => "█".into(),
                },
                Markers::Ascii => self.series[li].glyph.to_string(),
            };
            let (x, y) = (inner.x + (cell % cw) as u16, inner.y + (cell / cw) as u16);
            buf[(x, y)].set_symbol(&sym).set_style(layer.style);
        }
        for (cell, g, style) in glyphs {
            let (x, y) = (inner.x + (cell % cw) as u16, inner.y + (cell / cw) as u16);
            let mut tmp = [0u8; 4];
            buf[(x, y)]
                .set_symbol(g.encode_utf8(&mut tmp))
                .set_style(style);
        }
    }
}

impl Widget for &Plot {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let area = area.intersection(buf.area);
        let Some((inner, label_w)) = self.plot_area(area) else {
            return;
        };
        if self.x.max <= self.x.min
            || self.y.max <= self.y.min
            || !self.x.max.is_finite()
            || !self.y.max.is_finite()
        {
            return;
        }
        self.draw_axes(area, inner, label_w, buf);
        let (layers, glyphs) = self.rasterize(inner);
        self.compose(inner, &layers, glyphs, buf);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plot(markers: Markers) -> Plot {
        Plot {
            x: Axis::linear(0.0, 10.0, 3, |v| format!("{v:.0}")),
            y: Axis::linear(0.0, 1.0, 2, |v| format!("{v:.0}")),
            series: vec![
                Series::line(vec![(0.0, 0.5), (10.0, 0.5)], Style::default(), '-'),
                Series::line(vec![(0.0, 0.0), (10.0, 1.0)], Style::default(), '*'),
                Series::glyphs(vec![(5.0, 0.5)], Style::default(), 'X'),
            ],
            markers,
            ascii: true,
            axis_style: Style::default(),
        }
    }

    #[test]
    fn ascii_plot_renders_exactly() {
        let mut buf = Buffer::empty(Rect::new(0, 0, 14, 7));
        (&plot(Markers::Ascii)).render(buf.area, &mut buf);
        assert_eq!(
            buf,
            Buffer::with_lines([
                // The line from (0, 0) to (10, 1) over 12 × 5 cells: 4 rows in 11
                // columns; the band at 0.5 under it; the glyph X at (5, 0.5), i.e.
                // column round(5.5) = 6 of the plot.
                "1|          **",
                " |       ***  ",
                " |-----*X-----",
                " |  ***       ",
                "0|**          ",
                " +------------",
                "  0     5   10",
            ])
        );
    }

    #[test]
    fn tiny_and_empty_areas_do_not_panic() {
        for (w, h) in [(0, 0), (1, 1), (20, 5), (3, 10), (200, 2)] {
            for m in [Markers::Braille, Markers::HalfBlock, Markers::Ascii] {
                let mut buf = Buffer::empty(Rect::new(0, 0, w, h));
                (&plot(m)).render(buf.area, &mut buf);
            }
        }
        let mut p = plot(Markers::Braille);
        p.x.max = p.x.min; // degenerate range
        p.series[0].points.push((f64::NAN, f64::INFINITY));
        let mut buf = Buffer::empty(Rect::new(0, 0, 30, 10));
        (&p).render(buf.area, &mut buf);
    }

    /// Every y label sits on the row where a horizontal line at its value is drawn,
    /// every x label is centred on the column of a vertical line at its value: in every
    /// marker set, at many heights and for values anywhere in the range (the rows are
    /// found in the rendered buffer, not from the plot's own mapping).
    #[test]
    fn labels_sit_on_the_rows_of_their_values() {
        for markers in [Markers::Braille, Markers::HalfBlock, Markers::Ascii] {
            for height in 5..40u16 {
                for &v in &[0.0, 0.137, 0.5, 0.949, 0.95, 1.0, 1.05] {
                    let mut p = plot(markers);
                    p.y = Axis {
                        min: -0.05,
                        max: 1.1,
                        labels: vec![(v, "L".into())],
                    };
                    p.x = Axis {
                        min: 0.0,
                        max: 10.0,
                        labels: vec![(3.3, "C".into())],
                    };
                    p.series = vec![
                        Series::line(vec![(0.0, v), (10.0, v)], Style::default(), '-'),
                        Series::line(vec![(3.3, -0.05), (3.3, 1.1)], Style::default(), '|'),
                    ];
                    let area = Rect::new(0, 0, 30, height);
                    let mut buf = Buffer::empty(area);
                    (&p).render(area, &mut buf);
                    let label_row = (0..height)
                        .find(|&y| buf[(0, y)].symbol() == "L")
                        .expect("the label is drawn");
                    // The line's row: the one whose cells right of the vertical line are
                    // all drawn.
                    let line_rows: Vec<u16> = (0..height - 2)
                        .filter(|&y| (20..30).all(|x| buf[(x, y)].symbol() != " "))
                        .collect();
                    assert_eq!(line_rows, vec![label_row], "{markers:?} h {height} v {v}");
                    let label_col = (0..30)
                        .find(|&x| buf[(x, height - 1)].symbol() == "C")
                        .expect("the x label is drawn");
                    let line_cols: Vec<u16> = (2..30)
                        .filter(|&x| (0..height - 2).all(|y| buf[(x, y)].symbol() != " "))
                        .collect();
                    assert_eq!(line_cols, vec![label_col], "{markers:?} h {height}");
                }
            }
        }
    }

    #[test]
    fn nice_axes_label_round_values() {
        let values = |a: Axis| a.labels.into_iter().map(|(v, _)| v).collect::<Vec<_>>();
        assert_eq!(
            values(Axis::nice(-61.3, 8.2, 5, |v| format!("{v}"))),
            vec![-60.0, -40.0, -20.0, 0.0]
        );
        assert_eq!(
            values(Axis::nice(-180.0, 180.0, 5, |v| format!("{v}"))),
            vec![-100.0, 0.0, 100.0]
        );
        assert_eq!(
            values(Axis::nice(0.0, 1.0, 3, |v| format!("{v}"))),
            vec![0.0, 0.5, 1.0]
        );
    }

    #[test]
    fn clipping() {
        assert!(clip((-5.0, -5.0), (-1.0, -1.0), 10.0, 10.0).is_none());
        let (a, b) = clip((-10.0, 5.0), (20.0, 5.0), 10.0, 10.0).unwrap();
        assert_eq!((a, b), ((0.0, 5.0), (10.0, 5.0)));
    }
}
