//! A motion of body44 restricted to the sagittal plane gives the planar model's torques and
//! reactions (issue 8, "How it is judged"): every flexion torque and in-plane reaction of the
//! spatial natural-coordinate solve equals those of crates/dynamics' two planar formulations
//! (Blajer's projection method and planar natural coordinates) on `PlanarModel`s built with
//! myodyn-model's `PlanarSpec` from the same inertial parameters about the out-of-plane axis, to
//! 1e-9 of each series' largest magnitude, straight-knee frames included.

use myodyn_dynamics::planar::{
    natural::{self as pnat, NaturalData},
    projection::{self, ProjectionData},
    JointLoads, PointKinematics, PointLoad, SegmentKinematics,
};
use myodyn_model::planar::{InertiaSpec, MassSpec};
use myodyn_model::{PlanarModel, PlanarSpec, RootMode, SegmentSpec};
use myodyn_natural3d::body44::{body44_model, Subject};
use myodyn_natural3d::kinematics::{body_motions, natural_from_motions};
use myodyn_natural3d::{inverse_dynamics, BodyMotion, Data, ExternalLoad, Model};
use nalgebra::Vector3;

/// Sub-trees of body44 (body names, parents first): each becomes a planar tree with a prescribed
/// root at the first body's proximal joint. The upper torso carries the neck, head and both arms.
fn chains(model: &Model) -> Vec<Vec<usize>> {
    let idx = |n: &str| model.body_index(n).unwrap();
    let legs = ["r", "l"].map(|s| {
        ["thigh", "shank", "foot"]
            .map(|b| format!("{b}_{s}"))
            .to_vec()
    });
    let arms = ["r", "l"].map(|s| {
        ["upper_arm", "forearm", "hand"]
            .map(|b| format!("{b}_{s}"))
            .to_vec()
    });
    let mut upper: Vec<String> = ["upper_torso", "neck", "head"].map(String::from).to_vec();
    upper.extend(arms[0].iter().cloned());
    upper.extend(arms[1].iter().cloned());
    [
        legs[0].clone(),
        legs[1].clone(),
        arms[0].clone(),
        arms[1].clone(),
        upper,
    ]
    .iter()
    .map(|c| c.iter().map(|n| idx(n)).collect())
    .collect()
}

/// A planar landmark: a point fixed in a body (body index, body-frame position).
type Landmark = (usize, Vector3<f64>);

/// The planar model of a sub-tree: segment i runs from body i's origin (its proximal joint) to
/// its `point_j` (the next body's joint, or the heel / hand tip / vertex); a joint that is not at
/// the parent's `point_j` (the shoulders on the upper torso) is an attached point with the
/// sagittal projection of its location. Mass, COM projected on the sagittal plane, inertia about
/// the medio-lateral (z) axis.
fn planar_chain(model: &Model, chain: &[usize]) -> (PlanarModel, Vec<(String, Landmark)>) {
    let mut segs = Vec::new();
    let mut lengths = Vec::new();
    let mut marks: Vec<(String, Landmark)> = vec![("p0".into(), (chain[0], Vector3::zeros()))];
    let frac = |d: Vector3<f64>, c: Vector3<f64>| {
        let l2 = d.x * d.x + d.y * d.y;
        [(c.x * d.x + c.y * d.y) / l2, (-c.x * d.y + c.y * d.x) / l2]
    };
    for (i, &b) in chain.iter().enumerate() {
        let s = &model.bodies[b].spec;
        let d = s.point_j;
        assert!(
            d.z.abs() < 1e-15,
            "{}: distal point out of the sagittal plane",
            s.name
        );
        let [along, perp] = frac(d, s.inertia.com);
        let (proximal, parent, attach) = if i == 0 {
            ("p0".to_string(), None, None)
        } else {
            let p = s.joint.parent.unwrap();
            let ps = &model.bodies[p].spec;
            let loc = s.joint.location_in_parent;
            if (loc - ps.point_j).norm() < 1e-15 {
                (format!("d_{}", ps.name), Some(ps.name.clone()), None)
            } else {
                let name = format!("j_{}", s.name);
                marks.push((name.clone(), (b, Vector3::zeros())));
                (name, Some(ps.name.clone()), Some(frac(ps.point_j, loc)))
            }
        };
        marks.push((format!("d_{}", s.name), (b, d)));
        segs.push(SegmentSpec {
            name: s.name.clone(),
            joint: s.joint.name.clone(),
            proximal,
            distal: format!("d_{}", s.name),
            parent,
            mass: MassSpec::Kg(s.inertia.mass),
            com: along,
            com_perp: perp,
            inertia: InertiaSpec::KgM2(s.inertia.inertia[(2, 2)]),
            length: Some(d.norm()),
            attach,
        });
        lengths.push(d.norm());
    }
    let pm = PlanarSpec {
        name: format!("sagittal_{}", model.bodies[chain[0]].spec.name),
        root_landmark: "p0".into(),
        root: RootMode::Prescribed,
        segments: segs,
        gravity: 9.81,
    }
    .resolve(1.0, &lengths)
    .unwrap();
    (pm, marks)
}

/// Sagittal motion at time `t`: pelvis x, y translation and tilt about z, every joint's flexion
/// (θ1 about z); all other coordinates zero. The knee flexions cross zero (straight knee).
fn motion(model: &Model, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = model.n_dof;
    let (mut z, mut zd, mut zdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut set = |k: usize, a: f64, b: f64, w: f64, c: f64| {
        let (s, co) = (w * t + c).sin_cos();
        z[k] = a + b * s;
        zd[k] = b * w * co;
        zdd[k] = -b * w * w * s;
    };
    set(0, 0.3, 0.2, 2.0, 0.1);
    set(1, 0.95, 0.05, 5.0, 0.4);
    set(3, 0.05, 0.15, 3.0, 0.7);
    for (b, body) in model.bodies.iter().enumerate().skip(1) {
        let k = body.z_offset;
        let fb = b as f64;
        let knee = body.spec.joint.name.starts_with("knee");
        let (a, amp) = if knee { (0.0, 0.7) } else { (0.1, 0.4) };
        set(k, a, amp, 2.0 + 0.3 * fb, 0.5 * fb);
    }
    (z, zd, zdd)
}

fn scale(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

#[test]
fn sagittal_motion_gives_the_planar_models_torques_and_reactions() {
    let model = body44_model(Subject {
        mass_kg: 72.0,
        height_m: 1.78,
    })
    .unwrap();
    let chains = chains(&model);
    let planars: Vec<(PlanarModel, Vec<(String, Landmark)>)> =
        chains.iter().map(|c| planar_chain(&model, c)).collect();
    let foot_r = model.body_index("foot_r").unwrap();
    let mut data = Data::new(&model);
    let mut motions = vec![BodyMotion::default(); model.bodies.len()];
    let (mut q, mut qd, mut qdd) = (
        vec![0.0; model.n_q],
        vec![0.0; model.n_q],
        vec![0.0; model.n_q],
    );
    // series[chain][joint][0 = torque, 1 = fx, 2 = fy]: (spatial, projection, planar natural)
    let mut series: Vec<Vec<[[Vec<f64>; 3]; 3]>> = chains
        .iter()
        .map(|c| c.iter().map(|_| Default::default()).collect())
        .collect();
    let mut straight = 0;
    let mut max_out_of_plane_force = 0.0f64;
    for f in 0..61 {
        let t = f as f64 * 0.025;
        let (z, zd, zdd) = motion(&model, t);
        body_motions(&model, &z, &zd, &zdd, &mut motions);
        natural_from_motions(&model, &motions, &mut q, &mut qd, &mut qdd);
        let ft = &motions[foot_r];
        let force = Vector3::new(120.0 * (3.0 * t).sin(), 650.0 + 80.0 * t.cos(), 0.0);
        let point = Vector3::new(ft.origin.x + 0.08, 0.0, ft.origin.z);
        let free = 2.5 * (2.0 * t).cos();
        let load = ExternalLoad {
            body: foot_r,
            force,
            point,
            moment: Vector3::new(0.0, 0.0, free),
        };
        inverse_dynamics(&model, &mut data, &q, &qd, &qdd, &[load], f).unwrap();
        for (ci, (chain, pm)) in chains.iter().zip(&planars).enumerate() {
            // landmark kinematics (x, y) from the spatial body motions
            let (pm, marks) = (&pm.0, &pm.1);
            let mut pk = PointKinematics::zeros(pm.points.len());
            for (k, name) in pm.points.iter().enumerate() {
                let (b, local) = marks.iter().find(|m| &m.0 == name).unwrap().1;
                let m = &motions[b];
                let p = m.rot * local;
                let r = m.origin + p;
                let v = m.vel + m.omega.cross(&p);
                let a = m.acc + m.alpha.cross(&p) + m.omega.cross(&m.omega.cross(&p));
                pk.r[k] = [r.x, r.y];
                pk.v[k] = [v.x, v.y];
                pk.a[k] = [a.x, a.y];
            }
            let loads: Vec<PointLoad> = chain
                .iter()
                .position(|&b| b == foot_r)
                .map(|s| PointLoad {
                    segment: s,
                    force: [force.x, force.y],
                    point: [point.x, point.y],
                    moment: free,
                })
                .into_iter()
                .collect();
            let n = pm.n_segments();
            let mut sk = SegmentKinematics::zeros(n);
            sk.fill_from_points(pm, &pk);
            let mut out_p = JointLoads::zeros(n);
            projection::inverse_dynamics(pm, &mut ProjectionData::new(pm), &sk, &loads, &mut out_p)
                .unwrap();
            let mut out_n = JointLoads::zeros(n);
            pnat::inverse_dynamics(pm, &mut NaturalData::new(pm), &pk, &loads, &mut out_n).unwrap();
            for (i, &b) in chain.iter().enumerate() {
                let jr = &data.joints[b];
                let s = &mut series[ci][i];
                let vals = [
                    [jr.torque[0], out_p.torque[i], out_n.torque[i]],
                    [jr.force.x, out_p.reaction[i][0], out_n.reaction[i][0]],
                    [jr.force.y, out_p.reaction[i][1], out_n.reaction[i][1]],
                ];
                for (c, v) in vals.iter().enumerate() {
                    for k in 0..3 {
                        s[c][k].push(v[k]);
                    }
                }
                max_out_of_plane_force = max_out_of_plane_force.max(jr.force.z.abs());
            }
        }
        let kr = model.body_index("shank_r").unwrap();
        if data.joints[kr].angles[0].abs() < 0.05 {
            straight += 1;
        }
    }
    assert!(
        straight >= 2,
        "the motion must contain straight-knee frames ({straight})"
    );
    assert!(
        max_out_of_plane_force < 1e-9,
        "out-of-plane reaction {max_out_of_plane_force:e}"
    );
    let what = ["flexion torque", "reaction fx", "reaction fy"];
    for (ci, chain) in chains.iter().enumerate() {
        for (i, &b) in chain.iter().enumerate() {
            for c in 0..3 {
                let [sp, pr, na] = &series[ci][i][c];
                let sc = scale(sp).max(scale(pr));
                assert!(
                    sc > 1e-3,
                    "{} {}: series is trivially zero",
                    model.bodies[b].spec.joint.name,
                    what[c]
                );
                for (other, name) in [(pr, "projection"), (na, "planar natural")] {
                    let err = sp
                        .iter()
                        .zip(other.iter())
                        .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
                    assert!(
                        err <= 1e-9 * sc,
                        "{} {} vs {name}: max error {err:e}, scale {sc:e}",
                        model.bodies[b].spec.joint.name,
                        what[c]
                    );
                }
            }
        }
    }
}
