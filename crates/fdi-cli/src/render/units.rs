//! SI units of the report's quantities by coupling type: a coupling `i-k` of two translations
//! (surge, sway, heave), of a translation and a rotation (either way round) or of two rotations
//! (roll, pitch, yaw) of the rigid-body DOFs (6 per body) has added mass in kg, kg·m or kg·m²,
//! and damping, K(jω) and K(t) in those units per second and per second squared. Generalised
//! modes (beyond the rigid-body DOFs) have the units their mode shapes give, which fdi does not
//! know.

#[cfg(test)]
mod tests;

/// A quantity of a coupling, as the report plots it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Quantity {
    /// Added mass A(ω) and A∞.
    AddedMass,
    /// Damping B(ω).
    Damping,
    /// The kernel K(jω) = B + jω(A − A∞) (the units of B).
    Kernel,
    /// The impulse response K(t).
    Impulse,
}

/// What a generalised mode's coupling is measured in.
pub(crate) const MODE_UNITS: &str = "SI units of the mode";

/// The SI unit of `quantity` of coupling `i-k` (1-based DOFs) of data whose first `n_rigid`
/// DOFs are rigid-body DOFs, 6 per body (translations first); [`MODE_UNITS`] when `i` or `k`
/// is a generalised mode (or 0, no DOF).
pub(crate) fn unit(i: usize, k: usize, quantity: Quantity, n_rigid: usize) -> &'static str {
    let rotation = |d: usize| (d - 1) % 6 >= 3;
    if i == 0 || k == 0 || i > n_rigid || k > n_rigid {
        return MODE_UNITS;
    }
    let lengths = usize::from(rotation(i)) + usize::from(rotation(k));
    const UNITS: [[&str; 3]; 4] = [
        ["kg", "kg\u{b7}m", "kg\u{b7}m\u{b2}"],
        ["kg/s", "kg\u{b7}m/s", "kg\u{b7}m\u{b2}/s"],
        ["kg/s", "kg\u{b7}m/s", "kg\u{b7}m\u{b2}/s"],
        ["kg/s\u{b2}", "kg\u{b7}m/s\u{b2}", "kg\u{b7}m\u{b2}/s\u{b2}"],
    ];
    let row = match quantity {
        Quantity::AddedMass => 0,
        Quantity::Damping => 1,
        Quantity::Kernel => 2,
        Quantity::Impulse => 3,
    };
    UNITS[row][lengths]
}
