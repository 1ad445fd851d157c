//! The NFF writer: a scene as statements, numbers written so that they read back to the same
//! values.

use crate::{Mesh, Scene, SphereDesc};
use glam::{DVec3, Vec3};
use std::fmt;
use std::io;

/// A number written so that it reads back to the same value, short for common magnitudes
/// (an `f32` is written as the shortest text that reads back to it as f32).
pub(super) struct Num(f64);

impl From<f32> for Num {
    fn from(x: f32) -> Num {
        // Through its shortest decimal text: 0.1f32 is written "0.1", not 0.10000000149...
        Num(x.to_string().parse().unwrap_or(f64::from(x)))
    }
}

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || (1e-5..1e16).contains(&a) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

pub(super) struct V3(DVec3);

impl From<Vec3> for V3 {
    fn from(v: Vec3) -> V3 {
        V3(DVec3::new(
            Num::from(v.x).0,
            Num::from(v.y).0,
            Num::from(v.z).0,
        ))
    }
}

impl fmt::Display for V3 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {} {}", Num(self.0.x), Num(self.0.y), Num(self.0.z))
    }
}

/// Writes a scene as NFF text (see [`write_to`]).
pub fn write(scene: &Scene) -> String {
    let mut out = Vec::new();
    write_to(scene, &mut out).expect("writing to a Vec<u8> cannot fail");
    String::from_utf8(out).expect("the NFF writer emits ASCII only")
}

/// Writes a scene as NFF to `w` (wrap files in a `BufWriter`).
///
/// Spheres are written as `s`, mesh triangles as `pp 3` (meshes with normals) or `p 3` (without),
/// every material as `f` followed by the primitives that use it; numbers are written exactly, so
/// [`parse`] reads back the same values. Meshes come back with one vertex triple per triangle
/// (shared vertices are not kept). Not written: `resolution` without a camera, warnings,
/// triangles with an out-of-range vertex index (a comment says so). Primitives whose material
/// index has no material are written last, and read back with the last material (or the default
/// one when there is none).
pub fn write_to<W: io::Write>(scene: &Scene, w: &mut W) -> io::Result<()> {
    writeln!(
        w,
        "# NFF written by sahara-scene: {} spheres, {} triangles, {} lights, {} materials",
        scene.spheres.len(),
        scene.triangle_count(),
        scene.lights.len(),
        scene.materials.len()
    )?;
    if let Some(c) = &scene.camera {
        writeln!(w, "v")?;
        writeln!(w, "from {}", V3(c.from))?;
        writeln!(w, "at {}", V3(c.at))?;
        writeln!(w, "up {}", V3(c.up))?;
        writeln!(w, "angle {}", Num(c.fov_y_deg))?;
        writeln!(w, "hither {}", Num(c.hither))?;
        if let Some((width, height)) = scene.resolution {
            writeln!(w, "resolution {width} {height}")?;
        }
    }
    writeln!(w, "b {}", V3::from(scene.background))?;
    for l in &scene.lights {
        match l.color {
            Some(c) => writeln!(w, "l {} {}", V3(l.position), V3::from(c))?,
            None => writeln!(w, "l {}", V3(l.position))?,
        }
    }
    let n_mat = scene.materials.len();
    let key = |m: u32| (m as usize).min(n_mat);
    let mut spheres: Vec<&SphereDesc> = scene.spheres.iter().collect();
    spheres.sort_by_key(|s| key(s.material)); // stable: file order within a material
    let mut meshes: Vec<(usize, &Mesh)> = scene.meshes.iter().enumerate().collect();
    meshes.sort_by_key(|(_, m)| key(m.material));
    let (mut si, mut mi) = (0, 0);
    for m in 0..=n_mat {
        if let Some(mat) = scene.materials.get(m) {
            writeln!(
                w,
                "f {} {} {} {} {} {}",
                V3::from(mat.color),
                Num::from(mat.kd),
                Num::from(mat.ks),
                Num::from(mat.shine),
                Num::from(mat.transmittance),
                Num::from(mat.ior)
            )?;
        } else if si < spheres.len() || mi < meshes.len() {
            writeln!(w, "# primitives whose material index has no material:")?;
        }
        while let Some(s) = spheres.get(si).filter(|s| key(s.material) == m) {
            writeln!(w, "s {} {}", V3(s.center), Num(s.radius))?;
            si += 1;
        }
        while let Some(&(index, mesh)) = meshes.get(mi).filter(|(_, x)| key(x.material) == m) {
            write_mesh(w, index, mesh)?;
            mi += 1;
        }
    }
    Ok(())
}

pub(super) fn write_mesh<W: io::Write>(w: &mut W, index: usize, mesh: &Mesh) -> io::Result<()> {
    let p = &mesh.positions;
    for (k, tri) in mesh.triangles.iter().enumerate() {
        let valid = |len: usize| tri.iter().all(|&i| (i as usize) < len);
        match &mesh.normals {
            Some(n) if valid(p.len()) && valid(n.len()) => {
                writeln!(w, "pp 3")?;
                for &i in tri {
                    writeln!(w, "{} {}", V3(p[i as usize]), V3::from(n[i as usize]))?;
                }
            }
            None if valid(p.len()) => {
                writeln!(w, "p 3")?;
                for &i in tri {
                    writeln!(w, "{}", V3(p[i as usize]))?;
                }
            }
            _ => writeln!(
                w,
                "# skipped triangle {k} of mesh {index}: vertex index out of range"
            )?,
        }
    }
    Ok(())
}
