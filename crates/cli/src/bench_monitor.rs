//! The monitor benchmark behind `mend bench monitor`: how fast a check of
//! one triplet is on a real spec, for the steps a robot mostly sees
//! (admitted ones) and for violating ones.

use mend_logic::{Spec, VarKind};
use mend_recover::sample::admitted_triplets;
use mend_recover::{AssumptionId, Kind, Monitor, Scope, Triplet};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

/// The spec `mend bench monitor` measures by default.
pub const DEFAULT_SPEC: &str = "tests/data/fixtures/env_repair/three_violations/spec.structuredslugsplus";

/// `mend bench monitor --spec SPEC`: the report as a table.
pub fn run(path: &Path) -> miette::Result<()> {
    let spec = crate::diag::load_spec(path, None)?;
    let r = monitor_bench(&spec, &BenchOptions::default());
    outln!("spec: {}", path.display());
    outln!(
        "{} inputs, {} outputs; {} skill + {} hard assumptions; compiled in {:.1} us",
        r.inputs,
        r.outputs,
        r.skill_assumptions,
        r.hard_assumptions,
        r.compile_time.as_secs_f64() * 1e6
    );
    outln!("{:<20} {:>9} {:>12} {:>14} {:>12}", "workload", "triplets", "ns/check", "checks/s", "violated/check");
    for w in &r.workloads {
        outln!(
            "{:<20} {:>9} {:>12.1} {:>14.0} {:>12.2}",
            w.name,
            w.triplets,
            w.ns_per_check(),
            w.checks_per_second(),
            w.violations_per_check
        );
    }
    Ok(())
}

#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// Triplets per workload.
    pub triplets: usize,
    /// Time each workload runs at least.
    pub min_time: Duration,
    pub seed: u64,
}

impl Default for BenchOptions {
    fn default() -> Self {
        BenchOptions { triplets: 256, min_time: Duration::from_millis(300), seed: 42 }
    }
}

/// Timing of one workload.
#[derive(Clone, Debug)]
pub struct Workload {
    pub name: &'static str,
    pub triplets: usize,
    pub checks: u64,
    pub elapsed: Duration,
    /// Violated assumptions per check, on average.
    pub violations_per_check: f64,
}

impl Workload {
    pub fn ns_per_check(&self) -> f64 {
        self.elapsed.as_nanos() as f64 / self.checks.max(1) as f64
    }

    pub fn checks_per_second(&self) -> f64 {
        self.checks as f64 / self.elapsed.as_secs_f64().max(1e-12)
    }
}

#[derive(Clone, Debug)]
pub struct BenchReport {
    pub skill_assumptions: usize,
    pub hard_assumptions: usize,
    pub inputs: usize,
    pub outputs: usize,
    pub compile_time: Duration,
    pub workloads: Vec<Workload>,
}

/// Compiles the monitor of `spec` and times full checks ([`Scope::Full`],
/// every assumption evaluated) on three workloads: triplets that satisfy
/// every assumption (found by local search), the same with one input of X'
/// flipped (a typical violation), and uniformly random triplets.
pub fn monitor_bench(spec: &Spec, opts: &BenchOptions) -> BenchReport {
    let start = Instant::now();
    let monitor = Monitor::new(spec);
    let compile_time = start.elapsed();
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let ni = spec.vars.of_kind(VarKind::Input).len();
    let no = spec.vars.of_kind(VarKind::Output).len();
    let random = |rng: &mut ChaCha8Rng| Triplet {
        x: (0..ni).map(|_| rng.gen()).collect(),
        y: (0..no).map(|_| rng.gen()).collect(),
        x_next: (0..ni).map(|_| rng.gen()).collect(),
    };
    // Specs whose assumptions are hard to satisfy by local search just get
    // a smaller (or no) admitted workload.
    let admitted = admitted_triplets(&monitor, opts.triplets, opts.seed);
    let flipped: Vec<Triplet> = admitted
        .iter()
        .map(|t| {
            let mut t = t.clone();
            if ni > 0 {
                let i = rng.gen_range(0..ni);
                t.x_next[i] = !t.x_next[i];
            }
            t
        })
        .collect();
    let uniform: Vec<Triplet> = (0..opts.triplets).map(|_| random(&mut rng)).collect();
    let mut workloads = Vec::new();
    for (name, set) in [("admitted", admitted), ("one input flipped", flipped), ("uniformly random", uniform)] {
        if !set.is_empty() {
            workloads.push(time(&monitor, name, &set, opts.min_time));
        }
    }
    let count = |k| monitor.assumptions().iter().filter(|a| a.kind == k).count();
    BenchReport {
        skill_assumptions: count(Kind::Skill),
        hard_assumptions: count(Kind::Hard),
        inputs: ni,
        outputs: no,
        compile_time,
        workloads,
    }
}

fn time(monitor: &Monitor, name: &'static str, set: &[Triplet], min_time: Duration) -> Workload {
    let mut out: Vec<AssumptionId> = Vec::with_capacity(monitor.assumptions().len());
    let mut checks = 0u64;
    let mut violations = 0u64;
    let start = Instant::now();
    loop {
        for t in set {
            // Shapes were fixed when the workload was built.
            if monitor.check_into(black_box(t), Some(Scope::Full), &mut out).is_ok() {
                violations += out.len() as u64;
            }
            black_box(&out);
        }
        checks += set.len() as u64;
        if start.elapsed() >= min_time {
            break;
        }
    }
    let elapsed = start.elapsed();
    Workload { name, triplets: set.len(), checks, elapsed, violations_per_check: violations as f64 / checks as f64 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_admitted_triplets_on_a_small_spec() {
        let text = "[INPUT]\na\nb\n[OUTPUT]\ns\n[ENV_TRANS]\ns & a -> b'\n[ENV_TRANS_HARD]\n!(a & b)\na | b\n";
        let spec = mend_logic::parse_str("t", text, mend_logic::Format::StructuredSlugsPlus).unwrap();
        let opts = BenchOptions { triplets: 8, min_time: Duration::from_millis(1), seed: 1 };
        let r = monitor_bench(&spec, &opts);
        assert_eq!((r.skill_assumptions, r.hard_assumptions), (1, 2));
        assert_eq!(r.workloads.len(), 3);
        assert_eq!(r.workloads[0].name, "admitted");
        assert_eq!(r.workloads[0].violations_per_check, 0.0);
        assert!(r.workloads.iter().all(|w| w.checks > 0));
    }
}
