//! One waypoint of `[path] waypoints`: an array `[x, y]` / `[x, y, theta]`, or an inline table
//! `{ x = .., y = .., theta = .., stop = true, dwell_s = .., name = "..", speed_max = .., reverse = true }`
//! (every key but x and y optional); serialised back in the form it was given.

use serde::de::{self, MapAccess, SeqAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize};

/// One waypoint of `[path] waypoints` (x, y in m, theta in rad; the route fields of
/// [`cybercar_core::planner::Waypoint`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PathWaypoint {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// The heading, rad; `None`: the planner's to choose.
    pub theta: Option<f64>,
    /// A stop: the vehicle comes to rest here and waits `dwell_s` (table form only).
    pub stop: Option<bool>,
    /// The wait at the stop, s (>= 0; default 0).
    pub dwell_s: Option<f64>,
    /// The stop's name.
    pub name: Option<String>,
    /// The top speed from here to the next waypoint, m/s.
    pub speed_max: Option<f64>,
    /// The leg from here to the next waypoint is driven backwards (table form only).
    pub reverse: Option<bool>,
    /// Given as an inline table (serialised back as one), not as an array.
    pub table: bool,
}

impl PathWaypoint {
    /// A posed waypoint (array form).
    pub fn posed(x: f64, y: f64, theta: f64) -> Self {
        PathWaypoint {
            x,
            y,
            theta: Some(theta),
            ..PathWaypoint::default()
        }
    }

    /// A waypoint whose heading the planner chooses (array form).
    pub fn at(x: f64, y: f64) -> Self {
        PathWaypoint {
            x,
            y,
            ..PathWaypoint::default()
        }
    }
}

impl From<&PathWaypoint> for cybercar_core::planner::Waypoint {
    fn from(w: &PathWaypoint) -> Self {
        cybercar_core::planner::Waypoint {
            x: w.x,
            y: w.y,
            theta: w.theta,
            stop: w.stop.unwrap_or(false),
            dwell_s: w.dwell_s.unwrap_or(0.0),
            name: w.name.clone(),
            speed_max: w.speed_max,
            reverse: w.reverse.unwrap_or(false),
        }
    }
}

impl Serialize for PathWaypoint {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if !self.table {
            return match self.theta {
                Some(t) => [self.x, self.y, t].serialize(s),
                None => [self.x, self.y].serialize(s),
            };
        }
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("x", &self.x)?;
        m.serialize_entry("y", &self.y)?;
        if let Some(t) = self.theta {
            m.serialize_entry("theta", &t)?;
        }
        if let Some(v) = self.stop {
            m.serialize_entry("stop", &v)?;
        }
        if let Some(v) = self.dwell_s {
            m.serialize_entry("dwell_s", &v)?;
        }
        if let Some(v) = &self.name {
            m.serialize_entry("name", v)?;
        }
        if let Some(v) = self.speed_max {
            m.serialize_entry("speed_max", &v)?;
        }
        if let Some(v) = self.reverse {
            m.serialize_entry("reverse", &v)?;
        }
        m.end()
    }
}

/// The keys of the table form.
const KEYS: &[&str] = &[
    "x",
    "y",
    "theta",
    "stop",
    "dwell_s",
    "name",
    "speed_max",
    "reverse",
];

struct WaypointVisitor;

impl<'de> Visitor<'de> for WaypointVisitor {
    type Value = PathWaypoint;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("[x m, y m, theta rad], [x m, y m] or { x = .., y = .., ... }")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<PathWaypoint, A::Error> {
        let mut v: Vec<f64> = Vec::new();
        while let Some(x) = seq.next_element::<f64>()? {
            v.push(x);
        }
        match v.as_slice() {
            [x, y] => Ok(PathWaypoint::at(*x, *y)),
            [x, y, t] => Ok(PathWaypoint::posed(*x, *y, *t)),
            other => Err(de::Error::custom(format!(
                "has {} numbers; give [x m, y m, theta rad] or [x m, y m]",
                other.len()
            ))),
        }
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<PathWaypoint, A::Error> {
        let mut w = PathWaypoint {
            table: true,
            ..PathWaypoint::default()
        };
        let (mut x, mut y) = (None, None);
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "x" => x = Some(map.next_value::<f64>()?),
                "y" => y = Some(map.next_value::<f64>()?),
                "theta" => w.theta = Some(map.next_value()?),
                "stop" => w.stop = Some(map.next_value()?),
                "dwell_s" => w.dwell_s = Some(map.next_value()?),
                "name" => w.name = Some(map.next_value()?),
                "speed_max" => w.speed_max = Some(map.next_value()?),
                "reverse" => w.reverse = Some(map.next_value()?),
                other => return Err(de::Error::unknown_field(other, KEYS)),
            }
        }
        w.x = x.ok_or_else(|| de::Error::missing_field("x"))?;
        w.y = y.ok_or_else(|| de::Error::missing_field("y"))?;
        Ok(w)
    }
}

impl<'de> Deserialize<'de> for PathWaypoint {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(WaypointVisitor)
    }
}

/// One list entry, its error to be named by its index.
struct Entry(Result<PathWaypoint, String>);

impl<'de> Deserialize<'de> for Entry {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        // Every entry is read; a bad one keeps its message for the list to name.
        Ok(Entry(
            d.deserialize_any(WaypointVisitor)
                .map_err(|e: D::Error| e.to_string()),
        ))
    }
}

/// `[[x, y, theta], [x, y], { x = .., y = .., stop = true }, ...]`: a waypoint of other than two
/// or three numbers, an unknown key or a missing x or y is an error naming the waypoint, never
/// truncated or padded.
pub(super) fn waypoint_list<'de, D: Deserializer<'de>>(
    d: D,
) -> Result<Option<Vec<PathWaypoint>>, D::Error> {
    let raw: Option<Vec<Entry>> = Option::deserialize(d)?;
    raw.map(|w| {
        w.into_iter()
            .enumerate()
            .map(|(i, e)| {
                e.0.map_err(|m| de::Error::custom(format!("waypoint {i} {m}")))
            })
            .collect()
    })
    .transpose()
}
