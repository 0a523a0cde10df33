//! What a SUMO network offers a scenario: its edges and lanes (count, width, length,
//! speed limit), its routes (loaded ones, or the through routes its links allow when
//! none are loaded), and each route's profile section by section. Read through the
//! libsumo bridge; the profile and the through routes are pure functions of what was read.

use super::sumo::Sumo;
use crate::Result;

/// One lane of an edge as SUMO has it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneInfo {
    /// Width (m).
    pub width_m: f64,
    /// Length (m): SUMO's, the same for all lanes of an edge.
    pub length_m: f64,
    /// Speed limit (m/s).
    pub max_speed_mps: f64,
    /// Geometric length of the lane's centre line (m).
    pub shape_length_m: f64,
}

/// One normal (non-junction) edge.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeInfo {
    /// Edge id.
    pub id: String,
    /// Its lanes, index 0 the rightmost.
    pub lanes: Vec<LaneInfo>,
    /// The normal edges its lanes lead to.
    pub successors: Vec<String>,
}

/// A network's edges and routes.
#[derive(Debug, Clone, PartialEq)]
pub struct NetSummary {
    /// Every normal edge, in SUMO's order.
    pub edges: Vec<EdgeInfo>,
    /// The loaded routes (id, edges); empty when none are loaded.
    pub routes: Vec<(String, Vec<String>)>,
}

/// One edge of a route, where it starts along the route and what it holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Edge id.
    pub edge: String,
    /// Distance along the route's lane-0 centre line where the edge starts (m): the road
    /// frame's `s`, so scenario `x = from_m - sumo.origin_m`.
    pub from_m: f64,
    /// Geometric length of the edge's lane 0 (m).
    pub length_m: f64,
    /// Number of lanes.
    pub lanes: usize,
    /// Narrowest and widest lane (m).
    pub width_m: (f64, f64),
    /// Lowest and highest lane speed limit (m/s).
    pub max_speed_mps: (f64, f64),
}

/// A route's sections, first to last.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteProfile {
    /// Route id (or `through route k` for a derived one).
    pub id: String,
    /// Its edges with what they hold.
    pub sections: Vec<Section>,
}

impl RouteProfile {
    /// Length along lane 0 from the route's start to its end (m).
    #[must_use]
    pub fn length_m(&self) -> f64 {
        self.sections.last().map_or(0.0, |s| s.from_m + s.length_m)
    }

    /// Fewest and most lanes along the route.
    #[must_use]
    pub fn lane_range(&self) -> (usize, usize) {
        let it = || self.sections.iter().map(|s| s.lanes);
        (it().min().unwrap_or(0), it().max().unwrap_or(0))
    }

    /// Lowest and highest speed limit along the route (m/s).
    #[must_use]
    pub fn speed_range_mps(&self) -> (f64, f64) {
        let lo = self.sections.iter().map(|s| s.max_speed_mps.0).fold(f64::INFINITY, f64::min);
        let hi = self.sections.iter().map(|s| s.max_speed_mps.1).fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    }

    /// Highest speed limit on the edges that overlap `[from_m, to_m]` (m/s); `None` when
    /// none does.
    #[must_use]
    pub fn max_speed_between_mps(&self, from_m: f64, to_m: f64) -> Option<f64> {
        self.sections.iter().filter(|s| s.from_m <= to_m && s.from_m + s.length_m >= from_m).map(|s| s.max_speed_mps.1).reduce(f64::max)
    }
}

/// Read the network SUMO has loaded: every normal edge and the loaded routes.
pub fn read_net(sumo: &Sumo) -> Result<NetSummary> {
    let edges = read_edges(sumo, &sumo.edge_ids(false)?)?;
    let mut routes = Vec::new();
    for id in sumo.route_ids()? {
        let r = sumo.route_edges(&id)?;
        routes.push((id, r));
    }
    Ok(NetSummary { edges, routes })
}

/// Read the edges `ids` (each once).
pub fn read_edges(sumo: &Sumo, ids: &[String]) -> Result<Vec<EdgeInfo>> {
    let mut edges: Vec<EdgeInfo> = Vec::new();
    for id in ids {
        if edges.iter().any(|e| &e.id == id) {
            continue;
        }
        let id = id.clone();
        let n = sumo.lane_count(&id)?;
        let mut lanes = Vec::with_capacity(n);
        let mut successors: Vec<String> = Vec::new();
        for k in 0..n {
            let lane = format!("{id}_{k}");
            let shape = sumo.lane_shape(&lane)?;
            let shape_length_m = shape.windows(2).map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1)).sum();
            lanes.push(LaneInfo {
                width_m: sumo.lane_width_m(&lane)?,
                length_m: sumo.lane_length_m(&lane)?,
                max_speed_mps: sumo.lane_max_speed_mps(&lane)?,
                shape_length_m,
            });
            for e in sumo.lane_successor_edges(&lane)? {
                if !e.starts_with(':') && !successors.contains(&e) {
                    successors.push(e);
                }
            }
        }
        edges.push(EdgeInfo { id, lanes, successors });
    }
    Ok(edges)
}

/// The profile of a route through `edges`. `gaps_m[k]` is the distance from the end of
/// edge `k - 1`'s lane 0 to the start of edge `k`'s (the junction), 0 for the first.
#[must_use]
pub fn profile(id: &str, net: &NetSummary, edges: &[String], gaps_m: &[f64]) -> Option<RouteProfile> {
    let mut from = 0.0;
    let mut sections = Vec::with_capacity(edges.len());
    for (k, e) in edges.iter().enumerate() {
        let info = net.edges.iter().find(|x| &x.id == e)?;
        from += gaps_m.get(k).copied().unwrap_or(0.0);
        let lane0 = info.lanes.first()?;
        let min_max = |f: fn(&LaneInfo) -> f64| {
            info.lanes.iter().map(f).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)))
        };
        sections.push(Section {
            edge: e.clone(),
            from_m: from,
            length_m: lane0.shape_length_m,
            lanes: info.lanes.len(),
            width_m: min_max(|l| l.width_m),
            max_speed_mps: min_max(|l| l.max_speed_mps),
        });
        from += lane0.shape_length_m;
    }
    Some(RouteProfile { id: id.to_string(), sections })
}

/// The through routes of a network with no routes loaded: every path along the edges'
/// links from an edge nothing leads to (a source) to one that leads nowhere (a sink),
/// each edge at most once per path, at most `max` paths, in a deterministic order.
#[must_use]
pub fn through_routes(net: &NetSummary, max: usize) -> Vec<Vec<String>> {
    let led_to: std::collections::BTreeSet<&str> = net.edges.iter().flat_map(|e| e.successors.iter().map(String::as_str)).collect();
    let mut sources: Vec<&EdgeInfo> = net.edges.iter().filter(|e| !led_to.contains(e.id.as_str())).collect();
    if sources.is_empty() {
        // A ring: start anywhere.
        sources = net.edges.iter().take(1).collect();
    }
    let mut out = Vec::new();
    for s in sources {
        let mut path = vec![s.id.clone()];
        walk(net, &mut path, &mut out, max);
    }
    out
}

fn walk(net: &NetSummary, path: &mut Vec<String>, out: &mut Vec<Vec<String>>, max: usize) {
    if out.len() >= max {
        return;
    }
    let last = path.last().expect("paths start with a source");
    let next: Vec<String> = net
        .edges
        .iter()
        .find(|e| &e.id == last)
        .map(|e| e.successors.iter().filter(|n| !path.contains(n)).cloned().collect())
        .unwrap_or_default();
    if next.is_empty() {
        out.push(path.clone());
        return;
    }
    for n in next {
        path.push(n);
        walk(net, path, out, max);
        path.pop();
    }
}

/// The junction gaps of a route: the distance from each edge's lane 0 end to the next
/// one's start, as the road frame measures it (0 for the first edge).
pub fn junction_gaps(sumo: &Sumo, edges: &[String]) -> Result<Vec<f64>> {
    let mut gaps = Vec::with_capacity(edges.len());
    let mut last: Option<(f64, f64)> = None;
    for e in edges {
        let shape = sumo.lane_shape(&format!("{e}_0"))?;
        let gap = match (last, shape.first()) {
            (Some(a), Some(b)) => (b.0 - a.0).hypot(b.1 - a.1),
            _ => 0.0,
        };
        gaps.push(gap);
        last = shape.last().copied();
    }
    Ok(gaps)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edge(id: &str, lanes: usize, succ: &[&str]) -> EdgeInfo {
        let lane = LaneInfo { width_m: 3.5, length_m: 100.0, max_speed_mps: 30.0, shape_length_m: 100.0 };
        EdgeInfo { id: id.into(), lanes: vec![lane; lanes], successors: succ.iter().map(|s| s.to_string()).collect() }
    }

    #[test]
    fn through_routes_follow_links_from_sources_to_sinks() {
        // A main road a -> b -> c with a ramp r joining at b, and an exit x leaving b.
        let net = NetSummary {
            edges: vec![edge("a", 3, &["b"]), edge("r", 1, &["b"]), edge("b", 4, &["c", "x"]), edge("c", 3, &[]), edge("x", 1, &[])],
            routes: vec![],
        };
        let routes = through_routes(&net, 10);
        let s = |r: &[&str]| r.iter().map(|e| e.to_string()).collect::<Vec<_>>();
        assert_eq!(routes, vec![s(&["a", "b", "c"]), s(&["a", "b", "x"]), s(&["r", "b", "c"]), s(&["r", "b", "x"])]);
        assert_eq!(through_routes(&net, 1).len(), 1);
        let p = profile("main", &net, &s(&["a", "b", "c"]), &[0.0, 0.5, 0.5]).unwrap();
        assert_eq!(p.lane_range(), (3, 4));
        assert!((p.length_m() - 301.0).abs() < 1e-9);
        assert!((p.sections[2].from_m - 201.0).abs() < 1e-9);
        assert_eq!(p.max_speed_between_mps(0.0, 50.0), Some(30.0));
        assert!(profile("bad", &net, &s(&["a", "zz"]), &[]).is_none());
    }
}
