use myodyn_par::{join, Session};

fn work(n: u64) -> u64 {
    let mut x = 1u64;
    for i in 0..n {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(i);
    }
    x
}

#[test]
fn results_equal_the_sequential_ones_in_and_out_of_a_session() {
    let seq = (work(10_000), work(20_000));
    assert_eq!(join(|| work(10_000), || work(20_000)), seq, "no session: sequential");
    let _s = Session::start();
    for _ in 0..2000 {
        assert_eq!(join(|| work(10_000), || work(20_000)), seq);
    }
}

#[test]
fn closures_borrow_and_mutate_the_callers_data() {
    let _s = Session::start();
    let mut left = vec![0.0f64; 1000];
    let mut right = vec![0.0f64; 1000];
    let input: Vec<f64> = (0..1000).map(|i| i as f64).collect();
    for _ in 0..500 {
        let (a, b) = join(
            || {
                for (o, x) in left.iter_mut().zip(&input) {
                    *o += 2.0 * x;
                }
                left.len()
            },
            || {
                for (o, x) in right.iter_mut().zip(&input) {
                    *o += 3.0 * x;
                }
                right.len()
            },
        );
        assert_eq!((a, b), (1000, 1000));
    }
    assert_eq!(left[7], 500.0 * 14.0);
    assert_eq!(right[7], 500.0 * 21.0);
}

#[test]
fn outside_a_session_a_panic_also_waits_for_the_other_side() {
    // (no Session here; other tests may hold one, so this may run either way: the same rule)
    let flag = std::sync::atomic::AtomicBool::new(false);
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        join(|| panic!("left"), || flag.store(true, std::sync::atomic::Ordering::SeqCst))
    }));
    assert!(r.is_err());
    assert!(flag.load(std::sync::atomic::Ordering::SeqCst));
}

#[test]
fn nested_joins_run_and_give_the_same_results() {
    let _s = Session::start();
    let (a, (b, c)) = join(|| work(1000), || join(|| work(2000), || work(3000)));
    assert_eq!((a, b, c), (work(1000), work(2000), work(3000)));
    let ((a, b), c) = join(|| join(|| work(1000), || work(2000)), || work(3000));
    assert_eq!((a, b, c), (work(1000), work(2000), work(3000)));
}

#[test]
fn joins_from_many_threads_at_once_are_all_correct() {
    let _s = Session::start();
    std::thread::scope(|sc| {
        for t in 0..4u64 {
            sc.spawn(move || {
                for k in 0..300 {
                    let (a, b) = join(|| work(100 + t + k), || work(200 + t + k));
                    assert_eq!((a, b), (work(100 + t + k), work(200 + t + k)));
                }
            });
        }
    });
}

#[test]
fn a_panic_in_either_closure_reaches_the_caller_after_both_finished() {
    let _s = Session::start();
    let flag = std::sync::atomic::AtomicBool::new(false);
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        join(
            || panic!("left"),
            || {
                work(100_000);
                flag.store(true, std::sync::atomic::Ordering::SeqCst);
            },
        )
    }));
    assert!(r.is_err());
    assert!(flag.load(std::sync::atomic::Ordering::SeqCst), "the right side finished first");
    let r = std::panic::catch_unwind(|| join(|| 1, || -> u32 { panic!("right") }));
    assert!(r.is_err());
    // the worker still works afterwards
    assert_eq!(join(|| 1, || 2), (1, 2));
}
