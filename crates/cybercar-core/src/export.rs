//! A planned trajectory for a firmware: a versioned little-endian blob with a CRC-32, decoded
//! without an allocator into a fixed-capacity [`TrajectoryBuf`], and (with `alloc`) the blob
//! writer and a Rust-source writer whose `static` a firmware keeps in flash.
//!
//! Both forms carry exactly the numbers a
//! [`TrajectoryRef`](crate::trajectory::TrajectoryRef) samples, in the same scalar, so sampling
//! either gives bit-identical values to `Trajectory::sample` of the trajectory they were written
//! from.
//!
//! The payload's fields (names, element types, counts, order) are declared once, in this
//! module's `fields.rs`; the encoder, the decoder and the Rust-source writer all walk that
//! declaration, and the generated source names every field as the list below does.
//!
//! # Blob layout (version 2, every number little-endian)
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | magic `b"CCTJ"` |
//! | 4 | 2 | version, u16 (2) |
//! | 6 | 1 | scalar tag: 1 = f32, 2 = f64 ([`BlobScalar::TAG`]) |
//! | 7 | 1 | reserved, 0 |
//! | 8 | 4 | segment count n, u32 |
//! | 12 | 4 | piece stride p, u32: pieces stored per segment (the largest piece count) |
//! | 16 | 4 | bucket count b, u32 |
//! | 20 | 4 | payload length in bytes, u32 |
//! | 24 | .. | payload |
//! | end - 4 | 4 | CRC-32 (IEEE 802.3, reflected, as zlib) of every byte before it, u32 |
//!
//! The payload, every number in the blob's scalar: `bucket_rate` (1/s), `duration` (s),
//! `wheelbase` (m); then per segment its placed curve (`s_start`, m; `cx`, `cy`, 6 each;
//! `knot_s`, `knot_du_ds`, `grid_u`, `grid_du_ds`, 33 each; `grid_step`, m, `inv_grid_step`,
//! 1/m) and its plan (`t_start`, `length`, `nominal_time`; `lengthened`, u32; `piece_count`,
//! u32; p `pieces` of 4 numbers `a0`..`a3`, zero past the count; `piece_duration`,
//! `inv_piece_duration`; p + 1 `knot_accel` and p + 1 `knot_speed`; the 5 comfort numbers `awx`,
//! `awy`, `aw`, `peak_long`, `peak_lat`; `gear`, i32: +1 forward, -1 reverse); then the b bucket
//! entries, u16 each.

use core::fmt;

use crate::profile::MAX_PIECES;
use crate::scalar::Real;

/// The blob's first four bytes.
pub const MAGIC: [u8; 4] = *b"CCTJ";
/// The blob format version this core writes and reads.
pub const VERSION: u16 = 2;
/// Bytes before the payload.
pub const HEADER_BYTES: usize = 24;
/// Bytes of the trailing CRC-32.
pub const CRC_BYTES: usize = 4;
/// Most pieces per segment this core's [`SpeedProfile`](crate::profile::SpeedProfile) holds.
pub const MAX_PIECE_STRIDE: usize = MAX_PIECES;

/// Why a blob was rejected. Nothing of a rejected blob is used.
#[non_exhaustive]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BlobError {
    /// The blob ends before the header or the payload its header announces is complete.
    Truncated {
        /// Bytes needed.
        needed: usize,
        /// Bytes given.
        got: usize,
    },
    /// The first four bytes are not [`MAGIC`].
    BadMagic {
        /// The bytes found.
        found: [u8; 4],
    },
    /// A version this core does not read.
    UnsupportedVersion {
        /// The version found.
        found: u16,
    },
    /// The blob holds another scalar than the one asked for (or an unknown tag).
    ScalarMismatch {
        /// The tag found.
        found: u8,
        /// The tag of the scalar asked for.
        expected: u8,
    },
    /// The reserved header byte is not zero.
    Reserved {
        /// The byte found.
        found: u8,
    },
    /// More segments than the buffer holds.
    TooManySegments {
        /// Segments in the blob.
        count: u32,
        /// The buffer's capacity.
        capacity: usize,
    },
    /// More time buckets than the buffer holds.
    TooManyBuckets {
        /// Buckets in the blob.
        count: u32,
        /// The buffer's capacity.
        capacity: usize,
    },
    /// The piece stride is 0 or more than this core's profile holds.
    PieceStride {
        /// The stride found.
        found: u32,
        /// The largest this core supports.
        max: usize,
    },
    /// The header's payload length disagrees with its counts.
    PayloadLength {
        /// The length the header states, bytes.
        stated: u32,
        /// The length its counts imply, bytes.
        implied: usize,
    },
    /// Bytes follow the checksum.
    TrailingBytes {
        /// The blob's length the header implies, bytes.
        expected: usize,
        /// Bytes given.
        got: usize,
    },
    /// The CRC-32 does not match the bytes: the blob is corrupt.
    Checksum {
        /// The checksum stored in the blob.
        stored: u32,
        /// The checksum of the bytes.
        computed: u32,
    },
    /// A segment's piece count is 0 or more than the blob's piece stride.
    PieceCount {
        /// The segment.
        segment: usize,
        /// Its piece count.
        count: u32,
        /// The blob's piece stride.
        stride: usize,
    },
    /// A segment's gear is neither +1 nor -1.
    BadGear {
        /// The segment.
        segment: usize,
        /// The value found.
        found: i32,
    },
    /// A time bucket names a segment past the last.
    BadBucket {
        /// The bucket.
        bucket: usize,
        /// The segment it names.
        segment: u16,
    },
}

impl fmt::Display for BlobError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            BlobError::Truncated { needed, got } => {
                write!(f, "trajectory blob truncated: {got} bytes, need {needed}")
            }
            BlobError::BadMagic { found } => write!(
                f,
                "not a trajectory blob: magic {found:02x?}, expected {MAGIC:02x?} (\"CCTJ\")"
            ),
            BlobError::UnsupportedVersion { found } => write!(
                f,
                "trajectory blob version {found} is not supported (this core reads {VERSION})"
            ),
            BlobError::ScalarMismatch { found, expected } => write!(
                f,
                "trajectory blob holds scalar {} (tag {found}), expected {} (tag {expected})",
                tag_name(found),
                tag_name(expected)
            ),
            BlobError::Reserved { found } => {
                write!(f, "trajectory blob: reserved header byte is {found}, not 0")
            }
            BlobError::TooManySegments { count, capacity } => write!(
                f,
                "trajectory blob has {count} segments, the buffer holds {capacity}"
            ),
            BlobError::TooManyBuckets { count, capacity } => write!(
                f,
                "trajectory blob has {count} time buckets, the buffer holds {capacity}"
            ),
            BlobError::PieceStride { found, max } => write!(
                f,
                "trajectory blob stores {found} pieces per segment, this core supports 1 to {max}"
            ),
            BlobError::PayloadLength { stated, implied } => write!(
                f,
                "trajectory blob header states a {stated}-byte payload, its counts imply {implied}"
            ),
            BlobError::TrailingBytes { expected, got } => write!(
                f,
                "trajectory blob has {got} bytes, {} past its checksum (expected {expected})",
                got.saturating_sub(expected)
            ),
            BlobError::Checksum { stored, computed } => write!(
                f,
                "trajectory blob is corrupt: CRC-32 {computed:#010x} of its bytes, {stored:#010x} stored"
            ),
            BlobError::PieceCount {
                segment,
                count,
                stride,
            } => write!(
                f,
                "trajectory blob segment {segment} has {count} profile pieces, must be 1 to {stride}"
            ),
            BlobError::BadGear { segment, found } => write!(
                f,
                "trajectory blob segment {segment} has gear {found}, must be +1 (forward) or -1 (reverse)"
            ),
            BlobError::BadBucket { bucket, segment } => write!(
                f,
                "trajectory blob time bucket {bucket} names segment {segment}, past the last"
            ),
        }
    }
}

impl core::error::Error for BlobError {}

fn tag_name(tag: u8) -> &'static str {
    match tag {
        <f32 as BlobScalar>::TAG => <f32 as BlobScalar>::NAME,
        <f64 as BlobScalar>::TAG => <f64 as BlobScalar>::NAME,
        _ => "unknown",
    }
}

/// A scalar a blob can hold: its tag, width and little-endian bytes.
pub trait BlobScalar: Real {
    /// The header's scalar tag.
    const TAG: u8;
    /// Bytes per number.
    const WIDTH: usize;
    /// The Rust type name (`f32`, `f64`).
    const NAME: &'static str;
    /// The number from exactly [`WIDTH`](Self::WIDTH) little-endian bytes (`None` for another
    /// length).
    fn from_le_slice(bytes: &[u8]) -> Option<Self>;
    /// Appends the number's little-endian bytes.
    #[cfg(feature = "alloc")]
    fn push_le(self, out: &mut alloc::vec::Vec<u8>);
    /// A Rust expression of type `Self` with exactly this value (bit for bit).
    #[cfg(feature = "alloc")]
    fn rust_literal(self) -> alloc::string::String;
}

macro_rules! blob_float {
    ($t:ty, $tag:expr, $name:expr) => {
        impl BlobScalar for $t {
            const TAG: u8 = $tag;
            const WIDTH: usize = core::mem::size_of::<$t>();
            const NAME: &'static str = $name;
            #[inline]
            fn from_le_slice(bytes: &[u8]) -> Option<Self> {
                bytes.try_into().ok().map(<$t>::from_le_bytes)
            }
            #[cfg(feature = "alloc")]
            fn push_le(self, out: &mut alloc::vec::Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
            #[cfg(feature = "alloc")]
            fn rust_literal(self) -> alloc::string::String {
                if self.is_finite() {
                    // `{:?}` prints the shortest decimal that parses back to the same bits, and
                    // the compiler rounds float literals correctly; -0.0 keeps its sign.
                    alloc::format!("{:?}{}", self, $name)
                } else {
                    // NaN (with its payload) and the infinities by their bits.
                    alloc::format!("{}::from_bits({:#x})", $name, self.to_bits())
                }
            }
        }
    };
}

blob_float!(f32, 1, "f32");
blob_float!(f64, 2, "f64");

/// CRC-32 (IEEE 802.3 polynomial, reflected, initial and final XOR 0xFFFFFFFF: zlib's `crc32`).
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c = CRC_TABLE[((c ^ u32::from(b)) & 0xFF) as usize] ^ (c >> 8);
    }
    !c
}

const CRC_TABLE: [u32; 256] = {
    let mut t = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
            k += 1;
        }
        t[i] = c;
        i += 1;
    }
    t
};

/// Offsets of the header's fields (see the module docs' table).
const AT_VERSION: usize = 4;
const AT_TAG: usize = 6;
const AT_RESERVED: usize = 7;
const AT_SEGMENTS: usize = 8;
const AT_STRIDE: usize = 12;
const AT_BUCKETS: usize = 16;
const AT_PAYLOAD: usize = 20;

/// The header's fields.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Header {
    magic: [u8; 4],
    version: u16,
    tag: u8,
    reserved: u8,
    segments: u32,
    stride: u32,
    buckets: u32,
    payload: u32,
}

impl Header {
    fn from_bytes(b: &[u8; HEADER_BYTES]) -> Self {
        let u16_at = |i: usize| u16::from_le_bytes([b[i], b[i + 1]]);
        let u32_at = |i: usize| u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
        Header {
            magic: [b[0], b[1], b[2], b[3]],
            version: u16_at(AT_VERSION),
            tag: b[AT_TAG],
            reserved: b[AT_RESERVED],
            segments: u32_at(AT_SEGMENTS),
            stride: u32_at(AT_STRIDE),
            buckets: u32_at(AT_BUCKETS),
            payload: u32_at(AT_PAYLOAD),
        }
    }

    #[cfg(feature = "alloc")]
    fn to_bytes(self) -> [u8; HEADER_BYTES] {
        let mut b = [0u8; HEADER_BYTES];
        let mut put = |at: usize, bytes: &[u8]| {
            for (k, &x) in bytes.iter().enumerate() {
                b[at + k] = x;
            }
        };
        put(0, &self.magic);
        put(AT_VERSION, &self.version.to_le_bytes());
        put(AT_TAG, &[self.tag]);
        put(AT_RESERVED, &[self.reserved]);
        put(AT_SEGMENTS, &self.segments.to_le_bytes());
        put(AT_STRIDE, &self.stride.to_le_bytes());
        put(AT_BUCKETS, &self.buckets.to_le_bytes());
        put(AT_PAYLOAD, &self.payload.to_le_bytes());
        b
    }
}

mod buf;
mod fields;
#[cfg(all(test, feature = "alloc"))]
mod tests;
#[cfg(feature = "alloc")]
mod write;

pub use buf::TrajectoryBuf;
#[cfg(feature = "alloc")]
pub use write::{encode, to_rust_source};
