//! The one declaration of the blob payload's fields: their names, element types, counts and
//! order ([`walk_head`], [`walk_record`], then the bucket table). The encoder, the decoder, the
//! payload's size and the Rust-source writer all walk it through [`Fields`], so they cannot
//! disagree on a field.

use core::marker::PhantomData;

use super::BlobScalar;
use crate::comfort::Comfort;
use crate::path::{QuinticParts, ARC_PANELS};
use crate::profile::{Piece, SpeedProfile, MAX_PIECES};
use crate::reference::Gear;
use crate::scalar::Real;
use crate::trajectory::SegmentPlan;

/// A struct of the payload, as the Rust-source writer spells its literal.
// Only the Rust-source writer (feature `alloc`) reads the fields.
#[cfg_attr(not(feature = "alloc"), allow(dead_code))]
pub(super) struct Group {
    /// The field holding it in the enclosing literal; for a record's two outer groups, the
    /// `TrajectoryParts` slice it is an element of.
    pub field: &'static str,
    /// Its type (generic over the scalar).
    pub ty: &'static str,
    /// The `const fn` its literal is passed to, if any.
    pub wrap: Option<&'static str>,
}

/// What a walk over the payload does at each field; `name` is the field's Rust name.
pub(super) trait Fields<S>: Sized {
    /// A nested struct: `inner` visits its fields.
    fn group(&mut self, _group: &'static Group, inner: impl FnOnce(&mut Self)) {
        inner(self);
    }
    /// One number.
    fn num(&mut self, name: &'static str, v: &mut S);
    /// An array of numbers; the blob stores the first `stored`, the rest are zero.
    fn nums(&mut self, name: &'static str, v: &mut [S], stored: usize);
    /// A count, u32 in the blob.
    fn word(&mut self, name: &'static str, v: &mut u32);
    /// A segment's gear, i32 in the blob (+1 forward, -1 reverse).
    fn gear(&mut self, name: &'static str, v: &mut Gear);
    /// The profile's piece count, u32 in the blob, 1 to `stride`.
    fn piece_count(&mut self, name: &'static str, v: &mut usize, stride: usize);
    /// The profile's pieces ([`PIECE_FIELDS`] each); the blob stores the first `stored`, the
    /// rest are zero.
    fn pieces(&mut self, name: &'static str, v: &mut [Piece<S>], stored: usize);
}

/// A [`Piece`]'s numbers, in blob order ([`piece_numbers`]).
pub(super) const PIECE_FIELDS: [&str; 4] = ["a0", "a1", "a2", "a3"];

/// The numbers of `p` in the order of [`PIECE_FIELDS`].
pub(super) fn piece_numbers<S>(p: &mut Piece<S>) -> [&mut S; 4] {
    [&mut p.a0, &mut p.a1, &mut p.a2, &mut p.a3]
}

/// Bytes of a segment's gear (an i32, +1 or -1).
pub(super) const GEAR_BYTES: usize = 4;

/// Bytes of one bucket entry (a segment index, u16), after the last record.
pub(super) const BUCKET_BYTES: usize = 2;

/// The numbers before the segment records.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Head<S> {
    /// Buckets per second, 1/s.
    pub bucket_rate: S,
    /// t_fin, s.
    pub duration: S,
    /// The wheelbase, m.
    pub wheelbase: S,
}

/// The payload's first fields.
pub(super) fn walk_head<S, V: Fields<S>>(v: &mut V, h: &mut Head<S>) {
    v.num("bucket_rate", &mut h.bucket_rate);
    v.num("duration", &mut h.duration);
    v.num("wheelbase", &mut h.wheelbase);
}

/// A segment's placed curve: an element of `TrajectoryParts::segments`.
pub(super) static SEGMENT: Group = Group {
    field: "segments",
    ty: "PathSegment",
    wrap: None,
};
static CURVE: Group = Group {
    field: "curve",
    ty: "QuinticParts",
    wrap: Some("QuinticSegment::from_parts"),
};
/// A segment's plan: an element of `TrajectoryParts::plans`.
pub(super) static PLAN: Group = Group {
    field: "plans",
    ty: "SegmentPlan",
    wrap: None,
};
static PROFILE: Group = Group {
    field: "profile",
    ty: "SpeedProfile",
    wrap: None,
};
static COMFORT: Group = Group {
    field: "comfort",
    ty: "Comfort",
    wrap: None,
};

/// One segment's record, for a blob of piece stride `stride` (pieces stored per segment): the
/// placed curve, then the plan.
pub(super) fn walk_record<S, V: Fields<S>>(
    v: &mut V,
    s_start: &mut S,
    curve: &mut QuinticParts<S>,
    plan: &mut SegmentPlan<S>,
    stride: usize,
) {
    v.group(&SEGMENT, |v| {
        v.num("s_start", s_start);
        v.group(&CURVE, |v| {
            v.nums("cx", &mut curve.cx, 6);
            v.nums("cy", &mut curve.cy, 6);
            v.nums("knot_s", &mut curve.knot_s, ARC_PANELS + 1);
            v.nums("knot_du_ds", &mut curve.knot_du_ds, ARC_PANELS + 1);
            v.nums("grid_u", &mut curve.grid_u, ARC_PANELS + 1);
            v.nums("grid_du_ds", &mut curve.grid_du_ds, ARC_PANELS + 1);
            v.num("grid_step", &mut curve.grid_step);
            v.num("inv_grid_step", &mut curve.inv_grid_step);
        });
    });
    v.group(&PLAN, |v| {
        v.num("t_start", &mut plan.t_start);
        v.num("length", &mut plan.length);
        v.num("nominal_time", &mut plan.nominal_time);
        v.word("lengthened", &mut plan.lengthened);
        let p = &mut plan.profile;
        v.group(&PROFILE, |v| {
            v.piece_count("piece_count", &mut p.piece_count, stride);
            v.pieces("pieces", &mut p.pieces, stride);
            v.num("piece_duration", &mut p.piece_duration);
            v.num("inv_piece_duration", &mut p.inv_piece_duration);
            v.nums("knot_accel", &mut p.knot_accel, stride + 1);
            v.nums("knot_speed", &mut p.knot_speed, stride + 1);
        });
        let m = &mut plan.comfort;
        v.group(&COMFORT, |v| {
            v.num("awx", &mut m.awx);
            v.num("awy", &mut m.awy);
            v.num("aw", &mut m.aw);
            v.num("peak_long", &mut m.peak_long);
            v.num("peak_lat", &mut m.peak_lat);
        });
        v.gear("gear", &mut plan.gear);
    });
}

/// A curve of zeros.
pub(super) fn empty_curve<S: Real>() -> QuinticParts<S> {
    let z = [S::zero(); ARC_PANELS + 1];
    QuinticParts {
        cx: [S::zero(); 6],
        cy: [S::zero(); 6],
        knot_s: z,
        knot_du_ds: z,
        grid_u: z,
        grid_du_ds: z,
        grid_step: S::zero(),
        inv_grid_step: S::zero(),
    }
}

/// A plan of zeros (one piece).
pub(super) fn empty_plan<S: Real>() -> SegmentPlan<S> {
    SegmentPlan {
        t_start: S::zero(),
        length: S::zero(),
        nominal_time: S::zero(),
        lengthened: 0,
        profile: SpeedProfile {
            pieces: [Piece::default(); MAX_PIECES],
            piece_count: 1,
            piece_duration: S::zero(),
            inv_piece_duration: S::zero(),
            knot_accel: [S::zero(); MAX_PIECES + 1],
            knot_speed: [S::zero(); MAX_PIECES + 1],
        },
        comfort: Comfort::default(),
        gear: Gear::Forward,
    }
}

/// Counts the bytes a walk stores in a blob of scalar `S`.
struct Size<S> {
    bytes: usize,
    scalar: PhantomData<S>,
}

impl<S: BlobScalar> Size<S> {
    fn add(&mut self, numbers: usize) {
        self.bytes = self.bytes.saturating_add(numbers.saturating_mul(S::WIDTH));
    }
}

impl<S: BlobScalar> Fields<S> for Size<S> {
    fn num(&mut self, _: &'static str, _: &mut S) {
        self.add(1);
    }
    fn nums(&mut self, _: &'static str, _: &mut [S], stored: usize) {
        self.add(stored);
    }
    fn word(&mut self, _: &'static str, _: &mut u32) {
        self.bytes = self.bytes.saturating_add(4);
    }
    fn gear(&mut self, _: &'static str, _: &mut Gear) {
        self.bytes = self.bytes.saturating_add(GEAR_BYTES);
    }
    fn piece_count(&mut self, _: &'static str, _: &mut usize, _: usize) {
        self.bytes = self.bytes.saturating_add(4);
    }
    fn pieces(&mut self, _: &'static str, _: &mut [Piece<S>], stored: usize) {
        self.add(stored.saturating_mul(PIECE_FIELDS.len()));
    }
}

/// Payload bytes of a blob of scalar `S` with `n` segments, piece stride `stride` and `b`
/// buckets (None on overflow).
pub(super) fn payload_len<S: BlobScalar>(n: usize, stride: usize, b: usize) -> Option<usize> {
    let mut head = Size::<S> {
        bytes: 0,
        scalar: PhantomData,
    };
    walk_head(&mut head, &mut Head::default());
    let mut record = Size::<S> {
        bytes: 0,
        scalar: PhantomData,
    };
    let (mut s_start, mut curve, mut plan) = (S::zero(), empty_curve(), empty_plan());
    walk_record(&mut record, &mut s_start, &mut curve, &mut plan, stride);
    let records = record.bytes.checked_mul(n)?;
    head.bytes
        .checked_add(records)?
        .checked_add(b.checked_mul(BUCKET_BYTES)?)
}
