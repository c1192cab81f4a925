//! Prints every velocity set's speed along a few directions for the paper's 3R robot.
use esg_core::*;

fn main() -> Result<()> {
    if std::env::var("TIMING").is_ok() { return timing(); }
    if std::env::var("WORKLOAD").is_ok() { return workload(); }
    if std::env::var("DEBUG").is_ok() { return debug(); }
    let robot = Robot::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/planar3r.urdf"), &ChainOptions::default())?;
    let q: Vec<f64> = [110.0f64, -70.0, -70.0].iter().map(|d| d.to_radians()).collect();
    let springs = ElasticJoints::from_energy(&robot, &[2.0])?;
    let analysis = VelocityAnalysis::new(&robot, &q, None, Some(springs), "xy".parse()?)?;
    println!("J = {}", analysis.jacobian());
    println!("M = {}", analysis.mass_matrix());
    for sense in Sense::ALL {
        for h in Hypothesis::ALL.into_iter().filter(|h| h.is_defined_in(sense)) {
            let set = analysis.velocity_set(h, sense)?;
            for u in directions(2, 4) {
                let g = set.radial_speed(&u, Method::Geometric)?;
                let e = set.radial_speed(&u, Method::Exact)?;
                println!("{sense:6} {h:10} u=({:5.2},{:5.2}) geo={g:.9} exact={e:.9} rel={:.1e}", u[0], u[1], (g - e).abs() / e.max(1e-12));
            }
        }
    }
    Ok(())
}

#[allow(dead_code)]
fn debug() -> Result<()> {
    let robot = Robot::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/planar3r.urdf"), &ChainOptions::default())?;
    let q: Vec<f64> = [110.0f64, -70.0, -70.0].iter().map(|d| d.to_radians()).collect();
    let analysis = VelocityAnalysis::new(&robot, &q, None, None, "xy".parse()?)?;
    let z = esg_core::geometry::Zonotope::from_box(&analysis.combined_jacobian(), analysis.motor_limits());
    let h = z.halfspaces();
    println!("full {:?}", h);
    println!("slice {:?}", h.slice_leading(2));
    Ok(())
}

#[allow(dead_code)]
fn timing() -> Result<()> {
    let robot = Robot::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/planar3r.urdf"), &ChainOptions::default())?;
    let q: Vec<f64> = [110.0f64, -70.0, -70.0].iter().map(|d| d.to_radians()).collect();
    let springs = ElasticJoints::from_energy(&robot, &[2.0])?;
    let dirs = directions(2, 100);
    let n = 200;
    let t = std::time::Instant::now();
    for _ in 0..n { let _ = VelocityAnalysis::new(&robot, &q, None, Some(springs.clone()), "xy".parse()?)?; }
    println!("analysis {:?}", t.elapsed() / n);
    let analysis = VelocityAnalysis::new(&robot, &q, None, Some(springs), "xy".parse()?)?;
    for sense in Sense::ALL {
        for h in Hypothesis::ALL.into_iter().filter(|h| h.is_defined_in(sense)) {
            let t = std::time::Instant::now();
            for _ in 0..n { let _ = analysis.velocity_set(h, sense)?; }
            let build = t.elapsed() / n;
            let set = analysis.velocity_set(h, sense)?;
            let t = std::time::Instant::now();
            for _ in 0..n { for u in &dirs { let _ = set.radial_speed(u, Method::Geometric)?; } }
            println!("{sense:6} {h:10} build {build:?}  100 radials {:?}", t.elapsed() / n);
        }
    }
    Ok(())
}

#[allow(dead_code)]
fn workload() -> Result<()> {
    let robot = Robot::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/planar3r.urdf"), &ChainOptions::default())?;
    let springs = ElasticJoints::from_energy(&robot, &[2.0])?;
    let dirs = directions(2, 100);
    for _ in 0..20 {
        for q in [[140.0f64, -100.0, -100.0], [110.0, -70.0, -70.0], [70.0, 30.0, 30.0]] {
            let q: Vec<f64> = q.iter().map(|d| d.to_radians()).collect();
            let analysis = VelocityAnalysis::new(&robot, &q, None, Some(springs.clone()), "xy".parse()?)?;
            std::hint::black_box(max_speeds(&analysis, &Hypothesis::ALL, &Sense::ALL, &dirs, Method::Geometric)?);
        }
    }
    Ok(())
}
