//! The [`World`]: a scene's primitives flattened for tracing, with compact shading data.

use super::acc::{LaneMask, PrimitiveSet};
use super::geo::{
    vec3_from_f32, vec3_from_f64, Aabb, Hit, Lanes, PacketHits, Primitive, Ray, RayPacket, Real,
    Sphere, Triangle, Vec3, HIT_POINT_REL_ERROR,
};
use super::lights::{Light, Shape};
use crate::texture::Textures;
use crate::{light_intensity, Color, WorldError};
use attributes::Attributes;
use scene::{Material, Scene};

mod attributes;

/// Per-primitive material indices, two bytes each while the scene has at most 65 536 materials.
#[derive(Clone, Debug)]
enum MaterialIds {
    Narrow(Vec<u16>),
    Wide(Vec<u32>),
}

impl MaterialIds {
    #[inline]
    fn get(&self, prim: usize) -> usize {
        match self {
            MaterialIds::Narrow(v) => v[prim] as usize,
            MaterialIds::Wide(v) => v[prim] as usize,
        }
    }

    fn bytes_per_primitive(&self) -> usize {
        match self {
            MaterialIds::Narrow(_) => 2,
            MaterialIds::Wide(_) => 4,
        }
    }
}

/// A run of consecutive smooth triangles `first..end` whose vertex normals start at
/// `normals` in [`World::smooth_normals`]. Runs are sorted, disjoint, and merged when adjacent,
/// so a scene of flat triangles stores none and a scene of smooth meshes stores one per run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct SmoothRun {
    first: u32,
    end: u32,
    normals: u32,
}

/// What shading needs to know about the surface at a hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// The hit point, from the primitive's own coordinates (see [`World::surface`]).
    pub position: Vec3,
    /// A bound on the absolute error of each coordinate of `position`.
    pub position_error: Real,
    /// The unit geometric normal, facing the incoming ray (two-sided shading).
    pub geometric_normal: Vec3,
    /// The unit shading normal: the interpolated vertex normal of a smooth triangle, else the
    /// geometric normal; always on the geometric normal's side.
    pub shading_normal: Vec3,
    /// Index into [`World::materials`].
    pub material: usize,
    /// The diffuse colour here: the material's colour times its texture at the hit's texture
    /// coordinates times the interpolated vertex colour, each where the triangle has it (the
    /// material's colour alone elsewhere, and on spheres).
    pub base_color: Color,
}

/// A scene's primitives flattened for tracing: triangles take indices `0..T`, spheres
/// `T..T+S`, and the world is the [`PrimitiveSet`] the accelerators are built over.
///
/// Per primitive it keeps a material index (2 bytes, 4 beyond 65 536 materials); smooth
/// triangles keep their three vertex normals in a side table addressed by sorted runs, so flat
/// triangles and spheres carry no normal data; texture coordinates (of triangles with a textured
/// material) and vertex colours are kept the same way (`world/attributes.rs`). Degenerate triangles are kept (they are never
/// hit), so primitive indices match the scene's order exactly.
#[derive(Clone, Debug)]
pub struct World {
    pub(super) triangles: Vec<Triangle>,
    spheres: Vec<Sphere>,
    material_ids: MaterialIds,
    smooth_runs: Vec<SmoothRun>,
    smooth_normals: Vec<[Vec3; 3]>,
    attributes: Attributes,
    materials: Vec<Material>,
    lights: Vec<Light>,
    /// The lights' colours as given, for rescaling the Whitted ones when lights are added
    /// (`None` also for photometric lights, which are not rescaled).
    light_colors: Vec<Option<Color>>,
    background: Color,
    bounds: Aabb,
    /// Unique per [`World::new`] (clones share it: same primitives), so that per-thread caches
    /// of primitive indices never carry an index over to another world.
    id: u64,
}

/// Source of [`World::id`]s; 0 is never handed out.
static NEXT_WORLD_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

impl World {
    /// Flattens `scene`: meshes in order into triangles, then spheres.
    ///
    /// A scene without materials gets [`Material::default`] as material 0. Material indices,
    /// vertex indices and normal counts are checked; a bad one is an error, never a panic.
    pub fn new(scene: &Scene) -> Result<World, WorldError> {
        let mut materials = scene.materials.clone();
        if materials.is_empty() {
            materials.push(Material::default());
        }
        let tri_count = scene.triangle_count();
        let count = tri_count + scene.spheres.len();
        // Indices are u32 and accelerators may use u32::MAX as a marker.
        let max = u32::MAX as usize - 1;
        if count > max {
            return Err(WorldError::TooManyPrimitives { count, max });
        }

        let mut triangles = Vec::with_capacity(tri_count);
        let mut mats = Vec::with_capacity(count);
        let mut smooth_runs: Vec<SmoothRun> = Vec::new();
        let mut smooth_normals = Vec::new();
        for (k, m) in materials.iter().enumerate() {
            if let Some(t) = m.texture {
                if t.texture as usize >= scene.textures.len() {
                    return Err(WorldError::MaterialTexture {
                        material: k,
                        index: t.texture,
                        count: scene.textures.len(),
                    });
                }
            }
        }
        let mut attributes = Attributes::new(Textures::new(scene.textures.clone()));
        for (mi, mesh) in scene.meshes.iter().enumerate() {
            if mesh.material as usize >= materials.len() {
                return Err(WorldError::MeshMaterial {
                    mesh: mi,
                    index: mesh.material,
                    count: materials.len(),
                });
            }
            if let Some(n) = &mesh.normals {
                if n.len() != mesh.positions.len() {
                    return Err(WorldError::NormalCount {
                        mesh: mi,
                        normals: n.len(),
                        positions: mesh.positions.len(),
                    });
                }
            }
            let first = triangles.len() as u32;
            for (ti, tri) in mesh.triangles.iter().enumerate() {
                let vertex = |k: usize| {
                    mesh.positions
                        .get(tri[k] as usize)
                        .copied()
                        .ok_or(WorldError::VertexIndex {
                            mesh: mi,
                            triangle: ti,
                            index: tri[k],
                            count: mesh.positions.len(),
                        })
                };
                let v = [vertex(0)?, vertex(1)?, vertex(2)?].map(vec3_from_f64);
                if !v.iter().all(|p| p.is_finite()) {
                    return Err(overflow(format!("mesh {mi}, triangle {ti}")));
                }
                triangles.push(Triangle::new(v[0], v[1], v[2]));
                mats.push(mesh.material);
                if let Some(n) = &mesh.normals {
                    // Indices were checked against positions, which has the same length.
                    smooth_normals.push([
                        vec3_from_f32(n[tri[0] as usize]),
                        vec3_from_f32(n[tri[1] as usize]),
                        vec3_from_f32(n[tri[2] as usize]),
                    ]);
                }
            }
            let end = triangles.len() as u32;
            attributes.add_mesh(mi, mesh, &materials[mesh.material as usize], first)?;
            if mesh.normals.is_some() && end > first {
                match smooth_runs.last_mut() {
                    Some(last) if last.end == first => last.end = end,
                    _ => smooth_runs.push(SmoothRun {
                        first,
                        end,
                        normals: (smooth_normals.len() - (end - first) as usize) as u32,
                    }),
                }
            }
        }

        let mut spheres = Vec::with_capacity(scene.spheres.len());
        for (si, s) in scene.spheres.iter().enumerate() {
            if s.material as usize >= materials.len() {
                return Err(WorldError::SphereMaterial {
                    sphere: si,
                    index: s.material,
                    count: materials.len(),
                });
            }
            let (center, radius) = (vec3_from_f64(s.center), s.radius as Real);
            if !center.is_finite() || !radius.is_finite() {
                return Err(overflow(format!("sphere {si}")));
            }
            spheres.push(Sphere::new(center, radius));
            mats.push(s.material);
        }

        let material_ids = if materials.len() <= u16::MAX as usize + 1 {
            MaterialIds::Narrow(mats.iter().map(|&m| m as u16).collect())
        } else {
            MaterialIds::Wide(mats)
        };

        let whitted = scene
            .lights
            .iter()
            .filter(|l| l.falloff == scene::Falloff::Whitted)
            .count();
        let mut lights = Vec::with_capacity(scene.lights.len());
        for (li, l) in scene.lights.iter().enumerate() {
            let light =
                Light::from_scene(l, whitted).ok_or_else(|| overflow(format!("light {li}")))?;
            lights.push(light);
        }
        let light_colors = scene.lights.iter().map(|l| l.color).collect();

        let bounds = triangles
            .iter()
            .map(Primitive::bounds)
            .chain(spheres.iter().map(Primitive::bounds))
            .fold(Aabb::EMPTY, Aabb::union);

        Ok(World {
            triangles,
            spheres,
            material_ids,
            smooth_runs,
            smooth_normals,
            attributes,
            materials,
            lights,
            light_colors,
            background: scene.background,
            bounds,
            id: NEXT_WORLD_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        })
    }

    /// The triangles, indices `0..triangle_count()`.
    pub fn triangles(&self) -> &[Triangle] {
        &self.triangles
    }

    /// The spheres, indices `triangle_count()..len()`.
    pub fn spheres(&self) -> &[Sphere] {
        &self.spheres
    }

    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    pub fn sphere_count(&self) -> usize {
        self.spheres.len()
    }

    /// The materials; a scene without any has [`Material::default`] as material 0.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    pub fn lights(&self) -> &[Light] {
        &self.lights
    }

    /// Adds a Whitted point light (a scene without lights gets a headlight this way); the
    /// intensities of all Whitted lights are rescaled by [`light_intensity`] for their new
    /// count (photometric lights keep theirs).
    pub fn add_light(&mut self, position: Vec3, color: Option<Color>) {
        self.light_colors.push(color);
        self.lights.push(Light {
            position,
            intensity: Color::ZERO,
            shape: Shape::Point,
            photometric: None,
        });
        let n = self
            .lights
            .iter()
            .filter(|l| l.photometric.is_none())
            .count();
        for (l, c) in self.lights.iter_mut().zip(&self.light_colors) {
            if l.photometric.is_none() {
                l.intensity = light_intensity(*c, n);
            }
        }
    }

    /// The colour of rays that hit nothing.
    pub fn background(&self) -> Color {
        self.background
    }

    /// An identifier unique to this world's primitives (shared by its clones, never 0).
    pub fn id(&self) -> u64 {
        self.id
    }

    /// Bounds of all primitives (empty for an empty world).
    pub fn bounding_box(&self) -> Aabb {
        self.bounds
    }

    /// Material index of primitive `prim`.
    #[inline]
    pub fn material_of(&self, prim: u32) -> usize {
        self.material_ids.get(prim as usize)
    }

    /// The vertex normals of triangle `tri`, if it is smooth.
    #[inline]
    pub fn vertex_normals(&self, tri: u32) -> Option<&[Vec3; 3]> {
        let i = self.smooth_runs.partition_point(|r| r.end <= tri);
        let run = self.smooth_runs.get(i)?;
        (run.first <= tri).then(|| &self.smooth_normals[(run.normals + (tri - run.first)) as usize])
    }

    /// Number of triangles with vertex normals.
    pub fn smooth_triangle_count(&self) -> usize {
        self.smooth_normals.len()
    }

    /// Bytes of the primitives themselves: 36 per triangle, 16 per sphere, nothing for a kind
    /// the scene does not have.
    pub fn primitive_bytes(&self) -> usize {
        std::mem::size_of_val(self.triangles.as_slice())
            + std::mem::size_of_val(self.spheres.as_slice())
    }

    /// Number of decoded texture images.
    pub fn texture_count(&self) -> usize {
        self.attributes.texture_count()
    }

    /// The base colour of material `material` at `hit` (see [`SurfacePoint::base_color`]):
    /// the side tables are looked at only when the scene has textured or coloured triangles.
    #[inline(always)]
    pub fn base_color(&self, material: usize, hit: &Hit) -> Color {
        if self.attributes.is_empty() {
            return self.materials[material].color;
        }
        self.attributed_base_color(material, hit)
    }

    /// [`World::base_color`] of a scene with side tables, out of line so that the calls of
    /// scenes without stay small.
    #[inline(never)]
    fn attributed_base_color(&self, material: usize, hit: &Hit) -> Color {
        let m = &self.materials[material];
        if hit.prim as usize >= self.triangles.len() {
            return m.color;
        }
        let (u, v) = (hit.u as f32, hit.v as f32);
        self.attributes.base_color(m, hit.prim, [1.0 - u - v, u, v])
    }

    /// Bytes of shading data (materials, normals, texture coordinates, vertex colours and
    /// texels) the world keeps beyond the primitives.
    pub fn shading_bytes(&self) -> usize {
        self.len() * self.material_ids.bytes_per_primitive()
            + self.smooth_runs.len() * std::mem::size_of::<SmoothRun>()
            + self.smooth_normals.len() * std::mem::size_of::<[Vec3; 3]>()
            + self.attributes.bytes()
    }

    /// Whether the surface of `prim` at `s` is convex toward `s.geometric_normal`, so that a
    /// ray leaving `s` on that side and moving away from the tangent plane cannot hit `prim`
    /// again: a triangle (a plane) from either side, a sphere from outside only.
    #[inline]
    pub fn convex_toward_normal(&self, prim: u32, s: &SurfacePoint) -> bool {
        match (prim as usize).checked_sub(self.triangles.len()) {
            None => true,
            Some(i) => s.geometric_normal.dot(s.position - self.spheres[i].center) > 0.0,
        }
    }

    /// Whether the surface at `s` (on `prim`) faces the ray from outside: its geometric normal,
    /// turned toward the ray, is the outward one, a triangle's winding normal (counterclockwise
    /// vertices seen from outside, as NFF writes polygons) or a sphere's radius. A transmitted
    /// ray enters the material there, and leaves it where this is false. The test compares the
    /// turned normal with the unturned one, never with the ray, so it agrees with the turn.
    #[inline]
    pub fn faces_outward(&self, prim: u32, s: &SurfacePoint) -> bool {
        match self.triangles.get(prim as usize) {
            Some(tri) => s.geometric_normal.dot(tri.normal()) > 0.0,
            None => self.convex_toward_normal(prim, s),
        }
    }

    /// Bytes per primitive of the world and an accelerator that keeps `accel_bytes`:
    /// primitives, shading data and tree over the number of primitives (the figure `--stats`
    /// and the bench report).
    pub fn bytes_per_primitive(&self, accel_bytes: usize) -> f64 {
        let total = self.primitive_bytes() + self.shading_bytes() + accel_bytes;
        total as f64 / self.len().max(1) as f64
    }

    /// The surface frame of `hit`, the nearest hit of `ray`.
    ///
    /// The geometric normal is turned toward the ray's origin (two-sided shading); the shading
    /// normal of a smooth triangle is the normalised barycentric blend of its vertex normals,
    /// flipped to the geometric normal's side (a blend that vanishes falls back to the
    /// geometric normal).
    ///
    /// # Numerical robustness
    /// The hit point is not `origin + t * dir`, whose error grows with the distance travelled,
    /// but the barycentric blend of the triangle's vertices, or the point reprojected onto the
    /// sphere: errors then scale with the primitive's own coordinates, which is what the origin
    /// offset of Ray Tracing Gems ch. 6 (Waechter & Binder) is sized for. With `ray.at(t)`,
    /// large triangles seen from afar shadow themselves (acne).
    #[inline]
    pub fn surface(&self, ray: &Ray, hit: &Hit) -> SurfacePoint {
        let t_count = self.triangles.len() as u32;
        let (position, magnitude, (mut ng, n)) = if hit.prim < t_count {
            let tri = &self.triangles[hit.prim as usize];
            let w0 = 1.0 - hit.u - hit.v;
            let position = tri.v[0] * w0 + tri.v[1] * hit.u + tri.v[2] * hit.v;
            let magnitude = tri.v[0].abs().max(tri.v[1].abs()).max(tri.v[2].abs());
            (
                position,
                magnitude.max_element(),
                self.triangle_normals(tri, hit),
            )
        } else {
            let s = &self.spheres[(hit.prim - t_count) as usize];
            let ng = s.normal_at(ray, hit.t);
            let magnitude = s.center.abs().max_element() + s.radius;
            (s.center + ng * s.radius, magnitude, (ng, ng))
        };
        if ng.dot(ray.dir) > 0.0 {
            ng = -ng;
        }
        let n = if n.dot(ng) < 0.0 { -n } else { n };
        let material = self.material_of(hit.prim);
        SurfacePoint {
            position,
            position_error: HIT_POINT_REL_ERROR * magnitude,
            geometric_normal: ng,
            shading_normal: n,
            material,
            base_color: self.base_color(material, hit),
        }
    }

    /// Geometric and shading normal of a triangle hit (not yet faced to the ray).
    #[inline]
    fn triangle_normals(&self, tri: &Triangle, hit: &Hit) -> (Vec3, Vec3) {
        let ng = tri.normal().normalize_or_zero();
        let n = match self.vertex_normals(hit.prim) {
            Some(vn) => {
                let w0 = 1.0 - hit.u - hit.v;
                (vn[0] * w0 + vn[1] * hit.u + vn[2] * hit.v).normalize_or(ng)
            }
            None => ng,
        };
        (ng, n)
    }
}

/// The error of a scene element whose coordinates this precision cannot hold.
fn overflow(element: String) -> WorldError {
    WorldError::Overflow {
        element,
        precision: std::any::type_name::<Real>(),
    }
}

impl PrimitiveSet for World {
    #[inline]
    fn len(&self) -> usize {
        self.triangles.len() + self.spheres.len()
    }

    #[inline]
    fn bounds(&self, i: u32) -> Aabb {
        let t = self.triangles.len();
        match self.triangles.get(i as usize) {
            Some(tri) => tri.bounds(),
            None => self.spheres[i as usize - t].bounds(),
        }
    }

    #[inline]
    fn clipped_bounds(&self, i: u32, cell: &Aabb) -> Aabb {
        let t = self.triangles.len();
        match self.triangles.get(i as usize) {
            Some(tri) => tri.clipped_bounds(cell),
            None => self.spheres[i as usize - t].clipped_bounds(cell),
        }
    }

    #[inline]
    fn split_bounds(
        &self,
        i: u32,
        bounds: &Aabb,
        cell: &Aabb,
        k: usize,
        pos: Real,
    ) -> (Aabb, Aabb) {
        let t = self.triangles.len();
        match self.triangles.get(i as usize) {
            Some(tri) => tri.split_bounds(bounds, cell, k, pos),
            None => self.spheres[i as usize - t].split_bounds(bounds, cell, k, pos),
        }
    }

    #[inline]
    fn intersect(&self, i: u32, ray: &Ray, t_max: Real) -> Option<Hit> {
        let t = self.triangles.len();
        let h = match self.triangles.get(i as usize) {
            Some(tri) => tri.intersect(ray, t_max),
            None => self.spheres[i as usize - t].intersect(ray, t_max),
        };
        h.map(|h| Hit::new(i, h))
    }

    /// The four-lane triangle and sphere tests (see [`Triangle::intersect_packet`]), inlined
    /// into the walks' leaf loops: no call, and the hits stay in registers.
    #[inline(always)]
    fn intersect_packet(
        &self,
        i: u32,
        packet: &RayPacket,
        t_max: Lanes,
        mask: LaneMask,
    ) -> PacketHits {
        match self.triangles.get(i as usize) {
            Some(tri) => tri.intersect_packet(packet, t_max, mask),
            None => self.spheres[i as usize - self.triangles.len()]
                .intersect_packet(packet, t_max, mask),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::acc::{BruteForce, Query};
    use super::*;
    use glam::DVec3;
    use scene::{Mesh, SphereDesc};

    fn quad(z: f64, material: u32, normals: bool) -> Mesh {
        Mesh {
            positions: vec![
                DVec3::new(-1.0, -1.0, z),
                DVec3::new(1.0, -1.0, z),
                DVec3::new(1.0, 1.0, z),
                DVec3::new(-1.0, 1.0, z),
            ],
            normals: normals.then(|| vec![Color::Z; 4]),
            colors: None,
            uvs: None,
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            material,
        }
    }

    fn two_materials() -> Vec<Material> {
        vec![
            Material::default(),
            Material {
                color: Color::X,
                ..Material::default()
            },
        ]
    }

    #[test]
    fn triangles_come_first_then_spheres() {
        let scene = Scene {
            materials: two_materials(),
            meshes: vec![quad(0.0, 1, false)],
            spheres: vec![SphereDesc {
                center: DVec3::new(0.0, 0.0, 5.0),
                radius: 1.0,
                material: 0,
            }],
            ..Scene::default()
        };
        let w = World::new(&scene).unwrap();
        assert_eq!(w.len(), 3);
        assert_eq!((w.triangle_count(), w.sphere_count()), (2, 1));
        assert_eq!(
            (w.material_of(0), w.material_of(1), w.material_of(2)),
            (1, 1, 0)
        );
        // Index 2 is the sphere: a ray along +z from z=10 backwards hits it at z=6.
        let r = Ray::new(Vec3::new(0.0, 0.0, 10.0), -Vec3::Z);
        assert_eq!(w.intersect(2, &r, Real::INFINITY).unwrap().t, 4.0);
        assert_eq!(w.intersect(2, &r, Real::INFINITY).unwrap().prim, 2);
        // (0.5, -0.5) lies in triangle 0 only.
        let r = Ray::new(Vec3::new(0.5, -0.5, 10.0), -Vec3::Z);
        assert_eq!(w.intersect(0, &r, Real::INFINITY).map(|h| h.prim), Some(0));
        assert!(w.intersect(1, &r, Real::INFINITY).is_none());
        assert_eq!(
            PrimitiveSet::bounds(&w, 2),
            Aabb::new(
                Vec3::new(-1.0, -1.0, 4.0),
                Vec3::splat(1.0) + Vec3::new(0.0, 0.0, 5.0)
            )
        );
        assert_eq!(
            w.bounding_box(),
            Aabb::new(Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 6.0))
        );
    }

    #[test]
    fn sphere_only_world_keeps_no_triangle_data() {
        let scene = Scene {
            spheres: vec![
                SphereDesc {
                    center: DVec3::ZERO,
                    radius: 1.0,
                    material: 0,
                };
                10
            ],
            ..Scene::default()
        };
        let w = World::new(&scene).unwrap();
        assert_eq!(w.triangle_count(), 0);
        assert_eq!(w.smooth_triangle_count(), 0);
        // Two bytes of material index per sphere, nothing else.
        assert_eq!(w.shading_bytes(), 20);
        assert_eq!(w.materials().len(), 1, "default material supplied");
    }

    #[test]
    fn vertex_normals_only_for_smooth_meshes_and_runs_merge() {
        let scene = Scene {
            materials: two_materials(),
            meshes: vec![
                quad(0.0, 0, true),
                quad(1.0, 0, true),
                quad(2.0, 0, false),
                quad(3.0, 1, true),
            ],
            ..Scene::default()
        };
        let w = World::new(&scene).unwrap();
        assert_eq!(w.smooth_triangle_count(), 6);
        // Meshes 0 and 1 merged into one run, mesh 3 another.
        assert_eq!(w.smooth_runs.len(), 2);
        for t in 0..4 {
            assert!(w.vertex_normals(t).is_some(), "triangle {t}");
        }
        assert!(w.vertex_normals(4).is_none());
        assert!(w.vertex_normals(5).is_none());
        assert!(w.vertex_normals(6).is_some());
        assert!(w.vertex_normals(7).is_some());
        assert!(w.vertex_normals(8).is_none(), "past the end");
    }

    #[test]
    fn degenerate_triangles_are_kept_and_never_hit() {
        let mesh = Mesh {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::X * 2.0, DVec3::Y],
            normals: None,
            colors: None,
            uvs: None,
            triangles: vec![[0, 1, 2], [0, 1, 3]],
            material: 0,
        };
        let w = World::new(&Scene {
            meshes: vec![mesh],
            ..Scene::default()
        })
        .unwrap();
        assert_eq!(w.len(), 2);
        let r = Ray::new(Vec3::new(0.5, 0.0, 1.0), -Vec3::Z);
        assert!(w.intersect(0, &r, Real::INFINITY).is_none());
        let r = Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z);
        assert_eq!(w.intersect(1, &r, Real::INFINITY).map(|h| h.prim), Some(1));
    }

    #[test]
    fn bad_indices_are_errors() {
        let mut bad_vertex = quad(0.0, 0, false);
        bad_vertex.triangles[1] = [0, 2, 9];
        let e = World::new(&Scene {
            meshes: vec![bad_vertex],
            ..Scene::default()
        })
        .unwrap_err();
        assert_eq!(
            e,
            WorldError::VertexIndex {
                mesh: 0,
                triangle: 1,
                index: 9,
                count: 4
            }
        );
        let e = World::new(&Scene {
            meshes: vec![quad(0.0, 2, false)],
            materials: two_materials(),
            ..Scene::default()
        })
        .unwrap_err();
        assert!(e.to_string().contains("material 2"), "{e}");
        let mut bad_normals = quad(0.0, 0, true);
        bad_normals.normals.as_mut().unwrap().pop();
        assert!(matches!(
            World::new(&Scene {
                meshes: vec![bad_normals],
                ..Scene::default()
            }),
            Err(WorldError::NormalCount { .. })
        ));
    }

    #[test]
    fn wide_material_ids_beyond_u16() {
        let n = 70_000usize;
        let scene = Scene {
            materials: vec![Material::default(); n],
            spheres: vec![SphereDesc {
                center: DVec3::ZERO,
                radius: 1.0,
                material: (n - 1) as u32,
            }],
            ..Scene::default()
        };
        let w = World::new(&scene).unwrap();
        assert_eq!(w.material_of(0), n - 1);
    }

    #[test]
    fn added_lights_rescale_all_intensities() {
        let mut w = World::new(&Scene {
            lights: vec![scene::Light::whitted(
                DVec3::X,
                Some(Color::new(1.0, 0.0, 0.0)),
            )],
            ..Scene::default()
        })
        .unwrap();
        assert_eq!(w.lights()[0].intensity, Color::X);
        w.add_light(Vec3::Y, None);
        let s = 1.0 / 2f32.sqrt();
        assert_eq!(w.lights()[0].intensity, Color::new(s, 0.0, 0.0));
        assert_eq!(
            w.lights()[1],
            Light {
                position: Vec3::Y,
                intensity: Color::splat(s),
                shape: Shape::Point,
                photometric: None,
            }
        );
    }

    #[test]
    fn light_intensity_follows_the_peers() {
        let w = light_intensity(None, 4);
        assert_eq!(w, Color::splat(0.5));
        assert_eq!(
            light_intensity(Some(Color::new(1.0, 0.5, 0.0)), 1),
            Color::new(1.0, 0.5, 0.0)
        );
        assert_eq!(
            light_intensity(Some(Color::new(1.0, 0.5, 0.0)), 4),
            Color::new(0.5, 0.25, 0.0)
        );
    }

    /// A shadow ray may skip the surface it leaves only where that surface is convex toward
    /// the side it leaves on: a triangle from both sides, a sphere from outside, never a
    /// sphere from inside (a ray from its inner wall toward an outside light hits the far
    /// wall).
    #[test]
    fn convex_toward_the_normal_only_outside_spheres() {
        let w = World::new(&Scene {
            meshes: vec![quad(0.0, 0, false)],
            spheres: vec![SphereDesc {
                center: DVec3::new(0.0, 0.0, 5.0),
                radius: 2.0,
                material: 0,
            }],
            ..Scene::default()
        })
        .unwrap();
        let brute = BruteForce::new(&w);
        let at = |o: Vec3, d: Vec3| {
            let r = Ray::new(o, d);
            let h = brute.nearest(&w, &r, Real::INFINITY).unwrap();
            // (hit a sphere, convex toward the faced normal)
            (
                h.prim >= 2,
                w.convex_toward_normal(h.prim, &w.surface(&r, &h)),
            )
        };
        assert_eq!(at(Vec3::new(0.1, 0.2, -1.0), Vec3::Z), (false, true));
        assert_eq!(at(Vec3::new(0.1, 0.2, 1.0), -Vec3::Z), (false, true));
        assert_eq!(at(Vec3::new(0.1, 0.2, 10.0), -Vec3::Z), (true, true));
        assert_eq!(at(Vec3::new(0.1, 0.2, 5.0), Vec3::Z), (true, false));
    }

    #[test]
    fn surface_faces_the_ray_and_interpolates_normals() {
        let mut m = quad(0.0, 0, true);
        // Normals tilted toward +x at vertices 1 and 2 (x = +1), toward -x at 0 and 3.
        let a = Color::new(0.5, 0.0, 1.0).normalize();
        let b = Color::new(-0.5, 0.0, 1.0).normalize();
        m.normals = Some(vec![b, a, a, b]);
        let w = World::new(&Scene {
            meshes: vec![m],
            ..Scene::default()
        })
        .unwrap();
        // From above: faced normal +z; at x = 0 the blend is straight up.
        let r = Ray::new(Vec3::new(0.0, -0.5, 1.0), -Vec3::Z);
        let h = BruteForce::new(&w).nearest(&w, &r, Real::INFINITY).unwrap();
        let s = w.surface(&r, &h);
        assert_eq!(s.geometric_normal, Vec3::Z);
        assert!(
            (s.shading_normal - Vec3::Z).length() < 1e-6,
            "{:?}",
            s.shading_normal
        );
        // At x = 0.5 the blend is 3/4 a + 1/4 b, normalised.
        let r = Ray::new(Vec3::new(0.5, -0.5, 1.0), -Vec3::Z);
        let h = BruteForce::new(&w).nearest(&w, &r, Real::INFINITY).unwrap();
        let s = w.surface(&r, &h);
        let want = vec3_from_f32((a * 0.75 + b * 0.25).normalize());
        assert!(
            (s.shading_normal - want).length() < 1e-5,
            "{:?} vs {want:?}",
            s.shading_normal
        );
        // From below: both normals flip to -z's side.
        let r = Ray::new(Vec3::new(0.5, -0.5, -1.0), Vec3::Z);
        let h = BruteForce::new(&w).nearest(&w, &r, Real::INFINITY).unwrap();
        let s = w.surface(&r, &h);
        assert_eq!(s.geometric_normal, -Vec3::Z);
        assert!(
            (s.shading_normal + want).length() < 1e-5,
            "{:?}",
            s.shading_normal
        );
        assert!((s.position - Vec3::new(0.5, -0.5, 0.0)).length() < 1e-6);
    }
}
