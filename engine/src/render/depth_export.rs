//! A frame's depth as files other tools read: `depth_mm.png`, 16-bit greyscale PNG in
//! millimetres (ROS's `16UC1` convention: 0 = no return, not finite, or beyond
//! [`DEPTH_MM_MAX_M`]), and `depth_m.pfm`, a Portable FloatMap of f32 metres that keeps the
//! renderer's whole range (greyscale `Pf`, scale -1.0 = little-endian, rows bottom to top as
//! the format wants). The readers give the pixels back row-major from the top-left, as
//! [`Frame`] holds them.

use std::io::{BufWriter, Cursor, Write};
use std::path::Path;

use super::frame::{depth_to_mm, Frame, DEPTH_MM_MAX_M};
use crate::error::{EngineError, InputError, Result};

/// A greyscale image read back: row-major from the top-left.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthPixels<T> {
    /// Width in pixels.
    pub width_px: u32,
    /// Height in pixels.
    pub height_px: u32,
    /// One value per pixel, row-major from the top-left.
    pub pixels: Vec<T>,
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> EngineError + '_ {
    move |source| {
        InputError::Io {
            path: path.to_path_buf(),
            source,
        }
        .into()
    }
}

fn parse_error(path: &Path, message: impl Into<String>) -> EngineError {
    InputError::Parse {
        path: path.to_path_buf(),
        message: message.into(),
    }
    .into()
}

/// `frame`'s depth as 16-bit millimetres, [`Frame::depth_mm`], encoded as a greyscale PNG.
pub fn depth_mm_png(frame: &Frame) -> Result<Vec<u8>> {
    let png_error = |e: png::EncodingError| EngineError::Image(format!("depth PNG: {e}"));
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, frame.width(), frame.height());
    encoder.set_color(png::ColorType::Grayscale);
    encoder.set_depth(png::BitDepth::Sixteen);
    encoder.set_compression(png::Compression::Fast);
    let mut writer = encoder.write_header().map_err(png_error)?;
    // PNG samples are big-endian.
    let data: Vec<u8> = frame
        .depth_m
        .iter()
        .flat_map(|z| depth_to_mm(*z).to_be_bytes())
        .collect();
    writer.write_image_data(&data).map_err(png_error)?;
    writer.finish().map_err(png_error)?;
    Ok(bytes)
}

/// Writes [`depth_mm_png`] to `path` (`depth_mm.png`).
pub fn save_depth_mm_png(frame: &Frame, path: &Path) -> Result<()> {
    std::fs::write(path, depth_mm_png(frame)?).map_err(io_error(path))
}

/// Reads a 16-bit greyscale PNG (such as [`save_depth_mm_png`] writes): millimetres.
pub fn read_depth_mm_png(path: &Path) -> Result<DepthPixels<u16>> {
    let bytes = std::fs::read(path).map_err(io_error(path))?;
    let bad = |e: png::DecodingError| parse_error(path, e.to_string());
    let mut reader = png::Decoder::new(Cursor::new(bytes))
        .read_info()
        .map_err(bad)?;
    let info = reader.info();
    if info.color_type != png::ColorType::Grayscale || info.bit_depth != png::BitDepth::Sixteen {
        return Err(parse_error(
            path,
            format!(
                "{:?} {:?}: expected 16-bit greyscale",
                info.color_type, info.bit_depth
            ),
        ));
    }
    let (width_px, height_px) = (info.width, info.height);
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| parse_error(path, "image too large"))?;
    let mut data = vec![0; size];
    reader.next_frame(&mut data).map_err(bad)?;
    let pixels = data
        .chunks_exact(2)
        .map(|b| u16::from_be_bytes([b[0], b[1]]))
        .collect();
    Ok(DepthPixels {
        width_px,
        height_px,
        pixels,
    })
}

/// Writes `frame`'s z-depth in metres, as is (0 = no return), to `path` (`depth_m.pfm`):
/// greyscale `Pf`, scale -1.0 (little-endian), rows bottom to top.
pub fn save_depth_pfm(frame: &Frame, path: &Path) -> Result<()> {
    let file = std::fs::File::create(path).map_err(io_error(path))?;
    let mut out = BufWriter::new(file);
    let (w, h) = (frame.width() as usize, frame.height() as usize);
    write!(out, "Pf\n{w} {h}\n-1.0\n").map_err(io_error(path))?;
    for row in (0..h).rev() {
        let Some(values) = frame.depth_m.get(row * w..(row + 1) * w) else {
            return Err(EngineError::invalid(
                "depth PFM",
                "depth_m",
                frame.depth_m.len(),
                format!("a {w}x{h} frame needs {} depths", w * h),
            ));
        };
        let bytes: Vec<u8> = values.iter().flat_map(|z| z.to_le_bytes()).collect();
        out.write_all(&bytes).map_err(io_error(path))?;
    }
    out.flush().map_err(io_error(path))
}

/// Reads a greyscale Portable FloatMap (`Pf`, either byte order), rows flipped back to
/// top-first.
pub fn read_depth_pfm(path: &Path) -> Result<DepthPixels<f32>> {
    let bytes = std::fs::read(path).map_err(io_error(path))?;
    // The header: three whitespace-separated tokens after the magic, then one whitespace.
    let mut tokens = Vec::new();
    let mut at = 0;
    while tokens.len() < 4 {
        while bytes.get(at).is_some_and(u8::is_ascii_whitespace) {
            at += 1;
        }
        let start = at;
        while bytes.get(at).is_some_and(|b| !b.is_ascii_whitespace()) {
            at += 1;
        }
        if start == at {
            return Err(parse_error(path, "header cut short"));
        }
        tokens.push(String::from_utf8_lossy(&bytes[start..at]).into_owned());
    }
    let data = bytes.get(at + 1..).unwrap_or_default();
    if tokens[0] != "Pf" {
        return Err(parse_error(
            path,
            format!("magic {:?}: expected greyscale \"Pf\"", tokens[0]),
        ));
    }
    let number = |s: &str| s.parse::<u32>().ok().filter(|n| (1..=16384).contains(n));
    let (Some(width_px), Some(height_px)) = (number(&tokens[1]), number(&tokens[2])) else {
        return Err(parse_error(
            path,
            format!("size {} x {}", tokens[1], tokens[2]),
        ));
    };
    let little_endian = match tokens[3].parse::<f32>() {
        Ok(scale) if scale < 0.0 => true,
        Ok(scale) if scale > 0.0 => false,
        _ => return Err(parse_error(path, format!("scale {:?}", tokens[3]))),
    };
    let (w, h) = (width_px as usize, height_px as usize);
    if data.len() != 4 * w * h {
        return Err(parse_error(
            path,
            format!(
                "{} data bytes for {w}x{h} (expected {})",
                data.len(),
                4 * w * h
            ),
        ));
    }
    let value = |b: &[u8]| {
        let b = [b[0], b[1], b[2], b[3]];
        if little_endian {
            f32::from_le_bytes(b)
        } else {
            f32::from_be_bytes(b)
        }
    };
    let mut pixels = Vec::with_capacity(w * h);
    for row in data.chunks_exact(4 * w).rev() {
        pixels.extend(row.chunks_exact(4).map(value));
    }
    Ok(DepthPixels {
        width_px,
        height_px,
        pixels,
    })
}

/// What [`save_sensor_files`] writes, for a `frame.json` to name: file, content, unit.
pub fn sensor_files_json() -> serde_json::Value {
    serde_json::json!({
        "color": { "file": "color.png", "content": "sRGB colour, 8-bit RGBA" },
        "depth_mm": {
            "file": "depth_mm.png",
            "content": "z-depth along the optical axis, 16-bit greyscale PNG (ROS 16UC1)",
            "unit": "mm",
            "no_return": 0,
            "max_m": (f64::from(DEPTH_MM_MAX_M) * 1e3).round() / 1e3,
        },
        "depth_m": {
            "file": "depth_m.pfm",
            "content": "z-depth along the optical axis, f32 Portable FloatMap (Pf, little-endian, rows bottom to top)",
            "unit": "m",
            "no_return": 0.0,
        },
        "ids": {
            "file": "ids.png",
            "content": "instance ids, one colour per instance (terrain dark green, sky black)",
        },
    })
}

/// Writes `color.png`, `ids.png`, `depth_mm.png` and `depth_m.pfm` of `frame` into `dir`
/// (made if missing).
pub fn save_sensor_files(frame: &Frame, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    frame.colour_picture()?.save_png(&dir.join("color.png"))?;
    frame.ids_picture()?.save_png(&dir.join("ids.png"))?;
    save_depth_mm_png(frame, &dir.join("depth_mm.png"))?;
    save_depth_pfm(frame, &dir.join("depth_m.pfm"))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)]

    use super::*;
    use crate::camera::Intrinsics;
    use crate::render::{CameraPose, Gpu, RenderConfig, Renderer};
    use glam::Vec3;

    fn dir(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("heroic-depth-export-{name}"));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// A 4x3 frame whose rows differ: row 0 holds the special values, rows 1 and 2 ramps.
    fn synthetic() -> Frame {
        let depth_m = vec![
            0.0,
            f32::NAN,
            65.536,
            79.9, // no return, NaN, just beyond 16 bits, far
            0.001,
            1.2344,
            1.2346,
            65.535, // 1 mm, rounding down and up, the 16-bit top
            10.0,
            20.0,
            30.5,
            f32::INFINITY,
        ];
        Frame {
            intrinsics: Intrinsics::PAPER.at_resolution(4, 3),
            pose: CameraPose::from_yaw_decline(Vec3::ZERO, 0.0, 0.0),
            colour_rgba8: vec![0; 4 * 12],
            ids: vec![0; 12],
            depth_m,
        }
    }

    #[test]
    fn millimetre_png_round_trips_exactly() {
        let frame = synthetic();
        let path = dir("mm").join("depth_mm.png");
        save_depth_mm_png(&frame, &path).unwrap();
        let read = read_depth_mm_png(&path).unwrap();
        assert_eq!((read.width_px, read.height_px), (4, 3));
        assert_eq!(
            read.pixels,
            vec![0, 0, 0, 0, 1, 1234, 1235, 65535, 10000, 20000, 30500, 0]
        );
        assert_eq!(read.pixels, frame.depth_mm());
    }

    #[test]
    fn pfm_round_trips_bit_exact_with_rows_bottom_to_top() {
        let frame = synthetic();
        let path = dir("pfm").join("depth_m.pfm");
        save_depth_pfm(&frame, &path).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let header = b"Pf\n4 3\n-1.0\n";
        assert!(bytes.starts_with(header));
        // The file's first row is the frame's bottom row (10 m first), little-endian.
        assert_eq!(bytes[header.len()..header.len() + 4], 10.0f32.to_le_bytes());
        assert_eq!(bytes.len(), header.len() + 4 * 12);
        let read = read_depth_pfm(&path).unwrap();
        assert_eq!((read.width_px, read.height_px), (4, 3));
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&read.pixels), bits(&frame.depth_m));
        assert_eq!(read.pixels[3], 79.9);
    }

    #[test]
    fn readers_name_what_is_wrong() {
        let d = dir("bad");
        let path = d.join("short.pfm");
        std::fs::write(&path, b"Pf\n4 3\n-1.0\n\0\0\0\0").unwrap();
        let e = read_depth_pfm(&path).unwrap_err().to_string();
        assert!(e.contains("4 data bytes for 4x3"), "{e}");
        std::fs::write(&path, b"PF\n1 1\n-1.0\n\0\0\0\0\0\0\0\0\0\0\0\0").unwrap();
        let e = read_depth_pfm(&path).unwrap_err().to_string();
        assert!(e.contains("greyscale"), "{e}");
        let png = d.join("colour.png");
        synthetic()
            .colour_picture()
            .unwrap()
            .save_png(&png)
            .unwrap();
        let e = read_depth_mm_png(&png).unwrap_err().to_string();
        assert!(e.contains("16-bit greyscale"), "{e}");
    }

    /// A real frame (lavapipe): the PNG's millimetres are round(1000 * depth_m) of the
    /// PFM's metres, pixel by pixel.
    #[test]
    fn a_rendered_frame_exports_consistent_depths() {
        let gpu = match Gpu::headless() {
            Ok(gpu) => gpu,
            Err(e) => {
                println!("skipped: no GPU adapter ({e})");
                return;
            }
        };
        let scene = crate::scene::Scene::generate(crate::scene::Tier::Farm, 1).unwrap();
        let (_, ugv) = crate::mission::start_poses(&scene).unwrap();
        let config = RenderConfig {
            intrinsics: Intrinsics::PAPER.at_resolution(160, 120),
            ..RenderConfig::default()
        };
        let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &scene, config).unwrap();
        let frame = renderer.render(&[ugv]).unwrap().remove(0);
        let d = dir("rendered");
        save_sensor_files(&frame, &d).unwrap();
        let mm = read_depth_mm_png(&d.join("depth_mm.png")).unwrap();
        let m = read_depth_pfm(&d.join("depth_m.pfm")).unwrap();
        assert_eq!(m.pixels.len(), 160 * 120);
        let (mut hits, mut beyond) = (0, 0);
        for (k, (mm, z)) in mm.pixels.iter().zip(&m.pixels).enumerate() {
            assert_eq!(z.to_bits(), frame.depth_m[k].to_bits(), "pixel {k}");
            if *z > 0.0 && *z <= DEPTH_MM_MAX_M {
                assert_eq!(*mm, (1000.0 * z).round() as u16, "pixel {k}: {z} m");
                hits += 1;
            } else {
                assert_eq!(*mm, 0, "pixel {k}: {z} m");
                beyond += usize::from(*z > 0.0);
            }
        }
        assert!(hits > 1000, "{hits} returns");
        // The pixel at the image centre, as a person would check it.
        let centre = (60 * 160 + 80) as usize;
        let z = frame.depth_at(80, 60).unwrap();
        assert_eq!(mm.pixels[centre], depth_to_mm(z));
        println!("{hits} returns, {beyond} beyond 65.535 m; centre {z} m");
    }
}
