//! What was loaded: edges, lanes and their geometry, routes, vehicle types.

use super::session::Sumo;
use crate::error::{Error, Result};

impl Sumo {
    /// The edge ids of the network; internal (junction) edges, whose ids start with `:`, only
    /// if `include_internal`.
    pub fn edge_ids(&self, include_internal: bool) -> Result<Vec<String>> {
        let ids: Vec<String> = self.get(&self.api.edge_ids, (), "")?;
        Ok(keep_internal(ids, include_internal))
    }

    /// The number of lanes of edge `edge`.
    pub fn lane_count(&self, edge: &str) -> Result<usize> {
        self.get(&self.api.edge_lane_count, (edge,), format_args!("{edge:?}"))
    }

    /// The lane ids of the network (`<edge>_<index>`); internal lanes only if `include_internal`.
    pub fn lane_ids(&self, include_internal: bool) -> Result<Vec<String>> {
        let ids: Vec<String> = self.get(&self.api.lane_ids, (), "")?;
        Ok(keep_internal(ids, include_internal))
    }

    /// The centre line of lane `lane` as (x, y) points, in driving direction.
    pub fn lane_shape(&self, lane: &str) -> Result<Vec<(f64, f64)>> {
        self.get(&self.api.lane_shape, (lane,), format_args!("{lane:?}"))
    }

    /// The width of lane `lane`.
    pub fn lane_width_m(&self, lane: &str) -> Result<f64> {
        self.get(&self.api.lane_width, (lane,), format_args!("{lane:?}"))
    }

    /// The length of lane `lane`. All lanes of an edge have the edge's length, so on a curve
    /// lane positions are scaled against the lane's geometric length.
    pub fn lane_length_m(&self, lane: &str) -> Result<f64> {
        self.get(&self.api.lane_length, (lane,), format_args!("{lane:?}"))
    }

    /// The speed limit of lane `lane` (m/s).
    pub fn lane_max_speed_mps(&self, lane: &str) -> Result<f64> {
        self.get(&self.api.lane_max_speed, (lane,), format_args!("{lane:?}"))
    }

    /// The edges that lane `lane` leads to through its junction links (ids of normal
    /// edges, each once, in SUMO's order).
    pub fn lane_successor_edges(&self, lane: &str) -> Result<Vec<String>> {
        let mut edges: Vec<String> = Vec::new();
        for l in self.lane_successor_lanes(lane)? {
            let e = self.lane_edge(&l)?;
            if !edges.contains(&e) {
                edges.push(e);
            }
        }
        Ok(edges)
    }

    /// The lanes that lane `lane` leads to through its junction links (normal lanes).
    pub fn lane_successor_lanes(&self, lane: &str) -> Result<Vec<String>> {
        Ok(self.lane_links(lane)?.into_iter().map(|(to, _)| to).collect())
    }

    /// Lane `lane`'s junction links: each the normal lane it leads to and the first internal
    /// (junction) lane on the way, `""` when there is none.
    pub fn lane_links(&self, lane: &str) -> Result<Vec<(String, String)>> {
        // (approached lane, has priority, is open, has foe, approached internal lane,
        // state, direction, length): libsumo's extended link tuples.
        type Link = (String, bool, bool, bool, String, String, String, f64);
        let links: Vec<Link> = self.get(&self.api.lane_links, (lane,), format_args!("{lane:?}"))?;
        Ok(links.into_iter().map(|l| (l.0, l.4)).collect())
    }

    /// The edge of lane `lane`.
    pub fn lane_edge(&self, lane: &str) -> Result<String> {
        self.get(&self.api.lane_edge, (lane,), format_args!("{lane:?}"))
    }

    /// The ids of the routes SUMO has loaded (route and additional files, routes added since).
    pub fn route_ids(&self) -> Result<Vec<String>> {
        self.get(&self.api.route_ids, (), "")
    }

    /// Add route `id` through `edges` (consecutive, connected edge ids).
    pub fn add_route(&mut self, id: &str, edges: &[&str]) -> Result<()> {
        if edges.is_empty() {
            return Err(Error::invalid(format!("route {id:?}"), "no edges; expected at least one edge id"));
        }
        self.run(&self.api.route_add, (id, edges.to_vec()), format_args!("{id:?}, {edges:?}"))
    }

    /// The edges of route `id`.
    pub fn route_edges(&self, id: &str) -> Result<Vec<String>> {
        self.get(&self.api.route_edges, (id,), format_args!("{id:?}"))
    }

    /// The vehicle type ids known to SUMO: its `DEFAULT_*` types, the loaded types and the ids
    /// of vehicle type distributions (e.g. `mixed`).
    pub fn vehicle_type_ids(&self) -> Result<Vec<String>> {
        self.get(&self.api.type_ids, (), "")
    }

    /// The length of vehicle type `type_id`.
    pub fn vehicle_type_length_m(&self, type_id: &str) -> Result<f64> {
        self.get(&self.api.type_length, (type_id,), format_args!("{type_id:?}"))
    }

    /// The width of vehicle type `type_id`.
    pub fn vehicle_type_width_m(&self, type_id: &str) -> Result<f64> {
        self.get(&self.api.type_width, (type_id,), format_args!("{type_id:?}"))
    }
}

/// `ids` without internal (`:`) ones unless `include_internal`.
fn keep_internal(mut ids: Vec<String>, include_internal: bool) -> Vec<String> {
    if !include_internal {
        ids.retain(|id| !id.starts_with(':'));
    }
    ids
}
