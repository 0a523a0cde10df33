//! What a run measures as it goes: lane-change completion, minimum gap and time to
//! collision, mean speed, comfort, decision latency.

use serde::{Deserialize, Serialize};

use crate::geometry::{Road, distance_obb_obb};
use crate::model::VehicleState;
use crate::sim::Observed;

/// Where and when the lane change completed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LaneChange {
    /// Time the ego's centre settled in the target lane (start of the qualifying hold) (s).
    pub time_s: f64,
    /// The ego's distance along the road at that time (m).
    pub x_m: f64,
    /// Distance travelled from the start of the run to there (m).
    pub distance_m: f64,
}

/// Watches for a completed lane change (DESIGN section 9): the ego's centre in the
/// target lane and within `tolerance_m` of its centre line for at least `hold_s`.
#[derive(Debug, Clone)]
pub struct LaneChangeWatch {
    road: Road,
    target_lane: u32,
    tolerance_m: f64,
    hold_s: f64,
    start_x: f64,
    since: Option<(f64, f64)>,
    done: Option<LaneChange>,
}

impl LaneChangeWatch {
    /// A watch for a change to `target_lane`, starting from `start_x`.
    #[must_use]
    pub fn new(road: Road, target_lane: u32, start_x: f64) -> Self {
        Self { road, target_lane, tolerance_m: 0.5, hold_s: 1.0, start_x, since: None, done: None }
    }

    /// Feed the ego's state at time `t`.
    pub fn observe(&mut self, t: f64, s: &VehicleState) {
        if self.done.is_some() {
            return;
        }
        let inside = self.road.lane_of(s.y) == self.target_lane
            && (s.y - self.road.lane_centre(self.target_lane)).abs() <= self.tolerance_m
            && s.y >= 0.0
            && s.y <= self.road.width();
        match (inside, self.since) {
            (false, _) => self.since = None,
            (true, None) => self.since = Some((t, s.x)),
            (true, Some((t0, x0))) if t - t0 >= self.hold_s - 1e-9 => {
                self.done = Some(LaneChange { time_s: t0, x_m: x0, distance_m: x0 - self.start_x });
            }
            (true, Some(_)) => {}
        }
    }

    /// The completed lane change, if any.
    #[must_use]
    pub fn completed(&self) -> Option<LaneChange> {
        self.done
    }
}

/// Summary of the run's safety, speed and comfort measures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Measures {
    /// Smallest distance between the ego's body and any other body (m).
    pub min_gap_m: Option<f64>,
    /// Smallest time to collision with the vehicle ahead or behind in the ego's lane (s).
    pub min_ttc_s: Option<f64>,
    /// Mean ego speed (m/s).
    pub mean_speed_mps: f64,
    /// Largest magnitude of the ego's acceleration between simulation steps (m/s^2).
    pub peak_accel_mps2: f64,
    /// Largest magnitude of the ego's jerk between simulation steps (m/s^3).
    pub peak_jerk_mps3: f64,
}

/// Accumulates [`Measures`] step by step.
#[derive(Debug, Clone, Default)]
pub struct MeasureAccumulator {
    m: Measures,
    speed_sum: f64,
    samples: u64,
    prev_speed: Option<f64>,
    prev_accel: Option<f64>,
}

impl MeasureAccumulator {
    /// Feed one step: the ego and its neighbours in the road frame, the step length `dt`.
    pub fn observe(&mut self, road: &Road, ego: &Observed, neighbours: &[Observed], dt: f64) {
        let s = &ego.state;
        self.speed_sum += s.v;
        self.samples += 1;
        if let Some(v0) = self.prev_speed {
            let a = (s.v - v0) / dt;
            self.m.peak_accel_mps2 = self.m.peak_accel_mps2.max(a.abs());
            if let Some(a0) = self.prev_accel {
                self.m.peak_jerk_mps3 = self.m.peak_jerk_mps3.max(((a - a0) / dt).abs());
            }
            self.prev_accel = Some(a);
        }
        self.prev_speed = Some(s.v);

        let body = s.body(&ego.dims);
        let lane = road.lane_at(s.x, s.y);
        for n in neighbours {
            let gap = distance_obb_obb(&body, &n.state.body(&n.dims));
            self.m.min_gap_m = Some(self.m.min_gap_m.map_or(gap, |g| g.min(gap)));
            if road.lane_at(n.state.x, n.state.y) != lane {
                continue;
            }
            let ahead = n.state.x > s.x;
            let bumper_gap = (n.state.x - s.x).abs() - 0.5 * (n.dims.length + ego.dims.length);
            let closing = if ahead { s.v - n.state.v } else { n.state.v - s.v };
            if bumper_gap > 0.0 && closing > 0.0 {
                let ttc = bumper_gap / closing;
                self.m.min_ttc_s = Some(self.m.min_ttc_s.map_or(ttc, |t| t.min(ttc)));
            }
        }
    }

    /// The measures so far.
    #[must_use]
    pub fn summary(&self) -> Measures {
        let mut m = self.m;
        m.mean_speed_mps = if self.samples > 0 { self.speed_sum / self.samples as f64 } else { 0.0 };
        m
    }
}

/// Median and 99th percentile of decision latency (ms).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Latency {
    /// Number of decisions.
    pub decisions: usize,
    /// Median (ms).
    pub median_ms: f64,
    /// 99th percentile (ms).
    pub p99_ms: f64,
    /// Largest (ms).
    pub max_ms: f64,
}

impl Latency {
    /// The summary of a set of samples.
    #[must_use]
    pub fn of(samples: &[f64]) -> Self {
        if samples.is_empty() {
            return Self::default();
        }
        let mut s = samples.to_vec();
        s.sort_by(f64::total_cmp);
        Self { decisions: s.len(), median_ms: quantile_sorted(&s, 0.5), p99_ms: quantile_sorted(&s, 0.99), max_ms: s[s.len() - 1] }
    }
}

/// Quantile `q` of sorted samples by linear interpolation between order statistics.
#[must_use]
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::VehicleDims;

    #[test]
    fn lane_change_needs_a_one_second_hold_near_the_centre() {
        let mut w = LaneChangeWatch::new(Road::paper(), 2, 5.0);
        let at = |x: f64, y: f64| VehicleState::new(x, y, 0.0, 20.0);
        w.observe(0.0, &at(5.0, 6.0));
        w.observe(1.0, &at(25.0, 9.6)); // in lane III but 0.4 m off centre: counts
        w.observe(1.5, &at(35.0, 10.7)); // 0.7 m off: hold broken
        w.observe(2.0, &at(45.0, 10.2));
        w.observe(2.5, &at(55.0, 10.0));
        assert_eq!(w.completed(), None);
        w.observe(3.0, &at(65.0, 10.0));
        assert_eq!(w.completed(), Some(LaneChange { time_s: 2.0, x_m: 45.0, distance_m: 40.0 }));
    }

    #[test]
    fn measures_gap_ttc_speed_and_comfort() {
        let road = Road::paper();
        let dims = VehicleDims::paper();
        let obs = |id: &str, x: f64, y: f64, v: f64| Observed {
            id: id.into(),
            state: VehicleState::new(x, y, 0.0, v),
            dims,
            kind: "t".into(),
            signalling: None,
            model_body: None,
        };
        let mut acc = MeasureAccumulator::default();
        // Leader 15 m ahead (10 m bumper gap), closing at 5 m/s: TTC 2 s. A car beside
        // in the next lane 4 m over: a 2 m gap, no TTC.
        acc.observe(&road, &obs("ego", 0.0, 6.0, 20.0), &[obs("a", 15.0, 6.0, 15.0), obs("b", 0.0, 10.0, 20.0)], 0.1);
        acc.observe(&road, &obs("ego", 2.0, 6.0, 19.0), &[], 0.1);
        acc.observe(&road, &obs("ego", 4.0, 6.0, 19.0), &[], 0.1);
        let m = acc.summary();
        assert_eq!(m.min_gap_m, Some(2.0));
        assert_eq!(m.min_ttc_s, Some(2.0));
        assert!((m.mean_speed_mps - 58.0 / 3.0).abs() < 1e-12);
        assert!((m.peak_accel_mps2 - 10.0).abs() < 1e-9);
        assert!((m.peak_jerk_mps3 - 100.0).abs() < 1e-6);
    }

    #[test]
    fn latency_quantiles() {
        let l = Latency::of(&[4.0, 1.0, 3.0, 2.0, 5.0]);
        assert_eq!((l.decisions, l.median_ms, l.max_ms), (5, 3.0, 5.0));
        assert!((l.p99_ms - 4.96).abs() < 1e-12);
        assert_eq!(quantile_sorted(&[1.0, 2.0], 0.25), 1.25);
    }
}
