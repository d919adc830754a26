//! Assembly of the discrete system: energy, gradient and Hessian of every
//! stencil (exact: closed-form frame jets composed with the energy's derivatives
//! in the invariants of the relative rotation), the dead
//! loads' potential -lambda F.(x - x0), and the constraints with their Jacobian.

pub mod evaluate;
pub mod layout;
pub mod pool;
pub mod scatter;
pub mod symmetric;
pub mod system;

pub use evaluate::{evaluate, Derivatives, Evaluation, Pools};
pub use layout::{ByDof, Layout};
pub use pool::{Buffer, Pool};
pub use system::System;
