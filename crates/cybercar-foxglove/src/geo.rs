//! The channels of a run on a geographic route, for Foxglove's Map panel (the SDK's well-known
//! types):
//! - `/fix` (`foxglove.LocationFix`): one per kept sample, the vehicle's latitude and longitude
//!   (deg, WGS84) by the inverse of the route's east-north-up conversion of `/state`'s x, y
//!   ([`cybercar_sim::geo::GeoOrigin::to_geodetic`]), altitude 0 m, heading clockwise from north
//!   (rad), frame `base_link`;
//! - `/route` (`foxglove.GeoJSON`): once, at the first sample: the route's LineString as given and
//!   a Point for each stop (`stop`, `dwell_s`, `name`).
//!
//! Runs on metric paths have neither channel.

use std::sync::Arc;

use cybercar_sim::geo::GeoRoute;
use foxglove::messages::{GeoJson, LocationFix};
use foxglove::{Channel, Context};

use super::messages::{stamp, BASE_FRAME};

/// The `/fix` message at log time `ns` for the vehicle at `x` m east, `y` m north of the route's
/// origin, heading `yaw` rad (counter-clockwise from east).
pub fn fix(route: &GeoRoute, ns: u64, x: f64, y: f64, yaw: f64) -> LocationFix {
    let [latitude, longitude] = route.origin.to_geodetic(x, y);
    // LocationFix's heading is clockwise from north; the state's yaw is counter-clockwise from east.
    let heading = (std::f64::consts::FRAC_PI_2 - yaw).rem_euclid(std::f64::consts::TAU);
    LocationFix {
        timestamp: Some(stamp(ns)),
        frame_id: BASE_FRAME.to_string(),
        latitude,
        longitude,
        altitude: 0.0,
        heading: Some(heading),
        ..Default::default()
    }
}

/// The `/route` message: the route and its stops as GeoJSON.
pub fn route_message(route: &GeoRoute) -> GeoJson {
    GeoJson {
        geojson: route.to_geojson(),
    }
}

/// `/fix` and `/route` on one SDK context.
pub struct GeoChannels {
    fix: Channel<LocationFix>,
    route: Channel<GeoJson>,
}

impl GeoChannels {
    /// Creates `/fix` and `/route` on `ctx`.
    pub fn new(ctx: &Arc<Context>) -> Self {
        GeoChannels {
            fix: ctx.channel_builder("/fix").build(),
            route: ctx.channel_builder("/route").build(),
        }
    }

    /// Logs the route once, at `ns`.
    pub fn log_route(&self, route: &GeoRoute, ns: u64) {
        self.route.log_with_time(&route_message(route), ns);
    }

    /// Logs the vehicle's fix at `ns`.
    pub fn log_fix(&self, route: &GeoRoute, ns: u64, x: f64, y: f64, yaw: f64) {
        self.fix.log_with_time(&fix(route, ns, x, y, yaw), ns);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{write_run_mcap, McapOptions};
    use prost::Message;
    use std::sync::atomic::AtomicBool;

    /// A route along the equator from 0 deg E: x east is longitude, y north latitude.
    fn equator_route() -> GeoRoute {
        cybercar_sim::geo::parse(
            r#"{"type": "Feature", "properties": {}, "geometry": {"type": "LineString", "coordinates": [[0.0, 0.0], [0.001, 0.0]]}}"#,
            None,
        )
        .unwrap()
    }

    #[test]
    fn a_fix_is_the_inverse_conversion_with_a_compass_heading() {
        let route = equator_route();
        let f = fix(&route, 1_500_000_000, 0.0, 0.0, 0.0);
        assert_eq!((f.latitude, f.longitude, f.altitude), (0.0, 0.0, 0.0));
        assert_eq!(f.timestamp, Some(stamp(1_500_000_000)));
        // Facing east (yaw 0) is a compass heading of pi/2; facing north (yaw pi/2) is 0;
        // facing west-south-west stays in [0, 2 pi).
        assert_eq!(f.heading, Some(std::f64::consts::FRAC_PI_2));
        assert_eq!(
            fix(&route, 0, 0.0, 0.0, std::f64::consts::FRAC_PI_2).heading,
            Some(0.0)
        );
        let h = fix(&route, 0, 0.0, 0.0, -2.0).heading.unwrap();
        assert!(
            (h - (std::f64::consts::FRAC_PI_2 + 2.0)).abs() < 1e-15,
            "{h}"
        );
        // 111.32 m east on the equator: the equatorial radius a = 6378137 m makes a degree
        // a * pi / 180 = 111319.49 m, so 0.001 deg; 1e-9 deg (0.1 mm) covers the 9 digits given
        // (the tangent plane lies 1e-3 m above the ground there, which moves the point by
        // under 1e-12 deg).
        let east = fix(&route, 0, 111.319_490_793, 0.0, 0.0);
        assert!((east.longitude - 0.001).abs() < 1e-9, "{}", east.longitude);
        assert!(east.latitude.abs() < 1e-12);
    }

    #[test]
    fn a_geographic_run_has_one_fix_per_sample_and_the_route_once() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.mcap");
        let mut log = crate::synthetic::synthetic_log(101, 0.1);
        log.geo = Some(equator_route());
        let s = write_run_mcap(
            &log,
            &path,
            &McapOptions::default(),
            &AtomicBool::new(false),
        )
        .unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let mut fixes = Vec::new();
        let mut routes = Vec::new();
        let mut total = 0u64;
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            total += 1;
            let schema = m.channel.schema.as_ref().unwrap().name.clone();
            match m.channel.topic.as_str() {
                "/fix" => {
                    assert_eq!(schema, "foxglove.LocationFix");
                    fixes.push((m.log_time, LocationFix::decode(&m.data[..]).unwrap()));
                }
                "/route" => {
                    assert_eq!(schema, "foxglove.GeoJSON");
                    routes.push(GeoJson::decode(&m.data[..]).unwrap());
                }
                _ => {}
            }
        }
        assert_eq!(fixes.len(), 101);
        assert_eq!(total, s.messages);
        let state = log.channel("/state").unwrap();
        let (x, y) = (state.field("x").unwrap(), state.field("y").unwrap());
        for (k, (t, f)) in fixes.iter().enumerate() {
            assert_eq!(*t, crate::time_ns(log.time[k]));
            let want = log.geo.as_ref().unwrap().origin.to_geodetic(x[k], y[k]);
            assert_eq!([f.latitude, f.longitude], want);
        }
        assert_eq!(routes.len(), 1);
        let back = cybercar_sim::geo::parse(&routes[0].geojson, None).unwrap();
        assert_eq!(&back, log.geo.as_ref().unwrap());
    }
}
