//! Whether a JPEG is whole, and decoding it strictly.
//!
//! A JPEG decoder meant for browsers shows what it can of a damaged file:
//! the `image` crate's (zune-jpeg, lenient) fills the rows of a file cut
//! short with grey and returns it as if nothing had happened, and stops
//! at a corrupt Huffman code the same way. For a robot that is a wrong
//! answer ("no obstacle" on a half-received frame), so a frame is used
//! only when it is whole:
//!
//! - [`check_structure`] walks the file's markers: every segment's length
//!   within the file, each scan's entropy-coded data ended by a marker,
//!   restart markers in sequence, and the end-of-image marker present. A
//!   file cut at any byte fails here (nothing in the entropy-coded data
//!   can look like the end-of-image marker: a 0xFF there is always
//!   followed by a stuffed zero or a restart marker).
//! - For baseline JPEGs (sequential Huffman, what cameras and most
//!   encoders write) the walk also reads every block's Huffman codes, as
//!   libjpeg does, and refuses a scan whose data ends before its last
//!   block ("premature end of data segment"), holds an invalid code, or
//!   goes on past its last block ("extraneous bytes before marker"): a
//!   piece missing from the middle of a file mostly shows so (Huffman
//!   codes resynchronise, so a few missing bytes in a smooth region can
//!   still add up to the right number of blocks).
//! - `decode` then decodes in zune-jpeg's strict mode, which refuses
//!   what it notices (in progressive files too) instead of filling in.
//!
//! Corruption that still reads as valid codes (a flipped bit inside a
//! block's coefficients) cannot be told from a real image: JPEG carries
//! no checksum. In a log, the chunk's CRC catches it (`crate::record`).

use zune_core::bytestream::ZCursor;
use zune_core::colorspace::ColorSpace;
use zune_core::options::DecoderOptions;

/// Why a JPEG is not used.
#[derive(Debug)]
pub(crate) enum JpegError {
    /// Cut short or damaged: the words say where and how.
    Incomplete(String),
    /// Larger than the limits allow.
    TooLarge,
}

/// Whether `bytes` start as a JPEG does (start-of-image, then a marker).
pub(crate) fn is_jpeg(bytes: &[u8]) -> bool {
    bytes.starts_with(&[0xFF, 0xD8, 0xFF])
}

/// The name of a marker, for messages.
fn marker_name(m: u8) -> String {
    match m {
        0xC0..=0xC3 | 0xC5..=0xC7 | 0xC9..=0xCB | 0xCD..=0xCF => "frame header (SOF)".into(),
        0xC4 => "Huffman table (DHT)".into(),
        0xDA => "scan header (SOS)".into(),
        0xDB => "quantization table (DQT)".into(),
        0xDD => "restart interval (DRI)".into(),
        0xE0..=0xEF => format!("APP{} segment", m - 0xE0),
        0xFE => "comment (COM)".into(),
        _ => format!("segment 0xFF{m:02X}"),
    }
}

/// Walk the markers of a JPEG from its start-of-image to its end-of-image
/// marker; `Err` says where the file is cut or broken. Bytes after the
/// end-of-image marker are allowed (some cameras append data).
pub fn check_structure(bytes: &[u8]) -> Result<(), String> {
    let n = bytes.len();
    if !is_jpeg(bytes) {
        return Err("it does not start with a JPEG start-of-image marker".into());
    }
    let mut pos = 2;
    let mut frame = false;
    let mut scans = 0u32;
    let mut walk = ScanWalk::default();
    loop {
        // A marker: 0xFF, any number of 0xFF fill bytes, then its code.
        if pos >= n {
            return Err(cut_message(n, scans));
        }
        if bytes[pos] != 0xFF {
            return Err(format!(
                "byte {pos} is 0x{:02X} where a marker should start (damaged?)",
                bytes[pos]
            ));
        }
        while pos < n && bytes[pos] == 0xFF {
            pos += 1;
        }
        if pos >= n {
            return Err(cut_message(n, scans));
        }
        let m = bytes[pos];
        pos += 1;
        match m {
            0xD9 => {
                if !frame || scans == 0 {
                    return Err(format!(
                        "it ends (end-of-image marker at byte {}) before any image data",
                        pos - 2
                    ));
                }
                return Ok(());
            }
            0xD8 => {
                return Err(format!(
                    "a second start-of-image marker at byte {}",
                    pos - 2
                ));
            }
            0x01 => continue,
            0x00 | 0xD0..=0xD7 => {
                return Err(format!(
                    "marker 0xFF{m:02X} at byte {} outside the image data (damaged?)",
                    pos - 2
                ));
            }
            _ => {}
        }
        // A segment with a length (which counts its own two bytes).
        if pos + 2 > n {
            return Err(format!(
                "it is cut inside the {} at byte {}: the file is {n} bytes",
                marker_name(m),
                pos - 2
            ));
        }
        let len = u16::from_be_bytes([bytes[pos], bytes[pos + 1]]) as usize;
        if len < 2 {
            return Err(format!(
                "the {} at byte {} has length {len} (damaged)",
                marker_name(m),
                pos - 2
            ));
        }
        if pos + len > n {
            return Err(format!(
                "it is cut inside the {} at byte {} ({len} bytes long): the file is {n} bytes",
                marker_name(m),
                pos - 2
            ));
        }
        let segment = &bytes[pos + 2..pos + len];
        let at = pos - 2;
        pos += len;
        if matches!(m, 0xC0..=0xC3 | 0xC5..=0xC7 | 0xC9..=0xCB | 0xCD..=0xCF) {
            frame = true;
        }
        walk.segment(m, segment, at)?;
        if m == 0xDA {
            if !frame {
                return Err(format!("a scan at byte {at} comes before the frame header"));
            }
            scans += 1;
            let end = skip_entropy_coded(bytes, pos, scans)?;
            walk.scan(&bytes[pos..end], pos, scans)?;
            pos = end;
        }
    }
}

/// A baseline frame header: width, height and (id, h, v) sampling per component.
type Frame = (usize, usize, Vec<(u8, usize, usize)>);

/// What the walk knows of a baseline (sequential Huffman) JPEG, to check
/// that each scan's data holds exactly its blocks: the frame's components
/// and the Huffman tables and restart interval in force. Other kinds
/// (progressive, arithmetic, lossless) are left to the decoder's checks.
#[derive(Default)]
struct ScanWalk {
    /// Set by SOF0 or SOF1.
    frame: Option<Frame>,
    /// DC tables (class 0) then AC tables (class 1), ids 0 to 3.
    tables: [Option<Huffman>; 8],
    restart_interval: usize,
    /// The components of the scan being read: (h, v, dc table, ac table).
    scan: Vec<(usize, usize, usize, usize)>,
}

impl ScanWalk {
    /// Learn from a segment (`data` after its length), at byte `at`.
    fn segment(&mut self, m: u8, data: &[u8], at: usize) -> Result<(), String> {
        let short = || format!("the {} at byte {at} is too short (damaged)", marker_name(m));
        match m {
            0xC0 | 0xC1 => {
                if data.len() < 6 {
                    return Err(short());
                }
                let height = u16::from_be_bytes([data[1], data[2]]) as usize;
                let width = u16::from_be_bytes([data[3], data[4]]) as usize;
                let n = data[5] as usize;
                if data.len() < 6 + 3 * n {
                    return Err(short());
                }
                let comps = (0..n)
                    .map(|k| {
                        let c = &data[6 + 3 * k..9 + 3 * k];
                        (c[0], (c[1] >> 4) as usize, (c[1] & 15) as usize)
                    })
                    .collect::<Vec<_>>();
                let sampled = comps
                    .iter()
                    .all(|&(_, h, v)| (1..=4).contains(&h) && (1..=4).contains(&v));
                // A height of 0 is given later (DNL): not walked.
                self.frame =
                    (height > 0 && width > 0 && n > 0 && sampled).then_some((width, height, comps));
            }
            0xC2 | 0xC3 | 0xC5..=0xC7 | 0xC9..=0xCB | 0xCD..=0xCF => self.frame = None,
            0xC4 => {
                let mut rest = data;
                while !rest.is_empty() {
                    if rest.len() < 17 {
                        return Err(short());
                    }
                    let (class, id) = ((rest[0] >> 4) as usize, (rest[0] & 15) as usize);
                    let counts: [u8; 16] = rest[1..17].try_into().unwrap_or([0; 16]);
                    let total: usize = counts.iter().map(|&c| c as usize).sum();
                    if rest.len() < 17 + total || class > 1 || id > 3 {
                        return Err(format!(
                            "the Huffman table at byte {at} is damaged (class {class}, id {id}, {total} codes)"
                        ));
                    }
                    self.tables[class * 4 + id] =
                        Some(Huffman::new(&counts, &rest[17..17 + total]));
                    rest = &rest[17 + total..];
                }
            }
            0xDD => {
                if data.len() < 2 {
                    return Err(short());
                }
                self.restart_interval = u16::from_be_bytes([data[0], data[1]]) as usize;
            }
            0xDA => {
                self.scan.clear();
                let Some((_, _, comps)) = &self.frame else {
                    return Ok(());
                };
                let n = *data.first().ok_or_else(short)? as usize;
                if data.len() < 1 + 2 * n + 3 {
                    return Err(short());
                }
                for k in 0..n {
                    let (id, t) = (data[1 + 2 * k], data[2 + 2 * k]);
                    let Some(&(_, h, v)) = comps.iter().find(|c| c.0 == id) else {
                        return Err(format!(
                            "the scan at byte {at} names component {id}, which the frame does not have"
                        ));
                    };
                    let (dc, ac) = ((t >> 4) as usize, (t & 15) as usize);
                    if dc > 3 || ac > 3 {
                        return Err(format!(
                            "the scan at byte {at} names Huffman tables {dc} and {ac} (0 to 3 exist): it is damaged"
                        ));
                    }
                    self.scan.push((h, v, dc, 4 + ac));
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// Check that `data` (a scan's entropy-coded bytes, restart markers
    /// included, starting at byte `at`) holds every block of the scan and
    /// nothing more, as libjpeg checks ("premature end of data segment",
    /// "extraneous bytes before marker").
    fn scan(&self, data: &[u8], at: usize, number: u32) -> Result<(), String> {
        let Some((width, height, comps)) = &self.frame else {
            return Ok(());
        };
        if self.scan.is_empty() {
            return Ok(());
        }
        let tables: Option<Vec<(&Huffman, &Huffman)>> = self
            .scan
            .iter()
            .map(|&(_, _, dc, ac)| {
                Some((
                    self.tables.get(dc)?.as_ref()?,
                    self.tables.get(ac)?.as_ref()?,
                ))
            })
            .collect();
        let Some(tables) = tables else {
            return Err(format!(
                "scan {number} uses a Huffman table the file does not define"
            ));
        };
        let hmax = comps.iter().map(|c| c.1).max().unwrap_or(1);
        let vmax = comps.iter().map(|c| c.2).max().unwrap_or(1);
        // Blocks per MCU by component, and the MCUs of the scan.
        let (per_mcu, mcus): (Vec<usize>, usize) = if self.scan.len() == 1 {
            let (h, v, _, _) = self.scan[0];
            let bw = (width * h).div_ceil(hmax).div_ceil(8);
            let bh = (height * v).div_ceil(vmax).div_ceil(8);
            (vec![1], bw * bh)
        } else {
            (
                self.scan.iter().map(|&(h, v, _, _)| h * v).collect(),
                width.div_ceil(8 * hmax) * height.div_ceil(8 * vmax),
            )
        };
        let interval = if self.restart_interval == 0 {
            mcus
        } else {
            self.restart_interval
        };
        let mut bits = Bits::new(data);
        let mut done = 0usize;
        while done < mcus {
            let these = interval.min(mcus - done);
            for mcu in done..done + these {
                for (k, &(dc, ac)) in tables.iter().enumerate() {
                    for _ in 0..per_mcu[k] {
                        block(&mut bits, dc, ac).map_err(|why| {
                            format!(
                                "the image data of scan {number} (from byte {at}) {why} in block row {} of {}: the data is cut short or damaged",
                                mcu / width.div_ceil(8 * hmax).max(1) + 1,
                                mcus.div_ceil(width.div_ceil(8 * hmax).max(1)),
                            )
                        })?;
                    }
                }
            }
            done += these;
            // Each interval ends on a byte; a restart marker follows all but the last.
            let extra = bits.finish_segment();
            if extra > 0 {
                return Err(format!(
                    "the image data of scan {number} (from byte {at}) has {extra} extraneous byte(s) after its blocks: image data is missing or damaged"
                ));
            }
            if done < mcus && !bits.restart() {
                return Err(format!(
                    "the image data of scan {number} (from byte {at}) has no restart marker after {done} of {mcus} blocks: it is damaged"
                ));
            }
        }
        Ok(())
    }
}

/// One block's Huffman codes: the DC difference, then the AC run-lengths
/// up to the end-of-block code or the 63rd coefficient.
fn block(bits: &mut Bits, dc: &Huffman, ac: &Huffman) -> Result<(), &'static str> {
    let s = dc.decode(bits)?;
    if s > 16 {
        return Err("has a DC code out of range");
    }
    bits.skip(s as u32)?;
    let mut k = 1;
    while k < 64 {
        let rs = ac.decode(bits)?;
        let (r, s) = ((rs >> 4) as usize, (rs & 15) as u32);
        if s == 0 {
            if r == 15 {
                k += 16;
                continue;
            }
            break;
        }
        k += r;
        if k > 63 {
            return Err("has a coefficient past the 64th");
        }
        bits.skip(s)?;
        k += 1;
    }
    if k > 64 {
        return Err("has a zero run past the 64th coefficient");
    }
    Ok(())
}

/// Bits a Huffman table's lookup covers: codes up to this long decode
/// in one step (most do), longer ones bit by bit.
const LOOKUP_BITS: u32 = 9;

/// A canonical Huffman table (JPEG's DHT): for each code length, the
/// range of its codes and where its values start, and a lookup of the
/// short codes.
struct Huffman {
    /// Per length 1..=16: (first code, last code + 1, index of its first value).
    lengths: [(u32, u32, usize); 17],
    values: Vec<u8>,
    /// By the next [`LOOKUP_BITS`] bits: (code length, value); length 0
    /// for a longer code (or none).
    lookup: Vec<(u8, u8)>,
}

impl Huffman {
    fn new(counts: &[u8; 16], values: &[u8]) -> Huffman {
        let mut lengths = [(0u32, 0u32, 0usize); 17];
        let mut lookup = vec![(0u8, 0u8); 1 << LOOKUP_BITS];
        let (mut code, mut index) = (0u32, 0usize);
        for len in 1..=16u32 {
            let n = counts[len as usize - 1] as u32;
            lengths[len as usize] = (code, code + n, index);
            if len <= LOOKUP_BITS {
                for k in 0..n {
                    let Some(&v) = values.get(index + k as usize) else {
                        break;
                    };
                    // Every continuation of this code in the lookup's width.
                    let c = code + k;
                    if c >= 1 << len {
                        break; // an over-full table: left to the slow path's errors
                    }
                    let shift = LOOKUP_BITS - len;
                    for tail in 0..1u32 << shift {
                        lookup[((c << shift) | tail) as usize] = (len as u8, v);
                    }
                }
            }
            index += n as usize;
            code = (code + n) << 1;
        }
        Huffman {
            lengths,
            values: values.to_vec(),
            lookup,
        }
    }

    fn decode(&self, bits: &mut Bits) -> Result<u8, &'static str> {
        bits.fill();
        let (len, v) = self.lookup[bits.peek(LOOKUP_BITS) as usize];
        if len > 0 && len as u32 <= bits.count {
            bits.count -= len as u32;
            return Ok(v);
        }
        for len in 1..=16u32 {
            if len > bits.count {
                return Err("ends early");
            }
            let code = bits.peek(len);
            let (first, end, index) = self.lengths[len as usize];
            if code < end && code >= first {
                bits.count -= len;
                return self
                    .values
                    .get(index + (code - first) as usize)
                    .copied()
                    .ok_or("has a Huffman code beyond its table");
            }
        }
        Err("has an invalid Huffman code")
    }
}

/// Entropy-coded bits, most significant first, stuffed zeros removed;
/// a restart marker ends a segment.
struct Bits<'a> {
    data: &'a [u8],
    pos: usize,
    /// Bits not yet used, in the low `count` bits.
    buffer: u64,
    count: u32,
    /// A marker was reached: no more bytes in this segment.
    at_marker: bool,
}

impl<'a> Bits<'a> {
    fn new(data: &'a [u8]) -> Bits<'a> {
        Bits {
            data,
            pos: 0,
            buffer: 0,
            count: 0,
            at_marker: false,
        }
    }

    /// Fill the buffer with whole bytes while there are any in the segment.
    fn fill(&mut self) {
        // Four bytes at a time while none of them is 0xFF (most of the data).
        while self.count <= 32 && !self.at_marker && self.pos + 4 <= self.data.len() {
            let b = &self.data[self.pos..self.pos + 4];
            let w = u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
            // A zero byte of !w is a 0xFF byte of w.
            let x = !w;
            if x.wrapping_sub(0x0101_0101) & !x & 0x8080_8080 != 0 {
                break;
            }
            self.buffer = (self.buffer << 32) | w as u64;
            self.count += 32;
            self.pos += 4;
        }
        while self.count <= 56 && !self.at_marker && self.pos < self.data.len() {
            let b = self.data[self.pos];
            if b == 0xFF {
                match self.data.get(self.pos + 1) {
                    Some(0x00) => self.pos += 2,
                    _ => {
                        self.at_marker = true;
                        break;
                    }
                }
            } else {
                self.pos += 1;
            }
            self.buffer = (self.buffer << 8) | b as u64;
            self.count += 8;
        }
    }

    /// The next `n` bits (1 to 16), zeros past the end of the buffer.
    fn peek(&self, n: u32) -> u32 {
        let mask = (1u64 << n) - 1;
        if self.count >= n {
            ((self.buffer >> (self.count - n)) & mask) as u32
        } else {
            ((self.buffer << (n - self.count)) & mask) as u32
        }
    }

    /// Step over `n` bits (at most 16).
    fn skip(&mut self, n: u32) -> Result<(), &'static str> {
        if self.count < n {
            self.fill();
            if self.count < n {
                return Err("ends early");
            }
        }
        self.count -= n;
        Ok(())
    }

    /// End a segment: drop the padding bits of the last byte; the number
    /// of whole bytes left before the marker.
    fn finish_segment(&mut self) -> usize {
        let mut extra = (self.count / 8) as usize;
        self.count = 0;
        self.buffer = 0;
        while !self.at_marker && self.pos < self.data.len() {
            if self.data[self.pos] == 0xFF && self.data.get(self.pos + 1) != Some(&0x00) {
                self.at_marker = true;
                break;
            }
            self.pos += if self.data[self.pos] == 0xFF { 2 } else { 1 };
            extra += 1;
        }
        extra
    }

    /// Step over a restart marker; false when none is next.
    fn restart(&mut self) -> bool {
        // Fill bytes may come before the marker's code.
        let mut p = self.pos;
        while self.data.get(p) == Some(&0xFF) {
            p += 1;
        }
        match self.data.get(p) {
            Some(0xD0..=0xD7) if p > self.pos => {
                self.pos = p + 1;
                self.at_marker = false;
                true
            }
            _ => false,
        }
    }
}

/// The words for a file that ends without its end-of-image marker.
fn cut_message(n: usize, scans: u32) -> String {
    if scans == 0 {
        format!("it ends at byte {n} before its image data: the file is cut short")
    } else {
        format!("it ends at byte {n} without its end-of-image marker: the file is cut short")
    }
}

/// Skip a scan's entropy-coded data from `pos`: to the first marker that
/// is neither a stuffed zero nor a restart marker. Restart markers must
/// count 0 to 7 in turn.
fn skip_entropy_coded(bytes: &[u8], mut pos: usize, scan: u32) -> Result<usize, String> {
    let n = bytes.len();
    let start = pos;
    let mut next_restart = 0u8;
    loop {
        let Some(k) = bytes[pos..].iter().position(|&b| b == 0xFF) else {
            return Err(format!(
                "it is cut inside the image data of scan {scan} (from byte {start}): the file ends at byte {n} without its end-of-image marker"
            ));
        };
        let at = pos + k;
        // Fill bytes may precede a marker.
        let mut code = at + 1;
        while code < n && bytes[code] == 0xFF {
            code += 1;
        }
        if code >= n {
            return Err(format!(
                "it is cut inside the image data of scan {scan} (from byte {start}): the file ends at byte {n} without its end-of-image marker"
            ));
        }
        match bytes[code] {
            0x00 => pos = code + 1,
            r @ 0xD0..=0xD7 => {
                if r - 0xD0 != next_restart {
                    return Err(format!(
                        "restart marker {} at byte {at} where {next_restart} was due: image data is missing or damaged",
                        r - 0xD0
                    ));
                }
                next_restart = (next_restart + 1) % 8;
                pos = code + 1;
            }
            _ => return Ok(at),
        }
    }
}

/// Decode a whole JPEG strictly: [`check_structure`], then zune-jpeg in
/// strict mode, at most `max_side` pixels a side and `max_bytes` of
/// 8-bit samples. Colour frames come back as RGB, grey ones as grey (for
/// the caller to accept or refuse), as the `image` crate gives them.
pub(crate) fn decode(
    bytes: &[u8],
    max_side: u32,
    max_bytes: u64,
) -> Result<image::DynamicImage, JpegError> {
    check_structure(bytes).map_err(JpegError::Incomplete)?;
    let options = DecoderOptions::default()
        .set_strict_mode(true)
        // Sizes are checked below, in this module's words.
        .set_max_width(usize::MAX)
        .set_max_height(usize::MAX);
    let mut d = zune_jpeg::JpegDecoder::new_with_options(ZCursor::new(bytes), options);
    d.decode_headers()
        .map_err(|e| JpegError::Incomplete(words(&e)))?;
    let (width, height) = d
        .dimensions()
        .ok_or_else(|| JpegError::Incomplete("it has no frame header".into()))?;
    let grey = matches!(d.input_colorspace(), Some(ColorSpace::Luma));
    let channels = if grey { 1 } else { 3 };
    if width == 0
        || height == 0
        || width as u64 * height as u64 * channels as u64 > max_bytes
        || width > max_side as usize
        || height > max_side as usize
    {
        return Err(JpegError::TooLarge);
    }
    let out = if grey {
        ColorSpace::Luma
    } else {
        ColorSpace::RGB
    };
    d.set_options(d.options().jpeg_set_out_colorspace(out));
    let pixels = d.decode().map_err(|e| JpegError::Incomplete(words(&e)))?;
    let (w, h) = (width as u32, height as u32);
    let img = if grey {
        image::GrayImage::from_raw(w, h, pixels).map(image::DynamicImage::ImageLuma8)
    } else {
        image::RgbImage::from_raw(w, h, pixels).map(image::DynamicImage::ImageRgb8)
    };
    img.ok_or_else(|| {
        JpegError::Incomplete("the decoder gave fewer pixels than the frame header says".into())
    })
}

/// A decoder error in words.
fn words(e: &zune_jpeg::errors::DecodeErrors) -> String {
    format!("it does not decode whole: {e}")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rendered hallway frame (a crop of it, to keep the tests quick) as
    /// a JPEG from the `image` crate's encoder.
    fn sample(quality: u8) -> Vec<u8> {
        let png = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/runs/synthetic/hall-two-boxes.png"
        );
        let full = image::open(png).unwrap().to_rgb8();
        let img = image::imageops::crop_imm(&full, 200, 150, 192, 128).to_image();
        let mut out = Vec::new();
        image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, quality)
            .encode_image(&img)
            .unwrap();
        out
    }

    #[test]
    fn a_whole_jpeg_decodes_to_what_the_lenient_decoder_gives() {
        let b = sample(90);
        let strict = decode(&b, 16_384, 1 << 30).unwrap();
        let lenient = image::load_from_memory(&b).unwrap();
        assert_eq!(strict.to_rgb8(), lenient.to_rgb8());
    }

    #[test]
    fn a_jpeg_cut_at_any_byte_is_refused() {
        let b = sample(90);
        // The lenient decoder takes most cuts: that is what this module guards against.
        let lenient = (0..b.len())
            .filter(|&c| image::load_from_memory(&b[..c]).is_ok())
            .count();
        assert!(lenient > b.len() / 2, "{lenient} of {}", b.len());
        for cut in 0..b.len() {
            assert!(
                matches!(
                    decode(&b[..cut], 16_384, 1 << 30),
                    Err(JpegError::Incomplete(_))
                ),
                "cut at {cut} of {} decoded",
                b.len()
            );
        }
        // Bytes after the end-of-image marker are allowed.
        let mut longer = b.clone();
        longer.extend_from_slice(b"trailer");
        assert!(decode(&longer, 16_384, 1 << 30).is_ok());
    }

    #[test]
    fn the_reason_says_where_the_file_is_cut() {
        let b = sample(90);
        let cut = b.len() / 2;
        let Err(JpegError::Incomplete(why)) = decode(&b[..cut], 16_384, 1 << 30) else {
            panic!("decoded");
        };
        assert!(why.contains("cut inside the image data"), "{why}");
        assert!(why.contains(&format!("ends at byte {cut}")), "{why}");
        let Err(JpegError::Incomplete(why)) = decode(&b[..b.len() - 2], 16_384, 1 << 30) else {
            panic!("decoded");
        };
        assert!(why.contains("without its end-of-image marker"), "{why}");
    }

    #[test]
    fn image_data_with_a_piece_missing_is_refused_though_its_markers_are_whole() {
        // Take bytes out of the middle of the scan: the markers still walk
        // to the end-of-image, and the lenient decoder shows a picture, but
        // the blocks no longer fit the data.
        let b = sample(90);
        let sos = b.windows(2).rposition(|w| w == [0xFF, 0xDA]).unwrap();
        let mut passed = std::collections::BTreeMap::<usize, (usize, usize)>::new();
        for start in (sos + 20..b.len() - 300).step_by(37) {
            for len in [1, 7, 50, 200] {
                let holed = [&b[..start], &b[start + len..]].concat();
                if holed[start - 1] == 0xFF {
                    continue; // the cut made a marker: another case
                }
                assert!(image::load_from_memory(&holed).is_ok());
                let e = passed.entry(len).or_default();
                e.1 += 1;
                if decode(&holed, 16_384, 1 << 30).is_ok() {
                    e.0 += 1;
                }
            }
        }
        // Huffman codes resynchronise, and in a smooth frame a small piece
        // can go missing with the blocks still adding up (JPEG has no
        // checksum); a larger one is seen.
        let (p200, n200) = passed[&200];
        let (p50, n50) = passed[&50];
        assert!(n200 > 50 && p200 == 0, "{passed:?}");
        assert!(p50 * 10 <= n50, "{passed:?}");
        let (p1, n1) = passed[&1];
        assert!(p1 < n1, "{passed:?}");
    }

    #[test]
    fn restart_markers_out_of_turn_are_damage() {
        let mut scan = vec![0xFF, 0xD8];
        // SOF0 (8 x 8, one component), then SOS, data, RST0, RST2 and EOI.
        scan.extend_from_slice(&[0xFF, 0xC0, 0, 11, 8, 0, 8, 0, 8, 1, 1, 0x11, 0]);
        scan.extend_from_slice(&[0xFF, 0xDA, 0, 8, 1, 1, 0, 0, 63, 0]);
        scan.extend_from_slice(&[0x12, 0xFF, 0x00, 0xFF, 0xD0, 0x34, 0xFF, 0xD2, 0xFF, 0xD9]);
        let e = check_structure(&scan).unwrap_err();
        assert!(
            e.contains("restart marker 2") && e.contains("where 1 was due"),
            "{e}"
        );
    }

    #[test]
    fn a_scan_naming_a_huffman_table_past_3_is_damage_not_a_panic() {
        // Found by the mcap_read fuzz target: a table selector of 15.
        let mut b = sample(90);
        let sos = b.windows(2).rposition(|w| w == [0xFF, 0xDA]).unwrap();
        // The first component's selectors byte: after FF DA, length (2), count (1), id (1).
        b[sos + 6] = 0xF0;
        let e = check_structure(&b).unwrap_err();
        assert!(e.contains("names Huffman tables 15 and 0"), "{e}");
    }

    #[test]
    fn sizes_past_the_limits_are_refused_before_decoding() {
        let b = sample(90);
        // 192 x 128: a side limit of 191 refuses it, 192 takes it.
        assert!(matches!(decode(&b, 191, 1 << 30), Err(JpegError::TooLarge)));
        assert!(decode(&b, 192, 1 << 30).is_ok());
        assert!(matches!(
            decode(&b, 16_384, 192 * 128 * 3 - 1),
            Err(JpegError::TooLarge)
        ));
    }
}
