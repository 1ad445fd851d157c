//! `ships`: a small fleet on a mirror-like sea. Not an SPD scene: designed here to the paper's
//! counts (1004 triangles, 13 spheres, 2 lights).
//!
//! Three square-rigged ships run before the wind (sails bellied forward, flags streaming ahead):
//! a three-masted flagship and two brigs. Buoys mark the water, gilded balls top the flagship's
//! masts, and a broadside's cannon balls fly across the water toward a brig.
//!
//! # Triangle budget (exact; the tests check every line)
//! | part | triangles | flagship | brig (× 2) |
//! |---|---|---:|---:|
//! | hull sides | 2 sides × `segments` × 3 rows × 2 | 120 (10 segments) | 96 (8) |
//! | deck | 2 × `segments` − 1 (the bow is a point) | 19 | 15 |
//! | transom | a 7-gon, fan of 5 | 5 | 5 |
//! | stern castle | open box, 5 faces | 10 | 10 |
//! | forecastle | open box, 5 faces | 10 | — |
//! | masts | 6-sided open spar, 12 each | 36 (3) | 24 (2) |
//! | yards | 4-sided open spar, 8 each, one per sail | 48 (6) | 32 (4) |
//! | square sails | 4 × 3 grid, 24 each | 144 (6) | 96 (4) |
//! | bowsprit | 4-sided open spar | 8 | 8 |
//! | jib | a triangle split in 4 | 4 | 4 |
//! | flags | 2 each: one per mast, the brigs also a pennant | 6 | 6 |
//! | **ship** | | **410** | **296** |
//!
//! The fleet is 410 + 2 × 296 = 1002 triangles, and the sea a square of 2: 1004.
//!
//! Spheres (13): 3 gilded mast trucks on the flagship, 5 buoys, 5 cannon balls.
//!
//! # The sea
//! A square of 2 triangles turned to the view, 220 units on a side, reaching 200 units ahead of
//! the camera (its far edge is the horizon), with a mirror weight Ks = 0.45. It is kept this
//! small on purpose: the shader takes hit points as `origin + t * direction`, whose error grows
//! with the size of the triangle hit, and on a square of 600 units (slightly) or 4000 units
//! (badly) the secondary rays' origin offsets (Ray Tracing Gems ch. 6, sized for points
//! interpolated from the vertices) no longer cover it: the sea is speckled with self-shadowing.

use super::math::{v3, Affine, M3, V3};
use super::{empty_scene, material, MeshBuilder, View};
use scene::{Scene, SphereDesc};

/// Material (and mesh) indices.
const SEA: usize = 0;
const HULL: usize = 1;
const WALE: usize = 2;
const DECK: usize = 3;
const SPAR: usize = 4;
const SAIL: usize = 5;
const FLAG: usize = 6;
/// Materials of spheres only.
const GOLD: u32 = 7;
const BUOY: u32 = 8;
const IRON: u32 = 9;
/// Meshes with smooth normals (averaged over shared vertices).
const SMOOTH: [usize; 3] = [HULL, WALE, SAIL];
const MESHES: usize = 7;

/// Half the side of the sea square, and how far it reaches behind the camera. Its far edge, 200
/// units ahead, lies 3° below the horizon. (A much larger square shows self-shadowing speckles
/// with today's renderer: see the module docs.)
const SEA_HALF: f64 = 110.0;
const SEA_BEHIND: f64 = 20.0;

/// A mast: where it stands (`at`, from the stern 0 to the bow 1), its height above the deck,
/// and whether it carries a pennant below its flag.
#[derive(Clone, Copy, Debug)]
struct Mast {
    at: f64,
    height: f64,
    pennant: bool,
}

/// One ship, in its own frame (x to the bow, y to port, z up, the waterline at z = 0), and where
/// it sails.
#[derive(Clone, Copy, Debug)]
struct Ship {
    length: f64,
    beam: f64,
    draft: f64,
    freeboard: f64,
    segments: usize,
    forecastle: bool,
    /// Stern to bow.
    masts: &'static [Mast],
    position: (f64, f64),
    heading_deg: f64,
    /// Roll to starboard, degrees.
    heel_deg: f64,
}

/// Square sails per mast: a course and a topsail.
const SAILS_PER_MAST: usize = 2;
/// The sail grid: quads across and down.
const SAIL_COLUMNS: usize = 4;
const SAIL_ROWS: usize = 3;
/// Rows of the hull's cross-section from gunwale to keel: (fraction of the half-width, fraction of
/// the way down from gunwale to keel).
const SECTION: [(f64, f64); 4] = [(0.94, 0.0), (1.0, 0.42), (0.72, 0.78), (0.0, 1.0)];

const FLAGSHIP: Ship = Ship {
    length: 14.0,
    beam: 4.0,
    draft: 1.3,
    freeboard: 1.4,
    segments: 10,
    forecastle: true,
    masts: &[
        Mast {
            at: 0.25,
            height: 9.0,
            pennant: false,
        },
        Mast {
            at: 0.5,
            height: 13.0,
            pennant: false,
        },
        Mast {
            at: 0.74,
            height: 11.5,
            pennant: false,
        },
    ],
    position: (-2.2, -5.4),
    heading_deg: 180.0,
    heel_deg: 4.0,
};

const BRIG_MASTS: &[Mast] = &[
    Mast {
        at: 0.4,
        height: 10.0,
        pennant: true,
    },
    Mast {
        at: 0.7,
        height: 9.0,
        pennant: false,
    },
];

const BRIGS: [Ship; 2] = [
    Ship {
        length: 10.0,
        beam: 3.0,
        draft: 1.0,
        freeboard: 1.1,
        segments: 8,
        forecastle: false,
        masts: BRIG_MASTS,
        position: (4.2, 24.4),
        heading_deg: 190.0,
        heel_deg: 5.0,
    },
    Ship {
        length: 10.0,
        beam: 3.0,
        draft: 1.0,
        freeboard: 1.1,
        segments: 8,
        forecastle: false,
        masts: BRIG_MASTS,
        position: (46.4, 4.8),
        heading_deg: 172.0,
        heel_deg: 3.0,
    },
];

/// The ships scene: 1004 triangles, 13 spheres, 2 lights, at [`RESOLUTION`](super::RESOLUTION).
pub fn ships() -> Scene {
    let view = View {
        from: v3(-40.0, -30.0, 10.0),
        at: v3(0.0, 0.0, 3.5),
        up: v3(0.0, 0.0, 1.0),
        angle_deg: 45.0,
        hither: 0.01,
    };
    let lights = [v3(-300.0, -150.0, 350.0), v3(-100.0, -400.0, 150.0)];
    let mut scene = empty_scene(view, v3(0.55, 0.72, 0.92), &lights);
    scene.materials = vec![
        material([0.06, 0.18, 0.3, 0.5, 0.45, 80.0, 0.0, 1.0]), // sea
        material([0.14, 0.09, 0.05, 0.9, 0.1, 20.0, 0.0, 1.0]), // hull (tarred)
        material([0.68, 0.48, 0.2, 0.9, 0.1, 20.0, 0.0, 1.0]),  // wale (ochre topsides)
        material([0.62, 0.46, 0.28, 1.0, 0.0, 1.0, 0.0, 1.0]),  // deck and castles
        material([0.3, 0.18, 0.08, 1.0, 0.0, 1.0, 0.0, 1.0]),   // masts and spars
        material([0.96, 0.93, 0.84, 0.75, 0.0, 1.0, 0.0, 1.0]), // sails
        material([0.85, 0.08, 0.08, 1.0, 0.0, 1.0, 0.0, 1.0]),  // flags
        material([0.9, 0.72, 0.25, 0.6, 0.4, 40.0, 0.0, 1.0]),  // gilding
        material([0.95, 0.3, 0.05, 0.8, 0.2, 30.0, 0.0, 1.0]),  // buoys
        material([0.12, 0.12, 0.13, 0.5, 0.5, 60.0, 0.0, 1.0]), // iron
    ];
    let mut fleet = Fleet {
        meshes: std::array::from_fn(|_| MeshBuilder::new(false)),
        spheres: Vec::new(),
    };
    // The sea: a square turned to the view, from a little behind the camera to far ahead, so
    // that its far edge makes a straight horizon.
    let ahead = v3(view.at.x - view.from.x, view.at.y - view.from.y, 0.0).normalize();
    let right = ahead.cross(V3::Z);
    let centre = v3(view.from.x, view.from.y, 0.0) + ahead * (SEA_HALF - SEA_BEHIND);
    let sea = &mut fleet.meshes[SEA];
    let c = [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
        .map(|(a, r)| sea.vertex(centre + (ahead * a + right * r) * SEA_HALF, None));
    sea.quad(c[0], c[1], c[2], c[3]);

    let flagship = fleet.ship(&FLAGSHIP);
    // Gilded balls on the flagship's mast tops.
    for top in flagship.mast_tops {
        fleet.sphere(top + v3(0.0, 0.0, 0.12), 0.18, GOLD);
    }
    for brig in &BRIGS {
        fleet.ship(brig);
    }
    // Buoys, bobbing low in the water.
    for (x, y, r) in [
        (-27.2, -10.4, 0.45),
        (-12.2, -20.4, 0.45),
        (-19.8, 1.4, 0.45),
        (12.4, -8.2, 0.45),
        (4.4, 10.8, 0.45),
    ] {
        fleet.sphere(v3(x, y, r * 0.4), r, BUOY);
    }
    // A broadside in flight: five cannon balls along a ballistic arc from the flagship's
    // starboard side toward the first brig.
    let from = flagship
        .frame
        .point(v3(0.0, -FLAGSHIP.beam * 0.5, FLAGSHIP.freeboard * 0.6));
    let to = v3(BRIGS[0].position.0, BRIGS[0].position.1, 1.0);
    for k in 0..5 {
        let t = 0.18 + 0.14 * k as f64;
        let p = from + (to - from) * t + v3(0.0, 0.0, 16.0 * t * (1.0 - t));
        fleet.sphere(p, 0.4, IRON);
    }

    let Fleet { meshes, spheres } = fleet;
    scene.meshes = meshes
        .into_iter()
        .enumerate()
        .map(|(i, m)| {
            let m = if SMOOTH.contains(&i) { m.smoothed() } else { m };
            m.finish(i as u32)
        })
        .collect();
    scene.spheres = spheres;
    scene
}

#[derive(Debug)]
struct Fleet {
    meshes: [MeshBuilder; MESHES],
    spheres: Vec<SphereDesc>,
}

/// What the scene needs to know of a built ship.
#[derive(Debug)]
struct Built {
    frame: Affine,
    mast_tops: Vec<V3>,
}

impl Fleet {
    fn sphere(&mut self, center: V3, radius: f64, material: u32) {
        self.spheres.push(SphereDesc {
            center: center.dvec(),
            radius,
            material,
        });
    }

    /// Adds one ship; returns its frame and its mast tops (in the world).
    fn ship(&mut self, ship: &Ship) -> Built {
        let frame = Affine::translation(v3(ship.position.0, ship.position.1, 0.0)).then_after(
            &Affine::linear(
                M3::rotation(V3::Z, ship.heading_deg.to_radians())
                    * M3::rotation(V3::X, ship.heel_deg.to_radians()),
            ),
        );
        let mut s = Local { frame, fleet: self };
        let hull = HullShape { ship: *ship };
        s.hull(&hull);
        // The castles: open boxes standing on the deck.
        let aft = 0.2;
        let w = hull.half_width(aft) * 0.8;
        s.open_box(
            v3(hull.x(0.0) + 0.1, -w, hull.gunwale(0.0) - 0.2),
            v3(hull.x(aft), w, hull.gunwale(0.0) + 0.55 * ship.freeboard),
        );
        if ship.forecastle {
            let (s0, s1) = (0.78, 0.88);
            let w = hull.half_width(s1) * 0.85;
            s.open_box(
                v3(hull.x(s0), -w, hull.gunwale(s0) - 0.2),
                v3(hull.x(s1), w, hull.gunwale(s1) + 0.3 * ship.freeboard),
            );
        }
        let mut mast_tops = Vec::new();
        for mast in ship.masts {
            let x = hull.x(mast.at);
            let deck = hull.gunwale(mast.at) - 0.1;
            let top = deck + mast.height;
            let r = 0.012 * ship.length;
            s.spar(v3(x, 0.0, deck), v3(x, 0.0, top), r, r * 0.5, 6);
            mast_tops.push(frame.point(v3(x, 0.0, top)));
            // Course and topsail, each hanging from its yard, bellied forward.
            let h = mast.height;
            let sails = [(0.14, 0.52, 0.26, 0.27), (0.55, 0.86, 0.18, 0.24)];
            for &(bottom, yard, top_half, bottom_half) in &sails[..SAILS_PER_MAST] {
                let zy = deck + yard * h;
                let zb = deck + bottom * h;
                let xs = x + 1.5 * r;
                s.spar(
                    v3(xs, -(top_half * h + 0.2), zy),
                    v3(xs, top_half * h + 0.2, zy),
                    r * 0.45,
                    r * 0.45,
                    4,
                );
                s.sail(
                    [
                        v3(xs, -top_half * h, zy),
                        v3(xs, top_half * h, zy),
                        v3(xs, -bottom_half * h, zb),
                        v3(xs, bottom_half * h, zb),
                    ],
                    0.1 * h,
                );
            }
            // The flag streams forward, with the wind.
            let fz = top - 0.03 * h;
            s.flag(v3(x, 0.0, fz), 0.1 * h, 0.06 * h);
            if mast.pennant {
                s.flag(v3(x, 0.0, deck + 0.9 * h), 0.16 * h, 0.025 * h);
            }
        }
        // Bowsprit and jib.
        let bow = v3(hull.x(1.0), 0.0, hull.gunwale(1.0));
        let angle = 20f64.to_radians();
        let tip = bow + v3(angle.cos(), 0.0, angle.sin()) * (0.32 * ship.length);
        let r = 0.01 * ship.length;
        s.spar(bow - v3(0.6, 0.0, 0.15), tip, r, r * 0.5, 4);
        let fore = ship.masts.last().expect("a ship has masts");
        let head = v3(
            hull.x(fore.at) + 0.2,
            0.0,
            hull.gunwale(fore.at) + 0.8 * fore.height,
        );
        let clew = v3(
            0.5 * (hull.x(fore.at) + hull.x(1.0)),
            -0.12 * ship.length,
            hull.gunwale(1.0) + 0.12 * fore.height,
        );
        s.jib(tip, head, clew);
        Built { frame, mast_tops }
    }
}

/// The hull's lines: station `t` runs from the stern (0) to the bow (1).
#[derive(Clone, Copy, Debug)]
struct HullShape {
    ship: Ship,
}

impl HullShape {
    fn x(&self, t: f64) -> f64 {
        (t - 0.5) * self.ship.length
    }

    /// Half the beam at the gunwale's widest row: full amidships, 0.65 at the transom, 0 at
    /// the stem.
    fn half_width(&self, t: f64) -> f64 {
        let f = if t < 0.45 {
            let u = (0.45 - t) / 0.45;
            1.0 - 0.35 * u * u
        } else {
            let u = (t - 0.45) / 0.55;
            (1.0 - u * u).max(0.0).powf(0.6)
        };
        0.5 * self.ship.beam * f
    }

    /// Gunwale height: a sheer rising toward bow and stern.
    fn gunwale(&self, t: f64) -> f64 {
        let u = 2.0 * t - 1.0;
        self.ship.freeboard * (1.0 + 0.25 * u * u + 0.35 * (1.0 - t).powi(4))
    }

    /// Keel depth (negative): rising at the forefoot to meet the stem.
    fn keel(&self, t: f64) -> f64 {
        let u = ((t - 0.7) / 0.3).max(0.0);
        -self.ship.draft * (1.0 - 0.85 * u * u)
    }

    /// Row `j` of the section at station `t`, on the port side.
    fn point(&self, t: f64, j: usize) -> V3 {
        let (width, down) = SECTION[j];
        let g = self.gunwale(t);
        let k = self.keel(t);
        let z = g - (g - k) * down;
        // A raked stem and a slightly raked stern: higher rows reach further out.
        let rise = 1.0 - down;
        let rake =
            0.06 * self.ship.length * t.powi(3) - 0.02 * self.ship.length * (1.0 - t).powi(3);
        v3(self.x(t) + rake * rise, self.half_width(t) * width, z)
    }
}

/// Adds primitives given in a ship's frame.
struct Local<'a> {
    frame: Affine,
    fleet: &'a mut Fleet,
}

impl Local<'_> {
    fn vertex(&mut self, part: usize, p: V3) -> u32 {
        let p = self.frame.point(p);
        self.fleet.meshes[part].vertex(p, None)
    }

    fn hull(&mut self, hull: &HullShape) {
        let n = hull.ship.segments;
        let rows = SECTION.len();
        for side in [1.0, -1.0] {
            // One grid of vertices per side and material band; the wale is the top row of quads.
            for (part, j0, j1) in [(WALE, 0, 1), (HULL, 1, rows - 1)] {
                let mut ids = Vec::new();
                for i in 0..=n {
                    let t = i as f64 / n as f64;
                    for j in j0..=j1 {
                        let p = hull.point(t, j);
                        ids.push(self.vertex(part, v3(p.x, side * p.y, p.z)));
                    }
                }
                let stride = j1 - j0 + 1;
                let id = |i: usize, j: usize| ids[i * stride + (j - j0)];
                for i in 0..n {
                    for j in j0..j1 {
                        let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                        let mesh = &mut self.fleet.meshes[part];
                        if side > 0.0 {
                            mesh.quad(a, b, c, d);
                        } else {
                            mesh.quad(a, d, c, b);
                        }
                    }
                }
            }
        }
        // Deck: between the port and starboard gunwales, closing at the stem in one triangle.
        let mut port = Vec::new();
        let mut starboard = Vec::new();
        for i in 0..=n {
            let p = hull.point(i as f64 / n as f64, 0);
            port.push(self.vertex(DECK, p));
            starboard.push(self.vertex(DECK, v3(p.x, -p.y, p.z)));
        }
        let deck = &mut self.fleet.meshes[DECK];
        for i in 0..n {
            if i + 1 == n {
                deck.triangle(starboard[i], starboard[i + 1], port[i]);
            } else {
                deck.quad(starboard[i], starboard[i + 1], port[i + 1], port[i]);
            }
        }
        // Transom: the stern section, port gunwale down to the keel and up to starboard.
        let mut ring: Vec<V3> = (0..rows).map(|j| hull.point(0.0, j)).collect();
        ring.extend((0..rows - 1).rev().map(|j| {
            let p = hull.point(0.0, j);
            v3(p.x, -p.y, p.z)
        }));
        let ids: Vec<u32> = ring.iter().map(|&p| self.vertex(HULL, p)).collect();
        let keel = rows - 1;
        for k in 0..ids.len() {
            let (a, b) = (k, (k + 1) % ids.len());
            if a != keel && b != keel {
                self.fleet.meshes[HULL].triangle(ids[keel], ids[a], ids[b]);
            }
        }
    }

    /// A box from `lo` to `hi` without its bottom: sides of hull, top of deck.
    fn open_box(&mut self, lo: V3, hi: V3) {
        let corner = |i: usize, z: f64| {
            let (x, y) = [(lo.x, lo.y), (hi.x, lo.y), (hi.x, hi.y), (lo.x, hi.y)][i % 4];
            v3(x, y, z)
        };
        for i in 0..4 {
            let q = [
                corner(i, lo.z),
                corner(i + 1, lo.z),
                corner(i + 1, hi.z),
                corner(i, hi.z),
            ]
            .map(|p| self.vertex(WALE, p));
            self.fleet.meshes[WALE].quad(q[0], q[1], q[2], q[3]);
        }
        let q = [0, 1, 2, 3].map(|i| self.vertex(DECK, corner(i, hi.z)));
        self.fleet.meshes[DECK].quad(q[0], q[1], q[2], q[3]);
    }

    /// An open tapered spar of `sides` sides from `a` (radius `ra`) to `b` (radius `rb`).
    fn spar(&mut self, a: V3, b: V3, ra: f64, rb: f64, sides: usize) {
        let u = (b - a).normalize();
        let reference = if u.z.abs() < 0.9 { V3::Z } else { V3::X };
        let e1 = reference.cross(u).normalize();
        let e2 = u.cross(e1);
        let mut ring = Vec::new();
        for i in 0..sides {
            let (sin, cos) = (i as f64 * std::f64::consts::TAU / sides as f64).sin_cos();
            let w = e1 * cos + e2 * sin;
            ring.push((self.vertex(SPAR, a + w * ra), self.vertex(SPAR, b + w * rb)));
        }
        for i in 0..sides {
            let (b0, t0) = ring[i];
            let (b1, t1) = ring[(i + 1) % sides];
            self.fleet.meshes[SPAR].quad(b0, b1, t1, t0);
        }
    }

    /// A square sail from its corners (top port, top starboard, bottom port, bottom starboard,
    /// in a plane x = const), bellied forward by up to `belly`.
    fn sail(&mut self, corners: [V3; 4], belly: f64) {
        let [tl, tr, bl, br] = corners;
        let mut ids = Vec::new();
        for row in 0..=SAIL_ROWS {
            let v = row as f64 / SAIL_ROWS as f64;
            for col in 0..=SAIL_COLUMNS {
                let u = col as f64 / SAIL_COLUMNS as f64;
                let top = tl + (tr - tl) * u;
                let bottom = bl + (br - bl) * u;
                let across = 1.0 - (2.0 * u - 1.0).powi(2);
                let down = (0.8 * std::f64::consts::PI * v).sin();
                let p = top + (bottom - top) * v + V3::X * (belly * across * down);
                ids.push(self.vertex(SAIL, p));
            }
        }
        let w = SAIL_COLUMNS + 1;
        for row in 0..SAIL_ROWS {
            for col in 0..SAIL_COLUMNS {
                let (a, b) = (ids[row * w + col], ids[row * w + col + 1]);
                let (c, d) = (ids[(row + 1) * w + col + 1], ids[(row + 1) * w + col]);
                self.fleet.meshes[SAIL].quad(a, b, c, d);
            }
        }
    }

    /// A triangular jib from its three corners, split at the edge midpoints (4 triangles), the
    /// midpoints bellied to leeward.
    fn jib(&mut self, tack: V3, head: V3, clew: V3) {
        let belly = v3(0.0, -0.35, 0.0);
        let mid = |p: V3, q: V3| (p + q) * 0.5 + belly;
        let pts = [
            tack,
            head,
            clew,
            mid(tack, head),
            mid(head, clew),
            mid(clew, tack),
        ];
        let [a, b, c, ab, bc, ca] = pts.map(|p| self.vertex(SAIL, p));
        let m = &mut self.fleet.meshes[SAIL];
        m.triangle(a, ab, ca);
        m.triangle(ab, b, bc);
        m.triangle(ca, bc, c);
        m.triangle(ab, bc, ca);
    }

    /// A flag hoisted at `at`, streaming `length` forward (+x), `height` tall, with a little
    /// twist in the wind (2 triangles).
    fn flag(&mut self, at: V3, length: f64, height: f64) {
        let q = [
            at,
            at + v3(length, 0.15 * length, -0.1 * height),
            at + v3(length, 0.15 * length, -1.1 * height),
            at + v3(0.0, 0.0, -height),
        ]
        .map(|p| self.vertex(FLAG, p));
        self.fleet.meshes[FLAG].quad(q[0], q[1], q[2], q[3]);
    }
}

/// Triangles of one ship by the budget of the module documentation.
#[cfg(test)]
fn budget(ship: &Ship) -> usize {
    let n = ship.segments;
    let masts = ship.masts.len();
    let sails = masts * SAILS_PER_MAST;
    let flags = masts + ship.masts.iter().filter(|m| m.pennant).count();
    2 * n * (SECTION.len() - 1) * 2
        + (2 * n - 1)
        + 5
        + 10
        + if ship.forecastle { 10 } else { 0 }
        + 12 * masts
        + 8 * sails
        + 2 * SAIL_COLUMNS * SAIL_ROWS * sails
        + 8
        + 4
        + 2 * flags
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_ship_keeps_its_budget() {
        assert_eq!(budget(&FLAGSHIP), 410);
        assert_eq!(budget(&BRIGS[0]), 296);
        assert_eq!(budget(&BRIGS[1]), 296);
        for ship in std::iter::once(&FLAGSHIP).chain(&BRIGS) {
            let mut fleet = Fleet {
                meshes: std::array::from_fn(|_| MeshBuilder::new(false)),
                spheres: Vec::new(),
            };
            fleet.ship(ship);
            let total: usize = fleet.meshes.iter().map(MeshBuilder::triangle_count).sum();
            assert_eq!(total, budget(ship));
        }
    }
}
