//! Fuzzing the bag reader and the CDR decoding of every message type (proptest): a
//! damaged bag or payload gives an error, never a panic or an abort, and what a
//! damaged bag does yield is what was recorded (a prefix of its messages, nothing
//! invented). Bounded: `PROPTEST_CASES` cases per property (default 2000). A failing
//! case is shrunk and saved to `fuzz.proptest-regressions` beside this file; commit it
//! and it runs first from then on. The inputs that crashed the tools before the
//! scanner (`acf_bag::scan`) are kept below as named regression tests.

mod common;

use acf_bag::{from_cdr, info, read_mcap_file, BagMessage};
use acf_msgs::std_types::{Clock, WrenchStamped};
use acf_msgs::*;
use common::*;
use proptest::prelude::*;
use std::path::PathBuf;
use std::sync::OnceLock;

/// A finished bag of several small chunks (zstd) holding every message type several
/// times: its file bytes, its messages, and the offsets of its top-level records.
struct Source {
    bytes: Vec<u8>,
    messages: Vec<BagMessage>,
    records: Vec<usize>,
}

fn source() -> &'static Source {
    static S: OnceLock<Source> = OnceLock::new();
    S.get_or_init(|| {
        let dir = tmp_dir("fuzz_source");
        let mut w = acf_bag::BagWriter::create_with_options(
            &dir,
            acf_bag::BagOptions {
                chunk_size: 2048,
                compression_level: 0,
            },
        )
        .unwrap();
        let mut msgs = write_all(&mut w);
        for k in 0..12u64 {
            let mut t = trim();
            t.revolution = k;
            let cdr = acf_bag::cdr_bytes(&t).unwrap();
            let at = 2_000_000_000 + k;
            w.write_cdr("/rotor/trim", at, &cdr).unwrap();
            msgs.push(("/rotor/trim".into(), at, cdr));
        }
        w.finish().unwrap();
        let file = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| p.extension().is_some_and(|x| x == "mcap"))
            .unwrap();
        let bytes = std::fs::read(file).unwrap();
        let mut records = Vec::new();
        let mut pos = 8;
        while pos + 9 <= bytes.len() - 8 {
            records.push(pos);
            let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap());
            pos += 9 + len as usize;
        }
        assert_eq!(read_mcap_file_bytes(&bytes).unwrap(), msgs);
        assert!(records.len() > 10, "{} records", records.len());
        Source {
            bytes,
            messages: msgs,
            records,
        }
    })
}

/// Reads `bytes` as the one file of a bag directory, through `read_mcap_file` and
/// `info`, which must agree.
fn read_mcap_file_bytes(bytes: &[u8]) -> Result<Vec<BagMessage>, String> {
    let dir: PathBuf = tmp_dir(&format!("fuzz_{:?}", std::thread::current().id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("x_0.mcap");
    std::fs::write(&path, bytes).unwrap();
    let got = read_mcap_file(&path).map_err(|e| e.to_string());
    let summary = info(&dir).map_err(|e| e.to_string());
    match (&got, &summary) {
        (Ok(m), Ok(i)) => assert_eq!(m.len() as u64, i.messages),
        (Err(a), Err(b)) => assert_eq!(a, b),
        _ => panic!("read {got:?} but info {summary:?}"),
    }
    got
}

/// One way of damaging a file.
#[derive(Clone, Debug)]
enum Damage {
    /// Flip one bit (a fraction of the file length, a bit).
    Flip(f64, u8),
    /// Zero a block of this many bytes.
    Zero(f64, usize),
    /// Keep only this fraction of the file.
    Cut(f64),
    /// Overwrite 8 bytes with these.
    Overwrite(f64, u64),
    /// Set the length of top-level record k (modulo their number) to this.
    Length(usize, u64),
    /// Set the u64 at this byte of top-level record k's body (a chunk's
    /// uncompressed_size is at 16, its records length after the compression name).
    Field(usize, usize, u64),
}

fn damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        (0.0..1.0, 0u8..8).prop_map(|(f, b)| Damage::Flip(f, b)),
        (0.0..1.0, 1usize..5000).prop_map(|(f, n)| Damage::Zero(f, n)),
        (0.0..1.0).prop_map(Damage::Cut),
        (0.0..1.0, any::<u64>()).prop_map(|(f, v)| Damage::Overwrite(f, v)),
        (any::<usize>(), any::<u64>()).prop_map(|(k, v)| Damage::Length(k, v)),
        (any::<usize>(), 0usize..40, any::<u64>()).prop_map(|(k, o, v)| Damage::Field(k, o, v)),
    ]
}

fn apply(d: &Damage, src: &Source) -> Vec<u8> {
    let mut b = src.bytes.clone();
    let at = |f: f64, room: usize| ((f * b.len() as f64) as usize).min(b.len() - room);
    match *d {
        Damage::Flip(f, bit) => {
            let p = at(f, 1);
            b[p] ^= 1 << bit;
        }
        Damage::Zero(f, n) => {
            let p = at(f, 1);
            let e = (p + n).min(b.len());
            b[p..e].fill(0);
        }
        Damage::Cut(f) => b.truncate(at(f, 0)),
        Damage::Overwrite(f, v) => {
            let p = at(f, 8);
            b[p..p + 8].copy_from_slice(&v.to_le_bytes());
        }
        Damage::Length(k, v) => {
            let p = src.records[k % src.records.len()];
            b[p + 1..p + 9].copy_from_slice(&v.to_le_bytes());
        }
        Damage::Field(k, o, v) => {
            let p = src.records[k % src.records.len()] + 9 + o;
            if p + 8 <= b.len() {
                b[p..p + 8].copy_from_slice(&v.to_le_bytes());
            }
        }
    }
    b
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(2000),
        ..ProptestConfig::default()
    })]

    /// A damaged bag is read as an error or as a prefix of what was recorded.
    #[test]
    fn a_damaged_bag_is_an_error_or_a_prefix(d in damage()) {
        let src = source();
        let bytes = apply(&d, src);
        if let Ok(got) = read_mcap_file_bytes(&bytes) {
            prop_assert!(got.len() <= src.messages.len());
            prop_assert_eq!(&got[..], &src.messages[..got.len()]);
        }
    }

    /// Random bytes and damaged payloads decode to an error or a value, for every
    /// message type, without panicking or allocating what the length fields claim.
    #[test]
    fn cdr_decoding_never_panics(raw in proptest::collection::vec(any::<u8>(), 0..600),
                                 k in any::<usize>(), flip in any::<usize>(), v in any::<u32>()) {
        let src = source();
        let mut valid = src.messages[k % src.messages.len()].2.clone();
        let p = flip % valid.len();
        valid[p] ^= 0x40;
        let q = (flip / 7) % valid.len().saturating_sub(4).max(1);
        let mut long = src.messages[k % src.messages.len()].2.clone();
        if q + 4 <= long.len() {
            long[q..q + 4].copy_from_slice(&v.to_le_bytes());
        }
        for payload in [&raw, &valid, &long] {
            let _ = from_cdr::<RevolutionSamples>(payload);
            let _ = from_cdr::<HubHarmonics>(payload);
            let _ = from_cdr::<FlapCommand>(payload);
            let _ = from_cdr::<TrimState>(payload);
            let _ = from_cdr::<ControllerStatus>(payload);
            let _ = from_cdr::<RotorState>(payload);
            let _ = from_cdr::<WrenchStamped>(payload);
            let _ = from_cdr::<Clock>(payload);
            let _ = from_cdr::<acf_bag::Log>(payload);
        }
    }
}

/// Byte offset of the first chunk record and of its uncompressed_size field.
fn first_chunk(src: &Source) -> usize {
    *src.records.iter().find(|&&p| src.bytes[p] == 0x06).unwrap()
}

/// Regression: the flipped bit that made `acf bag info` abort with "memory allocation
/// of 4810003271925061687 bytes failed" (a chunk's uncompressed_size).
#[test]
fn an_exabyte_chunk_size_is_an_error_naming_the_offset() {
    let src = source();
    let mut b = src.bytes.clone();
    let p = first_chunk(src);
    b[p + 9 + 16..p + 9 + 24].copy_from_slice(&4810003271925061687u64.to_le_bytes());
    let e = read_mcap_file_bytes(&b).unwrap_err();
    assert!(e.contains(&format!("at byte {p}")), "{e}");
    assert!(e.contains("4810003271925061687 uncompressed bytes"), "{e}");
    fault_case(
        "bags corrupted",
        "a chunk asking for 4.8e18 bytes (once an abort): an error naming the offset",
        &[("bags_tried", 1), ("bags_handled", 1)],
    );
}

/// Regression: a zeroed 4 KiB block panicked with "capacity overflow".
#[test]
fn a_zeroed_block_is_an_error_not_a_panic() {
    let src = source();
    let mut tried = 0;
    for start in (8..src.bytes.len().saturating_sub(4096)).step_by(509) {
        tried += 1;
        let mut b = src.bytes.clone();
        b[start..start + 4096].fill(0);
        if let Ok(got) = read_mcap_file_bytes(&b) {
            assert_eq!(&got[..], &src.messages[..got.len()], "zeroed at {start}");
        }
    }
    fault_case(
        "bags corrupted",
        "a zeroed 4 KiB block at every 509th byte (once a panic): an error, or a prefix of what was recorded",
        &[("bags_tried", tried), ("bags_handled", tried)],
    );
}

/// Regression: a flipped bit inside a chunk's compressed records was played back with
/// exit 0 (chunk CRCs unchecked); now every such flip is caught.
#[test]
fn every_bit_flip_inside_a_chunk_is_caught() {
    let src = source();
    let p = first_chunk(src);
    let len = u64::from_le_bytes(src.bytes[p + 1..p + 9].try_into().unwrap()) as usize;
    // The compressed records are the chunk's last bytes.
    let records_len = 200.min(len / 2);
    for at in p + 9 + len - records_len..p + 9 + len {
        let mut b = src.bytes.clone();
        b[at] ^= 0x10;
        let e = read_mcap_file_bytes(&b).unwrap_err();
        assert!(e.contains(&format!("at byte {p}")), "flip at {at}: {e}");
    }
    fault_case(
        "bags corrupted",
        "every bit flip in a chunk's last 200 compressed bytes (once played with exit 0): caught by its CRC",
        &[("bags_tried", records_len as u64), ("bags_handled", records_len as u64)],
    );
}

/// Regression: a file that is not MCAP was reported as an empty bag.
#[test]
fn a_random_file_is_not_an_mcap_file() {
    let e = read_mcap_file_bytes(b"PK\x03\x04 this is a zip, not a bag").unwrap_err();
    assert!(e.contains("not an MCAP file"), "{e}");
    fault_case(
        "bags corrupted",
        "a zip file (once an empty bag): not an MCAP file",
        &[("bags_tried", 1), ("bags_handled", 1)],
    );
}
