//! What the controller acts on: the plant and everything between it and the
//! controller, each with its configuration section.
//! - [`plant`]: the 2-DOF helicopter (1)-(7), `[plant]` and `[model]`, and the
//!   state the plant and its rotors integrate;
//! - [`rotor`]: the rotors between the actuator and the plant (`[plant.rotor]`,
//!   `docs/twin.md`);
//! - [`pivot`]: the pitch pivot's torques and the stops of a real machine
//!   (`[plant.pivot]`, `[plant.stops]`, `docs/identification.md`);
//! - [`actuator`]: saturation and the dead zone (8), `[saturation]`,
//!   `[dead_zone]`, `[model_dead_zone]`;
//! - [`signals`]: the sensor fault (18), the sensors' rounding and noise
//!   (`[fault]`, `[sensor]`);
//! - [`reference`](mod@reference): the reference x_d (`[reference]`);
//! - [`disturbance`]: the wind torque added to (1)-(2) (`[disturbance]`,
//!   `docs/wind.md`).

pub mod actuator;
pub mod disturbance;
pub mod pivot;
pub mod plant;
pub mod reference;
pub mod rotor;
pub mod signals;
