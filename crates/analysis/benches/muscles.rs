//! The per-frame muscle stage of `myodyn run` (issue 4): leg3 inverse dynamics → leg9 geometry
//! (poses, lengths, velocities, moment arms) + load sharing + improved reactions, over every frame
//! of Winter's walking trial (106 frames; the throughput figure is per frame), warm-started from
//! the previous frame as in a run. Falls back to the generated demo trial when ../shared/data is
//! absent. Peer figures (issue 4): SciPy SLSQP 1.08 ms (p = 3), Clarabel 350–650 µs per solve,
//! OpenSim Static Optimization 21–49 ms per frame (18 muscles).
//!
//! `CARGO_TARGET_DIR=... cargo bench -p myodyn-analysis --features bench --bench muscles -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use myodyn_analysis::muscles::{MuscleFrame, MuscleOptions, MuscleStage};
use myodyn_analysis::planar::PlanarResult;
use myodyn_analysis::study::Study;
use std::hint::black_box;
use std::path::Path;

fn trial() -> (PlanarResult, Study, std::path::PathBuf, &'static str) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/winter_muscles/study.toml");
    let data = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/winter-gait/walk.trc"));
    let mut s = Study::from_str(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
    if data.exists() {
        let r = myodyn_analysis::run::analyse_leg_study(&s, &path).unwrap().result;
        (r, s, path, "winter")
    } else {
        println!("SKIPPED (data absent): {} — using the generated demo trial", data.display());
        let model = myodyn_analysis::demo::demo_model().unwrap();
        let t = myodyn_analysis::demo::demo_trial(&model);
        let spec = myodyn_model::builtin::leg3_spec();
        let proc_ = myodyn_analysis::planar::Processing { marker_cutoff_hz: None, order: 2, scheme: myodyn_signal::DiffScheme::Central5 };
        let r = myodyn_analysis::planar::analyse(&spec, myodyn_analysis::demo::DEMO_MASS, &t, None, myodyn_analysis::planar::Formulation::Projection, &proc_).unwrap();
        s.subject.mass_kg = Some(myodyn_analysis::demo::DEMO_MASS);
        (r, s, path, "demo")
    }
}

fn bench(c: &mut Criterion) {
    let (r, s, path, name) = trial();
    let nf = r.time.len();
    let mut g = c.benchmark_group(format!("muscle_stage_leg3_leg9_{name}"));
    g.throughput(Throughput::Elements(nf as u64));
    for (criterion, hill) in [("cubic-stress", Some(false)), ("cubic-stress", Some(true)), ("activation", None), ("min-max", None), ("pseudo-inverse", None)] {
        let mut sec = s.muscles.clone().unwrap();
        sec.criterion = criterion.into();
        sec.hill = hill;
        let opts = MuscleOptions::from_section(&sec, &path).unwrap();
        let mut stage = MuscleStage::new(&r.model, s.subject.mass_kg.unwrap(), &opts).unwrap();
        let mut out = MuscleFrame::default();
        let label = if hill == Some(true) { format!("{criterion}+hill") } else { criterion.to_string() };
        g.bench_function(label, |b| {
            b.iter(|| {
                for f in 0..nf {
                    stage.frame(&r.kin[f], &r.loads[f], 0.0, 0.0, &mut out).unwrap();
                    black_box(&out.reactions);
                }
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
