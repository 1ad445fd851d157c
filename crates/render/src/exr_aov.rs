//! The AOV channels of an OpenEXR image ([`shade::aov`]): the layer `render --aov` writes
//! (`R`, `G`, `B` and each AOV's channels, as pbrt and Mitsuba name them), and the reading of
//! those channels back for `render assemble`.
//!
//! `Z`, `N.*` and `albedo.*` are 32-bit floats; `primitive`, `steps`, `tests` and `rays` are
//! 32-bit unsigned integers (OpenEXR `UINT`): an index or a count above 2^24 is not exact in a
//! float, and exact counts sum to the render's totals.

use exr::prelude::{AnyChannel, AnyChannels, FlatSamples, SmallVec};
use shade::{Aov, AovSet, Aovs, Film};

/// The OpenEXR sample type name of `aov`'s channels, as `exr` spells it (`F32` or `U32`).
pub fn sample_type(aov: Aov) -> &'static str {
    if aov.is_uint() {
        "U32"
    } else {
        "F32"
    }
}

/// The channels of `film` and `aovs` (the same window), sorted by name as OpenEXR stores them.
pub fn channels(film: &Film, aovs: &Aovs) -> AnyChannels<FlatSamples> {
    let px = film.pixels();
    let mut list: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::new();
    let f32s = |name: &str, v: Vec<f32>| AnyChannel::new(name, FlatSamples::F32(v));
    list.push(f32s("R", px.iter().map(|p| p.x).collect()));
    list.push(f32s("G", px.iter().map(|p| p.y).collect()));
    list.push(f32s("B", px.iter().map(|p| p.z).collect()));
    if let Some(d) = &aovs.depth {
        list.push(f32s("Z", d.clone()));
    }
    if let Some(n) = &aovs.normal {
        for (a, name) in Aov::Normal.channels().iter().enumerate() {
            list.push(f32s(name, n.iter().map(|v| v[a]).collect()));
        }
    }
    if let Some(c) = &aovs.albedo {
        for (a, name) in Aov::Albedo.channels().iter().enumerate() {
            list.push(f32s(name, c.iter().map(|v| v[a]).collect()));
        }
    }
    let u32s = |name: &str, v: &Vec<u32>| AnyChannel::new(name, FlatSamples::U32(v.clone()));
    for (aov, buf) in [
        (Aov::Primitive, &aovs.primitive),
        (Aov::Steps, &aovs.steps),
        (Aov::Tests, &aovs.tests),
        (Aov::Rays, &aovs.rays),
    ] {
        if let Some(b) = buf {
            list.push(u32s(aov.channels()[0], b));
        }
    }
    AnyChannels::sort(list)
}

/// The AOVs whose channels `channels` (names and `exr` sample types, besides `R`, `G`, `B`)
/// hold: each AOV's channels all present with its type, nothing else. An error names what is
/// wrong.
pub fn aov_set(channels: &[(String, String)]) -> Result<AovSet, String> {
    let mut set = AovSet::EMPTY;
    let has = |name: &str| channels.iter().find(|(n, _)| n == name);
    for aov in Aov::ALL {
        let present: Vec<_> = aov.channels().iter().filter_map(|c| has(c)).collect();
        if present.is_empty() {
            continue;
        }
        if present.len() != aov.channels().len() {
            return Err(format!(
                "AOV {aov} needs the channels {}, found only some of them",
                aov.channels().join(", ")
            ));
        }
        if let Some((n, t)) = present.iter().find(|(_, t)| t != sample_type(aov)) {
            return Err(format!(
                "channel {n} is {t}, expected {} (AOV {aov})",
                sample_type(aov)
            ));
        }
        set.insert(aov);
    }
    let known = |n: &str| ["R", "G", "B"].contains(&n) || set.channels().any(|c| c == n);
    if let Some((n, _)) = channels.iter().find(|(n, _)| !known(n)) {
        return Err(format!(
            "unknown channel {n} (render writes R, G, B and the AOV channels {})",
            AovSet::all().channels().collect::<Vec<_>>().join(", ")
        ));
    }
    Ok(set)
}

/// The AOVs of `set` from a layer's channels (`list`, each `len` samples).
pub fn read(
    list: &[AnyChannel<FlatSamples>],
    set: AovSet,
    (width, height): (u32, u32),
) -> Result<Aovs, String> {
    let len = width as usize * height as usize;
    let f32s = |name: &str| -> Result<&Vec<f32>, String> {
        match list
            .iter()
            .find(|c| c.name.to_string() == name)
            .map(|c| &c.sample_data)
        {
            Some(FlatSamples::F32(v)) if v.len() == len => Ok(v),
            Some(FlatSamples::F32(v)) => {
                Err(format!("{} samples in {name}, expected {len}", v.len()))
            }
            _ => Err(format!("no 32-bit float channel {name}")),
        }
    };
    let u32s = |name: &str| -> Result<Vec<u32>, String> {
        match list
            .iter()
            .find(|c| c.name.to_string() == name)
            .map(|c| &c.sample_data)
        {
            Some(FlatSamples::U32(v)) if v.len() == len => Ok(v.clone()),
            Some(FlatSamples::U32(v)) => {
                Err(format!("{} samples in {name}, expected {len}", v.len()))
            }
            _ => Err(format!("no 32-bit unsigned integer channel {name}")),
        }
    };
    let three = |aov: Aov| -> Result<Vec<[f32; 3]>, String> {
        let c = aov.channels();
        let (x, y, z) = (f32s(c[0])?, f32s(c[1])?, f32s(c[2])?);
        Ok((0..len).map(|i| [x[i], y[i], z[i]]).collect())
    };
    let mut a = Aovs::new(set, width, height);
    if set.contains(Aov::Depth) {
        a.depth = Some(f32s("Z")?.clone());
    }
    if set.contains(Aov::Normal) {
        a.normal = Some(three(Aov::Normal)?);
    }
    if set.contains(Aov::Albedo) {
        a.albedo = Some(
            three(Aov::Albedo)?
                .into_iter()
                .map(glam::Vec3::from)
                .collect(),
        );
    }
    for (aov, buf) in [
        (Aov::Primitive, &mut a.primitive),
        (Aov::Steps, &mut a.steps),
        (Aov::Tests, &mut a.tests),
        (Aov::Rays, &mut a.rays),
    ] {
        if set.contains(aov) {
            *buf = Some(u32s(aov.channels()[0])?);
        }
    }
    Ok(a)
}
