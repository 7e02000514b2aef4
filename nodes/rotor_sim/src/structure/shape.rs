//! Beam element shape functions, shared by the finite elements (`fem`) and the modes
//! they give (`sections::Mode`, which evaluates an element-wise mode shape): cubic
//! Hermite for the bending displacements v, w, quadratic Lagrange for u and the twist
//! phi (the paper's section 3.1 element).

/// Cubic Hermite functions on [0, 1] for value and slope at both ends of an element of
/// length `l`, with their first and second x-derivatives.
pub fn hermite(xi: f64, l: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let (x2, x3) = (xi * xi, xi * xi * xi);
    let n = [
        1.0 - 3.0 * x2 + 2.0 * x3,
        l * (xi - 2.0 * x2 + x3),
        3.0 * x2 - 2.0 * x3,
        l * (x3 - x2),
    ];
    let d = [
        (-6.0 * xi + 6.0 * x2) / l,
        1.0 - 4.0 * xi + 3.0 * x2,
        (6.0 * xi - 6.0 * x2) / l,
        3.0 * x2 - 2.0 * xi,
    ];
    let c = [
        (-6.0 + 12.0 * xi) / (l * l),
        (-4.0 + 6.0 * xi) / l,
        (6.0 - 12.0 * xi) / (l * l),
        (6.0 * xi - 2.0) / l,
    ];
    (n, d, c)
}

/// Quadratic Lagrange functions on nodes xi = 0, 1/2, 1 and their x-derivatives.
pub fn lagrange(xi: f64, l: f64) -> ([f64; 3], [f64; 3]) {
    let n = [
        (1.0 - xi) * (1.0 - 2.0 * xi),
        4.0 * xi * (1.0 - xi),
        xi * (2.0 * xi - 1.0),
    ];
    let d = [
        (4.0 * xi - 3.0) / l,
        (4.0 - 8.0 * xi) / l,
        (4.0 * xi - 1.0) / l,
    ];
    (n, d)
}
