//! The hot calls of the workspace make no heap allocation (issue 7): dhat's counting global allocator
//! counts the heap blocks this test binary allocates while the calls run. The tests of this file run
//! one at a time, so that no other test's allocations are counted.

use std::sync::Mutex;

use esg_core::{ChainOptions, Robot, Workspace};

// dhat's allocator counts every allocation of this test binary (no unsafe code of ours).
#[global_allocator]
static ALLOCATOR: dhat::Alloc = dhat::Alloc;

/// The allocator counts the whole process: each test of this file holds this lock from its first
/// line, so that no other test allocates while it counts (and dhat has one profiler per process).
static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// Heap blocks allocated by `f` (call it while holding [`serial`]): the least count of up to three
/// runs. The counter is the whole process's, and the test harness's main thread reports a finished
/// test (and allocates for it, 4 blocks seen in a clean-clone CI run) while the next one may
/// already count; code that allocates does so in every run.
fn allocations(mut f: impl FnMut()) -> u64 {
    let _profiler = dhat::Profiler::builder().testing().build();
    let mut least = u64::MAX;
    for _run in 0..3 {
        let before = dhat::HeapStats::get().total_blocks;
        f();
        least = least.min(dhat::HeapStats::get().total_blocks - before);
        if least == 0 {
            break;
        }
    }
    least
}

fn arm7() -> Robot {
    Robot::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/arm7.urdf"), &ChainOptions::default()).unwrap()
}

#[test]
fn workspace_dynamics_make_no_allocation() {
    let _serial = serial();
    let robot = arm7();
    let mut ws = Workspace::new(&robot);
    let configurations: Vec<[f64; 7]> = (0..20).map(|k| [0.1 * k as f64, -0.3, 0.2, -1.1, 0.4, 0.7, -0.2]).collect();
    let (qd, tau, qdd) = ([0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.6], [1.0, -2.0, 0.5, 0.3, 0.1, -0.2, 0.05], [0.2; 7]);
    let mut checksum = 0.0;
    let count = allocations(|| {
        for q in &configurations {
            ws.update(&robot, q).unwrap();
            checksum += ws.jacobian()[(0, 0)] + ws.mass_matrix()[(0, 0)];
            checksum += ws.cholesky(&robot).unwrap()[(0, 0)];
            checksum += ws.coriolis(&qd).unwrap()[0];
            checksum += ws.inverse_dynamics(&qd, Some(&qdd)).unwrap()[0];
            checksum += ws.forward_dynamics(&robot, &qd, &tau).unwrap()[0];
        }
    });
    assert!(checksum.is_finite());
    assert_eq!(count, 0, "the workspace's hot calls allocated {count} times over 20 configurations");
}

/// The counter itself works: the allocating convenience functions are seen.
#[test]
fn the_counter_sees_allocations() {
    let _serial = serial();
    let robot = arm7();
    let count = allocations(|| {
        std::hint::black_box(robot.mass_matrix(&[0.1; 7]).unwrap());
    });
    assert!(count > 0);
}

/// The maximum speed of one set in one direction, geometric method: no allocation for the polytope
/// sets (weak and sliced strong), the energy ellipsoids (weak and strong) and box ⊕ ellipsoid in up to
/// three whitened dimensions (weak H2c, strong H2c-simple). Strong H2c lives in the 6-D combined space,
/// where the GJK–Newton method keeps a simplex on the heap.
#[test]
fn one_radial_speed_makes_no_allocation() {
    let _serial = serial();
    use esg_core::{AnalysisOptions, ElasticJoints, Hypothesis, Method, Sense, VelocityAnalysis};
    let robot = arm7();
    let springs = ElasticJoints::from_stiffness(&robot, &[500.0], &[8f64.to_radians()]).unwrap();
    let options = AnalysisOptions::builder().springs(springs).build();
    let analysis = VelocityAnalysis::new(&robot, &[0.3, -0.6, 0.2, 0.9, -0.4, 1.2, 0.5], &options).unwrap();
    let sets = [
        (Hypothesis::Tmp, Sense::Weak),
        (Hypothesis::Tmp, Sense::Strong),
        (Hypothesis::H2a, Sense::Strong),
        (Hypothesis::H1a, Sense::Weak),
        (Hypothesis::H1b, Sense::Strong),
        (Hypothesis::H2c, Sense::Weak),
        (Hypothesis::H2cSimple, Sense::Strong),
    ]
    .map(|(h, s)| analysis.velocity_set(h, s).unwrap());
    let directions = esg_core::directions(3, 50).unwrap();
    let mut total = 0.0;
    let count = allocations(|| {
        for set in &sets {
            for u in &directions {
                total += set.radial_speed(u, Method::Geometric).unwrap();
            }
        }
    });
    assert!(total > 0.0 && total.is_finite());
    assert_eq!(count, 0, "{count} allocations in {} radial speeds", sets.len() * directions.len());
}
