//! # ava-control
//!
//! The smooth uniting controller of the Adaptive Variance Algorithm (AVA) for robotic
//! manipulators (Theorem 2 of `paper/ava-uniting-controller.md`), with the scalar AVA of
//! Theorem 1 as its building block, and every proof obligation of the paper tied to the code
//! and the tests that discharge it (see `proofs/`).

pub mod dynamics;
pub mod error;
pub mod model;
