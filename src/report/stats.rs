//! The statistics of a report: rates with Wilson score intervals, quartiles of a
//! sample, and the ROC curve, AUC and accuracy of a score against a binary truth.

use serde::Serialize;

use crate::cosim::metrics::quantile_sorted;

/// The standard normal quantile of a two-sided 95 % interval.
pub const Z_95: f64 = 1.959_963_984_540_054;

/// An estimated proportion and its confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Interval {
    /// The observed proportion.
    pub estimate: f64,
    /// Lower end of the interval.
    pub low: f64,
    /// Upper end of the interval.
    pub high: f64,
}

/// The Wilson score interval of `count` successes in `trials` at normal quantile `z`;
/// `None` without trials.
#[must_use]
pub fn wilson(count: usize, trials: usize, z: f64) -> Option<Interval> {
    if trials == 0 {
        return None;
    }
    let n = trials as f64;
    let p = count as f64 / n;
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    Some(Interval { estimate: p, low: (centre - half).max(0.0), high: (centre + half).min(1.0) })
}

/// A count out of a number of trials, with its 95 % Wilson interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rate {
    /// Trials that had the property.
    pub count: usize,
    /// Trials.
    pub trials: usize,
    /// Proportion and 95 % Wilson interval (`None` without trials).
    pub ci95: Option<Interval>,
}

impl Rate {
    /// The rate of the `true` values.
    #[must_use]
    pub fn of(flags: impl IntoIterator<Item = bool>) -> Self {
        let (count, trials) = flags.into_iter().fold((0, 0), |(c, n), f| (c + usize::from(f), n + 1));
        Self { count, trials, ci95: wilson(count, trials, Z_95) }
    }
}

/// Order statistics and mean of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spread {
    /// Sample size.
    pub n: usize,
    /// Smallest value.
    pub min: f64,
    /// First quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q3: f64,
    /// Largest value.
    pub max: f64,
    /// Mean.
    pub mean: f64,
}

impl Spread {
    /// The spread of the finite values (quantiles by linear interpolation between order
    /// statistics); `None` when there are none.
    #[must_use]
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Self> {
        let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        Some(Self {
            n: v.len(),
            min: v[0],
            q1: quantile_sorted(&v, 0.25),
            median: quantile_sorted(&v, 0.5),
            q3: quantile_sorted(&v, 0.75),
            max: v[v.len() - 1],
            mean: v.iter().sum::<f64>() / v.len() as f64,
        })
    }
}

/// A score and whether its item is truly positive.
pub type Scored = (f64, bool);

/// How well a score separates positives from negatives.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Classifier {
    /// Positive items.
    pub positives: usize,
    /// Negative items.
    pub negatives: usize,
    /// Area under the ROC curve (`None` unless both classes occur).
    pub auc: Option<f64>,
    /// Share classified correctly when a score of at least 0.5 means positive.
    pub accuracy_at_half: f64,
}

impl Classifier {
    /// The quality of a set of scored items; `None` when there are none.
    #[must_use]
    pub fn of(scored: &[Scored]) -> Option<Self> {
        if scored.is_empty() {
            return None;
        }
        let positives = scored.iter().filter(|s| s.1).count();
        let correct = scored.iter().filter(|&&(score, positive)| (score >= 0.5) == positive).count();
        Some(Self {
            positives,
            negatives: scored.len() - positives,
            auc: auc(scored),
            accuracy_at_half: correct as f64 / scored.len() as f64,
        })
    }
}

/// The area under the ROC curve as the Mann-Whitney statistic: the probability that a
/// random positive scores above a random negative, ties counting one half. `None`
/// unless both classes occur.
#[must_use]
pub fn auc(scored: &[Scored]) -> Option<f64> {
    let mut s = scored.to_vec();
    s.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut rank_sum, mut positives) = (0.0, 0usize);
    let mut i = 0;
    while i < s.len() {
        let j = i + s[i..].iter().take_while(|x| x.0 == s[i].0).count();
        // Ranks i+1 ..= j share their mean.
        let mean_rank = (i + 1 + j) as f64 / 2.0;
        let tied_positives = s[i..j].iter().filter(|x| x.1).count();
        rank_sum += mean_rank * tied_positives as f64;
        positives += tied_positives;
        i = j;
    }
    let negatives = s.len() - positives;
    if positives == 0 || negatives == 0 {
        return None;
    }
    let (p, n) = (positives as f64, negatives as f64);
    Some((rank_sum - p * (p + 1.0) / 2.0) / (p * n))
}

/// The ROC curve `(false positive rate, true positive rate)` from `(0, 0)` to `(1, 1)`,
/// one point per distinct score taken as the threshold (tied scores give one diagonal
/// step, so the area under it is [`auc`]). Empty unless both classes occur.
#[must_use]
pub fn roc_curve(scored: &[Scored]) -> Vec<(f64, f64)> {
    let positives = scored.iter().filter(|s| s.1).count();
    let negatives = scored.len() - positives;
    if positives == 0 || negatives == 0 {
        return vec![];
    }
    let mut s = scored.to_vec();
    s.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut points = vec![(0.0, 0.0)];
    let (mut tp, mut fp) = (0usize, 0usize);
    for (k, item) in s.iter().enumerate() {
        if item.1 {
            tp += 1;
        } else {
            fp += 1;
        }
        if s.get(k + 1).is_none_or(|next| next.0 != item.0) {
            points.push((fp as f64 / negatives as f64, tp as f64 / positives as f64));
        }
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn wilson_intervals_by_hand() {
        // 2/10, z = 1.96: p = 0.2, z^2 = 3.8415; denominator 1 + 0.38415 = 1.38415;
        // centre (0.2 + 0.19207) / 1.38415 = 0.28326; half-width
        // 1.96 / 1.38415 * sqrt(0.016 + 0.0096037) = 0.22658: [0.0567, 0.5098].
        let i = wilson(2, 10, Z_95).unwrap();
        assert_eq!(i.estimate, 0.2);
        assert!(close(i.low, 0.0567, 1e-4) && close(i.high, 0.5098, 1e-4), "{i:?}");
        // 0/20: centre = half-width = (z^2 / 40) / (1 + z^2 / 20) = 0.09604 / 1.19207 = 0.08056.
        let i = wilson(0, 20, Z_95).unwrap();
        assert!(close(i.low, 0.0, 1e-12) && close(i.high, 0.1611, 1e-4), "{i:?}");
        // 20/20 mirrors 0/20.
        let i = wilson(20, 20, Z_95).unwrap();
        assert!(close(i.low, 0.8389, 1e-4) && close(i.high, 1.0, 1e-12), "{i:?}");
        assert_eq!(wilson(0, 0, Z_95), None);
    }

    #[test]
    fn rates_count_true_flags() {
        let r = Rate::of([true, false, false, true, false, false, false, false, false, false]);
        assert_eq!((r.count, r.trials), (2, 10));
        assert_eq!(r.ci95, wilson(2, 10, Z_95));
        assert_eq!(Rate::of([]).ci95, None);
    }

    #[test]
    fn quartiles_interpolate_between_order_statistics() {
        let s = Spread::of([10.0, 1.0, 4.0, 3.0, 2.0]).unwrap();
        assert_eq!((s.n, s.min, s.q1, s.median, s.q3, s.max, s.mean), (5, 1.0, 2.0, 3.0, 4.0, 10.0, 4.0));
        // Four values: positions 0.75, 1.5, 2.25.
        let s = Spread::of([4.0, 3.0, 2.0, 1.0, f64::NAN]).unwrap();
        assert_eq!((s.n, s.q1, s.median, s.q3), (4, 1.75, 2.5, 3.25));
        assert_eq!(Spread::of([]), None);
    }

    #[test]
    fn auc_counts_ties_as_half() {
        // Positives 0.9, 0.6, 0.4; negatives 0.6, 0.2. Pairs (pos, neg): 0.9 beats both,
        // 0.6 ties 0.6 and beats 0.2, 0.4 loses to 0.6 and beats 0.2: 4.5 of 6.
        let s = [(0.9, true), (0.6, true), (0.4, true), (0.6, false), (0.2, false)];
        assert!(close(auc(&s).unwrap(), 0.75, 1e-12));
        let c = Classifier::of(&s).unwrap();
        // At 0.5: 0.9 and 0.6 positive (right), 0.4 negative (wrong), 0.6 negative
        // called positive (wrong), 0.2 right: 3 of 5.
        assert_eq!((c.positives, c.negatives, c.accuracy_at_half), (3, 2, 0.6));
        assert_eq!(auc(&[(0.3, true), (0.8, true)]), None);
        assert!(close(auc(&[(0.5, true), (0.5, false)]).unwrap(), 0.5, 1e-12));
        assert!(close(auc(&[(0.1, true), (0.9, false)]).unwrap(), 0.0, 1e-12));
    }

    #[test]
    fn roc_curve_has_one_point_per_threshold_and_its_area_is_the_auc() {
        let s = [(0.9, true), (0.6, true), (0.4, true), (0.6, false), (0.2, false)];
        let roc = roc_curve(&s);
        assert_eq!(roc, vec![(0.0, 0.0), (0.0, 1.0 / 3.0), (0.5, 2.0 / 3.0), (0.5, 1.0), (1.0, 1.0)]);
        let area: f64 = roc.windows(2).map(|w| (w[1].0 - w[0].0) * (w[0].1 + w[1].1) / 2.0).sum();
        assert!(close(area, 0.75, 1e-12));
        assert!(roc_curve(&[(0.5, false)]).is_empty());
    }
}
