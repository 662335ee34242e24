//! Every operation on small functions against truth tables, for both
//! backends (each test is generic over the trait and instantiated twice).

mod common;

use std::collections::HashSet;

use common::{equal_vectors, min_values, table, table_of, Expr};
use mend_bdd::{BddError, BddManager, BddOptions, BigUint, BiodivineManager, OxiddManager};

fn mgr<M: BddManager>(n: u32) -> M {
    M::new(n, &BddOptions::small()).expect("manager")
}

macro_rules! both {
    ($($name:ident),* $(,)?) => {
        $(
            mod $name {
                #[test]
                fn oxidd() {
                    super::$name::<mend_bdd::OxiddManager>();
                }
                #[test]
                fn biodivine() {
                    super::$name::<mend_bdd::BiodivineManager>();
                }
            }
        )*
    };
}

both!(
    constants_and_literals,
    binary_ops,
    ite_and_cube,
    quantifiers,
    fused_quantifiers,
    renaming,
    restrict,
    counting,
    pick_min_cube,
    eval_support_size,
    semantic_equality,
    initial_order,
    errors,
    no_variables,
);

fn constants_and_literals<M: BddManager>() {
    let m: M = mgr(3);
    assert_eq!(m.num_vars(), 3);
    assert!(m.is_true(&m.tt()) && !m.is_false(&m.tt()));
    assert!(m.is_false(&m.ff()) && !m.is_true(&m.ff()));
    assert_eq!(m.constant(true), m.tt());
    assert_eq!(m.constant(false), m.ff());
    assert_eq!(table(&m, &m.tt()), vec![true; 8]);
    assert_eq!(table(&m, &m.ff()), vec![false; 8]);
    for v in 0..3 {
        let x = m.var(v).unwrap();
        let nx = m.not_var(v).unwrap();
        assert_eq!(table(&m, &x), table_of(3, |a| a[v as usize]));
        assert_eq!(table(&m, &nx), table_of(3, |a| !a[v as usize]));
        assert_eq!(m.literal(v, true).unwrap(), x);
        assert_eq!(m.literal(v, false).unwrap(), nx);
        assert_eq!(m.not(&x).unwrap(), nx);
        assert!(!m.is_false(&x) && !m.is_true(&x));
    }
    assert_eq!(m.not(&m.tt()).unwrap(), m.ff());
}

fn binary_ops<M: BddManager>() {
    let m: M = mgr(3);
    let x = m.var(0).unwrap();
    let y = m.var(1).unwrap();
    let z = m.var(2).unwrap();
    let f = m.or(&x, &m.and(&y, &z).unwrap()).unwrap(); // x | (y & z)
    let g = m.xor(&y, &z).unwrap();
    let fv = |a: &[bool]| a[0] || (a[1] && a[2]);
    let gv = |a: &[bool]| a[1] != a[2];
    assert_eq!(table(&m, &f), table_of(3, fv));
    assert_eq!(table(&m, &g), table_of(3, gv));
    assert_eq!(table(&m, &m.and(&f, &g).unwrap()), table_of(3, |a| fv(a) && gv(a)));
    assert_eq!(table(&m, &m.or(&f, &g).unwrap()), table_of(3, |a| fv(a) || gv(a)));
    assert_eq!(table(&m, &m.xor(&f, &g).unwrap()), table_of(3, |a| fv(a) != gv(a)));
    assert_eq!(table(&m, &m.iff(&f, &g).unwrap()), table_of(3, |a| fv(a) == gv(a)));
    assert_eq!(table(&m, &m.imp(&f, &g).unwrap()), table_of(3, |a| !fv(a) || gv(a)));
    assert_eq!(table(&m, &m.not(&f).unwrap()), table_of(3, |a| !fv(a)));
    // identities
    assert_eq!(m.and(&x, &m.not(&x).unwrap()).unwrap(), m.ff());
    assert_eq!(m.or(&x, &m.not(&x).unwrap()).unwrap(), m.tt());
    assert_eq!(m.iff(&f, &f).unwrap(), m.tt());
    assert_eq!(m.imp(&m.ff(), &f).unwrap(), m.tt());
}

fn ite_and_cube<M: BddManager>() {
    let m: M = mgr(3);
    let x = m.var(0).unwrap();
    let y = m.var(1).unwrap();
    let nz = m.not_var(2).unwrap();
    let f = m.ite(&x, &y, &nz).unwrap();
    assert_eq!(table(&m, &f), table_of(3, |a| if a[0] { a[1] } else { !a[2] }));
    let c = m.cube(&[(2, true), (0, false)]).unwrap();
    assert_eq!(table(&m, &c), table_of(3, |a| a[2] && !a[0]));
    assert_eq!(m.cube(&[]).unwrap(), m.tt());
    assert_eq!(m.cube(&[(1, true), (1, false)]).unwrap(), m.ff());
    assert_eq!(m.cube(&[(1, true), (1, true)]).unwrap(), y);
}

fn quantifiers<M: BddManager>() {
    let m: M = mgr(4);
    // f = (x0 & x1) | (!x0 & x2 & x3)
    let e = Expr::Or(
        Box::new(Expr::And(Box::new(Expr::Var(0)), Box::new(Expr::Var(1)))),
        Box::new(Expr::And(
            Box::new(Expr::Not(Box::new(Expr::Var(0)))),
            Box::new(Expr::And(Box::new(Expr::Var(2)), Box::new(Expr::Var(3)))),
        )),
    );
    let f = e.build(&m).unwrap();
    for vars in [vec![], vec![0], vec![1, 3], vec![0, 1, 2, 3], vec![2, 2, 0]] {
        let vs = m.varset(&vars).unwrap();
        let ex = Expr::Exists(vars.clone(), Box::new(e.clone()));
        let fa = Expr::Forall(vars.clone(), Box::new(e.clone()));
        assert_eq!(table(&m, &m.exists(&f, &vs).unwrap()), table_of(4, |a| ex.eval(a)), "exists {vars:?}");
        assert_eq!(table(&m, &m.forall(&f, &vs).unwrap()), table_of(4, |a| fa.eval(a)), "forall {vars:?}");
    }
    let all = m.varset(&[0, 1, 2, 3]).unwrap();
    assert_eq!(m.exists(&f, &all).unwrap(), m.tt());
    assert_eq!(m.forall(&f, &all).unwrap(), m.ff());
}

fn fused_quantifiers<M: BddManager>() {
    let m: M = mgr(4);
    // a transition-relation-like pair
    let f = Expr::Iff(Box::new(Expr::Var(1)), Box::new(Expr::Not(Box::new(Expr::Var(0)))));
    let g = Expr::Or(Box::new(Expr::Var(1)), Box::new(Expr::And(Box::new(Expr::Var(2)), Box::new(Expr::Var(3)))));
    let (fb, gb) = (f.build(&m).unwrap(), g.build(&m).unwrap());
    for vars in [vec![], vec![1], vec![0, 1], vec![1, 3], vec![0, 1, 2, 3]] {
        let vs = m.varset(&vars).unwrap();
        let ae = Expr::AndExists(vars.clone(), Box::new(f.clone()), Box::new(g.clone()));
        let ifa = Expr::ImpForall(vars.clone(), Box::new(f.clone()), Box::new(g.clone()));
        let r = m.and_exists(&fb, &gb, &vs).unwrap();
        assert_eq!(table(&m, &r), table_of(4, |a| ae.eval(a)), "and_exists {vars:?}");
        // same as the unfused composition
        assert_eq!(r, m.exists(&m.and(&fb, &gb).unwrap(), &vs).unwrap());
        let r = m.imp_forall(&fb, &gb, &vs).unwrap();
        assert_eq!(table(&m, &r), table_of(4, |a| ifa.eval(a)), "imp_forall {vars:?}");
        assert_eq!(r, m.forall(&m.imp(&fb, &gb).unwrap(), &vs).unwrap());
    }
}

fn renaming<M: BddManager>() {
    // interleaved x (even) / x' (odd), 3 pairs
    let m: M = mgr(6);
    let primed = Expr::Or(
        Box::new(Expr::And(Box::new(Expr::Var(1)), Box::new(Expr::Not(Box::new(Expr::Var(3)))))),
        Box::new(Expr::Var(5)),
    );
    let f = primed.build(&m).unwrap();
    let unprime_pairs = vec![(1, 0), (3, 2), (5, 4)];
    let unprime = m.renaming(&unprime_pairs).unwrap();
    let g = m.rename(&f, &unprime).unwrap();
    let expect = Expr::Rename(unprime_pairs.clone(), Box::new(primed.clone()));
    assert_eq!(table(&m, &g), table_of(6, |a| expect.eval(a)));
    assert_eq!(m.support(&g), vec![0, 2, 4]);
    // reusing the prepared renaming gives the same result
    assert_eq!(m.rename(&f, &unprime.clone()).unwrap(), g);
    // and priming back restores f
    let prime = m.renaming(&[(0, 1), (2, 3), (4, 5)]).unwrap();
    assert_eq!(m.rename(&g, &prime).unwrap(), f);

    // a swap x0 <-> x1 is parallel, not sequential
    let h = Expr::And(Box::new(Expr::Var(0)), Box::new(Expr::Not(Box::new(Expr::Var(1)))));
    let hb = h.build(&m).unwrap();
    let swap = vec![(0, 1), (1, 0)];
    let sw = m.rename(&hb, &m.renaming(&swap).unwrap()).unwrap();
    let expect = Expr::Rename(swap, Box::new(h.clone()));
    assert_eq!(table(&m, &sw), table_of(6, |a| expect.eval(a)));
    assert_eq!(table(&m, &sw), table_of(6, |a| a[1] && !a[0]));

    // non-injective: x1 -> x0 in a function over x0 and x1
    let merge = vec![(1, 0)];
    let mb = m.rename(&hb, &m.renaming(&merge).unwrap()).unwrap();
    assert_eq!(mb, m.ff()); // x0 & !x0

    // order-reversing renaming (x0 -> x5, x5 -> x0)
    let k = Expr::And(Box::new(Expr::Var(0)), Box::new(Expr::Or(Box::new(Expr::Var(2)), Box::new(Expr::Var(5)))));
    let kb = k.build(&m).unwrap();
    let rev = vec![(0, 5), (5, 0), (2, 3)];
    let rb = m.rename(&kb, &m.renaming(&rev).unwrap()).unwrap();
    let expect = Expr::Rename(rev, Box::new(k));
    assert_eq!(table(&m, &rb), table_of(6, |a| expect.eval(a)));

    // empty and identity renamings
    assert_eq!(m.rename(&kb, &m.renaming(&[]).unwrap()).unwrap(), kb);
    assert_eq!(m.rename(&kb, &m.renaming(&[(2, 2)]).unwrap()).unwrap(), kb);
}

fn restrict<M: BddManager>() {
    let m: M = mgr(3);
    let e = Expr::Ite(Box::new(Expr::Var(0)), Box::new(Expr::Var(1)), Box::new(Expr::Var(2)));
    let f = e.build(&m).unwrap();
    for lits in [vec![], vec![(0, true)], vec![(0, false)], vec![(0, true), (1, false)], vec![(2, true)]] {
        let r = m.restrict(&f, &lits).unwrap();
        let ex = Expr::Restrict(lits.clone(), Box::new(e.clone()));
        assert_eq!(table(&m, &r), table_of(3, |a| ex.eval(a)), "{lits:?}");
        for &(v, _) in &lits {
            assert!(!m.support(&r).contains(&v));
        }
    }
    assert_eq!(m.restrict(&f, &[(0, true), (0, false)]).unwrap(), m.ff());
}

fn counting<M: BddManager>() {
    let m: M = mgr(5);
    let x = m.var(0).unwrap();
    let y = m.var(3).unwrap();
    let f = m.or(&x, &y).unwrap(); // 3/4 of all rows
    assert_eq!(m.sat_count(&f, 5), 24.0);
    assert_eq!(m.sat_count(&f, 4), 12.0);
    assert_eq!(m.sat_count(&f, 2), 3.0);
    assert_eq!(m.sat_count(&f, 10), 768.0);
    assert_eq!(m.sat_count_exact(&f, 5), BigUint::from(24u32));
    assert_eq!(m.sat_count_exact(&f, 2), BigUint::from(3u32));
    assert_eq!(m.sat_count_exact(&f, 100), BigUint::from(3u32) << 98u32);
    assert_eq!(m.sat_count(&m.ff(), 5), 0.0);
    assert_eq!(m.sat_count(&m.tt(), 5), 32.0);
    assert_eq!(m.sat_count(&m.tt(), 0), 1.0);
    assert_eq!(m.sat_count_exact(&m.tt(), 3), BigUint::from(8u32));
}

fn pick_min_cube<M: BddManager>() {
    let m: M = mgr(4);
    // f = (x0 | x1) & (x2 != x3)
    let e = Expr::And(
        Box::new(Expr::Or(Box::new(Expr::Var(0)), Box::new(Expr::Var(1)))),
        Box::new(Expr::Xor(Box::new(Expr::Var(2)), Box::new(Expr::Var(3)))),
    );
    let f = e.build(&m).unwrap();
    let t = table_of(4, |a| e.eval(a));
    for vars in [vec![0, 1, 2, 3], vec![3, 2, 1, 0], vec![1, 3], vec![2], vec![], vec![3, 0]] {
        let values = m.cube_values(&f, &vars).unwrap().expect("satisfiable");
        assert_eq!(Some(values.clone()), min_values(&t, 4, &vars), "{vars:?}");
        let p = m.pick_min_cube(&f, &vars).unwrap();
        // f conjoined with the chosen literals
        let lits: Vec<(u32, bool)> = vars.iter().copied().zip(values).collect();
        let expect = m.and(&f, &m.cube(&lits).unwrap()).unwrap();
        assert_eq!(p, expect, "{vars:?}");
        assert!(!m.is_false(&p));
    }
    // all vars fixed: a single minterm
    let p = m.pick_min_cube(&f, &[0, 1, 2, 3]).unwrap();
    assert_eq!(m.sat_count(&p, 4), 1.0);
    assert_eq!(table(&m, &p), table_of(4, |a| !a[0] && a[1] && !a[2] && a[3]));
    assert_eq!(m.pick_min_cube(&m.ff(), &[0, 1]).unwrap(), m.ff());
    assert_eq!(m.cube_values(&m.ff(), &[0, 1]).unwrap(), None);
    assert_eq!(m.cube_values(&m.tt(), &[0, 1]).unwrap(), Some(vec![false, false]));
}

fn eval_support_size<M: BddManager>() {
    let m: M = mgr(4);
    let x = m.var(0).unwrap();
    let z = m.var(2).unwrap();
    let f = m.and(&x, &z).unwrap();
    assert!(m.eval(&f, &[true, false, true, false]));
    assert!(!m.eval(&f, &[true, true, false, true]));
    assert!(m.eval(&f, &[true, false, true])); // missing variables read false
    assert_eq!(m.support(&f), vec![0, 2]);
    assert_eq!(m.support(&m.tt()), Vec::<u32>::new());
    assert_eq!(m.node_count(&f), 2);
    assert_eq!(m.node_count(&x), 1);
    assert_eq!(m.node_count(&m.tt()), 0);
    assert_eq!(m.node_count(&m.ff()), 0);
    let xor4 = (0..4).fold(m.ff(), |acc, v| m.xor(&acc, &m.var(v).unwrap()).unwrap());
    assert_eq!(m.node_count(&xor4), 7);
    assert!(m.peak_nodes() >= 2);
    let _ = m.live_nodes();
    let _ = m.gc();
    // functions survive garbage collection
    assert_eq!(table(&m, &xor4), table_of(4, |a| a.iter().filter(|&&b| b).count() % 2 == 1));
}

fn semantic_equality<M: BddManager>() {
    let m: M = mgr(4);
    let (a, b, c) = (m.var(0).unwrap(), m.var(1).unwrap(), m.var(3).unwrap());
    // (a & b) | c built in two different ways
    let f1 = m.or(&m.and(&a, &b).unwrap(), &c).unwrap();
    let f2 = m.and(&m.or(&a, &c).unwrap(), &m.or(&c, &b).unwrap()).unwrap();
    let f3 = m.not(&m.and(&m.not(&c).unwrap(), &m.not(&m.and(&b, &a).unwrap()).unwrap()).unwrap()).unwrap();
    assert_eq!(f1, f2);
    assert_eq!(f2, f3);
    let set: HashSet<M::Bdd> = [f1.clone(), f2, f3, a.clone()].into_iter().collect();
    assert_eq!(set.len(), 2);
    assert_ne!(f1, a);
}

fn initial_order<M: BddManager>() {
    // x = vars 0..4, y = vars 4..8; the interleaved order keeps x == y small
    let n = 8;
    let xs = [0, 1, 2, 3];
    let ys = [4, 5, 6, 7];
    let plain: M = mgr(n);
    let order = vec![0, 4, 1, 5, 2, 6, 3, 7];
    let inter = M::new(n, &BddOptions::small().with_initial_order(order.clone())).unwrap();
    assert_eq!(plain.order(), (0..n).collect::<Vec<_>>());
    assert_eq!(inter.order(), order);
    let f1 = equal_vectors(&plain, &xs, &ys).unwrap();
    let f2 = equal_vectors(&inter, &xs, &ys).unwrap();
    assert_eq!(table(&plain, &f1), table(&inter, &f2));
    // x levels: 2^k - 1 nodes; y levels: 2^(k+1) - 2 nodes
    assert_eq!(plain.node_count(&f1), 3 * 16 - 3);
    assert_eq!(inter.node_count(&f2), 3 * 4);
    // all the order-sensitive operations agree
    let vs = inter.varset(&[4, 5]).unwrap();
    let vp = plain.varset(&[4, 5]).unwrap();
    assert_eq!(table(&plain, &plain.exists(&f1, &vp).unwrap()), table(&inter, &inter.exists(&f2, &vs).unwrap()));
    let r = [(4, 0), (0, 4)];
    assert_eq!(
        table(&plain, &plain.rename(&f1, &plain.renaming(&r).unwrap()).unwrap()),
        table(&inter, &inter.rename(&f2, &inter.renaming(&r).unwrap()).unwrap())
    );
    assert_eq!(plain.support(&f1), inter.support(&f2));
    for vars in [vec![0, 4, 1, 5], vec![7, 6, 5, 4, 3, 2, 1, 0]] {
        assert_eq!(plain.cube_values(&f1, &vars).unwrap(), inter.cube_values(&f2, &vars).unwrap());
    }
}

fn errors<M: BddManager>() {
    let m: M = mgr(3);
    assert_eq!(m.var(3), Err(BddError::VarOutOfRange { var: 3, num_vars: 3 }));
    assert!(matches!(m.not_var(7), Err(BddError::VarOutOfRange { .. })));
    assert!(matches!(m.varset(&[0, 5]), Err(BddError::VarOutOfRange { .. })));
    assert!(matches!(m.renaming(&[(0, 1), (0, 2)]), Err(BddError::InvalidRenaming(_))));
    assert!(matches!(m.renaming(&[(0, 9)]), Err(BddError::VarOutOfRange { .. })));
    assert!(matches!(m.cube_values(&m.tt(), &[4]), Err(BddError::VarOutOfRange { .. })));
    assert!(matches!(M::new(3, &BddOptions::small().with_initial_order(vec![0, 1])), Err(BddError::InvalidOrder(_))));
    assert!(matches!(
        M::new(3, &BddOptions::small().with_initial_order(vec![0, 1, 1])),
        Err(BddError::InvalidOrder(_))
    ));
    let mut m = m;
    assert!(matches!(m.set_order(&[0, 0, 1]), Err(BddError::InvalidOrder(_))));
    assert_eq!(m.set_order(&[0, 1, 2]), Ok(()));
}

#[test]
fn reordering_support_is_reported() {
    let o: OxiddManager = mgr(2);
    let b: BiodivineManager = mgr(2);
    assert!(o.supports_reordering());
    assert!(!b.supports_reordering());
    let mut b = b;
    assert!(matches!(b.set_order(&[1, 0]), Err(BddError::Unsupported { .. })));
    assert!(matches!(b.reorder_sift(&[], 1.2), Err(BddError::Unsupported { .. })));
}

fn no_variables<M: BddManager>() {
    let mut m: M = mgr(0);
    assert_eq!(m.num_vars(), 0);
    assert!(m.is_true(&m.tt()));
    assert_eq!(m.sat_count(&m.tt(), 0), 1.0);
    assert_eq!(m.cube_values(&m.tt(), &[]).unwrap(), Some(vec![]));
    assert_eq!(m.order(), Vec::<u32>::new());
    assert_eq!(m.set_order(&[]), Ok(()));
    assert!(m.var(0).is_err());
}

#[test]
fn default_options_make_a_working_manager() {
    // sized from /proc/meminfo, 2^22 cache entries
    let opts = BddOptions::default();
    assert!(opts.apply_cache_capacity >= 1 << 22);
    assert!(opts.effective_node_capacity() >= 1 << 16);
    let m = OxiddManager::new(4, &opts).unwrap();
    // (MemAvailable moves, so only a range)
    assert!(m.node_capacity() >= 1 << 16 && m.node_capacity() <= 1 << 31);
    let fixed = OxiddManager::new(4, &BddOptions::small().with_node_capacity(12345)).unwrap();
    assert_eq!(fixed.node_capacity(), 12345);
    let f = m.and(&m.var(0).unwrap(), &m.var(3).unwrap()).unwrap();
    assert_eq!(m.sat_count(&f, 4), 4.0);
}

#[test]
fn the_apply_cache_grows_with_the_store_and_results_stay_the_same() {
    let opts = BddOptions::default().with_max_memory("512M".parse().unwrap()).with_apply_cache(1 << 10);
    let m = OxiddManager::new(28, &opts).unwrap();
    assert_eq!(m.apply_cache_entries(), 1 << 10);
    // x == y with every x above every y: about 2^15 nodes.
    let mut eq = m.tt();
    for i in 0..14 {
        let same = m.not(&m.xor(&m.var(i).unwrap(), &m.var(14 + i).unwrap()).unwrap()).unwrap();
        eq = m.and(&eq, &same).unwrap();
    }
    assert!(m.live_nodes() > 1 << 14, "{}", m.live_nodes());
    // It grew at each half again as many nodes as entries, to two a node.
    assert!(2 * m.apply_cache_entries() > m.live_nodes(), "{} entries", m.apply_cache_entries());
    assert!(m.apply_cache_entries().is_power_of_two());
    // The same function built again (through the new cache) is the same.
    let mut again = m.tt();
    for i in (0..14).rev() {
        let same = m.not(&m.xor(&m.var(i).unwrap(), &m.var(14 + i).unwrap()).unwrap()).unwrap();
        again = m.and(&same, &again).unwrap();
    }
    assert_eq!(eq, again);
    assert_eq!(m.sat_count(&eq, 28), (1u64 << 14) as f64);
    let ys: Vec<u32> = (14..28).collect();
    assert!(m.is_true(&m.exists(&eq, &m.varset(&ys).unwrap()).unwrap()));
    // A fixed-size store keeps its cache.
    let fixed = OxiddManager::new(28, &BddOptions::small()).unwrap();
    let mut eq = fixed.tt();
    for i in 0..14 {
        let same = fixed.not(&fixed.xor(&fixed.var(i).unwrap(), &fixed.var(14 + i).unwrap()).unwrap()).unwrap();
        eq = fixed.and(&eq, &same).unwrap();
    }
    assert_eq!(fixed.apply_cache_entries(), 1 << 12);
}
