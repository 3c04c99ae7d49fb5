//! Discrete element method for one encounter (SPEC §4).
