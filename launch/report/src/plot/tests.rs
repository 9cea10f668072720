use super::*;
use crate::stats::{learning_curve, summarize};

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
            Curve { label: "primitive".into(), points: learning_curve(&a, 10) },
            Curve { label: "options".into(), points: learning_curve(&b, 10) },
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
            series: vec![BarSeries { label: "s".into(), values: vec![None] }],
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
                        values: vec![s(&[10.0, 14.0]), s(&[12.0, 20.0]), s(&[30.0, 34.0])],
                    },
                    BarSeries {
                        label: "learned option".into(),
                        values: vec![s(&[40.0, 44.0]), None, s(&[35.0, 39.0])],
                    },
                ],
            },
            BarPanel {
                title: "End-point spread".into(),
                y_label: "mean distance (m)".into(),
                categories: vec!["a".into()],
                series: vec![BarSeries { label: "x".into(), values: vec![s(&[1.0, 1.5, 0.5])] }],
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
fn log_ticks_are_one_two_five_within_range() {
    assert_eq!(log_ticks(1500.0, 12_000.0), vec![2000.0, 5000.0, 10_000.0]);
    assert_eq!(log_ticks(0.9, 25.0), vec![1.0, 2.0, 5.0, 10.0, 20.0]);
    assert!(log_ticks(0.0, 10.0).is_empty());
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
