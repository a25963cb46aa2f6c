//! Soak runner: feeds COUNT pseudo-random byte strings to
//! `hydroarm_fuzz::exercise` (the decoder of the libFuzzer target) on a
//! stable compiler, with a watchdog for hangs.
//!
//! ```text
//! cargo run --release --manifest-path fuzz/Cargo.toml --no-default-features --bin soak -- [COUNT] [options]
//!   COUNT            inputs to run (default 1000000)
//!   --seed S         base seed (default 1); input i is a function of (S, i) alone
//!   --threads N      worker threads (default 1)
//!   --max-len L      longest input in bytes (default 200)
//!   --hang-secs T    an input running longer than T s is a hang (default 10)
//!   --replay I       run input I only (as printed for a failure)
//!   --file PATH      run one input read from a file (e.g. a cargo-fuzz artifact)
//!   --keep-going     count failures instead of stopping at the first
//! ```
//!
//! Exit status: 0 all passed, 1 a panic (contract violation), 2 a hang.
use std::panic;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// splitmix64: the bytes of input i depend on (seed, i) only.
fn splitmix(x: &mut u64) -> u64 {
    *x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn input(seed: u64, i: u64, max_len: usize, buf: &mut Vec<u8>) {
    let mut s = seed.wrapping_mul(0xD1B5_4A32_D192_ED03) ^ i;
    let len = 1 + (splitmix(&mut s) % max_len as u64) as usize;
    buf.clear();
    while buf.len() < len {
        buf.extend_from_slice(&splitmix(&mut s).to_le_bytes());
    }
    buf.truncate(len);
}

fn hex(data: &[u8]) -> String {
    data.iter().map(|b| format!("{b:02x}")).collect()
}

struct Args {
    count: u64,
    seed: u64,
    threads: usize,
    max_len: usize,
    hang_secs: u64,
    replay: Option<u64>,
    file: Option<String>,
    keep_going: bool,
}

fn parse_args() -> Args {
    let mut a = Args { count: 1_000_000, seed: 1, threads: 1, max_len: 200, hang_secs: 10, replay: None, file: None, keep_going: false };
    let mut it = std::env::args().skip(1);
    let num = |v: Option<String>, what: &str| -> u64 {
        let v = v.unwrap_or_else(|| panic!("{what} needs a value"));
        let v = v.replace('_', "");
        // Accept 1e7 as well as 10000000.
        v.parse::<u64>().ok().or_else(|| v.parse::<f64>().ok().filter(|x| *x >= 0.0).map(|x| x as u64)).unwrap_or_else(|| panic!("bad {what}: {v}"))
    };
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--seed" => a.seed = num(it.next(), "--seed"),
            "--threads" => a.threads = num(it.next(), "--threads").max(1) as usize,
            "--max-len" => a.max_len = num(it.next(), "--max-len").max(1) as usize,
            "--hang-secs" => a.hang_secs = num(it.next(), "--hang-secs").max(1),
            "--replay" => a.replay = Some(num(it.next(), "--replay")),
            "--file" => a.file = it.next(),
            "--keep-going" => a.keep_going = true,
            "-h" | "--help" => {
                eprintln!("usage: soak [COUNT] [--seed S] [--threads N] [--max-len L] [--hang-secs T] [--replay I] [--file PATH] [--keep-going]");
                std::process::exit(0);
            }
            other => a.count = num(Some(other.to_string()), "COUNT"),
        }
    }
    a
}

fn main() {
    let args = parse_args();
    if let Some(path) = &args.file {
        let data = std::fs::read(path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"));
        eprintln!("running {path} ({} bytes): {}", data.len(), hex(&data));
        hydroarm_fuzz::exercise(&data);
        eprintln!("ok");
        return;
    }
    if let Some(i) = args.replay {
        let mut buf = Vec::new();
        input(args.seed, i, args.max_len, &mut buf);
        eprintln!("input {i} (seed {}, max-len {}): {}", args.seed, args.max_len, hex(&buf));
        hydroarm_fuzz::exercise(&buf);
        eprintln!("ok");
        return;
    }

    // Panics are reported by the worker with the input; keep the default
    // hook's message too (it says where).
    let done = Arc::new(AtomicU64::new(0));
    let failures = Arc::new(AtomicUsize::new(0));
    let stop = Arc::new(AtomicBool::new(false));
    // Per thread: the input index it is running (u64::MAX: idle) and since when (ms).
    let current: Arc<Vec<(AtomicU64, AtomicU64)>> = Arc::new((0..args.threads).map(|_| (AtomicU64::new(u64::MAX), AtomicU64::new(0))).collect());
    let start = Instant::now();
    eprintln!(
        "soak: {} inputs, seed {}, {} thread(s), inputs of 1..={} bytes",
        args.count, args.seed, args.threads, args.max_len
    );

    let watchdog = {
        let (current, stop, hang) = (Arc::clone(&current), Arc::clone(&stop), args.hang_secs);
        let (seed, max_len) = (args.seed, args.max_len);
        std::thread::spawn(move || {
            while !stop.load(Ordering::Relaxed) {
                std::thread::sleep(Duration::from_millis(200));
                let now = start.elapsed().as_millis() as u64;
                for (t, (idx, since)) in current.iter().enumerate() {
                    let i = idx.load(Ordering::Relaxed);
                    if i != u64::MAX && now.saturating_sub(since.load(Ordering::Relaxed)) > hang * 1000 {
                        let mut buf = Vec::new();
                        input(seed, i, max_len, &mut buf);
                        eprintln!("HANG: thread {t} has run input {i} for over {hang} s: {}", hex(&buf));
                        eprintln!("replay: soak --seed {seed} --max-len {max_len} --replay {i}");
                        std::process::exit(2);
                    }
                }
            }
        })
    };

    let workers: Vec<_> = (0..args.threads)
        .map(|t| {
            let (done, failures, stop, current) = (Arc::clone(&done), Arc::clone(&failures), Arc::clone(&stop), Arc::clone(&current));
            let (count, seed, max_len, threads, keep_going) = (args.count, args.seed, args.max_len, args.threads as u64, args.keep_going);
            std::thread::spawn(move || {
                let mut buf = Vec::with_capacity(max_len + 8);
                let mut i = t as u64;
                while i < count && !stop.load(Ordering::Relaxed) {
                    input(seed, i, max_len, &mut buf);
                    current[t].1.store(start.elapsed().as_millis() as u64, Ordering::Relaxed);
                    current[t].0.store(i, Ordering::Relaxed);
                    let r = panic::catch_unwind(|| hydroarm_fuzz::exercise(&buf));
                    current[t].0.store(u64::MAX, Ordering::Relaxed);
                    if r.is_err() {
                        failures.fetch_add(1, Ordering::Relaxed);
                        eprintln!("FAIL: input {i}: {}", hex(&buf));
                        eprintln!("replay: soak --seed {seed} --max-len {max_len} --replay {i}");
                        if !keep_going {
                            stop.store(true, Ordering::Relaxed);
                        }
                    }
                    let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                    if n % 1_000_000 == 0 {
                        let s = start.elapsed().as_secs_f64();
                        eprintln!("{n} inputs in {s:.1} s ({:.0}/s), {} failure(s)", n as f64 / s, failures.load(Ordering::Relaxed));
                    }
                    i += threads;
                }
            })
        })
        .collect();
    for w in workers {
        w.join().expect("worker thread");
    }
    stop.store(true, Ordering::Relaxed);
    watchdog.join().expect("watchdog thread");
    let n = done.load(Ordering::Relaxed);
    let f = failures.load(Ordering::Relaxed);
    let s = start.elapsed().as_secs_f64();
    println!("soak: {n} inputs, {f} failure(s), no hang, in {s:.1} s ({:.0} inputs/s)", n as f64 / s);
    std::process::exit(if f == 0 { 0 } else { 1 });
}
