//! One primitive's hits for a packet of four rays, [`PacketHits`]: the packet side of `hit.rs`'s
//! [`PrimHit`], built lane by lane or merged from two tests.

use super::{Lanes, PrimHit, Real};
use crate::lanes::Mask4;

/// One primitive's hits for a packet of four rays: the lanes hit and, in those lanes, the
/// [`PrimHit`] fields.
#[derive(Clone, Copy, Debug)]
pub struct PacketHits {
    pub mask: Mask4,
    pub t: Lanes,
    pub u: Lanes,
    pub v: Lanes,
}

impl PacketHits {
    /// No lane hit.
    #[inline]
    pub fn none() -> Self {
        let zero = Lanes::splat(0.0);
        PacketHits {
            mask: 0,
            t: zero,
            u: zero,
            v: zero,
        }
    }

    /// The hits of the lanes of `mask`, computed one by one by `hit(lane)` (`None`: a miss).
    #[inline]
    pub fn per_lane(mask: Mask4, mut hit: impl FnMut(usize) -> Option<PrimHit>) -> Self {
        let hits: [Option<PrimHit>; 4] =
            std::array::from_fn(|l| if mask >> l & 1 != 0 { hit(l) } else { None });
        let field = |f: fn(&PrimHit) -> Real| {
            Lanes::from_array(hits.each_ref().map(|h| h.as_ref().map_or(0.0, f)))
        };
        PacketHits {
            mask: (0..4).fold(0, |m, l| m | (hits[l].is_some() as Mask4) << l),
            t: field(|h| h.t),
            u: field(|h| h.u),
            v: field(|h| h.v),
        }
    }

    /// `self` with the lanes of `lanes` (a subset of the lanes it was computed for) replaced
    /// by `other`'s.
    #[inline]
    pub fn merge(self, lanes: Mask4, other: PacketHits) -> Self {
        PacketHits {
            mask: (self.mask & !lanes) | (other.mask & lanes),
            t: Lanes::select(lanes, other.t, self.t),
            u: Lanes::select(lanes, other.u, self.u),
            v: Lanes::select(lanes, other.v, self.v),
        }
    }
}
