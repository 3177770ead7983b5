//! `Monitor::push` allocates nothing: a counting global allocator sees no
//! allocation on this thread between the monitor's construction and `finish`.

use crosswind_sim::requirement::{Monitor, SignalSample, evaluate, parse};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(|c| c.get())
}

#[test]
fn push_and_finish_allocate_nothing() {
    let before = allocations();
    let v: Vec<u64> = Vec::with_capacity(8);
    assert!(allocations() > before && v.capacity() >= 8, "the counter sees this thread's allocations");
    let dt = 0.01;
    let n = 6001;
    // A trial with gusts and excursions, so every operator's buffers fill and drain.
    let samples: Vec<SignalSample> = (0..n)
        .map(|k| {
            let t = k as f64 * dt;
            SignalSample {
                t,
                d: 6.0 * (0.7 * t).sin() * (-0.02 * t).exp(),
                u: 9.0 * (1.3 * t).cos(),
                u_applied: (9.0 * (1.3 * t).cos()).clamp(-7.0, 7.0),
                u_max: 7.0,
                gust: if (t % 17.0) < 3.0 { 4.0 } else { 0.0 },
                band: 4.0,
                ..Default::default()
            }
        })
        .collect();
    for spec in [
        "always[10, end] (abs(d) <= 4)",
        "always (gust > 0.5 -> eventually[0, 15] always[0, 5] (abs(d) <= band))",
        "always (eventually[0, 2] (abs(u_applied) < u_max))",
        "eventually always[0, 3] (abs(d) < 2) and (abs(d) < 8 until[1, 30] abs(u) > 8.5)",
    ] {
        let f = parse(spec).unwrap();
        let mut m = Monitor::new(&f, dt, n).unwrap();
        for round in 0..2 {
            let before = allocations();
            for s in &samples {
                m.push(s);
            }
            let rho = m.finish();
            assert_eq!(allocations(), before, "{spec}: round {round} allocated");
            assert_eq!(rho.map(f64::to_bits), Some(evaluate(&f, dt, samples.as_slice()).unwrap().to_bits()), "{spec}");
            m.reset();
        }
    }
}
