//! omaco-repro
