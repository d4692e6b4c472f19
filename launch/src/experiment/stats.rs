//! The statistics of the report: final performance, Welch's t-test and time to a threshold.

use super::results::Episode;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Simulated cycles per hour (the server's 100 ms cycle).
pub const CYCLES_PER_HOUR: f64 = aarl_protocol::CYCLES_PER_HOUR as f64;
pub const SECONDS_PER_CYCLE: f64 = 3600.0 / CYCLES_PER_HOUR;

pub fn mean(xs: &[f64]) -> Option<f64> {
    (!xs.is_empty()).then(|| xs.iter().sum::<f64>() / xs.len() as f64)
}

/// Sample standard deviation (n - 1 in the denominator); undefined for fewer than two values.
pub fn sample_std(xs: &[f64]) -> Option<f64> {
    sample_variance(xs).map(f64::sqrt)
}

fn sample_variance(xs: &[f64]) -> Option<f64> {
    if xs.len() < 2 {
        return None;
    }
    let m = mean(xs)?;
    Some(xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (xs.len() - 1) as f64)
}

/// Mean and sample standard deviation over runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spread {
    pub mean: f64,
    pub std: Option<f64>,
    pub n: usize,
}

pub fn spread(xs: &[f64]) -> Option<Spread> {
    Some(Spread {
        mean: mean(xs)?,
        std: sample_std(xs),
        n: xs.len(),
    })
}

/// Mean episode duration (seconds) of the episodes that end in the last `fraction` of a run's
/// `cycles` simulated cycles: how good the learner is at the end.
pub fn final_performance(episodes: &[Episode], cycles: u64, fraction: f64) -> Option<f64> {
    let from = cycles as f64 * (1.0 - fraction);
    let tail: Vec<f64> = episodes
        .iter()
        .filter(|e| e.end_cycle as f64 > from)
        .map(|e| e.duration_cycles as f64 * SECONDS_PER_CYCLE)
        .collect();
    mean(&tail)
}

/// Mean episode duration (seconds) over the whole run.
pub fn overall_performance(episodes: &[Episode]) -> Option<f64> {
    let all: Vec<f64> = episodes
        .iter()
        .map(|e| e.duration_cycles as f64 * SECONDS_PER_CYCLE)
        .collect();
    mean(&all)
}

/// Welch's unequal-variances t-test of `mean(a) - mean(b)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Welch {
    pub mean_difference: f64,
    pub t: f64,
    /// Welch–Satterthwaite degrees of freedom.
    pub df: f64,
    /// Two-sided p-value.
    pub p_value: f64,
}

/// `None` when either side has fewer than two values or both have zero variance (no test is
/// defined then).
pub fn welch_t_test(a: &[f64], b: &[f64]) -> Option<Welch> {
    let (va, vb) = (sample_variance(a)?, sample_variance(b)?);
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (sa, sb) = (va / na, vb / nb);
    let se2 = sa + sb;
    if se2 <= 0.0 {
        return None;
    }
    let mean_difference = mean(a)? - mean(b)?;
    let t = mean_difference / se2.sqrt();
    let df = se2 * se2 / (sa * sa / (na - 1.0) + sb * sb / (nb - 1.0));
    let dist = StudentsT::new(0.0, 1.0, df).ok()?;
    // sf(|t|) directly rather than 1 - cdf, which loses the digits of small p-values.
    let p_value = (2.0 * dist.sf(t.abs())).min(1.0);
    Some(Welch {
        mean_difference,
        t,
        df,
        p_value,
    })
}

/// Two-sample Kolmogorov–Smirnov test of whether `a` and `b` come from one distribution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KolmogorovSmirnov {
    /// sup over x of |F_a(x) − F_b(x)|.
    pub d: f64,
    /// Asymptotic two-sided p-value: the Kolmogorov distribution's survival function at
    /// √(n·m/(n+m))·D (SciPy's `special.kolmogorov`; for the sample sizes of episode logs,
    /// hundreds, it agrees with exact methods to the digits that matter).
    pub p_value: f64,
}

/// `None` when either sample is empty.
pub fn ks_two_sample(a: &[f64], b: &[f64]) -> Option<KolmogorovSmirnov> {
    if a.is_empty() || b.is_empty() {
        return None;
    }
    let sorted = |v: &[f64]| {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        s
    };
    let (a, b) = (sorted(a), sorted(b));
    let (n, m) = (a.len() as f64, b.len() as f64);
    // Walk both sorted samples, stepping past every copy of the next value (ties step
    // together), and keep the largest gap between the two empirical CDFs.
    let (mut i, mut j, mut d) = (0, 0, 0.0f64);
    while i < a.len() && j < b.len() {
        let x = a[i].min(b[j]);
        while i < a.len() && a[i] <= x {
            i += 1;
        }
        while j < b.len() && b[j] <= x {
            j += 1;
        }
        d = d.max((i as f64 / n - j as f64 / m).abs());
    }
    let lambda = (n * m / (n + m)).sqrt() * d;
    Some(KolmogorovSmirnov {
        d,
        p_value: kolmogorov_sf(lambda),
    })
}

/// P(K > λ) for the Kolmogorov distribution: 2 Σ_{k≥1} (−1)^{k−1} e^{−2k²λ²}, which converges
/// fast for λ ≥ 0.2; below that the sum is 1 to machine precision.
fn kolmogorov_sf(lambda: f64) -> f64 {
    if lambda < 0.2 {
        return 1.0;
    }
    let mut sum = 0.0;
    for k in 1..=100 {
        let k = f64::from(k);
        let term = (-2.0 * k * k * lambda * lambda).exp();
        sum += if k % 2.0 == 1.0 { term } else { -term };
        if term < 1e-16 * sum.abs() {
            break;
        }
    }
    (2.0 * sum).clamp(0.0, 1.0)
}

/// The end (in hours) of the first bin whose value is at or below `threshold` (shorter episodes
/// are better), from `(bin end hour, value)` points in time order.
pub fn time_to_threshold(
    points: impl IntoIterator<Item = (f64, f64)>,
    threshold: f64,
) -> Option<f64> {
    points
        .into_iter()
        .find(|&(_, v)| v <= threshold)
        .map(|(h, _)| h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1e-300)
    }

    /// Reference values from SciPy 1.17.1: D from `scipy.stats.ks_2samp(a, b).statistic`, p
    /// from `scipy.special.kolmogorov(sqrt(n*m/(n+m)) * D)`.
    #[test]
    fn ks_matches_scipy() {
        let a = [1.0, 2.0, 2.0, 3.5, 4.0, 7.0, 9.0, 12.0];
        let b = [2.0, 5.0, 6.0, 6.5, 8.0, 11.0, 13.0, 15.0, 20.0, 21.0];
        let k = ks_two_sample(&a, &b).unwrap();
        assert!(close(k.d, 0.525, 1e-12), "{k:?}");
        assert!(close(k.p_value, 0.17247627033056132, 1e-9), "{k:?}");
        let a: Vec<f64> = (0..200).map(|i| f64::from(i) * 0.37 % 5.0).collect();
        let b: Vec<f64> = (0..150).map(|i| f64::from(i) * 0.41 % 5.0 + 0.3).collect();
        let k = ks_two_sample(&a, &b).unwrap();
        assert!(close(k.d, 0.07, 1e-9), "{k:?}");
        assert!(close(k.p_value, 0.7949893695038935, 1e-9), "{k:?}");
        for (lambda, p) in [
            (0.5, 0.9639452436648751),
            (1.36, 0.049485876755377876),
            (2.0, 0.0006709252557796953),
        ] {
            assert!(close(kolmogorov_sf(lambda), p, 1e-9), "{lambda}");
        }
        assert_eq!(ks_two_sample(&a, &a).unwrap().d, 0.0);
        assert!(ks_two_sample(&a, &[]).is_none());
    }

    /// Reference values from SciPy 1.17.1, `scipy.stats.ttest_ind(a, b, equal_var=False)`.
    #[test]
    fn welch_matches_scipy() {
        let a = [
            27.5, 21.0, 19.0, 23.6, 17.0, 17.9, 16.9, 20.1, 21.9, 22.6, 23.1, 19.6, 19.0, 21.7,
            21.4,
        ];
        let b = [
            27.1, 22.0, 20.8, 23.4, 23.4, 23.5, 25.8, 22.0, 24.8, 20.2, 21.9, 22.1, 22.9, 20.5,
            24.4,
        ];
        let w = welch_t_test(&a, &b).unwrap();
        assert!(close(w.t, -2.455_356_398_286_006, 1e-9), "{w:?}");
        assert!(close(w.df, 24.988_529_290_231_416, 1e-9), "{w:?}");
        assert!(close(w.p_value, 0.021_378_001_462_866_992, 1e-6), "{w:?}");

        let c = [8.1, 7.9, 8.4, 8.0, 7.7];
        let d = [10.2, 12.5, 9.8, 11.1, 13.0, 10.7, 12.2];
        let w = welch_t_test(&c, &d).unwrap();
        assert!(close(w.t, -7.002_071_754_773_218, 1e-9), "{w:?}");
        assert!(close(w.df, 6.736_179_390_964_613, 1e-9), "{w:?}");
        assert!(close(w.p_value, 0.000_251_918_571_558_8, 1e-6), "{w:?}");
    }

    #[test]
    fn welch_is_undefined_without_spread() {
        assert!(welch_t_test(&[1.0], &[2.0, 3.0]).is_none());
        assert!(welch_t_test(&[2.0, 2.0], &[3.0, 3.0]).is_none());
    }

    #[test]
    fn std_is_the_sample_std() {
        assert!(close(
            sample_std(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).unwrap(),
            2.138_089_935_299_395,
            1e-12
        ));
        assert_eq!(sample_std(&[3.0]), None);
    }

    #[test]
    fn final_performance_uses_only_the_last_fraction_of_the_run() {
        let e = |end, dur| Episode {
            end_cycle: end,
            duration_cycles: dur,
        };
        // 1000 cycles: the last 10% are the episodes that end after cycle 900.
        let eps = [
            e(100, 100),
            e(900, 800),
            e(950, 50),
            e(1000, 50),
            e(990, 40),
        ];
        assert!(close(
            final_performance(&eps, 1000, 0.1).unwrap(),
            4.666_666_666_666_667,
            1e-12
        ));
        assert_eq!(final_performance(&eps[..2], 1000, 0.1), None);
        assert!(close(overall_performance(&eps).unwrap(), 20.8, 1e-12));
    }

    #[test]
    fn threshold_time_is_the_first_bin_at_or_below() {
        let pts = [(0.5, 9.0), (1.0, 7.5), (1.5, 6.0), (2.0, 6.2), (2.5, 5.0)];
        assert_eq!(time_to_threshold(pts, 6.0), Some(1.5));
        assert_eq!(time_to_threshold(pts, 9.0), Some(0.5));
        assert_eq!(time_to_threshold(pts, 4.0), None);
    }

    proptest! {
        #[test]
        fn welch_is_antisymmetric_and_p_is_a_probability(
            a in prop::collection::vec(0.0f64..100.0, 2..20),
            b in prop::collection::vec(0.0f64..100.0, 2..20),
        ) {
            if let (Some(ab), Some(ba)) = (welch_t_test(&a, &b), welch_t_test(&b, &a)) {
                prop_assert!((ab.t + ba.t).abs() < 1e-9 * ab.t.abs().max(1.0));
                prop_assert!((ab.p_value - ba.p_value).abs() < 1e-9);
                prop_assert!((0.0..=1.0).contains(&ab.p_value));
                prop_assert!(ab.df >= 1.0 - 1e-9);
            }
        }
    }
}
