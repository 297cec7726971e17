//! The fixed-size core types, one instantiation per supported node count
//! (`heli_core::SUPPORTED_NODES`), behind one enum each.

use heli_core::SUPPORTED_NODES;

/// The node counts built, the smaller first: one enum variant each.
pub(crate) const SMALL: usize = SUPPORTED_NODES[0];
pub(crate) const LARGE: usize = SUPPORTED_NODES[1];
const _: () = assert!(SUPPORTED_NODES.len() == 2, "by_nodes! has one variant per supported node count");

/// `enum $name { Small(Box<$inner<SMALL>>), Large(Box<$inner<LARGE>>) }` with a
/// constructor from a scenario that `Scenario::from_json` validated (the core
/// does not check it again); `Err(None)` when the node count is not built.
macro_rules! by_nodes {
    ($name:ident, $inner:ident) => {
        pub(crate) enum $name {
            Small(Box<$inner<{ $crate::nodes::SMALL }>>),
            Large(Box<$inner<{ $crate::nodes::LARGE }>>),
        }

        impl $name {
            pub(crate) fn new(sc: &heli_core::ValidScenario) -> Result<Self, Option<heli_core::ConfigError>> {
                Ok(match sc.rbf.nodes {
                    $crate::nodes::SMALL => Self::Small(Box::new($inner::new(sc)?)),
                    $crate::nodes::LARGE => Self::Large(Box::new($inner::new(sc)?)),
                    _ => return Err(None),
                })
            }
        }
    };
}

/// Run `$body` with `$x` bound to the inner value, whatever its node count.
macro_rules! with_nodes {
    ($any:expr, $name:ident, $x:ident => $body:expr) => {
        match $any {
            $name::Small($x) => $body,
            $name::Large($x) => $body,
        }
    };
}

pub(crate) use {by_nodes, with_nodes};

/// The Python error for a failed construction (see `by_nodes`).
pub(crate) fn build_error(e: Option<heli_core::ConfigError>, nodes: usize) -> pyo3::PyErr {
    match e {
        Some(e) => crate::errors::config_error(e),
        None => crate::errors::heli_error(format!("rbf.nodes = {nodes} is not built into this module")),
    }
}
