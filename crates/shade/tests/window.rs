//! `render_window` against `render`: every pixel of a window is the whole render's, bit for
//! bit, whatever the window (odd edges, single pixels, bands), the tile size, the samples per
//! pixel, the thread count and the precision; and the counting pass of windows that split the
//! image sums to the whole image's counts.

use accel::{AccelKind, AccelParams};
use shade::{Control, Film, Precision, Rendered, Settings, Window, F32, F64};
use std::path::Path;

fn example() -> scene::Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/example.nff");
    scene::load(&path).expect("the example scene loads")
}

fn bits(film: &Film) -> Vec<[u32; 3]> {
    film.pixels()
        .iter()
        .map(|p| p.to_array().map(f32::to_bits))
        .collect()
}

/// The pixels of `window` cut out of a whole-image film.
fn cut(film: &Film, w: &Window) -> Vec<[u32; 3]> {
    let mut out = Vec::new();
    for y in w.y0..w.y1 {
        for x in w.x0..w.x1 {
            out.push(film.get(x, y).to_array().map(f32::to_bits));
        }
    }
    out
}

fn in_pool<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

fn windows_match_the_whole_render<P: Precision>() {
    let (width, height) = (37, 23);
    let scene = example();
    let world = P::world(&scene).unwrap();
    let camera = P::camera(scene.camera.as_ref(), &world, width, height).unwrap();
    let accel = P::build_accel(AccelKind::Kd, &world, &AccelParams::default());
    let windows = [
        Window::full(width, height),
        Window {
            x0: 1,
            x1: 36,
            y0: 3,
            y1: 22,
        },
        Window {
            x0: 5,
            x1: 6,
            y0: 7,
            y1: 8,
        },
        Window {
            x0: 13,
            x1: 30,
            y0: 0,
            y1: 1,
        },
        Window {
            x0: 0,
            x1: 1,
            y0: 0,
            y1: 23,
        },
        Window {
            x0: 15,
            x1: 33,
            y0: 9,
            y1: 18,
        },
        Window {
            x0: 0,
            x1: 37,
            y0: 11,
            y1: 17,
        },
    ];
    for (spp, tile_size) in [(1, 16), (3, 5), (4, 32)] {
        let settings = Settings {
            spp,
            tile_size,
            ..Settings::default()
        };
        let full = P::render(&world, &accel, &camera, &settings, Control::default()).unwrap();
        for threads in [1, 2] {
            for w in &windows {
                let done = std::sync::atomic::AtomicUsize::new(0);
                let progress = |n: usize| {
                    done.fetch_max(n, std::sync::atomic::Ordering::Relaxed);
                };
                let control = Control {
                    progress: Some(&progress),
                    cancel: None,
                    on_tile: None,
                };
                let part: Rendered = in_pool(threads, || {
                    P::render_window(&world, &accel, &camera, w, &settings, control).unwrap()
                });
                assert_eq!(
                    (part.film.width(), part.film.height()),
                    (w.width(), w.height())
                );
                assert_eq!(
                    bits(&part.film),
                    cut(&full.film, w),
                    "{:?} spp {spp} tile {tile_size} threads {threads} window {w}",
                    P::default()
                );
                assert_eq!(
                    part.stats.rays.primary,
                    u64::from(w.width() * w.height() * spp)
                );
                assert_eq!(done.into_inner(), settings.window_tile_count(w), "{w}");
            }
        }
    }
}

#[test]
fn windows_match_the_whole_render_in_f32() {
    windows_match_the_whole_render::<F32>();
}

#[test]
fn windows_match_the_whole_render_in_f64() {
    windows_match_the_whole_render::<F64>();
}

#[test]
fn counted_windows_sum_to_the_whole_image() {
    let (width, height) = (29, 19);
    let scene = example();
    let world = F32::world(&scene).unwrap();
    let camera = F32::camera(scene.camera.as_ref(), &world, width, height).unwrap();
    let accel = F32::build_accel(AccelKind::Kd, &world, &AccelParams::default());
    let settings = Settings::default();
    let whole = F32::count_work(&world, &accel, &camera, &settings, Control::default()).unwrap();
    // Bands of odd heights, the last one split in two columns.
    let parts = [
        Window {
            x0: 0,
            x1: 29,
            y0: 0,
            y1: 7,
        },
        Window {
            x0: 0,
            x1: 29,
            y0: 7,
            y1: 12,
        },
        Window {
            x0: 0,
            x1: 10,
            y0: 12,
            y1: 19,
        },
        Window {
            x0: 10,
            x1: 29,
            y0: 12,
            y1: 19,
        },
    ];
    let mut sum = shade::RenderStats::default();
    for w in &parts {
        let part =
            F32::count_work_window(&world, &accel, &camera, w, &settings, Control::default())
                .unwrap();
        assert_eq!(bits(&part.film), cut(&whole.film, w), "{w}");
        sum += part.stats;
    }
    assert_eq!(sum, whole.stats);
    assert!(sum.work.intersection_tests > 0);
}

#[test]
fn window_geometry() {
    let w = Window {
        x0: 3,
        x1: 9,
        y0: 2,
        y1: 4,
    };
    assert_eq!((w.width(), w.height()), (6, 2));
    assert!(w.fits(9, 4) && !w.fits(8, 4) && !w.fits(9, 3));
    assert!(!Window {
        x0: 4,
        x1: 4,
        y0: 0,
        y1: 1
    }
    .fits(9, 9));
    assert!(Window {
        x0: 5,
        x1: 2,
        y0: 0,
        y1: 1
    }
    .is_empty());
    let other = Window {
        x0: 8,
        x1: 12,
        y0: 3,
        y1: 5,
    };
    assert_eq!(
        w.intersection(&other),
        Window {
            x0: 8,
            x1: 9,
            y0: 3,
            y1: 4
        }
    );
    assert!(w.overlaps(&other));
    assert!(!w.overlaps(&Window {
        x0: 9,
        x1: 12,
        y0: 0,
        y1: 4
    }));
    assert_eq!(w.to_string(), "x 3..9, y 2..4");
    let s = Settings {
        tile_size: 4,
        ..Settings::default()
    };
    // Columns 3..9 touch tiles 0, 1 and 2; rows 2..4 tile 0 only.
    assert_eq!(s.window_tile_count(&w), 3);
    assert_eq!(s.window_tile_count(&Window::full(9, 4)), s.tile_count(9, 4));
    assert_eq!(
        s.window_tile_count(&Window {
            x0: 2,
            x1: 2,
            y0: 0,
            y1: 4
        }),
        0
    );
    assert!(Film::from_pixels(2, 2, vec![glam::Vec3::ONE; 3]).is_none());
    assert_eq!(
        Film::from_pixels(1, 2, vec![glam::Vec3::X, glam::Vec3::Y])
            .unwrap()
            .get(0, 1),
        glam::Vec3::Y
    );
}

#[test]
fn the_framing_view_is_the_framing_camera() {
    // A scene without camera: the framed camera is the one built from its view.
    let scene = scene::Scene {
        spheres: vec![scene::SphereDesc {
            center: glam::DVec3::new(1.0, 2.0, 3.0),
            radius: 0.7,
            material: 0,
        }],
        ..example()
    };
    let world = F32::world(&scene).unwrap();
    let view = F32::view(None, &world, 40, 30).unwrap();
    assert_eq!(
        F32::camera(None, &world, 40, 30).unwrap(),
        F32::camera(Some(&view), &world, 40, 30).unwrap()
    );
    let world = F64::world(&scene).unwrap();
    let view = F64::view(None, &world, 40, 30).unwrap();
    assert_eq!(
        F64::camera(None, &world, 40, 30).unwrap(),
        F64::camera(Some(&view), &world, 40, 30).unwrap()
    );
    // With a camera, the view is the scene's.
    let cam = example().camera.unwrap();
    assert_eq!(F32::view(Some(&cam), &world_f32(), 40, 30).unwrap(), cam);
}

fn world_f32() -> shade::World {
    F32::world(&example()).unwrap()
}
