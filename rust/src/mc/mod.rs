//! Monte Carlo population engine (SPEC §6).
