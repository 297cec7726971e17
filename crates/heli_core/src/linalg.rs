//! The fixed-size vectors and matrices of the two channels (pitch, yaw) and
//! of the plant's state: nalgebra's static types, named once.

/// A value per channel: pitch (theta) and yaw (psi).
pub type Vec2 = nalgebra::Vector2<f64>;
/// The plant's state (theta, psi, theta', psi'), or any four-vector.
pub type Vec4 = nalgebra::Vector4<f64>;
/// A channel-by-channel matrix, such as B(x) of (6).
pub type Mat2 = nalgebra::Matrix2<f64>;
