//! A pixel's ray tree as a list of decisions ([`Event`]), in the order the Whitted integrator
//! takes them (depth first: a ray's hit, its lights in order, then its mirror ray), and where
//! two such lists first part ([`first_divergence`]), which names what decided a pixel.

/// One decision along a pixel's ray tree.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event {
    /// The nearest hit of the ray at `depth` (0: primary): the primitive, or none.
    Hit { depth: u8, prim: Option<u32> },
    /// Light `light` at the hit of depth `depth`.
    Light {
        depth: u8,
        light: u8,
        state: LightState,
    },
}

/// What a light does at a hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightState {
    /// Behind the surface (`n·L <= 0`): no shadow ray.
    Back,
    /// The shadow ray reached the light.
    Lit,
    /// The shadow ray was blocked.
    Shadowed,
}

/// What differs first between two ray trees of one pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Divergence {
    /// The primary ray hits another primitive (or one of them misses).
    PrimaryHit,
    /// A light is in front of the surface in one tree and behind it in the other.
    LightSide { depth: u8 },
    /// A shadow ray is blocked in one tree and not in the other.
    Shadow { depth: u8 },
    /// A mirror ray (`depth >= 1`) hits another primitive.
    MirrorHit { depth: u8 },
    /// The same decisions: the colours differ by the shading arithmetic alone.
    None,
}

impl Divergence {
    pub fn label(self) -> String {
        match self {
            Divergence::PrimaryHit => "primary hit".into(),
            Divergence::LightSide { depth } => format!("light side (depth {depth})"),
            Divergence::Shadow { depth } => format!("shadow ray (depth {depth})"),
            Divergence::MirrorHit { depth } => format!("mirror hit (depth {depth})"),
            Divergence::None => "no decision (shading arithmetic)".into(),
        }
    }
}

/// The index of the first event where `a` and `b` part, and what it is.
pub fn first_divergence(a: &[Event], b: &[Event]) -> (usize, Divergence) {
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        if x == y {
            continue;
        }
        let kind = match (*x, *y) {
            (Event::Hit { depth: 0, .. }, _) => Divergence::PrimaryHit,
            (Event::Hit { depth, .. }, _) => Divergence::MirrorHit { depth },
            (
                Event::Light {
                    depth, state: s, ..
                },
                Event::Light { state: t, .. },
            ) if s == LightState::Back || t == LightState::Back => Divergence::LightSide { depth },
            (Event::Light { depth, .. }, _) => Divergence::Shadow { depth },
        };
        return (i, kind);
    }
    // One list is a prefix of the other only when the trees agree (same hits, same lights).
    (a.len().min(b.len()), Divergence::None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_differing_decision_names_the_divergence() {
        let hit = |depth, prim| Event::Hit { depth, prim };
        let light = |depth, light, state| Event::Light {
            depth,
            light,
            state,
        };
        let a = [hit(0, Some(3)), light(0, 0, LightState::Lit), hit(1, None)];
        assert_eq!(first_divergence(&a, &a), (3, Divergence::None));
        let b = [hit(0, Some(4))];
        assert_eq!(first_divergence(&a, &b), (0, Divergence::PrimaryHit));
        let c = [
            hit(0, Some(3)),
            light(0, 0, LightState::Shadowed),
            hit(1, None),
        ];
        assert_eq!(
            first_divergence(&a, &c),
            (1, Divergence::Shadow { depth: 0 })
        );
        let d = [hit(0, Some(3)), light(0, 0, LightState::Back), hit(1, None)];
        assert_eq!(
            first_divergence(&a, &d),
            (1, Divergence::LightSide { depth: 0 })
        );
        let e = [
            hit(0, Some(3)),
            light(0, 0, LightState::Lit),
            hit(1, Some(9)),
        ];
        assert_eq!(
            first_divergence(&a, &e),
            (2, Divergence::MirrorHit { depth: 1 })
        );
    }
}
