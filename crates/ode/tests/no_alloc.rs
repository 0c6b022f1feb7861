//! The step loops of both steppers must not allocate (counting global allocator). The count is
//! per thread: this file shares its test binary with the crate's other tests (tests/all.rs),
//! which allocate on their own threads at the same time.

use myodyn_ode::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;
thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn allocs() -> usize {
    ALLOCS.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        // try_with: no count (rather than a panic) while a thread's locals are torn down
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static A: Counting = Counting;

struct Pendulum;
impl OdeSystem for Pendulum {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = y[1];
        dy[1] = -19.62 * y[0].sin();
        Ok(())
    }
}

#[test]
fn steppers_do_not_allocate_per_step() {
    let mut sys = Pendulum;
    let mut out = [0.0; 2];
    let mut d = Dopri5::new(2, Dopri5Options::with_tol(1e-8, 1e-8)).unwrap();
    d.init(&mut sys, 0.0, &[1.0, 0.0], 5.0).unwrap();
    let mut r = Rodas4::new(2, Rodas4Options::with_tol(1e-6, 1e-6)).unwrap();
    r.init(&mut sys, 0.0, &[1.0, 0.0], 5.0).unwrap();
    let before = allocs();
    let mut n = 0;
    while !d.step(&mut sys).unwrap() {
        d.dense_eval(0.5 * (d.t_old() + d.t()), &mut out);
        n += 1;
    }
    while !r.step(&mut sys).unwrap() {
        r.dense_eval(0.5 * (r.t_old() + r.t()), &mut out);
        n += 1;
    }
    let after = allocs();
    assert!(n > 50);
    assert_eq!(
        after - before,
        0,
        "{} allocations in {n} steps",
        after - before
    );
}
