//! `render --display-server` end to end against a tev-protocol server on loopback: every pixel
//! of every channel arrives in well-framed packets and equals the file written; a refused
//! connection and a viewer that closes mid-render cost one warning, and the files are still
//! written with exit status 0.

#[path = "../src/tev/server.rs"]
mod server;

use std::path::{Path, PathBuf};

mod common;

use common::{example, render, stderr};

fn scratch(name: &str) -> PathBuf {
    common::scratch("tev", name)
}

/// The channels of the EXR at `p` by name, as f32 bits (u32 channels as their values).
fn exr_channels(p: &Path) -> (usize, usize, Vec<(String, Vec<u32>)>) {
    use exr::prelude::{read_all_flat_layers_from_file, FlatSamples};
    let img = read_all_flat_layers_from_file(p).unwrap();
    let layer = &img.layer_data[0];
    let chans = layer
        .channel_data
        .list
        .iter()
        .map(|c| {
            let bits = match &c.sample_data {
                FlatSamples::F32(v) => v.iter().map(|f| f.to_bits()).collect(),
                FlatSamples::U32(v) => v.iter().map(|&u| (u as f32).to_bits()).collect(),
                FlatSamples::F16(v) => v.iter().map(|h| h.to_f32().to_bits()).collect(),
            };
            (c.name.to_string(), bits)
        })
        .collect();
    (layer.size.0, layer.size.1, chans)
}

#[test]
fn every_pixel_of_every_channel_reaches_the_viewer_as_written() {
    let d = scratch("stream");
    let (addr, server) = server::spawn(None);
    let out = d.join("out.exr");
    let heat = d.join("steps.png");
    let o = render(&[
        example().to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--width",
        "100",
        "--aov",
        "depth,steps,primitive",
        "--heatmap",
        &format!("steps={}", heat.display()),
        "--display-server",
        &addr.to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    let got = server.join().unwrap().expect("well-framed packets");
    assert_eq!(got.packets_of(4), 1, "one image created");
    // 100x75 in tiles of 16: 7 x 5 tiles.
    assert_eq!(got.packets_of(6), 35, "one update per tile");
    let im = &got.images[0];
    assert_eq!(im.name, out.to_string_lossy());
    assert_eq!((im.width, im.height), (100, 75));
    assert!(im.grab_focus);
    assert_eq!(im.channels, ["R", "G", "B", "Z", "primitive", "steps"]);
    for (c, writes) in im.writes.iter().enumerate() {
        assert!(
            writes.iter().all(|&n| n == 1),
            "channel {c}: a pixel not sent exactly once"
        );
    }
    let (w, h, file) = exr_channels(&out);
    assert_eq!((w, h), (100, 75));
    for (name, bits) in &file {
        let Some(c) = im.channels.iter().position(|n| n == name) else {
            continue;
        };
        let sent: Vec<u32> = im.data[c].iter().map(|v| v.to_bits()).collect();
        assert!(sent == *bits, "channel {name} differs from the file");
    }
    let mut names: Vec<&str> = file.iter().map(|(n, _)| n.as_str()).collect();
    names.sort_unstable();
    assert_eq!(names, ["B", "G", "R", "Z", "primitive", "steps"]);
    // The steps channel: whole numbers, their largest the heatmap's top.
    let steps = &im.data[5];
    assert!(steps.iter().all(|v| v.fract() == 0.0 && *v >= 0.0));
    let top = steps.iter().copied().fold(0.0f32, f32::max);
    assert!(top > 0.0);
    assert!(
        stderr(&o).contains(&format!("(steps heatmap, scale 0 to {top})")),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn the_viewer_gets_the_exposed_pixels_the_file_gets() {
    let d = scratch("exposed");
    let (addr, server) = server::spawn(None);
    let out = d.join("out.exr");
    let o = render(&[
        example().to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--width",
        "40",
        "--exposure",
        "1.5",
        "--display-server",
        &addr.to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let got = server.join().unwrap().expect("well-framed packets");
    let im = &got.images[0];
    assert_eq!(im.channels, ["R", "G", "B"]);
    let (_, _, file) = exr_channels(&out);
    for (name, bits) in &file {
        let c = im.channels.iter().position(|n| n == name).unwrap();
        let sent: Vec<u32> = im.data[c].iter().map(|v| v.to_bits()).collect();
        assert!(
            sent == *bits,
            "channel {name} differs from the exposed file"
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_refused_connection_warns_once_and_the_files_are_written() {
    let d = scratch("refused");
    let addr = {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap()
    };
    let out = d.join("out.png");
    let heat = d.join("rays.png");
    let o = render(&[
        example().to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--width",
        "64",
        "--heatmap",
        &format!("rays={}", heat.display()),
        "--display-server",
        &addr.to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert_eq!(e.matches("warning: display server").count(), 1, "{e}");
    assert!(e.contains("cannot connect"), "{e}");
    assert!(out.is_file() && heat.is_file());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_viewer_that_closes_mid_render_warns_once_and_the_files_are_written() {
    let d = scratch("dropped");
    // The server reads the image's creation and two tiles, then closes; the render has 300.
    let (addr, server) = server::spawn(Some(3));
    let out = d.join("out.png");
    let heat = d.join("tests.png");
    let o = render(&[
        example().to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--width",
        "320",
        "--heatmap",
        &format!("tests={}", heat.display()),
        "--display-server",
        &addr.to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let got = server.join().unwrap().unwrap();
    assert_eq!((got.packets_of(4), got.packets_of(6)), (1, 2));
    let e = stderr(&o);
    assert_eq!(e.matches("warning: display server").count(), 1, "{e}");
    assert!(e.contains("cannot send a tile"), "{e}");
    assert!(out.is_file() && heat.is_file());
    let png = image::open(&out).unwrap();
    assert_eq!((png.width(), png.height()), (320, 240));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_bad_address_exits_2_before_any_work() {
    let d = scratch("bad-address");
    let out = d.join("out.png");
    for bad in ["localhost", "localhost:0", ":14158", "host:http"] {
        let o = render(&[
            example().to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--display-server",
            bad,
        ]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
        assert!(stderr(&o).contains("HOST:PORT"), "{bad}: {}", stderr(&o));
        assert!(!out.exists());
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn each_frame_of_a_sequence_is_its_own_image_in_the_viewer() {
    let d = scratch("frames");
    let (addr, server) = server::spawn(None);
    let pattern = d.join("out_%d.png");
    let o = render(&[
        example().to_str().unwrap(),
        "-o",
        pattern.to_str().unwrap(),
        "--width",
        "48",
        "--frames",
        "2",
        "--orbit",
        "90",
        "--display-server",
        &addr.to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let got = server.join().unwrap().unwrap();
    assert_eq!(got.packets_of(4), 2);
    let names: Vec<String> = got.images.iter().map(|i| i.name.clone()).collect();
    let expected: Vec<String> = (0..2)
        .map(|k| {
            d.join(format!("out_{k}.png"))
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    assert_eq!(names, expected);
    for im in &got.images {
        assert_eq!(im.channels, ["R", "G", "B"]);
        assert!(
            im.writes.iter().all(|w| w.iter().all(|&n| n == 1)),
            "{}",
            im.name
        );
    }
    // The frames differ: the camera turned.
    assert_ne!(got.images[0].data, got.images[1].data);
    std::fs::remove_dir_all(&d).unwrap();
}
