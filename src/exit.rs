//! Exit codes of the `rodnet` command (its contract with scripts): the command
//! line and the report both end with one of these.

/// Complete: every step converged.
pub const EXIT_OK: i32 = 0;
/// Anything else (I/O, an internal error).
pub const EXIT_OTHER: i32 = 1;
/// Invalid input: the message names the file and the JSON path; nothing is written.
pub const EXIT_INVALID: i32 = 2;
/// Solved only part of the way: the converged steps are kept and `failure` says why.
pub const EXIT_INCOMPLETE: i32 = 3;
