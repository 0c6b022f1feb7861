//! `myodyn bench` (a hidden subcommand): per-kernel timings of the release binary, for the
//! smoke benchmark (`bench/smoke/smoke.py`), which sets them beside the peers' figures. Nothing
//! here is built by `cargo test` beyond this module; the workloads are those of the criterion
//! benches and examples named below, so the figures are comparable with theirs.
//!
//! Output: one `key value unit` line per figure.

use crate::Result;
use std::path::Path;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The body12 benchmark state (74 kg, 1.78 m; a fixed, non-trivial pose, velocity and
/// acceleration): `(model, point kinematics, segment kinematics)`. Shared by
/// [`body12_flight_projection_us`] and `benches/body12_id.rs`, so their figures are of one workload.
pub fn body12_bench_state() -> Result<(myodyn_model::planar::PlanarModel, myodyn_dynamics::planar::PointKinematics, myodyn_dynamics::planar::SegmentKinematics)> {
    use myodyn_dynamics::planar::rigid::{point_kinematics, RigidState};
    use myodyn_dynamics::planar::{PointKinematics, SegmentKinematics};
    let m = myodyn_model::builtin::body12_spec_scaled(1.78, [0.97, 0.06]).resolve(74.0, &[1.0; 10]).map_err(|e| err!("body12: {e}"))?;
    let st = RigidState {
        root: [[0.1, 1.0], [0.2, 2.0], [1.0, -3.0]],
        theta: (0..10).map(|i| 0.3 * i as f64 - 1.2).collect(),
        omega: (0..10).map(|i| 0.5 - 0.1 * i as f64).collect(),
        alpha: (0..10).map(|i| 3.0 - 0.7 * i as f64).collect(),
    };
    let mut pk = PointKinematics::zeros(m.points.len());
    point_kinematics(&m, &st, &mut pk);
    let mut sk = SegmentKinematics::zeros(10);
    sk.fill_from_points(&m, &pk);
    Ok((m, pk, sk))
}

/// Per-frame inverse dynamics on body12 (flight, projection formulation, all reactions): the
/// state of [`body12_bench_state`]; µs per call, median of 7 batches of 20 000 calls after
/// 20 000 warm-up calls.
pub fn body12_flight_projection_us() -> Result<f64> {
    use myodyn_dynamics::planar::{projection, JointLoads};
    let (m, _, sk) = body12_bench_state()?;
    let mut out = JointLoads::zeros(10);
    let mut pd = projection::ProjectionData::new(&m);
    let n = 20_000;
    let mut batch = || -> Result<f64> {
        let t0 = Instant::now();
        for _ in 0..n {
            projection::inverse_dynamics(&m, &mut pd, std::hint::black_box(&sk), &[], &mut out).map_err(|e| err!("body12 inverse dynamics: {e}"))?;
        }
        Ok(t0.elapsed().as_secs_f64() / n as f64 * 1e6)
    };
    batch()?;
    let mut t = Vec::new();
    for _ in 0..7 {
        t.push(batch()?);
    }
    Ok(median(t))
}

/// Reading a C3D file (parse, parameters, points, analog, force platforms): ms per read,
/// median of 20 after one warm-up read.
pub fn c3d_read_ms(path: &Path) -> Result<f64> {
    myodyn_mocap::c3d::read(path).map_err(|e| err!("{}: {e}", path.display()))?;
    let mut t = Vec::new();
    for _ in 0..20 {
        let t0 = Instant::now();
        std::hint::black_box(myodyn_mocap::c3d::read(path).map_err(|e| err!("{}: {e}", path.display()))?);
        t.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    Ok(median(t))
}

fn gait_poses(scale: &myodyn_muscle::Leg9Scale, t: f64) -> [myodyn_muscle::BodyPose; 4] {
    let w = 2.0 * std::f64::consts::PI;
    myodyn_muscle::leg9::leg9_poses(scale, [t, 0.9], 0.05 * (w * t).sin(), 0.3 * (w * t).sin(), -0.6 + 0.5 * (w * t + 1.0).sin(), 0.15 * (w * t + 2.0).sin())
}

/// The leg9 9 × 3 load-sharing frames of `crates/muscle/examples/dump_sharing_frames.rs` (200
/// gait-like frames, p = 2 and 3, warm-started), solved and written in that example's format
/// (per problem `k n p nanoseconds`, then A, b, lb, ub, w, x) for `tools/golden/muscle_slsqp.py`;
/// returns the median solve time per frame, µs, for p = 2 and p = 3.
pub fn write_sharing_frames(out: &Path) -> Result<Vec<(f64, f64)>> {
    use myodyn_muscle::sharing::{Criterion, FrameResult, LoadSharing};
    use std::io::Write;
    let me = |e: myodyn_muscle::MuscleError| err!("leg9 frames: {e}");
    let io = |e: std::io::Error| err!("{}: {e}", out.display());
    let scale = myodyn_muscle::Leg9Scale::model();
    let set = myodyn_muscle::leg9(myodyn_muscle::Leg9Scale::model()).map_err(me)?;
    let mut f = std::io::BufWriter::new(std::fs::File::create(out).map_err(io)?);
    let line = |v: &[f64]| v.iter().map(|x| format!("{x:.17e}")).collect::<Vec<_>>().join(" ");
    let mut medians = Vec::new();
    for p in [2.0, 3.0] {
        let mut ls = LoadSharing::new(Criterion::Activation { exponent: p }, myodyn_muscle::SharingOptions::default(), None).map_err(me)?;
        let mut res = FrameResult::default();
        let mut times = Vec::new();
        for fr in 0..200 {
            let t = fr as f64 * 0.01;
            let poses = gait_poses(&scale, t);
            let (pp, pm) = (gait_poses(&scale, t + 1e-6), gait_poses(&scale, t - 1e-6));
            let mut arms = vec![0.0; 27];
            set.moment_arms(&poses, &mut arms).map_err(me)?;
            let l: Vec<f64> = set.muscles.iter().map(|m| m.path.length(&poses)).collect::<std::result::Result<_, _>>().map_err(me)?;
            let v: Vec<f64> = set.muscles.iter().map(|m| Ok((m.path.length(&pp)? - m.path.length(&pm)?) / 2e-6)).collect::<std::result::Result<_, myodyn_muscle::MuscleError>>().map_err(me)?;
            let act: Vec<f64> = (0..9).map(|j| 0.2 + 0.15 * (6.0 * t + j as f64).sin()).collect();
            let tau: Vec<f64> = (0..3)
                .map(|i| {
                    (0..9)
                        .map(|j| {
                            let (fa, fp) = set.muscles[j].hill.rigid_tendon_force(l[j], v[j]).unwrap_or((0.0, 0.0));
                            arms[i * 9 + j] * (act[j] * fa + fp)
                        })
                        .sum()
                })
                .collect();
            let t0 = Instant::now();
            ls.solve_frame(&set, &arms, &l, &v, &tau, &mut res).map_err(me)?;
            let ns = t0.elapsed().as_nanos();
            if !res.outcome.is_solved() {
                return Err(err!("leg9 frame {fr}: {:?}", res.outcome));
            }
            times.push(ns as f64 / 1e3);
            let pr = ls.last_problem(3);
            writeln!(f, "{} {} {} {}", pr.k, pr.n, p, ns).map_err(io)?;
            for row in [pr.a, pr.b, pr.lb, pr.ub, pr.w, ls.last_x()] {
                writeln!(f, "{}", line(row)).map_err(io)?;
            }
        }
        medians.push((p, median(times)));
    }
    f.flush().map_err(io)?;
    Ok(medians)
}

/// `myodyn bench [--c3d FILE] [--sharing-frames OUT]`: the lines of this module's figures.
pub fn run(c3d: Option<&Path>, frames: Option<&Path>) -> Result<String> {
    let mut s = format!("body12_flight_projection_us {:.3} us\n", body12_flight_projection_us()?);
    if let Some(p) = c3d {
        s.push_str(&format!("c3d_read_ms {:.3} ms\n", c3d_read_ms(p)?));
    }
    if let Some(p) = frames {
        for (e, t) in write_sharing_frames(p)? {
            s.push_str(&format!("sharing_p{e}_us {t:.3} us\n"));
        }
    }
    Ok(s)
}
