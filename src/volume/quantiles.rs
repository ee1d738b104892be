//! Quantiles of a volume's voxels by counting, without a sorted copy of
//! them (a copy would double what a large volume costs).

/// The quantiles `qs` (each 0..1) of the values `values` yields (each time
/// it is called, the same ones): the value at rank round((n - 1) q) of
/// them sorted, as a sorted copy would give it, NaN where there are none.
/// Found by counting, without a copy: one pass counts the values by the
/// high 16 bits of their order key, one more counts, within the bins that
/// hold the ranks sought, the low 16 bits.
pub fn quantiles<I: Iterator<Item = f32>>(values: impl Fn() -> I, qs: &[f64]) -> Vec<f32> {
    // The bits of a float as an integer in the order of f32::total_cmp.
    let key = |x: f32| {
        let b = x.to_bits();
        if b >> 31 == 1 {
            !b
        } else {
            b | 1 << 31
        }
    };
    let value = |k: u32| f32::from_bits(if k >> 31 == 1 { k & !(1 << 31) } else { !k });
    // The bin of a count histogram holding `rank`, and the rank within it.
    let find = |counts: &[u64], mut rank: u64| {
        for (bin, &n) in counts.iter().enumerate() {
            if rank < n {
                return (bin as u32, rank);
            }
            rank -= n;
        }
        unreachable!("a rank below the count")
    };
    let mut high = vec![0u64; 1 << 16];
    for v in values() {
        high[(key(v) >> 16) as usize] += 1;
    }
    let n: u64 = high.iter().sum();
    if n == 0 {
        return vec![f32::NAN; qs.len()];
    }
    let wanted: Vec<(u32, u64)> =
        qs.iter().map(|q| find(&high, ((n - 1) as f64 * q.clamp(0.0, 1.0)).round() as u64)).collect();
    let mut bins: Vec<u32> = wanted.iter().map(|w| w.0).collect();
    bins.sort_unstable();
    bins.dedup();
    let mut low = vec![vec![0u64; 1 << 16]; bins.len()];
    for v in values() {
        let k = key(v);
        if let Some(b) = bins.iter().position(|&bin| bin == k >> 16) {
            low[b][(k & 0xffff) as usize] += 1;
        }
    }
    wanted
        .iter()
        .map(|&(bin, rank)| {
            let b = bins.iter().position(|&x| x == bin).expect("a bin counted");
            value(bin << 16 | find(&low[b], rank).0)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values of both signs, both zeros, repeats and extremes, scrambled:
    /// each quantile is the one a sorted copy gives.
    #[test]
    fn quantiles_are_those_of_a_sorted_copy() {
        let mut values: Vec<f32> =
            (0..20_000u32).map(|i| (i.wrapping_mul(2_654_435_761) % 3001) as f32 * 0.37 - 500.0).collect();
        values.extend([0.0, -0.0, 1e-40, -1e-40, f32::MAX, f32::MIN, 3.0, 3.0, 3.0]);
        let qs = [0.0, 0.02, 0.25, 0.5, 0.98, 1.0];
        for n in [1, 2, 7, 1000, values.len()] {
            let mut some = values[..n].to_vec();
            some.sort_unstable_by(f32::total_cmp);
            let want: Vec<f32> = qs.iter().map(|q| some[((n - 1) as f64 * q).round() as usize]).collect();
            let got = quantiles(|| values[..n].iter().copied(), &qs);
            assert_eq!(
                got.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                want.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                "{n} values"
            );
        }
        assert!(quantiles(std::iter::empty, &[0.5])[0].is_nan());
    }
}
