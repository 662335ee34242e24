//! Memory sizes as users write them (`2G`, `512M`, `1.5GiB`).

use std::fmt;
use std::str::FromStr;

const KIB: u64 = 1 << 10;
const MIB: u64 = 1 << 20;
const GIB: u64 = 1 << 30;
const TIB: u64 = 1 << 40;

/// The smallest size accepted: below it not even a tiny spec's store fits.
pub const MIN_MEMORY_SIZE: u64 = MIB;
/// The largest size accepted (1 PiB): more is a typo, not a machine.
pub const MAX_MEMORY_SIZE: u64 = 1 << 50;

/// A number of bytes, parsed from `2G`, `512M`, `1.5GiB`, `4000000K` or a
/// plain byte count. Units are powers of 1024 (`K`, `M`, `G`, `T`, with or
/// without `B` / `iB`), case-insensitive. The value must lie in
/// [`MIN_MEMORY_SIZE`]`..=`[`MAX_MEMORY_SIZE`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct MemorySize(u64);

/// Why a memory size was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MemorySizeError {
    /// Not a number with an optional unit.
    #[error("`{0}` is not a memory size: expected a number with an optional unit K, M, G or T (powers of 1024), e.g. 2G or 512M")]
    Malformed(String),
    /// A number, but too small or too large.
    #[error("`{text}` is out of range: a memory size must be between 1M and 1024T (it is {bytes} bytes)")]
    OutOfRange {
        /// what was given
        text: String,
        /// its value in bytes (saturated)
        bytes: u64,
    },
}

impl MemorySize {
    /// A size of `bytes` bytes, if in range.
    pub fn from_bytes(bytes: u64) -> Result<Self, MemorySizeError> {
        if (MIN_MEMORY_SIZE..=MAX_MEMORY_SIZE).contains(&bytes) {
            Ok(MemorySize(bytes))
        } else {
            Err(MemorySizeError::OutOfRange { text: bytes.to_string(), bytes })
        }
    }

    /// The size in bytes.
    pub fn bytes(self) -> u64 {
        self.0
    }
}

fn unit_factor(unit: &str) -> Option<u64> {
    let u = unit.trim().to_ascii_lowercase();
    let u = u.strip_suffix("ib").or_else(|| u.strip_suffix('b')).unwrap_or(&u);
    match u {
        "" => Some(1),
        "k" => Some(KIB),
        "m" => Some(MIB),
        "g" => Some(GIB),
        "t" => Some(TIB),
        _ => None,
    }
}

impl FromStr for MemorySize {
    type Err = MemorySizeError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let malformed = || MemorySizeError::Malformed(text.to_string());
        let t = text.trim();
        let split = t.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(t.len());
        let (number, unit) = t.split_at(split);
        // `f64::from_str` alone would accept `inf`, `NaN` and exponents.
        if number.is_empty() || number.starts_with('.') || number.matches('.').count() > 1 {
            return Err(malformed());
        }
        let value: f64 = number.parse().map_err(|_| malformed())?;
        let factor = unit_factor(unit).ok_or_else(malformed)?;
        let bytes = value * factor as f64;
        if !bytes.is_finite() {
            return Err(malformed());
        }
        // `as` saturates, so a huge value lands above the maximum.
        let bytes = bytes.round() as u64;
        if !(MIN_MEMORY_SIZE..=MAX_MEMORY_SIZE).contains(&bytes) {
            return Err(MemorySizeError::OutOfRange { text: text.to_string(), bytes });
        }
        Ok(MemorySize(bytes))
    }
}

/// The shortest exact form: `2G`, `1536M`, `123456` (bytes).
impl fmt::Display for MemorySize {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (unit, factor) in [("T", TIB), ("G", GIB), ("M", MIB), ("K", KIB)] {
            if self.0.is_multiple_of(factor) {
                return write!(f, "{}{unit}", self.0 / factor);
            }
        }
        write!(f, "{}", self.0)
    }
}

/// `bytes` for people: `1.9 GiB`, `512.0 MiB`, `900 B`.
pub fn human_bytes(bytes: u64) -> String {
    for (unit, factor) in [("TiB", TIB), ("GiB", GIB), ("MiB", MIB), ("KiB", KIB)] {
        if bytes >= factor {
            return format!("{:.1} {unit}", bytes as f64 / factor as f64);
        }
    }
    format!("{bytes} B")
}

/// `n` with thin groups of three digits: `12 345 678`.
pub fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<u64, MemorySizeError> {
        s.parse::<MemorySize>().map(MemorySize::bytes)
    }

    #[test]
    fn units_are_powers_of_1024() {
        assert_eq!(parse("2G"), Ok(2 * GIB));
        assert_eq!(parse("2g"), Ok(2 * GIB));
        assert_eq!(parse("2GiB"), Ok(2 * GIB));
        assert_eq!(parse("2GB"), Ok(2 * GIB));
        assert_eq!(parse("512M"), Ok(512 * MIB));
        assert_eq!(parse("1.5G"), Ok(3 * GIB / 2));
        assert_eq!(parse("4000000K"), Ok(4_000_000 * KIB));
        assert_eq!(parse("1T"), Ok(TIB));
        assert_eq!(parse("1048576"), Ok(MIB));
        assert_eq!(parse(" 64 M "), Ok(64 * MIB));
    }

    #[test]
    fn bad_sizes_are_refused_with_a_reason() {
        for bad in ["", "G", "2X", "two", "-1G", "1e9", "inf", "NaN", "1..5G", ".5G", "2 G B", "0x10M"] {
            assert!(matches!(parse(bad), Err(MemorySizeError::Malformed(_))), "{bad}: {:?}", parse(bad));
        }
        for out in ["0", "1K", "1023K", "2000T", "99999999999999999999999G"] {
            assert!(matches!(parse(out), Err(MemorySizeError::OutOfRange { .. })), "{out}: {:?}", parse(out));
        }
        let msg = parse("2X").unwrap_err().to_string();
        assert!(msg.contains("`2X`") && msg.contains("e.g. 2G"), "{msg}");
        assert!(MemorySize::from_bytes(0).is_err());
        assert_eq!(MemorySize::from_bytes(MIB).map(MemorySize::bytes), Ok(MIB));
    }

    #[test]
    fn display_is_exact_and_short() {
        let show = |s: &str| s.parse::<MemorySize>().unwrap().to_string();
        assert_eq!(show("2G"), "2G");
        assert_eq!(show("2048M"), "2G");
        assert_eq!(show("1.5G"), "1536M");
        assert_eq!(show("1048577"), "1048577");
        assert_eq!(human_bytes(2 * GIB - 100 * MIB), "1.9 GiB");
        assert_eq!(human_bytes(900), "900 B");
        assert_eq!(grouped(12_345_678), "12 345 678");
        assert_eq!(grouped(345), "345");
        assert_eq!(grouped(1000), "1 000");
    }
}
