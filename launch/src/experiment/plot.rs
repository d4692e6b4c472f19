//! `curves.svg` and `curves.png`, drawn like the paper's Fig. 4: one panel per N-Takeaway, each
//! learner's mean curve with a ±1 standard deviation band across runs, and the strategies that
//! do not learn as horizontal lines at their average level. The text uses an embedded DejaVu
//! Sans (launch/assets/fonts), so no system font is needed.

use super::curves::CurvePoint;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
pub(crate) const FAMILY: &str = "sans-serif";
const WIDTH: u32 = 1000;
const PANEL_HEIGHT: u32 = 520;

/// One line of a panel.
#[derive(Debug, Clone)]
pub struct PlotSeries<'a> {
    pub strategy: &'a str,
    pub label: String,
    pub learning: bool,
    pub points: &'a [CurvePoint],
    /// For a strategy that does not learn: its average episode duration, drawn across the panel.
    pub level: Option<f64>,
}

#[derive(Debug, Clone)]
pub struct Panel<'a> {
    pub title: String,
    pub series: Vec<PlotSeries<'a>>,
}

#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct PlotError {
    file: String,
    message: String,
}

pub(crate) fn register_font() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok())
}

/// Writes both files from the same drawing.
pub fn write_plots(svg: &Path, png: &Path, panels: &[Panel<'_>]) -> Result<(), PlotError> {
    let failed = |file: &Path| {
        let file = file.display().to_string();
        move |message: String| PlotError { file, message }
    };
    if !register_font() {
        return Err(failed(png)("the embedded font does not load".into()));
    }
    let size = (WIDTH, PANEL_HEIGHT * panels.len().max(1) as u32);
    draw(SVGBackend::new(svg, size).into_drawing_area(), panels).map_err(failed(svg))?;
    draw(BitMapBackend::new(png, size).into_drawing_area(), panels).map_err(failed(png))?;
    Ok(())
}

/// Colour-blind-safe colours for series that have no fixed colour.
/// Twelve colours, so a sweep of five strategies over two settings (tables-4t) repeats none; the
/// first six are the ones every plot up to six series has always used.
pub(crate) const PALETTE: [RGBColor; 12] = [
    RGBColor(0, 158, 115),
    RGBColor(230, 159, 0),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(120, 94, 240),
    RGBColor(140, 86, 75),
    RGBColor(153, 153, 51),
    RGBColor(136, 34, 85),
    RGBColor(51, 34, 136),
    RGBColor(68, 170, 153),
    RGBColor(221, 204, 119),
    RGBColor(17, 119, 51),
];

/// Fixed colours for the paper's strategies, so every plot of the project reads the same.
fn fixed_colour(strategy: &str) -> Option<RGBColor> {
    match strategy {
        "aarl" => Some(RGBColor(213, 94, 0)),
        "sarsa" => Some(RGBColor(0, 114, 178)),
        "hand-coded" => Some(RGBColor(0, 0, 0)),
        "keepaway" => Some(RGBColor(128, 128, 128)),
        _ => None,
    }
}

/// One colour per series of a panel: a paper strategy's first series its fixed colour, every
/// other series (another strategy, or a second series of a strategy, as in a sweep) the
/// palette's next, so no two series of a panel share one (up to the palette's size).
fn series_colours(series: &[PlotSeries<'_>]) -> Vec<RGBColor> {
    let mut next = 0;
    series
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let first = !series[..i].iter().any(|o| o.strategy == s.strategy);
            match fixed_colour(s.strategy).filter(|_| first) {
                Some(c) => c,
                None => {
                    next += 1;
                    PALETTE[(next - 1) % PALETTE.len()]
                }
            }
        })
        .collect()
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    panels: &[Panel<'_>],
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (area, panel) in areas.iter().zip(panels) {
        draw_panel(area, panel).map_err(err)?;
    }
    root.present().map_err(err)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel<'_>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let x_max = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.end_hour))
        .fold(0.0f64, f64::max)
        .max(1e-3);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in &panel.series {
        if s.learning {
            for p in s.points {
                let sd = p.std.unwrap_or(0.0);
                lo = lo.min(p.mean - sd);
                hi = hi.max(p.mean + sd);
            }
        } else if let Some(level) = s.level {
            lo = lo.min(level);
            hi = hi.max(level);
        }
    }
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(0.1);
    let (y_min, y_max) = ((lo - pad).max(0.0), hi + pad);

    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FAMILY, 24))
        .margin(14)
        .x_label_area_size(46)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..x_max, y_min..y_max)?;
    chart
        .configure_mesh()
        .x_desc("Simulated training time (hours)")
        .y_desc("Average episode duration (seconds)")
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16))
        .light_line_style(RGBColor(247, 247, 247))
        .y_label_formatter(&|v| {
            if y_max - y_min > 20.0 {
                format!("{v:.0}")
            } else {
                format!("{v:.1}")
            }
        })
        .draw()?;

    let colours = series_colours(&panel.series);
    // Bands first, so that no band veils another series' line.
    for (s, &c) in panel
        .series
        .iter()
        .zip(&colours)
        .filter(|(s, _)| s.learning)
    {
        let upper = s
            .points
            .iter()
            .map(|p| (p.hour, p.mean + p.std.unwrap_or(0.0)));
        let lower = s
            .points
            .iter()
            .rev()
            .map(|p| (p.hour, p.mean - p.std.unwrap_or(0.0)));
        chart.draw_series(std::iter::once(Polygon::new(
            upper.chain(lower).collect::<Vec<_>>(),
            c.mix(0.18).filled(),
        )))?;
    }
    for (s, &c) in panel.series.iter().zip(&colours) {
        if s.learning {
            chart
                .draw_series(LineSeries::new(
                    s.points.iter().map(|p| (p.hour, p.mean)),
                    c.stroke_width(2),
                ))?
                .label(&s.label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2))
                });
        } else if let Some(level) = s.level {
            chart
                .draw_series(DashedLineSeries::new(
                    [(0.0, level), (x_max, level)],
                    12,
                    6,
                    c.stroke_width(2),
                ))?
                .label(&s.label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2))
                });
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font((FAMILY, 15))
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(start: f64, slope: f64) -> Vec<CurvePoint> {
        (0..20)
            .map(|i| {
                let h = f64::from(i) * 0.5;
                CurvePoint {
                    hour: h + 0.25,
                    end_hour: h + 0.5,
                    mean: start - slope * h,
                    std: Some(0.5 + 0.05 * h),
                    runs: 30,
                }
            })
            .collect()
    }

    #[test]
    fn every_series_of_a_panel_gets_its_own_colour() {
        let points = curve(12.0, 0.5);
        let series = |strategy| PlotSeries {
            strategy,
            label: strategy.into(),
            learning: true,
            points: &points,
            level: None,
        };
        // The baselines' panel: three shaping strategies without a fixed colour, and a sweep's
        // second aarl series.
        let panel: Vec<_> = ["aarl", "sarsa", "separation", "role", "combined", "aarl"]
            .into_iter()
            .map(series)
            .collect();
        let colours = series_colours(&panel);
        assert_eq!(colours[0], fixed_colour("aarl").unwrap());
        assert_eq!(colours[1], fixed_colour("sarsa").unwrap());
        let distinct = |colours: &[RGBColor]| {
            for (i, a) in colours.iter().enumerate() {
                for b in &colours[i + 1..] {
                    assert_ne!(a, b, "{colours:?}");
                }
            }
        };
        distinct(&colours);
        // tables-4t's panel: five learners, each at two table sizes.
        let learners = ["aarl", "sarsa", "separation", "role", "combined"];
        let panel: Vec<_> = learners
            .iter()
            .chain(&learners)
            .copied()
            .map(series)
            .collect();
        distinct(&series_colours(&panel));
        // The simulator ablation's panel: both fixed strategies, each on the default and six
        // variants.
        let panel: Vec<_> = ["hand-coded", "keepaway"]
            .iter()
            .flat_map(|s| std::iter::repeat_n(*s, 7))
            .map(series)
            .collect();
        distinct(&series_colours(&panel));
    }

    #[test]
    fn writes_an_svg_and_a_png_that_decodes() {
        let dir = tempfile::tempdir().unwrap();
        let (svg, png) = (dir.path().join("curves.svg"), dir.path().join("curves.png"));
        let (a, b, fixed) = (curve(12.0, 0.5), curve(13.0, 0.3), curve(9.0, 0.0));
        let series = |strategy, label: &str, learning, points, level| PlotSeries {
            strategy,
            label: label.into(),
            learning,
            points,
            level,
        };
        let panels = [
            Panel {
                title: "2-Takeaway".into(),
                series: vec![
                    series("aarl", "aarl", true, &a, None),
                    series("sarsa", "sarsa", true, &b, None),
                    series("hand-coded", "hand-coded", false, &fixed, Some(9.0)),
                ],
            },
            Panel {
                title: "3-Takeaway".into(),
                series: vec![series("aarl", "aarl", true, &a[..3], None)],
            },
        ];
        write_plots(&svg, &png, &panels).unwrap();
        let svg_text = std::fs::read_to_string(&svg).unwrap();
        assert!(
            svg_text.contains("<svg")
                && svg_text.contains("2-Takeaway")
                && svg_text.contains("hand-coded")
        );
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let mut pixels = vec![0; reader.output_buffer_size()];
        let frame = reader.next_frame(&mut pixels).unwrap();
        assert_eq!((frame.width, frame.height), (WIDTH, 2 * PANEL_HEIGHT));
        // Not a blank canvas: many pixels are neither white nor one single colour.
        let distinct = pixels.chunks(3).filter(|p| p != &[255, 255, 255]).count();
        assert!(distinct > 10_000, "only {distinct} non-white pixels");
    }
}
