//! Issue 13 end to end at the data level: the lab frame, the left foot's plate reaction and the
//! body mass found by this crate, fed to a small planar Newton–Euler written here (Winter's
//! Table 4.1 / Dempster segments, 6 Hz zero-lag on markers and forces), agree with the
//! Plug-in Gait moments stored in the Vicon walk within issue 13's thresholds by
//! [`pig_agreement`]. The same computation in Python/SciPy/ezc3d is
//! bench/lab_walk/pig_compare.py (r 0.990 / 0.971 / 0.969, RMS 0.092 / 0.157 / 0.210 N·m/kg).
use crate::common;
use common::*;
use myodyn_lab::agreement::{pig_agreement, point_component, stance_mask, G, ISSUE13_THRESHOLDS};
use myodyn_lab::feet::vertical_force;
use myodyn_lab::frame::FrameOptions;
use myodyn_lab::mass::body_mass_from_file;
use myodyn_signal::{lowpass_zero_lag, second_derivative, DiffScheme};

type P = Vec<[f64; 2]>;

fn filt(x: &[f64], rate: f64) -> Vec<f64> {
    lowpass_zero_lag(x, rate, 6.0, 2).expect("filter")
}

fn filt2(p: &P, rate: f64) -> P {
    let x: Vec<f64> = p.iter().map(|v| v[0]).collect();
    let y: Vec<f64> = p.iter().map(|v| v[1]).collect();
    let (x, y) = (filt(&x, rate), filt(&y, rate));
    x.into_iter().zip(y).map(|(a, b)| [a, b]).collect()
}

fn cr(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

struct Seg {
    m: f64,
    i: f64,
    com: P,
    acc: P,
    alpha: Vec<f64>,
}

/// Segment from proximal to distal point: mass fraction, COM fraction from proximal, radius of
/// gyration about the COM as a fraction of the (median) length.
fn seg(prox: &P, dist: &P, mass: f64, fm: f64, fc: f64, rg: f64, dt: f64) -> Seg {
    let mut l: Vec<f64> = prox.iter().zip(dist).map(|(a, b)| sub(*a, *b)[0].hypot(sub(*a, *b)[1])).collect();
    l.sort_by(|a, b| a.total_cmp(b));
    let len = l[l.len() / 2];
    let com: P = prox.iter().zip(dist).map(|(a, b)| [a[0] + fc * (b[0] - a[0]), a[1] + fc * (b[1] - a[1])]).collect();
    let ax = second_derivative(&com.iter().map(|c| c[0]).collect::<Vec<_>>(), dt, DiffScheme::Central3);
    let ay = second_derivative(&com.iter().map(|c| c[1]).collect::<Vec<_>>(), dt, DiffScheme::Central3);
    let mut th: Vec<f64> = prox.iter().zip(dist).map(|(a, b)| (a[1] - b[1]).atan2(a[0] - b[0])).collect();
    for k in 1..th.len() {
        while th[k] - th[k - 1] > std::f64::consts::PI {
            th[k] -= 2.0 * std::f64::consts::PI;
        }
        while th[k] - th[k - 1] < -std::f64::consts::PI {
            th[k] += 2.0 * std::f64::consts::PI;
        }
    }
    let m = fm * mass;
    Seg {
        m,
        i: m * (rg * len).powi(2),
        com,
        acc: ax.into_iter().zip(ay).map(|(a, b)| [a, b]).collect(),
        alpha: second_derivative(&th, dt, DiffScheme::Central3),
    }
}

#[test]
fn vicon_walk_planar_moments_follow_plug_in_gait() {
    let Some(mut t) = load(WALK) else { return };
    let frame = t.frame(&FrameOptions::default());
    let feet = t.feet(&frame);
    let mass = body_mass_from_file(&t.c3d, Some(&feet)).mass.expect("mass").kg;
    let mut left = feet.left_at_frames.clone();
    let fz = vertical_force(&left, frame.vertical_lab);
    left.rotate(&frame);
    frame.rotate_markers(&mut t.markers);
    let rate = t.markers.rate_hz;
    let dt = 1.0 / rate;
    // (markers, analysis frame) => sagittal points (x forward, y up), filtered
    let pt = |lab: &str| -> P {
        let i = t.markers.index_of(lab).unwrap_or_else(|| panic!("{lab}"));
        let p: P = t.markers.positions[i].iter().map(|v| [v[0], v[1]]).collect();
        assert!(p.iter().all(|v| v[0].is_finite() && v[1].is_finite()), "{lab} has gaps");
        filt2(&p, rate)
    };
    let (hip, knee, ankle, toe) = (pt("LHJC_CGM_2.4"), pt("LKJC_CGM_2.4"), pt("LAJC_CGM_2.4"), pt("LTOE"));
    // (left reaction at frames) => Fx, Fy and the moment about the origin, filtered alike
    let fx: Vec<f64> = left.force.iter().map(|f| f[0]).collect();
    let fy: Vec<f64> = left.force.iter().map(|f| f[1]).collect();
    let mo: Vec<f64> = (0..fx.len())
        .map(|k| if left.cop[k][0].is_finite() { left.cop[k][0] * fy[k] - left.cop[k][1] * fx[k] } else { 0.0 })
        .collect();
    let (fx, fy, mo) = (filt(&fx, rate), filt(&fy, rate), filt(&mo, rate));
    let g = [0.0, -G];
    let n = fx.len();
    // foot (ankle → toe), shank (knee → ankle), thigh (hip → knee): Winter Table 4.1
    let foot = seg(&ankle, &toe, mass, 0.0145, 0.5, 0.475, dt);
    let shank = seg(&knee, &ankle, mass, 0.0465, 0.433, 0.302, dt);
    let thigh = seg(&hip, &knee, mass, 0.100, 0.433, 0.323, dt);
    let (mut ma, mut mk, mut mh) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for k in 0..n {
        let grf = [fx[k], fy[k]];
        let s = &foot;
        let fa = [s.m * s.acc[k][0] - grf[0] - s.m * g[0], s.m * s.acc[k][1] - grf[1] - s.m * g[1]];
        ma[k] = s.i * s.alpha[k] - cr(sub(ankle[k], s.com[k]), fa) - (mo[k] - cr(s.com[k], grf));
        let s = &shank;
        let fk = [s.m * s.acc[k][0] + fa[0] - s.m * g[0], s.m * s.acc[k][1] + fa[1] - s.m * g[1]];
        mk[k] = s.i * s.alpha[k] + ma[k] - cr(sub(knee[k], s.com[k]), fk) + cr(sub(ankle[k], s.com[k]), fa);
        let s = &thigh;
        let fh = [s.m * s.acc[k][0] + fk[0] - s.m * g[0], s.m * s.acc[k][1] + fk[1] - s.m * g[1]];
        mh[k] = s.i * s.alpha[k] + mk[k] - cr(sub(hip[k], s.com[k]), fh) + cr(sub(knee[k], s.com[k]), fk);
    }
    let stance = stance_mask(&fz, mass);
    assert!(point_component(&t.c3d, "NoSuchPoint", 0).unwrap_err().contains("no point labelled 'NoSuchPoint'"));
    // For checking bench/lab_walk/pig_compare.py's --myodyn route on a known input.
    if let Ok(path) = std::env::var("MYODYN_LAB_MOMENTS_CSV") {
        let mut s = String::from("time,hip_moment,knee_moment,ankle_moment\n");
        for k in 0..n {
            s += &format!("{},{},{},{}\n", t.markers.time[k], mh[k], mk[k], ma[k]);
        }
        std::fs::write(&path, s).expect("write csv");
    }
    for ((joint, sign, rmin, rmsmax), (ours, label)) in ISSUE13_THRESHOLDS
        .iter()
        .zip([(&ma, "LAnkleMoment"), (&mk, "LKneeMoment"), (&mh, "LHipMoment")])
    {
        let pig_x = point_component(&t.c3d, label, 0).unwrap();
        let a = pig_agreement(rate, ours, &pig_x, *sign, mass, &stance, 6.0).unwrap();
        println!("{joint}: r = {:.3}, RMS = {:.3} N m/kg over {} stance frames", a.r, a.rms, a.n);
        assert!(a.r >= *rmin && a.rms <= *rmsmax, "{joint}: {a:?}");
    }
}
