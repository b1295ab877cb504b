//! The fuzz harness without libFuzzer (stable Rust, no sanitizer, no coverage guidance):
//! random inputs from a fixed seed, mutated from earlier ones, for a time budget.
//! `FUZZ_SECONDS=300 cargo test --release -- --ignored --nocapture`.

use std::time::{Duration, Instant};

struct XorShift(u64);
impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

#[test]
#[ignore]
fn random_bytes_never_break_the_batch_step() {
    let secs: u64 = std::env::var("FUZZ_SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(60);
    let mut rng = XorShift(0x005e_ed0f_7a0c_u64);
    let start = Instant::now();
    let mut pool: Vec<Vec<u8>> = Vec::new();
    let mut execs = 0u64;
    while start.elapsed() < Duration::from_secs(secs) {
        let mut data = if pool.is_empty() || rng.next().is_multiple_of(4) {
            let len = (rng.next() % 512) as usize;
            (0..len).map(|_| rng.next() as u8).collect::<Vec<u8>>()
        } else {
            let mut d = pool[(rng.next() as usize) % pool.len()].clone();
            for _ in 0..1 + rng.next() % 8 {
                if d.is_empty() {
                    d.push(0);
                }
                let at = (rng.next() as usize) % d.len();
                d[at] = rng.next() as u8;
            }
            d
        };
        if rng.next().is_multiple_of(8) {
            data.truncate((rng.next() as usize) % (data.len() + 1));
        }
        truck_core_fuzz::run(&data);
        if pool.len() < 4096 {
            pool.push(data);
        } else {
            let k = (rng.next() as usize) % pool.len();
            pool[k] = data;
        }
        execs += 1;
    }
    println!("stable fuzz: {execs} executions in {:.0} s, no finding", start.elapsed().as_secs_f64());
}

/// The inputs of every fuzzer finding (fuzz/regressions/, one file each), replayed: each once
/// broke a promise (a genuine state refused on restore, a NaN LTR in the observation, NaN and
/// -inf rewards) and must not again.
#[test]
fn past_findings_stay_fixed() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("regressions");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        truck_core_fuzz::run(&std::fs::read(&path).unwrap());
        n += 1;
    }
    assert!(n >= 4, "{n} regression inputs in {}", dir.display());
}
