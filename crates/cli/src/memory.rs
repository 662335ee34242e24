//! A full BDD store as a diagnostic: what ran out, the limit that applied
//! and where it came from, what was being done, and what the user can do.

use mend_bdd::{BddError, LimitSource, StoreSize};
use mend_recover::repair::RepairError;
use mend_recover::RecoveryError;
use mend_run::RunError;
use mend_synth::SynthError;
use miette::{Diagnostic, IntoDiagnostic};
use std::error::Error;

#[derive(Debug, thiserror::Error, Diagnostic)]
#[error("{message}")]
#[diagnostic(code(mend::out_of_memory), help("{help}"))]
struct OutOfMemory {
    message: String,
    help: String,
}

/// A library error as a report; a full BDD store gets its own diagnostic,
/// saying it happened while `stage` unless the error names its stage.
pub fn library_error<E: Error + Send + Sync + 'static>(e: E, stage: &str) -> miette::Report {
    let help = match exhausted_store(&e) {
        Some(Some(store)) => advice(&store),
        Some(None) => "raise the address-space limit (ulimit -v): every BDD manager maps a 1 GiB stack for its \
                       worker thread, which the environment variable OXIDD_STACK_SIZE (bytes) makes smaller"
            .to_string(),
        None => return Err::<(), E>(e).into_diagnostic().err().unwrap_or_else(|| miette::miette!("unknown error")),
    };
    let text = e.to_string();
    let message = if text.starts_with("out of memory") { text } else { format!("out of memory while {stage}: {text}") };
    miette::Report::new(OutOfMemory { message, help })
}

/// The store that filled up, anywhere in `e`'s chain (`Some(None)`: no
/// store could be made at all).
fn exhausted_store(e: &(dyn Error + 'static)) -> Option<Option<StoreSize>> {
    let mut cur = Some(e);
    while let Some(e) = cur {
        if let Some(store) = typed_store(e) {
            return Some(store);
        }
        cur = e.source();
    }
    None
}

fn typed_store(e: &(dyn Error + 'static)) -> Option<Option<StoreSize>> {
    if let Some(e) = e.downcast_ref::<BddError>() {
        return bdd_store(e);
    }
    if let Some(e) = e.downcast_ref::<SynthError>() {
        return synth_store(e);
    }
    if let Some(e) = e.downcast_ref::<RepairError>() {
        return repair_store(e);
    }
    if let Some(e) = e.downcast_ref::<RecoveryError>() {
        return recovery_store(e);
    }
    match e.downcast_ref::<RunError>()? {
        RunError::Synth(e) => synth_store(e),
        RunError::Recovery(e) => recovery_store(e),
        _ => None,
    }
}

fn bdd_store(e: &BddError) -> Option<Option<StoreSize>> {
    match e {
        BddError::OutOfMemory(store) => Some(Some(*store)),
        BddError::NoRoomForStore(_) => Some(None),
        _ => None,
    }
}

fn synth_store(e: &SynthError) -> Option<Option<StoreSize>> {
    match e {
        SynthError::Bdd(e) => bdd_store(e),
        e => e.exhausted_store().map(|s| Some(*s)),
    }
}

fn repair_store(e: &RepairError) -> Option<Option<StoreSize>> {
    match e {
        RepairError::Bdd(e) => bdd_store(e),
        RepairError::Synth(e) => synth_store(e),
        _ => None,
    }
}

fn recovery_store(e: &RecoveryError) -> Option<Option<StoreSize>> {
    match e {
        RecoveryError::Repair(e) => repair_store(e),
        RecoveryError::Synth(e) => synth_store(e),
        _ => None,
    }
}

/// What the user can do, starting with the limit that bound.
fn advice(store: &StoreSize) -> String {
    let more = match store.source {
        LimitSource::MaxMemory(_) => "raise --max-memory",
        LimitSource::AddressSpace(_) => "raise the address-space limit (ulimit -v)",
        LimitSource::Cgroup(_) => "raise the container's memory limit (memory.max)",
        LimitSource::MemAvailable(_) | LimitSource::Reservation | LimitSource::Default => {
            "free memory, or run on a machine with more"
        }
        LimitSource::NodeCapacity => "raise the node capacity",
    };
    format!(
        "{more} to give the BDD store more room, make the workspace smaller (fewer regions, objects or inputs), \
         or try another variable order (`mend synth --reorder`, `--order FILE`)"
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use mend_bdd::MemorySize;

    fn store(source: LimitSource) -> StoreSize {
        StoreSize { nodes: 1234, cache_entries: 1024, start_cache_entries: 1024, max_cache_entries: 1024, source }
    }

    #[test]
    fn a_full_store_is_found_through_the_wrappers() {
        let s = store(LimitSource::MaxMemory("2G".parse::<MemorySize>().unwrap()));
        let bdd = BddError::OutOfMemory(s);
        let recovery = RecoveryError::Repair(RepairError::Bdd(bdd.clone()));
        assert_eq!(exhausted_store(&recovery), Some(Some(s)));
        let run = RunError::Synth(SynthError::Bdd(bdd).during("encoding the spec", 12));
        assert_eq!(exhausted_store(&run), Some(Some(s)));
        assert_eq!(exhausted_store(&RepairError::Timeout), None);
        assert_eq!(exhausted_store(&SynthError::Bdd(BddError::NoRoomForStore(1 << 30))), Some(None));
    }

    #[test]
    fn the_message_names_the_limit_the_stage_and_the_way_out() {
        let s = store(LimitSource::AddressSpace(1 << 32));
        let report = library_error(RepairError::Bdd(BddError::OutOfMemory(s)), "searching for new skills");
        let message = report.to_string();
        assert!(
            message.starts_with(
                "out of memory while searching for new skills: the BDD store reached its limit of 1 234 nodes"
            ),
            "{message}"
        );
        assert!(message.contains("ulimit -v"), "{message}");
        let help = report.help().map(|h| h.to_string()).unwrap_or_default();
        assert!(help.starts_with("raise the address-space limit (ulimit -v)"), "{help}");
        let other = library_error(RepairError::Timeout, "repairing");
        assert!(other.help().is_none());
        assert_eq!(other.to_string(), RepairError::Timeout.to_string());
    }
}
