//! How long two halves of `n` iterations of work take on two threads, by four routes: one
//! thread; a thread spawned per section (`std::thread::scope`); a parked worker woken by a
//! channel; `myodyn_par::join` on its spinning worker. Usage:
//! `cargo run --release -p myodyn-par --example latency -- 3000000`
use std::time::Instant;

fn work(n: u64) -> u64 {
    let mut x = 1u64;
    for i in 0..n {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(i);
    }
    x
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn main() {
    let n: u64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(3_000_000);
    let reps = 15;
    let time = |f: &mut dyn FnMut() -> u64| {
        median((0..reps).map(|_| {
            std::thread::sleep(std::time::Duration::from_millis(3));
            let t = Instant::now();
            std::hint::black_box(f());
            t.elapsed().as_secs_f64() * 1e3
        }).collect())
    };
    let serial = time(&mut || work(2 * n));
    let spawned = time(&mut || std::thread::scope(|s| {
        let h = s.spawn(|| work(n));
        work(n) ^ h.join().unwrap()
    }));
    let (tx, rx) = std::sync::mpsc::channel::<u64>();
    let (rtx, rrx) = std::sync::mpsc::channel::<u64>();
    std::thread::spawn(move || {
        for j in rx {
            let _ = rtx.send(work(j));
        }
    });
    let woken = time(&mut || {
        tx.send(n).unwrap();
        work(n) ^ rrx.recv().unwrap()
    });
    let _session = myodyn_par::Session::start();
    let spinning = time(&mut || {
        let (a, b) = myodyn_par::join(|| work(n), || work(n));
        a ^ b
    });
    println!("2 × {n} iterations, median of {reps}:");
    println!("  one thread          {serial:.3} ms");
    println!("  spawned per section {spawned:.3} ms");
    println!("  parked worker woken {woken:.3} ms");
    println!("  spinning worker     {spinning:.3} ms (myodyn_par::join)");
}
