//! Loads beyond the point dead forces, as energy terms
//! (`energy::term::EnergyTerm`) on a built structure: the distributed dead
//! load ([`distributed`]) and the dead couple ([`couple`]).

pub mod couple;
pub mod distributed;
