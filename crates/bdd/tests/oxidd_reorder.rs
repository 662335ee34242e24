//! Reordering on the oxidd backend: explicit orders and group sifting keep
//! every function, report the new order, and sifting shrinks a badly
//! ordered comparator.

mod common;

use common::{equal_vectors, multiplier, row, table};
use mend_bdd::{BddManager, BddOptions, OxiddManager};

/// A deterministic pseudo-random permutation of `0..n`.
fn shuffled(n: u32, seed: u64) -> Vec<u32> {
    let mut v: Vec<u32> = (0..n).collect();
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    for i in (1..v.len()).rev() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        v.swap(i, (s % (i as u64 + 1)) as usize);
    }
    v
}

/// A few functions over 10 variables with different shapes.
fn functions<M: BddManager>(m: &M) -> Vec<M::Bdd> {
    let v = |i| m.var(i).unwrap();
    let cmp = equal_vectors(m, &[0, 1, 2, 3, 4], &[5, 6, 7, 8, 9]).unwrap();
    let parity = (0..10).fold(m.ff(), |acc, i| m.xor(&acc, &v(i)).unwrap());
    // sum of the 2-bit numbers (x0 x1) + (x2 x3) has its high bit set
    let carry = m
        .or(
            &m.and(&v(0), &v(2)).unwrap(),
            &m.and(&m.xor(&v(0), &v(2)).unwrap(), &m.and(&v(1), &v(3)).unwrap()).unwrap(),
        )
        .unwrap();
    let mixed = m.ite(&v(9), &cmp, &m.or(&carry, &m.and(&v(4), &v(7)).unwrap()).unwrap()).unwrap();
    let threshold = {
        // at least 3 of the first 7 variables
        let mut at_least = [m.tt(), m.ff(), m.ff(), m.ff()];
        for i in 0..7 {
            for k in (1..4).rev() {
                let with = m.and(&v(i), &at_least[k - 1]).unwrap();
                at_least[k] = m.or(&at_least[k], &with).unwrap();
            }
        }
        at_least[3].clone()
    };
    vec![cmp, parity, carry, mixed, threshold, m.tt(), m.ff(), v(3)]
}

#[test]
fn set_order_preserves_functions_and_reports_the_order() {
    let n = 10;
    let mut m = OxiddManager::new(n, &BddOptions::small()).unwrap();
    let fs = functions(&m);
    let tables: Vec<Vec<bool>> = fs.iter().map(|f| table(&m, f)).collect();
    let counts: Vec<f64> = fs.iter().map(|f| m.sat_count(f, n)).collect();
    let vs = m.varset(&[1, 5, 8]).unwrap();
    let rn = m.renaming(&[(0, 9), (9, 0), (3, 4), (4, 3)]).unwrap();
    let before_ex: Vec<Vec<bool>> = fs.iter().map(|f| table(&m, &m.exists(f, &vs).unwrap())).collect();
    let before_rn: Vec<Vec<bool>> = fs.iter().map(|f| table(&m, &m.rename(f, &rn).unwrap())).collect();

    let mut orders: Vec<Vec<u32>> = (1..6).map(|s| shuffled(n, s)).collect();
    orders.push((0..n).rev().collect());
    orders.push((0..n).collect());
    for order in orders {
        m.set_order(&order).unwrap();
        assert_eq!(m.order(), order);
        let fresh = OxiddManager::new(n, &BddOptions::small().with_initial_order(order.clone())).unwrap();
        let fresh_fs = functions(&fresh);
        for (i, f) in fs.iter().enumerate() {
            assert_eq!(table(&m, f), tables[i], "function {i} after {order:?}");
            assert_eq!(m.sat_count(f, n), counts[i]);
            // canonical: same size as building it from scratch in this order
            assert_eq!(m.node_count(f), fresh.node_count(&fresh_fs[i]), "function {i}");
            // prepared sets and renamings still work
            assert_eq!(table(&m, &m.exists(f, &vs).unwrap()), before_ex[i]);
            assert_eq!(table(&m, &m.rename(f, &rn).unwrap()), before_rn[i]);
        }
        // new functions built after the reorder are the same as the old ones
        let again = functions(&m);
        assert_eq!(again, fs);
    }
}

#[test]
fn sifting_shrinks_a_badly_ordered_comparator() {
    // x = vars 0..8, y = vars 8..16, ordered x before y: 3 * 2^8 - 3 nodes
    let k = 8;
    let n = 2 * k;
    let xs: Vec<u32> = (0..k).collect();
    let ys: Vec<u32> = (k..n).collect();
    let mut m = OxiddManager::new(n, &BddOptions::small()).unwrap();
    let f = equal_vectors(&m, &xs, &ys).unwrap();
    let g = m.and(&m.var(0).unwrap(), &m.not_var(15).unwrap()).unwrap();
    assert_eq!(m.node_count(&f), 3 * 256 - 3);
    m.gc();
    let live_before = m.live_nodes();
    let count_f = m.sat_count_exact(&f, n);
    let samples: Vec<Vec<bool>> = (0..2000u64).map(|i| row(i.wrapping_mul(2654435761) % (1 << n), n)).collect();
    let evals: Vec<(bool, bool)> = samples.iter().map(|a| (m.eval(&f, a), m.eval(&g, a))).collect();

    let report = m.reorder_sift(&[], 1.2).unwrap();
    eprintln!("comparator: {report:?}, f has {} nodes, order {:?}", m.node_count(&f), m.order());
    m.gc();
    let live_after = m.live_nodes();
    assert!(!report.stopped_for_memory);
    assert!(report.swaps > 0);
    assert_eq!(report.nodes_before, live_before);
    assert_eq!(report.nodes_after, live_after);
    assert!(live_after <= live_before);
    assert!(m.node_count(&f) <= 3 * k as usize * 2, "sifted comparator has {} nodes", m.node_count(&f));
    assert!(live_after * 10 < live_before, "{live_before} -> {live_after}");
    // functions unchanged
    assert_eq!(m.sat_count_exact(&f, n), count_f);
    for (a, &(ef, eg)) in samples.iter().zip(&evals) {
        assert_eq!((m.eval(&f, a), m.eval(&g, a)), (ef, eg));
    }
    assert_eq!(f, equal_vectors(&m, &xs, &ys).unwrap());
    // the order is a permutation, and sifting again changes little
    let mut o = m.order();
    o.sort_unstable();
    assert_eq!(o, (0..n).collect::<Vec<_>>());
    let again = m.reorder_sift(&[], 1.2).unwrap();
    assert!(again.nodes_after <= again.nodes_before);
}

#[test]
fn sifting_keeps_groups_together() {
    // state bits s0..s5 with primed copies; var 2i = s_i, 2i+1 = s_i'
    // T = (s0 s1 s2 == s3 s4 s5) & (s' == s rotated): badly ordered at first,
    // with all primed variables at the bottom.
    let bits = 6u32;
    let n = 2 * bits;
    let unprimed: Vec<u32> = (0..bits).map(|i| 2 * i).collect();
    let primed: Vec<u32> = (0..bits).map(|i| 2 * i + 1).collect();
    let order: Vec<u32> = unprimed.iter().chain(&primed).copied().collect();
    let mut m = OxiddManager::new(n, &BddOptions::small().with_initial_order(order)).unwrap();
    let s = |i: u32| 2 * i;
    let sp = |i: u32| 2 * i + 1;
    let eq = equal_vectors(&m, &[s(0), s(1), s(2)], &[s(3), s(4), s(5)]).unwrap();
    let rot = equal_vectors(
        &m,
        &(0..bits).map(sp).collect::<Vec<_>>(),
        &(0..bits).map(|i| s((i + 1) % bits)).collect::<Vec<_>>(),
    )
    .unwrap();
    let t = m.and(&eq, &rot).unwrap();
    let count = m.sat_count_exact(&t, n);
    let tab = table(&m, &t);
    let groups: Vec<Vec<u32>> = (0..bits).map(|i| vec![s(i), sp(i)]).collect();
    m.gc();
    let before = m.live_nodes();
    let report = m.reorder_sift(&groups, 1.2).unwrap();
    eprintln!("groups: {report:?}, order {:?}", m.order());
    assert!(report.nodes_after <= before);
    let order = m.order();
    for g in &groups {
        let p = order.iter().position(|&v| v == g[0]).unwrap();
        assert_eq!(order[p + 1], g[1], "group {g:?} split in {order:?}");
    }
    assert_eq!(m.sat_count_exact(&t, n), count);
    assert_eq!(table(&m, &t), tab);
    // and the unprime renaming still works after reordering
    let unprime = m.renaming(&(0..bits).map(|i| (sp(i), s(i))).collect::<Vec<_>>()).unwrap();
    let r = m.rename(&m.exists(&t, &m.varset(&unprimed).unwrap()).unwrap(), &unprime).unwrap();
    assert!(m.support(&r).iter().all(|v| v % 2 == 0));
}

#[test]
fn sifting_with_little_headroom_stops_instead_of_aborting() {
    let k = 7;
    let n = 2 * k;
    let xs: Vec<u32> = (0..k).collect();
    let ys: Vec<u32> = (k..n).collect();
    // the comparator needs 3 * 2^7 - 3 = 381 nodes plus the variables and intermediate results
    let mut m = OxiddManager::new(n, &BddOptions::small().with_node_capacity(640)).unwrap();
    let f = equal_vectors(&m, &xs, &ys).unwrap();
    let count = m.sat_count_exact(&f, n);
    let report = m.reorder_sift(&[], 1.2).unwrap();
    eprintln!("little headroom: {report:?}");
    assert_eq!(m.sat_count_exact(&f, n), count);
    assert!(report.stopped_for_memory);
    // set_order may refuse for lack of room, but never aborts and keeps f
    let rev: Vec<u32> = (0..n).rev().collect();
    let _ = m.set_order(&rev);
    assert_eq!(m.sat_count_exact(&f, n), count);
}

#[test]
fn sifting_under_memory_pressure_preserves_functions() {
    // a comparator ordered x before y, sifted as singletons and as groups
    // (x_i, y_i), with node stores from "no room at all" to "plenty":
    // whatever sifting manages, the functions stay the same
    let k = 7;
    let n = 2 * k;
    let xs: Vec<u32> = (0..k).collect();
    let ys: Vec<u32> = (k..n).collect();
    let pairs: Vec<Vec<u32>> = (0..k).map(|i| vec![i, k + i]).collect();
    let samples: Vec<Vec<bool>> = (0..500u64).map(|i| row(i.wrapping_mul(40503) % (1 << n), n)).collect();
    let mut stopped = 0;
    let mut runs = 0;
    for groups in [vec![], pairs.clone()] {
        for cap in [640, 700, 760, 820, 900, 1000, 1200, 1600, 4000] {
            let mut m = OxiddManager::new(n, &BddOptions::small().with_node_capacity(cap)).unwrap();
            let f = equal_vectors(&m, &xs, &ys).unwrap();
            let g = m.xor(&m.var(0).unwrap(), &m.var(n - 1).unwrap()).unwrap();
            let report = m.reorder_sift(&groups, 1.5).unwrap();
            runs += 1;
            stopped += report.stopped_for_memory as usize;
            assert_eq!(m.sat_count(&f, n), 128.0, "capacity {cap}");
            for a in &samples {
                let eq = (0..k as usize).all(|i| a[i] == a[k as usize + i]);
                assert_eq!(m.eval(&f, a), eq);
                assert_eq!(m.eval(&g, a), a[0] != a[n as usize - 1]);
            }
            let order = m.order();
            let mut sorted = order.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (0..n).collect::<Vec<_>>());
            if !report.stopped_for_memory {
                for gr in &groups {
                    let p = order.iter().position(|&v| v == gr[0]).unwrap();
                    assert_eq!(order[p + 1], gr[1], "capacity {cap}: {order:?}");
                }
                assert!(report.nodes_after < report.nodes_before);
            }
        }
    }
    assert!(stopped >= 1 && stopped < runs, "stopped {stopped} of {runs} times");
}

#[test]
fn sifting_a_multiplier_under_memory_pressure_keeps_groups_and_size() {
    // 6-bit multiplier, groups of 4 adjacent variables; small stores make
    // sifting stop partway (block moves are then undone exactly)
    let n = 12;
    let groups: Vec<Vec<u32>> = (0..3).map(|i| vec![4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3]).collect();
    let mut stopped_after_swapping = false;
    for cap in (2750..4000).step_by(125) {
        let mut m = OxiddManager::new(n, &BddOptions::small().with_node_capacity(cap)).unwrap();
        let bits = multiplier(&m, 6).unwrap();
        let report = m.reorder_sift(&groups, 2.0).unwrap();
        stopped_after_swapping |= report.stopped_for_memory && report.swaps > 0;
        assert!(report.nodes_after <= report.nodes_before, "capacity {cap}: {report:?}");
        let order = m.order();
        for g in &groups {
            let p = order.iter().position(|&v| v == g[0]).unwrap();
            assert_eq!(&order[p..p + 4], &g[..], "capacity {cap}: {order:?}");
        }
        for (x, y) in [(0u32, 0u32), (63, 63), (17, 42), (5, 60), (33, 12)] {
            let mut a = vec![false; n as usize];
            for i in 0..6 {
                a[2 * i] = (x >> i) & 1 == 1;
                a[2 * i + 1] = (y >> i) & 1 == 1;
            }
            for (k, bit) in bits.iter().enumerate() {
                assert_eq!(m.eval(bit, &a), ((x * y) >> k) & 1 == 1);
            }
        }
    }
    assert!(stopped_after_swapping);
}

#[test]
fn invalid_groups_are_rejected() {
    let mut m = OxiddManager::new(4, &BddOptions::small()).unwrap();
    assert!(m.reorder_sift(&[vec![0, 1], vec![1, 2]], 1.2).is_err());
    assert!(m.reorder_sift(&[vec![0, 9]], 1.2).is_err());
    assert!(m.reorder_sift(&[vec![], vec![3, 1]], 1.2).is_ok());
    let o = m.order();
    let p = o.iter().position(|&v| v == 3).unwrap();
    assert_eq!(o[p + 1], 1);
}
