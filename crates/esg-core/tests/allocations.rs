//! The hot calls of the workspace make no heap allocation (issue 7): dhat's counting global allocator
//! counts the heap blocks this test binary allocates while the calls run. The tests of this file run
//! one at a time, so that no other test's allocations are counted.

use std::sync::Mutex;

use esg_core::{ChainOptions, Robot, Workspace};

// dhat's allocator counts every allocation of this test binary (no unsafe code of ours).
#[global_allocator]
static ALLOCATOR: dhat::Alloc = dhat::Alloc;

/// dhat has one profiler per process: the tests of this file take turns.
static SERIAL: Mutex<()> = Mutex::new(());

/// Heap blocks allocated by `f`.
fn allocations(f: impl FnOnce()) -> u64 {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let _profiler = dhat::Profiler::builder().testing().build();
    let before = dhat::HeapStats::get().total_blocks;
    f();
    dhat::HeapStats::get().total_blocks - before
}

fn arm7() -> Robot {
    Robot::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/arm7.urdf"), &ChainOptions::default()).unwrap()
}

#[test]
fn workspace_dynamics_make_no_allocation() {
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
    let robot = arm7();
    let count = allocations(|| {
        std::hint::black_box(robot.mass_matrix(&[0.1; 7]));
    });
    assert!(count > 0);
}
