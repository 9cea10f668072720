use soda_shared::config::SimConfig;
use soda_shared::msg::BEAMS;
use soda_sim::laser::{Laser, LaserScratch};
use soda_sim::{Map, Pose2};
use std::collections::BTreeSet;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let gng = soda_perception::load_model_expecting(std::path::Path::new(&args[1]), BEAMS).unwrap();
    let map = Map::open("tmaze").unwrap();
    let laser = Laser::new(&SimConfig::default().laser);
    let mut scratch = LaserScratch::new(&map);
    let mut r = [0f64; BEAMS];
    let mut top = |x: f64, y: f64, deg: f64| {
        laser.cast(&map, Pose2::from_degrees(x, y, deg), &mut scratch, &mut r);
        let mut v: Vec<(f64, usize)> = (0..gng.units())
            .map(|i| (gng.prototype(i).iter().zip(&r).map(|(w, x)| (f64::from(*w) - x).powi(2)).sum::<f64>(), i))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        [v[0].1, v[1].1, v[2].1]
    };
    for (name, x0, y0, deg) in [("top_left", 0.6, 5.0, 0.0), ("top_right", 9.4, 5.0, 180.0), ("stem", 5.0, 3.4, -90.0)]
    {
        let (c, s) = (f64::to_radians(deg).cos(), f64::to_radians(deg).sin());
        let j = top(x0, y0, deg)[0];
        let mut n = 0;
        while n < 2000 && top(x0 + c * 0.025 * n as f64, y0 + s * 0.025 * n as f64, deg)[0] == j {
            n += 1;
        }
        let (mut keep, mut total) = (0, 0);
        let mut states = BTreeSet::new();
        for q in [0.0, 0.25, 0.5, 0.75] {
            let d = 0.025 * n as f64 * q;
            for off in [-0.1, -0.05, 0.0, 0.05, 0.1] {
                for dd in [-4.0, -2.0, 0.0, 2.0, 4.0] {
                    let (x, y) = (x0 + c * d - s * off, y0 + s * d + c * off);
                    let t = top(x, y, deg + dd);
                    total += 1;
                    if t[0] == j {
                        keep += 1;
                        states.insert(t);
                    }
                }
            }
        }
        println!("{name}: winner {j}, straight {n} steps, keep {keep}/{total}, top3 states {}", states.len());
    }
}
