//! Helpers shared by this crate's integration tests.

pub mod lcg;

use lcg::Lcg32;
use perception::histogram::BandHistograms;

/// `jeffrey_match.make_data(n)`: `Lcg32(seed=2)`, the query's 6 × 256 values,
/// then reference 0's bands 0..5, reference 1's, …; each value `u = next_f64()`,
/// `v = 0 if u < 0.2 else u⁴`; every band divided by its sum.
#[allow(dead_code)]
pub fn jeffrey_match_data(n: usize) -> (BandHistograms, Vec<BandHistograms>) {
    let mut rng = Lcg32::new(2);
    let mut image = || {
        let mut values = Vec::with_capacity(6 * 256);
        for _ in 0..6 {
            let band: Vec<f64> = (0..256)
                .map(|_| {
                    let u = rng.next_f64();
                    if u < 0.2 { 0.0 } else { u.powi(4) }
                })
                .collect();
            let sum: f64 = band.iter().sum();
            values.extend(band.iter().map(|v| v / sum));
        }
        BandHistograms::from_values(256, values).expect("6 x 256")
    };
    let query = image();
    let refs = (0..n).map(|_| image()).collect();
    (query, refs)
}
