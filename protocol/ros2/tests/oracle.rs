//! Our bytes against independent implementations (see `tests/python/ros2_oracle.py`).

use crate::fixtures;
use crate::util::{hex, oracle, unhex};
use fare_ros2::Attachment;
use fare_ros2::msg::ALL_TYPES;
use serde_json::{Value, json};

#[test]
fn cdr_equals_rosbags_and_decodes_with_rclpy_and_back() {
    let dir = tempfile::tempdir().unwrap();
    let fx = fixtures::all();
    let input: Vec<Value> = fx
        .iter()
        .map(|f| json!({"type": f.type_name, "value": f.value, "cdr": hex(&f.cdr)}))
        .collect();
    let (inp, out) = (dir.path().join("fixtures.json"), dir.path().join("out.json"));
    std::fs::write(&inp, serde_json::to_string(&input).unwrap()).unwrap();
    // rosbags == our bytes; rosbags and rclpy decode them to the same values; rclpy's own
    // bytes differ from ours only in padding
    oracle(&["cdr".as_ref(), inp.as_path(), out.as_path()]);

    let results: Vec<Value> =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(results.len(), fx.len());
    let (mut rclpy_checked, mut padded, mut garbage_in_rclpy) = (0, 0, 0);
    for (f, r) in fx.iter().zip(&results) {
        let tag = f.type_name;
        // bytes with 0xA5 in every padding byte, Fast-CDR's bytes, big-endian bytes
        assert!(
            (f.same)(&unhex(r["garbage"].as_str().unwrap())).unwrap(),
            "{tag}: garbage padding"
        );
        assert!((f.same)(&unhex(r["big_endian"].as_str().unwrap())).unwrap(), "{tag}: big-endian");
        if let Some(rb) = r["rclpy"].as_str() {
            assert!((f.same)(&unhex(rb)).unwrap(), "{tag}: rclpy bytes decode to another value");
            rclpy_checked += 1;
            garbage_in_rclpy += r["rclpy_nonzero_padding"].as_u64().unwrap();
        }
        padded += (r["padding"].as_u64().unwrap() > 0) as usize;
    }
    eprintln!(
        "{} fixtures, {rclpy_checked} through rclpy, {padded} with padding, {garbage_in_rclpy} non-zero padding bytes from Fast-CDR",
        fx.len()
    );
    assert!(rclpy_checked >= fx.len() - 3, "all but TFMessage go through rclpy");
    assert!(padded >= 10, "the fixtures exercise padding");
}

#[test]
fn type_hashes_equal_the_wheels_type_descriptions_and_rosbags() {
    let dir = tempfile::tempdir().unwrap();
    let types: serde_json::Map<String, Value> =
        ALL_TYPES.iter().map(|t| (t.name.to_string(), Value::from(t.hash))).collect();
    let p = dir.path().join("types.json");
    std::fs::write(&p, Value::Object(types).to_string()).unwrap();
    let out = oracle(&["hashes".as_ref(), p.as_path()]);
    let summary: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["types"], ALL_TYPES.len());
    // every type but TFMessage (no wheel on PyPI) is checked against the official JSON
    assert_eq!(summary["checked_against_wheel_json"], ALL_TYPES.len() - 1);
}

#[test]
fn attachment_equals_eclipse_zenoh_z_serialize() {
    let cases: Vec<Value> = [
        (1i64, 0i64, [0u8; 16]),
        (42, 1_793_854_588_123_456_789, std::array::from_fn(|i| i as u8 * 7)),
        (i64::MAX, -1, [0xff; 16]),
        (300, 1_700_000_000_000_000_000, std::array::from_fn(|i| 255 - i as u8)),
    ]
    .iter()
    .map(|&(seq, ts, gid)| {
        let a = Attachment { sequence_number: seq, source_timestamp_ns: ts, source_gid: gid };
        let bytes = a.to_bytes();
        assert_eq!(bytes.len(), Attachment::LEN);
        assert_eq!(Attachment::from_bytes(&bytes).unwrap(), a);
        json!({"seq": seq, "ts": ts, "gid": hex(&gid), "bytes": hex(&bytes)})
    })
    .collect();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("cases.json");
    std::fs::write(&p, Value::from(cases).to_string()).unwrap();
    oracle(&["attachment".as_ref(), p.as_path()]);
}
