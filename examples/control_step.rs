//! One whole control step of the paper scenario (`control_step/paper_N2` of
//! `benches/core.rs`), run N times (default 1000): a driver for instruction counts, which
//! `valgrind --tool=callgrind` gives repeatably where wall times are noisy
//! (`scripts/callgrind_step.sh`).

#[path = "../benches/scene.rs"]
mod scene;

fn main() {
    let n: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(1000);
    let mut step = scene::PaperStep::paper();
    for _ in 0..n {
        step.run();
    }
}
