//! `inspect`: what a SUMO network or configuration offers a scenario (routes, and along
//! each its edges' lane counts, widths, lengths and speed limits, and what a scenario
//! there needs), or a scenario checked against its network without running it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::experiment::LoadedScenario;
use crate::experiment::run::check_on_net;
use crate::experiment::scenario::{COMMAND_LINE, blame_override};
use crate::sim::sumo::{StartOptions, Sumo};
use crate::sim::sumo_net::{RouteProfile, junction_gaps, profile, read_net, through_routes};
use crate::sim::sumo_world::{crossing_edges, road_edges, route_geometry};

/// Most through routes looked for in a net with none loaded.
const MAX_THROUGH_ROUTES: usize = 1000;

/// Arguments of `inspect`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("what").required(true).args(["file", "scenario"])))]
pub struct InspectArgs {
    /// A SUMO network (`.net.xml`) or configuration (`.sumocfg`).
    pub file: Option<PathBuf>,
    /// Instead: check this scenario against its network (starts, lanes, section, ego type).
    #[arg(long, conflicts_with = "file")]
    pub scenario: Option<PathBuf>,
    /// Override a scenario field, as in `run` (repeatable).
    #[arg(long = "set", value_name = "FIELD=VALUE", value_parser = crate::cli::run::parse_override, requires = "scenario")]
    pub overrides: Vec<(String, String)>,
    /// How the routes are listed.
    #[command(flatten)]
    pub listing: Listing,
}

/// Which routes `inspect` lists, and how many: those that pass the filters, the most lanes,
/// then the highest speed limit, then the longest first.
#[derive(Debug, Clone, clap::Args)]
pub struct Listing {
    /// Routes shown, after sorting and filtering.
    #[arg(long, default_value_t = 12, value_parser = clap::value_parser!(usize), conflicts_with = "all")]
    pub limit: usize,
    /// Show every route.
    #[arg(long)]
    pub all: bool,
    /// Only routes with at least this many lanes somewhere.
    #[arg(long, value_name = "N")]
    pub min_lanes: Option<usize>,
    /// Only routes with a speed limit of at least this somewhere (km/h).
    #[arg(long, value_name = "KMH")]
    pub min_speed_kmh: Option<f64>,
    /// Only routes at least this long (m).
    #[arg(long, value_name = "M")]
    pub min_length_m: Option<f64>,
}

impl Default for Listing {
    fn default() -> Self {
        Self { limit: 12, all: false, min_lanes: None, min_speed_kmh: None, min_length_m: None }
    }
}

impl Listing {
    /// Whether a route passes, each value compared as the listing prints it (speed limits in
    /// whole km/h, lengths to 0.1 m: SUMO's 33.33 m/s passes `--min-speed-kmh 120`).
    fn keeps(&self, p: &RouteProfile) -> bool {
        self.min_lanes.is_none_or(|n| p.lane_range().1 >= n)
            && self.min_speed_kmh.is_none_or(|v| p.speed_range_mps().1 * 3.6 >= v - 0.5)
            && self.min_length_m.is_none_or(|l| p.length_m() >= l - 0.05)
    }

    fn filtered(&self) -> bool {
        self.min_lanes.is_some() || self.min_speed_kmh.is_some() || self.min_length_m.is_some()
    }
}

/// Run `inspect`.
pub fn run(args: &InspectArgs) -> anyhow::Result<i32> {
    if let Some(path) = &args.scenario {
        let loaded = LoadedScenario::load_with(path, &args.overrides)?;
        let warnings = check_on_net(&loaded).map_err(|e| blame_override(e, &args.overrides, COMMAND_LINE))?;
        for w in &warnings {
            eprintln!("warning: {w}");
        }
        let sumo = loaded.scenario.sumo.as_ref().expect("check_on_net needs a [sumo] section");
        println!("{}: fits route `{}` of {} ({} warning(s))", path.display(), sumo.route, loaded.sumo_config()?.display(), warnings.len());
        return Ok(0);
    }
    let file = args.file.as_ref().expect("clap requires a file or a scenario");
    print!("{}", inspect_file(file, &args.listing)?);
    Ok(0)
}

/// The description of a network or configuration file.
pub fn inspect_file(file: &Path, listing: &Listing) -> anyhow::Result<String> {
    let name = file.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let is_config = name.ends_with(".sumocfg");
    if !(is_config || name.ends_with(".net.xml") || name.ends_with(".net.xml.gz")) {
        anyhow::bail!("{}: not a SUMO network or configuration, expected a file named *.net.xml or *.sumocfg", file.display());
    }
    if !file.is_file() {
        anyhow::bail!("{}: no such file", file.display());
    }
    // Of a configuration only the network and the named routes are read, and SUMO starts
    // with the network alone: the configuration's outputs, log and traffic are left alone, so
    // that inspecting writes nothing and prints only the description.
    let (net, routes) = if is_config {
        let parts = crate::sim::sumo::config_routes(file)?;
        (parts.net, parts.routes)
    } else {
        (file.to_path_buf(), Vec::new())
    };
    let mut sumo = Sumo::start(&StartOptions::net(net))?;
    for (id, edges) in &routes {
        // A route naming an edge the network lacks is reported by `describe`.
        let refs: Vec<&str> = edges.iter().map(String::as_str).collect();
        let _ = sumo.add_route(id, &refs);
    }
    let text = describe(&mut sumo, file, is_config, &routes, listing);
    sumo.close()?;
    text
}

fn describe(sumo: &mut Sumo, file: &Path, is_config: bool, routes: &[(String, Vec<String>)], listing: &Listing) -> anyhow::Result<String> {
    let mut net = read_net(sumo)?;
    if is_config {
        net.routes = routes.to_vec();
    }
    let lanes: usize = net.edges.iter().map(|e| e.lanes.len()).sum();
    let mut s = String::new();
    let _ = writeln!(s, "{}: {} edges ({lanes} lanes), {} route(s) loaded", file.display(), net.edges.len(), net.routes.len());
    let derived = net.routes.is_empty();
    let routes: Vec<(String, Vec<String>)> = if derived {
        through_routes(&net, MAX_THROUGH_ROUTES).into_iter().enumerate().map(|(k, r)| (format!("through route {}", k + 1), r)).collect()
    } else {
        net.routes.clone()
    };
    if derived {
        let capped = if routes.len() >= MAX_THROUGH_ROUTES { format!(" (the first {MAX_THROUGH_ROUTES} found)") } else { String::new() };
        let _ = writeln!(
            s,
            "no routes loaded; the {} through routes the network's links allow{capped} (a scenario needs one as a route in an additional file, e.g. <route id=\"main\" edges=\"...\"/>)",
            routes.len()
        );
    }
    let mut missing = Vec::new();
    let mut profiles = Vec::new();
    for (k, (id, edges)) in routes.iter().enumerate() {
        let gaps = junction_gaps(sumo, edges)?;
        match profile(id, &net, edges, &gaps) {
            Some(p) => profiles.push((k, p)),
            None => missing.push(id.clone()),
        }
    }
    let total = profiles.len();
    profiles.retain(|(_, p)| listing.keeps(p));
    // The long, many-lane, fast roads first (where a lane change scenario lives).
    profiles.sort_by(|(ka, a), (kb, b)| {
        b.lane_range()
            .1
            .cmp(&a.lane_range().1)
            .then(b.speed_range_mps().1.total_cmp(&a.speed_range_mps().1))
            .then(b.length_m().total_cmp(&a.length_m()))
            .then(ka.cmp(kb))
    });
    let shown = if listing.all { profiles.len() } else { listing.limit.min(profiles.len()) };
    if shown < total || listing.filtered() {
        let passing = if listing.filtered() { format!(", {} pass the filters", profiles.len()) } else { String::new() };
        let more = if shown < profiles.len() {
            "; --all shows every one, --limit N more, --min-lanes, --min-speed-kmh and --min-length-m filter"
        } else {
            ""
        };
        let _ = writeln!(s, "showing {shown} of {total} routes{passing} (most lanes, then fastest, then longest first){more}");
    }
    for id in &missing {
        let _ = writeln!(s, "\nroute `{id}`: names an edge the network does not have");
    }
    for (k, p) in profiles.iter().take(shown) {
        let (id, edges) = &routes[*k];
        // The road frame a run would build on it, or why it cannot.
        let route_id = if derived {
            let tmp = format!("lanegame_inspect_{k}");
            let refs: Vec<&str> = edges.iter().map(String::as_str).collect();
            sumo.add_route(&tmp, &refs)?;
            tmp
        } else {
            id.clone()
        };
        let frame = route_geometry(sumo, &route_id)
            .and_then(|g| {
                let road = road_edges(sumo, edges, crate::experiment::scenario::DEFAULT_SENSOR_RADIUS_M)?;
                let crossed_by = crossing_edges(sumo, &g, &road)?;
                Ok(RouteFrame { lanes: g.road.lanes, lane_offsets: g.lane_offsets, length_m: g.frame.length(), crossed_by })
            })
            .map_err(|e| e.to_string().replace(&format!("route {route_id}"), &format!("route {id}")));
        s.push('\n');
        s.push_str(&route_text(p, derived, is_config, &frame));
    }
    Ok(s)
}

/// `lo` or `lo-hi`, with `digits` decimals.
fn span(lo: f64, hi: f64, digits: usize) -> String {
    if (hi - lo).abs() < 0.5 * 10f64.powi(-(digits as i32)) { format!("{lo:.digits$}") } else { format!("{lo:.digits$}-{hi:.digits$}") }
}

/// What a run would build on a route: its road frame's lane count, SUMO lane offsets and length.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteFrame {
    /// Through lanes.
    pub lanes: u32,
    /// Per edge, the SUMO index of frame lane 0.
    pub lane_offsets: Vec<i32>,
    /// Length of the frame along its reference line (m): the length a scenario's positions
    /// are checked against.
    pub length_m: f64,
    /// Edges that cross the route without a junction (a bridge, a road under it), with the
    /// route distance of the crossing: vehicles there are not neighbours.
    pub crossed_by: Vec<(String, f64)>,
}

/// At most this many crossing edges are named per route.
const CROSSINGS_NAMED: usize = 8;

/// One route: its edges, then what a scenario on it needs. Its length is the road frame's
/// (what a scenario is checked against) when there is one; SUMO's edge lengths, which the
/// edge table lists, may add up to a little more or less.
pub fn route_text(p: &RouteProfile, derived: bool, is_config: bool, frame: &std::result::Result<RouteFrame, String>) -> String {
    let mut s = String::new();
    let edges_length = p.length_m();
    let length = frame.as_ref().map_or(edges_length, |f| f.length_m);
    let along = if (length - edges_length).abs() >= 0.05 {
        format!(" along the road frame (the edges' lengths add up to {edges_length:.1} m)")
    } else {
        String::new()
    };
    let (lo, hi) = p.lane_range();
    let (vlo, vhi) = p.speed_range_mps();
    let name = if derived { p.id.clone() } else { format!("route `{}`", p.id) };
    let _ = writeln!(
        s,
        "{name}: {} edges, {length:.1} m{along}, {} lanes, speed limit {} km/h",
        p.sections.len(),
        span(lo as f64, hi as f64, 0),
        span(vlo * 3.6, vhi * 3.6, 0)
    );
    let _ =
        writeln!(s, "  {:<24} {:>9} {:>10} {:>5} {:>10} {:>12}", "edge", "from [m]", "length [m]", "lanes", "width [m]", "limit [km/h]");
    for e in &p.sections {
        let _ = writeln!(
            s,
            "  {:<24} {:>9.1} {:>10.1} {:>5} {:>10} {:>12}",
            e.edge,
            e.from_m,
            e.length_m,
            e.lanes,
            span(e.width_m.0, e.width_m.1, 2),
            span(e.max_speed_mps.0 * 3.6, e.max_speed_mps.1 * 3.6, 0)
        );
    }
    let _ = writeln!(s, "  a scenario here:");
    if derived {
        let edges: Vec<&str> = p.sections.iter().map(|e| e.edge.as_str()).collect();
        let _ = writeln!(
            s,
            "    route file: <route id=\"main\" edges=\"{}\"/> in an additional file of a .sumocfg; [sumo] config = that .sumocfg, route = \"main\"",
            edges.join(" ")
        );
    } else if is_config {
        let _ = writeln!(s, "    [sumo] config = this .sumocfg, route = \"{}\"", p.id);
    } else {
        let _ = writeln!(s, "    [sumo] route = \"{}\", config = a .sumocfg loading this net", p.id);
    }
    match frame {
        Err(reason) => {
            let _ = writeln!(s, "    not runnable: {reason}");
        }
        Ok(RouteFrame { lanes: through, lane_offsets: offsets, crossed_by, .. }) => {
            let half = 0.5 * crate::config::CoreConfig::default().vehicle.length_m;
            let _ = writeln!(
                s,
                "    lanes 0 to {} (0 the rightmost through lane): target_lane, ego.lane, humans[i].lane; a flow inserts the ego in lane 1{}",
                through - 1,
                if *through < 2 { " (missing here)" } else { "" }
            );
            if lo != hi {
                let other: Vec<String> = p
                    .sections
                    .iter()
                    .zip(offsets)
                    .map(|(e, o)| (e, -o, e.lanes as i32 - 1 - o))
                    .filter(|(_, lo, hi)| (*lo, *hi) != (0, *through as i32 - 1))
                    .map(|(e, lo, hi)| if lo == hi { format!("{} lane {lo}", e.edge) } else { format!("{} lanes {lo} to {hi}", e.edge) })
                    .collect();
                let _ = writeln!(
                    s,
                    "    lanes counted by where they lead: the road is the {through} lanes of the last edge; elsewhere {} (lane -1 lies right of lane 0; the ego may drive a lane where it exists, except an exit lane, which leads off the route)",
                    other.join(", ")
                );
            }
            let _ = writeln!(
                s,
                "    positions: scenario x = route distance - sumo.origin_m; a {:.0} m car's centre in [{half:.1}, {:.1}] m of route distance, flow.insert_x_m + flow.section_m included",
                2.0 * half,
                length - half
            );
            if !crossed_by.is_empty() {
                let named: Vec<String> = crossed_by.iter().take(CROSSINGS_NAMED).map(|(e, at)| format!("{e} at {at:.0} m")).collect();
                let more = crossed_by.len().saturating_sub(CROSSINGS_NAMED);
                let _ = writeln!(
                    s,
                    "    crossed without a junction (a bridge, a road under it) by {} edge(s), whose vehicles are not neighbours: {}{}",
                    crossed_by.len(),
                    named.join(", "),
                    if more > 0 { format!(" and {more} more") } else { String::new() }
                );
            }
        }
    }
    let _ = writeln!(
        s,
        "    speeds: [core.vehicle] v_max_kmh = {:.0} and [core.reward] v_ref_kmh = {:.0} (the highest limit); a run warns below {:.0} km/h",
        vhi * 3.6,
        vhi * 3.6,
        0.8 * vhi * 3.6
    );
    s
}
