//! Cluster structure analysis (SPEC §7).
