//! Out of memory: a manager with a tiny node store reports
//! `BddError::OutOfMemory` for a blow-up instead of panicking, and stays
//! usable afterwards.

mod common;

use common::{equal_vectors, multiplier};
use mend_bdd::{BddError, BddManager, BddOptions, OxiddManager};

fn tiny(n: u32, nodes: usize) -> OxiddManager {
    OxiddManager::new(n, &BddOptions::small().with_node_capacity(nodes)).unwrap()
}

#[test]
fn comparator_blow_up_is_out_of_memory() {
    // x == y with all x before all y needs 3 * 2^14 - 3 nodes
    let k = 14;
    let xs: Vec<u32> = (0..k).collect();
    let ys: Vec<u32> = (k..2 * k).collect();
    let m = tiny(2 * k, 3000);
    assert_eq!(equal_vectors(&m, &xs, &ys).err(), Some(BddError::OutOfMemory(m.store_size())));
    // the manager still works for small things
    m.gc();
    let f = equal_vectors(&m, &xs[..3], &ys[..3]).unwrap();
    assert_eq!(m.sat_count(&f, 6), 8.0);
    assert!(m.peak_nodes() <= 3000);
}

#[test]
fn multiplier_is_out_of_memory_not_a_panic() {
    let m = tiny(32, 20_000);
    assert_eq!(multiplier(&m, 16).map(|bits| bits[15].clone()).err(), Some(BddError::OutOfMemory(m.store_size())));
    // a small multiplier still fits and agrees with arithmetic
    m.gc();
    let f = multiplier(&m, 4).unwrap()[3].clone();
    for x in 0..16u32 {
        for y in 0..16u32 {
            let mut a = vec![false; 32];
            for i in 0..4 {
                a[2 * i] = (x >> i) & 1 == 1;
                a[2 * i + 1] = (y >> i) & 1 == 1;
            }
            assert_eq!(m.eval(&f, &a), ((x * y) >> 3) & 1 == 1);
        }
    }
}

#[test]
fn every_kind_of_operation_reports_out_of_memory() {
    let k = 10;
    let xs: Vec<u32> = (0..k).collect();
    let ys: Vec<u32> = (k..2 * k).collect();
    let zs: Vec<u32> = (2 * k..3 * k).collect();
    // room for x == y (3 * 2^10 - 3 nodes, plus intermediate results) but
    // not for a second function of that size
    let m = tiny(3 * k, 5000);
    let f = equal_vectors(&m, &xs, &ys).unwrap();
    let g = equal_vectors(&m, &ys, &zs);
    assert_eq!(g.err(), Some(BddError::OutOfMemory(m.store_size())));
    // renaming y -> z in f keeps its size, but needs a second copy
    let pairs: Vec<(u32, u32)> = ys.iter().copied().zip(zs.iter().copied()).collect();
    let r = m.renaming(&pairs).unwrap();
    assert_eq!(m.rename(&f, &r).err(), Some(BddError::OutOfMemory(m.store_size())));
    // x == z via and_exists over y: also needs a big result
    let yz: Vec<(u32, u32)> = xs.iter().copied().zip(zs.iter().copied()).collect();
    let x_to_z = m.renaming(&yz).unwrap();
    assert!(m.rename(&f, &x_to_z).is_err());
    assert_eq!(m.sat_count(&f, 2 * k), 1024.0);
}
