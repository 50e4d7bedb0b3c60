//! `--set key=v1,v2,...`: overriding a scenario field by its dotted key, through the scenario's
//! own serde shape (serialize to a TOML value, set the key, deserialize back), so every field
//! the scenario file has can be swept and the scenario's own validation still applies.

use serde::de::DeserializeOwned;
use serde::Serialize;

/// A `--set` that cannot be applied.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetError {
    /// Not of the form `key=v1,v2,...`.
    #[error("--set {0:?}: expected key=value[,value...]")]
    Syntax(String),
    /// The scenario has no such field.
    #[error("--set {key}: the scenario has no field {key} ({reason})")]
    UnknownKey {
        /// The dotted key.
        key: String,
        /// What deserialization said.
        reason: String,
    },
    /// A part of the key is a value, not a table.
    #[error("--set {key}: {segment} is not a table")]
    NotATable {
        /// The dotted key.
        key: String,
        /// The segment that is a plain value.
        segment: String,
    },
    /// The value does not fit the field.
    #[error("--set {key}={value}: {reason}")]
    BadValue {
        /// The dotted key.
        key: String,
        /// The value given.
        value: String,
        /// What deserialization said.
        reason: String,
    },
}

/// One parsed `--set`: a dotted key and the values to sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SetSpec {
    /// Dotted key, e.g. `noise.variance`.
    pub key: String,
    /// Values as written.
    pub values: Vec<String>,
}

/// Parses `key=v1,v2,...`.
pub fn parse_set(arg: &str) -> Result<SetSpec, SetError> {
    let (key, values) = arg
        .split_once('=')
        .ok_or_else(|| SetError::Syntax(arg.to_string()))?;
    let key = key.trim();
    let values: Vec<String> = values.split(',').map(|v| v.trim().to_string()).collect();
    if key.is_empty() || key.split('.').any(str::is_empty) || values.iter().any(String::is_empty) {
        return Err(SetError::Syntax(arg.to_string()));
    }
    Ok(SetSpec {
        key: key.to_string(),
        values,
    })
}

/// Every combination of the swept values (cartesian product, first key slowest); one empty
/// combination when nothing is swept. Generated lazily, one at a time (the memory does not grow
/// with their number): combination i is [`combination`]`(specs, i)`.
pub fn combinations(specs: &[SetSpec]) -> impl Iterator<Item = Vec<(String, String)>> + '_ {
    let n = combination_count(specs).unwrap_or(0);
    (0..n).map(move |i| combination(specs, i))
}

/// The number of combinations (the product of the value counts; 1 when nothing is swept),
/// `None` past u64.
pub fn combination_count(specs: &[SetSpec]) -> Option<u64> {
    specs
        .iter()
        .try_fold(1u64, |n, s| n.checked_mul(s.values.len() as u64))
}

/// Combination `i` (0-based, in the order of [`combinations`]): the digits of `i` in the mixed
/// radix of the value counts, the last key fastest.
pub fn combination(specs: &[SetSpec], i: u64) -> Vec<(String, String)> {
    let mut out = vec![(String::new(), String::new()); specs.len()];
    let mut rest = i;
    for (slot, spec) in out.iter_mut().zip(specs).rev() {
        let n = (spec.values.len() as u64).max(1);
        let digit = (rest % n) as usize;
        rest /= n;
        if let Some(v) = spec.values.get(digit) {
            *slot = (spec.key.clone(), v.clone());
        }
    }
    out
}

/// A value as TOML reads it (`1.5`, `3`, `true`, `"text"`, `[1, 2]`), else a bare string.
fn parse_value(text: &str) -> toml::Value {
    match toml::from_str::<toml::Table>(&format!("v = {text}")) {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| toml::Value::String(text.into())),
        Err(_) => toml::Value::String(text.to_string()),
    }
}

/// Sets `key` in `root`; returns whether the key existed before.
fn set_key(root: &mut toml::Value, key: &str, value: toml::Value) -> Result<bool, SetError> {
    let segments: Vec<&str> = key.split('.').collect();
    let mut existed = true;
    let mut node = root;
    for (i, seg) in segments.iter().enumerate() {
        let last = i + 1 == segments.len();
        let not_table = || SetError::NotATable {
            key: key.to_string(),
            segment: segments[..=i].join("."),
        };
        if let toml::Value::Array(items) = node {
            let idx: usize = seg.parse().map_err(|_| not_table())?;
            let len = items.len();
            let item = items.get_mut(idx).ok_or_else(|| SetError::UnknownKey {
                key: key.to_string(),
                reason: format!("index {idx} beyond the {len} entries"),
            })?;
            if last {
                *item = coerce(item, value);
                return Ok(true);
            }
            node = item;
            continue;
        }
        let table = node.as_table_mut().ok_or_else(|| SetError::NotATable {
            key: key.to_string(),
            segment: segments[..i].join("."),
        })?;
        if last {
            match table.get_mut(*seg) {
                Some(old) => *old = coerce(old, value),
                None => {
                    existed = false;
                    table.insert(seg.to_string(), value);
                }
            }
            return Ok(existed);
        }
        if !table.contains_key(*seg) {
            existed = false;
            table.insert(seg.to_string(), toml::Value::Table(toml::Table::new()));
        }
        node = table.get_mut(*seg).ok_or_else(not_table)?;
        if !(node.is_table() || node.is_array()) {
            return Err(not_table());
        }
    }
    Ok(existed)
}

/// An integer written for a float field becomes that float (`--set noise.variance=0`).
fn coerce(old: &toml::Value, new: toml::Value) -> toml::Value {
    match (old, new) {
        (toml::Value::Float(_), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
        (toml::Value::String(_), v @ (toml::Value::Integer(_) | toml::Value::Float(_))) => {
            // A string field keeps the text as written.
            toml::Value::String(v.to_string())
        }
        (_, v) => v,
    }
}

/// `base` with every `(key, value)` of `set` applied.
pub fn apply<T: Serialize + DeserializeOwned>(
    base: &T,
    set: &[(String, String)],
) -> Result<T, SetError> {
    let mut root = toml::Value::try_from(base).map_err(|e| SetError::BadValue {
        key: String::new(),
        value: String::new(),
        reason: format!("the scenario cannot be expressed in TOML: {e}"),
    })?;
    for (key, value) in set {
        let existed = set_key(&mut root, key, parse_value(value))?;
        // Deserialize after each key, so an error names the key that caused it.
        if let Err(e) = root.clone().try_into::<T>() {
            let reason = e.to_string().trim().replace('\n', " ");
            return Err(if existed {
                SetError::BadValue {
                    key: key.clone(),
                    value: value.clone(),
                    reason,
                }
            } else {
                SetError::UnknownKey {
                    key: key.clone(),
                    reason,
                }
            });
        }
    }
    root.try_into::<T>().map_err(|e| SetError::BadValue {
        key: String::new(),
        value: String::new(),
        reason: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Noise {
        variance: f64,
        hold_s: f64,
    }

    #[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Toy {
        name: String,
        seed: u64,
        duration_s: Option<f64>,
        noise: Noise,
        gains: Vec<f64>,
    }

    fn toy() -> Toy {
        Toy {
            name: "toy".into(),
            seed: 1,
            duration_s: None,
            noise: Noise {
                variance: 0.05,
                hold_s: 0.001,
            },
            gains: vec![0.25, 0.5],
        }
    }

    fn set(k: &str, v: &str) -> Vec<(String, String)> {
        vec![(k.to_string(), v.to_string())]
    }

    #[test]
    fn parses_keys_and_value_lists() {
        assert_eq!(
            parse_set("noise.variance=0,0.05, 0.1").unwrap(),
            SetSpec {
                key: "noise.variance".into(),
                values: vec!["0".into(), "0.05".into(), "0.1".into()]
            }
        );
        for bad in ["novalue", "=1", "a..b=1", "a=", "a=1,,2"] {
            assert!(matches!(parse_set(bad), Err(SetError::Syntax(_))), "{bad}");
        }
    }

    #[test]
    fn combinations_are_the_cartesian_product() {
        let specs = [parse_set("a=1,2").unwrap(), parse_set("b=x,y,z").unwrap()];
        let c: Vec<_> = combinations(&specs).collect();
        assert_eq!(c.len(), 6);
        assert_eq!(combination_count(&specs), Some(6));
        assert_eq!(c[3], combination(&specs, 3));
        assert_eq!(
            c[3],
            vec![("a".into(), "2".into()), ("b".into(), "x".into())]
        );
        assert_eq!(
            c[0],
            vec![("a".into(), "1".into()), ("b".into(), "x".into())]
        );
        assert_eq!(
            c[5],
            vec![("a".into(), "2".into()), ("b".into(), "z".into())]
        );
        assert_eq!(
            combinations(&[]).collect::<Vec<_>>(),
            vec![Vec::<(String, String)>::new()]
        );
        // 1e7 combinations are counted and indexed without being listed.
        let big: Vec<SetSpec> = (0..7)
            .map(|k| parse_set(&format!("k{k}=0,1,2,3,4,5,6,7,8,9")).unwrap())
            .collect();
        assert_eq!(combination_count(&big), Some(10_000_000));
        let last = combination(&big, 9_999_999);
        assert!(last.iter().all(|(_, v)| v == "9"));
        assert_eq!(combination(&big, 1_234_567)[6].1, "7");
        assert_eq!(combination(&big, 1_234_567)[0].1, "1");
    }

    #[test]
    fn sets_nested_optional_and_indexed_fields() {
        let t = apply(&toy(), &set("noise.variance", "0")).unwrap();
        assert_eq!(t.noise.variance, 0.0);
        let t = apply(&toy(), &set("duration_s", "12.5")).unwrap();
        assert_eq!(t.duration_s, Some(12.5));
        let t = apply(&toy(), &set("gains.1", "2")).unwrap();
        assert_eq!(t.gains, vec![0.25, 2.0]);
        let t = apply(&toy(), &set("name", "other")).unwrap();
        assert_eq!(t.name, "other");
        assert_eq!(apply(&toy(), &[]).unwrap(), toy());
    }

    #[test]
    fn an_unknown_key_is_an_error_naming_it() {
        let e = apply(&toy(), &set("noise.varience", "0.1")).unwrap_err();
        assert!(matches!(&e, SetError::UnknownKey { key, .. } if key == "noise.varience"));
        assert!(e.to_string().contains("noise.varience"), "{e}");
        let e = apply(&toy(), &set("nosuch.table.key", "1")).unwrap_err();
        assert!(matches!(&e, SetError::UnknownKey { key, .. } if key == "nosuch.table.key"));
        let e = apply(&toy(), &set("seed.x", "1")).unwrap_err();
        assert!(matches!(e, SetError::NotATable { .. }), "{e}");
        let e = apply(&toy(), &set("gains.7", "1")).unwrap_err();
        assert!(matches!(e, SetError::UnknownKey { .. }), "{e}");
    }

    #[test]
    fn controller_keys_are_the_laws_config_keys() {
        use cybercar_sim::scenario::ControllerSpec;
        use cybercar_sim::Scenario;
        let base = Scenario::builtin("solea-a").unwrap();
        let sc = apply(
            &base,
            &[
                ("controller.k1".to_string(), "0.1".to_string()),
                ("controller.gains1.q".to_string(), "2".to_string()),
                (
                    "controller.limits.steering_max".to_string(),
                    "0.8".to_string(),
                ),
            ],
        )
        .unwrap();
        let ControllerSpec::TrackingSmc(c) = sc.controller else {
            panic!("solea-a runs the tracking SMC");
        };
        assert_eq!((c.k1, c.gains1.q, c.limits.steering_max), (0.1, 2.0, 0.8));
        // Path following's slope `k` is not a key of the tracking law.
        let e = apply(&base, &set("controller.k", "0.5")).unwrap_err();
        assert!(
            matches!(&e, SetError::UnknownKey { key, .. } if key == "controller.k"),
            "{e}"
        );
        // The cascade's nested tables.
        let agv = Scenario::builtin("agv-cascade").unwrap();
        let sc = apply(&agv, &set("controller.outer.tracking.k2", "0.7")).unwrap();
        let ControllerSpec::Cascade(c) = sc.controller else {
            panic!("agv-cascade runs the cascade");
        };
        assert_eq!(c.outer.tracking.k2, 0.7);
    }

    #[test]
    fn a_value_of_the_wrong_type_is_an_error_naming_key_and_value() {
        let e = apply(&toy(), &set("seed", "abc")).unwrap_err();
        assert!(
            matches!(&e, SetError::BadValue { key, value, .. } if key == "seed" && value == "abc"),
            "{e}"
        );
    }
}
