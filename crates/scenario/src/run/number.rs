//! How numbers are written into the CSV files.

/// Formats an `f64` for a CSV field: the shortest digits that read back to the same value
/// (full precision, deterministic), in plain decimals for magnitudes in `[1e-4, 1e15)` and
/// in scientific notation otherwise (`4.620825e-18`, not eighteen zeros first); NaN as an
/// empty field ("not applicable"), infinities as `inf` and `-inf`.
pub fn csv_number(v: f64) -> String {
    let a = v.abs();
    if v.is_nan() {
        String::new()
    } else if a == 0.0 || a.is_infinite() || (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::csv_number;

    #[test]
    fn small_and_large_values_use_an_exponent() {
        assert_eq!(csv_number(4.620825e-18), "4.620825e-18");
        assert_eq!(csv_number(-1.5e-9), "-1.5e-9");
        assert_eq!(csv_number(2e20), "2e20");
        assert_eq!(csv_number(0.00025000000000000006), "0.00025000000000000006");
        assert_eq!(csv_number(589.754829), "589.754829");
        assert_eq!(csv_number(0.0), "0");
        assert_eq!(csv_number(-0.0), "-0");
        assert_eq!(csv_number(f64::NAN), "");
        assert_eq!(csv_number(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn every_value_reads_back_exactly() {
        // A deterministic spread of bit patterns over the whole finite range.
        let mut bits: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..20_000 {
            bits = bits
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let v = f64::from_bits(bits);
            if !v.is_finite() {
                continue;
            }
            let s = csv_number(v);
            let back: f64 = s.parse().unwrap_or_else(|e| panic!("{s}: {e}"));
            assert_eq!(back.to_bits(), v.to_bits(), "{v:e} written as {s}");
        }
    }
}
