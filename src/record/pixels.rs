//! Raw (uncompressed) image rows as 8-bit RGB, shared by the ROS 2
//! `sensor_msgs/msg/Image` and the Foxglove `foxglove.RawImage` decoders:
//! both carry width, height, an encoding name, a row step and the rows, so
//! one function checks them, and both refuse the same images in the same
//! words.

use image::RgbImage;

/// Largest image decoded, pixels (the limit image files have).
pub(crate) const MAX_PIXELS: u64 = crate::input::rgb::MAX_IMAGE_BYTES / 3;

/// The fields of a raw image message, borrowed from it.
pub(crate) struct RawRows<'a> {
    pub(crate) width: u32,
    pub(crate) height: u32,
    /// `rgb8`, `bgr8`, `rgba8`, `bgra8` or `mono8` (the names ROS 2 and
    /// Foxglove share).
    pub(crate) encoding: &'a str,
    /// Bytes from one row's start to the next's.
    pub(crate) step: u32,
    pub(crate) data: &'a [u8],
}

/// The image as 8-bit RGB. Its size must be the camera's (`expected`) and
/// at most [`MAX_PIXELS`], its step at least a row's bytes and its data at
/// least `height * step` bytes.
pub(crate) fn rgb_from_rows(
    m: &RawRows<'_>,
    expected: Option<(u32, u32)>,
) -> Result<RgbImage, String> {
    let (w, h) = (m.width, m.height);
    if let Some((ew, eh)) = expected
        && (w, h) != (ew, eh)
    {
        return Err(format!(
            "the image is {w} x {h}, the camera's frames are {ew} x {eh}"
        ));
    }
    if w == 0 || h == 0 || w as u64 * h as u64 > MAX_PIXELS {
        return Err(format!(
            "an image of {w} x {h} pixels is empty or too large"
        ));
    }
    // Bytes per pixel, and where R, G and B are among them.
    let (channels, [ri, gi, bi]): (usize, [usize; 3]) = match m.encoding {
        "rgb8" => (3, [0, 1, 2]),
        "bgr8" => (3, [2, 1, 0]),
        "rgba8" => (4, [0, 1, 2]),
        "bgra8" => (4, [2, 1, 0]),
        "mono8" => (1, [0, 0, 0]),
        other => {
            return Err(format!(
                "image encoding `{other}` is not one modelsight reads (rgb8, bgr8, rgba8, bgra8, mono8)"
            ));
        }
    };
    let row = w as usize * channels;
    let step = m.step as usize;
    if step < row {
        return Err(format!(
            "the step {step} is less than a row of {w} {} pixels ({row} bytes)",
            m.encoding
        ));
    }
    if (m.data.len() as u64) < h as u64 * step as u64 {
        return Err(format!(
            "{} bytes of data are too few for {h} rows of step {step}",
            m.data.len()
        ));
    }
    let mut out = Vec::with_capacity(w as usize * h as usize * 3);
    for r in m.data.chunks_exact(step).take(h as usize) {
        if m.encoding == "rgb8" {
            // Already RGB: the row as it is (a raw frame's common case, a
            // fifth of the per-pixel loop's time).
            out.extend_from_slice(&r[..row]);
            continue;
        }
        for px in r[..row].chunks_exact(channels) {
            out.extend_from_slice(&[px[ri], px[gi], px[bi]]);
        }
    }
    RgbImage::from_raw(w, h, out).ok_or_else(|| "image buffer size mismatch".to_string())
}
