//! The Panda path of the `path-speed-panda` bench (example-robot-data's Panda, weak TMP + weak H2c,
//! K = 500 Nm/rad, φmax = 8°, 1000 waypoints of a joint-space line) three times on one thread, for
//! instruction counts: wall-clock timings on a shared machine are noisy, callgrind's are not.
//!
//! ```text
//! cargo build --release -p esg-core --example path_speed_callgrind
//! valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.out target/release/examples/path_speed_callgrind
//! callgrind_annotate /tmp/cg.out | head -40
//! ```
//!
//! It prints a checksum of every speed's bits (FNV-1a), so that a change meant to keep the results
//! bit-identical can be checked in the same run. The Panda is located as the benches locate it
//! (`$ESG_ROBOTS_DIR`, else example-robot-data in `.venv`).

use esg_core::{AnalysisOptions, ChainOptions, ElasticJoints, Hypothesis, Robot, Sense};

#[path = "../benches/common/example_robots.rs"]
mod example_robots;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = example_robots::robots_dir()?;
    let chain = ChainOptions { tcp: Some("panda_hand_tcp".into()), ..ChainOptions::default() };
    let robot = Robot::from_urdf_file(dir.join("panda_description/urdf/panda.urdf"), &chain)?;
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()])?;
    let options = AnalysisOptions::builder().springs(springs).build();
    let (start, goal) = ([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8], [0.6, 0.2, 0.3, -1.6, 0.2, 2.2, 1.2]);
    let path: Vec<Vec<f64>> = (0..1000).map(|k| start.iter().zip(&goal).map(|(a, b)| a + (b - a) * k as f64 / 999.0).collect()).collect();
    let serial = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let mut checksum: u64 = 0xcbf2_9ce4_8422_2325;
    for _ in 0..3 {
        let waypoints =
            serial.install(|| esg_core::path_speed_limits(&robot, &path, &options, &[Hypothesis::Tmp, Hypothesis::H2c], &[Sense::Weak]))?;
        for (_, speeds) in waypoints.iter().flat_map(|w| &w.speeds) {
            for (_, speed) in speeds {
                checksum = (checksum ^ speed.to_bits()).wrapping_mul(0x0100_0000_01b3);
            }
        }
    }
    println!("3 × {} waypoints, speed checksum {checksum:016x}", path.len());
    Ok(())
}
