//! Each rule of the decoders, one test named after it, and random input that must never
//! panic.

use crate::fixtures;
use fare_ros2::Attachment;
use fare_ros2::cdr::{decode, encode};
use fare_ros2::error::{AttachmentError, CdrError};
use fare_ros2::msg::*;
use fare_ros2::node::{Rejected, check_sample};
use proptest::prelude::*;

fn goal() -> PoseStamped {
    PoseStamped { header: Header::new(Time { sec: 1, nanosec: 2 }, "map"), pose: Pose::default() }
}

#[test]
fn decode_rejects_payloads_shorter_than_the_header() {
    for n in 0..4 {
        assert!(matches!(
            decode::<PoseStamped>(&[0, 1, 0][..n.min(3)]),
            Err(CdrError::Truncated { .. })
        ));
    }
}

#[test]
fn decode_rejects_unknown_encapsulations() {
    let mut b = encode(&goal()).unwrap();
    for id in [
        [0x00, 0x02],
        [0x00, 0x03],
        [0x00, 0x06],
        [0x00, 0x07],
        [0x00, 0x0a],
        [0x01, 0x01],
        [0xff, 0xff],
    ] {
        b[..2].copy_from_slice(&id);
        assert_eq!(
            decode::<PoseStamped>(&b),
            Err(CdrError::UnknownEncapsulation { type_name: "geometry_msgs/msg/PoseStamped", id })
        );
    }
}

#[test]
fn decode_accepts_any_option_bytes() {
    let mut b = encode(&goal()).unwrap();
    b[2..4].copy_from_slice(&[0x12, 0x03]);
    assert_eq!(decode::<PoseStamped>(&b).unwrap(), goal());
}

#[test]
fn decode_rejects_every_truncation_of_every_fixture() {
    for f in fixtures::all() {
        for n in 0..f.cdr.len() {
            // A prefix may only decode if what is cut is end padding (≤ 3 bytes, zero).
            if let Ok(same) = (f.same)(&f.cdr[..n]) {
                assert!(
                    same && f.cdr.len() - n <= 3,
                    "{}: prefix of {n}/{} bytes decoded",
                    f.type_name,
                    f.cdr.len()
                );
            }
        }
    }
}

#[test]
fn decode_rejects_absurd_lengths_without_allocating_them() {
    // OccupancyGrid's data length sits in the last 4 bytes before the cells.
    let g = fixtures::grid(1, 1, "map");
    let mut b = encode(&g).unwrap();
    let at = b.len() - 1 - 4;
    b[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(matches!(decode::<OccupancyGrid>(&b), Err(CdrError::Truncated { .. })));
    // a frame id "length" of 4 GiB
    let mut b = encode(&goal()).unwrap();
    b[12..16].copy_from_slice(&0xffff_fff0u32.to_le_bytes());
    assert!(matches!(decode::<PoseStamped>(&b), Err(CdrError::Truncated { .. })));
    // a sequence of 2^32 - 1 transforms, each needing ≥ 60 bytes
    let mut b = encode(&TFMessage::default()).unwrap();
    b[4..8].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(matches!(decode::<TFMessage>(&b), Err(CdrError::Truncated { .. })));
}

#[test]
fn decode_rejects_payloads_over_the_type_limit_before_reading() {
    let big = vec![0u8; PoseStamped::TYPE.max_bytes + 1];
    assert!(matches!(decode::<PoseStamped>(&big), Err(CdrError::TooLarge { .. })));
}

#[test]
fn encode_refuses_messages_over_the_type_limit() {
    let mut g = goal();
    g.header.frame_id = "x".repeat(PoseStamped::TYPE.max_bytes);
    assert!(matches!(encode(&g), Err(CdrError::TooLarge { .. })));
}

#[test]
fn decode_allows_end_padding_but_rejects_more_trailing_bytes() {
    let mut b = encode(&goal()).unwrap();
    b.extend_from_slice(&[0xaa; 3]);
    assert_eq!(decode::<PoseStamped>(&b).unwrap(), goal());
    b.push(0);
    assert!(matches!(decode::<PoseStamped>(&b), Err(CdrError::TrailingBytes { extra: 4, .. })));
}

#[test]
fn decode_rejects_bools_other_than_0_and_1() {
    let m = Marker::default();
    let mut b = encode(&m).unwrap();
    // frame_locked follows lifetime (sec, nanosec); find it as the first byte after the
    // fields up to lifetime: encode a marker with frame_locked = true and diff.
    let t = encode(&Marker { frame_locked: true, ..m }).unwrap();
    let at = b.iter().zip(&t).position(|(x, y)| x != y).unwrap();
    b[at] = 2;
    assert!(matches!(decode::<Marker>(&b), Err(CdrError::Malformed { .. })));
}

#[test]
fn decode_rejects_strings_that_are_not_utf8() {
    let mut b = encode(&StringMsg { data: "ab".into() }).unwrap();
    b[8] = 0xff;
    assert!(matches!(decode::<StringMsg>(&b), Err(CdrError::Malformed { .. })));
}

#[test]
fn samples_need_an_attachment_and_a_payload_that_decodes() {
    let payload = encode(&goal()).unwrap();
    let att =
        Attachment { sequence_number: 1, source_timestamp_ns: 5, source_gid: [3; 16] }.to_bytes();
    let ok = check_sample::<PoseStamped>(&payload, Some(&att)).unwrap();
    assert_eq!(ok.message, goal());
    assert_eq!(ok.attachment.sequence_number, 1);
    assert_eq!(
        check_sample::<PoseStamped>(&payload, None),
        Err(Rejected::Attachment(AttachmentError::Missing))
    );
    assert!(matches!(
        check_sample::<PoseStamped>(&payload, Some(&att[..20])),
        Err(Rejected::Attachment(_))
    ));
    let mut bad = payload.clone();
    bad[1] = 0x07;
    assert!(matches!(
        check_sample::<PoseStamped>(&bad, Some(&att)),
        Err(Rejected::Payload(CdrError::UnknownEncapsulation { .. }))
    ));
    // the wrong type on a topic: a map payload read as a goal
    let grid = encode(&fixtures::grid(4, 4, "map")).unwrap();
    assert!(check_sample::<PoseStamped>(&grid, Some(&att)).is_err());
}

/// Decodes `bytes` as every message type; the point is that none panics.
fn decode_all(bytes: &[u8]) {
    macro_rules! each {
        ($($t:ty),*) => { $( let _ = decode::<$t>(bytes); )* };
    }
    each!(
        Time,
        Duration,
        Header,
        ColorRGBA,
        StringMsg,
        Point,
        Quaternion,
        Pose,
        PoseStamped,
        Vector3,
        Transform,
        TransformStamped,
        PoseWithCovariance,
        PoseWithCovarianceStamped,
        Twist,
        TwistWithCovariance,
        MapMetaData,
        OccupancyGrid,
        Odometry,
        Path,
        TFMessage,
        UVCoordinate,
        MeshFile,
        CompressedImage,
        Marker,
        MarkerArray
    );
    let _ = Attachment::from_bytes(bytes);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn random_bytes_never_panic(body in proptest::collection::vec(any::<u8>(), 0..600), le in any::<bool>()) {
        let mut b = vec![0x00, if le { 0x01 } else { 0x00 }, 0x00, 0x00];
        b.extend_from_slice(&body);
        decode_all(&b);
        decode_all(&body);
    }

    #[test]
    fn mutated_fixtures_never_panic(i in 0usize..64, at in any::<prop::sample::Index>(), byte in any::<u8>()) {
        let all = fixtures::all();
        let f = &all[i % all.len()];
        let mut b = f.cdr.clone();
        let k = at.index(b.len());
        b[k] = byte;
        let _ = (f.same)(&b);
        decode_all(&b);
    }

    #[test]
    fn grids_round_trip(w in 0u32..40, h in 0u32..40, frame in "[a-z_]{0,9}", res in 0.01f32..1.0) {
        let mut g = fixtures::grid(w, h, &frame);
        g.info.resolution = res;
        prop_assert_eq!(decode::<OccupancyGrid>(&encode(&g).unwrap()).unwrap(), g);
    }
}
