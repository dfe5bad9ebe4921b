//! `smallest_axis`: the coordinate axis of the normal's smallest component in size.

mod checks;

use step03_orthonormal_basis::smallest_axis;

#[test]
fn smallest_axis_picks_the_smallest_component_in_size() {
    checks::smallest_axis_picks_the_smallest_component_in_size(smallest_axis);
}
