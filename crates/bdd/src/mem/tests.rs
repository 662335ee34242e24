use super::probe::{CgroupMemory, Probe};
use super::*;

const MIB: u64 = 1 << 20;
const GIB: u64 = 1 << 30;

fn request(max_memory: Option<&str>) -> Request {
    Request {
        node_capacity: None,
        max_memory: max_memory.map(|m| m.parse().expect("a size")),
        memory_fraction: 0.5,
        cache_entries: 1 << 22,
    }
}

fn roomy() -> Probe {
    Probe {
        mem_available: Some(24 * GIB),
        address_space_limit: None,
        vm_size: Some(40 * MIB),
        vm_rss: Some(10 * MIB),
        cgroup: None,
    }
}

#[test]
fn half_the_available_memory_without_other_limits() {
    let s = size_for(&request(None), &roomy());
    assert_eq!(s.source, LimitSource::MemAvailable(24 * GIB));
    assert_eq!(s.cache_entries, 1 << 22);
    // The cache may grow to an eighth of the 12 GiB: 2^26 entries of 24
    // bytes, kept free of nodes from the start.
    assert_eq!(s.max_cache_entries, 1 << 26);
    // It starts small, and its first growth goes to the 2^22 asked for.
    assert_eq!(s.start_cache_entries, 1 << 18);
    assert_eq!(s.nodes as u64, (12 * GIB - (1 << 26) * BYTES_PER_CACHE_ENTRY) / BYTES_PER_NODE);
}

#[test]
fn the_cache_may_grow_to_its_share_and_no_further() {
    for limit in ["64M", "256M", "1G", "2G", "16G"] {
        let s = size_for(&request(Some(limit)), &roomy());
        let budget = s.nodes as u64 * BYTES_PER_NODE + s.max_cache_entries as u64 * BYTES_PER_CACHE_ENTRY;
        assert!(s.max_cache_entries.is_power_of_two() && s.max_cache_entries >= s.cache_entries, "{s:?}");
        assert!(s.max_cache_entries as u64 * BYTES_PER_CACHE_ENTRY <= budget / CACHE_SHARE + 1, "{limit}: {s:?}");
        assert!(budget <= limit.parse::<MemorySize>().unwrap().bytes(), "{limit}: {s:?}");
        assert!(s.max_cache_entries as u64 <= MAX_CACHE_ENTRIES);
    }
    // A fixed capacity has no budget to grow in.
    let fixed = size_for(&Request { node_capacity: Some(1 << 20), ..request(None) }, &roomy());
    assert_eq!(fixed.max_cache_entries, fixed.cache_entries);
    assert_eq!(fixed.start_cache_entries, fixed.cache_entries);
}

#[test]
fn the_tightest_limit_wins_and_is_named() {
    let mut p = roomy();
    p.address_space_limit = Some(4_000_000 * 1024);
    let s = size_for(&request(None), &p);
    assert!(matches!(s.source, LimitSource::AddressSpace(_)), "{s}");
    // The store, its unique tables, the worker's stack and what is mapped
    // already fit below the limit, with room for the rest of the process.
    assert!(s.bytes() + s.cache_entries as u64 * BYTES_PER_CACHE_ENTRY + GIB + 40 * MIB < 4_000_000 * 1024, "{s}");
    assert!(s.bytes() > GIB, "{s}");

    p.cgroup = Some(CgroupMemory { limit: 2 * GIB, working_set: 200 * MIB });
    let s = size_for(&request(None), &p);
    assert_eq!(s.source, LimitSource::Cgroup(2 * GIB));
    assert!(s.bytes() <= 900 * MIB, "half of the cgroup's free 1.8 GiB: {s}");

    let s = size_for(&request(Some("256M")), &p);
    assert_eq!(s.source, LimitSource::MaxMemory("256M".parse().unwrap()));
    assert!(s.bytes() + s.cache_entries as u64 * BYTES_PER_CACHE_ENTRY <= 256 * MIB - 10 * MIB, "{s}");
    assert!(s.bytes() >= 150 * MIB, "{s}");
}

#[test]
fn the_apply_cache_shrinks_to_fit_a_small_budget() {
    let s = size_for(&request(Some("64M")), &roomy());
    assert!(s.cache_entries < 1 << 22 && s.cache_entries.is_power_of_two(), "{s:?}");
    assert!(s.cache_entries as u64 * BYTES_PER_CACHE_ENTRY <= 64 * MIB / CACHE_SHARE);
}

#[test]
fn a_fixed_capacity_is_kept_and_nothing_read_gives_the_default() {
    let fixed = Request { node_capacity: Some(12345), ..request(Some("2G")) };
    let s = size_for(&fixed, &roomy());
    assert_eq!((s.nodes, s.source), (12345, LimitSource::NodeCapacity));
    let s = size_for(&request(None), &Probe::default());
    assert_eq!((s.nodes as u64, s.source), (FALLBACK_NODES, LimitSource::Default));
}

#[test]
fn an_exhausted_limit_still_gives_the_smallest_store() {
    let mut p = roomy();
    p.address_space_limit = Some(100 * MIB);
    let s = size_for(&request(None), &p);
    assert_eq!(s.nodes as u64, MIN_NODES);
    assert_eq!(s.cache_entries as u64, MIN_CACHE_ENTRIES);
    let bad_fraction = Request { memory_fraction: f64::NAN, ..request(None) };
    assert_eq!(size_for(&bad_fraction, &roomy()).nodes, size_for(&request(None), &roomy()).nodes);
}

#[test]
fn sizes_read_like_the_diagnostic() {
    let s = StoreSize {
        nodes: 12_345_678,
        cache_entries: 1 << 16,
        start_cache_entries: 1 << 16,
        max_cache_entries: 1 << 16,
        source: LimitSource::MaxMemory("2G".parse().unwrap()),
    };
    assert_eq!(s.to_string(), "12 345 678 nodes (565.1 MiB, from --max-memory 2G)");
    assert_eq!(
        LimitSource::AddressSpace(4_000_000 * 1024).to_string(),
        "the address-space limit (ulimit -v) of 3.8 GiB"
    );
}

#[test]
fn this_system_gives_a_store_that_can_be_reserved() {
    let s = store_size(&request(None)).expect("a store");
    assert!(s.nodes as u64 >= MIN_NODES && s.nodes as u64 <= MAX_NODES);
    assert!(can_reserve(s.reserved_bytes()));
    assert!(!can_reserve(u64::MAX / 2));
}
