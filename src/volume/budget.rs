//! The memory budget of one volume: what the machine has available, lowered
//! by `CABLESPACE_MEMORY_LIMIT`, and allocations that check it first.

use crate::error::{Bytes, Error, Result};

/// Refuse `needed` bytes for a grid of `nodes` nodes when they exceed the
/// memory budget, with the numbers.
pub fn check_memory(nodes: usize, needed: u64) -> Result<()> {
    check_memory_for(nodes, needed, "the volume", VOLUME_FIX)
}

const VOLUME_FIX: &str = "use a coarser grid.spacing or smaller grid bounds";

/// [`check_memory`] for the grid `what` ("the coverage section at z = 5
/// m"), whose size `fix` says how to change.
pub fn check_memory_for(nodes: usize, needed: u64, what: &str, fix: &str) -> Result<()> {
    let budget = memory_budget()?;
    if budget.bytes.is_some_and(|available| needed > available) {
        return Err(Error::GridTooLarge {
            nodes,
            needed: Bytes(needed),
            available: Bytes(budget.bytes.unwrap_or(0)),
            by: budget.source,
            what: what.to_string(),
            fix: fix.to_string(),
        });
    }
    Ok(())
}

/// Allocate `len` zeroed elements, checking the memory budget first.
pub fn allocate_zeroed<T: Default + Clone>(len: usize) -> Result<Vec<T>> {
    let needed = (len as u64).saturating_mul(std::mem::size_of::<T>() as u64);
    check_memory(len, needed)?;
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| {
        let available = memory_budget().ok().and_then(|b| b.bytes).unwrap_or(0);
        Error::GridTooLarge {
            nodes: len,
            needed: Bytes(needed),
            available: Bytes(available),
            by: "is available on this machine",
            what: "the volume".into(),
            fix: VOLUME_FIX.into(),
        }
    })?;
    v.resize(len, T::default());
    Ok(v)
}

/// How much memory one volume may take, and who said so.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MemoryBudget {
    /// Bytes; `None` where unknown.
    pub bytes: Option<u64>,
    pub source: &'static str,
}

/// The kernel's `MemAvailable` (Linux), lowered by `CABLESPACE_MEMORY_LIMIT`
/// when set (bytes, or a number with a K/M/G/T suffix in binary units, e.g.
/// `2G`, `512MiB`, `1.5G`).
pub fn memory_budget() -> Result<MemoryBudget> {
    let kernel = std::fs::read_to_string("/proc/meminfo").ok().and_then(|text| {
        let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
        let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kib * 1024)
    });
    let env = match std::env::var("CABLESPACE_MEMORY_LIMIT") {
        Ok(v) => Some(parse_size(&v).ok_or_else(|| {
            Error::Setting(format!(
                "CABLESPACE_MEMORY_LIMIT=`{v}` is not a size: give bytes, or a number with K, M, G or T (binary units), e.g. 2G"
            ))
        })?),
        Err(_) => None,
    };
    Ok(match (kernel, env) {
        (Some(k), Some(e)) if e < k => MemoryBudget { bytes: Some(e), source: "is allowed by CABLESPACE_MEMORY_LIMIT" },
        (Some(k), _) => MemoryBudget { bytes: Some(k), source: "is available on this machine" },
        (None, Some(e)) => MemoryBudget { bytes: Some(e), source: "is allowed by CABLESPACE_MEMORY_LIMIT" },
        (None, None) => MemoryBudget { bytes: None, source: "is available on this machine" },
    })
}

/// Parse `123`, `64K`, `512MiB`, `2G`, `1.5T` (binary units).
fn parse_size(s: &str) -> Option<u64> {
    let s = s.trim();
    let digits_end = s.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(s.len());
    let (number, unit) = s.split_at(digits_end);
    let value: f64 = number.parse().ok()?;
    let shift = match unit.trim().to_ascii_uppercase().as_str() {
        "" | "B" => 0,
        "K" | "KB" | "KIB" => 10,
        "M" | "MB" | "MIB" => 20,
        "G" | "GB" | "GIB" => 30,
        "T" | "TB" | "TIB" => 40,
        _ => return None,
    };
    let bytes = value * (1u64 << shift) as f64;
    (bytes.is_finite() && bytes >= 0.0 && bytes < u64::MAX as f64).then_some(bytes as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_binary_suffixes() {
        assert_eq!(parse_size("123"), Some(123));
        assert_eq!(parse_size("64K"), Some(64 << 10));
        assert_eq!(parse_size("2g"), Some(2 << 30));
        assert_eq!(parse_size("512MiB"), Some(512 << 20));
        assert_eq!(parse_size("1.5K"), Some(1536));
        for bad in ["x", "", "-1", "1e3", "1Q", "K"] {
            assert_eq!(parse_size(bad), None, "{bad}");
        }
    }
}
