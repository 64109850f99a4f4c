use super::*;
use crate::controller::fmu::read_params;
use crate::fmi2::description::Values;
use crate::generated::shift_controller::DESCRIPTION;

/// The cached full-current pressure is the bisection's value bit for bit, and a controller
/// whose cache disagrees with its parameters (e.g. an edited saved state) is refused.
#[test]
fn full_current_pressure_is_the_parameters_value() {
    let params = read_params(&Values::from_start(&DESCRIPTION)).unwrap();
    let exact = params.pressure_for_current(params.max_current);
    let c = Controller::new(params, EngineMap::default_map()).unwrap();
    assert_eq!(c.pressure_for_current(c.params.max_current).to_bits(), exact.to_bits());
    assert!(exact > 1e5, "the full current gives a pressure of bars, not {exact} Pa");
    assert_eq!(c.check(), Ok(()));
    let mut edited = c.clone();
    edited.full_current_pressure = f64::from_bits(exact.to_bits() + 1);
    assert!(edited.check().unwrap_err().contains("full-current pressure"));
}
