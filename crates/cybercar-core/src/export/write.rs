//! The writers (feature `alloc`): the blob ([`encode`]) and the Rust source of a firmware's
//! `static` ([`to_rust_source`]).

use alloc::string::String;
use alloc::vec::Vec;
use core::fmt::Write as _;

use super::fields::{
    payload_len, piece_numbers, walk_head, walk_record, Fields, Group, Head, PIECE_FIELDS, PLAN,
    SEGMENT,
};
use super::{crc32, BlobScalar, Header, CRC_BYTES, HEADER_BYTES, MAGIC, VERSION};
use crate::path::QuinticParts;
use crate::profile::Piece;
use crate::reference::Gear;
use crate::scalar::Real;
use crate::trajectory::{SegmentPlan, TrajectoryRef};

/// A count as the blob's u32 (saturating: no trajectory has 2^32 of anything).
fn u32_of(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// The numbers of the view's head.
fn head_of<S: Real>(view: &TrajectoryRef<'_, S>) -> Head<S> {
    Head {
        bucket_rate: view.bucket_rate(),
        duration: view.duration(),
        wheelbase: view.wheelbase(),
    }
}

/// Copies of the view's records (a walk visits mutable fields).
fn records<'v, S: Real>(
    view: &'v TrajectoryRef<'_, S>,
) -> impl Iterator<Item = (S, QuinticParts<S>, SegmentPlan<S>)> + 'v {
    let plans = view.segments();
    let segments = view.path_segments().iter().zip(plans);
    segments.map(|(seg, plan)| (seg.s_start, seg.curve.parts(), *plan))
}

/// Appends the fields it visits to a blob.
struct Writer<'a> {
    out: &'a mut Vec<u8>,
}

impl<S: BlobScalar> Fields<S> for Writer<'_> {
    fn num(&mut self, _: &'static str, v: &mut S) {
        v.push_le(self.out);
    }
    fn nums(&mut self, _: &'static str, v: &mut [S], stored: usize) {
        for j in 0..stored {
            v.get(j).copied().unwrap_or_else(S::zero).push_le(self.out);
        }
    }
    fn word(&mut self, _: &'static str, v: &mut u32) {
        self.out.extend_from_slice(&v.to_le_bytes());
    }
    fn gear(&mut self, _: &'static str, v: &mut Gear) {
        self.out
            .extend_from_slice(&i32::from(v.sign()).to_le_bytes());
    }
    fn piece_count(&mut self, _: &'static str, v: &mut usize, _: usize) {
        self.out.extend_from_slice(&u32_of(*v).to_le_bytes());
    }
    fn pieces(&mut self, name: &'static str, v: &mut [Piece<S>], stored: usize) {
        for j in 0..stored {
            let mut piece = v.get(j).copied().unwrap_or_default();
            for x in piece_numbers(&mut piece) {
                self.num(name, x);
            }
        }
    }
}

/// The blob of a trajectory view (see the module docs), in its own scalar.
pub fn encode<S: BlobScalar>(view: &TrajectoryRef<'_, S>) -> Vec<u8> {
    let n = view.path_segments().len();
    let buckets = view.buckets();
    let stride = view
        .segments()
        .iter()
        .map(|p| p.profile.active_pieces().len())
        .max()
        .unwrap_or(1);
    let len = payload_len::<S>(n, stride, buckets.len()).unwrap_or(0);
    let header = Header {
        magic: MAGIC,
        version: VERSION,
        tag: S::TAG,
        reserved: 0,
        segments: u32_of(n),
        stride: u32_of(stride),
        buckets: u32_of(buckets.len()),
        payload: u32_of(len),
    };
    let mut out = Vec::with_capacity(HEADER_BYTES + len + CRC_BYTES);
    out.extend_from_slice(&header.to_bytes());
    let mut w = Writer { out: &mut out };
    walk_head(&mut w, &mut head_of(view));
    for (mut s_start, mut curve, mut plan) in records(view) {
        // The count the profile uses (its `piece_count` clamped into 1..=MAX_PIECES).
        plan.profile.piece_count = plan.profile.active_pieces().len();
        walk_record(&mut w, &mut s_start, &mut curve, &mut plan, stride);
    }
    for b in buckets {
        out.extend_from_slice(&b.to_le_bytes());
    }
    let crc = crc32(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// Writes the fields it visits as Rust struct literals: the head's into `head`, the records'
/// into one array per outer group (`segments`, `plans`).
struct Source {
    head: String,
    arrays: Vec<(&'static Group, String)>,
    /// The array the current record group writes into.
    array: usize,
    /// Nesting depth: 0 in the head, 1 in a record's outer group.
    depth: usize,
    /// Whether a piece was written as the all-zero constant.
    zero_piece: bool,
}

impl Source {
    fn out(&mut self) -> &mut String {
        match self.arrays.get_mut(self.array) {
            Some((_, s)) if self.depth > 0 => s,
            _ => &mut self.head,
        }
    }

    /// Starts a line at the current depth.
    fn line(&mut self) -> &mut String {
        let indent = 4 * (self.depth + 1);
        let s = self.out();
        s.extend(core::iter::repeat_n(' ', indent));
        s
    }

    fn field(&mut self, name: &str, value: &str) {
        let _ = writeln!(self.line(), "{name}: {value},");
    }
}

fn list<S: BlobScalar>(v: &[S]) -> String {
    let mut out = String::from("[");
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        out.push_str(&x.rust_literal());
    }
    out.push(']');
    out
}

impl<S: BlobScalar> Fields<S> for Source {
    fn group(&mut self, group: &'static Group, inner: impl FnOnce(&mut Self)) {
        if self.depth == 0 {
            // A record's outer group: an element of its array.
            self.array = match self
                .arrays
                .iter()
                .position(|(g, _)| core::ptr::eq(*g, group))
            {
                Some(i) => i,
                None => {
                    self.arrays.push((group, String::new()));
                    self.arrays.len() - 1
                }
            };
            self.depth = 1;
            let _ = writeln!(self.out(), "    {} {{", group.ty);
            inner(self);
            let _ = writeln!(self.out(), "    }},");
            self.depth = 0;
        } else {
            let (wrap, open, close) = match group.wrap {
                Some(f) => (f, "(", ")"),
                None => ("", "", ""),
            };
            let _ = writeln!(self.line(), "{}: {wrap}{open}{} {{", group.field, group.ty);
            self.depth += 1;
            inner(self);
            self.depth -= 1;
            let _ = writeln!(self.line(), "}}{close},");
        }
    }
    fn num(&mut self, name: &'static str, v: &mut S) {
        self.field(name, &v.rust_literal());
    }
    fn nums(&mut self, name: &'static str, v: &mut [S], _: usize) {
        // Every element: the literal is the whole array.
        self.field(name, &list(v));
    }
    fn word(&mut self, name: &'static str, v: &mut u32) {
        self.field(name, &alloc::format!("{v}"));
    }
    fn gear(&mut self, name: &'static str, v: &mut Gear) {
        self.field(name, &alloc::format!("Gear::{v:?}"));
    }
    fn piece_count(&mut self, name: &'static str, v: &mut usize, _: usize) {
        self.field(name, &alloc::format!("{v}"));
    }
    fn pieces(&mut self, name: &'static str, v: &mut [Piece<S>], _: usize) {
        let _ = writeln!(self.line(), "{name}: [");
        self.depth += 1;
        for piece in v.iter_mut() {
            let numbers = piece_numbers(piece);
            if numbers.iter().all(|x| x.to_f64().to_bits() == 0) {
                // An unused (all +0.0) piece: the constant, to keep the file short.
                self.zero_piece = true;
                let _ = writeln!(self.line(), "ZERO_PIECE,");
                continue;
            }
            let mut s = String::from("Piece { ");
            for (i, (field, x)) in PIECE_FIELDS.iter().zip(numbers).enumerate() {
                if i > 0 {
                    s.push_str(", ");
                }
                let _ = write!(s, "{field}: {}", x.rust_literal());
            }
            s.push_str(" },");
            let _ = writeln!(self.line(), "{s}");
        }
        self.depth -= 1;
        let _ = writeln!(self.line(), "],");
    }
}

/// Rust source for a firmware: `pub static TRAJECTORY: TrajectoryRef<'static, S>` over
/// `static` arrays (in flash), every number written so that it parses to the same bits.
/// `header` is put at the top as `//` comment lines (say what generated it).
///
/// The source names the core as `::cybercar_core` and has no inner attributes, so it can
/// be a module file or be `include!`d into one.
pub fn to_rust_source<S: BlobScalar>(view: &TrajectoryRef<'_, S>, header: &str) -> String {
    let t = S::NAME;
    let n = view.path_segments().len();
    let mut src = Source {
        head: String::new(),
        // The two outer groups in their order, even without segments.
        arrays: alloc::vec![(&SEGMENT, String::new()), (&PLAN, String::new())],
        array: 0,
        depth: 0,
        zero_piece: false,
    };
    walk_head(&mut src, &mut head_of(view));
    for (mut s_start, mut curve, mut plan) in records(view) {
        // The stride only sets what a blob stores; the source writes every element.
        walk_record(&mut src, &mut s_start, &mut curve, &mut plan, 1);
    }
    let mut s = String::new();
    for line in header.lines() {
        let _ = writeln!(s, "// {line}");
    }
    s.push_str("// Generated by cybercar-core's export::to_rust_source: do not edit.\n\n");
    s.push_str("use ::cybercar_core::comfort::Comfort;\n");
    s.push_str("use ::cybercar_core::path::{PathSegment, QuinticParts, QuinticSegment};\n");
    s.push_str("use ::cybercar_core::profile::{Piece, SpeedProfile};\n");
    s.push_str("use ::cybercar_core::reference::Gear;\n");
    s.push_str(
        "use ::cybercar_core::trajectory::{SegmentPlan, TrajectoryParts, TrajectoryRef};\n\n",
    );
    let _ = writeln!(
        s,
        "/// The planned trajectory ({n} segments, {t}), in flash."
    );
    let _ = writeln!(
        s,
        "pub static TRAJECTORY: TrajectoryRef<'static, {t}> = \
         TrajectoryRef::from_parts(TrajectoryParts {{"
    );
    let statics: Vec<_> = src
        .arrays
        .iter()
        .map(|(g, _)| (g.field, g.field.to_uppercase()))
        .chain([
            ("t_starts", "T_STARTS".into()),
            ("buckets", "BUCKETS".into()),
        ])
        .collect();
    for (field, name) in &statics {
        let _ = writeln!(s, "    {field}: &{name},");
    }
    s.push_str(&src.head);
    s.push_str("});\n\n");
    for (g, body) in &src.arrays {
        let name = g.field.to_uppercase();
        let _ = writeln!(s, "static {name}: [{}<{t}>; {n}] = [", g.ty);
        s.push_str(body);
        s.push_str("];\n\n");
    }
    if src.zero_piece {
        let z = S::zero().rust_literal();
        let fields: Vec<String> = PIECE_FIELDS
            .iter()
            .map(|f| alloc::format!("{f}: {z}"))
            .collect();
        let _ = writeln!(
            s,
            "const ZERO_PIECE: Piece<{t}> = Piece {{ {} }};\n",
            fields.join(", ")
        );
    }
    let _ = writeln!(
        s,
        "static T_STARTS: [{t}; {n}] = {};\n",
        list(view.t_starts())
    );
    let b = view.buckets();
    let _ = write!(s, "static BUCKETS: [u16; {}] = [", b.len());
    for (i, v) in b.iter().enumerate() {
        if i > 0 {
            s.push_str(", ");
        }
        let _ = write!(s, "{v}");
    }
    s.push_str("];\n");
    s
}
