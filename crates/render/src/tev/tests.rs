//! Unit tests of the tev client against the loopback server: framing and every pixel of
//! every channel, a refused connection, a viewer that closes mid-stream, address checks.

use super::*;

#[path = "server.rs"]
mod server;

fn image() -> PreviewImage {
    PreviewImage {
        name: "out.exr".into(),
        channels: ["R", "G", "B", "steps"].map(String::from).to_vec(),
    }
}

/// The value of channel `c` at pixel (`x`, `y`): distinct everywhere.
fn value(c: usize, x: u32, y: u32) -> f32 {
    (c as f32) * 1000.0 + (y * 100 + x) as f32 + 0.25
}

fn tile_values(im: &PreviewImage, x0: u32, y0: u32, w: u32, h: u32) -> Vec<f32> {
    let mut v = Vec::new();
    for c in 0..im.channels.len() {
        for y in y0..y0 + h {
            for x in x0..x0 + w {
                v.push(value(c, x, y));
            }
        }
    }
    v
}

#[test]
fn every_pixel_of_every_channel_arrives_in_well_framed_packets() {
    let (addr, server) = server::spawn(None);
    let p = Preview::connect(&addr.to_string()).unwrap();
    let im = image();
    let (w, h) = (37u32, 21u32);
    assert_eq!(p.create(&im, w, h), None);
    // Tiles of 16 with ragged right and bottom edges.
    for y0 in (0..h).step_by(16) {
        for x0 in (0..w).step_by(16) {
            let (tw, th) = ((w - x0).min(16), (h - y0).min(16));
            let v = tile_values(&im, x0, y0, tw, th);
            assert_eq!(p.send_tile(&im, x0, y0, tw, th, &v), None);
        }
    }
    assert!(p.is_live());
    drop(p);
    let got = server.join().unwrap().unwrap();
    assert_eq!(got.packets_of(4), 1);
    assert_eq!(got.packets_of(6), 6);
    let r = &got.images[0];
    assert_eq!((r.name.as_str(), r.width, r.height), ("out.exr", w, h));
    assert_eq!(r.channels, im.channels);
    for c in 0..4 {
        for y in 0..h {
            for x in 0..w {
                let i = (y * w + x) as usize;
                assert_eq!(r.writes[c][i], 1, "channel {c} pixel {x},{y}");
                assert_eq!(r.data[c][i].to_bits(), value(c, x, y).to_bits());
            }
        }
    }
}

#[test]
fn a_refused_connection_is_one_warning() {
    // A port that was free a moment ago: nothing listens there.
    let addr = {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap()
    };
    let e = Preview::connect(&addr.to_string()).unwrap_err();
    assert!(
        e.contains(&addr.to_string()) && e.contains("cannot connect"),
        "{e}"
    );
    assert!(e.contains("rendering without it"), "{e}");
}

#[test]
fn a_viewer_that_closes_gives_one_warning_then_silence() {
    let (addr, server) = server::spawn(Some(2));
    let p = Preview::connect(&addr.to_string()).unwrap();
    let im = image();
    assert_eq!(p.create(&im, 64, 64), None);
    let v = tile_values(&im, 0, 0, 16, 16);
    assert_eq!(p.send_tile(&im, 0, 0, 16, 16, &v), None);
    // The server read both packets and closed.
    let got = server.join().unwrap().unwrap();
    let written = got.images[0].writes[0].iter().filter(|&&n| n == 1).count();
    assert_eq!(written, 256);
    let mut warnings = Vec::new();
    for k in 1..16 {
        let (x0, y0) = ((k % 4) * 16, (k / 4) * 16);
        let v = tile_values(&im, x0, y0, 16, 16);
        if let Some(w) = p.send_tile(&im, x0, y0, 16, 16, &v) {
            warnings.push(w);
        }
    }
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("cannot send a tile"),
        "{}",
        warnings[0]
    );
    assert!(!p.is_live());
}

#[test]
fn addresses_are_host_colon_port() {
    assert_eq!(parse_address("localhost:14158").unwrap(), "localhost:14158");
    assert!(parse_address("127.0.0.1:1").is_ok());
    assert!(parse_address("[::1]:14158").is_ok());
    for (bad, says) in [
        ("localhost", "no ':PORT'"),
        (":14158", "no host"),
        ("host:0", "not a number in 1..=65535"),
        ("host:70000", "not a number in 1..=65535"),
        ("host:port", "not a number in 1..=65535"),
        ("::1:14158", "in brackets"),
        ("a b:1", "space"),
    ] {
        let e = parse_address(bad).unwrap_err();
        assert!(e.contains(says), "{bad}: {e}");
    }
}

#[test]
fn the_server_rejects_bad_framing() {
    // A length below 5, an unknown type, fields overrunning the packet, a packet cut short.
    let cases: [(&[u8], &str); 4] = [
        (&[3, 0, 0, 0], "length 3"),
        (&[5, 0, 0, 0, 9], "unexpected type 9"),
        (&[9, 0, 0, 0, 4, 0, b'a', 0, 1], "ends inside width"),
        (&[20, 0, 0, 0, 4], "fewer sent"),
    ];
    for (bytes, says) in cases {
        let e = server::serve(bytes, None).unwrap_err();
        assert!(e.contains(says), "{e}");
    }
}
