//! The braking and reaching laws of the 1-DOF joint allocate nothing: dhat's counting global allocator
//! counts the heap blocks of this test binary, which has this one test (the test harness prints while
//! other tests of a binary run).

use esg_core::joint::JointDamping;
use esg_core::ViscoElasticJoint;

#[global_allocator]
static ALLOCATOR: dhat::Alloc = dhat::Alloc;

/// Building joints and evaluating the braking laws (continuous and sampled) and the reaching law allocate nothing (the n-DOF braking controller builds
/// one joint per mode and control step).
#[test]
fn braking_law_makes_no_allocation() {
    let mut checksum = 0.0;
    let mut calls = 0;
    let start = std::time::Instant::now();
    let _profiler = dhat::Profiler::builder().testing().build();
    // The counter is global: on a loaded machine the harness's own thread has been seen to allocate
    // (4 blocks) inside the window. A law that allocates does so in every window, so the least count
    // of three windows is the law's.
    let mut blocks = u64::MAX;
    for _window in 0..3 {
        let before = dhat::HeapStats::get().total_blocks;
        for k in 0..200 {
            let d = 0.005 * k as f64;
            let j = ViscoElasticJoint::new(1.0 + 0.01 * k as f64, 200.0, JointDamping::Ratio(d), 0.05, 1.5).expect("valid");
            for i in 0..50 {
                let x = [3.0 * ((i as f64) * 0.37).sin(), 0.05 * ((i as f64) * 0.91).cos()];
                checksum += j.braking_control(x)
                    + j.reaching_control(x)
                    + j.braking_control_sampled(x, 1e-3)
                    + f64::from(u8::from(j.is_brakable(x) && j.is_reachable(x)));
                calls += 3;
            }
        }
        blocks = blocks.min(dhat::HeapStats::get().total_blocks - before);
        if blocks == 0 {
            break;
        }
    }
    let elapsed = start.elapsed();
    // Timing of each law alone (allocation-free as counted above).
    let j = ViscoElasticJoint::new(1.0, 200.0, JointDamping::Ratio(0.1), 0.05, 1.5).expect("valid");
    let states: Vec<[f64; 2]> = (0..1000).map(|i| [2.5 * ((i as f64) * 0.37).sin(), 0.05 * ((i as f64) * 0.91).cos()]).collect();
    for (name, law) in [
        ("braking_control", &(|x| j.braking_control(x)) as &dyn Fn([f64; 2]) -> f64),
        ("braking_control_sampled (1 ms)", &(|x| j.braking_control_sampled(x, 1e-3)) as &dyn Fn([f64; 2]) -> f64),
        ("reaching_control", &(|x| j.reaching_control(x)) as &dyn Fn([f64; 2]) -> f64),
        ("is_brakable", &(|x| f64::from(u8::from(j.is_brakable(x)))) as &dyn Fn([f64; 2]) -> f64),
        ("is_reachable", &(|x| f64::from(u8::from(j.is_reachable(x)))) as &dyn Fn([f64; 2]) -> f64),
    ] {
        let t = std::time::Instant::now();
        let mut sum = 0.0;
        for _ in 0..10 {
            for &x in &states {
                sum += law(x);
            }
        }
        println!("{name}: {:.3} µs per call (this build; checksum {sum})", t.elapsed().as_secs_f64() * 1e6 / 10_000.0);
    }
    println!("{calls} law evaluations: {:.2} µs each (this build), checksum {checksum}", elapsed.as_secs_f64() * 1e6 / calls as f64);
    assert_eq!(blocks, 0, "the law allocated {blocks} heap blocks");
}
