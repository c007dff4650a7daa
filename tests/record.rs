//! Reading recorded runs: MCAP files written by independent peers (the
//! official Python writers in `tests/data/mcap/make_fixtures.py`, mcap 1.6.0
//! and mcap-ros2-support 0.6.0; Foxglove protobuf messages from
//! mcap-protobuf-support and ROS 2 messages from rosbags in
//! `make_peer_fixtures.py`), files broken on purpose, and hostile payloads.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::{Path, PathBuf};

mod common;

use modelsight::record::ros2::{self, Decoded};
use modelsight::record::{
    McapMessages, MessageKind, RawMessage, RecordError, classify, decode_message, foxglove,
};

/// The largest single allocation made by each thread (to show that a
/// hostile length is refused before anything is allocated from it; per
/// thread, so that tests running beside it do not count).
struct Largest;

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

/// The largest allocation `f` makes on this thread.
fn largest_allocation<T>(f: impl FnOnce() -> T) -> (T, usize) {
    LARGEST.with(|l| l.set(0));
    let out = f();
    (out, LARGEST.with(Cell::get))
}

unsafe impl GlobalAlloc for Largest {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // A const-initialised thread local holds no destructor and
        // allocates nothing, so reading it here cannot recurse.
        let _ = LARGEST.try_with(|l| l.set(l.get().max(layout.size())));
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOC: Largest = Largest;

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mcap/ros2_small.mcap")
}

fn all(path: &Path) -> Vec<RawMessage> {
    McapMessages::open(path)
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap()
}

/// The fixture's pattern: pixel (x, y) is (10 x + y, 100 + y, 200 - x).
fn pattern(x: u32, y: u32) -> [u8; 3] {
    [(10 * x + y) as u8, (100 + y) as u8, (200 - x) as u8]
}

const T0: u64 = 1_700_000_000_000_000_000;

#[test]
fn messages_of_a_python_written_file_come_in_file_order_with_their_schemas() {
    let m = all(&fixture());
    assert_eq!(m.len(), 3 + 1 + 3 * 4);
    let topics = |t: &str| m.iter().filter(|x| x.topic == t).count();
    assert_eq!(topics("/camera/image_raw"), 3);
    assert_eq!(topics("/camera/image_raw/compressed"), 1);
    assert_eq!(topics("/amcl_pose"), 4);
    // File order, as written (the images first), not log-time order:
    // pairing frames with poses is by time, later.
    let order: Vec<&str> = m.iter().take(4).map(|x| x.topic.as_str()).collect();
    assert_eq!(
        order,
        [
            "/camera/image_raw",
            "/camera/image_raw",
            "/camera/image_raw",
            "/camera/image_raw/compressed"
        ]
    );
    let img = m.iter().find(|x| x.topic == "/camera/image_raw").unwrap();
    assert_eq!(img.schema_name, ros2::IMAGE);
    assert_eq!(img.schema_encoding, "ros2msg");
    assert_eq!(img.message_encoding, "cdr");
    assert_eq!(img.log_time, T0);
}

#[test]
fn raw_and_compressed_images_decode_to_the_same_rgb_pattern() {
    let m = all(&fixture());
    let frames: Vec<_> = m
        .iter()
        .filter(|x| ros2::is_image(&x.schema_name))
        .map(
            |x| match ros2::decode(&x.schema_name, &x.data, Some((8, 6))).unwrap() {
                Decoded::Frame(f) => f,
                other => panic!("{other:?}"),
            },
        )
        .collect();
    // rgb8, bgr8 (step padded by 2 bytes), mono8, then the PNG.
    assert_eq!(frames.len(), 4);
    for y in 0..6 {
        for x in 0..8 {
            let want = pattern(x, y);
            assert_eq!(frames[0].get_pixel(x, y).0, want, "rgb8 ({x}, {y})");
            assert_eq!(frames[1].get_pixel(x, y).0, want, "bgr8 ({x}, {y})");
            assert_eq!(
                frames[2].get_pixel(x, y).0,
                [want[0]; 3],
                "mono8 ({x}, {y})"
            );
            assert_eq!(frames[3].get_pixel(x, y).0, want, "png ({x}, {y})");
        }
    }
}

#[test]
fn poses_of_all_three_types_give_position_and_yaw() {
    let m = all(&fixture());
    for topic in ["/amcl_pose", "/pose", "/odom"] {
        let poses: Vec<_> = m
            .iter()
            .filter(|x| x.topic == topic)
            .inspect(|x| assert!(ros2::is_pose(&x.schema_name) && !ros2::is_image(&x.schema_name)))
            .map(
                |x| match ros2::decode(&x.schema_name, &x.data, None).unwrap() {
                    Decoded::Pose(p) => (x.log_time, p),
                    other => panic!("{other:?}"),
                },
            )
            .collect();
        assert_eq!(poses.len(), 4, "{topic}");
        for (k, (log_time, p)) in poses.iter().enumerate() {
            let t = T0 + k as u64 * 100_000_000 + 50_000_000;
            assert_eq!(*log_time, t);
            assert_eq!(p.stamp_ns, t as i64, "{topic}: header stamp");
            assert!((p.pose.x - (1.0 + 0.1 * k as f64)).abs() < 1e-12, "{topic}");
            assert!((p.pose.y + 0.5).abs() < 1e-12, "{topic}");
            let yaw = (10.0 * k as f64).to_radians();
            assert!(
                (p.pose.theta - yaw).abs() < 1e-12,
                "{topic}: yaw {}",
                p.pose.theta
            );
        }
    }
}

#[test]
fn a_truncated_file_keeps_what_came_before_the_cut_and_ends_with_an_error() {
    // The fixture holds one zstd chunk, then the summary: a cut inside the
    // chunk loses the chunk, a cut in the summary keeps every message.
    let bytes = std::fs::read(fixture()).unwrap();
    let whole = all(&fixture()).len();
    let dir = tempfile::tempdir().unwrap();
    let mut last_count = 0;
    for cut in (0..bytes.len()).step_by(97).chain([bytes.len() - 1]) {
        let p = dir.path().join("cut.mcap");
        std::fs::write(&p, &bytes[..cut]).unwrap();
        let mut ok = 0;
        let mut err = None;
        for m in McapMessages::open(&p).unwrap() {
            match m {
                Ok(_) => ok += 1,
                Err(e) => err = Some(e.to_string()),
            }
        }
        let e = err.unwrap_or_else(|| panic!("cut at {cut}: no error"));
        assert!(e.contains("cut.mcap"), "{e}");
        assert!(ok <= whole, "cut at {cut}: {ok} messages");
        // A later cut keeps at least what an earlier one kept.
        assert!(
            ok >= last_count,
            "cut at {cut}: {ok} < {last_count} messages"
        );
        last_count = ok;
    }
}

#[test]
fn a_file_that_is_not_mcap_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("frame.mcap");
    std::fs::write(&p, b"\x89PNG\r\n\x1a\n not an mcap file").unwrap();
    let out: Vec<_> = McapMessages::open(&p).unwrap().collect();
    assert_eq!(out.len(), 1);
    let e = out[0].as_ref().unwrap_err().to_string();
    assert!(e.contains("frame.mcap") && e.contains("0 message"), "{e}");
    let e = McapMessages::open(&dir.path().join("absent.mcap"))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("absent.mcap"), "{e}");
}

/// A little-endian CDR `sensor_msgs/msg/Image` with the given fields.
fn image_cdr(w: u32, h: u32, encoding: &str, step: u32, data_len: u32, data: &[u8]) -> Vec<u8> {
    let mut b = vec![0u8, 1, 0, 0];
    let mut body: Vec<u8> = Vec::new();
    let align = |body: &mut Vec<u8>, n: usize| {
        while !body.len().is_multiple_of(n) {
            body.push(0);
        }
    };
    let string = |body: &mut Vec<u8>, s: &str| {
        body.extend_from_slice(&(s.len() as u32 + 1).to_le_bytes());
        body.extend_from_slice(s.as_bytes());
        body.push(0);
    };
    body.extend_from_slice(&7i32.to_le_bytes());
    body.extend_from_slice(&9u32.to_le_bytes());
    string(&mut body, "camera");
    align(&mut body, 4);
    body.extend_from_slice(&h.to_le_bytes());
    body.extend_from_slice(&w.to_le_bytes());
    string(&mut body, encoding);
    body.push(0); // is_bigendian
    align(&mut body, 4);
    body.extend_from_slice(&step.to_le_bytes());
    body.extend_from_slice(&data_len.to_le_bytes());
    body.extend_from_slice(data);
    b.extend(body);
    b
}

#[test]
fn hand_made_cdr_images_decode_and_their_mistakes_are_errors() {
    let data: Vec<u8> = (0..4 * 3 * 2).map(|i| i as u8).collect();
    let ok = image_cdr(4, 2, "rgb8", 12, data.len() as u32, &data);
    match ros2::decode(ros2::IMAGE, &ok, Some((4, 2))).unwrap() {
        Decoded::Frame(f) => assert_eq!(f.get_pixel(1, 1).0, [15, 16, 17]),
        other => panic!("{other:?}"),
    }
    let err = |payload: &[u8], expected| ros2::decode(ros2::IMAGE, payload, expected).unwrap_err();
    assert!(err(&ok, Some((646, 486))).contains("646 x 486"));
    let short_step = image_cdr(4, 2, "rgb8", 11, data.len() as u32, &data);
    assert!(
        err(&short_step, None).contains("step 11"),
        "{}",
        err(&short_step, None)
    );
    let yuv = image_cdr(4, 2, "yuv422", 8, data.len() as u32, &data);
    assert!(err(&yuv, None).contains("yuv422"));
    let few = image_cdr(4, 2, "rgb8", 12, 10, &data[..10]);
    assert!(err(&few, None).contains("too few"), "{}", err(&few, None));
    assert!(ros2::decode(ros2::IMAGE, &[0, 1], None).is_err());
    assert!(
        ros2::decode("std_msgs/msg/String", &ok, None)
            .unwrap_err()
            .contains("std_msgs")
    );
}

#[test]
fn a_hostile_length_is_refused_without_allocating_it() {
    // The data sequence claims 4 GiB - 16 bytes; twelve follow.
    let hostile = image_cdr(4, 2, "rgb8", 12, u32::MAX - 15, &[0; 12]);
    let (e, largest) =
        largest_allocation(|| ros2::decode(ros2::IMAGE, &hostile, None).unwrap_err());
    assert!(e.contains("CDR"), "{e}");
    assert!(
        largest < 1 << 20,
        "an allocation of {largest} bytes was made for a 60-byte message"
    );
    // The tracker sees allocations: a sequence that is really there is allocated.
    let data = vec![7u8; 4 << 20];
    let real = image_cdr(1024, 1024, "mono8", 1024, data.len() as u32, &data);
    let (_, largest) = largest_allocation(|| ros2::decode(ros2::IMAGE, &real, None).unwrap());
    assert!(largest >= 1 << 20, "{largest}");
}

/// A Header record of 53 bytes whose profile string claims 2.85 GB (found
/// by the `mcap_read` fuzz target). The `mcap` crate (0.26) reserves a
/// string's claimed length before reading it, inside a record that passed
/// the record length limit; on a machine with less memory than that, the
/// allocation fails and the process aborts. Every record's fields are now
/// checked against its bytes before the crate parses it (`record::layout`).
#[test]
fn an_inner_length_beyond_its_record_is_refused_without_allocating_it() {
    let p =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mcap/hostile-string-length.mcap");
    let (out, largest) = largest_allocation(|| McapMessages::open(&p).unwrap().collect::<Vec<_>>());
    assert!(out.iter().any(|m| m.is_err()));
    assert!(largest < 1 << 20, "an allocation of {largest} bytes");
}

/// `bytes` as an MCAP record.
fn record(opcode: u8, body: &[u8]) -> Vec<u8> {
    let mut r = vec![opcode];
    r.extend_from_slice(&(body.len() as u64).to_le_bytes());
    r.extend_from_slice(body);
    r
}

fn mcap_string(s: &str) -> Vec<u8> {
    let mut b = (s.len() as u32).to_le_bytes().to_vec();
    b.extend_from_slice(s.as_bytes());
    b
}

#[test]
fn a_schema_name_or_channel_topic_claiming_4_gb_allocates_nothing_of_it() {
    let huge = (u32::MAX - 16).to_le_bytes();
    let header = [mcap_string("ros2"), mcap_string("hand")].concat();
    // A Schema whose name claims 4 GB, then a Channel whose topic does.
    let schema = [&[1u8, 0][..], &huge, b"sensor_msgs/msg/Image"].concat();
    let channel = [&[1u8, 0, 1, 0][..], &huge, b"/camera"].concat();
    // Inside a chunk too (uncompressed, no CRC).
    let inner = record(0x04, &channel);
    let chunk = [
        &0u64.to_le_bytes()[..],
        &0u64.to_le_bytes(),
        &(inner.len() as u64).to_le_bytes(),
        &0u32.to_le_bytes(),
        &mcap_string(""),
        &(inner.len() as u64).to_le_bytes(),
        &inner,
    ]
    .concat();
    let bytes = [
        &b"\x89MCAP0\r\n"[..],
        &record(0x01, &header),
        &record(0x03, &schema),
        &record(0x04, &channel),
        &record(0x06, &chunk),
    ]
    .concat();
    let (out, largest) = largest_allocation(|| read_bytes(&bytes));
    let (ok, errors) = out;
    assert!(ok.is_empty());
    assert!(largest < 1 << 20, "an allocation of {largest} bytes");
    let text: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
    assert!(
        text[0].contains("Schema record's name needs 4294967279 bytes"),
        "{text:?}"
    );
    assert!(text[1].contains("Channel record's topic needs"), "{text:?}");
    assert!(text[2].contains("Channel record's topic needs"), "{text:?}");
    // The file has no end: the last error ends it.
    assert!(errors.last().unwrap().ends_file(), "{text:?}");
}

// ---------------------------------------------------------------------------
// Fixtures of make_peer_fixtures.py: Foxglove protobuf and rosbags CDR.

fn data_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/mcap")
        .join(name)
}

const MS: u64 = 1_000_000;
/// The fixtures' header stamps lag their log times by 20 ms.
const STAMP_LAG: u64 = 20 * MS;

/// Decode every message through the one dispatch, checking that `classify`
/// agrees with what came out.
fn decode_all(messages: &[RawMessage]) -> Vec<Decoded> {
    messages
        .iter()
        .map(|m| {
            let d = decode_message(m, Some((8, 6)))
                .unwrap_or_else(|e| panic!("{} at {}: {e}", m.topic, m.log_time));
            let kind = classify(&m.schema_name, &m.schema_encoding, &m.message_encoding);
            let want = match d {
                Decoded::Frame(_) => MessageKind::Image,
                Decoded::Pose(_) => MessageKind::Pose,
            };
            assert_eq!(kind, Some(want), "{}", m.schema_name);
            d
        })
        .collect()
}

fn frame(d: &Decoded) -> &image::RgbImage {
    match d {
        Decoded::Frame(f) => f,
        other => panic!("not a frame: {other:?}"),
    }
}

fn assert_pattern(f: &image::RgbImage, mono: bool, what: &str) {
    assert_eq!(f.dimensions(), (8, 6), "{what}");
    for y in 0..6 {
        for x in 0..8 {
            let p = pattern(x, y);
            let want = if mono { [p[0]; 3] } else { p };
            assert_eq!(f.get_pixel(x, y).0, want, "{what} ({x}, {y})");
        }
    }
}

/// Angles equal up to a turn.
fn same_angle(a: f64, b: f64) -> bool {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d) < 1e-12
}

/// Check a decoded pose against (log time, x, y, yaw in degrees).
fn assert_pose(d: &Decoded, log_time: u64, want: (u64, f64, f64, f64), what: &str) {
    let Decoded::Pose(p) = d else {
        panic!("{what}: not a pose: {d:?}")
    };
    let (t, x, y, yaw_deg) = want;
    assert_eq!(log_time, t, "{what}: log time");
    assert_eq!(p.stamp_ns, (t - STAMP_LAG) as i64, "{what}: stamp");
    assert!((p.pose.x - x).abs() < 1e-12, "{what}: x {}", p.pose.x);
    assert!((p.pose.y - y).abs() < 1e-12, "{what}: y {}", p.pose.y);
    assert!(
        same_angle(p.pose.theta, yaw_deg.to_radians()),
        "{what}: yaw {} for {yaw_deg} degrees",
        p.pose.theta
    );
}

#[test]
fn every_foxglove_protobuf_message_decodes_to_what_the_script_wrote() {
    let m = all(&data_file("foxglove_small.mcap"));
    let topics: Vec<&str> = m.iter().map(|x| x.topic.as_str()).collect();
    let mut want_topics = vec!["/camera/raw"; 5];
    want_topics.extend(["/camera/png", "/camera/jpeg"]);
    want_topics.extend(["/pose"; 4]);
    assert_eq!(topics, want_topics, "file order");
    for x in &m {
        assert_eq!(
            (x.schema_encoding.as_str(), x.message_encoding.as_str()),
            ("protobuf", "protobuf")
        );
    }
    assert_eq!(m[0].schema_name, foxglove::RAW_IMAGE);
    assert_eq!(m[5].schema_name, foxglove::COMPRESSED_IMAGE);
    assert_eq!(m[7].schema_name, foxglove::POSE_IN_FRAME);
    let d = decode_all(&m);
    // RawImage: rgb8, bgr8, rgba8, bgra8 (padded step 36), mono8.
    for (k, what) in ["rgb8", "bgr8", "rgba8", "bgra8", "mono8"]
        .into_iter()
        .enumerate()
    {
        assert_eq!(m[k].log_time, T0 + k as u64 * 100 * MS, "{what}");
        assert_pattern(frame(&d[k]), what == "mono8", what);
    }
    assert_eq!(m[5].log_time, T0 + 500 * MS);
    assert_pattern(frame(&d[5]), false, "png");
    // The JPEG of a uniform (200, 100, 50): lossy, so within a few levels.
    assert_eq!(m[6].log_time, T0 + 600 * MS);
    let jpeg = frame(&d[6]);
    assert_eq!(jpeg.dimensions(), (8, 6));
    for p in jpeg.pixels() {
        for (got, want) in p.0.iter().zip([200u8, 100, 50]) {
            assert!(got.abs_diff(want) <= 3, "jpeg pixel {:?}", p.0);
        }
    }
    for (k, yaw) in [-30.0, 15.0, 100.0, 170.0].into_iter().enumerate() {
        let t = T0 + k as u64 * 100 * MS + 50 * MS;
        let (x, y) = (2.0 + 0.25 * k as f64, -1.0 + 0.5 * k as f64);
        assert_pose(&d[7 + k], m[7 + k].log_time, (t, x, y, yaw), "pose");
    }
}

#[test]
fn every_rosbags_cdr_message_decodes_to_what_the_script_wrote() {
    let m = all(&data_file("rosbags_small.mcap"));
    let topics: Vec<&str> = m.iter().map(|x| x.topic.as_str()).collect();
    let mut want_topics = vec!["/camera/image_raw"; 3];
    want_topics.push("/camera/image_raw/compressed");
    for _ in 0..3 {
        want_topics.extend(["/amcl_pose", "/pose", "/odom"]);
    }
    assert_eq!(topics, want_topics, "file order");
    for x in &m {
        assert_eq!(
            (x.schema_encoding.as_str(), x.message_encoding.as_str()),
            ("ros2msg", "cdr")
        );
    }
    // The script wrote the bgra8 image and the AMCL poses big-endian.
    let big_endian = |x: &RawMessage| x.data[1] == 0;
    assert!(big_endian(&m[1]) && !big_endian(&m[0]) && !big_endian(&m[2]));
    let d = decode_all(&m);
    for (k, what) in ["rgb8", "bgra8 big-endian", "mono8"]
        .into_iter()
        .enumerate()
    {
        assert_eq!(m[k].log_time, T0 + k as u64 * 100 * MS, "{what}");
        assert_pattern(frame(&d[k]), what == "mono8", what);
    }
    assert_eq!(m[3].log_time, T0 + 300 * MS);
    assert_pattern(frame(&d[3]), false, "png");
    for (k, yaw) in [45.0, -120.0, 180.0].into_iter().enumerate() {
        let t = T0 + k as u64 * 100 * MS + 50 * MS;
        let want = (t, -3.0 + k as f64, 4.0 - 0.5 * k as f64, yaw);
        for (j, schema) in [
            ros2::POSE_WITH_COVARIANCE_STAMPED,
            ros2::POSE_STAMPED,
            ros2::ODOMETRY,
        ]
        .into_iter()
        .enumerate()
        {
            let i = 4 + 3 * k + j;
            assert_eq!(m[i].schema_name, schema);
            assert_eq!(big_endian(&m[i]), j == 0, "{schema}");
            assert_pose(&d[i], m[i].log_time, want, schema);
        }
    }
}

// A few protobuf encoders, so payloads are written out field by field.

fn varint(mut v: u64) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let byte = (v & 0x7f) as u8;
        v >>= 7;
        if v == 0 {
            out.push(byte);
            return out;
        }
        out.push(byte | 0x80);
    }
}

fn pb_fixed32(tag: u8, v: u32) -> Vec<u8> {
    let mut out = vec![tag << 3 | 5];
    out.extend(v.to_le_bytes());
    out
}

fn pb_double(tag: u8, v: f64) -> Vec<u8> {
    let mut out = vec![tag << 3 | 1];
    out.extend(v.to_le_bytes());
    out
}

fn pb_varint(tag: u8, v: u64) -> Vec<u8> {
    let mut out = vec![tag << 3];
    out.extend(varint(v));
    out
}

fn pb_bytes(tag: u8, b: &[u8]) -> Vec<u8> {
    let mut out = vec![tag << 3 | 2];
    out.extend(varint(b.len() as u64));
    out.extend_from_slice(b);
    out
}

/// A `foxglove.RawImage` (timestamp 7 s 9 ns, frame_id "camera").
fn raw_image_pb(w: u32, h: u32, encoding: &str, step: u32, data: &[u8]) -> Vec<u8> {
    let stamp = [pb_varint(1, 7), pb_varint(2, 9)].concat();
    [
        pb_bytes(1, &stamp),
        pb_bytes(7, b"camera"),
        pb_fixed32(2, w),
        pb_fixed32(3, h),
        pb_bytes(4, encoding.as_bytes()),
        pb_fixed32(5, step),
        pb_bytes(6, data),
    ]
    .concat()
}

fn pb_message(schema: &str, data: Vec<u8>) -> RawMessage {
    RawMessage {
        topic: "/test".into(),
        schema_name: schema.into(),
        schema_encoding: "protobuf".into(),
        schema_data: std::sync::Arc::from(&[][..]),
        message_encoding: "protobuf".into(),
        log_time: 0,
        data,
        damaged: None,
    }
}

#[test]
fn hand_made_protobuf_messages_decode_and_their_mistakes_are_errors() {
    let data: Vec<u8> = (0..4 * 3 * 2).map(|i| i as u8).collect();
    let image = |payload: Vec<u8>, expected| {
        decode_message(&pb_message(foxglove::RAW_IMAGE, payload), expected)
    };
    match image(raw_image_pb(4, 2, "rgb8", 12, &data), Some((4, 2))).unwrap() {
        Decoded::Frame(f) => assert_eq!(f.get_pixel(1, 1).0, [15, 16, 17]),
        other => panic!("{other:?}"),
    }
    let err = |payload: Vec<u8>, expected| image(payload, expected).unwrap_err();
    // The same checks, in the same words, as a ROS 2 image.
    let e = err(raw_image_pb(4, 2, "rgb8", 12, &data), Some((646, 486)));
    assert!(e.contains("646 x 486"), "{e}");
    let e = err(raw_image_pb(4, 2, "rgb8", 11, &data), None);
    assert!(e.contains("step 11"), "{e}");
    let e = err(raw_image_pb(4, 2, "yuyv", 8, &data), None);
    assert!(e.contains("`yuyv`"), "{e}");
    let e = err(raw_image_pb(4, 2, "rgb8", 12, &data[..10]), None);
    assert!(e.contains("too few"), "{e}");
    let e = err(raw_image_pb(70_000, 70_000, "mono8", 70_000, &[]), None);
    assert!(e.contains("too large"), "{e}");
    // An empty payload is a message of defaults: a 0 x 0 image.
    let e = err(Vec::new(), None);
    assert!(e.contains("0 x 0"), "{e}");
    // Width as a varint where the schema says fixed32.
    let e = err([pb_varint(2, 4), pb_fixed32(3, 2)].concat(), None);
    assert!(e.contains("foxglove.RawImage"), "{e}");

    let compressed = |format: &str| {
        let payload = [pb_bytes(2, b"not an image"), pb_bytes(3, format.as_bytes())].concat();
        decode_message(&pb_message(foxglove::COMPRESSED_IMAGE, payload), None)
    };
    let e = compressed("webp").unwrap_err();
    assert!(e.contains("`webp`") && e.contains("jpeg, png"), "{e}");
    // Bytes that are no image under a format that is.
    assert!(compressed("png").is_err());

    let pose =
        |payload: Vec<u8>| decode_message(&pb_message(foxglove::POSE_IN_FRAME, payload), None);
    let position = [pb_double(1, 1.5), pb_double(2, -2.0)].concat();
    // A yaw of 60 degrees.
    let half = 30f64.to_radians();
    let orientation = [pb_double(3, half.sin()), pb_double(4, half.cos())].concat();
    let pose_pb = [pb_bytes(1, &position), pb_bytes(2, &orientation)].concat();
    let stamp = [pb_varint(1, 3), pb_varint(2, 250)].concat();
    match pose([pb_bytes(1, &stamp), pb_bytes(3, &pose_pb)].concat()).unwrap() {
        Decoded::Pose(p) => {
            assert_eq!(p.stamp_ns, 3_000_000_250);
            assert_eq!((p.pose.x, p.pose.y), (1.5, -2.0));
            assert!(
                same_angle(p.pose.theta, 60f64.to_radians()),
                "{}",
                p.pose.theta
            );
        }
        other => panic!("{other:?}"),
    }
    let e = pose(pb_bytes(1, &stamp)).unwrap_err();
    assert!(e.contains("no pose"), "{e}");
    let bad_nanos = [pb_varint(1, 3), pb_varint(2, 2_000_000_000)].concat();
    let e = pose([pb_bytes(1, &bad_nanos), pb_bytes(3, &pose_pb)].concat()).unwrap_err();
    assert!(e.contains("nanoseconds"), "{e}");
    let far = [pb_varint(1, i64::MAX as u64)].concat();
    let e = pose([pb_bytes(1, &far), pb_bytes(3, &pose_pb)].concat()).unwrap_err();
    assert!(e.contains("timestamp"), "{e}");
    let nan = [pb_bytes(1, &pb_double(1, f64::NAN))].concat();
    let e = pose([pb_bytes(1, &stamp), pb_bytes(3, &nan)].concat()).unwrap_err();
    assert!(e.contains("not finite"), "{e}");
}

#[test]
fn a_hostile_protobuf_length_is_refused_without_allocating_it() {
    // Each payload is about 20 bytes, one of its lengths says 3 GiB.
    let huge = varint(3 << 30);
    let field = |tag: u8| [vec![tag << 3 | 2], huge.clone(), vec![0; 9]].concat();
    let cases = [
        // RawImage.data, after a width.
        (foxglove::RAW_IMAGE, [pb_fixed32(2, 8), field(6)].concat()),
        // RawImage.timestamp, a nested message.
        (foxglove::RAW_IMAGE, field(1)),
        (
            foxglove::COMPRESSED_IMAGE,
            [pb_bytes(3, b"png"), field(2)].concat(),
        ),
        // PoseInFrame.pose, and inside it Pose.position.
        (foxglove::POSE_IN_FRAME, field(3)),
        (
            foxglove::POSE_IN_FRAME,
            [vec![3 << 3 | 2, 15], field(1)].concat(),
        ),
    ];
    for (schema, payload) in cases {
        assert!(payload.len() <= 24, "{}", payload.len());
        let m = pb_message(schema, payload);
        let (e, largest) = largest_allocation(|| decode_message(&m, None).unwrap_err());
        assert!(e.contains("protobuf"), "{schema}: {e}");
        assert!(
            largest < 1 << 20,
            "{schema}: an allocation of {largest} bytes for a 20-byte message"
        );
    }
    // The tracker sees allocations: a field that is really there is allocated.
    let data = vec![7u8; 4 << 20];
    let m = pb_message(
        foxglove::RAW_IMAGE,
        raw_image_pb(1024, 1024, "mono8", 1024, &data),
    );
    let (_, largest) = largest_allocation(|| decode_message(&m, None).unwrap());
    assert!(largest >= 1 << 20, "{largest}");
}

#[test]
fn foreign_encodings_and_schemas_are_errors_naming_them_and_classify_says_none() {
    let mut m = pb_message(foxglove::RAW_IMAGE, raw_image_pb(1, 1, "mono8", 1, &[9]));
    assert!(decode_message(&m, None).is_ok());
    m.message_encoding = "json".into();
    let e = decode_message(&m, None).unwrap_err();
    assert_eq!(
        e,
        "message encoding `json` is not one modelsight reads (cdr, protobuf)"
    );
    assert_eq!(
        classify(&m.schema_name, &m.schema_encoding, &m.message_encoding),
        None
    );
    m.message_encoding = "cdr".into();
    let e = decode_message(&m, None).unwrap_err();
    assert!(e.contains("schema encoding `protobuf`"), "{e}");
    m.message_encoding = "protobuf".into();
    m.schema_encoding = "jsonschema".into();
    let e = decode_message(&m, None).unwrap_err();
    assert!(e.contains("schema encoding `jsonschema`"), "{e}");
    m.schema_encoding = "protobuf".into();
    m.schema_name = "foxglove.LaserScan".into();
    let e = decode_message(&m, None).unwrap_err();
    assert!(e.contains("`foxglove.LaserScan`"), "{e}");

    let kinds = [
        (
            "foxglove.RawImage",
            "protobuf",
            "protobuf",
            Some(MessageKind::Image),
        ),
        (
            "foxglove.CompressedImage",
            "protobuf",
            "protobuf",
            Some(MessageKind::Image),
        ),
        (
            "foxglove.PoseInFrame",
            "protobuf",
            "protobuf",
            Some(MessageKind::Pose),
        ),
        ("foxglove.LaserScan", "protobuf", "protobuf", None),
        // A Foxglove schema in another encoding is not decoded.
        ("foxglove.RawImage", "jsonschema", "json", None),
        ("foxglove.RawImage", "ros2msg", "cdr", None),
        (
            "sensor_msgs/msg/Image",
            "ros2msg",
            "cdr",
            Some(MessageKind::Image),
        ),
        (
            "sensor_msgs/msg/CompressedImage",
            "ros2idl",
            "cdr",
            Some(MessageKind::Image),
        ),
        (
            "nav_msgs/msg/Odometry",
            "ros2msg",
            "cdr",
            Some(MessageKind::Pose),
        ),
        ("sensor_msgs/msg/Image", "protobuf", "protobuf", None),
        ("sensor_msgs/msg/Image", "ros1msg", "ros1", None),
        ("std_msgs/msg/String", "ros2msg", "cdr", None),
        // Ground truth is read by its own parser, not decode_message.
        ("modelsight.GroundTruth", "jsonschema", "json", None),
        ("", "", "cdr", None),
    ];
    for (schema, schema_encoding, message_encoding, want) in kinds {
        assert_eq!(
            classify(schema, schema_encoding, message_encoding),
            want,
            "{schema} {schema_encoding} {message_encoding}"
        );
    }
}

// ---------------------------------------------------------------------------
// Broken files, derived from the good fixtures here.

/// The records of an MCAP file's bytes: (offset, opcode, body length), from
/// after the magic to the footer.
fn records(bytes: &[u8]) -> Vec<(usize, u8, usize)> {
    let mut out = Vec::new();
    let mut at = 8;
    while at + 9 <= bytes.len() - 8 {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        out.push((at, bytes[at], len));
        at += 9 + len;
    }
    out
}

/// Write `bytes` and read every message: the good ones, and the errors
/// (damage read past, and last the one that ends the file).
fn read_bytes(bytes: &[u8]) -> (Vec<RawMessage>, Vec<RecordError>) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("broken.mcap");
    std::fs::write(&p, bytes).unwrap();
    let (mut ok, mut errors) = (Vec::new(), Vec::<RecordError>::new());
    for m in McapMessages::open(&p).unwrap() {
        assert!(
            !errors.iter().any(RecordError::ends_file),
            "something after the error that ends the file"
        );
        match m {
            Ok(m) => ok.push(m),
            Err(e) => errors.push(e),
        }
    }
    (ok, errors)
}

/// The one error of a broken file, which must be the reader's.
fn mcap_error(errors: &[RecordError]) -> String {
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(
        matches!(errors[0], RecordError::Mcap { .. }),
        "{:?}",
        errors[0]
    );
    errors[0].to_string()
}

fn same_messages(a: &[RawMessage], b: &[RawMessage]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| (&x.topic, x.log_time, &x.data) == (&y.topic, y.log_time, &y.data))
}

#[test]
fn a_truncated_foxglove_file_yields_the_chunks_before_the_cut_then_one_error() {
    // Five chunks of at most 1 KiB: a cut after a chunk keeps it.
    let bytes = std::fs::read(data_file("foxglove_small.mcap")).unwrap();
    let whole = all(&data_file("foxglove_small.mcap"));
    let chunk_ends: Vec<usize> = records(&bytes)
        .into_iter()
        .filter(|r| r.1 == 6)
        .map(|(at, _, len)| at + 9 + len)
        .collect();
    assert_eq!(chunk_ends.len(), 5);
    let mut last = 0;
    for cut in (0..bytes.len()).step_by(61).chain(chunk_ends.clone()) {
        let (ok, errors) = read_bytes(&bytes[..cut]);
        let e = mcap_error(&errors);
        assert!(e.contains("broken.mcap"), "{e}");
        assert!(
            same_messages(&ok, &whole[..ok.len()]),
            "cut at {cut}: not a prefix"
        );
        if chunk_ends.contains(&cut) {
            assert!(
                ok.len() > last,
                "cut after a chunk at {cut}: {} messages",
                ok.len()
            );
            last = ok.len();
        }
    }
    // Cut after the last chunk: every message, then the error.
    let (ok, errors) = read_bytes(&bytes[..*chunk_ends.last().unwrap()]);
    assert_eq!(ok.len(), whole.len());
    mcap_error(&errors);
    let (ok, errors) = read_bytes(&bytes[..bytes.len() - 1]);
    assert_eq!(ok.len(), whole.len());
    mcap_error(&errors);
}

#[test]
fn a_wrong_magic_is_one_error_and_no_message() {
    let mut bytes = std::fs::read(data_file("foxglove_small.mcap")).unwrap();
    bytes[1] = b'X';
    let (ok, errors) = read_bytes(&bytes);
    assert!(ok.is_empty());
    let e = mcap_error(&errors);
    assert!(e.contains("0 message") && e.contains("magic"), "{e}");
}

#[test]
fn a_chunk_with_a_wrong_crc_is_reported_and_its_messages_kept_marked() {
    let good = std::fs::read(data_file("foxglove_small.mcap")).unwrap();
    let whole = all(&data_file("foxglove_small.mcap"));
    let chunks: Vec<(usize, usize)> = records(&good)
        .into_iter()
        .filter(|r| r.1 == 6)
        .map(|(at, _, len)| (at, len))
        .collect();
    let (second, len) = chunks[1];
    // The chunk's body: start and end times and the uncompressed size, then
    // the CRC of its records (the writer stored one), later the records.
    let crc_at = second + 9 + 24;
    assert_ne!(good[crc_at..crc_at + 4], [0; 4]);
    let mut wrong_crc = good.clone();
    wrong_crc[crc_at] ^= 0x01;
    // A pixel byte near the chunk's end (the chunks are stored uncompressed).
    let changed = second + 9 + len - 20;
    let mut wrong_byte = good.clone();
    wrong_byte[changed] ^= 0x40;
    // The first chunk holds the first two frames; the second the next ones.
    for (what, bytes) in [("stored CRC", wrong_crc), ("record byte", wrong_byte)] {
        let (ok, errors) = read_bytes(&bytes);
        // Every message is there (one with its changed byte), in order...
        assert_eq!(ok.len(), whole.len(), "{what}");
        // ...the damaged chunk's marked, the others not.
        let marked: Vec<usize> = (0..ok.len()).filter(|&k| ok[k].damaged.is_some()).collect();
        assert!(!marked.is_empty() && marked[0] == 2, "{what}: {marked:?}");
        assert!(ok[..2].iter().all(|m| m.damaged.is_none()), "{what}");
        assert!(ok.last().unwrap().damaged.is_none(), "{what}");
        let why = ok[2].damaged.as_deref().unwrap();
        assert!(
            why.contains(&format!("chunk at byte {second} fails its CRC")),
            "{why}"
        );
        // Reported as damage read past, not as the end of the file.
        assert!(
            !errors.is_empty() && errors.iter().all(|e| !e.ends_file()),
            "{what}: {errors:?}"
        );
        let e = errors[0].to_string();
        assert!(
            e.contains("fails its CRC") && e.contains("broken.mcap"),
            "{what}: {e}"
        );
    }
    // A byte of the summary (its statistics): every message, unmarked, then the error.
    let stats = records(&good).into_iter().find(|r| r.1 == 0x0b).unwrap();
    let mut wrong_summary = good.clone();
    wrong_summary[stats.0 + 9] ^= 0x01;
    let (ok, errors) = read_bytes(&wrong_summary);
    assert_eq!(ok.len(), whole.len());
    assert!(ok.iter().all(|m| m.damaged.is_none()));
    assert_eq!(errors.len(), 1, "{errors:?}");
    let e = errors[0].to_string();
    assert!(e.contains("summary section fails its CRC"), "{e}");
}

/// Replace every occurrence of `from` in `bytes` by `to`, of equal length.
fn replace_all(bytes: &mut [u8], from: &[u8], to: &[u8]) -> usize {
    assert_eq!(from.len(), to.len());
    let mut n = 0;
    let mut at = 0;
    while let Some(k) = bytes[at..].windows(from.len()).position(|w| w == from) {
        bytes[at + k..at + k + to.len()].copy_from_slice(to);
        at += k + to.len();
        n += 1;
    }
    n
}

#[test]
fn an_unknown_schema_a_foreign_encoding_and_a_bad_step_are_errors_of_their_message() {
    // rosbags stores no CRCs, so the file stays readable when its records are edited.
    let good = std::fs::read(data_file("rosbags_small.mcap")).unwrap();
    let whole = all(&data_file("rosbags_small.mcap"));

    // The compressed-image schema renamed, in the chunk and the summary.
    let mut renamed = good.clone();
    let n = replace_all(
        &mut renamed,
        b"sensor_msgs/msg/CompressedImage",
        b"sensor_msgs/msg/CompressedVideo",
    );
    assert!(n >= 2, "{n}");
    let (ok, errors) = read_bytes(&renamed);
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(ok.len(), whole.len());
    let video = ok
        .iter()
        .find(|m| m.topic == "/camera/image_raw/compressed")
        .unwrap();
    assert_eq!(
        classify(
            &video.schema_name,
            &video.schema_encoding,
            &video.message_encoding
        ),
        None
    );
    let e = decode_message(video, None).unwrap_err();
    assert!(e.contains("`sensor_msgs/msg/CompressedVideo`"), "{e}");
    for m in ok.iter().filter(|m| m.topic != video.topic) {
        decode_message(m, Some((8, 6))).unwrap();
    }

    // Every channel's message encoding `cdr` made `xyz`.
    let mut foreign = good.clone();
    assert!(replace_all(&mut foreign, b"\x03\0\0\0cdr", b"\x03\0\0\0xyz") >= 5);
    let (ok, errors) = read_bytes(&foreign);
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(ok.len(), whole.len());
    for m in &ok {
        assert_eq!(
            classify(&m.schema_name, &m.schema_encoding, &m.message_encoding),
            None
        );
        assert_eq!(
            decode_message(m, None).unwrap_err(),
            "message encoding `xyz` is not one modelsight reads (cdr, protobuf)"
        );
    }

    // The first image's width made 9 (its step stays 24 bytes, 8 rgb8 pixels):
    // in CDR, after the stamp (8 bytes) and frame_id "camera" (4 + 7, padded
    // to 12), height then width.
    let first = &whole[0];
    let at = good
        .windows(first.data.len())
        .position(|w| w == first.data.as_slice())
        .unwrap();
    let width_at = at + 4 + 24;
    assert_eq!(good[width_at..width_at + 4], 8u32.to_le_bytes());
    let mut wide = good.clone();
    wide[width_at] = 9;
    let (ok, errors) = read_bytes(&wide);
    assert!(errors.is_empty(), "{errors:?}");
    let e = decode_message(&ok[0], None).unwrap_err();
    assert!(
        e.contains("step 24 is less than a row of 9 rgb8 pixels"),
        "{e}"
    );
    let e = decode_message(&ok[0], Some((8, 6))).unwrap_err();
    assert!(e.contains("9 x 6"), "{e}");

    // The same in a Foxglove RawImage: width (field 2, fixed32) 8 made 9.
    let fox = all(&data_file("foxglove_small.mcap"));
    let mut raw = fox[0].clone();
    let n = replace_all(&mut raw.data, &pb_fixed32(2, 8), &pb_fixed32(2, 9));
    assert_eq!(n, 1);
    let e = decode_message(&raw, None).unwrap_err();
    assert!(
        e.contains("step 24 is less than a row of 9 rgb8 pixels"),
        "{e}"
    );
}

/// The log times of the messages of `file` cut at each of `cuts` that an
/// independent reading keeps (`tests/data/mcap/cut_expectation.py`: the
/// spec's records, a cut chunk decompressed as a stream by the official
/// zstandard and lz4 decompressors).
fn expected_after_cuts(file: &Path, cuts: &[usize]) -> Vec<Vec<u64>> {
    let out = common::peers::python(&["mcap"])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mcap/cut_expectation.py"))
        .arg(file)
        .args(cuts.iter().map(|c| c.to_string()))
        .output()
        .expect("python3 with `pip install mcap==1.6.0` (zstandard, lz4)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            v["log_times"]
                .as_array()
                .unwrap()
                .iter()
                .map(|t| t.as_u64().unwrap())
                .collect()
        })
        .collect()
}

#[test]
#[ignore = "needs the Python MCAP writers: scripts/test"]
fn a_log_cut_inside_a_chunk_keeps_every_message_complete_before_the_cut() {
    let dir = tempfile::tempdir().unwrap();
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("runs/hallway-demo.mcap");
    for compression in ["zstd", "lz4", "none"] {
        // The official writer, 1 MiB chunks: the 51 frames in two chunks.
        let log = dir.path().join(format!("{compression}.mcap"));
        common::hostile_log(&demo, &log, &["chunked", compression, "1048576"]);
        let bytes = std::fs::read(&log).unwrap();
        let whole = all(&log);
        assert_eq!(whole.len(), 153, "{compression}");
        let cuts: Vec<usize> = (1..60).map(|k| bytes.len() * k / 60).collect();
        let expected = expected_after_cuts(&log, &cuts);
        let mut kept_inside = 0;
        for (cut, want) in cuts.iter().zip(&expected) {
            let (ok, errors) = read_bytes(&bytes[..*cut]);
            let times: Vec<u64> = ok.iter().map(|m| m.log_time).collect();
            assert_eq!(&times, want, "{compression} cut at {cut}");
            assert!(
                same_messages(&ok, &whole[..ok.len()]),
                "{compression} cut at {cut}"
            );
            let e = errors.last().unwrap();
            assert!(e.ends_file(), "{compression} cut at {cut}: {e}");
            let text = e.to_string();
            if text.contains("cut inside the chunk") {
                assert!(text.contains("bytes of records are lost"), "{text}");
                // Messages of the cut chunk are marked: its CRC cannot be checked.
                kept_inside += ok.iter().filter(|m| m.damaged.is_some()).count();
            }
        }
        // Before, a cut inside a chunk lost the whole chunk.
        assert!(kept_inside > 100, "{compression}: {kept_inside}");
    }
}

/// Found by the `mcap_read` fuzz target: a Foxglove CompressedImage whose
/// JPEG scan names Huffman table 15. Its decoding is an error, not a panic.
#[test]
fn a_jpeg_in_a_log_naming_a_huffman_table_past_3_is_an_error_of_its_message() {
    let p = data_file("fuzz-jpeg-table-selector.mcap");
    let mut decoded = 0;
    for m in McapMessages::open(&p).unwrap() {
        let Ok(m) = m else { continue };
        decoded += 1;
        let _ = decode_message(&m, None);
    }
    assert!(decoded > 0);
}
