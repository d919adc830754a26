//! Loads beyond the point dead loads at rod ends, as energy terms
//! (`energy::term::EnergyTerm`) on a built structure: the uniform distributed
//! dead load ([`distributed`]).

pub mod distributed;
