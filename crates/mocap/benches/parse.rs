//! Parse throughput: C3D (jump file, in memory), TRC and MOT (ISB running, 6001 frames).
//! Criterion reports bytes/s; frames/s = bytes/s / (file bytes / frames), printed below.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use myodyn_mocap::{c3d, sto, trc};
use std::hint::black_box;
use std::path::PathBuf;

fn data(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/"
    ))
    .join(rel);
    if p.exists() {
        Some(p)
    } else {
        println!("SKIPPED (data absent): {}", p.display());
        None
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("parse");
    if let Some(p) = data("jump/vertical_jump_sample_jump2.c3d") {
        let bytes = std::fs::read(&p).unwrap();
        let frames = c3d::parse(&p, &bytes).unwrap().n_frames;
        println!(
            "c3d: {} bytes, {frames} frames ({:.0} bytes/frame)",
            bytes.len(),
            bytes.len() as f64 / frames as f64
        );
        g.throughput(Throughput::Bytes(bytes.len() as u64));
        g.bench_function("c3d_jump", |b| {
            b.iter(|| c3d::parse(&p, black_box(&bytes)).unwrap())
        });
        let c = c3d::parse(&p, &bytes).unwrap();
        let pfs = c.force_platforms().unwrap();
        g.throughput(Throughput::Elements(
            c.analog.samples[0].len() as u64 * pfs.len() as u64,
        ));
        g.bench_function("c3d_jump_platforms", |b| {
            b.iter(|| {
                pfs.iter()
                    .map(|pf| pf.data(&c, &Default::default()).unwrap().force.len())
                    .sum::<usize>()
            })
        });
    }
    if let Some(p) = data("isb-running/running.trc") {
        let text = std::fs::read_to_string(&p).unwrap();
        println!("trc: {} bytes, 6001 frames", text.len());
        g.throughput(Throughput::Bytes(text.len() as u64));
        g.bench_function("trc_running", |b| {
            b.iter(|| trc::parse(&p, black_box(&text)).unwrap())
        });
    }
    if let Some(p) = data("isb-running/running_grf.mot") {
        let text = std::fs::read_to_string(&p).unwrap();
        g.throughput(Throughput::Bytes(text.len() as u64));
        g.bench_function("mot_running_grf", |b| {
            b.iter(|| sto::parse(&p, black_box(&text)).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
