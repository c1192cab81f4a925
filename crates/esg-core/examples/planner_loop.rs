//! A motion planner's loop on top of esg-core: candidate joint-space paths are scored by how fast the
//! elastic arm may move its TCP along them, and the dynamics of the chosen path are evaluated with one
//! reusable workspace.
//!
//! `cargo run --release -p esg-core --example planner_loop`

use esg_core::{path_speed_limits, AnalysisOptions, ChainOptions, ElasticJoints, Hypothesis, Robot, Sense, WaypointStatus, Workspace};

fn main() -> esg_core::Result<()> {
    let robot = Robot::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/arm7.urdf"), &ChainOptions::default())?;
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()])?;
    let options = AnalysisOptions::builder().springs(springs).build();

    // Three candidate paths: joint-space lines from a common start to three goals, 20 waypoints each.
    let start = [0.0, 0.6, 0.0, -1.2, 0.0, 0.9, 0.0];
    let goals = [[0.8, 0.4, 0.0, -1.4, 0.0, 1.0, 0.0], [0.0, 1.0, 0.3, -0.6, 0.2, 0.5, 0.0], [-0.6, 0.2, -0.2, -1.8, 0.4, 1.4, 0.3]];
    let mut best: Option<(usize, f64)> = None;
    for (i, goal) in goals.iter().enumerate() {
        let path: Vec<Vec<f64>> = (0..20).map(|k| start.iter().zip(goal).map(|(a, b)| a + (b - a) * k as f64 / 19.0).collect()).collect();
        let waypoints = path_speed_limits(&robot, &path, &options, &[Hypothesis::Tmp, Hypothesis::H2c], &[Sense::Weak])?;
        // The slowest waypoint bounds the speed along the whole path.
        let limit = |h| {
            waypoints
                .iter()
                .filter(|w| w.status == WaypointStatus::Ok)
                .filter_map(|w| w.speed(Sense::Weak, h))
                .fold(f64::INFINITY, f64::min)
        };
        let (rigid, elastic) = (limit(Hypothesis::Tmp), limit(Hypothesis::H2c));
        println!(
            "path {i}: slowest waypoint allows {rigid:.3} m/s rigid (TMP), {elastic:.3} m/s elastic (H2c), gain {:.2}×",
            elastic / rigid
        );
        if best.is_none_or(|(_, v)| elastic > v) {
            best = Some((i, elastic));
        }
    }
    let (chosen, speed) = best.expect("three candidates");
    println!("chosen: path {chosen} ({speed:.3} m/s)");

    // Inverse dynamics along the chosen path with one workspace: no allocation inside the loop.
    let mut workspace = Workspace::new(&robot);
    let goal = goals[chosen];
    let mut peak: f64 = 0.0;
    for k in 0..200 {
        let s = k as f64 / 199.0;
        let q: Vec<f64> = start.iter().zip(&goal).map(|(a, b)| a + (b - a) * s).collect();
        let qd: Vec<f64> = start.iter().zip(&goal).map(|(a, b)| b - a).collect();
        workspace.update(&robot, &q)?;
        let tau = workspace.inverse_dynamics(&qd, None)?;
        peak = peak.max(tau.amax());
    }
    println!("largest Coriolis/centrifugal torque along it at unit path speed: {peak:.3} Nm");
    Ok(())
}
