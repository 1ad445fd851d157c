//! A tev-protocol server on loopback for tests: it accepts one connection and reads packets
//! as tev does (a little-endian `u32` length, the four bytes included, then a type byte and
//! the fields), checking each packet's length and type and that its fields fill it exactly;
//! *create image* (4) makes an image of NaN pixels, *update image* (6, `UpdateImageV3`)
//! writes a rectangle of channels into it, counting the writes of every pixel. The tests
//! compare the images received with the files the render wrote.
//!
//! std alone, so the unit tests and the command-line tests include this one file by path.

#![allow(dead_code)]

use std::io::{ErrorKind, Read};
use std::net::{SocketAddr, TcpListener};
use std::thread::JoinHandle;

/// An image as received.
#[derive(Clone, Debug)]
pub struct Image {
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub grab_focus: bool,
    pub channels: Vec<String>,
    /// Per channel, row-major; NaN where nothing arrived.
    pub data: Vec<Vec<f32>>,
    /// Per channel and pixel, how many packets wrote it.
    pub writes: Vec<Vec<u32>>,
}

/// What the server received over its connection.
#[derive(Clone, Debug, Default)]
pub struct Received {
    pub images: Vec<Image>,
    /// Packets read, of each type: (type, count).
    pub packets: Vec<(u8, usize)>,
}

impl Received {
    fn count(&mut self, t: u8) {
        match self.packets.iter_mut().find(|(k, _)| *k == t) {
            Some((_, n)) => *n += 1,
            None => self.packets.push((t, 1)),
        }
    }

    /// How many packets of type `t` arrived.
    pub fn packets_of(&self, t: u8) -> usize {
        self.packets
            .iter()
            .find(|(k, _)| *k == t)
            .map_or(0, |p| p.1)
    }
}

/// A packet's fields, read in order; any read past its end is an error.
struct Fields<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Fields<'_> {
    fn take(&mut self, n: usize, what: &str) -> Result<&[u8], String> {
        if self.bytes.len() - self.at < n {
            return Err(format!(
                "packet ends inside {what} (byte {} of {})",
                self.at,
                self.bytes.len()
            ));
        }
        let s = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn u64(&mut self, what: &str) -> Result<u64, String> {
        let b = self.take(8, what)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
    fn string(&mut self, what: &str) -> Result<String, String> {
        let rest = &self.bytes[self.at..];
        let end = rest
            .iter()
            .position(|&b| b == 0)
            .ok_or_else(|| format!("{what}: no NUL ends the string"))?;
        let s = String::from_utf8(rest[..end].to_vec()).map_err(|e| format!("{what}: {e}"))?;
        self.at += end + 1;
        Ok(s)
    }
    fn done(&self, what: &str) -> Result<(), String> {
        if self.at == self.bytes.len() {
            Ok(())
        } else {
            Err(format!(
                "{what}: {} bytes left over after the fields",
                self.bytes.len() - self.at
            ))
        }
    }
}

/// The largest packet accepted (a tile of 32x32 pixels and a dozen channels is about 50 kB).
const MAX_PACKET: u32 = 64 << 20;

/// Reads packets from `stream` until it closes at a packet boundary, or until `stop_after`
/// packets were read, when the connection is dropped (a viewer closed mid-render).
pub fn serve(mut stream: impl Read, stop_after: Option<usize>) -> Result<Received, String> {
    let mut got = Received::default();
    let mut n = 0usize;
    loop {
        if stop_after.is_some_and(|s| n >= s) {
            return Ok(got);
        }
        let mut len = [0u8; 4];
        // A clean end: the stream closes where a packet would start.
        match stream.read(&mut len[..1]) {
            Ok(0) => return Ok(got),
            Ok(_) => {}
            Err(e) if e.kind() == ErrorKind::ConnectionReset => return Ok(got),
            Err(e) => return Err(format!("packet {n}: {e}")),
        }
        stream
            .read_exact(&mut len[1..])
            .map_err(|e| format!("packet {n}: the length is cut short ({e})"))?;
        let len = u32::from_le_bytes(len);
        if !(5..=MAX_PACKET).contains(&len) {
            return Err(format!(
                "packet {n}: length {len} (at least 5: itself and a type)"
            ));
        }
        let mut body = vec![0u8; len as usize - 4];
        stream
            .read_exact(&mut body)
            .map_err(|e| format!("packet {n}: {len} bytes promised, fewer sent ({e})"))?;
        let mut f = Fields {
            bytes: &body,
            at: 0,
        };
        let kind = f.u8("type")?;
        got.count(kind);
        match kind {
            4 => create(&mut f, &mut got).map_err(|e| format!("packet {n} (create): {e}"))?,
            6 => update(&mut f, &mut got).map_err(|e| format!("packet {n} (update): {e}"))?,
            t => return Err(format!("packet {n}: unexpected type {t}")),
        }
        n += 1;
    }
}

fn create(f: &mut Fields<'_>, got: &mut Received) -> Result<(), String> {
    let grab_focus = f.u8("grab focus")? != 0;
    let name = f.string("name")?;
    let width = f.u32("width")?;
    let height = f.u32("height")?;
    let k = f.u32("channel count")?;
    if k == 0 || k > 64 {
        return Err(format!("{k} channels"));
    }
    let channels = (0..k)
        .map(|i| f.string(&format!("channel {i}")))
        .collect::<Result<Vec<_>, _>>()?;
    f.done("create")?;
    let n = width as usize * height as usize;
    got.images.retain(|i| i.name != name);
    got.images.push(Image {
        name,
        width,
        height,
        grab_focus,
        data: vec![vec![f32::NAN; n]; channels.len()],
        writes: vec![vec![0; n]; channels.len()],
        channels,
    });
    Ok(())
}

fn update(f: &mut Fields<'_>, got: &mut Received) -> Result<(), String> {
    let _grab = f.u8("grab focus")?;
    let name = f.string("name")?;
    let k = f.u32("channel count")? as usize;
    if k == 0 || k > 64 {
        return Err(format!("{k} channels"));
    }
    let names = (0..k)
        .map(|i| f.string(&format!("channel {i}")))
        .collect::<Result<Vec<_>, _>>()?;
    let (x, y, w, h) = (f.u32("x")?, f.u32("y")?, f.u32("width")?, f.u32("height")?);
    let offsets = (0..k)
        .map(|_| f.u64("offset"))
        .collect::<Result<Vec<_>, _>>()?;
    let strides = (0..k)
        .map(|_| f.u64("stride"))
        .collect::<Result<Vec<_>, _>>()?;
    let rest = &f.bytes[f.at..];
    if !rest.len().is_multiple_of(4) {
        return Err(format!("{} bytes of pixels: not whole f32s", rest.len()));
    }
    let values: Vec<f32> = rest
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    f.at = f.bytes.len();
    let n = u64::from(w) * u64::from(h);
    if n == 0 {
        return Err("an empty rectangle".into());
    }
    let used = offsets
        .iter()
        .zip(&strides)
        .map(|(&o, &s)| o + (n - 1) * s + 1)
        .max()
        .unwrap_or(0);
    if used != values.len() as u64 {
        return Err(format!(
            "{} values sent, the offsets and strides use {used}",
            values.len()
        ));
    }
    let image = got
        .images
        .iter_mut()
        .find(|i| i.name == name)
        .ok_or_else(|| format!("no image named {name:?} was created"))?;
    if u64::from(x) + u64::from(w) > u64::from(image.width)
        || u64::from(y) + u64::from(h) > u64::from(image.height)
    {
        return Err(format!(
            "rectangle {x},{y} {w}x{h} outside the {}x{} image",
            image.width, image.height
        ));
    }
    for (c, cname) in names.iter().enumerate() {
        let ch = image
            .channels
            .iter()
            .position(|n| n == cname)
            .ok_or_else(|| format!("channel {cname:?} is not the image's"))?;
        for j in 0..h {
            for i in 0..w {
                let src = offsets[c] + u64::from(j * w + i) * strides[c];
                let dst = ((y + j) * image.width + x + i) as usize;
                image.data[ch][dst] = values[src as usize];
                image.writes[ch][dst] += 1;
            }
        }
    }
    Ok(())
}

/// Listens on a free loopback port and serves one connection in a thread (see [`serve`]).
pub fn spawn(stop_after: Option<usize>) -> (SocketAddr, JoinHandle<Result<Received, String>>) {
    let listener = TcpListener::bind("127.0.0.1:0").expect("a loopback port");
    let addr = listener.local_addr().expect("its address");
    let handle = std::thread::spawn(move || {
        let (stream, _) = listener.accept().map_err(|e| e.to_string())?;
        serve(stream, stop_after)
    });
    (addr, handle)
}
