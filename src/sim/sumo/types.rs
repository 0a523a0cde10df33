//! Plain Rust values going into and coming out of SUMO: start options, departures, vehicle
//! readings, collision records.

use std::path::{Path, PathBuf};

/// What SUMO loads at start.
#[derive(Debug, Clone, PartialEq)]
pub enum SumoInput {
    /// A `.sumocfg` file (`-c`).
    Config(PathBuf),
    /// A `.net.xml` (`-n`) alone.
    Net(PathBuf),
}

/// How to start SUMO: the input, route files and extra command-line options.
#[derive(Debug, Clone, PartialEq)]
pub struct StartOptions {
    /// The configuration or network to load.
    pub input: SumoInput,
    /// Route files (`-r`); with a config they replace the config's own route files.
    pub routes: Vec<PathBuf>,
    /// Extra SUMO options, verbatim (e.g. `--fcd-output`, `out.xml`).
    pub args: Vec<String>,
    /// Run `sumo-gui` through TraCI instead of SUMO in-process through libsumo (a live
    /// view; needs a display).
    pub gui: bool,
}

impl StartOptions {
    /// Start from a `.sumocfg`.
    #[must_use]
    pub fn config(path: impl Into<PathBuf>) -> Self {
        StartOptions { input: SumoInput::Config(path.into()), routes: Vec::new(), args: Vec::new(), gui: false }
    }

    /// Start from a `.net.xml` with no routes.
    #[must_use]
    pub fn net(path: impl Into<PathBuf>) -> Self {
        StartOptions { input: SumoInput::Net(path.into()), routes: Vec::new(), args: Vec::new(), gui: false }
    }

    /// Add a route file.
    #[must_use]
    pub fn with_routes(mut self, path: impl Into<PathBuf>) -> Self {
        self.routes.push(path.into());
        self
    }

    /// Add extra SUMO options (each a separate command-line word).
    #[must_use]
    pub fn with_args<I, S>(mut self, args: I) -> Self
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        self.args.extend(args.into_iter().map(Into::into));
        self
    }

    /// Seed SUMO's random number generator (`--seed`).
    #[must_use]
    pub fn with_seed(self, seed: u64) -> Self {
        self.with_args(["--seed".to_string(), seed.to_string()])
    }

    /// Run in `sumo-gui` through TraCI (see [`StartOptions::gui`]).
    #[must_use]
    pub fn with_gui(self, gui: bool) -> Self {
        StartOptions { gui, ..self }
    }

    /// The file SUMO reads first: the config or the net.
    pub fn main_file(&self) -> &Path {
        match &self.input {
            SumoInput::Config(path) | SumoInput::Net(path) => path,
        }
    }

    /// The command line handed to libsumo (starting with the program name, which it ignores).
    pub(super) fn command_line(&self) -> Vec<String> {
        let flag = match self.input {
            SumoInput::Config(_) => "-c",
            SumoInput::Net(_) => "-n",
        };
        let mut line = vec!["sumo".to_string(), flag.to_string(), self.main_file().display().to_string()];
        if !self.routes.is_empty() {
            let routes: Vec<String> = self.routes.iter().map(|r| r.display().to_string()).collect();
            line.extend(["-r".to_string(), routes.join(",")]);
        }
        line.extend(self.args.iter().cloned());
        line
    }
}

/// Where and how fast a new vehicle departs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Departure {
    /// Lane index on the route's first edge (0 = rightmost).
    pub lane: usize,
    /// Position of the front bumper along the lane, metres from its start.
    pub pos_m: f64,
    /// Initial speed.
    pub speed_mps: f64,
}

/// Where a remote-controlled vehicle is put: SUMO's conventions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// x of the centre of the front bumper, metres.
    pub x_m: f64,
    /// y of the centre of the front bumper, metres.
    pub y_m: f64,
    /// Heading in navigational degrees: 0 = north (+y), clockwise, so +x is 90.
    pub angle_deg: f64,
}

/// A vehicle's place on a lane, when it is on one.
#[derive(Debug, Clone, PartialEq)]
pub struct LanePlace {
    /// The edge (road) id; internal junction edges start with `:`.
    pub road_id: String,
    /// The lane id, e.g. `e0_1`, or `:n1_0_1` on a junction.
    pub lane_id: String,
    /// Lane index within the edge, 0 = rightmost.
    pub index: usize,
    /// Front bumper position along the lane, metres from its start (SUMO's lane position).
    pub pos_m: f64,
    /// Lateral offset of the vehicle's centre line from the lane's centre line, metres, left
    /// positive.
    pub lateral_m: f64,
}

/// Everything read about one vehicle at once (in one call per step for neighbours).
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleReading {
    /// The vehicle id.
    pub id: String,
    /// Its vehicle type id.
    pub type_id: String,
    /// x of the centre of its front bumper (SUMO's vehicle position), metres.
    pub x_m: f64,
    /// y of the centre of its front bumper, metres.
    pub y_m: f64,
    /// Speed.
    pub speed_mps: f64,
    /// Longitudinal acceleration.
    pub accel_mps2: f64,
    /// Heading in navigational degrees: 0 = north (+y), clockwise, so +x is 90.
    pub angle_deg: f64,
    /// Length.
    pub length_m: f64,
    /// Width.
    pub width_m: f64,
    /// Its signal lights (`vehicle.getSignals`: bit 0 right blinker, bit 1 left, ...).
    pub signals: i32,
    /// Its lane, or `None` when it is off the network (moved there with `keepRoute=2`).
    pub lane: Option<LanePlace>,
}

impl VehicleReading {
    /// Whether either turn signal (blinker) is on.
    #[must_use]
    pub fn turn_signal_on(&self) -> bool {
        self.signals & 0b11 != 0
    }
}

/// A context subscription's result: the subscribed vehicle and everything within the radius.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Context {
    /// The subscribed vehicle itself (libsumo includes it), or `None` if it is no longer in
    /// the simulation.
    pub ego: Option<VehicleReading>,
    /// The other vehicles whose front bumper centre is within the radius of the ego's, by id.
    pub neighbours: Vec<VehicleReading>,
}

/// One entry of SUMO's collision list for the last step.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// The vehicle SUMO holds responsible (e.g. the follower in a rear-end collision).
    pub collider: String,
    /// The other vehicle.
    pub victim: String,
    /// The collider's vehicle type.
    pub collider_type: String,
    /// The victim's vehicle type.
    pub victim_type: String,
    /// The collider's speed.
    pub collider_speed_mps: f64,
    /// The victim's speed.
    pub victim_speed_mps: f64,
    /// SUMO's collision type, e.g. `collision`, `frontal`, `junction`.
    pub kind: String,
    /// The lane it happened on.
    pub lane_id: String,
    /// Position along that lane, metres.
    pub pos_m: f64,
}
