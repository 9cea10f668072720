//! Hill climbing (hc): the summary's numbers from the rows, Figs. 2 and 5 read back.

use super::*;

pub(super) fn check_hc(run: &Run) {
    let p = &run.manifest.config.protocol;
    let last = p.compare_last as usize;
    let mut features: Vec<u16> = Vec::new();
    for u in &run.manifest.units {
        if let AgentSpec::HcExperiment { feature, .. } = u.spec
            && !features.contains(&feature)
        {
            features.push(feature);
        }
    }
    assert_eq!(features.len(), 3, "hc: three features");
    // The view of each feature, from the manifest's choices: `feature.VIEW` = `F (winner …)`.
    let names: Vec<String> = features
        .iter()
        .map(|f| {
            let (k, _) = run
                .manifest
                .choices
                .iter()
                .find(|(_, v)| v.starts_with(&format!("{f} (")))
                .unwrap_or_else(|| panic!("hc: feature {f} is in no choice: {:?}", run.manifest.choices));
            format!("feature {f} ({})", k.strip_prefix("feature.").unwrap())
        })
        .collect();
    let mut keys: Vec<(String, Option<usize>)> = vec![("hard-coded HC macro".into(), None)];
    keys.extend(p.top_ns.iter().map(|&n| (format!("learned HC, Top-{n}"), Some(n))));
    let compared = |f: u16, top_n: Option<usize>| -> Vec<&ExpRow> {
        let u = run
            .manifest
            .units
            .iter()
            .find(|u| match u.spec {
                AgentSpec::HcExperiment { feature, learned, top_n: n } => {
                    feature == f && learned == top_n.is_some() && (!learned || Some(n) == top_n)
                }
                _ => false,
            })
            .unwrap();
        let rs = run.rows_of(u);
        if top_n.is_some() { rs[rs.len() - last..].to_vec() } else { rs }
    };
    let mut steps: Vec<Vec<Option<Stat>>> = vec![Vec::new(); keys.len()];
    let mut maxima: Vec<Vec<Option<Stat>>> = vec![Vec::new(); keys.len()];
    for (fi, &f) in features.iter().enumerate() {
        for (si, (label, n)) in keys.iter().enumerate() {
            let rs = compared(f, *n);
            steps[si].push(stat(&rs.iter().map(|r| r.steps as f64).collect::<Vec<_>>()));
            maxima[si].push(stat(&rs.iter().map(|r| f64::from(r.max_feature)).collect::<Vec<_>>()));
            run.line(&format!("| {} | {label} | {} | {} |", names[fi], cell(steps[si][fi]), cell(maxima[si][fi])));
        }
        let ml = steps[0][fi].unwrap();
        for si in 1..keys.len() {
            let l = steps[si][fi].unwrap();
            run.line_starts(&format!(
                "- {}, {}: {:.1} vs {:.1} steps ({}",
                names[fi],
                keys[si].0,
                l.mean,
                ml.mean,
                if l.mean < ml.mean { "fewer steps" } else { "NOT fewer steps" }
            ));
        }
    }

    // Fig. 5: steps and highest values as bars, one series per agent, one group per feature.
    let series = |values: &[Vec<Option<Stat>>]| -> Vec<(String, Vec<Option<Stat>>)> {
        keys.iter().zip(values).map(|((label, _), v)| (label.clone(), v.clone())).collect()
    };
    let svg = run.figure("fig5_hill_climbing", (900, 60 + 2 * 380));
    check_bars(
        &svg,
        "Effect of learning on hill climbing (cf. Fig. 5)",
        &[
            ExpectedPanel {
                title: "Episode length".into(),
                y_label: "steps (± 1 s.e.)".into(),
                categories: names.clone(),
                series: series(&steps),
            },
            ExpectedPanel {
                title: "Highest feature value in the episode".into(),
                y_label: "f_i (± 1 s.e.)".into(),
                categories: names.clone(),
                series: series(&maxima),
            },
        ],
        "hc: fig5_hill_climbing",
    );

    // Fig. 2: each chosen feature's prototype from the network, beam k at its angle.
    let c = &run.manifest.config;
    let gng = soda_perception::load_model(&run.out.join(&run.manifest.networks[0])).unwrap();
    let svg = run.figure("fig2_prototypes", (420 * features.len() as u32, 330));
    svg.all().assert_text(
        "The three prototypes (cf. Fig. 2): robot at the origin facing up, 8 m range",
        "hc: fig2_prototypes",
    );
    let (fov, r) = (c.sim.laser.fov_deg, c.sim.laser.max_range);
    let beam = |k: usize, n: usize, d: f64| {
        let a = (-fov / 2.0 + k as f64 * fov / (n - 1) as f64).to_radians();
        (-d * a.sin(), d * a.cos())
    };
    for (i, (part, &f)) in svg.parts(&names).iter().zip(&features).enumerate() {
        let what = format!("hc: fig2_prototypes, {}", names[i]);
        part.assert_text("m", &what);
        let axes = part.axes(false, &what);
        let ranges = gng.prototype(usize::from(f));
        let lines: Vec<_> = part.with_tag("polyline").filter(|e| e.stroked(&colour(i), "2")).collect();
        assert_eq!(lines.len(), 1, "{what}: one outline");
        let pts = lines[0].points();
        assert_eq!(pts.len(), ranges.len(), "{what}: a vertex per beam");
        for (k, (&g, &d)) in pts.iter().zip(ranges).enumerate() {
            assert_at(g, beam(k, ranges.len(), f64::from(d)), axes, &format!("{what}: beam {k}"));
        }
        // The laser's range: a 91-point arc at radius max_range from right through ahead to left.
        let arc: Vec<_> = part
            .with_tag("polyline")
            .filter(|e| e.stroked("#000000", "1") && e.attr("opacity") == Some("0.5"))
            .collect();
        assert_eq!(arc.len(), 1, "{what}: one range arc");
        let arc = arc[0].points();
        assert_eq!(arc.len(), 91, "{what}: arc vertices");
        for k in [0, 45, 90] {
            assert_at(arc[k], beam(k, 91, r), axes, &format!("{what}: arc point {k}"));
        }
    }
}
