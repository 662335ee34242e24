//! parse(print(spec)) == spec on random specs, for every writer.

use mend_logic::formula::{BinOp, CmpOp, Formula, IntExpr};
use mend_logic::slugsin::formula_to_slugsin;
use mend_logic::{parse_str, print, Format, IntId, Origin, Section, Spec, VarId, VarKind, VarTable};
use proptest::prelude::*;

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        // xorshift64*: deterministic from the proptest-chosen seed.
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545F4914F6CDD1D)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n.max(1)
    }
}

struct Gen<'a> {
    rng: Rng,
    vars: &'a VarTable,
    bools: Vec<VarId>,
    ints: Vec<IntId>,
    section: Section,
}

impl Gen<'_> {
    fn primes_for(&mut self, kind: VarKind) -> Option<u8> {
        let max = self.section.max_primes(kind)?;
        Some(self.rng.below(max as u64 + 1) as u8)
    }

    fn int_expr(&mut self, depth: u32) -> IntExpr {
        let choice = self.rng.below(if depth == 0 { 2 } else { 3 });
        match choice {
            0 if !self.ints.is_empty() => {
                let int = self.ints[self.rng.below(self.ints.len() as u64) as usize];
                match self.primes_for(self.vars.int_var(int).kind) {
                    Some(primes) => IntExpr::Var { int, primes },
                    None => IntExpr::Lit(self.rng.below(9)),
                }
            }
            2 => IntExpr::Add(Box::new(self.int_expr(depth - 1)), Box::new(self.int_expr(depth - 1))),
            _ => IntExpr::Lit(self.rng.below(9)),
        }
    }

    fn formula(&mut self, depth: u32) -> Formula {
        let leaf = depth == 0 || self.rng.below(4) == 0;
        if leaf {
            return match self.rng.below(8) {
                0 => Formula::constant(self.rng.below(2) == 1),
                1 if !self.ints.is_empty() => {
                    let ops = [CmpOp::Eq, CmpOp::Ne, CmpOp::Lt, CmpOp::Le, CmpOp::Gt, CmpOp::Ge];
                    let op = ops[self.rng.below(6) as usize];
                    Formula::cmp(op, self.int_expr(2), self.int_expr(2))
                }
                _ => {
                    let v = self.bools[self.rng.below(self.bools.len() as u64) as usize];
                    match self.primes_for(self.vars.kind(v)) {
                        Some(p) => Formula::lit(v, p),
                        None => Formula::constant(true),
                    }
                }
            };
        }
        match self.rng.below(6) {
            0 => Formula::not(self.formula(depth - 1)),
            k => {
                let op = [BinOp::And, BinOp::Or, BinOp::Xor, BinOp::Implies, BinOp::Iff][k as usize - 1];
                Formula::bin(op, self.formula(depth - 1), self.formula(depth - 1))
            }
        }
    }
}

fn random_spec(seed: u64, with_ints: bool) -> Spec {
    let mut rng = Rng(seed | 1);
    let mut vars = VarTable::new();
    let n = 1 + rng.below(6);
    for i in 0..n {
        let kind = if rng.below(2) == 0 { VarKind::Input } else { VarKind::Output };
        if with_ints && rng.below(3) == 0 {
            let min = rng.below(4);
            let max = min + rng.below(6);
            vars.add_int(&format!("n{i}"), kind, min, max, 0).unwrap();
        } else {
            vars.add_bool(&format!("v{i}"), kind, 0).unwrap();
        }
    }
    if vars.is_empty() {
        vars.add_bool("only", VarKind::Input, 0).unwrap();
    }
    let format = if with_ints { Format::StructuredSlugs } else { Format::StructuredSlugsPlus };
    let mut spec = Spec::new(vars.clone(), format);
    let bools: Vec<VarId> = vars.bools().map(|(id, _)| id).collect();
    let ints: Vec<IntId> = vars.ints().map(|(id, _)| id).collect();
    for section in Section::ALL {
        let mut g = Gen { rng: Rng(rng.next() | 1), vars: &vars, bools: bools.clone(), ints: ints.clone(), section };
        for _ in 0..rng.below(4) {
            let f = g.formula(4);
            spec.push(section, f, Origin::Generated("test".into()));
        }
    }
    mend_logic::structured::add_range_constraints(&mut spec);
    spec
}

fn formulas(spec: &Spec, s: Section) -> Vec<Formula> {
    spec.formulas(s).map(|f| f.formula.clone()).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn structured_round_trip(seed in any::<u64>(), with_ints in any::<bool>()) {
        let spec = random_spec(seed, with_ints);
        let format = spec.format;
        let text = print(&spec, format).unwrap();
        let back = parse_str("generated", &text, format).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        for s in Section::ALL {
            prop_assert_eq!(formulas(&spec, s), formulas(&back, s), "{}\n{}", s, text);
        }
        prop_assert_eq!(spec.vars.declarations().len(), back.vars.declarations().len());
    }

    #[test]
    fn slugsin_round_trip(seed in any::<u64>(), with_ints in any::<bool>()) {
        let spec = random_spec(seed, with_ints);
        let text = print(&spec, Format::Slugsin).unwrap();
        let back = parse_str("generated.slugsin", &text, Format::Slugsin).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        // Printing again from the parsed spec gives the very same text.
        prop_assert_eq!(&print(&back, Format::Slugsin).unwrap(), &text);
        for s in Section::SLUGS {
            let a: Vec<String> = spec.slugs_view(s).iter()
                .map(|f| formula_to_slugsin(&f.formula.lower(&spec.vars).slugs_normal(), &spec.vars)).collect();
            let b: Vec<String> = back.formulas(s).map(|f| formula_to_slugsin(&f.formula, &back.vars)).collect();
            prop_assert_eq!(a, b);
        }
    }
}
