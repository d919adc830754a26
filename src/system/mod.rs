//! Assembly of the discrete system: energy, gradient and Hessian of every
//! stencil (exact, by forward differentiation of the stencil formula), the dead
//! loads' potential -lambda F.x, and the constraints with their Jacobian.

pub mod evaluate;
pub mod layout;

pub use evaluate::{evaluate, Evaluation, Order};
pub use layout::Layout;
