//! Hand-built C3D files for what the sample files do not exercise: more than 255 points
//! (POINT:LABELS2), unsigned analog data with an unsigned offset, missing POINT:UNITS and
//! ANALOG:RATE (defaults + warnings), invalid points, truncation.

use myodyn_mocap::c3d;
use myodyn_mocap::Location;

struct P {
    out: Vec<u8>,
}
impl P {
    fn group(&mut self, id: i8, name: &str) {
        self.out.push(name.len() as u8);
        self.out.push((-id) as u8);
        self.out.extend(name.as_bytes());
        self.out.extend(3i16.to_le_bytes()); // next item 3 bytes on (offset + desc len byte)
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
}

fn i16s(v: &[i16]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}
fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}
fn labels(v: &[String], w: usize) -> Vec<u8> {
    v.iter().flat_map(|s| format!("{s:<w$}").into_bytes()).collect()
}

/// 300 points, 1 unsigned analog channel, 2 samples per frame, 3 frames, Intel integer.
fn build(n_points: usize) -> Vec<u8> {
    let n_frames = 3u16;
    let mut p = P { out: vec![1, 0x50, 1, 84] };
    p.group(1, "POINT");
    p.param(1, "USED", 2, &[], &i16s(&[n_points as i16]));
    p.param(1, "SCALE", 4, &[], &f32s(&[0.5]));
    p.param(1, "RATE", 4, &[], &f32s(&[100.0]));
    let names: Vec<String> = (0..n_points).map(|i| format!("M{i}")).collect();
    let first = n_points.min(255);
    p.param(1, "LABELS", -1, &[4, first as u8], &labels(&names[..first], 4));
    if n_points > 255 {
        p.param(1, "LABELS2", -1, &[4, (n_points - 255) as u8], &labels(&names[255..], 4));
    }
    p.group(2, "ANALOG");
    p.param(2, "USED", 2, &[], &i16s(&[1]));
    p.param(2, "FORMAT", -1, &[8], b"UNSIGNED");
    p.param(2, "OFFSET", 2, &[1], &i16s(&[i16::MIN])); // 32768 as unsigned
    p.param(2, "SCALE", 4, &[1], &f32s(&[0.25]));
    p.param(2, "GEN_SCALE", 4, &[], &f32s(&[2.0]));
    p.param(2, "LABELS", -1, &[2, 1], b"EM");
    p.out.extend([0, 0]);
    let mut pblock = p.out;
    pblock.resize(512 * 4, 0);
    let data_block = 1 + 1 + 4; // header, 4 parameter blocks
    pblock[2] = 4;
    let mut h = vec![0u8; 512];
    h[0] = 2;
    h[1] = 0x50;
    let w = |h: &mut Vec<u8>, word: usize, v: u16| h[2 * (word - 1)..2 * word].copy_from_slice(&v.to_le_bytes());
    w(&mut h, 2, n_points as u16);
    w(&mut h, 3, 2); // 1 channel x 2 samples
    w(&mut h, 4, 1);
    w(&mut h, 5, n_frames);
    h[12..16].copy_from_slice(&0.5f32.to_le_bytes());
    w(&mut h, 9, data_block as u16);
    w(&mut h, 10, 2);
    h[20..24].copy_from_slice(&100f32.to_le_bytes());
    let mut file = h;
    file.extend(pblock);
    for f in 0..n_frames as i16 {
        for pt in 0..n_points as i16 {
            let word: i16 = if pt == 1 && f == 1 { -1 } else { (7 << 8) | 3 }; // mask 7, residual 3
            file.extend(i16s(&[pt, f, -pt, word]));
        }
        file.extend(65535u16.to_le_bytes());
        file.extend(0u16.to_le_bytes());
    }
    file
}

#[test]
fn labels2_unsigned_analog_defaults() {
    let bytes = build(300);
    let c = c3d::parse(std::path::Path::new("synthetic.c3d"), &bytes).unwrap();
    assert_eq!(c.point_labels.len(), 300);
    assert_eq!(c.point_labels[299], "M299");
    assert_eq!(c.point_labels[255], "M255");
    assert_eq!(c.points[299][2], [299.0 * 0.5, 2.0 * 0.5, -299.0 * 0.5]);
    assert!(c.points[1][1].iter().all(|v| v.is_nan()) && c.residuals[1][1] == -1.0);
    assert_eq!((c.residuals[0][0], c.camera_masks[0][0]), (1.5, 7));
    // (65535 - 32768) * 0.25 * 2 and (0 - 32768) * 0.25 * 2
    assert_eq!(c.analog.samples[0][..2], [16383.5, -16384.0]);
    assert!(c.analog.unsigned);
    assert_eq!(c.point_units, "mm");
    assert_eq!(c.analog.rate_hz, 200.0);
    assert!(c.warnings.iter().any(|w| w.contains("POINT:UNITS missing")));
    assert!(c.warnings.iter().any(|w| w.contains("ANALOG:RATE missing")));
    let m = c.to_marker_set().unwrap();
    assert_eq!(m.positions[2][0], [0.001, 0.0, -0.001]);
    assert_eq!(m.time, [0.0, 0.01, 0.02]);

    // truncation inside the data is an error at the byte offset of the incomplete frame
    let cut = &bytes[..bytes.len() - 3];
    let e = c3d::parse(std::path::Path::new("synthetic.c3d"), cut).unwrap_err();
    let frame_bytes = 300 * 8 + 4;
    assert_eq!(e.location, Location::ByteOffset((5 * 512 + 2 * frame_bytes) as u64));
    assert!(e.message.contains("frame 3 of 3"), "{e}");
    // not a C3D file
    let e = c3d::parse(std::path::Path::new("x.c3d"), &[0u8; 600]).unwrap_err();
    assert_eq!(e.location, Location::ByteOffset(1));
}
