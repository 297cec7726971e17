//! The fixed-size core types, one instantiation per supported node count
//! (`heli_core::SUPPORTED_NODES`), behind one enum each.

/// `enum $name { N55(Box<$inner<55>>), N256(Box<$inner<256>>) }` with a
/// constructor from a scenario that `Scenario::from_json` validated (the core
/// does not check it again); `Err(None)` when the node count is not built.
macro_rules! by_nodes {
    ($name:ident, $inner:ident) => {
        pub(crate) enum $name {
            N55(Box<$inner<55>>),
            N256(Box<$inner<256>>),
        }

        impl $name {
            pub(crate) fn new(sc: &heli_core::ValidScenario) -> Result<Self, Option<heli_core::ConfigError>> {
                Ok(match sc.rbf.nodes {
                    55 => Self::N55(Box::new($inner::new(sc)?)),
                    256 => Self::N256(Box::new($inner::new(sc)?)),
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
            $name::N55($x) => $body,
            $name::N256($x) => $body,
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
