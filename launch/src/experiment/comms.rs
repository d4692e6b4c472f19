//! The communication study's figure and table (`comms.svg`, `comms.png`, `comms.csv`), drawn
//! when an experiment sweeps `exchange.loss`: against the loss, per fallback, the mean final
//! episode duration (±1 standard deviation across runs) and the share of decisions at which
//! the takers' grounded extensions differed; the series without a swept loss (no messages,
//! SARSA) as horizontal reference lines.

use super::plan::Series;
use super::plot::{FAMILY, PALETTE, register_font};
use super::results::RunData;
use super::stats::{mean, sample_std};
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// One point: a fallback at one loss, over its runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub fallback: String,
    pub loss: f64,
    pub runs: usize,
    pub final_mean: f64,
    pub final_sd: f64,
    pub disagreement: f64,
}

/// A series drawn across the plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    pub label: String,
    pub final_mean: f64,
    pub disagreement: Option<f64>,
}

fn value<'a>(variant: &'a str, key: &str) -> Option<&'a str> {
    variant
        .split(',')
        .find_map(|part| part.strip_prefix(key)?.strip_prefix('='))
}

fn finals(runs: &[RunData]) -> (f64, f64) {
    let v: Vec<f64> = runs
        .iter()
        .map(|r| r.summary.final_mean_episode_seconds)
        .collect();
    (mean(&v).unwrap_or(0.0), sample_std(&v).unwrap_or(0.0))
}

fn disagreement(runs: &[RunData]) -> f64 {
    let (v, d) = runs.iter().fold((0u64, 0u64), |(v, d), r| {
        (v + r.summary.agreement_violations, d + r.summary.decisions)
    });
    if d == 0 { 0.0 } else { v as f64 / d as f64 }
}

/// The points and references of an experiment, if it sweeps `exchange.loss`.
pub fn study(series: &[Series], runs: &[Vec<RunData>]) -> Option<(Vec<Point>, Vec<Reference>)> {
    let mut points = Vec::new();
    let mut references = Vec::new();
    for (s, r) in series.iter().zip(runs) {
        if r.is_empty() {
            continue;
        }
        let (final_mean, final_sd) = finals(r);
        match value(&s.variant, "exchange.loss").and_then(|l| l.parse::<f64>().ok()) {
            Some(loss) => points.push(Point {
                fallback: value(&s.variant, "exchange.fallback")
                    .unwrap_or("local")
                    .to_string(),
                loss,
                runs: r.len(),
                final_mean,
                final_sd,
                disagreement: disagreement(r),
            }),
            None => references.push(Reference {
                label: s.label(),
                final_mean,
                disagreement: s
                    .strategy
                    .parse::<aarl_agent::Strategy>()
                    .ok()
                    .and_then(|st| st.uses_arguments().then(|| disagreement(r))),
            }),
        }
    }
    if points.is_empty() {
        return None;
    }
    points.sort_by(|a, b| a.fallback.cmp(&b.fallback).then(a.loss.total_cmp(&b.loss)));
    Some((points, references))
}

pub fn csv(points: &[Point], references: &[Reference]) -> String {
    let mut s = String::from(
        "series,fallback,loss,runs,final_mean_episode_seconds,final_sd,disagreement_fraction\n",
    );
    for p in points {
        let _ = writeln!(
            s,
            "aarl,{},{},{},{:.4},{:.4},{:.5}",
            p.fallback, p.loss, p.runs, p.final_mean, p.final_sd, p.disagreement
        );
    }
    for r in references {
        let _ = writeln!(
            s,
            "\"{}\",,,,{:.4},,{}",
            r.label,
            r.final_mean,
            r.disagreement.map_or(String::new(), |d| format!("{d:.5}"))
        );
    }
    s
}

/// Writes `comms.svg` and `comms.png`.
pub fn write_plots(
    svg: &Path,
    png: &Path,
    points: &[Point],
    references: &[Reference],
) -> Result<(), String> {
    if !register_font() {
        return Err("the embedded font does not load".into());
    }
    let size = (1200, 520);
    draw(
        SVGBackend::new(svg, size).into_drawing_area(),
        points,
        references,
    )
    .map_err(|e| format!("{}: {e}", svg.display()))?;
    draw(
        BitMapBackend::new(png, size).into_drawing_area(),
        points,
        references,
    )
    .map_err(|e| format!("{}: {e}", png.display()))
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    points: &[Point],
    references: &[Reference],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(600);
    let hi = points
        .iter()
        .map(|p| p.final_mean + p.final_sd)
        .chain(references.iter().map(|r| r.final_mean))
        .fold(1.0f64, f64::max)
        * 1.1;
    let finals = Panel {
        title: "Final episode duration",
        y_desc: "Mean over the last 10 % (seconds)",
        y_max: hi,
        references: references
            .iter()
            .map(|r| (r.label.clone(), r.final_mean))
            .collect(),
        y: |p| p.final_mean,
        sd: Some(|p| p.final_sd),
        legend: SeriesLabelPosition::LowerRight,
    };
    panel(&left, &finals, points)?;
    let agreement = Panel {
        title: "Takers' grounded extensions differ",
        y_desc: "Share of decisions (%)",
        y_max: 100.0,
        references: references
            .iter()
            .filter_map(|r| Some((r.label.clone(), 100.0 * r.disagreement?)))
            .collect(),
        y: |p| 100.0 * p.disagreement,
        sd: None,
        legend: SeriesLabelPosition::UpperLeft,
    };
    panel(&right, &agreement, points)?;
    root.present()
}

/// One of the figure's two panels: a line per fallback against the loss, the references
/// dashed across.
struct Panel {
    title: &'static str,
    y_desc: &'static str,
    y_max: f64,
    references: Vec<(String, f64)>,
    y: fn(&Point) -> f64,
    /// Half-height of an error bar, if the panel has them.
    sd: Option<fn(&Point) -> f64>,
    legend: SeriesLabelPosition,
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    spec: &Panel,
    points: &[Point],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let mut fallbacks: Vec<&str> = points.iter().map(|p| p.fallback.as_str()).collect();
    fallbacks.dedup();
    let mut chart = ChartBuilder::on(area)
        .caption(spec.title, (FAMILY, 22))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.02..1.02f64, 0.0..spec.y_max)?;
    chart
        .configure_mesh()
        .x_desc("Probability a delivery is lost")
        .y_desc(spec.y_desc)
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 15))
        .draw()?;
    for (i, (label, level)) in spec.references.iter().enumerate() {
        let style =
            ShapeStyle::from(&RGBColor(90, 90, 90)).stroke_width(if i == 0 { 2 } else { 1 });
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, *level), (1.0, *level)],
                6 + 4 * i as u32,
                4,
                style,
            ))?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
    }
    for (i, f) in fallbacks.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        let mine: Vec<&Point> = points.iter().filter(|p| p.fallback == *f).collect();
        let line: Vec<(f64, f64)> = mine.iter().map(|p| (p.loss, (spec.y)(p))).collect();
        chart
            .draw_series(LineSeries::new(line.clone(), c.stroke_width(2)))?
            .label(format!("aarl, fallback {f}"))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
        if let Some(sd) = spec.sd {
            chart.draw_series(mine.iter().map(|p| {
                let (y, d) = ((spec.y)(p), sd(p));
                PathElement::new([(p.loss, y - d), (p.loss, y + d)], c)
            }))?;
        }
        chart.draw_series(line.iter().map(|&xy| Circle::new(xy, 4, c.filled())))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 13))
        .position(spec.legend.clone())
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(final_s: f64, violations: u64) -> RunData {
        RunData {
            summary: crate::run::RunSummary {
                final_mean_episode_seconds: final_s,
                agreement_violations: violations,
                decisions: 100,
                ..Default::default()
            },
            episodes: Vec::new(),
        }
    }

    fn series(strategy: &str, variant: &str) -> Series {
        Series {
            strategy: strategy.into(),
            takers: 3,
            variant: variant.into(),
            hours: 1.0,
            learning: true,
            config: toml::Table::new(),
            folder: std::path::PathBuf::new(),
        }
    }

    #[test]
    fn the_study_pools_runs_per_loss_and_fallback_with_references_apart() {
        let plan = [
            series("aarl", "exchange.loss=0.5,exchange.fallback=none"),
            series("aarl", "exchange.loss=0,exchange.fallback=none"),
            series("sarsa", ""),
            series("aarl", "exchange=local"),
        ];
        let runs = vec![
            vec![run(12.0, 50), run(14.0, 30)],
            vec![run(10.0, 0)],
            vec![run(20.0, 0)],
            vec![run(11.0, 20)],
        ];
        let (points, refs) = study(&plan, &runs).unwrap();
        assert_eq!(
            points.iter().map(|p| p.loss).collect::<Vec<_>>(),
            [0.0, 0.5]
        );
        let p = &points[1];
        assert_eq!((p.runs, p.final_mean, p.disagreement), (2, 13.0, 0.4));
        assert!((p.final_sd - 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(refs.len(), 2);
        assert_eq!(refs[0].disagreement, None, "sarsa exchanges nothing");
        assert_eq!(refs[1].disagreement, Some(0.2));
        assert!(csv(&points, &refs).starts_with("series,fallback,loss,runs,"));
        assert!(
            study(&plan[2..], &runs[2..]).is_none(),
            "no swept loss, no study"
        );
    }

    #[test]
    fn variants_give_loss_and_fallback() {
        assert_eq!(
            value("exchange.loss=0.3,exchange.fallback=last", "exchange.loss"),
            Some("0.3")
        );
        assert_eq!(
            value(
                "exchange.loss=0.3,exchange.fallback=last",
                "exchange.fallback"
            ),
            Some("last")
        );
        assert_eq!(value("exchange=local", "exchange.loss"), None);
    }
}
