//! While a `sessions_off` guard is alive (a process-wide switch: this file is its own test
//! process), a session opens nothing and `join` runs both halves on the calling thread; after
//! it, sessions work again.

#[test]
fn disabled_sessions_run_both_halves_here() {
    let here = std::thread::current().id();
    let slow_first = || {
        std::thread::sleep(std::time::Duration::from_millis(20));
        std::thread::current().id()
    };
    {
        // with a session open the worker takes the second half while the first sleeps (at
        // least once in ten tries, on a loaded machine too): what the check below would see
        let _s = myodyn_par::Session::start();
        let elsewhere = (0..10).any(|_| myodyn_par::join(slow_first, || std::thread::current().id()).1 != here);
        assert!(elsewhere, "with a session the worker runs the second half");
    }
    {
        let _off = myodyn_par::sessions_off();
        let _s = myodyn_par::Session::start();
        for _ in 0..10 {
            let (a, b) = myodyn_par::join(slow_first, || std::thread::current().id());
            assert_eq!((a, b), (here, here));
        }
    }
    let _s = myodyn_par::Session::start();
    let elsewhere = (0..10).any(|_| myodyn_par::join(slow_first, || std::thread::current().id()).1 != here);
    assert!(elsewhere, "sessions work again after the guard");
}
