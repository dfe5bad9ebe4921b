//! Step 01's catalogue: planted mistakes in `pixel_centre`, `pixel_offset` and `jittered_offset`,
//! each of which some check of step 01 must catch, and other correct ways to write them, which
//! every check must accept. Each mutant is step 01's solution with one mistake; `cargo test -p
//! trax-catalogue --test step01 -- --nocapture` prints which checks catch each, and the table of
//! their levels. The checks are listed in `trax_catalogue::step01`.

use step01_pixel_sampling::{PixelSampling, pixel_offset};
use trax_catalogue::step01::REFERENCE;
use trax_catalogue::{Tally, assert_accepted, assert_reference_passes};

// ---- pixel_centre ------------------------------------------------------------------------------

/// The centre's `+ 1/2` forgotten: the pixel's lower-left corner.
fn centre_at_the_corner(i: u32, j: u32, width: u32, height: u32) -> (f32, f32) {
    let (w, h) = (width as f32, height as f32);
    (2.0 * (j as f32 - w / 2.0) / w, 2.0 * (i as f32 - h / 2.0) / h)
}

/// Row and column swapped: x from the row.
fn centre_rows_for_columns(i: u32, j: u32, width: u32, height: u32) -> (f32, f32) {
    let (w, h) = (width as f32, height as f32);
    (2.0 * (i as f32 - w / 2.0 + 0.5) / w, 2.0 * (j as f32 - h / 2.0 + 0.5) / h)
}

/// Width and height swapped.
fn centre_width_for_height(i: u32, j: u32, width: u32, height: u32) -> (f32, f32) {
    let (w, h) = (height as f32, width as f32);
    (2.0 * (j as f32 - w / 2.0 + 0.5) / w, 2.0 * (i as f32 - h / 2.0 + 0.5) / h)
}

/// `W/2` in integers, as C would round it: half a pixel off for odd sizes.
fn centre_integer_half(i: u32, j: u32, width: u32, height: u32) -> (f32, f32) {
    let (w, h) = (width as f32, height as f32);
    (2.0 * (j as f32 - (width / 2) as f32 + 0.5) / w, 2.0 * (i as f32 - (height / 2) as f32 + 0.5) / h)
}

// ---- pixel_offset ------------------------------------------------------------------------------

/// The `- 0.5` forgotten: offsets in `[0, 2/W)`, the far half of the pixel and the next one.
fn offset_without_the_half(u1: f32, u2: f32, inv_width: f32, inv_height: f32) -> (f32, f32) {
    (u1 * 2.0 * inv_width, u2 * 2.0 * inv_height)
}

/// The `2` forgotten: only the middle half of the pixel.
fn offset_without_the_two(u1: f32, u2: f32, inv_width: f32, inv_height: f32) -> (f32, f32) {
    ((u1 - 0.5) * inv_width, (u2 - 0.5) * inv_height)
}

/// `1/W` and `1/H` swapped.
fn offset_sizes_swapped(u1: f32, u2: f32, inv_width: f32, inv_height: f32) -> (f32, f32) {
    ((u1 - 0.5) * 2.0 * inv_height, (u2 - 0.5) * 2.0 * inv_width)
}

/// One uniform number for both axes: every sample on the pixel's diagonal.
fn offset_one_number(u1: f32, _u2: f32, inv_width: f32, inv_height: f32) -> (f32, f32) {
    ((u1 - 0.5) * 2.0 * inv_width, (u1 - 0.5) * 2.0 * inv_height)
}

// ---- jittered_offset ---------------------------------------------------------------------------

/// Every sample at its stratum's centre: stratified, but not random at all.
fn jittered_at_the_centres(index: u32, k: u32, _u1: f32, _u2: f32, inv_width: f32, inv_height: f32) -> (f32, f32) {
    let (sx, sy) = ((index % k) as f32, ((index / k) % k) as f32);
    let k = k as f32;
    pixel_offset((sx + 0.5) / k, (sy + 0.5) / k, inv_width, inv_height)
}

/// Both stratum coordinates from `index % k`: the diagonal strata get `k` samples each, the others
/// none.
fn jittered_strata_on_the_diagonal(
    index: u32,
    k: u32,
    u1: f32,
    u2: f32,
    inv_width: f32,
    inv_height: f32,
) -> (f32, f32) {
    let (sx, sy) = ((index % k) as f32, (index % k) as f32);
    let k = k as f32;
    pixel_offset((sx + u1) / k, (sy + u2) / k, inv_width, inv_height)
}

/// The uniform numbers not shrunk to the stratum: `sx / k + u1` leaves the stratum, and the pixel.
fn jittered_not_shrunk(index: u32, k: u32, u1: f32, u2: f32, inv_width: f32, inv_height: f32) -> (f32, f32) {
    let (sx, sy) = ((index % k) as f32, ((index / k) % k) as f32);
    let k = k as f32;
    pixel_offset(sx / k + u1, sy / k + u2, inv_width, inv_height)
}

/// One uniform number for both axes inside the stratum: each sample on its stratum's diagonal.
/// Every stratum still gets one sample.
fn jittered_one_number(index: u32, k: u32, u1: f32, _u2: f32, inv_width: f32, inv_height: f32) -> (f32, f32) {
    let (sx, sy) = ((index % k) as f32, ((index / k) % k) as f32);
    let k = k as f32;
    pixel_offset((sx + u1) / k, (sy + u1) / k, inv_width, inv_height)
}

fn with_centre(f: fn(u32, u32, u32, u32) -> (f32, f32)) -> PixelSampling {
    PixelSampling { pixel_centre: f, ..REFERENCE }
}

fn with_offset(f: fn(f32, f32, f32, f32) -> (f32, f32)) -> PixelSampling {
    PixelSampling { pixel_offset: f, ..REFERENCE }
}

fn with_jittered(f: fn(u32, u32, f32, f32, f32, f32) -> (f32, f32)) -> PixelSampling {
    PixelSampling { jittered_offset: f, ..REFERENCE }
}

#[test]
fn the_solution_passes_every_check() {
    assert_reference_passes::<PixelSampling>("step 01's solution");
}

#[test]
fn every_mutant_is_caught() {
    let mut tally = Tally::new("step 01");
    tally.caught_meant(&[
        ("pixel_centre without + 1/2", with_centre(centre_at_the_corner), &["pixel_centre_is_the_middle_of_the_pixel"]),
        (
            "pixel_centre with i and j swapped",
            with_centre(centre_rows_for_columns),
            &["pixel_centre_is_the_middle_of_the_pixel"],
        ),
        (
            "pixel_centre with W and H swapped",
            with_centre(centre_width_for_height),
            &["pixel_centre_is_the_middle_of_the_pixel"],
        ),
        (
            "pixel_centre with W/2 in integers",
            with_centre(centre_integer_half),
            &["pixel_centre_is_the_middle_of_the_pixel"],
        ),
        (
            "pixel_offset without - 0.5",
            with_offset(offset_without_the_half),
            &["pixel_offset_stays_in_the_pixel", "the_kernel_samples_the_whole_pixel"],
        ),
        (
            "pixel_offset without * 2",
            with_offset(offset_without_the_two),
            &["pixel_offset_stays_in_the_pixel", "the_kernel_samples_the_whole_pixel"],
        ),
        (
            "pixel_offset with 1/W and 1/H swapped",
            with_offset(offset_sizes_swapped),
            &["pixel_offset_stays_in_the_pixel"],
        ),
        (
            "pixel_offset with u1 for both axes",
            with_offset(offset_one_number),
            &["pixel_offset_is_uniform_over_the_pixel"],
        ),
        (
            "jittered_offset at the strata's centres",
            with_jittered(jittered_at_the_centres),
            &["jittered_offset_is_uniform_within_each_stratum"],
        ),
        (
            "jittered_offset with both strata coordinates from index % k",
            with_jittered(jittered_strata_on_the_diagonal),
            &["jittered_offset_gives_each_stratum_one_sample"],
        ),
        (
            "jittered_offset with u not divided by k",
            with_jittered(jittered_not_shrunk),
            &["jittered_offset_gives_each_stratum_one_sample"],
        ),
        (
            "jittered_offset with u1 for both axes",
            with_jittered(jittered_one_number),
            &["jittered_offset_is_uniform_within_each_stratum"],
        ),
    ]);
    tally.print();
}

// ---- correct alternatives ----------------------------------------------------------------------

/// The centre as the mean of the pixel's two edges, `-1 + (2j + 1)/W`.
fn centre_from_the_edges(i: u32, j: u32, width: u32, height: u32) -> (f32, f32) {
    ((2 * j + 1) as f32 / width as f32 - 1.0, (2 * i + 1) as f32 / height as f32 - 1.0)
}

/// `u2` for x and `u1` for y, and each axis mirrored: `(1/2 - u) 2/W`, which reaches the far edge
/// `+1/W` at `u = 0` and never the near one (`keep_in_pixel` takes care of the far edge).
fn offset_mirrored_v_before_u(u1: f32, u2: f32, inv_width: f32, inv_height: f32) -> (f32, f32) {
    ((0.5 - u2) * 2.0 * inv_width, (0.5 - u1) * 2.0 * inv_height)
}

/// Strata visited column by column (index `k·column + row`), with `u2` for x and `u1` for y, and
/// the offset written out from the stratum's corner instead of through `pixel_offset`.
fn jittered_column_major_v_before_u(
    index: u32,
    k: u32,
    u1: f32,
    u2: f32,
    inv_width: f32,
    inv_height: f32,
) -> (f32, f32) {
    let (sx, sy) = ((index / k) as f32, (index % k) as f32);
    let k = k as f32;
    let corner = (-inv_width, -inv_height);
    let (cell_w, cell_h) = (2.0 * inv_width / k, 2.0 * inv_height / k);
    (corner.0 + (sx + u2) * cell_w, corner.1 + (sy + u1) * cell_h)
}

/// Strata in reverse order, from the top-right one down.
fn jittered_reversed(index: u32, k: u32, u1: f32, u2: f32, inv_width: f32, inv_height: f32) -> (f32, f32) {
    step01_pixel_sampling::jittered_offset(k * k - 1 - index, k, u1, u2, inv_width, inv_height)
}

#[test]
fn a_centre_from_the_pixels_edges_is_accepted() {
    assert_accepted("pixel_centre as -1 + (2j + 1)/W", with_centre(centre_from_the_edges));
}

#[test]
fn a_mirrored_offset_drawing_v_before_u_is_accepted() {
    assert_accepted("pixel_offset mirrored, u2 for x", with_offset(offset_mirrored_v_before_u));
}

#[test]
fn jittered_strata_column_by_column_drawing_v_before_u_are_accepted() {
    assert_accepted("jittered_offset column-major, u2 for x", with_jittered(jittered_column_major_v_before_u));
}

#[test]
fn jittered_strata_in_reverse_order_are_accepted() {
    assert_accepted("jittered_offset in reverse order", with_jittered(jittered_reversed));
}
