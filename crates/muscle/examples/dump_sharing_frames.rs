//! Writes the leg9 9×3 benchmark frames (the same smooth gait-like sequence as
//! `benches/sharing.rs`) as plain text, with this crate's solutions, for the SciPy SLSQP
//! side-by-side timing in `tools/golden/muscle_slsqp.py`.
//!
//! Usage: `cargo run -p myodyn-muscle --release --example dump_sharing_frames -- OUT.txt`
//! Format: per problem one line `k n p nanoseconds`, then lines A (row-major), b, lb, ub, w, x.
use myodyn_muscle::leg9::leg9_poses;
use myodyn_muscle::sharing::{Criterion, FrameResult, LoadSharing};
use myodyn_muscle::{leg9, BodyPose, Leg9Scale, SharingOptions};
use std::io::Write;

fn gait_poses(scale: &Leg9Scale, t: f64) -> [BodyPose; 4] {
    let w = 2.0 * std::f64::consts::PI;
    leg9_poses(
        scale,
        [t, 0.9],
        0.05 * (w * t).sin(),
        0.3 * (w * t).sin(),
        -0.6 + 0.5 * (w * t + 1.0).sin(),
        0.15 * (w * t + 2.0).sin(),
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .ok_or("usage: dump_sharing_frames OUT.txt")?;
    let set = leg9(Leg9Scale::model())?;
    let scale = Leg9Scale::model();
    let mut f = std::io::BufWriter::new(std::fs::File::create(&out)?);
    let line = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.17e}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    for (crit, p) in [
        (Criterion::Activation { exponent: 2.0 }, 2.0),
        (Criterion::Activation { exponent: 3.0 }, 3.0),
    ] {
        let mut ls = LoadSharing::new(crit, SharingOptions::default(), None)?;
        let mut res = FrameResult::default();
        for fr in 0..200 {
            let t = fr as f64 * 0.01;
            let poses = gait_poses(&scale, t);
            let (pp, pm) = (gait_poses(&scale, t + 1e-6), gait_poses(&scale, t - 1e-6));
            let mut arms = vec![0.0; 27];
            set.moment_arms(&poses, &mut arms)?;
            let l: Vec<f64> = set
                .muscles
                .iter()
                .map(|m| m.path.length(&poses))
                .collect::<Result<_, _>>()?;
            let v: Vec<f64> = set
                .muscles
                .iter()
                .map(|m| Ok((m.path.length(&pp)? - m.path.length(&pm)?) / 2e-6))
                .collect::<Result<_, myodyn_muscle::MuscleError>>()?;
            let act: Vec<f64> = (0..9)
                .map(|j| 0.2 + 0.15 * (6.0 * t + j as f64).sin())
                .collect();
            let tau: Vec<f64> = (0..3)
                .map(|i| {
                    (0..9)
                        .map(|j| {
                            let (fa, fp) = set.muscles[j]
                                .hill
                                .rigid_tendon_force(l[j], v[j])
                                .unwrap_or((0.0, 0.0));
                            arms[i * 9 + j] * (act[j] * fa + fp)
                        })
                        .sum()
                })
                .collect();
            let t0 = std::time::Instant::now();
            ls.solve_frame(&set, &arms, &l, &v, &tau, &mut res)?;
            let ns = t0.elapsed().as_nanos();
            if !res.outcome.is_solved() {
                return Err(format!("frame {fr}: {:?}", res.outcome).into());
            }
            let pr = ls.last_problem(3);
            writeln!(f, "{} {} {} {}", pr.k, pr.n, p, ns)?;
            for row in [pr.a, pr.b, pr.lb, pr.ub, pr.w, ls.last_x()] {
                writeln!(f, "{}", line(row))?;
            }
        }
    }
    Ok(())
}
