//! Checking what an experiment's files say, not only that they exist: plain statistics to
//! recompute a summary's numbers from `episodes.csv`, a small reader of the SVG that plotters
//! writes, and checkers of each kind of figure against the numbers it should show.
//!
//! Nothing here calls the code that made the files: the statistics are written out again, and
//! a figure's data are read back through its own tick labels (a tick label's position is where
//! the axis puts its value), so a figure drawn from the wrong numbers, in the wrong place or
//! with a series missing fails.

#![allow(dead_code)]

use std::fmt;
use std::path::Path;

// ---------------------------------------------------------------------------------------------
// Statistics, as `launch/experiments/src/stats.rs` defines them
// ---------------------------------------------------------------------------------------------

/// A mean with its standard error: `s.e. = s / √n`, `s` the sample standard deviation
/// (divisor `n − 1`), 0 for one value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stat {
    pub n: usize,
    pub mean: f64,
    pub se: f64,
}

/// The plain mean of `xs`, or `None` for none.
pub fn mean(xs: &[f64]) -> Option<f64> {
    if xs.is_empty() {
        return None;
    }
    let mut sum = 0.0;
    for x in xs {
        sum += x;
    }
    Some(sum / xs.len() as f64)
}

/// Mean and standard error of `xs`, or `None` for none.
pub fn stat(xs: &[f64]) -> Option<Stat> {
    let m = mean(xs)?;
    let n = xs.len();
    let mut ss = 0.0;
    for x in xs {
        ss += (x - m) * (x - m);
    }
    let sd = if n > 1 { (ss / (n - 1) as f64).sqrt() } else { 0.0 };
    Some(Stat { n, mean: m, se: sd / (n as f64).sqrt() })
}

impl fmt::Display for Stat {
    /// How `summary.md` prints it: `mean ± se (n = …)`, both rounded to the s.e.'s third
    /// significant digit (at most 6 decimals, none below 0), 2 decimals when the s.e. is 0.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let digits = if self.se > 0.0 { (2.0 - self.se.log10().floor()).clamp(0.0, 6.0) as usize } else { 2 };
        write!(f, "{:.*} ± {:.*} (n = {})", digits, self.mean, digits, self.se, self.n)
    }
}

/// `Some(stat)` as the summary prints it, `–` for none.
pub fn cell(s: Option<Stat>) -> String {
    s.map_or_else(|| "–".to_owned(), |s| s.to_string())
}

/// Each point's mean distance to the other points, summarised over the points.
pub fn spread(points: &[(f64, f64)]) -> Option<Stat> {
    let n = points.len();
    if n < 2 {
        return None;
    }
    let mut per_point = Vec::with_capacity(n);
    for i in 0..n {
        let mut sum = 0.0;
        for j in 0..n {
            if j != i {
                sum += (points[i].0 - points[j].0).hypot(points[i].1 - points[j].1);
            }
        }
        per_point.push(sum / (n - 1) as f64);
    }
    stat(&per_point)
}

/// Asserts `line` is one whole line of `summary`.
pub fn assert_line(summary: &str, line: &str, what: &str) {
    assert!(summary.lines().any(|l| l == line), "{what}: summary.md has no line\n  {line}\nit reads:\n{summary}");
}

/// Asserts some line of `summary` starts with `prefix`.
pub fn assert_line_starts(summary: &str, prefix: &str, what: &str) {
    assert!(
        summary.lines().any(|l| l.starts_with(prefix)),
        "{what}: summary.md has no line starting\n  {prefix}\nit reads:\n{summary}"
    );
}

// ---------------------------------------------------------------------------------------------
// PNG
// ---------------------------------------------------------------------------------------------

/// A complete PNG of `size` pixels with something drawn: the signature, an IHDR of that width
/// and height first, chunks whose lengths add up to the file, IDAT data more than a blank
/// picture compresses to (about w·h/200 bytes for white), and IEND last.
pub fn check_png(path: &Path, size: (u32, u32)) {
    let what = path.display();
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{what}: not a PNG signature");
    let mut at = 8;
    let mut chunks = Vec::new();
    let mut idat = 0usize;
    while at + 12 <= b.len() {
        let len = u32::from_be_bytes(b[at..at + 4].try_into().unwrap()) as usize;
        let kind = String::from_utf8_lossy(&b[at + 4..at + 8]).into_owned();
        assert!(at + 12 + len <= b.len(), "{what}: chunk {kind} runs past the end of the file");
        if chunks.is_empty() {
            assert_eq!((kind.as_str(), len), ("IHDR", 13), "{what}: the first chunk is not a 13-byte IHDR");
            let w = u32::from_be_bytes(b[at + 8..at + 12].try_into().unwrap());
            let h = u32::from_be_bytes(b[at + 12..at + 16].try_into().unwrap());
            assert_eq!((w, h), size, "{what}: PNG size");
        }
        if kind == "IDAT" {
            idat += len;
        }
        chunks.push(kind);
        at += 12 + len;
    }
    assert_eq!(at, b.len(), "{what}: trailing bytes after the last chunk");
    assert_eq!(chunks.last().map(String::as_str), Some("IEND"), "{what}: no IEND at the end: {chunks:?}");
    let blank = (size.0 as usize * size.1 as usize) / 50;
    assert!(idat > blank, "{what}: {idat} bytes of image data for {size:?}: blank?");
}

// ---------------------------------------------------------------------------------------------
// SVG
// ---------------------------------------------------------------------------------------------

/// One element of an SVG: its tag, its attributes and, for `<text>`, its text.
#[derive(Debug, Clone)]
pub struct El {
    pub tag: String,
    pub attrs: Vec<(String, String)>,
    pub text: String,
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<").replace("&gt;", ">").replace("&quot;", "\"").replace("&apos;", "'").replace("&amp;", "&")
}

impl El {
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }
    fn is(&self, key: &str, value: &str) -> bool {
        self.attr(key) == Some(value)
    }
    /// A numeric attribute; panics if absent.
    pub fn num(&self, key: &str) -> f64 {
        let v = self.attr(key).unwrap_or_else(|| panic!("<{}> has no `{key}`: {self:?}", self.tag));
        v.parse().unwrap_or_else(|_| panic!("<{}> `{key}` is `{v}`", self.tag))
    }
    /// The `points` of a polyline or polygon.
    pub fn points(&self) -> Vec<(f64, f64)> {
        self.attr("points")
            .unwrap_or("")
            .split_whitespace()
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap_or_else(|| panic!("bad point `{p}`"));
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect()
    }
    /// Stroked in `colour` (`#RRGGBB`) with `width`.
    pub fn stroked(&self, colour: &str, width: &str) -> bool {
        self.is("stroke", colour) && self.is("stroke-width", width)
    }
    /// Filled with `colour` at `opacity`.
    pub fn filled(&self, colour: &str, opacity: &str) -> bool {
        self.is("fill", colour) && self.is("opacity", opacity)
    }
}

/// An SVG as the flat list of its elements, in drawing order.
#[derive(Debug, Clone)]
pub struct Svg {
    pub els: Vec<El>,
}

impl Svg {
    pub fn read(path: &Path) -> Svg {
        let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"), "{}: not a whole SVG", path.display());
        Svg::parse(&text)
    }

    pub fn parse(text: &str) -> Svg {
        let mut els = Vec::new();
        let mut i = 0;
        while let Some(off) = text[i..].find('<') {
            let start = i + off;
            let end = start + text[start..].find('>').expect("an unclosed tag");
            let inner = &text[start + 1..end];
            i = end + 1;
            if inner.starts_with(['/', '?', '!']) {
                continue;
            }
            let closed = inner.ends_with('/');
            let inner = inner.trim_end_matches('/');
            let (tag, mut rest) = inner.split_once(char::is_whitespace).unwrap_or((inner, ""));
            let mut attrs = Vec::new();
            while let Some((key, after)) = rest.split_once("=\"") {
                let (value, after) = after.split_once('"').expect("an unclosed attribute");
                attrs.push((key.trim().to_owned(), unescape(value)));
                rest = after;
            }
            let mut content = String::new();
            if tag == "text" && !closed {
                let close = text[i..].find("</text>").expect("an unclosed <text>");
                content = unescape(text[i..i + close].trim());
                i += close;
            }
            els.push(El { tag: tag.to_owned(), attrs, text: content });
        }
        Svg { els }
    }

    /// The `(width, height)` of the root element.
    pub fn size(&self) -> (u32, u32) {
        let root = &self.els[0];
        assert_eq!(root.tag, "svg");
        (root.num("width") as u32, root.num("height") as u32)
    }

    /// The part of the picture from the text `first` to the text `next` (or the end).
    pub fn between(&self, first: &str, next: Option<&str>) -> Part<'_> {
        let a = self
            .els
            .iter()
            .position(|e| e.tag == "text" && e.text == first)
            .unwrap_or_else(|| panic!("no text `{first}`"));
        let b = next.map_or(self.els.len(), |n| {
            a + self.els[a..]
                .iter()
                .position(|e| e.tag == "text" && e.text == n)
                .unwrap_or_else(|| panic!("no text `{n}` after `{first}`"))
        });
        Part { els: &self.els[a..b] }
    }

    pub fn all(&self) -> Part<'_> {
        Part { els: &self.els }
    }

    /// Splits at the texts `titles` (in drawing order): one part per title.
    pub fn parts(&self, titles: &[String]) -> Vec<Part<'_>> {
        (0..titles.len()).map(|k| self.between(&titles[k], titles.get(k + 1).map(String::as_str))).collect()
    }
}

/// Tick labels as `(value, pixel)`.
pub type Ticks = Vec<(f64, f64)>;

/// A run of consecutive elements (one panel of a figure).
#[derive(Debug, Clone, Copy)]
pub struct Part<'a> {
    pub els: &'a [El],
}

impl<'a> Part<'a> {
    pub fn texts(&self) -> impl Iterator<Item = &'a El> + 'a {
        self.els.iter().filter(|e| e.tag == "text")
    }
    /// How many `<text>` elements say exactly `s`.
    pub fn count_text(&self, s: &str) -> usize {
        self.texts().filter(|e| e.text == s).count()
    }
    pub fn assert_text(&self, s: &str, what: &str) {
        let n = self.count_text(s);
        let all: Vec<&str> = self.texts().map(|e| e.text.as_str()).collect();
        assert!(n >= 1, "{what}: no text `{s}`; the texts are {all:?}");
    }
    pub fn with_tag(&self, tag: &'a str) -> impl Iterator<Item = &'a El> + 'a {
        self.els.iter().filter(move |e| e.tag == tag)
    }
    /// The numeric labels of the x axis (`middle`-anchored, below their ticks) as
    /// `(value, pixel x)`, and of the y axis (`end`-anchored, left of the axis) as
    /// `(value, pixel y)`.
    pub fn ticks(&self) -> (Ticks, Ticks) {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for t in self.texts() {
            let Ok(v) = t.text.parse::<f64>() else { continue };
            match (t.attr("text-anchor"), t.attr("dy")) {
                (Some("middle"), Some("0.76em")) => xs.push((v, t.num("x"))),
                (Some("end"), _) => ys.push((v, t.num("y"))),
                _ => {}
            }
        }
        (xs, ys)
    }
    /// The x and y axes, fitted to the tick labels; panics with fewer than two of either.
    pub fn axes(&self, log_y: bool, what: &str) -> (Axis, Axis) {
        let (xs, ys) = self.ticks();
        (Axis::fit(&xs, false, &format!("{what}: x axis")), Axis::fit(&ys, log_y, &format!("{what}: y axis")))
    }
}

/// An axis as the map from a value to a pixel, fitted to two tick labels.
#[derive(Debug, Clone, Copy)]
pub struct Axis {
    v0: f64,
    p0: f64,
    v1: f64,
    p1: f64,
    log: bool,
}

/// Pixels are whole numbers (plotters rounds each coordinate), tick labels too: two roundings
/// in the fit and one in the point.
pub const PX: f64 = 2.0;

impl Axis {
    /// Fits the two labels furthest apart in value; at least two distinct labels are needed.
    pub fn fit(ticks: &[(f64, f64)], log: bool, what: &str) -> Axis {
        let lo = ticks.iter().copied().min_by(|a, b| a.0.total_cmp(&b.0));
        let hi = ticks.iter().copied().max_by(|a, b| a.0.total_cmp(&b.0));
        let (Some(lo), Some(hi)) = (lo, hi) else { panic!("{what}: no numeric tick labels") };
        assert!(ticks.len() >= 2 && hi.0 > lo.0, "{what}: fewer than two tick labels: {ticks:?}");
        let a = Axis { v0: lo.0, p0: lo.1, v1: hi.0, p1: hi.1, log };
        // Every other label sits where the fit puts its value: the axis is linear (or log).
        for &(v, p) in ticks {
            assert!((a.px(v) - p).abs() <= PX, "{what}: tick `{v}` at {p} px, the axis puts it at {:.1}", a.px(v));
        }
        a
    }
    /// The pixel of value `v`.
    pub fn px(&self, v: f64) -> f64 {
        let f = |x: f64| if self.log { x.ln() } else { x };
        self.p0 + (f(v) - f(self.v0)) / (f(self.v1) - f(self.v0)) * (self.p1 - self.p0)
    }
}

/// Asserts the pixel `got` shows the point `want` (values) on `axes`.
pub fn assert_at(got: (f64, f64), want: (f64, f64), axes: (Axis, Axis), what: &str) {
    let (x, y) = (axes.0.px(want.0), axes.1.px(want.1));
    assert!(
        (got.0 - x).abs() <= PX && (got.1 - y).abs() <= PX,
        "{what}: drawn at ({}, {}) px, the value ({}, {}) is at ({x:.1}, {y:.1}) px",
        got.0,
        got.1,
        want.0,
        want.1
    );
}

/// `#RRGGBB` of series `i` (the figures' palette).
/// The palette index of series `i` named `label`: a navigation agent's own (the same in every
/// figure), else its place.
pub fn series_colour(label: &str, i: usize) -> usize {
    label.parse::<soda_shared::NavAgent>().map_or(i, |k| k.index())
}

pub fn colour(i: usize) -> String {
    let c = soda_launch::plot::colour(i);
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

// ---------------------------------------------------------------------------------------------
// Figure checkers
// ---------------------------------------------------------------------------------------------

/// One learning curve as it should be drawn: its legend label and its points, each
/// `(x, mean, mean − se, mean + se)`.
#[derive(Debug, Clone)]
pub struct ExpectedCurve {
    pub label: String,
    pub points: Vec<(f64, f64, f64, f64)>,
}

/// A learning-curves figure: the title and axis labels; per curve, in order, a 2-px line in
/// its colour through every point at its value, its band (a polygon of twice the points, upper
/// edge then lower), its legend entry (label and a 3-px swatch); numeric tick labels on both
/// axes (those of the log axis 1-2-5 values, or every digit's where fewer than three of those fit).
pub fn check_curves(
    svg: &Svg,
    title: &str,
    x_label: &str,
    y_label: &str,
    log_y: bool,
    curves: &[ExpectedCurve],
    what: &str,
) {
    let all = svg.all();
    for t in [title, x_label, y_label] {
        all.assert_text(t, what);
    }
    let axes = all.axes(log_y, what);
    if log_y {
        // 1-2-5 values, or, where fewer than three of those fall on the axis, every digit's.
        let mantissas: Vec<f64> = all.ticks().1.iter().map(|(v, _)| v / 10f64.powf(v.log10().floor())).collect();
        let is = |m: f64, ks: &[f64]| ks.iter().any(|k| (m - k).abs() < 1e-9);
        let one_two_five = mantissas.iter().filter(|&&m| is(m, &[1.0, 2.0, 5.0])).count();
        for (&m, (v, _)) in mantissas.iter().zip(all.ticks().1) {
            assert!(
                is(m, &[1.0, 2.0, 5.0]) || (one_two_five < 3 && is(m, &[3.0, 4.0, 6.0, 7.0, 8.0, 9.0])),
                "{what}: log tick {v} is not 1, 2 or 5 × 10^k, nor a digit's on an axis with fewer than three of those"
            );
        }
    }
    let used: Vec<usize> = curves.iter().enumerate().map(|(i, c)| series_colour(&c.label, i)).collect();
    for (c, &ci) in curves.iter().zip(&used) {
        let col = colour(ci);
        let w = format!("{what}, curve `{}`", c.label);
        assert_eq!(all.count_text(&c.label), 1, "{w}: one legend label");
        let lines: Vec<&El> = all.with_tag("polyline").filter(|e| e.stroked(&col, "2")).collect();
        assert_eq!(lines.len(), 1, "{w}: one line in {col}");
        let pts = lines[0].points();
        assert_eq!(pts.len(), c.points.len(), "{w}: one vertex per curve point");
        for (k, (&got, &(x, m, _, _))) in pts.iter().zip(&c.points).enumerate() {
            assert_at(got, (x, m), axes, &format!("{w}, point {k}"));
        }
        let bands: Vec<&El> = all.with_tag("polygon").filter(|e| e.filled(&col, "0.25")).collect();
        assert_eq!(bands.len(), 1, "{w}: one ±1 s.e. band");
        let band = bands[0].points();
        assert_eq!(band.len(), 2 * c.points.len(), "{w}: band vertices");
        let n = c.points.len();
        for (k, &(x, _, lo, hi)) in c.points.iter().enumerate() {
            assert_at(band[k], (x, hi), axes, &format!("{w}, band top {k}"));
            assert_at(band[2 * n - 1 - k], (x, lo), axes, &format!("{w}, band bottom {k}"));
        }
        let swatches = all.with_tag("polyline").filter(|e| e.stroked(&col, "3") && e.points().len() == 2).count();
        assert_eq!(swatches, 1, "{w}: one legend swatch");
    }
    // Nothing else is drawn in a series colour.
    let extra = all
        .with_tag("polyline")
        .filter(|e| (0..5).filter(|i| !used.contains(i)).any(|i| e.stroked(&colour(i), "2")))
        .count();
    assert_eq!(extra, 0, "{what}: lines beyond the {} curves", curves.len());
}

/// One panel of a bar chart as it should be drawn.
#[derive(Debug, Clone)]
pub struct ExpectedPanel {
    pub title: String,
    pub y_label: String,
    pub categories: Vec<String>,
    /// Per series: its label and a value per category.
    pub series: Vec<(String, Vec<Option<Stat>>)>,
}

/// A bar chart: the title; per panel its title, y label, numeric y ticks, each category's name
/// and each series' legend label once; per series, in its colour, one bar per value, in its
/// category's group at its slot, from 0 to the mean, and an error bar from mean − se (at least
/// 0) to mean + se.
pub fn check_bars(svg: &Svg, title: &str, panels: &[ExpectedPanel], what: &str) {
    svg.all().assert_text(title, what);
    let titles: Vec<String> = panels.iter().map(|p| p.title.clone()).collect();
    for (p, part) in panels.iter().zip(svg.parts(&titles)) {
        let w = format!("{what}, panel `{}`", p.title);
        part.assert_text(&p.y_label, &w);
        for c in &p.categories {
            assert_eq!(part.count_text(c), 1, "{w}: category `{c}` labelled once");
        }
        for (s, _) in &p.series {
            assert_eq!(part.count_text(s), 1, "{w}: legend label `{s}`");
        }
        let (_, yt) = part.ticks();
        let y = Axis::fit(&yt, false, &format!("{w}: y axis"));
        // The category names sit under the middle of their groups: x = ci + 0.5.
        let cat_x: Vec<(f64, f64)> = p
            .categories
            .iter()
            .enumerate()
            .map(|(ci, c)| (ci as f64 + 0.5, part.texts().find(|e| &e.text == c).unwrap().num("x")))
            .collect();
        let x = if cat_x.len() >= 2 { Some(Axis::fit(&cat_x, false, &format!("{w}: categories"))) } else { None };
        let bar_w = 0.8 / p.series.len() as f64;
        let whiskers: Vec<&El> =
            part.with_tag("polyline").filter(|e| e.stroked("#000000", "2") && e.points().len() == 6).collect();
        let mut whisker = whiskers.iter();
        for (si, (label, values)) in p.series.iter().enumerate() {
            let ws = format!("{w}, series `{label}`");
            let col = colour(series_colour(label, si));
            let bars: Vec<&El> = part.with_tag("rect").filter(|e| e.filled(&col, "0.8")).collect();
            let present: Vec<(usize, Stat)> =
                values.iter().enumerate().filter_map(|(ci, v)| v.map(|v| (ci, v))).collect();
            assert_eq!(bars.len(), present.len(), "{ws}: one bar per value");
            for (bar, &(ci, v)) in bars.iter().zip(&present) {
                let wc = format!("{ws}, `{}`", p.categories[ci]);
                let (top, bottom) = (bar.num("y"), bar.num("y") + bar.num("height"));
                assert!(
                    (top - y.px(v.mean.max(0.0))).abs() <= PX,
                    "{wc}: bar top at {top} px, mean {} at {:.1}",
                    v.mean,
                    y.px(v.mean)
                );
                assert!((bottom - y.px(0.0)).abs() <= PX, "{wc}: bar bottom at {bottom} px, 0 at {:.1}", y.px(0.0));
                if let Some(x) = x {
                    let centre = bar.num("x") + bar.num("width") / 2.0;
                    let want = x.px(ci as f64 + 0.1 + (si as f64 + 0.46) * bar_w);
                    assert!((centre - want).abs() <= PX, "{wc}: bar centred at {centre} px, its slot at {want:.1}");
                }
                let e = whisker.next().unwrap_or_else(|| panic!("{wc}: no error bar"));
                let pts = e.points();
                let (lo, hi) = (v.mean - v.se, v.mean + v.se);
                assert!(
                    (pts[2].1 - y.px(lo.max(0.0))).abs() <= PX,
                    "{wc}: error bar from {} px, mean − se at {:.1}",
                    pts[2].1,
                    y.px(lo.max(0.0))
                );
                assert!(
                    (pts[3].1 - y.px(hi)).abs() <= PX,
                    "{wc}: error bar to {} px, mean + se at {:.1}",
                    pts[3].1,
                    y.px(hi)
                );
            }
        }
        assert!(whisker.next().is_none(), "{w}: more error bars than bars");
    }
}

/// The centres of the crosses (two crossing `<line>`s each) stroked in `colour`, in order.
pub fn crosses(part: &Part<'_>, colour: &str) -> Vec<(f64, f64)> {
    let lines: Vec<&El> = part.with_tag("line").filter(|e| e.stroked(colour, "2")).collect();
    assert!(lines.len().is_multiple_of(2), "an odd number of cross strokes in {colour}");
    lines
        .chunks(2)
        .map(|l| {
            let c = |e: &El| ((e.num("x1") + e.num("x2")) / 2.0, (e.num("y1") + e.num("y2")) / 2.0);
            let (a, b) = (c(l[0]), c(l[1]));
            assert!((a.0 - b.0).abs() < 0.6 && (a.1 - b.1).abs() < 0.6, "strokes {l:?} do not cross");
            a
        })
        .collect()
}

/// The centres of the open circles of radius `r` px.
pub fn circles(part: &Part<'_>, r: &str) -> Vec<(f64, f64)> {
    part.with_tag("circle").filter(|e| e.attr("r") == Some(r)).map(|e| (e.num("cx"), e.num("cy"))).collect()
}
