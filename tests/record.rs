//! Reading recorded runs: MCAP files written by the official Python writers
//! (`tests/data/mcap/make_fixtures.py`, mcap 1.6.0 and mcap-ros2-support
//! 0.6.0), and hostile files and payloads.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::{Path, PathBuf};

use modelsight::record::ros2::{self, Decoded};
use modelsight::record::{McapMessages, RawMessage};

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
/// allocation fails and the process aborts. Recorded runs (issue 8) must
/// bound it, by checking records' inner lengths before the parser sees
/// them or by a fixed `mcap`; until then this test is ignored.
#[test]
#[ignore = "mcap 0.26 reserves a record's inner string length unchecked (issue 8)"]
fn an_inner_length_beyond_its_record_is_refused_without_allocating_it() {
    let p =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mcap/hostile-string-length.mcap");
    let (out, largest) = largest_allocation(|| McapMessages::open(&p).unwrap().collect::<Vec<_>>());
    assert!(out.iter().any(|m| m.is_err()));
    assert!(largest < 64 << 20, "an allocation of {largest} bytes");
}
