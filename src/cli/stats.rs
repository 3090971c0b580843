//! Statistics of batch reports: Wilson intervals for shares, the median with its distribution-free
//! interval from order statistics.

/// Wilson 95 % interval of a proportion k/n (as fractions).
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n, z) = (k as f64, n as f64, 1.96f64);
    let p = k / n;
    let centre = (p + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / (1.0 + z * z / n);
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The median and its distribution-free 95 % interval (order statistics), of unsorted values.
pub fn median_ci(values: &[f64]) -> Option<(f64, f64, f64)> {
    let mut v = values.to_vec();
    let m = median(&mut v)?;
    let n = v.len() as f64;
    let half = 0.98 * n.sqrt();
    let lo = ((n / 2.0 - half).floor().max(1.0) as usize).min(v.len()) - 1;
    let hi = ((n / 2.0 + 1.0 + half).ceil() as usize).clamp(1, v.len()) - 1;
    Some((m, v[lo], v[hi]))
}

/// The median of unsorted values (sorts them).
pub fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}
