//! omaco-solver
