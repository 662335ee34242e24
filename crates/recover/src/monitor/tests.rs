use super::*;
use mend_logic::Format;

const SPEC: &str = "[INPUT]\na\nb\nc\n[OUTPUT]\ns\n[ENV_TRANS]\ns & a -> b' & !a'\n\
    [ENV_TRANS_HARD]\nc -> c'\n!(a & b)\n!(a' & b')\n!s -> (a <-> a') & (b <-> b')\n";

fn monitor() -> (Spec, Monitor) {
    let spec = mend_logic::parse_str("t", SPEC, Format::StructuredSlugsPlus).unwrap();
    let m = Monitor::new(&spec);
    (spec, m)
}

fn t(spec: &Spec, x: &[&str], y: &[&str], xn: &[&str]) -> Triplet {
    Triplet::from_true_names(&spec.vars, x, y, xn).unwrap()
}

#[test]
fn finds_exactly_the_violated_assumptions() {
    let (spec, m) = monitor();
    let hard = |index| AssumptionId { section: Section::EnvTransHard, index };
    let skill = AssumptionId { section: Section::EnvTrans, index: 0 };
    assert_eq!(m.check(&t(&spec, &["a", "c"], &["s"], &["b", "c"])).unwrap(), vec![]);
    assert_eq!(m.check(&t(&spec, &["a", "c"], &["s"], &["b"])).unwrap(), vec![hard(0)]);
    // The skill ended elsewhere: a controllable input changed, so the
    // skill assumption is checked.
    assert_eq!(m.check(&t(&spec, &["a"], &["s"], &[])).unwrap(), vec![skill]);
    // Nothing controllable changed: the skill is still running.
    assert_eq!(m.check(&t(&spec, &["a", "c"], &["s"], &["a"])).unwrap(), vec![hard(0)]);
    assert_eq!(m.check_scope(&t(&spec, &["a", "c"], &["s"], &["a"]), Scope::Full).unwrap(), vec![skill, hard(0)]);
    assert_eq!(m.check(&t(&spec, &["a"], &[], &["b"])).unwrap(), vec![hard(3)]);
    assert_eq!(m.assumption(hard(3)).unwrap().line, Some(13));
}

#[test]
fn reports_impossible_next_states() {
    let (spec, m) = monitor();
    let x_next = t(&spec, &[], &[], &["a", "b"]).x_next;
    let ids: Vec<usize> = m.impossible(&x_next).unwrap().iter().map(|id| id.index).collect();
    assert_eq!(ids, [1, 2]);
    assert!(m.impossible(&[true]).is_err());
}

#[test]
fn rejects_triplets_of_the_wrong_shape() {
    let (_, m) = monitor();
    let bad = Triplet { x: vec![false; 2], y: vec![false], x_next: vec![false; 3] };
    assert!(matches!(m.check(&bad), Err(MonitorError::Triplet(TripletError::Length { .. }))));
}

#[test]
fn slugs_formats_have_hard_assumptions_only() {
    let spec =
        mend_logic::parse_str("t", "[INPUT]\na\n[OUTPUT]\ns\n[ENV_TRANS]\na -> a'\n", Format::StructuredSlugs).unwrap();
    let m = Monitor::new(&spec);
    assert_eq!(m.assumptions()[0].kind, Kind::Hard);
    let tr = Triplet { x: vec![true], y: vec![false], x_next: vec![false] };
    assert_eq!(m.check(&tr).unwrap().len(), 1);
}
