//! Sizing the oxidd node store from the available memory.

/// Bytes one inner node costs in oxidd's index manager: a 16-byte slot plus
/// its unique-table entry and slack for the table's load factor.
pub(crate) const BYTES_PER_NODE: u64 = 32;
/// Bytes per direct-mapped apply cache entry (4 operands, result, lock).
pub(crate) const BYTES_PER_CACHE_ENTRY: u64 = 32;

const MIN_NODES: u64 = 1 << 16;
const MAX_NODES: u64 = 1 << 31;
/// Used when `/proc/meminfo` cannot be read.
const FALLBACK_NODES: u64 = 1 << 24;

/// `MemAvailable` in bytes, if the kernel tells.
pub(crate) fn mem_available_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    parse_mem_available(&text)
}

fn parse_mem_available(meminfo: &str) -> Option<u64> {
    let line = meminfo.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let mut parts = line.split_whitespace().skip(1);
    let value: u64 = parts.next()?.parse().ok()?;
    let factor = match parts.next() {
        Some("kB") | Some("KB") => 1024,
        Some("mB") | Some("MB") => 1024 * 1024,
        None | Some("B") => 1,
        Some(_) => return None,
    };
    value.checked_mul(factor)
}

/// Node capacity for a node store that may use `fraction` of the available
/// memory, after the apply cache has taken its share.
pub(crate) fn node_capacity_from_memory(fraction: f64, apply_cache_entries: usize) -> usize {
    let nodes = match mem_available_bytes() {
        Some(avail) => {
            let fraction = if fraction.is_finite() { fraction.clamp(0.0, 1.0) } else { 0.5 };
            let budget = (avail as f64 * fraction) as u64;
            let cache = (apply_cache_entries as u64).next_power_of_two() * BYTES_PER_CACHE_ENTRY;
            budget.saturating_sub(cache) / BYTES_PER_NODE
        }
        None => FALLBACK_NODES,
    };
    nodes.clamp(MIN_NODES, MAX_NODES) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_meminfo() {
        let text = "MemTotal:       24683612 kB\nMemFree:        23931016 kB\nMemAvailable:   24309508 kB\n";
        assert_eq!(parse_mem_available(text), Some(24309508 * 1024));
        assert_eq!(parse_mem_available("MemTotal: 5 kB\n"), None);
    }

    #[test]
    fn capacity_is_clamped() {
        let n = node_capacity_from_memory(0.5, 1 << 22);
        assert!((MIN_NODES as usize..=MAX_NODES as usize).contains(&n));
        assert_eq!(node_capacity_from_memory(0.0, 1 << 22), MIN_NODES as usize);
    }
}
