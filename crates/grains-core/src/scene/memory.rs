//! The memory a scene needs and the memory this process may use (issue 9, B10): a scene whose
//! particles cannot fit is refused before their arrays are allocated, not aborted mid-allocation.

use super::locate::{Ctx, Seg};
use super::SceneError;

/// Bytes one particle costs in a run: its state arrays, the neighbour list and cell grid, the
/// contact histories (six contacts per particle) and the output buffers. Measured as the peak
/// resident set (`/usr/bin/time -v`) of 20-step runs of touching cubic lattices of 100³ and 126³
/// particles, each particle with its six neighbours in contact: 1,286,920 kB and 2,569,896 kB, so
/// (2,569,896 − 1,286,920) × 1024 B / (2,000,376 − 1,000,000) = 1,313 B per particle; rounded up.
pub const BYTES_PER_PARTICLE: u64 = 1_320;

/// Bytes a run needs whatever its size (the program, its threads, file buffers).
pub const BASE_BYTES: u64 = 64 << 20;

/// Estimated peak memory of a run of `n` particles, bytes.
pub fn estimate(n: u64) -> u64 {
    BASE_BYTES.saturating_add(n.saturating_mul(BYTES_PER_PARTICLE))
}

/// A number from a `Key: value kB` line of a /proc file, in bytes.
fn proc_kb(text: &str, key: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(key))?;
    let kb: u64 = line[key.len()..].trim_start_matches(':').split_whitespace().next()?.parse().ok()?;
    Some(kb.saturating_mul(1024))
}

/// The memory this process may still take, bytes, and where that limit comes from: the least of
/// the kernel's MemAvailable, the cgroup's memory.max less its use, and the address-space limit
/// (`ulimit -v`) less the address space already mapped. `None` when none can be read.
pub fn available() -> Option<(u64, &'static str)> {
    let mut best: Option<(u64, &'static str)> = None;
    let mut take = |v: Option<u64>, what: &'static str| {
        if let Some(v) = v {
            if best.is_none_or(|(b, _)| v < b) {
                best = Some((v, what));
            }
        }
    };
    let read = |p: &str| std::fs::read_to_string(p).ok();
    take(read("/proc/meminfo").and_then(|t| proc_kb(&t, "MemAvailable")), "the memory available (MemAvailable)");
    // cgroup v2: this process's group is the `0::/path` line of /proc/self/cgroup.
    let group = read("/proc/self/cgroup")
        .and_then(|t| t.lines().find_map(|l| l.strip_prefix("0::").map(str::to_string)))
        .unwrap_or_default();
    for dir in [format!("/sys/fs/cgroup{}", group.trim_end_matches('/')), "/sys/fs/cgroup".to_string()] {
        let max = read(&format!("{dir}/memory.max")).and_then(|t| t.trim().parse::<u64>().ok());
        if let Some(max) = max {
            let used = read(&format!("{dir}/memory.current")).and_then(|t| t.trim().parse::<u64>().ok()).unwrap_or(0);
            take(Some(max.saturating_sub(used)), "the cgroup's memory limit (memory.max)");
            break;
        }
    }
    // cgroup v1.
    let v1 = read("/sys/fs/cgroup/memory/memory.limit_in_bytes").and_then(|t| t.trim().parse::<u64>().ok());
    if let Some(max) = v1.filter(|&m| m < 1 << 60) {
        let used =
            read("/sys/fs/cgroup/memory/memory.usage_in_bytes").and_then(|t| t.trim().parse::<u64>().ok()).unwrap_or(0);
        take(Some(max.saturating_sub(used)), "the cgroup's memory limit (memory.limit_in_bytes)");
    }
    // RLIMIT_AS: "Max address space  <soft>  <hard>  bytes" in /proc/self/limits.
    let soft = read("/proc/self/limits").and_then(|t| {
        t.lines()
            .find(|l| l.starts_with("Max address space"))
            .and_then(|l| l["Max address space".len()..].split_whitespace().next().and_then(|s| s.parse::<u64>().ok()))
    });
    if let Some(soft) = soft {
        let mapped = read("/proc/self/status").and_then(|t| proc_kb(&t, "VmSize")).unwrap_or(0);
        take(Some(soft.saturating_sub(mapped)), "the address-space limit (ulimit -v)");
    }
    best
}

fn gb(bytes: u64) -> String {
    format!("{:.2} GB", bytes as f64 / 1e9)
}

/// Refuse, at key `path`, a scene of `n` particles whose estimated memory exceeds what this
/// process may use.
pub(crate) fn check(ctx: &Ctx, path: &[Seg], n: u64) -> Result<(), SceneError> {
    if !ctx.memory_check {
        return Ok(());
    }
    let need = estimate(n);
    let Some((have, what)) = available() else { return Ok(()) };
    if need <= have {
        return Ok(());
    }
    Err(ctx.err(
        path,
        format!(
            "the scene needs {n} particles, about {} of memory ({BYTES_PER_PARTICLE} bytes per particle + {} \
             for the program), but grains may use only {} here, set by {what}: use fewer particles or run \
             it on a larger machine",
            gb(need),
            gb(BASE_BYTES),
            gb(have)
        ),
    ))
}
