//! Engine torque map T_E(throttle, ω_E) (docs/MODEL.md §1.7): bilinear interpolation in a
//! throttle × speed table, clamped at the table edges.
//!
//! CSV format: first data row `throttle_percent,<rpm>,<rpm>,...`, then one row per throttle
//! percentage with the torques in N·m. Lines starting with `#` and blank lines are ignored.
//! The parser is hand-written (a dozen lines) rather than a CSV crate so that every error
//! names the file and the 1-based line at fault, which is what a user editing the file needs.

use std::cell::Cell;
use std::path::Path;

use serde::{Deserialize, Serialize};

/// The default map (an estimate, docs/MODEL.md §1.7), also shipped as the FMU resource
/// `resources/engine_map.csv`.
pub const DEFAULT_MAP_CSV: &str = include_str!("../resources/Powertrain/engine_map.csv");

const RPM_TO_RAD_PER_S: f64 = std::f64::consts::PI / 30.0;

#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct EngineMap {
    /// Throttle axis as a fraction 0..1 (the file gives percent), strictly increasing.
    throttle: Vec<f64>,
    /// Speed axis in rad/s (the file gives rpm), strictly increasing.
    speed: Vec<f64>,
    /// Torques in N·m, row-major: `torque[i * speed.len() + j]` at (throttle[i], speed[j]).
    torque: Vec<f64>,
}
crate::clone_reuse::clone_reusing_buffers!(EngineMap { throttle, speed, torque });

impl EngineMap {
    /// The default map of docs/MODEL.md §1.7.
    pub fn default_map() -> Self {
        Self::parse(DEFAULT_MAP_CSV, "<embedded engine_map.csv>").expect("the embedded default map is valid")
    }

    /// Read and parse a map file.
    pub fn from_file(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("engine map file {}: cannot be read: {e}", path.display()))?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parse CSV text; `source` names the file in error messages.
    pub fn parse(text: &str, source: &str) -> Result<Self, String> {
        let err = |line: usize, msg: String| format!("engine map file {source}, line {line}: {msg}");
        let mut rows: Vec<(usize, Vec<&str>)> = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let l = line.trim();
            if l.is_empty() || l.starts_with('#') {
                continue;
            }
            rows.push((i + 1, l.split(',').map(str::trim).collect()));
        }
        let Some((hline, header)) = rows.first() else {
            return Err(format!("engine map file {source}: no data (the file is empty or only comments)"));
        };
        let hline = *hline;
        if header[0] != "throttle_percent" {
            return Err(err(hline, format!("the first cell must be `throttle_percent`, found `{}`", header[0])));
        }
        let number = |line: usize, col: usize, cell: &str| -> Result<f64, String> {
            cell.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| err(line, format!("column {col}: `{cell}` is not a finite number")))
        };
        let mut speed = Vec::with_capacity(header.len() - 1);
        for (j, cell) in header.iter().enumerate().skip(1) {
            speed.push(number(hline, j + 1, cell)? * RPM_TO_RAD_PER_S);
        }
        if speed.len() < 2 {
            return Err(err(hline, format!("at least 2 speed columns are needed, found {}", speed.len())));
        }
        if let Some(j) = (1..speed.len()).find(|&j| speed[j] <= speed[j - 1]) {
            return Err(err(hline, format!("the speed axis must increase strictly (column {})", j + 2)));
        }
        let mut throttle = Vec::new();
        let mut torque = Vec::new();
        for (line, cells) in rows.iter().skip(1) {
            if cells.len() != header.len() {
                return Err(err(
                    *line,
                    format!("{} cells, but the header row (line {hline}) has {}", cells.len(), header.len()),
                ));
            }
            let thr = number(*line, 1, cells[0])? / 100.0;
            if let Some(&prev) = throttle.last() {
                if thr <= prev {
                    return Err(err(*line, "the throttle axis must increase strictly".to_string()));
                }
            }
            throttle.push(thr);
            for (j, cell) in cells.iter().enumerate().skip(1) {
                torque.push(number(*line, j + 1, cell)?);
            }
        }
        if throttle.len() < 2 {
            let line = rows.last().map_or(hline, |r| r.0);
            return Err(err(line, format!("at least 2 throttle rows are needed, found {}", throttle.len())));
        }
        Ok(EngineMap { throttle, speed, torque })
    }

    /// Does the map have the shape `parse` guarantees (axes of at least 2 strictly increasing
    /// finite values, one finite torque per axis pair)? For maps decoded from a saved state.
    pub fn check(&self) -> Result<(), String> {
        let axis_ok = |a: &[f64]| a.len() >= 2 && a.iter().all(|x| x.is_finite()) && a.windows(2).all(|w| w[1] > w[0]);
        if !axis_ok(&self.throttle) || !axis_ok(&self.speed) {
            return Err("engine map axes are not strictly increasing finite values".to_owned());
        }
        if self.torque.len() != self.throttle.len() * self.speed.len() || self.torque.iter().any(|t| !t.is_finite()) {
            return Err("engine map torque table does not match its axes".to_owned());
        }
        Ok(())
    }

    /// Engine torque (N·m) at `throttle` (0..1) and engine speed `omega` (rad/s).
    pub fn torque(&self, throttle: f64, omega: f64) -> f64 {
        self.blend(locate(&self.throttle, throttle), locate(&self.speed, omega))
    }

    /// The throttle cell of `throttle`, for [`EngineMap::torque_at`]: a step holds the throttle,
    /// so the integrator's many torque evaluations locate it once.
    pub fn throttle_cell(&self, throttle: f64) -> ThrottleCell {
        let (index, fraction) = locate(&self.throttle, throttle);
        ThrottleCell { index, fraction, speed_hint: Cell::new(0) }
    }

    /// Exactly `torque(throttle, omega)` for the throttle of `cell`: the same cells, the same
    /// arithmetic. The speed cell is searched from the one found last (the engine speed moves
    /// by a fraction of a cell within a step), falling back to the binary search.
    pub fn torque_at(&self, cell: &ThrottleCell, omega: f64) -> f64 {
        let j = locate_from(&self.speed, omega, cell.speed_hint.get());
        cell.speed_hint.set(j.0);
        self.blend((cell.index, cell.fraction), j)
    }

    /// Bilinear interpolation in the cell (i, j) at the fractions (u, v).
    #[inline]
    fn blend(&self, (i, u): (usize, f64), (j, v): (usize, f64)) -> f64 {
        let m = self.speed.len();
        // The 2 × 2 corners: rows i and i + 1, columns j and j + 1.
        let corners = |row: usize| -> [f64; 2] { self.torque[row * m + j..][..2].try_into().expect("2 values") };
        let ([t00, t01], [t10, t11]) = (corners(i), corners(i + 1));
        (1.0 - u) * ((1.0 - v) * t00 + v * t01) + u * ((1.0 - v) * t10 + v * t11)
    }

    /// Throttle axis (fraction 0..1).
    pub fn throttle_axis(&self) -> &[f64] {
        &self.throttle
    }

    /// Speed axis (rad/s).
    pub fn speed_axis(&self) -> &[f64] {
        &self.speed
    }
}

/// A located throttle value ([`EngineMap::throttle_cell`]) and the speed cell last used with it.
/// Scratch of one step: `Cell` (not `Sync`), held on the stack of the step.
#[derive(Debug, Clone)]
pub struct ThrottleCell {
    index: usize,
    fraction: f64,
    speed_hint: Cell<usize>,
}

/// Interval index and fraction of `x` on a strictly increasing axis, clamped to [0, 1].
fn locate(axis: &[f64], x: f64) -> (usize, f64) {
    let n = axis.len();
    let i = axis.partition_point(|&a| a <= x).clamp(1, n - 1) - 1;
    (i, fraction(axis, i, x))
}

/// `locate(axis, x)`, trying interval `hint` first, then the interval `x` would be in if the
/// axis were uniform (the default map's speed axis is), then the binary search. `locate`'s
/// index is the number of axis values `<= x` (NaN: none), clamped to 1..=n-1, minus 1;
/// interval i < n - 1 is therefore the answer exactly when (i = 0 or axis[i] <= x) and
/// (i = n - 2 or not axis[i + 1] <= x), which is what a guess is checked against.
#[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(a <= x)`: true for a NaN x too, as the search needs
fn locate_from(axis: &[f64], x: f64, hint: usize) -> (usize, f64) {
    let last = axis.len() - 2;
    let is_cell = |i: usize| i <= last && (i == 0 || axis[i] <= x) && (i == last || !(axis[i + 1] <= x));
    if is_cell(hint) {
        return (hint, fraction(axis, hint, x));
    }
    // `as usize` saturates: below the axis or NaN → 0, far above → usize::MAX.
    let uniform = ((x - axis[0]) / (axis[last + 1] - axis[0]) * (last + 1) as f64) as usize;
    let uniform = uniform.min(last);
    if is_cell(uniform) {
        return (uniform, fraction(axis, uniform, x));
    }
    locate(axis, x)
}

/// Fraction of `x` in interval i, clamped to [0, 1].
fn fraction(axis: &[f64], i: usize, x: f64) -> f64 {
    ((x - axis[i]) / (axis[i + 1] - axis[i])).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    const RPM: f64 = RPM_TO_RAD_PER_S;

    #[test]
    fn exact_at_nodes() {
        let m = EngineMap::default_map();
        assert_eq!(m.torque(0.3, 3000.0 * RPM), 207.0);
        assert_eq!(m.torque(1.0, 3500.0 * RPM), 280.0);
        assert_eq!(m.torque(0.0, 1000.0 * RPM), -28.0);
        assert_eq!(m.torque(0.05, 6000.0 * RPM), -24.0);
        assert_eq!(m.throttle_axis().len(), 10);
        assert_eq!(m.speed_axis().len(), 11);
    }

    #[test]
    fn bilinear_between_nodes() {
        let m = EngineMap::default_map();
        // Midway in speed on a node row: 0.3, 2750 rpm -> (209 + 207)/2.
        assert!((m.torque(0.3, 2750.0 * RPM) - 208.0).abs() < 1e-12);
        // Cell centre: throttle 0.35, 2250 rpm -> mean of 207, 209, 227, 233.
        let want = (207.0 + 209.0 + 227.0 + 233.0) / 4.0;
        assert!((m.torque(0.35, 2250.0 * RPM) - want).abs() < 1e-12);
        // Off-centre point: u = 0.25 (throttle 0.325), v = 0.8 (2400 rpm).
        let (u, v) = (0.25, 0.8);
        let want = (1.0 - u) * ((1.0 - v) * 207.0 + v * 209.0) + u * ((1.0 - v) * 227.0 + v * 233.0);
        assert!((m.torque(0.325, 2400.0 * RPM) - want).abs() < 1e-12);
    }

    #[test]
    fn clamped_outside() {
        let m = EngineMap::default_map();
        assert_eq!(m.torque(1.5, 9000.0 * RPM), 225.0);
        assert_eq!(m.torque(-0.2, 0.0), -28.0);
        assert_eq!(m.torque(0.3, 500.0 * RPM), 172.0);
        assert!((m.torque(2.0, 3250.0 * RPM) - 277.5).abs() < 1e-12);
    }

    /// `torque_at` equals `torque` bit for bit from every hint, on and between the nodes, at
    /// the axis ends, outside them and at NaN.
    #[test]
    fn hinted_search_is_the_binary_search() {
        let m = EngineMap::default_map();
        let speeds = m.speed_axis();
        let mut omegas = vec![f64::NAN, f64::NEG_INFINITY, f64::INFINITY, -1.0, 0.0, 1e9];
        for w in speeds.windows(2) {
            omegas.extend([w[0], w[0].next_up(), w[0].next_down(), 0.5 * (w[0] + w[1]), w[1].next_down()]);
        }
        let last = *speeds.last().unwrap();
        omegas.extend([last, last.next_up(), last.next_down()]);
        for throttle in [-0.1, 0.0, 0.3, 0.325, 0.999, 1.0, 2.0] {
            let cell = m.throttle_cell(throttle);
            for hint in 0..speeds.len() + 1 {
                for &w in &omegas {
                    cell.speed_hint.set(hint);
                    let (a, b) = (m.torque_at(&cell, w), m.torque(throttle, w));
                    assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()), "{throttle} {w} {hint}: {a} {b}");
                    assert_eq!(cell.speed_hint.get(), locate(speeds, w).0);
                }
            }
        }
    }

    fn parse_err(text: &str) -> String {
        EngineMap::parse(text, "my_map.csv").unwrap_err()
    }

    #[test]
    fn malformed_files_name_file_and_line() {
        let cases: &[(&str, &str)] = &[
            ("", "my_map.csv: no data"),
            ("# only a comment\n\n", "my_map.csv: no data"),
            ("throttle_percent,1000,2000\n0,1,2\n# c\n100,3,x\n", "my_map.csv, line 4: column 3: `x`"),
            ("throttle_percent,1000,2000\n0,1,2\n100,3\n", "my_map.csv, line 3: 2 cells"),
            ("throttle_percent,1000,2000\n0,1,2,4\n100,3,4\n", "my_map.csv, line 2: 4 cells"),
            ("throttle_percent,2000,1000\n0,1,2\n100,3,4\n", "my_map.csv, line 1: the speed axis"),
            ("\n#x\nthrottle_percent,1000,2000\n50,1,2\n10,3,4\n", "my_map.csv, line 5: the throttle axis"),
            ("throttle_percent,1000\n0,1\n100,3\n", "my_map.csv, line 1: at least 2 speed"),
            ("throttle_percent,1000,2000\n0,1,2\n", "my_map.csv, line 2: at least 2 throttle"),
            ("throttle,1000,2000\n0,1,2\n100,3,4\n", "my_map.csv, line 1: the first cell"),
            ("throttle_percent,1000,abc\n0,1,2\n100,3,4\n", "my_map.csv, line 1: column 3"),
            ("throttle_percent,1000,2000\n0,1,NaN\n100,3,4\n", "my_map.csv, line 2: column 3"),
        ];
        for (text, want) in cases {
            let e = parse_err(text);
            assert!(e.contains(want), "for {text:?}: got `{e}`, want `{want}`");
        }
    }

    #[test]
    fn missing_file_is_named() {
        let e = EngineMap::from_file(Path::new("/nonexistent/dir/map.csv")).unwrap_err();
        assert!(e.contains("/nonexistent/dir/map.csv"), "{e}");
    }

    #[test]
    fn shipped_resource_equals_model_md_table() {
        let m = EngineMap::default_map();
        // Spot checks against docs/MODEL.md §1.7 (row 60 %, 4500 rpm = 246; row 15 %, 2000 rpm = 140).
        assert_eq!(m.torque(0.6, 4500.0 * RPM), 246.0);
        assert_eq!(m.torque(0.15, 2000.0 * RPM), 140.0);
        let from_disk = EngineMap::from_file(Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/resources/Powertrain/engine_map.csv"
        )))
        .unwrap();
        assert_eq!(from_disk, m);
    }
}
