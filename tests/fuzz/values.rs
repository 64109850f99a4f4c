//! Random values for the variables of a model description: near the start value, anywhere in
//! the bounds, or bad (out of bounds, non-finite).

use super::*;

/// A value for `v`: mostly near its start value, sometimes anywhere in its bounds, sometimes bad.
pub fn random_real(rng: &mut Rng, v: &Variable, bad: bool) -> f64 {
    if bad {
        let mut candidates = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        candidates.extend(v.min.map(|lo| lo - 1.0 - 1e-3 * lo.abs()));
        candidates.extend(v.max.map(|hi| hi + 1.0 + 1e-3 * hi.abs()));
        return *rng.pick(&candidates);
    }
    let start = match v.start {
        dct_fmu::fmi2::description::Start::Real(x) => x,
        _ => 0.0,
    };
    let (lo, hi) = (v.min.unwrap_or(f64::MIN), v.max.unwrap_or(f64::MAX));
    let x = if rng.chance(0.7) || v.min.is_none() || v.max.is_none() {
        start * (0.8 + 0.4 * rng.unit()) + if start == 0.0 { rng.unit() * hi.clamp(0.0, 1.0) } else { 0.0 }
    } else {
        lo + (hi - lo) * rng.unit()
    };
    x.clamp(lo, hi)
}

pub fn random_integer(rng: &mut Rng, v: &Variable, bad: bool) -> i32 {
    if bad {
        let mut candidates = Vec::new();
        candidates.extend(v.min.filter(|m| *m > f64::from(i32::MIN)).map(|m| m as i32 - 1));
        candidates.extend(v.max.filter(|m| *m < f64::from(i32::MAX)).map(|m| m as i32 + 1));
        if candidates.is_empty() {
            return random_integer(rng, v, false);
        }
        return *rng.pick(&candidates);
    }
    if !v.enumeration_values.is_empty() {
        return *rng.pick(v.enumeration_values);
    }
    let (lo, hi) = (v.min.unwrap_or(0.0) as i64, v.max.unwrap_or(10.0) as i64);
    (lo + (rng.next() % (hi - lo + 1) as u64) as i64) as i32
}
