//! The bound check of a value against its XML range: what the FMI layer applies when a value is
//! set, and what the generated `Parameters::check_bounds` applies to a parameter set built in
//! plain Rust (one message for both).

/// `x` is finite and within [min, max] (a bound that is None is open).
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

#[cfg(test)]
mod tests {
    use super::within_bounds;

    #[test]
    fn bounds_are_inclusive_and_the_message_names_the_value() {
        assert!(within_bounds("x", 1.0, Some(1.0), Some(2.0)).is_ok());
        assert!(within_bounds("x", 2.0, Some(1.0), Some(2.0)).is_ok());
        assert!(within_bounds("x", 5.0, None, None).is_ok());
        assert_eq!(within_bounds("x", 0.5, Some(1.0), None).unwrap_err(), "x = 0.5 is outside its range [1, inf]");
        assert_eq!(within_bounds("x", 3.0, None, Some(2.0)).unwrap_err(), "x = 3 is outside its range [-inf, 2]");
        assert!(within_bounds("x", f64::NAN, None, None).unwrap_err().contains("not a finite number"));
    }
}
