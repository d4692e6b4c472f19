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
    let mut fallbacks: Vec<&str> = points.iter().map(|p| p.fallback.as_str()).collect();
    fallbacks.dedup();
    let hi = points
        .iter()
        .map(|p| p.final_mean + p.final_sd)
        .chain(references.iter().map(|r| r.final_mean))
        .fold(1.0f64, f64::max)
        * 1.1;
    let mut chart = ChartBuilder::on(&left)
        .caption("Final episode duration", (FAMILY, 22))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.02..1.02f64, 0.0..hi)?;
    chart
        .configure_mesh()
        .x_desc("Probability a delivery is lost")
        .y_desc("Mean over the last 10 % (seconds)")
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 15))
        .draw()?;
    for (i, r) in references.iter().enumerate() {
        let c = RGBColor(90, 90, 90);
        let style = ShapeStyle::from(&c).stroke_width(if i == 0 { 2 } else { 1 });
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, r.final_mean), (1.0, r.final_mean)],
                6 + 4 * i as u32,
                4,
                style,
            ))?
            .label(r.label.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
    }
    for (i, f) in fallbacks.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        let line: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.fallback == *f)
            .map(|p| (p.loss, p.final_mean))
            .collect();
        chart
            .draw_series(LineSeries::new(line.clone(), c.stroke_width(2)))?
            .label(format!("aarl, fallback {f}"))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
        chart.draw_series(points.iter().filter(|p| p.fallback == *f).map(|p| {
            PathElement::new(
                [
                    (p.loss, p.final_mean - p.final_sd),
                    (p.loss, p.final_mean + p.final_sd),
                ],
                c,
            )
        }))?;
        chart.draw_series(line.iter().map(|&xy| Circle::new(xy, 4, c.filled())))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 13))
        .position(SeriesLabelPosition::LowerRight)
        .draw()?;

    let mut chart = ChartBuilder::on(&right)
        .caption("Takers' grounded extensions differ", (FAMILY, 22))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.02..1.02f64, 0.0..100.0f64)?;
    chart
        .configure_mesh()
        .x_desc("Probability a delivery is lost")
        .y_desc("Share of decisions (%)")
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 15))
        .draw()?;
    for r in references.iter().filter(|r| r.disagreement.is_some()) {
        let d = 100.0 * r.disagreement.unwrap_or(0.0);
        let style = ShapeStyle::from(&RGBColor(90, 90, 90)).stroke_width(2);
        chart
            .draw_series(DashedLineSeries::new([(0.0, d), (1.0, d)], 6, 4, style))?
            .label(r.label.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
    }
    for (i, f) in fallbacks.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        let line: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.fallback == *f)
            .map(|p| (p.loss, 100.0 * p.disagreement))
            .collect();
        chart
            .draw_series(LineSeries::new(line.clone(), c.stroke_width(2)))?
            .label(format!("aarl, fallback {f}"))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
        chart.draw_series(line.iter().map(|&xy| Circle::new(xy, 4, c.filled())))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 13))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    root.present()
}

#[cfg(test)]
mod tests {
    use super::*;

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
