use crate::encode::Encoding;
use crate::order::OrderChoice;
use mend_bdd::{BddManager, BddOptions, OxiddBdd, OxiddManager};
use mend_logic::{Format, Spec};

fn spec(text: &str) -> Spec {
    mend_logic::parse_str("t.structuredslugs", text, Format::StructuredSlugs).unwrap()
}

fn corpus(name: &str) -> Spec {
    let path = mend_test_support::data("benchmarks/slugs-generators").join(name);
    spec(&std::fs::read_to_string(path).unwrap())
}

fn encode(spec: &Spec) -> Encoding<OxiddManager> {
    Encoding::new(spec, &BddOptions::small(), &OrderChoice::Heuristic).unwrap()
}

/// The unsplit step: forall x'. (rho_e -> exists y'. (sys_step & target)).
fn whole(enc: &Encoding<OxiddManager>, target: &OxiddBdd) -> OxiddBdd {
    let m = &enc.mgr;
    enc.env.forall_next(m, &m.and_exists(target, &enc.sys_step, &enc.post_out).unwrap()).unwrap()
}

/// Pseudo-random targets over every variable, current and next: unions of
/// short cubes, so each reads a handful of variables in both copies.
fn targets(enc: &Encoding<OxiddManager>, count: usize, seed: u64) -> Vec<OxiddBdd> {
    let m = &enc.mgr;
    let vars: Vec<u32> = enc.pre_vars.iter().chain(&enc.post_vars).copied().collect();
    let mut r = seed;
    let mut next = move || {
        r = r.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (r >> 33) as usize
    };
    (0..count)
        .map(|_| {
            let mut t = m.ff();
            for _ in 0..1 + next() % 6 {
                let literals: Vec<(u32, bool)> =
                    (0..1 + next() % 4).map(|_| (vars[next() % vars.len()], next() % 2 == 0)).collect();
                t = m.or(&t, &m.cube(&literals).unwrap()).unwrap();
            }
            t
        })
        .collect()
}

fn assert_split_equals_whole(enc: &Encoding<OxiddManager>, cases: usize) {
    let split = enc.step_split().unwrap().expect("the step splits");
    assert_eq!(split.cases(), cases);
    let m = &enc.mgr;
    let mut checked = targets(enc, 200, 7);
    checked.extend([m.tt(), m.ff(), enc.swap(&enc.init_env).unwrap()]);
    for (i, t) in checked.iter().enumerate() {
        assert_eq!(enc.split_forall(&split, t).unwrap(), whole(enc, t), "target {i}");
    }
}

/// moving_obstacle: `obsmove'` is whether the obstacle stays, `movx'` and
/// `movy'` are free but for their ranges; the split agrees with the whole
/// step on random targets and on the fixpoint's own iterates.
#[test]
fn moving_obstacle_splits_on_whether_the_obstacle_stays() {
    let enc = encode(&corpus("moving_obstacle_8x8_1glitches.structuredslugs"));
    assert_split_equals_whole(&enc, 2);
    let split = enc.step_split().unwrap().unwrap();
    let (m, mut z) = (&enc.mgr, enc.mgr.tt());
    for pass in 0..40 {
        let target = enc.swap(&z).unwrap();
        let next = m.and(&z, &whole(&enc, &target)).unwrap();
        assert_eq!(m.and(&z, &enc.split_forall(&split, &target).unwrap()).unwrap(), next, "pass {pass}");
        if next == z {
            return;
        }
        z = next;
    }
    panic!("no fixpoint in 40 passes");
}

/// Two determined outputs (one a function of the next input, one of both
/// states), two free outputs under a constraint of their own, one not read
/// at all: four values of the determined pair, three of them possible.
#[test]
fn several_determined_outputs_and_free_ones() {
    let enc = encode(&spec(
        "[INPUT]\na\nb\n[OUTPUT]\nc\nd\ne\nf\ng\n[ENV_TRANS]\na -> !b'\n\
         [SYS_TRANS]\nc' <-> a'\nd' <-> (b & !a')\ne' | f'\n!(c' & d')\n",
    ));
    assert_split_equals_whole(&enc, 3);
    // Without environment safety rho_e is TRUE, no cluster at all; and
    // where a' & !b the system has no answer (the determined c' is not
    // allowed to be true), which only the answerable conjunct says.
    let dead_ends = encode(&spec("[INPUT]\na\nb\n[OUTPUT]\nc\n[SYS_TRANS]\nc' <-> a'\n!c' | b\n"));
    assert_split_equals_whole(&dead_ends, 2);
}

/// Where the determined output's value also ties the state to a free one,
/// or nothing is determined, the step stays whole.
#[test]
fn steps_that_do_not_factor_stay_whole() {
    let tied = spec("[INPUT]\na\n[OUTPUT]\nc\nd\n[ENV_TRANS]\na -> a'\n[SYS_TRANS]\nc' <-> a'\nd' -> a\n");
    assert!(encode(&tied).step_split().unwrap().is_none());
    let free = spec("[INPUT]\na\n[OUTPUT]\nc\n[ENV_TRANS]\na -> a'\n[SYS_TRANS]\nc' | a'\n");
    assert!(encode(&free).step_split().unwrap().is_none());
    let many = spec(
        "[INPUT]\na\nb\n[OUTPUT]\nc\nd\ne\nf\n[ENV_TRANS]\na -> a'\n\
         [SYS_TRANS]\nc' <-> a'\nd' <-> b'\ne' <-> a\nf' <-> b\n",
    );
    assert!(encode(&many).step_split().unwrap().is_none(), "more than MAX_SPLIT_BITS");
}
