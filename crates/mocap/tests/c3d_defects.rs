//! Synthetic C3D files (written by these tests, Intel float storage) for the defects a sweep
//! of 120 vendor files found: frame counts (header vs POINT:FRAMES), analog samples per frame
//! (ANALOG:RATE / POINT:RATE vs header words 3 and 10), empty and repeated labels, truncated
//! unit names, parameters past the declared block count, implausible marker samples, the
//! Kistler (type-3) CoP correction and down-pointing plates. Each expected value is worked out
//! here independently of the reader (by hand or from the published formula).

use myodyn_mocap::c3d::{self, platform::PlatformOptions};
use myodyn_mocap::trc;
use std::path::Path;

struct P {
    out: Vec<u8>,
}
impl P {
    fn group(&mut self, id: i8, name: &str) {
        self.out.push(name.len() as u8);
        self.out.push((-id) as u8);
        self.out.extend(name.as_bytes());
        self.out.extend(3i16.to_le_bytes());
        self.out.push(0);
    }
    fn param(&mut self, gid: i8, name: &str, ty: i8, dims: &[u8], data: &[u8]) {
        self.out.push(name.len() as u8);
        self.out.push(gid as u8);
        self.out.extend(name.as_bytes());
        let next = 2 + 1 + 1 + dims.len() + data.len() + 1;
        self.out.extend((next as i16).to_le_bytes());
        self.out.push(ty as u8);
        self.out.push(dims.len() as u8);
        self.out.extend(dims);
        self.out.extend(data);
        self.out.push(0);
    }
    fn f32s(&mut self, gid: i8, name: &str, dims: &[u8], v: &[f32]) {
        self.param(
            gid,
            name,
            4,
            dims,
            &v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<_>>(),
        );
    }
    fn i16s(&mut self, gid: i8, name: &str, dims: &[u8], v: &[i16]) {
        self.param(
            gid,
            name,
            2,
            dims,
            &v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<_>>(),
        );
    }
    fn strs(&mut self, gid: i8, name: &str, v: &[&str]) {
        let w = v.iter().map(|s| s.len()).max().unwrap_or(1).max(1);
        let data: Vec<u8> = v
            .iter()
            .flat_map(|s| format!("{s:<w$}").into_bytes())
            .collect();
        self.param(gid, name, -1, &[w as u8, v.len() as u8], &data);
    }
}

#[derive(Clone)]
struct Plate {
    kind: i16,
    corners: [f32; 12],
    origin: [f32; 3],
    poly: Option<[f32; 12]>,
}

#[derive(Clone)]
struct Spec {
    labels: Vec<&'static str>,
    descs: Vec<&'static str>,
    /// frames[f][p]
    frames: Vec<Vec<[f32; 3]>>,
    alabels: Vec<&'static str>,
    /// analog[c][sample], frames * spf samples
    analog: Vec<Vec<f32>>,
    spf: usize,
    point_rate: f32,
    analog_rate: Option<f32>,
    units: &'static str,
    hdr_last: Option<u16>,
    hdr_word3: Option<u16>,
    hdr_word10: Option<u16>,
    point_frames: Option<i16>,
    declared_blocks: Option<u8>,
    padding_param: usize,
    plate: Option<Plate>,
    angles: Vec<&'static str>,
}

impl Spec {
    fn new(labels: Vec<&'static str>, frames: Vec<Vec<[f32; 3]>>) -> Spec {
        Spec {
            labels,
            descs: Vec::new(),
            frames,
            alabels: Vec::new(),
            analog: Vec::new(),
            spf: 0,
            point_rate: 100.0,
            analog_rate: None,
            units: "mm",
            hdr_last: None,
            hdr_word3: None,
            hdr_word10: None,
            point_frames: None,
            declared_blocks: None,
            padding_param: 0,
            plate: None,
            angles: Vec::new(),
        }
    }

    fn bytes(&self) -> Vec<u8> {
        let n_frames = self.frames.len();
        let n_points = self.labels.len();
        let n_ch = self.alabels.len();
        let mut p = P {
            out: vec![1, 0x50, 0, 84],
        };
        p.group(1, "POINT");
        p.i16s(1, "USED", &[], &[n_points as i16]);
        p.f32s(1, "SCALE", &[], &[-1.0]);
        p.f32s(1, "RATE", &[], &[self.point_rate]);
        p.i16s(
            1,
            "FRAMES",
            &[],
            &[self.point_frames.unwrap_or(n_frames as i16)],
        );
        p.strs(1, "LABELS", &self.labels);
        if !self.descs.is_empty() {
            p.strs(1, "DESCRIPTIONS", &self.descs);
        }
        p.strs(1, "UNITS", &[self.units]);
        if !self.angles.is_empty() {
            p.strs(1, "ANGLES", &self.angles);
        }
        if self.padding_param > 0 {
            p.param(
                1,
                "PADDING",
                -1,
                &[self.padding_param as u8, 4],
                &vec![b'x'; 4 * self.padding_param],
            );
        }
        p.group(2, "ANALOG");
        p.i16s(2, "USED", &[], &[n_ch as i16]);
        if let Some(r) = self.analog_rate {
            p.f32s(2, "RATE", &[], &[r]);
        }
        if n_ch > 0 {
            p.strs(2, "LABELS", &self.alabels);
            p.f32s(2, "SCALE", &[n_ch as u8], &vec![1.0; n_ch]);
            p.i16s(2, "OFFSET", &[n_ch as u8], &vec![0; n_ch]);
            p.f32s(2, "GEN_SCALE", &[], &[1.0]);
        }
        if let Some(pl) = &self.plate {
            let nch: i16 = if pl.kind == 3 { 8 } else { 6 };
            p.group(3, "FORCE_PLATFORM");
            p.i16s(3, "USED", &[], &[1]);
            p.i16s(3, "TYPE", &[1], &[pl.kind]);
            p.i16s(
                3,
                "CHANNEL",
                &[nch as u8, 1],
                &(1..=nch).collect::<Vec<_>>(),
            );
            p.f32s(3, "CORNERS", &[3, 4, 1], &pl.corners);
            p.f32s(3, "ORIGIN", &[3, 1], &pl.origin);
            if let Some(poly) = &pl.poly {
                p.f32s(3, "FPCOPPOLY", &[12, 1], poly);
            }
        }
        p.out.extend([0, 0]);
        let blocks = p.out.len().div_ceil(512);
        let mut pblock = p.out;
        pblock.resize(512 * blocks, 0);
        pblock[2] = self.declared_blocks.unwrap_or(blocks as u8);
        let data_block = 2 + blocks;
        let mut h = vec![0u8; 512];
        h[0] = 2;
        h[1] = 0x50;
        let w = |h: &mut Vec<u8>, word: usize, v: u16| {
            h[2 * (word - 1)..2 * word].copy_from_slice(&v.to_le_bytes())
        };
        w(&mut h, 2, n_points as u16);
        w(
            &mut h,
            3,
            self.hdr_word3.unwrap_or((n_ch * self.spf) as u16),
        );
        w(&mut h, 4, 1);
        w(&mut h, 5, self.hdr_last.unwrap_or(n_frames as u16));
        h[12..16].copy_from_slice(&(-1.0f32).to_le_bytes());
        w(&mut h, 9, data_block as u16);
        w(&mut h, 10, self.hdr_word10.unwrap_or(self.spf as u16));
        h[20..24].copy_from_slice(&self.point_rate.to_le_bytes());
        let mut file = h;
        file.extend(pblock);
        for (f, fr) in self.frames.iter().enumerate() {
            for v in fr {
                for c in v {
                    file.extend(c.to_le_bytes());
                }
                file.extend(0.0f32.to_le_bytes()); // residual word 0: valid
            }
            for s in 0..self.spf {
                for ch in &self.analog {
                    file.extend(ch[f * self.spf + s].to_le_bytes());
                }
            }
        }
        file
    }

    fn parse(&self) -> c3d::C3d {
        c3d::parse(Path::new("synthetic.c3d"), &self.bytes()).unwrap()
    }
}

/// A smooth walk: marker m at frame f is (100 m + f, 200 + 2 f, 900) mm.
fn walk(n_markers: usize, n_frames: usize) -> Vec<Vec<[f32; 3]>> {
    (0..n_frames)
        .map(|f| {
            (0..n_markers)
                .map(|m| [100.0 * m as f32 + f as f32, 200.0 + 2.0 * f as f32, 900.0])
                .collect()
        })
        .collect()
}

#[test]
fn frame_count_from_point_frames_when_the_header_disagrees() {
    // NDI Optotrak: header frames 1..1149, POINT:FRAMES 29, data for 29 frames
    let mut s = Spec::new(vec!["A", "B"], walk(2, 29));
    s.hdr_last = Some(1149);
    let c = s.parse();
    assert_eq!(c.n_frames, 29);
    assert_eq!(c.points[1][28], [100.0 + 28.0, 200.0 + 56.0, 900.0]);
    assert!(
        c.warnings
            .iter()
            .any(|w| w.contains("POINT:FRAMES = 29") && w.contains("1149")),
        "{:?}",
        c.warnings
    );
    // Kyowa Dengyo: header 152, POINT:FRAMES 145
    let mut s = Spec::new(vec!["A"], walk(1, 145));
    s.hdr_last = Some(152);
    assert_eq!(s.parse().n_frames, 145);
    // POINT:FRAMES larger than the data, the header right: the header's count fits and is used
    let mut s = Spec::new(vec!["A"], walk(1, 40));
    s.point_frames = Some(400);
    let c = s.parse();
    assert_eq!(c.n_frames, 40);
    assert!(
        c.warnings.iter().any(|w| w.contains("POINT:FRAMES = 400")),
        "{:?}",
        c.warnings
    );
    // NDI Optotrak (ezc3d's test file Optotrak.c3d): header and POINT:FRAMES say 1149, the
    // data end exactly after 29 whole frames (no block padding): 29 frames
    let mut s = Spec::new(vec!["A", "B"], walk(2, 29));
    s.hdr_last = Some(1149);
    s.point_frames = Some(1149);
    let c = s.parse();
    assert_eq!(c.n_frames, 29);
    assert_eq!(c.points[1][28], [128.0, 256.0, 900.0]);
    assert!(
        c.warnings
            .iter()
            .any(|w| w.contains("exactly after 29 whole frames")),
        "{:?}",
        c.warnings
    );
    // ... or after whole frames and the zero padding of the last block
    let mut b = s.bytes();
    b.resize(b.len().div_ceil(512) * 512, 0);
    let c = c3d::parse(Path::new("t.c3d"), &b).unwrap();
    assert_eq!(c.n_frames, 29);
    // both too large: truncated data is an error naming the frame
    let mut s = Spec::new(vec!["A"], walk(1, 40));
    s.point_frames = Some(400);
    s.hdr_last = Some(300);
    // ... and the data end inside a frame: truncated data is an error naming the frame
    let mut b = s.bytes();
    b.truncate(b.len() - 3);
    let e = c3d::parse(Path::new("t.c3d"), &b).unwrap_err();
    assert!(
        e.message.contains("frame 40 of 400") && e.message.contains("truncated"),
        "{e}"
    );
    // (with whole frames only, the data size gives the count)
    assert_eq!(s.parse().n_frames, 40);
}

#[test]
fn analog_samples_per_frame_from_the_rates_and_the_data_size() {
    // MotionMonitor-like: 2 channels, 4 samples per frame stored and ANALOG:RATE = 4 x 100 Hz,
    // but header word 3 = 2 (it would give 1 sample per frame) and word 10 = 1
    let n = 20;
    let mut s = Spec::new(vec!["M1", "M2"], walk(2, n));
    s.alabels = vec!["EMG1", "EMG2"];
    s.spf = 4;
    s.analog = vec![
        (0..4 * n).map(|i| i as f32).collect(),
        (0..4 * n).map(|i| -(i as f32)).collect(),
    ];
    s.analog_rate = Some(400.0);
    s.hdr_word3 = Some(2);
    s.hdr_word10 = Some(1);
    let c = s.parse();
    assert_eq!(c.analog.samples_per_frame, 4);
    assert_eq!(c.n_frames, n);
    for f in 0..n {
        assert_eq!(
            c.points[0][f],
            [f as f64, 200.0 + 2.0 * f as f64, 900.0],
            "frame {f}"
        );
    }
    assert_eq!(c.analog.samples[1][79], -79.0);
    assert!(
        c.warnings
            .iter()
            .any(|w| w.contains("analog samples per frame") && w.contains("4 used")),
        "{:?}",
        c.warnings
    );
    // the ANALOG:RATE ratio does not fit the data (rate says 8 per frame): the header's 4 fills
    // it exactly and is used, with a warning
    let mut s2 = s.clone();
    s2.analog_rate = Some(800.0);
    s2.hdr_word3 = Some(8);
    s2.hdr_word10 = Some(4);
    let c = s2.parse();
    assert_eq!(c.analog.samples_per_frame, 4);
    assert_eq!(c.points[1][19], [119.0, 238.0, 900.0]);
    assert!(
        c.warnings
            .iter()
            .any(|w| w.contains("does not match the data size")),
        "{:?}",
        c.warnings
    );
    // the ratio too small (2 per frame would also "fit"): the header's 4 fills the data
    let mut s4 = s.clone();
    s4.analog_rate = Some(200.0);
    s4.hdr_word3 = Some(8);
    s4.hdr_word10 = Some(4);
    let c = s4.parse();
    assert_eq!(c.analog.samples_per_frame, 4);
    assert_eq!(c.points[0][19], [19.0, 238.0, 900.0]);
    // no ANALOG:RATE: header word 10
    let mut s3 = s.clone();
    s3.analog_rate = None;
    s3.hdr_word3 = Some(8);
    s3.hdr_word10 = Some(4);
    let c = s3.parse();
    assert_eq!((c.analog.samples_per_frame, c.analog.rate_hz), (4, 400.0));
}

#[test]
fn empty_and_repeated_labels_get_unique_names() {
    let mut s = Spec::new(vec!["RKNE", "", "RKNE", "LANK", "RKNE_2"], walk(5, 3));
    s.descs = vec!["R.Knee", "", "R.Knee.Medial", "L.Ankle", "other"];
    s.alabels = vec!["RGLU", "RGLU"];
    s.spf = 1;
    s.analog = vec![vec![1.0; 3], vec![2.0; 3]];
    s.analog_rate = Some(100.0);
    let c = s.parse();
    // the explicit RKNE_2 of the file keeps its name; the repeat takes the next free suffix
    assert_eq!(c.point_labels, ["RKNE", "M002", "RKNE_3", "LANK", "RKNE_2"]);
    assert_eq!(c.point_file_labels, ["RKNE", "", "RKNE", "LANK", "RKNE_2"]);
    assert_eq!(c.points_labelled("RKNE"), [0, 2]);
    assert_eq!(c.find_point("RKNE", Some("r.knee.medial")).unwrap(), 2);
    assert_eq!(c.find_point("RKNE", Some("R.Knee")).unwrap(), 0);
    assert!(c.find_point("RKNE", None).is_err());
    assert_eq!(c.point_descriptions[2], "R.Knee.Medial");
    assert_eq!(c.analog.labels, ["RGLU", "RGLU_2"]);
    assert_eq!(c.analog_index("RGLU_2"), Some(1));
    assert!(c.warnings.iter().any(|w| w.contains("M002")));
    assert!(
        c.warnings
            .iter()
            .any(|w| w.contains("RKNE -> RKNE_3 (point 3)")),
        "{:?}",
        c.warnings
    );
    // the TRC writer accepts the names and a TRC read back has them
    let m = c.to_marker_set().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("l.trc");
    trc::write(&out, &m, "mm").unwrap();
    assert_eq!(trc::read(&out).unwrap().labels, c.point_labels);
}

#[test]
fn truncated_unit_names() {
    for (u, k) in [
        ("mete", 1.0),
        ("METERS", 1.0),
        ("millim", 1e-3),
        ("centimet", 1e-2),
        (" mm ", 1e-3),
    ] {
        let mut s = Spec::new(vec!["A"], vec![vec![[1.0, 2.0, 3.0]]; 2]);
        s.units = u;
        let c = s.parse();
        assert_eq!(c.length_scale().unwrap(), k, "{u}");
        let m = c.to_marker_set().unwrap();
        assert_eq!(m.positions[0][1][2], 3.0 * k, "{u}");
    }
    let mut s = Spec::new(vec!["A"], walk(1, 2));
    s.units = "inch";
    let e = s.parse().to_marker_set().unwrap_err();
    assert!(e.message.contains("'inch'"), "{e}");
}

#[test]
fn parameters_past_the_declared_blocks_are_read() {
    // the FORCE_PLATFORM group lies in the second parameter block; the section declares one
    let mut s = Spec::new(vec!["A"], walk(1, 4));
    s.alabels = vec!["Fx", "Fy", "Fz", "Mx", "My", "Mz"];
    s.spf = 1;
    s.analog = vec![vec![0.0; 4]; 6];
    s.analog_rate = Some(100.0);
    s.padding_param = 150; // 600 bytes
    s.plate = Some(Plate {
        kind: 2,
        corners: [
            200., 300., 0., -200., 300., 0., -200., -300., 0., 200., -300., 0.,
        ],
        origin: [0., 0., -40.],
        poly: None,
    });
    let bytes = s.bytes();
    let at = bytes
        .windows(14)
        .position(|w| w == b"FORCE_PLATFORM")
        .unwrap();
    let declared = ((at - 512) / 512) as u8; // blocks before the one holding the group
    assert!(declared >= 1 && bytes[512 + 2] > declared);
    let mut cut = bytes.clone();
    cut[512 + 2] = declared;
    // before: the group was not read
    assert!(bytes.len() > 512 * (2 + declared as usize));
    let c = c3d::parse(Path::new("peak.c3d"), &cut).unwrap();
    let pf = c.force_platforms().unwrap();
    assert_eq!(pf.len(), 1);
    assert!(
        c.warnings
            .iter()
            .any(|w| w.contains(&format!("declares {declared} blocks"))),
        "{:?}",
        c.warnings
    );
    assert_eq!(c.points[0][3], [3.0, 206.0, 900.0]);
}

#[test]
fn implausible_marker_samples_are_set_missing_and_reported() {
    let n = 60;
    let mut frames = walk(3, n);
    frames[3][0] = [-5.8e31, 1.0, 2.0]; // beyond 1e5 mm
    frames[7][0][2] = f32::INFINITY;
    for fr in &mut frames[20..31] {
        fr[1][0] += 1000.0; // 1 m jump at 100 Hz: 100 m/s, frames 21..31 (1-based)
    }
    frames[40][2] = [2.0e5, 0.0, 0.0]; // an angle listed in POINT:ANGLES: kept
    let mut s = Spec::new(vec!["A", "B", "LKneeAngles"], frames);
    s.angles = vec!["LKneeAngles"];
    let c = s.parse();
    assert!(c.points[0][3].iter().all(|v| v.is_nan()) && c.residuals[0][3] == -1.0);
    assert!(c.points[0][7].iter().all(|v| v.is_nan()));
    assert_eq!(c.points[0][4], [4.0, 208.0, 900.0]);
    for f in 20..31 {
        assert!(c.points[1][f][0].is_nan(), "frame {f}");
    }
    assert_eq!(c.points[1][19][0], 119.0);
    assert_eq!(c.points[1][31][0], 131.0);
    assert_eq!(c.points[2][40], [2.0e5, 0.0, 0.0]);
    let wa = c
        .warnings
        .iter()
        .find(|w| w.contains("marker 'A'"))
        .unwrap();
    assert!(
        wa.contains("2 implausible") && wa.contains("frames 4, 8") && wa.contains("100000 mm"),
        "{wa}"
    );
    let wb = c
        .warnings
        .iter()
        .find(|w| w.contains("marker 'B'"))
        .unwrap();
    assert!(wb.contains("faster than 50 m/s at frames 21-31"), "{wb}");
    assert!(!c.warnings.iter().any(|w| w.contains("LKneeAngles")));
    // the bound is converted to the file's units
    let mut s = Spec::new(
        vec!["A"],
        (0..5)
            .map(|f| vec![[0.001 * f as f32, 1.0, 150.0]])
            .collect(),
    );
    s.units = "m";
    let c = s.parse();
    assert!(c.points[0].iter().all(|v| v[2].is_nan()));
    assert!(
        c.warnings.iter().any(|w| w.contains("beyond ±100 m")),
        "{:?}",
        c.warnings
    );
    // missing in the TRC (NaN, which OpenSim 4 reads as missing), not numbers
    let mut s = Spec::new(vec!["A"], walk(1, 4));
    s.frames[2][0] = [1e30, 0.0, 0.0];
    let m = s.parse().to_marker_set().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.trc");
    trc::write(&out, &m, "mm").unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    let row3 = text.lines().find(|l| l.starts_with("3\t")).unwrap();
    assert_eq!(
        row3.split('\t').skip(2).collect::<Vec<_>>(),
        ["NaN", "NaN", "NaN"],
        "{row3}"
    );
    let back = trc::read(&out).unwrap();
    assert!(back.positions[0][2].iter().all(|c| c.is_nan()) && back.positions[0][1].iter().all(|c| c.is_finite()));
    assert!(!text.contains("e30") && !text.contains("e+30"));
}

/// Kistler type-3 plate: the channels, the formula of Kistler's manual (BioWare, "Kistler
/// force plate formulae") written out here, and the CoP correction with the coefficients for
/// mm; the same plate described in metres gives the same CoP.
#[test]
fn kistler_cop_correction_in_mm() {
    let (a, b, az0) = (120.0f64, 200.0f64, -45.0f64); // mm
    let poly: [f32; 12] = [
        1e-9, 2e-13, 3e-6, 4e-9, 5e-9, 0.02, -1e-9, -2e-13, 2e-6, -3e-9, 6e-9, -0.015,
    ];
    // fx12, fx34, fy14, fy23, fz1..fz4 at 3 samples
    let ch: [[f64; 8]; 3] = [
        [10.0, 12.0, -5.0, -7.0, 400.0, 50.0, 60.0, 390.0],
        [30.0, 25.0, 8.0, 6.0, 300.0, 100.0, 120.0, 280.0],
        [-4.0, 2.0, 1.0, 3.0, 300.0, 260.0, 40.0, 50.0],
    ];
    let mut max_dx = 0.0f64;
    let mut s = Spec::new(vec!["A"], walk(1, 3));
    s.alabels = vec!["fx12", "fx34", "fy14", "fy23", "fz1", "fz2", "fz3", "fz4"];
    s.spf = 1;
    s.analog = (0..8)
        .map(|k| ch.iter().map(|r| r[k] as f32).collect())
        .collect();
    s.analog_rate = Some(100.0);
    s.plate = Some(Plate {
        kind: 3,
        corners: [
            300., 250., 0., -300., 250., 0., -300., -250., 0., 300., -250., 0.,
        ],
        origin: [a as f32, b as f32, az0 as f32],
        poly: Some(poly),
    });
    let c = s.parse();
    let pf = &c.force_platforms().unwrap()[0];
    let d = pf.data(&c, &PlatformOptions::default()).unwrap();
    let p: Vec<f64> = poly.iter().map(|&x| x as f64).collect();
    for (i, r) in ch.iter().enumerate() {
        let [fx12, fx34, fy14, fy23, fz1, fz2, fz3, fz4] = *r;
        let (fx, fy, fz) = (fx12 + fx34, fy14 + fy23, fz1 + fz2 + fz3 + fz4);
        let mx = b * (fz1 + fz2 - fz3 - fz4);
        let my = a * (-fz1 + fz2 + fz3 - fz4);
        let mz = b * (-fx12 + fx34) + a * (fy14 - fy23);
        let (mx1, my1) = (mx + fy * az0, my - fx * az0);
        let (ax, ay) = (-my1 / fz, mx1 / fz);
        let dx = p[0] * ax.powi(3) * ay.powi(4)
            + p[1] * ax.powi(3) * ay.powi(2)
            + p[2] * ax.powi(3)
            + p[3] * ax * ay.powi(4)
            + p[4] * ax * ay.powi(2)
            + p[5] * ax;
        let dy = p[6] * ay.powi(3) * ax.powi(4)
            + p[7] * ay.powi(3) * ax.powi(2)
            + p[8] * ay.powi(3)
            + p[9] * ay * ax.powi(4)
            + p[10] * ay * ax.powi(2)
            + p[11] * ay;
        let (cx, cy) = (ax - dx, ay - dy); // mm
        max_dx = max_dx.max(dx.abs()).max(dy.abs());
        let tz = mz - fy * cx + fx * cy; // N·mm
        assert!(
            (d.cop[i][0] * 1e3 - cx).abs() < 1e-9 && (d.cop[i][1] * 1e3 - cy).abs() < 1e-9,
            "{i}: {:?} vs {cx} {cy}",
            d.cop[i]
        );
        assert!(
            (d.free_moment[i][2] * 1e3 - tz).abs() < 1e-6,
            "{i}: {} vs {tz}",
            d.free_moment[i][2] * 1e3
        );
    }
    assert!(
        max_dx > 2.0,
        "the correction must matter in this test: {max_dx} mm"
    );
    // the same plate in metres: same CoP in metres
    let mut sm = s.clone();
    sm.units = "m";
    sm.frames = vec![vec![[0.1, 0.2, 0.9]]; 3];
    sm.plate = Some(Plate {
        kind: 3,
        corners: [
            0.3, 0.25, 0., -0.3, 0.25, 0., -0.3, -0.25, 0., 0.3, -0.25, 0.,
        ],
        origin: [0.12, 0.2, -0.045],
        poly: Some(poly),
    });
    let cm = sm.parse();
    let dm = cm.force_platforms().unwrap()[0]
        .data(&cm, &PlatformOptions::default())
        .unwrap();
    for i in 0..3 {
        for k in 0..2 {
            assert!(
                (dm.cop[i][k] - d.cop[i][k]).abs() < 1e-7,
                "{i} {k}: {} vs {}",
                dm.cop[i][k],
                d.cop[i][k]
            );
        }
    }
}

#[test]
fn a_plate_pushing_the_subject_down_is_warned() {
    // corners such that the plate z axis is lab +Z: the reaction on the subject is +Fz
    let n = 30;
    let fz: Vec<f32> = (0..n)
        .map(|i| {
            if (5..25).contains(&i) {
                -713.0 + (i as f32 - 15.0).abs()
            } else {
                0.5
            }
        })
        .collect();
    let mut s = Spec::new(vec!["A"], walk(1, n));
    s.alabels = vec!["Fx", "Fy", "Fz", "Mx", "My", "Mz"];
    s.spf = 1;
    s.analog = vec![
        vec![0.0; n],
        vec![0.0; n],
        fz.clone(),
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    ];
    s.analog_rate = Some(100.0);
    s.plate = Some(Plate {
        kind: 2,
        corners: [
            200., 300., 0., -200., 300., 0., -200., -300., 0., 200., -300., 0.,
        ],
        origin: [0., 0., -40.],
        poly: None,
    });
    let c = s.parse();
    let pf = &c.force_platforms().unwrap()[0];
    assert_eq!(pf.vertical_axis(), 2);
    let d = pf.data(&c, &PlatformOptions::default()).unwrap();
    assert_eq!(d.warnings.len(), 1, "{:?}", d.warnings);
    assert!(
        d.warnings[0].contains("force platform 1")
            && d.warnings[0].contains("-713.0 N")
            && d.warnings[0].contains("sign or calibration"),
        "{}",
        d.warnings[0]
    );
    // the same plate pushing up: no warning
    s.analog[2] = fz.iter().map(|v| -v).collect();
    let c = s.parse();
    let d = c.force_platforms().unwrap()[0]
        .data(&c, &PlatformOptions::default())
        .unwrap();
    assert!(d.warnings.is_empty(), "{:?}", d.warnings);
}
