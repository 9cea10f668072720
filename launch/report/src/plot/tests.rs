use super::*;
use crate::stats::{Summary, learning_curve, summarize};

/// A valid SVG ends with `</svg>`; a valid PNG decodes to the figure's size.
fn check_written(w: &Written, size: (u32, u32)) {
    // `SODA_PLOT_KEEP=DIR` keeps a copy of each test figure, to look at.
    if let Ok(d) = std::env::var("SODA_PLOT_KEEP") {
        std::fs::copy(&w.png, std::path::Path::new(&d).join(w.png.file_name().unwrap())).unwrap();
    }
    let svg = std::fs::read_to_string(&w.svg).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{}", &svg[..svg.len().min(200)]);
    assert!(svg.contains("<text"), "the SVG has no text: fonts missing?");
    let bytes = std::fs::read(&w.png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    // IHDR: width and height, big-endian, at bytes 16..24.
    let wd = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let ht = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((wd, ht), size);
    // A blank image compresses to almost nothing; a drawn one does not.
    assert!(bytes.len() > 5_000, "png of {} bytes", bytes.len());
}

fn curves(log_y: bool) -> LearningCurves {
    let a: Vec<Vec<f64>> =
        (0..5).map(|t| (0..200).map(|e| 3000.0 / (1.0 + e as f64 * 0.1) + t as f64 * 20.0).collect()).collect();
    let b: Vec<Vec<f64>> =
        (0..5).map(|t| (0..200).map(|e| 800.0 / (1.0 + e as f64 * 0.3) + 30.0 + t as f64).collect()).collect();
    LearningCurves {
        title: "Test curves".into(),
        x_label: "episode".into(),
        y_label: "steps per episode".into(),
        log_y,
        curves: vec![
            Curve { label: "primitive".into(), colour: 0, points: learning_curve(&a, 10) },
            Curve { label: "options".into(), colour: 2, points: learning_curve(&b, 10) },
        ],
    }
}

#[test]
fn learning_curves_write_svg_and_png() {
    let dir = tempfile::tempdir().unwrap();
    for log_y in [false, true] {
        let fig = curves(log_y);
        let w = learning_curves(&dir.path().join(format!("curves-{log_y}")), &fig).unwrap();
        check_written(&w, fig.size());
    }
}

/// A curve is drawn in the colour it names, wherever it stands in the list: an agent keeps its
/// colour in a figure that lacks the agents before it (Fig. 9 has no macros).
#[test]
fn a_curve_takes_the_colour_it_names_not_its_place() {
    let dir = tempfile::tempdir().unwrap();
    let mut fig = curves(false);
    fig.curves.remove(0);
    let w = learning_curves(&dir.path().join("one"), &fig).unwrap();
    let svg = std::fs::read_to_string(&w.svg).unwrap();
    assert!(svg.contains(&hex(PALETTE[2])), "the options curve in the third colour");
    assert!(!svg.contains(&hex(PALETTE[0])), "not in the first, though it is the first curve");
}

#[test]
fn empty_figures_are_refused_before_any_file_is_made() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("empty");
    let fig = LearningCurves { curves: vec![], ..curves(false) };
    let err = learning_curves(&stem, &fig).unwrap_err();
    assert!(matches!(err, PlotError::NoData { .. }), "{err}");
    assert!(!stem.with_extension("svg").exists());
    let bad = BarChart {
        title: "x".into(),
        panels: vec![BarPanel {
            title: "p".into(),
            y_label: "y".into(),
            categories: vec!["a".into(), "b".into()],
            series: vec![BarSeries { label: "s".into(), colour: 0, values: vec![None] }],
            bound: None,
        }],
    };
    let msg = bar_chart(&stem, &bad).unwrap_err().to_string();
    assert!(msg.contains("1 values for 2 categories"), "{msg}");
}

#[test]
fn bar_chart_writes_svg_and_png() {
    let dir = tempfile::tempdir().unwrap();
    let s = |xs: &[f64]| summarize(xs);
    let fig = BarChart {
        title: "Trajectory following".into(),
        panels: vec![
            BarPanel {
                title: "Run length".into(),
                y_label: "steps".into(),
                categories: vec!["top left".into(), "top right".into(), "stem".into()],
                series: vec![
                    BarSeries {
                        label: "open-loop macro".into(),
                        colour: 0,
                        values: vec![s(&[10.0, 14.0]), s(&[12.0, 20.0]), s(&[30.0, 34.0])],
                    },
                    BarSeries {
                        label: "learned option".into(),
                        colour: 1,
                        values: vec![s(&[40.0, 44.0]), None, s(&[35.0, 39.0])],
                    },
                ],
                bound: None,
            },
            BarPanel {
                title: "End-point spread".into(),
                y_label: "mean distance (m)".into(),
                categories: vec!["a".into()],
                series: vec![BarSeries { label: "x".into(), colour: 0, values: vec![s(&[1.0, 1.5, 0.5])] }],
                bound: None,
            },
        ],
    };
    let w = bar_chart(&dir.path().join("sub/bars"), &fig).unwrap();
    check_written(&w, fig.size());
}

#[test]
fn map_overlay_writes_svg_and_png() {
    let dir = tempfile::tempdir().unwrap();
    let map = std::sync::Arc::new(soda_sim::Map::builtin("tmaze").unwrap());
    let base = MapPanel {
        title: "end points".into(),
        map,
        point_sets: vec![
            PointSet {
                label: "from top left".into(),
                points: (0..20).map(|i| (3.0 + 0.1 * i as f64, 5.0 + 0.02 * i as f64)).collect(),
            },
            PointSet { label: "from stem".into(), points: vec![(5.0, 1.0), (5.2, 1.1)] },
        ],
        routes: vec![],
    };
    let route = MapPanel {
        title: "route".into(),
        point_sets: vec![],
        routes: vec![Route {
            label: "options agent".into(),
            path: vec![(1.0, 5.0), (3.0, 5.0), (5.0, 5.0), (5.0, 3.0), (5.0, 0.5)],
            decisions: vec![(1.0, 5.0, 0.0), (5.0, 5.0, -std::f64::consts::FRAC_PI_2)],
        }],
        ..base.clone()
    };
    let fig = MapOverlay { title: "Overlay".into(), panels: vec![base, route] };
    let w = map_overlay(&dir.path().join("overlay"), &fig).unwrap();
    check_written(&w, fig.size());
}

#[test]
fn log_ticks_are_one_two_five_within_range_or_every_digit_where_few() {
    assert_eq!(log_ticks(1500.0, 12_000.0), vec![2000.0, 5000.0, 10_000.0]);
    assert_eq!(log_ticks(0.9, 25.0), vec![1.0, 2.0, 5.0, 10.0, 20.0]);
    assert!(log_ticks(0.0, 10.0).is_empty());
    // A flat curve at ACES's 30,000-step timeout: its axis (24,000 to 96,000) still labels it.
    assert_eq!(log_ticks(24_000.0, 96_000.0), (3..=9).map(|m| m as f64 * 10_000.0).collect::<Vec<_>>());
}

#[test]
fn ticks_drop_needless_digits() {
    assert_eq!(tick(10000.0), "10000");
    assert_eq!(tick(2.5), "2.5");
    assert_eq!(tick(0.05), "0.05");
    assert_eq!(tick(-5.0), "-5");
}

#[test]
fn beams_span_right_to_left_through_forward() {
    let (x, y) = beam_end(0, 180, 2.0, 180.0);
    assert!((x - 2.0).abs() < 1e-12 && y.abs() < 1e-12);
    let (x, y) = beam_end(179, 180, 2.0, 180.0);
    assert!((x + 2.0).abs() < 1e-12 && y.abs() < 1e-12);
    // The middle of an odd fan points straight ahead.
    let (x, y) = beam_end(45, 91, 3.0, 180.0);
    assert!(x.abs() < 1e-12 && (y - 3.0).abs() < 1e-12);
}

#[test]
fn polar_prototypes_write_svg_and_png() {
    let dir = tempfile::tempdir().unwrap();
    // A corridor seen end-on: walls 1 m either side, open ahead.
    let corridor: Vec<f32> = (0..180)
        .map(|k| {
            let a = (-90.0 + k as f64 * 180.0 / 179.0f64).to_radians();
            (1.0 / a.sin().abs().max(1e-3)).min(8.0) as f32
        })
        .collect();
    let fig = PolarPrototypes {
        title: "Prototypes".into(),
        max_range: 8.0,
        fov_deg: 180.0,
        prototypes: vec![
            Prototype { label: "corridor".into(), ranges: corridor },
            Prototype { label: "open".into(), ranges: vec![8.0; 180] },
        ],
    };
    let w = polar_prototypes(&dir.path().join("polar"), &fig).unwrap();
    check_written(&w, fig.size());
}

// -----------------------------------------------------------------------------------------
// What the SVGs show: each series label, the axis labels and the title, and one drawn
// vertex, bar or marker per input value. A tiny reader of the SVG plotters writes: one
// element per tag, its attributes, and for `<text>` its text.
// -----------------------------------------------------------------------------------------

#[derive(Debug)]
struct El {
    tag: String,
    attrs: Vec<(String, String)>,
    text: String,
}

impl El {
    fn attr(&self, k: &str) -> Option<&str> {
        self.attrs.iter().find(|(a, _)| a == k).map(|(_, v)| v.as_str())
    }
    fn num(&self, k: &str) -> f64 {
        self.attr(k).and_then(|v| v.parse().ok()).unwrap_or_else(|| panic!("no numeric `{k}` in {self:?}"))
    }
    fn points(&self) -> Vec<(f64, f64)> {
        let xy = |p: &str| p.split_once(',').map(|(x, y)| (x.parse().unwrap(), y.parse().unwrap())).unwrap();
        self.attr("points").unwrap_or("").split_whitespace().map(xy).collect()
    }
    fn stroked(&self, i: usize, width: &str) -> bool {
        self.attr("stroke") == Some(hex(colour(i)).as_str()) && self.attr("stroke-width") == Some(width)
    }
    fn filled(&self, fill: &str, opacity: &str) -> bool {
        self.attr("fill") == Some(fill) && self.attr("opacity") == Some(opacity)
    }
}

fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<").replace("&gt;", ">").replace("&quot;", "\"").replace("&apos;", "'").replace("&amp;", "&")
}

fn elements(w: &Written) -> Vec<El> {
    let svg = std::fs::read_to_string(&w.svg).unwrap();
    let mut out = Vec::new();
    let mut i = 0;
    while let Some(off) = svg[i..].find('<') {
        let start = i + off;
        let end = start + svg[start..].find('>').unwrap();
        let inner = &svg[start + 1..end];
        i = end + 1;
        if inner.starts_with('/') {
            continue;
        }
        let closed = inner.ends_with('/');
        let inner = inner.trim_end_matches('/');
        let (tag, mut rest) = inner.split_once(char::is_whitespace).unwrap_or((inner, ""));
        let mut attrs = Vec::new();
        while let Some((k, after)) = rest.split_once("=\"") {
            let (v, after) = after.split_once('"').unwrap();
            attrs.push((k.trim().to_owned(), unescape(v)));
            rest = after;
        }
        let mut text = String::new();
        if tag == "text" && !closed {
            let close = svg[i..].find("</text>").unwrap();
            text = unescape(svg[i..i + close].trim());
            i += close;
        }
        out.push(El { tag: tag.to_owned(), attrs, text });
    }
    out
}

fn count_text(els: &[El], s: &str) -> usize {
    els.iter().filter(|e| e.tag == "text" && e.text == s).count()
}

/// The elements from the text `first` up to the text `next` (or the end): one panel.
fn panel<'a>(els: &'a [El], first: &str, next: Option<&str>) -> &'a [El] {
    let at = |s: &str, from: usize| {
        from + els[from..]
            .iter()
            .position(|e| e.tag == "text" && e.text == s)
            .unwrap_or_else(|| panic!("no text `{s}`"))
    };
    let a = at(first, 0);
    &els[a..next.map_or(els.len(), |n| at(n, a))]
}

/// Tick labels as `(value, pixel)`.
type Ticks = Vec<(f64, f64)>;

/// Numeric tick labels: `(value, pixel x)` under the x axis, `(value, pixel y)` left of
/// the y axis.
fn ticks(els: &[El]) -> (Ticks, Ticks) {
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for e in els.iter().filter(|e| e.tag == "text") {
        let Ok(v) = e.text.parse::<f64>() else { continue };
        match (e.attr("text-anchor"), e.attr("dy")) {
            (Some("middle"), Some("0.76em")) => xs.push((v, e.num("x"))),
            (Some("end"), _) => ys.push((v, e.num("y"))),
            _ => {}
        }
    }
    (xs, ys)
}

/// The pixel of `v` on the axis through the lowest and highest of `ticks` (log or linear).
fn pixel(ticks: &[(f64, f64)], v: f64, log: bool) -> f64 {
    let lo = ticks.iter().min_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
    let hi = ticks.iter().max_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
    assert!(hi.0 > lo.0, "fewer than two tick labels: {ticks:?}");
    let f = |x: f64| if log { x.ln() } else { x };
    lo.1 + (f(v) - f(lo.0)) / (f(hi.0) - f(lo.0)) * (hi.1 - lo.1)
}

#[test]
fn learning_curves_svg_shows_every_curve_point_with_its_labels_and_ticks() {
    let dir = tempfile::tempdir().unwrap();
    for log_y in [false, true] {
        let fig = curves(log_y);
        let els = elements(&learning_curves(&dir.path().join(format!("content-{log_y}")), &fig).unwrap());
        for t in ["Test curves", "episode", "steps per episode"] {
            assert_eq!(count_text(&els, t), 1, "log {log_y}: `{t}`");
        }
        let (xt, yt) = ticks(&els);
        assert!(xt.len() >= 3 && yt.len() >= 2, "log {log_y}: ticks {xt:?} {yt:?}");
        for c in &fig.curves {
            assert_eq!(c.points.len(), 20, "200 episodes in bins of 10");
            assert_eq!(count_text(&els, &c.label), 1, "legend label `{}`", c.label);
            let lines: Vec<&El> = els.iter().filter(|e| e.tag == "polyline" && e.stroked(c.colour, "2")).collect();
            assert_eq!(lines.len(), 1, "one line for `{}`", c.label);
            let pts = lines[0].points();
            assert_eq!(pts.len(), c.points.len(), "a vertex per point of `{}`", c.label);
            for (&(px, py), p) in pts.iter().zip(&c.points) {
                assert!((px - pixel(&xt, p.x(), false)).abs() <= 2.0, "`{}` x {} at {px} px", c.label, p.x());
                let want = pixel(&yt, p.summary.mean, log_y);
                assert!((py - want).abs() <= 2.0, "`{}` mean {} at {py} px, not {want:.1}", c.label, p.summary.mean);
            }
            let band: Vec<&El> =
                els.iter().filter(|e| e.tag == "polygon" && e.filled(&hex(colour(c.colour)), "0.25")).collect();
            assert_eq!(band.len(), 1);
            assert_eq!(band[0].points().len(), 2 * c.points.len(), "band of `{}`: upper and lower edge", c.label);
            let swatch = els.iter().filter(|e| e.tag == "polyline" && e.stroked(c.colour, "3")).count();
            assert_eq!(swatch, 1, "legend swatch of `{}`", c.label);
        }
    }
}

#[test]
fn bar_chart_svg_shows_one_bar_and_error_bar_per_value() {
    let dir = tempfile::tempdir().unwrap();
    let s = |xs: &[f64]| summarize(xs);
    let fig = BarChart {
        title: "Known bars".into(),
        panels: vec![
            BarPanel {
                title: "Lengths".into(),
                y_label: "steps".into(),
                categories: vec!["top left".into(), "top right".into(), "stem".into()],
                series: vec![
                    BarSeries {
                        label: "macro".into(),
                        colour: 0,
                        values: vec![s(&[10.0, 14.0]), s(&[100.0, 120.0]), s(&[30.0, 34.0])],
                    },
                    BarSeries {
                        label: "learned".into(),
                        colour: 1,
                        values: vec![s(&[40.0, 44.0]), None, s(&[60.0, 64.0])],
                    },
                ],
                bound: None,
            },
            BarPanel {
                title: "Spread".into(),
                y_label: "m".into(),
                categories: vec!["only".into()],
                series: vec![BarSeries { label: "one".into(), colour: 0, values: vec![s(&[1.0, 1.5, 0.5])] }],
                bound: None,
            },
            BarPanel {
                title: "Rate".into(),
                y_label: "fraction".into(),
                categories: vec!["a".into(), "b".into()],
                series: vec![BarSeries { label: "r".into(), colour: 0, values: vec![s(&[0.9, 1.0]), s(&[0.4, 0.6])] }],
                bound: Some(1.0),
            },
        ],
    };
    let els = elements(&bar_chart(&dir.path().join("content-bars"), &fig).unwrap());
    assert_eq!(count_text(&els, "Known bars"), 1);
    for (k, p) in fig.panels.iter().enumerate() {
        let part = panel(&els, &p.title, fig.panels.get(k + 1).map(|q| q.title.as_str()));
        assert_eq!(count_text(part, &p.y_label), 1, "y label of `{}`", p.title);
        for c in &p.categories {
            assert_eq!(count_text(part, c), 1, "category `{c}`");
        }
        let (_, yt) = ticks(part);
        let whiskers: Vec<&El> = part
            .iter()
            .filter(|e| e.tag == "polyline" && e.attr("stroke") == Some("#000000") && e.points().len() == 6)
            .collect();
        let mut whisker = whiskers.iter();
        for (si, series) in p.series.iter().enumerate() {
            assert_eq!(count_text(part, &series.label), 1, "legend label `{}`", series.label);
            let bars: Vec<&El> = part.iter().filter(|e| e.tag == "rect" && e.filled(&hex(colour(si)), "0.8")).collect();
            let values: Vec<Summary> = series.values.iter().flatten().copied().collect();
            assert_eq!(bars.len(), values.len(), "a bar per value of `{}`", series.label);
            for (bar, v) in bars.iter().zip(&values) {
                let (top, want) = (bar.num("y"), pixel(&yt, v.mean, false));
                assert!((top - want).abs() <= 2.0, "`{}`: bar top {top} px for {} at {want:.1}", series.label, v.mean);
                let e = whisker.next().expect("an error bar per bar").points();
                let (lo, hi) = v.band();
                assert!((e[2].1 - pixel(&yt, lo, false)).abs() <= 2.0 && (e[3].1 - pixel(&yt, hi, false)).abs() <= 2.0);
            }
        }
        assert!(whisker.next().is_none(), "no error bar without a bar");
        // A bounded measure labels no tick beyond its bound, though its axis runs on above.
        let top_tick = yt.iter().map(|t| t.0).fold(f64::NEG_INFINITY, f64::max);
        match p.bound {
            Some(b) => assert_eq!(top_tick, b, "`{}`: ticks up to the bound exactly", p.title),
            None => assert!(top_tick > 0.0, "`{}`", p.title),
        }
    }
}

#[test]
fn polar_prototypes_svg_shows_one_vertex_per_beam_at_its_range() {
    let dir = tempfile::tempdir().unwrap();
    let near: Vec<f32> = (0..180).map(|k| 2.0 + (k % 30) as f32 * 0.1).collect();
    let fig = PolarPrototypes {
        title: "Known prototypes".into(),
        max_range: 8.0,
        fov_deg: 180.0,
        prototypes: vec![
            Prototype { label: "near".into(), ranges: near },
            Prototype { label: "open".into(), ranges: vec![8.0; 180] },
            Prototype { label: "few".into(), ranges: vec![4.0; 7] },
        ],
    };
    let els = elements(&polar_prototypes(&dir.path().join("content-polar"), &fig).unwrap());
    assert_eq!(count_text(&els, "Known prototypes"), 1);
    assert_eq!(count_text(&els, "m"), fig.prototypes.len(), "an x label per panel");
    for (i, p) in fig.prototypes.iter().enumerate() {
        let part = panel(&els, &p.label, fig.prototypes.get(i + 1).map(|q| q.label.as_str()));
        let (xt, yt) = ticks(part);
        let lines: Vec<&El> = part.iter().filter(|e| e.tag == "polyline" && e.stroked(i, "2")).collect();
        assert_eq!(lines.len(), 1, "one outline of `{}`", p.label);
        let pts = lines[0].points();
        assert_eq!(pts.len(), p.ranges.len(), "a vertex per beam of `{}`", p.label);
        for (k, (&(px, py), &d)) in pts.iter().zip(&p.ranges).enumerate() {
            let (x, y) = beam_end(k, p.ranges.len(), f64::from(d), fig.fov_deg);
            let (wx, wy) = (pixel(&xt, x, false), pixel(&yt, y, false));
            assert!(
                (px - wx).abs() <= 2.0 && (py - wy).abs() <= 2.0,
                "`{}` beam {k}: ({px}, {py}) px, not ({wx:.1}, {wy:.1})",
                p.label
            );
        }
    }
}

#[test]
fn map_overlay_svg_shows_every_point_route_vertex_and_decision() {
    let dir = tempfile::tempdir().unwrap();
    let sets = vec![
        PointSet { label: "from top left".into(), points: (0..20).map(|i| (1.0 + 0.4 * i as f64, 5.0)).collect() },
        PointSet { label: "from stem".into(), points: vec![(5.0, 1.0), (5.2, 2.1), (4.6, 3.0)] },
    ];
    let full = soda_sim::Map::builtin("tmaze").unwrap();
    // As the figures use them: the TF panels without the goal, the route without the places.
    let mut no_places = full.clone();
    no_places.places.clear();
    let mut no_goal = full.clone();
    no_goal.goals.clear();
    let points = MapPanel { point_sets: sets.clone(), ..MapPanel::new(std::sync::Arc::new(no_goal), "Points".into()) };
    let route = Route {
        label: "options agent".into(),
        path: vec![(1.0, 5.0), (3.0, 5.0), (5.0, 5.0), (5.0, 3.0), (5.0, 0.5)],
        decisions: vec![(1.0, 5.0, 0.0), (5.0, 5.0, -std::f64::consts::FRAC_PI_2), (5.0, 3.0, -1.5)],
    };
    let routes =
        MapPanel { routes: vec![route.clone()], ..MapPanel::new(std::sync::Arc::new(no_places), "Route".into()) };
    let fig = MapOverlay { title: "Known overlay".into(), panels: vec![points, routes] };
    let els = elements(&map_overlay(&dir.path().join("content-map"), &fig).unwrap());
    assert_eq!(count_text(&els, "Known overlay"), 1);

    let part = panel(&els, "Points", Some("Route"));
    let (xt, yt) = ticks(part);
    let at = |x: f64, y: f64| (pixel(&xt, x, false), pixel(&yt, y, false));
    for (i, set) in sets.iter().enumerate() {
        assert_eq!(count_text(part, &set.label), 1, "legend label `{}`", set.label);
        // A cross is two strokes; the legend has one more cross.
        let strokes: Vec<&El> = part.iter().filter(|e| e.tag == "line" && e.stroked(i, "2")).collect();
        assert_eq!(strokes.len(), 2 * (set.points.len() + 1), "crosses of `{}`", set.label);
        for (pair, &(x, y)) in strokes.chunks(2).zip(&set.points) {
            let c = ((pair[0].num("x1") + pair[0].num("x2")) / 2.0, (pair[0].num("y1") + pair[0].num("y2")) / 2.0);
            let (wx, wy) = at(x, y);
            assert!(
                (c.0 - wx).abs() <= 2.0 && (c.1 - wy).abs() <= 2.0,
                "`{}`: cross at {c:?}, point at ({wx:.1}, {wy:.1})",
                set.label
            );
        }
    }
    // A circle per named place of the map, and the dot at the start arrow's tail.
    assert_eq!(part.iter().filter(|e| e.tag == "circle").count(), full.places.len() + 1, "a circle per place");
    assert_eq!(part.iter().filter(|e| e.tag == "rect" && e.filled("#2CA02C", "0.3")).count(), 0, "no goal");

    let part = panel(&els, "Route", None);
    let (xt, yt) = ticks(part);
    assert_eq!(count_text(part, &route.label), 1, "the route's legend label");
    let lines: Vec<&El> = part.iter().filter(|e| e.tag == "polyline" && e.stroked(0, "2")).collect();
    assert_eq!(lines.len(), 2, "the route and its legend swatch");
    let path = lines[0].points();
    assert_eq!(path.len(), route.path.len(), "a vertex per route point");
    for (&(px, py), &(x, y)) in path.iter().zip(&route.path) {
        assert!((px - pixel(&xt, x, false)).abs() <= 2.0 && (py - pixel(&yt, y, false)).abs() <= 2.0);
    }
    let triangles =
        part.iter().filter(|e| e.tag == "polygon" && e.filled("#000000", "1") && e.points().len() == 3).count();
    assert_eq!(triangles, route.decisions.len(), "a triangle per decision");
    assert_eq!(part.iter().filter(|e| e.tag == "rect" && e.filled("#2CA02C", "0.3")).count(), 1, "the goal");
}
