//! The paper's published numbers (`shared/spec/paper-claims.md`), shown beside ours.
//! They are reference values to compare with, never results.

/// Table 1: (symbol, value, note).
pub const TABLE1: &[(&str, f64, &str)] = &[
    ("v", 8.0, "UAV speed (m/s)"),
    ("δ", 40.0, "interval for discretisation (m)"),
    ("Z", 15.0, "ant quantity"),
    ("c", 5.0, "unit time (s)"),
    ("N_c", 200.0, "maximum iteration"),
    ("α", 1.2, "pheromone importance factor"),
    ("β", 4.0, "heuristic importance factor"),
    ("ρ", 0.3, "pheromone volatility factor"),
    ("Q", 10.0, "pheromone quantity"),
    ("K", 500.0, "monitoring horizon (steps)"),
    ("w", 0.6, "weight of J1"),
];

/// Table 2: expected periods of the complete instance (s).
pub const TABLE2: [f64; 10] = [
    370.0, 380.0, 350.0, 375.0, 365.0, 390.0, 380.0, 380.0, 375.0, 360.0,
];

/// Table 5: expected periods of the incomplete instance (s).
pub const TABLE5: [f64; 15] = [
    700.0, 750.0, 1050.0, 950.0, 950.0, 850.0, 950.0, 850.0, 700.0, 850.0, 850.0, 750.0, 700.0,
    700.0, 750.0,
];

/// Table 3, per node: (visits OMACO, visits ACO, mean period OMACO, mean period ACO).
pub const TABLE3: [(f64, f64, f64, f64); 10] = [
    (12.0, 12.0, 198.33, 198.75),
    (9.0, 7.0, 253.33, 350.00),
    (14.0, 8.0, 167.14, 278.75),
    (11.0, 8.0, 232.50, 286.25),
    (12.0, 9.0, 204.17, 242.22),
    (9.0, 15.0, 260.00, 165.00),
    (10.0, 12.0, 220.00, 188.33),
    (9.0, 7.0, 266.11, 335.00),
    (11.0, 15.0, 219.09, 166.33),
    (14.0, 6.0, 170.00, 365.00),
];

/// Table 3, the average row.
pub const TABLE3_AVERAGE: (f64, f64, f64, f64) = (11.1, 9.9, 219.07, 257.56);

/// Table 4: iteration at which the best was found, OMACO and ACO.
pub const TABLE4_ITERATION: (f64, f64) = (4.0, 28.0);

/// Table 4: minimum cost J, OMACO and ACO.
pub const TABLE4_MIN_J: (f64, f64) = (0.433, 0.814);
