//! Step 03's checks against the catalogue: every planted mistake fails at least one of them,
//! every alternative construction passes them all.
//!
//! "Not blamed on an earlier step" is asserted against the checks of steps 01 and 02. It holds
//! by construction, since those checks call only their own step's functions, which no mutant of
//! this step changes; it is asserted so that it stays so.
//!
//! The checks are listed in `trax_catalogue::step03`; a mutant or alternative runs those that
//! call a function it changes (the others give the reference's verdict: see `trax_catalogue`'s
//! documentation). Run with `--nocapture` to see which checks catch each mutant, and the table
//! of their levels.

use trax_catalogue::step03::{REFERENCE, Step03, alternatives, mutants};
use trax_catalogue::{Tally, assert_all_accepted, assert_not_blamed_on_steps_before, assert_reference_passes};

#[test]
fn the_reference_solution_passes_every_check() {
    assert_reference_passes::<Step03>("the reference solution");
}

#[test]
fn every_mutant_is_caught() {
    let cases: [(&str, Step03); 10] = [
        (
            "smallest_axis with slide 21's signed comparison",
            Step03 { smallest_axis: mutants::slide_axis, from_normal: mutants::from_normal_slide_axis, ..REFERENCE },
        ),
        (
            "smallest_axis picking the largest component",
            Step03 {
                smallest_axis: mutants::largest_axis,
                from_normal: mutants::from_normal_largest_axis,
                ..REFERENCE
            },
        ),
        ("from_normal with x not normalised", Step03 { from_normal: mutants::unnormalised, ..REFERENCE }),
        ("from_normal with the normal in x, z not n", Step03 { from_normal: mutants::normal_in_x, ..REFERENCE }),
        ("from_normal with y = x × n (left-handed)", Step03 { from_normal: mutants::left_handed, ..REFERENCE }),
        (
            "from_normal as Frisvad's frame (inaccurate next to -z)",
            Step03 { from_normal: mutants::frisvad, ..REFERENCE },
        ),
        ("to_world as the transpose", Step03 { to_world: mutants::to_world_transposed, ..REFERENCE }),
        ("to_world without the normal's part", Step03 { to_world: mutants::to_world_without_z, ..REFERENCE }),
        ("to_local with x and y swapped", Step03 { to_local: mutants::to_local_swapped, ..REFERENCE }),
        ("to_local as the combination to_world makes", Step03 { to_local: mutants::to_local_as_to_world, ..REFERENCE }),
    ];
    let mut tally = Tally::new("step 03");
    tally.caught(&cases);
    tally.print();
    assert_not_blamed_on_steps_before(3, "the mutants of step 03");
}

#[test]
fn every_alternative_passes_every_check() {
    let cases: [(&str, Step03); 4] = [
        ("from_normal as Duff et al.'s frame", Step03 { from_normal: alternatives::duff, ..REFERENCE }),
        (
            "from_normal by Gram-Schmidt on the smallest axis",
            Step03 { from_normal: alternatives::gram_schmidt, ..REFERENCE },
        ),
        (
            "smallest_axis breaking ties toward the first axis",
            Step03 {
                smallest_axis: alternatives::smallest_axis_first_of_ties,
                from_normal: alternatives::from_normal_first_of_ties,
                ..REFERENCE
            },
        ),
        (
            "to_world and to_local as matrix products",
            Step03 { to_world: alternatives::to_world_matrix, to_local: alternatives::to_local_matrix, ..REFERENCE },
        ),
    ];
    assert_all_accepted(&cases);
}
