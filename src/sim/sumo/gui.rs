//! The live view in `sumo-gui` ([`StartOptions::gui`](super::StartOptions)): colours, a
//! drawn line, the camera and screenshots. Visual only: nothing here changes how any
//! vehicle drives. Without a GUI (libsumo) the `gui` calls do nothing.

use std::path::Path;

use super::session::Sumo;
use crate::error::Result;

/// The view every call addresses: `sumo-gui`'s first (and only) one.
const VIEW: &str = "View #0";

/// A colour as SUMO takes it: red, green, blue, alpha, each 0 to 255.
pub type Rgba = (u8, u8, u8, u8);

impl Sumo {
    /// Paint vehicle `id` in `color`.
    pub fn set_color(&self, id: &str, color: Rgba) -> Result<()> {
        self.run(&self.api.set_color, (id, color), format_args!("{id:?}"))
    }

    /// Draw the line `points` (network coordinates, m) as polygon `id` in `color`, `width_m`
    /// wide, on top of the vehicles.
    pub fn add_line(&self, id: &str, points: &[(f64, f64)], color: Rgba, width_m: f64) -> Result<()> {
        self.run(&self.api.polygon_add, (id, points.to_vec(), color, false, "lanegame", 200, width_m), format_args!("{id:?}"))
    }

    /// Move the points of line `id` ([`Sumo::add_line`]).
    pub fn move_line(&self, id: &str, points: &[(f64, f64)]) -> Result<()> {
        self.run(&self.api.polygon_set_shape, (id, points.to_vec()), format_args!("{id:?}"))
    }

    /// Keep the view centred on vehicle `id`, now at `at` (network coordinates), showing
    /// `across_m` metres across: the same scale on any network (sumo-gui's zoom is relative
    /// to the whole network).
    pub fn follow(&self, id: &str, at: (f64, f64), across_m: f64) -> Result<()> {
        let (x, y, half) = (at.0, at.1, 0.5 * across_m);
        self.run(&self.api.gui_boundary, (VIEW, x - half, y - 1.0, x + half, y + 1.0), format_args!("{VIEW:?}, around {x:.1}, {y:.1}"))?;
        self.run(&self.api.gui_track, (VIEW, id), format_args!("{VIEW:?}, {id:?}"))
    }

    /// Ask for a screenshot of the view into `path` (PNG); SUMO writes it at the end of the
    /// next step.
    pub fn screenshot(&self, path: &Path) -> Result<()> {
        let file = path.display().to_string();
        self.run(&self.api.gui_screenshot, (VIEW, file.as_str()), format_args!("{VIEW:?}, {file:?}"))
    }
}
