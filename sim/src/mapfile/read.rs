//! A map's files as they come from outside: the YAML text and the decoded image, each read
//! under a cap so that no file can make a reader hang or allocate without bound.
//!
//! Files are read through [`fare_protocol::input`] (regular files only) with caps of
//! [`MAX_YAML_BYTES`] and [`MAX_IMAGE_BYTES`]; an image may hold at most [`MAX_SOURCE_PIXELS`]
//! pixels, checked from its header before it is decoded. A refusal is an
//! [`Error::MapFile`] naming the file.

use crate::error::{Error, MapFileError, Result};
use fare_protocol::input::{InputError, MIB, read_bytes, read_text};
use std::path::Path;

/// Largest map YAML read, bytes.
pub const MAX_YAML_BYTES: u64 = MIB;
/// Largest map image read, bytes.
pub const MAX_IMAGE_BYTES: u64 = 256 * MIB;
/// Most pixels a map image may have (8192 × 8192; the ROS 2 grid limit of `fare-ros2`).
pub const MAX_SOURCE_PIXELS: u64 = 64 * 1024 * 1024;

/// Why a capped read failed, without repeating the path (the caller's error names it).
fn input_err(path: &Path, e: InputError) -> Error {
    let why = match e {
        InputError::Missing { error, .. } | InputError::Read { error, .. } => error.to_string(),
        InputError::NotAFile { kind, .. } => format!("not a regular file (it is a {kind})"),
        InputError::TooLarge { size, limit, .. } => {
            format!("{size} bytes is more than the {limit}-byte limit for map files")
        }
        InputError::NotText { offset, .. } => format!("not UTF-8 text (byte {offset})"),
        other => other.to_string(),
    };
    Error::map_file(path, MapFileError::Read(why))
}

/// The map YAML's text, capped at [`MAX_YAML_BYTES`].
pub(crate) fn read_yaml(path: &Path) -> Result<String> {
    read_text(path, MAX_YAML_BYTES).map_err(|e| input_err(path, e))
}

/// Decodes the image at `path` (PGM or PNG, by content), refusing more than
/// [`MAX_SOURCE_PIXELS`] before decoding.
pub(crate) fn read_image(path: &Path) -> Result<image::DynamicImage> {
    let err = |source| Error::map_file(path, source);
    let bytes = read_bytes(path, MAX_IMAGE_BYTES).map_err(|e| input_err(path, e))?;
    let bad = |e: image::ImageError| err(MapFileError::Image(e.to_string()));
    let reader = || {
        image::ImageReader::new(std::io::Cursor::new(&bytes[..]))
            .with_guessed_format()
            .map_err(|e| err(MapFileError::Image(format!("cannot tell the image format: {e}"))))
    };
    let (w, h) = reader()?.into_dimensions().map_err(bad)?;
    let pixels = w as u64 * h as u64;
    if pixels == 0 {
        return Err(err(MapFileError::Image("image has no pixels".into())));
    }
    if pixels > MAX_SOURCE_PIXELS {
        return Err(err(MapFileError::TooLarge(format!(
            "{w} × {h} pixels is more than the limit of {MAX_SOURCE_PIXELS} pixels; crop the \
             image to the mapped area or down-sample it"
        ))));
    }
    let mut r = reader()?;
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(pixels * 8 + MIB);
    r.limits(limits);
    r.decode().map_err(bad)
}
