//! Sampling triplets a monitor admits: the steps a robot mostly sees, for
//! `mend bench monitor` and for property tests of the monitor and the
//! relaxation.

use crate::monitor::{Monitor, Scope};
use crate::triplet::Triplet;
use mend_logic::VarKind;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Up to `count` distinct triplets that violate no assumption of `monitor`
/// (by local search from `seed`; fewer when the search fails), for
/// benchmarks and tests.
pub fn admitted_triplets(monitor: &Monitor, count: usize, seed: u64) -> Vec<Triplet> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let ni = monitor.vars().of_kind(VarKind::Input).len();
    let no = monitor.vars().of_kind(VarKind::Output).len();
    let mut out: Vec<Triplet> = Vec::new();
    for _ in 0..count * 4 {
        if out.len() == count {
            break;
        }
        if let Some(t) = admitted_triplet(monitor, &mut rng, ni, no) {
            if !out.contains(&t) {
                out.push(t);
            }
        }
    }
    out
}

/// WalkSAT-style search for a triplet that violates nothing: flip one
/// variable of a violated assumption, greedily half of the time.
fn admitted_triplet(monitor: &Monitor, rng: &mut ChaCha8Rng, ni: usize, no: usize) -> Option<Triplet> {
    let x: Vec<bool> = (0..ni).map(|_| rng.gen()).collect();
    let mut t = Triplet { x: x.clone(), y: (0..no).map(|_| rng.gen()).collect(), x_next: x };
    let vars = monitor.vars();
    let pos = vars.kind_positions();
    let mut out = Vec::new();
    for _ in 0..4000 {
        monitor.check_into(&t, Some(Scope::Full), &mut out).ok()?;
        if out.is_empty() {
            return Some(t);
        }
        let id = out[rng.gen_range(0..out.len())];
        let lits = monitor.assumption(id)?.formula.lits(vars);
        if lits.is_empty() {
            return None;
        }
        let flip = |t: &mut Triplet, l: mend_logic::Lit| {
            let i = pos[l.var.0 as usize];
            let slot = match (vars.kind(l.var), l.primes) {
                (VarKind::Input, 0) => &mut t.x[i],
                (VarKind::Input, _) => &mut t.x_next[i],
                (VarKind::Output, _) => &mut t.y[i],
            };
            *slot = !*slot;
        };
        let choice = if rng.gen_bool(0.5) {
            lits[rng.gen_range(0..lits.len())]
        } else {
            let mut best = (usize::MAX, lits[0]);
            for &l in &lits {
                flip(&mut t, l);
                monitor.check_into(&t, Some(Scope::Full), &mut out).ok()?;
                if out.len() < best.0 {
                    best = (out.len(), l);
                }
                flip(&mut t, l);
            }
            best.1
        };
        flip(&mut t, choice);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_admitted_triplets_on_a_small_spec() {
        let text = "[INPUT]\na\nb\n[OUTPUT]\ns\n[ENV_TRANS]\ns & a -> b'\n[ENV_TRANS_HARD]\n!(a & b)\na | b\n";
        let spec = mend_logic::parse_str("t", text, mend_logic::Format::StructuredSlugsPlus).unwrap();
        let monitor = Monitor::new(&spec);
        let found = admitted_triplets(&monitor, 8, 1);
        assert!(!found.is_empty());
        let mut out = Vec::new();
        for t in &found {
            monitor.check_into(t, Some(Scope::Full), &mut out).unwrap();
            assert!(out.is_empty(), "{t:?} violates {out:?}");
        }
    }
}
