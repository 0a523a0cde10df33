//! The road frame of a SUMO route: the reference line along the rightmost through lane,
//! the lanes aligned by the network's links, and the stretches where other lanes are drivable.

use crate::geometry::{LaneSpan, Road, RoadFrame, UNBOUNDED_M, Vec2};
use crate::sim::sumo::Sumo;
use crate::sim::sumo_net;
use crate::{Error, Result};

/// A route's geometry: the road frame along it, the road, and where each edge starts.
#[derive(Debug, Clone)]
pub struct RouteGeometry {
    /// The frame along the centre line of the rightmost through lane (frame lane 0).
    pub frame: RoadFrame,
    /// Lane count and width.
    pub road: Road,
    /// Each edge with the frame distance where its lane 0 starts.
    pub edges: Vec<(String, f64)>,
    /// Per edge, the SUMO index of frame lane 0: frame lane `k` is SUMO lane `k + offset`
    /// (1 on an acceleration lane's edge, 1 on an on-ramp, whose one lane is frame lane -1).
    pub lane_offsets: Vec<i32>,
}

/// Where the vehicles of the ego's road are (DESIGN section 11, "only the road's traffic is
/// traffic"): the route's edges, the normal edges that lead into them within `reach_m` (an
/// on-ramp and the edges before it, the road before a merge), those they lead to (an exit),
/// and the junctions between them. A vehicle elsewhere (on a bridge over the route, on the
/// opposite carriageway, on a road that crosses it without a junction) is not a neighbour,
/// however close.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RoadEdges {
    normal: std::collections::BTreeSet<String>,
    junctions: std::collections::BTreeSet<String>,
}

impl RoadEdges {
    /// Whether a vehicle on edge `edge` (a normal edge, or an internal one `:J_n` of junction
    /// `J`) is on the road.
    #[must_use]
    pub fn contains(&self, edge: &str) -> bool {
        match edge.strip_prefix(':') {
            Some(internal) => internal.rsplit_once('_').is_some_and(|(junction, _)| self.junctions.contains(junction)),
            None => self.normal.contains(edge),
        }
    }
}

/// The [`RoadEdges`] of a route through `route_edges`, read from the loaded network, with
/// the edges that lead into it as far as `reach_m` upstream of it.
pub fn road_edges(sumo: &Sumo, route_edges: &[String], reach_m: f64) -> Result<RoadEdges> {
    // Every normal edge's length and its links: (edge it leads to, first internal lane).
    type Links = Vec<(String, String)>;
    let mut links: Vec<(String, f64, Links)> = Vec::new();
    for edge in sumo.edge_ids(false)? {
        let mut out = Vec::new();
        for k in 0..sumo.lane_count(&edge)? {
            for (to, via) in sumo.lane_links(&format!("{edge}_{k}"))? {
                out.push((sumo.lane_edge(&to)?, via));
            }
        }
        let length = sumo.lane_length_m(&format!("{edge}_0"))?;
        links.push((edge, length, out));
    }
    let mut road = RoadEdges { normal: route_edges.iter().cloned().collect(), ..RoadEdges::default() };
    // The internal lane `:J_n_k`: junction `J`.
    let junction_of = |via: &str| {
        via.strip_prefix(':').and_then(|v| v.rsplit_once('_')).and_then(|(e, _)| e.rsplit_once('_')).map(|(j, _)| j.to_string())
    };
    // Upstream, edge by edge: how far upstream of the route each edge starts (0 on the
    // route); an edge that leads into one ending less than `reach_m` upstream is on the road.
    let mut upstream: std::collections::BTreeMap<&str, f64> = route_edges.iter().map(|e| (e.as_str(), 0.0)).collect();
    let mut changed = true;
    while changed {
        changed = false;
        for (edge, length, out) in &links {
            for (to, via) in out {
                let Some(&ends_m) = upstream.get(to.as_str()).filter(|d| **d < reach_m) else { continue };
                road.junctions.extend(junction_of(via));
                let starts_m = if route_edges.contains(edge) { 0.0 } else { ends_m + length };
                if upstream.get(edge.as_str()).is_none_or(|d| starts_m < *d) {
                    upstream.insert(edge, starts_m);
                    changed = true;
                }
            }
        }
    }
    road.normal.extend(upstream.into_keys().map(str::to_string));
    // Downstream: the edges the route leads to (an exit) and the junctions on the way.
    for (_, _, out) in links.iter().filter(|(e, ..)| route_edges.contains(e)) {
        for (to, via) in out {
            road.normal.insert(to.clone());
            road.junctions.extend(junction_of(via));
        }
    }
    Ok(road)
}

/// The centre lines of the lanes on the ego's road, internal ones too, by lane id, with their
/// lengths and the lanes before them: where a SUMO driver's body lies along its lanes.
#[derive(Debug, Clone, Default)]
pub struct LaneShapes(std::collections::HashMap<String, LaneShape>);

/// One lane of [`LaneShapes`].
#[derive(Debug, Clone)]
struct LaneShape {
    points: Vec<Vec2>,
    /// Metres of shape per metre of SUMO's lane position (a lane's length may differ from its
    /// shape's).
    scale: f64,
    /// SUMO's length of the lane.
    length: f64,
    /// The lanes that lead into it (an internal lane, or a normal one where there is none).
    before: Vec<String>,
    /// The lanes it leads into.
    next: Vec<String>,
    /// Whether its edge is one of the route's.
    on_route: bool,
}

/// How many lanes back a car's body is followed (internal junction lanes are short).
const LANES_BACK: usize = 4;

/// How many lanes ahead a car on a lane that leads into the route is followed to the route.
const LANES_AHEAD: usize = 4;

impl LaneShapes {
    /// Read the shape, length and links of every lane whose edge is on `road` (a lane's id is
    /// its edge's, `_` and its index), marking those of the route's edges `route_edges`.
    pub fn read(sumo: &Sumo, road: &RoadEdges, route_edges: &[String]) -> Result<Self> {
        let mut shapes = Self::default();
        let mut links = Vec::new();
        for lane in sumo.lane_ids(true)? {
            let Some((edge, _)) = lane.rsplit_once('_') else { continue };
            if road.contains(edge) {
                let points = sumo.lane_shape(&lane)?.into_iter().map(|(x, y)| Vec2::new(x, y)).collect();
                shapes.insert(&lane, points, sumo.lane_length_m(&lane)?, route_edges.iter().any(|e| e == edge));
                links.extend(sumo.lane_links(&lane)?.into_iter().map(|(to, via)| (lane.clone(), if via.is_empty() { to } else { via })));
            }
        }
        for (from, next) in links {
            shapes.link(&from, &next);
        }
        Ok(shapes)
    }

    /// Add lane `id` along `points`, SUMO's length of it `length`, on one of the route's edges
    /// or not.
    pub fn insert(&mut self, id: &str, points: Vec<Vec2>, length: f64, on_route: bool) {
        let drawn: f64 = points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        let scale = if length > 0.0 { drawn / length } else { 1.0 };
        self.0.insert(id.to_string(), LaneShape { points, scale, length, before: Vec::new(), next: Vec::new(), on_route });
    }

    /// Record that lane `from` leads into lane `next` (ignored unless both are added).
    pub fn link(&mut self, from: &str, next: &str) {
        if !self.0.contains_key(from) {
            return;
        }
        if let Some(n) = self.0.get_mut(next) {
            if !n.before.iter().any(|b| b == from) {
                n.before.push(from.to_string());
            }
            let f = self.0.get_mut(from).expect("checked above");
            if !f.next.iter().any(|n| n == next) {
                f.next.push(next.to_string());
            }
        }
    }

    /// Where a car with its front at lane position `pos` of lane `lane`, a normal lane of an
    /// edge that leads into the route (the road before a merge, an on-ramp), will join the
    /// route: the route's lane it leads into, where that lane starts (world point and heading
    /// of its first segment) and how far ahead along the lanes between (m), the nearest where
    /// there are several; the same on an internal lane after such a lane. `None` on the
    /// route's lanes and the internal lanes between them, and for a lane that does not reach
    /// the route within [`LANES_AHEAD`] lanes (an exit).
    #[must_use]
    pub fn joining(&self, lane: &str, pos: f64) -> Option<(Vec2, f64, f64)> {
        let feeder = |id: &str, l: &LaneShape| !l.on_route && !id.starts_with(':');
        let l = self.0.get(lane).filter(|l| {
            feeder(lane, l) || (lane.starts_with(':') && l.before.iter().any(|b| self.0.get(b).is_some_and(|bl| feeder(b, bl))))
        })?;
        let (id, ahead) = self.route_lane_ahead(l, l.length - pos, LANES_AHEAD)?;
        let points = &self.0.get(id)?.points;
        let (a, b) = points.windows(2).map(|w| (w[0], w[1])).find(|(a, b)| (b - a).norm() > 1e-9)?;
        Some((a, (b - a).y.atan2((b - a).x), ahead))
    }

    /// The nearest route lane after lane `l` within `depth` lanes, and the distance to its
    /// start, `to_end` being the distance to the end of `l`.
    fn route_lane_ahead<'a>(&'a self, l: &'a LaneShape, to_end: f64, depth: usize) -> Option<(&'a str, f64)> {
        let mut best: Option<(&str, f64)> = None;
        for (id, n) in l.next.iter().filter_map(|id| Some((id.as_str(), self.0.get(id)?))) {
            let found = if n.on_route {
                Some((id, to_end))
            } else if depth > 1 {
                self.route_lane_ahead(n, to_end + n.length, depth - 1)
            } else {
                None
            };
            if let Some(f) = found.filter(|f| best.is_none_or(|b| f.1 < b.1)) {
                best = Some(f);
            }
        }
        best
    }

    /// The world heading (rad) SUMO gives a car of length `length` with its front at lane
    /// position `pos` of lane `lane` and not moving sideways: the chord from its back position
    /// to its front, the back followed onto the lanes before where the car spans two (and on
    /// the line of the first segment before a lane nothing leads into). Where lanes merge
    /// behind it, the way back is the one whose chord is nearest `drawn`, the angle SUMO
    /// reports (the chord's, plus that of any sideways motion). `None` for a lane not on the
    /// road.
    #[must_use]
    pub fn body_heading(&self, lane: &str, pos: f64, length: f64, drawn: f64) -> Option<f64> {
        let l = self.0.get(lane)?;
        let front = crate::geometry::point_along(&l.points, pos * l.scale)?;
        let off_drawn = |b: Vec2| {
            let d = front - b;
            (d.norm() > 1e-9).then(|| d.y.atan2(d.x)).map(|a| (crate::model::wrap_angle(a - drawn).abs(), a))
        };
        let mut best: Option<(f64, f64)> = None;
        self.each_point_at(lane, pos - length, LANES_BACK, &mut |b| {
            if let Some(c) = off_drawn(b).filter(|c| best.is_none_or(|m| c.0 < m.0)) {
                best = Some(c);
            }
        });
        best.map(|(_, a)| a)
    }

    /// Each point at lane position `pos` of lane `lane`, to `f`: one on the lane, or, for a
    /// position before its start, one on each way back through the lanes before it (at most
    /// `depth` lanes back).
    fn each_point_at<F: FnMut(Vec2)>(&self, lane: &str, pos: f64, depth: usize, f: &mut F) {
        let Some(l) = self.0.get(lane) else { return };
        let mut went_back = false;
        if pos < 0.0 && depth > 0 {
            for (id, b) in l.before.iter().filter_map(|b| Some((b, self.0.get(b)?))) {
                went_back = true;
                self.each_point_at(id, b.length + pos, depth - 1, f);
            }
        }
        if !went_back {
            if let Some(p) = crate::geometry::point_along(&l.points, pos * l.scale) {
                f(p);
            }
        }
    }
}

/// The normal edges that cross the route's reference line without being on its road
/// (`road`): a bridge over it, a road under it, a crossing without a junction. Each with the
/// frame distance of its first crossing, nearest the route's start first.
pub fn crossing_edges(sumo: &Sumo, geometry: &RouteGeometry, road: &RoadEdges) -> Result<Vec<(String, f64)>> {
    let mut found = Vec::new();
    for edge in sumo.edge_ids(false)?.into_iter().filter(|e| !road.contains(e)) {
        let mut first: Option<f64> = None;
        for k in 0..sumo.lane_count(&edge)? {
            let shape: Vec<Vec2> = sumo.lane_shape(&format!("{edge}_{k}"))?.into_iter().map(|(x, y)| Vec2::new(x, y)).collect();
            first = geometry.frame.crossings(&shape).into_iter().chain(first).reduce(f64::min);
        }
        found.extend(first.map(|s| (edge, s)));
    }
    found.sort_by(|a, b| a.1.total_cmp(&b.1));
    Ok(found)
}

/// The profile of a route of the loaded files (lanes, widths, speed limits per edge).
pub fn route_profile(sumo: &Sumo, route: &str) -> Result<sumo_net::RouteProfile> {
    let edges = sumo.route_edges(route)?;
    let net = sumo_net::NetSummary { edges: sumo_net::read_edges(sumo, &edges)?, routes: vec![] };
    let gaps = sumo_net::junction_gaps(sumo, &edges)?;
    sumo_net::profile(route, &net, &edges, &gaps)
        .ok_or_else(|| Error::invalid(format!("route {route}"), "names an edge the network does not have"))
}

/// The geometry of a route: the road frame along the centre line of the route's rightmost
/// through lane, the road (through-lane count and width, and the stretches where other lanes
/// are drivable), and where each edge starts.
///
/// Lanes are aligned by the network's links (issue 10): the through lanes are the lanes of
/// the route's last edge, frame lane `k` being its SUMO lane `k`; going back along the route,
/// each edge's lanes get the frame numbers of the lanes they lead to (the offset most of its
/// links agree on). On an on-ramp's acceleration lane, or a lane before a drop, the extra
/// lane is then frame lane -1 (`y < 0`), and an on-ramp itself holds lane -1 only: its
/// vehicles are seen and predicted like any other, and the road's [`LaneSpan`]s let the ego
/// drive there, so a route may start on the ramp; an exit lane, which leads off the route,
/// is no part of the road. A frame lane on two consecutive edges
/// must go on from one to the other. Where an edge has no frame lane 0 (an on-ramp), the
/// reference line is its nearest lane's centre line offset to where lane 0 would be. On a
/// route of one lane count every offset is 0 and there are no spans.
pub fn route_geometry(sumo: &Sumo, route: &str) -> Result<RouteGeometry> {
    let edges = sumo.route_edges(route).map_err(|e| match e {
        Error::Sumo { message, .. } => {
            Error::invalid("sumo.route", format!("`{route}` is not a route of the loaded SUMO files ({message})"))
        }
        other => other,
    })?;
    let bad_route = |reason: String| Error::invalid(format!("route {route}"), reason);
    let last = edges.last().ok_or_else(|| bad_route("has no edges".into()))?;
    let counts: Vec<i32> = edges.iter().map(|e| sumo.lane_count(e).map(|n| i32::try_from(n).unwrap_or(i32::MAX))).collect::<Result<_>>()?;
    if counts.contains(&0) {
        return Err(bad_route("has an edge without lanes".into()));
    }
    let width = sumo.lane_width_m(&format!("{last}_0"))?;
    for (e, &n) in edges.iter().zip(&counts) {
        for k in 0..n {
            let w = sumo.lane_width_m(&format!("{e}_{k}"))?;
            if (w - width).abs() > 0.01 {
                return Err(bad_route(format!("lane {e}_{k} is {w} m wide, {last}_0 is {width} m: the road frame needs one lane width")));
            }
        }
    }
    // Every lane's successor lanes, read once.
    let links: Vec<Vec<Vec<String>>> = edges
        .iter()
        .zip(&counts)
        .map(|(e, &n)| (0..n).map(|j| sumo.lane_successor_lanes(&format!("{e}_{j}"))).collect::<Result<_>>())
        .collect::<Result<_>>()?;
    let offsets = lane_offsets(&edges, &counts, &links).map_err(bad_route)?;
    let lanes = counts[counts.len() - 1];
    let (points, starts, ends) = reference_line(sumo, &edges, &counts, &offsets, width)?;
    let spans = drivable_spans(&edges, &counts, &offsets, &links, &starts, &ends);
    let lanes_u = u32::try_from(lanes).map_err(|_| bad_route("too many lanes".into()))?;
    let road = Road { spans, ..Road::uniform(lanes_u, width) };
    let right = offsets.iter().copied().max().unwrap_or(0).max(0);
    let left = counts.iter().zip(&offsets).map(|(n, off)| n - off).max().unwrap_or(lanes).max(lanes);
    if let Some((p, along)) = crate::geometry::sharp_corner(&points) {
        // The line runs along the right edge of the lanes; name the edge the corner is on.
        let edge = starts.iter().rev().find(|(_, start)| *start <= along + 1e-6).map_or("?", |(e, _)| e.as_str());
        return Err(bad_route(format!(
            "the right edge of its lanes turns by more than about 157 degrees on edge {edge}, at ({:.1}, {:.1}), {along:.1} m along the route: the road frame cannot follow it",
            p.x, p.y
        )));
    }
    let frame = RoadFrame::new(&points, f64::from(left + right) * width + 20.0)?;
    Ok(RouteGeometry { frame, road, edges: starts, lane_offsets: offsets })
}

/// Each edge's offset (the SUMO index of frame lane 0), from the last edge (0) back: the
/// offset most of its links to the next edge agree on, a tie to the larger one (the extra
/// lanes on the right); an error when a frame lane on both edges does not go on into
/// itself. `links[i][j]` are the successor lanes of SUMO lane `j` of edge `i`.
fn lane_offsets(edges: &[String], counts: &[i32], links: &[Vec<Vec<String>>]) -> std::result::Result<Vec<i32>, String> {
    let mut offsets = vec![0i32; edges.len()];
    for i in (0..edges.len().saturating_sub(1)).rev() {
        let next = format!("{}_", edges[i + 1]);
        let mut votes: std::collections::BTreeMap<i32, usize> = std::collections::BTreeMap::new();
        for (j, succ) in (0..counts[i]).zip(&links[i]) {
            for k in succ.iter().filter_map(|to| to.strip_prefix(&next).and_then(|k| k.parse::<i32>().ok())) {
                *votes.entry(j - k + offsets[i + 1]).or_default() += 1;
            }
        }
        offsets[i] = votes
            .iter()
            .max_by_key(|(off, n)| (**n, **off))
            .map(|(off, _)| *off)
            .ok_or_else(|| format!("no lane of {} leads to {}", edges[i], edges[i + 1]))?;
        let both = (-offsets[i]).max(-offsets[i + 1])..=(counts[i] - 1 - offsets[i]).min(counts[i + 1] - 1 - offsets[i + 1]);
        for f in both {
            let (from, to) = (format!("{}_{}", edges[i], f + offsets[i]), format!("{}_{}", edges[i + 1], f + offsets[i + 1]));
            if !links[i][(f + offsets[i]) as usize].contains(&to) {
                return Err(format!(
                    "lane {from} does not lead to {to}: lanes are counted by where they lead, and a lane that is on both edges must go on from one to the other"
                ));
            }
        }
    }
    Ok(offsets)
}

/// Each edge of a route with the frame distance where it starts (m).
type EdgeStarts = Vec<(String, f64)>;

/// The frame distance where each edge of a route ends (m): its start plus the length of
/// the reference line along it; from there to the next edge's start is the junction.
type EdgeEnds = Vec<f64>;

/// The road frame's reference line, frame lane 0's centre line edge by edge, and the frame
/// distance where each edge starts. Where an edge has no frame lane 0 (an on-ramp), its
/// nearest lane's centre line is moved to where lane 0 would be; consecutive edges moved
/// by the same number of lanes are moved as one line, so that the corners at their
/// junctions are mitred as SUMO's lanes are.
fn reference_line(sumo: &Sumo, edges: &[String], counts: &[i32], offsets: &[i32], width: f64) -> Result<(Vec<Vec2>, EdgeStarts, EdgeEnds)> {
    // Each edge's lane nearest frame lane 0, and how far lane 0 lies left of it.
    let mut shapes: Vec<(Vec<Vec2>, i32)> = Vec::with_capacity(edges.len());
    for (i, e) in edges.iter().enumerate() {
        let nearest = offsets[i].clamp(0, counts[i] - 1);
        let centre = sumo.lane_shape(&format!("{e}_{nearest}"))?.into_iter().map(|(x, y)| Vec2::new(x, y)).collect();
        shapes.push((centre, offsets[i] - nearest));
    }
    let mut k = 0;
    while k < shapes.len() {
        let shift = shapes[k].1;
        let run = shapes[k..].iter().take_while(|(_, s)| *s == shift).count();
        if shift != 0 {
            let joined: Vec<Vec2> = shapes[k..k + run].iter().flat_map(|(p, _)| p.iter().copied()).collect();
            let mut moved = offset_line(&joined, f64::from(shift) * width)?.into_iter();
            for (p, _) in &mut shapes[k..k + run] {
                *p = moved.by_ref().take(p.len()).collect();
            }
        }
        k += run;
    }
    let mut points: Vec<Vec2> = Vec::new();
    let mut starts = Vec::with_capacity(edges.len());
    let mut ends = Vec::with_capacity(edges.len());
    let mut length = 0.0;
    let mut last_shift = None;
    for (e, (shape, shift)) in edges.iter().zip(shapes) {
        if let (Some(&a), Some(&b)) = (points.last(), shape.first()) {
            let mut gap = vec![a];
            if last_shift != Some(shift) && points.len() >= 2 && shape.len() >= 2 {
                // Where a moved line meets a lane of its own (an on-ramp joining), the
                // junction may turn sharply: each side goes on straight for a third of the
                // gap first, so that both edges' ends keep their own normals in the frame.
                let third = (b - a).norm() / 3.0;
                gap.push(a + (a - points[points.len() - 2]).normalize() * third);
                gap.push(b - (shape[1] - b).normalize() * third);
            }
            gap.push(b);
            length += gap.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>();
            points.extend(&gap[1..gap.len() - 1]);
        }
        last_shift = Some(shift);
        starts.push((e.clone(), length));
        length += shape.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>();
        ends.push(length);
        points.extend(shape);
    }
    Ok((points, starts, ends))
}

/// The stretches where the drivable lanes differ from the through lanes. Drivable are, on
/// the last edge, all its lanes; before it, those that lead into a drivable lane of the
/// next edge or end (an acceleration lane); an exit lane, which leads off the route, is
/// not: the ego in it would leave its route. Each edge's lanes hold from its start to its
/// end; in the junction after it, only those of them that lead on: a lane that ends (an
/// acceleration lane) ends where SUMO's lane does, not at the next edge.
fn drivable_spans(
    edges: &[String],
    counts: &[i32],
    offsets: &[i32],
    links: &[Vec<Vec<String>>],
    starts: &[(String, f64)],
    ends: &[f64],
) -> Vec<LaneSpan> {
    let n = edges.len();
    let lanes = counts[n - 1];
    // Per edge: the drivable frame lanes on the edge, and in the junction after it.
    let mut drivable: Vec<((i32, i32), (i32, i32))> = vec![((0, lanes - 1), (0, lanes - 1)); n];
    let mut next: Vec<String> = (0..lanes).map(|k| format!("{}_{k}", edges[n - 1])).collect();
    let range = |keep: &[i32], i: usize| match (keep.first(), keep.last()) {
        (Some(&lo), Some(&hi)) => (lo, hi),
        _ => (0, counts[i] - 1),
    };
    for i in (0..n.saturating_sub(1)).rev() {
        let leads_on = |succ: &Vec<String>| succ.iter().any(|l| next.contains(l));
        let on_edge: Vec<i32> = (0..counts[i]).zip(&links[i]).filter(|(_, s)| s.is_empty() || leads_on(s)).map(|(j, _)| j).collect();
        let through: Vec<i32> = (0..counts[i]).zip(&links[i]).filter(|(_, s)| leads_on(s)).map(|(j, _)| j).collect();
        let ((lo, hi), (tlo, thi)) = (range(&on_edge, i), range(&through, i));
        drivable[i] = ((lo - offsets[i], hi - offsets[i]), (tlo - offsets[i], thi - offsets[i]));
        next = (lo..=hi).map(|j| format!("{}_{j}", edges[i])).collect();
    }
    let mut spans: Vec<LaneSpan> = Vec::new();
    let mut push = |from_x: f64, to_x: f64, (lowest, highest): (i32, i32)| match spans.last_mut() {
        _ if (lowest, highest) == (0, lanes - 1) || to_x <= from_x => {}
        Some(s) if s.to_x == from_x && (s.lowest, s.highest) == (lowest, highest) => s.to_x = to_x,
        _ => spans.push(LaneSpan { from_x, to_x, lowest, highest }),
    };
    for (i, &(on_edge, junction)) in drivable.iter().enumerate() {
        let from_x = if i == 0 { -UNBOUNDED_M } else { starts[i].1 };
        match starts.get(i + 1) {
            Some(&(_, next_start)) => {
                let end = ends[i].min(next_start);
                push(from_x, end, on_edge);
                push(end, next_start, junction);
            }
            None => push(from_x, UNBOUNDED_M, on_edge),
        }
    }
    spans
}

/// A lane's centre line moved `left_m` to its left (negative: to its right) with mitred
/// corners, as SUMO builds an edge's lanes side by side.
fn offset_line(centre: &[Vec2], left_m: f64) -> Result<Vec<Vec2>> {
    let frame = RoadFrame::new(centre, left_m.abs() + 1.0)?;
    let mut s = 0.0;
    let mut out = Vec::with_capacity(centre.len());
    for (k, p) in centre.iter().enumerate() {
        if k > 0 {
            s += (p - centre[k - 1]).norm();
        }
        out.push(frame.to_world(s.min(frame.length()), left_m).0);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::{LaneShapes, LaneSpan, RoadEdges, UNBOUNDED_M, drivable_spans};
    use crate::geometry::Vec2;

    /// ramp3's route `ramp` by hand: the ramp (one lane, frame -1) 0-438 m, a junction, the
    /// acceleration edge (four lanes, frame -1..2) 441-801 m, whose lane 0 ends, a junction,
    /// e1 (three lanes) from 810 m. Lane -1 is drivable to 801 m, where the acceleration
    /// lane ends, not to 810 m, where e1 starts.
    #[test]
    fn an_ending_lane_ends_at_its_edge_not_at_the_next_edge() {
        let edges: Vec<String> = ["ramp", "acc", "e1"].map(String::from).into();
        let lanes = |e: &str, ks: &[i32]| ks.iter().map(|k| format!("{e}_{k}")).collect::<Vec<_>>();
        let links = vec![
            vec![lanes("acc", &[0])],
            vec![vec![], lanes("e1", &[0]), lanes("e1", &[1]), lanes("e1", &[2])],
            vec![vec![], vec![], vec![]],
        ];
        let starts = vec![("ramp".to_string(), 0.0), ("acc".to_string(), 441.4), ("e1".to_string(), 810.0)];
        let ends = vec![438.1, 801.2, 2506.0];
        let spans = drivable_spans(&edges, &[1, 4, 3], &[1, 1, 0], &links, &starts, &ends);
        assert_eq!(
            spans,
            vec![
                LaneSpan { from_x: -UNBOUNDED_M, to_x: 441.4, lowest: -1, highest: -1 },
                LaneSpan { from_x: 441.4, to_x: 801.2, lowest: -1, highest: 2 },
            ]
        );
    }

    #[test]
    fn junctions_are_named_by_what_precedes_the_internal_index() {
        let road = RoadEdges { normal: ["a".to_string(), "b".to_string()].into(), junctions: ["cluster_1_2".to_string()].into() };
        assert!(road.contains("a") && road.contains("b") && !road.contains("bridge"));
        assert!(road.contains(":cluster_1_2_0") && road.contains(":cluster_1_2_13"));
        assert!(!road.contains(":cluster_1_3_0") && !road.contains(":cluster_1") && !road.contains(":"));
    }

    /// An off-ramp by hand: the main lane `m_0` along +x to x = 100, a 4 m internal lane `:j_0_0`
    /// on to (104, 0), the ramp `r_0` bending away at -30 degrees; and a second lane `s_0`
    /// leading into the internal lane from the south-west. A 10 m truck with its front 2 m onto
    /// the ramp has its back 4 m back on the main lane: SUMO's angle is the chord from (96, 0)
    /// to its front, not the ramp's heading. Where two ways lead back, the one nearer the
    /// drawn angle is taken; on the lane alone, the chord of the lane.
    #[test]
    fn a_body_spanning_two_lanes_lies_along_the_chord_from_its_back_on_the_lane_before() {
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let mut lanes = LaneShapes::default();
        lanes.insert("m_0", vec![Vec2::new(0.0, 0.0), Vec2::new(100.0, 0.0)], 100.0, true);
        lanes.insert(":j_0_0", vec![Vec2::new(100.0, 0.0), Vec2::new(104.0, 0.0)], 4.0, false);
        lanes.insert("r_0", vec![Vec2::new(104.0, 0.0), Vec2::new(104.0 + 50.0 * c, -50.0 * s)], 50.0, true);
        lanes.insert("s_0", vec![Vec2::new(100.0 - 20.0 * c, -20.0 * s), Vec2::new(100.0, 0.0)], 20.0, false);
        lanes.link("m_0", ":j_0_0");
        lanes.link(":j_0_0", "r_0");
        let front = Vec2::new(104.0 + 2.0 * c, -2.0 * s);
        let from = |back: Vec2| (front - back).y.atan2((front - back).x);
        let straight = from(Vec2::new(96.0, 0.0));
        assert!((lanes.body_heading("r_0", 2.0, 10.0, 0.0).unwrap() - straight).abs() < 1e-12);
        assert!((straight - (-(2.0 * s).atan2(8.0 + 2.0 * c))).abs() < 1e-12, "by hand");
        lanes.link("s_0", ":j_0_0");
        let other = from(Vec2::new(100.0 - 4.0 * c, -4.0 * s));
        assert!((lanes.body_heading("r_0", 2.0, 10.0, straight).unwrap() - straight).abs() < 1e-12);
        assert!((lanes.body_heading("r_0", 2.0, 10.0, other).unwrap() - other).abs() < 1e-12);
        assert!((lanes.body_heading("r_0", 30.0, 10.0, 0.0).unwrap() + 30f64.to_radians()).abs() < 1e-12);
        assert!((lanes.body_heading("m_0", 50.0, 10.0, 1.0).unwrap()).abs() < 1e-12);
        assert_eq!(lanes.body_heading("x_0", 5.0, 5.0, 0.0), None);
    }

    /// A merge by hand: the route's acceleration lane `acc_1` from (104, 0) along +x, reached
    /// from the main road's `f_0` (60 m, converging at 9 degrees from the left, ending at
    /// (100, 0)) through the 4 m internal lane `:j_1_0`, and also through a 10 m one to the
    /// route's `acc_2` (starting at (110, 3.5)); an exit lane `x_0` off the end of `f_0`
    /// leads nowhere on the route; the route's `acc_1` leads on through the internal `:k_0_0`.
    /// A car 20 m along `f_0` joins `acc_1`, the nearer, 40 + 4 m ahead, and one 1 m into
    /// `:j_1_0` 3 m ahead; cars on the route's lanes, on the internal lanes between them and
    /// on the exit join nothing.
    #[test]
    fn a_car_on_a_feeder_lane_joins_the_nearest_route_lane_ahead() {
        let a = 9f64.to_radians();
        let mut lanes = LaneShapes::default();
        lanes.insert("f_0", vec![Vec2::new(100.0 - 60.0 * a.cos(), 60.0 * a.sin()), Vec2::new(100.0, 0.0)], 60.0, false);
        lanes.insert(":j_1_0", vec![Vec2::new(100.0, 0.0), Vec2::new(104.0, 0.0)], 4.0, false);
        lanes.insert(":j_2_0", vec![Vec2::new(100.0, 0.0), Vec2::new(110.0, 3.5)], 10.0, false);
        lanes.insert("acc_1", vec![Vec2::new(104.0, 0.0), Vec2::new(404.0, 0.0)], 300.0, true);
        lanes.insert("acc_2", vec![Vec2::new(110.0, 3.5), Vec2::new(404.0, 3.5)], 294.0, true);
        lanes.insert("x_0", vec![Vec2::new(100.0, 0.0), Vec2::new(150.0, -30.0)], 58.3, false);
        lanes.insert(":k_0_0", vec![Vec2::new(404.0, 0.0), Vec2::new(408.0, 0.0)], 4.0, false);
        lanes.insert("e_0", vec![Vec2::new(408.0, 0.0), Vec2::new(900.0, 0.0)], 492.0, true);
        let links = [
            ("f_0", ":j_1_0"),
            (":j_1_0", "acc_1"),
            ("f_0", ":j_2_0"),
            (":j_2_0", "acc_2"),
            ("f_0", "x_0"),
            ("acc_1", ":k_0_0"),
            (":k_0_0", "e_0"),
        ];
        for (from, next) in links {
            lanes.link(from, next);
        }
        let (start, heading, ahead) = lanes.joining("f_0", 20.0).expect("joins");
        assert_eq!((start, heading), (Vec2::new(104.0, 0.0), 0.0));
        assert!((ahead - 44.0).abs() < 1e-12, "{ahead}");
        assert_eq!(lanes.joining(":j_1_0", 1.0), Some((Vec2::new(104.0, 0.0), 0.0, 3.0)));
        for (lane, pos) in [("acc_1", 5.0), (":k_0_0", 1.0), ("x_0", 3.0), ("none_0", 1.0)] {
            assert_eq!(lanes.joining(lane, pos), None, "{lane}");
        }
    }
}
