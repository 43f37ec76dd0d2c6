//! Units by coupling type.

use super::{MODE_UNITS, Quantity, unit};

#[test]
fn units_follow_the_kinds_of_the_two_dofs() {
    use Quantity::*;
    // One body: 1-3 translations, 4-6 rotations.
    assert_eq!(unit(3, 3, AddedMass, 6), "kg");
    assert_eq!(unit(1, 5, AddedMass, 6), "kg·m");
    assert_eq!(unit(5, 1, AddedMass, 6), "kg·m");
    assert_eq!(unit(4, 6, AddedMass, 6), "kg·m²");
    assert_eq!(unit(3, 3, Damping, 6), "kg/s");
    assert_eq!(unit(3, 5, Damping, 6), "kg·m/s");
    assert_eq!(unit(5, 5, Damping, 6), "kg·m²/s");
    assert_eq!(unit(2, 4, Kernel, 6), "kg·m/s");
    assert_eq!(unit(1, 1, Impulse, 6), "kg/s²");
    assert_eq!(unit(6, 2, Impulse, 6), "kg·m/s²");
    assert_eq!(unit(6, 6, Impulse, 6), "kg·m²/s²");
    // Two bodies: DOF 9 is body 2's heave, 11 its pitch; across bodies alike.
    assert_eq!(unit(9, 11, AddedMass, 12), "kg·m");
    assert_eq!(unit(3, 10, AddedMass, 12), "kg·m");
    assert_eq!(unit(7, 1, Damping, 12), "kg/s");
    // Generalised modes beyond the rigid DOFs.
    assert_eq!(unit(7, 7, AddedMass, 6), MODE_UNITS);
    assert_eq!(unit(3, 7, Impulse, 6), MODE_UNITS);
    assert_eq!(unit(0, 1, Damping, 6), MODE_UNITS);
}
