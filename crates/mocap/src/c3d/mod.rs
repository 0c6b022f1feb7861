//! C3D files (<https://www.c3d.org/>): header, parameters, 3D points, analog channels,
//! events and force platforms.
//!
//! Written from the C3D User Guide (c3d.org, 2008 edition and its errata). What is read:
//!
//! * **processor types** Intel (84), DEC (85; VAX F_floating floats converted exactly) and
//!   MIPS/SGI (86; big-endian), from byte 4 of the parameter section;
//! * **integer and float storage** (a negative `POINT:SCALE` means float);
//! * **points**: coordinates (× `POINT:SCALE` for integer files) in `POINT:UNITS`; the fourth
//!   word (converted to a 16-bit integer for float files) is negative for an invalid sample
//!   (→ NaN coordinates, residual −1), otherwise its low byte × |`POINT:SCALE`| is the
//!   residual and its high byte the camera mask;
//! * **analog**: `value = (raw − OFFSET[c]) × SCALE[c] × GEN_SCALE`, raw read as signed or
//!   unsigned 16-bit integers according to `ANALOG:FORMAT` (`"UNSIGNED"`, else signed), or as
//!   floats; offsets of unsigned files are read as unsigned;
//! * **labels** `POINT:LABELS`, `LABELS2`, `LABELS3`, ... (more than 255 points) and the same
//!   for `ANALOG`; the names used ([`C3d::point_labels`], [`Analog::labels`]) are the labels
//!   trimmed, an empty one named `M017` (`A017` for a channel: the letter and the 1-based
//!   index in three digits), and a repeated one renamed `RKNE_2`, `RKNE_3`, ... in file order
//!   (the first keeps its name), each with a warning; the labels as written stay in
//!   [`C3d::point_file_labels`] / [`Analog::file_labels`] and the descriptions by index;
//! * **events** of the `EVENT` group (`TIMES` as minutes, seconds) and of the header.
//!
//! Lenient where real files break the spec, with a message in [`C3d::warnings`]:
//! missing `POINT:UNITS` → `"mm"`; missing `ANALOG:RATE` → `POINT:RATE` × analog samples per
//! frame of the header; missing `POINT:RATE` → the header's frame rate; missing
//! `POINT:SCALE` → the header's scale; `ANALOG:SCALE`/`OFFSET` shorter than the channel count
//! → 1 and 0 for the rest; missing `GEN_SCALE` → 1; fewer labels than points → `"P<n>"` /
//! `"A<n>"`. Anything that would make the numbers wrong (truncated data, unknown processor,
//! zero scale on integer points) is an error naming the byte offset.
//!
//! Where the sources disagree, as ezc3d and the C3D User Guide decide (each with a warning):
//! the **frame count** is `POINT:FRAMES` (else the header's last − first + 1), the **analog
//! samples per frame** ⌊`ANALOG:RATE` / `POINT:RATE`⌋ (else header word 10, else word 3 ÷
//! `ANALOG:USED`), each checked against the data size (see `decide_layout`); the **parameter
//! list** is read to its end marker even past the declared block count (up to the data
//! start); **unit names** may be truncated (`'mete'`, see [`length_unit_exp10`]).
//!
//! **Implausible marker samples** (a coordinate beyond ±100 m or not finite, or a stretch
//! moving faster than 50 m/s away from the rest of the trajectory) are set missing (NaN,
//! residual −1) with one warning per marker listing the frames as ranges; points listed in
//! `POINT:ANGLES`, `FORCES`, `MOMENTS`, `POWERS`, `SCALARS`, `REACTIONS` are not markers and
//! only lose non-finite samples. See `clean_points`. Marker samples at exactly (0, 0, 0) in a
//! marker with data elsewhere stay in `points` (as ezc3d has them) but are missing in
//! [`C3d::to_marker_set`], with [`C3d::zero_filled_warning`] for the callers to show.

mod bytes;
mod params;
pub mod platform;

pub use bytes::{dec_f_to_f64, Processor};
pub use params::{Group, ParamData, Parameter, Parameters};
pub use platform::{ForcePlatform, PlatformData, PlatformType};

use crate::error::{MocapError, Result};
use crate::markers::{length_unit_exp10, MarkerSet};
use crate::sto::Storage;
use bytes::Bytes;
use std::path::{Path, PathBuf};

/// The 512-byte C3D header (block 1), decoded.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// 1-based block number where the parameter section starts.
    pub parameter_block: u8,
    /// Number of 3D points per frame.
    pub n_points: u16,
    /// Analog measurements per 3D frame (channels × samples per frame).
    pub n_analog_per_frame: u16,
    /// First frame number (1-based).
    pub first_frame: u16,
    /// Last frame number.
    pub last_frame: u16,
    /// Maximum interpolation gap (frames).
    pub max_gap: u16,
    /// Point scale factor (negative: float storage).
    pub scale: f64,
    /// 1-based block where the 3D/analog data start.
    pub data_start_block: u16,
    /// Analog samples per 3D frame.
    pub analog_samples_per_frame: u16,
    /// 3D frame rate in Hz.
    pub frame_rate: f64,
    /// Header events (time in s, label, displayed flag).
    pub events: Vec<(f64, String, bool)>,
}

/// How point and analog values are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StorageFormat {
    /// 16-bit integers (points scaled by `POINT:SCALE`).
    Integer,
    /// 32-bit floats.
    Float,
}

/// Where an event came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventSource {
    /// The `EVENT` parameter group.
    EventGroup,
    /// The header's event table.
    Header,
}

/// A time event (foot strike, take-off, ...).
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Label, e.g. `"Foot Strike"`.
    pub label: String,
    /// Context, e.g. `"Left"` (empty if not given).
    pub context: String,
    /// Time in seconds from the start of the recording as the file states it.
    pub time_s: f64,
    /// Description (empty if not given).
    pub description: String,
    /// Where it was read from.
    pub source: EventSource,
}

/// Analog channels.
#[derive(Debug, Clone, PartialEq)]
pub struct Analog {
    /// Sampling rate in Hz.
    pub rate_hz: f64,
    /// Samples per 3D frame.
    pub samples_per_frame: usize,
    /// Channel names: `ANALOG:LABELS`, `LABELS2`, ... trimmed, made unique and non-empty as
    /// the point labels are (empty → `A017`; repeats → `RGLU_2`, ...).
    pub labels: Vec<String>,
    /// Channel labels exactly as the file writes them (repeats and empty labels kept).
    pub file_labels: Vec<String>,
    /// Channel descriptions.
    pub descriptions: Vec<String>,
    /// Units as written in `ANALOG:UNITS` (may be empty or wrong; see the platform module).
    pub units: Vec<String>,
    /// Per-channel scale (`ANALOG:SCALE`).
    pub scale: Vec<f64>,
    /// Per-channel offset (`ANALOG:OFFSET`).
    pub offset: Vec<f64>,
    /// `ANALOG:GEN_SCALE`.
    pub gen_scale: f64,
    /// True if the raw integers are unsigned (`ANALOG:FORMAT` = `UNSIGNED`).
    pub unsigned: bool,
    /// `samples[channel][sample]`, scaled values in the channel's units.
    pub samples: Vec<Vec<f64>>,
}

/// A C3D file read into memory.
#[derive(Debug, Clone, PartialEq)]
pub struct C3d {
    /// The file.
    pub source: PathBuf,
    /// Processor type of the file.
    pub processor: Processor,
    /// The header block.
    pub header: Header,
    /// All parameters.
    pub parameters: Parameters,
    /// Integer or float data.
    pub storage: StorageFormat,
    /// 3D frame rate in Hz (`POINT:RATE`, else the header's).
    pub point_rate_hz: f64,
    /// Number of the first frame (1-based, from the header).
    pub first_frame: usize,
    /// Number of frames.
    pub n_frames: usize,
    /// `POINT:SCALE` (or the header's).
    pub point_scale: f64,
    /// `POINT:UNITS` (or `"mm"` when missing).
    pub point_units: String,
    /// Point names: the labels of the file, trimmed, made unique and non-empty (see the module
    /// docs: an empty label becomes `M` + its 1-based index in three digits, `M017`; the
    /// second, third, ... point with a label already used becomes `RKNE_2`, `RKNE_3`, ... in
    /// file order, the first keeping its name). Every consumer (marker set, TRC) uses these.
    pub point_labels: Vec<String>,
    /// Point labels exactly as the file writes them (trailing blanks removed; repeats and empty
    /// labels kept), index for index with `point_labels`. To find every point the file labels
    /// `RKNE`, whatever its unique name, use [`C3d::points_labelled`] or [`C3d::find_point`].
    pub point_file_labels: Vec<String>,
    /// Point descriptions (may be shorter than the labels).
    pub point_descriptions: Vec<String>,
    /// `points[point][frame]` = `[x, y, z]` in `point_units`, NaN for an invalid sample.
    pub points: Vec<Vec<[f64; 3]>>,
    /// `residuals[point][frame]`, in `point_units`; −1 for an invalid sample.
    pub residuals: Vec<Vec<f64>>,
    /// `camera_masks[point][frame]`: bit k set if camera k+1 saw the point.
    pub camera_masks: Vec<Vec<u8>>,
    /// Analog channels.
    pub analog: Analog,
    /// Events of the EVENT group, then of the header (header events that duplicate an EVENT
    /// group event, same label and time within 1e-4 s, are not repeated).
    pub events: Vec<Event>,
    /// Everything the reader had to assume or skip.
    pub warnings: Vec<String>,
}

/// Reads a C3D file.
pub fn read(path: &Path) -> Result<C3d> {
    let data = std::fs::read(path)
        .map_err(|e| MocapError::file(path, format!("cannot read the file: {e}")))?;
    parse(path, &data)
}

fn trimmed_ascii(b: &[u8]) -> String {
    b.iter()
        .map(|&c| {
            if (32..127).contains(&c) {
                c as char
            } else {
                ' '
            }
        })
        .collect::<String>()
        .trim()
        .to_string()
}

/// Parses C3D bytes (`path` is used in messages only).
pub fn parse(path: &Path, data: &[u8]) -> Result<C3d> {
    let b = Bytes { data, path };
    let mut warnings = Vec::new();
    if data.len() < 512 {
        return Err(b.err(
            0,
            format!(
                "expected at least a 512-byte header, the file has {} bytes",
                data.len()
            ),
        ));
    }
    let pblock = data[0];
    if data[1] != 0x50 {
        return Err(b.err(
            1,
            format!(
                "expected the C3D key 0x50 in byte 2 of the header, found 0x{:02x}: not a C3D file",
                data[1]
            ),
        ));
    }
    if pblock == 0 {
        return Err(b.err(
            0,
            "the parameter block number is 0 (expected 1-based, usually 2)",
        ));
    }
    let pstart = (pblock as usize - 1) * 512;
    let phead = b.slice(pstart, 4, "the parameter section header")?;
    let processor = Processor::from_byte(phead[3]).ok_or_else(|| {
        b.err(
            pstart + 3,
            format!(
                "unknown processor type {} (expected 84 Intel, 85 DEC or 86 MIPS)",
                phead[3]
            ),
        )
    })?;
    let n_pblocks = phead[2] as usize;
    let p = processor;
    let w = |word: usize| -> u16 { p.u16([data[2 * (word - 1)], data[2 * (word - 1) + 1]]) };
    let fl = |word: usize| -> f64 {
        let o = 2 * (word - 1);
        p.f32([data[o], data[o + 1], data[o + 2], data[o + 3]])
    };
    let n_events = (w(151) as usize).min(18);
    let mut hevents = Vec::new();
    for i in 0..n_events {
        let t = fl(153 + 2 * i);
        let label = trimmed_ascii(&data[396 + 4 * i..400 + 4 * i]);
        let shown = data[376 + i] != 0;
        if t.is_finite() {
            hevents.push((t, label, shown));
        }
    }
    let header = Header {
        parameter_block: pblock,
        n_points: w(2),
        n_analog_per_frame: w(3),
        first_frame: w(4),
        last_frame: w(5),
        max_gap: w(6),
        scale: fl(7),
        data_start_block: w(9),
        analog_samples_per_frame: w(10),
        frame_rate: fl(11),
        events: hevents,
    };
    // the parameter list may run past its declared blocks, up to the data start
    let dstart_hdr = (header.data_start_block as usize).saturating_sub(1) * 512;
    let plimit = if dstart_hdr > pstart { dstart_hdr } else { data.len() };
    let parameters =
        params::parse_parameters(&b, processor, pstart, n_pblocks, plimit, &mut warnings)?;
    let prm = |g: &str, n: &str| parameters.get(g, n);

    // --- points: counts, rate, scale, units
    let n_points = match prm("POINT", "USED").and_then(|q| q.as_u16s().first().copied()) {
        Some(u) => {
            if u as u16 != header.n_points {
                warnings.push(format!(
                    "POINT:USED = {u} differs from the header's {} points; POINT:USED is used",
                    header.n_points
                ));
            }
            u as usize
        }
        None => {
            warnings.push(format!(
                "POINT:USED missing; the header's {} points are used",
                header.n_points
            ));
            header.n_points as usize
        }
    };
    if n_points > 1_000_000 {
        return Err(MocapError::byte(
            path,
            parameters.offset_of("POINT", "USED"),
            format!(
                "{n_points} points: more than any C3D writer produces (at most 1,000,000 accepted)"
            ),
        ));
    }
    let point_rate_hz = match prm("POINT", "RATE").and_then(|q| q.first_f64()) {
        Some(r) if r.is_finite() && r > 0.0 => r,
        _ => {
            warnings.push(format!(
                "POINT:RATE missing or not positive; the header's frame rate {} Hz is used",
                header.frame_rate
            ));
            header.frame_rate
        }
    };
    if !(point_rate_hz.is_finite() && point_rate_hz > 0.0) {
        return Err(b.err(
            20,
            format!("no usable frame rate: POINT:RATE and the header give {point_rate_hz} Hz"),
        ));
    }
    let point_scale = match prm("POINT", "SCALE").and_then(|q| q.first_f64()) {
        Some(s) if s.is_finite() => s,
        _ => {
            warnings.push(format!(
                "POINT:SCALE missing; the header's scale {} is used",
                header.scale
            ));
            header.scale
        }
    };
    if !point_scale.is_finite() {
        return Err(b.err(12, "POINT:SCALE is not a finite number"));
    }
    let storage = if point_scale < 0.0 {
        StorageFormat::Float
    } else {
        StorageFormat::Integer
    };
    if storage == StorageFormat::Integer && point_scale == 0.0 && n_points > 0 {
        return Err(b.err(
            12,
            "POINT:SCALE is 0 for integer data: the coordinates cannot be scaled",
        ));
    }
    let point_units = match prm("POINT", "UNITS").map(|q| q.as_strings()) {
        Some(v) if v.first().is_some_and(|s| !s.is_empty()) => v[0].clone(),
        _ => {
            warnings.push("POINT:UNITS missing; assumed \"mm\"".into());
            "mm".into()
        }
    };
    let mut point_labels = parameters.strings_continued("POINT", "LABELS");
    if point_labels.len() < n_points {
        warnings.push(format!(
            "{} point labels for {n_points} points; the others are named P<n>",
            point_labels.len()
        ));
        for i in point_labels.len()..n_points {
            point_labels.push(format!("P{}", i + 1));
        }
    }
    point_labels.truncate(n_points);
    let point_file_labels = point_labels;
    let point_labels = unique_names(&point_file_labels, "M", "point", &mut warnings);
    let mut point_descriptions = parameters.strings_continued("POINT", "DESCRIPTIONS");
    point_descriptions.truncate(n_points);

    // --- analog layout
    let hdr_total = header.n_analog_per_frame as usize;
    let n_channels = match prm("ANALOG", "USED").and_then(|q| q.as_u16s().first().copied()) {
        Some(u) => u as usize,
        None => {
            if hdr_total > 0 {
                let spf = header.analog_samples_per_frame.max(1) as usize;
                warnings.push(format!(
                    "ANALOG:USED missing; {} channels derived from the header",
                    hdr_total / spf
                ));
                hdr_total / spf
            } else {
                0
            }
        }
    };
    if n_channels > 1_000_000 {
        return Err(MocapError::byte(
            path,
            parameters.offset_of("ANALOG", "USED"),
            format!("{n_channels} analog channels: at most 1,000,000 accepted"),
        ));
    }
    let analog_rate_param = prm("ANALOG", "RATE")
        .and_then(|q| q.first_f64())
        .filter(|r| r.is_finite() && *r > 0.0);
    let unsigned = prm("ANALOG", "FORMAT")
        .and_then(|q| q.as_strings().first().cloned())
        .is_some_and(|s| s.trim().eq_ignore_ascii_case("UNSIGNED"));
    let mut scale = prm("ANALOG", "SCALE")
        .map(|q| q.as_f64s())
        .unwrap_or_default();
    if n_channels > 0 && scale.len() < n_channels {
        warnings.push(format!(
            "ANALOG:SCALE has {} values for {n_channels} channels; 1 is used for the rest",
            scale.len()
        ));
    }
    scale.resize(n_channels.max(scale.len()), 1.0);
    scale.truncate(n_channels);
    let mut offset: Vec<f64> = match prm("ANALOG", "OFFSET") {
        Some(q) => match (&q.data, unsigned) {
            (ParamData::Int(v), true) => v.iter().map(|&x| x as u16 as f64).collect(),
            _ => q.as_f64s(),
        },
        None => Vec::new(),
    };
    if n_channels > 0 && offset.len() < n_channels {
        warnings.push(format!(
            "ANALOG:OFFSET has {} values for {n_channels} channels; 0 is used for the rest",
            offset.len()
        ));
    }
    offset.resize(n_channels.max(offset.len()), 0.0);
    offset.truncate(n_channels);
    let gen_scale = match prm("ANALOG", "GEN_SCALE").and_then(|q| q.first_f64()) {
        Some(g) if g.is_finite() => g,
        _ => {
            if n_channels > 0 {
                warnings.push("ANALOG:GEN_SCALE missing; 1 is used".into());
            }
            1.0
        }
    };
    let mut alabels = parameters.strings_continued("ANALOG", "LABELS");
    if alabels.len() < n_channels {
        warnings.push(format!(
            "{} analog labels for {n_channels} channels; the others are named A<n>",
            alabels.len()
        ));
        for i in alabels.len()..n_channels {
            alabels.push(format!("A{}", i + 1));
        }
    }
    alabels.truncate(n_channels);
    let analog_file_labels = alabels;
    let alabels = unique_names(&analog_file_labels, "A", "analog", &mut warnings);
    let mut adesc = parameters.strings_continued("ANALOG", "DESCRIPTIONS");
    adesc.truncate(n_channels);
    let mut aunits = parameters.strings_continued("ANALOG", "UNITS");
    aunits.truncate(n_channels);

    // --- frames and data layout
    let (first, last) = (header.first_frame as usize, header.last_frame as usize);
    let data_block = header.data_start_block as usize;
    if data_block == 0 {
        return Err(b.err(
            16,
            "the data start block is 0 (expected a 1-based block number)",
        ));
    }
    if let Some(ds) = prm("POINT", "DATA_START").and_then(|q| q.as_u16s().first().copied()) {
        if ds as usize != data_block {
            warnings.push(format!("POINT:DATA_START = {ds} differs from the header's data block {data_block}; the header is used"));
        }
    }
    let dstart = (data_block - 1) * 512;
    let elem = if storage == StorageFormat::Float {
        4
    } else {
        2
    };
    let layout = decide_layout(&LayoutInputs {
        first,
        last,
        point_frames: prm("POINT", "FRAMES").and_then(|q| q.as_u16s().first().copied()),
        hdr_total,
        hdr_spf: header.analog_samples_per_frame as usize,
        n_points,
        n_channels,
        point_rate_hz,
        analog_rate_hz: analog_rate_param,
        elem,
        data_bytes: data.len().saturating_sub(dstart),
        tail: data.get(dstart..).unwrap_or(&[]),
    })
    .map_err(|m| b.err(4, m))?;
    warnings.extend(layout.warnings.iter().cloned());
    let (n_frames, samples_per_frame) = match (layout.n_frames, layout.samples_per_frame) {
        (Some(f), Some(s)) => (f, s),
        _ => {
            let frame_bytes = layout.frame_bytes;
            let n_frames = layout.wanted_frames;
            let complete = data
                .len()
                .saturating_sub(dstart)
                .checked_div(frame_bytes)
                .unwrap_or(n_frames);
            return Err(MocapError::byte(path, (dstart + complete * frame_bytes) as u64, format!(
                "the file ends inside frame {} of {n_frames} ({frame_bytes} bytes per frame from byte {dstart}): truncated data{}",
                complete + 1, layout.why
            )));
        }
    };
    let analog_rate_hz = match analog_rate_param {
        Some(r) => r,
        None => {
            let r = point_rate_hz * samples_per_frame as f64;
            if n_channels > 0 {
                warnings.push(format!("ANALOG:RATE missing; {r} Hz assumed (POINT:RATE x {samples_per_frame} samples per frame)"));
            }
            r
        }
    };
    if n_channels > 0
        && (analog_rate_hz / point_rate_hz - samples_per_frame as f64).abs()
            > 1e-3 * samples_per_frame as f64
    {
        warnings.push(format!(
            "ANALOG:RATE {analog_rate_hz} Hz / POINT:RATE {point_rate_hz} Hz differs from the {samples_per_frame} analog samples per frame stored; the stored layout is used"
        ));
    }
    let per_frame_values = 4 * n_points + n_channels * samples_per_frame;
    let frame_bytes = per_frame_values * elem;
    let abs_scale = point_scale.abs();
    let mut points: Vec<Vec<[f64; 3]>> = (0..n_points)
        .map(|_| Vec::with_capacity(n_frames))
        .collect();
    let mut residuals: Vec<Vec<f64>> = (0..n_points)
        .map(|_| Vec::with_capacity(n_frames))
        .collect();
    let mut camera_masks: Vec<Vec<u8>> = (0..n_points)
        .map(|_| Vec::with_capacity(n_frames))
        .collect();
    let n_asamples = n_frames * samples_per_frame;
    let mut samples: Vec<Vec<f64>> = (0..n_channels)
        .map(|_| Vec::with_capacity(n_asamples))
        .collect();
    let factor: Vec<f64> = scale.iter().map(|s| s * gen_scale).collect();
    let mut pos = dstart;
    for _f in 0..n_frames {
        let frame = &data[pos..pos + frame_bytes];
        match storage {
            StorageFormat::Integer => {
                for pt in 0..n_points {
                    let o = 8 * pt;
                    let x = p.i16([frame[o], frame[o + 1]]) as f64;
                    let y = p.i16([frame[o + 2], frame[o + 3]]) as f64;
                    let z = p.i16([frame[o + 4], frame[o + 5]]) as f64;
                    let word = p.i16([frame[o + 6], frame[o + 7]]);
                    push_point(
                        pt,
                        [x * point_scale, y * point_scale, z * point_scale],
                        word as i32,
                        abs_scale,
                        &mut points,
                        &mut residuals,
                        &mut camera_masks,
                    );
                }
                let a0 = 8 * n_points;
                for s in 0..samples_per_frame {
                    for (c, ch) in samples.iter_mut().enumerate() {
                        let o = a0 + 2 * (s * n_channels + c);
                        let raw = if unsigned {
                            p.u16([frame[o], frame[o + 1]]) as f64
                        } else {
                            p.i16([frame[o], frame[o + 1]]) as f64
                        };
                        ch.push((raw - offset[c]) * factor[c]);
                    }
                }
            }
            StorageFormat::Float => {
                for pt in 0..n_points {
                    let o = 16 * pt;
                    let g = |k: usize| {
                        p.f32([
                            frame[o + k],
                            frame[o + k + 1],
                            frame[o + k + 2],
                            frame[o + k + 3],
                        ])
                    };
                    let (x, y, z, r) = (g(0), g(4), g(8), g(12));
                    // the fourth value is an integer word stored as a float
                    let word = if r.is_finite() {
                        (r as i64).clamp(i16::MIN as i64, i16::MAX as i64) as i32
                    } else {
                        -1
                    };
                    push_point(
                        pt,
                        [x, y, z],
                        word,
                        abs_scale,
                        &mut points,
                        &mut residuals,
                        &mut camera_masks,
                    );
                }
                let a0 = 16 * n_points;
                for s in 0..samples_per_frame {
                    for (c, ch) in samples.iter_mut().enumerate() {
                        let o = a0 + 4 * (s * n_channels + c);
                        let raw = p.f32([frame[o], frame[o + 1], frame[o + 2], frame[o + 3]]);
                        ch.push((raw - offset[c]) * factor[c]);
                    }
                }
            }
        }
        pos += frame_bytes;
    }

    // --- implausible point samples → missing
    let non_markers: Vec<String> = ["ANGLES", "FORCES", "MOMENTS", "POWERS", "SCALARS", "REACTIONS"]
        .iter()
        .flat_map(|n| parameters.strings_continued("POINT", n))
        .map(|l| l.trim().to_string())
        .filter(|l| !l.is_empty())
        .collect();
    let is_marker: Vec<bool> = point_file_labels
        .iter()
        .map(|l| !non_markers.iter().any(|n| n == l.trim()))
        .collect();
    clean_points(
        &mut PointsRef {
            points: &mut points,
            residuals: &mut residuals,
            masks: &mut camera_masks,
        },
        &CleanSpec {
            names: &point_labels,
            is_marker: &is_marker,
            rate_hz: point_rate_hz,
            unit_m: length_unit_exp10(&point_units).map_or(1e-3, |e| 10f64.powi(e)),
            units: if length_unit_exp10(&point_units).is_some() { &point_units } else { "mm" },
            first_frame: first,
        },
        &mut warnings,
    );

    // --- events
    let mut events = Vec::new();
    if parameters.has_group("EVENT") {
        let labels = parameters
            .get("EVENT", "LABELS")
            .map(|q| q.as_strings())
            .unwrap_or_default();
        let contexts = parameters
            .get("EVENT", "CONTEXTS")
            .map(|q| q.as_strings())
            .unwrap_or_default();
        let descs = parameters
            .get("EVENT", "DESCRIPTIONS")
            .map(|q| q.as_strings())
            .unwrap_or_default();
        let times = parameters
            .get("EVENT", "TIMES")
            .map(|q| q.as_f64s())
            .unwrap_or_default();
        let used = parameters
            .get("EVENT", "USED")
            .and_then(|q| q.as_u16s().first().copied())
            .map(|u| u as usize);
        let n = used.unwrap_or(labels.len()).min(times.len() / 2);
        if used.is_some_and(|u| u > n) {
            warnings.push(format!(
                "EVENT:USED = {} but EVENT:TIMES holds {} events",
                used.unwrap_or(0),
                times.len() / 2
            ));
        }
        for i in 0..n {
            let t = 60.0 * times[2 * i] + times[2 * i + 1];
            events.push(Event {
                label: labels.get(i).cloned().unwrap_or_default(),
                context: contexts.get(i).cloned().unwrap_or_default(),
                time_s: t,
                description: descs.get(i).cloned().unwrap_or_default(),
                source: EventSource::EventGroup,
            });
        }
    }
    for (t, l, _) in &header.events {
        if !events.iter().any(|e| {
            e.source == EventSource::EventGroup
                && (e.time_s - t).abs() < 1e-4
                && (e.label.is_empty() || e.label.starts_with(l.as_str()))
        }) {
            events.push(Event {
                label: l.clone(),
                context: String::new(),
                time_s: *t,
                description: String::new(),
                source: EventSource::Header,
            });
        }
    }

    Ok(C3d {
        source: path.to_path_buf(),
        processor,
        header,
        parameters,
        storage,
        point_rate_hz,
        first_frame: first,
        n_frames,
        point_scale,
        point_units,
        point_labels,
        point_file_labels,
        point_descriptions,
        points,
        residuals,
        camera_masks,
        analog: Analog {
            rate_hz: analog_rate_hz,
            samples_per_frame,
            labels: alabels,
            file_labels: analog_file_labels,
            descriptions: adesc,
            units: aunits,
            scale,
            offset,
            gen_scale,
            unsigned,
            samples,
        },
        events,
        warnings,
    })
}

#[inline]
#[allow(clippy::too_many_arguments)]
fn push_point(
    pt: usize,
    xyz: [f64; 3],
    word: i32,
    abs_scale: f64,
    points: &mut [Vec<[f64; 3]>],
    residuals: &mut [Vec<f64>],
    masks: &mut [Vec<u8>],
) {
    if word < 0 {
        points[pt].push([f64::NAN; 3]);
        residuals[pt].push(-1.0);
        masks[pt].push(0);
    } else {
        points[pt].push(xyz);
        residuals[pt].push((word & 0xff) as f64 * abs_scale);
        masks[pt].push(((word >> 8) & 0xff) as u8);
    }
}

impl Event {
    /// The label, or the context when the label is empty (Motion Analysis files store
    /// "Take-Off" and "Landing" as contexts with empty labels).
    pub fn name(&self) -> &str {
        if self.label.is_empty() {
            &self.context
        } else {
            &self.label
        }
    }
}

impl C3d {
    /// Power of ten from `point_units` to metres (an unknown unit is an error).
    pub fn length_exp10(&self) -> Result<i32> {
        length_unit_exp10(&self.point_units).ok_or_else(|| {
            MocapError::byte(
                &self.source,
                self.parameters.offset_of("POINT", "UNITS"),
                format!(
                    "POINT:UNITS is '{}': expected mm, cm or m (also spelt out or truncated: 'mete', 'millim', 'centimet', ...)",
                    self.point_units
                ),
            )
        })
    }

    /// Metres per unit of `point_units` (1e-3 for mm).
    pub fn length_scale(&self) -> Result<f64> {
        Ok(10f64.powi(self.length_exp10()?))
    }

    /// Time of frame `i` (0-based) in seconds: `(first_frame - 1 + i) / point_rate_hz`,
    /// so a file starting at frame 1 starts at t = 0.
    pub fn frame_time(&self, i: usize) -> f64 {
        (self.first_frame as f64 - 1.0 + i as f64) / self.point_rate_hz
    }

    /// Per point (in `point_labels` order): whether it is a model output, not a marker (listed
    /// in `POINT:ANGLES`, `FORCES`, `MOMENTS`, `POWERS`, `SCALARS` or `REACTIONS`, as Vicon
    /// Nexus and pyCGM2 store Plug-in Gait's angles and kinetics).
    pub fn point_is_model_output(&self) -> Vec<bool> {
        let outputs: Vec<String> = ["ANGLES", "FORCES", "MOMENTS", "POWERS", "SCALARS", "REACTIONS"]
            .iter()
            .flat_map(|n| self.parameters.strings_continued("POINT", n))
            .map(|l| l.trim().to_string())
            .filter(|l| !l.is_empty())
            .collect();
        self.point_file_labels
            .iter()
            .map(|l| outputs.iter().any(|n| n == l.trim()))
            .collect()
    }

    /// [`C3d::to_marker_set`] without the model outputs ([`C3d::point_is_model_output`]);
    /// also returns how many points were left out.
    pub fn to_marker_set_markers_only(&self) -> Result<(MarkerSet, usize)> {
        let mut m = self.to_marker_set()?;
        let out = self.point_is_model_output();
        let n = out.iter().filter(|&&o| o).count();
        if n > 0 {
            let mut keep = out.iter().map(|&o| !o);
            m.labels.retain(|_| keep.next().unwrap_or(true));
            let mut keep = out.iter().map(|&o| !o);
            m.positions.retain(|_| keep.next().unwrap_or(true));
        }
        Ok((m, n))
    }

    /// The points as a [`MarkerSet`] in metres (invalid samples NaN), with frame numbers
    /// `first_frame..` and times from [`C3d::frame_time`].
    pub fn to_marker_set(&self) -> Result<MarkerSet> {
        let k = self.length_scale()?;
        let zero = self.zero_filled_samples();
        let mut m = MarkerSet {
            source: self.source.clone(),
            rate_hz: self.point_rate_hz,
            frame_numbers: (0..self.n_frames)
                .map(|i| (self.first_frame + i) as i64)
                .collect(),
            time: (0..self.n_frames).map(|i| self.frame_time(i)).collect(),
            labels: self.point_labels.clone(),
            positions: self
                .points
                .iter()
                .map(|p| p.iter().map(|v| [v[0] * k, v[1] * k, v[2] * k]).collect())
                .collect(),
            file_units: self.point_units.clone(),
        };
        for (p, frames) in &zero {
            for &f in frames {
                m.positions[*p][f] = [f64::NAN; 3];
            }
        }
        Ok(m)
    }

    /// Marker samples written as exactly (0, 0, 0) in a marker that has data elsewhere (a gap
    /// some writers fill with zeros, with a valid residual): `(point index, frames)`, model
    /// outputs ([`C3d::point_is_model_output`]) left out. [`C3d::to_marker_set`] reads them as
    /// missing; the raw `points` keep them, as ezc3d does.
    pub fn zero_filled_samples(&self) -> Vec<(usize, Vec<usize>)> {
        let outputs = self.point_is_model_output();
        self.points
            .iter()
            .enumerate()
            .filter(|(i, _)| !outputs.get(*i).copied().unwrap_or(false))
            .map(|(i, p)| (i, crate::markers::zero_filled_frames(p)))
            .filter(|(_, f)| !f.is_empty())
            .collect()
    }

    /// A warning naming the markers of [`C3d::zero_filled_samples`], if any.
    pub fn zero_filled_warning(&self) -> Option<String> {
        let z = self.zero_filled_samples();
        if z.is_empty() {
            return None;
        }
        let total: usize = z.iter().map(|(_, f)| f.len()).sum();
        let names: Vec<String> = z.iter().take(6).map(|(p, f)| format!("{} ({})", self.point_labels[*p], f.len())).collect();
        Some(format!(
            "{}: {total} marker samples are exactly (0, 0, 0) in markers that have data elsewhere: read as missing (a gap written as zeros): {}{}",
            self.source.display(),
            names.join(", "),
            if z.len() > 6 { format!(" and {} more markers", z.len() - 6) } else { String::new() }
        ))
    }

    /// The analog channels as a table at the analog rate: time starts at the first frame's
    /// time, labels are the channel labels (repeated labels get a `_2`, `_3` suffix so that
    /// every column can be found by name), values in the channels' own units.
    pub fn analog_storage(&self) -> Storage {
        let a = &self.analog;
        let t0 = self.frame_time(0);
        let n = a.samples.first().map_or(0, |s| s.len());
        let mut labels: Vec<String> = Vec::with_capacity(a.labels.len());
        for l in &a.labels {
            let mut name = if l.is_empty() {
                "A".to_string()
            } else {
                l.replace([' ', '\t', ','], "_")
            };
            let base = name.clone();
            let mut k = 2;
            while labels.contains(&name) {
                name = format!("{base}_{k}");
                k += 1;
            }
            labels.push(name);
        }
        Storage {
            source: self.source.clone(),
            name: "analog".into(),
            in_degrees: None,
            header: vec![("DataRate".into(), crate::textio::fmt_f64(a.rate_hz))],
            labels,
            time: (0..n).map(|i| t0 + i as f64 / a.rate_hz).collect(),
            columns: a.samples.clone(),
        }
    }

    /// Index of the analog channel with this name (`RGLU`, `RGLU_2`, ... see [`Analog::labels`]).
    pub fn analog_index(&self, label: &str) -> Option<usize> {
        self.analog.labels.iter().position(|l| l == label)
    }

    /// Indices (file order) of every analog channel whose label *as written in the file* is
    /// `label` (compared trimmed), i.e. all the repeats whatever their unique names.
    pub fn analog_channels_labelled(&self, label: &str) -> Vec<usize> {
        let l = label.trim();
        (0..self.analog.file_labels.len())
            .filter(|&i| self.analog.file_labels[i].trim() == l)
            .collect()
    }

    /// Indices (file order) of every point whose label *as written in the file* is `label`
    /// (compared trimmed): for a label the file repeats (`RKNE` twice) both points, named
    /// `RKNE` and `RKNE_2` in [`C3d::point_labels`]; pick among them by
    /// [`C3d::point_descriptions`] (or use [`C3d::find_point`]).
    pub fn points_labelled(&self, label: &str) -> Vec<usize> {
        let l = label.trim();
        (0..self.point_file_labels.len())
            .filter(|&i| self.point_file_labels[i].trim() == l)
            .collect()
    }

    /// The point with file label `label` and, if given, description `description` (trimmed,
    /// case-insensitive). Without a description the label must name one point only. A unique
    /// name (`RKNE_2`) is also accepted as `label`. The error lists the candidates.
    pub fn find_point(&self, label: &str, description: Option<&str>) -> Result<usize> {
        let mut cands = self.points_labelled(label);
        if cands.is_empty() {
            if let Some(i) = self.point_labels.iter().position(|l| l == label.trim()) {
                cands.push(i);
            }
        }
        let err = |m: String| MocapError::new(&self.source, crate::error::Location::None, m);
        let desc = |i: usize| self.point_descriptions.get(i).map_or("", |d| d.trim());
        match (description, cands.len()) {
            (_, 0) => Err(err(format!(
                "no point labelled '{label}'; the labels are: {}",
                self.point_labels.join(", ")
            ))),
            (None, 1) => Ok(cands[0]),
            (None, n) => Err(err(format!(
                "the label '{label}' names {n} points ({}); say which by its description ({})",
                cands.iter().map(|&i| self.point_labels[i].as_str()).collect::<Vec<_>>().join(", "),
                cands.iter().map(|&i| format!("'{}'", desc(i))).collect::<Vec<_>>().join(", ")
            ))),
            (Some(d), _) => cands
                .iter()
                .copied()
                .find(|&i| desc(i).eq_ignore_ascii_case(d.trim()))
                .ok_or_else(|| {
                    err(format!(
                        "no point labelled '{label}' is described '{d}'; the descriptions are: {}",
                        cands.iter().map(|&i| format!("'{}'", desc(i))).collect::<Vec<_>>().join(", ")
                    ))
                }),
        }
    }

    /// Force platforms of the `FORCE_PLATFORM` group (see [`platform`]).
    pub fn force_platforms(&self) -> Result<Vec<ForcePlatform>> {
        platform::platforms(self)
    }
}

/// What the frame count and the analog layout are decided from (see [`decide_layout`]).
struct LayoutInputs<'a> {
    first: usize,
    last: usize,
    point_frames: Option<u32>,
    hdr_total: usize,
    hdr_spf: usize,
    n_points: usize,
    n_channels: usize,
    point_rate_hz: f64,
    analog_rate_hz: Option<f64>,
    elem: usize,
    data_bytes: usize,
    /// The data section (from the data start to the end of the file).
    tail: &'a [u8],
}

/// The decision of [`decide_layout`]: `n_frames`/`samples_per_frame` are `None` when no
/// candidate fits the data (then `frame_bytes`/`wanted_frames` describe the preferred one).
struct Layout {
    n_frames: Option<usize>,
    samples_per_frame: Option<usize>,
    frame_bytes: usize,
    wanted_frames: usize,
    why: String,
    warnings: Vec<String>,
}

/// (header words 3, 4, 5, 10; POINT:FRAMES; ANALOG:RATE / POINT:RATE; data size) =>
/// (frame count, analog samples per frame, warnings).
///
/// As ezc3d does (and as the C3D User Guide recommends, "determine the frame count from the
/// POINT:FRAMES parameter"), the parameters are preferred: frames = `POINT:FRAMES` (if not 0),
/// else the header's `last − first + 1`; samples per frame = ⌊`ANALOG:RATE` / `POINT:RATE`⌋,
/// else header word 10, else header word 3 ÷ `ANALOG:USED`. The preferred pair is used if it
/// fills the data (what is left is less than a frame, or less than a block of zero padding);
/// otherwise the first
/// other pair that does, else the preferred pair if the data hold that many whole frames, else
/// the first pair that fits (a count too small always fits, hence the order); if none fits but the data end
/// exactly after whole frames (possibly followed by the zero padding of the last block), that
/// many frames are read (a wrong count, not truncated data). Disagreeing sources are warned.
fn decide_layout(i: &LayoutInputs) -> std::result::Result<Layout, String> {
    let mut warnings = Vec::new();
    let hdr_frames = (i.last >= i.first).then(|| i.last - i.first + 1);
    let mut frames_c: Vec<(usize, &str)> = Vec::new();
    if let Some(f) = i.point_frames.filter(|&f| f > 0) {
        frames_c.push((f as usize, "POINT:FRAMES"));
    }
    match hdr_frames {
        Some(h) if !frames_c.iter().any(|c| c.0 == h) => frames_c.push((h, "the header")),
        _ => {}
    }
    if frames_c.is_empty() {
        warnings.push(format!(
            "the header's last frame {} is before its first frame {} and POINT:FRAMES is missing or 0; no frames",
            i.last, i.first
        ));
        frames_c.push((0, "the header"));
    }
    let mut spf_c: Vec<(usize, String)> = Vec::new();
    let mut spf_desc: Vec<String> = Vec::new();
    if i.n_channels == 0 {
        spf_c.push((0, String::new()));
    } else {
        if let Some(ar) = i.analog_rate_hz {
            let r = ar / i.point_rate_hz;
            if r.is_finite() && (1.0..1e6).contains(&(r + 1e-6)) {
                let k = (r + 1e-6).floor() as usize;
                spf_desc.push(format!("ANALOG:RATE / POINT:RATE = {ar} / {} Hz gives {k}", i.point_rate_hz));
                spf_c.push((k, "ANALOG:RATE / POINT:RATE".into()));
            }
        }
        if i.hdr_spf > 0 {
            spf_desc.push(format!("header word 10 gives {}", i.hdr_spf));
            if !spf_c.iter().any(|c| c.0 == i.hdr_spf) {
                spf_c.push((i.hdr_spf, "header word 10".into()));
            }
        }
        if i.hdr_total > 0 {
            if i.hdr_total % i.n_channels == 0 {
                let k = i.hdr_total / i.n_channels;
                spf_desc.push(format!(
                    "header word 3 / ANALOG:USED = {} / {} gives {k}",
                    i.hdr_total, i.n_channels
                ));
                if !spf_c.iter().any(|c| c.0 == k) {
                    spf_c.push((k, "header word 3 / ANALOG:USED".into()));
                }
            } else {
                spf_desc.push(format!(
                    "header word 3 = {} is not a multiple of ANALOG:USED = {}",
                    i.hdr_total, i.n_channels
                ));
            }
        }
        if spf_c.is_empty() {
            return Err(format!(
                "{} analog channels but no analog samples per frame: ANALOG:RATE is missing and header words 3 ({}) and 10 ({}) give none",
                i.n_channels, i.hdr_total, i.hdr_spf
            ));
        }
    }
    let frame_bytes = |spf: usize| (4 * i.n_points + i.n_channels * spf) * i.elem;
    let needed = |nf: usize, spf: usize| frame_bytes(spf).checked_mul(nf);
    let fits = |nf: usize, spf: usize| needed(nf, spf).is_some_and(|n| n <= i.data_bytes);
    // fills the data: what is left is less than one frame, or zero padding of the last block
    let exact = |nf: usize, spf: usize| {
        needed(nf, spf).is_some_and(|n| {
            n <= i.data_bytes
                && (i.data_bytes - n < frame_bytes(spf)
                    || (i.data_bytes - n < 512
                        && i.tail.get(n..i.data_bytes).is_some_and(|r| r.iter().all(|&b| b == 0))))
        })
    };
    let (pf, ps) = (frames_c[0].0, spf_c[0].0);
    // a too small count always "fits", so a pair that fills the data (to the padding) wins
    // over one that merely fits: preferred exact, any exact, preferred fits, any fits
    let mut chosen = None;
    if exact(pf, ps) {
        chosen = Some((0, 0));
    } else {
        'outer: for pass in 0..3 {
            if pass == 1 && fits(pf, ps) {
                chosen = Some((0, 0));
                break;
            }
            for (si, s) in spf_c.iter().enumerate() {
                for (fi, f) in frames_c.iter().enumerate() {
                    if (pass == 0 && exact(f.0, s.0)) || (pass == 2 && fits(f.0, s.0)) {
                        chosen = Some((fi, si));
                        break 'outer;
                    }
                }
            }
        }
    }
    let whole = |spf: usize| i.data_bytes.checked_div(frame_bytes(spf)).unwrap_or(usize::MAX);
    if chosen.is_none() && frame_bytes(ps) > 0 {
        // Every count is too large, but the data end exactly after whole frames (or after
        // whole frames and the zero padding of the last 512-byte block): the writer's count
        // is wrong, not the data (ezc3d reads the whole frames up to the end of the file).
        let fb = frame_bytes(ps);
        // the fewest whole frames after which only zero bytes (less than a block) remain
        let tail = &i.tail[..i.data_bytes.min(i.tail.len())];
        let mut n = tail.len() / fb;
        let zero_end = tail.len() - tail.iter().rev().take_while(|&&b| b == 0).count();
        while n > 0 && (n - 1) * fb >= zero_end && tail.len() - (n - 1) * fb < 512 {
            n -= 1;
        }
        let rest = &tail[n * fb..];
        let padded = rest.len() < 512 && rest.iter().all(|&b| b == 0);
        if n > 0 && (rest.is_empty() || padded) {
            warnings.push(format!(
                "the frame count ({}) exceeds the data, which end exactly after {n} whole frames ({fb} bytes per frame{}); {n} frames read",
                frames_c.iter().map(|c| format!("{} from {}", c.0, c.1)).collect::<Vec<_>>().join(", "),
                if rest.is_empty() { String::new() } else { format!(", then {} zero bytes of block padding", rest.len()) }
            ));
            frames_c.push((n, "the data size"));
            chosen = Some((frames_c.len() - 1, 0));
        }
    }
    let Some((fi, si)) = chosen else {
        let why = if frames_c.len() > 1 || spf_c.len() > 1 {
            format!(
                " (frame counts tried: {}; analog samples per frame tried: {})",
                frames_c.iter().map(|c| format!("{} from {}", c.0, c.1)).collect::<Vec<_>>().join(", "),
                spf_c.iter().map(|c| c.0.to_string()).collect::<Vec<_>>().join(", ")
            )
        } else {
            String::new()
        };
        return Ok(Layout {
            n_frames: None,
            samples_per_frame: None,
            frame_bytes: frame_bytes(ps),
            wanted_frames: pf,
            why,
            warnings,
        });
    };
    let (mut nf, spf) = (frames_c[fi].0, spf_c[si].0);
    if frame_bytes(spf) == 0 {
        // nothing stored per frame: the data size bounds nothing, so take the smallest count
        // (at most the header's 16-bit range) rather than allocate times for a corrupt count
        nf = frames_c.iter().map(|c| c.0).min().unwrap_or(0).min(65535);
    }
    if frames_c.len() > 1 && frames_c[fi].1 != "the data size" {
        let hdr = match hdr_frames {
            Some(h) => format!("the header's frames {}..{} give {h}", i.first, i.last),
            None => format!("the header's last frame {} is before its first frame {}", i.last, i.first),
        };
        let pfr = i.point_frames.map_or("missing".to_string(), |v| v.to_string());
        warnings.push(format!(
            "POINT:FRAMES = {pfr} but {hdr}; {nf} frames read (from {}; the data hold {} whole frames)",
            frames_c[fi].1,
            whole(spf)
        ));
    }
    let disagree = spf_c.len() > 1 || spf_desc.iter().any(|d| d.contains("not a multiple"));
    if i.n_channels > 0 && disagree {
        warnings.push(format!(
            "analog samples per frame: {}; {spf} used ({}{})",
            spf_desc.join(", "),
            spf_c[si].1,
            if si == 0 { ", consistent with the data size" } else { ": the preferred source does not match the data size" }
        ));
    }
    Ok(Layout {
        n_frames: Some(nf),
        samples_per_frame: Some(spf),
        frame_bytes: frame_bytes(spf),
        wanted_frames: nf,
        why: String::new(),
        warnings,
    })
}

/// (labels as written in the file) => (names: trimmed, non-empty, unique), with a warning for
/// each kind of change. An empty label becomes `prefix` + its 1-based index in three digits;
/// the k-th use of a label (k ≥ 2, file order) becomes `label_k` (the next free suffix if that
/// name is taken too).
fn unique_names(file: &[String], prefix: &str, kind: &str, warnings: &mut Vec<String>) -> Vec<String> {
    use std::collections::HashSet;
    let mut named_empty = Vec::new();
    let base: Vec<String> = file
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let t = l.trim();
            if t.is_empty() {
                let n = format!("{prefix}{:03}", i + 1);
                named_empty.push(n.clone());
                n
            } else {
                t.to_string()
            }
        })
        .collect();
    let all: HashSet<&str> = base.iter().map(String::as_str).collect();
    let mut taken: HashSet<String> = HashSet::with_capacity(base.len());
    let mut renamed = Vec::new();
    let mut out = Vec::with_capacity(base.len());
    for (i, b) in base.iter().enumerate() {
        if taken.insert(b.clone()) {
            out.push(b.clone());
            continue;
        }
        let mut k = 2;
        let name = loop {
            let c = format!("{b}_{k}");
            if !taken.contains(&c) && !all.contains(c.as_str()) {
                break c;
            }
            k += 1;
        };
        taken.insert(name.clone());
        renamed.push(format!("{b} -> {name} ({kind} {})", i + 1));
        out.push(name);
    }
    if !named_empty.is_empty() {
        warnings.push(format!(
            "{} empty {kind} label(s) named after their index: {}",
            named_empty.len(),
            named_empty.join(", ")
        ));
    }
    if !renamed.is_empty() {
        warnings.push(format!(
            "{} repeated {kind} label(s) renamed in file order (the first keeps its name; the labels as written are kept in the file labels): {}",
            renamed.len(),
            renamed.join(", ")
        ));
    }
    out
}

/// Bound on a marker coordinate, in metres (1e5 mm).
pub const MAX_COORDINATE_M: f64 = 100.0;
/// Bound on a marker's speed between two valid samples, m/s.
pub const MAX_SPEED_M_S: f64 = 50.0;

struct PointsRef<'a> {
    points: &'a mut [Vec<[f64; 3]>],
    residuals: &'a mut [Vec<f64>],
    masks: &'a mut [Vec<u8>],
}

struct CleanSpec<'a> {
    names: &'a [String],
    is_marker: &'a [bool],
    rate_hz: f64,
    unit_m: f64,
    units: &'a str,
    first_frame: usize,
}

/// "3-5, 9, 12-20" from sorted 0-based frame indices (shown as file frame numbers), at most
/// `max` ranges then "and N more ranges".
fn frame_ranges(idx: &[usize], first_frame: usize, max: usize) -> String {
    let mut ranges: Vec<(usize, usize)> = Vec::new();
    for &i in idx {
        match ranges.last_mut() {
            Some(r) if r.1 + 1 == i => r.1 = i,
            _ => ranges.push((i, i)),
        }
    }
    let mut parts: Vec<String> = ranges
        .iter()
        .take(max)
        .map(|&(a, b)| {
            if a == b {
                format!("{}", a + first_frame)
            } else {
                format!("{}-{}", a + first_frame, b + first_frame)
            }
        })
        .collect();
    if ranges.len() > max {
        parts.push(format!("and {} more ranges", ranges.len() - max));
    }
    parts.join(", ")
}

/// (points in file units, names, rate, units) => (points with implausible samples set
/// missing: NaN, residual −1, mask 0; one warning per point, frame numbers as ranges).
///
/// A sample is implausible if a coordinate is not finite (any point), or, for markers (points
/// not listed in `POINT:ANGLES`, `FORCES`, `MOMENTS`, `POWERS`, `SCALARS`, `REACTIONS`), if a
/// coordinate is beyond ±[`MAX_COORDINATE_M`] or the sample belongs to a stretch that moves
/// faster than [`MAX_SPEED_M_S`] away from the rest: the valid samples are cut into segments
/// wherever two consecutive ones are further apart than the bound allows over the time between
/// them; the longest segment is trusted, and so is every other segment that joins the
/// trusted ones within the bound (going outwards in time); the others are set missing. A
/// one-frame spike or a stretch of corrupt frames is thus removed whatever its length, as long
/// as it is shorter than the good data.
/// Samples at exactly (0, 0, 0) (a missing-sample convention of some writers) are left as
/// they are and out of the speed check.
fn clean_points(p: &mut PointsRef<'_>, spec: &CleanSpec<'_>, warnings: &mut Vec<String>) {
    let bound = MAX_COORDINATE_M / spec.unit_m;
    let vmax = MAX_SPEED_M_S / spec.unit_m;
    let dist = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let mut reports = Vec::new();
    let (mut more_points, mut more_samples) = (0usize, 0usize);
    for pt in 0..p.points.len() {
        let marker = spec.is_marker.get(pt).copied().unwrap_or(true);
        let traj = &p.points[pt];
        let mut range_bad = Vec::new();
        let mut valid = Vec::with_capacity(traj.len());
        for (f, v) in traj.iter().enumerate() {
            if v.iter().all(|c| c.is_nan()) {
                continue; // missing already
            }
            if v.iter().any(|c| !c.is_finite()) || (marker && v.iter().any(|c| c.abs() > bound)) {
                range_bad.push(f);
            } else if *v != [0.0; 3] {
                valid.push(f);
            }
            // exactly (0, 0, 0) with a valid residual is how some writers (Qualisys) mark a
            // missing sample: kept as written (as ezc3d reads it), left out of the speed check
        }
        let mut speed_bad = Vec::new();
        if marker && valid.len() > 1 && spec.rate_hz > 0.0 {
            let ok = |a: usize, b: usize| {
                let (a, b) = (a.min(b), a.max(b));
                dist(traj[a], traj[b]) <= vmax * (b - a) as f64 / spec.rate_hz
            };
            // segments of valid samples split where consecutive ones are too far apart
            let mut segs: Vec<(usize, usize)> = vec![(0, 0)]; // index ranges into `valid`
            for k in 1..valid.len() {
                if ok(valid[k - 1], valid[k]) {
                    if let Some(s) = segs.last_mut() {
                        s.1 = k;
                    }
                } else {
                    segs.push((k, k));
                }
            }
            if segs.len() > 1 {
                // the longest segment is trusted; others are trusted if they join a trusted
                // sample within the speed bound (over the time between them)
                let best = (0..segs.len())
                    .max_by_key(|&j| (segs[j].1 - segs[j].0, std::cmp::Reverse(j)))
                    .unwrap_or(0);
                let mut trusted = vec![false; segs.len()];
                trusted[best] = true;
                let mut r = valid[segs[best].1];
                for j in best + 1..segs.len() {
                    if ok(r, valid[segs[j].0]) {
                        trusted[j] = true;
                        r = valid[segs[j].1];
                    }
                }
                let mut l = valid[segs[best].0];
                for j in (0..best).rev() {
                    if ok(valid[segs[j].1], l) {
                        trusted[j] = true;
                        l = valid[segs[j].0];
                    }
                }
                for (j, &(a, b)) in segs.iter().enumerate() {
                    if !trusted[j] {
                        speed_bad.extend_from_slice(&valid[a..=b]);
                    }
                }
            }
        }
        if range_bad.is_empty() && speed_bad.is_empty() {
            continue;
        }
        for &f in range_bad.iter().chain(&speed_bad) {
            p.points[pt][f] = [f64::NAN; 3];
            p.residuals[pt][f] = -1.0;
            p.masks[pt][f] = 0;
        }
        let n = range_bad.len() + speed_bad.len();
        if reports.len() >= 20 {
            more_points += 1;
            more_samples += n;
            continue;
        }
        let name = spec.names.get(pt).map_or("?", String::as_str);
        let mut why = Vec::new();
        if !range_bad.is_empty() {
            why.push(format!(
                "{} beyond ±{} {} or not finite at frames {}",
                if marker { "coordinates" } else { "values" },
                crate::textio::fmt_f64(bound),
                spec.units,
                frame_ranges(&range_bad, spec.first_frame, 8)
            ));
        }
        if !speed_bad.is_empty() {
            why.push(format!(
                "moving faster than {MAX_SPEED_M_S} m/s at frames {}",
                frame_ranges(&speed_bad, spec.first_frame, 8)
            ));
        }
        reports.push(format!(
            "{} '{name}' (point {}): {n} implausible sample(s) set missing: {}",
            if marker { "marker" } else { "point" },
            pt + 1,
            why.join("; ")
        ));
    }
    warnings.extend(reports);
    if more_points > 0 {
        warnings.push(format!(
            "and {more_points} more points with {more_samples} implausible samples set missing"
        ));
    }
}
