//! The paper's 3R robot: every velocity set's speed along four directions, by both methods.
//!
//! `cargo run --release -p esg-core --example planar3r` prints the table; with the argument
//! `workload` it instead runs the benchmark workload (all sets, both senses, 100 directions, the three
//! configurations of paper 000) 20 times, for instruction counts under `valgrind --tool=callgrind`.

use esg_core::{
    directions, max_speeds, AnalysisOptions, ChainOptions, ElasticJoints, Hypothesis, Method, Result, Robot, Sense, VelocityAnalysis,
};

fn robot() -> Result<Robot> {
    Robot::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/planar3r.urdf"), &ChainOptions::default())
}

fn degrees(q: [f64; 3]) -> Vec<f64> {
    q.iter().map(|d| d.to_radians()).collect()
}

fn main() -> Result<()> {
    let robot = robot()?;
    let springs = ElasticJoints::from_energy(&robot, &[2.0])?;
    if std::env::args().nth(1).as_deref() == Some("workload") {
        let dirs = directions(2, 100).unwrap();
        for _ in 0..20 {
            for q in [[140.0, -100.0, -100.0], [110.0, -70.0, -70.0], [70.0, 30.0, 30.0]] {
                let analysis = VelocityAnalysis::new(
                    &robot,
                    &degrees(q),
                    &AnalysisOptions::builder().springs(springs.clone()).axes("xy".parse()?).build(),
                )?;
                std::hint::black_box(max_speeds(&analysis, &Hypothesis::ALL, &Sense::ALL, &dirs, Method::Geometric)?);
            }
        }
        return Ok(());
    }
    let analysis = VelocityAnalysis::new(
        &robot,
        &degrees([110.0, -70.0, -70.0]),
        &AnalysisOptions::builder().springs(springs).axes("xy".parse()?).build(),
    )?;
    println!("{:<7} {:<11} {:>14} {:>13} {:>13} {:>9}", "sense", "set", "direction", "geometric", "exact", "rel.diff");
    for sense in Sense::ALL {
        for h in Hypothesis::ALL.into_iter().filter(|h| h.is_defined_in(sense)) {
            let set = analysis.velocity_set(h, sense)?;
            for u in directions(2, 4).unwrap() {
                let g = set.radial_speed(&u, Method::Geometric)?;
                let e = set.radial_speed(&u, Method::Exact)?;
                let label = format!("({:.2}, {:.2})", u[0], u[1]);
                println!("{sense:<7} {h:<11} {label:>14} {g:>13.9} {e:>13.9} {:>9.1e}", (g - e).abs() / e.max(1e-12));
            }
        }
    }
    Ok(())
}
