//! Finding signals in a run log by name, units from field names, and the small signal helpers the
//! figures need (unwrap, derivative, thinning for drawing).

use cybercar_sim::{RunLog, VehicleKind};

/// Field names a steering angle may have (car only: Solea & Nunes call it phi).
pub const STEERING_FIELDS: &[&str] = &["steering", "delta", "phi", "steer"];
const SPEED_FIELDS: &[&str] = &["v", "speed", "v_d", "v_r", "v_ref"];
const YAW_RATE_FIELDS: &[&str] = &[
    "w",
    "yaw_rate",
    "omega",
    "w_d",
    "w_r",
    "phi_dot",
    "theta_dot",
];
const CAR_HEADING_FIELDS: &[&str] = &["theta", "heading", "theta_d", "theta_r"];
const AGV_HEADING_FIELDS: &[&str] = &["phi", "theta", "heading", "phi_d", "phi_r"];

/// Looks fields up in the log's standard channels.
pub struct Lookup<'a> {
    log: &'a RunLog,
}

impl<'a> Lookup<'a> {
    /// A lookup over `log`.
    pub fn new(log: &'a RunLog) -> Self {
        Lookup { log }
    }

    fn any(&self, topic: &str, names: &[&str]) -> Option<&'a [f64]> {
        let ch = self.log.channel(topic)?;
        names.iter().find_map(|n| ch.field(n))
    }

    /// A `/state` field.
    pub fn state(&self, name: &str) -> Option<&'a [f64]> {
        self.any("/state", &[name])
    }
    /// A `/reference` field.
    pub fn reference(&self, name: &str) -> Option<&'a [f64]> {
        self.any("/reference", &[name])
    }
    /// The first of `names` in `/state`.
    pub fn state_any(&self, names: &[&str]) -> Option<&'a [f64]> {
        self.any("/state", names)
    }
    /// The first of `names` in `/reference`.
    pub fn reference_any(&self, names: &[&str]) -> Option<&'a [f64]> {
        self.any("/reference", names)
    }
    /// The first of `names` in `/command`.
    pub fn command_any(&self, names: &[&str]) -> Option<&'a [f64]> {
        self.any("/command", names)
    }
    /// Real linear speed, m/s.
    pub fn state_v(&self) -> Option<&'a [f64]> {
        self.state_any(SPEED_FIELDS)
    }
    /// Desired linear speed, m/s.
    pub fn reference_v(&self) -> Option<&'a [f64]> {
        self.reference_any(SPEED_FIELDS)
    }
    /// Real angular speed, rad/s.
    pub fn state_w(&self) -> Option<&'a [f64]> {
        self.state_any(YAW_RATE_FIELDS)
    }
    /// Desired angular speed, rad/s.
    pub fn reference_w(&self) -> Option<&'a [f64]> {
        self.reference_any(YAW_RATE_FIELDS)
    }
    fn heading_fields(&self) -> &'static [&'static str] {
        match self.log.vehicle {
            VehicleKind::Car => CAR_HEADING_FIELDS,
            VehicleKind::Agv => AGV_HEADING_FIELDS,
        }
    }
    /// Real heading (car) or direction angle (AGV), rad.
    pub fn heading(&self) -> Option<&'a [f64]> {
        self.state_any(self.heading_fields())
    }
    /// Desired heading or direction angle, rad.
    pub fn reference_heading(&self) -> Option<&'a [f64]> {
        self.reference_any(self.heading_fields())
    }
}

/// The SI unit of a logged field, from its name (the producers' naming convention: positions
/// and position errors start with x/y, angles with theta/phi/delta, rates end in `_dot` or are
/// w/omega, torques start with tau/torque; an explicit suffix `_m`, `_rad`, `_m_s`, `_nm` wins).
pub fn unit_of(field: &str) -> &'static str {
    let f = field.to_ascii_lowercase();
    let suffixes: [(&str, &str); 7] = [
        ("_m_s2", "m/s^2"),
        ("_m_s", "m/s"),
        ("_rad_s", "rad/s"),
        ("_rad", "rad"),
        ("_nm", "N m"),
        ("_v", "V"),
        ("_m", "m"),
    ];
    if let Some((_, u)) = suffixes.iter().find(|(s, _)| f.ends_with(s)) {
        return u;
    }
    let angle = [
        "theta",
        "phi",
        "delta",
        "steer",
        "heading",
        "psi",
        "alpha",
        "direction",
    ]
    .iter()
    .any(|a| f.contains(a));
    if f.contains("acc") || f.starts_with("a_") {
        "m/s^2"
    } else if f.contains("torque") || f.starts_with("tau") || f.starts_with("disturbance") {
        // AGV disturbances are wheel torques (the car's input noise is named noise_*).
        "N m"
    } else if f.contains("curvature") {
        "1/m"
    } else if f.ends_with("rate") || ((angle || f.starts_with('w')) && f.contains("dot")) {
        "rad/s"
    } else if angle {
        "rad"
    } else if f == "w" || f.starts_with("w_") || f.starts_with("omega") {
        "rad/s"
    } else if f == "v" || f.starts_with("v_") || f.contains("speed") || f.contains("velocity") {
        "m/s"
    } else if f.starts_with('x') || f.starts_with('y') || f.starts_with("e_") || f == "s" {
        "m"
    } else {
        "SI"
    }
}

/// The quantity a unit measures, for panel titles.
pub fn quantity_of_unit(unit: &str) -> &'static str {
    match unit {
        "m" => "position",
        "rad" => "angle",
        "m/s" => "velocity",
        "rad/s" => "angular velocity",
        "m/s^2" => "acceleration",
        "N m" => "torque",
        _ => "other",
    }
}

/// Removes 2 pi jumps from an angle signal (rad).
pub fn unwrap(angle: &[f64]) -> Vec<f64> {
    let tau = std::f64::consts::TAU;
    let mut out = Vec::with_capacity(angle.len());
    let mut offset = 0.0;
    for (k, &a) in angle.iter().enumerate() {
        if k > 0 {
            let d = a - angle[k - 1];
            offset -= tau * (d / tau).round();
        }
        out.push(a + offset);
    }
    out
}

/// Central-difference derivative of `y(t)` (one-sided at the ends; 0 where time does not
/// advance, so a repeated instant never divides by zero).
pub fn derivative(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = t.len().min(y.len());
    (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            let dt = t[b] - t[a];
            if dt > 0.0 {
                (y[b] - y[a]) / dt
            } else {
                0.0
            }
        })
        .collect()
}

/// At most about `max` points of `y(t)` for drawing: per bucket the minimum and the maximum in
/// time order, so peaks and chattering bands survive (a plain stride would alias them away).
pub fn envelope(t: &[f64], y: &[f64], max: usize) -> Vec<(f64, f64)> {
    let n = t.len().min(y.len());
    let buckets = (max / 2).max(1);
    if n <= max {
        return (0..n).map(|k| (t[k], y[k])).collect();
    }
    let size = n.div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 1);
    for start in (0..n).step_by(size) {
        let end = (start + size).min(n);
        let (mut lo, mut hi) = (start, start);
        for k in start..end {
            if y[k] < y[lo] {
                lo = k;
            }
            if y[k] > y[hi] {
                hi = k;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push((t[a], y[a]));
        if b != a {
            out.push((t[b], y[b]));
        }
    }
    out
}

/// At most about `max` points of a curve by an even stride, always keeping the last.
pub fn thin(points: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    if points.len() <= max {
        return points.to_vec();
    }
    let stride = points.len().div_ceil(max.max(1));
    let mut v: Vec<(f64, f64)> = points.iter().step_by(stride).copied().collect();
    if let Some(last) = points.last() {
        if v.last() != Some(last) {
            v.push(*last);
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_follow_the_names() {
        assert_eq!(unit_of("x_e"), "m");
        assert_eq!(unit_of("y_e"), "m");
        assert_eq!(unit_of("theta_e"), "rad");
        assert_eq!(unit_of("phi"), "rad");
        assert_eq!(unit_of("phi_dot"), "rad/s");
        assert_eq!(unit_of("v"), "m/s");
        assert_eq!(unit_of("w"), "rad/s");
        assert_eq!(unit_of("accel_lat"), "m/s^2");
        assert_eq!(unit_of("torque_right"), "N m");
        assert_eq!(unit_of("tau_l"), "N m");
        assert_eq!(unit_of("steering_rad"), "rad");
        assert_eq!(unit_of("s1"), "SI");
        // The simulator's names.
        assert_eq!(unit_of("xe"), "m");
        assert_eq!(unit_of("ye"), "m");
        assert_eq!(unit_of("yaw_rate"), "rad/s");
        assert_eq!(unit_of("turn_rate"), "rad/s");
        assert_eq!(unit_of("velocity"), "m/s");
        assert_eq!(unit_of("direction"), "rad");
        assert_eq!(unit_of("disturbance_left"), "N m");
        assert_eq!(unit_of("noise_steering"), "rad");
        assert_eq!(unit_of("noise_speed"), "m/s");
        assert_eq!(unit_of("curvature"), "1/m");
    }

    #[test]
    fn unwrap_removes_the_jump_at_pi() {
        let a = [3.0, 3.1, -3.1, -3.0];
        let u = unwrap(&a);
        let tau = std::f64::consts::TAU;
        // Exact: the offset is one multiple of 2 pi.
        assert_eq!(u, vec![3.0, 3.1, -3.1 + tau, -3.0 + tau]);
    }

    #[test]
    fn derivative_of_a_ramp_is_its_slope() {
        let t: Vec<f64> = (0..11).map(|k| k as f64 * 0.5).collect();
        let y: Vec<f64> = t.iter().map(|t| 3.0 * t + 1.0).collect();
        for d in derivative(&t, &y) {
            // Differences of exact binary fractions: error at the 1e-12 level.
            assert!((d - 3.0).abs() < 1e-12, "{d}");
        }
        assert_eq!(derivative(&[1.0, 1.0], &[0.0, 5.0]), vec![0.0, 0.0]);
    }

    #[test]
    fn envelope_keeps_the_extremes_and_the_bound() {
        let n = 100_000;
        let t: Vec<f64> = (0..n).map(|k| k as f64).collect();
        // A chattering square wave +-1 with one spike of 7 in the middle.
        let mut y: Vec<f64> = (0..n)
            .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        y[54_321] = 7.0;
        let e = envelope(&t, &y, 1000);
        assert!(e.len() <= 1002, "{}", e.len());
        let max = e.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let min = e.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        assert_eq!((min, max), (-1.0, 7.0));
        assert!(e.windows(2).all(|w| w[0].0 < w[1].0), "time order");
        let short = envelope(&t[..10], &y[..10], 1000);
        assert_eq!(short.len(), 10);
    }

    #[test]
    fn thin_keeps_the_last_point() {
        let pts: Vec<(f64, f64)> = (0..1001).map(|k| (k as f64, 0.0)).collect();
        let v = thin(&pts, 100);
        assert!(v.len() <= 102);
        assert_eq!(*v.last().unwrap(), (1000.0, 0.0));
    }
}
