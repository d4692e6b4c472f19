//! `aarl compare REFERENCE RUN...`: episode durations of runs against a reference, as a RoboCup
//! researcher checks a simulator: per log n, mean, median, quartiles, share ending out, and the
//! two-sample Kolmogorov–Smirnov D and p against the reference, plus a plot of the empirical
//! CDFs (PNG and SVG). Reads keepaway `.kwy` logs (rcssserver's or ours) and `episodes.csv`
//! (or a run folder); `A.kwy+B.kwy` pools the logs of one setup, `LABEL=LOG` names a log.
//! `--goal` also checks each log against the fidelity goal (issue 9, `docs/fidelity.md`) and
//! exits 1 when one misses it, so a simulator change can be checked by a script.

use crate::experiment::plot::{FAMILY, PALETTE, register_font};
use crate::experiment::stats::{KolmogorovSmirnov, ks_two_sample};
use aarl_protocol::EndReason;
use aarl_server::run::episodes::read_any;
use anyhow::Context;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// The reference log, then the logs to compare with it: `.kwy`, `episodes.csv` or a run
    /// folder; `A.kwy+B.kwy` pools several logs of one setup; `LABEL=LOG` names it in the
    /// table and the plot.
    #[arg(required = true, num_args = 2..)]
    pub logs: Vec<String>,
    /// Where the CDF plot goes: STEM.png and STEM.svg.
    #[arg(long, default_value = "compare-cdf")]
    pub plot: PathBuf,
    /// Check each log against the fidelity goal: KS p >= 0.01, mean and median within 10 % of
    /// the reference's, share ending out within 5 points; exit 1 if one misses it.
    #[arg(long)]
    pub goal: bool,
}

/// The fidelity goal of `docs/fidelity.md`: what a log must meet against the reference.
pub const GOAL_KS_P: f64 = 0.01;
pub const GOAL_RELATIVE: f64 = 0.10;
pub const GOAL_OUT_POINTS: f64 = 5.0;

/// The parts of the goal `s` misses against `reference` (empty when it meets it).
pub fn goal_misses(reference: &Sample, s: &Sample, ks: Option<KolmogorovSmirnov>) -> Vec<String> {
    let mut misses = Vec::new();
    match ks {
        Some(k) if k.p_value >= GOAL_KS_P => {}
        Some(k) => misses.push(format!("KS p {:.1e} < {GOAL_KS_P}", k.p_value)),
        None => misses.push("no KS test".to_string()),
    }
    for (what, r, x) in [
        ("mean", reference.mean(), s.mean()),
        ("median", reference.quantile(0.5), s.quantile(0.5)),
    ] {
        let off = (x - r) / r;
        if off.abs() > GOAL_RELATIVE {
            misses.push(format!("{what} {:+.0} %", 100.0 * off));
        }
    }
    let points = 100.0 * (s.out_share() - reference.out_share());
    if points.abs() > GOAL_OUT_POINTS {
        misses.push(format!("out {points:+.1} points"));
    }
    misses
}

/// The durations of one log (or of several pooled).
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub name: String,
    /// Episode durations in seconds, sorted.
    pub seconds: Vec<f64>,
    pub out: usize,
}

impl Sample {
    pub fn load(spec: &str) -> anyhow::Result<Sample> {
        let (name, logs) = spec.split_once('=').unwrap_or((spec, spec));
        let mut seconds = Vec::new();
        let mut out = 0;
        for part in logs.split('+') {
            for e in read_any(Path::new(part))? {
                seconds.push(e.duration_cycles as f64 / 10.0);
                out += usize::from(e.reason == EndReason::Out);
            }
        }
        anyhow::ensure!(!seconds.is_empty(), "{spec}: no episodes");
        seconds.sort_by(f64::total_cmp);
        Ok(Sample {
            name: name.to_string(),
            seconds,
            out,
        })
    }

    /// The q-quantile by linear interpolation between order statistics (NumPy's default).
    pub fn quantile(&self, q: f64) -> f64 {
        let s = &self.seconds;
        let h = q * (s.len() - 1) as f64;
        let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
        s[lo] + (h - lo as f64) * (s[hi] - s[lo])
    }

    pub fn mean(&self) -> f64 {
        self.seconds.iter().sum::<f64>() / self.seconds.len() as f64
    }

    pub fn out_share(&self) -> f64 {
        self.out as f64 / self.seconds.len() as f64
    }
}

/// One row of the table: a sample and its test against the reference (`None` for the
/// reference itself).
pub fn row(s: &Sample, ks: Option<KolmogorovSmirnov>) -> String {
    let ks = ks.map_or_else(
        || format!("{:>7} {:>9}", "—", "—"),
        |k| format!("{:>7.3} {:>9.3e}", k.d, k.p_value),
    );
    format!(
        "{:>6} {:>8.2} {:>8.2} {:>7.2} {:>7.2} {:>6.1}% {ks}  {}",
        s.seconds.len(),
        s.mean(),
        s.quantile(0.5),
        s.quantile(0.25),
        s.quantile(0.75),
        100.0 * s.out_share(),
        s.name
    )
}

pub fn main(args: CompareArgs) -> anyhow::Result<ExitCode> {
    let samples = match args
        .logs
        .iter()
        .map(|s| Sample::load(s))
        .collect::<anyhow::Result<Vec<_>>>()
    {
        Ok(s) => s,
        Err(e) => {
            eprintln!("aarl compare: {e:#}");
            return Ok(ExitCode::from(2));
        }
    };
    let reference = &samples[0];
    let svg = args.plot.with_extension("svg");
    let png = args.plot.with_extension("png");
    write_cdf_plot(&svg, &png, &samples)?;
    // A closed pipe (`| head`) ends the listing quietly rather than with a panic.
    let mut out = std::io::stdout().lock();
    let _ = (|| -> std::io::Result<()> {
        writeln!(
            out,
            "{:>6} {:>8} {:>8} {:>7} {:>7} {:>7} {:>7} {:>9}  log",
            "n", "mean s", "median", "q25", "q75", "out", "KS D", "KS p"
        )?;
        for (i, s) in samples.iter().enumerate() {
            let ks = (i > 0)
                .then(|| ks_two_sample(&reference.seconds, &s.seconds))
                .flatten();
            writeln!(out, "{}", row(s, ks))?;
        }
        writeln!(out, "CDF plot: {} and {}", png.display(), svg.display())
    })();
    if !args.goal {
        return Ok(ExitCode::SUCCESS);
    }
    let mut met = true;
    for s in &samples[1..] {
        let ks = ks_two_sample(&reference.seconds, &s.seconds);
        let misses = goal_misses(reference, s, ks);
        met &= misses.is_empty();
        let verdict = if misses.is_empty() {
            "meets the goal".to_string()
        } else {
            format!("misses the goal: {}", misses.join(", "))
        };
        let _ = writeln!(out, "goal: {} {verdict}", s.name);
    }
    Ok(if met {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// The reference in black, the others from the project's palette.
fn colour(i: usize) -> RGBColor {
    if i == 0 {
        RGBColor(0, 0, 0)
    } else {
        PALETTE[(i - 1) % PALETTE.len()]
    }
}

/// The empirical CDFs of the samples, the reference in black, on a log time axis (durations
/// span seconds to minutes).
pub fn write_cdf_plot(svg: &Path, png: &Path, samples: &[Sample]) -> anyhow::Result<()> {
    anyhow::ensure!(register_font(), "the embedded font does not load");
    let size = (1000, 600);
    draw(SVGBackend::new(svg, size).into_drawing_area(), samples)
        .map_err(anyhow::Error::msg)
        .with_context(|| svg.display().to_string())?;
    draw(BitMapBackend::new(png, size).into_drawing_area(), samples)
        .map_err(anyhow::Error::msg)
        .with_context(|| png.display().to_string())?;
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    samples: &[Sample],
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let lo = samples
        .iter()
        .map(|s| s.seconds[0])
        .fold(f64::INFINITY, f64::min)
        .max(0.1);
    let hi = samples
        .iter()
        .map(|s| s.seconds[s.seconds.len() - 1])
        .fold(0.0f64, f64::max)
        .max(lo * 2.0);
    let mut chart = ChartBuilder::on(&root)
        .caption("Episode durations: empirical CDF", (FAMILY, 24))
        .margin(14)
        .x_label_area_size(46)
        .y_label_area_size(56)
        .build_cartesian_2d((lo..hi).log_scale(), 0.0..1.0)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("Episode duration (seconds, log scale)")
        .x_labels(8)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .light_line_style(RGBColor(247, 247, 247))
        .y_desc("Share of episodes at most this long")
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .draw()
        .map_err(err)?;
    for (i, s) in samples.iter().enumerate() {
        let c = colour(i);
        let n = s.seconds.len() as f64;
        let steps = s.seconds.iter().enumerate().flat_map(|(k, &x)| {
            let x = x.max(lo);
            [(x, k as f64 / n), (x, (k + 1) as f64 / n)]
        });
        chart
            .draw_series(LineSeries::new(steps, c.stroke_width(2)))
            .map_err(err)?
            .label(format!("{} (n = {})", s.name, s.seconds.len()))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font((FAMILY, 14))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(seconds: &[f64]) -> Sample {
        Sample {
            name: "s".into(),
            seconds: seconds.to_vec(),
            out: 1,
        }
    }

    #[test]
    fn quantiles_interpolate_like_numpy() {
        let s = sample(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.quantile(0.5), 2.5);
        assert_eq!(s.quantile(0.25), 1.75);
        assert_eq!(s.quantile(0.0), 1.0);
        assert_eq!(s.quantile(1.0), 4.0);
        assert_eq!(s.mean(), 2.5);
        assert_eq!(s.out_share(), 0.25);
    }

    #[test]
    fn the_goal_names_what_it_misses() {
        let reference = Sample {
            name: "r".into(),
            seconds: (1..=200).map(f64::from).collect(),
            out: 50,
        };
        let same = Sample {
            name: "same".into(),
            ..reference.clone()
        };
        let ks = ks_two_sample(&reference.seconds, &same.seconds);
        assert!(goal_misses(&reference, &same, ks).is_empty());
        // Everything 30 % longer, and a fifth more ending out.
        let longer = Sample {
            name: "longer".into(),
            seconds: reference.seconds.iter().map(|x| 1.3 * x).collect(),
            out: 90,
        };
        let ks = ks_two_sample(&reference.seconds, &longer.seconds);
        let misses = goal_misses(&reference, &longer, ks);
        assert_eq!(misses.len(), 4, "{misses:?}");
        assert!(misses[0].starts_with("KS p"), "{misses:?}");
        assert_eq!(
            misses[1..],
            ["mean +30 %", "median +30 %", "out +20.0 points"]
        );
    }

    #[test]
    fn logs_pool_and_plot() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.kwy");
        let b = dir.path().join("b.kwy");
        std::fs::write(&a, "# x\n1\t0\t50\t50\to\n2\t50\t150\t100\tt\n").unwrap();
        std::fs::write(&b, "3\t0\t30\t30\tt\n").unwrap();
        let pooled = Sample::load(&format!("both={}+{}", a.display(), b.display())).unwrap();
        assert_eq!(pooled.name, "both");
        assert_eq!(pooled.seconds, [3.0, 5.0, 10.0]);
        assert_eq!(pooled.out, 1);
        let stem = dir.path().join("cdf");
        write_cdf_plot(
            &stem.with_extension("svg"),
            &stem.with_extension("png"),
            &[pooled.clone(), sample(&[2.0, 4.0])],
        )
        .unwrap();
        assert!(stem.with_extension("png").metadata().unwrap().len() > 1000);
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        assert!(svg.contains("n = 3"));
    }
}
