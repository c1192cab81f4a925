//! The braking and reaching laws of the 1-DOF joint allocate nothing: dhat's counting global allocator
//! counts the heap blocks of this test binary, which has this one test (the test harness prints while
//! other tests of a binary run).

use esg_core::joint::JointDamping;
use esg_core::ViscoElasticJoint;

#[global_allocator]
static ALLOCATOR: dhat::Alloc = dhat::Alloc;

/// Building joints and evaluating the braking law allocate nothing (the n-DOF braking controller builds
/// one joint per mode and control step).
#[test]
fn braking_law_makes_no_allocation() {
    let mut checksum = 0.0;
    let mut calls = 0;
    let start = std::time::Instant::now();
    let _profiler = dhat::Profiler::builder().testing().build();
    let before = dhat::HeapStats::get().total_blocks;
    for k in 0..200 {
        let d = 0.005 * k as f64;
        let j = ViscoElasticJoint::new(1.0 + 0.01 * k as f64, 200.0, JointDamping::Ratio(d), 0.05, 1.5).expect("valid");
        for i in 0..50 {
            let x = [3.0 * ((i as f64) * 0.37).sin(), 0.05 * ((i as f64) * 0.91).cos()];
            checksum += j.braking_control(x) + j.reaching_control(x);
            calls += 2;
        }
    }
    let blocks = dhat::HeapStats::get().total_blocks - before;
    let elapsed = start.elapsed();
    println!("{calls} law evaluations: {:.2} µs each (this build), checksum {checksum}", elapsed.as_secs_f64() * 1e6 / calls as f64);
    assert_eq!(blocks, 0, "the law allocated {blocks} heap blocks");
}
