//! Geographic routes: a GeoJSON file (RFC 7946) with one LineString of `[longitude, latitude]`
//! positions (degrees; an altitude is ignored), read into metric waypoints of a local
//! east-north-up (ENU) frame on the WGS84 ellipsoid, and stop Points on its vertices. The CLI's
//! `plan --waypoints`, Python's `cybercar.plan` and a scenario's `[path] waypoints_file` all read
//! routes here.
//!
//! - Parsing: the `geojson` crate (georust), without its `geo-types` conversions.
//! - Geodesy: the `map_3d` crate's `geodetic2enu` / `enu2geodetic` (WGS84 geodetic to ECEF, then
//!   the ECEF difference rotated into the origin's east, north, up axes, and back). It has no
//!   dependencies of its own and does exactly this conversion (a port of `pymap3d`); GeographicLib's
//!   Rust port (`geographiclib-rs`) has the geodesic problems but not a local Cartesian frame.
//! - The frame: x east, y north, in m, from the origin at altitude 0 (the first position unless
//!   one is given). Every position is taken at altitude 0 on the ellipsoid and the up component
//!   is dropped: over a route of a few km the ellipsoid falls d^2 / (2 R) below the tangent plane
//!   (0.08 m at 1 km), which moves nothing horizontally that a car could see. The inverse,
//!   [`GeoOrigin::to_geodetic`], takes a point of the plane (up = 0) back to latitude and
//!   longitude; it lies d^3 / (2 R^2) off (1e-5 m at 1 km) the ground point the forward conversion
//!   came from.
//! - Stops: a Point feature with `"properties": {"stop": true}` (optionally `"dwell_s"` in s,
//!   default 0, and `"name"`) marks a stop at the route vertex it lies on: within [`STOP_SNAP_M`]
//!   of it in the local frame, or an error naming the point. Other Point features (a map tool's
//!   markers without `"stop": true`) are ignored.

use std::path::Path;

use cybercar_core::planner::Waypoint;
use geojson::{Feature, GeoJson, GeometryValue};
use serde::{Deserialize, Serialize};

/// Farthest a stop Point may lie from its route vertex, m (in the local frame).
pub const STOP_SNAP_M: f64 = 1.0;

/// The origin of a local east-north-up frame: latitude and longitude on WGS84, degrees.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeoOrigin {
    /// Latitude, deg (north positive, -90 to 90).
    #[serde(rename = "lat")]
    pub lat_deg: f64,
    /// Longitude, deg (east positive, -180 to 180).
    #[serde(rename = "lon")]
    pub lon_deg: f64,
}

impl GeoOrigin {
    /// An origin at `lat_deg`, `lon_deg`; [`GeoError::Origin`] outside +-90 / +-180 or not finite.
    pub fn new(lat_deg: f64, lon_deg: f64) -> Result<Self, GeoError> {
        let bad = |what: String| Err(GeoError::Origin(what));
        if !(lat_deg.is_finite() && (-90.0..=90.0).contains(&lat_deg)) {
            return bad(format!("latitude {lat_deg} deg is outside -90 to 90"));
        }
        if !(lon_deg.is_finite() && (-180.0..=180.0).contains(&lon_deg)) {
            return bad(format!("longitude {lon_deg} deg is outside -180 to 180"));
        }
        Ok(GeoOrigin { lat_deg, lon_deg })
    }

    /// Reads `LAT,LON` (degrees, as `--origin` takes it).
    pub fn parse(text: &str) -> Result<Self, GeoError> {
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        let [lat, lon] = parts.as_slice() else {
            return Err(GeoError::Origin(format!(
                "`{text}` is not LAT,LON (two numbers in degrees)"
            )));
        };
        let number = |s: &str| {
            s.parse::<f64>()
                .map_err(|_| GeoError::Origin(format!("`{s}` in `{text}` is not a number")))
        };
        GeoOrigin::new(number(lat)?, number(lon)?)
    }

    /// East and north of (`lat_deg`, `lon_deg`) from this origin, m (both at altitude 0).
    pub fn to_enu(&self, lat_deg: f64, lon_deg: f64) -> [f64; 2] {
        let (e, n, _up) = map_3d::geodetic2enu(
            lat_deg.to_radians(),
            lon_deg.to_radians(),
            0.0,
            self.lat_deg.to_radians(),
            self.lon_deg.to_radians(),
            0.0,
            map_3d::Ellipsoid::WGS84,
        );
        [e, n]
    }

    /// Latitude and longitude, deg, of the point `east`, `north` m of this origin in its
    /// tangent plane (up = 0).
    pub fn to_geodetic(&self, east: f64, north: f64) -> [f64; 2] {
        let (lat, lon, _alt) = map_3d::enu2geodetic(
            east,
            north,
            0.0,
            self.lat_deg.to_radians(),
            self.lon_deg.to_radians(),
            0.0,
            map_3d::Ellipsoid::WGS84,
        );
        [lat.to_degrees(), lon.to_degrees()]
    }
}

/// A stop of a route: at a waypoint, with a dwell time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeoStop {
    /// The index of the route vertex (the waypoint) it marks.
    pub waypoint: usize,
    /// How long the vehicle waits there, s (>= 0; default 0).
    pub dwell_s: f64,
    /// The Point's `name` property, if any.
    pub name: Option<String>,
}

/// A route read from GeoJSON: metric waypoints in the origin's ENU frame, and its stops.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeoRoute {
    /// The frame's origin.
    pub origin: GeoOrigin,
    /// The route's vertices in order, x east m, y north m; headings left to the planner; the
    /// stops marked on theirs (`stop`, `dwell_s`, `name`).
    pub waypoints: Vec<Waypoint>,
    /// The vertices as given, `[longitude, latitude]` deg (for logging the route back on a map).
    pub positions: Vec<[f64; 2]>,
    /// The stops, in the order of their waypoints.
    pub stops: Vec<GeoStop>,
}

/// What is wrong with a GeoJSON route (one line each).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GeoError {
    /// Not GeoJSON at all.
    #[error("not GeoJSON (RFC 7946): {0}")]
    Parse(String),
    /// A position outside the ranges of latitude and longitude.
    #[error("{0}")]
    Position(String),
    /// The positions are in `[latitude, longitude]` order.
    #[error(
        "{0}: the positions look like [latitude, longitude]; GeoJSON gives [longitude, latitude]"
    )]
    Swapped(String),
    /// Not exactly one LineString, or a geometry of another kind.
    #[error("{0}")]
    Geometry(String),
    /// Fewer than two distinct positions.
    #[error("the LineString has {0} distinct position(s); a route needs at least two")]
    TooFew(usize),
    /// A stop Point is not on a route vertex, or its properties are wrong.
    #[error("{0}")]
    Stop(String),
    /// The origin is out of range or unreadable.
    #[error("origin: {0}")]
    Origin(String),
}

/// Whether a waypoint file is GeoJSON: its name ends in `.geojson`, or its JSON's top-level
/// `"type"` is `"Feature"` or `"FeatureCollection"`.
pub fn is_geojson(path: &Path, text: &str) -> bool {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("geojson"))
    {
        return true;
    }
    #[derive(serde::Deserialize)]
    struct Typed {
        #[serde(rename = "type")]
        kind: Option<String>,
    }
    serde_json::from_str::<Typed>(text).is_ok_and(|t| {
        matches!(
            t.kind.as_deref(),
            Some("Feature") | Some("FeatureCollection")
        )
    })
}

/// A stop Point as read, before it is placed on a vertex.
struct StopPoint {
    /// Where it is named in errors: `stop point 2 ("Library")`.
    label: String,
    lon: f64,
    lat: f64,
    dwell_s: f64,
    name: Option<String>,
}

/// The features of the document (a bare geometry counts as one feature without properties).
fn features(doc: GeoJson) -> Vec<Feature> {
    match doc {
        GeoJson::FeatureCollection(fc) => fc.features,
        GeoJson::Feature(f) => vec![f],
        GeoJson::Geometry(g) => vec![Feature {
            geometry: Some(g),
            ..Feature::default()
        }],
    }
}

/// `[lon, lat]` of a position, which must have two or three numbers.
fn lon_lat(p: &geojson::Position, what: &str) -> Result<[f64; 2], GeoError> {
    match p.as_slice() {
        [lon, lat] | [lon, lat, _] => Ok([*lon, *lat]),
        other => Err(GeoError::Position(format!(
            "{what} has {} numbers; give [longitude, latitude] or [longitude, latitude, altitude]",
            other.len()
        ))),
    }
}

/// The stop properties of a Point feature: `None` without `"stop": true`.
fn stop_point(
    index: usize,
    props: Option<&geojson::JsonObject>,
    at: [f64; 2],
) -> Result<Option<StopPoint>, GeoError> {
    let Some(props) = props else { return Ok(None) };
    let name = props
        .get("name")
        .and_then(|n| n.as_str())
        .map(str::to_string);
    let label = match &name {
        Some(n) => format!("stop point {index} ({n:?})"),
        None => format!("stop point {index}"),
    };
    match props.get("stop") {
        None | Some(serde_json::Value::Bool(false)) => return Ok(None),
        Some(serde_json::Value::Bool(true)) => {}
        Some(other) => {
            return Err(GeoError::Stop(format!(
                "feature {index}: `stop` must be true or false, got {other}"
            )))
        }
    }
    let dwell_s = match props.get("dwell_s") {
        None => 0.0,
        Some(v) => match v.as_f64() {
            Some(d) if d.is_finite() && (0.0..=crate::ranges::MAX_TIME_S).contains(&d) => d,
            _ => {
                return Err(GeoError::Stop(format!(
                    "{label}: dwell_s must be a number of seconds from 0 to {:e}, got {v}",
                    crate::ranges::MAX_TIME_S
                )))
            }
        },
    };
    Ok(Some(StopPoint {
        label,
        lon: at[0],
        lat: at[1],
        dwell_s,
        name,
    }))
}

/// Checks every position's ranges; positions that fail as `[lon, lat]` but all fit as
/// `[lat, lon]` are reported as swapped.
fn check_positions(named: &[(String, [f64; 2])]) -> Result<(), GeoError> {
    let out_of_range = named
        .iter()
        .find(|(_, [lon, lat])| !((-180.0..=180.0).contains(lon) && (-90.0..=90.0).contains(lat)));
    let Some((what, [lon, lat])) = out_of_range else {
        return Ok(());
    };
    let fits_swapped = named
        .iter()
        .all(|(_, [lon, lat])| (-90.0..=90.0).contains(lon) && (-180.0..=180.0).contains(lat));
    if fits_swapped {
        return Err(GeoError::Swapped(format!(
            "{what} is [{lon}, {lat}], a latitude of {lat} deg"
        )));
    }
    Err(GeoError::Position(if (-90.0..=90.0).contains(lat) {
        format!("{what}: longitude {lon} deg is outside -180 to 180 (positions are [longitude, latitude])")
    } else {
        format!(
            "{what}: latitude {lat} deg is outside -90 to 90 (positions are [longitude, latitude])"
        )
    }))
}

/// Reads a route from GeoJSON text; `origin` is the ENU frame's origin (default: the first
/// position of the LineString).
pub fn parse(text: &str, origin: Option<GeoOrigin>) -> Result<GeoRoute, GeoError> {
    let one_line = |s: String| s.split_whitespace().collect::<Vec<_>>().join(" ");
    let doc: GeoJson = text
        .parse()
        .map_err(|e: geojson::Error| GeoError::Parse(one_line(e.to_string())))?;
    let mut line: Option<(usize, Vec<geojson::Position>)> = None;
    let mut stops = Vec::new();
    for (i, f) in features(doc).into_iter().enumerate() {
        let Some(geometry) = f.geometry else {
            return Err(GeoError::Geometry(format!(
                "feature {i} has no geometry; give one LineString (and stop Points)"
            )));
        };
        match geometry.value {
            GeometryValue::LineString { coordinates } => {
                if let Some((first, _)) = line {
                    return Err(GeoError::Geometry(format!(
                        "features {first} and {i} are both LineStrings; a route file has exactly one"
                    )));
                }
                line = Some((i, coordinates));
            }
            GeometryValue::Point { coordinates } => {
                let at = lon_lat(&coordinates, &format!("point of feature {i}"))?;
                if let Some(s) = stop_point(i, f.properties.as_ref(), at)? {
                    stops.push(s);
                }
            }
            other => {
                return Err(GeoError::Geometry(format!(
                    "feature {i} is a {}; a route is one LineString (and stop Points)",
                    other.type_name()
                )))
            }
        }
    }
    let Some((_, coordinates)) = line else {
        return Err(GeoError::Geometry(
            "no LineString; a route file has exactly one".to_string(),
        ));
    };
    let positions: Vec<[f64; 2]> = coordinates
        .iter()
        .enumerate()
        .map(|(k, p)| lon_lat(p, &format!("position {k} of the LineString")))
        .collect::<Result<_, _>>()?;
    let mut named: Vec<(String, [f64; 2])> = positions
        .iter()
        .enumerate()
        .map(|(k, p)| (format!("position {k} of the LineString"), *p))
        .collect();
    named.extend(stops.iter().map(|s| (s.label.clone(), [s.lon, s.lat])));
    check_positions(&named)?;
    let mut distinct: Vec<[f64; 2]> = positions.clone();
    distinct.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    distinct.dedup();
    if distinct.len() < 2 {
        return Err(GeoError::TooFew(distinct.len()));
    }
    let origin = match origin {
        Some(o) => o,
        None => GeoOrigin::new(positions[0][1], positions[0][0])?,
    };
    let metric: Vec<[f64; 2]> = positions
        .iter()
        .map(|[lon, lat]| origin.to_enu(*lat, *lon))
        .collect();
    let mut placed: Vec<GeoStop> = stops
        .into_iter()
        .map(|s| {
            let [x, y] = origin.to_enu(s.lat, s.lon);
            let (k, d) = metric
                .iter()
                .map(|[vx, vy]| (x - vx).hypot(y - vy))
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap_or((0, f64::INFINITY));
            if d > STOP_SNAP_M {
                return Err(GeoError::Stop(format!(
                    "{} is {d:.1} m from the nearest route vertex (position {k}); a stop lies within {STOP_SNAP_M} m of one",
                    s.label
                )));
            }
            Ok(GeoStop {
                waypoint: k,
                dwell_s: s.dwell_s,
                name: s.name,
            })
        })
        .collect::<Result<_, _>>()?;
    placed.sort_by_key(|s| s.waypoint);
    if let Some(w) = placed.windows(2).find(|w| w[0].waypoint == w[1].waypoint) {
        return Err(GeoError::Stop(format!(
            "two stop points lie on route vertex {}; give one stop a vertex",
            w[0].waypoint
        )));
    }
    let mut waypoints: Vec<Waypoint> = metric.iter().map(|&[x, y]| Waypoint::at(x, y)).collect();
    for s in &placed {
        let w = &mut waypoints[s.waypoint];
        w.stop = true;
        w.dwell_s = s.dwell_s;
        w.name.clone_from(&s.name);
    }
    Ok(GeoRoute {
        origin,
        waypoints,
        positions,
        stops: placed,
    })
}

/// What went wrong reading a route file (one line each, naming the file).
#[derive(Debug, thiserror::Error)]
pub enum GeoFileError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Read {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not a route.
    #[error("{path}: {source}")]
    Route {
        /// The file.
        path: String,
        /// What is wrong.
        source: GeoError,
    },
}

/// Reads a route from a GeoJSON file (bounded in size as every input file,
/// [`crate::input_file::read_bounded`]).
pub fn read(path: &Path, origin: Option<GeoOrigin>) -> Result<GeoRoute, GeoFileError> {
    let shown = path.display().to_string();
    let text = crate::input_file::read_bounded(path).map_err(|source| GeoFileError::Read {
        path: shown.clone(),
        source,
    })?;
    parse(&text, origin).map_err(|source| GeoFileError::Route {
        path: shown,
        source,
    })
}

impl GeoRoute {
    /// The route and its stops as one GeoJSON FeatureCollection (for a map view): the
    /// LineString of the positions as given, and a Point for each stop at its vertex with
    /// `stop`, `dwell_s` and `name`.
    pub fn to_geojson(&self) -> String {
        let mut features = vec![Feature::from(geojson::Geometry::new(
            GeometryValue::new_line_string(self.positions.iter().copied()),
        ))];
        for s in &self.stops {
            let mut props = geojson::JsonObject::new();
            props.insert("stop".into(), true.into());
            props.insert("dwell_s".into(), s.dwell_s.into());
            if let Some(n) = &s.name {
                props.insert("name".into(), n.clone().into());
            }
            features.push(Feature {
                geometry: Some(geojson::Geometry::new(GeometryValue::new_point(
                    self.positions[s.waypoint],
                ))),
                properties: Some(props),
                ..Feature::default()
            });
        }
        GeoJson::from(geojson::FeatureCollection::new(features)).to_string()
    }
}

#[cfg(test)]
mod tests;
