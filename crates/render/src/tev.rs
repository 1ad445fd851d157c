//! `--display-server HOST:PORT`: streams the image to the tev viewer (Müller, 2017-; its TCP
//! protocol in tev's `Ipc.h`/`Ipc.cpp`) while it renders, as pbrt-v4's `--display-server`
//! does: one *create image* packet (type 4: the name, size and channel names, R, G, B and the
//! AOV channels), then one *update image* packet per finished tile (type 6, `UpdateImageV3`:
//! the tile's rectangle and its channels, planar f32 with per-channel offsets and strides).
//! Packets are framed by a little-endian `u32` holding their whole length, the four bytes
//! included. The image is left open in tev when the render ends (the connection simply
//! closes), so it stays on screen to compare with the next one.
//!
//! The packets are written by the `tev_client` crate, whose `TevClient::wrap` takes a
//! `TcpStream` we connect ourselves (with a timeout, and a write timeout so a stalled viewer
//! cannot hold the render up). A preview never stops a render: when the connection cannot be
//! made, or a write fails, one warning is returned and nothing more is sent; the render goes
//! on and writes its files.

use std::net::{TcpStream, ToSocketAddrs};
use std::sync::Mutex;
use std::time::Duration;
use tev_client::{PacketCreateImage, PacketUpdateImage, TevClient};

/// How long to wait for the viewer to accept the connection, per address the host resolves
/// to.
pub const CONNECT_TIMEOUT: Duration = Duration::from_secs(2);
/// How long one packet's write may block before the preview gives up.
pub const WRITE_TIMEOUT: Duration = Duration::from_secs(10);

/// Checks a `--display-server` value: `HOST:PORT` with a non-empty host (a name, an IPv4
/// address, or an IPv6 address in brackets) and a port in 1..=65535. Resolving the host is left
/// to the connection, whose failure is a warning.
pub fn parse_address(s: &str) -> Result<String, String> {
    let bad = |why: &str| format!("'{s}': {why} (expected HOST:PORT, e.g. 127.0.0.1:14158)");
    let (host, port) = s.rsplit_once(':').ok_or_else(|| bad("no ':PORT'"))?;
    if host.is_empty() {
        return Err(bad("no host before ':'"));
    }
    if host.contains(':') && !(host.starts_with('[') && host.ends_with(']')) {
        return Err(bad("an IPv6 host goes in brackets"));
    }
    if host.chars().any(|c| c.is_whitespace() || c == '\0') {
        return Err(bad("the host holds a space or control character"));
    }
    match port.parse::<u16>() {
        Ok(p) if p > 0 => Ok(s.to_string()),
        _ => Err(bad(&format!(
            "the port '{port}' is not a number in 1..=65535"
        ))),
    }
}

/// A connection to tev, shared by the render's threads; it goes quiet after its first failure.
#[derive(Debug)]
pub struct Preview {
    address: String,
    client: Mutex<Option<TevClient>>,
}

/// One image in tev: its name and channels.
#[derive(Clone, Debug, PartialEq)]
pub struct PreviewImage {
    pub name: String,
    pub channels: Vec<String>,
}

impl Preview {
    /// Connects to tev at `address` (checked by [`parse_address`]); `Err` holds the warning.
    pub fn connect(address: &str) -> Result<Preview, String> {
        let fail = |why: String| format!("display server {address}: {why}; rendering without it");
        let addrs = address
            .to_socket_addrs()
            .map_err(|e| fail(format!("cannot resolve the host ({e})")))?;
        let mut last = None;
        for a in addrs {
            match TcpStream::connect_timeout(&a, CONNECT_TIMEOUT) {
                Ok(stream) => {
                    stream
                        .set_write_timeout(Some(WRITE_TIMEOUT))
                        .map_err(|e| fail(format!("cannot set a write timeout ({e})")))?;
                    // Small packets go at once: each tile shows as it is done.
                    let _ = stream.set_nodelay(true);
                    return Ok(Preview {
                        address: address.to_string(),
                        client: Mutex::new(Some(TevClient::wrap(stream))),
                    });
                }
                Err(e) => last = Some(e),
            }
        }
        Err(fail(match last {
            Some(e) => format!("cannot connect ({e})"),
            None => "the host resolves to no address".to_string(),
        }))
    }

    /// Whether packets are still being sent (no write has failed).
    pub fn is_live(&self) -> bool {
        self.client.lock().map(|c| c.is_some()).unwrap_or(false)
    }

    /// Runs `send` on the live connection; on its failure drops the connection and returns
    /// the warning (once: later calls find no connection and return `None`).
    fn with_client(
        &self,
        what: &str,
        send: impl FnOnce(&mut TevClient) -> std::io::Result<()>,
    ) -> Option<String> {
        let mut guard = match self.client.lock() {
            Ok(g) => g,
            Err(p) => p.into_inner(),
        };
        let client = guard.as_mut()?;
        match send(client) {
            Ok(()) => None,
            Err(e) => {
                *guard = None;
                Some(format!(
                    "display server {}: cannot send {what} ({e}); the render goes on without \
                     the preview",
                    self.address
                ))
            }
        }
    }

    /// Creates `image` in tev, `width` x `height` pixels, black, and shows it.
    pub fn create(&self, image: &PreviewImage, width: u32, height: u32) -> Option<String> {
        self.with_client("the image", |c| {
            c.send(PacketCreateImage {
                image_name: &image.name,
                grab_focus: true,
                width,
                height,
                channel_names: &image.channels,
            })
        })
    }

    /// Sends the tile at (`x`, `y`), `w` x `h` pixels, of `image`: `planar` holds each of its
    /// channels in turn, `w * h` values each, row-major. An empty tile sends nothing.
    #[allow(clippy::too_many_arguments)]
    pub fn send_tile(
        &self,
        image: &PreviewImage,
        x: u32,
        y: u32,
        w: u32,
        h: u32,
        planar: &[f32],
    ) -> Option<String> {
        let n = w as usize * h as usize;
        let k = image.channels.len();
        if n == 0 || k == 0 {
            return None;
        }
        assert_eq!(
            planar.len(),
            n * k,
            "a tile's values are its channels' pixels"
        );
        let offsets: Vec<u64> = (0..k as u64).map(|c| c * n as u64).collect();
        let strides = vec![1u64; k];
        self.with_client("a tile", |c| {
            c.send(PacketUpdateImage {
                image_name: &image.name,
                grab_focus: false,
                channel_names: &image.channels,
                channel_offsets: &offsets,
                channel_strides: &strides,
                x,
                y,
                width: w,
                height: h,
                data: planar,
            })
        })
    }
}

/// The channels streamed for a render with the AOVs `set`: R, G, B, then the set's channels
/// ([`shade::AovSet::channels`]).
pub fn channels(set: shade::AovSet) -> Vec<String> {
    ["R", "G", "B"]
        .into_iter()
        .chain(set.channels())
        .map(String::from)
        .collect()
}

/// A finished tile's channels, planar in [`channels`]' order: what [`Preview::send_tile`]
/// takes. tev's pixels are 32-bit floats: a primitive index or count above 2^24 reaches the
/// preview rounded (the files hold them exactly).
pub fn planar(tile: &shade::TileDone<'_>) -> Vec<f32> {
    let n = tile.rgb.len();
    let a = tile.aovs;
    let mut v = Vec::with_capacity(n * 3);
    for c in 0..3 {
        v.extend(tile.rgb.iter().map(|p| p[c]));
    }
    // In the order of shade::Aov::ALL, which AovSet::channels follows.
    if let Some(d) = &a.depth {
        v.extend_from_slice(d);
    }
    if let Some(nrm) = &a.normal {
        for c in 0..3 {
            v.extend(nrm.iter().map(|p| p[c]));
        }
    }
    if let Some(al) = &a.albedo {
        for c in 0..3 {
            v.extend(al.iter().map(|p| p[c]));
        }
    }
    for b in [&a.primitive, &a.steps, &a.tests, &a.rays]
        .into_iter()
        .flatten()
    {
        v.extend(b.iter().map(|&u| u as f32));
    }
    v
}

/// A render's stream to tev: the image of the frame being rendered is created before its
/// first tile, and each tile is sent as it finishes; the first failure is handed to `warn`
/// and the rest of the stream is dropped.
pub struct TileStream<'a> {
    preview: Preview,
    size: (u32, u32),
    /// The image name of each frame, in render order.
    names: Vec<String>,
    channels: Vec<String>,
    /// `--exposure`'s factor on R, G and B, so tev shows the pixels the files get.
    rgb_scale: f32,
    /// The frame being rendered, and whether its image exists in tev.
    state: Mutex<(usize, bool)>,
    warn: &'a (dyn Fn(String) + Sync),
}

impl std::fmt::Debug for TileStream<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TileStream")
            .field("preview", &self.preview)
            .field("names", &self.names)
            .finish_non_exhaustive()
    }
}

impl<'a> TileStream<'a> {
    /// A stream of `size` images named `names` (one per frame) with `channels`.
    pub fn new(
        preview: Preview,
        size: (u32, u32),
        names: Vec<String>,
        channels: Vec<String>,
        warn: &'a (dyn Fn(String) + Sync),
    ) -> TileStream<'a> {
        TileStream {
            preview,
            size,
            names,
            channels,
            rgb_scale: 1.0,
            state: Mutex::new((0, false)),
            warn,
        }
    }

    /// The stream with R, G and B scaled by `factor` (`--exposure`'s `2^EV`), as the written
    /// image is.
    pub fn with_rgb_scale(mut self, factor: f32) -> TileStream<'a> {
        self.rgb_scale = factor;
        self
    }

    /// Sends a finished tile (the tile observer of [`shade::Control::on_tile`]).
    pub fn on_tile(&self, tile: &shade::TileDone<'_>) {
        let mut state = self.state.lock().unwrap_or_else(|e| e.into_inner());
        if !self.preview.is_live() {
            return;
        }
        let image = PreviewImage {
            name: self.names.get(state.0).cloned().unwrap_or_default(),
            channels: self.channels.clone(),
        };
        if !state.1 {
            state.1 = true;
            if let Some(w) = self.preview.create(&image, self.size.0, self.size.1) {
                (self.warn)(w);
                return;
            }
        }
        drop(state);
        let r = tile.rect;
        let mut values = planar(tile);
        if self.rgb_scale != 1.0 {
            for v in &mut values[..3 * tile.rgb.len()] {
                *v *= self.rgb_scale;
            }
        }
        if let Some(w) = self
            .preview
            .send_tile(&image, r.x0, r.y0, r.width(), r.height(), &values)
        {
            (self.warn)(w);
        }
    }

    /// The frame's tiles are all sent: the next tile is the next frame's.
    pub fn next_frame(&self) {
        let mut state = self.state.lock().unwrap_or_else(|e| e.into_inner());
        *state = (state.0 + 1, false);
    }
}

/// A name for the image in tev: the output file's name with no NUL (the protocol's strings
/// end at one).
pub fn image_name(path: &std::path::Path) -> String {
    let name = path.to_string_lossy().replace('\0', "");
    if name.is_empty() {
        "sahara".to_string()
    } else {
        name
    }
}

#[cfg(test)]
#[path = "tev/tests.rs"]
mod tests;
