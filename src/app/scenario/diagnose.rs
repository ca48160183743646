//! Where the TOML parser says only "in table `controller`", the key whose value has the wrong
//! type, for the error message.

use super::error::{InvalidValue, ScenarioError, invalid};
use crate::global::GlobalSpec;
use crate::params::PerJoint;

/// Finds a controller key whose value does not have its type (a number or list for gains and
/// per-joint values, a global-controller table for the globals), for the error message.
pub(super) fn locate_controller_type_error(text: &str) -> Option<ScenarioError> {
    let table: toml::Table = toml::from_str(text).ok()?;
    let controllers = [
        ("controller", table.get("controller")),
        (
            "switch.controller",
            table.get("switch").and_then(|s| s.get("controller")),
        ),
    ];
    for (prefix, controller) in controllers {
        let Some(toml::Value::Table(c)) = controller else {
            continue;
        };
        let mut entries: Vec<(String, &toml::Value)> = Vec::new();
        for (key, value) in c {
            match (key.as_str(), value) {
                ("gains", toml::Value::Table(g)) => {
                    entries.extend(g.iter().map(|(k, v)| (format!("{prefix}.gains.{k}"), v)));
                }
                ("kind", _) => {}
                (k, v) => entries.push((format!("{prefix}.{k}"), v)),
            }
        }
        for (key, value) in entries {
            let global = key.ends_with("_global");
            let result = if global {
                value.clone().try_into::<GlobalSpec>().map(|_| ())
            } else {
                value.clone().try_into::<PerJoint>().map(|_| ())
            };
            if let Err(e) = result {
                return Some(invalid(
                    key,
                    InvalidValue::Type(e.to_string().trim().to_owned()),
                ));
            }
        }
    }
    None
}
