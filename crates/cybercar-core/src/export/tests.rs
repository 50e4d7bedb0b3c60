//! The blob's and the Rust source's round trips, and every way a blob is rejected.

use super::*;
use crate::planner::{plan, PlannerConfig};
use crate::profile::SpeedProfile;
use crate::reference::Gear;
use crate::trajectory::Trajectory;
use crate::trajectory::TrajectoryRef;
use alloc::vec::Vec;

/// Capacity of the test buffers: the Solea plan has 15 segments and 58 buckets.
type Buf<S> = TrajectoryBuf<S, 16, 64>;

fn solea() -> Trajectory<f64> {
    plan(&crate::example::SOLEA_NUNES_2006, &PlannerConfig::default()).unwrap()
}

/// Times across the whole plan: before, at and after the ends, at every segment start and
/// just either side of it, and a dense grid (0.0137 s apart, no common period with the
/// pieces).
fn times<S: Real>(t: &TrajectoryRef<'_, S>) -> Vec<S> {
    let mut v = Vec::new();
    let d = t.duration().to_f64();
    for k in 0..10_000 {
        v.push(S::from_f64(-1.0 + k as f64 * 0.0137));
    }
    for &ts in t.t_starts() {
        let x = ts.to_f64();
        v.extend([S::from_f64(x), S::from_f64(x - 1e-4), S::from_f64(x + 1e-4)]);
    }
    v.extend([
        S::zero(),
        t.duration(),
        S::from_f64(d + 3.0),
        S::from_f64(f64::NAN),
    ]);
    v
}

fn same_bits<S: Real>(a: &crate::RefSample<S>, b: &crate::RefSample<S>) -> bool {
    let f = |x: S| x.to_f64().to_bits();
    let fa = [
        a.t,
        a.s,
        a.pose.x,
        a.pose.y,
        a.pose.theta,
        a.v,
        a.w,
        a.curvature,
    ];
    let fb = [
        b.t,
        b.s,
        b.pose.x,
        b.pose.y,
        b.pose.theta,
        b.v,
        b.w,
        b.curvature,
    ];
    let ga = [a.accel_long, a.accel_lat, a.w_dot, a.steering];
    let gb = [b.accel_long, b.accel_lat, b.w_dot, b.steering];
    fa.iter()
        .zip(&fb)
        .chain(ga.iter().zip(&gb))
        .all(|(x, y)| f(*x) == f(*y))
}

fn round_trip<S: BlobScalar>(traj: &Trajectory<S>) {
    let blob = encode(&traj.view());
    let buf = Buf::<S>::from_blob(&blob).unwrap();
    assert_eq!(buf.len(), traj.segments().len());
    let v = buf.view();
    assert_eq!(v, traj.view(), "decoded view differs from the trajectory's");
    for t in times(&traj.view()) {
        assert!(
            same_bits(&v.sample(t), &traj.sample(t)),
            "{} t = {}",
            S::NAME,
            t.to_f64()
        );
        assert_eq!(v.motion(t), traj.motion(t));
    }
}

#[test]
fn crc32_matches_the_standard_check_value() {
    // The CRC-32/ISO-HDLC check value of "123456789" (zlib's crc32).
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    assert_eq!(crc32(b""), 0);
}

#[test]
fn the_solea_blobs_have_the_format_version_2_bytes() {
    // Length and CRC-32 of the f32 and f64 blobs of the Solea plan as version 2 writes them
    // (measured with `cybercar plan --example solea --export`); any change to the layout
    // changes them.
    for (blob, len, crc) in [
        (encode(&solea().cast::<f32>().view()), 11_668, 0x9d12_49f0),
        (encode(&solea().view()), 23_020, 0xbcde_1740),
    ] {
        let stored = u32::from_le_bytes(blob[blob.len() - CRC_BYTES..].try_into().unwrap());
        assert_eq!((blob.len(), stored), (len, crc));
    }
}

#[test]
fn blob_round_trips_bit_for_bit_in_f32_and_f64() {
    let t = solea();
    assert_eq!(t.segments().len(), 15);
    round_trip(&t);
    round_trip(&t.cast::<f32>());
}

#[test]
fn profiles_of_more_pieces_round_trip_with_their_counts() {
    // Segment 3 of the Solea plan re-profiled with 8 pieces over the same duration (so the
    // start times stay consistent): the blob's piece stride becomes 8, the other segments
    // keep their count of 5.
    let t = solea();
    let mut plans = t.segments().to_vec();
    let p = &mut plans[3];
    let v0 = p.profile.knot_speed[0];
    let knots = [0.0, 0.05, 0.1, 0.02, 0.0, -0.03, -0.06, -0.01, 0.0];
    p.profile = SpeedProfile::from_knots(v0, p.duration(), &knots).unwrap();
    let eight = Trajectory::from_parts(
        t.path().clone(),
        plans,
        t.waypoint_speeds().to_vec(),
        t.wheelbase(),
        t.total_comfort(),
    );
    let blob = encode(&eight.view());
    assert_eq!(blob[12..16], 8u32.to_le_bytes());
    round_trip(&eight);
    round_trip(&eight.cast::<f32>());
    let buf = Buf::<f64>::from_blob(&blob).unwrap();
    let counts: Vec<usize> = buf
        .view()
        .segments()
        .iter()
        .map(|p| p.profile.piece_count)
        .collect();
    assert_eq!(counts[3], 8);
    assert!(counts.iter().enumerate().all(|(k, &c)| k == 3 || c == 5));
}

#[test]
fn every_truncation_of_the_solea_blob_is_rejected() {
    let blob = encode(&solea().cast::<f32>().view());
    for len in 0..blob.len() {
        match Buf::<f32>::from_blob(&blob[..len]) {
            Err(BlobError::Truncated { needed, got }) => {
                assert_eq!(got, len);
                assert!(needed > len);
            }
            other => panic!("length {len}: {other:?}"),
        }
    }
}

/// Flips bit `i` of `blob`, loads it, flips it back: the load must fail and leave the
/// buffer empty.
fn flip_rejected(blob: &mut [u8], buf: &mut Buf<f32>, i: usize) {
    blob[i / 8] ^= 1 << (i % 8);
    let r = buf.load(blob);
    blob[i / 8] ^= 1 << (i % 8);
    assert!(r.is_err(), "bit {i} flipped was accepted");
    assert!(buf.is_empty() && buf.view().sample(1.0) == crate::RefSample::default());
}

#[test]
fn every_single_bit_flip_of_the_solea_header_checksum_and_payload_ends_is_rejected() {
    let mut blob = encode(&solea().cast::<f32>().view());
    let mut buf = Buf::<f32>::empty();
    let bits = blob.len() * 8;
    // Exhaustive where the structure is (header, first and last 64 payload bytes, the
    // CRC); the middle of the payload is covered by the proptest below (each flip costs a
    // CRC over 11.6 kB: all 93 000 of them take two minutes unoptimised).
    let ends = (0..(HEADER_BYTES + 64) * 8).chain(bits - (64 + CRC_BYTES) * 8..bits);
    for i in ends {
        flip_rejected(&mut blob, &mut buf, i);
    }
    assert!(buf.load(&blob).is_ok());
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(512))]
    #[test]
    fn any_single_bit_flip_of_the_solea_blob_is_rejected(frac in 0.0f64..1.0) {
        static BLOB: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
        let mut blob = BLOB.get_or_init(|| encode(&solea().cast::<f32>().view())).clone();
        let i = ((blob.len() * 8) as f64 * frac) as usize;
        flip_rejected(&mut blob, &mut Buf::<f32>::empty(), i);
    }
}

/// The blob with its checksum recomputed after `edit` (a well-formed but wrong blob).
fn resealed(blob: &[u8], edit: impl Fn(&mut Vec<u8>)) -> Vec<u8> {
    let mut b = blob[..blob.len() - CRC_BYTES].to_vec();
    edit(&mut b);
    let crc = crc32(&b);
    b.extend_from_slice(&crc.to_le_bytes());
    b
}

#[test]
fn header_errors_name_what_is_wrong() {
    let t = solea();
    let blob = encode(&t.cast::<f32>().view());
    let e = TrajectoryBuf::<f64, 16, 64>::from_blob(&blob).unwrap_err();
    assert_eq!(
        e,
        BlobError::ScalarMismatch {
            found: 1,
            expected: 2
        }
    );
    assert!(e.to_string().contains("f32") && e.to_string().contains("f64"));
    let mut bad = blob.clone();
    bad[0] = b'X';
    assert!(matches!(
        Buf::<f32>::from_blob(&bad),
        Err(BlobError::BadMagic { .. })
    ));
    let bad = resealed(&blob, |b| b[4] = 1);
    assert_eq!(
        Buf::<f32>::from_blob(&bad).unwrap_err(),
        BlobError::UnsupportedVersion { found: 1 }
    );
    let e = TrajectoryBuf::<f32, 4, 64>::from_blob(&blob).unwrap_err();
    assert_eq!(
        e,
        BlobError::TooManySegments {
            count: 15,
            capacity: 4
        }
    );
    assert!(e.to_string().contains("15 segments"));
    let e = TrajectoryBuf::<f32, 16, 8>::from_blob(&blob).unwrap_err();
    assert!(matches!(e, BlobError::TooManyBuckets { capacity: 8, .. }));
    let mut long = blob.clone();
    long.push(0);
    assert!(matches!(
        Buf::<f32>::from_blob(&long),
        Err(BlobError::TrailingBytes { .. })
    ));
    let mut flipped = blob.clone();
    flipped[100] ^= 4;
    let e = Buf::<f32>::from_blob(&flipped).unwrap_err();
    assert!(matches!(e, BlobError::Checksum { .. }) && e.to_string().contains("corrupt"));
}

#[test]
fn a_resealed_blob_with_a_bad_bucket_or_piece_count_is_rejected() {
    let blob = encode(&solea().cast::<f32>().view());
    // The last bucket entry (just before the CRC) names segment 15 of 15.
    let n = blob.len() - CRC_BYTES;
    let bad = resealed(&blob, |b| b[n - 2..n].copy_from_slice(&15u16.to_le_bytes()));
    assert!(matches!(
        Buf::<f32>::from_blob(&bad),
        Err(BlobError::BadBucket { segment: 15, .. })
    ));
    // Segment 0's piece count: after the 3 header numbers, the curve (147 numbers), the
    // plan's 3 numbers and `lengthened`.
    let at = HEADER_BYTES + 4 * (3 + 147 + 3) + 4;
    assert_eq!(blob[at..at + 4], 5u32.to_le_bytes());
    // 6 pieces in a blob of stride 5 (the largest count), and 0 pieces.
    let bad = resealed(&blob, |b| b[at] = 6);
    assert_eq!(
        Buf::<f32>::from_blob(&bad).unwrap_err(),
        BlobError::PieceCount {
            segment: 0,
            count: 6,
            stride: 5
        }
    );
    let bad = resealed(&blob, |b| b[at] = 0);
    assert!(matches!(
        Buf::<f32>::from_blob(&bad),
        Err(BlobError::PieceCount { count: 0, .. })
    ));
    // Segment 0's gear: after the piece count, 5 pieces of 4 numbers, the 2 piece durations,
    // 6 + 6 knots and the 5 comfort numbers.
    let gear = at + 4 + 4 * (5 * 4 + 2 + 12 + 5);
    assert_eq!(blob[gear..gear + 4], 1i32.to_le_bytes());
    let bad = resealed(&blob, |b| {
        b[gear..gear + 4].copy_from_slice(&0i32.to_le_bytes())
    });
    let e = Buf::<f32>::from_blob(&bad).unwrap_err();
    assert_eq!(
        e,
        BlobError::BadGear {
            segment: 0,
            found: 0
        }
    );
    assert!(e.to_string().contains("segment 0 has gear 0"), "{e}");
}

#[test]
fn a_reverse_trajectory_round_trips_with_its_gear() {
    let rev = solea().with_gear(Gear::Reverse);
    round_trip(&rev);
    round_trip(&rev.cast::<f32>());
    let buf = Buf::<f64>::from_blob(&encode(&rev.view())).unwrap();
    assert!(buf
        .view()
        .segments()
        .iter()
        .all(|p| p.gear == Gear::Reverse));
    assert!(buf.view().sample(30.0).v < 0.0);
    let src = to_rust_source(&rev.view(), "reverse");
    assert_eq!(src.matches("gear: Gear::Reverse,").count(), 15);
}

#[test]
fn rust_literals_parse_back_to_the_same_bits() {
    // What the compiler will read: Rust's own parser on the printed decimal.
    for x in [0.1f32, -0.0, 1e-38, 3.402_823_5e38, 1.0 / 3.0, -7.25e-12] {
        let lit = x.rust_literal();
        let y: f32 = lit.trim_end_matches("f32").parse().unwrap();
        assert_eq!(y.to_bits(), x.to_bits(), "{lit}");
    }
    assert_eq!(
        f64::NAN.rust_literal(),
        "f64::from_bits(0x7ff8000000000000)"
    );
}
