//! `soda gng fit | eval | show`: train a GNG on any CSV of vectors, measure it, look at it.

use super::args::{DEFAULT_SEED, at_least_one};
use super::output::{one_line, picture_format, write_whole};
use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use soda_perception::{Dataset, Gng, epoch_order, load_model, read_csv, save_model};
use soda_report::plot::{Network2d, network_svg};
use soda_shared::config::GngParams;
use soda_shared::seed::{self, Purpose};
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub what: What,
}

#[derive(Debug, clap::Subcommand)]
pub enum What {
    /// Train a network on the rows of a CSV file and save it.
    Fit(FitArgs),
    /// Units, edges, components, sigma and quantization error of a model on a CSV file.
    Eval(EvalArgs),
    /// A model's parameters and statistics; `--svg` draws a 2-D network.
    Show(ShowArgs),
}

/// The GNG presets `--gng-preset` names (`soda gng fit`, `soda babble`).
pub const GNG_PRESETS: [&str; 2] = ["fritzke", "soda-laser"];

#[derive(Debug, clap::Args)]
pub struct FitArgs {
    /// CSV file of numbers, one vector per row.
    #[arg(long)]
    pub input: PathBuf,
    /// Where to write the model (written whole or not at all).
    #[arg(long)]
    pub out: PathBuf,
    /// Starting parameters. The default here is fritzke (Fritzke's 1995 values), because a CSV
    /// may hold data of any kind and scale; soda-laser (Provost's values, tuned to 180-beam laser
    /// scans in metres) is the default of `soda babble`, which always learns scans.
    #[arg(long = "gng-preset", alias = "preset", default_value = "fritzke", value_parser = clap::builder::PossibleValuesParser::new(GNG_PRESETS))]
    pub gng_preset: String,
    /// A GNG config file (TOML, as `soda config defaults gng` prints); the fields it leaves out
    /// come from `--gng-preset`.
    #[arg(long = "gng-config", alias = "config")]
    pub gng_config: Option<PathBuf>,
    /// Change one GNG parameter after the preset or config, PATH=VALUE (a TOML value);
    /// repeatable. Nested: `decay.subtract.beta=0.0005`; `error_threshold=none` clears the
    /// threshold.
    #[arg(long = "set", alias = "param", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Seed of the shuffle (stream `Gng` of trial 0); only --shuffle uses it.
    #[arg(long, default_value_t = DEFAULT_SEED, allow_negative_numbers = true)]
    pub seed: u64,
    /// Passes over the data, 1 or more.
    #[arg(long, default_value_t = 1, value_parser = at_least_one, allow_negative_numbers = true)]
    pub epochs: usize,
    /// Shuffle the rows before every pass (else file order).
    #[arg(long)]
    pub shuffle: bool,
    /// The first line of the CSV names the columns.
    #[arg(long)]
    pub header: bool,
}

#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// The model file (`soda gng fit --out`, `soda babble --out`).
    #[arg(long)]
    pub model: PathBuf,
    /// CSV file of numbers, one vector per row, as wide as the model's inputs.
    #[arg(long)]
    pub input: PathBuf,
    /// The first line of the CSV names the columns.
    #[arg(long)]
    pub header: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, clap::Args)]
pub struct ShowArgs {
    /// The model file (`soda gng fit --out`, `soda babble --out`).
    pub model: PathBuf,
    /// Draw units and edges of a 2-D network to this SVG file (its name must end in .svg).
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Data points to draw under the network (with `--svg`).
    #[arg(long, requires = "svg")]
    pub input: Option<PathBuf>,
    /// The first line of `--input` names the columns.
    #[arg(long)]
    pub header: bool,
}

pub fn run(args: Args) -> Result<()> {
    match args.what {
        What::Fit(a) => fit(a),
        What::Eval(a) => eval(a),
        What::Show(a) => show(a),
    }
    .map_err(one_line)
}

/// Draw the progress bar only for fits long enough to watch.
const PROGRESS_FROM: u64 = 200_000;

/// Refuses an output path that cannot take the model before any work is done.
fn check_out(out: &Path, input: &Path) -> Result<()> {
    if out.is_dir() || out.file_name().is_none() {
        bail!("--out {}: a folder; fix: name the model file to write", out.display());
    }
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty())
        && dir.exists()
        && !dir.is_dir()
    {
        bail!("--out {}: {} is a file, not a folder", out.display(), dir.display());
    }
    if let (Ok(a), Ok(b)) = (out.canonicalize(), input.canonicalize())
        && a == b
    {
        bail!("--out {} is the --input file; fix: write the model to another file", out.display());
    }
    Ok(())
}

fn fit(a: FitArgs) -> Result<()> {
    let params = GngParams::from_flags(&a.gng_preset, a.gng_config.as_deref(), &a.set)?;
    check_out(&a.out, &a.input)?;
    let data = read_csv(&a.input, a.header)?;
    let mut g = Gng::try_new(params, data.dim)
        .map_err(|i| anyhow::anyhow!("parameter `{}` {}; fix: {}", i.field, i.problem, i.fix))?;
    let Some(total) = (data.rows() as u64).checked_mul(a.epochs as u64) else {
        bail!(
            "--epochs {}: {} rows × {} epochs is more signals than the network counts (2^64); fix: use fewer epochs",
            a.epochs,
            data.rows(),
            a.epochs
        );
    };
    let bar = if total >= PROGRESS_FROM { ProgressBar::new(total) } else { ProgressBar::hidden() };
    bar.set_style(ProgressStyle::with_template("{bar:40} {pos}/{len} signals, {per_sec}, eta {eta}")?);
    let mut rng = a.shuffle.then(|| seed::stream(a.seed, 0, Purpose::Gng));
    let mut order = Vec::with_capacity(data.rows());
    for _ in 0..a.epochs {
        epoch_order(data.rows(), rng.as_mut(), &mut order);
        for (k, &r) in order.iter().enumerate() {
            g.train_one(data.row(r));
            if k % 4096 == 4095 {
                bar.inc(4096);
            }
        }
        bar.set_position(g.signals());
    }
    bar.finish_and_clear();
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("--out {}: cannot create its folder", a.out.display()))?;
    }
    save_model(&a.out, &g).with_context(|| format!("--out {}", a.out.display()))?;
    println!(
        "{}: {} units, {} edges, {} components, sigma {:.6} after {} signals ({} rows x {} epochs{})",
        a.out.display(),
        g.units(),
        g.edge_count(),
        g.components(),
        g.feature_sigma(),
        g.signals(),
        data.rows(),
        a.epochs,
        if a.shuffle { format!(", shuffled with seed {}", a.seed) } else { String::new() },
    );
    Ok(())
}

#[derive(Debug, Serialize)]
struct Stats {
    model: PathBuf,
    dim: usize,
    units: usize,
    edges: usize,
    components: usize,
    sigma: f64,
    signals: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    rows: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mean_squared_quantization_error: Option<f64>,
}

fn stats(path: &Path, g: &Gng) -> Stats {
    Stats {
        model: path.to_owned(),
        dim: g.dim(),
        units: g.units(),
        edges: g.edge_count(),
        components: g.components(),
        sigma: g.feature_sigma(),
        signals: g.signals(),
        rows: None,
        mean_squared_quantization_error: None,
    }
}

fn load_data_for(g: &Gng, model: &Path, input: &Path, header: bool) -> Result<Dataset> {
    let data = read_csv(input, header)?;
    if data.dim != g.dim() {
        bail!(
            "{} has {} columns but model {} takes vectors of {}: evaluate a model on data like its training data",
            input.display(),
            data.dim,
            model.display(),
            g.dim()
        );
    }
    Ok(data)
}

fn eval(a: EvalArgs) -> Result<()> {
    let g = load_model(&a.model)?;
    let data = load_data_for(&g, &a.model, &a.input, a.header)?;
    let mut s = stats(&a.model, &g);
    s.rows = Some(data.rows());
    s.mean_squared_quantization_error = g.quantization_error(&data.data);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&s)?);
    } else {
        println!("model       {}", s.model.display());
        println!("units       {}", s.units);
        println!("edges       {}", s.edges);
        println!("components  {}", s.components);
        println!("sigma       {:.6}", s.sigma);
        match s.mean_squared_quantization_error {
            Some(q) => println!(
                "msqe        {q:.6e}  (mean over {} rows of the squared distance to the nearest unit)",
                data.rows()
            ),
            None => println!("msqe        none (the model has no units)"),
        }
    }
    Ok(())
}

fn show(a: ShowArgs) -> Result<()> {
    if let Some(svg) = &a.svg {
        picture_format(svg, &["svg"], "--svg")?;
    }
    let g = load_model(&a.model)?;
    // Everything --svg needs is checked before anything is printed.
    let data = match (&a.svg, &a.input) {
        (Some(_), _) if g.dim() != 2 => {
            bail!("--svg draws 2-D networks; {} has inputs of dimension {}", a.model.display(), g.dim())
        }
        (Some(_), Some(input)) => Some(load_data_for(&g, &a.model, input, a.header)?),
        _ => None,
    };
    let s = stats(&a.model, &g);
    let c = g.counters();
    println!("# {}", s.model.display());
    println!(
        "# dim {}, {} units, {} edges, {} components, sigma {:.6}",
        s.dim, s.units, s.edges, s.components, s.sigma
    );
    println!("# {} signals ({} adaptation steps), {} units removed", c.signals, c.steps, c.removed);
    if g.units() > 0 {
        let errs: Vec<f64> = (0..g.units()).map(|i| g.error(i)).collect();
        let mean = errs.iter().sum::<f64>() / errs.len() as f64;
        let max = errs.iter().cloned().fold(f64::MIN, f64::max);
        println!("# unit error: mean {mean:.6e}, max {max:.6e}");
        let ages: Vec<u32> = g.edges().map(|e| e.2).collect();
        if let Some(&oldest) = ages.iter().max() {
            println!(
                "# edge age: mean {:.2}, max {oldest}",
                ages.iter().map(|&x| x as f64).sum::<f64>() / ages.len() as f64
            );
        }
    }
    print!("{}", toml::to_string_pretty(g.params())?);
    if let Some(svg) = &a.svg {
        draw_svg(svg, &g, data.as_ref(), &a.model)?;
        println!("# drew {}", svg.display());
    }
    Ok(())
}

fn draw_svg(path: &Path, g: &Gng, data: Option<&Dataset>, model: &Path) -> Result<()> {
    let unit = |i: usize| (g.prototype(i)[0] as f64, g.prototype(i)[1] as f64);
    let net = Network2d {
        title: format!("{}: {} units, {} edges", model.display(), g.units(), g.edge_count()),
        units: (0..g.units()).map(unit).collect(),
        edges: g.edges().map(|(i, j, _)| (i, j)).collect(),
        data: data.map(|d| d.data.chunks_exact(2).map(|r| (r[0] as f64, r[1] as f64)).collect()).unwrap_or_default(),
    };
    write_whole(path, |tmp| {
        network_svg(tmp, &net).map_err(|e| match e {
            // The error names the temporary file; the user named `path`.
            soda_report::plot::NetworkPlotError::Empty { .. } => {
                anyhow::anyhow!("--svg {}: {} has no units and no data points to draw", path.display(), model.display())
            }
            soda_report::plot::NetworkPlotError::Draw { message, .. } => {
                anyhow::anyhow!("--svg {}: cannot draw: {message}", path.display())
            }
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fit_args(dir: &Path, input: &Path, extra: &[&str]) -> FitArgs {
        let mut params = vec!["max_units=8".to_owned(), "lambda=20".to_owned()];
        params.extend(extra.iter().map(|s| s.to_string()));
        FitArgs {
            input: input.to_owned(),
            out: dir.join("m.gng"),
            gng_preset: "fritzke".into(),
            gng_config: None,
            set: params,
            seed: 1,
            epochs: 3,
            shuffle: true,
            header: true,
        }
    }

    #[test]
    fn fit_then_eval_and_show_a_small_square() {
        let d = tempfile::tempdir().unwrap();
        let csv = d.path().join("sq.csv");
        let mut text = String::from("x,y\n");
        for i in 0..200 {
            text += &format!("{},{}\n", (i % 10) as f32 / 10.0, (i / 10) as f32 / 20.0);
        }
        std::fs::write(&csv, text).unwrap();
        fit(fit_args(d.path(), &csv, &[])).unwrap();
        let g = load_model(&d.path().join("m.gng")).unwrap();
        assert_eq!((g.units(), g.signals(), g.dim()), (8, 600, 2));
        assert_eq!(g.params().lambda, 20);
        // The same seed gives the same file; another seed another network.
        let first = std::fs::read(d.path().join("m.gng")).unwrap();
        fit(fit_args(d.path(), &csv, &[])).unwrap();
        assert_eq!(std::fs::read(d.path().join("m.gng")).unwrap(), first);
        fit(FitArgs { seed: 2, ..fit_args(d.path(), &csv, &[]) }).unwrap();
        assert_ne!(std::fs::read(d.path().join("m.gng")).unwrap(), first);

        eval(EvalArgs { model: d.path().join("m.gng"), input: csv.clone(), header: true, json: true }).unwrap();
        let svg = d.path().join("net.svg");
        show(ShowArgs {
            model: d.path().join("m.gng"),
            svg: Some(svg.clone()),
            input: Some(csv.clone()),
            header: true,
        })
        .unwrap();
        let drawn = std::fs::read_to_string(&svg).unwrap();
        assert!(drawn.starts_with("<svg") && drawn.matches("<circle").count() >= 208, "units and points drawn");
    }

    #[test]
    fn command_errors_name_the_file() {
        let d = tempfile::tempdir().unwrap();
        let csv = d.path().join("bad.csv");
        std::fs::write(&csv, "x,y\n1,2\n3,oops\n").unwrap();
        let e = fit(fit_args(d.path(), &csv, &[])).unwrap_err().to_string();
        assert!(e.contains("bad.csv:3: column 2"), "{e}");
        let e = fit(fit_args(d.path(), &csv, &["max_units=1"])).unwrap_err().to_string();
        assert!(e.contains("max_units"), "{e}");
        std::fs::write(&csv, "x,y,z\n1,2,3\n").unwrap();
        let g = d.path().join("two.gng");
        let mut net = Gng::new(GngParams::default(), 2);
        net.train_one(&[0.0, 0.0]);
        save_model(&g, &net).unwrap();
        let e = eval(EvalArgs { model: g.clone(), input: csv, header: true, json: false }).unwrap_err().to_string();
        assert!(e.contains("bad.csv") && e.contains("3 columns"), "{e}");
        let e = show(ShowArgs { model: csv_model_is_not_a_model(d.path()), svg: None, input: None, header: false })
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a SODA GNG model"), "{e}");
    }

    fn csv_model_is_not_a_model(dir: &Path) -> PathBuf {
        let p = dir.join("fake.gng");
        std::fs::write(&p, "1,2\n").unwrap();
        p
    }
}
