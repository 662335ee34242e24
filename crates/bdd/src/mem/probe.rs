//! What the system says about memory: `/proc/meminfo`, `/proc/self/status`,
//! the address-space limit and the cgroup's limit. Each reader has a pure
//! parser so tests can feed it fake file contents.

use std::path::{Path, PathBuf};

/// A memory limit of the process's cgroup and what the cgroup uses now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct CgroupMemory {
    /// `memory.max` (v2) or `memory.limit_in_bytes` (v1)
    pub limit: u64,
    /// usage minus the inactive file cache the kernel would reclaim first
    pub working_set: u64,
}

/// Everything the sizing rule reads from the system, as plain numbers.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Probe {
    /// `MemAvailable`
    pub mem_available: Option<u64>,
    /// the soft `RLIMIT_AS`; `None` when unlimited
    pub address_space_limit: Option<u64>,
    /// `VmSize`: address space mapped now
    pub vm_size: Option<u64>,
    /// `VmRSS`: memory resident now
    pub vm_rss: Option<u64>,
    /// the tightest memory limit of the cgroup and its ancestors
    pub cgroup: Option<CgroupMemory>,
}

impl Probe {
    /// Reads the running system.
    pub fn read() -> Probe {
        let status = read("/proc/self/status");
        Probe {
            mem_available: read("/proc/meminfo").and_then(|t| kib_field(&t, "MemAvailable:")),
            address_space_limit: address_space_limit(),
            vm_size: status.as_deref().and_then(|t| kib_field(t, "VmSize:")),
            vm_rss: status.as_deref().and_then(|t| kib_field(t, "VmRSS:")),
            cgroup: cgroup_memory(&|p: &Path| std::fs::read_to_string(p).ok(), Path::new("/sys/fs/cgroup")),
        }
    }
}

fn read(path: &str) -> Option<String> {
    std::fs::read_to_string(path).ok()
}

/// A `Name:   123 kB` line of `/proc/meminfo` or `/proc/self/status`, in bytes.
pub(crate) fn kib_field(text: &str, name: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(name))?;
    let mut parts = line[name.len()..].split_whitespace();
    let value: u64 = parts.next()?.parse().ok()?;
    let factor = match parts.next() {
        Some("kB") | Some("KB") => 1024,
        Some("mB") | Some("MB") => 1024 * 1024,
        None | Some("B") => 1,
        Some(_) => return None,
    };
    value.checked_mul(factor)
}

/// The soft address-space limit (`ulimit -v`), `None` if unlimited.
fn address_space_limit() -> Option<u64> {
    let mut lim = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
    // SAFETY: getrlimit only writes the struct it is given, which lives on
    // this stack frame for the whole call.
    let rc = unsafe { libc::getrlimit(libc::RLIMIT_AS, &mut lim) };
    if rc != 0 || lim.rlim_cur == libc::RLIM_INFINITY {
        return None;
    }
    Some(lim.rlim_cur)
}

/// A cgroup limit file: a byte count, or `max` (v2) / a value near
/// `i64::MAX` (v1's "unlimited", rounded to the page size) for none.
pub(crate) fn parse_limit(text: &str) -> Option<u64> {
    let t = text.trim();
    if t == "max" {
        return None;
    }
    let v: u64 = t.parse().ok()?;
    (v < (1u64 << 62)).then_some(v)
}

/// One `name value` line of `memory.stat`.
fn stat_field(text: &str, name: &str) -> Option<u64> {
    text.lines().find_map(|l| {
        let mut parts = l.split_whitespace();
        (parts.next()? == name).then(|| parts.next()?.parse().ok())?
    })
}

/// The cgroup paths of the memory controller in `/proc/self/cgroup`:
/// v2's `0::/path` and v1's `N:...memory...:/path`.
pub(crate) fn cgroup_paths(proc_self_cgroup: &str) -> (Option<String>, Option<String>) {
    let (mut v2, mut v1) = (None, None);
    for line in proc_self_cgroup.lines() {
        let mut parts = line.splitn(3, ':');
        let (Some(id), Some(controllers), Some(path)) = (parts.next(), parts.next(), parts.next()) else {
            continue;
        };
        if id == "0" && controllers.is_empty() {
            v2 = Some(path.to_string());
        } else if controllers.split(',').any(|c| c == "memory") {
            v1 = Some(path.to_string());
        }
    }
    (v2, v1)
}

/// The folders from `dir` (under `mount`) up to `mount` itself: a parent's
/// limit binds its children too.
fn ancestors(mount: &Path, path: &str) -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    let mut p = PathBuf::from(path.trim_start_matches('/'));
    loop {
        dirs.push(mount.join(&p));
        if !p.pop() {
            break;
        }
    }
    if dirs.last().map(PathBuf::as_path) != Some(mount) {
        dirs.push(mount.to_path_buf());
    }
    dirs
}

/// The tightest cgroup memory limit of this process (v2 first, then v1),
/// read through `read` below the cgroup mount `root`.
pub(crate) fn cgroup_memory(read: &dyn Fn(&Path) -> Option<String>, root: &Path) -> Option<CgroupMemory> {
    let (v2, v1) = cgroup_paths(&read(Path::new("/proc/self/cgroup")).unwrap_or_default());
    let layouts: [(Option<String>, PathBuf, &str, &str, &str); 3] = [
        (v2.clone(), root.to_path_buf(), "memory.max", "memory.current", "inactive_file"),
        (v2, root.join("unified"), "memory.max", "memory.current", "inactive_file"),
        (v1, root.join("memory"), "memory.limit_in_bytes", "memory.usage_in_bytes", "total_inactive_file"),
    ];
    layouts
        .iter()
        .filter_map(|(path, mount, max, current, inactive)| {
            let path = path.as_deref().unwrap_or("/");
            ancestors(mount, path)
                .iter()
                .filter_map(|dir| {
                    let limit = parse_limit(&read(&dir.join(max))?)?;
                    let usage = read(&dir.join(current)).and_then(|t| t.trim().parse::<u64>().ok()).unwrap_or(0);
                    let cache = read(&dir.join("memory.stat")).and_then(|t| stat_field(&t, inactive)).unwrap_or(0);
                    Some(CgroupMemory { limit, working_set: usage.saturating_sub(cache) })
                })
                .min_by_key(|c| c.limit.saturating_sub(c.working_set))
        })
        .min_by_key(|c| c.limit.saturating_sub(c.working_set))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    #[test]
    fn proc_fields_in_bytes() {
        let meminfo = "MemTotal:       24683612 kB\nMemFree:        23931016 kB\nMemAvailable:   24309508 kB\n";
        assert_eq!(kib_field(meminfo, "MemAvailable:"), Some(24309508 * 1024));
        assert_eq!(kib_field("MemTotal: 5 kB\n", "MemAvailable:"), None);
        let status = "Name:\tmend\nVmPeak:\t  100 kB\nVmSize:\t   5992 kB\nVmRSS:\t    2048 kB\n";
        assert_eq!(kib_field(status, "VmSize:"), Some(5992 * 1024));
        assert_eq!(kib_field(status, "VmRSS:"), Some(2048 * 1024));
        assert_eq!(kib_field("VmSize: lots\n", "VmSize:"), None);
    }

    #[test]
    fn cgroup_limit_files() {
        assert_eq!(parse_limit("max\n"), None);
        assert_eq!(parse_limit("2147483648\n"), Some(1 << 31));
        assert_eq!(parse_limit("9223372036854771712\n"), None, "v1 unlimited");
        assert_eq!(parse_limit("garbage"), None);
        let (v2, v1) = cgroup_paths("12:memory:/docker/abc\n11:cpu,cpuacct:/docker/abc\n0::/user.slice/x\n");
        assert_eq!(v2.as_deref(), Some("/user.slice/x"));
        assert_eq!(v1.as_deref(), Some("/docker/abc"));
    }

    fn fake(files: &[(&str, &str)]) -> impl Fn(&Path) -> Option<String> {
        let map: HashMap<PathBuf, String> = files.iter().map(|(p, t)| (PathBuf::from(p), t.to_string())).collect();
        move |p: &Path| map.get(p).cloned()
    }

    #[test]
    fn cgroup_v2_limit_with_reclaimable_cache_left_out() {
        let read = fake(&[
            ("/proc/self/cgroup", "0::/app\n"),
            ("/cg/app/memory.max", "4294967296\n"),
            ("/cg/app/memory.current", "1073741824\n"),
            ("/cg/app/memory.stat", "anon 100\ninactive_file 536870912\nactive_file 5\n"),
            ("/cg/memory.max", "max\n"),
        ]);
        let c = cgroup_memory(&read, Path::new("/cg")).expect("a limit");
        assert_eq!(c, CgroupMemory { limit: 4 << 30, working_set: 512 << 20 });
    }

    #[test]
    fn cgroup_parent_limit_binds_and_v1_is_read() {
        // The child has no limit of its own; its parent's 1 GiB applies.
        let read = fake(&[
            ("/proc/self/cgroup", "4:memory:/a/b\n0::/\n"),
            ("/cg/memory/a/b/memory.limit_in_bytes", "9223372036854771712\n"),
            ("/cg/memory/a/memory.limit_in_bytes", "1073741824\n"),
            ("/cg/memory/a/memory.usage_in_bytes", "104857600\n"),
        ]);
        let c = cgroup_memory(&read, Path::new("/cg")).expect("a limit");
        assert_eq!(c, CgroupMemory { limit: 1 << 30, working_set: 100 << 20 });
        // In a cgroup namespace the process's own cgroup is the mount root.
        let read = fake(&[("/proc/self/cgroup", "0::/\n"), ("/cg/memory.max", "536870912\n")]);
        assert_eq!(cgroup_memory(&read, Path::new("/cg")).map(|c| c.limit), Some(512 << 20));
        let none = fake(&[("/proc/self/cgroup", "0::/\n"), ("/cg/memory.max", "max\n")]);
        assert_eq!(cgroup_memory(&none, Path::new("/cg")), None);
        assert_eq!(cgroup_memory(&fake(&[]), Path::new("/cg")), None);
    }
}
