//! The game: reward features, the decision-tree search, level-0 and level-1 policies,
//! and the estimate of each driver's level.

pub mod belief;
pub mod gap;
pub mod policy;
pub mod reward;
pub mod safety;
pub mod search;

pub use belief::{Belief, BeliefTracker, Level};
pub use policy::{Agent, LevelPredictions, Plan};
pub use reward::{Objective, ObstacleZone, Reward, ZoneShape};
pub use search::{Model, Sequence};
