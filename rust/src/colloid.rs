//! Colloidal and contact forces (SPEC §3).
