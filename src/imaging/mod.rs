//! Camera frames: reading stacks of 8- and 16-bit grayscale PNG/TIFF images, finding and
//! localizing the pattern's peaks ([`peaks`]), identifying the lattice and linking
//! peaks to sites across frames ([`track`]), and the reverse — a synthetic camera that
//! draws a trajectory as blobs with noise ([`render`]).
//!
//! Pixel convention: the centre of the pixel in row r, column c is at
//! (x_px, y_px) = (c, r). Intensities are scaled to [0, 1] (value / (2^bits − 1)).

pub mod peaks;
pub mod render;
pub mod track;

use std::path::{Path, PathBuf};

/// One grayscale frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Width (columns).
    pub width: usize,
    /// Height (rows).
    pub height: usize,
    /// Row-major intensities in [0, 1].
    pub pixels: Vec<f64>,
}

impl Frame {
    /// Intensity at (row, column).
    pub fn at(&self, row: usize, col: usize) -> f64 {
        self.pixels[row * self.width + col]
    }
}

/// Why frames could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImageError {
    /// The folder is missing or unreadable.
    #[error("cannot read the frame folder {0}: {1}")]
    Folder(String, String),
    /// No frames.
    #[error("{0} holds no PNG or TIFF frames: give a folder of frame_0000.png, ... (8- or 16-bit grayscale)")]
    Empty(String),
    /// A file that is not a frame.
    #[error("{0} is not a PNG or TIFF frame: move it out of the frame folder")]
    NotImage(String),
    /// A frame that cannot be decoded.
    #[error("frame {0} cannot be decoded ({1}): replace or remove it")]
    Corrupt(String, String),
    /// Not grayscale 8/16 bit.
    #[error("frame {0} is {1}: frames must be 8- or 16-bit grayscale")]
    Format(String, String),
    /// File names that do not give one time order.
    #[error("{0}: {1}")]
    Order(String, String),
    /// Frames of different sizes.
    #[error("frame {0} is {1} x {2} px but the first frame is {3} x {4} px: all frames must have one size")]
    Size(String, usize, usize, usize, usize),
}

/// The frame files of a folder in time order (hidden files are skipped; any other
/// non-PNG/TIFF file is an error, so nothing is silently left out). The order is that of
/// the frame numbers in the names ([`time_order`]: `frame_2.png` before `frame_10.png`),
/// and names that do not give one order are refused.
pub fn frame_files(dir: &Path) -> Result<Vec<PathBuf>, ImageError> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| ImageError::Folder(dir.display().to_string(), e.to_string()))?;
    let mut files = Vec::new();
    for entry in entries {
        let path = entry
            .map_err(|e| ImageError::Folder(dir.display().to_string(), e.to_string()))?
            .path();
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if name.starts_with('.') || path.is_dir() {
            continue;
        }
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        if !matches!(ext.as_str(), "png" | "tif" | "tiff") {
            return Err(ImageError::NotImage(path.display().to_string()));
        }
        files.push(path);
    }
    if files.is_empty() {
        return Err(ImageError::Empty(dir.display().to_string()));
    }
    let names: Vec<String> = files
        .iter()
        .map(|p| {
            p.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        })
        .collect();
    let order =
        time_order(&names).map_err(|why| ImageError::Order(dir.display().to_string(), why.0))?;
    Ok(order.into_iter().map(|i| files[i].clone()).collect())
}

/// Frame names that do not make one series in time order ([`time_order`]): why, and how
/// to name them.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct UnorderedFrames(pub String);

/// The time order of frame file names: each name's last run of digits before its
/// extension is its frame number, the rest of the name (prefix and suffix; the extension
/// aside) must be the same for every file, the
/// numbers distinct and evenly spaced (every frame, or every k-th, with none missing).
/// Returns the indices of `names` by frame number. A lone file needs no number.
///
/// ```
/// use granlat::imaging::time_order;
/// let names = ["frame_10.png", "frame_9.png", "frame_11.png"].map(String::from);
/// assert_eq!(time_order(&names).unwrap(), vec![1, 0, 2]);
/// assert!(time_order(&["a_1.png", "b_2.png"].map(String::from)).is_err()); // two series
/// assert!(time_order(&["f_1.png", "f_01.png"].map(String::from)).is_err()); // one number twice
/// assert!(time_order(&["f_1.png", "f_2.png", "f_4.png"].map(String::from)).is_err()); // a gap
/// ```
pub fn time_order(names: &[String]) -> Result<Vec<usize>, UnorderedFrames> {
    if names.len() == 1 {
        return Ok(vec![0]);
    }
    // (prefix, number, suffix) of each name, split at its last run of digits.
    let mut parts = Vec::with_capacity(names.len());
    for name in names {
        // The extension is not part of the series name: a stack may mix PNG and TIFF.
        let name = match name.rfind('.') {
            Some(dot) if dot > 0 => &name[..dot],
            _ => name.as_str(),
        };
        let bytes = name.as_bytes();
        let Some(end) = bytes.iter().rposition(u8::is_ascii_digit).map(|e| e + 1) else {
            return Err(UnorderedFrames(format!(
                "{name} has no frame number: name the frames by their strobe index (frame_00000.png, frame_00001.png, ...)"
            )));
        };
        let start = bytes[..end]
            .iter()
            .rposition(|b| !b.is_ascii_digit())
            .map_or(0, |s| s + 1);
        let number: u128 = name[start..end].parse().map_err(|_| {
            UnorderedFrames(format!(
                "{name}: its frame number {} is too long",
                &name[start..end]
            ))
        })?;
        parts.push((&name[..start], number, &name[end..]));
    }
    let (p0, _, s0) = parts[0];
    if let Some(i) = parts.iter().position(|&(p, _, s)| (p, s) != (p0, s0)) {
        return Err(UnorderedFrames(format!(
            "{} and {} are frames of two series (their names differ outside the frame number): give a folder of one series",
            names[0], names[i]
        )));
    }
    let mut order: Vec<usize> = (0..names.len()).collect();
    order.sort_by_key(|&i| parts[i].1);
    let step = parts[order[1]].1 - parts[order[0]].1;
    for w in order.windows(2) {
        let (a, b) = (parts[w[0]].1, parts[w[1]].1);
        if a == b {
            return Err(UnorderedFrames(format!(
                "{} and {} carry one frame number: remove one",
                names[w[0]], names[w[1]]
            )));
        }
        if b - a != step {
            return Err(UnorderedFrames(format!(
                "the frame numbers jump from {a} ({}) to {b} ({}) where the others step by {step}: the frames are taken as evenly strobed, so give the missing frames or renumber them",
                names[w[0]], names[w[1]]
            )));
        }
    }
    Ok(order)
}

/// Read one frame (PNG or TIFF by extension).
pub fn read_frame(path: &Path) -> Result<Frame, ImageError> {
    let name = path.display().to_string();
    let bytes =
        std::fs::read(path).map_err(|e| ImageError::Corrupt(name.clone(), e.to_string()))?;
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if ext == "png" {
        read_png(&bytes, &name)
    } else {
        read_tiff(&bytes, &name)
    }
}

fn read_png(bytes: &[u8], name: &str) -> Result<Frame, ImageError> {
    let corrupt = |e: png::DecodingError| ImageError::Corrupt(name.into(), e.to_string());
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .map_err(corrupt)?;
    let info = reader.info();
    let (w, h, color, depth) = (
        info.width as usize,
        info.height as usize,
        info.color_type,
        info.bit_depth,
    );
    if color != png::ColorType::Grayscale
        || !matches!(depth, png::BitDepth::Eight | png::BitDepth::Sixteen)
    {
        return Err(ImageError::Format(
            name.into(),
            format!(
                "{} at {} bits per sample",
                match color {
                    png::ColorType::Grayscale => "grey",
                    png::ColorType::Rgb => "colour (RGB)",
                    png::ColorType::Indexed => "palette colour",
                    png::ColorType::GrayscaleAlpha => "grey with alpha",
                    png::ColorType::Rgba => "colour with alpha (RGBA)",
                },
                depth as u8
            ),
        ));
    }
    let mut buf = vec![0u8; reader.output_buffer_size()];
    reader.next_frame(&mut buf).map_err(corrupt)?;
    let pixels = if depth == png::BitDepth::Eight {
        buf[..w * h].iter().map(|&v| v as f64 / 255.0).collect()
    } else {
        buf[..2 * w * h]
            .chunks_exact(2)
            .map(|c| u16::from_be_bytes([c[0], c[1]]) as f64 / 65535.0)
            .collect()
    };
    Ok(Frame {
        width: w,
        height: h,
        pixels,
    })
}

fn read_tiff(bytes: &[u8], name: &str) -> Result<Frame, ImageError> {
    use tiff::decoder::{Decoder, DecodingResult};
    let corrupt = |e: tiff::TiffError| ImageError::Corrupt(name.into(), e.to_string());
    let mut dec = Decoder::new(std::io::Cursor::new(bytes)).map_err(corrupt)?;
    let (w, h) = dec.dimensions().map_err(corrupt)?;
    let color = dec.colortype().map_err(corrupt)?;
    if !matches!(color, tiff::ColorType::Gray(8) | tiff::ColorType::Gray(16)) {
        let what = match color {
            tiff::ColorType::Gray(b) => format!("grey at {b} bits per sample"),
            tiff::ColorType::RGB(b) => format!("colour (RGB) at {b} bits per sample"),
            tiff::ColorType::RGBA(b) => format!("colour with alpha at {b} bits per sample"),
            _ => "a colour type other than grey".to_string(),
        };
        return Err(ImageError::Format(name.into(), what));
    }
    let (w, h) = (w as usize, h as usize);
    let pixels: Vec<f64> = match dec.read_image().map_err(corrupt)? {
        DecodingResult::U8(v) => v.iter().map(|&x| x as f64 / 255.0).collect(),
        DecodingResult::U16(v) => v.iter().map(|&x| x as f64 / 65535.0).collect(),
        _ => {
            return Err(ImageError::Format(
                name.into(),
                "an unsupported sample type".into(),
            ))
        }
    };
    if pixels.len() < w * h {
        return Err(ImageError::Corrupt(name.into(), "too few pixels".into()));
    }
    Ok(Frame {
        width: w,
        height: h,
        pixels: pixels[..w * h].to_vec(),
    })
}

/// Read every frame of a folder, checking they share one size.
pub fn read_stack(dir: &Path) -> Result<Vec<Frame>, ImageError> {
    let files = frame_files(dir)?;
    let mut frames: Vec<Frame> = Vec::with_capacity(files.len());
    for f in &files {
        let frame = read_frame(f)?;
        if let Some(first) = frames.first() {
            if (frame.width, frame.height) != (first.width, first.height) {
                return Err(ImageError::Size(
                    f.display().to_string(),
                    frame.width,
                    frame.height,
                    first.width,
                    first.height,
                ));
            }
        }
        frames.push(frame);
    }
    Ok(frames)
}

/// Encode a frame as a 16-bit (or 8-bit) grayscale PNG; intensities are clamped to [0, 1].
pub fn encode_png(frame: &Frame, bits16: bool) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, frame.width as u32, frame.height as u32);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(if bits16 {
            png::BitDepth::Sixteen
        } else {
            png::BitDepth::Eight
        });
        // Writing to a Vec cannot fail, and the header matches the data by construction.
        let mut w = enc.write_header().expect("PNG header into memory");
        let data: Vec<u8> = if bits16 {
            frame
                .pixels
                .iter()
                .flat_map(|&v| ((v.clamp(0.0, 1.0) * 65535.0).round() as u16).to_be_bytes())
                .collect()
        } else {
            frame
                .pixels
                .iter()
                .map(|&v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
                .collect()
        };
        w.write_image_data(&data).expect("PNG data into memory");
    }
    out
}

/// Name of the camera metadata file a frames folder carries (hidden).
pub const CAMERA_FILE: &str = ".granlat-camera.json";

/// The camera metadata of a frames folder ([`CAMERA_FILE`]): the strobe rate every
/// reader needs, and what the writer knew about the camera. Fields in alphabetical
/// order, the order of the file; absent fields are not written.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CameraMeta {
    /// Bits per pixel of the frames (rendered frames).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bits: Option<u32>,
    /// Blob radius in lattice constants (rendered frames).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub blob_a: Option<f64>,
    /// Lattice boundary (rendered frames).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub boundary: Option<String>,
    /// Height of the full grey scale (mm, DEM frames).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub full_scale_mm: Option<f64>,
    /// What a pixel measures (DEM frames: "column" or "top"; absent in frames of
    /// versions that had only the top surface).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub height: Option<String>,
    /// Pixel size (mm, DEM frames).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mm_per_px: Option<f64>,
    /// Noise level (rendered frames).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise: Option<f64>,
    /// Frame side in pixels (rendered frames).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pixels: Option<usize>,
    /// Strobe rate (Hz).
    pub sample_hz: f64,
    /// The scene (DEM frames).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scene: Option<String>,
    /// Lattice sites per side (rendered frames).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub size: Option<usize>,
    /// Who wrote the frames (DEM frames).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// Lattice constant in pixels (rendered frames).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spacing_px: Option<f64>,
}

impl CameraMeta {
    /// The metadata of the frames folder `dir`, None when it has none, it does not
    /// parse, or its strobe rate is not a positive number (the commands then ask for
    /// `--sample-hz`).
    pub fn read(dir: &std::path::Path) -> Option<CameraMeta> {
        let text = std::fs::read_to_string(dir.join(CAMERA_FILE)).ok()?;
        serde_json::from_str(&text)
            .ok()
            .filter(|c: &CameraMeta| c.sample_hz.is_finite() && c.sample_hz > 0.0)
    }
}
