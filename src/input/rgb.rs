//! 8-bit RGB frames from encoded bytes: a file ([`load_rgb`]) or a logged
//! message's payload ([`decode_rgb`]), PNG or JPEG, decoded within the
//! frame limits and accepted only when whole and 8-bit RGB ([`check_rgb`]).
//! Both branches' inputs come through here: the `record` readers decode
//! logged images with it, the commands and batch runs their image files;
//! `vision` re-exports it at its old paths.

use std::path::Path;

/// Largest image side accepted from a file (the camera files' limit).
pub const MAX_IMAGE_SIDE: u32 = 16_384;
/// Largest decoded image accepted from a file, bytes: 16 Mpx of RGB, the
/// camera files' pixel limit. The line finder needs up to about 32 bytes a
/// pixel on a frame of pure noise (nearly every pixel an edge pixel; 544 MB
/// measured at 16 Mpx, see BENCHMARKS.md), so the limit is what bounds its
/// memory; 16 Mpx is above any robot camera's 4K (8 Mpx) frames.
pub const MAX_IMAGE_BYTES: u64 = 3 * (16 << 20);
/// Largest image file read, bytes: a PNG of the largest image, incompressible
/// (noise), is a little larger than the image itself.
pub const MAX_IMAGE_FILE_BYTES: u64 = MAX_IMAGE_BYTES + MAX_IMAGE_BYTES / 2;

/// Why an image cannot enter the pipeline.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum InputError {
    /// The file cannot be read.
    #[error("cannot read image {file}: {source}")]
    #[diagnostic(code(image::read))]
    Read {
        /// The image, as named to the decoder (its path, or a log's message).
        file: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The bytes are not an image the decoder can read.
    #[error("cannot decode image {file}: {source}")]
    #[diagnostic(
        code(image::decode),
        help("is the file complete (not truncated) and a PNG or JPEG?")
    )]
    Decode {
        /// The image, as named.
        file: String,
        /// The decoder's error.
        #[source]
        source: image::ImageError,
    },
    /// Past the limits: more than 16 Mpx of 8-bit RGB or 16384 pixels a side.
    #[error("image {file} is larger than the limit of {} Mpx of 8-bit RGB", (MAX_IMAGE_BYTES / 3) >> 20)]
    #[diagnostic(
        code(image::too_large),
        help("frames are limited to 16 Mpx (and 16384 pixels a side); scale the image down")
    )]
    TooLarge {
        /// The image, as named.
        file: String,
        /// The decoder's limit error.
        #[source]
        source: image::ImageError,
    },
    /// Decoded, but not 8-bit RGB.
    #[error("image {file} is {found}, not 8-bit RGB")]
    #[diagnostic(
        code(image::format),
        help(
            "the pipeline takes 8-bit RGB frames (as the thesis's frame grabber gave); convert it, e.g. `convert in.png -alpha off -depth 8 -type TrueColor PNG24:out.png`"
        )
    )]
    Format {
        /// The image, as named.
        file: String,
        /// What it is instead (the colour type).
        found: String,
    },
    /// Not the camera's frame size.
    #[error(
        "image {file} is {found_w} x {found_h} px, but the camera's frame is {want_w} x {want_h} px"
    )]
    #[diagnostic(
        code(image::size),
        help("use a frame from this camera, or a camera file whose `image` size matches")
    )]
    Size {
        /// The image, as named.
        file: String,
        /// Its width, pixels.
        found_w: u32,
        /// Its height, pixels.
        found_h: u32,
        /// The camera's width, pixels.
        want_w: u32,
        /// The camera's height, pixels.
        want_h: u32,
    },
    /// Cut short or damaged (a JPEG's segments missing or broken).
    #[error("image {file} is not whole: {reason}")]
    #[diagnostic(
        code(image::incomplete),
        help(
            "a frame cut short or damaged is never decided on: the reason above says what is missing or broken; send or copy the frame again"
        )
    )]
    Incomplete {
        /// The image, as named.
        file: String,
        /// What is missing or broken.
        reason: String,
    },
}

/// Accept `img` only if it is 8-bit RGB (and `expected` size, when given).
/// `file` names the image in the error.
pub fn check_rgb(
    file: &str,
    img: image::DynamicImage,
    expected: Option<(u32, u32)>,
) -> Result<image::RgbImage, InputError> {
    use image::DynamicImage as D;
    let rgb = match img {
        D::ImageRgb8(i) => i,
        other => {
            let found = match other.color() {
                image::ColorType::L8 => "8-bit grey".to_string(),
                image::ColorType::La8 => "8-bit grey with alpha".to_string(),
                image::ColorType::Rgba8 => "8-bit RGB with alpha".to_string(),
                image::ColorType::L16 => "16-bit grey".to_string(),
                image::ColorType::La16 => "16-bit grey with alpha".to_string(),
                image::ColorType::Rgb16 => "16-bit RGB".to_string(),
                image::ColorType::Rgba16 => "16-bit RGB with alpha".to_string(),
                image::ColorType::Rgb32F => "32-bit float RGB".to_string(),
                image::ColorType::Rgba32F => "32-bit float RGB with alpha".to_string(),
                c => format!("{c:?}"),
            };
            return Err(InputError::Format {
                file: file.to_string(),
                found,
            });
        }
    };
    if let Some((w, h)) = expected
        && (rgb.width(), rgb.height()) != (w, h)
    {
        return Err(InputError::Size {
            file: file.to_string(),
            found_w: rgb.width(),
            found_h: rgb.height(),
            want_w: w,
            want_h: h,
        });
    }
    Ok(rgb)
}

/// Read and decode an image file (PNG or JPEG, format guessed from the
/// content), then [`check_rgb`] it. The read is bounded
/// ([`super::read_limited`]); decoding as [`decode_rgb`].
pub fn load_rgb(path: &Path, expected: Option<(u32, u32)>) -> Result<image::RgbImage, InputError> {
    let file = path.display().to_string();
    let bytes =
        super::read_limited(path, MAX_IMAGE_FILE_BYTES).map_err(|source| InputError::Read {
            file: file.clone(),
            source,
        })?;
    decode_rgb(&bytes, &file, expected)
}

/// Decode an encoded image (PNG or JPEG, format guessed from the content),
/// then [`check_rgb`] it; `file` names it in errors. Decoding is limited to
/// [`MAX_IMAGE_SIDE`] per side and [`MAX_IMAGE_BYTES`] of memory. A JPEG
/// must be whole ([`super::jpeg`]: the lenient decoder would fill a
/// file cut short with grey); a PNG's chunk CRCs and its end are checked by
/// its decoder.
pub fn decode_rgb(
    bytes: &[u8],
    file: &str,
    expected: Option<(u32, u32)>,
) -> Result<image::RgbImage, InputError> {
    let file = file.to_string();
    if super::jpeg::is_jpeg(bytes) {
        use super::jpeg::{JpegError, decode};
        let img = decode(bytes, MAX_IMAGE_SIDE, MAX_IMAGE_BYTES).map_err(|e| match e {
            JpegError::Incomplete(reason) => InputError::Incomplete {
                file: file.clone(),
                reason,
            },
            JpegError::TooLarge => InputError::TooLarge {
                file: file.clone(),
                source: image::ImageError::Limits(image::error::LimitError::from_kind(
                    image::error::LimitErrorKind::DimensionError,
                )),
            },
        })?;
        return check_rgb(&file, img, expected);
    }
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|source| InputError::Read {
            file: file.clone(),
            source,
        })?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_IMAGE_SIDE);
    limits.max_image_height = Some(MAX_IMAGE_SIDE);
    limits.max_alloc = Some(MAX_IMAGE_BYTES);
    reader.limits(limits);
    let img = reader.decode().map_err(|source| match source {
        image::ImageError::Limits(_) => InputError::TooLarge {
            file: file.clone(),
            source,
        },
        source => InputError::Decode {
            file: file.clone(),
            source,
        },
    })?;
    check_rgb(&file, img, expected)
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::{GrayImage, Rgb, RgbImage};

    #[test]
    fn non_rgb8_images_are_refused() {
        use image::DynamicImage as D;
        let cases = [
            (D::ImageLuma8(GrayImage::new(4, 4)), "8-bit grey"),
            (D::ImageRgba8(image::RgbaImage::new(4, 4)), "alpha"),
            (D::ImageRgb16(image::ImageBuffer::new(4, 4)), "16-bit RGB"),
            (D::ImageLuma16(image::ImageBuffer::new(4, 4)), "16-bit grey"),
        ];
        for (img, word) in cases {
            let e = check_rgb("f.png", img, None).unwrap_err();
            assert!(matches!(e, InputError::Format { .. }));
            let msg = e.to_string();
            assert!(msg.contains("f.png") && msg.contains(word), "{msg}");
        }
        let e = check_rgb(
            "g.png",
            D::ImageRgb8(RgbImage::new(640, 480)),
            Some((646, 486)),
        )
        .unwrap_err();
        assert!(
            matches!(
                e,
                InputError::Size {
                    found_w: 640,
                    want_w: 646,
                    ..
                }
            ),
            "{e}"
        );
        assert!(
            check_rgb(
                "h.png",
                D::ImageRgb8(RgbImage::new(646, 486)),
                Some((646, 486))
            )
            .is_ok()
        );
    }

    #[test]
    fn truncated_and_missing_files_are_clear_errors() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("good.png");
        RgbImage::from_pixel(64, 48, Rgb([1, 2, 3]))
            .save(&good)
            .unwrap();
        let bytes = std::fs::read(&good).unwrap();
        let cut = dir.path().join("cut.png");
        std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
        let e = load_rgb(&cut, None).unwrap_err();
        assert!(matches!(e, InputError::Decode { .. }), "{e}");
        assert!(e.to_string().contains("cut.png"));
        let e = load_rgb(&dir.path().join("absent.png"), None).unwrap_err();
        assert!(matches!(e, InputError::Read { .. }), "{e}");
        let junk = dir.path().join("junk.png");
        std::fs::write(&junk, b"not an image at all").unwrap();
        assert!(load_rgb(&junk, None).is_err());
        assert_eq!(
            load_rgb(&good, Some((64, 48))).unwrap().dimensions(),
            (64, 48)
        );
    }
}
