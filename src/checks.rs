//! Value checks shared by the models' plain-Rust parameter validation. (The FMI layer already
//! checks every value against its XML bounds; these hold for plain-Rust use too, and name the
//! parameter the way the FMU does.)

/// Every value must be finite and > 0.
pub fn positive(values: &[(&str, f64)]) -> Result<(), String> {
    check(values, |v| v > 0.0, "> 0")
}

/// Every value must be finite and >= 0.
pub fn non_negative(values: &[(&str, f64)]) -> Result<(), String> {
    check(values, |v| v >= 0.0, ">= 0")
}

/// Every value must be finite.
pub fn finite(values: &[(&str, f64)]) -> Result<(), String> {
    check(values, |_| true, "")
}

fn check(values: &[(&str, f64)], ok: impl Fn(f64) -> bool, bound: &str) -> Result<(), String> {
    match values.iter().find(|(_, v)| !(v.is_finite() && ok(*v))) {
        Some((name, v)) if bound.is_empty() => Err(format!("{name} must be finite (is {v})")),
        Some((name, v)) => Err(format!("{name} must be a finite number {bound} (is {v})")),
        None => Ok(()),
    }
}

/// `x` is finite and within [min, max] (a bound that is None is open). The message is the one
/// the FMI layer gives for a value set outside its XML range.
pub fn within_bounds(name: &str, x: f64, min: Option<f64>, max: Option<f64>) -> Result<(), String> {
    if !x.is_finite() {
        return Err(format!("{name} = {x} is not a finite number"));
    }
    if min.is_some_and(|lo| x < lo) || max.is_some_and(|hi| x > hi) {
        let bound = |b: Option<f64>, open: &str| b.map(|x| x.to_string()).unwrap_or_else(|| open.to_owned());
        return Err(format!("{name} = {x} is outside its range [{}, {}]", bound(min, "-inf"), bound(max, "inf")));
    }
    Ok(())
}
