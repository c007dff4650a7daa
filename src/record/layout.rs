//! The layouts of MCAP records (<https://mcap.dev/spec>), checked against
//! the bytes a record has before any parser sees it.
//!
//! The `mcap` crate (0.26) parses strings, byte arrays and maps with
//! binrw, which reserves a field's claimed length before reading it: a
//! 53-byte Header record whose profile string claims 2.85 GB makes it
//! reserve 2.85 GB, and a process under a memory limit aborts. Here every
//! length inside a record (strings, byte arrays, maps, arrays of index
//! entries) is compared with the bytes left in the record first, and every
//! map's entries must fill it exactly; only a record that passes is handed
//! to `mcap::parse_record`. So no input makes the reader reserve more than
//! the input holds.

use mcap::records::op;

/// A record's fields read in order from its bytes; each read fails, in
/// words, when the record has fewer bytes left than the field needs.
pub(crate) struct Fields<'a> {
    bytes: &'a [u8],
    pos: usize,
    /// The record's kind, for messages.
    what: &'static str,
}

impl<'a> Fields<'a> {
    pub(crate) fn new(bytes: &'a [u8], what: &'static str) -> Fields<'a> {
        Fields {
            bytes,
            pos: 0,
            what,
        }
    }

    fn left(&self) -> usize {
        self.bytes.len() - self.pos
    }

    fn take(&mut self, n: u64, field: &str) -> Result<&'a [u8], String> {
        if n > self.left() as u64 {
            return Err(format!(
                "the {} record's {field} needs {n} bytes, and only {} are left in it",
                self.what,
                self.left()
            ));
        }
        let n = n as usize;
        let out = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(out)
    }

    pub(crate) fn u8(&mut self, field: &str) -> Result<u8, String> {
        Ok(self.take(1, field)?[0])
    }

    pub(crate) fn u16(&mut self, field: &str) -> Result<u16, String> {
        let b = self.take(2, field)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }

    pub(crate) fn u32(&mut self, field: &str) -> Result<u32, String> {
        let b = self.take(4, field)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    pub(crate) fn u64(&mut self, field: &str) -> Result<u64, String> {
        let b = self.take(8, field)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }

    /// A string: a `u32` length, then that many bytes of UTF-8.
    pub(crate) fn string(&mut self, field: &str) -> Result<&'a str, String> {
        let n = self.u32(field)?;
        let b = self.take(n as u64, field)?;
        std::str::from_utf8(b)
            .map_err(|_| format!("the {} record's {field} is not UTF-8", self.what))
    }

    /// Bytes with a `u32` length.
    pub(crate) fn bytes_u32(&mut self, field: &str) -> Result<&'a [u8], String> {
        let n = self.u32(field)?;
        self.take(n as u64, field)
    }

    /// Bytes with a `u64` length.
    pub(crate) fn bytes_u64(&mut self, field: &str) -> Result<&'a [u8], String> {
        let n = self.u64(field)?;
        self.take(n, field)
    }

    /// A map or array: a `u32` length in bytes, then entries that fill it
    /// exactly, each checked by `entry` within the map's own bytes.
    fn entries(
        &mut self,
        field: &str,
        mut entry: impl FnMut(&mut Fields<'a>) -> Result<(), String>,
    ) -> Result<(), String> {
        let what = self.what;
        let inner = self.bytes_u32(field)?;
        let mut f = Fields::new(inner, what);
        while f.left() > 0 {
            entry(&mut f).map_err(|_| {
                format!("the {what} record's {field} has an entry that overruns it")
            })?;
        }
        Ok(())
    }

    /// A map of strings to strings.
    pub(crate) fn string_map(&mut self, field: &str) -> Result<(), String> {
        self.entries(field, |f| {
            f.string("key")?;
            f.string("value").map(|_| ())
        })
    }

    /// A map or array of fixed-size entries (`entry_bytes` each).
    pub(crate) fn fixed_entries(&mut self, field: &str, entry_bytes: u64) -> Result<(), String> {
        self.entries(field, |f| f.take(entry_bytes, field).map(|_| ()))
    }

    /// The bytes after the fields read.
    pub(crate) fn rest(&mut self) -> &'a [u8] {
        let out = &self.bytes[self.pos..];
        self.pos = self.bytes.len();
        out
    }
}

/// The name of a record kind, for messages.
pub(crate) fn name(opcode: u8) -> &'static str {
    match opcode {
        op::HEADER => "Header",
        op::FOOTER => "Footer",
        op::SCHEMA => "Schema",
        op::CHANNEL => "Channel",
        op::MESSAGE => "Message",
        op::CHUNK => "Chunk",
        op::MESSAGE_INDEX => "Message Index",
        op::CHUNK_INDEX => "Chunk Index",
        op::ATTACHMENT => "Attachment",
        op::ATTACHMENT_INDEX => "Attachment Index",
        op::STATISTICS => "Statistics",
        op::METADATA => "Metadata",
        op::METADATA_INDEX => "Metadata Index",
        op::SUMMARY_OFFSET => "Summary Offset",
        op::DATA_END => "Data End",
        _ => "unknown",
    }
}

/// Check that every field of the record `opcode` fits in `body`, as the
/// spec lays it out; `Err` says which field does not. Records of unknown
/// kinds (opcodes the spec reserves, or extensions) pass: they are skipped.
pub(crate) fn check(opcode: u8, body: &[u8]) -> Result<(), String> {
    let mut f = Fields::new(body, name(opcode));
    match opcode {
        op::HEADER => {
            f.string("profile")?;
            f.string("library")?;
        }
        op::FOOTER => {
            f.u64("summary_start")?;
            f.u64("summary_offset_start")?;
            f.u32("summary_crc")?;
        }
        op::SCHEMA => {
            f.u16("id")?;
            f.string("name")?;
            f.string("encoding")?;
            f.bytes_u32("data")?;
        }
        op::CHANNEL => {
            f.u16("id")?;
            f.u16("schema_id")?;
            f.string("topic")?;
            f.string("message_encoding")?;
            f.string_map("metadata")?;
        }
        op::MESSAGE => {
            f.u16("channel_id")?;
            f.u32("sequence")?;
            f.u64("log_time")?;
            f.u64("publish_time")?;
        }
        op::CHUNK => {
            f.u64("message_start_time")?;
            f.u64("message_end_time")?;
            f.u64("uncompressed_size")?;
            f.u32("uncompressed_crc")?;
            f.string("compression")?;
            f.bytes_u64("records")?;
        }
        op::MESSAGE_INDEX => {
            f.u16("channel_id")?;
            f.fixed_entries("records", 16)?;
        }
        op::CHUNK_INDEX => {
            f.u64("message_start_time")?;
            f.u64("message_end_time")?;
            f.u64("chunk_start_offset")?;
            f.u64("chunk_length")?;
            f.fixed_entries("message_index_offsets", 10)?;
            f.u64("message_index_length")?;
            f.string("compression")?;
            f.u64("compressed_size")?;
            f.u64("uncompressed_size")?;
        }
        op::ATTACHMENT => {
            f.u64("log_time")?;
            f.u64("create_time")?;
            f.string("name")?;
            f.string("media_type")?;
            f.bytes_u64("data")?;
            f.u32("crc")?;
        }
        op::ATTACHMENT_INDEX => {
            f.u64("offset")?;
            f.u64("length")?;
            f.u64("log_time")?;
            f.u64("create_time")?;
            f.u64("data_size")?;
            f.string("name")?;
            f.string("media_type")?;
        }
        op::STATISTICS => {
            f.u64("message_count")?;
            f.u16("schema_count")?;
            f.u32("channel_count")?;
            f.u32("attachment_count")?;
            f.u32("metadata_count")?;
            f.u32("chunk_count")?;
            f.u64("message_start_time")?;
            f.u64("message_end_time")?;
            f.fixed_entries("channel_message_counts", 10)?;
        }
        op::METADATA => {
            f.string("name")?;
            f.string_map("metadata")?;
        }
        op::METADATA_INDEX => {
            f.u64("offset")?;
            f.u64("length")?;
            f.string("name")?;
        }
        op::SUMMARY_OFFSET => {
            f.u8("group_opcode")?;
            f.u64("group_start")?;
            f.u64("group_length")?;
        }
        op::DATA_END => {
            f.u32("data_section_crc")?;
        }
        _ => {}
    }
    Ok(())
}

/// `mcap::parse_record` on a record that passed [`check`].
pub(crate) fn parse(opcode: u8, body: &[u8]) -> Result<mcap::records::Record<'_>, String> {
    check(opcode, body)?;
    mcap::parse_record(opcode, body)
        .map_err(|e| format!("the {} record is not valid: {e}", name(opcode)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn string(s: &str) -> Vec<u8> {
        let mut b = (s.len() as u32).to_le_bytes().to_vec();
        b.extend_from_slice(s.as_bytes());
        b
    }

    #[test]
    fn a_length_beyond_the_record_is_refused_by_field() {
        // A Header whose profile claims 2.85 GB (the fuzzer's find).
        let mut h = 2_850_000_000u32.to_le_bytes().to_vec();
        h.extend_from_slice(b"ros2");
        let e = check(op::HEADER, &h).unwrap_err();
        assert!(
            e.contains("Header record's profile needs 2850000000 bytes"),
            "{e}"
        );
        // A Channel whose metadata map claims more than is left.
        let mut c = vec![1, 0, 1, 0];
        c.extend(string("/t"));
        c.extend(string("cdr"));
        c.extend_from_slice(&100u32.to_le_bytes());
        c.extend(string("k"));
        let e = check(op::CHANNEL, &c).unwrap_err();
        assert!(e.contains("metadata"), "{e}");
        // A map entry that runs past the map's own length.
        let mut m = string("meta");
        let mut entries = string("key");
        entries.extend_from_slice(&50u32.to_le_bytes());
        entries.extend_from_slice(b"v");
        m.extend_from_slice(&(entries.len() as u32).to_le_bytes());
        m.extend(entries);
        m.extend_from_slice(&[0; 64]);
        let e = check(op::METADATA, &m).unwrap_err();
        assert!(e.contains("entry that overruns"), "{e}");
        // Index entries must fill their array exactly.
        let mut mi = vec![3, 0];
        mi.extend_from_slice(&17u32.to_le_bytes());
        mi.extend_from_slice(&[0; 17]);
        assert!(check(op::MESSAGE_INDEX, &mi).is_err());
    }

    #[test]
    fn well_formed_records_parse() {
        let mut h = string("ros2");
        h.extend(string("writer"));
        assert!(matches!(
            parse(op::HEADER, &h),
            Ok(mcap::records::Record::Header(_))
        ));
        let mut s = vec![7, 0];
        s.extend(string("pkg/msg/T"));
        s.extend(string("ros2msg"));
        s.extend(string("int32 x"));
        match parse(op::SCHEMA, &s).unwrap() {
            mcap::records::Record::Schema { header, data } => {
                assert_eq!((header.id, header.name.as_str()), (7, "pkg/msg/T"));
                assert_eq!(&data[..], b"int32 x");
            }
            other => panic!("{other:?}"),
        }
        // Unknown kinds pass (they are skipped).
        assert!(check(0x90, &[1, 2, 3]).is_ok());
    }
}
