use super::*;
use image::{GrayImage, Luma, Rgb, RgbImage};

/// The Yamabico profile (cameras/yamabico-thresholds.ron), as shipped.
pub(crate) fn thresholds() -> crate::thresholds::Thresholds {
    // In the thesis camera's pixels (its angles of view resolved).
    crate::thresholds::Thresholds::yamabico()
}

fn params() -> LineParams {
    LineParams::from_thresholds(&thresholds())
}

/// A tiny deterministic generator (xorshift) for test noise.
pub(crate) struct Noise(pub(crate) u64);
impl Noise {
    pub(crate) fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn grey_image(w: u32, h: u32, mut f: impl FnMut(u32, u32) -> f64) -> GrayImage {
    GrayImage::from_fn(w, h, |x, y| Luma([f(x, y).round().clamp(0.0, 255.0) as u8]))
}

#[test]
fn grey_uses_ntsc_weights() {
    let img = RgbImage::from_fn(4, 1, |x, _| match x {
        0 => Rgb([255, 0, 0]),
        1 => Rgb([0, 255, 0]),
        2 => Rgb([0, 0, 255]),
        _ => Rgb([255, 255, 255]),
    });
    let g = grey(&img);
    // 0.299 * 255 = 76.2, 0.587 * 255 = 149.7, 0.114 * 255 = 29.1.
    assert_eq!(g.as_raw(), &vec![76, 150, 29, 255]);
}

#[test]
fn grey_matches_the_ntsc_formula_everywhere() {
    // Odd width (a pixel left over after the two-pixel blocks), noisy colours.
    let mut n = Noise(7);
    let img = RgbImage::from_fn(37, 5, |_, _| {
        Rgb([
            (255.0 * n.next()) as u8,
            (255.0 * n.next()) as u8,
            (255.0 * n.next()) as u8,
        ])
    });
    let g = grey(&img);
    for (x, y, p) in img.enumerate_pixels() {
        let [r, gr, b] = p.0.map(|c| c as f64);
        let want = 0.299 * r + 0.587 * gr + 0.114 * b;
        let got = g.get_pixel(x, y).0[0] as f64;
        // Rounded to the nearest level (fixed-point weights are within 1e-5 of NTSC's).
        assert!(
            (got - want).abs() <= 0.5 + 0.01,
            "({x}, {y}): {got} vs {want}"
        );
    }
}

#[test]
fn sobel_of_a_step_is_four_times_the_step() {
    // Dark left half, bright right half: step of 10 between columns 4 and 5.
    let g = grey_image(10, 5, |x, _| if x >= 5 { 60.0 } else { 50.0 });
    let gr = gradient(&g);
    let at = |x: usize, y: usize| (gr.magnitude[y * 10 + x], gr.direction[y * 10 + x]);
    for x in [4, 5] {
        let (m, d) = at(x, 2);
        assert!((m - 40.0).abs() < 1e-4, "magnitude {m}");
        // Intensity rises to the right: direction 0.
        assert!(d.abs() < 1e-6);
    }
    assert_eq!(at(2, 2).0, 0.0);
    // Brightness rising upward on the screen points the gradient at +pi/2 (thesis: dy = above - below).
    let g = grey_image(5, 10, |_, y| if y < 5 { 60.0 } else { 50.0 });
    let d = gradient(&g).direction[4 * 5 + 2];
    assert!((d - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
    // The thesis's gradient image: black above C1.
    let e = edge_image(&gradient(&g), 7.6);
    assert_eq!(e.get_pixel(2, 4).0[0], 0);
    assert_eq!(e.get_pixel(2, 1).0[0], 255);
}

/// A filled rectangle on a plain background: columns [x0, x1), rows [y0, y1).
fn rectangle(x0: u32, x1: u32, y0: u32, y1: u32) -> GrayImage {
    grey_image(646, 486, |x, y| {
        if (x0..x1).contains(&x) && (y0..y1).contains(&y) {
            180.0
        } else {
            60.0
        }
    })
}

#[test]
fn filled_rectangle_gives_its_four_edges() {
    let (x0, x1, y0, y1) = (200u32, 331u32, 120u32, 277u32);
    let lines = LineExtractor::new().lines(&rectangle(x0, x1, y0, y1), &params());
    assert_eq!(lines.len(), 4, "{lines:#?}");
    let (x0, x1, y0, y1) = (x0 as f64, x1 as f64, y0 as f64, y1 as f64);
    let find = |o: Orientation, at: f64| {
        lines
            .iter()
            .find(|l| {
                l.orientation == o
                    && match o {
                        Orientation::Vertical => (l.mid().x - at).abs() < 3.0,
                        _ => (l.mid().y - at).abs() < 3.0,
                    }
            })
            .unwrap_or_else(|| panic!("no {o:?} line at {at}: {lines:#?}"))
    };
    // Edges lie on the pixel boundaries: x = x0 and x1, y = y0 and y1.
    for at in [x0, x1] {
        let l = find(Orientation::Vertical, at);
        assert!(
            (l.p1.x - at).abs() < 0.05 && (l.p2.x - at).abs() < 0.05,
            "{l:?}"
        );
        assert!(l.phi.abs() < 1e-3, "{l:?}");
        // p1 is the top end; the ends reach the corners within 1.5 px.
        assert!(
            (l.p1.y - y0).abs() < 1.5 && (l.p2.y - y1).abs() < 1.5,
            "{l:?}"
        );
        assert!(l.thickness < 0.05);
    }
    for at in [y0, y1] {
        let l = find(Orientation::Horizontal, at);
        assert!(
            (l.p1.y - at).abs() < 0.05 && (l.p2.y - at).abs() < 0.05,
            "{l:?}"
        );
        assert!(
            (l.phi.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-3,
            "{l:?}"
        );
        // p1 is the left end.
        assert!(
            (l.p1.x - x0).abs() < 1.5 && (l.p2.x - x1).abs() < 1.5,
            "{l:?}"
        );
        assert!(((l.length_px) - (x1 - x0)).abs() < 3.0);
    }
}

#[test]
fn rgb_rectangle_through_the_public_entry_point() {
    let img = RgbImage::from_fn(100, 80, |x, y| {
        if (30..70).contains(&x) && (20..60).contains(&y) {
            Rgb([200, 40, 40])
        } else {
            Rgb([20, 20, 90])
        }
    });
    let lines = image_lines(&img, &params());
    assert_eq!(lines.len(), 4);
    assert_eq!(
        lines
            .iter()
            .filter(|l| l.orientation == Orientation::Vertical)
            .count(),
        2
    );
}

#[test]
fn slanted_edge_has_the_right_normal() {
    // Bright where the normal (cos 30, sin 30), y up, points: a straight edge at 30 deg
    // normal, i.e. the line runs at 120 deg. Sampled at pixel centres, no antialiasing.
    let (phi, cx, cy) = (30f64.to_radians(), 323.0, 243.0);
    let g = grey_image(646, 486, |x, y| {
        let (px, py) = (x as f64 + 0.5 - cx, -(y as f64 + 0.5 - cy));
        let d = px * phi.cos() + py * phi.sin();
        if d > 0.0 && px.abs() < 150.0 && py.abs() < 150.0 {
            170.0
        } else {
            70.0
        }
    });
    let lines = LineExtractor::new().lines(&g, &params());
    let l = lines
        .iter()
        .max_by(|a, b| a.length_px.total_cmp(&b.length_px))
        .expect("a line");
    assert_eq!(l.orientation, Orientation::Diagonal);
    assert!(
        (l.phi - phi).abs() < 0.5f64.to_radians(),
        "phi {} deg",
        l.phi.to_degrees()
    );
    // The line passes through the centre (the edge's offset is zero), to within half a pixel.
    let (nx, ny) = (phi.cos(), -phi.sin());
    let off = (l.mid().x - cx) * nx + (l.mid().y - cy) * ny;
    assert!(off.abs() < 0.5, "offset {off}");
    // p1 is the left end.
    assert!(l.p1.x < l.p2.x);
}

#[test]
fn noisy_gradient_gives_no_lines() {
    // A smooth ramp (0.25 grey level per pixel) under uniform noise of
    // several amplitudes: many pixels pass C1, but their directions are
    // random, so no region is long, thin and consistent.
    for amp in [4.0, 8.0, 20.0, 40.0] {
        let mut n = Noise(0x9e37_79b9_7f4a_7c15);
        let g = grey_image(646, 486, |x, _| {
            40.0 + 0.25 * x as f64 + amp * (n.next() - 0.5)
        });
        let lines = LineExtractor::new().lines(&g, &params());
        assert!(
            lines.is_empty(),
            "noise +-{}: {} lines, e.g. {:?}",
            amp / 2.0,
            lines.len(),
            lines.first()
        );
    }
}

#[test]
fn thick_blob_is_rejected_by_c3() {
    // A square patch of steady gradient (a ramp of 3 levels per pixel): every
    // pixel is an edge pixel with the same direction, one square region.
    let g = grey_image(200, 200, |x, y| {
        if (50..110).contains(&x) && (50..110).contains(&y) {
            20.0 + 3.0 * (x - 50) as f64
        } else {
            0.0
        }
    });
    // C3 alone: no refit of thick regions, no a-contrario validation.
    let mut p = LineParams {
        refit_iterations: 0,
        nfa_log10_max: f64::INFINITY,
        ..params()
    };
    // The ramp's gradient is 4 x 3 = 12 grey levels: below the shipped C1;
    // this test is about C3, so let every ramp pixel be an edge pixel.
    p.gradient_magnitude_min = 7.6;
    let thin = LineExtractor::new().lines(&g, &p);
    assert!(thin.iter().all(|l| l.thickness <= p.thickness_max));
    assert!(
        !thin.iter().any(|l| l.pixels > 2000),
        "the blob passed C3: {thin:?}"
    );
    // With C3 relaxed to 1.0 ("permits a square blob") the blob becomes a line.
    p.thickness_max = 1.0;
    let all = LineExtractor::new().lines(&g, &p);
    let blob = all
        .iter()
        .find(|l| l.pixels > 2000)
        .expect("the blob with C3 = 1");
    assert!(blob.thickness > 0.8, "{blob:?}");
}

#[test]
fn c4_and_c5_reject_short_edges() {
    // A 6 x 6 square: each edge region is ~10 pixels and ~7 px long, and fairly
    // thick for its length (rho ~ 0.25), so relax C3 to see C4 and C5 at work.
    let mut p = LineParams {
        thickness_max: 0.5,
        pixels_min: 15,
        length_min_px: 10.0,
        refit_iterations: 0,
        nfa_log10_max: f64::INFINITY,
        ..params()
    };
    let g = grey_image(40, 40, |x, y| {
        if (10..16).contains(&x) && (10..16).contains(&y) {
            200.0
        } else {
            0.0
        }
    });
    assert!(LineExtractor::new().lines(&g, &p).is_empty());
    p.pixels_min = 2;
    assert!(
        LineExtractor::new().lines(&g, &p).is_empty(),
        "C5 alone still rejects them"
    );
    p.length_min_px = 3.0;
    assert!(!LineExtractor::new().lines(&g, &p).is_empty());
}

#[test]
fn orientation_classes() {
    let p = params();
    assert_eq!(p.orientation(3.9f64.to_radians()), Orientation::Vertical);
    assert_eq!(p.orientation(-3.9f64.to_radians()), Orientation::Vertical);
    assert_eq!(p.orientation(4.1f64.to_radians()), Orientation::Diagonal);
    assert_eq!(p.orientation(86.6f64.to_radians()), Orientation::Horizontal);
    assert_eq!(
        p.orientation(-86.6f64.to_radians()),
        Orientation::Horizontal
    );
    assert_eq!(p.orientation(86.4f64.to_radians()), Orientation::Diagonal);
}

#[test]
fn extractor_reuse_gives_identical_results() {
    let mut ex = LineExtractor::new();
    let a = ex.lines(&rectangle(100, 200, 100, 200), &params());
    let _ = ex.lines(&rectangle(300, 310, 50, 400), &params());
    let b = ex.lines(&rectangle(100, 200, 100, 200), &params());
    assert_eq!(a, b);
}

#[test]
fn extractor_reuse_across_shapes_of_one_pixel_count() {
    // 60 x 40 then 40 x 60: the same number of pixels, other borders. A
    // stale border cell would be an edge pixel on the next frame's border
    // (and its neighbour look-up would leave the image).
    let frame = |w: u32, h: u32| {
        image::RgbImage::from_fn(w, h, |x, y| {
            if (x + y) % 7 < 3 {
                image::Rgb([250, 20, 20])
            } else {
                image::Rgb([5, 200, 240])
            }
        })
    };
    let mut ex = LineExtractor::new();
    let p = params();
    let wide = frame(60, 40);
    let tall = frame(40, 60);
    let fresh = LineExtractor::new().lines_rgb(&tall, &p);
    let _ = ex.lines_rgb(&wide, &p);
    assert_eq!(ex.lines_rgb(&tall, &p), fresh);
    // The per-thread extractor behind `image_lines` gives the same as a fresh one.
    let _ = image_lines(&wide, &p);
    assert_eq!(image_lines(&tall, &p), fresh);
}

#[test]
fn degenerate_images_give_no_lines() {
    for (w, h) in [(0, 0), (1, 1), (2, 50), (50, 2), (3, 3)] {
        assert!(
            LineExtractor::new()
                .lines(&GrayImage::new(w, h), &params())
                .is_empty()
        );
    }
}

#[test]
fn antialiased_edge_is_within_half_a_pixel() {
    // Left edge at x = 100.3: pixel 100 is 70% covered. (The antialiased
    // corners also turn the gradient smoothly from the side to the top edge:
    // chaining neighbours pairwise alone let the three edges merge into one
    // region that C3 rejected; the bound on the region's mean direction
    // keeps them apart.) The region's moments
    // count pixels (m00 is the number of pixels, as in the thesis), not
    // gradient weight, so a partial pixel moves the line by whole-pixel steps
    // of the region's shape: accuracy is half a pixel, not better.
    for edge in [100.0, 100.3, 100.5, 100.8] {
        let g = grey_image(646, 486, |x, y| {
            let cover = (x as f64 + 1.0 - edge).clamp(0.0, 1.0);
            if (100..300).contains(&y) && (x as f64) < 400.0 {
                60.0 + 120.0 * cover
            } else {
                60.0
            }
        });
        let lines = LineExtractor::new().lines(&g, &params());
        let l = lines
            .iter()
            .find(|l| l.orientation == Orientation::Vertical && l.mid().x < 200.0)
            .unwrap_or_else(|| panic!("edge {edge}: no left edge in {lines:#?}"));
        assert!(
            (l.mid().x - edge).abs() <= 0.5,
            "edge {edge}: line at {}",
            l.mid().x
        );
    }
}

mod props {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

        /// Any rectangle of fair size and contrast gives exactly its four edges,
        /// on the pixel boundaries.
        #[test]
        fn rectangles_give_their_edges(x0 in 25u32..300, y0 in 25u32..200, w in 25u32..300, h in 25u32..250, fg in 0u8..=255, bg in 0u8..=255) {
            // "Fair contrast": a step of s grey levels has Sobel magnitude 4 s,
            // which must clear the shipped C1 (76) with room: s >= 25.
            prop_assume!((fg as i32 - bg as i32).abs() >= 25);
            let (x1, y1) = ((x0 + w).min(620), (y0 + h).min(460));
            prop_assume!(x1 - x0 >= 25 && y1 - y0 >= 25);
            let g = grey_image(646, 486, |x, y| if (x0..x1).contains(&x) && (y0..y1).contains(&y) { fg as f64 } else { bg as f64 });
            let lines = LineExtractor::new().lines(&g, &params());
            prop_assert_eq!(lines.len(), 4, "{:?}", lines);
            for l in &lines {
                match l.orientation {
                    Orientation::Vertical => prop_assert!([x0, x1].iter().any(|&x| (l.mid().x - x as f64).abs() < 0.1), "{:?}", l),
                    Orientation::Horizontal => prop_assert!([y0, y1].iter().any(|&y| (l.mid().y - y as f64).abs() < 0.1), "{:?}", l),
                    Orientation::Diagonal => prop_assert!(false, "diagonal {:?}", l),
                }
            }
        }

        /// Arbitrary small images and parameters never panic, and every line
        /// obeys C3-C5.
        #[test]
        fn arbitrary_images_never_panic(w in 0u32..40, h in 0u32..40, seed in any::<u64>(), c1 in 0.0f64..200.0, c2 in 1.0f64..180.0, c3 in 0.01f64..1.0, c4 in 2u32..50, c5 in 0.5f64..30.0) {
            let mut n = Noise(seed | 1);
            let g = grey_image(w, h, |_, _| 255.0 * n.next());
            let p = LineParams { gradient_magnitude_min: c1, direction_difference_max: c2.to_radians(), thickness_max: c3, pixels_min: c4, length_min_px: c5, ..params() };
            for l in LineExtractor::new().lines(&g, &p) {
                prop_assert!(l.thickness <= c3 && l.pixels >= c4 && l.length_px >= c5);
                prop_assert!(l.p1.x.is_finite() && l.p2.y.is_finite());
            }
        }
    }
}
#[test]
fn aliased_slanted_edges_stay_whole() {
    // Staircase (unantialiased) edges at several normal directions: the Sobel
    // direction wobbles along the steps, yet each edge is one line with its phi.
    for deg in [10.0f64, 30.0, 45.0, 60.0] {
        let (phi, cx, cy) = (deg.to_radians(), 323.0, 243.0);
        let g = grey_image(646, 486, |x, y| {
            let (px, py) = (x as f64 + 0.5 - cx, -(y as f64 + 0.5 - cy));
            let d = px * phi.cos() + py * phi.sin();
            if d > 0.0 && px.abs() < 150.0 && py.abs() < 150.0 {
                170.0
            } else {
                70.0
            }
        });
        let lines = LineExtractor::new().lines(&g, &params());
        let diag: Vec<&ImageLine> = lines
            .iter()
            .filter(|l| l.orientation == Orientation::Diagonal)
            .collect();
        assert_eq!(diag.len(), 1, "{deg} deg: {diag:?}");
        // Its length within the 300 px square: 300 / cos(deg) up to the diagonal 424.
        let expect = (300.0 / phi.cos())
            .min(300.0 / phi.sin())
            .min(300.0 * 2f64.sqrt());
        assert!(
            (diag[0].length_px - expect).abs() < 4.0,
            "{deg} deg: length {} vs {expect}",
            diag[0].length_px
        );
        assert!(
            (diag[0].phi - phi).abs() < 0.3f64.to_radians(),
            "{deg} deg: phi {}",
            diag[0].phi.to_degrees()
        );
    }
}

/// Permissive C1-C5 (low contrast, short lines, thick regions allowed), at
/// which sensor noise alone makes regions that pass them.
fn permissive(nfa_log10_max: f64) -> LineParams {
    LineParams {
        gradient_magnitude_min: 24.0,
        gradient_magnitude_low: 12.0,
        thickness_max: 0.35,
        pixels_min: 10,
        length_min_px: 8.0,
        nfa_log10_max,
        ..params()
    }
}

/// The a-contrario promise: on pure noise (no structure) the expected
/// number of lines kept is below 10^nfa_log10_max = 1 per image, while the
/// same permissive C1-C5 without the validation keep chance chains.
#[test]
fn validation_keeps_no_lines_on_pure_noise() {
    let (mut with, mut without) = (0, 0);
    for seed in 1..=6u64 {
        let mut n = Noise(0x9e37_79b9_7f4a_7c15 ^ seed);
        let g = grey_image(320, 240, |_, _| 128.0 + 24.0 * (n.next() - 0.5));
        with += LineExtractor::new().lines(&g, &permissive(0.0)).len();
        without += LineExtractor::new()
            .lines(&g, &permissive(f64::INFINITY))
            .len();
    }
    assert!(without >= 6, "without validation: {without} lines");
    // Six images at fewer than one false line each, in expectation.
    assert!(with <= 2, "with validation: {with} lines");
}

/// A straight step of only 6 grey levels (a Sobel magnitude of 24, just
/// above the permissive C1) under noise of +-3 levels is kept whole: every
/// pixel of its rectangle is aligned with its normal, far beyond what
/// chance gives (n ln 8 against 2.5 ln(W H)).
#[test]
fn validation_keeps_a_faint_straight_edge() {
    let mut n = Noise(0x5151_5151);
    let g = grey_image(320, 240, |x, _| {
        100.0 + if x >= 160 { 6.0 } else { 0.0 } + 6.0 * (n.next() - 0.5)
    });
    let p = LineParams {
        gradient_magnitude_min: 20.0,
        ..permissive(0.0)
    };
    let lines = LineExtractor::new().lines(&g, &p);
    // The noise breaks the edge into pieces; together they cover most of
    // its 238 interior rows, every one on the step, and nothing else passes.
    assert!(!lines.is_empty());
    for l in &lines {
        assert!((l.mid().x - 160.0).abs() < 0.5, "{l:?}");
        assert_eq!(l.orientation, Orientation::Vertical, "{l:?}");
    }
    let covered: f64 = lines.iter().map(|l| l.length_px).sum();
    assert!(covered > 180.0, "{covered} px of 238: {lines:?}");
}

/// An edge with a bend: a bright region whose left side runs straight
/// down column 100 for 120 rows and then leans 40 deg for 12 rows. The
/// pairwise and mean direction tests let the region grow round the soft
/// bend, and its equivalent ellipse is then too thick for a strict C3.
/// Without the refit that region gives no line; refitted to its pixels
/// within 1.5 px of the axis, it gives the straight part: vertical, on
/// x = 100 within half a pixel, about 120 px long.
#[test]
fn refit_recovers_the_straight_part_of_a_bent_edge() {
    let g = grey_image(240, 200, |x, y| {
        let (x, y) = (x as f64 + 0.5, y as f64 + 0.5);
        // The boundary's column at row y: straight to row 150, then leaning.
        let edge = if y < 150.0 {
            100.0
        } else {
            100.0 + (y - 150.0) * 40f64.to_radians().tan()
        };
        if (30.0..162.0).contains(&y) && x >= edge {
            180.0
        } else {
            40.0
        }
    });
    let base = LineParams {
        thickness_max: 0.02,
        nfa_log10_max: f64::INFINITY,
        inlier_distance_px: 1.5,
        ..params()
    };
    let vertical_at_100 = |lines: &[ImageLine]| -> Vec<ImageLine> {
        lines
            .iter()
            .filter(|l| l.orientation == Orientation::Vertical && (l.mid().x - 100.0).abs() < 3.0)
            .cloned()
            .collect()
    };
    let none = LineExtractor::new().lines(
        &g,
        &LineParams {
            refit_iterations: 0,
            ..base
        },
    );
    assert!(vertical_at_100(&none).is_empty(), "{none:?}");
    let refit = LineExtractor::new().lines(
        &g,
        &LineParams {
            refit_iterations: 2,
            ..base
        },
    );
    let v = vertical_at_100(&refit);
    assert_eq!(v.len(), 1, "{refit:?}");
    assert!((v[0].mid().x - 100.0).abs() < 0.5, "{:?}", v[0]);
    assert!((v[0].length_px - 120.0).abs() < 6.0, "{:?}", v[0]);
}

/// A line is vertical by its angle to the plumb line through it: 8 deg
/// down, 500 px left of and 100 px below the principal point, a world-vertical edge leans
/// about 5.4 deg, past the 4 deg tolerance, and an image column there
/// leans as much the other way.
#[test]
fn lines_are_classed_vertical_against_the_plumb_line_through_them() {
    let p = params();
    let mut cam = crate::camera::tests::yamabico();
    cam.tilt_down = 8f64.to_radians();
    cam.fx = 762.7;
    cam.fy = 762.7;
    let line = |a: Pixel, b: Pixel, o: Orientation| ImageLine {
        p1: a,
        p2: b,
        phi: 0.0,
        thickness: 0.01,
        length_px: (b.x - a.x).hypot(b.y - a.y),
        pixels: 100,
        orientation: o,
    };
    let mid = Pixel {
        x: cam.cx - 500.0,
        y: cam.cy + 100.0,
    };
    let (px, py) = cam.plumb_direction_for(cam.optical_up(), mid);
    assert!((px.atan2(py).to_degrees() - 5.36).abs() < 0.01);
    let along = |s: f64| Pixel {
        x: mid.x + s * px,
        y: mid.y + s * py,
    };
    // The fit classed the plumb edge diagonal and ordered it left end first
    // (here the top end is the left one); the column vertical.
    let column = |s: f64| Pixel {
        x: mid.x,
        y: mid.y + s,
    };
    let mut lines = vec![
        line(along(-80.0), along(80.0), Orientation::Diagonal),
        line(column(-80.0), column(80.0), Orientation::Vertical),
        line(along(80.0), along(-80.0), Orientation::Diagonal),
    ];
    orient_to_plumb(&mut lines, &cam, &p);
    assert_eq!(lines[0].orientation, Orientation::Vertical);
    assert_eq!(lines[1].orientation, Orientation::Diagonal);
    // Top end first once vertical: the third was given bottom end first
    // and is reordered.
    assert_eq!(lines[2].orientation, Orientation::Vertical);
    assert!(lines[2].p1.y < lines[2].p2.y);
    // A level camera leaves every line as it was, bit for bit.
    cam.tilt_down = 0.0;
    let mut same = lines.clone();
    orient_to_plumb(&mut same, &cam, &p);
    assert_eq!(same, lines);
}
