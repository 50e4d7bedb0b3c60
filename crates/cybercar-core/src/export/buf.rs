//! The decoder: a blob checked and read into a fixed-capacity [`TrajectoryBuf`], no allocator.

use super::fields::{
    empty_curve, empty_plan, payload_len, piece_numbers, walk_head, walk_record, Fields, Head,
    BUCKET_BYTES,
};
use super::MAX_PIECE_STRIDE;
use super::{crc32, BlobError, BlobScalar, Header, CRC_BYTES, HEADER_BYTES, MAGIC, VERSION};
use crate::path::{PathSegment, QuinticSegment};
use crate::profile::Piece;
use crate::reference::Gear;
use crate::trajectory::{SegmentPlan, TrajectoryParts, TrajectoryRef};

/// The header fields of a blob that passed every check but the payload's contents.
struct Checked<'a> {
    n: usize,
    stride: usize,
    buckets: usize,
    payload: &'a [u8],
}

/// Checks the header, the length and the checksum of a blob of scalar `S` for a buffer of
/// `segments` and `buckets` capacity.
fn check<S: BlobScalar>(
    bytes: &[u8],
    segments: usize,
    buckets: usize,
) -> Result<Checked<'_>, BlobError> {
    let got = bytes.len();
    let truncated = |needed| BlobError::Truncated { needed, got };
    let header: &[u8; HEADER_BYTES] = bytes
        .get(..HEADER_BYTES)
        .and_then(|h| h.try_into().ok())
        .ok_or(truncated(HEADER_BYTES + CRC_BYTES))?;
    let h = Header::from_bytes(header);
    if h.magic != MAGIC {
        return Err(BlobError::BadMagic { found: h.magic });
    }
    if h.version != VERSION {
        return Err(BlobError::UnsupportedVersion { found: h.version });
    }
    if h.tag != S::TAG {
        return Err(BlobError::ScalarMismatch {
            found: h.tag,
            expected: S::TAG,
        });
    }
    if h.reserved != 0 {
        return Err(BlobError::Reserved { found: h.reserved });
    }
    let n = usize::try_from(h.segments).unwrap_or(usize::MAX);
    if n > segments {
        return Err(BlobError::TooManySegments {
            count: h.segments,
            capacity: segments,
        });
    }
    let b = usize::try_from(h.buckets).unwrap_or(usize::MAX);
    if b > buckets {
        return Err(BlobError::TooManyBuckets {
            count: h.buckets,
            capacity: buckets,
        });
    }
    let stride = usize::try_from(h.stride).unwrap_or(usize::MAX);
    if stride == 0 || stride > MAX_PIECE_STRIDE {
        return Err(BlobError::PieceStride {
            found: h.stride,
            max: MAX_PIECE_STRIDE,
        });
    }
    // The counts are bounded by the capacities: no overflow for any sane buffer; if the sum
    // overflowed anyway, no blob could be that long.
    let implied = payload_len::<S>(n, stride, b).unwrap_or(usize::MAX);
    if usize::try_from(h.payload).ok() != Some(implied) {
        return Err(BlobError::PayloadLength {
            stated: h.payload,
            implied,
        });
    }
    let total = implied.saturating_add(HEADER_BYTES + CRC_BYTES);
    if got < total {
        return Err(truncated(total));
    }
    if got > total {
        return Err(BlobError::TrailingBytes {
            expected: total,
            got,
        });
    }
    let (body, crc) = bytes.split_at(total - CRC_BYTES);
    let stored = crc.try_into().map_or(0, u32::from_le_bytes);
    let computed = crc32(body);
    if stored != computed {
        return Err(BlobError::Checksum { stored, computed });
    }
    Ok(Checked {
        n,
        stride,
        buckets: b,
        payload: body.get(HEADER_BYTES..).unwrap_or(&[]),
    })
}

/// Reads the fields of a checked payload. Reads past the end give zeros (a checked payload has
/// exactly the length its counts imply, so none happen).
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    /// The segment whose record is read (for its errors).
    segment: usize,
    /// The first error of the contents.
    error: Option<BlobError>,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> &[u8] {
        let end = self.pos.saturating_add(n);
        let s = self.bytes.get(self.pos..end).unwrap_or(&[]);
        self.pos = end;
        s
    }
    fn scalar<S: BlobScalar>(&mut self) -> S {
        S::from_le_slice(self.take(S::WIDTH)).unwrap_or_else(S::zero)
    }
    fn u32(&mut self) -> u32 {
        self.take(4).try_into().map_or(0, u32::from_le_bytes)
    }
    fn bucket(&mut self) -> u16 {
        self.take(BUCKET_BYTES)
            .try_into()
            .map_or(0, u16::from_le_bytes)
    }
}

impl<S: BlobScalar> Fields<S> for Reader<'_> {
    fn num(&mut self, _: &'static str, v: &mut S) {
        *v = self.scalar();
    }
    fn nums(&mut self, _: &'static str, v: &mut [S], stored: usize) {
        for (j, x) in v.iter_mut().enumerate() {
            *x = if j < stored { self.scalar() } else { S::zero() };
        }
        for _ in v.len()..stored {
            self.scalar::<S>();
        }
    }
    fn word(&mut self, _: &'static str, v: &mut u32) {
        *v = self.u32();
    }
    fn gear(&mut self, _: &'static str, v: &mut Gear) {
        let found = i32::from_le_bytes(self.u32().to_le_bytes());
        match i8::try_from(found).ok().and_then(Gear::from_sign) {
            Some(g) => *v = g,
            None => {
                self.error.get_or_insert(BlobError::BadGear {
                    segment: self.segment,
                    found,
                });
            }
        }
    }
    fn piece_count(&mut self, _: &'static str, v: &mut usize, stride: usize) {
        let count = self.u32();
        let n = usize::try_from(count).unwrap_or(usize::MAX);
        if n == 0 || n > stride {
            self.error.get_or_insert(BlobError::PieceCount {
                segment: self.segment,
                count,
                stride,
            });
        } else {
            *v = n;
        }
    }
    fn pieces(&mut self, name: &'static str, v: &mut [Piece<S>], stored: usize) {
        for (j, piece) in v.iter_mut().enumerate() {
            *piece = Piece::default();
            if j < stored {
                for x in piece_numbers(piece) {
                    self.num(name, x);
                }
            }
        }
        for _ in v.len()..stored {
            self.nums(name, &mut [S::zero(); 4], 4);
        }
    }
}

/// A trajectory at a fixed capacity (`SEGMENTS` segments, `BUCKETS` time buckets), decoded from
/// a blob without an allocator; sampled through [`view`](Self::view).
///
/// ```
/// # #[cfg(feature = "alloc")] {
/// use cybercar_core::export::{encode, TrajectoryBuf};
/// use cybercar_core::planner::{plan, PlannerConfig};
/// let traj = plan(&cybercar_core::example::SOLEA_NUNES_2006, &PlannerConfig::default()).unwrap();
/// let blob = encode(&traj.cast::<f32>().view());
/// let buf = TrajectoryBuf::<f32, 32, 512>::from_blob(&blob).unwrap();
/// assert_eq!(buf.view().sample(40.0), traj.cast::<f32>().sample(40.0));
/// # }
/// ```
#[derive(Clone, Debug)]
pub struct TrajectoryBuf<S, const SEGMENTS: usize, const BUCKETS: usize> {
    segments: [PathSegment<S>; SEGMENTS],
    plans: [SegmentPlan<S>; SEGMENTS],
    t_starts: [S; SEGMENTS],
    buckets: [u16; BUCKETS],
    n_segments: usize,
    n_buckets: usize,
    head: Head<S>,
}

impl<S: BlobScalar, const SEGMENTS: usize, const BUCKETS: usize>
    TrajectoryBuf<S, SEGMENTS, BUCKETS>
{
    /// An empty trajectory (no segments: samples at rest at the origin).
    pub fn empty() -> Self {
        let segment = PathSegment {
            curve: QuinticSegment::from_parts(empty_curve()),
            s_start: S::zero(),
        };
        TrajectoryBuf {
            segments: [segment; SEGMENTS],
            plans: [empty_plan(); SEGMENTS],
            t_starts: [S::zero(); SEGMENTS],
            buckets: [0; BUCKETS],
            n_segments: 0,
            n_buckets: 0,
            head: Head::default(),
        }
    }

    /// Decodes a blob (see the module docs) into a new buffer.
    pub fn from_blob(bytes: &[u8]) -> Result<Self, BlobError> {
        let mut b = Self::empty();
        b.load(bytes)?;
        Ok(b)
    }

    /// Decodes a blob into this buffer in place (no large temporary on the stack). On an error
    /// the buffer is left empty.
    pub fn load(&mut self, bytes: &[u8]) -> Result<(), BlobError> {
        let r = self.load_inner(bytes);
        if r.is_err() {
            self.n_segments = 0;
            self.n_buckets = 0;
            self.head.duration = S::zero();
        }
        r
    }

    fn load_inner(&mut self, bytes: &[u8]) -> Result<(), BlobError> {
        let c = check::<S>(bytes, SEGMENTS, BUCKETS)?;
        let mut r = Reader {
            bytes: c.payload,
            pos: 0,
            segment: 0,
            error: None,
        };
        walk_head(&mut r, &mut self.head);
        let records = self.segments.iter_mut().zip(self.plans.iter_mut());
        for (k, (seg, plan)) in records.take(c.n).enumerate() {
            r.segment = k;
            let mut curve = empty_curve();
            walk_record(&mut r, &mut seg.s_start, &mut curve, plan, c.stride);
            if let Some(e) = r.error {
                return Err(e);
            }
            seg.curve = QuinticSegment::from_parts(curve);
        }
        for (t, plan) in self.t_starts.iter_mut().zip(&self.plans).take(c.n) {
            *t = plan.t_start;
        }
        for (i, b) in self.buckets.iter_mut().take(c.buckets).enumerate() {
            let seg = r.bucket();
            if usize::from(seg) >= c.n {
                return Err(BlobError::BadBucket {
                    bucket: i,
                    segment: seg,
                });
            }
            *b = seg;
        }
        self.n_segments = c.n;
        self.n_buckets = c.buckets;
        Ok(())
    }

    /// Segments held.
    pub fn len(&self) -> usize {
        self.n_segments
    }

    /// True when no segment is held.
    pub fn is_empty(&self) -> bool {
        self.n_segments == 0
    }

    /// The view every query runs on ([`TrajectoryRef::sample`], closest point, ...).
    #[inline]
    pub fn view(&self) -> TrajectoryRef<'_, S> {
        let n = self.n_segments;
        TrajectoryRef::from_parts(TrajectoryParts {
            segments: self.segments.get(..n).unwrap_or(&[]),
            plans: self.plans.get(..n).unwrap_or(&[]),
            t_starts: self.t_starts.get(..n).unwrap_or(&[]),
            buckets: self.buckets.get(..self.n_buckets).unwrap_or(&[]),
            bucket_rate: self.head.bucket_rate,
            duration: self.head.duration,
            wheelbase: self.head.wheelbase,
        })
    }
}
