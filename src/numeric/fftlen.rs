//! FFT lengths that rustfft transforms by its mixed-radix kernels: a length with a large prime
//! factor falls back to Bluestein's algorithm, about three times slower per sample.

/// The smallest 7-smooth integer (2^a 3^b 5^c 7^d) not below `n` (1 for `n` ≤ 1). Such lengths lie
/// within a few per cent of any `n` (the 7-smooth numbers thin out only like (ln n)⁴).
pub fn smooth_len(n: usize) -> usize {
    let mut m = n.max(1);
    loop {
        let mut r = m;
        for p in [2, 3, 5, 7] {
            while r % p == 0 {
                r /= p;
            }
        }
        if r == 1 {
            return m;
        }
        m += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::smooth_len;

    #[test]
    fn smooth_lengths_are_the_least_smooth_bound() {
        // Brute force: every m in [n, smooth_len(n)) has a prime factor above 7.
        let is_smooth = |mut m: usize| {
            for p in [2, 3, 5, 7] {
                while m % p == 0 {
                    m /= p;
                }
            }
            m == 1
        };
        for n in 1..5000 {
            let s = smooth_len(n);
            assert!(s >= n && is_smooth(s));
            assert!((n..s).all(|m| !is_smooth(m)), "{n}");
        }
        assert_eq!(smooth_len(17623), 17640); // 2³·3²·5·7²
        assert_eq!(smooth_len(11), 12);
    }
}
