//! Trajectory following (tf): the summary's numbers from the rows, Figs. 3 and 4 read back.

use super::*;

const PLACES: [(&str, &str); 3] = [("tf_top_left", "top left"), ("tf_top_right", "top right"), ("tf_stem", "stem")];

pub(super) fn check_tf(run: &Run) {
    let p = &run.manifest.config.protocol;
    let last = p.compare_last as usize;
    // The rows compared: the macro's runs, the learned option's last `compare_last`.
    let compared = |agent: &str, place: &str| -> Vec<&ExpRow> {
        let u = run.manifest.units.iter().find(|u| u.agent == agent && u.condition == place).unwrap();
        let rs = run.rows_of(u);
        assert_eq!(rs.len() as u32, if agent == "learned" { p.episodes } else { p.macro_runs });
        if agent == "learned" { rs[rs.len() - last..].to_vec() } else { rs }
    };
    let ends = |rs: &[&ExpRow]| -> Vec<(f64, f64)> {
        rs.iter().map(|r| (f64::from(r.end_pose[0]), f64::from(r.end_pose[1]))).collect()
    };
    let agents = [("macro", "open-loop TF macro"), ("learned", "learned TF option")];
    let mut length: Vec<Vec<Option<Stat>>> = vec![Vec::new(); 2];
    let mut spreads: Vec<Vec<Option<Stat>>> = vec![Vec::new(); 2];
    for (place, nice) in PLACES {
        for (ai, (agent, _)) in agents.iter().enumerate() {
            let rs = compared(agent, place);
            length[ai].push(stat(&rs.iter().map(|r| r.steps as f64).collect::<Vec<_>>()));
            spreads[ai].push(spread(&ends(&rs)));
        }
        let i = length[0].len() - 1;
        run.line(&format!(
            "| {nice} | {} | {} | {} | {} |",
            cell(length[0][i]),
            cell(length[1][i]),
            cell(spreads[0][i]),
            cell(spreads[1][i])
        ));
        let (m, l) = (length[0][i].unwrap(), length[1][i].unwrap());
        run.line_starts(&format!(
            "- {nice}: learned runs are {} than the macro's ({:.1} vs {:.1} steps, {:.2}×; ",
            if l.mean > m.mean { "longer" } else { "NOT longer" },
            l.mean,
            m.mean,
            l.mean / m.mean
        ));
        let (m, l) = (spreads[0][i].unwrap(), spreads[1][i].unwrap());
        run.line_starts(&format!(
            "- {nice}: learned end points are {} ({:.2} vs {:.2} m mean distance; ",
            if l.mean < m.mean { "closer together" } else { "NOT closer together" },
            l.mean,
            m.mean
        ));
    }

    // Fig. 3: run lengths and spreads as bars.
    let categories: Vec<String> = PLACES.iter().map(|(_, n)| (*n).to_owned()).collect();
    let series = |values: &[Vec<Option<Stat>>]| -> Vec<(String, Vec<Option<Stat>>)> {
        agents.iter().zip(values).map(|((_, label), v)| ((*label).to_owned(), v.clone())).collect()
    };
    let svg = run.figure("fig3_lengths_and_spread", (900, 60 + 2 * 380));
    check_bars(
        &svg,
        "Trajectory lengths and end-point clustering (cf. Fig. 3)",
        &[
            ExpectedPanel {
                title: "Run length".into(),
                y_label: "steps per run (± 1 s.e.)".into(),
                categories: categories.clone(),
                series: series(&length),
            },
            ExpectedPanel {
                title: "Mean distance between end points".into(),
                y_label: "m (± 1 s.e. over points)".into(),
                categories,
                series: series(&spreads),
            },
        ],
        "tf: fig3_lengths_and_spread",
    );

    // Fig. 4: every compared end point as a cross in its place's colour, the places as circles.
    let map = soda_sim::Map::open(&run.manifest.config.map).unwrap();
    let svg = run.figure("fig4_end_points", map_figure_size(&map, 2));
    svg.all().assert_text("Trajectory-following end points (cf. Fig. 4)", "tf: fig4_end_points");
    let titles = vec![
        format!("open-loop TF macro: end points of {} runs", p.macro_runs),
        format!("learned TF option: end points of the last {} runs", p.compare_last),
    ];
    for ((agent, _), part) in agents.iter().zip(svg.parts(&titles)) {
        let what = format!("tf: fig4_end_points, {agent}");
        let axes = part.axes(false, &what);
        for (i, (place, nice)) in PLACES.iter().enumerate() {
            assert_eq!(part.count_text(&format!("from {nice}")), 1, "{what}: legend of {nice}");
            let want = ends(&compared(agent, place));
            let got = crosses(&part, &colour(i));
            assert_eq!(got.len(), want.len() + 1, "{what}: a cross per end point from {nice}, and one in the legend");
            for (k, (&g, &e)) in got.iter().zip(&want).enumerate() {
                assert_at(g, e, axes, &format!("{what}: end point {k} from {nice}"));
            }
        }
        // The map's named places, drawn in name order: the three start places.
        let got = circles(&part, "6");
        assert_eq!(got.len(), PLACES.len(), "{what}: a circle per start place");
        for (g, (place, q)) in got.iter().zip(&map.places) {
            assert!(PLACES.iter().any(|(p, _)| p == place), "{what}: unexpected place {place}");
            assert_at(*g, (q.x, q.y), axes, &format!("{what}: place {place}"));
        }
        assert_eq!(part.with_tag("rect").filter(|e| e.filled("#2CA02C", "0.3")).count(), 0, "{what}: no goal drawn");
    }
}
